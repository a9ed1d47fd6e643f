//! The crate's error type: every failure a user can cause, with what to do about it.

use std::path::PathBuf;

/// Everything that can go wrong in fmfray. Each message names the file, line, triangle or
/// parameter at fault and, where there is one, the fix.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A mesh file is malformed or describes an unusable surface.
    #[error("{path}: {message}")]
    Mesh {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong, naming the line, vertex or triangle, and what to do.
        message: String,
    },
    /// A physical or numerical parameter is outside its valid range.
    #[error("invalid {name} = {value}: {expected}")]
    Parameter {
        /// The option or parameter name as the user typed it (e.g. `--t-wall`).
        name: String,
        /// The offending value, as given.
        value: String,
        /// What is allowed.
        expected: String,
    },
    /// A GPU was required but none was usable.
    #[error("GPU: {0}")]
    Gpu(String),
    /// Output could not be encoded or written where asked.
    #[error("output: {0}")]
    Output(String),
    /// Inputs that are each in range but together give no finite answer (the message names
    /// them and what to change).
    #[error("{0}")]
    Input(String),
    /// The caller asked the job to stop ([`crate::interrupt`]); nothing was computed to the end.
    #[error("interrupted")]
    Interrupted,
    /// A result was computed and written but fails its acceptance checks (a perigee pass whose
    /// KKT residuals, re-flight or solver stop are outside tolerance): the message says which
    /// and where the outputs are. The command line exits with [`Error::NOT_ACCEPTED_STATUS`].
    #[error("NOT ACCEPTED: {0}")]
    NotAccepted(String),
}

impl Error {
    /// The exit status of a result that is written but not accepted (1 is any other error).
    pub const NOT_ACCEPTED_STATUS: u8 = 3;
}

impl Error {
    /// Shorthand for [`Error::Parameter`].
    pub fn parameter(name: &str, value: impl ToString, expected: &str) -> Self {
        Error::Parameter {
            name: name.to_string(),
            value: short_number(value.to_string()),
            expected: expected.to_string(),
        }
    }

    /// This error with its parameter's name passed through `rename` (a job's field under the
    /// name its caller knows; other errors unchanged).
    pub fn renamed(self, rename: impl FnOnce(&str) -> String) -> Self {
        match self {
            Error::Parameter {
                name,
                value,
                expected,
            } => Error::Parameter {
                name: rename(&name),
                value,
                expected,
            },
            e => e,
        }
    }

    /// Shorthand for [`Error::Mesh`].
    pub fn mesh(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Mesh {
            path: path.into(),
            message: message.into(),
        }
    }
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A number in a message, short: Rust prints `1e155` as 156 digits, so a value that reads as a
/// finite number and is that long is given in scientific notation (`1e155`, `-2.5e-300`);
/// anything else is kept as given.
fn short_number(v: String) -> String {
    match v.parse::<f64>() {
        Ok(x) if x.is_finite() && v.len() > 16 => format!("{x:e}"),
        _ => v,
    }
}

/// `x` as a message prints it ([`Error::parameter`]'s rule): `1e155`, not 156 digits.
pub fn short(x: f64) -> String {
    short_number(x.to_string())
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_in_messages_are_short() {
        let e = super::Error::parameter("speed_ratio", -1e155, "a speed ratio > 0");
        assert_eq!(
            e.to_string(),
            "invalid speed_ratio = -1e155: a speed ratio > 0"
        );
        let e = super::Error::parameter("t_wall", 1e-300, "> 0");
        assert!(e.to_string().contains("= 1e-300:"), "{e}");
        // Ordinary values and text stay as given.
        let e = super::Error::parameter("t_wall", -5.0, "> 0");
        assert!(e.to_string().contains("= -5:"), "{e}");
        assert_eq!(super::short(1e300), "1e300");
        assert_eq!(super::short(15.9994), "15.9994");
        let e = super::Error::parameter("model", "newtonian-flow-model-x", "a model");
        assert!(e.to_string().contains("= newtonian-flow-model-x:"), "{e}");
    }
}
