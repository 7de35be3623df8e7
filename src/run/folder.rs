//! A run's folder: held by one process at a time ([`FolderLock`]), judged against the settings a
//! run would give it before anything is written there, and cleared of an earlier run's files
//! before a fresh run starts, so that it never mixes two runs.

use std::path::{Path, PathBuf};

use super::archive::{ARCHIVE_FILE, ARCHIVE_NPZ_FILE};
use super::files::{
    BEST_FILE, CHECKPOINT_FILE, Checkpoint, FITNESS_FIGURE_FILES, HISTORY_FILE, POPULATION_FILE,
    POPULATION_GZ_FILE, RUN_FILE, RunRecord, SETTINGS_FILE, STATS_FILE, partial_population_path,
    verify_resumable, write_atomic,
};
use super::lock::{FolderLock, LOCK_FILE};
use crate::error::{InputError, read_text};
use crate::spec::Settings;

/// Every file a run writes into its folder (the lock file aside).
const RUN_FILES: [&str; 12] = [
    SETTINGS_FILE,
    ARCHIVE_FILE,
    ARCHIVE_NPZ_FILE,
    STATS_FILE,
    BEST_FILE,
    RUN_FILE,
    POPULATION_FILE,
    POPULATION_GZ_FILE,
    CHECKPOINT_FILE,
    HISTORY_FILE,
    FITNESS_FIGURE_FILES[0],
    FITNESS_FIGURE_FILES[1],
];

/// A run's output folder, held by this process while it lives.
pub struct RunFolder {
    /// The folder.
    pub dir: PathBuf,
    _lock: FolderLock,
}

impl RunFolder {
    /// Takes `dir` (creating it) for this process; refused when another process writes there.
    pub fn create(dir: &Path) -> Result<RunFolder, InputError> {
        let folder = RunFolder { dir: dir.to_path_buf(), _lock: FolderLock::acquire(dir)? };
        // What earlier writers that are gone (killed, or stopped by a full disk) left half-written.
        for name in RUN_FILES {
            crate::output::remove_stale_temporaries(dir, name);
        }
        Ok(folder)
    }

    /// Writes `text` to the file `name` in the folder, atomically.
    pub fn write(&self, name: &str, text: &str) -> anyhow::Result<()> {
        write_atomic(&self.dir.join(name), text.as_bytes())
    }

    /// Removes every file an earlier run left here: a fresh run starts from an empty folder, so
    /// that no file of another run (an old `run.json`, a `population.csv.gz` beside a new
    /// `population.csv`) is ever read as this one's.
    pub fn clear(&self) -> anyhow::Result<()> {
        let partial = partial_population_path(&self.dir);
        for path in RUN_FILES.iter().map(|f| self.dir.join(f)).chain([partial]) {
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(anyhow::Error::new(e).context(format!("cannot remove {}", path.display())));
                }
                _ => {}
            }
        }
        Ok(())
    }
}

/// What a folder holds, against the settings a run there would have.
#[derive(Debug)]
pub enum FolderState {
    /// Nothing there (the folder may not exist yet).
    Empty,
    /// Files that are no run's (no `settings.toml`): a run is never started among them.
    Foreign {
        /// One of the files' names.
        example: String,
    },
    /// A run of these very settings: finished, or stopped (with its checkpoint, when it has one).
    Same {
        /// Its `run.json` says it completed.
        finished: bool,
        /// It has a `checkpoint.json`.
        checkpoint: bool,
    },
    /// A run of other settings, with the first line where they differ.
    Other {
        /// Where the two settings first differ, in words: each one's line.
        difference: String,
    },
}

