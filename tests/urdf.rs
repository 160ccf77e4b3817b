//! Arms from URDF files (`ArmModel::from_urdf`) against what the file says and what the
//! built-in arm does.
//!
//! The independent truths: the shipped `lwr.urdf` states the built-in arm's numbers, so it must
//! load to the same model and give the same simulation bit for bit; URDF's `rpy` is the
//! fixed-axis product `Rz(yaw) Ry(pitch) Rx(roll)`; a link bolted on by a fixed joint adds its
//! mass by the parallel-axis theorem; rapier's multibody, built from the model, must put the grip
//! where the model's own forward kinematics does (this checks every turned joint frame); and a
//! different arm, the 6-DoF `six.urdf`, must carry the beam with the statics and the tracking
//! the impedance law predicts. What coopdmp cannot model is refused with the element named.

use std::path::PathBuf;

use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::formation::Formation;
use coopdmp::scene::{
    arm_points, run_experiment, ArmConfig, ArmModel, BeamConfig, CouplingSource, DesiredState,
    Records, Robot, Scene, SceneConfig, Timeline, STANDARD_GRAVITY,
};
use coopdmp::team::{Cooperation, Team};
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("python/coopdmp/data")
        .join(name)
}

fn gravity() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)
}

/// The 6-DoF arm at a rest posture with the elbow bent, the wrist away from its singularity
/// (wrist_2 at 90°), with the reflected rotor inertia of geared drives
/// (0.05 kg m² at the shoulder and elbow, 0.01 at the wrist: its links alone are too light for
/// the controller's damping at 1 kHz, which the scene refuses; see the last test).
fn six() -> ArmConfig {
    let model = ArmModel::from_urdf_file(&data("six.urdf"), None).unwrap();
    ArmConfig {
        rest_posture: vec![0.0, 0.9, 1.3, -0.6, std::f64::consts::FRAC_PI_2, 0.0],
        armature: vec![0.05, 0.05, 0.05, 0.01, 0.01, 0.01],
        ..ArmConfig::for_model(model)
    }
}

#[test]
fn the_shipped_lwr_urdf_is_the_built_in_arm_bit_for_bit() {
    let loaded = ArmModel::from_urdf_file(&data("lwr.urdf"), None).unwrap();
    assert_eq!(loaded, ArmModel::lwr());
    // Loaded from its file, the built-in arm keeps its rest posture too.
    assert_eq!(ArmConfig::for_model(loaded), ArmConfig::default());
}

#[test]
fn the_built_in_arm_and_its_urdf_give_the_same_simulation() {
    let urdf = ArmConfig {
        model: ArmModel::from_urdf_file(&data("lwr.urdf"), None).unwrap(),
        ..ArmConfig::default()
    };
    let run = |robot: Robot| {
        let config = SceneConfig {
            beam: Some(BeamConfig::default()),
            gravity: gravity(),
            ..SceneConfig::for_robot(robot)
        };
        let mut timeline = Timeline::default();
        timeline
            .push(1, 0.1, 0.2, Vector3::new(0.0, 8.0, -5.0))
            .unwrap();
        let mut desired: Vec<_> = config
            .start
            .iter()
            .copied()
            .map(DesiredState::at_rest)
            .collect();
        let mut scene = Scene::new(config, timeline).unwrap();
        for i in 0..400 {
            desired[0].x.x = 0.1 * (i as f64 * 1e-3).min(0.2);
            scene.step(&desired).unwrap();
        }
        scene.records().clone()
    };
    let (built_in, loaded) = (run(Robot::lwr()), run(Robot::Arm(urdf)));
    for k in 0..2 {
        assert_eq!(built_in.position(k), loaded.position(k));
        assert_eq!(built_in.grip_force(k), loaded.grip_force(k));
        assert_eq!(built_in.joint_angles(k), loaded.joint_angles(k));
    }
    assert_eq!(built_in.internal_force(), loaded.internal_force());
}

/// One revolute joint moving `link`, with `extra` (more links and joints) in the same file.
fn one_joint(link_inertial: &str, extra: &str) -> String {
    format!(
        r#"<robot name="one">
  <link name="base"/>
  <link name="link">{link_inertial}</link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="link"/>
    <origin xyz="0 0 0.1" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="2" effort="1" velocity="1"/>
  </joint>
  {extra}
</robot>"#
    )
}

const INERTIAL: &str = r#"<inertial><origin xyz="0.1 0 0"/><mass value="2"/>
  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>"#;

