//! Rigidity verdicts on frameworks whose answer is known from geometry, and Laman's count checked
//! against a brute-force count over every subset of agents.
//!
//! A triangle cannot flex; a square shears into a rhombus unless a diagonal braces it; three
//! collinear points can move the middle one sideways to first order without changing any length.
//! In `d` dimensions a rigid framework has `dN - d(d+1)/2` independent edges, one per degree of
//! freedom left after the rigid motions.

use coopdmp::formation::{
    check_rigidity, henneberg_edges, laman, needed_rank, rigidity_matrix, rigidity_report,
    Formation, RigidityCheck,
};
use coopdmp::Error;

fn report(positions: &[f64], dims: usize, pairs: &[(usize, usize)]) -> (usize, usize, bool, bool) {
    let f = Formation::from_positions(positions, dims, pairs, 1.0).unwrap();
    let r = rigidity_report(&f, positions).unwrap();
    (r.rank, r.needed_rank, r.rigid, r.minimally_rigid)
}

fn pseudo_random(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed ^ 0x2545_F491_4F6C_DD1D;
    (0..len)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        })
        .collect()
}

const TRIANGLE: [f64; 6] = [0.0, 0.0, 1.0, 0.0, 0.3, 0.8];
const SQUARE: [f64; 8] = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
const CYCLE4: [(usize, usize); 4] = [(0, 1), (1, 2), (2, 3), (3, 0)];

#[test]
fn known_frameworks_get_the_known_verdicts() {
    // (rank, needed, rigid, minimally rigid)
    let tri = [(0, 1), (1, 2), (0, 2)];
    assert_eq!(report(&TRIANGLE, 2, &tri), (3, 3, true, true));
    let collinear = [0.0, 0.0, 1.0, 0.0, 2.5, 0.0];
    assert_eq!(report(&collinear, 2, &tri), (2, 3, false, false));
    assert_eq!(report(&SQUARE, 2, &CYCLE4), (4, 5, false, false));
    let braced = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2)];
    assert_eq!(report(&SQUARE, 2, &braced), (5, 5, true, true));
    let both = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3)];
    assert_eq!(report(&SQUARE, 2, &both), (5, 5, true, false));
    // Small N in 3-D: rigid iff complete on affinely independent points.
    assert_eq!(
        report(&[0.0, 0.0, 0.0, 0.2, 0.4, 1.0], 3, &[(0, 1)]),
        (1, 1, true, true)
    );
    let tri3 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.5];
    assert_eq!(report(&tri3, 3, &tri), (3, 3, true, true));
    assert_eq!(report(&tri3, 3, &[(0, 1), (1, 2)]), (2, 3, false, false));
    let planar4 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
    let k4 = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    assert_eq!(report(&planar4, 3, &k4), (5, 6, false, false));
    let tetra = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    assert_eq!(report(&tetra, 3, &k4), (6, 6, true, true));
    // 1-D: a spanning tree on distinct points is rigid.
    assert_eq!(
        report(&[0.0, 1.0, 3.0], 1, &[(0, 1), (1, 2)]),
        (2, 2, true, true)
    );
    let lone = Formation::from_edges(1, 2, &[]).unwrap();
    assert!(rigidity_report(&lone, &[0.5, 0.5]).unwrap().minimally_rigid);
}

#[test]
fn the_needed_rank_counts_degrees_of_freedom_left_after_rigid_motions() {
    assert_eq!(needed_rank(10, 2), 17);
    assert_eq!(needed_rank(10, 3), 24);
    assert_eq!(needed_rank(3, 2), 3);
    assert_eq!(needed_rank(2, 3), 1);
    assert_eq!(needed_rank(1, 3), 0);
    assert_eq!(needed_rank(5, 1), 4);
}

