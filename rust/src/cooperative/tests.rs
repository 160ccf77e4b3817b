//! The promises of this module, checked where they are made: a team and its local agents run the
//! same law (bit for bit, on arbitrary states, not only along the runs of `tests/agent.rs`), and
//! the forcing cache is exact.

use crate::agent::LocalAgent;
use crate::dmp::{
    DiscreteDmp, DiscreteParams, Dmp, Execution, Feedback, PeriodicDmp, PeriodicParams, PhaseMode,
    Shape,
};
use crate::formation::Formation;
use crate::integrate::{Scheme, StepConfig};
use crate::team::Team;

use super::Cooperation;

/// splitmix64: a deterministic stream of uniform numbers without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn vec(&mut self, len: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..len).map(|_| self.uniform(lo, hi)).collect()
    }

    fn coin(&mut self) -> bool {
        self.next() & 1 == 1
    }
}

/// A random execution: scheme, phase mode and tracking feedback gains.
fn execution(rng: &mut Rng) -> Execution {
    Execution {
        step: StepConfig {
            scheme: if rng.coin() {
                Scheme::Rk4
            } else {
                Scheme::SemiImplicitEuler
            },
            substeps: 1,
        },
        phase_mode: if rng.coin() {
            PhaseMode::Shared
        } else {
            PhaseMode::PerDof
        },
        feedback: Feedback {
            alpha_err: rng.uniform(0.0, 5.0),
            gamma_err: rng.uniform(0.0, 5.0),
        },
    }
}

/// Compares every block of the team's derivative at a random state with what each local agent
/// computes for itself from its own block and its neighbours' positions.
fn agents_agree_with_team<S: Shape>(
    rng: &mut Rng,
    dmps: &[Dmp<S>],
    formation: &Formation,
    coop: Cooperation,
    exec: Execution,
    phase: (f64, f64),
) {
    let (n_agents, n) = (formation.n_agents(), formation.n_dims());
    let len = n_agents * n;
    let mut team = Team::new(dmps, formation.clone(), coop, exec).unwrap();
    let kappa = rng.vec(len, 0.0, 12.0);
    let eta = rng.vec(len, 0.0, 12.0);
    team.set_kappa(&kappa).unwrap();
    team.set_eta(&eta).unwrap();
    let y: Vec<f64> = [
        rng.vec(len, -2.0, 2.0),
        rng.vec(len, -3.0, 3.0),
        rng.vec(len, phase.0, phase.1),
    ]
    .concat();
    let measured = rng.coin().then(|| rng.vec(len, -2.0, 2.0));
    let (mut dy, mut dpos) = (vec![0.0; 3 * len], vec![0.0; len]);
    team.derivative_at(&y, measured.as_deref(), &mut dy, &mut dpos);
    for i in 0..n_agents {
        let r = i * n..(i + 1) * n;
        let mut agent = LocalAgent::from_formation(i, &dmps[i], formation, coop, exec).unwrap();
        agent.set_kappa(&kappa[r.clone()]).unwrap();
        agent.set_eta(&eta[r.clone()]).unwrap();
        let source = measured.as_deref().unwrap_or(&y[..len]);
        let neighbours: Vec<f64> = agent
            .neighbours()
            .flat_map(|j| source[j * n..(j + 1) * n].to_vec())
            .collect();
        let own: Vec<f64> = (0..3)
            .flat_map(|b| y[b * len..][r.clone()].to_vec())
            .collect();
        let own_measured = measured.as_deref().map(|m| &m[r.clone()]);
        let (mut da, mut dposa) = (vec![0.0; 3 * n], vec![0.0; n]);
        agent.derivative_at(&own, own_measured, &neighbours, &mut da, &mut dposa);
        for b in 0..3 {
            let team_block = &dy[b * len..][r.clone()];
            let agent_block = &da[b * n..(b + 1) * n];
            assert_eq!(
                team_block.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                agent_block.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "agent {i}, block {b}: team {team_block:?}, agent {agent_block:?}"
            );
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&dpos[r.clone()]), bits(&dposa), "agent {i}, velocity");
    }
}

