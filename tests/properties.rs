//! Property tests of the core invariants over many random cases, drawn from a small seeded
//! generator written here (no extra crates), so every failure is reproducible from its case number.
//!
//! - A DMP reaches its goal from any start (eqs 1-2: with the phase gone, the transformation
//!   system is a stable spring-damper towards `g`).
//! - A held formation needs no correction: `c(x) = 0` whenever every edge has its length (eq 10).
//! - The coupling is symmetric: over one edge `c_i = -c_j`, and over the whole graph
//!   `sum_i c_i = 0` (a formation law exerts no net "force" on the team).
//! - The coupling is minus the gradient of the potential (eq 9), checked by central differences.
//! - The state bound: a step that leaves [`MAX_STATE`] stops with a divergence naming the step,
//!   the agent and the value, and a rollout keeps the rows up to it.
//! - Determinism: stepping N times equals one rollout of N steps bit for bit, and rollouts on
//!   several threads give the bits of one thread (no hidden shared state, fixed dt).

use coopdmp::dmp::{DiscreteDmp, DiscreteParams, PeriodicDmp, PeriodicParams};
use coopdmp::formation::Formation;
use coopdmp::integrate::MAX_STATE;
use coopdmp::team::{Cooperation, Team};
use coopdmp::Error;

/// splitmix64: tiny and fully specified.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    /// Uniform integer in [lo, hi].
    fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
    fn vec(&mut self, len: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..len).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// A random connected graph: a random spanning tree plus some random extra edges.
fn random_pairs(rng: &mut Rng, n_agents: usize) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    for j in 1..n_agents {
        pairs.push((rng.int(0, j - 1), j));
    }
    for _ in 0..rng.int(0, n_agents) {
        let (a, b) = (rng.int(0, n_agents - 1), rng.int(0, n_agents - 1));
        let p = (a.min(b), a.max(b));
        if a != b && !pairs.contains(&p) {
            pairs.push(p);
        }
    }
    pairs
}

/// A random formation with random distances and gains (generally not realisable).
fn random_formation(rng: &mut Rng) -> (Formation, Vec<f64>) {
    let n_dims = rng.int(1, 3);
    let n_agents = rng.int(2, 8);
    let edges: Vec<_> = random_pairs(rng, n_agents)
        .into_iter()
        .map(|(i, j)| (i, j, rng.uniform(0.05, 3.0), rng.uniform(0.1, 5.0)))
        .collect();
    let f = Formation::from_edges(n_agents, n_dims, &edges).unwrap();
    let x = rng.vec(n_agents * n_dims, -2.0, 2.0);
    (f, x)
}

#[test]
fn a_discrete_dmp_reaches_its_goal_from_random_starts_with_random_weights() {
    let mut rng = Rng(1);
    for case in 0..200 {
        let n = rng.int(1, 3);
        let mut dmp = DiscreteDmp::new(&DiscreteParams {
            n_dims: n,
            n_basis: 10,
            ..DiscreteParams::default()
        })
        .unwrap();
        dmp.set_weights(&rng.vec(n * 10, -50.0, 50.0)).unwrap();
        let start = rng.vec(n, -5.0, 5.0);
        let goal = rng.vec(n, -5.0, 5.0);
        dmp.reset(Some(&start), Some(&goal), None).unwrap();
        // tau = 1 s, alpha = 25: the forcing has died out and the spring settled after 4 s.
        dmp.rollout(0.002, 2000).unwrap();
        for k in 0..n {
            let e = (dmp.position()[k] - goal[k]).abs();
            assert!(e < 1e-3 * (1.0 + goal[k].abs()), "case {case}: error {e}");
        }
    }
}

#[test]
fn a_held_formation_has_zero_coupling() {
    let mut rng = Rng(2);
    for case in 0..500 {
        let n_dims = rng.int(1, 3);
        let n_agents = rng.int(2, 9);
        let goals = rng.vec(n_agents * n_dims, -3.0, 3.0);
        let pairs = random_pairs(&mut rng, n_agents);
        let f = Formation::from_positions(&goals, n_dims, &pairs, rng.uniform(0.1, 10.0)).unwrap();
        // Any rigid motion of the goals holds every distance: shift, and rotate in the plane.
        let shift = rng.vec(n_dims, -10.0, 10.0);
        let angle = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let (sn, cs) = angle.sin_cos();
        let mut x = goals.clone();
        for p in x.chunks_mut(n_dims) {
            if n_dims >= 2 {
                let (a, b) = (p[0], p[1]);
                p[0] = cs * a - sn * b;
                p[1] = sn * a + cs * b;
            }
            for k in 0..n_dims {
                p[k] += shift[k];
            }
        }
        let c = f.coupling(&x).unwrap();
        let scale = 1.0 + x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for v in c {
            assert!(v.abs() < 1e-12 * scale, "case {case}: c = {v}");
        }
    }
}

