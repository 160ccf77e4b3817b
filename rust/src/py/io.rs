//! `to_json` and `from_json`: conversion around [`crate::io`], no parsing here. The same text is
//! what `pickle` and `copy` carry (`coopdmp.io` registers the reducers).

use super::agent::{AnyAgent, LocalAgent};
use super::conv::{borrow, type_name};
use super::dmp::{rollout_to_py, DiscreteDMP, PeriodicDMP, Rollout};
use super::errors::invalid;
use super::formation::PyFormation;
use super::lwpr::PyLwpr;
use super::orientation::{PeriodicQuaternionDMP, PoseDMP, QuaternionDMP};
use super::pose_team::PyPoseTeam;
use super::team::{rollout_to_py as team_rollout_to_py, AnyTeam, CooperativeTeam, TeamRollout};
use crate::agent::LocalAgent as CoreAgent;
use crate::dmp::lwpr::Lwpr;
use crate::dmp::{DiscreteDmp, DiscreteShape, PeriodicDmp, PeriodicShape, Rollout as CoreRollout};
use crate::formation::Formation;
use crate::io;
use crate::team::{Team, TeamRollout as CoreTeamRollout};
use pyo3::prelude::*;
use pyo3::types::PyString;

/// The classes `to_json` takes, as its error message lists them.
const SAVEABLE: &str = "a DiscreteDMP, PeriodicDMP, QuaternionDMP, PeriodicQuaternionDMP, \
    PoseDMP, Lwpr, Formation, CooperativeTeam, PoseTeam, LocalAgent, Rollout or TeamRollout";

/// A record array read back from a result object's attribute, with its shape checked.
fn record_array(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let (v, got) = super::conv::array(&obj.getattr(name)?, name)?;
    if got != shape {
        return Err(invalid(
            name,
            format!("shape {shape:?}"),
            format!("{got:?}"),
        ));
    }
    Ok(v)
}

fn rollout_of(obj: &Bound<'_, PyAny>) -> PyResult<CoreRollout> {
    let (t, shape) = super::conv::array(&obj.getattr("t")?, "t")?;
    let x = obj.getattr("x")?;
    let (_, xs) = super::conv::array(&x, "x")?;
    let n = xs.get(1).copied().unwrap_or(0);
    let dims = [shape[0], n];
    Ok(CoreRollout {
        n_dims: n,
        x: record_array(obj, "x", &dims)?,
        v: record_array(obj, "v", &dims)?,
        a: record_array(obj, "a", &dims)?,
        phase: record_array(obj, "phase", &dims)?,
        t,
    })
}

fn team_rollout_of(obj: &Bound<'_, PyAny>) -> PyResult<CoreTeamRollout> {
    let (t, shape) = super::conv::array(&obj.getattr("t")?, "t")?;
    let (_, xs) = super::conv::array(&obj.getattr("x")?, "x")?;
    let (na, n) = (
        xs.get(1).copied().unwrap_or(0),
        xs.get(2).copied().unwrap_or(0),
    );
    let dims = [shape[0], na, n];
    Ok(CoreTeamRollout {
        n_agents: na,
        n_dims: n,
        x: record_array(obj, "x", &dims)?,
        v: record_array(obj, "v", &dims)?,
        a: record_array(obj, "a", &dims)?,
        phase: record_array(obj, "phase", &dims)?,
        coupling: record_array(obj, "coupling", &dims)?,
        formation_error: record_array(obj, "formation_error", &[shape[0]])?,
        t,
    })
}

