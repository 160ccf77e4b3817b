//! Local agents (one robot's share of eqs 15-17) against the single-process team.
//!
//! The distributed controller is only correct if, given the same information, it computes the
//! same thing as the team: N `LocalAgent`s stepped in lockstep, each given the others' positions
//! from the start of the same step, must reproduce `Team` *bit for bit* wherever the team itself
//! evaluates the coupling once per step (measured mode; planned mode with semi-implicit Euler).
//! Bit for bit is the right bar there, not a tolerance: both run the same floating-point
//! operations in the same order (`agent_derivative`, the same edge order and the same per-edge
//! arithmetic as `Formation::coupling_into`), so any difference is a bug. Only the planned mode
//! with RK4, where the team moves the neighbours inside a step and an agent cannot, gets a
//! tolerance, and its size is stated and checked.

use coopdmp::agent::{IncidentEdge, LocalAgent};
use coopdmp::dmp::{
    DiscreteDmp, DiscreteParams, Dmp, Execution, Feedback, PeriodicDmp, PeriodicParams, PhaseMode,
    Shape,
};
use coopdmp::formation::Formation;
use coopdmp::integrate::{Scheme, StepConfig};
use coopdmp::team::{Cooperation, Team};
use coopdmp::Error;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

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

fn periodic(n: usize, baseline: &[f64], seed: f64) -> PeriodicDmp {
    let mut dmp = PeriodicDmp::new(&PeriodicParams {
        n_dims: n,
        n_basis: 15,
        omega: 2.0,
        ..PeriodicParams::default()
    })
    .unwrap();
    let w: Vec<f64> = (0..n * 15)
        .map(|i| 20.0 * ((i as f64) * 0.53 + seed).cos())
        .collect();
    dmp.set_weights(&w).unwrap();
    dmp.reset(Some(baseline), Some(baseline), None).unwrap();
    dmp
}

