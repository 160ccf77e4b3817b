//! One exception hierarchy and one mapping from the core's [`Error`].
//!
//! ```text
//! ValueError
//! └── CoopDmpError                 every coopdmp error
//!     ├── InvalidArgumentError     a bad argument: shape, value, range
//!     │   └── NotFittedError       a DMP that learned nothing where a fitted one is needed
//!     ├── RigidityError            a formation graph that is not rigid where required
//!     ├── DivergenceError          a state became non-finite or left its bound
//!     └── ConfigError              a malformed configuration or saved model
//! RuntimeError                     an internal error (a bug caught in one item of rollout_many)
//!
//! UserWarning
//! └── CoopDmpWarning               every coopdmp warning
//!     └── FormationWarning         goals that break the formation's distances, agents that
//!                                  coincide (no coupling direction), a graph that is not rigid
//! ```

use crate::error::Error;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;

create_exception!(
    _core,
    CoopDmpError,
    PyValueError,
    "Root of every coopdmp error (a ValueError)."
);
create_exception!(
    _core,
    InvalidArgumentError,
    CoopDmpError,
    "An argument had the wrong shape, a non-finite value or a value out of range."
);
create_exception!(
    _core,
    RigidityError,
    CoopDmpError,
    "A formation graph is not rigid where rigidity was required."
);
create_exception!(
    _core,
    DivergenceError,
    CoopDmpError,
    "A state became non-finite or left its stated bound; attributes step, agent, what, value."
);
create_exception!(
    _core,
    ConfigError,
    CoopDmpError,
    "A configuration file or saved model is malformed or of another version."
);

create_exception!(
    _core,
    NotFittedError,
    InvalidArgumentError,
    "A DMP that has learned nothing (no fit, no weights; a discrete one with its goal at its \
     start) was given where a fitted one is needed."
);
create_exception!(
    _core,
    CoopDmpWarning,
    PyUserWarning,
    "Root of every coopdmp warning (a UserWarning)."
);
create_exception!(
    _core,
    FormationWarning,
    CoopDmpWarning,
    "Goals that do not hold the formation's distances, neighbours at the same position (their \
     coupling has no direction), or a formation graph that is not rigid."
);

/// Issues a :class:`FormationWarning` with `msg`, attributed to the caller's line.
pub fn warn_formation(py: Python<'_>, msg: &str) -> PyResult<()> {
    PyErr::warn(
        py,
        &py.get_type::<FormationWarning>(),
        &std::ffi::CString::new(msg)?,
        1,
    )
}

impl From<Error> for PyErr {
    fn from(err: Error) -> PyErr {
        let msg = err.to_string();
        to_pyerr(err, msg)
    }
}

/// The error of item `index` of a batch: the same class and attributes as the item's own
/// rollout would raise, the message prefixed with ``items[index]:`` and an ``index`` attribute.
pub fn item_error(err: Error, index: usize) -> PyErr {
    let msg = format!("items[{index}]: {err}");
    let e = to_pyerr(err, msg);
    // Setting an attribute on a fresh exception instance cannot fail; if it did, the message
    // still names the item.
    Python::attach(|py| {
        let _ = e.value(py).setattr("index", index);
    });
    e
}

fn to_pyerr(err: Error, msg: String) -> PyErr {
    match err {
        Error::InvalidArgument { .. } => InvalidArgumentError::new_err(msg),
        Error::NotRigid { .. } => RigidityError::new_err(msg),
        Error::Config { .. } => ConfigError::new_err(msg),
        // A bug, not a bad value: outside the ValueError hierarchy on purpose.
        Error::Internal { .. } => PyRuntimeError::new_err(msg),
        // Only seen where the signal's own exception (KeyboardInterrupt) is not raised instead.
        Error::Interrupted { .. } => PyRuntimeError::new_err(msg),
        Error::Divergence {
            step,
            agent,
            what,
            value,
        } => Python::attach(|py| {
            let e = DivergenceError::new_err(msg);
            let v = e.value(py);
            // Attributes for programs that react to the failure; setting them cannot fail on
            // a fresh exception instance, and if it did the message still carries them.
            let _ = v.setattr("step", step);
            let _ = v.setattr("agent", agent);
            let _ = v.setattr("what", what);
            let _ = v.setattr("value", value);
            e
        }),
    }
}

/// An invalid-argument error built at the boundary ("name: expected X, got Y").
pub fn invalid(name: &str, expected: impl std::fmt::Display, got: impl std::fmt::Display) -> PyErr {
    InvalidArgumentError::new_err(format!("{name}: expected {expected}, got {got}"))
}

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("CoopDmpError", py.get_type::<CoopDmpError>())?;
    m.add(
        "InvalidArgumentError",
        py.get_type::<InvalidArgumentError>(),
    )?;
    m.add("RigidityError", py.get_type::<RigidityError>())?;
    m.add("DivergenceError", py.get_type::<DivergenceError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("NotFittedError", py.get_type::<NotFittedError>())?;
    m.add("CoopDmpWarning", py.get_type::<CoopDmpWarning>())?;
    m.add("FormationWarning", py.get_type::<FormationWarning>())?;
    Ok(())
}
