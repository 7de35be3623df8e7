//! A study's runs read back from their folders, each checked whole before it is reported: the
//! settings the study gives it, finished, its statistics every generation's and plausible, its
//! `run.json` and `best.json` of one final best, which lives as they say it lived.

use std::path::{Path, PathBuf};

use crate::app::study::{RunSpec, Study, Unit};
use crate::brain::{Genome, GenomeFile};
use crate::error::InputError;
use crate::ga::{self, GenerationStats};
use crate::run::{self, ChampionRecord, RunRecord};
use crate::task::Task;

/// One run read back from its folder.
pub struct RunFiles {
    pub dir: PathBuf,
    pub sim: Box<dyn Task>,
    pub history: Vec<GenerationStats>,
    pub record: RunRecord,
    pub champion: Option<Genome>,
    /// MAP-Elites: the archive the run left, checked against its last generation.
    pub archive: Option<ga::Archive>,
}

/// The resolved settings of a run as the study gives them, ready to run or to check a folder by.
pub fn expected_sim(
    study: &Study,
    spec: &RunSpec,
    seed: Option<&Genome>,
) -> Result<Box<dyn Task>, InputError> {
    crate::task::build(study.settings(spec, seed)?)
}

/// Run `spec`'s folder, found under the first of `dirs` that has it (a `run.json`), checked
/// against the settings the study gives it (`expected`, resolved) and checked whole: finished;
/// its statistics every generation's, plausible, and its generation 0 the one its seed gives;
/// its `run.json` and `best.json` of one final best, whose genes live their test lives as they
/// say. None when no folder has it.
pub fn read_run(
    study: &Study,
    spec: &RunSpec,
    dirs: &[PathBuf],
    expected: Box<dyn Task>,
) -> Result<Option<RunFiles>, InputError> {
    let Some(dir) = dirs.iter().map(|d| study.folder(d, spec)).find(|d| d.join(run::RUN_FILE).is_file())
    else {
        return Ok(None);
    };
    let check = Check { study, spec, dir: &dir, sim: &*expected };
    check.settings()?;
    let record_path = dir.join(run::RUN_FILE);
    let record = RunRecord::load(&record_path).map_err(|e| check.rerun_on(e))?;
    if !record.completed {
        return Err(
            check.refuse(&record_path, "the run is not finished (it was stopped); this goes on with it")
        );
    }
    if !(record.wall_secs.is_finite() && record.wall_secs >= 0.0) {
        return Err(check.redo(&record_path, &format!("its wall time is {} s", record.wall_secs)));
    }
    let Some(champion) = &record.champion else {
        return Err(check.redo(&record_path, "it names no final best"));
    };
    let history = check.history(&record)?;
    let genome = check.champion(champion, &record)?;
    let archive = if expected.settings().ga.algorithm == crate::spec::Algorithm::MapElites {
        let last = history.last().and_then(|g| g.qd.as_ref());
        Some(run::checked_archive(&dir, expected.settings(), last).map_err(|e| check.rerun_on(e))?)
    } else {
        None
    };
    Ok(Some(RunFiles { dir, sim: expected, history, record, champion: Some(genome), archive }))
}

fn mismatch(file: &Path, expected: String) -> InputError {
    InputError::Field { file: file.into(), field: "settings".into(), expected }
}

/// What checks one run's folder, and the errors that say what to run about it.
struct Check<'a> {
    study: &'a Study,
    spec: &'a RunSpec,
    dir: &'a Path,
    sim: &'a dyn Task,
}

