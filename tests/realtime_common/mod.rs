//! Shared by the real-time tests: a planar two-agent team starting at the scene's grips.

use coopdmp::dmp::{DiscreteDmp, DiscreteParams, Execution};
use coopdmp::formation::Formation;
use coopdmp::team::{Cooperation, Team};

pub fn discrete(start: &[f64], goal: &[f64], seed: f64) -> DiscreteDmp {
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        n_basis: 20,
        ..DiscreteParams::default()
    })
    .unwrap();
    let w: Vec<f64> = (0..40)
        .map(|i| 5.0 * ((i as f64) * 0.37 + seed).sin())
        .collect();
    dmp.set_weights(&w).unwrap();
    dmp.reset(Some(start), Some(goal), None).unwrap();
    dmp
}

/// Two planar agents starting at the scene's default grips (-0.25, 0) and (0.25, 0).
pub fn team() -> Team<coopdmp::dmp::DiscreteShape> {
    let dmps = [
        discrete(&[-0.25, 0.0], &[-0.05, 0.3], 0.0),
        discrete(&[0.25, 0.0], &[0.45, 0.3], 1.0),
    ];
    let formation = Formation::from_positions(&[-0.25, 0.0, 0.25, 0.0], 2, &[(0, 1)], 1.0).unwrap();
    Team::new(
        &dmps,
        formation,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap()
}