/// The versioned JSON text of a :class:`DiscreteDMP`, :class:`PeriodicDMP`,
/// :class:`QuaternionDMP`, :class:`PeriodicQuaternionDMP`, :class:`PoseDMP`, :class:`Lwpr`,
/// :class:`Formation`, :class:`CooperativeTeam`, :class:`LocalAgent`, :class:`Rollout` or
/// :class:`TeamRollout`: the object's live state (a team's per-DoF gains, goals, phases, the
/// cooperation switch and its state included), so that the loaded object does what this one
/// would do next, bit for bit.
///
/// Parameters
/// ----------
/// obj : DiscreteDMP, PeriodicDMP, QuaternionDMP, PeriodicQuaternionDMP, PoseDMP, Lwpr, Formation, CooperativeTeam, PoseTeam, LocalAgent, Rollout or TeamRollout
///     The object, as it stands now.
///
/// Returns
/// -------
/// str
///     The JSON document (a ``kind``, a schema ``version``, the state and a ``checksum``).
///
/// Raises
/// ------
/// InvalidArgumentError
///     ``obj`` is none of these classes.
/// RuntimeError
///     ``obj`` is in use by another thread.
#[pyfunction]
fn to_json(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(d) = obj.cast::<DiscreteDMP>() {
        let d = borrow(d, "obj")?;
        return Ok(io::to_json(&d.inner));
    }
    if let Ok(d) = obj.cast::<PeriodicDMP>() {
        let d = borrow(d, "obj")?;
        return Ok(io::to_json(&d.inner));
    }
    if let Ok(d) = obj.cast::<QuaternionDMP>() {
        let d = borrow(d, "obj")?;
        return Ok(io::to_json(&d.inner));
    }
    if let Ok(d) = obj.cast::<PeriodicQuaternionDMP>() {
        let d = borrow(d, "obj")?;
        return Ok(io::to_json(&d.inner));
    }
    if let Ok(d) = obj.cast::<PoseDMP>() {
        let d = borrow(d, "obj")?;
        return Ok(io::to_json(&d.inner));
    }
    if let Ok(f) = obj.cast::<PyFormation>() {
        return Ok(io::to_json(&f.get().inner));
    }
    if let Ok(m) = obj.cast::<PyLwpr>() {
        let m = borrow(m, "obj")?;
        return Ok(io::to_json(&m.inner));
    }
    if let Ok(t) = obj.cast::<CooperativeTeam>() {
        let t = borrow(t, "obj")?;
        return Ok(match &t.inner {
            AnyTeam::Discrete(t) => io::to_json(t),
            AnyTeam::Periodic(t) => io::to_json(t),
        });
    }
    if let Ok(t) = obj.cast::<PyPoseTeam>() {
        let t = borrow(t, "obj")?;
        return Ok(io::to_json(&t.inner));
    }
    if let Ok(a) = obj.cast::<LocalAgent>() {
        let a = borrow(a, "obj")?;
        return Ok(match &a.inner {
            AnyAgent::Discrete(a) => io::to_json(a),
            AnyAgent::Periodic(a) => io::to_json(a),
        });
    }
    if obj.cast::<Rollout>().is_ok() {
        return Ok(io::to_json(&rollout_of(obj)?));
    }
    if obj.cast::<TeamRollout>().is_ok() {
        return Ok(io::to_json(&team_rollout_of(obj)?));
    }
    Err(invalid("obj", SAVEABLE, type_name(obj)))
}

