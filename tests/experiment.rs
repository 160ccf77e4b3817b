//! The closed loop measured positions -> planner -> impedance -> physics, checked on the paper's
//! Fig. 4 claim: without cooperation a push on one end-effector leaves the other's desired
//! trajectory untouched; with cooperation the other one reacts, and the formation is restored.
//!
//! The planner here is a stand-in for the DMP team with the same interface: each agent is a
//! first-order attractor to its goal plus, when cooperation is on, the distance-keeping term of
//! eq (10) computed from the *measured* positions.

use coopdmp::scene::{
    run_experiment, CouplingSource, DesiredSource, Experiment, Scene, SceneConfig, Timeline,
};
use coopdmp::Result;
use nalgebra::Vector3;

/// Two planar agents: `x_i' = a (g_i - x_i) + kappa c_i(measured)`, with
/// `c_i = (|m_j - m_i| - d) (m_j - m_i) / |m_j - m_i|` (eq 10 for one edge).
struct Followers {
    x: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    goal: [f64; 4],
    distance: f64,
    cooperation: bool,
    switches: Vec<bool>,
}

impl Followers {
    fn new(start: [f64; 4], goal: [f64; 4]) -> Self {
        let distance = ((start[2] - start[0]).powi(2) + (start[3] - start[1]).powi(2)).sqrt();
        Self {
            x: start.to_vec(),
            v: vec![0.0; 4],
            a: vec![0.0; 4],
            goal,
            distance,
            cooperation: false,
            switches: Vec::new(),
        }
    }
}

impl DesiredSource for Followers {
    fn agents(&self) -> usize {
        2
    }
    fn dims(&self) -> usize {
        2
    }
    fn set_cooperation(&mut self, on: bool, _ramp: f64) -> Result<()> {
        self.cooperation = on;
        self.switches.push(on);
        Ok(())
    }
    fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        let m = measured.unwrap_or(&self.x);
        let (dx, dy) = (m[2] - m[0], m[3] - m[1]);
        let r = (dx * dx + dy * dy).sqrt();
        let pull = if self.cooperation {
            10.0 * (r - self.distance) / r
        } else {
            0.0
        };
        let c = [pull * dx, pull * dy, -pull * dx, -pull * dy];
        for i in 0..4 {
            let v = 1.0 * (self.goal[i] - self.x[i]) + c[i];
            self.a[i] = (v - self.v[i]) / dt;
            self.v[i] = v;
            self.x[i] += dt * v;
        }
        Ok(())
    }
    fn positions(&self) -> &[f64] {
        &self.x
    }
    fn velocities(&self) -> &[f64] {
        &self.v
    }
    fn accelerations(&self) -> &[f64] {
        &self.a
    }
}

fn fig4(cooperation: bool, push: bool) -> (coopdmp::scene::Records, Followers) {
    let start = [Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.0, 0.5, 0.3)];
    let config = SceneConfig::without_beam(start);
    let mut timeline = Timeline::new(cooperation);
    if push {
        timeline
            .push(1, 1.0, 2.0, Vector3::new(0.0, 8.0, 0.0))
            .unwrap();
    }
    let planner = Followers::new([0.0, 0.0, 0.0, 0.5], [1.0, 0.0, 1.0, 0.5]);
    run_experiment(config, timeline, planner, CouplingSource::Measured, 5.0).unwrap()
}

#[test]
fn without_cooperation_a_push_on_one_arm_leaves_the_other_alone() {
    let (quiet, _) = fig4(false, false);
    let (pushed, _) = fig4(false, true);
    assert_eq!(pushed.len(), 5000);
    // Arm 0's desired and actual trajectories are bit for bit those of the undisturbed run.
    assert_eq!(pushed.desired_position(0), quiet.desired_position(0));
    assert_eq!(pushed.position(0), quiet.position(0));
    assert_ne!(pushed.position(1), quiet.position(1));
    // The z axis, outside the planner's plane, stays at the start height.
    assert!(pushed.position(1).chunks(3).all(|x| x[2] == 0.3));
}

