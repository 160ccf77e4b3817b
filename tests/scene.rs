//! The physics scene against physics, not against its own code.
//!
//! Each test states a mechanical fact that must hold whatever the implementation: a beam hanging
//! from two held grips loads each with half its weight; grips squeezing a rigid beam push with
//! `K Delta / 2` (two springs in series through a rigid link); a free end-effector obeys the
//! closed-form solution of eq (11); a constant set point with damping never gains energy; a push
//! deflects by `K^-1 F`. These pin down the sign and scale of rapier's joint impulses, the
//! number of substeps, the mass given to the bodies and the timing of the records.

use coopdmp::scene::{
    BeamConfig, DesiredState, Record, Robot, Scene, SceneConfig, Timeline, ARM_JOINTS,
    STANDARD_GRAVITY,
};
use coopdmp::Error;
use nalgebra::Vector3;

const K: f64 = 160.0;

fn at_rest(x: impl Into<Vec<Vector3<f64>>>) -> Vec<DesiredState> {
    x.into().into_iter().map(DesiredState::at_rest).collect()
}

/// Runs `steps` steps of a constant set point and returns the scene.
fn run_constant(
    config: SceneConfig,
    timeline: Timeline,
    desired: impl Into<Vec<Vector3<f64>>>,
    steps: usize,
) -> Scene {
    let mut scene = Scene::new(config, timeline).unwrap();
    let desired = at_rest(desired);
    for _ in 0..steps {
        scene.step(&desired).unwrap();
    }
    scene
}

/// `e(t)` of `M e'' + D e' + K e = 0`, `e(0) = e0`, `e'(0) = 0`, with the paper's gains
/// (omega = 4 rad/s, damping ratio 1.5: two real poles).
fn paper_closed_form(e0: f64, t: f64) -> f64 {
    let (omega, ratio) = (4.0_f64, 1.5_f64);
    let root = (ratio * ratio - 1.0).sqrt();
    let (l1, l2) = (omega * (ratio - root), omega * (ratio + root));
    e0 * (l2 * (-l1 * t).exp() - l1 * (-l2 * t).exp()) / (l2 - l1)
}

fn gravity() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)
}

#[test]
fn hanging_beam_loads_each_held_grip_with_half_its_weight() {
    let beam = BeamConfig {
        mass: 2.0,
        ..BeamConfig::default()
    };
    let config = SceneConfig {
        beam: Some(beam),
        gravity: gravity(),
        ..SceneConfig::default()
    };
    let mut timeline = Timeline::default();
    timeline
        .hold(0, 0.0, 10.0)
        .unwrap()
        .hold(1, 0.0, 10.0)
        .unwrap();
    let start = config.start.clone();
    let scene = run_constant(config, timeline, start.clone(), 500);
    let weight = beam.mass * STANDARD_GRAVITY;
    for i in 400..500 {
        let r = scene.records().get(i).unwrap();
        // The beam pulls each grip down: the force on grip k is (0, 0, -m g / 2).
        let (f0, f1) = (r.grip_force[0].z, r.grip_force[1].z);
        assert!(
            ((f0 + f1) + weight).abs() < 0.01 * weight,
            "sum {} vs -{weight}",
            f0 + f1
        );
        assert!((f0 - f1).abs() < 0.01 * weight / 2.0, "{f0} vs {f1}");
        assert!(r.grip_force[0].xy().norm() < 0.01 * weight);
    }
    // Held grips do not move at all.
    assert_eq!(scene.positions(), start);
    // The beam hangs where it was built: the joints hold it (no sag beyond solver slop).
    let sag = scene.beam_center().unwrap().z;
    assert!(sag.abs() < 1e-4, "beam centre sagged {sag} m");
}

#[test]
fn controlled_grips_carry_the_beam_and_sag_by_its_weight_over_2k() {
    let beam = BeamConfig::default();
    let config = SceneConfig {
        gravity: gravity(),
        ..SceneConfig::default()
    };
    let start = config.start.clone();
    // 8 s: the slow pole (1.53 1/s) has decayed to 5e-6.
    let scene = run_constant(config, Timeline::default(), start.clone(), 8000);
    let r = scene.latest().unwrap();
    let weight = beam.mass * STANDARD_GRAVITY;
    let (f0, f1) = (r.grip_force[0].z, r.grip_force[1].z);
    assert!(
        ((f0 + f1) + weight).abs() < 0.01 * weight,
        "sum {}",
        f0 + f1
    );
    assert!((f0 - f1).abs() < 0.01 * weight / 2.0);
    // Each grip is a spring K carrying m g / 2: deflection m g / (2 K).
    for (k, (x, x0)) in r.x.iter().zip(&start).enumerate() {
        let sag = x.z - x0.z;
        let expected = -weight / (2.0 * K);
        assert!(
            (sag - expected).abs() < 0.01 * expected.abs(),
            "grip {k}: {sag} vs {expected}"
        );
    }
}

