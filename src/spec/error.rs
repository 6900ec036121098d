//! The loader's error: which file, where, which key, what was wrong, what is allowed.

use std::fmt;

/// Why a cell file could not be loaded. Every variant names the file; parse errors
/// carry line and column, validation errors the key path (`bins[1].inner_size`).
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// The file could not be read.
    #[error("{file}: cannot read the cell file: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not valid TOML.
    #[error("{file}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// Valid TOML that does not describe a valid cell.
    #[error("{0}")]
    Invalid(Box<InvalidKey>),
}

/// A key with a value that is not allowed.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidKey {
    /// The file.
    pub file: String,
    /// 1-based line and column, when known.
    pub location: Option<(usize, usize)>,
    /// Dotted key path, e.g. `bins[1].inner_size`.
    pub key: String,
    /// What was wrong.
    pub message: String,
    /// What is allowed instead (empty when the message says it).
    pub allowed: String,
}

impl fmt::Display for InvalidKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((line, col)) = self.location {
            write!(f, ":{line}:{col}")?;
        }
        write!(f, ": key `{}`: {}", self.key, self.message)?;
        if !self.allowed.is_empty() {
            write!(f, " (allowed: {})", self.allowed)?;
        }
        Ok(())
    }
}

impl CellError {
    /// The key path the error is about, if it is about one.
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Invalid(k) => Some(&k.key),
            _ => None,
        }
    }
}

/// 1-based line and column of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}