/// Three planar agents whose goals form a triangle; agent 2 starts 0.25 m off its place so the
/// coupling is large at first, and every agent follows its own wavy DMP.
fn triangle_discrete() -> (Vec<DiscreteDmp>, Formation) {
    let goals = [1.0, 0.0, 1.0, 0.6, 1.5, 0.3];
    let dmps = vec![
        discrete(2, &[0.0, 0.0], &goals[0..2], 0.0),
        discrete(2, &[0.0, 0.6], &goals[2..4], 0.7),
        discrete(2, &[0.25, 0.55], &goals[4..6], 1.9),
    ];
    let formation = Formation::from_positions(&goals, 2, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    (dmps, formation)
}

fn triangle_periodic() -> (Vec<PeriodicDmp>, Formation) {
    let base = [0.0, 0.0, 0.0, 0.5, 0.45, 0.3];
    let dmps = vec![
        periodic(2, &base[0..2], 0.0),
        periodic(2, &base[2..4], 1.1),
        periodic(2, &base[4..6], 2.3),
    ];
    let formation = Formation::from_positions(&base, 2, &[(0, 1), (1, 2), (0, 2)], 1.0).unwrap();
    (dmps, formation)
}

/// A push on agent 1's measured position (5 cm in y between steps 300 and 800) and a small
/// tracking lag on every agent, so that the measured mode differs from the planned one.
fn measured_of(step: usize, x: &[f64]) -> Vec<f64> {
    let mut m: Vec<f64> = x.iter().map(|v| v - 1e-3).collect();
    if (300..800).contains(&step) {
        m[3] += 0.05;
    }
    m
}

/// Steps the team and N agents in lockstep for `steps` steps of 1 ms and returns the largest
/// difference of positions, phases and step-start couplings seen.
fn lockstep<S: Shape>(
    dmps: &[Dmp<S>],
    formation: &Formation,
    coop: Cooperation,
    exec: Execution,
    steps: usize,
    measured: bool,
) -> f64 {
    lockstep_dt(dmps, formation, coop, exec, steps, measured, 1e-3)
}

fn lockstep_dt<S: Shape>(
    dmps: &[Dmp<S>],
    formation: &Formation,
    coop: Cooperation,
    exec: Execution,
    steps: usize,
    measured: bool,
    dt: f64,
) -> f64 {
    let n = formation.n_dims();
    let mut team = Team::new(dmps, formation.clone(), coop, exec).unwrap();
    let mut agents: Vec<LocalAgent<S>> = dmps
        .iter()
        .enumerate()
        .map(|(i, d)| LocalAgent::from_formation(i, d, formation, coop, exec).unwrap())
        .collect();
    let mut worst: f64 = 0.0;
    let mut nb = Vec::new();
    for step in 0..steps {
        // What each agent would receive: every agent's position at the start of this step.
        let planned: Vec<f64> = agents.iter().flat_map(|a| a.position().to_vec()).collect();
        let meas = measured.then(|| measured_of(step, &planned));
        let shared = meas.as_deref().unwrap_or(&planned);
        let c_team_before = team.coupling().to_vec();
        team.step(dt, meas.as_deref()).unwrap();
        for (i, agent) in agents.iter_mut().enumerate() {
            nb.clear();
            for j in agent.neighbours() {
                nb.extend_from_slice(&shared[j * n..(j + 1) * n]);
            }
            let own = meas.as_deref().map(|m| &m[i * n..(i + 1) * n]);
            agent.step(dt, own, &nb).unwrap();
        }
        for (i, agent) in agents.iter().enumerate() {
            let r = i * n..(i + 1) * n;
            for (a, b) in agent.position().iter().zip(&team.positions()[r.clone()]) {
                worst = worst.max((a - b).abs());
            }
            for (a, b) in agent.phase().iter().zip(&team.phases()[r.clone()]) {
                worst = worst.max((a - b).abs());
            }
            // In the planned mode the team's coupling before the step is c at the step's start,
            // which is what the agent reports for the step.
            if !measured {
                for (a, b) in agent.coupling().iter().zip(&c_team_before[r.clone()]) {
                    worst = worst.max((a - b).abs());
                }
            } else {
                for (a, b) in agent.coupling().iter().zip(&team.coupling()[r]) {
                    worst = worst.max((a - b).abs());
                }
            }
        }
    }
    worst
}

fn euler() -> Execution {
    Execution::default()
}

fn rk4() -> Execution {
    Execution {
        step: StepConfig {
            scheme: Scheme::Rk4,
            substeps: 1,
        },
        ..Execution::default()
    }
}

#[test]
fn discrete_agents_in_lockstep_equal_the_planned_euler_team_bit_for_bit() {
    let (dmps, f) = triangle_discrete();
    let worst = lockstep(
        &dmps,
        &f,
        Cooperation::paper_discrete(),
        euler(),
        3000,
        false,
    );
    assert_eq!(worst, 0.0);
}

#[test]
fn discrete_agents_in_lockstep_equal_the_measured_team_bit_for_bit_with_both_schemes() {
    let (dmps, f) = triangle_discrete();
    for base in [euler(), rk4()] {
        // Tracking feedback on and one shared phase per agent, so every input path is exercised.
        let exec = Execution {
            phase_mode: PhaseMode::Shared,
            feedback: Feedback {
                alpha_err: 5.0,
                gamma_err: 100.0,
            },
            ..base
        };
        let worst = lockstep(&dmps, &f, Cooperation::paper_discrete(), exec, 2000, true);
        assert_eq!(worst, 0.0, "{:?}", base.step.scheme);
    }
}

#[test]
fn periodic_agents_in_lockstep_equal_the_team_bit_for_bit_with_phase_synchronisation() {
    let (dmps, f) = triangle_periodic();
    let coop = Cooperation {
        sync: 5.0,
        ..Cooperation::paper_periodic()
    };
    for mode in [PhaseMode::PerDof, PhaseMode::Shared] {
        let exec = Execution {
            phase_mode: mode,
            ..euler()
        };
        assert_eq!(
            lockstep(&dmps, &f, coop, exec, 3000, false),
            0.0,
            "{mode:?}"
        );
        let exec = Execution {
            phase_mode: mode,
            ..rk4()
        };
        assert_eq!(lockstep(&dmps, &f, coop, exec, 2000, true), 0.0, "{mode:?}");
    }
}

/// The largest position difference between a planned team run with semi-implicit Euler and one
/// with RK4 over `steps` steps of `dt`: the size of a first-order integration error.
fn euler_vs_rk4(dmps: &[DiscreteDmp], f: &Formation, steps: usize, dt: f64) -> f64 {
    let coop = Cooperation::paper_discrete();
    let mut te = Team::new(dmps, f.clone(), coop, euler()).unwrap();
    let mut tr = Team::new(dmps, f.clone(), coop, rk4()).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        te.step(dt, None).unwrap();
        tr.step(dt, None).unwrap();
        for (a, b) in te.positions().iter().zip(tr.positions()) {
            worst = worst.max((a - b).abs());
        }
    }
    worst
}

