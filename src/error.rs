//! The library's error type: every failure says what went wrong and where.

use std::path::PathBuf;

/// Everything that can go wrong in epiflex.
///
/// Errors fall in two classes, told apart by [`Error::is_bad_input`]: bad input
/// (a parameter out of range, a malformed state file), and a computation that
/// failed (no convergence, an inverted cell, a non-finite energy).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter outside its valid range (MODEL.md, "Units and parameters").
    #[error("parameter {name} = {value} is out of range: allowed {range}")]
    InvalidParameter {
        name: &'static str,
        value: String,
        range: String,
    },
    /// A sweep config that cannot be run: where (file:line:column), the key, why.
    #[error("{location}: key '{key}': {message}")]
    Config {
        location: String,
        key: String,
        message: String,
    },
    /// A data file (a sweep's CSV) that is not what it should be.
    #[error("{}: {message}", path.display())]
    BadFile { path: PathBuf, message: String },
    /// A state file or state that is not a valid tissue.
    #[error("invalid state{}: {message}", location.as_ref().map(|p| format!(" in {}", p.display())).unwrap_or_default())]
    InvalidState {
        location: Option<PathBuf>,
        message: String,
    },
    /// Reading or writing a file failed. The OS error is part of the message and
    /// not a separate error source, so that a chain of causes prints it once.
    #[error("cannot {action} {}: {cause}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        cause: std::io::Error,
    },
    /// A relaxation stopped before the force criterion was met.
    #[error(
        "{method} did not converge in {iterations} iterations: max force {max_force:.3e} > tol {tol:.1e} (energy {energy:.12})"
    )]
    NotConverged {
        method: &'static str,
        iterations: usize,
        max_force: f64,
        tol: f64,
        energy: f64,
    },
    /// A minimisation stopped at the objective's request (the problem changes there).
    #[error("{method} stopped after {iterations} iterations: {reason}")]
    Interrupted {
        method: &'static str,
        iterations: usize,
        reason: String,
    },
    /// A minimisation ended at a point it cannot certify as a minimum.
    #[error(
        "{method} found no certified minimum ({iterations} iterations): {reason}; max force {max_force:.3e}, Newton step {newton_step:.3e}, lowest eigenvalue {min_eigenvalue:.3e}"
    )]
    NotCertified {
        method: &'static str,
        iterations: usize,
        max_force: f64,
        newton_step: f64,
        min_eigenvalue: f64,
        reason: String,
    },
    /// A minimisation reached the point where double precision can go no further,
    /// short of a certified minimum: the soft mode is too soft to resolve.
    #[error(
        "not certified at strain {strain:.6e}: {reason}. Soft-mode stiffness (lowest eigenvalue of \
         the pinned Hessian) {min_eigenvalue:.3e}, sliding stiffness {sliding_stiffness:.1e}; the best \
         state {method} reached has amplitude {amplitude:.6} +- {amplitude_error:.1e}"
    )]
    Unresolved {
        method: &'static str,
        strain: f64,
        reason: String,
        min_eigenvalue: f64,
        sliding_stiffness: f64,
        amplitude: f64,
        amplitude_error: f64,
    },
    /// A continuation in strain could not take a step.
    #[error(
        "continuation in strain stopped at strain {strain:.6}{}: {cause}",
        after.map(|a| format!(" (the last certified minimum was at {a:.6})")).unwrap_or_default()
    )]
    NotCertifiedAt {
        strain: f64,
        after: Option<f64>,
        cause: Box<Error>,
    },
    /// A relaxation ended in a state that is not a valid tissue (contact, inversion).
    #[error("{method} ended in an invalid shape: {problem}")]
    InvalidGeometry {
        method: &'static str,
        problem: String,
    },
    /// A relaxation produced an inverted cell (area <= 0).
    #[error("{method} produced an inverted cell: cell {cell} has area {area:.3e} <= 0")]
    InvertedCell {
        method: &'static str,
        cell: usize,
        area: f64,
    },
    /// The energy or force became NaN or infinite.
    #[error("{what} is not finite ({context})")]
    NonFinite { what: &'static str, context: String },
    /// A numerical procedure (root bracketing, factorisation) failed.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A quantity double precision cannot resolve (a result would be noise).
    #[error("{0}")]
    Unresolvable(String),
    /// The caller cancelled the computation ([`crate::cancel`]).
    #[error("cancelled")]
    Cancelled,
    /// Rendering a picture failed.
    #[error("cannot draw {}: {message}", path.display())]
    Render { path: PathBuf, message: String },
}

impl Error {
    /// True for errors caused by the caller's input (exit code 2 in the CLI).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Error::InvalidParameter { .. }
                | Error::InvalidState { .. }
                | Error::Config { .. }
                | Error::BadFile { .. }
        ) || matches!(self, Error::Io { action, .. } if *action == "read")
    }

    pub(crate) fn state(message: impl Into<String>) -> Self {
        Error::InvalidState {
            location: None,
            message: message.into(),
        }
    }
}

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;
