//! One closed-loop run from start to end: build the scene, couple the planner, step for a
//! duration, and hand back everything recorded, complete or up to the step that failed.
//!
//! This is the only driver of the loop of [`Experiment`]: the Rust tests run it, and the Python
//! `run_experiment` converts its arguments, calls [`run_experiment_with`] and converts what comes
//! back (records, planner trace, the planner's final state, or the error with the rows recorded
//! before it).

use std::fmt;

use super::config::SceneConfig;
use super::experiment::{DesiredSource, Experiment};
use super::record::Records;
use super::stepping::Scene;
use super::timeline::Timeline;
use super::trace::PlannerTrace;
use crate::error::{check, Error, Result};
use crate::team::CouplingSource;

/// How a closed-loop run goes (the arguments of [`run_experiment_with`] besides the scene and
/// the planner).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExperimentOptions {
    /// Seconds to run (s, finite, >= 0): `round(duration / dt)` steps.
    pub duration: f64,
    /// Where the planner's coupling term comes from ([`Experiment::set_coupling`]); default
    /// [`CouplingSource::Measured`].
    pub coupling: CouplingSource,
    /// Seconds over which a cooperation switch of the timeline reaches the planner (s, >= 0;
    /// [`Experiment::set_cooperation_ramp`]); default 0, at once, as in the paper's Fig. 5.
    pub ramp: f64,
    /// Whether to record the planner's phases and coupling terms ([`PlannerTrace`]); default
    /// false. The planner must expose them ([`DesiredSource::phases`]), as the team does.
    pub trace: bool,
}

impl ExperimentOptions {
    /// `duration` seconds with the defaults: measured coupling, no ramp, no trace.
    pub fn for_duration(duration: f64) -> Self {
        Self {
            duration,
            coupling: CouplingSource::Measured,
            ramp: 0.0,
            trace: false,
        }
    }
}

/// What a run leaves behind: complete ([`run_experiment_with`]'s `Ok`) or up to the step that
/// failed ([`ExperimentError::run`]).
#[derive(Clone)]
pub struct ExperimentRun<S> {
    /// One row per step the scene took.
    pub records: Records,
    /// The planner's phases and coupling, one row per step, when [`ExperimentOptions::trace`]
    /// asked for them. After a failed step of the planner it has the same rows as `records`;
    /// after a step the scene refused, too (neither recorded it).
    pub trace: Option<PlannerTrace>,
    /// The planner as the run left it.
    pub source: S,
}

/// A run that failed: the error and, when the loop had started, what it recorded before.
#[derive(Clone)]
pub struct ExperimentError<S> {
    /// What went wrong.
    pub error: Error,
    /// The run up to the error (boxed: records and planner are large, the error path is rare);
    /// `None` when nothing ran (the configuration, the timeline, the planner or the options were
    /// refused before the first step).
    pub run: Option<Box<ExperimentRun<S>>>,
}

// By hand, so that a planner need not be `Debug` for `unwrap` and `?` to work: the planner is
// left out, the records are summed up by their length.
impl<S> fmt::Debug for ExperimentRun<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ExperimentRun")
            .field("records", &format_args!("{} rows", self.records.len()))
            .field("trace", &self.trace.as_ref().map(PlannerTrace::len))
            .finish_non_exhaustive()
    }
}

impl<S> fmt::Debug for ExperimentError<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ExperimentError")
            .field("error", &self.error)
            .field("run", &self.run)
            .finish()
    }
}

impl<S> fmt::Display for ExperimentError<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.error.fmt(f)
    }
}

impl<S> std::error::Error for ExperimentError<S> {}

/// The error alone, for callers that do not want the partial run (`?` into [`crate::Result`]).
impl<S> From<ExperimentError<S>> for Error {
    fn from(err: ExperimentError<S>) -> Error {
        err.error
    }
}

/// Builds the scene of `config` and `timeline`, couples `source` as the options say and runs
/// the closed loop for `options.duration` seconds (`round(duration / dt)` steps). Returns the
/// records, the planner's trace (if asked for) and the planner; on an error the same, up to the
/// step that failed (a divergence of the planner, a desired state the scene refuses), or no run
/// at all if it was refused before the first step.
///
/// `config.capacity` is set to the number of steps: the records neither grow while the loop runs
/// nor hold room for rows that never come.
pub fn run_experiment_with<S: DesiredSource>(
    mut config: SceneConfig,
    timeline: Timeline,
    source: S,
    options: &ExperimentOptions,
) -> std::result::Result<ExperimentRun<S>, ExperimentError<S>> {
    let refused = |error: Error| ExperimentError { error, run: None };
    let steps = steps(&config, options.duration).map_err(refused)?;
    config.capacity = steps;
    let mut experiment = Scene::new(config, timeline)
        .and_then(|scene| Experiment::new(scene, source))
        .map_err(refused)?;
    experiment.set_coupling(options.coupling);
    experiment
        .set_cooperation_ramp(options.ramp)
        .map_err(refused)?;
    if options.trace {
        experiment.trace_planner(steps).map_err(refused)?;
    }
    let result = experiment.run(steps);
    let (scene, source, trace) = experiment.into_parts_traced();
    let run = ExperimentRun {
        records: scene.into_records(),
        trace,
        source,
    };
    match result {
        Ok(()) => Ok(run),
        Err(error) => Err(ExperimentError {
            error,
            run: Some(Box::new(run)),
        }),
    }
}

/// The steps of `duration` seconds of `config.dt`.
fn steps(config: &SceneConfig, duration: f64) -> Result<usize> {
    check::non_negative("duration", duration)?;
    check::positive("dt", config.dt)?;
    Ok((duration / config.dt).round() as usize)
}

/// [`run_experiment_with`] with the default options (no ramp, no trace) but the `coupling`:
/// the records and the planner, or the error alone.
pub fn run_experiment<S: DesiredSource>(
    config: SceneConfig,
    timeline: Timeline,
    source: S,
    coupling: CouplingSource,
    duration: f64,
) -> Result<(Records, S)> {
    let options = ExperimentOptions {
        coupling,
        ..ExperimentOptions::for_duration(duration)
    };
    let run = run_experiment_with(config, timeline, source, &options)?;
    Ok((run.records, run.source))
}
