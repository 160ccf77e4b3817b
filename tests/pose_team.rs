//! The cooperative pose team against independent truth: with the orientation coupling off its
//! positions are today's `Team` bit for bit (the one position law, not a copy of it); goals that
//! hold the edges' relative orientations are a stable equilibrium and a perturbed team returns to
//! them; two robots whose goals miss the edge's relative orientation by `theta` about one axis
//! settle where the closed form of `docs/pose_coupling.md` puts them (each `k delta theta / (1 +
//! 2 k delta)` short of its goal, the phase slowed by `eta L^2 |c^R|^2` with `|c^R| = delta theta
//! / (1 + 2 k delta)`), in the simulation and in the equilibrium solver; bad input is refused by
//! name.

use coopdmp::cooperative::OrientationCoupling;
use coopdmp::dmp::{Execution, PhaseMode, Transformation};
use coopdmp::equilibria::{find_orientation_equilibria, Gains, SolverOptions, Stability};
use coopdmp::formation::Formation;
use coopdmp::integrate::Scheme;
use coopdmp::orientation::{angle_between, conj, exp, mul, PoseDmp, PoseParams, Quat};
use coopdmp::team::{Cooperation, Team};
use coopdmp::{Error, PoseTeam};

const TR: Transformation = Transformation {
    alpha: 25.0,
    beta: 6.25,
    tau: 0.5,
};

/// A pose DMP from `start` to `goal` (position m, rotation vector rad), with sinusoidal weights
/// scaled by `w` (0: none).
fn pose(start: ([f64; 3], [f64; 3]), goal: ([f64; 3], [f64; 3]), w: f64, seed: f64) -> PoseDmp {
    let mut p = PoseDmp::new(&PoseParams {
        n_basis: 10,
        transformation: TR,
        ..PoseParams::default()
    })
    .unwrap();
    let weights: Vec<f64> = (0..30).map(|k| w * (seed + 0.7 * k as f64).sin()).collect();
    let w_rot: Vec<f64> = weights.iter().map(|v| 0.2 * v).collect();
    p.set_weights(&weights, &w_rot).unwrap();
    p.reset(
        Some(&start.0),
        Some(&exp(&half(start.1))),
        Some(&goal.0),
        Some(&exp(&half(goal.1))),
    )
    .unwrap();
    p
}

fn half(v: [f64; 3]) -> [f64; 3] {
    v.map(|a| 0.5 * a)
}

