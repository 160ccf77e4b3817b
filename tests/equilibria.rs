//! Equilibria of the cooperative DMPs (eq 20) against the paper's closed form and against plain
//! simulation.
//!
//! For two agents with `beta = kappa = delta = 1` and `d_12 = |g_1 - g_2|` the paper derives an
//! undesired equilibrium with the agents in swapped order, `x_1* = g_2 + (g_1 - g_2)/3`,
//! `x_2* = g_2 + 2(g_1 - g_2)/3`: squeezed to a third of `d`, the pair pushes apart exactly as
//! hard as the goals pull it through. On a line that balance is attracting (the coupling's
//! stiffness along the edge is `delta` whatever the length); in the plane the squeezed edge has a
//! negative sideways stiffness `delta (1 - d/r) = -2`, so it is a saddle that a nudge escapes.
//! The simulations integrate eqs (15)-(16) with `f = 0` by explicit Euler, written out here with
//! its own two-agent coupling, so they share no code with the solver.

use coopdmp::equilibria::{
    classify, equilibrium_from, find_equilibria, sampled_starts, system_jacobian, Equilibrium,
    Gains, SolverOptions, Stability,
};
use coopdmp::formation::Formation;
use coopdmp::Error;
use nalgebra::Complex;

const GAINS: Gains = Gains {
    alpha: 5.0,
    beta: 1.0,
    kappa: 1.0,
    tau: 1.0,
};

fn pair(g1: &[f64], g2: &[f64]) -> (Formation, Vec<f64>) {
    let goals: Vec<f64> = g1.iter().chain(g2).copied().collect();
    let f = Formation::from_positions(&goals, g1.len(), &[(0, 1)], 1.0).unwrap();
    (f, goals)
}

/// The paper's undesired equilibrium for two agents.
fn paper_undesired(g1: &[f64], g2: &[f64]) -> Vec<f64> {
    let x1 = g1.iter().zip(g2).map(|(a, b)| b + (a - b) / 3.0);
    let x2 = g1.iter().zip(g2).map(|(a, b)| b + 2.0 * (a - b) / 3.0);
    x1.chain(x2).collect()
}

