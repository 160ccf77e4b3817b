//! The articulated arms (`Robot::Arm`) against the mechanics the Cartesian impedance promises.
//!
//! An arm is not a point mass: it has 16 kg of links, a configuration-dependent apparent mass,
//! joint limits and gravity on every link. What must still hold, whatever the implementation:
//! at rest a constant force at the flange deflects it by `K^-1 F` (the null-space and
//! orientation terms make no force at the grip at equilibrium); with gravity compensation and a
//! set point where the flange is, nothing moves; the joints stay inside their limits however
//! hard the flange is pulled; a DMP path is tracked with the error the impedance law predicts
//! (none without disturbance, `K^-1 F` under a push); a beam hanging between the flanges loads
//! them with its weight; and a run is the same to the bit when repeated.

use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::formation::Formation;
use coopdmp::scene::{
    arm_points, run_experiment, ArmConfig, ArmModel, BeamConfig, CouplingSource, DesiredState,
    Records, Robot, Scene, SceneConfig, Timeline, ARM_JOINTS, STANDARD_GRAVITY,
};
use coopdmp::team::{Cooperation, Team};
use nalgebra::Vector3;

const K: f64 = 160.0;

fn gravity() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)
}

/// The default scene (0.5 m beam along x) with arms, gravity on or off, beam or none.
fn arms(beam: Option<BeamConfig>, gravity_on: bool) -> SceneConfig {
    SceneConfig {
        robot: Robot::lwr(),
        beam,
        gravity: if gravity_on {
            gravity()
        } else {
            Vector3::zeros()
        },
        ..SceneConfig::for_robot(Robot::lwr())
    }
}

fn hold_set_point(config: SceneConfig, timeline: Timeline, steps: usize) -> Scene {
    let desired = config
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect::<Vec<_>>();
    let mut scene = Scene::new(config, timeline).unwrap();
    for _ in 0..steps {
        scene.step(&desired).unwrap();
    }
    scene
}

fn position(records: &Records, k: usize, i: usize) -> Vector3<f64> {
    Vector3::from_column_slice(&records.position(k)[3 * i..3 * i + 3])
}

#[test]
fn the_rest_posture_puts_each_flange_on_its_start_position() {
    let config = arms(Some(BeamConfig::default()), false);
    let scene = Scene::new(config.clone(), Timeline::default()).unwrap();
    for k in 0..2 {
        let x = scene.positions()[k];
        assert!((x - config.start[k]).norm() < 1e-12, "arm {k} at {x}");
        let q = scene.joint_angles(k).unwrap();
        let rest: Vec<f64> = ArmConfig::default()
            .rest_posture
            .iter()
            .map(|&a| q0(a, &q))
            .collect();
        assert_eq!(q, rest);
    }
    assert!(Scene::new(SceneConfig::default(), Timeline::default())
        .unwrap()
        .joint_angles(0)
        .is_none());
}

/// `a` where the read-back angle is within rounding of it (the multibody integrates the rest
/// posture as one displacement), so `assert_eq!` compares postures, not rounding.
fn q0(a: f64, q: &[f64]) -> f64 {
    q.iter()
        .copied()
        .find(|b| (a - b).abs() < 1e-12)
        .unwrap_or(a)
}

#[test]
fn with_gravity_compensation_and_no_command_the_arm_holds_still() {
    // Gravity pulls on 16 kg of links per arm; the controller's g(q) must carry all of it.
    let config = arms(None, true);
    let start = config.start.clone();
    let scene = hold_set_point(config, Timeline::default(), 2000);
    for k in 0..2 {
        let drift = (scene.positions()[k] - start[k]).norm();
        assert!(drift < 1e-5, "arm {k} drifted {drift} m");
        let q = scene.joint_angles(k).unwrap();
        let rest = ArmConfig::default().rest_posture;
        for i in 0..ARM_JOINTS {
            assert!((q[i] - rest[i]).abs() < 1e-4, "arm {k} joint {i}: {}", q[i]);
        }
    }
    assert!(
        scene.kinetic_energy() < 1e-9,
        "{} J",
        scene.kinetic_energy()
    );
}