#[test]
fn with_cooperation_the_other_arm_follows_and_the_formation_recovers() {
    let (quiet, _) = fig4(true, false);
    let (pushed, planner) = fig4(true, true);
    assert_eq!(planner.switches, vec![true]);
    // During the push arm 0's desired path moves with arm 1 (virtual coupling).
    let i = 1999;
    // Arm 1 is pushed away along the line between the arms (+y); arm 0 is drawn after it.
    let moved = pushed.desired_position(0)[3 * i + 1] - quiet.desired_position(0)[3 * i + 1];
    assert!(moved > 1e-2, "arm 0 did not react: {moved}");
    // The pushed pair keeps its distance better than the uncoupled one does.
    let (uncoupled, _) = fig4(false, true);
    let worst = |r: &coopdmp::scene::Records| {
        r.formation_error()[1000..2000]
            .iter()
            .fold(0.0_f64, |m, e| m.max(e.abs()))
    };
    assert!(
        worst(&pushed) < worst(&uncoupled),
        "{} vs {}",
        worst(&pushed),
        worst(&uncoupled)
    );
    // After the push the formation is restored.
    assert!(pushed.formation_error()[4999].abs() < 1e-3);
}

#[test]
fn cooperation_switches_of_the_timeline_reach_the_planner() {
    let start = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 0.5, 0.0)];
    let mut timeline = Timeline::new(true);
    timeline
        .cooperation(0.1, false)
        .unwrap()
        .cooperation(0.2, true)
        .unwrap();
    let scene = Scene::new(SceneConfig::without_beam(start), timeline).unwrap();
    let planner = Followers::new([0.0, 0.0, 0.0, 0.5], [0.2, 0.0, 0.2, 0.5]);
    let mut experiment = Experiment::new(scene, planner).unwrap();
    experiment.run(300).unwrap();
    assert_eq!(experiment.source().switches, vec![true, false, true]);
}

#[test]
fn a_planner_of_the_wrong_shape_is_rejected() {
    let start = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 0.5, 0.0)];
    let scene = Scene::new(SceneConfig::without_beam(start), Timeline::default()).unwrap();
    let mut planner = Followers::new([0.0; 4], [0.0; 4]);
    planner.v.pop();
    let err = Experiment::new(scene, planner).err().unwrap();
    assert_eq!(
        err.to_string(),
        "source.velocities(): expected length 4, got length 3"
    );
}

// ---------------------------------------------------------------------------------------------
// The same loop with the real cooperative DMP team (eqs 15-17).

use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::formation::Formation;
use coopdmp::scene::{BeamConfig, Records};
use coopdmp::team::{Cooperation, Team};

const K: f64 = 160.0;

/// A planar discrete DMP from `start` to `goal`; `bend` != 0 gives it a forcing term, so its
/// path leaves the straight line (and the formation).
fn dmp(start: [f64; 2], goal: [f64; 2], bend: f64) -> DiscreteDmp {
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        n_basis: 10,
        ..DiscreteParams::default()
    })
    .unwrap();
    let w: Vec<f64> = (0..20).map(|i| if i < 10 { 0.0 } else { bend }).collect();
    dmp.set_weights(&w).unwrap();
    dmp.reset(Some(&start), Some(&goal), None).unwrap();
    dmp
}

