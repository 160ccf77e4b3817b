//! Cooperative team steps (eqs 15-17): N = 2 agents x 3 DoFs x 50 kernels (the paper's pair in
//! space), N = 10, 100, 1000 on a minimally rigid (Henneberg) graph, and a 10 s rollout at 1 kHz.

use coopdmp::dmp::DiscreteShape;
use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::formation::Formation;
use coopdmp::team::{Cooperation, Team};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

/// N agents in 3-D with deterministic goals in general position, each DMP with 50 random-ish
/// weights, the team on a minimally rigid graph, started 0.2 m off its goals.
pub fn team(n_agents: usize) -> Team<DiscreteShape> {
    let dims = 3;
    let steps = [2f64.sqrt(), 3f64.sqrt(), 5f64.sqrt()];
    let goals: Vec<f64> = (0..n_agents * dims)
        .map(|m| 4.0 * ((m / dims + 1) as f64 * steps[m % dims]).fract())
        .collect();
    let formation = Formation::minimally_rigid(&goals, dims, 1.0).unwrap();
    let dmps: Vec<DiscreteDmp> = (0..n_agents)
        .map(|i| {
            let mut d = DiscreteDmp::new(&DiscreteParams {
                n_dims: dims,
                n_basis: 50,
                ..DiscreteParams::default()
            })
            .unwrap();
            let w: Vec<f64> = (0..dims * 50)
                .map(|k| 20.0 * ((k + i) as f64 * 0.37).sin())
                .collect();
            d.set_weights(&w).unwrap();
            let g = &goals[i * dims..(i + 1) * dims];
            let s: Vec<f64> = g.iter().map(|v| v - 0.2).collect();
            d.reset(Some(&s), Some(g), None).unwrap();
            d
        })
        .collect();
    Team::new(
        &dmps,
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap()
}

fn bench_team(c: &mut Criterion) {
    let mut pair = team(2);
    c.bench_function("team_step_N2_n3_50k", |b| {
        b.iter(|| {
            if pair.time() > 0.9 {
                pair.reset(None, None).unwrap();
            }
            pair.step(black_box(1e-3), None).unwrap();
            black_box(pair.positions()[0])
        })
    });
    let mut group = c.benchmark_group("team_step_scaling");
    for n in [10usize, 100, 1000] {
        let mut t = team(n);
        let edges = t.formation().edges().len();
        group.throughput(Throughput::Elements((n + edges) as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                if t.time() > 0.9 {
                    t.reset(None, None).unwrap();
                }
                t.step(black_box(1e-3), None).unwrap();
                black_box(t.positions()[0])
            })
        });
    }
    group.finish();
    let mut pair = team(2);
    c.bench_function("team_rollout_10s_1kHz_N2_n3", |b| {
        b.iter(|| {
            pair.reset(None, None).unwrap();
            black_box(pair.rollout(1e-3, 10_000).unwrap().len())
        })
    });
}

criterion_group!(benches, bench_team);
criterion_main!(benches);