#[test]
fn the_rigidity_matrix_has_the_edge_vectors_in_the_endpoint_columns() {
    let f = Formation::from_positions(&TRIANGLE, 2, &[(0, 1), (2, 1)], 1.0).unwrap();
    let r = rigidity_matrix(&f, &TRIANGLE).unwrap();
    assert_eq!(r.shape(), (2, 6));
    let row0: Vec<f64> = r.row(0).iter().copied().collect();
    assert_eq!(row0, vec![-1.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    // Edge (1, 2), stored as given but with i < j.
    let row1: Vec<f64> = r.row(1).iter().copied().collect();
    assert_eq!(row1, vec![0.0, 0.0, 0.7, -0.8, -0.7, 0.8]);
}

#[test]
fn henneberg_builds_minimally_rigid_graphs_of_ten_agents() {
    for dims in [2, 3] {
        let p = pseudo_random(10 * dims, dims as u64);
        let pairs = henneberg_edges(&p, dims).unwrap();
        assert_eq!(pairs.len(), if dims == 2 { 2 * 10 - 3 } else { 3 * 10 - 6 });
        let f = Formation::minimally_rigid(&p, dims, 1.0).unwrap();
        assert_eq!(f.pairs(), pairs);
        let r = rigidity_report(&f, &p).unwrap();
        assert!(r.rigid && r.minimally_rigid, "{r:?}");
        if dims == 2 {
            assert!(laman(&f).laman);
        }
        // Deterministic: the same input gives the same edges.
        assert_eq!(henneberg_edges(&p, dims).unwrap(), pairs);
    }
}

#[test]
fn henneberg_skips_a_degenerate_start_and_handles_small_teams() {
    // The first three agents are collinear; agent 3 completes the base.
    let p = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.5, 1.0, 1.5, 1.2];
    let f = Formation::minimally_rigid(&p, 2, 1.0).unwrap();
    assert!(rigidity_report(&f, &p).unwrap().minimally_rigid);
    for (p, dims) in [(vec![0.0, 1.0], 1), (vec![0.0, 0.0, 1.0, 1.0], 2)] {
        let f = Formation::minimally_rigid(&p, dims, 1.0).unwrap();
        assert_eq!(f.edges().len(), 1);
        assert!(rigidity_report(&f, &p).unwrap().minimally_rigid);
    }
    // A 1-D chain of 5 distinct points becomes a tree.
    let line = [0.0, 2.0, 1.0, 5.0, 3.0];
    let f = Formation::minimally_rigid(&line, 1, 1.0).unwrap();
    assert_eq!(f.edges().len(), 4);
    assert!(rigidity_report(&f, &line).unwrap().rigid);
}

#[test]
fn henneberg_fails_clearly_where_no_rigid_graph_exists() {
    let collinear = [0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0];
    let err = henneberg_edges(&collinear, 2).unwrap_err();
    assert!(matches!(err, Error::NotRigid { .. }), "{err:?}");
    assert_eq!(
        err.to_string(),
        "formation graph is not rigid: only 2 of the 4 agents are affinely independent in 2-D, 3 needed for a rigid base"
    );
    let coplanar = [
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 2.0, 3.0, 0.0,
    ];
    assert!(matches!(
        henneberg_edges(&coplanar, 3),
        Err(Error::NotRigid { .. })
    ));
    // An agent on top of a placed one is joined to others instead (a zero direction is no use).
    let coincident = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0];
    assert!(henneberg_edges(&coincident, 2).is_ok());
    let stacked = [0.0, 0.0, 0.0, 0.0];
    assert!(matches!(
        henneberg_edges(&stacked, 2),
        Err(Error::NotRigid { .. })
    ));
    assert!(matches!(
        henneberg_edges(&[0.0, 1.0, f64::NAN], 1),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        henneberg_edges(&[0.0; 8], 4),
        Err(Error::InvalidArgument { .. })
    ));
}