/// Two arms 0.5 m apart along y moving 0.6 m in +x (about 1 s with tau = 1 s). Arm 1's DMP
/// heads `spread` further out in y than the formation's distance (0.5 m, the beam) allows.
fn team(spread: f64) -> Team<coopdmp::dmp::DiscreteShape> {
    let dmps = [
        dmp([0.0, 0.0], [0.6, 0.0], 0.0),
        dmp([0.0, 0.5], [0.6, 0.5 + spread], 0.0),
    ];
    let formation = Formation::from_positions(&[0.6, 0.0, 0.6, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    Team::new(
        &dmps,
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap()
}

fn team_run(
    config: SceneConfig,
    timeline: Timeline,
    coupling: CouplingSource,
    spread: f64,
) -> Records {
    let start = config.start.clone();
    assert_eq!(start[1] - start[0], Vector3::new(0.0, 0.5, 0.0));
    run_experiment(config, timeline, team(spread), coupling, 4.0)
        .unwrap()
        .0
}

fn peak(values: &[f64]) -> f64 {
    values.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

#[test]
fn team_fig4_a_push_reaches_the_other_arm_only_with_cooperation() {
    let start = [Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)];
    let run = |on: bool, push: bool| {
        let mut timeline = Timeline::new(on);
        if push {
            timeline
                .push(1, 0.5, 1.5, Vector3::new(0.0, 8.0, 0.0))
                .unwrap();
        }
        team_run(
            SceneConfig::without_beam(start),
            timeline,
            CouplingSource::Measured,
            0.0,
        )
    };
    let (quiet_off, pushed_off) = (run(false, false), run(false, true));
    assert_eq!(
        pushed_off.desired_position(0),
        quiet_off.desired_position(0)
    );
    let (quiet_on, pushed_on) = (run(true, false), run(true, true));
    let i = 1499;
    let moved = pushed_on.desired_position(0)[3 * i + 1] - quiet_on.desired_position(0)[3 * i + 1];
    assert!(
        moved > 1e-3,
        "arm 0's DMP did not follow the push: {moved} m"
    );
    assert!(
        peak(&pushed_on.formation_error()[500..1500])
            < peak(&pushed_off.formation_error()[500..1500])
    );
}

#[test]
fn team_section_4d_planned_cooperation_lowers_the_internal_force_on_the_beam() {
    // The DMPs alone disagree with the beam by 5 cm, so at rest the impedance springs stretch it
    // with K 0.05 / 2 = 4 N. With the coupling computed from the plans (eq 16), the plans meet
    // halfway: at rest beta (g - x) = -kappa c per agent, so the planned distance error shrinks
    // by 1 + 2 kappa / beta = 4.2 (alpha = 25, beta = 6.25, kappa = 10) and so does the force.
    let config = SceneConfig {
        start: vec![Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)],
        beam: Some(BeamConfig::default()),
        ..SceneConfig::default()
    };
    let spread = 0.05;
    let run = |on: bool| {
        let r = team_run(
            config.clone(),
            Timeline::new(on),
            CouplingSource::Planned,
            spread,
        );
        r.internal_force()[r.len() - 1]
    };
    let (without, with) = (run(false), run(true));
    let expected_without = K * spread / 2.0;
    assert!(
        (without - expected_without).abs() < 0.02 * expected_without,
        "{without} N"
    );
    let expected_with = expected_without / (1.0 + 2.0 * 10.0 / 6.25);
    assert!(
        (with - expected_with).abs() < 0.05 * expected_with,
        "{with} vs {expected_with} N"
    );
    // Coupling from the measured grips cannot do this: the rigid beam keeps the measured
    // distance at 0.5 m, so c(measured) stays near zero and the plans keep disagreeing.
    let measured = team_run(
        config,
        Timeline::new(true),
        CouplingSource::Measured,
        spread,
    );
    let f = measured.internal_force()[measured.len() - 1];
    assert!(
        (f - expected_without).abs() < 0.02 * expected_without,
        "{f} N"
    );
}

use coopdmp::dmp::{Demo, PeriodicDmp, PeriodicFitOptions, PeriodicParams, PhaseMode};
use std::f64::consts::PI;

/// A planar periodic DMP fitted to a sine along x of 0.1 m about `(x0, y0)` at 1 rad/s.
fn periodic(x0: f64, y0: f64) -> PeriodicDmp {
    let mut params = PeriodicParams::paper(2, 20);
    params.execution.phase_mode = PhaseMode::Shared;
    let mut dmp = PeriodicDmp::new(&params).unwrap();
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 4.0 * PI / 2000.0).collect();
    let y: Vec<f64> = t.iter().flat_map(|&ti| [x0 + 0.1 * ti.sin(), y0]).collect();
    let demo = Demo::new("sine", &t, &y, 2, None, None).unwrap();
    let options = PeriodicFitOptions {
        omega: Some(1.0),
        ..Default::default()
    };
    dmp.fit(&[demo], &options).unwrap();
    dmp
}

#[test]
fn team_fig5_a_held_arm_slows_the_other_only_with_cooperation() {
    // Section IV-C: both arms oscillate in phase; arm 0 is held still for 3 s. With cooperation
    // the growing measured formation error slows the shared phase (eq 17) and bends arm 1's plan
    // (eq 16); without it arm 1 carries on exactly as if nothing happened.
    let start = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 0.5, 0.0)];
    let run = |on: bool, hold: bool| {
        let dmps = [periodic(0.0, 0.0), periodic(0.0, 0.5)];
        let formation = Formation::from_edges(2, 2, &[(0, 1, 0.5, 1.0)]).unwrap();
        let exec = Execution {
            phase_mode: PhaseMode::Shared,
            ..Execution::default()
        };
        let team = Team::new(&dmps, formation, Cooperation::paper_periodic(), exec).unwrap();
        let mut timeline = Timeline::new(on);
        if hold {
            timeline.hold(0, 3.0, 6.0).unwrap();
        }
        let config = SceneConfig::without_beam(start);
        run_experiment(config, timeline, team, CouplingSource::Measured, 8.0)
            .unwrap()
            .0
    };
    let (free_off, held_off) = (run(false, false), run(false, true));
    assert_eq!(held_off.desired_position(1), free_off.desired_position(1));
    assert!(held_off.held(0)[3000] == 1.0 && held_off.held(0)[2999] == 0.0);
    let (free_on, held_on) = (run(true, false), run(true, true));
    let differs = held_on.desired_position(1)[3 * 3000..3 * 6000]
        .iter()
        .zip(&free_on.desired_position(1)[3 * 3000..3 * 6000])
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(differs > 3e-3, "arm 1's plan ignored the hold: {differs} m");
}