#[test]
fn planned_rk4_differs_from_the_team_by_a_first_order_error_in_the_neighbours_motion() {
    // The team's RK4 stages move the neighbours inside a step; an agent holds them (a zero-order
    // hold of what it received). That makes the coupling first order in dt, so the agents differ
    // from the RK4 team by an error of the size of the team's own Euler-vs-RK4 difference (these
    // wavy DMPs reach 6.5 m/s: 3.2 mm against 5.4 mm at dt = 1 ms), halving with dt.
    let (dmps, f) = triangle_discrete();
    let coop = Cooperation::paper_discrete();
    let worst = lockstep(&dmps, &f, coop, rk4(), 3000, false);
    let first_order = euler_vs_rk4(&dmps, &f, 3000, 1e-3);
    assert!(worst > 0.0, "the schemes should differ");
    assert!(worst < first_order, "{worst} vs {first_order}");
    let half = lockstep_dt(&dmps, &f, coop, rk4(), 6000, false, 5e-4);
    let ratio = worst / half;
    assert!((1.7..2.3).contains(&ratio), "error ratio at dt/2: {ratio}");
    let (pdmps, pf) = triangle_periodic();
    let worst = lockstep(
        &pdmps,
        &pf,
        Cooperation::paper_periodic(),
        rk4(),
        3000,
        false,
    );
    assert!(worst < 1e-2, "periodic planned RK4 differs by {worst}");
}

#[test]
fn a_held_agent_keeps_position_and_phase_and_resumes_from_rest() {
    let (dmps, f) = triangle_discrete();
    let coop = Cooperation::paper_discrete();
    let mut a = LocalAgent::from_formation(0, &dmps[0], &f, coop, euler()).unwrap();
    let nb = [1.0, 0.6, 1.5, 0.3];
    for _ in 0..200 {
        a.step(1e-3, None, &nb).unwrap();
    }
    assert!(
        a.velocity().iter().any(|v| v.abs() > 0.1),
        "should be moving"
    );
    let (x, s) = (a.position().to_vec(), a.phase().to_vec());
    a.hold();
    assert!(a.is_held());
    assert!(a.z().iter().all(|&z| z == 0.0));
    assert!(a.velocity().iter().all(|&v| v == 0.0));
    for _ in 0..500 {
        a.step(1e-3, None, &nb).unwrap();
        assert_eq!(a.position(), &x[..]);
        assert_eq!(a.phase(), &s[..]);
    }
    assert_eq!(a.steps(), 700);
    assert_eq!(a.held_steps(), 500);
    assert!((a.time() - 0.7).abs() < 1e-12);
    // The coupling is still computed (for the records) while held.
    assert!(a.coupling().iter().any(|c| c.abs() > 0.0));
    a.resume();
    // From rest, the first step moves by at most dt (kappa |c| + dt |z'|) / tau: far less than
    // the pre-hold speed would have.
    let v_coupling: f64 = a
        .coupling()
        .iter()
        .map(|c| (coop.kappa * c).abs())
        .sum::<f64>();
    a.step(1e-3, None, &nb).unwrap();
    let moved: f64 = a
        .position()
        .iter()
        .zip(&x)
        .map(|(p, q)| (p - q).abs())
        .sum();
    let tau = a.transformation().tau;
    assert!(moved <= 1e-3 * (v_coupling / tau) + 1e-3, "moved {moved}");
    assert!(a.phase()[0] < s[0], "the phase runs again");
}

