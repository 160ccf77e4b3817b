//! Rigid grips (`Grip::Rigid`) against mechanics, not against their own code.
//!
//! Two point bodies, each under the 6-D impedance (translational `K`, rotational `K_R`), weld a
//! rigid beam. At rest the carriers' springs alone hold the beam, so every wrench has a closed
//! form:
//!
//! - squeezing the grips together by `Delta` compresses the beam with `K Delta / 2` (two springs
//!   in series through a rigid link, as with spherical grips);
//! - turning the two desired orientations by `+delta` and `-delta` about the beam axis leaves the
//!   beam still and twists it with `K_R sin(delta)` (the elastic moment `2 K_R eta eps` of an
//!   error of angle `delta` is `K_R sin(delta)` about its axis), a purely internal moment;
//! - a beam whose centre of mass sits `c` off the middle, under gravity: statically
//!   indeterminate, so the grips share force and moment by their compliance. With the grips at
//!   `a`, `b` along the beam from the centre of mass (`a + b = -2c`, `b - a = L`), the beam sinks
//!   by `delta` and tilts by the slope `theta`; minimising
//!   `V = K/2 (delta + theta a)² + K/2 (delta + theta b)² + 2 K_R/2 theta² + m g delta`
//!   (small angles) gives
//!   `theta = (a + b) m g / (K L² + 4 K_R)`, `delta = -(m g / K + theta (a + b)) / 2`,
//!   grip `k` carrying `f_z = K (delta + theta x_k)` and the moment `-K_R theta` about `y`;
//!   and whatever the compliance, the grip wrenches balance the weight exactly (statics).

use coopdmp::grasp::RigidGrasp;
use coopdmp::scene::{
    BeamConfig, DesiredOrientation, Grip, Record, Robot, Scene, SceneConfig, Timeline,
    STANDARD_GRAVITY,
};
use coopdmp::Error;
use nalgebra::{UnitQuaternion, Vector3};

mod rigid_common;
use rigid_common::{at_rest, settle};

const K: f64 = 160.0;

fn rigid(beam: BeamConfig) -> SceneConfig {
    SceneConfig {
        beam: Some(beam),
        grip: Grip::Rigid,
        ..SceneConfig::default()
    }
}

/// The last record's grip wrenches, flat (`[f0, m0, f1, m1]`).
fn wrenches(r: &Record) -> Vec<f64> {
    let pose = r.pose.as_ref().unwrap();
    (0..2)
        .flat_map(|k| {
            r.grip_force[k]
                .iter()
                .chain(pose.grip_moment[k].iter())
                .copied()
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn squeezed_rigid_grips_compress_the_beam_with_k_delta_over_two() {
    let config = rigid(BeamConfig::default());
    let start = config.start.clone();
    let delta = 0.02;
    let x = [
        start[0] + Vector3::x() * delta / 2.0,
        start[1] - Vector3::x() * delta / 2.0,
    ];
    let identity = [UnitQuaternion::identity(); 2];
    let scene = settle(config, &x, &identity, 8000);
    let r = scene.latest().unwrap();
    let expected = K * delta / 2.0;
    let pose = r.pose.as_ref().unwrap();
    assert!(
        (pose.internal_force - expected).abs() < 1e-6 * expected,
        "internal force {} vs K Delta / 2 = {expected}",
        pose.internal_force
    );
    assert!(pose.internal_moment < 1e-8, "{}", pose.internal_moment);
    let grasp = RigidGrasp::new(&[scene.position(0), scene.position(1)], None).unwrap();
    let pair = grasp.pair_internal(&wrenches(&r)).unwrap();
    // Compression: the beam pushes the grips apart.
    assert!(
        (pair.axial_force + expected).abs() < 1e-6 * expected,
        "{pair:?}"
    );
    assert!(pair.twist.abs() < 1e-8, "{pair:?}");
    // The scene's own internal force (the axial split) agrees.
    assert!((r.internal_force + expected).abs() < 1e-6 * expected);
}

#[test]
fn opposed_desired_orientations_twist_the_beam_with_k_r_sin_delta() {
    let config = rigid(BeamConfig::default());
    let k_r = config.rotation.stiffness;
    let start = config.start.clone();
    let delta = 0.3;
    let q = [
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), delta),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -delta),
    ];
    let scene = settle(config, &start, &q, 8000);
    let r = scene.latest().unwrap();
    let expected = k_r * delta.sin();
    let pose = r.pose.as_ref().unwrap();
    // By symmetry the beam and both carriers stay unturned, in place.
    let beam = scene.object_rotation().unwrap();
    assert!(beam.angle() < 1e-9, "beam turned by {}", beam.angle());
    for k in 0..2 {
        assert!(scene.orientation(k).angle() < 1e-9);
        assert!((scene.position(k) - start[k]).norm() < 1e-9);
    }
    // The object holds carrier 0 back against its spring: -K_R sin(delta) about x.
    assert!(
        (pose.grip_moment[0].x + expected).abs() < 1e-6 * expected,
        "{:?}",
        pose.grip_moment[0]
    );
    assert!((pose.grip_moment[1].x - expected).abs() < 1e-6 * expected);
    assert!(
        (pose.internal_moment - expected).abs() < 1e-6 * expected,
        "internal moment {} vs K_R sin(delta) = {expected}",
        pose.internal_moment
    );
    assert!(pose.internal_force < 1e-8, "{}", pose.internal_force);
    let grasp = RigidGrasp::new(&[scene.position(0), scene.position(1)], None).unwrap();
    let pair = grasp.pair_internal(&wrenches(&r)).unwrap();
    assert!((pair.twist + expected).abs() < 1e-6 * expected, "{pair:?}");
    assert!(pair.bending.norm() < 1e-8 && pair.axial_force.abs() < 1e-8);
}