fn squeeze(delta: f64) -> Record {
    let config = SceneConfig::default();
    let axis = (config.start[1] - config.start[0]).normalize();
    let desired = [
        config.start[0] - axis * (delta / 2.0),
        config.start[1] + axis * (delta / 2.0),
    ];
    run_constant(config, Timeline::default(), desired, 2000)
        .latest()
        .unwrap()
}

#[test]
fn static_squeeze_gives_k_delta_over_2() {
    // Desired grips 2 cm further apart than the 0.5 m beam: each spring is stretched by
    // Delta / 2 (the beam is rigid and the set-up symmetric), so each pulls with K Delta / 2 and
    // the beam is in tension.
    let delta = 0.02;
    let r = squeeze(delta);
    let expected = K * delta / 2.0;
    assert!(
        (r.internal_force - expected).abs() < 0.02 * expected,
        "{} vs {expected}",
        r.internal_force
    );
    // The force on grip 0 points towards grip 1 (+x), on grip 1 towards grip 0.
    assert!((r.grip_force[0].x - expected).abs() < 0.02 * expected);
    assert!((r.grip_force[1].x + expected).abs() < 0.02 * expected);
    assert!(
        r.formation_error.abs() < 1e-4,
        "the rigid beam keeps d12: {}",
        r.formation_error
    );
    // Desired grips closer than the beam: compression, negative.
    let r = squeeze(-delta);
    assert!(
        (r.internal_force + expected).abs() < 0.02 * expected,
        "{}",
        r.internal_force
    );
}

#[test]
fn free_end_effector_follows_the_closed_form_of_eq_11() {
    let start = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let step = Vector3::new(0.1, -0.05, 0.02);
    let config = SceneConfig::without_beam(start);
    let desired = [start[0] + step, start[1]];
    let scene = run_constant(config, Timeline::default(), desired, 4000);
    let rec = scene.records();
    let mut worst: f64 = 0.0;
    for i in 0..rec.len() {
        let r = rec.get(i).unwrap();
        for axis in 0..3 {
            // Row i holds the state at its start time t_i = i dt.
            let e = paper_closed_form(-step[axis], r.t);
            worst = worst.max(((r.x[0][axis] - desired[0][axis]) - e).abs() / step.norm());
        }
        // The other end-effector, at its set point, never moves.
        assert_eq!(r.x[1], start[1]);
    }
    assert!(worst < 1e-3, "worst deviation {worst:e} of the step");
}

#[test]
fn push_deflects_a_free_end_effector_by_f_over_k() {
    let start = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let force = Vector3::new(5.0, 0.0, -3.0);
    let mut timeline = Timeline::default();
    timeline.push(1, 0.5, 8.5, force).unwrap();
    let config = SceneConfig::without_beam(start);
    let scene = run_constant(config, timeline, start, 12_000);
    let rec = scene.records();
    // 8 s into the push the slow pole has decayed to 5e-6: steady state.
    let pushed = rec.get(8499).unwrap();
    let deflection = pushed.x[1] - start[1];
    assert!(
        (deflection - force / K).norm() < 0.01 * force.norm() / K,
        "{deflection:?}"
    );
    assert_eq!(
        pushed.x[0], start[0],
        "the push acts on end-effector 1 only"
    );
    // Before the push nothing moved; 3.5 s after it the end-effector is back within 1%.
    assert_eq!(rec.get(499).unwrap().x[1], start[1]);
    let back = rec.last().unwrap().x[1] - start[1];
    assert!(back.norm() < 0.01 * force.norm() / K, "{back:?}");
}

#[test]
fn held_end_effector_stays_put_and_is_released_at_rest() {
    let start = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let mut timeline = Timeline::default();
    timeline.hold(0, 0.3, 0.8).unwrap();
    let config = SceneConfig::without_beam(start);
    let desired = [start[0] + Vector3::new(0.2, 0.0, 0.0), start[1]];
    let scene = run_constant(config, timeline, desired, 1500);
    let rec = scene.records();
    let grabbed = rec.get(300).unwrap();
    assert!(grabbed.held[0] && !grabbed.held[1]);
    assert!(grabbed.x[0].x > 0.01, "it was moving before the hold");
    for i in 300..800 {
        let r = rec.get(i).unwrap();
        assert_eq!(r.x[0], grabbed.x[0], "step {i}");
        assert_eq!(r.v[0], Vector3::zeros());
    }
    let released = rec.get(800).unwrap();
    assert!(!released.held[0]);
    assert_eq!(released.v[0], Vector3::zeros(), "released at rest");
    assert!(
        rec.last().unwrap().x[0].x > released.x[0].x,
        "moves on towards the set point"
    );
}

/// Kinetic energy of bodies plus the impedance springs' potential, for a constant set point.
fn energy(scene: &Scene, desired: &[Vector3<f64>]) -> f64 {
    let x = scene.positions();
    let spring: f64 = (0..2)
        .map(|k| scene.impedance().spring_energy(&(x[k] - desired[k])))
        .sum();
    scene.kinetic_energy() + spring
}