/// The object saved in a JSON text by :func:`to_json` (this version's or version 1's); its
/// ``kind`` picks the class.
///
/// Parameters
/// ----------
/// text : str
///     The JSON document.
/// max_bytes : int, optional
///     The longest text read (bytes of its UTF-8 form), default ``MAX_DOCUMENT_BYTES`` (64 MiB):
///     a longer one is a ConfigError before anything is parsed.
///
/// Returns
/// -------
/// DiscreteDMP, PeriodicDMP, QuaternionDMP, PeriodicQuaternionDMP, PoseDMP, Lwpr, Formation, CooperativeTeam, PoseTeam, LocalAgent, Rollout or TeamRollout
///     A new object in the saved state.
///
/// Raises
/// ------
/// ConfigError
///     An unknown version, a malformed, truncated or edited text (naming the JSON path of the
///     field; every value is checked as the setter that would set it checks it), or a text
///     longer than ``max_bytes``.
/// InvalidArgumentError
///     ``text`` is not a str, or ``max_bytes`` is not a count.
#[pyfunction]
#[pyo3(signature = (text, *, max_bytes=None))]
fn from_json(
    py: Python<'_>,
    text: &Bound<'_, PyAny>,
    max_bytes: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let limit = super::conv::opt_count(max_bytes, "max_bytes", "number of bytes")?
        .unwrap_or(io::MAX_DOCUMENT_BYTES);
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
    let kind = io::kind_of_limited(text, limit)?;
    Ok(match kind.as_str() {
        "discrete_dmp" => {
            let d: DiscreteDmp = io::from_json_limited(text, limit)?;
            Py::new(py, DiscreteDMP::wrap(d))?.into_any()
        }
        "periodic_dmp" => {
            let d: PeriodicDmp = io::from_json_limited(text, limit)?;
            Py::new(py, PeriodicDMP::wrap(d))?.into_any()
        }
        "quaternion_dmp" => {
            let d: crate::orientation::QuaternionDmp = io::from_json_limited(text, limit)?;
            Py::new(py, QuaternionDMP::wrap(d))?.into_any()
        }
        "periodic_quaternion_dmp" => {
            let d: crate::orientation::PeriodicQuaternionDmp = io::from_json_limited(text, limit)?;
            Py::new(py, PeriodicQuaternionDMP::wrap(d))?.into_any()
        }
        "pose_dmp" => {
            let d: crate::orientation::PoseDmp = io::from_json_limited(text, limit)?;
            Py::new(py, PoseDMP::wrap(d))?.into_any()
        }
        "lwpr" => {
            let m: Lwpr = io::from_json_limited(text, limit)?;
            Py::new(py, PyLwpr { inner: m })?.into_any()
        }
        "formation" => {
            let f: Formation = io::from_json_limited(text, limit)?;
            Py::new(py, PyFormation { inner: f })?.into_any()
        }
        "discrete_team" => {
            let t: Team<DiscreteShape> = io::from_json_limited(text, limit)?;
            Py::new(py, CooperativeTeam::from_team(AnyTeam::Discrete(t)))?.into_any()
        }
        "periodic_team" => {
            let t: Team<PeriodicShape> = io::from_json_limited(text, limit)?;
            Py::new(py, CooperativeTeam::from_team(AnyTeam::Periodic(t)))?.into_any()
        }
        "pose_team" => {
            let t: crate::pose_team::PoseTeam = io::from_json_limited(text, limit)?;
            Py::new(py, PyPoseTeam { inner: t })?.into_any()
        }
        "discrete_agent" => {
            let a: CoreAgent<DiscreteShape> = io::from_json_limited(text, limit)?;
            Py::new(
                py,
                LocalAgent {
                    inner: AnyAgent::Discrete(a),
                },
            )?
            .into_any()
        }
        "periodic_agent" => {
            let a: CoreAgent<PeriodicShape> = io::from_json_limited(text, limit)?;
            Py::new(
                py,
                LocalAgent {
                    inner: AnyAgent::Periodic(a),
                },
            )?
            .into_any()
        }
        "rollout" => {
            let r: CoreRollout = io::from_json_limited(text, limit)?;
            Py::new(py, rollout_to_py(py, r)?)?.into_any()
        }
        "team_rollout" => {
            let r: CoreTeamRollout = io::from_json_limited(text, limit)?;
            Py::new(py, team_rollout_to_py(py, r)?)?.into_any()
        }
        other => {
            return Err(crate::Error::config(
                "kind",
                "one of 'discrete_dmp', 'periodic_dmp', 'quaternion_dmp', 'periodic_quaternion_dmp', 'pose_dmp', 'lwpr', 'formation', 'discrete_team', \
             'periodic_team', 'pose_team', 'discrete_agent', 'periodic_agent', 'rollout', 'team_rollout'",
                format!("'{other}'"),
            )
            .into())
        }
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(to_json, m)?)?;
    m.add_function(wrap_pyfunction!(from_json, m)?)?;
    m.add("SCHEMA_VERSION", io::VERSION)?;
    Ok(())
}