#[test]
fn origins_axes_and_limits_are_read_as_urdf_defines_them() {
    let model = ArmModel::from_urdf(&one_joint(INERTIAL, ""), None).unwrap();
    assert_eq!(model.name, "one");
    assert_eq!(model.dof(), 1);
    let j = &model.joints[0];
    // rpy about fixed axes: R = Rz(yaw) Ry(pitch) Rx(roll).
    let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.2)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
    let got = j.origin.rotation.to_rotation_matrix();
    assert!((got.matrix() - expected.matrix()).amax() < 1e-15);
    assert_eq!(j.origin.translation.vector, Vector3::new(0.0, 0.0, 0.1));
    // The axis is normalised; the limits are the file's, asymmetric.
    assert_eq!(j.axis.into_inner(), Vector3::z());
    assert_eq!((j.lower, j.upper), (-1.0, 2.0));
    let l = &model.links[0];
    assert_eq!((l.mass, l.com), (2.0, Vector3::new(0.1, 0.0, 0.0)));
    assert_eq!(
        l.inertia,
        Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03))
    );
    // The only leaf is the tool link: the grip at the joint's frame.
    assert_eq!(model.tool, nalgebra::Isometry3::identity());
}

#[test]
fn a_link_on_a_fixed_joint_adds_its_mass_by_the_parallel_axis_theorem() {
    // A 1 kg point-like block 0.2 m along y of the link, its own frame turned 90° about z.
    let extra = r#"
  <link name="block"><inertial><origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/>
    <mass value="1"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.002"/>
  </inertial></link>
  <joint name="bolt" type="fixed"><parent link="link"/><child link="block"/>
    <origin xyz="0 0.2 0"/></joint>
  <link name="tip"/>
  <joint name="tcp" type="fixed"><parent link="link"/><child link="tip"/>
    <origin xyz="0 0 0.05"/></joint>"#;
    let model = ArmModel::from_urdf(&one_joint(INERTIAL, extra), Some("tip")).unwrap();
    let l = &model.links[0];
    assert_eq!(l.mass, 3.0);
    // Centre of mass: (2 (0.1, 0, 0) + 1 (0, 0.2, 0)) / 3.
    let com = Vector3::new(0.2 / 3.0, 0.2 / 3.0, 0.0);
    assert!((l.com - com).norm() < 1e-15);
    // Each body's own inertia in the link's axes (the block's turned: x and y swap), plus
    // m (|d|² I - d d^T) about the common centre of mass.
    let steiner =
        |m: f64, d: Vector3<f64>| (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m;
    let expected = Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03))
        + steiner(2.0, Vector3::new(0.1, 0.0, 0.0) - com)
        + Matrix3::from_diagonal(&Vector3::new(0.001, 0.004, 0.002))
        + steiner(1.0, Vector3::new(0.0, 0.2, 0.0) - com);
    assert!((l.inertia - expected).amax() < 1e-15, "{}", l.inertia);
    assert_eq!(model.tool, Translation3::new(0.0, 0.0, 0.05).into());
}

#[test]
fn the_six_dof_arm_is_read_with_its_mount_camera_and_tool() {
    let model = ArmModel::from_urdf_file(&data("six.urdf"), None).unwrap();
    assert_eq!(model.dof(), 6);
    let names: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "shoulder_pan",
            "shoulder_lift",
            "elbow",
            "wrist_1",
            "wrist_2",
            "wrist_3"
        ]
    );
    // The mount (fixed, before the first joint) moves the first joint's frame.
    let first = &model.joints[0].origin;
    assert!((first.translation.vector - Vector3::new(0.0, 0.0, 0.18)).norm() < 1e-15);
    assert!((first.rotation.angle() - 0.3).abs() < 1e-15);
    // The camera's 0.3 kg joins the forearm's 2.2 kg; the base link's 4 kg joins nothing.
    assert!((model.links[2].mass - 2.5).abs() < 1e-15);
    assert!((model.total_mass() - (3.0 + 4.0 + 2.5 + 0.8 + 0.8 + 0.35)).abs() < 1e-12);
    // Wrist_1's frame is turned 90° about x, and its axis -z there is the forearm's y.
    let w1 = &model.joints[3];
    let axis = w1.origin.rotation * w1.axis.into_inner();
    assert!((axis - Vector3::y()).norm() < 1e-15, "{axis}");
    // The tool: 0.08 m along the last link's z, turned 0.7 rad about it.
    assert!((model.tool.translation.vector - Vector3::new(0.0, 0.0, 0.08)).norm() < 1e-15);
    let expected = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7);
    assert!(model.tool.rotation.angle_to(&expected) < 1e-15);
}