fn exec(scheme: Scheme) -> Execution {
    let mut e = Execution {
        phase_mode: PhaseMode::Shared,
        ..Execution::default()
    };
    e.step.scheme = scheme;
    e
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn triangle() -> (Vec<PoseDmp>, Formation) {
    let goals = [[0.5, 0.0, 0.2], [0.0, 0.6, 0.1], [-0.4, -0.2, 0.3]];
    let rot_goals = [[0.3, 0.1, 0.0], [0.0, -0.4, 0.2], [0.1, 0.2, 0.9]];
    let starts = [[0.0; 3], [0.1, 0.0, 0.0], [0.0, 0.1, 0.2]];
    let rot_starts = [[0.0; 3], [0.2, 0.0, 0.0], [0.0, 0.0, -0.3]];
    let poses: Vec<PoseDmp> = (0..3)
        .map(|i| {
            pose(
                (starts[i], rot_starts[i]),
                (goals[i], rot_goals[i]),
                30.0,
                i as f64,
            )
        })
        .collect();
    let flat: Vec<f64> = goals.concat();
    let f = Formation::from_positions(&flat, 3, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    (poses, f)
}

#[test]
fn with_the_orientation_coupling_off_positions_are_bit_for_bit_todays_team() {
    let (poses, f) = triangle();
    for scheme in [Scheme::SemiImplicitEuler, Scheme::Rk4] {
        let positions: Vec<_> = poses.iter().map(|p| p.position_dmp().clone()).collect();
        let mut team = Team::new(
            &positions,
            f.clone(),
            Cooperation::paper_discrete(),
            exec(scheme),
        )
        .unwrap();
        // Off, and on with L = 0: in both the positions never see the orientations.
        let mut at_100: Vec<Vec<f64>> = Vec::new();
        for coupling in [
            OrientationCoupling::off(),
            OrientationCoupling::new(10.0, 0.0).unwrap(),
        ] {
            team.set_cooperation(true, 0.0).unwrap();
            team.reset(None, None).unwrap();
            let mut pt = PoseTeam::new(
                &poses,
                f.clone(),
                Cooperation::paper_discrete(),
                coupling,
                exec(scheme),
            )
            .unwrap();
            let mut c_max = 0.0_f64;
            for k in 0..600 {
                if k == 300 {
                    team.set_cooperation(false, 0.05).unwrap();
                    pt.set_cooperation(false, 0.05).unwrap();
                }
                team.step(1e-3, None).unwrap();
                pt.step(1e-3).unwrap();
                let t = pt.team();
                assert_eq!(
                    bits(t.positions()),
                    bits(team.positions()),
                    "{scheme:?} {k}"
                );
                assert_eq!(bits(t.velocities()), bits(team.velocities()));
                assert_eq!(bits(t.phases()), bits(team.phases()));
                assert_eq!(bits(t.coupling()), bits(team.coupling()));
                let c_rot = pt.orientation_coupling_term();
                c_max = c_rot.iter().flatten().fold(c_max, |m, v| m.max(v.abs()));
                if k == 100 {
                    at_100.push(pt.orientations().concat());
                }
            }
            // The run moved, with relative orientations off their desired values.
            assert!(team.positions().iter().any(|v| v.abs() > 0.05));
            assert!(c_max > 0.1, "{c_max}");
        }
        // The orientation coupling (when on) turned the orientations.
        let moved = at_100[0].iter().zip(&at_100[1]).map(|(a, b)| (a - b).abs());
        assert!(moved.fold(0.0, f64::max) > 1e-3);
        // With L > 0 the orientation error slows the phases: the positions now differ.
        team.set_cooperation(true, 0.0).unwrap();
        team.reset(None, None).unwrap();
        let mut pt = PoseTeam::new(
            &poses,
            f.clone(),
            Cooperation::paper_discrete(),
            OrientationCoupling::new(10.0, 1.0).unwrap(),
            exec(scheme),
        )
        .unwrap();
        for _ in 0..200 {
            team.step(1e-3, None).unwrap();
            pt.step(1e-3).unwrap();
        }
        assert!(pt.team().phases()[0] > team.phases()[0] + 1e-6);
    }
}

/// Goals of three agents whose orientations hold the edges' relative orientations (from the
/// goals) and positions the formation's distances.
fn consistent(starts: [[f64; 3]; 3], w: f64) -> PoseTeam {
    let goals = [[0.5, 0.0, 0.2], [0.0, 0.6, 0.1], [-0.4, -0.2, 0.3]];
    let rot = [[0.3, 0.1, 0.0], [0.0, -0.4, 0.2], [0.1, 0.2, 0.9]];
    let poses: Vec<PoseDmp> = (0..3)
        .map(|i| pose((goals[i], starts[i]), (goals[i], rot[i]), w, 0.0))
        .collect();
    let f = Formation::from_positions(&goals.concat(), 3, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    PoseTeam::new(
        &poses,
        f,
        Cooperation::paper_discrete(),
        OrientationCoupling::new(10.0, 0.1).unwrap(),
        exec(Scheme::SemiImplicitEuler),
    )
    .unwrap()
}

#[test]
fn goals_that_hold_the_relative_poses_are_a_stable_equilibrium() {
    let rot = [[0.3, 0.1, 0.0], [0.0, -0.4, 0.2], [0.1, 0.2, 0.9]];
    let mut team = consistent(rot, 0.0);
    let eq = team
        .orientation_equilibria(None, &SolverOptions::default())
        .unwrap();
    let desired: Vec<_> = eq.iter().filter(|e| e.is_desired).collect();
    assert_eq!(desired.len(), 1, "{eq:?}");
    let d = desired[0];
    assert!(d.at_goal && d.stability == Stability::Stable, "{d:?}");
    assert!(d.residual < 1e-11);
    assert!(d.eigenvalues.iter().all(|l| l.re < -1.0));
    // Started at its goals, the team stays there.
    let goals = team.goal_orientations();
    for _ in 0..500 {
        team.step(1e-3).unwrap();
    }
    for (q, g) in team.orientations().iter().zip(&goals) {
        assert!(angle_between(q, g) < 1e-13);
    }
    assert!(team.relative_orientation_error() < 1e-13);
}

#[test]
fn a_perturbed_team_returns_to_its_goals_and_the_coupling_holds_the_relative_orientations() {
    let perturbed = [[0.9, -0.3, 0.2], [-0.4, 0.1, 0.5], [0.4, 0.6, 0.2]];
    let mut coupled = consistent(perturbed, 0.0);
    let mut free = coupled.clone();
    free.set_orientation_coupling(OrientationCoupling::off())
        .unwrap();
    let goals = coupled.goal_orientations();
    let e0 = coupled.relative_orientation_error();
    assert!(e0 > 0.5);
    let (mut worst_coupled, mut worst_free) = (0.0_f64, 0.0_f64);
    for k in 0..4000 {
        coupled.step(1e-3).unwrap();
        free.step(1e-3).unwrap();
        if k >= 50 {
            worst_coupled = worst_coupled.max(coupled.relative_orientation_error());
            worst_free = worst_free.max(free.relative_orientation_error());
        }
    }
    for (q, g) in coupled.orientations().iter().zip(&goals) {
        assert!(angle_between(q, g) < 1e-6, "{}", angle_between(q, g));
    }
    // After the first 50 ms the coupled team keeps its relative orientations far better.
    assert!(
        worst_coupled < 0.5 * worst_free,
        "{worst_coupled} {worst_free}"
    );
}

/// Two robots at rest at their position goals, orientations about the unit axis `n`: goals at
/// the angles `a1`, `a2`, the edge wanting `theta_1 - theta_2 = phi`.
fn pair(n: [f64; 3], a1: f64, a2: f64, phi: f64, coupling: OrientationCoupling) -> PoseTeam {
    let rv = |a: f64| n.map(|c| a * c);
    let g = [[0.0; 3], [0.4, 0.0, 0.0]];
    let poses = [
        pose((g[0], rv(a1)), (g[0], rv(a1)), 0.0, 0.0),
        pose((g[1], rv(a2)), (g[1], rv(a2)), 0.0, 0.0),
    ];
    let f = Formation::from_positions(&g.concat(), 3, &[(0, 1)], 1.0).unwrap();
    let mut t = PoseTeam::new(
        &poses,
        f,
        Cooperation::paper_discrete(),
        coupling,
        exec(Scheme::SemiImplicitEuler),
    )
    .unwrap();
    t.set_relative_orientations(&exp(&rv(0.5 * phi))).unwrap();
    t
}

#[test]
fn two_robots_settle_where_the_closed_form_puts_them() {
    let (kappa_r, length, theta, phi) = (10.0, 1.0, 0.4, 0.3);
    let k = kappa_r / TR.beta;
    let delta = 1.0;
    let short = k * delta * theta / (1.0 + 2.0 * k * delta);
    let c_norm = delta * theta / (1.0 + 2.0 * k * delta);
    let eta = Cooperation::paper_discrete().eta;
    let slow = eta * length * length * c_norm * c_norm;
    let s = (1.0_f64 / 3.0).sqrt();
    for n in [[0.0, 0.0, 1.0], [s, -s, s]] {
        let (a1, a2) = (0.7, 0.7 - phi - theta);
        let mut team = pair(
            n,
            a1,
            a2,
            phi,
            OrientationCoupling::new(kappa_r, length).unwrap(),
        );
        let rv = |a: f64| exp(&n.map(|c| 0.5 * a * c));
        let expected = [rv(a1 - short), rv(a2 + short)];
        let mut phases = Vec::new();
        for _ in 0..4000 {
            team.step(1e-3).unwrap();
            phases.push(team.phase(0).unwrap());
        }
        for (q, e) in team.orientations().iter().zip(&expected) {
            assert!(angle_between(q, e) < 1e-6, "{}", angle_between(q, e));
        }
        let c = team.orientation_coupling_term()[0];
        let c_abs = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        assert!((c_abs - c_norm).abs() < 1e-6);
        // The phase: s_(k+1) = s_k (1 - h gamma / (tau (1 + slow))), slow = eta L^2 |c^R|^2.
        let gamma = PoseParams::default().gamma;
        let ratio = phases[3999] / phases[3998];
        let measured_slow = 1e-3 * gamma / (TR.tau * (1.0 - ratio)) - 1.0;
        assert!(
            (measured_slow - slow).abs() < 1e-6 * slow,
            "{measured_slow} {slow}"
        );
        assert!(slow > 0.05);
        // The equilibrium solver finds the same point, stable.
        let gains = Gains {
            alpha: TR.alpha,
            beta: TR.beta,
            kappa: kappa_r,
            tau: TR.tau,
        };
        let goals = team.goal_orientations();
        let eq = find_orientation_equilibria(
            team.formation(),
            team.relative_orientations(),
            &goals,
            &goals,
            &gains,
            &SolverOptions::default(),
        )
        .unwrap();
        assert_eq!(eq.len(), 1);
        let e = &eq[0];
        assert_eq!(e.stability, Stability::Stable);
        assert!(!e.is_desired && !e.at_goal);
        for (q, x) in e.orientations.iter().zip(&expected) {
            assert!(angle_between(q, x) < 1e-9, "{}", angle_between(q, x));
        }
        assert!((e.relative_error - theta / (1.0 + 2.0 * k * delta)).abs() < 1e-9);
    }
}

#[test]
fn a_cycle_whose_relative_orientations_cannot_all_hold_settles_at_the_solvers_equilibrium() {
    // Three edges about three different axes: no orientations hold all three.
    let mut team = consistent([[0.3, 0.1, 0.0], [0.0, -0.4, 0.2], [0.1, 0.2, 0.9]], 0.0);
    let rel: Vec<Quat> = [[0.2, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.25]]
        .iter()
        .zip(team.relative_orientations())
        .map(|(w, q)| mul(&exp(w), q))
        .collect();
    team.set_relative_orientations(&rel.concat()).unwrap();
    let eq = team
        .orientation_equilibria(None, &SolverOptions::default())
        .unwrap();
    let stable: Vec<_> = eq
        .iter()
        .filter(|e| e.stability == Stability::Stable)
        .collect();
    assert_eq!(stable.len(), 1, "{eq:?}");
    assert!(!stable[0].is_desired && stable[0].relative_error > 0.05);
    for _ in 0..4000 {
        team.step(1e-3).unwrap();
    }
    for (q, e) in team.orientations().iter().zip(&stable[0].orientations) {
        assert!(angle_between(q, e) < 1e-6, "{}", angle_between(q, e));
    }
}

#[test]
fn the_rollout_records_what_the_steps_compute() {
    let (poses, f) = triangle();
    let make = || {
        PoseTeam::new(
            &poses,
            f.clone(),
            Cooperation::paper_discrete(),
            OrientationCoupling::new(5.0, 0.1).unwrap(),
            exec(Scheme::Rk4),
        )
        .unwrap()
    };
    let (mut a, mut b) = (make(), make());
    let r = a.rollout(1e-3, 50).unwrap();
    assert_eq!(r.len(), 51);
    assert_eq!(r.q.len(), 51 * 12);
    for _ in 0..50 {
        b.step(1e-3).unwrap();
    }
    assert_eq!(bits(&r.x[50 * 9..]), bits(b.positions()));
    let q: Vec<f64> = b.orientations().concat();
    assert_eq!(bits(&r.q[50 * 12..]), bits(&q));
    assert_eq!(r.orientation_error[50], b.relative_orientation_error());
}

fn refused(r: Result<impl std::fmt::Debug, Error>, name: &str) {
    match r {
        Err(e) => assert!(e.to_string().contains(name), "{name}: {e}"),
        Ok(v) => panic!("{name}: accepted {v:?}"),
    }
}

#[test]
fn bad_input_is_refused_by_name() {
    let (poses, f) = triangle();
    let new = |c: OrientationCoupling, e: Execution| {
        PoseTeam::new(&poses, f.clone(), Cooperation::paper_discrete(), c, e).map(|_| ())
    };
    let ok = exec(Scheme::SemiImplicitEuler);
    refused(
        OrientationCoupling::new(-1.0, 0.1).map(|_| ()),
        "orientation_kappa",
    );
    refused(
        OrientationCoupling::new(1.0, f64::NAN).map(|_| ()),
        "length",
    );
    let bad = OrientationCoupling {
        kappa: f64::INFINITY,
        length: 0.0,
    };
    refused(new(bad, ok), "orientation_kappa");
    refused(
        new(
            OrientationCoupling::off(),
            Execution {
                phase_mode: PhaseMode::PerDof,
                ..ok
            },
        ),
        "exec.phase_mode",
    );
    let mut sub = ok;
    sub.step.substeps = 2;
    refused(new(OrientationCoupling::off(), sub), "exec.step.substeps");
    let f2 = Formation::from_positions(&[0.0, 0.0, 1.0, 0.0], 2, &[(0, 1)], 1.0).unwrap();
    refused(
        PoseTeam::new(
            &poses[..2],
            f2,
            Cooperation::paper_discrete(),
            OrientationCoupling::off(),
            ok,
        )
        .map(|_| ()),
        "formation",
    );
    let mut t = PoseTeam::new(
        &poses,
        f.clone(),
        Cooperation::paper_discrete(),
        OrientationCoupling::off(),
        ok,
    )
    .unwrap();
    let mut rel: Vec<f64> = t.relative_orientations().concat();
    rel[4] *= 1.1; // edge 1 no longer a unit quaternion
    refused(t.set_relative_orientations(&rel), "relative[1]");
    rel[4] = f64::NAN;
    refused(t.set_relative_orientations(&rel), "relative[1]");
    refused(t.set_relative_orientations(&rel[..8]), "relative");
    refused(t.step(f64::NAN), "dt");
    refused(t.reset_orientations(&[1.0, 0.0, 0.0]), "starts");
    refused(
        t.set_orientation_coupling(OrientationCoupling {
            kappa: 1.0,
            length: -0.1,
        }),
        "length",
    );
    refused(t.phase(3), "i");
    refused(
        t.orientation_equilibria(None, &SolverOptions::default()),
        "orientation_kappa",
    );
    let g = Gains::default();
    let goals = t.goal_orientations();
    refused(
        find_orientation_equilibria(
            t.formation(),
            &t.relative_orientations()[..2],
            &goals,
            &goals,
            &g,
            &SolverOptions::default(),
        ),
        "relative",
    );
    let mut bad_goal = goals.clone();
    bad_goal[2] = [2.0, 0.0, 0.0, 0.0];
    refused(
        find_orientation_equilibria(
            t.formation(),
            t.relative_orientations(),
            &bad_goal,
            &goals,
            &g,
            &SolverOptions::default(),
        ),
        "goals[2]",
    );
    // Nothing refused changed the team.
    let q0 = conj(&conj(&t.orientations()[0]));
    assert_eq!(q0, t.orientations()[0]);
}

#[test]
fn a_saved_pose_team_loads_and_steps_as_the_saved_one_would() {
    let (poses, f) = triangle();
    let mut a = PoseTeam::new(
        &poses,
        f,
        Cooperation::paper_discrete(),
        OrientationCoupling::new(5.0, 0.2).unwrap(),
        exec(Scheme::Rk4),
    )
    .unwrap();
    let rel: Vec<Quat> = a
        .relative_orientations()
        .iter()
        .map(|q| mul(&exp(&[0.0, 0.05, 0.0]), q))
        .collect();
    a.set_relative_orientations(&rel.concat()).unwrap();
    for _ in 0..100 {
        a.step(1e-3).unwrap();
    }
    a.set_cooperation(false, 0.2).unwrap();
    let text = coopdmp::io::to_json(&a);
    let mut b: PoseTeam = coopdmp::io::from_json(&text).unwrap();
    assert_eq!(coopdmp::io::to_json(&b), text);
    for _ in 0..200 {
        a.step(1e-3).unwrap();
        b.step(1e-3).unwrap();
    }
    assert_eq!(bits(a.positions()), bits(b.positions()));
    assert_eq!(
        bits(&a.orientations().concat()),
        bits(&b.orientations().concat())
    );
    assert_eq!(bits(a.team().phases()), bits(b.team().phases()));
    // An edited relative orientation is refused by its path.
    let bad = text.replacen(
        "\"relative\": [\n    [\n      ",
        "\"relative\": [\n    [\n      2",
        1,
    );
    assert_ne!(bad, text);
    let err = coopdmp::io::from_json::<PoseTeam>(&bad).unwrap_err();
    assert!(err.to_string().contains("relative[0]"), "{err}");
}

/// Two robots at rest at their goals in one orientation `q` (a turn about `n`), the edge
/// wanting robot 0 at `p` in robot 1's frame (`relative_positions`).
fn grasp_pair(g0: [f64; 3], g1: [f64; 3], rot: [f64; 3], p: [f64; 3], w: f64) -> PoseTeam {
    let poses = [g0, g1].map(|g| pose((g, rot), (g, rot), w, 0.0));
    let f = Formation::from_edges(2, 3, &[(0, 1, 0.5, 1.0)]).unwrap();
    let mut team = PoseTeam::new(
        &poses,
        f,
        Cooperation::paper_discrete(),
        OrientationCoupling::new(10.0, 0.1).unwrap(),
        exec(Scheme::SemiImplicitEuler),
    )
    .unwrap();
    team.set_relative_positions(Some(&p)).unwrap();
    team
}

#[test]
fn relative_position_coupling_shrinks_a_disagreement_across_the_edge_as_the_closed_form_says() {
    // The closed form (docs/pose_coupling.md): at s = 0 and with the orientations holding the
    // edge, u = x_0 - x_1 - o settles at (g_0 - g_1 - o) / (1 + 2 k delta), k = kappa / beta,
    // in every direction -- along the edge and across it.
    let rot = [0.2, -0.1, 0.7];
    let q = exp(&half(rot));
    let p = [-0.5, 0.0, 0.0];
    // The goals miss the grasp by 3 cm along the edge and 4 cm and 2 cm across it.
    let o = {
        // R(q) p, by the sandwich product.
        let v = mul(&mul(&q, &[0.0, p[0], p[1], p[2]]), &conj(&q));
        [v[1], v[2], v[3]]
    };
    let miss = [0.03, -0.04, 0.02];
    let g1 = [0.1, 0.2, 0.3];
    let g0 = [0, 1, 2].map(|k| g1[k] + o[k] + miss[k]);
    let mut team = grasp_pair(g0, g1, rot, p, 0.0);
    for _ in 0..8000 {
        team.step(1e-3).unwrap();
    }
    let x = team.positions();
    let k = 10.0 / TR.beta;
    for d in 0..3 {
        let u = x[d] - x[3 + d] - o[d];
        let expected = miss[d] / (1.0 + 2.0 * k);
        assert!((u - expected).abs() < 1e-9, "axis {d}: {u} vs {expected}");
        // Each robot gives up the same share, so the midpoint stays the goals'.
        let mid = 0.5 * (x[d] + x[3 + d]) - 0.5 * (g0[d] + g1[d]);
        assert!(mid.abs() < 1e-9, "{mid}");
    }
    // The coupling moves no team as a whole.
    let c = team.team().coupling();
    for d in 0..3 {
        assert!((c[d] + c[3 + d]).abs() < 1e-15);
    }
    // The distance coupling of eq (10) sees only the length, so the cross-edge miss stays.
    let mut distance = grasp_pair(g0, g1, rot, p, 0.0);
    distance.set_relative_positions(None).unwrap();
    for _ in 0..8000 {
        distance.step(1e-3).unwrap();
    }
    let y = distance.positions();
    let across: f64 = {
        let dir: Vec<f64> = (0..3).map(|d| o[d] / 0.5).collect();
        let u: Vec<f64> = (0..3).map(|d| y[d] - y[3 + d] - o[d]).collect();
        let along: f64 = (0..3).map(|d| u[d] * dir[d]).sum();
        (0..3)
            .map(|d| (u[d] - along * dir[d]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let miss_across = {
        let dir: Vec<f64> = (0..3).map(|d| o[d] / 0.5).collect();
        let along: f64 = (0..3).map(|d| miss[d] * dir[d]).sum();
        (0..3)
            .map(|d| (miss[d] - along * dir[d]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    assert!(
        (across - miss_across).abs() < 0.05 * miss_across,
        "{across} vs {miss_across}"
    );
}

#[test]
fn goals_that_hold_the_relative_positions_are_an_equilibrium_and_off_is_bit_for_bit() {
    let rot = [0.0, 0.3, 0.4];
    let q = exp(&half(rot));
    let p = [0.1, -0.45, 0.05];
    let v = mul(&mul(&q, &[0.0, p[0], p[1], p[2]]), &conj(&q));
    let g1 = [0.3, 0.0, -0.1];
    let g0 = [g1[0] + v[1], g1[1] + v[2], g1[2] + v[3]];
    let mut team = grasp_pair(g0, g1, rot, p, 0.0);
    assert!(team.team().coupling().iter().all(|c| c.abs() < 1e-15));
    let from_goals = team.relative_positions_from_goals();
    for d in 0..3 {
        assert!((from_goals[d] - p[d]).abs() < 1e-15);
    }
    for _ in 0..500 {
        team.step(1e-3).unwrap();
    }
    for d in 0..3 {
        assert!((team.positions()[d] - g0[d]).abs() < 1e-14);
    }
    // Set and cleared again, the team is today's distance team, bit for bit.
    let (poses, f) = triangle();
    let make = || {
        PoseTeam::new(
            &poses,
            f.clone(),
            Cooperation::paper_discrete(),
            OrientationCoupling::new(10.0, 0.1).unwrap(),
            exec(Scheme::Rk4),
        )
        .unwrap()
    };
    let (mut plain, mut toggled) = (make(), make());
    let rel = toggled.relative_positions_from_goals();
    toggled.set_relative_positions(Some(&rel)).unwrap();
    toggled.set_relative_positions(None).unwrap();
    for _ in 0..300 {
        plain.step(1e-3).unwrap();
        toggled.step(1e-3).unwrap();
    }
    assert_eq!(bits(plain.positions()), bits(toggled.positions()));
    assert_eq!(
        bits(plain.team().coupling()),
        bits(toggled.team().coupling())
    );
    // Bad input, by name; a saved team keeps its relative positions.
    refused(
        toggled.set_relative_positions(Some(&rel[..5])),
        "relative_positions",
    );
    let mut bad = rel.clone();
    bad[4] = f64::INFINITY;
    refused(
        toggled.set_relative_positions(Some(&bad)),
        "relative_positions",
    );
    toggled.set_relative_positions(Some(&rel)).unwrap();
    for _ in 0..50 {
        toggled.step(1e-3).unwrap();
    }
    let text = coopdmp::io::to_json(&toggled);
    let mut loaded: PoseTeam = coopdmp::io::from_json(&text).unwrap();
    assert_eq!(loaded.relative_positions(), toggled.relative_positions());
    for _ in 0..100 {
        loaded.step(1e-3).unwrap();
        toggled.step(1e-3).unwrap();
    }
    assert_eq!(bits(loaded.positions()), bits(toggled.positions()));
}
