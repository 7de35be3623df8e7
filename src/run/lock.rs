//! One writer per folder: an OS advisory lock on `.neurogen.lock` inside the folder, held for as
//! long as the process writes there. A second process that wants the folder is refused at once,
//! told which process holds it. The lock is the OS's (`flock` on Unix through std's
//! `File::try_lock`), so it is released when the holder exits, even when it is killed; where the
//! file system offers no locks (some cluster file systems without `flock` mounted), the run goes
//! on with a warning.

use std::fs::{File, TryLockError};
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::error::InputError;

/// The lock file inside a held folder.
pub const LOCK_FILE: &str = ".neurogen.lock";

/// A folder held for this process alone; released (and its lock file removed) when dropped, with
/// the folders it created for it if nothing else was written there.
pub struct FolderLock {
    file: Option<File>,
    path: PathBuf,
    /// The folders `acquire` created, deepest first.
    created: Vec<PathBuf>,
}

impl FolderLock {
    /// Takes `dir` for this process, creating it if need be; refused when another process holds
    /// it, naming that process.
    pub fn acquire(dir: &Path) -> Result<FolderLock, InputError> {
        let path = dir.join(LOCK_FILE);
        let io_error = |source: std::io::Error, hint: &str| InputError::Write {
            path: path.clone(),
            hint: hint.to_string(),
            source,
        };
        let created: Vec<PathBuf> = dir
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
            .map(Path::to_path_buf)
            .collect();
        std::fs::create_dir_all(dir).map_err(|source| InputError::Write {
            path: dir.to_path_buf(),
            hint: " (the output folder cannot be created)".into(),
            source,
        })?;
        // A holder that finishes removes the file; one that opened it before then may lock a file
        // no longer at `path`, so the lock is taken again on the one that is.
        for _ in 0..8 {
            // Never through a link: a lock file planted as a symlink would have its target
            // truncated.
            let file = crate::output::open_for_writing(&path, false)
                .map_err(|e| io_error(e, " (the output folder's lock file)"))?;
            match file.try_lock() {
                Ok(()) if still_at(&file, &path) => {
                    let mut lock = FolderLock { file: Some(file), path, created };
                    lock.say_who_holds();
                    return Ok(lock);
                }
                Ok(()) => continue,
                Err(TryLockError::WouldBlock) => {
                    FolderLock { file: None, path: path.clone(), created }.remove_created();
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    return Err(InputError::InUse {
                        dir: dir.to_path_buf(),
                        holder: holder.trim().to_string(),
                    });
                }
                Err(TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {
                    warn_unlocked(dir, &e);
                    return Ok(FolderLock { file: None, path, created });
                }
                Err(TryLockError::Error(e)) => return Err(io_error(e, " (locking the output folder)")),
            }
        }
        Err(InputError::InUse { dir: dir.to_path_buf(), holder: "processes that keep taking it".into() })
    }

    /// Writes this process's description into the lock file, for the one that is refused.
    fn say_who_holds(&mut self) {
        if let Some(file) = self.file.as_mut() {
            let text = format!("{}\n", holder_description());
            // The lock holds without the text: a failure here costs only the refused one's message.
            let _ = file.set_len(0).and_then(|()| file.write_all(text.as_bytes()));
        }
    }
}

impl FolderLock {
    /// The folders made for this lock, where they are still empty.
    fn remove_created(&mut self) {
        for dir in self.created.drain(..) {
            if std::fs::remove_dir(&dir).is_err() {
                break;
            }
        }
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        if self.file.is_some() {
            // Removed while still locked: a process that opened it meanwhile sees it is no longer
            // at the path and takes the lock on a new one.
            #[cfg(unix)]
            let _ = std::fs::remove_file(&self.path);
        }
        self.remove_created();
    }
}

/// Whether `file` is still the file at `path` (not removed by a holder that finished).
fn still_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

fn warn_unlocked(dir: &Path, e: &std::io::Error) {
    eprintln!(
        "neurogen: warning: {} cannot be locked on this file system ({e}): make sure no other process \
         writes into it at the same time",
        dir.display()
    );
}

/// `pid 123 on host node7, since 2026-12-18 07:53:12 UTC: neurogen evolve --env env3`.
fn holder_description() -> String {
    let host = ["/proc/sys/kernel/hostname", "/etc/hostname"]
        .iter()
        .find_map(|p| std::fs::read_to_string(p).ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "this machine".into());
    let command: Vec<String> = std::env::args().map(|a| a.to_string()).collect();
    let since = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or_else(|_| "an unknown time".into(), |d| utc(d.as_secs()));
    format!("pid {} on host {host}, since {since}: {}", std::process::id(), command.join(" "))
}

/// Seconds since 1970 as a UTC date and time (the civil calendar from days, Howard Hinnant's way).
fn utc(secs: u64) -> String {
    let (days, rest) = ((secs / 86_400) as i64, secs % 86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC", rest / 3600, rest % 3600 / 60, rest % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc(1_797_580_392), "2026-12-18 07:53:12 UTC");
    }

    #[test]
    fn a_held_folder_is_refused_with_its_holder_and_free_again_once_released() {
        let dir = std::env::temp_dir().join(format!("neurogen-lock-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let held = FolderLock::acquire(&dir).unwrap();
        let refused = FolderLock::acquire(&dir).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            refused.contains("in use") && refused.contains(&format!("pid {}", std::process::id())),
            "{refused}"
        );
        drop(held);
        assert!(!dir.join(LOCK_FILE).exists(), "a released lock leaves no file");
        let again = FolderLock::acquire(&dir);
        assert!(again.is_ok());
        drop(again);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