impl Check<'_> {
    /// The command that runs this run (or goes on with it) into its study's folder.
    fn command(&self) -> String {
        let out = self.dir.parent().and_then(Path::parent).unwrap_or(Path::new("."));
        self.study.run_command(self.spec.index, out)
    }

    fn refuse(&self, file: &Path, what: &str) -> InputError {
        InputError::refused(
            file.display().to_string(),
            format!("{what}; a report is made from finished, whole runs only: {}", self.command()),
        )
    }

    /// A run whose files do not hold together: it is run again from the start.
    fn redo(&self, file: &Path, what: &str) -> InputError {
        self.refuse(
            file,
            &format!(
                "{what}, which the run would not have written; remove {} and run it again",
                self.dir.display()
            ),
        )
    }

    /// A file of the run that cannot be read or parsed: the error, and what to run (a study
    /// command keeps a finished run's folder as done, so the folder goes first).
    fn rerun_on(&self, e: InputError) -> InputError {
        e.within(format!(
            "run {} in {} (remove the folder and run it again: {})",
            self.spec.index,
            self.dir.display(),
            self.command()
        ))
    }

    /// The folder's settings are those the study gives the run.
    fn settings(&self) -> Result<(), InputError> {
        let settings_path = self.dir.join(run::SETTINGS_FILE);
        let found = crate::error::read_text(&settings_path).map_err(|e| self.rerun_on(e))?;
        let want = self.sim.settings().toml_texts();
        if want.contains(&found) {
            return Ok(());
        }
        Err(mismatch(
            &settings_path,
            format!(
                "the settings the study gives run {} (`{}`, replication {}): {} (a folder of another study, or \
                 shards run with other flags)",
                self.spec.index,
                self.study.units[self.spec.unit].name,
                self.spec.replication + 1,
                run::first_difference(&found, &want[0])
            ),
        ))
    }

    /// `stats.csv`: every generation, plausible, its generation 0 the run's own.
    fn history(&self, record: &RunRecord) -> Result<Vec<GenerationStats>, InputError> {
        let stats_path = self.dir.join(run::STATS_FILE);
        let text = crate::error::read_text(&stats_path).map_err(|e| self.rerun_on(e))?;
        let history =
            run::parse_stats(&text, &stats_path.display().to_string()).map_err(|e| self.rerun_on(e))?;
        check_history(&history, self.sim.settings().ga.generations, self.sim.fitness_range())
            .and_then(|()| check_first_generation(self.sim, &history[0], record.first_best_index))
            .map_err(|what| self.redo(&stats_path, &what))?;
        Ok(history)
    }

    /// `best.json`: the final best `run.json` names, of the last generation, whose genes are those
    /// `population.csv` has for it and live the run's test lives to the fitness both files say.
    fn champion(&self, champion: &ChampionRecord, record: &RunRecord) -> Result<Genome, InputError> {
        let best_path = self.dir.join(run::BEST_FILE);
        let best = GenomeFile::load(&best_path).map_err(|e| self.rerun_on(e))?;
        let genome = best.genome_for(&best_path.display().to_string(), self.sim.settings())?;
        check_champion(&best, champion, self.sim, record).map_err(|what| self.redo(&best_path, &what))?;
        if let Some(text) = run::read_population(self.dir)? {
            let origin = self.dir.join(run::POPULATION_FILE).display().to_string();
            let row = run::population_rows(&text, &origin, |g, _| g == champion.generation)?
                .into_iter()
                .find(|r| r.index == champion.index);
            if row.is_none_or(|r| r.genome != genome) {
                let what = format!(
                    "its genes are not those of individual {} of generation {} in {origin}",
                    champion.index, champion.generation
                );
                return Err(self.redo(&best_path, &what));
            }
        }
        let lives = self.sim.settings().ga.final_test_lives;
        let test = ga::final_test(self.sim, &genome, champion.index, lives);
        let same = lives == 0
            || (test.mean_fitness.to_bits() == champion.test_mean_fitness.to_bits()
                && test.kills == champion.test_kills
                && test.collisions == champion.test_collisions);
        if !same {
            let what = format!(
                "its genes live the run's {lives} test lives to {:.6} ({} killed), not the {:.6} ({} killed) it says",
                test.mean_fitness, test.kills, champion.test_mean_fitness, champion.test_kills
            );
            return Err(self.redo(&best_path, &what));
        }
        Ok(genome)
    }
}

/// A finished run's statistics: generations 0 to `generations`, each once and in turn, each with
/// `lo <= worst <= mean <= best <= hi` (`Sim::fitness_range`: the paper's 0 to 1) and finite genes.
fn check_history(history: &[GenerationStats], generations: usize, [lo, hi]: [f32; 2]) -> Result<(), String> {
    let (lo, hi) = (f64::from(lo), f64::from(hi));
    if history.len() != generations + 1 {
        return Err(format!(
            "it has {} generations where the run's settings have {} (0 to {generations})",
            history.len(),
            generations + 1
        ));
    }
    if let Some((i, g)) = history.iter().enumerate().find(|(i, g)| g.generation != *i) {
        return Err(format!(
            "its row {} is of generation {} where generation {i} belongs",
            i + 1,
            g.generation
        ));
    }
    if let Some(g) = history.iter().find(|g| ![g.best, g.mean, g.worst].iter().all(|v| v.is_finite())) {
        return Err(format!("generation {} has a fitness that is not a number", g.generation));
    }
    // The mean of equal fitnesses may come out a rounding above them; the maze's lowest fitness,
    // an f32 sum, a rounding below its f64 bound.
    let (slack, floor) = (1e-9, lo - 1e-6 * (hi - lo).abs() * f64::from(u8::from(lo < 0.0)));
    if let Some(g) = history.iter().find(|g| {
        !(floor <= g.worst && g.worst <= g.mean + slack && g.mean <= g.best + slack && g.best <= hi)
    }) {
        return Err(format!(
            "generation {} has worst {}, mean {}, best {}: not {lo} <= worst <= mean <= best <= {hi}",
            g.generation, g.worst, g.mean, g.best
        ));
    }
    if let Some(g) = history.iter().find(|g| g.best_individual.genome.0.iter().any(|v| !v.is_finite())) {
        return Err(format!("generation {}'s best individual has a gene that is not a number", g.generation));
    }
    Ok(())
}

