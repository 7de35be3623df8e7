//! Errors a user can cause with a file or a flag: each names the file, the field and the fix.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The OS error is the source: it is printed after the message (`{:#}` of the error chain).
    #[error("cannot read {}{hint}", path.display())]
    Read {
        path: PathBuf,
        /// What the user may have meant, e.g. ` (built-in environments are env1, env2, env3)`.
        hint: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Syntax { file: String, message: String },
    #[error("{file}: field `{field}`: expected {expected}")]
    Field { file: String, field: String, expected: String },
    #[error("{file}, line {line}: {message}")]
    Line { file: String, line: usize, message: String },
}

/// A text file read whole, or the error naming it with the OS's reason.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|source| InputError::Read {
        path: path.into(),
        hint: String::new(),
        source,
    })
}

impl InputError {
    pub fn toml(file: &str, e: &toml::de::Error) -> Self {
        InputError::Syntax { file: file.into(), message: e.to_string().trim_end().to_string() }
    }
}
