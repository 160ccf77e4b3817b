//! The force coupling and its iterative learning (rust/src/cooperative/force.rs) against what
//! they must do: nothing at all when off (bit for bit), the closed-form equilibrium shift
//! `kappa_F F / beta` of eqs (15)-(16) with a constant offset, a learned row that acts exactly as
//! the force it learned, the ILC law on numbers worked by hand, and a team file that keeps them.

use coopdmp::cooperative::IlcGains;
use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::formation::Formation;
use coopdmp::team::{Cooperation, Team};
use coopdmp::Error;

fn dmp(start: &[f64], goal: &[f64], seed: f64) -> DiscreteDmp {
    let mut d = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        n_basis: 10,
        ..DiscreteParams::default()
    })
    .unwrap();
    let w: Vec<f64> = (0..20)
        .map(|i| 20.0 * (i as f64 * 0.41 + seed).sin())
        .collect();
    d.set_weights(&w).unwrap();
    d.reset(Some(start), Some(goal), None).unwrap();
    d
}

fn team(coop: Cooperation) -> Team<coopdmp::dmp::DiscreteShape> {
    let a = dmp(&[0.0, 0.0], &[1.0, 0.2], 0.0);
    let b = dmp(&[0.0, 0.5], &[1.0, 0.75], 1.0);
    let f = Formation::from_positions(&[1.0, 0.2, 1.0, 0.7], 2, &[(0, 1)], 1.0).unwrap();
    Team::new(&[a, b], f, coop, Execution::default()).unwrap()
}

fn measured(k: usize) -> [f64; 4] {
    let s = k as f64 * 1e-3;
    [s, 0.01 * s.sin(), s, 0.5 + 0.02 * s.cos()]
}

#[test]
fn with_no_gain_and_no_feedforward_forces_change_no_bit() {
    let mut plain = team(Cooperation::paper_discrete());
    let mut fed = team(Cooperation::paper_discrete());
    fed.set_force_coupling(0.0).unwrap();
    fed.set_force_recording(true);
    for k in 0..2000 {
        fed.set_forces(&[3.0, -1.0, -3.0, 1.0]).unwrap();
        plain.step(1e-3, Some(&measured(k))).unwrap();
        fed.step(1e-3, Some(&measured(k))).unwrap();
        for (a, b) in plain.positions().iter().zip(fed.positions()) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        for (a, b) in plain.velocities().iter().zip(fed.velocities()) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }
    assert_eq!(fed.recorded_forces().len(), 2000 * 4);
}

#[test]
fn a_held_force_shifts_the_equilibrium_by_kappa_f_f_over_beta() {
    // No formation coupling, no forcing left at the end: eq (15) with tau x' = z + b settles at
    // x = g + b / beta (z = -b, alpha (beta (g - x) + b) = 0).
    let coop = Cooperation {
        kappa: 0.0,
        eta: 0.0,
        sync: 0.0,
    };
    let mut t = team(coop);
    let (gain, force) = (2e-3, [1.5, -0.5, -1.5, 0.5]);
    t.set_force_coupling(gain).unwrap();
    for _ in 0..40_000 {
        t.set_forces(&force).unwrap();
        t.step(2e-3, None).unwrap();
    }
    let beta = DiscreteParams::default().transformation.beta;
    let goals = [1.0, 0.2, 1.0, 0.75];
    for k in 0..4 {
        let want = goals[k] + gain * force[k] / beta;
        assert!(
            (t.positions()[k] - want).abs() < 1e-6,
            "x[{k}] = {} vs {want}",
            t.positions()[k]
        );
    }
    // A reset forgets the held forces.
    t.reset(None, None).unwrap();
    assert!(t.forces().iter().all(|&f| f == 0.0));
}