#[test]
fn off_centre_load_is_shared_as_the_compliance_closed_form_says() {
    let (mass, c) = (1.0, 0.1);
    let beam = BeamConfig {
        mass,
        center_of_mass: c,
        ..BeamConfig::default()
    };
    let config = SceneConfig {
        gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        ..rigid(beam)
    };
    let k_r = config.rotation.stiffness;
    let start = config.start.clone();
    let weight = mass * STANDARD_GRAVITY;
    let scene = settle(config, &start, &[UnitQuaternion::identity(); 2], 10_000);
    let r = scene.latest().unwrap();
    let pose = r.pose.as_ref().unwrap();

    // Grips along the beam measured from the centre of mass.
    let length = beam.length;
    let (a, b) = (-length / 2.0 - c, length / 2.0 - c);
    let theta = (a + b) * weight / (K * length * length + 4.0 * k_r);
    let sink = -(weight / K + theta * (a + b)) / 2.0;

    // The beam's pose: sunk by `sink`, tilted by the slope `theta` (a turn of -theta about y).
    let center = scene.beam_center().unwrap();
    let rest_center = Vector3::new(c, 0.0, 0.0);
    assert!(
        ((center - rest_center).z - sink).abs() < 0.01 * sink.abs(),
        "sank {} vs {sink}",
        (center - rest_center).z
    );
    let (_, pitch, _) = scene.object_rotation().unwrap().euler_angles();
    assert!(
        (pitch + theta).abs() < 0.01 * theta.abs(),
        "pitch {pitch} vs -theta = {}",
        -theta
    );
    // Each grip's share of force and moment.
    for (k, x_k) in [a, b].into_iter().enumerate() {
        let f = K * (sink + theta * x_k);
        assert!(
            (r.grip_force[k].z - f).abs() < 0.01 * weight,
            "grip {k}: f_z {} vs {f}",
            r.grip_force[k].z
        );
        let m = -k_r * theta;
        assert!(
            (pose.grip_moment[k].y - m).abs() < 0.01 * m.abs(),
            "grip {k}: m_y {} vs {m}",
            pose.grip_moment[k].y
        );
    }
    // Statics, exact whatever the compliance: the grips' wrenches, moved to the centre of mass,
    // are the weight's (minus: they are the object's on the grips).
    let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
    for k in 0..2 {
        let lever = scene.position(k) - center;
        force += r.grip_force[k];
        moment += pose.grip_moment[k] + lever.cross(&r.grip_force[k]);
    }
    assert!(
        (force - Vector3::new(0.0, 0.0, -weight)).norm() < 1e-6 * weight,
        "{force:?}"
    );
    assert!(moment.norm() < 1e-6 * weight * length, "{moment:?}");
    // The load is shared unevenly: the grip nearer the centre of mass carries more.
    assert!(r.grip_force[1].z < r.grip_force[0].z);
}

