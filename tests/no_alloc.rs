//! No heap allocation in the step path once a DMP or team is built: a counting global allocator
//! counts the allocations made by this thread while it steps.

use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution, PeriodicDmp, PeriodicParams};
use coopdmp::formation::Formation;
use coopdmp::grasp::{PointGrasp, RigidGrasp};
use coopdmp::integrate::Scheme;
use coopdmp::team::{Cooperation, Team};

mod counting_alloc;
use counting_alloc::allocations;

fn dmp(scheme: Scheme, start: &[f64], goal: &[f64]) -> DiscreteDmp {
    let mut p = DiscreteParams {
        n_dims: 3,
        n_basis: 50,
        ..DiscreteParams::default()
    };
    p.execution.step.scheme = scheme;
    let mut d = DiscreteDmp::new(&p).unwrap();
    let w: Vec<f64> = (0..150).map(|k| (k as f64 * 0.3).sin()).collect();
    d.set_weights(&w).unwrap();
    d.reset(Some(start), Some(goal), None).unwrap();
    d
}

#[test]
fn stepping_dmps_and_teams_never_allocates() {
    for scheme in [Scheme::SemiImplicitEuler, Scheme::Rk4] {
        let mut single = dmp(scheme, &[0.0; 3], &[1.0; 3]);
        let measured = [0.1, 0.2, 0.3];
        assert_eq!(
            allocations(|| {
                for _ in 0..1000 {
                    single.step(1e-3, Some(&measured)).unwrap();
                }
            }),
            0
        );
        let mut periodic = PeriodicDmp::new(&PeriodicParams::default()).unwrap();
        assert_eq!(
            allocations(|| for _ in 0..1000 {
                periodic.step(1e-3, None).unwrap();
            }),
            0
        );
        let goals = [1.0, 0.0, 0.0, 1.0, 0.5, 0.0];
        let formation = Formation::from_positions(&goals, 3, &[(0, 1)], 1.0).unwrap();
        let mut exec = Execution::default();
        exec.step.scheme = scheme;
        let mut team = Team::new(
            &[
                dmp(scheme, &[0.0; 3], &goals[..3]),
                dmp(scheme, &[0.0, 0.7, 0.0], &goals[3..]),
            ],
            formation,
            Cooperation::paper_discrete(),
            exec,
        )
        .unwrap();
        let meas = [0.0, 0.0, 0.0, 0.0, 0.6, 0.0];
        assert_eq!(
            allocations(|| {
                for i in 0..1000 {
                    if i == 500 {
                        team.set_cooperation(false, 0.1).unwrap();
                    }
                    team.step(1e-3, None).unwrap();
                    team.step(1e-3, Some(&meas)).unwrap();
                }
            }),
            0
        );
    }
}

#[test]
fn stepping_quaternion_and_pose_dmps_never_allocates() {
    use coopdmp::orientation::{exp, PoseDmp, PoseParams, QuaternionDmp, QuaternionParams};
    let fb = coopdmp::dmp::Feedback {
        alpha_err: 1.0,
        gamma_err: 10.0,
    };
    let mut quat = QuaternionDmp::new(&QuaternionParams {
        feedback: fb,
        substeps: 2,
        ..QuaternionParams::default()
    })
    .unwrap();
    let w: Vec<f64> = (0..150).map(|k| (k as f64 * 0.3).sin()).collect();
    quat.set_weights(&w).unwrap();
    quat.set_goal(&exp(&[0.3, 0.2, 0.1])).unwrap();
    let measured = exp(&[0.0, 0.1, 0.0]);
    let mut pose = PoseDmp::new(&PoseParams {
        position_feedback: fb,
        orientation_feedback: fb,
        ..PoseParams::default()
    })
    .unwrap();
    pose.set_goal(Some(&[0.3, 0.0, 0.1]), Some(&exp(&[0.0, 0.0, 0.5])))
        .unwrap();
    assert_eq!(
        allocations(|| {
            for _ in 0..1000 {
                quat.step(1e-3, None).unwrap();
                quat.step(1e-3, Some(&measured)).unwrap();
                pose.step(1e-3, None, None).unwrap();
                pose.step(1e-3, Some(&[0.0, 0.01, 0.0]), Some(&measured))
                    .unwrap();
            }
        }),
        0
    );
}

