//! Why a scene was rejected.

use std::fmt;
use std::path::PathBuf;

/// One invalid value: the field path, the value and what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldError {
    /// Path of the key (`fluid.box[0].min`).
    pub field: String,
    /// The offending value, printed.
    pub value: String,
    /// What is allowed, or why it is rejected.
    pub allowed: String,
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.field, self.value, self.allowed)
    }
}

/// A scene that cannot be loaded, validated or built. Every variant names the key or the
/// object at fault.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read scene file {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Not valid TOML; the message gives line and column.
    #[error("invalid TOML: {0}")]
    Syntax(String),
    /// A key that the format does not have.
    #[error("unknown key `{key}` in {table}{location}; expected one of: {expected}")]
    UnknownKey {
        /// The key as written.
        key: String,
        /// The table it is in (`[fluid]`, `[[fluid.box]] #1`, `the top level`).
        table: String,
        /// The keys allowed there.
        expected: String,
        /// ` (line L, column C)` when known.
        location: String,
    },
    /// A value of the wrong type, a missing key or an unknown name.
    #[error("{path}: {message}")]
    Type {
        /// Path of the key.
        path: String,
        /// What is wrong, with the line and column when known.
        message: String,
    },
    /// A `--set key.path=value` that cannot be applied.
    #[error("invalid --set `{arg}`: {reason}")]
    Override {
        /// The argument as given.
        arg: String,
        /// Why.
        reason: String,
    },
    /// Values out of range or inconsistent with each other (all of them, one per line).
    #[error("{}", join_lines(.0))]
    Invalid(Vec<FieldError>),
    /// The solver refused the scene (fluid overlapping a wall, walls outside the domain, ...).
    #[error("the scene cannot be built: {0}")]
    Build(String),
    /// The scene asks for a pass that this build of the program does not have.
    #[error("{0}")]
    Unavailable(String),
}

fn join_lines(errors: &[FieldError]) -> String {
    let lines: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
    if lines.len() == 1 {
        lines[0].clone()
    } else {
        format!("{} invalid values:\n  {}", lines.len(), lines.join("\n  "))
    }
}

impl SceneError {
    /// A single invalid value.
    pub fn invalid(
        field: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        SceneError::Invalid(vec![FieldError {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }])
    }
}
