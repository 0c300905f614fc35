//! The library's error type: every failure says what went wrong and where, one
//! variant per kind of failure.

use std::path::PathBuf;

/// Everything that can go wrong in epiflex.
///
/// Errors fall in two classes, told apart by [`Error::is_bad_input`]: bad input
/// (a parameter out of range, a malformed config, state or data file, a file
/// that cannot be read), and a computation that failed (no convergence, no
/// certified minimum, no root where one was sought).
///
/// ```
/// use epiflex::{Error, Params};
/// let e = Params { gamma: -1.0, ..Params::new(10) }.validate().unwrap_err();
/// assert!(e.is_bad_input());
/// assert_eq!(e.to_string(), "parameter gamma = -1 is out of range: allowed gamma > 0");
/// ```
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter outside its valid range (docs/model.md, "Units and parameters").
    #[error("parameter {name} = {value} is out of range: allowed {range}")]
    InvalidParameter {
        name: &'static str,
        value: String,
        range: String,
    },
    /// A config (sweep, panel, measurements) that cannot be run: where
    /// (file:line:column), the key, why.
    #[error("{location}: key '{key}': {message}")]
    Config {
        location: String,
        key: String,
        message: String,
    },
    /// A data file (a sweep's CSV, an image's contours) that is not what it should be.
    #[error("{}: {message}", path.display())]
    BadFile { path: PathBuf, message: String },
    /// A state file or state that is not a valid tissue.
    #[error("invalid state{}: {message}", location.as_ref().map(|p| format!(" in {}", p.display())).unwrap_or_default())]
    InvalidState {
        location: Option<PathBuf>,
        message: String,
    },
    /// A file that cannot be read. The OS error is part of the message and not a
    /// separate error source, so that a chain of causes prints it once.
    #[error("cannot read {}: {cause}", path.display())]
    Read {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// A file or folder that cannot be written.
    #[error("cannot write {}: {cause}", path.display())]
    Write {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// A minimisation stopped before the force criterion was met.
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
    /// A fixed lumen area that the multiplier's updates did not reach.
    #[error(
        "the lumen area stayed at {area:.12e}, not {target:.12e}, after {updates} updates of its multiplier (pressure {pressure:.6e})"
    )]
    LumenAreaUnresolved {
        target: f64,
        area: f64,
        updates: usize,
        pressure: f64,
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
    SoftModeUnresolved {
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
        "continuation in strain stopped at strain {strain:.6}{}: {cause}{}",
        after.map(|a| format!(" (the last step's minimum was at {a:.6})")).unwrap_or_default(),
        direct.as_ref().map(|d| format!("; straight from the start, before the continuation: {d}")).unwrap_or_default()
    )]
    ContinuationStopped {
        strain: f64,
        after: Option<f64>,
        cause: Box<Error>,
        /// Why the relaxation straight from the start failed, where it was tried.
        direct: Option<String>,
    },
    /// A relaxation whose edges kept collapsing and reopening.
    #[error("edges kept collapsing and reopening ({collapsed} collapsed, {reopened} reopened)")]
    CollapseCycle { collapsed: usize, reopened: usize },
    /// A relaxation ended in a state that is not a valid tissue (contact, inversion).
    #[error("{method} ended in an invalid shape: {problem}")]
    InvalidGeometry {
        method: &'static str,
        problem: String,
    },
    /// The energy or force became NaN or infinite.
    #[error("{what} is not finite ({context})")]
    NonFinite { what: &'static str, context: String },
    /// A search for a root, a bracket or a minimum that found none.
    #[error("no root found: {0}")]
    NoRoot(String),
    /// No circle of a ring's cells is a minimum among circles: the ring's
    /// reference state does not exist at these parameters.
    #[error("no circular ring: {0}")]
    NoCircle(String),
    /// The flat state has no instability where one was sought.
    #[error("no threshold: {0}")]
    NoThreshold(String),
    /// A critical strain double precision cannot resolve (a result would be noise).
    #[error(
        "the Bloch threshold of {what} is not resolved in double precision: eps_c = {eps_c:.4e} \
         +- {spread:.1e} (the soft eigenvalue, ~q^4, is below the round-off of the stiff ones); \
         the continuum theory (`epiflex theory`) holds there"
    )]
    ThresholdUnresolved {
        what: String,
        eps_c: f64,
        spread: f64,
    },
    /// A ring's threshold double precision cannot resolve.
    #[error(
        "the ring's threshold in {control} is not resolved in double precision: {critical:.4e} \
         +- {spread:.1e} (the soft eigenvalue of mode {mode}, ~ D / R^4, is below the round-off \
         of the stiff ones); the thin-ring limits of docs/model.md, \"Stability of the circle\", hold there"
    )]
    RingThresholdUnresolved {
        control: &'static str,
        critical: f64,
        spread: f64,
        mode: usize,
    },
    /// A linear system that could not be solved (a singular matrix, a
    /// factorisation that failed).
    #[error("singular: {0}")]
    Singular(String),
    /// The branch's first point, on the weakly nonlinear state, not found.
    #[error("the branch's first point at strain {strain:.6e}: {reason}")]
    BranchStart { strain: f64, reason: String },
    /// An inference that found no estimate: the fit did not converge, or the
    /// model cannot produce the data within the bounds.
    #[error("infer: {0}")]
    Fit(String),
    /// An inference whose measurements no point within the bounds can produce
    /// (the model has no value of them anywhere it was asked).
    #[error("infer: the measurements are out of the model's reach: {0}")]
    OutOfReach(String),
    /// A question without an answer at these parameters (no wavelength to
    /// measure on a flat surface, no optimum in the buckling regime, a degenerate
    /// bifurcation).
    #[error("{0}")]
    NotApplicable(String),
    /// The worker threads could not be started.
    #[error("cannot start the worker threads: {0}")]
    ThreadPool(String),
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
                | Error::Read { .. }
        )
    }

    /// True for a relaxation that ended without a certified minimum (not
    /// converged, not certified, a soft mode unresolved, self-contact on the
    /// way, a continuation stopped by one of these): the model's answer at
    /// that point, not a fault of the input or of the program.
    ///
    /// ```
    /// let e = epiflex::Error::Singular("x".into());
    /// assert!(!e.is_not_certified());
    /// ```
    pub fn is_not_certified(&self) -> bool {
        matches!(
            self,
            Error::NotConverged { .. }
                | Error::NotCertified { .. }
                | Error::SoftModeUnresolved { .. }
                | Error::InvalidGeometry { .. }
                | Error::ContinuationStopped { .. }
        )
    }

    pub(crate) fn state(message: impl Into<String>) -> Self {
        Error::InvalidState {
            location: None,
            message: message.into(),
        }
    }

    /// A file that cannot be read.
    pub(crate) fn read(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Error::Read {
            path: path.into(),
            cause,
        }
    }

    /// A file that cannot be written.
    pub(crate) fn write(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Error::Write {
            path: path.into(),
            cause,
        }
    }
}

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;
