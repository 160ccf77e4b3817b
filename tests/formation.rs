//! The formation graph and its cooperation term (paper eqs 9-10).
//!
//! The coupling is checked against facts that do not come from its code: a hand-computed pair,
//! the gradient law `c = -grad P` (eq 10) by finite differences of the potential, Newton's third
//! law (every edge pushes its two agents equally and oppositely, so `sum_i c_i = 0`), zero on a
//! held formation, and the analytic Jacobian against finite differences of `c`.

use coopdmp::formation::{Formation, Neighbour};
use coopdmp::Error;

/// Deterministic test positions in [-1, 1) (a 64-bit LCG; any fixed sequence would do).
fn pseudo_random(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..len)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

fn complete_pairs(n: usize) -> Vec<(usize, usize)> {
    (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .collect()
}

fn invalid_name(err: Error) -> String {
    match err {
        Error::InvalidArgument { name, .. } => name,
        other => panic!("expected InvalidArgument, got {other:?}"),
    }
}

#[test]
fn edges_are_stored_with_i_below_j_and_neighbours_in_csr_order() {
    let f = Formation::from_edges(3, 2, &[(1, 0, 1.0, 2.0), (1, 2, 1.5, 1.0)]).unwrap();
    assert_eq!((f.n_agents(), f.n_dims(), f.state_len()), (3, 2, 6));
    assert_eq!((f.edges()[0].i, f.edges()[0].j), (0, 1));
    assert_eq!(f.edges()[0].gain, 2.0);
    assert_eq!(f.pairs(), vec![(0, 1), (1, 2)]);
    assert_eq!(f.neighbours(0), &[Neighbour { agent: 1, edge: 0 }]);
    assert_eq!(
        f.neighbours(1),
        &[
            Neighbour { agent: 0, edge: 0 },
            Neighbour { agent: 2, edge: 1 }
        ]
    );
    assert_eq!(f.neighbours(2), &[Neighbour { agent: 1, edge: 1 }]);
    assert!(f.neighbours(3).is_empty());
    assert!(f.neighbours(usize::MAX).is_empty());
}

#[test]
fn distances_from_positions_are_the_euclidean_ones() {
    let p = [0.0, 0.0, 3.0, 4.0, 3.0, 0.0];
    let f = Formation::from_positions(&p, 2, &[(0, 1), (2, 1)], 0.5).unwrap();
    assert_eq!(f.edges()[0].distance, 5.0);
    assert_eq!(f.edges()[1].distance, 4.0);
    assert_eq!(f.edges()[1].gain, 0.5);
}

#[test]
fn bad_edges_are_refused_with_the_edge_named() {
    type EdgeList = Vec<(usize, usize, f64, f64)>;
    let cases: Vec<(EdgeList, &str)> = vec![
        (vec![(0, 3, 1.0, 1.0)], "edges[0]"),
        (vec![(0, 1, 1.0, 1.0), (2, 2, 1.0, 1.0)], "edges[1]"),
        (vec![(0, 1, 1.0, 1.0), (1, 0, 2.0, 1.0)], "edges[1]"),
        (
            vec![(0, 1, 1.0, 1.0), (1, 2, 1.0, 1.0), (0, 1, 1.0, 1.0)],
            "edges[2]",
        ),
        (vec![(0, 1, 0.0, 1.0)], "edges[0].distance"),
        (vec![(0, 1, -1.0, 1.0)], "edges[0].distance"),
        (vec![(0, 1, f64::INFINITY, 1.0)], "edges[0].distance"),
        (vec![(0, 1, 1.0, f64::NAN)], "edges[0].gain"),
        (vec![(0, 1, 1.0, 0.0)], "edges[0].gain"),
    ];
    for (edges, name) in cases {
        let err = Formation::from_edges(3, 2, &edges).unwrap_err();
        assert_eq!(invalid_name(err), name, "edges {edges:?}");
    }
    let err = Formation::from_edges(3, 2, &[(0, 1, 1.0, 1.0), (1, 0, 2.0, 1.0)]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "edges[1]: expected each pair once (edges[0] already joins it), got (0, 1)"
    );
    assert_eq!(
        invalid_name(Formation::from_edges(0, 2, &[]).unwrap_err()),
        "n_agents"
    );
    for dims in [0, 4] {
        assert_eq!(
            invalid_name(Formation::from_edges(2, dims, &[]).unwrap_err()),
            "n_dims"
        );
    }
}

#[test]
fn bad_positions_are_refused() {
    let pairs = [(0, 1)];
    let e = Formation::from_positions(&[0.0, 1.0, 2.0], 2, &pairs, 1.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "positions: expected a positive multiple of n_dims = 2 values, got length 3"
    );
    let e = Formation::from_positions(&[], 2, &[], 1.0).unwrap_err();
    assert_eq!(invalid_name(e), "positions");
    let e = Formation::from_positions(&[0.0, f64::NAN, 1.0, 1.0], 2, &pairs, 1.0).unwrap_err();
    assert_eq!(invalid_name(e), "positions[1]");
    let e = Formation::from_positions(&[1.0, 2.0, 1.0, 2.0], 2, &pairs, 1.0).unwrap_err();
    assert_eq!(invalid_name(e), "edges[0]");
    let e = Formation::from_positions(&[0.0, 0.0, 1.0, 1.0], 2, &pairs, -1.0).unwrap_err();
    assert_eq!(invalid_name(e), "gain");
    let e = Formation::from_positions(&[0.0, 0.0, 1.0, 1.0], 2, &[(0, 2)], 1.0).unwrap_err();
    assert_eq!(invalid_name(e), "edges[0]");
    let e = Formation::from_positions(&[0.0, 0.0, 1.0, 1.0], 5, &pairs, 1.0).unwrap_err();
    assert_eq!(invalid_name(e), "n_dims");
    // Agents that coincide but share no edge are allowed: nothing asks for their distance.
    assert!(Formation::from_positions(&[0.0, 0.0, 1.0], 1, &[(0, 2)], 1.0).is_ok());
}

#[test]
fn a_stretched_pair_is_pulled_together_by_the_hand_computed_amount() {
    // d = 1, delta = 0.5, agents 2 m apart along x: c_1 = -0.5 (-1, 0)(2 - 1) = (0.5, 0).
    let f = Formation::from_edges(2, 2, &[(0, 1, 1.0, 0.5)]).unwrap();
    let c = f.coupling(&[0.0, 0.0, 2.0, 0.0]).unwrap();
    assert_eq!(c, vec![0.5, 0.0, -0.5, 0.0]);
    // Squeezed to 0.5 m along y: pushed apart by 0.5 * 0.5.
    let c = f.coupling(&[1.0, 0.0, 1.0, 0.5]).unwrap();
    assert_eq!(c, vec![0.0, -0.25, 0.0, 0.25]);
}

/// `coupling_into` is the hot path and does not check values: a NaN position must come out as a
/// NaN coupling (which the integrators report as a divergence), not be skipped like a pair of
/// coinciding agents (`NaN <= tol` is false, and the coincidence test must stay written that way).
#[test]
fn a_nan_position_gives_a_nan_coupling_not_a_coincidence() {
    let f = Formation::from_edges(2, 2, &[(0, 1, 1.0, 0.5)]).unwrap();
    let mut c = vec![0.0; 4];
    f.coupling_into(&[0.0, f64::NAN, 2.0, 0.0], &mut c).unwrap();
    assert!(c.iter().all(|v| v.is_nan()), "{c:?}");
}

#[test]
fn a_held_formation_has_zero_coupling_and_potential() {
    for dims in 1..=3 {
        let goals = pseudo_random(6 * dims, 7 + dims as u64);
        let f = Formation::from_positions(&goals, dims, &complete_pairs(6), 1.3).unwrap();
        // A translated copy holds the formation as well.
        let shifted: Vec<f64> = goals.iter().map(|v| v + 10.0).collect();
        for x in [&goals, &shifted] {
            let c = f.coupling(x).unwrap();
            assert!(c.iter().all(|v| v.abs() < 1e-12), "{c:?}");
            assert!(f.potential(x).unwrap() < 1e-24);
            assert!(f.formation_error(x).unwrap() < 1e-12);
        }
    }
}

#[test]
fn the_coupling_sums_to_zero_over_the_agents() {
    for dims in 1..=3 {
        let goals = pseudo_random(8 * dims, dims as u64);
        let f = Formation::from_positions(&goals, dims, &complete_pairs(8), 0.7).unwrap();
        let x = pseudo_random(8 * dims, 100 + dims as u64);
        let c = f.coupling(&x).unwrap();
        for k in 0..dims {
            let sum: f64 = c.iter().skip(k).step_by(dims).sum();
            assert!(sum.abs() < 1e-12, "dim {k}: {sum}");
        }
    }
}

#[test]
fn the_coupling_is_the_negative_gradient_of_the_potential() {
    let h = 1e-6;
    for dims in 1..=3 {
        let goals = pseudo_random(5 * dims, 20 + dims as u64);
        let edges = [(0, 1), (1, 2), (2, 3), (3, 4), (0, 4), (0, 2)];
        let f = Formation::from_positions(&goals, dims, &edges, 1.7).unwrap();
        let x = pseudo_random(5 * dims, 30 + dims as u64);
        let c = f.coupling(&x).unwrap();
        for k in 0..x.len() {
            let (mut up, mut down) = (x.clone(), x.clone());
            up[k] += h;
            down[k] -= h;
            let grad = (f.potential(&up).unwrap() - f.potential(&down).unwrap()) / (2.0 * h);
            assert!((grad + c[k]).abs() < 1e-7, "dims {dims}, entry {k}");
        }
    }
}

#[test]
fn the_jacobian_matches_finite_differences_and_is_symmetric() {
    let h = 1e-6;
    for dims in 1..=3 {
        let goals = pseudo_random(4 * dims, 40 + dims as u64);
        let f = Formation::from_positions(&goals, dims, &complete_pairs(4), 0.9).unwrap();
        let x = pseudo_random(4 * dims, 50 + dims as u64);
        let jac = f.coupling_jacobian(&x).unwrap();
        for col in 0..x.len() {
            let (mut up, mut down) = (x.clone(), x.clone());
            up[col] += h;
            down[col] -= h;
            let (cu, cd) = (f.coupling(&up).unwrap(), f.coupling(&down).unwrap());
            for row in 0..x.len() {
                let fd = (cu[row] - cd[row]) / (2.0 * h);
                assert!((jac[(row, col)] - fd).abs() < 1e-7, "({row}, {col})");
                assert!((jac[(row, col)] - jac[(col, row)]).abs() < 1e-14);
            }
        }
    }
}

#[test]
fn coinciding_agents_contribute_nothing_and_give_finite_output() {
    let f = Formation::from_edges(3, 2, &[(0, 1, 1.0, 1.0), (1, 2, 1.0, 1.0)]).unwrap();
    // Agents 0 and 1 coincide: only edge (1, 2) acts, squeezed to 0.5 m, pushing apart by 0.5.
    let x = [0.3, 0.3, 0.3, 0.3, 0.8, 0.3];
    let c = f.coupling(&x).unwrap();
    assert_eq!(c, vec![0.0, 0.0, -0.5, 0.0, 0.5, 0.0]);
    let jac = f.coupling_jacobian(&x).unwrap();
    assert!(jac.iter().all(|v| v.is_finite()));
    assert_eq!(jac[(0, 0)], 0.0);
    // Continuous potential at the cone point: delta d^2 / 2 for the coinciding edge.
    assert!((f.potential(&x).unwrap() - (0.5 + 0.125)).abs() < 1e-15);
    // Separations too small to square (underflow) are coinciding as well, not NaN.
    let tiny = [0.0, 0.0, 1e-200, 0.0, 1.0, 0.0];
    let c = f.coupling(&tiny).unwrap();
    assert!(c.iter().all(|v| v.is_finite()));
    assert_eq!(&c[..2], &[0.0, 0.0][..]);
}

#[test]
fn the_hot_path_checks_lengths_and_overwrites_its_buffer() {
    let f = Formation::from_edges(2, 1, &[(0, 1, 1.0, 1.0)]).unwrap();
    let mut out = vec![f64::NAN; 2];
    f.coupling_into(&[0.0, 3.0], &mut out).unwrap();
    assert_eq!(out, vec![2.0, -2.0]);
    assert_eq!(
        f.coupling_into(&[0.0], &mut out).unwrap_err().to_string(),
        "x: expected length 2, got length 1"
    );
    assert_eq!(
        invalid_name(f.coupling_into(&[0.0, 1.0], &mut [0.0; 3]).unwrap_err()),
        "out"
    );
    assert_eq!(
        invalid_name(f.coupling(&[0.0, f64::NAN]).unwrap_err()),
        "x[1]"
    );
    assert_eq!(invalid_name(f.potential(&[0.0]).unwrap_err()), "x");
    assert_eq!(invalid_name(f.coupling_jacobian(&[]).unwrap_err()), "x");
}

#[test]
fn a_formation_without_edges_has_no_coupling() {
    let f = Formation::from_edges(1, 3, &[]).unwrap();
    assert_eq!(f.coupling(&[1.0, 2.0, 3.0]).unwrap(), vec![0.0; 3]);
    assert_eq!(f.formation_error(&[1.0, 2.0, 3.0]).unwrap(), 0.0);
}

#[test]
fn absurd_sizes_are_errors_not_aborts() {
    assert_eq!(
        invalid_name(Formation::from_edges(usize::MAX, 3, &[]).unwrap_err()),
        "n_agents"
    );
    let big = Formation::from_edges(20_000, 1, &[(0, 1, 1.0, 1.0)]).unwrap();
    let x = vec![0.0; 20_000];
    assert_eq!(
        invalid_name(big.coupling_jacobian(&x).unwrap_err()),
        "coupling Jacobian"
    );
    // The hot path has no dense matrix and no size limit beyond the formation's.
    assert_eq!(big.coupling(&x).unwrap().len(), 20_000);
}
