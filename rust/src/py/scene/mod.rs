//! The physics scene and the closed loop from Python: conversion around [`crate::scene`], no
//! math. One concept per file:
//!
//! - `grips.rs`: an end-effector index, `(2, 3)` and `(2, n)` arrays of grip positions;
//! - `kwargs.rs`: the scene keywords shared by `BeamScene` and `run_experiment`, listed once;
//! - `timeline.rs`: `Timeline`;
//! - `records.rs`: `SceneRecords`;
//! - `beam_scene.rs`: `BeamScene`;
//! - `experiment.rs`: `run_experiment`, a call of [`crate::scene::run_experiment_with`];
//! - `arm_bases.rs`: `arm_bases_beside`;
//! - `urdf.rs`: `read_urdf`.
//!
//! Positions, velocities and forces of the two end-effectors cross the boundary as `(2, 3)`
//! arrays (one row per end-effector, world x, y, z); records as `(T,)`, `(T, 2)` and `(T, 2, 3)`
//! arrays.

mod arm_bases;
mod beam_scene;
mod experiment;
mod grips;
mod kwargs;
mod records;
mod timeline;
mod urdf;

use pyo3::prelude::*;

/// Most steps one call may record: a row holds 46 float64 values, so 1e7 rows are 3.7 GB.
const MAX_STEPS: usize = 10_000_000;

/// Adds `Timeline`, `BeamScene`, `SceneRecords`, `run_experiment`, `arm_bases_beside` and
/// `read_urdf` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<timeline::PyTimeline>()?;
    m.add_class::<beam_scene::BeamScene>()?;
    m.add_class::<records::SceneRecords>()?;
    m.add_function(wrap_pyfunction!(experiment::run_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(arm_bases::arm_bases_beside, m)?)?;
    m.add_function(wrap_pyfunction!(urdf::read_urdf, m)?)?;
    Ok(())
}
