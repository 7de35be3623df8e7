//! Errors a user can cause with a file or a flag: each names the file, the field and the fix.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("cannot read {}: {reason}", path.display())]
    Read { path: PathBuf, reason: String },
    #[error("{file}: {message}")]
    Syntax { file: String, message: String },
    #[error("{file}: field `{field}`: expected {expected}")]
    Field { file: String, field: String, expected: String },
    #[error("{file}, line {line}: {message}")]
    Line { file: String, line: usize, message: String },
}

impl InputError {
    pub fn toml(file: &str, e: &toml::de::Error) -> Self {
        InputError::Syntax { file: file.into(), message: e.to_string().trim_end().to_string() }
    }
}
