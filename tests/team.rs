//! The cooperative team (eqs 15-17) against independent truth: uncoupled DMPs where the formation
//! is held, the goals and distances it must reach, and the paper's qualitative claims as numbers.

use coopdmp::dmp::{
    DiscreteDmp, DiscreteParams, Dmp, Execution, PeriodicDmp, PeriodicParams, PhaseMode, Shape,
};
use coopdmp::formation::Formation;
use coopdmp::team::{Cooperation, Team};
use std::f64::consts::PI;

fn discrete(n: usize, start: &[f64], goal: &[f64], seed: f64) -> DiscreteDmp {
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: n,
        n_basis: 20,
        ..DiscreteParams::default()
    })
    .unwrap();
    let w: Vec<f64> = (0..n * 20)
        .map(|i| 30.0 * ((i as f64) * 0.37 + seed).sin())
        .collect();
    dmp.set_weights(&w).unwrap();
    dmp.reset(Some(start), Some(goal), None).unwrap();
    dmp
}

fn team_of<S: Shape>(dmps: Vec<Dmp<S>>, formation: Formation, coop: Cooperation) -> Team<S> {
    Team::new(&dmps, formation, coop, Execution::default()).unwrap()
}

#[test]
fn with_the_formation_held_the_coupling_vanishes_and_the_team_equals_independent_dmps() {
    // Same weights, starts and goals offset by the same vector: x1 - x2 stays constant exactly.
    let off = [0.4, -0.3];
    let a = discrete(2, &[0.0, 0.0], &[1.0, 0.5], 0.0);
    let b = discrete(2, &off, &[1.0 + off[0], 0.5 + off[1]], 0.0);
    let goals = [1.0, 0.5, 1.0 + off[0], 0.5 + off[1]];
    let formation = Formation::from_positions(&goals, 2, &[(0, 1)], 1.0).unwrap();
    let mut team = team_of(
        vec![a.clone(), b.clone()],
        formation,
        Cooperation::paper_discrete(),
    );
    let (mut a, mut b) = (a, b);
    for _ in 0..3000 {
        team.step(1e-3, None).unwrap();
        a.step(1e-3, None).unwrap();
        b.step(1e-3, None).unwrap();
        let x = team.positions();
        for k in 0..2 {
            assert!((x[k] - a.position()[k]).abs() < 1e-12);
            assert!((x[2 + k] - b.position()[k]).abs() < 1e-12);
        }
        assert!(team.coupling().iter().all(|c| c.abs() < 1e-12));
    }
}

