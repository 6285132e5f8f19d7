//! The library's one error type.
//!
//! Every variant carries the context a user needs to fix the problem: the file,
//! the line where it is known, and the offending value. The library never
//! panics, exits or prints on a path that user input reaches; it returns these.

use std::fmt;
use std::path::PathBuf;

/// Where in a user's file something was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file; empty for in-memory input.
    pub path: PathBuf,
    /// 1-based line, where known.
    pub line: Option<usize>,
}

impl Location {
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Location {
            path: path.into(),
            line: None,
        }
    }
    pub fn line(path: impl Into<PathBuf>, line: usize) -> Self {
        Location {
            path: path.into(),
            line: Some(line),
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = if self.path.as_os_str().is_empty() {
            "<input>".to_string()
        } else {
            self.path.display().to_string()
        };
        match self.line {
            Some(l) => write!(f, "{p}:{l}"),
            None => write!(f, "{p}"),
        }
    }
}

/// Errors of the twopass library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file's syntax is wrong (TOML, OBJ, MTL, JSON, image headers).
    #[error("{at}: {message}")]
    Parse { at: Location, message: String },
    /// The file parses but describes something invalid (a reflectance above 1,
    /// a degenerate polygon, an unknown material name, ...).
    #[error("{at}: {message}")]
    Invalid { at: Location, message: String },
    /// Several problems found while validating one input; all are reported.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Many(Vec<Error>),
    /// A setting outside its documented range.
    #[error("invalid setting `{name}` = {value}: {message}")]
    Setting {
        name: &'static str,
        value: String,
        message: String,
    },
    /// An image could not be encoded or decoded.
    #[error("{path}: {message}")]
    Image { path: PathBuf, message: String },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
    pub fn parse(at: Location, message: impl Into<String>) -> Self {
        Error::Parse {
            at,
            message: message.into(),
        }
    }
    pub fn invalid(at: Location, message: impl Into<String>) -> Self {
        Error::Invalid {
            at,
            message: message.into(),
        }
    }
    pub fn setting(
        name: &'static str,
        value: impl fmt::Display,
        message: impl Into<String>,
    ) -> Self {
        Error::Setting {
            name,
            value: value.to_string(),
            message: message.into(),
        }
    }
    /// One error, or all of them when there are several; `None` when empty.
    pub fn collect(mut errors: Vec<Error>) -> Option<Error> {
        match errors.len() {
            0 => None,
            1 => errors.pop(),
            _ => Some(Error::Many(errors)),
        }
    }

    /// The file the error is about, where it names one (the first of
    /// several): what a caller other than the CLI shows apart from the
    /// message (the Python module's exception attributes).
    pub fn path(&self) -> Option<&std::path::Path> {
        match self {
            Error::Io { path, .. } | Error::Image { path, .. } => Some(path),
            Error::Parse { at, .. } | Error::Invalid { at, .. } => Some(&at.path)
                .filter(|p| !p.as_os_str().is_empty())
                .map(|p| p.as_path()),
            Error::Many(errors) => errors.first().and_then(Error::path),
            Error::Setting { .. } => None,
        }
    }

    /// The line of [`Error::path`] the error is about, where it names one.
    pub fn line(&self) -> Option<usize> {
        match self {
            Error::Parse { at, .. } | Error::Invalid { at, .. } => at.line,
            Error::Many(errors) => errors.first().and_then(Error::line),
            _ => None,
        }
    }
}