#[test]
fn stepping_an_lwpr_fitted_quaternion_dmp_never_allocates() {
    use coopdmp::dmp::lwpr::LwprParams;
    use coopdmp::dmp::{FitOptions, Regression};
    use coopdmp::orientation::{exp, OrientationDemo, QuaternionDmp, QuaternionParams};
    let t: Vec<f64> = (0..301).map(|i| i as f64 * 0.005).collect();
    let q: Vec<f64> = t
        .iter()
        .flat_map(|&ti| exp(&[0.3 * ti, -0.2 * ti * ti, 0.1 * ti]))
        .collect();
    let demo = OrientationDemo::from_quaternions("demo", &t, &q).unwrap();
    let mut quat = QuaternionDmp::new(&QuaternionParams::default()).unwrap();
    let opts = FitOptions {
        regression: Regression::Lwpr(LwprParams::for_kernels(50)),
        tau_from_demo: true,
    };
    quat.fit(&[demo], &opts).unwrap();
    let measured = exp(&[0.0, 0.1, 0.0]);
    assert_eq!(
        allocations(|| {
            for _ in 0..1000 {
                quat.step(1e-3, None).unwrap();
                quat.step(1e-3, Some(&measured)).unwrap();
            }
        }),
        0
    );
}

#[test]
fn stepping_a_pose_team_never_allocates() {
    use coopdmp::cooperative::OrientationCoupling;
    use coopdmp::dmp::PhaseMode;
    use coopdmp::orientation::{exp, PoseDmp, PoseParams};
    use coopdmp::PoseTeam;
    let w: Vec<f64> = (0..150).map(|k| (k as f64 * 0.3).sin()).collect();
    let goals = [0.0, 0.0, 0.0, 0.4, 0.0, 0.1];
    let poses: Vec<PoseDmp> = (0..2)
        .map(|i| {
            let mut p = PoseDmp::new(&PoseParams::default()).unwrap();
            p.set_weights(&w, &w).unwrap();
            p.set_goal(
                Some(&goals[3 * i..3 * i + 3]),
                Some(&exp(&[0.1 * i as f64, 0.2, 0.0])),
            )
            .unwrap();
            p
        })
        .collect();
    let formation = Formation::from_positions(&goals, 3, &[(0, 1)], 1.0).unwrap();
    for scheme in [Scheme::SemiImplicitEuler, Scheme::Rk4] {
        let mut exec = Execution {
            phase_mode: PhaseMode::Shared,
            ..Execution::default()
        };
        exec.step.scheme = scheme;
        let mut team = PoseTeam::new(
            &poses,
            formation.clone(),
            Cooperation::paper_discrete(),
            OrientationCoupling::new(10.0, 0.1).unwrap(),
            exec,
        )
        .unwrap();
        team.set_relative_orientations(&exp(&[0.0, 0.0, 0.2]))
            .unwrap();
        assert_eq!(
            allocations(|| {
                for i in 0..1000 {
                    if i == 500 {
                        team.set_cooperation(false, 0.1).unwrap();
                    }
                    team.step(1e-3).unwrap();
                }
            }),
            0
        );
        // And with the relative positions of a rigid grasp (the displacement coupling).
        let rel = team.relative_positions_from_goals();
        team.set_relative_positions(Some(&rel)).unwrap();
        team.reset().unwrap();
        assert_eq!(
            allocations(|| {
                for _ in 0..1000 {
                    team.step(1e-3).unwrap();
                }
            }),
            0
        );
    }
}

