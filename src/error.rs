//! The library's error type: every fallible `ryushi` function returns [`Result`].

/// What went wrong, worded for the person who gave the input or ran the job.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An argument or input value is outside what the method accepts.
    #[error("invalid input: {what} (expected {expected})")]
    InvalidInput {
        /// The argument or key that is wrong, e.g. `search radius`.
        what: String,
        /// What would have been accepted.
        expected: String,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("non-finite {quantity} at particle {particle}")]
    NonFinite {
        /// The quantity, e.g. `position`.
        quantity: &'static str,
        /// Index of the first offending particle.
        particle: usize,
    },
    /// An iterative linear solve stopped before reaching its tolerance.
    #[error(
        "linear solve did not converge: relative residual {relative_residual:.3e} after {iterations} iterations (tolerance {tolerance:e})"
    )]
    NoConvergence {
        /// Iterations run.
        iterations: usize,
        /// ‖b − A x‖ / ‖b‖ reached.
        relative_residual: f64,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// A time step could not be completed.
    #[error("step {step} (t = {time:.6e} s): {message}")]
    StepFailed {
        /// The step that failed (1 for the first).
        step: usize,
        /// The time the step would have reached (s).
        time: f64,
        /// What went wrong, naming the particle where there is one.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file involved.
        path: std::path::PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A case file has problems, each naming its key path and what is allowed.
    #[error("{}: {} problem(s):\n  {}", file.display(), problems.len(), problems.join("\n  "))]
    Case {
        /// The case file.
        file: std::path::PathBuf,
        /// One line per problem: `key.path: what is wrong and what is allowed`.
        problems: Vec<String>,
    },
    /// Drawing a plot failed.
    #[error("plot {path}: {message}")]
    Plot {
        /// The image being drawn.
        path: std::path::PathBuf,
        /// What the plotting backend reported.
        message: String,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(what: impl Into<String>, expected: impl Into<String>) -> Self {
        Error::InvalidInput {
            what: what.into(),
            expected: expected.into(),
        }
    }
}

/// Finds the option whose `name` is `given`, or an [`Error::InvalidInput`] that lists the
/// allowed names (`what` says what was being chosen, e.g. "kernel").
pub fn parse_name<T: Copy>(
    what: &str,
    given: &str,
    options: &[T],
    name: fn(T) -> &'static str,
) -> Result<T> {
    options
        .iter()
        .copied()
        .find(|&o| name(o) == given)
        .ok_or_else(|| {
            let allowed: Vec<&str> = options.iter().map(|&o| name(o)).collect();
            Error::invalid(
                format!("{what} `{given}`"),
                format!("one of {}", allowed.join(", ")),
            )
        })
}

/// `Result` with [`Error`] as the error type.
pub type Result<T> = std::result::Result<T, Error>;
