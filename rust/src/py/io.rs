//! `to_json` and `from_json`: conversion around [`crate::io`], no parsing here.

use super::conv::type_name;
use super::dmp::{DiscreteDMP, PeriodicDMP};
use super::errors::invalid;
use super::formation::PyFormation;
use super::team::{AnyConfig, CooperativeTeam};
use crate::dmp::{DiscreteDmp, DiscreteShape, PeriodicDmp, PeriodicShape};
use crate::formation::Formation;
use crate::io::{self, TeamConfig};
use pyo3::prelude::*;
use pyo3::types::PyString;

/// The versioned JSON text of a :class:`DiscreteDMP`, :class:`PeriodicDMP`, :class:`Formation`
/// or :class:`CooperativeTeam` (its configuration: DMPs, formation, cooperation, execution).
#[pyfunction]
fn to_json(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(d) = obj.cast::<DiscreteDMP>() {
        return Ok(io::to_json(&d.borrow().inner));
    }
    if let Ok(d) = obj.cast::<PeriodicDMP>() {
        return Ok(io::to_json(&d.borrow().inner));
    }
    if let Ok(f) = obj.cast::<PyFormation>() {
        return Ok(io::to_json(&f.get().inner));
    }
    if let Ok(t) = obj.cast::<CooperativeTeam>() {
        return Ok(match &t.borrow().config {
            AnyConfig::Discrete(c) => io::to_json(c),
            AnyConfig::Periodic(c) => io::to_json(c),
        });
    }
    Err(invalid(
        "obj",
        "a DiscreteDMP, PeriodicDMP, Formation or CooperativeTeam",
        type_name(obj),
    ))
}

/// The object saved in a JSON text by :func:`to_json`; its ``kind`` picks the class. Raises
/// ConfigError (naming the JSON path of the field) for another version, a malformed or
/// truncated text.
#[pyfunction]
fn from_json(py: Python<'_>, text: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    let text = text
        .cast::<PyString>()
        .map_err(|_| invalid("text", "a str (the JSON document)", type_name(text)))?;
    // A str with unpaired surrogates has no UTF-8 form: a malformed document, not a
    // UnicodeEncodeError escaping from the argument conversion.
    let text = text.to_cow().map_err(|_| {
        PyErr::from(crate::Error::config(
            "(document)",
            "UTF-8 text",
            "a str with unpaired surrogates",
        ))
    })?;
    let text: &str = &text;
    let kind = io::kind_of(text)?;
    Ok(match kind.as_str() {
        "discrete_dmp" => {
            let d: DiscreteDmp = io::from_json(text)?;
            Py::new(py, DiscreteDMP::wrap(d))?.into_any()
        }
        "periodic_dmp" => {
            let d: PeriodicDmp = io::from_json(text)?;
            Py::new(py, PeriodicDMP::wrap(d))?.into_any()
        }
        "formation" => {
            let f: Formation = io::from_json(text)?;
            Py::new(py, PyFormation { inner: f })?.into_any()
        }
        "discrete_team" => {
            let c: TeamConfig<DiscreteShape> = io::from_json(text)?;
            Py::new(py, CooperativeTeam::from_config(AnyConfig::Discrete(c))?)?.into_any()
        }
        "periodic_team" => {
            let c: TeamConfig<PeriodicShape> = io::from_json(text)?;
            Py::new(py, CooperativeTeam::from_config(AnyConfig::Periodic(c))?)?.into_any()
        }
        other => return Err(crate::Error::config(
            "kind",
            "one of 'discrete_dmp', 'periodic_dmp', 'formation', 'discrete_team', 'periodic_team'",
            format!("'{other}'"),
        )
        .into()),
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(to_json, m)?)?;
    m.add_function(wrap_pyfunction!(from_json, m)?)?;
    Ok(())
}
