//! Python bindings (feature `python`): conversion and error mapping only, no math.
//!
//! One file per core module; each has a `register` function called below.

mod agent;
mod conv;
mod dmp;
mod errors;
mod formation;
mod io;
mod lwpr;
mod scene;
mod team;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    dmp::register(m)?;
    formation::register(m)?;
    team::register(m)?;
    lwpr::register(m)?;
    io::register(m)?;
    agent::register(m)?;
    scene::register(m)?;
    Ok(())
}
