//! The complete equilibrium search (rust/src/equilibria/search.rs) against counts established
//! independently: the two-agent closed form (two equilibria exactly when `|g_1 - g_2| < 2 k d`,
//! `k = kappa / beta`) and the one-dimensional enumeration against brute force. The searches of
//! the plane and of space (collinear goals against the enumeration on their line, generic
//! triangles against thousands of position starts, goals in a plane) run in
//! tests/test_equilibria_search.py on the release build: in a debug build they take minutes.

use coopdmp::equilibria::{
    find_equilibria, sampled_starts, search_equilibria, Equilibrium, Gains, SearchMethod,
    SearchOptions, SolverOptions,
};
use coopdmp::formation::Formation;

fn gains(kappa: f64) -> Gains {
    Gains {
        alpha: 5.0,
        beta: 1.0,
        kappa,
        tau: 1.0,
    }
}

fn pseudo_random(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed ^ 0x2545_F491_4F6C_DD1D;
    (0..len)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

fn search(f: &Formation, goals: &[f64], g: &Gains) -> Vec<Equilibrium> {
    let report = search_equilibria(
        f,
        goals,
        g,
        &SolverOptions::default(),
        &SearchOptions::default(),
    )
    .unwrap();
    if report.method == SearchMethod::Enumeration {
        assert!(report.exact);
    }
    report.equilibria
}

/// Every equilibrium of `a` is in `b` (to 1e-6 m).
fn contained(a: &[Equilibrium], b: &[Equilibrium]) -> bool {
    a.iter().all(|p| {
        b.iter().any(|q| {
            p.position
                .iter()
                .zip(&q.position)
                .all(|(x, y)| (x - y).abs() < 1e-6)
        })
    })
}

#[test]
fn two_agents_have_two_equilibria_exactly_when_the_goals_are_closer_than_2_k_d() {
    for dims in 1..=3 {
        for (kappa, d) in [(1.0, 1.0), (0.4, 1.0), (2.0, 0.3), (0.2, 2.0)] {
            let mut goals = vec![0.0; 2 * dims];
            goals[dims] = 1.0; // |g_1 - g_2| = 1 along the first axis
            let f = Formation::from_edges(2, dims, &[(0, 1, d, 1.0)]).unwrap();
            let found = search(&f, &goals, &gains(kappa));
            let two_k_d = 2.0 * kappa * d;
            assert_eq!(
                found.len(),
                if 1.0 < two_k_d { 2 } else { 1 },
                "n {dims}, k {kappa}, d {d}"
            );
            // Closed form: x_2 - x_1 = rho e_1, rho = (1 +- 2 k d) / (1 + 2 k).
            for e in &found {
                let rho = e.position[dims] - e.position[0];
                let want = if rho > 0.0 {
                    1.0 + two_k_d
                } else {
                    1.0 - two_k_d
                } / (1.0 + 2.0 * kappa);
                assert!((rho - want).abs() < 1e-9, "rho {rho} vs {want}");
            }
        }
    }
}

#[test]
fn the_enumeration_on_a_line_finds_what_brute_force_finds_and_no_more() {
    for seed in 0..12 {
        let n = 2 + (seed as usize % 4);
        let goals: Vec<f64> = pseudo_random(n, seed).iter().map(|v| 2.0 * v).collect();
        let pairs: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .collect();
        let d: Vec<f64> = pseudo_random(pairs.len(), 100 + seed);
        let edges: Vec<_> = pairs
            .iter()
            .zip(&d)
            .map(|(&(i, j), &dk)| (i, j, 0.2 + dk, 1.0))
            .collect();
        let f = Formation::from_edges(n, 1, &edges).unwrap();
        let g = gains(1.0);
        let exact = search(&f, &goals, &g);
        let starts = sampled_starts(&goals, 1, 1000, 1.0, seed).unwrap();
        let brute = find_equilibria(&f, &goals, &starts, &g, &SolverOptions::default()).unwrap();
        assert!(
            contained(&brute, &exact),
            "seed {seed}: brute force found one the enumeration missed"
        );
        assert!(
            contained(&exact, &brute),
            "seed {seed}: the enumeration found {} vs {}",
            exact.len(),
            brute.len()
        );
        for e in &exact {
            assert!(e.residual <= 1e-10);
        }
    }
}