#[test]
fn a_static_force_at_the_flange_deflects_it_by_f_over_k() {
    // Each axis in turn, on arm 0, with gravity on: 10 N gives 6.25 cm at K = 160 N/m.
    for axis in 0..3 {
        let mut force = Vector3::zeros();
        force[axis] = 10.0;
        let config = arms(None, true);
        let start = config.start.clone();
        let mut timeline = Timeline::default();
        timeline.push(0, 0.0, 100.0, force).unwrap();
        let scene = hold_set_point(config, timeline, 4000);
        let deflection = scene.positions()[0] - start[0];
        let expected = force / K;
        assert!(
            (deflection - expected).norm() < 0.05 * expected.norm(),
            "axis {axis}: {deflection} vs {expected}"
        );
        // The other arm does not notice.
        assert!((scene.positions()[1] - start[1]).norm() < 1e-5);
    }
}

/// Arm 0 pulled for 3 s towards a set point far behind and below its base, so that the
/// controller drives it into its limits (the elbow folds up and the shoulder leans back) and
/// keeps pulling. Returns the smallest margin `limit_i - |q_i|` (rad) seen over the run, over
/// all joints; negative means past a limit.
fn closest_to_a_limit(arm: &ArmConfig, substeps: usize) -> f64 {
    let config = SceneConfig {
        robot: Robot::Arm(arm.clone()),
        solver_iterations: substeps,
        ..arms(None, true)
    };
    let mut desired = config
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect::<Vec<_>>();
    desired[0].x += Vector3::new(-2.0, 0.0, -1.5);
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let mut closest = f64::INFINITY;
    for _ in 0..3000 {
        scene.step(&desired).unwrap();
        let q = scene.joint_angles(0).unwrap();
        for i in 0..ARM_JOINTS {
            closest = closest.min(arm.model.joints[i].upper - q[i].abs());
        }
    }
    closest
}

#[test]
fn joint_limits_are_never_passed() {
    // With the controller's guard no joint reaches its mechanical stop, at the arms' default
    // 2 substeps and at 4, yet the pull takes a joint into the guard band.
    let arm = ArmConfig::default();
    for substeps in [2, 4] {
        let closest = closest_to_a_limit(&arm, substeps);
        assert!(
            closest > 0.0,
            "{substeps} substeps: {closest} rad past a limit"
        );
        assert!(
            closest < arm.limit_band,
            "{substeps} substeps: no joint came into the guard band: {closest} rad"
        );
    }
}

#[test]
fn without_the_guard_the_stop_alone_lets_a_joint_through_by_speed_times_substep() {
    // The reason for the guard: rapier's limit rows engage only once a joint is past its
    // limit, so the same pull without the guard ends past the limit, by more with longer
    // substeps; rapier's stop still catches it within a fraction of a degree.
    let arm = ArmConfig {
        limit_band: 0.0,
        ..ArmConfig::default()
    };
    let (two, four) = (closest_to_a_limit(&arm, 2), closest_to_a_limit(&arm, 4));
    assert!(
        two < four && four < 0.0,
        "2 substeps {two} rad, 4 substeps {four} rad"
    );
    assert!(two > -1e-2, "{two} rad");
}

#[test]
fn an_out_of_reach_set_point_stretches_the_arm_without_diverging() {
    // Regression (the paper's Fig. 6 carry run with arms diverged to NaN): a set point 1.5 m
    // beyond the reach pulls the arm straight, where the operational-space inertia blows up.
    // The controller must drop those terms there and stay finite, ending stretched towards it.
    let config = arms(None, true);
    let start = config.start.clone();
    let mut desired = config
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect::<Vec<_>>();
    desired[0].x.x += 1.5;
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    for _ in 0..3000 {
        scene.step(&desired).unwrap();
    }
    let moved = scene.positions()[0].x - start[0].x;
    assert!(moved > 0.2 && moved < 0.5, "{moved} m");
    assert!(
        scene.velocities()[0].norm() < 0.05,
        "{}",
        scene.velocities()[0]
    );
}

