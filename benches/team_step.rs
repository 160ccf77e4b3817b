//! Cooperative team steps (eqs 15-17): N = 2 agents x 3 DoFs x 50 kernels (the paper's pair in
//! space), N = 10, 100, 1000 on a minimally rigid (Henneberg) graph, a 10 s rollout at 1 kHz,
//! a sweep of 64 such pairs (one kappa each) rolled out one by one against `batch::rollout_many`,
//! and a 2-robot pose team step (position and orientation coupled, 50 kernels; issue 17).

use coopdmp::batch::{rollout_each, rollout_many, Rollable};
use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::dmp::{DiscreteShape, Shape};
use coopdmp::formation::Formation;
use coopdmp::team::{Cooperation, Team};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

/// N agents in 3-D with deterministic goals in general position, each DMP with 50 random-ish
/// weights, the team on a minimally rigid graph, started 0.2 m off its goals.
pub fn team(n_agents: usize) -> Team<DiscreteShape> {
    let (goals, dmps) = members(n_agents);
    let formation = Formation::minimally_rigid(&goals, 3, 1.0).unwrap();
    Team::new(
        &dmps,
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap()
}

/// The goals (flat, N x 3) and DMPs of [`team`].
fn members(n_agents: usize) -> (Vec<f64>, Vec<DiscreteDmp>) {
    let dims = 3;
    let steps = [2f64.sqrt(), 3f64.sqrt(), 5f64.sqrt()];
    let goals: Vec<f64> = (0..n_agents * dims)
        .map(|m| 4.0 * ((m / dims + 1) as f64 * steps[m % dims]).fract())
        .collect();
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
    (goals, dmps)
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
    // The floor of the arithmetic a step of the pair must do: the forcing of its 6 DoFs (50
    // kernels each, only those within the cutoff evaluated) at distinct phases, as the coupled
    // pair's per-DoF phases are (eq 17 slows each DoF by its own eta c_k^2), and the coupling
    // of its one edge (eq 10). A semi-implicit Euler step evaluates each once.
    let pair = team(2);
    let phases: Vec<f64> = (0..6).map(|k| 0.55 - 0.004 * k as f64).collect();
    let goals = pair.goals().to_vec();
    let (_, dmps) = members(2);
    let shapes: Vec<_> = dmps
        .iter()
        .map(|d| (d.shape().clone(), *d.transformation()))
        .collect();
    let mut forcing = [0.0; 6];
    c.bench_function("step_floor/forcing_6dof_50k_distinct_phases", |b| {
        b.iter(|| {
            for (i, (shape, tr)) in shapes.iter().enumerate() {
                let r = 3 * i..3 * i + 3;
                shape.forcing_all(
                    black_box(&phases[r.clone()]),
                    &goals[r.clone()],
                    tr,
                    &mut forcing[r],
                );
            }
            black_box(forcing[0])
        })
    });
    let x = pair.positions().to_vec();
    let mut coupling = [0.0; 6];
    c.bench_function("step_floor/coupling_N2_n3_one_edge", |b| {
        b.iter(|| {
            pair.formation()
                .coupling_into(black_box(&x), &mut coupling)
                .unwrap();
            black_box(coupling[0])
        })
    });
    let mut pair = team(2);
    c.bench_function("team_rollout_10s_1kHz_N2_n3", |b| {
        b.iter(|| {
            pair.reset(None, None).unwrap();
            black_box(pair.rollout(1e-3, 10_000).unwrap().len())
        })
    });
}

/// 64 pairs of the 10 s rollout, each with its own kappa (a sweep), reset before each run.
fn sweep() -> Vec<Team<DiscreteShape>> {
    (0..64)
        .map(|k| {
            let mut t = team(2);
            t.set_kappa(&[0.3 * k as f64; 6]).unwrap();
            t
        })
        .collect()
}

fn bench_batch(c: &mut Criterion) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("batch_64x_rollout_10s_N2_n3");
    // One iteration is 64 rollouts of 10 000 steps (about 0.25 s one by one); short windows,
    // because on a shared machine a long one rarely finds both cores free throughout.
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let mut teams = sweep();
    // The sweep keeps every record, as a researcher's loop does: 64 x 2.5 MB of fresh memory
    // per run, whose first touch (page faults) is part of the job for both ways.
    group.bench_function("sequential", |b| {
        b.iter(|| {
            let records: Vec<_> = teams
                .iter_mut()
                .map(|t| {
                    t.reset(None, None).unwrap();
                    t.rollout(1e-3, 10_000).unwrap()
                })
                .collect();
            black_box(records.len())
        })
    });
    let mut thread_counts = vec![1, cores];
    thread_counts.dedup();
    for &threads in &thread_counts {
        group.bench_with_input(
            BenchmarkId::new("rollout_many_threads", threads),
            &threads,
            |b, &threads| {
                b.iter(|| {
                    for t in teams.iter_mut() {
                        t.reset(None, None).unwrap();
                    }
                    let out = rollout_many(&mut teams, 1e-3, 10_000, Some(threads)).unwrap();
                    black_box(out.len())
                })
            },
        );
    }
    group.finish();

    // The same sweep recording every 10th step (`record_every`): 16 MB of records per run
    // instead of 160 MB, the same rows as the full records' every 10th.
    let mut group = c.benchmark_group("batch_64x_rollout_10s_N2_n3_record_every_10");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for &threads in &thread_counts {
        group.bench_with_input(BenchmarkId::new("threads", threads), &threads, |b, &th| {
            b.iter(|| {
                for t in teams.iter_mut() {
                    t.reset(None, None).unwrap();
                }
                let steps = [10_000; 64];
                let out = rollout_each(&mut teams, 1e-3, &steps, 10, Some(th)).unwrap();
                black_box(out.len())
            })
        });
    }
    group.finish();

    // The same sweep stepped without a record: what the threads give when fresh memory is not
    // part of the job (the split between compute and first-touch cost of the records).
    let mut group = c.benchmark_group("batch_64x_steps_10s_N2_n3_unrecorded");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let mut bare: Vec<Unrecorded> = sweep().into_iter().map(Unrecorded).collect();
    for &threads in &thread_counts {
        group.bench_with_input(BenchmarkId::new("threads", threads), &threads, |b, &th| {
            b.iter(|| {
                for t in bare.iter_mut() {
                    t.0.reset(None, None).unwrap();
                }
                black_box(
                    rollout_many(&mut bare, 1e-3, 10_000, Some(th))
                        .unwrap()
                        .len(),
                )
            })
        });
    }
    group.finish();
}

