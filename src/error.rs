//! The crate's single error type.
//!
//! Every fallible public function returns [`Result<T>`]. Variants name what is wrong and carry the
//! offending value, so that a message such as
//! `invalid parameter d0 = -1: must be > 0` can be shown to a user as it is.

use std::path::PathBuf;

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in ldpm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is outside its admissible range (rejected at construction).
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name, as in the docs and in parameter files.
        name: String,
        /// The offending value, formatted.
        value: String,
        /// Why it is rejected (the admissible range).
        reason: String,
    },
    /// Input geometry cannot be used (open mesh, duplicated points, degenerate shape, ...).
    #[error("invalid geometry: {0}")]
    Geometry(String),
    /// Particle placement ran out of attempts.
    #[error(
        "placement failed: placed {placed} of {requested} particles \
         (aggregate volume fraction {placed_fraction:.4} of the specimen, target {target_fraction:.4}) \
         after {attempts} attempts for particle {failed_index} (d = {failed_diameter} mm); \
         a smaller da or gap may fit, or accept the deficit with skip_on_failure \
         (`ldpm generate --skip-unplaced`, case files: [mix] skip_unplaced = true)"
    )]
    Placement {
        /// Particles placed before the failure.
        placed: usize,
        /// Particles requested.
        requested: usize,
        /// Placed aggregate volume / specimen volume.
        placed_fraction: f64,
        /// Target aggregate volume / specimen volume.
        target_fraction: f64,
        /// Attempts spent on the particle that failed.
        attempts: usize,
        /// Index (in the size-sorted list) of the particle that failed.
        failed_index: usize,
        /// Its diameter, mm.
        failed_diameter: f64,
    },
    /// A file could not be parsed: names the file and the (1-based) line.
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        /// File being read.
        path: PathBuf,
        /// 1-based line number (0 when not applicable).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// I/O failure, with the path involved.
    #[error("{}: {source}", path.display())]
    Io {
        /// File or directory involved.
        path: PathBuf,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A solver met a non-finite value or an instability.
    #[error(
        "solver diverged at step {step} (t = {time:e} s){}: {message}",
        where_note(*.facet, *.node)
    )]
    Diverged {
        /// Step index.
        step: usize,
        /// Time, s.
        time: f64,
        /// Facet where it was detected (a non-finite strain or traction), if a facet.
        facet: Option<usize>,
        /// Node where it was detected (a non-finite velocity, a node moved too far, the most
        /// negative kinetic energy), if a node.
        node: Option<usize>,
        /// Description.
        message: String,
    },
    /// A Newton step did not converge after all allowed cuts.
    #[error("no convergence at step {step}: {message}; residual history {residuals:?}")]
    NoConvergence {
        /// Load step.
        step: usize,
        /// Description.
        message: String,
        /// Residual norms of the last attempt.
        residuals: Vec<f64>,
    },
    /// An input's length does not match what it describes (one entry per node, per facet, per
    /// free DOF, ...).
    #[error("{what} has {got} entries, expected {expected}")]
    SizeMismatch {
        /// The input, as the API names it (e.g. `"internal_forces: q"`).
        what: String,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// The tangent (stiffness) matrix of a linear solve is singular or, for a Cholesky
    /// factorisation, not positive definite: usually a rigid-body motion left unconstrained.
    #[error("singular tangent: {0}")]
    SingularTangent(String),
    /// Anything else the user supplied that is inconsistent (case files, options).
    #[error("{0}")]
    Invalid(String),
    /// A run stopped on request (SIGINT, SIGTERM or [`crate::lab::run::RunControl::stop`])
    /// before its end; its files hold it up to there.
    #[error("{0}")]
    Interrupted(String),
}

/// `", facet k"` / `", node n"` of [`Error::Diverged`], or nothing when neither is named.
fn where_note(facet: Option<usize>, node: Option<usize>) -> String {
    let mut s = String::new();
    if let Some(k) = facet {
        s += &format!(", facet {k}");
    }
    if let Some(n) = node {
        s += &format!(", node {n}");
    }
    s
}

impl Error {
    /// Shorthand for [`Error::SizeMismatch`].
    pub fn size(what: &str, expected: usize, got: usize) -> Self {
        Error::SizeMismatch {
            what: what.to_string(),
            expected,
            got,
        }
    }

    /// Shorthand for [`Error::InvalidParameter`].
    pub fn param(name: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        Error::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// Shorthand for [`Error::Parse`].
    pub fn parse(path: impl Into<PathBuf>, line: usize, message: impl Into<String>) -> Self {
        Error::Parse {
            path: path.into(),
            line,
            message: message.into(),
        }
    }
}

/// Checks that `value` is finite and strictly positive, or returns [`Error::InvalidParameter`].
pub fn check_positive(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::param(name, value, "must be finite and > 0"))
    }
}

/// Checks that `value` is finite and ≥ 0, or returns [`Error::InvalidParameter`].
pub fn check_non_negative(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::param(name, value, "must be finite and >= 0"))
    }
}

/// `Ok` when `got == expected`, else [`Error::SizeMismatch`] naming `what`.
pub fn check_len(what: &str, got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::size(what, expected, got))
    }
}

/// Checks that `lo <= value <= hi` (closed range, finite), or returns an error naming the range.
pub fn check_range(name: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(Error::param(
            name,
            value,
            &format!("must be in [{lo}, {hi}]"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_parameter_and_value() {
        let e = check_positive("d0", -1.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid parameter d0 = -1: must be finite and > 0"
        );
        let e = Error::parse("a.dat", 3, "expected 5 columns");
        assert_eq!(e.to_string(), "a.dat:3: expected 5 columns");
        assert!(check_range("alpha", 0.5, 0.0, 1.0).is_ok());
        assert!(check_range("alpha", f64::NAN, 0.0, 1.0).is_err());
        assert!(check_non_negative("beta", 0.0).is_ok());
    }
}
