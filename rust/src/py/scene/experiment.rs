//! `run_experiment`: the closed loop of Fig. 1 with a `CooperativeTeam` as the planner. The
//! arguments are read here; the run is [`crate::scene::run_experiment_with`]'s, with the
//! planner trace on; what comes back is converted.

use nalgebra::Vector3;
use pyo3::prelude::*;

use super::grips::rows;
use super::kwargs::{scene_keywords, BeamArg, SceneKwargs};
use super::records::{records_to_py, SceneRecords};
use super::timeline::timeline_arg;
use super::MAX_STEPS;
use crate::error::check;
use crate::py::conv;
use crate::py::dmp::with_partial_record;
use crate::py::errors::invalid;
use crate::py::team::{with_team, AnyTeam, CooperativeTeam};
use crate::scene::{
    run_experiment_with, CouplingSource, ExperimentError, ExperimentOptions, ExperimentRun,
    PlateConfig, Robot,
};

fn coupling_source(name: &str) -> PyResult<CouplingSource> {
    match name {
        "measured" => Ok(CouplingSource::Measured),
        "planned" => Ok(CouplingSource::Planned),
        other => Err(invalid(
            "coupling",
            "'measured' or 'planned'",
            format!("'{other}'"),
        )),
    }
}

scene_keywords! {
    /// Closes the loop of the paper's Fig. 1 for ``duration`` seconds: the two-agent
    /// :class:`CooperativeTeam` ``team`` plans the desired trajectories, the scene's impedance
    /// controllers track them, and the team's coupling comes from the grip positions measured at
    /// the start of each step (``coupling="measured"``) or from its own plans (``"planned"``). The
    /// timeline's cooperation switches reach the team at once (``ramp=0``) or over ``ramp`` seconds.
    ///
    /// The team's planner axes are the first ``team.n_dims`` world axes; the others stay at the
    /// start position. The loop runs in Rust with the GIL released; afterwards ``team`` holds its
    /// final state (time, positions, phases, cooperation), as if it had been stepped from Python.
    /// On an error ``team`` is left as it was; an error raised while running carries the steps
    /// recorded up to it as its ``record`` attribute (a :class:`SceneRecords`).
    ///
    /// Parameters
    /// ----------
    /// team : CooperativeTeam
    ///     One agent per end-effector (two, or one per grip of ``plate``), 1 to 3 DoFs each.
    /// timeline : Timeline, optional
    ///     Pushes, holds and cooperation switches; default: nothing, cooperation on.
    /// duration : float
    ///     Seconds to run (``round(duration / dt)`` steps).
    /// coupling : {'measured', 'planned'}, default 'measured'
    ///     Where the coupling term of eqs (16)-(17) comes from. 'measured' makes a push or a held arm
    ///     reach the other DMP (Figs. 4, 5); 'planned' keeps disagreeing plans in formation before
    ///     the impedance sees them, which lowers the internal force on a beam (Fig. 6). With a rigid
    ///     beam the measured distance hardly changes, so 'measured' cannot do that.
    /// ramp : float, default 0
    ///     Seconds over which a cooperation switch takes effect.
    /// start : array_like (N, 3), optional
    ///     Initial grip positions (m); default the team's current positions (zero on the axes beyond
    ///     ``team.n_dims``).
    /// beam, plate, gravity, mass, damping, stiffness, dt, solver_iterations, desired_distance, end_effector_radius, robot, arm_tip, arm_bases, arm_posture, arm_armature, grip, rotation
    ///     As for :class:`BeamScene` (``beam`` defaults to True for a team of two).
    ///
    /// Returns
    /// -------
    /// SceneRecords
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     For a team whose agents are not the end-effectors or of other than 1-3 DoFs, or a bad
    ///     scene argument.
    /// DivergenceError
    ///     If the DMPs or the physics produced a non-finite state (a plan that overflows in its
    ///     acceleration first is refused by the scene as an InvalidArgumentError on ``desired``);
    ///     ``err.record`` holds the rows before it.
    #[pyfunction]
    pub(super) fn run_experiment(
        py: Python<'py>,
        team: &Bound<'py, PyAny>,
        timeline: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::real::duration)] duration: f64,
        coupling: &str,
        #[pyo3(from_py_with = crate::py::conv::real::ramp)] ramp: f64,
        start: Option<&Bound<'py, PyAny>>
    ) -> PyResult<SceneRecords>,
    signature(team, timeline=None, *, duration, coupling="measured", ramp=0.0, start=None),
    scene keywords: kw
    {
        let coupling = coupling_source(coupling)?;
        check::non_negative("ramp", ramp)?;
        let team = team
            .cast::<CooperativeTeam>()
            .map_err(|_| invalid("team", "a coopdmp.CooperativeTeam", conv::repr(team)))?;
        let mut team = conv::borrow_mut(team, "team")?;
        let (agents, dims, x) =
            with_team!(&team.inner, t => (t.n_agents(), t.n_dims(), t.positions().to_vec()));
        if !(1..=3).contains(&dims) {
            return Err(invalid(
                "team",
                "a team of 1, 2 or 3 DoFs per agent",
                format!("{dims} DoFs"),
            ));
        }
        let from_team = || -> Vec<Vector3<f64>> {
            (0..agents)
                .map(|k| {
                    let mut p = Vector3::zeros();
                    p.as_mut_slice()[..dims].copy_from_slice(&x[k * dims..(k + 1) * dims]);
                    p
                })
                .collect()
        };
        let start = match start {
            Some(s) => Some(rows(s, "start", Some(agents))?),
            None => Some(from_team()),
        };
        let config = kw.config(py, start, |_: &PlateConfig| from_team())?;
        if config.n_agents() != agents {
            return Err(invalid(
                "team",
                format!("a team of {} agents (one per end-effector)", config.n_agents()),
                format!("{agents} agents"),
            ));
        }
        let dt = config.dt;
        let steps = conv::rollout_steps(None, Some(duration), || duration, dt)?;
        if steps > MAX_STEPS {
            return Err(invalid(
                "duration",
                format!("at most 1e7 steps of dt = {dt} s"),
                duration,
            ));
        }
        let robot = config.robot.clone();
        let timeline = timeline_arg(timeline)?;
        let options = ExperimentOptions {
            duration,
            coupling,
            ramp,
            trace: true,
        };
        with_team!(&mut team.inner, t => {
            let planner = t.clone();
            let outcome = py.detach(|| run_experiment_with(config, timeline, planner, &options));
            outcome_to_py(py, outcome, &robot, |done| *t = done)
        })
    }
}

/// The records and planner trace of a run as [`SceneRecords`]. On success the team takes the
/// planner's final state (`write_back`); an error raised while running carries the rows recorded
/// before it as its ``record``; an error before the first step carries nothing.
fn outcome_to_py<S>(
    py: Python<'_>,
    outcome: Result<ExperimentRun<S>, ExperimentError<S>>,
    robot: &Robot,
    write_back: impl FnOnce(S),
) -> PyResult<SceneRecords> {
    match outcome {
        Ok(ExperimentRun {
            records,
            trace,
            source,
        }) => {
            write_back(source);
            records_to_py(py, &records, robot, trace.as_ref())
        }
        Err(ExperimentError { error, run: None }) => Err(error.into()),
        Err(ExperimentError {
            error,
            run: Some(run),
        }) => with_partial_record(py, Err(error), run, |py, run| {
            records_to_py(py, &run.records, robot, run.trace.as_ref())
        }),
    }
}