// ---------------------------------------------------------------------------------------------
// The one runner, `run_experiment_with`: options (ramp, coupling source, planner trace), and
// what it hands back on success and on an error. The Python `run_experiment` is a call of it.

use coopdmp::scene::{run_experiment_with, ExperimentOptions, ExperimentRun};
use coopdmp::Error;

/// [`Followers`] that records every `set_cooperation(on, ramp)` and fails at step `fail_at`
/// with a divergence, as a DMP whose state left its bound would.
struct Recorder {
    inner: Followers,
    calls: Vec<(bool, f64)>,
    steps: usize,
    fail_at: Option<usize>,
}

impl Recorder {
    fn new(fail_at: Option<usize>) -> Self {
        Self {
            inner: Followers::new([0.0, 0.0, 0.0, 0.5], [0.2, 0.0, 0.2, 0.5]),
            calls: Vec::new(),
            steps: 0,
            fail_at,
        }
    }
}

impl DesiredSource for Recorder {
    fn agents(&self) -> usize {
        self.inner.agents()
    }
    fn dims(&self) -> usize {
        self.inner.dims()
    }
    fn set_cooperation(&mut self, on: bool, ramp: f64) -> Result<()> {
        self.calls.push((on, ramp));
        self.inner.set_cooperation(on, ramp)
    }
    fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        if self.fail_at == Some(self.steps) {
            return Err(Error::Divergence {
                step: self.steps,
                agent: 1,
                what: "x[0]".into(),
                value: f64::INFINITY,
            });
        }
        self.steps += 1;
        self.inner.step(dt, measured)
    }
    fn positions(&self) -> &[f64] {
        self.inner.positions()
    }
    fn velocities(&self) -> &[f64] {
        self.inner.velocities()
    }
    fn accelerations(&self) -> &[f64] {
        self.inner.accelerations()
    }
}

