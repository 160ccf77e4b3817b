//! Python bindings (feature `python`): conversion and error mapping only, no math.
//!
//! One file per core module; each has a `register` function called below.

mod agent;
mod batch;
mod conv;
mod distributed;
mod dmp;
mod errors;
mod formation;
mod grasp;
mod interrupt;
mod into;
mod io;
mod lwpr;
mod orientation;
mod pose_team;
mod progress;
mod realtime;
mod scene;
mod team;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_STATE", crate::integrate::MAX_STATE)?;
    m.add("MAX_RECORD_VALUES", crate::dmp::MAX_RECORD_VALUES)?;
    m.add("MAX_DOCUMENT_BYTES", crate::io::MAX_DOCUMENT_BYTES)?;
    m.add("TIME_CONSTANT_RANGE", crate::TIME_CONSTANT_RANGE)?;
    m.add("MASS_RANGE", crate::MASS_RANGE)?;
    m.add("GAIN_RANGE", crate::GAIN_RANGE)?;
    errors::register(m)?;
    dmp::register(m)?;
    formation::register(m)?;
    grasp::register(m)?;
    team::register(m)?;
    batch::register(m)?;
    lwpr::register(m)?;
    io::register(m)?;
    agent::register(m)?;
    scene::register(m)?;
    realtime::register(m)?;
    distributed::register(m)?;
    into::register(m)?;
    orientation::register(m)?;
    pose_team::register(m)?;
    Ok(())
}