#[test]
fn grip_wrenches_move_the_beam_by_newton_euler_while_it_lifts_and_turns() {
    // A lift with a turn about the vertical; the beam's own momentum balance (its acceleration
    // from the recorded centre, second differences) must match the wrenches the grips report.
    let beam = BeamConfig::default();
    let config = SceneConfig {
        gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        ..rigid(beam)
    };
    let start = config.start.clone();
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let (dt, steps) = (1e-3, 1500);
    let mut centers = vec![scene.beam_center().unwrap()];
    let mut forces = Vec::new();
    for i in 0..steps {
        let t = i as f64 * dt;
        // Smooth in time: s goes 0 -> 1 over 1.5 s with zero end rates.
        let s = |t: f64| {
            let u = (t / 1.5).min(1.0);
            u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
        };
        let angle = std::f64::consts::FRAC_PI_2 * s(t);
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
        let lift = Vector3::z() * 0.2 * s(t);
        let x: Vec<_> = start.iter().map(|p| turn * p + lift).collect();
        let o = [DesiredOrientation::at_rest(turn); 2];
        scene.step_pose(&at_rest(&x), &o).unwrap();
        centers.push(scene.beam_center().unwrap());
        let r = scene.latest().unwrap();
        forces.push(r.grip_force[0] + r.grip_force[1]);
    }
    let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for i in 1..steps - 1 {
        let accel = (centers[i + 1] - 2.0 * centers[i] + centers[i - 1]) / (dt * dt);
        // The beam feels the grips' reactions and its weight.
        let expected = -forces[i] + beam.mass * g;
        worst = worst.max((beam.mass * accel - expected).norm());
        peak = peak.max((beam.mass * accel).norm());
    }
    assert!(peak > 0.1, "the beam barely moved: {peak} N");
    println!("Newton-Euler: worst {worst} N of a {peak} N peak");
    assert!(
        worst < 0.01 * peak,
        "Newton-Euler off by {worst} N (peak {peak})"
    );
}

#[test]
fn rigid_grips_refuse_what_they_cannot_do() {
    let config = rigid(BeamConfig::default());
    let start = config.start.clone();
    // A hold.
    let mut timeline = Timeline::default();
    timeline.hold(1, 0.5, 1.0).unwrap();
    match Scene::new(config.clone(), timeline) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "timeline"),
        other => panic!("{:?}", other.err()),
    }
    // No object.
    let loose = SceneConfig {
        grip: Grip::Rigid,
        ..SceneConfig::without_beam(start.clone())
    };
    assert!(Scene::new(loose, Timeline::default()).is_err());
    // Arms without a beam (arms grip a beam, tests/rigid_arms.rs).
    let arms = SceneConfig {
        grip: Grip::Rigid,
        beam: None,
        ..SceneConfig::for_robot(Robot::lwr())
    };
    match Scene::new(arms, Timeline::default()) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "grip"),
        other => panic!("{:?}", other.err()),
    }
    // A load outside the grips.
    let outside = rigid(BeamConfig {
        center_of_mass: 0.25,
        ..BeamConfig::default()
    });
    match Scene::new(outside, Timeline::default()) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "beam.center_of_mass"),
        other => panic!("{:?}", other.err()),
    }
    // Bad desired orientations: nothing is stepped.
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let desired = at_rest(&start);
    let mut bad = [DesiredOrientation::default(); 2];
    bad[1].omega.y = f64::NAN;
    match scene.step_pose(&desired, &bad) {
        Err(Error::InvalidArgument { name, .. }) => assert!(name.starts_with("orientations[1]")),
        other => panic!("{other:?}"),
    }
    assert!(scene.step_pose(&desired, &bad[..1]).is_err());
    assert_eq!(scene.steps(), 0);
    // A spherical scene has no orientations to take.
    let mut spherical = Scene::new(SceneConfig::default(), Timeline::default()).unwrap();
    match spherical.step_pose(&desired, &[DesiredOrientation::default(); 2]) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "orientations"),
        other => panic!("{other:?}"),
    }
    spherical.step(&desired).unwrap();
    assert!(spherical.latest().unwrap().pose.is_none());
    assert!(spherical.desired_orientations().is_empty());
}

#[test]
fn rigid_runs_are_deterministic_and_keep_their_orientations_between_steps() {
    let config = rigid(BeamConfig::default());
    let start = config.start.clone();
    let q = [UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2); 2];
    let run = || {
        let mut scene = Scene::new(config.clone(), Timeline::default()).unwrap();
        let o = q.map(DesiredOrientation::at_rest);
        scene.step_pose(&at_rest(&start), &o).unwrap();
        // Plain steps keep tracking the last desired orientations.
        for _ in 0..6000 {
            scene.step(&at_rest(&start)).unwrap();
        }
        scene
    };
    let (a, b) = (run(), run());
    assert_eq!(a.records(), b.records());
    assert_eq!(a.desired_orientations()[1].q, q[1]);
    let moment = a.records().internal_moment().unwrap();
    assert_eq!(moment.len(), 6001);
    // The carriers turn the beam towards their desired orientation against their positions'
    // springs, whose grips it swings sideways: at rest `2 K_R sin(0.2 - phi) = 2 K r² sin(phi)`
    // (`r` = 0.25 m, each grip's spring pulling it back along the chord), solved by bisection.
    let (k_r, r) = (config.rotation.stiffness, 0.25);
    let balance = |phi: f64| 2.0 * k_r * (0.2 - phi).sin() - 2.0 * K * r * r * phi.sin();
    let (mut lo, mut hi) = (0.0, 0.2);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if balance(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let turned = a.orientation(0).angle();
    assert!(
        (turned - lo).abs() < 0.01 * lo,
        "turned by {turned}, statics say {lo}"
    );
}
