//! `neurogen bench`: robot-steps per second per core and evaluations per second.

use crate::app::Exit;
use std::ops::ControlFlow;
use std::time::Instant;

use crate::brain::{AVOIDER_GENOME, GenomeFile};
use crate::cli::{BenchArgs, BenchPart};
use crate::ga::{self, GenerationReport, Observer, thread_pool};
use crate::sim::Sim;
use crate::spec::{EnvironmentSource, Settings};
use crate::task::LANES;

/// A fixed workload: `lives` lives of the avoider in env2 from seeded poses, on this thread.
fn profile(lives: usize) -> anyhow::Result<Exit> {
    let mut settings = Settings::defaults()?;
    crate::task::set_environment(&mut settings, EnvironmentSource::Named("env2".into()), "bench")?;
    let sim = Sim::from_settings(settings)?;
    let avoider: GenomeFile = serde_json::from_str(AVOIDER_GENOME)?;
    let avoider = avoider.genome("<builtin avoider.json>")?;
    let mut steps = 0;
    for i in 0..lives as u64 {
        let mut rng = crate::rng::stream(0, &[crate::rng::Stream::Test as u64, i]);
        steps += ga::evaluate(&sim, 0, &avoider, &mut rng, 0).outcome.steps_lived;
    }
    println!("{steps} robot-steps in {lives} lives");
    Ok(Exit::SUCCESS)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times of pairs of runs one after the other, without and with a recording: a pair's two runs see
/// the same machine, so the cost is the median of the pairs' ratios. The order within a pair
/// alternates ([`Pairs::time`]), so that neither kind of run is always the one after the other.
#[derive(Default)]
struct Pairs {
    without: Vec<f64>,
    with: Vec<f64>,
    ratios: Vec<f64>,
}

impl Pairs {
    fn push(&mut self, without: f64, with: f64) {
        self.without.push(without);
        self.with.push(with);
        self.ratios.push(with / without);
    }

    /// Times one more pair: `without` then `with`, or the other way round every other pair.
    fn time(
        &mut self,
        mut without: impl FnMut() -> anyhow::Result<f64>,
        mut with: impl FnMut() -> anyhow::Result<f64>,
    ) -> anyhow::Result<()> {
        let (a, b) = if self.ratios.len().is_multiple_of(2) {
            let a = without()?;
            (a, with()?)
        } else {
            let b = with()?;
            (without()?, b)
        };
        self.push(a, b);
        Ok(())
    }

    /// The median time without, the median time with, and the median ratio.
    fn medians(self) -> (f64, f64, f64) {
        (median(self.without), median(self.with), median(self.ratios))
    }
}

pub fn run(args: BenchArgs) -> anyhow::Result<Exit> {
    if let Some(lives) = args.profile_lives {
        return profile(lives);
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("neurogen bench: {cores} cores; median of {} runs of {:.1} s each", args.repeats, args.seconds);
    let wanted = |part: BenchPart| args.only.as_ref().is_none_or(|only| only.contains(&part));
    if wanted(BenchPart::Steps) {
        steps(&args, cores)?;
    }
    if wanted(BenchPart::Parallel) {
        thread_scaling(&args, cores)?;
    }
    if wanted(BenchPart::Recording) {
        recording_cost(&args)?;
    }
    if wanted(BenchPart::Reproduce) {
        reproduction_cost()?;
    }
    if wanted(BenchPart::Evaluation) {
        evaluation_cost(&args)?;
    }
    if wanted(BenchPart::Maze) {
        maze_steps(&args, cores)?;
    }
    Ok(Exit::SUCCESS)
}

/// The maze task as Kheperax benchmarks it: a batch of 2048 random policies (Kheperax's own
/// initialisation) living whole 1000-step episodes, on one thread and on every core. Every step
/// is sensing (three ray casts, two bumpers), the policy and the move.
fn maze_steps(args: &BenchArgs, cores: usize) -> anyhow::Result<()> {
    const BATCH: usize = 2048;
    let text = format!("task = \"maze\"\n[ga]\nalgorithm = \"map_elites\"\npopulation = {BATCH}\n");
    let settings = Settings::from_layers(&[("bench".into(), Settings::parse_layer(&text, "bench")?)])?;
    let task = crate::task::build(settings)?;
    let genomes: Vec<_> = (0..BATCH).map(|i| ga::generation_zero(&*task, i)).collect();
    let steps = task.life_steps();
    let (one, all) = (thread_pool(1)?, thread_pool(cores)?);
    // Robot-steps per second of whole batches on `pool`, for about `args.seconds` each time.
    let rate = |pool: &rayon::ThreadPool, part: &[crate::brain::Genome]| {
        let started = Instant::now();
        let mut lived = 0usize;
        while started.elapsed().as_secs_f64() < args.seconds {
            let batch = pool.install(|| ga::evaluate_population(&*task, part, 0));
            lived += batch.iter().map(|e| e.outcome.steps_lived).sum::<usize>();
        }
        lived as f64 / started.elapsed().as_secs_f64()
    };
    // One thread lives a slice of the batch, so that a measurement is about as long as the other.
    let slice = &genomes[..BATCH / cores.max(1)];
    rate(&one, slice);
    let (mut single, mut every) = (Vec::new(), Vec::new());
    for _ in 0..args.repeats {
        single.push(rate(&one, slice));
        every.push(rate(&all, &genomes));
    }
    let (single, every) = (median(single), median(every));
    let paths = maze_paths(args, &text, slice)?;
    println!(
        "maze: {:>6.3} M robot-steps/s per core on 1 thread; {:.3} M on {cores} threads ({:.3} M per core) \
         (kheperax-standard, 3 lasers + 2 bumpers, MLP 5-8-2, {BATCH} random policies x {steps} steps, \
         {LANES} episodes at once in {} lanes)",
        single / 1e6,
        every / 1e6,
        every / 1e6 / cores as f64,
        crate::task::VectorPath::best().name()
    );
    println!("maze, each way on 1 thread: {paths}");
    Ok(())
}

/// The maze stepper on one thread, M robot-steps/s, each vector path this CPU has and one episode
/// at a time: the median of `args.repeats` passes over `genomes` in the task of `settings_text`.
fn maze_paths(
    args: &BenchArgs,
    settings_text: &str,
    genomes: &[crate::brain::Genome],
) -> anyhow::Result<String> {
    use crate::task::{Maze, VectorPath};
    let layer = Settings::parse_layer(settings_text, "bench")?;
    let maze = Maze::from_settings(Settings::from_layers(&[("bench".into(), layer)])?)?;
    let stepper = maze.stepper();
    let jobs: Vec<_> = genomes.iter().map(|g| (g, stepper.start)).collect();
    let rate = |live: &dyn Fn() -> usize| {
        let runs = (0..args.repeats.max(1)).map(|_| {
            let started = Instant::now();
            let mut lived = 0;
            while started.elapsed().as_secs_f64() < args.seconds {
                lived += live();
            }
            lived as f64 / started.elapsed().as_secs_f64() / 1e6
        });
        median(runs.collect())
    };
    let wheel_cost = crate::task::maze::WheelCost;
    let mut ways: Vec<String> = VectorPath::ALL
        .into_iter()
        .filter(|p| p.available())
        .map(|path| {
            let live = || stepper.live_many_on(path, &jobs, &wheel_cost).iter().map(|l| l.lived).sum();
            format!("{} lanes {:.3} M", path.name(), rate(&live))
        })
        .collect();
    let alone = || jobs.iter().map(|&(g, s)| stepper.live_from(g, s, &wheel_cost, false).lived).sum();
    ways.push(format!("one episode at a time {:.3} M", rate(&alone)));
    Ok(ways.join(", "))
}

/// Robot-steps per second on one core and evaluations per second on every core, env1-3.
fn steps(args: &BenchArgs, cores: usize) -> anyhow::Result<()> {
    let avoider: GenomeFile = serde_json::from_str(AVOIDER_GENOME)?;
    let avoider = avoider.genome("<builtin avoider.json>")?;
    for env in ["env1", "env2", "env3"] {
        let mut settings = Settings::defaults()?;
        crate::task::set_environment(&mut settings, EnvironmentSource::Named(env.into()), "bench")?;
        let sim = Sim::from_settings(settings)?;
        // Robot-steps per second on one core: whole lives of the hand-made avoider, which lives all
        // 500 steps, so every stage of the step (kill check included) is timed.
        let mut steps_per_sec = Vec::new();
        for rep in 0..(args.repeats as usize) {
            let started = Instant::now();
            let mut steps = 0usize;
            let mut i = 0u64;
            while started.elapsed().as_secs_f64() < args.seconds {
                let mut rng = crate::rng::stream(rep as u64, &[crate::rng::Stream::Test as u64, i]);
                steps += ga::evaluate(&sim, 0, &avoider, &mut rng, 0).outcome.steps_lived;
                i += 1;
            }
            steps_per_sec.push(steps as f64 / started.elapsed().as_secs_f64());
        }
        // Evaluations per second: a Table 1 population bred for a few generations, on every core.
        let pool = thread_pool(0)?;
        let genomes = evolved_population(&sim, &pool);
        let mut evals_per_sec = Vec::new();
        let (mut lived, mut lives) = (0usize, 0usize);
        for rep in 0..(args.repeats as usize) {
            let started = Instant::now();
            let mut evals = 0usize;
            let mut g = 0;
            while started.elapsed().as_secs_f64() < args.seconds {
                let pop = pool.install(|| ga::evaluate_population(&sim, &genomes, 1000 + rep * 1000 + g));
                evals += pop.len();
                lived += pop.iter().map(|e| e.outcome.steps_lived).sum::<usize>();
                lives += pop.len();
                g += 1;
            }
            evals_per_sec.push(evals as f64 / started.elapsed().as_secs_f64());
        }
        println!(
            "{env}: {:>6.2} M robot-steps/s per core (8 IR sensors, avoider genome, 500-step lives); \
             {:>7.0} evaluations/s on {cores} threads (a generation-10 population, {:.0} steps a life on average)",
            median(steps_per_sec) / 1e6,
            median(evals_per_sec),
            lived as f64 / lives.max(1) as f64
        );
    }
    Ok(())
}

/// One generation of 100 avoiders in env2 on every core, scored by one life (the paper) and by
/// several lives in several environments (`[evaluation]`): its time against the lives it lives.
fn evaluation_cost(args: &BenchArgs) -> anyhow::Result<()> {
    let avoider: GenomeFile = serde_json::from_str(AVOIDER_GENOME)?;
    let pool = thread_pool(0)?;
    let mut one_life = f64::NAN;
    for (lives, others) in [(1, &[][..]), (5, &[][..]), (2, &["env1"][..]), (5, &["env1", "env3"][..])] {
        let mut settings = Settings::defaults()?;
        crate::task::set_environment(&mut settings, EnvironmentSource::Named("env2".into()), "bench")?;
        settings.evaluation.lives = lives;
        settings.evaluation.environments =
            others.iter().map(|e| EnvironmentSource::Named((*e).to_string())).collect();
        let sim = Sim::from_settings(settings)?;
        let genomes = vec![avoider.genome("<builtin avoider.json>")?; sim.settings.ga.population];
        // One generation untimed: the pool's threads and the caches warm, whichever case is first.
        std::hint::black_box(pool.install(|| ga::evaluate_population(&sim, &genomes, 6999)));
        let times: Vec<f64> = (0..(args.repeats as usize) * 10)
            .map(|g| {
                let started = Instant::now();
                std::hint::black_box(pool.install(|| ga::evaluate_population(&sim, &genomes, 7000 + g)));
                started.elapsed().as_secs_f64()
            })
            .collect();
        let (per_generation, all) = (median(times), sim.settings.evaluation.lives_per_individual());
        if all == 1 {
            one_life = per_generation;
        }
        println!(
            "evaluation: {lives} lives x {} environments = {all:>2} lives an individual: {:>7.2} ms a generation, {:>5.2} x one life's ({:.2} per life)",
            1 + others.len(),
            per_generation * 1e3,
            per_generation / one_life,
            per_generation / one_life / all as f64
        );
    }
    Ok(())
}

/// One Table 1 generation (100 individuals, 500-step lives: the hand-made avoider from 100 poses,
/// so every life is whole) on 1 thread and on every core. As in `evolve`, the generations run
/// inside the pool. The two pools are timed in alternating blocks of the same generations, so
/// that a machine whose speed drifts affects both alike; the speed-up is the median of the
/// blocks' ratios.
fn thread_scaling(args: &BenchArgs, cores: usize) -> anyhow::Result<()> {
    const BLOCK: usize = 10;
    let mut settings = Settings::defaults()?;
    crate::task::set_environment(&mut settings, EnvironmentSource::Named("env2".into()), "bench")?;
    let sim = Sim::from_settings(settings)?;
    let avoider: GenomeFile = serde_json::from_str(AVOIDER_GENOME)?;
    let genomes = vec![avoider.genome("<builtin avoider.json>")?; sim.settings.ga.population];
    let (one, all) = (thread_pool(1)?, thread_pool(cores)?);
    // The median generation time of a block, measured inside the pool.
    let block = |pool: &rayon::ThreadPool, first: usize| {
        pool.install(|| {
            let times = (first..first + BLOCK)
                .map(|generation| {
                    let started = Instant::now();
                    std::hint::black_box(ga::evaluate_population(&sim, &genomes, generation));
                    started.elapsed().as_secs_f64()
                })
                .collect();
            median(times)
        })
    };
    block(&one, 4000);
    block(&all, 4000);
    let blocks = (args.repeats as usize) * 4;
    let (mut t1, mut tn, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for b in 0..blocks {
        let first = 5000 + b * BLOCK;
        let (a, c) = if b % 2 == 0 {
            let a = block(&one, first);
            (a, block(&all, first))
        } else {
            let c = block(&all, first);
            (block(&one, first), c)
        };
        t1.push(a);
        tn.push(c);
        ratios.push(a / c);
    }
    println!(
        "parallel: one generation (100 x 500 steps, env2) {:.2} ms on 1 thread, {:.2} ms on {cores}: speed-up {:.2} (median of {blocks} alternating blocks of {BLOCK} generations)",
        median(t1) * 1e3,
        median(tn) * 1e3,
        median(ratios),
    );
    Ok(())
}

/// The whole default `neurogen reproduce` (Table 2 with recordings and figures), in this process:
/// wall time and the process's peak resident memory.
fn reproduction_cost() -> anyhow::Result<()> {
    let dir = std::env::temp_dir().join(format!("neurogen-bench-reproduce-{}", std::process::id()));
    let args = crate::cli::ReproduceArgs {
        study: crate::cli::StudyArgs::default(),
        out: dir.join("out"),
        recordings: Some(dir.join("recordings")),
        threads: 0,
        replace: false,
        spawn: false,
        connect: None,
        web: crate::cli::WebArgs::default(),
        list: false,
        shard: None,
        run_index: None,
        report_only: false,
    };
    let started = Instant::now();
    super::reproduce::run(args)?;
    let wall = started.elapsed().as_secs_f64();
    let peak = std::fs::read_to_string("/proc/self/status").ok().and_then(|s| {
        s.lines()
            .find(|l| l.starts_with("VmHWM:"))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
    });
    println!(
        "reproduce: the default Table 2 (16 runs, recordings, figures) in {wall:.2} s wall; peak memory {}",
        peak.map_or("n/a".to_string(), |kb| format!("{:.0} MB", kb / 1024.0))
    );
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// The wall time of a whole `neurogen evolve` (Table 1, env2) with `--save` against
/// `--no-recording`, in pairs of runs of this same binary one after the other, and the size of the
/// recording, for the default 100 generations and for 1000. The cost is the median of the pairs'
/// ratios: a pair's two runs see the same machine, whose speed drifts from one minute to the next,
/// and a short run's ratio moves by several per cent from pair to pair, so there are many pairs.
fn recording_cost(args: &BenchArgs) -> anyhow::Result<()> {
    let dir = std::env::temp_dir().join(format!("neurogen-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let timed = timed_recordings(args, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    timed
}

/// The pairs of `recording_cost`, their runs under `dir`.
fn timed_recordings(args: &BenchArgs, dir: &std::path::Path) -> anyhow::Result<()> {
    let rrd = dir.join("bench.rrd");
    for (generations, pairs) in [("100", 10 * (args.repeats as usize)), ("1000", 6 * (args.repeats as usize))]
    {
        let length: [&std::ffi::OsStr; 2] = ["--generations".as_ref(), generations.as_ref()];
        // A folder per length: a run folder refuses a run of other settings.
        let out = dir.join(format!("run-{generations}"));
        let mut times = Pairs::default();
        for _ in 0..pairs {
            times.time(
                || timed_evolve(&out, &[&length[..], &["--no-recording".as_ref()]].concat()),
                || timed_evolve(&out, &[&length[..], &["--save".as_ref(), rrd.as_os_str()]].concat()),
            )?;
        }
        let size = std::fs::metadata(&rrd).map(|m| m.len()).unwrap_or(0);
        let (without, with, ratio) = times.medians();
        println!(
            "recording: evolve env2 ({generations} generations, Table 1) {without:.3} s without, {with:.3} s with --save: ratio {ratio:.3} (median of {pairs} pairs); the .rrd is {:.2} MB",
            size as f64 / 1e6
        );
    }
    Ok(())
}

/// The wall time of a whole `neurogen evolve` (Table 1, env2, into `out`) of this same binary with `extra`
/// arguments.
fn timed_evolve(out: &std::path::Path, extra: &[&std::ffi::OsStr]) -> anyhow::Result<f64> {
    let started = Instant::now();
    let run = std::process::Command::new(std::env::current_exe()?)
        .args(["evolve", "--env", "env2", "--out"])
        .arg(out)
        .args(extra)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .output()?;
    let wall = started.elapsed().as_secs_f64();
    anyhow::ensure!(
        run.status.success(),
        "neurogen evolve failed in the benchmark: {}",
        String::from_utf8_lossy(&run.stderr).trim()
    );
    Ok(wall)
}

/// The population after 10 generations of Table 1 evolution: a realistic mix of lives.
fn evolved_population(sim: &Sim, pool: &rayon::ThreadPool) -> Vec<crate::brain::Genome> {
    struct Quiet;
    impl Observer for Quiet {
        fn generation(&mut self, _: &GenerationReport<'_>) -> ControlFlow<()> {
            ControlFlow::Continue(())
        }
    }
    let mut short = Sim::new(
        Settings {
            ga: crate::spec::GaSettings { generations: 10, ..sim.settings.ga.clone() },
            ..sim.settings.clone()
        },
        sim.environment.clone(),
        sim.tables.clone(),
    );
    let evolution = match &mut short {
        Ok(s) => pool.install(|| ga::evolve(s, &mut Quiet)),
        Err(_) => {
            return ga::initial_population(sim.settings.seed, &sim.settings.ga, crate::brain::GENOME_LEN);
        }
    };
    evolution.last.into_iter().map(|e| e.genome).collect()
}
