//! How every output file is created: never through a link (a symlink planted where an output or
//! the lock goes is refused, not written through), under temporary names unique to the process
//! and the call (threads, processes and machines sharing a folder never share one), whole or not
//! at all (a failed write removes its temporary file), and a full disk said in one sentence.

use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Calls in this process that asked for a temporary name: each gets its own.
static CALLS: AtomicU64 = AtomicU64::new(0);

/// Opens `path` for writing without following a link: a new file, or an existing regular file
/// truncated (`truncate`) or kept (to append or write at an offset). A symlink, a folder, a FIFO
/// or a device there is refused with an error that names it.
pub fn open_for_writing(path: &Path, truncate: bool) -> std::io::Result<File> {
    refuse_special(path)?;
    let mut options = OpenOptions::new();
    options.write(true).create(true).truncate(truncate);
    no_follow(&mut options);
    let file = options.open(path).map_err(|e| explain(path, e))?;
    if !file.metadata()?.is_file() {
        return Err(not_regular(path));
    }
    Ok(file)
}

/// Creates `path`, which must not exist (not even as a dangling link): the OS's create-new.
pub fn create_new(path: &Path) -> std::io::Result<File> {
    OpenOptions::new().write(true).create_new(true).open(path).map_err(|e| explain(path, e))
}

/// A temporary name beside `path` for this call alone: `.NAME.PID.N.SUFFIX` (`SUFFIX` one of
/// `tmp`, `part`, or `tmp.EXT` where a writer picks its format by the extension). It is created
/// at once (create-new, so a name another process or machine took is skipped), and returned with
/// its open file.
pub fn create_temporary(path: &Path, suffix: &str) -> std::io::Result<(PathBuf, File)> {
    loop {
        let temporary = temporary_name(path, suffix);
        match create_new(&temporary) {
            Ok(file) => return Ok((temporary, file)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

/// `dir/.NAME.PID.N.SUFFIX` for `dir/NAME`; `N` counts this process's calls. A recording's
/// `part` is not hidden (`NAME.PID.N.part`): a killed run's is still opened in the viewer.
fn temporary_name(path: &Path, suffix: &str) -> PathBuf {
    let name = path.file_name().map_or("output".into(), |n| n.to_string_lossy().into_owned());
    let n = CALLS.fetch_add(1, Ordering::Relaxed);
    let dot = if suffix == "part" { "" } else { "." };
    path.with_file_name(format!("{dot}{name}.{}.{n}.{suffix}", std::process::id()))
}

/// Whether `file_name` is one of the temporary names [`create_temporary`] gives for `final_name`,
/// and the process that made it.
pub fn temporary_of(file_name: &str, final_name: &str) -> Option<u32> {
    let rest =
        file_name.strip_prefix('.').unwrap_or(file_name).strip_prefix(final_name)?.strip_prefix('.')?;
    let mut parts = rest.split('.');
    let pid = parts.next()?.parse().ok()?;
    let n_ok = parts.next()?.parse::<u64>().is_ok();
    let suffix: Vec<&str> = parts.collect();
    let suffix_ok = matches!(suffix[..], ["tmp" | "part"] | ["tmp", _]);
    (n_ok && suffix_ok).then_some(pid)
}

/// Writes `bytes` to `path` atomically: a reader sees the old file or the new one, never a part.
/// A link at `path` is replaced, not followed (rename replaces the name itself); a failed write
/// leaves no temporary file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let (temporary, mut file) = create_temporary(path, "tmp")?;
    let written = file
        .write_all(bytes)
        .and_then(|()| file.flush())
        .map_err(|e| explain(&temporary, e))
        .and_then(|()| std::fs::rename(&temporary, path).map_err(|e| explain(path, e)));
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    written
}

/// Removes the temporary files of `final_name` in `dir` whose process is gone (a run killed
/// mid-write, or stopped by a full disk): the next writer of a folder cleans what an earlier one
/// could not.
pub fn remove_stale_temporaries(dir: &Path, final_name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if let Some(pid) = temporary_of(&name, final_name)
            && pid != std::process::id()
            && !process_alive(pid)
        {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Opens `path` to read it, following links, and says what was opened: the regular file and
/// where it really is (read from the open descriptor on Linux, so that what is checked is what is
/// read, even if the path is swapped for a link meanwhile). A FIFO or device is refused without
/// blocking on it.
pub fn open_regular(path: &Path) -> std::io::Result<(File, PathBuf)> {
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt as _;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    if !file.metadata()?.is_file() {
        return Err(not_regular(path));
    }
    let real = real_path(&file, path)?;
    Ok((file, real))
}

/// Where an open file really is.
fn real_path(file: &File, path: &Path) -> std::io::Result<PathBuf> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd as _;
        let _ = path;
        std::fs::read_link(format!("/proc/self/fd/{}", file.as_raw_fd()))
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = file;
        path.canonicalize()
    }
}

/// Whether the file system that holds `path` has no room left for a writer (fewer than 64 KiB
/// free to unprivileged writers); false where that cannot be told.
pub fn disk_full(path: &Path) -> bool {
    #[cfg(unix)]
    {
        rustix::fs::statvfs(path).is_ok_and(|s| s.f_bavail.saturating_mul(s.f_frsize) < 64 * 1024)
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        false
    }
}

/// Whether a process of this machine is running (on Linux, its `/proc` entry; elsewhere assumed).
fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") { Path::new(&format!("/proc/{pid}")).exists() } else { true }
}

/// A symlink, FIFO, socket or device at `path` is never opened for writing.
fn refuse_special(path: &Path) -> std::io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => Err(std::io::Error::other(format!(
            "{} is a symbolic link: neurogen never writes through a link; remove it",
            path.display()
        ))),
        Ok(m) if !m.is_file() => Err(not_regular(path)),
        _ => Ok(()),
    }
}