fn assert_energy_never_grows(
    config: SceneConfig,
    desired: impl Into<Vec<Vector3<f64>>>,
    steps: usize,
) {
    let desired = desired.into();
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let target = at_rest(desired.clone());
    let e0 = energy(&scene, &desired);
    let mut previous = e0;
    for i in 0..steps {
        scene.step(&target).unwrap();
        let e = energy(&scene, &desired);
        assert!(
            e <= previous + 1e-12 * e0,
            "step {i}: energy grew from {previous} to {e}"
        );
        previous = e;
    }
    assert!(previous < 0.01 * e0, "it also decays: {previous} of {e0}");
}

#[test]
fn energy_never_grows_without_input_free_end_effectors() {
    let start = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let desired = [Vector3::new(0.1, 0.2, -0.1), Vector3::new(0.8, -0.1, 0.05)];
    assert_energy_never_grows(SceneConfig::without_beam(start), desired, 5000);
}

#[test]
fn energy_never_grows_without_input_with_the_beam() {
    let config = SceneConfig::default();
    // Set points a rigid motion of the start (turned 0.4 rad about z and shifted), so the beam
    // can reach them and the energy can decay to zero; the beam translates and turns on the way.
    let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.4);
    let shift = Vector3::new(0.05, 0.1, -0.03);
    let desired = config
        .start
        .iter()
        .copied()
        .map(|x| turn * x + shift)
        .collect::<Vec<_>>();
    assert_energy_never_grows(config, desired, 5000);
}

fn busy_run() -> Scene {
    let config = SceneConfig {
        gravity: gravity(),
        ..SceneConfig::default()
    };
    let mut timeline = Timeline::default();
    timeline
        .push(0, 0.2, 0.6, Vector3::new(3.0, -2.0, 1.0))
        .unwrap()
        .hold(1, 0.4, 0.9)
        .unwrap();
    let mut scene = Scene::new(config.clone(), timeline).unwrap();
    for i in 0..1500 {
        let t = i as f64 * config.dt;
        let wobble = Vector3::new((3.0 * t).sin(), (2.0 * t).cos() - 1.0, 0.5 * t) * 0.05;
        let desired: Vec<_> = config
            .start
            .iter()
            .map(|&x| DesiredState {
                x: x + wobble,
                v: Vector3::zeros(),
                a: Vector3::zeros(),
            })
            .collect();
        scene.step(&desired).unwrap();
    }
    scene
}

#[test]
fn two_runs_with_the_same_inputs_are_bit_identical() {
    let (a, b) = (busy_run(), busy_run());
    let bits = |s: &[f64]| s.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    let (ra, rb) = (a.records(), b.records());
    assert_eq!(bits(ra.time()), bits(rb.time()));
    assert_eq!(bits(ra.internal_force()), bits(rb.internal_force()));
    for k in 0..2 {
        assert_eq!(bits(ra.position(k)), bits(rb.position(k)));
        assert_eq!(bits(ra.velocity(k)), bits(rb.velocity(k)));
        assert_eq!(bits(ra.grip_force(k)), bits(rb.grip_force(k)));
    }
}

#[test]
fn records_have_the_documented_shapes_and_capacity_grows() {
    let config = SceneConfig {
        capacity: 10,
        ..SceneConfig::default()
    };
    let start = config.start.clone();
    let scene = run_constant(config, Timeline::default(), start.clone(), 25);
    let rec = scene.records();
    assert_eq!(rec.len(), 25);
    assert_eq!(rec.time().len(), 25);
    assert_eq!(rec.position(1).len(), 75);
    assert_eq!(rec.grip_force(0).len(), 75);
    assert_eq!(rec.time()[24], 24.0 * 1e-3);
    assert_eq!(scene.time(), 25.0 * 1e-3);
    assert_eq!(rec.get(25), None);
}

#[test]
fn arm_records_carry_the_joint_angles_at_the_start_of_each_step() {
    // Row k holds the joints at t_k, like x: row 0 is the posture before the first step, and a
    // set point 5 cm away moves them. Point masses have no joints and record none.
    let config = SceneConfig {
        robot: Robot::lwr(),
        beam: None,
        capacity: 10,
        ..SceneConfig::default()
    };
    let mut desired = at_rest(config.start.clone());
    desired[1].x.x += 0.05;
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let before = [
        scene.joint_angles(0).unwrap(),
        scene.joint_angles(1).unwrap(),
    ];
    for _ in 0..24 {
        scene.step(&desired).unwrap();
    }
    // `Scene::joint_angles` is the posture now, which the next step records as its start.
    let now = scene.joint_angles(1).unwrap();
    scene.step(&desired).unwrap();
    let rec = scene.records();
    assert_eq!(rec.get(24).unwrap().joint_angles.unwrap()[1], now);
    assert_eq!(rec.joint_angles(0).unwrap().len(), ARM_JOINTS * 25);
    assert_eq!(rec.get(0).unwrap().joint_angles, Some(before.to_vec()));
    let last = rec.get(24).unwrap().joint_angles.unwrap();
    assert_eq!(&rec.joint_angles(1).unwrap()[ARM_JOINTS * 24..], &last[1]);
    assert!(last[1] != before[1], "the moving arm's joints must change");

    let start = SceneConfig::default().start;
    let points = run_constant(
        SceneConfig::default(),
        Timeline::default(),
        start.clone(),
        3,
    );
    assert_eq!(points.records().joint_angles(0), None);
    assert_eq!(points.records().get(0).unwrap().joint_angles, None);
}

