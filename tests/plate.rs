//! N >= 3 point-mass carriers holding one plate, against statics derived by hand.
//!
//! - A symmetric plate held still under gravity: by symmetry each of the N grips carries `m g /
//!   N`, and nothing is internal (zero tension on every edge).
//! - One corner of a triangle pulled out by `Delta`: the plate is rigid between three impedance
//!   springs `K`, so it settles where it minimises `sum K |x_k - x_d,k|² / 2` over rigid motions.
//!   By the mirror symmetry through the pulled corner it only translates, along the pull `u`, by
//!   `s`: `(Delta - s)² + 2 s²` is least at `s = Delta / 3`. The grips then feel `f_k = K (x_k -
//!   x_d,k)`: `-2/3 K Delta u` at the pulled corner and `K Delta / 3 u` at the others. As edge
//!   tensions (grip `k` pulled toward `j` by `t_kj`; the two edges at the pulled corner meet at
//!   60 degrees, so `2 t cos 30° = 2/3 K Delta`): `t = 2 K Delta / (3 sqrt 3)` on both edges of
//!   the pulled corner and `-t / 2` (compression) on the opposite edge.
//! - The recorded tensions recombine to the recorded grip forces (their internal part), also on
//!   a plate that turns while one grip is held and another pushed, where the scene reads the
//!   forces from the joints' impulses.
//! - What the team's force coupling feels is the plate's internal part: the experiment hands
//!   each agent the sum of its edges' tensions along the edges, which balances to zero over the
//!   grips (internal forces move nothing), and with `force_gain = 0` the forces handed change no
//!   bit of the run (the same run as a planner that ignores them). With a gain, at rest, every
//!   edge's tension is that of the measured coupling alone divided by `1 + K kappa_F / beta`
//!   (fig6's equilibrium, derived below for N grips).

use coopdmp::grasp::PointGrasp;
use coopdmp::scene::{
    DesiredState, PlateConfig, Robot, Scene, SceneConfig, Timeline, STANDARD_GRAVITY,
};
use nalgebra::Vector3;

const K: f64 = 160.0;

fn at_rest(x: &[Vector3<f64>]) -> Vec<DesiredState> {
    x.iter().copied().map(DesiredState::at_rest).collect()
}

/// The grip forces of edge tensions `t` at grips `x`: `t_ij u_ij` on `i`, `-t_ij u_ij` on `j`.
fn recombined(x: &[Vector3<f64>], edges: &[(usize, usize)], t: &[f64]) -> Vec<Vector3<f64>> {
    let mut f = vec![Vector3::zeros(); x.len()];
    for (&(i, j), &t) in edges.iter().zip(t) {
        let u = (x[j] - x[i]).normalize();
        f[i] += t * u;
        f[j] -= t * u;
    }
    f
}