/// Runs `config` at its start set points for `steps` steps.
fn hold(config: SceneConfig, steps: usize) -> Scene {
    let desired: Vec<_> = config
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect();
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    for _ in 0..steps {
        scene.step(&desired).unwrap();
    }
    scene
}

fn position(records: &Records, k: usize, i: usize) -> Vector3<f64> {
    Vector3::from_column_slice(&records.position(k)[3 * i..3 * i + 3])
}

#[test]
fn rapier_puts_the_six_dof_grip_where_the_model_says() {
    // The multibody is built joint by joint from the model (frame 1 turned by each origin);
    // the recorded joint angles through the model's forward kinematics must land on the grip
    // rapier reports, every step of a run that moves every joint.
    let config = SceneConfig {
        gravity: gravity(),
        beam: None,
        ..SceneConfig::for_robot(Robot::Arm(six()))
    };
    let start = config.start.clone();
    let model = six().model;
    let mut desired: Vec<_> = start.iter().copied().map(DesiredState::at_rest).collect();
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    for i in 0..600 {
        let t = i as f64 * 1e-3;
        desired[0].x = start[0] + Vector3::new(0.1 * t.sin(), 0.05 * t, -0.1 * t);
        scene.step(&desired).unwrap();
    }
    let r = scene.records();
    let mut worst: f64 = 0.0;
    for k in 0..2 {
        let q = r.joint_angles(k).unwrap();
        for i in 0..r.len() {
            let points = arm_points(&model, &r.arm_bases()[k], &q[6 * i..6 * i + 6]);
            worst = worst.max((points[points.len() - 1] - position(r, k, i)).norm());
        }
    }
    assert!(worst < 1e-9, "{worst} m");
    let moved = position(r, 0, r.len() - 1) - start[0];
    assert!(moved.norm() > 0.01, "the arm did not move: {moved}");
}

#[test]
fn the_six_dof_arms_hold_still_and_show_the_beams_weight() {
    // Gravity compensation from the URDF's inertias (camera included) holds the arms; the beam
    // hangs from two grips off their last links' centres of mass, each carrying half its weight
    // and sagging by that over K.
    let beam = BeamConfig {
        mass: 2.0,
        ..BeamConfig::default()
    };
    let config = SceneConfig {
        beam: Some(beam),
        gravity: gravity(),
        ..SceneConfig::for_robot(Robot::Arm(six()))
    };
    let start = config.start.clone();
    let scene = hold(config, 3000);
    let weight = beam.mass * STANDARD_GRAVITY;
    let r = scene.records();
    for i in 2900..3000 {
        let f = r.get(i).unwrap().grip_force;
        assert!((f[0].z + weight / 2.0).abs() < 1e-3 * weight, "{}", f[0]);
        assert!((f[1].z + weight / 2.0).abs() < 1e-3 * weight, "{}", f[1]);
    }
    let k = SceneConfig::default().gains.stiffness[(2, 2)];
    let sag = scene.positions()[0].z - start[0].z;
    assert!(
        (sag + weight / 2.0 / k).abs() < 0.02 * weight / 2.0 / k,
        "{sag}"
    );
}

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