#[test]
fn cooperation_switches_are_carried_for_the_dmp_loop() {
    let mut timeline = Timeline::default();
    timeline
        .cooperation(8.0, false)
        .unwrap()
        .cooperation(26.0, true)
        .unwrap();
    assert!(timeline.cooperation_on(0.0));
    assert!(!timeline.cooperation_on(8.0));
    assert!(!timeline.cooperation_on(25.999));
    assert!(timeline.cooperation_on(26.0));
    let off = Timeline::new(false);
    assert!(!off.cooperation_on(3.0));
}

fn message(result: Result<Scene, Error>) -> String {
    match result {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_configurations_are_clear_errors() {
    let with = |f: &dyn Fn(&mut SceneConfig)| {
        let mut c = SceneConfig::default();
        f(&mut c);
        message(Scene::new(c, Timeline::default()))
    };
    assert!(
        with(&|c| c.gains.mass *= -1.0).starts_with("mass: expected a symmetric positive definite")
    );
    assert!(with(&|c| c.gains.mass[(1, 1)] = 20.0)
        .starts_with("gains.mass: expected an isotropic mass"));
    assert!(with(&|c| c.gains.stiffness[(0, 2)] = 1.0)
        .starts_with("stiffness: expected a symmetric matrix"));
    assert_eq!(
        with(&|c| c.beam.as_mut().unwrap().length = 0.0),
        "beam.length: expected a finite value > 0, got 0"
    );
    assert_eq!(
        with(&|c| c.beam.as_mut().unwrap().mass = -1.0),
        "beam.mass: expected a finite value > 0, got -1"
    );
    assert!(with(&|c| c.start[1].x = 0.7)
        .starts_with("start: expected grips beam.length = 0.5 m apart"));
    assert_eq!(
        with(&|c| c.start[0].y = f64::NAN),
        "start[0][1]: expected a finite value, got NaN"
    );
    assert_eq!(
        with(&|c| c.gravity.z = f64::NAN),
        "gravity[2]: expected a finite value, got NaN"
    );
    assert_eq!(
        with(&|c| c.dt = 0.0),
        "dt: expected a finite value > 0, got 0"
    );
    assert_eq!(
        with(&|c| c.solver_iterations = 0),
        "solver_iterations: expected an integer >= 1, got 0"
    );
}

#[test]
fn bad_timeline_and_step_input_are_clear_errors() {
    let mut t = Timeline::default();
    assert_eq!(
        t.push(0, 2.0, 1.0, Vector3::zeros())
            .unwrap_err()
            .to_string(),
        "t1: expected a time >= t0 = 2 s, got 1"
    );
    // A timeline does not know N; the scene refuses an agent it does not have.
    let mut beyond = Timeline::default();
    beyond.hold(2, 0.0, 1.0).unwrap();
    assert_eq!(
        Scene::new(SceneConfig::default(), beyond)
            .err()
            .unwrap()
            .to_string(),
        "timeline.holds.agent: expected an end-effector index < 2, got 2"
    );
    assert_eq!(
        t.push(1, 0.0, 1.0, Vector3::new(0.0, f64::NAN, 0.0))
            .unwrap_err()
            .to_string(),
        "force[1]: expected a finite value, got NaN"
    );
    assert!(t.hold(0, f64::NAN, 1.0).is_err());
    assert!(t.cooperation(f64::INFINITY, true).is_err());

    let config = SceneConfig::default();
    let mut desired = at_rest(config.start.clone());
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    desired[1].v.y = f64::NAN;
    assert_eq!(
        scene.step(&desired).unwrap_err().to_string(),
        "desired[1].v[1]: expected a finite value, got NaN"
    );
    assert_eq!(scene.steps(), 0, "nothing was stepped");
    assert!(scene.latest().is_none());
    assert_eq!(
        scene.step(&desired[..1]).unwrap_err().to_string(),
        "desired: expected 2 desired states, one per end-effector, got 1"
    );
}

#[test]
fn scene_is_send_and_sync_for_the_python_bindings() {
    // pyo3 classes must be Send + Sync; the scene (and the rapier world inside) must allow it.
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Scene>();
    assert_send_sync::<coopdmp::scene::Records>();
}

#[test]
fn push_along_the_beam_is_shared_by_both_springs() {
    // The beam is rigid, so both grips deflect by the same e: 2 K e = F, e = F / (2 K), and the
    // beam passes F / 2 on to grip 0. Pushing grip 1 towards grip 0 compresses the beam.
    let config = SceneConfig::default();
    let inward = (config.start[0] - config.start[1]).normalize();
    let force = 6.0;
    let mut timeline = Timeline::default();
    timeline.push(1, 0.0, 10.0, inward * force).unwrap();
    let start = config.start.clone();
    let r = run_constant(config, timeline, start.clone(), 8000)
        .latest()
        .unwrap();
    for (k, x0) in start.iter().enumerate() {
        let e = (r.x[k] - x0).dot(&inward);
        let expected = force / (2.0 * K);
        assert!(
            (e - expected).abs() < 0.01 * expected,
            "grip {k}: {e} vs {expected}"
        );
    }
    assert!(
        (r.internal_force + force / 2.0).abs() < 0.02 * force / 2.0,
        "{}",
        r.internal_force
    );
}

#[test]
fn beam_turns_about_a_held_grip_towards_the_other_set_point() {
    // Grip 0 is held; grip 1's set point is s to the side of the beam's end. Grip 1 can only
    // move on the sphere of radius L about grip 0: at rest it sits on the line to its set point,
    // and the beam is in tension K (sqrt(L^2 + s^2) - L).
    let config = SceneConfig::default();
    let (l, s) = (0.5, 0.1);
    let mut timeline = Timeline::default();
    timeline.hold(0, 0.0, 10.0).unwrap();
    let desired = [config.start[0], config.start[1] + Vector3::new(0.0, s, 0.0)];
    let start = config.start.clone();
    let r = run_constant(config, timeline, desired, 8000)
        .latest()
        .unwrap();
    assert_eq!(r.x[0], start[0]);
    let reach = desired[1] - start[0];
    let expected_x1 = start[0] + reach * (l / reach.norm());
    assert!(
        (r.x[1] - expected_x1).norm() < 1e-4,
        "{:?} vs {expected_x1:?}",
        r.x[1]
    );
    let tension = K * (reach.norm() - l);
    assert!(
        (r.internal_force - tension).abs() < 0.02 * tension,
        "{} vs {tension}",
        r.internal_force
    );
    // The held grip feels the same pull, towards grip 1.
    assert!((r.grip_force[0] + r.grip_force[1]).norm() < 0.02 * tension);
}

#[test]
fn recorded_grip_force_closes_each_grips_momentum_balance() {
    // Newton for grip k over step i: m (v[i+1] - v[i]) / dt = command + push + grip force (its own
    // weight is compensated). The recorded force comes from rapier's joint impulses; the
    // momentum balance knows nothing of them. A beam turned out of every axis, moving and
    // squeezed, under gravity, exercises the solver rows that rapier's Gram-Schmidt step couples
    // (before the beam became body 1 of its joints this was off by 10 %).
    //
    // The record is the step's mean force, so the balance closes to rounding from the first
    // step on (free point masses: the record is this balance, `world.rs`, whose unit test holds
    // the joints' summed impulses, used for arms and holds, to it).
    let beam = BeamConfig::default();
    let dir = Vector3::new(1.0, 0.8, 0.5).normalize();
    let start = [
        Vector3::new(0.1, -0.2, 0.3),
        Vector3::new(0.1, -0.2, 0.3) + dir * beam.length,
    ];
    let config = SceneConfig {
        start: start.to_vec(),
        gravity: gravity(),
        ..SceneConfig::default()
    };
    let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5);
    let desired = [
        turn * start[0] + Vector3::new(0.0, 0.0, 0.05),
        turn * start[1] + dir * 0.02,
    ];
    let (m, dt) = (config.gains.mass[(0, 0)], config.dt);
    let scene = run_constant(config, Timeline::default(), desired, 3000);
    let rec = scene.records();
    let (mut worst, mut largest): (f64, f64) = (0.0, 0.0);
    for i in 0..rec.len() - 1 {
        let (r, next) = (rec.get(i).unwrap(), rec.get(i + 1).unwrap());
        for k in 0..2 {
            let from_momentum = m * (next.v[k] - r.v[k]) / dt - r.command[k];
            worst = worst.max((from_momentum - r.grip_force[k]).norm());
            largest = largest.max(r.grip_force[k].norm());
        }
    }
    assert!(worst < 1e-9 * largest, "worst {worst} N of {largest} N");
}

#[test]
fn run_steps_through_a_trajectory_and_stops_at_the_first_bad_row() {
    let config = SceneConfig::default();
    let trajectory: Vec<[DesiredState; 2]> = (0..200)
        .map(|i| {
            let t = i as f64 * config.dt;
            let shift = Vector3::new(0.1 * t, 0.0, 0.0);
            std::array::from_fn(|k| DesiredState {
                x: config.start[k] + shift,
                v: Vector3::new(0.1, 0.0, 0.0),
                a: Vector3::zeros(),
            })
        })
        .collect();
    let mut by_run = Scene::new(config.clone(), Timeline::default()).unwrap();
    by_run.run(&trajectory).unwrap();
    let mut by_step = Scene::new(config.clone(), Timeline::default()).unwrap();
    for d in &trajectory {
        by_step.step(d).unwrap();
    }
    assert_eq!(by_run.records(), by_step.records());

    let mut bad = trajectory.clone();
    bad[120][0].a.x = f64::NAN;
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let err = scene.run(&bad).unwrap_err();
    assert_eq!(
        err.to_string(),
        "desired[0].a[0]: expected a finite value, got NaN"
    );
    assert_eq!(scene.steps(), 120);
}

/// Desired grips turned by `theta(t) = pi/2 s(t / T)` about the vertical through the beam's
/// centre, `s` the minimum-jerk blend `10 u^3 - 15 u^4 + 6 u^5`, `T` = 0.6 s; with `x`, `x'`, `x''`.
fn spun(t: f64, start: &[Vector3<f64>]) -> Vec<DesiredState> {
    let period = 0.6;
    let u = (t / period).clamp(0.0, 1.0);
    let amplitude = std::f64::consts::FRAC_PI_2;
    let theta = amplitude * u.powi(3) * (10.0 - 15.0 * u + 6.0 * u * u);
    let omega = amplitude * 30.0 * u * u * (1.0 - u).powi(2) / period;
    let alpha = amplitude * 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (period * period);
    let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), theta);
    start
        .iter()
        .map(|x0| {
            let x = turn * x0;
            let across = Vector3::z().cross(&x);
            DesiredState {
                x,
                v: omega * across,
                a: alpha * across - omega * omega * x,
            }
        })
        .collect()
}