#[test]
fn a_symmetric_plate_held_still_puts_m_g_over_n_in_each_grip() {
    for (sides, side, robot) in [
        (3, 0.5, Robot::Point),
        (4, 0.4, Robot::Point),
        (3, 0.5, Robot::lwr()),
        (4, 0.4, Robot::lwr()),
    ] {
        let arms = robot != Robot::Point;
        let plate = PlateConfig::regular(sides, side, 2.0, 0.01);
        let weight = plate.mass * STANDARD_GRAVITY;
        let n = sides as f64;
        let desired = plate.grip_positions(&Vector3::new(0.2, -0.1, 0.8));
        // Started where it settles: the N springs in parallel sag by m g / (N K).
        let sag = Vector3::new(0.0, 0.0, weight / (n * K));
        let config = SceneConfig {
            start: desired.iter().map(|x| x - sag).collect(),
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            plate: Some(plate),
            beam: None,
            ..SceneConfig::for_robot(robot.clone())
        };
        let mut scene = Scene::new(config, Timeline::default()).unwrap();
        assert_eq!(scene.n_agents(), sides);
        let target = at_rest(&desired);
        // The arms start from rest with the plate's weight not yet on them (their gravity
        // compensation holds their own links): they take it up within about 0.3 s.
        for _ in 0..if arms { 1500 } else { 300 } {
            scene.step(&target).unwrap();
        }
        if arms {
            let angles = scene.latest().unwrap().joint_angles.unwrap();
            assert_eq!(angles.len(), sides, "joint angles of every arm");
        }
        let r = scene.latest().unwrap();
        assert_eq!(r.tensions.len(), sides * (sides - 1) / 2);
        // The arms settle to their own tolerance: what is left of their ring after 1.5 s.
        let tol = if arms { 1e-4 } else { 1e-6 };
        for (k, f) in r.grip_force.iter().enumerate() {
            let want = Vector3::new(0.0, 0.0, -weight / n);
            assert!(
                (f - want).norm() < tol * weight,
                "N = {sides}, {robot:?}, grip {k}: {f}"
            );
        }
        for (e, t) in r.tensions.iter().enumerate() {
            assert!(t.abs() < tol * weight, "N = {sides}, edge {e}: {t} N");
        }
        assert!(r.internal_force.abs() < tol * weight);
        assert!(r.formation_error.abs() < 1e-6, "{}", r.formation_error);
        let held = scene.positions();
        for (x, x0) in held.iter().zip(&scene.config().start) {
            let moved = (x - x0).norm();
            // Within the joints' compliance (9e-9 m at N = 3).
            assert!(
                moved < if arms { 1e-5 } else { 1e-7 },
                "N = {sides}: the plate held still, moved {moved:e} m"
            );
        }
    }
}

#[test]
fn one_corner_of_a_triangle_pulled_out_gives_the_spring_networks_tensions() {
    // At rest an arm exerts on its grip exactly the force its law commands, K e (J^T of full
    // rank, the posture torques in its null space): the three arms are the same springs.
    for robot in [Robot::Point, Robot::lwr()] {
        pulled_corner(robot);
    }
}

fn pulled_corner(robot: Robot) {
    let plate = PlateConfig::default();
    let center = Vector3::new(0.0, 0.0, 0.5);
    let corners = plate.grip_positions(&center);
    // Corner 0 is the vertex on +y: the pull is radial there.
    let u = (corners[0] - center).normalize();
    assert!((u - Vector3::y()).norm() < 1e-12);
    let delta = 0.01;
    let mut desired = corners.clone();
    desired[0] += delta * u;
    let config = SceneConfig {
        start: corners.iter().map(|x| x + delta / 3.0 * u).collect(),
        plate: Some(plate),
        beam: None,
        ..SceneConfig::for_robot(robot.clone())
    };
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let target = at_rest(&desired);
    for _ in 0..1500 {
        scene.step(&target).unwrap();
    }
    let r = scene.latest().unwrap();
    let scale = K * delta;
    // The arms after 1.5 s: 2e-5 of K Delta off, what is left of their settling.
    let tol = if robot == Robot::Point { 1e-6 } else { 1e-4 };
    let want_f = [-2.0 / 3.0 * scale * u, scale / 3.0 * u, scale / 3.0 * u];
    for (k, (f, want)) in r.grip_force.iter().zip(&want_f).enumerate() {
        assert!(
            (f - want).norm() < tol * scale,
            "{robot:?} grip {k}: {f} vs {want}"
        );
    }
    let t = 2.0 * scale / (3.0 * 3f64.sqrt());
    assert_eq!(scene.edges(), &[(0, 1), (0, 2), (1, 2)]);
    let want_t = [t, t, -t / 2.0];
    for (e, (got, want)) in r.tensions.iter().zip(want_t).enumerate() {
        assert!(
            (got - want).abs() < tol * scale,
            "edge {e}: {got} vs {want} N"
        );
    }
    assert!((r.internal_force - t).abs() < tol * scale);
    // Static: the whole grip force is internal, and the tensions give it back.
    let f = recombined(&r.x, scene.edges(), &r.tensions);
    for k in 0..3 {
        assert!((f[k] - r.grip_force[k]).norm() < tol * scale, "grip {k}");
    }
}

