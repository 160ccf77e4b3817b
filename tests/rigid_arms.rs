//! The 7-DoF arms holding the beam rigidly (`Grip::Rigid` with `Robot::Arm`), against
//! mechanics: the same closed forms as the point carriers of `tests/rigid_grip.rs` where the
//! arms' own dynamics drop out at rest (a torque-controlled arm at rest exerts on its grip
//! exactly the wrench its law commands, `J^T` being of full rank and the posture torques in its
//! dynamically consistent null space), and the beam's own momentum balance while it moves.

use coopdmp::scene::{
    BeamConfig, DesiredOrientation, Grip, Robot, Scene, SceneConfig, Timeline, STANDARD_GRAVITY,
};
use nalgebra::{UnitQuaternion, Vector3};

mod rigid_common;
use rigid_common::{at_rest, settle};

fn arms(gravity: bool) -> SceneConfig {
    SceneConfig {
        grip: Grip::Rigid,
        gravity: if gravity {
            Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)
        } else {
            Vector3::zeros()
        },
        ..SceneConfig::for_robot(Robot::lwr())
    }
}

/// The elastic moment the rotational spring exerts for the measured orientation of carrier `k`
/// (N m, world): what the object must hold it back with at rest.
fn spring_moment(scene: &Scene, k: usize, desired: &UnitQuaternion<f64>) -> Vector3<f64> {
    scene
        .config()
        .rotation
        .elastic_moment(desired, &scene.orientation(k))
}

#[test]
fn arms_twisting_their_rigid_grips_against_each_other_hold_the_beam_with_k_r_sin_delta() {
    // Each arm turns its desired grip orientation by +-delta about the beam axis: the beam
    // stays (nearly) put and each grip is held back by K_R sin(delta). The fixed joints are
    // rapier's soft constraints, solved once per substep: under the 0.47 N m twist the first
    // joint gives by 0.79 mrad and stays there (a static offset, not a drift: the same after 2
    // and 6 s), so the twist is K_R sin(delta) to 0.2 %, and the read-out equals the spring's
    // moment at the measured orientations to 1e-6.
    let config = arms(false);
    let k_r = config.rotation.stiffness;
    let start = config.start.clone();
    let scene = Scene::new(config.clone(), Timeline::default()).unwrap();
    let q0 = [scene.orientation(0), scene.orientation(1)];
    let beam0 = scene.object_rotation().unwrap();
    let delta = 0.3;
    let axis = Vector3::x_axis();
    let q = [
        UnitQuaternion::from_axis_angle(&axis, delta) * q0[0],
        UnitQuaternion::from_axis_angle(&axis, -delta) * q0[1],
    ];
    let expected = k_r * delta.sin();
    let mut slips = Vec::new();
    for steps in [2000, 6000] {
        let scene = settle(config.clone(), &start, &q, steps);
        let r = scene.latest().unwrap();
        let pose = r.pose.as_ref().unwrap();
        for k in 0..2 {
            let spring = spring_moment(&scene, k, &q[k]);
            let read = pose.grip_moment[k];
            assert!(
                (read + spring).norm() < 1e-6 * expected,
                "grip {k}: read {read:?}, spring {spring:?}"
            );
            let sign = if k == 0 { -1.0 } else { 1.0 };
            assert!(
                (read.x - sign * expected).abs() < 2e-3 * expected,
                "grip {k}: {read:?} vs K_R sin(delta) = {expected}"
            );
            assert!((read - Vector3::x() * read.x).norm() < 1e-8);
            assert!(r.grip_force[k].norm() < 1e-6, "{:?}", r.grip_force[k]);
        }
        assert!((pose.internal_moment - expected).abs() < 2e-3 * expected);
        let beam = scene.object_rotation().unwrap();
        assert!((beam * beam0.inverse()).angle() < 1e-3);
        let slip = (beam0.inverse() * q0[0]) * (beam.inverse() * scene.orientation(0)).inverse();
        slips.push(slip.angle());
    }
    assert!(slips[0] < 1e-3, "{slips:?}");
    assert!(
        (slips[1] - slips[0]).abs() < 1e-9,
        "the joint drifts: {slips:?}"
    );
}