/// The spun scene's internal force, step by step, from an independent model: with exact joints
/// the beam and the two grip masses at its ends are one rigid body (mass `m_b + 2 m`, inertia
/// about the vertical `m_b (L^2 + w^2) / 12 + 2 m (L / 2)^2`; the spherical grips pass no torque,
/// so the grips' own rotation stays out). The commands of eq (11) are held over each step as the
/// scene holds them; the centre then moves at constant acceleration and the turn is integrated
/// with RK4 at `dt / 40`. Newton for grip k gives the beam's force on it, `m a_k - F_k`, with
/// `a_k = c'' + theta'' z x rho_k - theta'^2 rho_k`; it is averaged over the step.
fn spun_internal_force_of_the_rigid_model(config: &SceneConfig, steps: usize) -> Vec<f64> {
    let beam = config.beam.unwrap();
    let gains = &config.gains;
    let (m, d, k) = (
        gains.mass[(0, 0)],
        gains.damping[(0, 0)],
        gains.stiffness[(0, 0)],
    );
    let (l, total) = (beam.length, beam.mass + 2.0 * m);
    let inertia = beam.mass * (l * l + beam.width * beam.width) / 12.0 + m * l * l / 2.0;
    let arms = [-0.5 * l, 0.5 * l].map(|x| Vector3::new(x, 0.0, 0.0));
    let (mut c, mut vc) = (Vector3::zeros(), Vector3::zeros());
    let (mut theta, mut omega) = (0.0_f64, 0.0_f64);
    let turn = |theta: f64, r: &Vector3<f64>| {
        nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), theta) * r
    };
    let (dt, fine) = (config.dt, 40);
    let h = dt / fine as f64;
    (0..steps)
        .map(|i| {
            let desired = spun(i as f64 * dt, &config.start);
            let command: [Vector3<f64>; 2] = std::array::from_fn(|j| {
                let rho = turn(theta, &arms[j]);
                let (x, v) = (c + rho, vc + omega * Vector3::z().cross(&rho));
                m * desired[j].a - d * (v - desired[j].v) - k * (x - desired[j].x)
            });
            let axis = turn(theta, &Vector3::x());
            let acc = (command[0] + command[1]) / total;
            // (theta', theta'', beam force on grip 0 minus that on grip 1) at a turn theta.
            let rates = |theta: f64, omega: f64| {
                let rho = arms.map(|r| turn(theta, &r));
                let torque = (rho[0].cross(&command[0]) + rho[1].cross(&command[1])).z;
                let alpha = torque / inertia;
                let on_grip = |j: usize| {
                    let a = acc + alpha * Vector3::z().cross(&rho[j]) - omega * omega * rho[j];
                    m * a - command[j]
                };
                (omega, alpha, on_grip(0) - on_grip(1))
            };
            let mut impulse = Vector3::zeros();
            for _ in 0..fine {
                let (t1, o1, f1) = rates(theta, omega);
                let (t2, o2, f2) = rates(theta + 0.5 * h * t1, omega + 0.5 * h * o1);
                let (t3, o3, f3) = rates(theta + 0.5 * h * t2, omega + 0.5 * h * o2);
                let (t4, o4, f4) = rates(theta + h * t3, omega + h * o3);
                impulse += (f1 + 2.0 * f2 + 2.0 * f3 + f4) * (h / 6.0);
                theta += (t1 + 2.0 * t2 + 2.0 * t3 + t4) * (h / 6.0);
                omega += (o1 + 2.0 * o2 + 2.0 * o3 + o4) * (h / 6.0);
            }
            c += vc * dt + 0.5 * acc * dt * dt;
            vc += acc * dt;
            0.5 * impulse.dot(&axis) / dt
        })
        .collect()
}