#[test]
fn the_policy_refuses_warns_or_ignores() {
    let f = Formation::from_positions(&SQUARE, 2, &CYCLE4, 1.0).unwrap();
    let err = check_rigidity(&f, &SQUARE, RigidityCheck::Refuse).unwrap_err();
    assert_eq!(
        err.to_string(),
        "formation graph is not rigid: rigidity matrix rank 4 of the 5 needed (4 agents in 2-D, 4 edges)"
    );
    let warned = check_rigidity(&f, &SQUARE, RigidityCheck::Warn)
        .unwrap()
        .unwrap();
    assert!(!warned.rigid);
    assert_eq!(
        check_rigidity(&f, &SQUARE, RigidityCheck::Ignore).unwrap(),
        None
    );
    assert_eq!(RigidityCheck::default(), RigidityCheck::Refuse);
    let braced =
        Formation::from_positions(&SQUARE, 2, &[(0, 1), (1, 2), (2, 3), (3, 0), (1, 3)], 1.0)
            .unwrap();
    assert!(
        check_rigidity(&braced, &SQUARE, RigidityCheck::Refuse)
            .unwrap()
            .unwrap()
            .rigid
    );
}

#[test]
fn rigidity_checks_refuse_bad_positions() {
    let f = Formation::from_positions(&TRIANGLE, 2, &[(0, 1)], 1.0).unwrap();
    assert!(matches!(
        rigidity_report(&f, &TRIANGLE[..4]),
        Err(Error::InvalidArgument { .. })
    ));
    let mut nan = TRIANGLE;
    nan[3] = f64::NAN;
    assert_eq!(
        rigidity_matrix(&f, &nan).unwrap_err().to_string(),
        "positions[3]: expected a finite value, got NaN"
    );
}

/// Laman's sparsity by brute force: every subset of `k >= 2` agents spans at most `2k - 3` edges.
fn brute_force_independent(n: usize, pairs: &[(usize, usize)]) -> bool {
    (0u32..1 << n).all(|mask| {
        let k = mask.count_ones() as usize;
        let spanned = pairs
            .iter()
            .filter(|&&(i, j)| mask & (1 << i) != 0 && mask & (1 << j) != 0)
            .count();
        k < 2 || spanned <= 2 * k - 3
    })
}

#[test]
fn laman_agrees_with_the_brute_force_count() {
    let k4: Vec<(usize, usize)> = vec![(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let mut k4_pendant = k4.clone();
    k4_pendant.push((3, 4));
    let k33: Vec<(usize, usize)> = (0..3).flat_map(|i| (3..6).map(move |j| (i, j))).collect();
    let bowtie = vec![(0, 1), (1, 2), (0, 2), (2, 3), (3, 4), (2, 4)];
    let mut bowtie_braced = bowtie.clone();
    bowtie_braced.push((0, 4));
    let prism = vec![
        (0, 1),
        (1, 2),
        (0, 2),
        (3, 4),
        (4, 5),
        (3, 5),
        (0, 3),
        (1, 4),
        (2, 5),
    ];
    type Case = (usize, Vec<(usize, usize)>, bool);
    let cases: Vec<Case> = vec![
        (3, vec![(0, 1), (1, 2), (0, 2)], true),
        (4, CYCLE4.to_vec(), false),
        (4, vec![(0, 1), (1, 2), (2, 3), (3, 0), (0, 2)], true),
        (4, k4, false),
        (5, k4_pendant, false),
        (6, k33, true),
        (5, bowtie, false),
        (5, bowtie_braced, true),
        (6, prism, true),
        (2, vec![(0, 1)], true),
        (1, vec![], true),
    ];
    for (n, pairs, is_laman) in cases {
        let edges: Vec<_> = pairs.iter().map(|&(i, j)| (i, j, 1.0, 1.0)).collect();
        let f = Formation::from_edges(n, 2, &edges).unwrap();
        let verdict = laman(&f);
        assert_eq!(verdict.laman, is_laman, "{pairs:?}");
        assert_eq!(
            verdict.independent,
            brute_force_independent(n, &pairs),
            "{pairs:?}"
        );
        assert_eq!(
            verdict.laman,
            verdict.independent && pairs.len() == (2 * n).saturating_sub(3)
        );
    }
    // K4 plus a pendant: the sixth K4 edge is the first redundant one.
    let edges: Vec<_> = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3), (3, 4)]
        .iter()
        .map(|&(i, j)| (i, j, 1.0, 1.0))
        .collect();
    let f = Formation::from_edges(5, 2, &edges).unwrap();
    assert_eq!(laman(&f).first_redundant_edge, Some(5));
}