fn not_regular(path: &Path) -> std::io::Error {
    std::io::Error::other(format!(
        "{} is not a regular file: remove it or choose another path",
        path.display()
    ))
}

#[cfg(unix)]
fn no_follow(options: &mut OpenOptions) {
    use std::os::unix::fs::OpenOptionsExt as _;
    options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
}

#[cfg(not(unix))]
fn no_follow(_: &mut OpenOptions) {}

/// The OS's error with the path, and a full disk said as such.
fn explain(path: &Path, e: std::io::Error) -> std::io::Error {
    match e.kind() {
        std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded => std::io::Error::new(
            e.kind(),
            format!("the disk is full writing {}: free some space and run again", path.display()),
        ),
        _ => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("neurogen-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[cfg(unix)]
    #[test]
    fn a_link_where_an_output_goes_is_never_written_through() {
        let d = dir("link");
        std::fs::write(d.join("victim"), "precious").unwrap();
        std::os::unix::fs::symlink(d.join("victim"), d.join("out.json")).unwrap();
        let e = open_for_writing(&d.join("out.json"), true).unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        // Atomic writes replace the link itself.
        write_atomic(&d.join("out.json"), b"new").unwrap();
        assert_eq!(std::fs::read_to_string(d.join("victim")).unwrap(), "precious");
        assert_eq!(std::fs::read_to_string(d.join("out.json")).unwrap(), "new");
        assert!(!std::fs::symlink_metadata(d.join("out.json")).unwrap().file_type().is_symlink());
        // A dangling link is not created through either.
        std::os::unix::fs::symlink(d.join("nowhere"), d.join("dangling")).unwrap();
        assert!(open_for_writing(&d.join("dangling"), true).is_err());
        assert!(create_new(&d.join("dangling")).is_err());
        assert!(!d.join("nowhere").exists());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn temporary_names_are_unique_per_call_and_read_back() {
        let d = dir("names");
        let (a, _) = create_temporary(&d.join("x.rrd"), "part").unwrap();
        let (b, _) = create_temporary(&d.join("x.rrd"), "part").unwrap();
        assert_ne!(a, b);
        let name = a.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(temporary_of(&name, "x.rrd"), Some(std::process::id()));
        assert_eq!(temporary_of(&name, "y.rrd"), None);
        assert_eq!(temporary_of(".x.rrd.12.notanumber.part", "x.rrd"), None);
        assert_eq!(temporary_of(".f.png.12.3.tmp.png", "f.png"), Some(12));
        // A dead process's leftover is cleaned, this process's own is kept.
        std::fs::write(d.join("x.rrd.4000000000.0.part"), "").unwrap();
        std::fs::write(d.join("y.rrd.4000000000.0.part"), "").unwrap();
        remove_stale_temporaries(&d, "x.rrd");
        assert!(a.exists() && b.exists() && d.join("y.rrd.4000000000.0.part").exists());
        if cfg!(target_os = "linux") {
            assert!(!d.join("x.rrd.4000000000.0.part").exists());
        }
        let _ = std::fs::remove_dir_all(&d);
    }
}