#[test]
fn spun_beam_internal_force_converges_to_the_rigid_model_as_the_substeps_grow() {
    // Regression (issue 18): the record took the last substep's joint impulse for the step's
    // force, off the rigid model by 0.073 N of a 1.09 N peak at 4 substeps and growing with them
    // (0.16 N at 8, 0.30 N at 16). The step's mean force converges at first order: 0.043,
    // 0.021, 0.011 N. The beam is spun 90 degrees in 0.6 s (centripetal and tangential loads),
    // the records compared over the turn and 0.1 s after.
    let steps = 700;
    let mut errors = vec![];
    for substeps in [4, 8, 16] {
        let config = SceneConfig {
            solver_iterations: substeps,
            capacity: steps,
            ..SceneConfig::default()
        };
        let (m, dt) = (config.gains.mass[(0, 0)], config.dt);
        let model = spun_internal_force_of_the_rigid_model(&config, steps);
        let mut scene = Scene::new(config.clone(), Timeline::default()).unwrap();
        for i in 0..steps {
            scene.step(&spun(i as f64 * dt, &config.start)).unwrap();
        }
        let rec = scene.records();
        let (mut error, mut peak, mut unbalanced): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for i in 0..steps {
            let r = rec.get(i).unwrap();
            error = error.max((r.internal_force - model[i]).abs());
            peak = peak.max(model[i].abs());
            // The mean force over the step is what moves each grip over the step (for these
            // free point masses the record is computed so; it was the last substep's).
            if let Some(next) = rec.get(i + 1) {
                for k in 0..2 {
                    let balance = m * (next.v[k] - r.v[k]) / dt - r.command[k];
                    unbalanced = unbalanced.max((balance - r.grip_force[k]).norm());
                }
            }
        }
        assert!((1.0..1.2).contains(&peak), "model peak {peak} N");
        assert!(unbalanced < 1e-9, "{substeps} substeps: {unbalanced} N");
        errors.push(error);
    }
    assert!(errors[0] < 0.05, "4 substeps: {} N off", errors[0]);
    for pair in errors.windows(2) {
        assert!(pair[1] < 0.6 * pair[0], "no convergence: {errors:?}");
    }
}