/// A team rolled out without recording (only the step count is kept).
struct Unrecorded(Team<DiscreteShape>);

impl Rollable for Unrecorded {
    type Record = usize;

    fn record_width(&self) -> usize {
        1
    }

    fn empty_record(&self, _rows: usize) -> usize {
        0
    }

    fn rollout_into(
        &mut self,
        dt: f64,
        n_steps: usize,
        _record_every: usize,
        out: &mut usize,
    ) -> coopdmp::Result<()> {
        for _ in 0..n_steps {
            self.0.step(dt, None)?;
            *out += 1;
        }
        Ok(())
    }
}

/// A 2-robot pose team (issue 17): two pose DMPs, 50 kernels per component, position and
/// orientation coupled (kappa_R = 10, L = 0.1 m/rad), started off their goals; one step.
fn bench_pose_team(c: &mut Criterion) {
    use coopdmp::cooperative::OrientationCoupling;
    use coopdmp::dmp::PhaseMode;
    use coopdmp::orientation::{exp, PoseDmp, PoseParams};
    use coopdmp::PoseTeam;
    let goals = [0.0, 0.0, 0.0, 0.5, 0.0, 0.1];
    let poses: Vec<PoseDmp> = (0..2)
        .map(|i| {
            let mut p = PoseDmp::new(&PoseParams::default()).unwrap();
            let w: Vec<f64> = (0..150)
                .map(|k| 20.0 * ((k + i) as f64 * 0.37).sin())
                .collect();
            p.set_weights(&w, &w).unwrap();
            let g = &goals[3 * i..3 * i + 3];
            let s: Vec<f64> = g.iter().map(|v| v - 0.2).collect();
            p.reset(
                Some(&s),
                Some(&exp(&[0.0, 0.1, 0.0])),
                Some(g),
                Some(&exp(&[0.0, 0.0, 0.3 + 0.1 * i as f64])),
            )
            .unwrap();
            p
        })
        .collect();
    let formation = Formation::from_positions(&goals, 3, &[(0, 1)], 1.0).unwrap();
    let exec = Execution {
        phase_mode: PhaseMode::Shared,
        ..Execution::default()
    };
    let mut team = PoseTeam::new(
        &poses,
        formation,
        Cooperation::paper_discrete(),
        OrientationCoupling::new(10.0, 0.1).unwrap(),
        exec,
    )
    .unwrap();
    c.bench_function("pose_team_step_N2_50k", |b| {
        b.iter(|| {
            if team.time() > 0.9 {
                team.reset().unwrap();
            }
            team.step(black_box(1e-3)).unwrap();
            black_box(team.positions()[0])
        })
    });
    // The same with the relative positions of a rigid grasp (the displacement coupling, issue
    // 17's pose coupling in full).
    let rel = team.relative_positions_from_goals();
    team.set_relative_positions(Some(&rel)).unwrap();
    team.reset().unwrap();
    c.bench_function("pose_team_step_N2_50k_relpos", |b| {
        b.iter(|| {
            if team.time() > 0.9 {
                team.reset().unwrap();
            }
            team.step(black_box(1e-3)).unwrap();
            black_box(team.positions()[0])
        })
    });
}

criterion_group!(benches, bench_team, bench_batch, bench_pose_team);
criterion_main!(benches);