#[test]
fn the_coupling_of_one_edge_is_antisymmetric_and_sums_to_zero_over_any_graph() {
    let mut rng = Rng(3);
    for case in 0..500 {
        let (f, x) = random_formation(&mut rng);
        let n = f.n_dims();
        let c = f.coupling(&x).unwrap();
        for k in 0..n {
            let total: f64 = (0..f.n_agents()).map(|i| c[i * n + k]).sum();
            let mag: f64 = (0..f.n_agents()).map(|i| c[i * n + k].abs()).sum();
            assert!(
                total.abs() <= 1e-12 * (1.0 + mag),
                "case {case}: sum {total}"
            );
        }
        // One edge on its own: c_i = -c_j exactly (the same product, negated).
        let e = f.edges()[0];
        let single = Formation::from_edges(f.n_agents(), n, &[(e.i, e.j, e.distance, e.gain)]);
        let c1 = single.unwrap().coupling(&x).unwrap();
        for k in 0..n {
            assert_eq!(c1[e.i * n + k], -c1[e.j * n + k], "case {case}");
        }
    }
}

#[test]
fn the_coupling_is_minus_the_gradient_of_the_potential() {
    let mut rng = Rng(4);
    for case in 0..300 {
        let (f, x) = random_formation(&mut rng);
        let c = f.coupling(&x).unwrap();
        let h = 1e-6;
        for m in 0..x.len() {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[m] += h;
            xm[m] -= h;
            let grad = (f.potential(&xp).unwrap() - f.potential(&xm).unwrap()) / (2.0 * h);
            assert!(
                (c[m] + grad).abs() < 1e-5 * (1.0 + c[m].abs()),
                "case {case}, entry {m}: c = {}, -dP/dx = {}",
                c[m],
                -grad
            );
        }
    }
}

#[test]
fn the_coupling_jacobian_is_symmetric_and_matches_differences_of_the_coupling() {
    let mut rng = Rng(5);
    for case in 0..100 {
        let (f, x) = random_formation(&mut rng);
        let jac = f.coupling_jacobian(&x).unwrap();
        let h = 1e-6;
        for b in 0..x.len() {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[b] += h;
            xm[b] -= h;
            let (cp, cm) = (f.coupling(&xp).unwrap(), f.coupling(&xm).unwrap());
            for a in 0..x.len() {
                // Symmetric to rounding: the blocks of several edges are summed in edge order.
                let asym = (jac[(a, b)] - jac[(b, a)]).abs();
                assert!(
                    asym <= 1e-12 * (1.0 + jac[(a, b)].abs()),
                    "case {case}: {asym}"
                );
                let fd = (cp[a] - cm[a]) / (2.0 * h);
                assert!(
                    (jac[(a, b)] - fd).abs() < 1e-4 * (1.0 + fd.abs()),
                    "case {case}"
                );
            }
        }
    }
}