#[test]
fn tensions_recombine_to_the_internal_forces_on_a_turning_held_and_pushed_plate() {
    // Grip 2 held (a kinematic body: forces from the joints' impulses), grip 0 pushed, the
    // desired corners turning about the vertical: the scene's tensions (split in the plate's
    // frame) must equal a grasp split of the recorded forces at the recorded positions, and the
    // internal part they recombine to must carry no net force.
    let plate = PlateConfig::default();
    let center = Vector3::new(0.1, 0.0, 0.3);
    let start = plate.grip_positions(&center);
    let mut timeline = Timeline::default();
    timeline
        .push(0, 0.1, 0.4, Vector3::new(4.0, -3.0, 2.0))
        .unwrap()
        .hold(2, 0.2, 0.5)
        .unwrap();
    let config = SceneConfig {
        start: start.clone(),
        plate: Some(plate),
        beam: None,
        gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        ..SceneConfig::default()
    };
    let mut scene = Scene::new(config, timeline).unwrap();
    let (mut worst, mut peak): (f64, f64) = (0.0, 0.0);
    for i in 0..600 {
        let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.6 * i as f64 * 1e-3);
        let desired: Vec<_> = start
            .iter()
            .map(|x| DesiredState::at_rest(center + turn * (x - center)))
            .collect();
        scene.step(&desired).unwrap();
        let r = scene.latest_ref().unwrap();
        let flat: Vec<f64> = r
            .grip_force
            .iter()
            .flat_map(|f| f.iter().copied())
            .collect();
        let split = PointGrasp::new(&scene.positions(), None)
            .unwrap()
            .split(&flat)
            .unwrap();
        for (a, b) in r.tensions.iter().zip(&split.tensions) {
            worst = worst.max((a - b).abs());
            peak = peak.max(a.abs());
        }
        let f = recombined(&scene.positions(), scene.edges(), &r.tensions);
        assert!(f.iter().sum::<Vector3<f64>>().norm() < 1e-9 * (1.0 + peak));
    }
    assert!(peak > 1.0, "the run loads the plate: peak tension {peak} N");
    // Apart by the joints' compliance: the grips' bodies sit within microns of the plate's grip
    // points, which the scene's split uses.
    assert!(worst < 1e-5 * peak, "tensions {worst} N apart of {peak} N");
}

#[test]
fn carriers_other_than_a_pair_are_refused_where_they_cannot_work() {
    let err = |c: SceneConfig| {
        Scene::new(c, Timeline::default())
            .err()
            .unwrap()
            .to_string()
    };
    let plate = SceneConfig::with_plate(PlateConfig::default(), Vector3::zeros());
    let three = vec![Vector3::zeros(), Vector3::x(), Vector3::y()];
    assert!(err(SceneConfig {
        robot: Robot::lwr(),
        ..SceneConfig::without_beam(three)
    })
    .starts_with("robot: expected point masses with N != 2 end-effectors and no plate"));
    let arm = coopdmp::scene::ArmConfig {
        bases: Some(vec![Vector3::zeros(), Vector3::x()]),
        ..Default::default()
    };
    assert!(err(SceneConfig {
        robot: Robot::Arm(arm),
        ..plate.clone()
    })
    .starts_with("arm.bases: expected 3 bases, one per arm"));
    let mut moved = plate.clone();
    moved.start[2].x += 0.01;
    assert!(err(moved).starts_with("start: expected the plate's grips 0 and 2"));
    assert!(err(SceneConfig {
        beam: Some(Default::default()),
        plate: None,
        ..plate.clone()
    })
    .starts_with("beam: expected a beam for two end-effectors"));
    let mut short = plate.clone();
    short.start.pop();
    assert!(err(short).starts_with("start: expected 3 grip positions, one per plate grip"));
    let mut pushed = Timeline::default();
    pushed.push(3, 0.0, 1.0, Vector3::x()).unwrap();
    assert_eq!(
        Scene::new(plate.clone(), pushed).err().unwrap().to_string(),
        "timeline.pushes.agent: expected an end-effector index < 3, got 3"
    );
    let mut scene = Scene::new(plate.clone(), Timeline::default()).unwrap();
    let two = at_rest(&plate.start[..2]);
    assert_eq!(
        scene.step(&two).unwrap_err().to_string(),
        "desired: expected 3 desired states, one per end-effector, got 2"
    );
}

