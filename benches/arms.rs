//! The scene with two articulated arms carrying the beam under gravity, against the point-mass
//! reference: one 1 ms step each, and a 1 s carrying run (1000 steps) through the closed loop
//! with the cooperative DMP team. Real time is 1 ms per step: 20 times faster than real time is a
//! step in under 50 us.
//!
//! Measured on the shared 2-core build machine (load average 1.8-2.7, 2026-12-13 23:52 UTC,
//! `cargo bench --bench arms -- --warm-up-time 2 --measurement-time 5`):
//!
//! | model                          | step (at rest, beam, gravity) | 1 s carry, closed loop |
//! |--------------------------------|-------------------------------|------------------------|
//! | point, 4 substeps (default)    | 4.28 us (234x real time)      | 4.89 ms (204x)         |
//! | arms, 2 substeps (default)     | 43.3 us (23x)                 | 43.9 ms (22.8x)        |
//! | arms, 4 substeps               | 81.2 us (12x)                 | 76.4 ms (13.1x)        |
//!
//! About 80 % of an arm step is rapier (`Multibody::update_mass_matrix`, once per substep and
//! arm, on dynamic-size nalgebra matrices), under 10 % the controller: the substep count is the
//! knob, and 2 substeps are converged to within 1.2 mm and 3 % of the internal force of 8
//! (`tests/arms.rs`).

use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::formation::Formation;
use coopdmp::scene::{
    run_experiment, BeamConfig, CouplingSource, DesiredOrientation, DesiredState, Grip, Robot,
    Scene, SceneConfig, Timeline, STANDARD_GRAVITY,
};
use coopdmp::team::{Cooperation, Team};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use std::hint::black_box;

/// The beam under gravity between the grips of `robot`, with `substeps` solver substeps per
/// step (rapier's `num_solver_iterations`; the scene's default is 8 with point masses, 2 with
/// arms). rapier rebuilds each arm's mass matrix every substep, which is most of an arm scene's
/// cost.
fn config(robot: Robot, substeps: usize) -> SceneConfig {
    SceneConfig {
        robot,
        beam: Some(BeamConfig::default()),
        gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        start: vec![Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)],
        capacity: 1000,
        solver_iterations: substeps,
        ..SceneConfig::default()
    }
}

/// The models benched: name, robot, substeps (each robot's default, and arms at the point
/// masses' 4).
fn models() -> [(&'static str, Robot, usize); 3] {
    let (point, lwr) = (Robot::Point, Robot::lwr());
    [
        ("point", point.clone(), point.default_solver_iterations()),
        ("lwr", lwr.clone(), lwr.default_solver_iterations()),
        ("lwr_4substeps", lwr, 4),
    ]
}

/// The Fig. 3 carrying motion: both grips 0.6 m in +x, 0.5 m apart along y.
fn team() -> Team<coopdmp::dmp::DiscreteShape> {
    let dmp = |start: [f64; 2], goal: [f64; 2]| {
        let mut d = DiscreteDmp::new(&DiscreteParams {
            n_dims: 2,
            n_basis: 10,
            ..DiscreteParams::default()
        })
        .unwrap();
        d.reset(Some(&start), Some(&goal), None).unwrap();
        d
    };
    let dmps = [dmp([0.0, 0.0], [0.6, 0.0]), dmp([0.0, 0.5], [0.6, 0.5])];
    let formation = Formation::from_positions(&[0.6, 0.0, 0.6, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    Team::new(
        &dmps,
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap()
}

fn bench_arms(c: &mut Criterion) {
    for (name, robot, substeps) in models() {
        let cfg = config(robot, substeps);
        let desired = cfg
            .start
            .iter()
            .copied()
            .map(DesiredState::at_rest)
            .collect::<Vec<_>>();
        let mut scene = Scene::new(cfg.clone(), Timeline::default()).unwrap();
        c.bench_function(&format!("scene_step_{name}_beam"), |b| {
            b.iter(|| {
                if scene.steps() >= 1000 {
                    // Fresh records, so the bench measures stepping, not record growth.
                    scene = Scene::new(cfg.clone(), Timeline::default()).unwrap();
                }
                scene.step(black_box(&desired)).unwrap();
            })
        });
    }
    // The arms holding the beam rigidly (fixed joints, the 6-D impedance), at rest under gravity.
    let rigid = SceneConfig {
        grip: Grip::Rigid,
        ..config(Robot::lwr(), Robot::lwr().default_solver_iterations())
    };
    let desired: Vec<_> = rigid
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect();
    let mut scene = Scene::new(rigid.clone(), Timeline::default()).unwrap();
    let orientations: Vec<_> = (0..2)
        .map(|k| DesiredOrientation::at_rest(scene.orientation(k)))
        .collect();
    c.bench_function("scene_step_lwr_rigid_beam", |b| {
        b.iter(|| {
            if scene.steps() >= 1000 {
                scene = Scene::new(rigid.clone(), Timeline::default()).unwrap();
            }
            scene
                .step_pose(black_box(&desired), black_box(&orientations))
                .unwrap();
        })
    });
    let mut group = c.benchmark_group("carry_1s");
    group.sample_size(10);
    for (name, robot, substeps) in models() {
        group.bench_function(name, |b| {
            b.iter(|| {
                let (records, _) = run_experiment(
                    config(robot.clone(), substeps),
                    Timeline::default(),
                    team(),
                    CouplingSource::Planned,
                    1.0,
                )
                .unwrap();
                black_box(records.len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_arms);
criterion_main!(benches);