#[test]
fn random_teams_stay_finite_or_stop_with_a_divergence_never_with_nan() {
    let mut rng = Rng(6);
    for case in 0..100 {
        let n_dims = rng.int(1, 3);
        let n_agents = rng.int(2, 5);
        let goals = rng.vec(n_agents * n_dims, -2.0, 2.0);
        let pairs = random_pairs(&mut rng, n_agents);
        let f = Formation::from_positions(&goals, n_dims, &pairs, 1.0).unwrap();
        let dmps: Vec<DiscreteDmp> = (0..n_agents)
            .map(|i| {
                let mut d = DiscreteDmp::new(&DiscreteParams {
                    n_dims,
                    n_basis: 8,
                    ..DiscreteParams::default()
                })
                .unwrap();
                d.set_weights(&rng.vec(n_dims * 8, -100.0, 100.0)).unwrap();
                let g = &goals[i * n_dims..(i + 1) * n_dims];
                d.reset(Some(&rng.vec(n_dims, -3.0, 3.0)), Some(g), None)
                    .unwrap();
                d
            })
            .collect();
        // Gains from tame to absurd (up to the largest GAIN_RANGE allows): the absurd ones must
        // end in a divergence, never in NaN.
        let kappa = 10f64.powf(rng.uniform(-2.0, 9.0));
        let coop = Cooperation {
            kappa,
            eta: 10f64.powf(rng.uniform(-2.0, 9.0)),
            sync: 0.0,
        };
        let mut team = Team::new(&dmps, f, coop, Default::default()).unwrap();
        match team.rollout(1e-3, 500) {
            Ok(r) => {
                assert!(r
                    .x
                    .iter()
                    .chain(&r.v)
                    .chain(&r.coupling)
                    .all(|v| v.is_finite()));
                assert!(r.x.iter().all(|v| v.abs() <= MAX_STATE));
            }
            Err(Error::Divergence {
                step, agent, value, ..
            }) => {
                assert!((1..=500).contains(&step) && agent < n_agents, "case {case}");
                // A state entry beyond the bound, or an output that overflowed.
                assert!(value.abs() > MAX_STATE || !value.is_finite(), "case {case}");
            }
            Err(e) => panic!("case {case}: unexpected error {e}"),
        }
    }
}

#[test]
fn leaving_max_state_is_a_divergence_with_step_agent_and_value_and_the_record_up_to_it() {
    // A spring towards a goal at 0 released from rest at 0.9 MAX_STATE with an absurd forcing: the
    // state crosses the bound while still finite.
    let mut dmp = DiscreteDmp::new(&DiscreteParams::default()).unwrap();
    dmp.set_weights(&vec![1e15; 50]).unwrap();
    let mut out = coopdmp::dmp::Rollout {
        n_dims: 1,
        ..Default::default()
    };
    let err = dmp.rollout_into(1e-3, 1000, &mut out).unwrap_err();
    let Error::Divergence {
        step, agent, value, ..
    } = err
    else {
        panic!("expected a divergence, got {err}");
    };
    assert!(
        value.is_finite() && value.abs() > MAX_STATE,
        "value {value}"
    );
    assert_eq!(agent, 0);
    assert_eq!(
        out.len(),
        step,
        "rows: the start and every step before the failing one"
    );
    assert!(out.x.iter().all(|v| v.abs() <= MAX_STATE));

    // The same in a team: agent 1 carries the absurd forcing.
    let mk = |w: f64, g: f64| {
        let mut d = DiscreteDmp::new(&DiscreteParams::default()).unwrap();
        d.set_weights(&vec![w; 50]).unwrap();
        d.reset(Some(&[g]), Some(&[g]), None).unwrap();
        d
    };
    let f = Formation::from_positions(&[0.0, 1.0], 1, &[(0, 1)], 1.0).unwrap();
    let mut team = Team::new(
        &[mk(0.0, 0.0), mk(1e15, 1.0)],
        f,
        Cooperation::paper_discrete(),
        Default::default(),
    )
    .unwrap();
    let mut rec = coopdmp::team::TeamRollout::default();
    let err = team.rollout_into(1e-3, 1000, &mut rec).unwrap_err();
    match err {
        Error::Divergence {
            step, agent, value, ..
        } => {
            assert!(agent == 1 || agent == 0);
            assert!(value.abs() > MAX_STATE || !value.is_finite());
            assert_eq!(rec.len(), step);
        }
        e => panic!("expected a divergence, got {e}"),
    }
}

#[test]
fn inputs_beyond_max_state_are_invalid_arguments() {
    let mut dmp = DiscreteDmp::new(&DiscreteParams::default()).unwrap();
    let huge = [2.0 * MAX_STATE];
    for r in [
        dmp.reset(Some(&huge), None, None),
        dmp.set_goal(&huge),
        dmp.step(1e-3, Some(&huge)),
    ] {
        assert!(matches!(r, Err(Error::InvalidArgument { .. })), "{r:?}");
    }
    let f = Formation::from_edges(2, 1, &[(0, 1, 1.0, 1.0)]).unwrap();
    assert!(f.coupling(&[0.0, 1e300]).is_err());
    assert!(Formation::from_edges(2, 1, &[(0, 1, 1e300, 1.0)]).is_err());
    // A gain that would overflow the potential is refused (GAIN_RANGE); within the range the
    // potential at the largest positions stays finite.
    assert!(Formation::from_edges(2, 1, &[(0, 1, 1.0, 1e300)]).is_err());
    let g = Formation::from_edges(2, 1, &[(0, 1, 1.0, 1e9)]).unwrap();
    assert!(g.potential(&[-MAX_STATE, MAX_STATE]).unwrap().is_finite());
}