/// Three planar DMPs carrying the triangle 0.6 m along +x, corner 2's goal `spread` m further
/// out (along -y) than the plate allows: its plan disagrees with the formation.
fn plate_team(
    corners: &[Vector3<f64>],
    spread: f64,
) -> coopdmp::team::Team<coopdmp::dmp::DiscreteShape> {
    use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
    use coopdmp::formation::Formation;
    use coopdmp::team::{Cooperation, Team};
    let shift = Vector3::new(0.6, 0.0, 0.0);
    let goals: Vec<f64> = corners
        .iter()
        .enumerate()
        .flat_map(|(k, c)| {
            let g = c + shift - Vector3::new(0.0, if k == 2 { spread } else { 0.0 }, 0.0);
            [g.x, g.y]
        })
        .collect();
    let dmps: Vec<_> = corners
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let mut d = DiscreteDmp::new(&DiscreteParams {
                n_dims: 2,
                n_basis: 10,
                ..DiscreteParams::default()
            })
            .unwrap();
            d.reset(Some(&[c.x, c.y]), Some(&goals[2 * k..2 * k + 2]), None)
                .unwrap();
            d
        })
        .collect();
    let flat: Vec<f64> = corners.iter().flat_map(|c| [c.x + 0.6, c.y]).collect();
    let formation = Formation::from_positions(&flat, 2, &[(0, 1), (0, 2), (1, 2)], 1.0).unwrap();
    Team::new(
        &dmps,
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap()
}

#[test]
fn a_three_agent_team_carries_the_plate_and_planned_coupling_lowers_its_tensions() {
    // The closed loop of Fig. 1 with N = 3: the team plans, the carriers track, the plate's
    // edge tensions reach the planner's force input. With the planner's own coupling (eqs
    // 16-17 read literally) the disagreeing plan is pulled into formation before the
    // impedance sees it, so the internal forces fall against no cooperation, as for the beam
    // (measured: a peak of 3.89 N alone, 1.05 N coupled).
    use coopdmp::scene::{run_experiment, CouplingSource};
    let config = SceneConfig::with_plate(PlateConfig::default(), Vector3::new(0.0, 0.0, 0.0));
    let corners = config.start.clone();
    let peak = |on: bool| {
        let (records, team) = run_experiment(
            config.clone(),
            Timeline::new(on),
            plate_team(&corners, 0.05),
            CouplingSource::Planned,
            3.0,
        )
        .unwrap();
        assert_eq!(records.n_agents(), 3);
        assert_eq!(records.len(), 3000);
        // The carry arrived: the plate's centre moved about 0.6 m in x.
        let x = records.last().unwrap().x;
        let centre = (x[0] + x[1] + x[2]) / 3.0;
        assert!((centre.x - 0.6).abs() < 0.05, "centre {centre}");
        drop(team);
        // From 0.5 s on: the first step's kick (the DMPs start with a large acceleration,
        // 37.7 N of tension at row 0 with or without coupling) is the same in both runs.
        let e = records.edges().len();
        records.tensions()[e * 500..]
            .iter()
            .fold(0.0, |m: f64, t| m.max(t.abs()))
    };
    let (alone, together) = (peak(false), peak(true));
    assert!(
        alone > 1.0,
        "the disagreeing plan loads the plate: {alone} N"
    );
    assert!(
        together < 0.5 * alone,
        "planned coupling: {together} N against {alone} N alone"
    );
}