#[test]
fn a_learned_row_equal_to_the_force_term_acts_exactly_like_it() {
    let gain = 1e-3;
    let mut coupled = team(Cooperation::paper_discrete());
    coupled.set_force_coupling(gain).unwrap();
    let mut learned = team(Cooperation::paper_discrete());
    let steps = 500;
    let force = |k: usize| {
        let s = (k as f64 * 0.01).sin();
        [s, -0.3 * s, -s, 0.3 * s]
    };
    let rows: Vec<f64> = (0..steps)
        .flat_map(|k| force(k).map(|f| gain * f))
        .collect();
    learned.set_feedforward(&rows).unwrap();
    for k in 0..steps {
        coupled.set_forces(&force(k)).unwrap();
        coupled.step(1e-3, Some(&measured(k))).unwrap();
        learned.step(1e-3, Some(&measured(k))).unwrap();
        for (a, b) in coupled.positions().iter().zip(learned.positions()) {
            assert_eq!(a.to_bits(), b.to_bits(), "step {k}");
        }
    }
}

#[test]
fn the_ilc_law_worked_by_hand() {
    let mut t = team(Cooperation::paper_discrete());
    // Three steps of forces (rows of N n = 4).
    let f = [
        1.0, 0.0, -1.0, 0.0, //
        2.0, 0.0, -2.0, 0.0, //
        4.0, 1.0, -4.0, -1.0,
    ];
    let g = IlcGains {
        gain: 0.5,
        lead: 1,
        forgetting: 0.9,
    };
    t.learn_feedforward(&f, &g).unwrap();
    // psi[k] = 0.9 (0 + 0.5 F[min(k + 1, 2)]).
    let want1: Vec<f64> = [1usize, 2, 2]
        .iter()
        .flat_map(|&r| (0..4).map(move |d| 0.9 * 0.5 * f[r * 4 + d]))
        .collect();
    assert_eq!(t.feedforward(), &want1[..]);
    t.learn_feedforward(&f, &g).unwrap();
    for (k, (&p, &w)) in t.feedforward().iter().zip(&want1).enumerate() {
        let again = 0.9 * (w + 0.5 * f[[1usize, 2, 2][k / 4] * 4 + k % 4]);
        assert_eq!(p, again);
    }
    // Another row count, bad gains, bad shapes: refused by name.
    let msg = |e: Error| e.to_string();
    assert!(msg(t.learn_feedforward(&f[..8], &g).unwrap_err()).contains("forces"));
    let bad = IlcGains { gain: 0.0, ..g };
    assert!(msg(t.learn_feedforward(&f, &bad).unwrap_err()).contains("gain"));
    let bad = IlcGains {
        forgetting: 1.5,
        ..g
    };
    assert!(msg(t.learn_feedforward(&f, &bad).unwrap_err()).contains("forgetting"));
    assert!(msg(t.set_feedforward(&[0.0; 3]).unwrap_err()).contains("feedforward"));
    assert!(msg(t.set_forces(&[f64::NAN, 0.0, 0.0, 0.0]).unwrap_err()).contains("forces[0]"));
    assert!(msg(t.set_force_coupling(-1.0).unwrap_err()).contains("force_gain"));
}

#[test]
fn the_force_coupling_saves_and_loads_with_the_team() {
    use coopdmp::io::{from_json, to_json};
    type T = Team<coopdmp::dmp::DiscreteShape>;
    let mut t = team(Cooperation::paper_discrete());
    let plain = to_json(&t);
    assert!(!plain.contains("\"force\""));
    t.set_force_coupling(1e-3).unwrap();
    t.set_forces(&[0.5, 0.0, -0.5, 0.0]).unwrap();
    t.set_feedforward(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8])
        .unwrap();
    for k in 0..10 {
        t.step(1e-3, Some(&measured(k))).unwrap();
    }
    let text = to_json(&t);
    let mut back: T = from_json(&text).unwrap();
    assert_eq!(back.force_gain(), 1e-3);
    assert_eq!(back.forces(), t.forces());
    assert_eq!(back.feedforward(), t.feedforward());
    for k in 10..50 {
        t.step(1e-3, Some(&measured(k))).unwrap();
        back.step(1e-3, Some(&measured(k))).unwrap();
    }
    assert_eq!(t.positions(), back.positions());
}