/// A discrete DMP in the plane from `start` to `goal` (straight, no forcing term).
fn dmp(start: [f64; 2], goal: [f64; 2]) -> DiscreteDmp {
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        n_basis: 10,
        ..DiscreteParams::default()
    })
    .unwrap();
    dmp.reset(Some(&start), Some(&goal), None).unwrap();
    dmp
}

/// The carrying motion of the paper's Fig. 3 and of `tests/experiment.rs`: two grips 0.5 m
/// apart along y move 0.6 m in +x (about 1 s), without a beam or with one, optionally with a
/// push on arm 1.
fn carry(robot: Robot, beam: Option<BeamConfig>, push: Option<Vector3<f64>>) -> Records {
    let substeps = robot.default_solver_iterations();
    carry_with(robot, beam, push, substeps)
}

/// [`carry`] with `substeps` solver substeps per step.
fn carry_with(
    robot: Robot,
    beam: Option<BeamConfig>,
    push: Option<Vector3<f64>>,
    substeps: usize,
) -> Records {
    let config = SceneConfig {
        robot,
        beam,
        gravity: gravity(),
        start: vec![Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)],
        solver_iterations: substeps,
        ..SceneConfig::default()
    };
    let dmps = [dmp([0.0, 0.0], [0.6, 0.0]), dmp([0.0, 0.5], [0.6, 0.5])];
    let formation = Formation::from_positions(&[0.6, 0.0, 0.6, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    let team = Team::new(
        &dmps,
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap();
    let mut timeline = Timeline::default();
    if let Some(force) = push {
        timeline.push(1, 0.0, 10.0, force).unwrap();
    }
    run_experiment(config, timeline, team, CouplingSource::Planned, 3.0)
        .unwrap()
        .0
}

#[test]
fn two_substeps_agree_with_eight_and_the_error_halves_with_each_doubling() {
    // The arms' default of 2 substeps is converged for what the experiments measure: the carry
    // of the beam under a 20 N push along it (internal force about 10.6 N) at 2 and 4 substeps
    // against 8. The differences shrink at first order, as rapier's substepping does.
    let push = Some(Vector3::new(0.0, 20.0, 0.0));
    let run = |substeps| carry_with(Robot::lwr(), Some(BeamConfig::default()), push, substeps);
    let reference = run(8);
    let rms = |f: &dyn Fn(usize) -> f64| {
        ((0..reference.len()).map(|i| f(i).powi(2)).sum::<f64>() / reference.len() as f64).sqrt()
    };
    let force = reference.internal_force();
    let scale = rms(&|i| force[i]);
    assert!((scale - 10.6).abs() < 0.5, "{scale} N");
    let errors = [2, 4].map(|substeps| {
        let r = run(substeps);
        let mut position_error = 0.0_f64;
        for i in 0..r.len() {
            for k in 0..2 {
                let d = (position(&r, k, i) - position(&reference, k, i)).norm();
                position_error = position_error.max(d);
            }
        }
        let force_error = rms(&|i| r.internal_force()[i] - force[i]);
        (position_error, force_error)
    });
    let [(x2, f2), (x4, f4)] = errors;
    assert!(x2 < 2e-3, "2 substeps: grips {x2} m off");
    assert!(
        f2 < 0.05 * scale,
        "2 substeps: internal force {f2} N rms off"
    );
    assert!(x2 / x4 > 1.5 && f2 / f4 > 1.5, "{x2} {x4} m, {f2} {f4} N");
    assert!(f2 / f4 < 3.0, "not first order: {f2} {f4} N");
}

fn tracking_error(r: &Records, k: usize, i: usize) -> Vector3<f64> {
    position(r, k, i) - Vector3::from_column_slice(&r.desired_position(k)[3 * i..3 * i + 3])
}

#[test]
fn an_arm_tracks_a_dmp_path_with_the_error_the_impedance_predicts() {
    // The closed loop is eq (11) with the arm's own inertia, Lambda e'' + D e' + K e = zeta: it
    // predicts no error along an undisturbed path, even at this DMP's 2.7 m/s and 27 m/s² peak.
    // What remains (< 1 mm, as small as the point model's one-step lag) comes from the
    // finite-difference J' and from Lambda changing within a step.
    let free = carry(Robot::lwr(), None, None);
    let moved = position(&free, 0, free.len() - 1) - position(&free, 0, 0);
    assert!(
        (moved.x - 0.6).abs() < 0.01,
        "the arm did not carry: {moved}"
    );
    let worst = (0..free.len())
        .map(|i| tracking_error(&free, 0, i).norm())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "tracking error {worst} m");
    // A constant push on the moving arm adds the static deflection K^-1 F once the motion has
    // settled (the planned coupling keeps the plans blind to it).
    let force = Vector3::new(0.0, 0.0, 8.0);
    let pushed = carry(Robot::lwr(), None, Some(force));
    let e = tracking_error(&pushed, 1, pushed.len() - 1);
    assert!((e - force / K).norm() < 0.05 * force.norm() / K, "{e}");
}

#[test]
fn the_beam_hanging_between_two_arms_shows_its_weight_in_the_grip_forces() {
    let beam = BeamConfig {
        mass: 2.0,
        ..BeamConfig::default()
    };
    let scene = hold_set_point(arms(Some(beam), true), Timeline::default(), 3000);
    let weight = beam.mass * STANDARD_GRAVITY;
    for i in 2900..3000 {
        let r = scene.records().get(i).unwrap();
        let (f0, f1) = (r.grip_force[0], r.grip_force[1]);
        assert!(
            (f0.z + f1.z + weight).abs() < 0.01 * weight,
            "sum {} vs -{weight}",
            f0.z + f1.z
        );
        assert!((f0.z - f1.z).abs() < 0.01 * weight, "{f0} vs {f1}");
        assert!((f0 + f1).xy().norm() < 0.01 * weight);
    }
    // Each grip sags by its share of the weight over K.
    let sag = scene.positions()[0].z - SceneConfig::default().start[0].z;
    let expected = -weight / 2.0 / K;
    assert!(
        (sag - expected).abs() < 0.05 * expected.abs(),
        "{sag} vs {expected}"
    );
}

#[test]
fn grips_pulling_a_rigid_beam_apart_stretch_it_with_k_delta_over_2() {
    // Two springs in series through a rigid beam: set points 2 cm further apart than the beam
    // give a tension of K * 0.02 / 2 = 1.6 N, measured through the beam's joints on the flanges.
    let config = arms(Some(BeamConfig::default()), true);
    let delta = 0.02;
    let mut desired = config
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect::<Vec<_>>();
    desired[0].x.x -= delta / 2.0;
    desired[1].x.x += delta / 2.0;
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    for _ in 0..3000 {
        scene.step(&desired).unwrap();
    }
    let tension = scene.latest().unwrap().internal_force;
    let expected = K * delta / 2.0;
    assert!(
        (tension - expected).abs() < 0.02 * expected,
        "{tension} N vs {expected} N"
    );
}

#[test]
fn the_robot_is_chosen_by_name() {
    assert_eq!(Robot::from_name("point").unwrap(), Robot::Point);
    assert_eq!(Robot::from_name("lwr").unwrap(), Robot::lwr());
    assert_eq!(Robot::lwr().name(), "lwr");
    let err = Robot::from_name("kuka").unwrap_err();
    assert_eq!(
        err.to_string(),
        "robot: expected \"point\" or \"lwr\", got kuka"
    );
}

#[test]
fn bad_arm_configurations_are_refused_with_the_field_named() {
    let mut arm = ArmConfig::default();
    arm.rest_posture[3] = 2.5;
    let config = SceneConfig {
        robot: Robot::Arm(arm),
        ..SceneConfig::default()
    };
    let err = Scene::new(config, Timeline::default()).err().unwrap();
    assert!(err.to_string().starts_with("arm.rest_posture[3]"), "{err}");
    let guards = [
        ("arm.limit_band", -0.1, 10.0),
        ("arm.limit_band", 2.1, 10.0),
        ("arm.limit_band", f64::NAN, 10.0),
        ("arm.limit_frequency", 0.1, 0.0),
        ("arm.limit_frequency", 0.1, f64::INFINITY),
    ];
    for (field, limit_band, limit_frequency) in guards {
        let arm = ArmConfig {
            limit_band,
            limit_frequency,
            ..ArmConfig::default()
        };
        let err = arm.validate().err().unwrap();
        assert!(err.to_string().starts_with(field), "{err}");
    }
    // The bases stand on the horizontal line between the grips: there must be one.
    let config = SceneConfig {
        robot: Robot::lwr(),
        start: vec![Vector3::zeros(), Vector3::new(0.0, 0.0, 0.5)],
        ..SceneConfig::default()
    };
    let err = Scene::new(config, Timeline::default()).err().unwrap();
    assert!(err.to_string().starts_with("start:"), "{err}");
}

#[test]
fn explicit_bases_get_a_solved_start_posture_that_holds_still() {
    // For the paper's Fig. 6 carry (beam centre 0.6 m along the beam and 0.3 m across, turning
    // 30°: grip paths of 0.66 m and 0.71 m), each base stands 0.48 m to the side of the middle of
    // its grip's path and 0.5 m below, so both ends of the path are 0.6 m away. The solved
    // posture puts each flange on its start, and with gravity the arms hold it.
    let bases = vec![
        Vector3::new(0.2, -0.375, -0.5),
        Vector3::new(0.82, -0.17, -0.5),
    ];
    let config = SceneConfig {
        robot: Robot::Arm(ArmConfig {
            bases: Some(bases.clone()),
            ..ArmConfig::default()
        }),
        beam: None,
        gravity: gravity(),
        ..SceneConfig::for_robot(Robot::lwr())
    };
    let start = config.start.clone();
    let scene = hold_set_point(config.clone(), Timeline::default(), 1000);
    for k in 0..2 {
        let drift = (scene.positions()[k] - start[k]).norm();
        assert!(
            drift < 1e-5,
            "arm {k}: {drift} m, {:?}",
            scene.joint_angles(k)
        );
    }
    let mut far = config;
    far.robot = Robot::Arm(ArmConfig {
        bases: Some(vec![bases[0], Vector3::new(3.0, 0.0, 0.0)]),
        ..ArmConfig::default()
    });
    let err = Scene::new(far, Timeline::default()).err().unwrap();
    assert!(
        err.to_string()
            .starts_with("arm.bases[1]: expected a base from which start[1] is reachable"),
        "{err}"
    );
}

#[test]
fn with_bases_beside_the_paths_the_arms_carry_the_beam_through_the_fig6_motion() {
    // The Fig. 6 carry as a minimum-jerk motion over 3 s: the beam's centre 0.6 m along and
    // 0.3 m across, turning 30°, both grips planned on the rigid beam. From the bases that
    // `ArmConfig::bases_beside` gives for these paths (those of the test above) the arms follow
    // to a few millimetres and squeeze the beam by little.
    let half = BeamConfig::default().length / 2.0;
    let turned = Vector3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0) * half;
    let centre = Vector3::new(0.6, 0.3, 0.0);
    let start = SceneConfig::default().start;
    let bases = ArmConfig::bases_beside(&start, &[centre - turned, centre + turned]).unwrap();
    let expected = [
        Vector3::new(0.2, -0.375, -0.5),
        Vector3::new(0.82, -0.17, -0.5),
    ];
    for k in 0..2 {
        assert!((bases[k] - expected[k]).norm() < 0.01, "{}", bases[k]);
    }
    let config = SceneConfig {
        robot: Robot::Arm(ArmConfig {
            bases: Some(bases),
            ..ArmConfig::default()
        }),
        gravity: gravity(),
        ..SceneConfig::for_robot(Robot::lwr())
    };
    let (t_end, dt) = (3.0, config.dt);
    let grips = |t: f64| {
        let u = (t / t_end).clamp(0.0, 1.0);
        let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let centre = Vector3::new(0.6, 0.3, 0.0) * s;
        let angle = 30f64.to_radians() * s;
        let along = Vector3::new(angle.cos(), angle.sin(), 0.0) * half;
        [centre - along, centre + along]
    };
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let mut worst = 0.0_f64;
    for i in 0..4000 {
        let t = i as f64 * dt;
        let (x, next, prev) = (grips(t), grips(t + dt), grips(t - dt));
        let desired: [DesiredState; 2] = std::array::from_fn(|k| DesiredState {
            x: x[k],
            v: (next[k] - prev[k]) / (2.0 * dt),
            a: (next[k] - 2.0 * x[k] + prev[k]) / (dt * dt),
        });
        scene.step(&desired).unwrap();
        for k in 0..2 {
            // Horizontal only: the beam's weight sags each grip by m g / (2 K) = 3 cm.
            worst = worst.max((scene.positions()[k] - grips(t + dt)[k]).xy().norm());
        }
    }
    let r = scene.records();
    let squeeze = r
        .internal_force()
        .iter()
        .fold(0.0_f64, |m, f| m.max(f.abs()));
    assert!(worst < 3e-3, "worst distance from the plan {worst} m");
    assert!(squeeze < 0.5, "internal force up to {squeeze} N");
}

