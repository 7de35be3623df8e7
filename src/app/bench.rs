//! `neurogen bench`: robot-steps per second per core and evaluations per second.

use std::ops::ControlFlow;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;

use super::{AVOIDER_GENOME, build_sim, thread_pool};
use crate::cli::{BenchArgs, BenchPart};
use crate::ga::{self, GenerationReport, Observer};
use crate::output::GenomeFile;
use crate::settings::{EnvironmentSource, Settings};
use crate::sim::Sim;

/// A fixed workload: `lives` lives of the avoider in env2 from seeded poses, on this thread.
fn profile(lives: usize) -> anyhow::Result<ExitCode> {
    let mut settings = Settings::defaults()?;
    settings.environment = EnvironmentSource::Named("env2".into());
    let sim = build_sim(settings)?;
    let avoider: GenomeFile = serde_json::from_str(AVOIDER_GENOME)?;
    let avoider = avoider.genome("<builtin avoider.json>")?;
    let mut steps = 0;
    for i in 0..lives as u64 {
        let mut rng = crate::rng::stream(0, &[crate::rng::Stream::Test as u64, i]);
        steps += ga::evaluate(&sim, &avoider, &mut rng, 0).outcome.steps_lived;
    }
    println!("{steps} robot-steps in {lives} lives");
    Ok(ExitCode::SUCCESS)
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

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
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
        thread_scaling(&args)?;
    }
    if wanted(BenchPart::Recording) {
        recording_cost(&args)?;
    }
    if wanted(BenchPart::Reproduce) {
        reproduction_cost()?;
    }
    if wanted(BenchPart::Viewer) {
        frozen_viewer_cost(&args)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Robot-steps per second on one core and evaluations per second on every core, env1-3.
fn steps(args: &BenchArgs, cores: usize) -> anyhow::Result<()> {
    let avoider: GenomeFile = serde_json::from_str(AVOIDER_GENOME)?;
    let avoider = avoider.genome("<builtin avoider.json>")?;
    for env in ["env1", "env2", "env3"] {
        let mut settings = Settings::defaults()?;
        settings.environment = EnvironmentSource::Named(env.into());
        let sim = build_sim(settings)?;
        // Robot-steps per second on one core: whole lives of the hand-made avoider, which lives all
        // 500 steps, so every stage of the step (kill check included) is timed.
        let mut steps_per_sec = Vec::new();
        for rep in 0..args.repeats.max(1) {
            let started = Instant::now();
            let mut steps = 0usize;
            let mut i = 0u64;
            while started.elapsed().as_secs_f64() < args.seconds {
                let mut rng = crate::rng::stream(rep as u64, &[crate::rng::Stream::Test as u64, i]);
                steps += ga::evaluate(&sim, &avoider, &mut rng, 0).outcome.steps_lived;
                i += 1;
            }
            steps_per_sec.push(steps as f64 / started.elapsed().as_secs_f64());
        }
        // Evaluations per second: a Table 1 population bred for a few generations, on every core.
        let pool = thread_pool(0)?;
        let genomes = evolved_population(&sim, &pool);
        let mut evals_per_sec = Vec::new();
        let (mut lived, mut lives) = (0usize, 0usize);
        for rep in 0..args.repeats.max(1) {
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

/// One Table 1 generation (100 individuals, 500-step lives: the hand-made avoider from 100 poses,
/// so every life is whole) on 1 thread and on every core. As in `evolve`, the generations run
/// inside the pool (the evolution loop is one of its tasks). The pools are timed in alternating
/// blocks of generations, the same generations on each, so that a machine whose speed drifts
/// (these do, by a third from one minute to the next) affects all alike; the speed-up is the
/// median of the blocks' ratios.
///
/// The one thread runs on each core in turn (a pool pinned to it): the cores of these virtual
/// machines are not alike (one was up to 20 % slower than the other over whole benchmark runs),
/// and a single thread left to the kernel stays on one of them, so the speed-up also read the
/// cores' difference. Also printed, the machine's own ceiling: the same generations on one thread
/// per core at once, against each alone, which no parallel code beats.
fn thread_scaling(args: &BenchArgs) -> anyhow::Result<()> {
    const BLOCK: usize = 10;
    let mut settings = Settings::defaults()?;
    settings.environment = EnvironmentSource::Named("env2".into());
    let sim = build_sim(settings)?;
    let avoider: GenomeFile = serde_json::from_str(AVOIDER_GENOME)?;
    let genomes = vec![avoider.genome("<builtin avoider.json>")?; sim.settings.ga.population];
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // One single-thread pool per core (those this process may use; the first `cores` of them).
    let mut cpus = super::affinity::allowed_cpus();
    if cpus.len() < cores {
        cpus = (0..cores).collect();
    }
    let pinned: Vec<rayon::ThreadPool> =
        cpus.into_iter().take(cores).map(pinned_pool).collect::<anyhow::Result<_>>()?;
    let all = thread_pool(cores)?;
    // The median generation time of a block, measured inside the pool.
    let block = |pool: &rayon::ThreadPool, first: usize| {
        pool.install(|| {
            let times = (first..first + BLOCK)
                .map(|generation| {
                    let started = Instant::now();
                    let pop = ga::evaluate_population(&sim, &genomes, generation);
                    let secs = started.elapsed().as_secs_f64();
                    std::hint::black_box(pop);
                    secs
                })
                .collect();
            median(times)
        })
    };
    for pool in pinned.iter().chain([&all]) {
        block(pool, 4000);
    }
    let blocks = args.repeats.max(1) * 4 * cores;
    let mut one_on: Vec<Vec<f64>> = vec![Vec::new(); cores];
    let (mut tn, mut ratios, mut ceilings) = (Vec::new(), Vec::new(), Vec::new());
    for b in 0..blocks {
        let first = 5000 + b * BLOCK;
        let core = b % cores;
        let (a, c) = if b % (2 * cores) < cores {
            let a = block(&pinned[core], first);
            (a, block(&all, first))
        } else {
            let c = block(&all, first);
            (block(&pinned[core], first), c)
        };
        one_on[core].push(a);
        tn.push(c);
        ratios.push(a / c);
        // The ceiling: every pinned pool at once, each against its own time alone just measured.
        if core == cores - 1 {
            let together: Vec<f64> = std::thread::scope(|s| {
                let running: Vec<_> = pinned.iter().map(|pool| s.spawn(|| block(pool, first))).collect();
                running.into_iter().map(|r| r.join().unwrap_or(f64::NAN)).collect()
            });
            let alone: Vec<f64> = one_on.iter().map(|t| t.last().copied().unwrap_or(f64::NAN)).collect();
            // Generations per second on all cores at once, against one core's (their mean) alone.
            let rate_together: f64 = together.iter().map(|t| 1.0 / t).sum();
            let rate_alone = alone.iter().map(|a| 1.0 / a).sum::<f64>() / cores as f64;
            ceilings.push(rate_together / rate_alone);
        }
    }
    let per_core: Vec<String> = one_on.into_iter().map(|t| format!("{:.2}", median(t) * 1e3)).collect();
    println!(
        "parallel: one generation (100 x 500 steps, env2) {} ms on 1 thread (pinned to each core in turn), {:.2} ms on {cores}: speed-up {:.2} (median of {blocks} alternating blocks of {BLOCK} generations); the machine's ceiling {:.2} (one thread per core at once against each alone)",
        per_core.join(" / "),
        median(tn) * 1e3,
        median(ratios),
        median(ceilings),
    );
    Ok(())
}

/// A pool of one thread that runs on `cpu` only (where the system can pin threads).
fn pinned_pool(cpu: usize) -> anyhow::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .thread_name(move |_| format!("evaluate-on-{cpu}"))
        .start_handler(move |_| super::affinity::pin_current_thread(cpu))
        .build()
        .context("cannot start the evaluation threads")
}

/// The whole default `neurogen reproduce` (Table 2 with recordings and figures), in this process:
/// wall time and the process's peak resident memory.
fn reproduction_cost() -> anyhow::Result<()> {
    let dir = std::env::temp_dir().join(format!("neurogen-bench-reproduce-{}", std::process::id()));
    let args = crate::cli::ReproduceArgs {
        config: None,
        experiments: None,
        replications: None,
        seed: None,
        generations: None,
        population: None,
        out: dir.join("out"),
        recordings: dir.join("recordings"),
        threads: 0,
        spawn: false,
        connect: None,
    };
    let started = Instant::now();
    super::reproduce(args)?;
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
/// recording: for the default 100 generations, and for 1000 (most of a recording's cost is the
/// same for any length: the final replay and the footer). The cost is the median of the pairs'
/// ratios: a pair's two runs see the same machine, which drifts by a third from one minute to the
/// next. A 100-generation run takes a sixth of a second and one pair's ratio moves by 8 % (its
/// standard deviation on these machines), so it is timed in ten times as many pairs, which puts
/// the median within about 1 % (one standard error). A 1000-generation run's ratio moves by 10-12 %
/// (consecutive runs of the same command differ that much), so it is timed in six times as many
/// pairs: about 1.7 % (18 pairs, as until round 10, read +8.4 % once for a cost of about 1 %).
fn recording_cost(args: &BenchArgs) -> anyhow::Result<()> {
    let dir = std::env::temp_dir().join(format!("neurogen-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let rrd = dir.join("bench.rrd");
    for (generations, pairs) in [("100", 10 * args.repeats.max(1)), ("1000", 6 * args.repeats.max(1))] {
        let length: [&std::ffi::OsStr; 2] = ["--generations".as_ref(), generations.as_ref()];
        let mut times = Pairs::default();
        for _ in 0..pairs {
            times.time(
                || Ok(timed_evolve(&dir, &[&length[..], &["--no-recording".as_ref()]].concat())?.0),
                || Ok(timed_evolve(&dir, &[&length[..], &["--save".as_ref(), rrd.as_os_str()]].concat())?.0),
            )?;
        }
        let size = std::fs::metadata(&rrd).map(|m| m.len()).unwrap_or(0);
        let (without, with, ratio) = times.medians();
        println!(
            "recording: evolve env2 ({generations} generations, Table 1) {without:.3} s without, {with:.3} s with --save: ratio {ratio:.3} ({:+.1} %, median of {pairs} pairs); the .rrd is {:.2} MB",
            100.0 * (ratio - 1.0),
            size as f64 / 1e6
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// A whole `neurogen evolve` (Table 1, env2) of this same binary with `extra` arguments: its wall
/// time, and the evolution's own (generation 0 to the last files, as `evolve` reports it under
/// `NEUROGEN_PROFILE_LOGGER`, which adds a few clock reads).
fn timed_evolve(dir: &std::path::Path, extra: &[&std::ffi::OsStr]) -> anyhow::Result<(f64, f64)> {
    let started = Instant::now();
    let out = std::process::Command::new(std::env::current_exe()?)
        .args(["evolve", "--env", "env2", "--out"])
        .arg(dir.join("run"))
        .args(extra)
        .env("NEUROGEN_PROFILE_LOGGER", "1")
        .stdout(std::process::Stdio::null())
        .output()?;
    let wall = started.elapsed().as_secs_f64();
    anyhow::ensure!(out.status.success(), "neurogen evolve failed in the benchmark");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let evolution_ms = stderr
        .lines()
        .find_map(|l| l.strip_prefix("main: evolution ")?.split(' ').next()?.parse::<f64>().ok())
        .ok_or_else(|| anyhow::anyhow!("neurogen evolve did not report its evolution time"))?;
    Ok((wall, evolution_ms / 1e3))
}

/// `evolve` streaming to a viewer that accepts the connection and never reads (a frozen one),
/// against `--no-recording`, in pairs of runs: the evolution's time (from its start to its final
/// tests and files, the recording's last messages sent), and the whole command's (which waits for
/// the viewer a bounded time at the end).
fn frozen_viewer_cost(args: &BenchArgs) -> anyhow::Result<()> {
    let listener = std::net::TcpListener::bind("127.0.0.1:0")?;
    let url = format!("rerun+http://{}/proxy", listener.local_addr()?);
    std::thread::spawn(move || {
        let held: Vec<_> = listener.incoming().collect();
        drop(held);
    });
    let dir = std::env::temp_dir().join(format!("neurogen-bench-viewer-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let (mut times, mut walls) = (Pairs::default(), Vec::new());
    // Pairs of runs one after the other, as for the recording's cost; three times as many.
    let pairs = 3 * args.repeats.max(1);
    for _ in 0..pairs {
        times.time(
            || Ok(timed_evolve(&dir, &["--no-recording".as_ref()])?.1),
            || {
                let (wall, evolution) = timed_evolve(&dir, &["--connect".as_ref(), url.as_ref()])?;
                walls.push(wall);
                Ok(evolution)
            },
        )?;
    }
    let (without, with, ratio) = times.medians();
    println!(
        "viewer: evolve env2 (100 generations) streaming to a viewer that takes nothing: evolution {without:.3} s \
         without recording, {with:.3} s streaming ({:+.1} %, median of {pairs} pairs); the whole command {:.2} s (at the \
         end it waits for the viewer up to half a second without progress and one more second for the last messages)",
        100.0 * (ratio - 1.0),
        median(walls)
    );
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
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
            ga: crate::settings::GaSettings { generations: 10, ..sim.settings.ga.clone() },
            ..sim.settings.clone()
        },
        sim.environment.clone(),
        sim.tables.clone(),
    );
    let evolution = match &mut short {
        Ok(s) => pool.install(|| ga::evolve(s, &mut Quiet)),
        Err(_) => return ga::initial_population(sim.settings.seed, &sim.settings.ga),
    };
    evolution.last.iter().map(|e| e.genome).collect()
}