#[test]
fn the_beam_scene_step_allocates_a_bounded_number_of_times_independent_of_the_run_length() {
    // rapier 0.36's own pipeline allocates a few small vectors per rapier step (the scene's code
    // adds none); what must never happen is growth: the count per step is constant over a long
    // run, with point masses and with arms. Traced with a backtrace-printing allocator: point
    // masses (one rapier step per scene step) 3 in release (4 in debug: `ModifiedObjects`
    // re-grown after rapier takes it, the joint set's active interactions, `StageSync::new`, a
    // debug-only validation); arms 23 at 2 substeps when a scene step was one rapier step
    // (rapier's multibody `update_mass_matrix` makes 4 per arm and substep: LU and dynamic
    // matrices), 28 in debug now that the beam's force takes a rapier step per substep.
    use coopdmp::impedance::DesiredState;
    use coopdmp::scene::{BeamConfig, Robot, Scene, SceneConfig, Timeline};
    use nalgebra::Vector3;
    // Bounds per step, and per substep for the arms.
    for (robot, per_step, per_substep) in [(Robot::Point, 8, 0), (Robot::lwr(), 0, 20)] {
        let config = SceneConfig {
            start: vec![Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)],
            beam: Some(BeamConfig::default()),
            capacity: 20_000,
            ..SceneConfig::for_robot(robot.clone())
        };
        let bound = per_step + per_substep * config.solver_iterations;
        let desired = config
            .start
            .iter()
            .copied()
            .map(DesiredState::at_rest)
            .collect::<Vec<_>>();
        let mut scene = Scene::new(config, Timeline::default()).unwrap();
        for _ in 0..100 {
            scene.step(&desired).unwrap();
        }
        let early = allocations(|| {
            for _ in 0..1000 {
                scene.step(&desired).unwrap();
            }
        });
        for _ in 0..5000 {
            scene.step(&desired).unwrap();
        }
        let late = allocations(|| {
            for _ in 0..1000 {
                scene.step(&desired).unwrap();
            }
        });
        let name = robot.name();
        eprintln!(
            "beam scene ({name}): {} allocations per step (rapier internals)",
            early as f64 / 1000.0
        );
        assert_eq!(
            early, late,
            "{name}: allocations per 1000 steps changed: {early} -> {late}"
        );
        assert!(
            early <= bound * 1000,
            "{name}: {early} allocations in 1000 steps"
        );
    }
}

#[test]
fn the_plate_scene_step_allocates_a_bounded_number_of_times_independent_of_the_run_length() {
    // Three point carriers on a triangle plate: the scene's own step (edge tensions included)
    // adds nothing to rapier's allocations, free (one rapier step per scene step) and with a
    // grip held (one rapier step per substep, the joints' impulses summed).
    use coopdmp::impedance::DesiredState;
    use coopdmp::scene::{PlateConfig, Scene, SceneConfig, Timeline};
    use nalgebra::Vector3;
    for held in [false, true] {
        let config = SceneConfig {
            capacity: 20_000,
            ..SceneConfig::with_plate(PlateConfig::default(), Vector3::zeros())
        };
        let mut timeline = Timeline::default();
        if held {
            timeline.hold(1, 0.0, 100.0).unwrap();
        }
        // Measured in debug: 4 per step free, 18 held (8 substeps).
        let bound = if held {
            3 * config.solver_iterations
        } else {
            8
        };
        let desired: Vec<_> = config
            .start
            .iter()
            .map(|x| DesiredState::at_rest(x + Vector3::new(0.01, 0.0, 0.0)))
            .collect();
        let mut scene = Scene::new(config, timeline).unwrap();
        for _ in 0..100 {
            scene.step(&desired).unwrap();
        }
        let early = allocations(|| {
            for _ in 0..1000 {
                scene.step(&desired).unwrap();
            }
        });
        for _ in 0..5000 {
            scene.step(&desired).unwrap();
        }
        let late = allocations(|| {
            for _ in 0..1000 {
                scene.step(&desired).unwrap();
            }
        });
        eprintln!(
            "plate scene (held {held}): {} allocations per step (rapier internals)",
            early as f64 / 1000.0
        );
        assert_eq!(early, late, "held {held}: {early} -> {late} per 1000 steps");
        assert!(early <= bound * 1000, "held {held}: {early} in 1000 steps");
    }
}

#[test]
fn splitting_grip_wrenches_never_allocates() {
    use nalgebra::Vector3;
    let p = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.5, 0.0, 0.0),
        Vector3::new(0.25, 0.4, 0.0),
    ];
    let rigid = RigidGrasp::new(&p, None).unwrap();
    let point = PointGrasp::new(&p, None).unwrap();
    let wrenches: Vec<f64> = (0..18).map(|k| (k as f64 * 0.7).sin()).collect();
    let mut internal = vec![0.0; 18];
    let mut split = point.zero_split();
    assert_eq!(
        allocations(|| {
            for _ in 0..1000 {
                rigid.internal_into(&wrenches, &mut internal).unwrap();
                point.split_into(&wrenches[..9], &mut split).unwrap();
            }
        }),
        0
    );
}