#[test]
fn an_agent_without_neighbours_is_its_dmp() {
    let d = discrete(2, &[0.0, 0.0], &[1.0, 0.5], 0.3);
    let mut single = d.clone();
    let mut a = LocalAgent::new(0, &d, &[], Cooperation::paper_discrete(), *d.execution()).unwrap();
    for _ in 0..2000 {
        a.step(1e-3, None, &[]).unwrap();
        single.step(1e-3, None).unwrap();
        for (p, q) in a.position().iter().zip(single.position()) {
            assert!((p - q).abs() < 1e-12);
        }
    }
}

fn message(e: Error) -> String {
    e.to_string()
}

#[test]
fn bad_input_gives_clear_errors() {
    let (dmps, f) = triangle_discrete();
    let coop = Cooperation::paper_discrete();
    let mut a = LocalAgent::from_formation(1, &dmps[1], &f, coop, euler()).unwrap();
    assert_eq!(a.neighbours().collect::<Vec<_>>(), vec![0, 2]);
    let e = a.step(1e-3, None, &[0.0, 0.0, 1.0]).unwrap_err();
    assert_eq!(
        message(e),
        "neighbours: expected 4 values (2 neighbours x 2 DoFs), got 3 values"
    );
    let e = a.step(1e-3, None, &[0.0, 0.0, 1.0, f64::NAN]).unwrap_err();
    assert_eq!(
        message(e),
        "neighbours[1][1]: expected a finite position (m) of neighbour 2, got NaN"
    );
    let e = a.step(0.0, None, &[0.0; 4]).unwrap_err();
    assert!(message(e).starts_with("dt: expected"));
    let e = a.step(1e-3, Some(&[0.0]), &[0.0; 4]).unwrap_err();
    assert_eq!(message(e), "own_measured: expected length 2, got length 1");
    // Nothing moved on the failed calls.
    assert_eq!(a.steps(), 0);

    let edge = |neighbour, distance| IncidentEdge {
        neighbour,
        distance,
        gain: 1.0,
    };
    let e = LocalAgent::new(1, &dmps[1], &[edge(1, 0.5)], coop, euler()).unwrap_err();
    assert_eq!(
        message(e),
        "edges[0].neighbour: expected an agent other than this one (1), got 1"
    );
    let e = LocalAgent::new(1, &dmps[1], &[edge(0, 0.5), edge(0, 0.4)], coop, euler()).unwrap_err();
    assert_eq!(
        message(e),
        "edges[1].neighbour: expected each neighbour once (edges[0] already joins it), got 0"
    );
    let e = LocalAgent::new(1, &dmps[1], &[edge(0, -0.5)], coop, euler()).unwrap_err();
    assert_eq!(
        message(e),
        "edges[0].distance: expected a finite value > 0, got -0.5"
    );
    let e = LocalAgent::from_formation(3, &dmps[0], &f, coop, euler()).unwrap_err();
    assert_eq!(
        message(e),
        "id: expected an agent of the formation (0..3), got 3"
    );
    let d3 = discrete(3, &[0.0; 3], &[1.0; 3], 0.0);
    let e = LocalAgent::from_formation(0, &d3, &f, coop, euler()).unwrap_err();
    assert_eq!(
        message(e),
        "dmp: expected n_dims = 2 (the formation's dimension), got n_dims = 3"
    );
    let synced = Cooperation { sync: 1.0, ..coop };
    let e = LocalAgent::from_formation(0, &dmps[0], &f, synced, euler()).unwrap_err();
    assert!(message(e).starts_with("sync: expected 0 for a discrete agent"));
    let e = a.set_kappa(&[1.0, -1.0]).unwrap_err();
    assert_eq!(message(e), "kappa[1]: expected a finite value >= 0, got -1");
}

#[test]
fn a_diverging_agent_reports_its_id() {
    let (dmps, f) = triangle_discrete();
    let mut a = LocalAgent::from_formation(2, &dmps[2], &f, Cooperation::paper_discrete(), euler())
        .unwrap();
    // A neighbour 1e300 m away makes c overflow to infinity in one step.
    match a.step(1e-3, None, &[1e300, 0.0, 0.0, 1e300]) {
        Err(Error::Divergence { agent, .. }) => assert_eq!(agent, 2),
        other => panic!("expected a divergence, got {other:?}"),
    }
}