/// Regression: a fit that failed halfway left tau and the kernels of the new demonstration with
/// the old weights and a stale forcing cache.
#[test]
fn a_failed_fit_leaves_the_dmp_unchanged() {
    let mut dmp = DiscreteDmp::new(&DiscreteParams::default()).unwrap();
    dmp.set_weights(&(0..50).map(|i| i as f64).collect::<Vec<_>>())
        .unwrap();
    let before = dmp.clone();
    // A demo whose times are so close that the finite differences overflow: weights non-finite.
    let t = [0.0, 1e-300, 2e-300, 3e-300];
    let y = [0.0, 1.0, 0.0, 1.0];
    let demo = coopdmp::dmp::Demo::new("demo", &t, &y, 1, None, None).unwrap();
    let opts = coopdmp::dmp::FitOptions {
        tau_from_demo: true,
        ..Default::default()
    };
    let mut small = DiscreteDmp::new(&DiscreteParams {
        n_basis: 3,
        ..DiscreteParams::default()
    })
    .unwrap();
    let small_before = small.clone();
    assert!(small.fit(std::slice::from_ref(&demo), &opts).is_err());
    assert_eq!(small.transformation(), small_before.transformation());
    let (mut a, mut b) = (small, small_before);
    a.rollout(1e-3, 100).unwrap();
    b.rollout(1e-3, 100).unwrap();
    assert_eq!(a.state(), b.state());
    assert!(dmp.fit(&[demo], &opts).is_err());
    assert_eq!(dmp.transformation(), before.transformation());
    assert_eq!(dmp.weights(), before.weights());

    let mut per = PeriodicDmp::new(&PeriodicParams::default()).unwrap();
    let omega = per.omega();
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 1e-300).collect();
    let y: Vec<f64> = (0..100).map(|i| (i % 2) as f64).collect();
    let bad = coopdmp::dmp::Demo::new("demo", &t, &y, 1, None, None).unwrap();
    let opts = coopdmp::dmp::PeriodicFitOptions {
        omega: Some(2.0),
        ..Default::default()
    };
    assert!(per.fit(&[bad], &opts).is_err());
    assert_eq!(per.omega(), omega);
}

#[test]
fn absurd_sizes_are_errors_not_aborts_or_hangs() {
    let mut p = DiscreteParams {
        n_basis: 1 << 40,
        ..DiscreteParams::default()
    };
    assert!(DiscreteDmp::new(&p).is_err());
    p.n_basis = 50;
    p.n_dims = 1 << 40;
    assert!(DiscreteDmp::new(&p).is_err());
    p.n_dims = 1;
    p.execution.step.substeps = usize::MAX;
    assert!(DiscreteDmp::new(&p).is_err());
    let mut dmp = DiscreteDmp::new(&DiscreteParams::default()).unwrap();
    assert!(dmp.rollout(1e-3, 100_000_000).is_err());
    assert!(dmp.rollout(1e-3, usize::MAX).is_err());
}

/// Regression: nalgebra's `complex_eigenvalues()` gave `-2 + NaN i` for the system Jacobian of
/// an equilibrium found from goals where two agents coincide.
#[test]
fn equilibria_of_coinciding_goals_have_finite_eigenvalues() {
    use coopdmp::equilibria::{find_equilibria, sampled_starts, Gains, SolverOptions};
    let f = Formation::from_edges(
        3,
        2,
        &[(0, 1, 1.0, 1.0), (1, 2, 1.0, 1.0), (0, 2, 1.0, 1.0)],
    )
    .unwrap();
    let goals = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let gains = Gains {
        alpha: 1.0,
        beta: 1.0,
        kappa: 1.0,
        tau: 1.0,
    };
    let starts = sampled_starts(&goals, 2, 64, 0.0, 0).unwrap();
    let found = find_equilibria(&f, &goals, &starts, &gains, &SolverOptions::default()).unwrap();
    assert!(!found.is_empty());
    for e in found {
        assert!(
            e.eigenvalues
                .iter()
                .all(|l| l.re.is_finite() && l.im.is_finite()),
            "{:?}",
            e.eigenvalues
        );
    }
}