fn free_pair() -> SceneConfig {
    SceneConfig::without_beam([Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)])
}

fn switching_timeline() -> Timeline {
    let mut timeline = Timeline::new(true);
    timeline
        .cooperation(0.1, false)
        .unwrap()
        .cooperation(0.2, true)
        .unwrap();
    timeline
}

#[test]
fn the_ramp_of_the_options_reaches_the_planner_with_every_switch_but_the_first() {
    let options = ExperimentOptions {
        ramp: 0.25,
        ..ExperimentOptions::for_duration(0.3)
    };
    let run = run_experiment_with(
        free_pair(),
        switching_timeline(),
        Recorder::new(None),
        &options,
    )
    .unwrap();
    // The first call only tells the planner the timeline's state at t = 0, at once.
    assert_eq!(
        run.source.calls,
        vec![(true, 0.0), (false, 0.25), (true, 0.25)]
    );
    assert_eq!(run.records.len(), 300);
    assert!(run.trace.is_none());
}

#[test]
fn a_ramped_switch_scales_the_team_cooperation_linearly() {
    // Cooperation off at 0.2 s over a 0.5 s ramp, run to 0.45 s: 250 team steps of 1 ms each
    // lower the scale by dt / ramp = 0.002, so it ends at 1 - 250 * 0.002 = 0.5. Without the
    // ramp it is 0 from the switch on.
    let mut timeline = Timeline::new(true);
    timeline.cooperation(0.2, false).unwrap();
    let scale = |ramp: f64| {
        let options = ExperimentOptions {
            ramp,
            ..ExperimentOptions::for_duration(0.45)
        };
        let start = [Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)];
        let run = run_experiment_with(
            SceneConfig::without_beam(start),
            timeline.clone(),
            team(0.0),
            &options,
        )
        .unwrap();
        run.source.cooperation()
    };
    assert!((scale(0.5) - 0.5).abs() < 1e-12, "{}", scale(0.5));
    assert_eq!(scale(0.0), 0.0);
}

#[test]
fn the_planner_trace_is_the_team_own_phases_and_coupling_step_by_step() {
    // With the coupling from the plans the team never sees the scene: its trace must be what
    // the same team stepped alone gives, bit for bit: the phases at the start of each step and
    // the coupling term it used over the step.
    let options = ExperimentOptions {
        coupling: CouplingSource::Planned,
        trace: true,
        ..ExperimentOptions::for_duration(0.5)
    };
    let start = [Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)];
    let run = run_experiment_with(
        SceneConfig::without_beam(start),
        Timeline::new(true),
        team(0.05),
        &options,
    )
    .unwrap();
    let trace = run.trace.as_ref().unwrap();
    assert_eq!((trace.len(), trace.dims()), (500, 2));
    assert_eq!(trace.len(), run.records.len());
    let mut alone = team(0.05);
    for k in 0..500 {
        assert_eq!(
            &trace.phase()[4 * k..4 * k + 4],
            alone.phases(),
            "phase row {k}"
        );
        alone.step(0.001, None).unwrap();
        assert_eq!(
            &trace.coupling()[4 * k..4 * k + 4],
            alone.coupling(),
            "row {k}"
        );
    }
    assert!(trace.coupling().iter().any(|&c| c != 0.0));
    assert_eq!(run.source.positions(), alone.positions());
}

#[test]
fn a_divergence_mid_run_hands_back_the_rows_recorded_before_it() {
    let options = ExperimentOptions::for_duration(0.3);
    let full = run_experiment_with(
        free_pair(),
        switching_timeline(),
        Recorder::new(None),
        &options,
    )
    .unwrap();
    let err = run_experiment_with(
        free_pair(),
        switching_timeline(),
        Recorder::new(Some(120)),
        &options,
    )
    .unwrap_err();
    assert!(matches!(err.error, Error::Divergence { step: 120, .. }));
    let run = err.run.expect("the loop had started");
    // The scene stepped 121 times (rows 0..=120); the planner failed on its 121st step.
    assert_eq!(run.records.len(), 121);
    assert_eq!(run.source.steps, 120);
    for i in 0..121 {
        assert_eq!(run.records.get(i), full.records.get(i), "row {i}");
    }
}