impl FolderState {
    /// What `dir` holds, judged against `settings` (resolved, as a run writes them).
    pub fn of(dir: &Path, settings: &Settings) -> Result<FolderState, InputError> {
        let settings_path = dir.join(SETTINGS_FILE);
        if !settings_path.is_file() {
            let other = std::fs::read_dir(dir)
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .find(|n| n != LOCK_FILE);
            return Ok(other.map_or(FolderState::Empty, |example| FolderState::Foreign { example }));
        }
        let (found, want) = (read_text(&settings_path)?, settings.toml_texts());
        if !want.contains(&found) {
            return Ok(FolderState::Other { difference: first_difference(&found, &want[0]) });
        }
        let record_path = dir.join(RUN_FILE);
        let finished = record_path.is_file() && RunRecord::load(&record_path)?.completed;
        Ok(FolderState::Same { finished, checkpoint: dir.join(CHECKPOINT_FILE).is_file() })
    }

    /// The error for a folder that holds files of no run.
    pub fn foreign(dir: &Path, example: &str) -> InputError {
        InputError::refused(
            dir.display().to_string(),
            format!(
                "the folder holds files that are no run's (`{example}`, and no {SETTINGS_FILE}); a run is not \
                 started among them: give an empty or new output folder"
            ),
        )
    }

    /// The error for a folder of other settings that is not to be replaced.
    pub fn refusal(dir: &Path, difference: &str, replace_flag: &str) -> InputError {
        InputError::refused(
            dir.join(SETTINGS_FILE).display().to_string(),
            format!(
                "the folder holds a run of other settings ({difference}); it is not overwritten: give \
                 another output folder, or {replace_flag} to replace that run"
            ),
        )
    }
}

/// A run folder's resolved settings (its `settings.toml`), or the error that says the folder is
/// not a run's.
pub fn settings_of(dir: &Path) -> Result<Settings, InputError> {
    let path = dir.join(SETTINGS_FILE);
    if !path.is_file() {
        return Err(InputError::refused(
            dir.display().to_string(),
            format!("not a run's folder (no {SETTINGS_FILE}): give the folder `neurogen evolve` wrote"),
        ));
    }
    let origin = crate::error::Origin::from(path.as_path());
    let layer = Settings::parse_layer(&read_text(&path)?, &origin)?;
    Settings::from_layers(&[(origin, layer)])
}

/// The seed genome a folder's run was started from, if its settings say.
pub fn seed_genome_in(dir: &Path) -> Option<crate::spec::SeedGenome> {
    settings_of(dir).ok()?.ga.seed_genome
}

/// The first line where two settings files differ, for the errors that name it.
pub fn first_difference(found: &str, expected: &str) -> String {
    let (mut f, mut e) = (found.lines(), expected.lines());
    loop {
        match (f.next(), e.next()) {
            (Some(a), Some(b)) if a == b => continue,
            (a, b) => {
                return format!(
                    "the folder's run has `{}`, this one `{}`",
                    a.unwrap_or("(end)"),
                    b.unwrap_or("(end)")
                );
            }
        }
    }
}

/// The checkpoint in `dir`, checked to be one of the run `settings` describe.
/// The checkpoint and the files it goes with are read, not changed: a resume that would fail is
/// refused before it starts.
pub fn checked_checkpoint(dir: &Path, settings: &Settings) -> Result<Checkpoint, InputError> {
    let cp = Checkpoint::load(dir)?;
    cp.check(&dir.join(CHECKPOINT_FILE).display().to_string(), settings)?;
    verify_resumable(dir, &cp, settings.output.population)?;
    Ok(cp)
}

/// How a program names its options in what [`fresh_folder`] says: the one that replaces a run
/// (`--replace`), and the call that resumes one in a folder (`neurogen evolve --resume DIR`).
pub struct Options<'a> {
    /// The option that runs over a folder of other settings.
    pub replace: &'a str,
    /// How a stopped run in the folder `{}` is gone on with.
    pub resume: fn(&Path) -> String,
}

/// The command line's options.
pub const CLI_OPTIONS: Options<'static> =
    Options { replace: "--replace", resume: |dir| format!("neurogen evolve --resume {}", dir.display()) };