/// A random periodic pair and a random discrete team, for the determinism checks.
fn random_teams(
    rng: &mut Rng,
) -> (
    Team<coopdmp::dmp::PeriodicShape>,
    Team<coopdmp::dmp::DiscreteShape>,
) {
    let periodic: Vec<PeriodicDmp> = (0..2)
        .map(|i| {
            let mut d = PeriodicDmp::new(&PeriodicParams::paper(2, 10)).unwrap();
            d.set_weights(&rng.vec(20, -1.0, 1.0)).unwrap();
            d.reset(None, Some(&[0.5 * i as f64, 0.0]), None).unwrap();
            d
        })
        .collect();
    let f = Formation::from_edges(2, 2, &[(0, 1, 0.5, 1.0)]).unwrap();
    let coop = Cooperation {
        sync: 5.0,
        ..Cooperation::paper_periodic()
    };
    let mut p = Team::new(&periodic, f, coop, Default::default()).unwrap();
    p.set_phases(&[0.0, 0.0, 0.4, 0.4]).unwrap();
    let goals = rng.vec(6, -1.0, 1.0);
    let discrete: Vec<DiscreteDmp> = (0..3)
        .map(|i| {
            let mut d = DiscreteDmp::new(&DiscreteParams {
                n_dims: 2,
                n_basis: 10,
                ..DiscreteParams::default()
            })
            .unwrap();
            d.set_weights(&rng.vec(20, -20.0, 20.0)).unwrap();
            d.reset(
                Some(&rng.vec(2, -1.0, 1.0)),
                Some(&goals[2 * i..2 * i + 2]),
                None,
            )
            .unwrap();
            d
        })
        .collect();
    let f = Formation::from_positions(&goals, 2, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    let d = Team::new(
        &discrete,
        f,
        Cooperation::paper_discrete(),
        Default::default(),
    )
    .unwrap();
    (p, d)
}

#[test]
fn stepping_n_times_equals_one_rollout_and_two_runs_are_the_same_bits() {
    let mut rng = Rng(7);
    for _ in 0..10 {
        let (p, d) = random_teams(&mut rng);
        let (mut p1, mut p2, mut d1, mut d2) = (p.clone(), p, d.clone(), d);
        let rp = p1.rollout(1e-3, 2000).unwrap();
        let rd = d1.rollout(1e-3, 2000).unwrap();
        for _ in 0..2000 {
            p2.step(1e-3, None).unwrap();
            d2.step(1e-3, None).unwrap();
        }
        assert_eq!(p1.positions(), p2.positions());
        assert_eq!(p1.phases(), p2.phases());
        assert_eq!(d1.positions(), d2.positions());
        assert_eq!(&rp.x[rp.x.len() - 4..], p2.positions());
        assert_eq!(&rd.v[rd.v.len() - 6..], d2.velocities());
        // A single DMP likewise.
        let mut a = DiscreteDmp::new(&DiscreteParams::default()).unwrap();
        a.set_weights(&rng.vec(50, -30.0, 30.0)).unwrap();
        let mut b = a.clone();
        let r = a.rollout(1e-3, 1500).unwrap();
        for _ in 0..1500 {
            b.step(1e-3, None).unwrap();
        }
        assert_eq!(a.state(), b.state());
        assert_eq!(&r.a[1500..], b.acceleration());
    }
}

#[test]
fn rollouts_on_several_threads_give_the_bits_of_one_thread() {
    let mut rng = Rng(8);
    let teams: Vec<_> = (0..6).map(|_| random_teams(&mut rng)).collect();
    let serial: Vec<_> = teams
        .iter()
        .map(|(p, d)| {
            let (mut p, mut d) = (p.clone(), d.clone());
            (
                p.rollout(1e-3, 3000).unwrap(),
                d.rollout(1e-3, 3000).unwrap(),
            )
        })
        .collect();
    let parallel: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = teams
            .iter()
            .map(|(p, d)| {
                s.spawn(move || {
                    let (mut p, mut d) = (p.clone(), d.clone());
                    (
                        p.rollout(1e-3, 3000).unwrap(),
                        d.rollout(1e-3, 3000).unwrap(),
                    )
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(serial, parallel);
}