/// Regression: the agent kept time with `time += dt`, which drifts from the team's clock (exact
/// multiples of dt, `integrate::Clock`): after 1000 steps of 1 ms the sum is 1.0000000000000007.
#[test]
fn an_agents_time_is_the_teams_exact_multiple_of_dt() {
    let (dmps, f) = triangle_discrete();
    let coop = Cooperation::paper_discrete();
    let mut team = Team::new(&dmps, f.clone(), coop, euler()).unwrap();
    let mut a = LocalAgent::from_formation(0, &dmps[0], &f, coop, euler()).unwrap();
    let nb = [0.0, 0.6, 0.25, 0.55];
    for i in 0..1000 {
        if i == 600 {
            a.hold(); // held steps count as time too
        }
        a.step(1e-3, None, &nb).unwrap();
        team.step(1e-3, None).unwrap();
    }
    let naive = (0..1000).fold(0.0, |t: f64, _| t + 1e-3);
    assert_ne!(
        naive,
        1000.0 * 1e-3,
        "the sum must drift for this test to mean anything"
    );
    assert_eq!(a.time(), 1000.0 * 1e-3);
    assert_eq!(a.time(), team.time());
    a.reset(None, None).unwrap();
    assert_eq!(a.time(), 0.0);
}

/// Regression: the agent accepted starts, goals, phases and measurements beyond `MAX_STATE`
/// (only finiteness was checked), which the team refuses.
#[test]
fn state_inputs_beyond_max_state_are_refused_as_by_the_team() {
    let (dmps, f) = triangle_discrete();
    let coop = Cooperation::paper_discrete();
    let mut a = LocalAgent::from_formation(0, &dmps[0], &f, coop, euler()).unwrap();
    let far = [2e12, 0.0];
    let e = a.reset(Some(&far), None).unwrap_err();
    assert!(message(e).starts_with("start[0]: expected a value with |v| <= 1e12 (MAX_STATE), got "));
    let e = a.reset(None, Some(&far)).unwrap_err();
    assert!(message(e).starts_with("goal[0]: expected a value with |v| <= 1e12"));
    let e = a.set_goal(&far).unwrap_err();
    assert!(message(e).starts_with("goal[0]: expected a value with |v| <= 1e12"));
    let e = a.set_phase(&far).unwrap_err();
    assert!(message(e).starts_with("phase[0]: expected a value with |v| <= 1e12"));
    let e = a.step(1e-3, Some(&far), &[0.0; 4]).unwrap_err();
    assert!(message(e).starts_with("own_measured[0]: expected a value with |v| <= 1e12"));
    let mut team = Team::new(&dmps, f, coop, euler()).unwrap();
    let e = team
        .reset(Some(&[2e12, 0.0, 0.0, 0.0, 0.0, 0.0]), None)
        .unwrap_err();
    assert!(message(e).starts_with("starts[0]: expected a value with |v| <= 1e12"));
    // Nothing changed on the failed calls.
    assert_eq!(a.start(), dmps[0].start());
    assert_eq!(a.goal(), dmps[0].goal());
    assert_eq!(a.steps(), 0);
}

/// Regression: the agent's divergence check only asked whether the state was finite. A huge kappa
/// throws the state far beyond `MAX_STATE` while it stays finite: the team reports that as a
/// divergence, and so must the agent, with the same step, DoF and value (planned Euler, where
/// the two agree bit for bit). kappa = 1e300 did it in one step; since the gains are bounded
/// (`GAIN_RANGE`) it is refused, and the largest kappa allowed, 1e9, takes a few steps.
#[test]
fn a_state_beyond_max_state_is_a_divergence_as_for_the_team() {
    let (dmps, f) = triangle_discrete();
    let coop = Cooperation::paper_discrete();
    let mut team = Team::new(&dmps, f.clone(), coop, euler()).unwrap();
    let mut a = LocalAgent::from_formation(0, &dmps[0], &f, coop, euler()).unwrap();
    let refused = a.set_kappa(&[1e300; 2]).unwrap_err();
    assert!(message(refused).starts_with("kappa[0]: expected a value in [0, 1e9] (GAIN_RANGE)"));
    assert!(team.set_kappa(&[1e300; 6]).is_err());
    team.set_kappa(&[1e9; 6]).unwrap();
    a.set_kappa(&[1e9; 2]).unwrap();
    // In lockstep: the agent sees its neighbours (agents 1 and 2) where the team has them.
    let (team_err, agent_err) = loop {
        let nb = team.positions()[2..6].to_vec();
        match (team.step(1e-3, None), a.step(1e-3, None, &nb)) {
            (Ok(_), Ok(_)) => continue,
            (Err(t), Err(e)) => break (t, e),
            (t, e) => panic!("the team and its agent parted: {t:?} / {e:?}"),
        }
    };
    match &agent_err {
        Error::Divergence {
            step, agent, value, ..
        } => {
            assert_eq!(*agent, 0);
            assert!(*step >= 1 && *step < 10, "{step}");
            assert!(value.is_finite() && value.abs() > 1e12, "{value}");
        }
        other => panic!("expected a divergence, got {other:?}"),
    }
    assert_eq!(message(agent_err), message(team_err));
}

