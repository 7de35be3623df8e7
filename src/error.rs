//! Errors a user can cause with a file or a flag: each names the file, the field and the fix.

use std::path::{Path, PathBuf};

/// What is wrong with an input the user gave; its message names the file, the field and the fix.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The OS error is the source: it is printed after the message (`{:#}` of the error chain).
    #[error("cannot read {}{hint}", path.display())]
    Read {
        /// The file or folder that could not be read.
        path: PathBuf,
        /// What the user may have meant, e.g. ` (built-in environments are env1, env2, env3)`.
        hint: String,
        /// The OS's reason.
        #[source]
        source: std::io::Error,
    },
    /// The OS error is the source.
    #[error("cannot write {}{hint}", path.display())]
    Write {
        /// The file or folder that could not be written.
        path: PathBuf,
        /// More about the failure, appended to the message, e.g. ` (for --out `runs/x`)`.
        hint: String,
        /// The OS's reason.
        #[source]
        source: std::io::Error,
    },
    /// Text that does not parse: a file, or the settings the flags make.
    #[error("{file}: {message}")]
    Syntax {
        /// Where the text came from (a path, the command line, a built-in).
        file: Origin,
        /// The parser's message.
        message: String,
    },
    /// A field (or a flag) whose value cannot be used.
    #[error("{file}: field `{field}`: expected {expected}")]
    Field {
        /// Where the value came from: a file, the command line, an environment.
        file: Origin,
        /// The field's or flag's name.
        field: String,
        /// What it should be, in words.
        expected: String,
    },
    /// A line of a text file (a `.sam` table, a CSV) that cannot be read.
    #[error("{file}, line {line}: {message}")]
    Line {
        /// Where the text came from.
        file: Origin,
        /// The line's number, from 1.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
    /// A file or folder that is whole and well-formed but cannot be used for what was asked (a
    /// run that is not finished, a checkpoint of another run): what it is, and what to run.
    #[error("{file}: {message}")]
    Refused {
        /// The file or folder.
        file: Origin,
        /// What it is, and what to run.
        message: String,
    },
    /// Another process writes into the folder.
    #[error(
        "{} is in use by another neurogen process ({}): one process writes into a folder at a time; wait \
         for it to end or stop it, or give another output folder",
        dir.display(),
        if holder.is_empty() { "which has not said which yet" } else { holder.as_str() }
    )]
    InUse {
        /// The folder.
        dir: PathBuf,
        /// Who holds it, in words (empty when the holder has not said yet).
        holder: String,
    },
    /// An error inside a larger input (a study's experiment or grid cell): where, then what.
    /// Not a `#[source]`: the message already holds the inner one's, cause included.
    #[error("{context}: {}", chain(inner))]
    Within {
        /// Where in the larger input, e.g. `study.toml, experiment `set1-env2``.
        context: String,
        /// The error itself.
        inner: Box<InputError>,
    },
}

/// A text file read whole, or the error naming it with the OS's reason.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    String::from_utf8(read_bytes(path)?).map_err(|_| InputError::Read {
        path: path.into(),
        hint: String::new(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"),
    })
}

/// `read_text` with `hint` added to a read error's message (what the file is for).
pub fn read_text_for(path: &Path, hint: String) -> Result<String, InputError> {
    read_text(path).map_err(|e| match e {
        InputError::Read { path, source, .. } => InputError::Read { path, hint, source },
        other => other,
    })
}

/// A file read whole as bytes, or the error naming it with the OS's reason. Only a regular file
/// is read (a FIFO or device is refused, never waited on or read forever).
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, InputError> {
    use std::io::Read as _;
    let io = |source| InputError::Read { path: path.into(), hint: String::new(), source };
    let (mut file, _) = crate::output::open_regular(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).map_err(io)?;
    Ok(bytes)
}

/// Where a value a user gave came from, as an error names it: a file, the command line, a
/// built-in, or a place in words. Shown as the errors have always named it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A file or folder, by its path as given (`runs/env2/settings.toml`).
    Path(PathBuf),
    /// A flag of the command line (`command line`).
    CommandLine,
    /// The settings layer a program's flags make (`command-line flags`): the program names the
    /// flag at fault, and blames the command line.
    Flags,
    /// A file built into the program, by name (`<builtin default.toml>`).
    Builtin(String),
    /// An argument of a Python call, by name (`overrides`, `env`).
    Argument(&'static str),
    /// A place in words: inside a file or a study (`study.toml experiment `set1-env2``), an
    /// environment by name (`environment `env2``).
    Text(String),
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::Path(path) => write!(f, "{}", path.display()),
            Origin::CommandLine => f.write_str("command line"),
            Origin::Flags => f.write_str("command-line flags"),
            Origin::Builtin(name) => write!(f, "<builtin {name}>"),
            Origin::Argument(name) => f.write_str(name),
            Origin::Text(text) => f.write_str(text),
        }
    }
}

impl From<&str> for Origin {
    fn from(text: &str) -> Origin {
        Origin::Text(text.into())
    }
}

impl From<String> for Origin {
    fn from(text: String) -> Origin {
        Origin::Text(text)
    }
}

impl From<&String> for Origin {
    fn from(text: &String) -> Origin {
        Origin::Text(text.clone())
    }
}