/// `out`, held for a fresh run of `task`: refused when it holds a run of other settings, unless
/// `replace` (the option `options.replace`, named in the refusal).
pub fn fresh_folder(
    out: &Path,
    task: &dyn crate::task::Task,
    replace: bool,
    options: &Options<'_>,
) -> anyhow::Result<RunFolder> {
    let folder = RunFolder::create(out)?;
    match FolderState::of(out, task.settings())? {
        FolderState::Foreign { example } => Err(FolderState::foreign(out, &example).into()),
        FolderState::Other { difference } if !replace => {
            Err(FolderState::refusal(out, &difference, options.replace).into())
        }
        FolderState::Same { finished: false, checkpoint: true } => {
            eprintln!(
                "{}: holds a stopped run of the same settings; starting it again (`{}` would go on from its \
                 checkpoint)",
                out.display(),
                (options.resume)(out)
            );
            Ok(folder)
        }
        _ => Ok(folder),
    }
}

/// The stopped run in `dir`, held, with its checkpoint checked against the folder's settings.
pub fn resume_folder(dir: &Path) -> anyhow::Result<(Box<dyn crate::task::Task>, RunFolder, Checkpoint)> {
    if !dir.is_dir() {
        return Err(
            InputError::refused(dir.display().to_string(), "no such folder: nothing to resume").into()
        );
    }
    // Held first: a folder another process is writing is refused as in use, whatever it holds yet.
    let folder = RunFolder::create(dir)?;
    let task = crate::task::build(settings_of(dir)?)?;
    let cp = checked_checkpoint(dir, task.settings())?;
    Ok((task, folder, cp))
}

/// What a front end asks of `evolve`: a fresh run of `settings` into `out` (`runs/NAME` when
/// none), or the stopped run in a folder resumed. The program and Python's `neurogen.evolve` both
/// open their runs through it.
#[derive(Debug, Clone)]
pub enum RunRequest {
    /// A new run.
    Fresh {
        /// Its settings, checked.
        settings: Box<Settings>,
        /// Its folder; `runs/NAME` when None.
        out: Option<PathBuf>,
        /// Whether a folder holding a run of other settings is cleared for it.
        replace: bool,
    },
    /// The stopped run in this folder, under its own settings.
    Resume(PathBuf),
}

/// A run opened: its task, its folder (held by this process), and the checkpoint a resumed run
/// goes on from.
pub struct OpenedRun {
    /// What is evolved.
    pub task: Box<dyn crate::task::Task>,
    /// The run's folder, held.
    pub folder: RunFolder,
    /// Where a resumed run goes on from.
    pub checkpoint: Option<Checkpoint>,
}

impl RunRequest {
    /// The run opened: its task built and its folder held, fresh or resumed. `out_origin` names
    /// where `out` came from in errors (`--out`, `out`); `before_folder` checks what else the
    /// front end needs (its recording's path) once the task and the folder's path are known and
    /// before a fresh folder is made, so that a refusal leaves nothing behind.
    pub fn open(
        self,
        out_origin: &str,
        options: &Options<'_>,
        before_folder: impl FnOnce(&dyn crate::task::Task, &Path) -> anyhow::Result<()>,
    ) -> anyhow::Result<OpenedRun> {
        match self {
            RunRequest::Resume(dir) => {
                let (task, folder, checkpoint) = resume_folder(&dir)?;
                before_folder(&*task, &dir)?;
                Ok(OpenedRun { task, folder, checkpoint: Some(checkpoint) })
            }
            RunRequest::Fresh { settings, out, replace } => {
                let out = out.unwrap_or_else(|| Path::new("runs").join(&settings.name));
                crate::error::check_output_dir(out_origin, &out)?;
                let task = crate::task::build(*settings)?;
                before_folder(&*task, &out)?;
                let folder = fresh_folder(&out, &*task, replace, options)?;
                Ok(OpenedRun { task, folder, checkpoint: None })
            }
        }
    }
}