/// The team as a planner that never hears the grip forces (the trait's default `set_forces`).
struct Deaf(coopdmp::team::Team<coopdmp::dmp::DiscreteShape>);

impl coopdmp::scene::DesiredSource for Deaf {
    fn agents(&self) -> usize {
        self.0.n_agents()
    }
    fn dims(&self) -> usize {
        self.0.n_dims()
    }
    fn set_cooperation(&mut self, on: bool, ramp: f64) -> coopdmp::Result<()> {
        self.0.set_cooperation(on, ramp)
    }
    fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> coopdmp::Result<()> {
        self.0.step(dt, measured)
    }
    fn positions(&self) -> &[f64] {
        self.0.positions()
    }
    fn velocities(&self) -> &[f64] {
        self.0.velocities()
    }
    fn accelerations(&self) -> &[f64] {
        self.0.accelerations()
    }
}

#[test]
fn the_team_feels_the_plates_internal_forces_and_they_balance() {
    use coopdmp::scene::{CouplingSource, Experiment};
    let config = SceneConfig::with_plate(PlateConfig::default(), Vector3::new(0.0, 0.0, 0.0));
    let corners = config.start.clone();
    let scene = Scene::new(config, Timeline::new(true)).unwrap();
    let mut experiment = Experiment::new(scene, plate_team(&corners, 0.05)).unwrap();
    experiment.set_coupling(CouplingSource::Measured);
    let mut largest = 0.0f64;
    for step in 0..1500 {
        experiment.step().unwrap();
        let scene = experiment.scene();
        let forces = experiment.source().forces();
        let tensions = &scene.latest_ref().unwrap().tensions;
        // The tensions along the grips' lines now (the planner's axes are x and y; the plate
        // lies flat, so nothing is lost in z).
        let want = recombined(&scene.positions(), scene.edges(), tensions);
        let scale = tensions.iter().fold(1e-9, |m: f64, t| m.max(t.abs()));
        for (k, f) in want.iter().enumerate() {
            for d in 0..2 {
                let got = forces[2 * k + d];
                assert!(
                    (got - f[d]).abs() <= 1e-12 * scale,
                    "step {step}, grip {k}, axis {d}: {got} N against {} N",
                    f[d]
                );
            }
        }
        for d in 0..2 {
            let net: f64 = (0..3).map(|k| forces[2 * k + d]).sum();
            assert!(
                net.abs() <= 1e-12 * scale,
                "step {step}: net {net} N on axis {d}"
            );
        }
        largest = largest.max(scale);
    }
    // The disagreeing plan (5 cm) squeezes the plate: there is something to feel.
    assert!(largest > 1.0, "largest tension {largest} N");
}

#[test]
fn with_force_gain_zero_the_forces_handed_to_the_team_change_no_bit() {
    use coopdmp::scene::{run_experiment, CouplingSource};
    let config = SceneConfig::with_plate(PlateConfig::default(), Vector3::new(0.0, 0.0, 0.0));
    let corners = config.start.clone();
    let timeline = || {
        let mut t = Timeline::new(true);
        t.push(1, 0.5, 0.8, Vector3::new(0.0, 10.0, 0.0)).unwrap();
        t
    };
    let mut hearing = plate_team(&corners, 0.05);
    hearing.set_force_coupling(0.0).unwrap();
    let (heard, hearing) = run_experiment(
        config.clone(),
        timeline(),
        hearing,
        CouplingSource::Measured,
        1.5,
    )
    .unwrap();
    let (deaf, _) = run_experiment(
        config,
        timeline(),
        Deaf(plate_team(&corners, 0.05)),
        CouplingSource::Measured,
        1.5,
    )
    .unwrap();
    // The team did get non-zero forces, and ignored them to the last bit.
    assert!(hearing.forces().iter().any(|f| *f != 0.0));
    assert!(heard == deaf, "the runs differ");
}