#[test]
fn arms_holding_an_off_centre_beam_rigidly_balance_its_weight_and_share_it_by_compliance() {
    // The closed form of tests/rigid_grip.rs: at rest a torque-controlled arm exerts exactly
    // its commanded wrench (K e, K_R's moment), so the two arms are the point carriers'
    // springs: theta = (a + b) m g / (K L² + 4 K_R). The joints' own compliance (module
    // test above: 1.7 mrad per N m) is 0.3 % of 1 / K_R; 1 % here. And whatever the compliance,
    // statics: the grip wrenches balance the weight and its moment about the centre of mass.
    let beam = BeamConfig {
        center_of_mass: 0.1,
        ..BeamConfig::default()
    };
    let config = SceneConfig {
        beam: Some(beam),
        ..arms(true)
    };
    let (k, k_r) = (config.gains.stiffness[(0, 0)], config.rotation.stiffness);
    let start = config.start.clone();
    let scene = Scene::new(config.clone(), Timeline::default()).unwrap();
    let q0 = [scene.orientation(0), scene.orientation(1)];
    let scene = settle(config, &start, &q0, 6000);
    let r = scene.latest().unwrap();
    let pose = r.pose.as_ref().unwrap();
    let weight = Vector3::new(0.0, 0.0, -beam.mass * STANDARD_GRAVITY);
    let total: Vector3<f64> = r.grip_force.iter().sum();
    assert!((total - weight).norm() < 1e-5 * weight.norm(), "{total:?}");
    let center = scene.beam_center().unwrap();
    let moment: Vector3<f64> = (0..2)
        .map(|i| (scene.position(i) - center).cross(&r.grip_force[i]) + pose.grip_moment[i])
        .sum();
    assert!(moment.norm() < 1e-5 * weight.norm(), "{moment:?}");
    // Grips at a and b from the centre of mass along the beam (x).
    let (a, b) = (
        -beam.length / 2.0 - beam.center_of_mass,
        beam.length / 2.0 - beam.center_of_mass,
    );
    let mg = beam.mass * STANDARD_GRAVITY;
    let theta = (a + b) * mg / (k * beam.length * beam.length + 4.0 * k_r);
    let delta = -(mg / k + theta * (a + b)) / 2.0;
    for (i, x) in [a, b].into_iter().enumerate() {
        // The grip carries f_z = K (delta + theta x): the beam's push on it is its negative.
        let f = -k * (delta + theta * x);
        assert!(
            (r.grip_force[i].z + f).abs() < 1e-2 * mg,
            "grip {i}: {} vs {}",
            r.grip_force[i].z,
            -f
        );
        let m = pose.grip_moment[i].y;
        assert!(
            (m + k_r * theta).abs() < 1e-2 * (k_r * theta).abs(),
            "grip {i}: moment {m} vs -K_R theta = {}",
            -k_r * theta
        );
    }
}

#[test]
fn the_arms_grip_wrenches_move_the_rigidly_held_beam_by_newton_euler() {
    // A lift with a turn of 45 degrees about the vertical: the beam's linear momentum
    // balance (from its velocity before and after each step) must match the grips' reactions
    // read from the fixed joints' impulses to rounding, and its angular one (the change of
    // R I R^T w, about the centre) to the first order of the step.
    let beam = BeamConfig::default();
    let config = arms(true);
    let start = config.start.clone();
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let q0 = [scene.orientation(0), scene.orientation(1)];
    let middle = (start[0] + start[1]) / 2.0;
    let (dt, steps) = (1e-3, 1500);
    let mut velocities = vec![scene.object_velocity().unwrap()];
    let mut rotations = vec![scene.object_rotation().unwrap()];
    let mut wrenches = Vec::new();
    for i in 0..steps {
        let t = i as f64 * dt;
        let s = |t: f64| {
            let u = (t / 1.5).min(1.0);
            u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
        };
        let angle = std::f64::consts::FRAC_PI_2 * 0.5 * s(t);
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
        let lift = Vector3::z() * 0.1 * s(t);
        let x: Vec<_> = start
            .iter()
            .map(|p| middle + turn * (p - middle) + lift)
            .collect();
        let o = q0.map(|q| DesiredOrientation::at_rest(turn * q));
        let c = scene.beam_center().unwrap();
        scene.step_pose(&at_rest(&x), &o).unwrap();
        velocities.push(scene.object_velocity().unwrap());
        rotations.push(scene.object_rotation().unwrap());
        let r = scene.latest().unwrap();
        let pose = r.pose.as_ref().unwrap();
        let force: Vector3<f64> = r.grip_force.iter().sum();
        // About the centre at the step's start (the grips' positions of the record).
        let moment: Vector3<f64> = (0..2)
            .map(|k| (r.x[k] - c).cross(&r.grip_force[k]) + pose.grip_moment[k])
            .sum();
        wrenches.push((force, moment));
    }
    let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    let inertia = beam.principal_inertia();
    let momentum = |i: usize| {
        let (r, w) = (rotations[i], velocities[i].1);
        r * inertia.component_mul(&(r.inverse() * w))
    };
    let (mut worst, mut peak, mut worst_m, mut peak_m): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..steps {
        let change = beam.mass * (velocities[i + 1].0 - velocities[i].0) / dt;
        let expected = -wrenches[i].0 + beam.mass * g;
        worst = worst.max((change - expected).norm());
        peak = peak.max(change.norm());
        let change = (momentum(i + 1) - momentum(i)) / dt;
        worst_m = worst_m.max((change + wrenches[i].1).norm());
        peak_m = peak_m.max(change.norm());
    }
    println!("force: worst {worst} N of {peak} N; moment: worst {worst_m} of {peak_m} N m");
    assert!(peak > 0.1, "the beam barely moved: {peak} N");
    assert!(worst < 1e-9 * peak, "Newton off by {worst} N (peak {peak})");
    assert!(peak_m > 1e-3, "the beam barely turned: {peak_m} N m");
    assert!(
        worst_m < 0.02 * peak_m,
        "Euler off by {worst_m} N m (peak {peak_m})"
    );
}