/// Random goals in general position (distinct with probability one), a complete graph.
fn formation(rng: &mut Rng, n_agents: usize, n: usize) -> (Vec<f64>, Formation) {
    let goals = rng.vec(n_agents * n, -1.5, 1.5);
    let pairs: Vec<(usize, usize)> = (0..n_agents)
        .flat_map(|i| (i + 1..n_agents).map(move |j| (i, j)))
        .collect();
    let f = Formation::from_positions(&goals, n, &pairs, rng.uniform(0.5, 2.0)).unwrap();
    (goals, f)
}

#[test]
fn a_team_and_its_local_agents_compute_the_same_derivative_on_random_states() {
    let mut rng = Rng(14);
    for case in 0..60 {
        let n_agents = 2 + case % 3;
        let n = 1 + case % 3;
        let (goals, f) = formation(&mut rng, n_agents, n);
        let exec = execution(&mut rng);
        if case % 2 == 0 {
            let dmps: Vec<Dmp<_>> = (0..n_agents)
                .map(|i| {
                    let mut d = DiscreteDmp::new(&DiscreteParams {
                        n_dims: n,
                        n_basis: 12,
                        ..DiscreteParams::default()
                    })
                    .unwrap();
                    d.set_weights(&rng.vec(n * 12, -40.0, 40.0)).unwrap();
                    let start = rng.vec(n, -1.0, 1.0);
                    d.reset(Some(&start), Some(&goals[i * n..(i + 1) * n]), None)
                        .unwrap();
                    d
                })
                .collect();
            let coop = Cooperation::paper_discrete();
            agents_agree_with_team(&mut rng, &dmps, &f, coop, exec, (0.0, 1.0));
        } else {
            let dmps: Vec<Dmp<_>> = (0..n_agents)
                .map(|i| {
                    let mut d = PeriodicDmp::new(&PeriodicParams {
                        n_dims: n,
                        n_basis: 10,
                        omega: rng.uniform(0.5, 3.0),
                        ..PeriodicParams::default()
                    })
                    .unwrap();
                    d.set_weights(&rng.vec(n * 10, -20.0, 20.0)).unwrap();
                    let base = &goals[i * n..(i + 1) * n];
                    d.reset(Some(base), Some(base), None).unwrap();
                    d
                })
                .collect();
            let coop = Cooperation {
                sync: rng.uniform(0.0, 2.0),
                ..Cooperation::paper_periodic()
            };
            agents_agree_with_team(&mut rng, &dmps, &f, coop, exec, (0.0, 20.0));
        }
    }
}

#[test]
fn the_forcing_cache_changes_no_bit() {
    let mut rng = Rng(3);
    let (goals, f) = formation(&mut rng, 3, 2);
    for scheme in [Scheme::SemiImplicitEuler, Scheme::Rk4] {
        let exec = Execution {
            step: StepConfig {
                scheme,
                substeps: 2,
            },
            ..Execution::default()
        };
        let dmps: Vec<Dmp<_>> = (0..3)
            .map(|i| {
                let mut d = DiscreteDmp::new(&DiscreteParams {
                    n_dims: 2,
                    n_basis: 12,
                    ..DiscreteParams::default()
                })
                .unwrap();
                d.set_weights(&rng.vec(24, -40.0, 40.0)).unwrap();
                d.reset(Some(&[0.0, 0.0]), Some(&goals[2 * i..2 * i + 2]), None)
                    .unwrap();
                d
            })
            .collect();
        let mut cached = Team::new(&dmps, f.clone(), Cooperation::paper_discrete(), exec).unwrap();
        let mut fresh = cached.clone();
        for _ in 0..400 {
            cached.step(1e-3, None).unwrap();
            fresh.invalidate_forcing();
            fresh.step(1e-3, None).unwrap();
        }
        let bits = |t: &Team<_>| {
            [t.positions(), t.velocities(), t.accelerations(), t.phases()]
                .concat()
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&cached), bits(&fresh), "{scheme:?}");
        // And the run moved: the check is not of a state at rest.
        assert!(cached.positions().iter().any(|v| v.abs() > 0.1));
    }
}