#[test]
fn at_rest_the_force_term_divides_every_tension_by_1_plus_k_kappa_f_over_beta() {
    // At rest the force term shifts each plan by kappa_F F_k / beta along the internal force
    // F_k on its grip. That shift is internal (no rigid motion of the plate follows it), so the
    // plate rests where it did and F = K (x - x_d - kappa_F F / beta): F = F_0 / (1 + K kappa_F /
    // beta), on every edge, where the measured coupling alone leaves F_0 (the rigid plate keeps
    // the measured distances, so it sees nothing to correct). plate_team's DMPs have beta = 6.25
    // and tau = 1 s, so the loop is stable for kappa_F < tau / D = 8.3e-3 m/N; half of that
    // gives a factor 1.1.
    use coopdmp::dmp::DiscreteParams;
    use coopdmp::scene::{run_experiment, CouplingSource};
    let config = SceneConfig::with_plate(PlateConfig::default(), Vector3::new(0.0, 0.0, 0.0));
    let corners = config.start.clone();
    let (gain, beta) = (4e-3, DiscreteParams::default().transformation.beta);
    let at_rest = |gain: f64| {
        let mut team = plate_team(&corners, 0.05);
        team.set_force_coupling(gain).unwrap();
        // 40 s: long settled (the DMPs' poles are at a few 1/s, their phase at 1e-80).
        let (records, _) = run_experiment(
            config.clone(),
            Timeline::new(true),
            team,
            CouplingSource::Measured,
            40.0,
        )
        .unwrap();
        records.last().unwrap().tensions
    };
    let (without, with) = (at_rest(0.0), at_rest(gain));
    let factor = 1.0 + K * gain / beta;
    let largest = without.iter().fold(0.0, |m: f64, t| m.max(t.abs()));
    assert!(
        largest > 1.0,
        "the disagreeing plan loads the plate: {without:?} N"
    );
    for (e, (t0, t)) in without.iter().zip(&with).enumerate() {
        assert!(
            (t - t0 / factor).abs() < 0.01 * largest / factor,
            "edge {e}: {t} N with the force term, {t0} N without, want {} N",
            t0 / factor
        );
    }
}

#[test]
fn a_light_plate_on_five_carriers_that_blows_up_is_reported_not_capped() {
    // Known limit: a plate light against its carriers (2 kg on five 10 kg grips, or 0.5 kg on
    // four) under gravity makes rapier's joint solve unstable within about 150 steps, and
    // rapier caps body speeds at 400 m/s. The scene must say so (a divergence) rather than
    // record the capped motion; a plate of 10 kg on the same five grips stays at rest.
    use coopdmp::scene::MAX_GRIP_SPEED;
    use coopdmp::Error;
    let run = |mass: f64| {
        let plate = PlateConfig::regular(5, 0.4, mass, 0.01);
        let config = SceneConfig {
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            ..SceneConfig::with_plate(plate, Vector3::zeros())
        };
        let held: Vec<_> = config
            .start
            .iter()
            .copied()
            .map(DesiredState::at_rest)
            .collect();
        let mut scene = Scene::new(config, Timeline::default()).unwrap();
        (0..400).try_for_each(|_| scene.step(&held)).map(|_| scene)
    };
    match run(2.0) {
        Err(Error::Divergence { what, value, .. }) => {
            assert_eq!(what, "speed");
            assert!(value > MAX_GRIP_SPEED);
        }
        other => panic!("expected a divergence, got {:?}", other.map(|s| s.steps())),
    }
    let heavy = run(10.0).unwrap();
    let fastest = heavy
        .velocities()
        .iter()
        .map(|v| v.norm())
        .fold(0.0, f64::max);
    assert!(fastest < 1.0, "{fastest} m/s");
}
