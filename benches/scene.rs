//! The rapier scene: one step of the beam scene (two impedance-driven end-effectors on a beam),
//! of the plate scene (three on a triangle plate) and of the 6-D scene (rigid grips), and a whole
//! Fig. 6 experiment (10 s at 1 kHz, the cooperative DMPs planning, the beam carried).

use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::formation::Formation;
use coopdmp::impedance::{DesiredOrientation, DesiredState};
use coopdmp::scene::{
    run_experiment, BeamConfig, CouplingSource, Grip, PlateConfig, Scene, SceneConfig, Timeline,
};
use coopdmp::team::{Cooperation, Team};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{UnitQuaternion, Vector3};
use std::hint::black_box;

fn config() -> SceneConfig {
    SceneConfig {
        start: vec![Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0)],
        beam: Some(BeamConfig::default()),
        ..SceneConfig::default()
    }
}

/// The paper's pair (Table I), goals 5 cm wider than the beam so the plans violate the formation.
fn team() -> Team<coopdmp::dmp::DiscreteShape> {
    let dmp = |start: [f64; 2], goal: [f64; 2]| {
        let mut d = DiscreteDmp::new(&DiscreteParams {
            n_dims: 2,
            n_basis: 50,
            ..DiscreteParams::paper(2, 50)
        })
        .unwrap();
        d.reset(Some(&start), Some(&goal), None).unwrap();
        d
    };
    let formation = Formation::from_positions(&[0.6, 0.0, 0.6, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    Team::new(
        &[dmp([0.0, 0.0], [0.6, 0.0]), dmp([0.0, 0.5], [0.6, 0.55])],
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap()
}

fn bench_scene(c: &mut Criterion) {
    let cfg = config();
    let desired = cfg
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect::<Vec<_>>();
    let mut scene = Scene::new(cfg.clone(), Timeline::default()).unwrap();
    c.bench_function("scene_step_beam", |b| {
        b.iter(|| {
            if scene.steps() >= 50_000 {
                scene = Scene::new(cfg.clone(), Timeline::default()).unwrap();
            }
            scene.step(black_box(&desired)).unwrap();
        })
    });
    // Issue 18's speed target: three point carriers and the triangle plate (0.5 m, 2 kg) under
    // gravity, the edge tensions split every step; at most 10 us.
    let plate = SceneConfig {
        gravity: Vector3::new(0.0, 0.0, -9.81),
        ..SceneConfig::with_plate(PlateConfig::default(), Vector3::zeros())
    };
    let held: Vec<_> = plate
        .start
        .iter()
        .copied()
        .map(DesiredState::at_rest)
        .collect();
    let mut scene = Scene::new(plate.clone(), Timeline::default()).unwrap();
    c.bench_function("scene_step_plate3", |b| {
        b.iter(|| {
            if scene.steps() >= 50_000 {
                scene = Scene::new(plate.clone(), Timeline::default()).unwrap();
            }
            scene.step(black_box(&held)).unwrap();
        })
    });
    // Issue 17's speed target: the 6-D scene, two rigid carriers welded to the beam under
    // gravity, tracking a desired pose that turns, the internal wrench split every step; at
    // least 100 times faster than real time (<= 10 us a 1 ms step).
    let rigid = SceneConfig {
        grip: Grip::Rigid,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        ..SceneConfig::default()
    };
    let poses: Vec<(Vec<DesiredState>, Vec<DesiredOrientation>)> = (0..1000)
        .map(|i| {
            let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 1e-3 * i as f64);
            let x = rigid
                .start
                .iter()
                .map(|p| DesiredState::at_rest(turn * p))
                .collect();
            (x, vec![DesiredOrientation::at_rest(turn); 2])
        })
        .collect();
    let mut scene = Scene::new(rigid.clone(), Timeline::default()).unwrap();
    c.bench_function("scene_step_rigid6", |b| {
        b.iter(|| {
            if scene.steps() >= 50_000 {
                scene = Scene::new(rigid.clone(), Timeline::default()).unwrap();
            }
            let (x, q) = &poses[scene.steps() % poses.len()];
            scene.step_pose(black_box(x), black_box(q)).unwrap();
        })
    });
    let mut group = c.benchmark_group("experiment");
    group.sample_size(10);
    group.bench_function("fig6_10s_beam_planned_coupling", |b| {
        b.iter(|| {
            let (records, _) = run_experiment(
                config(),
                Timeline::new(true),
                team(),
                CouplingSource::Planned,
                10.0,
            )
            .unwrap();
            black_box(records.len())
        })
    });
    group.finish();
}

criterion_group!(benches, bench_scene);
criterion_main!(benches);