/// Regression: the agent did not check its outputs. With tau = 1e-170, tau^2 underflowed to 0,
/// so at rest on the goal the acceleration was 0 / 0 while the state stayed bounded. Since
/// issue 15 such a tau is refused at the source (`TIME_CONSTANT_RANGE`); within the range an
/// acceleration `zdot / tau` cannot overflow while the step keeps `z` within `MAX_STATE`, so
/// the agent's output check (shared with the team, `check::divergence`) is a second line of
/// defence, and the test above holds the agent's divergence messages to the team's.
#[test]
fn a_non_finite_acceleration_is_a_divergence_as_for_the_team() {
    let mut d = discrete(2, &[0.5, 0.5], &[0.5, 0.5], 0.3);
    match d.set_tau(1e-170) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "tau"),
        other => panic!("expected tau to be refused, got {other:?}"),
    }
    d.set_tau(coopdmp::TIME_CONSTANT_RANGE.0).unwrap();
    let coop = Cooperation::paper_discrete();
    let mut a = LocalAgent::new(0, &d, &[], coop, euler()).unwrap();
    a.set_phase(&[0.0, 0.0]).unwrap();
    let single = Formation::from_edges(1, 2, &[]).unwrap();
    let mut team = Team::new(&[d], single, coop, euler()).unwrap();
    team.set_phases(&[0.0, 0.0]).unwrap();
    // At rest on the goal with the smallest tau: both stay there, with finite outputs.
    team.step(1e-3, None).unwrap();
    a.step(1e-3, None, &[]).unwrap();
    assert_eq!(a.position(), &[0.5, 0.5]);
    assert_eq!(team.positions(), &[0.5, 0.5]);
    assert!(a.acceleration().iter().all(|v| v.is_finite()));
}

// ---- No allocation in step ---------------------------------------------------------------------

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn step_does_not_allocate() {
    let (dmps, f) = triangle_discrete();
    let exec = Execution {
        phase_mode: PhaseMode::Shared,
        feedback: Feedback {
            alpha_err: 5.0,
            gamma_err: 100.0,
        },
        ..rk4()
    };
    let mut a =
        LocalAgent::from_formation(0, &dmps[0], &f, Cooperation::paper_discrete(), exec).unwrap();
    let (pdmps, pf) = triangle_periodic();
    let coop = Cooperation {
        sync: 2.0,
        ..Cooperation::paper_periodic()
    };
    let mut p = LocalAgent::from_formation(1, &pdmps[1], &pf, coop, euler()).unwrap();
    let nb = [1.0, 0.6, 1.5, 0.3];
    let own = [0.01, 0.02];
    let before = allocations();
    for i in 0..1000 {
        a.step(1e-3, if i % 2 == 0 { Some(&own) } else { None }, &nb)
            .unwrap();
        p.step(1e-3, None, &nb).unwrap();
        if i == 500 {
            a.hold();
        }
    }
    a.resume();
    a.step(1e-3, None, &nb).unwrap();
    assert_eq!(allocations() - before, 0);
    // Sanity: the counter works.
    let v = vec![1.0f64; 3];
    assert!(allocations() > before, "{v:?}");
}
