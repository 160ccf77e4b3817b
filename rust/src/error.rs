//! The one error type of the core.
//!
//! Every fallible entry point returns [`Result`]. Messages follow one shape, "`name`: expected
//! `expected`, got `got`", so a user reading a traceback sees which argument was wrong, what was
//! wanted and what came. The Python bindings map each variant to one exception class
//! (`rust/src/py/errors.rs`); nothing in the core panics on user input.

use std::fmt;

/// Errors of the coopdmp core.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// An argument has the wrong shape, a non-finite value or a value out of range.
    InvalidArgument {
        /// The argument's name as the user sees it (`"goal"`, `"dt"`, `"edges[3]"`).
        name: String,
        /// What was expected, in words (`"shape (3,)"`, `"a finite value > 0"`).
        expected: String,
        /// What came (`"(2,)"`, `"nan"`).
        got: String,
    },
    /// A formation graph that is not (infinitesimally) rigid where rigidity was required.
    NotRigid {
        /// Why the graph fails, e.g. the rank found and the rank needed.
        detail: String,
    },
    /// A state became non-finite or left its stated bound during integration.
    Divergence {
        /// The step (0-based) at which it happened.
        step: usize,
        /// The agent (0-based), or 0 for a single DMP.
        agent: usize,
        /// The offending quantity (`"x[1]"`, `"beam force"`).
        what: String,
        /// Its value.
        value: f64,
    },
    /// A configuration or saved model that is malformed or of another version.
    Config {
        /// The field (JSON path) that is wrong.
        field: String,
        /// What was expected.
        expected: String,
        /// What came.
        got: String,
    },
    /// A bug inside coopdmp, caught where it happened instead of unwinding further: a panic in
    /// one item of [`crate::batch::rollout_many`] is reported as that item's failure. Never
    /// caused by user input; please report it.
    Internal {
        /// What happened (the panic message).
        detail: String,
    },
    /// Work stopped before its end because its caller asked it to (the stop flag of
    /// [`crate::batch::rollout_each_controlled`], set by the bindings on Ctrl-C).
    Interrupted {
        /// Steps done before the stop.
        steps_done: usize,
    },
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::InvalidArgument`].
    pub fn invalid(
        name: impl Into<String>,
        expected: impl Into<String>,
        got: impl ToString,
    ) -> Self {
        Error::InvalidArgument {
            name: name.into(),
            expected: expected.into(),
            got: got.to_string(),
        }
    }

    /// Shorthand for [`Error::Config`].
    pub fn config(
        field: impl Into<String>,
        expected: impl Into<String>,
        got: impl ToString,
    ) -> Self {
        Error::Config {
            field: field.into(),
            expected: expected.into(),
            got: got.to_string(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidArgument {
                name,
                expected,
                got,
            } => write!(f, "{name}: expected {expected}, got {got}"),
            Error::NotRigid { detail } => write!(f, "formation graph is not rigid: {detail}"),
            Error::Divergence {
                step,
                agent,
                what,
                value,
            } => write!(
                f,
                "diverged at step {step}: agent {agent}, {what} = {}",
                Readable(*value)
            ),
            Error::Config {
                field,
                expected,
                got,
            } => write!(f, "{field}: expected {expected}, got {got}"),
            Error::Internal { detail } => write!(
                f,
                "internal error (a bug in coopdmp, please report it): {detail}"
            ),
            Error::Interrupted { steps_done } => {
                write!(
                    f,
                    "interrupted after {steps_done} steps (a stop was requested)"
                )
            }
        }
    }
}

impl std::error::Error for Error {}

/// The argument checks at their first path, `crate::error::check`; they live in [`crate::check`]
/// (with the state bound they check against), which depends on this module, not the reverse.
pub(crate) use crate::check;

/// A value as a message shows it: plain decimals for everyday magnitudes, scientific notation
/// for huge or tiny ones (a diverged state of 4e12 m, not thirteen digits of it).
pub(crate) struct Readable(pub(crate) f64);

impl std::fmt::Display for Readable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v.is_finite() && v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

#[cfg(test)]
mod readable_tests {
    use super::Readable;

    #[test]
    fn huge_and_tiny_values_are_shown_in_scientific_notation() {
        assert_eq!(Readable(4e12).to_string(), "4e12");
        assert_eq!(Readable(-2.5e-7).to_string(), "-2.5e-7");
        assert_eq!(Readable(0.5).to_string(), "0.5");
        assert_eq!(Readable(0.0).to_string(), "0");
        assert_eq!(Readable(f64::NAN).to_string(), "NaN");
        assert_eq!(Readable(f64::NEG_INFINITY).to_string(), "-inf");
    }
}