/// Two straight-line agents 0.5 m apart moving in +x; agent 1's measured position is pushed 5 cm
/// sideways for 0.5 s.
fn push_run(coop: Cooperation) -> (Vec<f64>, Vec<f64>, f64) {
    let a = discrete(2, &[0.0, 0.0], &[1.0, 0.0], 0.0);
    let b = discrete(2, &[0.0, 0.5], &[1.0, 0.5], 0.0);
    let formation = Formation::from_positions(&[1.0, 0.0, 1.0, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    let mut team = team_of(vec![a, b], formation.clone(), coop);
    let mut free = team.clone();
    free.set_cooperation(false, 0.0).unwrap();
    let mut diff = Vec::new();
    let mut err = Vec::new();
    let mut recovered_at = f64::NAN;
    for i in 0..4000 {
        let t = i as f64 * 1e-3;
        let mut measured = team.positions().to_vec();
        if (0.3..0.8).contains(&t) {
            measured[3] += 0.05; // agent 1 held 5 cm away from agent 0
        }
        team.step(1e-3, Some(&measured)).unwrap();
        let fm = free.positions().to_vec();
        free.step(1e-3, Some(&fm)).unwrap();
        diff.push((team.positions()[1] - free.positions()[1]).abs());
        let e = formation.formation_error(team.positions()).unwrap();
        err.push(e);
        if t > 0.8 && recovered_at.is_nan() && e < 0.01 {
            recovered_at = t - 0.8;
        }
    }
    (diff, err, recovered_at)
}

#[test]
fn a_disturbance_on_one_agent_moves_the_other_with_coupling_on_and_not_with_it_off() {
    let (diff, err, recovered) = push_run(Cooperation::paper_discrete());
    // Agent 0 follows the push towards agent 1 by centimetres.
    let max_dy = diff[300..800].iter().cloned().fold(0.0, f64::max);
    assert!(max_dy > 0.005, "agent 0 moved only {max_dy} m");
    // The desired formation error is restored under 1 % of d within 0.5 s of the release.
    assert!(recovered < 0.5, "recovered after {recovered} s");
    assert!(err[3999] < 1e-3);
    let (diff_off, _, _) = push_run(Cooperation::off());
    assert!(
        diff_off.iter().all(|&d| d == 0.0),
        "without coupling agent 0 must not react"
    );
}

#[test]
fn the_phase_slows_while_the_coupling_is_large_and_every_agent_still_reaches_its_goal() {
    // Agent 1 starts 0.3 m off its formation place: c is large at first.
    let a = discrete(2, &[0.0, 0.0], &[1.0, 0.0], 0.0);
    let b = discrete(2, &[0.0, 0.8], &[1.0, 0.5], 0.5);
    let formation = Formation::from_positions(&[1.0, 0.0, 1.0, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    let mut team = team_of(vec![a, b], formation, Cooperation::paper_discrete());
    let mut free = team.clone();
    free.set_cooperation(false, 0.0).unwrap();
    team.step(1e-3, None).unwrap();
    free.step(1e-3, None).unwrap();
    // Agent 1 is 0.8 m from agent 0 with d = 0.5: c_1 = (0, -0.3), so its y phase runs at
    // 1 / (1 + eta 0.09) = 1 / 1.9 of the free rate (eq 17) and its x phase is not slowed.
    let ratio_y = (1.0 - team.phases()[3]) / (1.0 - free.phases()[3]);
    let ratio_x = (1.0 - team.phases()[2]) / (1.0 - free.phases()[2]);
    assert!((ratio_y - 1.0 / 1.9).abs() < 1e-9, "{ratio_y}");
    assert!((ratio_x - 1.0).abs() < 1e-12, "{ratio_x}");
    team.rollout(1e-3, 9000).unwrap();
    let rate_after = {
        let before = team.phases()[3];
        team.step(1e-3, None).unwrap();
        (team.phases()[3] - before) / 1e-3
    };
    let free_rate = -100f64.ln() * team.phases()[3];
    assert!((rate_after - free_rate).abs() <= 1e-3 * free_rate.abs() + 1e-12);
    for (x, g) in team.positions().iter().zip(team.goals()) {
        assert!((x - g).abs() < 1e-3, "{x} vs {g}");
    }
}

#[test]
fn switching_cooperation_off_and_on_never_jumps_the_commanded_position() {
    let a = discrete(2, &[0.0, 0.0], &[1.0, 0.0], 0.0);
    let b = discrete(2, &[0.0, 0.9], &[1.0, 0.5], 0.5);
    let formation = Formation::from_positions(&[1.0, 0.0, 1.0, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    let mut team = team_of(vec![a, b], formation, Cooperation::paper_discrete());
    let dt = 1e-3;
    for i in 0..2000 {
        if i == 500 {
            team.set_cooperation(false, 0.0).unwrap();
        }
        if i == 1000 {
            team.set_cooperation(true, 0.2).unwrap();
        }
        let (x0, v0) = (team.positions().to_vec(), team.velocities().to_vec());
        team.step(dt, None).unwrap();
        // Every move is explained by the commanded velocity before or after the step: a switch
        // changes the velocity, never the position.
        for m in 0..4 {
            let moved = (team.positions()[m] - x0[m]).abs();
            let bound = dt * v0[m].abs().max(team.velocities()[m].abs());
            assert!(
                moved <= 1.02 * bound + 1e-9,
                "step {i} dof {m}: moved {moved}, bound {bound}"
            );
        }
    }
    assert_eq!(team.cooperation(), 1.0);
}

fn periodic_agent(x_offset: f64) -> PeriodicDmp {
    let mut p = PeriodicParams::paper(2, 20);
    p.execution.phase_mode = PhaseMode::Shared;
    let mut dmp = PeriodicDmp::new(&p).unwrap();
    // A sine along x of amplitude 0.2 m about the baseline (x_offset, 0), two cycles at 1 rad/s:
    // the agents oscillate along the line that joins them, as two hands moving a bar lengthwise.
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 4.0 * PI / 2000.0).collect();
    let y: Vec<f64> = t
        .iter()
        .flat_map(|&ti| [x_offset + 0.2 * ti.sin(), 0.0])
        .collect();
    let demo = coopdmp::dmp::Demo::new("demo", &t, &y, 2, None, None).unwrap();
    dmp.fit(
        &[demo],
        &coopdmp::dmp::PeriodicFitOptions {
            omega: Some(1.0),
            ..Default::default()
        },
    )
    .unwrap();
    dmp
}

#[test]
fn periodic_agents_out_of_phase_synchronise_with_phase_coupling_and_stay_apart_without() {
    let d = 0.5;
    let offset = 1.5;
    for (sync, expect_sync) in [(20.0, true), (0.0, false)] {
        let formation = Formation::from_edges(2, 2, &[(0, 1, d, 1.0)]).unwrap();
        let coop = Cooperation {
            sync,
            ..Cooperation::paper_periodic()
        };
        let exec = Execution {
            phase_mode: PhaseMode::Shared,
            ..Execution::default()
        };
        let dmps = [periodic_agent(0.0), periodic_agent(d)];
        let mut team = Team::new(&dmps, formation, coop, exec).unwrap();
        team.set_phases(&[0.0, 0.0, offset, offset]).unwrap();
        let cycles = 12.0;
        let steps = (cycles * 2.0 * PI / 1e-3) as usize;
        team.rollout(1e-3, steps).unwrap();
        let dphi = (team.phases()[0] - team.phases()[2]).abs();
        if expect_sync {
            assert!(
                dphi < 0.01,
                "sync {sync}: phase difference {dphi} after {cycles} cycles"
            );
        } else {
            assert!(
                (dphi - offset).abs() < 1e-9,
                "without sync the difference stays: {dphi}"
            );
        }
    }
}

#[test]
fn formations_of_3_to_10_agents_in_2d_and_3d_reach_their_goals_and_hold_their_distances() {
    for dims in [2usize, 3] {
        for agents in [3usize, 4, 6, 10] {
            // Goals on a deterministic spread; starts displaced by up to 0.2 m.
            // A fixed pseudo-random spread in general position (a Weyl sequence per axis).
            let steps = [2f64.sqrt(), 3f64.sqrt(), 5f64.sqrt()];
            let goals: Vec<f64> = (0..agents * dims)
                .map(|m| 2.0 * ((m / dims + 1) as f64 * steps[m % dims]).fract())
                .collect();
            let starts: Vec<f64> = goals
                .iter()
                .enumerate()
                .map(|(m, g)| g - 1.0 + 0.2 * ((m as f64) * 0.91).cos())
                .collect();
            let formation = Formation::minimally_rigid(&goals, dims, 1.0).unwrap();
            let dmps: Vec<DiscreteDmp> = (0..agents)
                .map(|i| {
                    discrete(
                        dims,
                        &starts[i * dims..(i + 1) * dims],
                        &goals[i * dims..(i + 1) * dims],
                        i as f64,
                    )
                })
                .collect();
            let mut team = team_of(dmps, formation.clone(), Cooperation::paper_discrete());
            team.rollout(1e-3, 10_000).unwrap();
            for (x, g) in team.positions().iter().zip(&goals) {
                assert!((x - g).abs() < 1e-3, "N={agents} n={dims}: {x} vs {g}");
            }
            assert!(formation.formation_error(team.positions()).unwrap() < 1e-3);
        }
    }
}

#[test]
fn stepping_equals_one_rollout_bit_for_bit() {
    let a = discrete(3, &[0.0, 0.0, 0.0], &[1.0, 0.0, 0.2], 0.0);
    let b = discrete(3, &[0.1, 0.6, 0.0], &[1.0, 0.5, 0.2], 0.3);
    let formation =
        Formation::from_positions(&[1.0, 0.0, 0.2, 1.0, 0.5, 0.2], 3, &[(0, 1)], 1.0).unwrap();
    let mut x = team_of(vec![a, b], formation, Cooperation::paper_discrete());
    let mut y = x.clone();
    let roll = x.rollout(1e-3, 1000).unwrap();
    for _ in 0..1000 {
        y.step(1e-3, None).unwrap();
    }
    let last = &roll.x[1000 * 6..];
    for (p, q) in last.iter().zip(y.positions()) {
        assert_eq!(p.to_bits(), q.to_bits());
    }
}

#[test]
fn bad_input_gives_clear_errors() {
    let a = discrete(2, &[0.0, 0.0], &[1.0, 0.0], 0.0);
    let formation = Formation::from_positions(&[1.0, 0.0, 1.0, 0.5], 2, &[(0, 1)], 1.0).unwrap();
    let e = Team::new(
        std::slice::from_ref(&a),
        formation.clone(),
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("dmps: expected one DMP per agent"),
        "{e}"
    );
    let c = discrete(3, &[0.0; 3], &[1.0; 3], 0.0);
    let e = Team::new(
        &[a.clone(), c],
        formation.clone(),
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("dmps[1]"), "{e}");
    let bad = Cooperation {
        kappa: -1.0,
        ..Cooperation::paper_discrete()
    };
    let e = Team::new(
        &[a.clone(), a.clone()],
        formation.clone(),
        bad,
        Execution::default(),
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("kappa"), "{e}");
    let sync = Cooperation {
        sync: 1.0,
        ..Cooperation::paper_discrete()
    };
    assert!(Team::new(
        &[a.clone(), a.clone()],
        formation.clone(),
        sync,
        Execution::default()
    )
    .is_err());
    let mut team = team_of(vec![a.clone(), a], formation, Cooperation::paper_discrete());
    assert!(team
        .step(0.0, None)
        .unwrap_err()
        .to_string()
        .starts_with("dt"));
    assert!(team
        .step(1e-3, Some(&[0.0; 3]))
        .unwrap_err()
        .to_string()
        .starts_with("measured"));
    assert!(team
        .step(1e-3, Some(&[0.0, f64::NAN, 0.0, 0.0]))
        .unwrap_err()
        .to_string()
        .starts_with("measured[1]"));
    assert!(team
        .set_kappa(&[1.0, 1.0, -1.0, 1.0])
        .unwrap_err()
        .to_string()
        .starts_with("kappa[2]"));
    assert!(team.set_cooperation(true, f64::NAN).is_err());
    assert!(team.reset(Some(&[0.0; 2]), None).is_err());
}

/// A periodic pair out of phase with the synchronisation on, so that every term of the law acts:
/// the transformation system, the coupling, the phase slowing and the synchronisation.
fn synced_pair() -> Team<coopdmp::dmp::PeriodicShape> {
    let formation = Formation::from_edges(2, 2, &[(0, 1, 0.5, 1.0)]).unwrap();
    let coop = Cooperation {
        sync: 20.0,
        ..Cooperation::paper_periodic()
    };
    let exec = Execution {
        phase_mode: PhaseMode::Shared,
        ..Execution::default()
    };
    let mut team = Team::new(
        &[periodic_agent(0.0), periodic_agent(0.6)],
        formation,
        coop,
        exec,
    )
    .unwrap();
    team.set_phases(&[0.0, 0.0, 1.0, 1.0]).unwrap();
    team
}

/// Every equation of the team reads `tau y' = F(y)` once the synchronisation gain and a ramp's
/// rate (the rates not divided by a tau) are divided by the factor: scaling time by `k` is the
/// substitution `t -> t / k`. With `k = 2` and the step doubled every product in the integrator
/// is the unscaled one times an exact power of two, so the two runs agree to the last bit.
#[test]
fn scaling_time_by_two_with_twice_the_step_replays_the_same_path_bit_for_bit() {
    let (mut a, mut b) = (synced_pair(), synced_pair());
    a.rollout(1e-3, 300).unwrap();
    b.rollout(1e-3, 300).unwrap();
    a.set_cooperation(false, 1.0).unwrap();
    b.set_cooperation(false, 1.0).unwrap();
    b.scale_time(2.0).unwrap();
    assert_eq!(b.tau(1).unwrap(), 2.0 * a.tau(1).unwrap());
    assert_eq!(b.sync(), a.sync() / 2.0);
    let ra = a.rollout(1e-3, 4000).unwrap();
    let rb = b.rollout(2e-3, 4000).unwrap();
    assert_eq!(ra.x, rb.x);
    assert_eq!(ra.phase, rb.phase);
    let half: Vec<f64> = ra.v.iter().map(|v| v / 2.0).collect();
    assert_eq!(rb.v, half);
    assert_eq!(a.cooperation(), b.cooperation());
    assert!(
        ra.coupling.iter().any(|c| c.abs() > 1e-3),
        "the coupling is at work"
    );
    // Nonsense factors change nothing.
    let before = b.positions().to_vec();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(b.scale_time(bad).is_err());
    }
    assert_eq!(b.tau(0).unwrap(), 2.0 * a.tau(0).unwrap());
    assert_eq!(b.positions(), &before[..]);
}

#[test]
fn a_rollout_records_the_formation_error_of_every_row() {
    let mut team = synced_pair();
    let r = team.rollout(1e-3, 500).unwrap();
    assert_eq!(r.formation_error.len(), r.len());
    let f = team.formation().clone();
    for (row, fe) in r.x.chunks(4).zip(&r.formation_error) {
        let d = ((row[0] - row[2]).powi(2) + (row[1] - row[3]).powi(2)).sqrt();
        assert!((fe - (d - 0.5).abs() / 0.5).abs() < 1e-15);
        assert_eq!(*fe, f.formation_error(row).unwrap());
    }
    assert!(r.formation_error.iter().any(|&e| e > 0.01));
}