/// Deviation of the recorded force from the exact one, step by step, after a force step at
/// t = 0 with `solver_iterations` substeps: (static stretch, hanging beam).
///
/// Static stretch: set points `Delta` = 3 cm further apart than the beam. The beam is rigid and
/// the set-up symmetric, so nothing moves and the exact internal force is `K Delta / 2` = 2.4 N
/// from the first step on. Hanging beam: gravity on from t = 0 under controlled grips at their
/// set points. With exact joints the grips and the beam fall as one body of mass `m_b + 2 m`
/// under the commands `F = -K z - D z'` held over each step (constant acceleration within it),
/// and Newton for a grip gives the beam's vertical force on it, `m z'' - F`: from `-m m_b g /
/// (m_b + 2 m)` towards `-m_b g / 2`.
fn ring(solver_iterations: usize, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let stretch = stretch_ring(Robot::Point, solver_iterations, steps);
    let config = SceneConfig {
        solver_iterations,
        capacity: steps,
        gravity: gravity(),
        ..SceneConfig::default()
    };
    let (m, d, dt) = (
        config.gains.mass[(0, 0)],
        config.gains.damping[(0, 0)],
        config.dt,
    );
    let beam = config.beam.unwrap().mass;
    let start = config.start.clone();
    let hanging = run_constant(config, Timeline::default(), start.clone(), steps);
    let (mut z, mut v) = (0.0, 0.0);
    let hang = (0..steps)
        .map(|i| {
            let command = -K * z - d * v;
            let a = (2.0 * command - beam * STANDARD_GRAVITY) / (beam + 2.0 * m);
            z += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
            let r = hanging.records().get(i).unwrap();
            (r.grip_force[0].z - (m * a - command)).abs()
        })
        .collect();
    (stretch, hang)
}

/// The static stretch of [`ring`] with `robot` carrying the grips (an arm at rest under a force
/// along the beam stays at rest too: the same exact `K Delta / 2`).
fn stretch_ring(robot: Robot, solver_iterations: usize, steps: usize) -> Vec<f64> {
    let delta = 0.03;
    let config = SceneConfig {
        solver_iterations,
        capacity: steps,
        ..SceneConfig::for_robot(robot)
    };
    let axis = (config.start[1] - config.start[0]).normalize();
    let apart = [-0.5, 0.5].map(|s| axis * (s * delta));
    let desired = [config.start[0] + apart[0], config.start[1] + apart[1]];
    let stretched = run_constant(config, Timeline::default(), desired, steps);
    (0..steps)
        .map(|i| (stretched.records().get(i).unwrap().internal_force - K * delta / 2.0).abs())
        .collect()
}