fn all_equilibria(f: &Formation, goals: &[f64], starts: usize) -> Vec<Equilibrium> {
    let starts = sampled_starts(goals, f.n_dims(), starts, 1.0, 7).unwrap();
    find_equilibria(f, goals, &starts, &GAINS, &SolverOptions::default()).unwrap()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// Explicit Euler on `tau z' = alpha (beta (g - x) - z)`, `tau x' = z + kappa c(x)` for two agents,
/// with `c` written out (eq 10, `delta = 1`), from rest at `x`.
fn simulate_pair(goals: &[f64], d: f64, x: &mut [f64], dims: usize, seconds: f64) {
    let dt = 1e-3;
    let mut z = vec![0.0; x.len()];
    for _ in 0..(seconds / dt) as usize {
        let u: Vec<f64> = (0..dims).map(|k| x[k] - x[dims + k]).collect();
        let r = u.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut c = vec![0.0; x.len()];
        for k in 0..dims {
            c[k] = -u[k] / r * (r - d);
            c[dims + k] = u[k] / r * (r - d);
        }
        for m in 0..x.len() {
            let dz = GAINS.alpha * (GAINS.beta * (goals[m] - x[m]) - z[m]) / GAINS.tau;
            let dx = (z[m] + GAINS.kappa * c[m]) / GAINS.tau;
            z[m] += dt * dz;
            x[m] += dt * dx;
        }
    }
}

#[test]
fn two_agents_on_a_line_have_the_papers_undesired_equilibrium_and_it_attracts() {
    let (g1, g2) = ([0.5], [2.0]);
    let (f, goals) = pair(&g1, &g2);
    let found = all_equilibria(&f, &goals, 40);
    assert_eq!(found.len(), 2, "{found:?}");
    let desired = found.iter().find(|e| e.is_desired).unwrap();
    assert!(desired.at_goal && max_diff(&desired.position, &goals) < 1e-9);
    assert_eq!(desired.stability, Stability::Stable);
    let undesired = found.iter().find(|e| !e.is_desired).unwrap();
    assert!(max_diff(&undesired.position, &paper_undesired(&g1, &g2)) < 1e-9);
    assert!(!undesired.at_goal);
    assert!((undesired.formation_error - 2.0 / 3.0).abs() < 1e-9);
    assert_eq!(undesired.stability, Stability::Stable);
    assert!(undesired.eigenvalues.iter().all(|l| l.re < 0.0));
    assert_eq!(undesired.eigenvalues.len(), 4);
}

#[test]
fn two_agents_in_the_plane_have_the_undesired_equilibrium_as_a_saddle() {
    let (g1, g2) = ([0.2, -0.4], [1.0, 0.2]);
    let (f, goals) = pair(&g1, &g2);
    let found = all_equilibria(&f, &goals, 60);
    let desired: Vec<_> = found.iter().filter(|e| e.is_desired).collect();
    assert_eq!(desired.len(), 1);
    assert!(max_diff(&desired[0].position, &goals) < 1e-9);
    assert_eq!(desired[0].stability, Stability::Stable);
    let expected = paper_undesired(&g1, &g2);
    let undesired = found
        .iter()
        .find(|e| max_diff(&e.position, &expected) < 1e-9)
        .expect("the paper's undesired equilibrium");
    assert!(!undesired.is_desired);
    assert_eq!(undesired.stability, Stability::Saddle);
    let unstable = undesired.eigenvalues.iter().filter(|l| l.re > 0.0).count();
    assert_eq!(unstable, 1, "{:?}", undesired.eigenvalues);
    // The relative sideways mode: [[-alpha, -alpha beta], [1, 4]] has (-1 + sqrt 61)/2.
    let largest = undesired.eigenvalues.last().unwrap();
    assert!((largest.re - (-1.0 + 61f64.sqrt()) / 2.0).abs() < 1e-9);
}

#[test]
fn a_sideways_nudge_sends_the_planar_pair_from_the_saddle_to_the_goals() {
    let (g1, g2) = ([0.0, 0.0], [1.0, 0.0]);
    let goals = [g1, g2].concat();
    let mut x = paper_undesired(&g1, &g2);
    let before = max_diff(&x, &goals);
    x[1] += 1e-3;
    simulate_pair(&goals, 1.0, &mut x, 2, 30.0);
    assert!(before > 0.3);
    assert!(max_diff(&x, &goals) < 1e-4, "{x:?}");
}

#[test]
fn a_nearby_start_on_the_line_settles_in_the_undesired_equilibrium() {
    let (g1, g2) = ([0.5], [2.0]);
    let goals = [g1, g2].concat();
    let target = paper_undesired(&g1, &g2);
    let mut x = vec![target[0] + 0.05, target[1] - 0.03];
    simulate_pair(&goals, 1.5, &mut x, 1, 30.0);
    assert!(max_diff(&x, &target) < 1e-6, "{x:?} vs {target:?}");
    // And the same start, seen by Newton, ends there too.
    let (f, goals) = pair(&g1, &g2);
    let start = [target[0] + 0.05, target[1] - 0.03];
    let e = equilibrium_from(&f, &goals, &start, &GAINS, &SolverOptions::default())
        .unwrap()
        .unwrap();
    assert!(max_diff(&e.position, &target) < 1e-9);
}

#[test]
fn three_agents_started_in_swapped_order_find_an_undesired_equilibrium() {
    // Goals on a line (paper Fig. 2, bottom): agents 0 and 2 start on each other's side.
    let goals = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0];
    let f = Formation::from_positions(&goals, 2, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    let options = SolverOptions::default();
    let start = [2.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let e = equilibrium_from(&f, &goals, &start, &GAINS, &options)
        .unwrap()
        .unwrap();
    assert!(!e.is_desired && !e.at_goal, "{e:?}");
    // Independent check of eq (20): x* - g - (kappa/beta) c(x*) = 0.
    let c = f.coupling(&e.position).unwrap();
    for m in 0..6 {
        assert!((e.position[m] - goals[m] - c[m]).abs() < 1e-10);
    }
    // Agent 0 ends to the right of agent 2, as it started.
    assert!(e.position[0] > e.position[4]);
    // A triangle of goals with a full sweep of starts has undesired equilibria too.
    let tri = [0.0, 0.0, 1.0, 0.0, 0.5, 0.8];
    let f = Formation::from_positions(&tri, 2, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    let found = all_equilibria(&f, &tri, 200);
    assert!(found.iter().filter(|e| e.is_desired).count() == 1);
    assert!(found.iter().any(|e| !e.is_desired), "{found:?}");
    for e in &found {
        assert!(e.residual < 1e-10);
    }
}

#[test]
fn on_a_line_every_equilibrium_has_the_stability_of_the_desired_one() {
    // In 1-D the coupling's Jacobian is minus the weighted graph Laplacian at every
    // configuration without coinciding agents, so the linearisation never changes.
    let goals = [0.0, 1.0, 2.5];
    let f = Formation::from_positions(&goals, 1, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    let found = all_equilibria(&f, &goals, 100);
    assert!(found.len() > 1);
    for e in &found {
        assert_eq!(e.stability, Stability::Stable, "{e:?}");
        assert!(
            max_diff(
                &e.eigenvalues.iter().map(|l| l.re).collect::<Vec<_>>(),
                &found[0]
                    .eigenvalues
                    .iter()
                    .map(|l| l.re)
                    .collect::<Vec<_>>()
            ) < 1e-9
        );
    }
}

#[test]
fn the_desired_equilibrium_is_not_marginal_because_goals_pin_the_formation() {
    // Rigid motions would be zero eigenvalues in pure formation control; here they are not.
    let goals = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let f = Formation::minimally_rigid(&goals, 3, 1.0).unwrap();
    let e = equilibrium_from(&f, &goals, &goals, &GAINS, &SolverOptions::default())
        .unwrap()
        .unwrap();
    assert!(e.is_desired && e.at_goal && e.iterations == 0);
    assert_eq!(e.stability, Stability::Stable);
    let slowest = e.eigenvalues.iter().map(|l| l.re).fold(f64::MIN, f64::max);
    // The common mode of goal attraction alone: (-5 + sqrt 5)/2.
    assert!(
        (slowest - (-5.0 + 5f64.sqrt()) / 2.0).abs() < 1e-9,
        "{slowest}"
    );
}

#[test]
fn the_system_jacobian_has_the_dmp_blocks() {
    let (f, goals) = pair(&[0.0], &[1.0]);
    let gains = Gains {
        alpha: 4.0,
        beta: 0.5,
        kappa: 2.0,
        tau: 0.5,
    };
    let a = system_jacobian(&f, &goals, &gains).unwrap();
    assert_eq!(a.shape(), (4, 4));
    assert_eq!(a[(0, 0)], -8.0);
    assert_eq!(a[(0, 2)], -4.0);
    assert_eq!(a[(2, 0)], 2.0);
    // kappa/tau * dc/dx with dc/dx = [[-1, 1], [1, -1]].
    assert_eq!(a[(2, 2)], -4.0);
    assert_eq!(a[(2, 3)], 4.0);
}

#[test]
fn classification_follows_the_signs_of_the_real_parts() {
    let c = |re: f64| Complex::new(re, 0.0);
    assert_eq!(classify(&[c(-1.0), c(-2.0)], 1e-9), Stability::Stable);
    assert_eq!(classify(&[c(-1.0), c(0.0)], 1e-9), Stability::Marginal);
    assert_eq!(classify(&[c(-1.0), c(1.0)], 1e-9), Stability::Saddle);
    assert_eq!(classify(&[c(1.0), c(2.0)], 1e-9), Stability::Unstable);
    assert_eq!(
        classify(&[Complex::new(1e-12, 3.0), c(-1.0)], 1e-9),
        Stability::Marginal
    );
}

#[test]
fn sampled_starts_are_deterministic_and_begin_at_the_goals() {
    let goals = [0.0, 0.0, 1.0, 2.0];
    let a = sampled_starts(&goals, 2, 5, 0.5, 42).unwrap();
    let b = sampled_starts(&goals, 2, 5, 0.5, 42).unwrap();
    let c = sampled_starts(&goals, 2, 5, 0.5, 43).unwrap();
    assert_eq!(a.len(), 20);
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(&a[..4], &goals);
    // Widened by half the largest extent (2 m) on every side: x in [-1, 2], y in [-1, 3].
    for p in a.chunks_exact(2) {
        assert!((-1.0..=2.0).contains(&p[0]) && (-1.0..=3.0).contains(&p[1]));
    }
    assert!(sampled_starts(&goals, 2, 0, 0.5, 1).unwrap().is_empty());
}

#[test]
fn bad_arguments_are_refused_with_their_names() {
    let (f, goals) = pair(&[0.0, 0.0], &[1.0, 0.0]);
    let o = SolverOptions::default();
    let name = |e: Error| match e {
        Error::InvalidArgument { name, .. } => name,
        other => panic!("{other:?}"),
    };
    let eq = |g: &[f64], s: &[f64], gains: &Gains, o: &SolverOptions| {
        equilibrium_from(&f, g, s, gains, o).unwrap_err()
    };
    assert_eq!(name(eq(&goals[..3], &goals, &GAINS, &o)), "goals");
    assert_eq!(
        name(eq(&goals, &[0.0, f64::NAN, 1.0, 0.0], &GAINS, &o)),
        "start[1]"
    );
    let bad = Gains { beta: 0.0, ..GAINS };
    assert_eq!(name(eq(&goals, &goals, &bad, &o)), "beta");
    let bad = Gains {
        kappa: f64::NAN,
        ..GAINS
    };
    assert_eq!(name(eq(&goals, &goals, &bad, &o)), "kappa");
    let bad_o = SolverOptions { max_iter: 0, ..o };
    assert_eq!(name(eq(&goals, &goals, &GAINS, &bad_o)), "max_iter");
    let bad_o = SolverOptions { tol: -1.0, ..o };
    assert_eq!(name(eq(&goals, &goals, &GAINS, &bad_o)), "tol");
    let e = find_equilibria(&f, &goals, &[0.0; 5], &GAINS, &o).unwrap_err();
    assert_eq!(
        e.to_string(),
        "starts: expected a positive multiple of N * n = 4 values, got length 5"
    );
    assert_eq!(
        name(find_equilibria(&f, &goals, &[], &GAINS, &o).unwrap_err()),
        "starts"
    );
    assert_eq!(
        name(sampled_starts(&goals, 3, 2, 1.0, 0).unwrap_err()),
        "goals"
    );
    assert_eq!(
        name(sampled_starts(&goals, 0, 2, 1.0, 0).unwrap_err()),
        "goals"
    );
    assert_eq!(
        name(sampled_starts(&goals, 2, 2, -1.0, 0).unwrap_err()),
        "margin"
    );
}

#[test]
fn coinciding_starts_do_not_break_the_solver() {
    let (f, goals) = pair(&[0.0, 0.0], &[1.0, 0.0]);
    let start = [0.5, 0.5, 0.5, 0.5];
    let found = equilibrium_from(&f, &goals, &start, &GAINS, &SolverOptions::default()).unwrap();
    if let Some(e) = found {
        assert!(e.position.iter().all(|v| v.is_finite()));
        assert!(e.residual < 1e-9);
    }
}

/// Regression: Newton crept towards agents 1 and 2 of a line of goals meeting (r = 3e-12 m), where
/// the coupling has no root but a limit, and reported it as an "unstable" equilibrium with an
/// eigenvalue of 7e11 1/s.
#[test]
fn regression_newton_creeping_to_coinciding_agents_is_not_an_equilibrium() {
    let goals = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0];
    let f = Formation::from_positions(&goals, 2, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    let found = all_equilibria(&f, &goals, 200);
    assert!(found.len() > 2);
    for e in &found {
        assert_ne!(e.stability, Stability::Unstable, "{e:?}");
        let p = &e.position;
        for (i, j) in [(0, 1), (1, 2), (0, 2)] {
            let r = ((p[2 * i] - p[2 * j]).powi(2) + (p[2 * i + 1] - p[2 * j + 1]).powi(2)).sqrt();
            assert!(r > 1e-3, "{e:?}");
        }
    }
}

#[test]
fn absurd_sizes_are_errors_not_aborts() {
    let goals = [0.0, 1.0];
    assert!(matches!(
        sampled_starts(&goals, 1, usize::MAX, 0.0, 1),
        Err(Error::InvalidArgument { .. })
    ));
    let f = Formation::from_edges(20_000, 1, &[]).unwrap();
    assert!(matches!(
        system_jacobian(&f, &vec![0.0; 20_000], &GAINS),
        Err(Error::InvalidArgument { .. })
    ));
}