#[test]
fn a_held_flange_stays_put_and_is_released_at_rest() {
    let config = arms(None, true);
    let start = config.start.clone();
    let mut desired = config
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect::<Vec<_>>();
    desired[0].x.x += 0.1;
    let mut timeline = Timeline::default();
    timeline.hold(0, 0.0, 1.0).unwrap();
    let mut scene = Scene::new(config, timeline).unwrap();
    for _ in 0..1000 {
        scene.step(&desired).unwrap();
    }
    assert!((scene.positions()[0] - start[0]).norm() < 1e-4);
    assert!(scene.velocities()[0].norm() < 1e-3);
    for _ in 0..5000 {
        scene.step(&desired).unwrap();
    }
    // Released, the arm goes to its set point (the overdamped impedance's slow pole is near
    // K / D = 1.3 1/s, so 5 s leave 0.1 % of the 10 cm).
    assert!((scene.positions()[0] - desired[0].x).norm() < 1e-3);
}

#[test]
fn both_arms_are_bit_identical_across_runs() {
    let run = || {
        carry(
            Robot::lwr(),
            Some(BeamConfig::default()),
            Some(Vector3::new(0.0, 5.0, 0.0)),
        )
    };
    assert_eq!(run(), run());
}

#[test]
fn the_recorded_joint_angles_and_bases_place_every_grip_where_the_physics_has_it() {
    // An independent forward kinematics (`arm_points`, pure nalgebra) from the recorded joint
    // angles and base poses must put each grip where rapier's multibody had it, row by row,
    // while the arms move the beam; three arms around a plate record three bases.
    let config = SceneConfig {
        gravity: gravity(),
        ..SceneConfig::for_robot(Robot::lwr())
    };
    let start = config.start.clone();
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    for i in 0..400 {
        let s = (i as f64 / 400.0).min(1.0);
        let shift = Vector3::new(0.1 * s, 0.05 * s, 0.08 * s);
        let desired: Vec<_> = start
            .iter()
            .map(|x| DesiredState::at_rest(x + shift))
            .collect();
        scene.step(&desired).unwrap();
    }
    let records = scene.records();
    assert_eq!(records.arm_bases().len(), 2);
    let mut worst: f64 = 0.0;
    for k in 0..2 {
        let q = records.joint_angles(k).unwrap();
        let x = records.position(k);
        for i in 0..records.len() {
            let angles = &q[ARM_JOINTS * i..ARM_JOINTS * (i + 1)];
            let points = arm_points(&ArmModel::lwr(), &records.arm_bases()[k], angles);
            let grip = Vector3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
            worst = worst.max((points[ARM_JOINTS + 1] - grip).norm());
            assert_eq!(points[0], records.arm_bases()[k].translation.vector);
        }
    }
    assert!(worst < 1e-9, "{worst:e} m");
    let plate = SceneConfig {
        robot: Robot::lwr(),
        solver_iterations: 2,
        ..SceneConfig::with_plate(coopdmp::scene::PlateConfig::default(), Vector3::zeros())
    };
    let scene = Scene::new(plate, Timeline::default()).unwrap();
    assert_eq!(scene.records().arm_bases().len(), 3);
    let point = Scene::new(SceneConfig::default(), Timeline::default()).unwrap();
    assert!(point.records().arm_bases().is_empty());
}