/// The largest value and the time (ms) after which every value stays at or below `floor`.
fn peak_and_settling(deviation: &[f64], floor: f64, dt: f64) -> (f64, f64) {
    let peak = deviation.iter().cloned().fold(0.0, f64::max);
    let last = deviation.iter().rposition(|&d| d > floor);
    (peak, last.map_or(0.0, |i| (i + 1) as f64 * dt * 1e3))
}

#[test]
#[ignore = "the accuracy table of docs/architecture.md, some seconds in release: cargo test \
            --release --test scene -- --ignored --nocapture accuracy_per_substep_count"]
fn accuracy_per_substep_count() {
    // The rows of the table, and the trends the default rests on: the ring after a force step
    // and the turning beam's error shrink with every doubling of the substeps. The arms have no
    // independent model of the turn (their inertia is the multibody's): their turning force is
    // compared with 32 substeps'.
    let dt = SceneConfig::default().dt;
    let steps = 700;
    let spun_force = |robot: Robot, n: usize| {
        let config = SceneConfig {
            solver_iterations: n,
            capacity: steps,
            ..SceneConfig::for_robot(robot)
        };
        let mut scene = Scene::new(config.clone(), Timeline::default()).unwrap();
        for i in 0..steps {
            scene.step(&spun(i as f64 * dt, &config.start)).unwrap();
        }
        let rec = scene.records();
        (0..steps)
            .map(|i| rec.get(i).unwrap().internal_force)
            .collect::<Vec<_>>()
    };
    let largest_gap = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let arm_reference = spun_force(Robot::lwr(), 32);
    let mut previous = [f64::INFINITY; 5];
    for n in [1, 2, 4, 8, 16] {
        let (stretch, hang) = ring(n, 1000);
        let (peak, settled) = peak_and_settling(&stretch, 0.024, dt);
        let steady = stretch[800..].iter().cloned().fold(0.0, f64::max);
        let (hang_peak, _) = peak_and_settling(&hang, 0.049, dt);
        let config = SceneConfig {
            solver_iterations: n,
            ..SceneConfig::default()
        };
        let model = spun_internal_force_of_the_rigid_model(&config, steps);
        let spun_error = largest_gap(&spun_force(Robot::Point, n), &model);
        let arm = stretch_ring(Robot::lwr(), n, 300);
        let (arm_peak, arm_settled) = peak_and_settling(&arm, 0.024, dt);
        let arm_spun = largest_gap(&spun_force(Robot::lwr(), n), &arm_reference);
        println!(
            "| {n:<2} | {peak:.3} N | {settled:.0} ms | {steady:.1e} N | {hang_peak:.1e} N \
             | {spun_error:.3} N | {arm_peak:.3} N, {arm_settled:.0} ms | {arm_spun:.3} N |"
        );
        let now = [peak, spun_error, arm_peak, steady, arm_spun];
        for (a, b) in now.iter().zip(&previous) {
            assert!(a < b, "{n} substeps: {now:?} after {previous:?}");
        }
        previous = now;
    }
    let peak = arm_reference
        .iter()
        .cloned()
        .fold(0.0, |a: f64, b| a.max(b.abs()));
    println!("arms, 32 substeps: peak internal force of the turn {peak:.3} N");
}

#[test]
fn ring_after_a_force_step_stays_below_its_bound_at_the_default_substeps() {
    // Issue 18: after a force step the solve rings (at 4 substeps the stretch read 3.05 N
    // instead of 2.40 N, for 6 ms): the joints of the light beam between two heavy grips converge
    // over the substeps, one Gauss-Seidel sweep each. The default (8 substeps) is chosen so that
    // the ring stays within 2 % of the force and is gone after 3 steps (docs/architecture.md
    // has the table per substep count).
    let steps = 300;
    let default = SceneConfig::default().solver_iterations;
    assert_eq!(default, 8);
    let (stretch, hang) = ring(default, steps);
    let peak = stretch.iter().cloned().fold(0.0, f64::max);
    assert!(peak < 0.05, "stretch ring {peak} N of 2.4 N");
    let after = stretch[3..].iter().cloned().fold(0.0, f64::max);
    assert!(after < 0.01, "stretch still {after} N off after 3 ms");
    let steady = stretch[steps - 100..].iter().cloned().fold(0.0, f64::max);
    assert!(steady < 1e-4, "stretch steady error {steady} N");
    let hang = hang.iter().cloned().fold(0.0, f64::max);
    assert!(hang < 5e-3, "hanging beam {hang} N off the rigid model");
    // Half the substeps ring ten times as hard: the bound above is the default's, not any run's.
    let (stretch, _) = ring(default / 2, 20);
    let peak = stretch.iter().cloned().fold(0.0, f64::max);
    assert!(peak > 0.5, "4 substeps: ring {peak} N");
}