#[test]
fn laman_agrees_with_the_brute_force_count_on_many_random_graphs() {
    let mut s = 12345u64;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
        (s >> 33) as usize
    };
    for _ in 0..300 {
        let n = 2 + next() % 7;
        let all: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .collect();
        let pairs: Vec<_> = all.into_iter().filter(|_| next() % 2 == 0).collect();
        let edges: Vec<_> = pairs.iter().map(|&(i, j)| (i, j, 1.0, 1.0)).collect();
        let f = Formation::from_edges(n, 2, &edges).unwrap();
        assert_eq!(
            laman(&f).independent,
            brute_force_independent(n, &pairs),
            "{n} {pairs:?}"
        );
    }
}

#[test]
fn laman_and_generic_rank_agree_in_the_plane() {
    // At generic positions, Laman's count and the rank test must give the same verdict.
    let p = pseudo_random(12, 99);
    let graphs: Vec<Vec<(usize, usize)>> = vec![
        vec![
            (0, 1),
            (1, 2),
            (2, 3),
            (3, 4),
            (4, 5),
            (5, 0),
            (0, 3),
            (1, 4),
            (2, 5),
        ],
        vec![
            (0, 1),
            (1, 2),
            (2, 0),
            (3, 4),
            (4, 5),
            (5, 3),
            (0, 3),
            (1, 4),
            (2, 5),
        ],
        vec![
            (0, 1),
            (1, 2),
            (2, 0),
            (3, 4),
            (4, 5),
            (5, 3),
            (0, 3),
            (1, 4),
            (1, 3),
        ],
    ];
    for pairs in graphs {
        let f = Formation::from_positions(&p, 2, &pairs, 1.0).unwrap();
        assert_eq!(
            laman(&f).laman,
            rigidity_report(&f, &p).unwrap().minimally_rigid,
            "{pairs:?}"
        );
    }
}

#[test]
fn the_needed_rank_saturates_instead_of_overflowing() {
    assert_eq!(needed_rank(usize::MAX, 3), usize::MAX - 6);
    assert_eq!(needed_rank(3, usize::MAX), 3);
}

#[test]
fn henneberg_scales_to_a_thousand_agents() {
    // The size the 1 kHz coupling is meant for; the rank test itself is left to smaller cases.
    let p = pseudo_random(3000, 5);
    let pairs = henneberg_edges(&p, 3).unwrap();
    assert_eq!(pairs.len(), 3 * 1000 - 6);
    let f = Formation::from_positions(&p, 3, &pairs, 1.0).unwrap();
    assert!(f.neighbours(999).len() >= 3);
}

#[test]
fn the_rank_tolerance_separates_a_bent_line_from_a_straight_one() {
    // Agents at 0, 1 and 2 m with the last lifted by h: singular-value ratio about 0.27 h / m.
    let tri = [(0, 1), (1, 2), (0, 2)];
    assert!(report(&[0.0, 0.0, 1.0, 0.0, 2.0, 1e-6], 2, &tri).2);
    assert!(!report(&[0.0, 0.0, 1.0, 0.0, 2.0, 1e-9], 2, &tri).2);
    // The same holds for Henneberg's independence test, which uses the same tolerance.
    assert!(henneberg_edges(&[0.0, 0.0, 1.0, 0.0, 2.0, 1e-6], 2).is_ok());
    assert!(henneberg_edges(&[0.0, 0.0, 1.0, 0.0, 2.0, 1e-12], 2).is_err());
}