/// Generation 0's best is individual `index` of the population the run's seed draws (as its
/// algorithm draws it), and lives its evaluation to the fitness the statistics say.
fn check_first_generation(sim: &dyn Task, first: &GenerationStats, index: usize) -> Result<(), String> {
    let s = sim.settings();
    let genome = ga::first_generation(sim).0.into_iter().nth(index).unwrap_or(Genome(Vec::new()));
    let lived = ga::evaluate_individual(sim, &genome, 0, index);
    if genome == first.best_individual.genome && lived.outcome.fitness.to_bits() == first.best.to_bits() {
        Ok(())
    } else {
        Err(format!(
            "its generation 0 is not the one the run's seed ({}) gives: individual {index} is not its best",
            s.seed
        ))
    }
}

/// `best.json` and `run.json` tell of one final best, of the last generation (under MAP-Elites,
/// of the archive: of any generation), from this run.
fn check_champion(
    best: &GenomeFile,
    c: &ChampionRecord,
    sim: &dyn Task,
    record: &RunRecord,
) -> Result<(), String> {
    let ga = &sim.settings().ga;
    let evaluated = ga.evaluated_len(c.generation);
    let of_archive = ga.algorithm == crate::spec::Algorithm::MapElites;
    let generation_ok =
        if of_archive { c.generation <= ga.generations } else { c.generation == ga.generations };
    if !generation_ok || c.index >= evaluated || record.first_best_index >= ga.population {
        return Err(format!(
            "run.json's final best (generation {}, individual {}) is not one of the {}",
            c.generation,
            c.index,
            if of_archive { "run's generations" } else { "last generation's" }
        ));
    }
    let same = best.generation == Some(c.generation)
        && best.experiment.as_deref() == Some(sim.settings().name.as_str())
        && best.test_mean_fitness.map(f64::to_bits) == Some(c.test_mean_fitness.to_bits())
        && best.test_kills == Some(c.test_kills);
    if !same {
        return Err(format!(
            "best.json is not the final best run.json names (experiment `{}`, generation {}, tested {})",
            sim.settings().name,
            c.generation,
            c.test_mean_fitness
        ));
    }
    Ok(())
}

/// A unit's runs read back from `dirs`, each checked against the study's settings for it (seeded
/// from `seed`). With `complete`, a missing run is an error that names it; without, the runs stop
/// at the first missing one.
pub fn read_unit(
    study: &Study,
    unit: &Unit,
    dirs: &[PathBuf],
    seed: Option<&Genome>,
    complete: bool,
) -> Result<Vec<RunFiles>, InputError> {
    let mut runs = Vec::new();
    for spec in study.runs_of(unit.index) {
        if !complete && !finished_anywhere(study, spec, dirs) {
            break;
        }
        match read_run(study, spec, dirs, expected_sim(study, spec, seed)?)? {
            Some(r) => runs.push(r),
            None if complete => {
                let looked: Vec<String> =
                    dirs.iter().map(|d| study.folder(d, spec).display().to_string()).collect();
                return Err(InputError::Field {
                    file: study.origin.clone(),
                    field: format!("run {}", spec.index),
                    expected: format!(
                        "its folder (`{}`, replication {}) with a run.json: none at {}; run it with \
                         `neurogen reproduce --run-index {}` and the same --config and flags",
                        unit.name,
                        spec.replication + 1,
                        looked.join(", "),
                        spec.index
                    ),
                });
            }
            None => break,
        }
    }
    Ok(runs)
}

/// Whether the first folder of `dirs` to have run `spec` says it finished.
fn finished_anywhere(study: &Study, spec: &RunSpec, dirs: &[PathBuf]) -> bool {
    dirs.iter()
        .map(|d| study.folder(d, spec).join(run::RUN_FILE))
        .find(|p| p.is_file())
        .is_some_and(|p| RunRecord::load(&p).is_ok_and(|r| r.completed))
}

/// The best genome of the unit a seeded unit starts from, from its finished runs in `dirs`.
pub fn seed_of(study: &Study, unit: &Unit, dirs: &[PathBuf]) -> Result<Option<Genome>, InputError> {
    let Some(from) = unit.seed_from else { return Ok(None) };
    let source = &study.units[from];
    let seed = seed_of(study, source, dirs)?;
    let runs = read_unit(study, source, dirs, seed.as_ref(), true).map_err(|e| match e {
        InputError::Field { file, field, expected } => InputError::Field {
            file,
            field,
            expected: format!(
                "{expected} (`{}` starts from the best of `{}`'s runs: run them first)",
                unit.name, source.name
            ),
        },
        other => other,
    })?;
    Ok(runs.get(best_run(&runs)).and_then(|r| r.champion.clone()))
}

/// The best of a unit's runs: the one whose final best did best over its test lives (ties: the
/// first).
pub fn best_run(runs: &[RunFiles]) -> usize {
    (0..runs.len())
        .filter(|i| runs[*i].record.champion.is_some())
        .max_by(|a, b| {
            let f = |i: &usize| runs[*i].record.champion.as_ref().map_or(f64::MIN, |c| c.test_mean_fitness);
            f(a).total_cmp(&f(b)).then(b.cmp(a))
        })
        .unwrap_or(0)
}