#[test]
fn a_team_that_blows_up_keeps_its_records_and_trace_up_to_the_error() {
    // dt = 0.5 s is far beyond explicit Euler's limit for these DMPs: the plans grow until the
    // team's state leaves its bound (a Divergence) or the desired state is refused by the scene.
    let config = SceneConfig {
        dt: 0.5,
        ..free_pair()
    };
    let options = ExperimentOptions {
        trace: true,
        ..ExperimentOptions::for_duration(500.0)
    };
    let err = run_experiment_with(config, Timeline::new(true), team(0.0), &options).unwrap_err();
    let ExperimentRun { records, trace, .. } = *err.run.expect("the loop had started");
    assert!(
        !records.is_empty() && records.len() < 1000,
        "{}",
        records.len()
    );
    assert_eq!(trace.unwrap().len(), records.len());
    assert!(records.desired_position(0).iter().all(|x| x.is_finite()));
}

#[test]
fn a_run_refused_before_its_first_step_hands_back_no_rows() {
    let options = ExperimentOptions {
        ramp: -1.0,
        ..ExperimentOptions::for_duration(0.1)
    };
    let err = run_experiment_with(
        free_pair(),
        Timeline::new(true),
        Recorder::new(None),
        &options,
    )
    .unwrap_err();
    assert!(err.run.is_none());
    assert!(err.to_string().starts_with("ramp: expected"), "{err}");
    // A planner without phases cannot be traced.
    let options = ExperimentOptions {
        trace: true,
        ..ExperimentOptions::for_duration(0.1)
    };
    let err = run_experiment_with(
        free_pair(),
        Timeline::new(true),
        Recorder::new(None),
        &options,
    )
    .unwrap_err();
    assert!(err.run.is_none());
    assert!(
        err.to_string()
            .starts_with("source.phases(): expected 4 values"),
        "{err}"
    );
}

#[test]
fn run_experiment_is_run_experiment_with_the_default_options() {
    let (records, planner) = run_experiment(
        free_pair(),
        switching_timeline(),
        Recorder::new(None),
        CouplingSource::Measured,
        0.3,
    )
    .unwrap();
    let run = run_experiment_with(
        free_pair(),
        switching_timeline(),
        Recorder::new(None),
        &ExperimentOptions::for_duration(0.3),
    )
    .unwrap();
    assert_eq!(records, run.records);
    assert_eq!(planner.inner.positions(), run.source.inner.positions());
}

/// The sources of the Python bindings, every `.rs` file under `rust/src/py`.
fn binding_sources() -> Vec<(std::path::PathBuf, String)> {
    let mut out = Vec::new();
    let mut dirs = vec![std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rust/src/py")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).unwrap();
                out.push((path, text));
            }
        }
    }
    out
}

#[test]
fn the_python_run_experiment_is_a_call_of_the_core_runner() {
    // STYLE.md: "the path users run must be the path the Rust tests run". The bindings may
    // convert around the closed loop but not drive it: no binding builds an Experiment, steps
    // one or implements a planner; `run_experiment` calls `run_experiment_with`, which the
    // tests above run.
    let sources = binding_sources();
    assert!(sources.len() > 10, "found {} binding files", sources.len());
    for (path, text) in &sources {
        for forbidden in ["Experiment::new", "impl DesiredSource", "DesiredSource for"] {
            assert!(
                !text.contains(forbidden),
                "{} contains {forbidden:?}",
                path.display()
            );
        }
    }
    let callers: Vec<_> = sources
        .iter()
        .filter(|(_, text)| text.contains("run_experiment_with("))
        .map(|(path, _)| path.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(callers, vec!["experiment.rs".to_string()]);
}