impl From<&Path> for Origin {
    fn from(path: &Path) -> Origin {
        Origin::Path(path.into())
    }
}

impl From<PathBuf> for Origin {
    fn from(path: PathBuf) -> Origin {
        Origin::Path(path)
    }
}

impl From<&Origin> for Origin {
    fn from(origin: &Origin) -> Origin {
        origin.clone()
    }
}

impl InputError {
    /// A bad flag's error: `command line: field `--x`: expected ...`.
    pub fn flag(flag: &str, expected: impl Into<String>) -> InputError {
        InputError::Field { file: Origin::CommandLine, field: flag.into(), expected: expected.into() }
    }

    /// This error as part of `context` (e.g. `study.toml, experiment `set1-env2``).
    pub fn within(self, context: impl Into<String>) -> InputError {
        InputError::Within { context: context.into(), inner: Box::new(self) }
    }

    /// A [`InputError::Refused`] for `file`, saying `message`.
    pub fn refused(file: impl Into<Origin>, message: impl Into<String>) -> InputError {
        InputError::Refused { file: file.into(), message: message.into() }
    }

    /// A [`InputError::Syntax`] for `file` from a TOML parse error.
    pub fn toml(file: impl Into<Origin>, e: &toml::de::Error) -> Self {
        InputError::Syntax { file: file.into(), message: e.to_string().trim_end().to_string() }
    }
}

/// An error and its causes in one line, as `{:#}` of anyhow prints them.
pub fn chain(e: &InputError) -> String {
    let mut text = e.to_string();
    let mut cause = std::error::Error::source(e);
    while let Some(c) = cause {
        text.push_str(&format!(": {c}"));
        cause = c.source();
    }
    text
}

/// Checks, before any work, that `path` can be an output folder: not a file, and under no file.
/// `flag` names where the path came from.
pub fn check_output_dir(flag: &str, path: &Path) -> Result<(), InputError> {
    if path.as_os_str().is_empty() {
        return Err(output_error(flag, path, "a folder's path, not an empty one"));
    }
    if path.exists() && !path.is_dir() {
        return Err(output_error(flag, path, "a folder (or a path to create one), not a file"));
    }
    if let Some(link) = dangling_link(path) {
        return Err(dangling_error(flag, path, link));
    }
    check_parents(flag, path)
}

fn dangling_error(flag: &str, path: &Path, link: &Path) -> InputError {
    let expected = format!(
        "a path without a link to nothing: {} is a symbolic link to no file or folder",
        link.display()
    );
    output_error(flag, path, &expected)
}

/// The first of `path` and its folders that is a symbolic link to nothing: a folder cannot be
/// made there, and a link is never written through.
fn dangling_link(path: &Path) -> Option<&Path> {
    path.ancestors().find(|a| !a.as_os_str().is_empty() && a.symlink_metadata().is_ok() && !a.exists())
}

/// Checks, before any work, that `path` can be an output file: not a folder, and under no file.
pub fn check_output_file(flag: &str, path: &Path) -> Result<(), InputError> {
    if path.is_dir() {
        return Err(output_error(flag, path, "a file's path, not a folder"));
    }
    check_parents(flag, path)
}

/// The nearest folder of `path` that exists is a folder this process can write into (a file
/// made there and removed at once says so).
fn check_parents(flag: &str, path: &Path) -> Result<(), InputError> {
    if let Some(link) = path.parent().and_then(dangling_link) {
        return Err(dangling_error(flag, path, link));
    }
    let existing = path.ancestors().skip(1).find(|a| a.as_os_str().is_empty() || a.exists());
    let dir = match existing {
        Some(a) if a.as_os_str().is_empty() => Path::new("."),
        Some(a) => a,
        None => return Ok(()),
    };
    if !dir.is_dir() {
        return Err(output_error(
            flag,
            path,
            &format!("a path whose folders can be made: {} is a file", dir.display()),
        ));
    }
    let dir = if path.is_dir() { path } else { dir };
    match crate::output::create_temporary(&dir.join("neurogen-probe"), "tmp") {
        Ok((probe, _)) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(source) => Err(InputError::Write {
            path: dir.to_path_buf(),
            hint: format!(" (for {flag} `{}`)", path.display()),
            source,
        }),
    }
}

fn output_error(flag: &str, path: &Path, expected: &str) -> InputError {
    InputError::flag(flag, format!("{expected} (`{}`)", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_origin_reads_as_errors_have_always_named_it() {
        let shown = [
            (Origin::from(Path::new("runs/env2/settings.toml")), "runs/env2/settings.toml"),
            (Origin::CommandLine, "command line"),
            (Origin::Flags, "command-line flags"),
            (Origin::Builtin("default.toml".into()), "<builtin default.toml>"),
            (Origin::Argument("overrides"), "overrides"),
            (Origin::from("study.toml experiment `x`"), "study.toml experiment `x`"),
        ];
        for (origin, text) in shown {
            assert_eq!(origin.to_string(), text);
        }
        let e = InputError::flag("--seed", "a number");
        assert!(matches!(&e, InputError::Field { file: Origin::CommandLine, .. }));
        assert_eq!(e.to_string(), "command line: field `--seed`: expected a number");
    }
}