/// The carry of tests/arms.rs, 0.3 m across the beam in about 1 s under gravity, by `robot`.
fn carry(robot: Robot) -> Records {
    let config = SceneConfig {
        robot: robot.clone(),
        beam: Some(BeamConfig::default()),
        gravity: gravity(),
        start: vec![Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)],
        ..SceneConfig::for_robot(robot)
    };
    let dmps = [dmp([0.0, 0.0], [0.3, 0.0]), dmp([0.0, 0.5], [0.3, 0.5])];
    let formation = Formation::from_positions(&[0.3, 0.0, 0.3, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    let team = Team::new(
        &dmps,
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap();
    run_experiment(
        config,
        Timeline::default(),
        team,
        CouplingSource::Planned,
        2.0,
    )
    .unwrap()
    .0
}

#[test]
fn two_six_dof_arms_carry_the_beam_as_the_impedance_predicts() {
    // The grips follow the plan horizontally as closely as the built-in arms' do (what is
    // left is the beam's weight coming onto them at the start); vertically each sags as theirs
    // do under the beam's weight; the internal force stays as small as with the built-in arms;
    // every joint stays clear of its limits.
    let (r, built_in) = (carry(Robot::Arm(six())), carry(Robot::lwr()));
    let error = |r: &Records, arm: usize, i: usize| {
        position(r, arm, i) - Vector3::from_column_slice(&r.desired_position(arm)[3 * i..3 * i + 3])
    };
    for arm in 0..2 {
        let moved = position(&r, arm, r.len() - 1) - position(&r, arm, 0);
        assert!((moved.x - 0.3).abs() < 2e-3, "arm {arm} moved {moved}");
        let worst = |r: &Records| {
            (0..r.len())
                .map(|i| error(r, arm, i).xy().norm())
                .fold(0.0, f64::max)
        };
        let (six_error, lwr_error) = (worst(&r), worst(&built_in));
        assert!(
            six_error < 5e-3 && six_error < 1.5 * lwr_error,
            "arm {arm}: horizontal tracking error {six_error} m, built-in {lwr_error} m"
        );
        let (sag, lwr_sag) = (
            error(&r, arm, r.len() - 1).z,
            error(&built_in, arm, r.len() - 1).z,
        );
        assert!(
            (sag - lwr_sag).abs() < 0.02 * lwr_sag.abs(),
            "sag {sag} m vs {lwr_sag} m"
        );
    }
    let peak = |r: &Records| {
        r.internal_force()
            .iter()
            .fold(0.0_f64, |m, f| m.max(f.abs()))
    };
    let (six_peak, lwr_peak) = (peak(&r), peak(&built_in));
    assert!(
        six_peak < 1.5 * lwr_peak,
        "{six_peak} N vs the built-in arms' {lwr_peak} N"
    );
    let joints = six().model.joints;
    let margin = (0..2)
        .flat_map(|arm| r.joint_angles(arm).unwrap().to_vec())
        .enumerate()
        .map(|(i, q)| {
            let j = &joints[i % 6];
            (q - j.lower).min(j.upper - q)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(margin > 0.1, "{margin} rad from a limit");
}

fn refused(text: &str, tip: Option<&str>) -> String {
    ArmModel::from_urdf(text, tip).unwrap_err().to_string()
}

#[test]
fn what_coopdmp_cannot_model_is_refused_with_the_element_named() {
    let joint = |name: &str, kind: &str, parent: &str, child: &str, more: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
  <axis xyz="0 1 0"/>{more}</joint>"#
        )
    };
    let limit = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
    let link = |name: &str| format!(r#"<link name="{name}">{INERTIAL}</link>"#);
    let cases = [
        (
            one_joint(
                INERTIAL,
                &format!(
                    "{}{}",
                    link("b"),
                    joint(
                        "m",
                        "revolute",
                        "link",
                        "b",
                        &format!("{limit}<mimic joint=\"j\"/>")
                    )
                ),
            ),
            "urdf joint 'm' <mimic>",
        ),
        (
            one_joint(
                INERTIAL,
                &format!(
                    "{}{}{}",
                    link("b"),
                    joint("k", "revolute", "link", "b", limit),
                    joint("c", "fixed", "base", "b", "")
                ),
            ),
            "<child link='b'>",
        ),
        (
            one_joint(
                INERTIAL,
                &format!(
                    "{}{}",
                    link("b"),
                    joint("p", "prismatic", "link", "b", limit)
                ),
            ),
            "urdf joint 'p' type='prismatic'",
        ),
        (
            one_joint(
                INERTIAL,
                &format!(
                    "{}{}",
                    r#"<link name="b"><inertial><mass value="-1"/>
                      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
                    joint("tcp", "fixed", "link", "b", "")
                ),
            ),
            "urdf link 'b' <inertial> <mass>",
        ),
        (
            one_joint(
                INERTIAL,
                &format!("{}{}", link("b"), joint("n", "revolute", "link", "b", "")),
            ),
            "urdf joint 'n' <limit>",
        ),
        (one_joint("", ""), "urdf link 'link' <inertial>"),
        (
            one_joint(
                INERTIAL,
                &format!(
                    "{}{}{}{}",
                    link("b"),
                    joint("s1", "revolute", "link", "b", limit),
                    link("side"),
                    joint("s2", "revolute", "link", "side", limit)
                ),
            ),
            "tip",
        ),
        (
            "<robot name='x'><link name='a'/><link name='b'/></robot>".to_string(),
            "urdf <link>",
        ),
        ("<robot name='x'><link".to_string(), "urdf:"),
        (
            one_joint(
                INERTIAL,
                &format!("{}{}", link("b"), joint("f", "floating", "link", "b", "")),
            ),
            "urdf joint 'f' type='floating'",
        ),
    ];
    for (text, named) in &cases {
        let message = refused(text, None);
        assert!(message.contains(named), "expected {named:?} in: {message}");
    }
    // Off the chain to the chosen tip, a moving joint (a finger, mimic or not) is locked at its
    // zero clamped into its limits, and what it carries joins the link it hangs from.
    let hand = one_joint(
        INERTIAL,
        &format!(
            "{}{}{}{}{}{}",
            link("b"),
            joint("tcp", "fixed", "link", "b", ""),
            link("finger1"),
            joint(
                "f1",
                "prismatic",
                "link",
                "finger1",
                r#"<limit lower="0.01" upper="0.04" effort="1" velocity="1"/>"#
            ),
            link("finger2"),
            joint(
                "f2",
                "prismatic",
                "link",
                "finger2",
                r#"<limit lower="0.01" upper="0.04" effort="1" velocity="1"/><mimic joint="f1"/>"#
            )
        ),
    );
    let model = ArmModel::from_urdf(&hand, Some("b")).unwrap();
    assert_eq!(model.dof(), 1);
    assert_eq!(model.links[0].mass, 8.0);
    // Each finger's centre of mass: its own (0.1, 0, 0) moved 0.01 m along the y axis.
    let com = (Vector3::new(0.1, 0.0, 0.0) * 2.0 + Vector3::new(0.1, 0.01, 0.0) * 4.0) / 6.0;
    let all = (com * 6.0 + Vector3::new(0.1, 0.0, 0.0) * 2.0) / 8.0;
    assert!(
        (model.links[0].com - all).norm() < 1e-15,
        "{}",
        model.links[0].com
    );
    // A continuous joint on the chain turns one turn either way.
    let wheel = one_joint(
        INERTIAL,
        &format!("{}{}", link("b"), joint("c", "continuous", "link", "b", "")),
    );
    let model = ArmModel::from_urdf(&wheel, None).unwrap();
    let c = &model.joints[1];
    assert_eq!(
        (c.lower, c.upper),
        (-std::f64::consts::TAU, std::f64::consts::TAU)
    );
    // With the tip named, the chain to it alone is the arm.
    let branch = one_joint(
        INERTIAL,
        &format!(
            "{}{}{}{}",
            link("b"),
            joint("tcp", "fixed", "link", "b", ""),
            link("side"),
            joint("s", "revolute", "link", "side", limit)
        ),
    );
    assert_eq!(ArmModel::from_urdf(&branch, Some("side")).unwrap().dof(), 2);
    assert_eq!(ArmModel::from_urdf(&branch, Some("b")).unwrap().dof(), 1);
    let message = refused(&branch, Some("nowhere"));
    assert!(message.starts_with("tip"), "{message}");
    let message = ArmModel::from_urdf_file(&data("missing.urdf"), None)
        .unwrap_err()
        .to_string();
    assert!(message.contains("missing.urdf"), "{message}");
}

#[test]
fn joints_too_light_for_the_damping_are_refused_and_armature_makes_them_fit() {
    // Without rotor inertia the 6-DoF arm's wrist (0.35 kg, 3e-4 kg m²) would be braked by the
    // 2 N m s/rad rotational damping at 5.7 times the 1 kHz step's limit: refused, named.
    let bare = ArmConfig {
        armature: vec![0.0; 6],
        ..six()
    };
    let err = Scene::new(
        SceneConfig::for_robot(Robot::Arm(bare.clone())),
        Timeline::default(),
    )
    .err()
    .expect("a wrist this light must be refused");
    assert!(err.to_string().starts_with("arm.armature"), "{err}");
    // A tenth of the step is fine: the rate scales with 1 / dt.
    let fine = SceneConfig {
        dt: 1e-4,
        ..SceneConfig::for_robot(Robot::Arm(bare))
    };
    assert!(Scene::new(fine, Timeline::default()).is_ok());
    // And the built-in arm fits at 1 kHz as it is.
    assert!(Scene::new(SceneConfig::for_robot(Robot::lwr()), Timeline::default()).is_ok());
}
