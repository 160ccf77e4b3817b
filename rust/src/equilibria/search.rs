//! Searching for every equilibrium of eq (20), and saying how complete the search is.
//!
//! Newton on `F(x) = x - g - (kappa/beta) c(x)` from a few dozen random starts misses roots: the
//! basins of the undesired equilibria are thin in `x` (N n unknowns). Two reformulations make the
//! search complete or nearly so.
//!
//! ## Edge tensions (any dimension)
//!
//! Write each edge's term of eq (10) with its tension `t_e = k delta_e (1 - d_e / r_e)`,
//! `k = kappa / beta`, `r_e = |x_i - x_j|`: then `k c_i = -sum_j t_ij (x_i - x_j)` and eq (20) is
//! linear in `x` for given tensions,
//!
//! `(I + L(t)) x = g`,   `L(t) = sum_e t_e b_e b_e^T`  (a weighted graph Laplacian),
//!
//! so an equilibrium is a root `t` of the `E` equations `t_e = k delta_e (1 - d_e / r_e(t))` with
//! `x(t) = (I + L(t))^-1 g`: `E` unknowns (3 for three agents) whatever `n`, and every start is
//! a guess of the edge lengths (`r_e = rho d_e`), and a regular grid of them covers the whole
//! space of `E <= 3` unknowns. Where `I + L(t)` is invertible the map is one to one, and the
//! equilibrium lies in the affine hull of the goals (`x(t)` is `(I + L)^-1` applied to each
//! coordinate of `g`, and `(I + L) 1 = 1`). `I + L(t)` is invertible at every equilibrium when the
//! goals are affinely independent and `N <= n + 1` (any triangle in the plane): a null vector `v`
//! (orthogonal to `1`) would have to be orthogonal to the centred goals, which span all of `1`'s
//! complement. Otherwise equilibria with a singular `I + L(t)` can exist (collinear goals with
//! a triangle of desired distances settle in a triangle off their line); the position starts
//! look for those.
//!
//! ## One dimension: exact enumeration
//!
//! For `n = 1`, `c` is piecewise linear: with the sign `sigma_e` of `x_i - x_j` fixed,
//! `(x_i - x_j)/|x_i - x_j| (|x_i - x_j| - d_e) = (x_i - x_j) - sigma_e d_e`, and eq (20) becomes
//! the linear system `(I + k B D B^T) x = g + k B D (d o sigma)` (`B` the incidence matrix, `D`
//! the gains `delta`), positive definite. Each of the `2^E` sign patterns gives one candidate,
//! an equilibrium exactly when its edge signs are `sigma`: the enumeration finds all of them, and
//! nothing else.
//!
//! ## How complete
//!
//! For `n = 1` the answer is exact. Otherwise the starts alternate between two halves, and the
//! Chapman estimate `(n_a + 1)(n_b + 1)/(m + 1) - 1` from the equilibria found by each half
//! (`n_a`, `n_b`) and by both (`m`) estimates how many there are; it equals the count found when
//! both halves find the same set.

use nalgebra::{DMatrix, DVector};

use super::{
    describe, length_scale, solve, validate, Equilibrium, Gains, SolverOptions, SplitMix64,
};
use crate::error::{Error, Result};
use crate::formation::Formation;

/// Most edges the exact one-dimensional enumeration takes (`2^E` linear solves).
pub const MAX_EXACT_EDGES: usize = 20;

/// How [`search_equilibria`] searches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchOptions {
    /// Edge lengths per edge on the regular grid of tension starts (used where `E <= 3`): `grid^E`
    /// starts, `r_e = rho d_e` with `rho` log-spaced over [`RHO_RANGE`]. Default 12.
    pub grid: usize,
    /// Random starts per edge of the formation (so larger problems get more), half in edge
    /// lengths (log-uniform over [`RHO_RANGE`]) and half in positions
    /// ([`super::sampled_starts`], each also tried as the edge lengths it has), in addition to
    /// the grid. Default 192.
    pub random_per_edge: usize,
    /// Seed of the random starts.
    pub seed: u64,
    /// Widening of the position samples' box (m), as in [`super::sampled_starts`].
    pub margin: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            grid: 12,
            random_per_edge: 192,
            seed: 0,
            margin: 0.0,
        }
    }
}

/// Most agents [`default_equilibria`] searches completely; beyond, the search would take minutes
/// (its dense Newton steps grow as `(N n)^3`, its starts with the edges) and it falls back to
/// [`DEFAULT_STARTS`] sampled starts.
pub const SEARCH_AGENTS: usize = 8;

/// Sampled starts of [`default_equilibria`] beyond [`SEARCH_AGENTS`] agents.
pub const DEFAULT_STARTS: usize = 64;

/// What `coopdmp.equilibria` does when given no starts: [`search_equilibria`] with the default
/// options for up to [`SEARCH_AGENTS`] agents, Newton from [`DEFAULT_STARTS`] sampled starts
/// ([`super::sampled_starts`] with `seed` and `margin`) beyond.
pub fn default_equilibria(
    formation: &Formation,
    goals: &[f64],
    gains: &Gains,
    options: &SolverOptions,
    seed: u64,
    margin: f64,
) -> Result<Vec<Equilibrium>> {
    if formation.n_agents() <= SEARCH_AGENTS {
        let search = SearchOptions {
            seed,
            margin,
            ..SearchOptions::default()
        };
        return Ok(search_equilibria(formation, goals, gains, options, &search)?.equilibria);
    }
    validate(formation, goals, gains, options)?;
    let starts = super::sampled_starts(goals, formation.n_dims(), DEFAULT_STARTS, margin, seed)?;
    super::find_equilibria(formation, goals, &starts, gains, options)
}

/// Range of the edge-length guesses `r_e / d_e` of the tension starts.
pub const RHO_RANGE: (f64, f64) = (0.02, 20.0);

/// How the equilibria were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchMethod {
    /// `n = 1`: the `2^E` sign patterns, exact.
    Enumeration,
    /// Newton in the edge tensions (and in positions) from a grid and random starts.
    Tensions,
}

/// What [`search_equilibria`] found, and how complete it is.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchReport {
    /// The distinct equilibria, desired first, then by increasing potential.
    pub equilibria: Vec<Equilibrium>,
    /// The method used.
    pub method: SearchMethod,
    /// Whether the list is complete by construction (the one-dimensional enumeration).
    pub exact: bool,
    /// Starts tried (sign patterns for the enumeration).
    pub starts: usize,
    /// Equilibria found by each half of the starts and by both (all equal to the count for the
    /// enumeration).
    pub found_by_halves: (usize, usize, usize),
    /// Estimated number of equilibria (Chapman); the count found for the enumeration.
    pub estimated_total: f64,
}

/// Every equilibrium of eq (20) for `formation` and `goals` (flat `N n`, m): exactly for one
/// dimension, from edge-tension and position starts otherwise (see the module docs).
///
/// # Errors
/// As [`super::find_equilibria`]; `search.grid` of 0 or above 64 and more random starts than
/// [`super::MAX_STARTS`] are refused.
pub fn search_equilibria(
    formation: &Formation,
    goals: &[f64],
    gains: &Gains,
    options: &SolverOptions,
    search: &SearchOptions,
) -> Result<SearchReport> {
    validate(formation, goals, gains, options)?;
    crate::check::non_negative("margin", search.margin)?;
    if search.grid == 0 || search.grid > 64 {
        return Err(Error::invalid(
            "grid",
            "1 to 64 edge lengths per edge",
            search.grid,
        ));
    }
    let e = formation.edges().len();
    if search.random_per_edge.saturating_mul(e) > super::MAX_STARTS {
        return Err(Error::invalid(
            "random_per_edge",
            format!(
                "at most {} random starts in all (MAX_STARTS), {e} edges",
                super::MAX_STARTS
            ),
            search.random_per_edge,
        ));
    }
    let scale = length_scale(formation, goals);
    let mut found = Found::default();
    let enumerated = if formation.n_dims() == 1 && e <= MAX_EXACT_EDGES {
        enumerate(formation, goals, gains, options, scale, &mut found)?
    } else {
        None
    };
    let (method, starts) = match enumerated {
        Some(patterns) => (SearchMethod::Enumeration, patterns),
        // Not one-dimensional, too many edges, or I + k B D B^T too ill-conditioned to factor
        // (k beyond about 1e15).
        None => (
            SearchMethod::Tensions,
            by_tensions(formation, goals, gains, options, search, scale, &mut found)?,
        ),
    };
    let exact = method == SearchMethod::Enumeration;
    let Found { mut all, a, b } = found;
    let both = a.iter().filter(|i| b.contains(i)).count();
    let halves = if exact {
        (all.len(), all.len(), all.len())
    } else {
        (a.len(), b.len(), both)
    };
    let estimated_total = if exact {
        all.len() as f64
    } else {
        ((halves.0 + 1) * (halves.1 + 1)) as f64 / (halves.2 + 1) as f64 - 1.0
    };
    let ratio = gains.kappa / gains.beta;
    let potential = |x: &[f64]| potential(formation, goals, x, ratio);
    all.sort_by(|p, q| {
        q.is_desired
            .cmp(&p.is_desired)
            .then(potential(&p.position).total_cmp(&potential(&q.position)))
    });
    Ok(SearchReport {
        equilibria: all,
        method,
        exact,
        starts,
        found_by_halves: halves,
        estimated_total,
    })
}

/// `Phi(x) = |x - g|^2 / 2 + k P(x)`: eq (20) is `grad Phi = 0`, so the equilibria are its
/// critical points; used to order them.
fn potential(formation: &Formation, goals: &[f64], x: &[f64], ratio: f64) -> f64 {
    let to_goal: f64 = x
        .iter()
        .zip(goals)
        .map(|(a, b)| 0.5 * (a - b) * (a - b))
        .sum();
    to_goal + ratio * formation.potential(x).unwrap_or(f64::INFINITY)
}

/// The distinct equilibria so far, and which half of the starts found each.
#[derive(Default)]
struct Found {
    all: Vec<Equilibrium>,
    a: Vec<usize>,
    b: Vec<usize>,
}

impl Found {
    /// Polishes `x` by Newton in positions and records it (as found by half `half`) if new;
    /// `converged`: `x` is already a root (of the tension equations), so a known equilibrium
    /// within the dedupe tolerance is recognised without polishing.
    #[allow(clippy::too_many_arguments)]
    fn offer(
        &mut self,
        formation: &Formation,
        goals: &[f64],
        x: &[f64],
        converged: bool,
        gains: &Gains,
        options: &SolverOptions,
        scale: f64,
        half: usize,
    ) -> Result<()> {
        let tol = options.dedupe_tol * scale;
        let near = |x: &[f64]| self.all.iter().position(|e| same(&e.position, x, tol));
        // A start that is (a root in tensions at) a known equilibrium needs no polishing.
        let known = if converged { near(x) } else { None };
        if let Some(index) = known {
            self.mark(index, half);
            return Ok(());
        }
        let Some((x, residual, iterations)) = solve(formation, goals, x, gains, options, scale)?
        else {
            return Ok(());
        };
        let index = match near(&x) {
            Some(i) => i,
            None => {
                self.all.push(describe(
                    formation, goals, x, residual, iterations, gains, options, scale,
                )?);
                self.all.len() - 1
            }
        };
        self.mark(index, half);
        Ok(())
    }

    fn mark(&mut self, index: usize, half: usize) {
        let list = if half == 0 { &mut self.a } else { &mut self.b };
        if !list.contains(&index) {
            list.push(index);
        }
    }
}

/// Two states within `tol` (m) in every entry: the one dedupe test of the searches.
pub(super) fn same(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(p, q)| (p - q).abs() <= tol)
}

/// Incidence matrix `B` (`N x E`): column `e` of edge `(i, j)` is `e_i - e_j`.
fn incidence(formation: &Formation) -> DMatrix<f64> {
    let mut b = DMatrix::zeros(formation.n_agents(), formation.edges().len());
    for (k, edge) in formation.edges().iter().enumerate() {
        b[(edge.i, k)] = 1.0;
        b[(edge.j, k)] = -1.0;
    }
    b
}

/// The one-dimensional enumeration of the module docs; returns the number of patterns, or
/// `None` (nothing offered) where the system does not factor in floating point.
fn enumerate(
    formation: &Formation,
    goals: &[f64],
    gains: &Gains,
    options: &SolverOptions,
    scale: f64,
    found: &mut Found,
) -> Result<Option<usize>> {
    let k = gains.kappa / gains.beta;
    let b = incidence(formation);
    let edges = formation.edges();
    let bd = DMatrix::from_fn(b.nrows(), b.ncols(), |i, e| b[(i, e)] * edges[e].gain);
    let a = DMatrix::identity(b.nrows(), b.nrows()) + &bd * b.transpose() * k;
    let Some(chol) = a.cholesky() else {
        return Ok(None);
    };
    let g = DVector::from_column_slice(goals);
    let patterns = 1usize << edges.len();
    for pattern in 0..patterns {
        let sign = |e: usize| if pattern >> e & 1 == 1 { 1.0 } else { -1.0 };
        let shift = DVector::from_fn(edges.len(), |e, _| sign(e) * edges[e].distance);
        let x = chol.solve(&(&g + &bd * shift * k));
        let consistent = edges.iter().enumerate().all(|(e, edge)| {
            sign(e) * (x[edge.i] - x[edge.j]) > options.coincide_tol * edge.distance
        });
        if consistent {
            found.offer(
                formation,
                goals,
                x.as_slice(),
                true,
                gains,
                options,
                scale,
                0,
            )?;
        }
    }
    Ok(Some(patterns))
}

/// The tension formulation: `(t, x(t))` and the residual `F(t)` with its Jacobian.
struct Tensions<'a> {
    formation: &'a Formation,
    /// Goals as an `N x n` matrix.
    g: DMatrix<f64>,
    b: DMatrix<f64>,
    k: f64,
}

impl Tensions<'_> {
    /// `x(t)` (`N x n`) and `M = (I + L(t))^-1`, or `None` where `I + L(t)` is singular.
    fn positions(&self, t: &[f64]) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let n = self.b.nrows();
        let mut a = DMatrix::identity(n, n);
        for (e, edge) in self.formation.edges().iter().enumerate() {
            let (i, j) = (edge.i, edge.j);
            a[(i, i)] += t[e];
            a[(j, j)] += t[e];
            a[(i, j)] -= t[e];
            a[(j, i)] -= t[e];
        }
        let m = a.try_inverse()?;
        let x = &m * &self.g;
        (m.iter().all(|v| v.is_finite()) && x.iter().all(|v| v.is_finite())).then_some((x, m))
    }

    /// `F(t)` and `dF/dt` (module docs), or `None` at a singular `I + L` or a zero edge.
    fn residual(&self, t: &[f64]) -> Option<(DVector<f64>, DMatrix<f64>, DMatrix<f64>)> {
        let (x, m) = self.positions(t)?;
        let edges = self.formation.edges();
        let ne = edges.len();
        let y: Vec<_> = edges
            .iter()
            .map(|e| (x.row(e.i) - x.row(e.j)).transpose())
            .collect();
        let r: Vec<f64> = y.iter().map(|v| v.norm()).collect();
        if r.iter().any(|&v| v.is_nan() || v <= 0.0) {
            return None;
        }
        let f = DVector::from_fn(ne, |e, _| {
            t[e] - self.k * edges[e].gain * (1.0 - edges[e].distance / r[e])
        });
        let mut jac = DMatrix::identity(ne, ne);
        for fe in 0..ne {
            let (fi, fj) = (edges[fe].i, edges[fe].j);
            let w = self.k * edges[fe].gain * edges[fe].distance / (r[fe] * r[fe] * r[fe]);
            for e in 0..ne {
                let (i, j) = (edges[e].i, edges[e].j);
                // b_f^T M b_e
                let bmb = m[(fi, i)] - m[(fi, j)] - m[(fj, i)] + m[(fj, j)];
                jac[(fe, e)] += w * bmb * y[fe].dot(&y[e]);
            }
        }
        Some((f, jac, x))
    }

    /// Damped Newton in `t` from `t0`; the positions at the root, or `None`.
    fn solve(&self, t0: &[f64], max_iter: usize) -> Option<DMatrix<f64>> {
        let scale = self
            .formation
            .edges()
            .iter()
            .map(|e| self.k * e.gain)
            .fold(1.0, f64::max);
        let mut t = DVector::from_column_slice(t0);
        let (mut f, mut jac, mut x) = self.residual(t.as_slice())?;
        for _ in 0..max_iter {
            let norm = f.norm();
            if f.amax() <= 1e-12 * scale {
                return Some(x);
            }
            let step = jac.clone().lu().solve(&(-&f))?;
            let mut h = 1.0;
            loop {
                let trial = &t + &step * h;
                if let Some((ft, jt, xt)) = self.residual(trial.as_slice()) {
                    if ft.norm() <= (1.0 - 1e-4 * h) * norm {
                        t = trial;
                        (f, jac, x) = (ft, jt, xt);
                        break;
                    }
                }
                h *= 0.5;
                if h < 1e-10 {
                    // Stalled away from a root: Newton in positions decides.
                    return (f.amax() <= 1e-6 * scale).then_some(x);
                }
            }
        }
        (f.amax() <= 1e-9 * scale).then_some(x)
    }
}

/// Grid and random starts in edge lengths, random starts in positions; returns the count.
#[allow(clippy::too_many_arguments)]
fn by_tensions(
    formation: &Formation,
    goals: &[f64],
    gains: &Gains,
    options: &SolverOptions,
    search: &SearchOptions,
    scale: f64,
    found: &mut Found,
) -> Result<usize> {
    let (na, n) = (formation.n_agents(), formation.n_dims());
    let edges = formation.edges();
    let ne = edges.len();
    let tensions = Tensions {
        formation,
        g: DMatrix::from_row_slice(na, n, goals),
        b: incidence(formation),
        k: gains.kappa / gains.beta,
    };
    let tension_of = |e: usize, rho: f64| tensions.k * edges[e].gain * (1.0 - 1.0 / rho);
    let (lo, hi) = (RHO_RANGE.0.ln(), RHO_RANGE.1.ln());
    let mut starts = 0;
    let try_tensions = |t: &[f64], half: usize, found: &mut Found| -> Result<()> {
        if let Some(x) = tensions.solve(t, options.max_iter) {
            // Row-major N x n is the flat agent-major state.
            let flat: Vec<f64> = (0..na)
                .flat_map(|i| (0..n).map(move |d| (i, d)))
                .map(|(i, d)| x[(i, d)])
                .collect();
            found.offer(formation, goals, &flat, true, gains, options, scale, half)?;
        }
        Ok(())
    };
    if ne <= 3 {
        let count = search.grid.pow(ne as u32);
        let rho = |k: usize| {
            let u = if search.grid == 1 {
                0.5
            } else {
                k as f64 / (search.grid - 1) as f64
            };
            (lo + (hi - lo) * u).exp()
        };
        let mut t = vec![0.0; ne];
        for index in 0..count {
            let mut rest = index;
            for (e, te) in t.iter_mut().enumerate() {
                *te = tension_of(e, rho(rest % search.grid));
                rest /= search.grid;
            }
            try_tensions(&t, index % 2, found)?;
        }
        starts += count;
    }
    let mut rng = SplitMix64(search.seed ^ 0x7E45_1045);
    let random = search.random_per_edge * ne;
    let half_random = random / 2;
    let mut t = vec![0.0; ne];
    for index in 0..half_random {
        for (e, te) in t.iter_mut().enumerate() {
            *te = tension_of(e, (lo + (hi - lo) * rng.next_unit()).exp());
        }
        try_tensions(&t, index % 2, found)?;
    }
    let positions = random - half_random;
    if positions > 0 {
        let samples = super::sampled_starts(goals, n, positions, search.margin, search.seed)?;
        for (index, x) in samples.chunks_exact(na * n).enumerate() {
            found.offer(formation, goals, x, false, gains, options, scale, index % 2)?;
            // The same start read as edge lengths: a consistent guess for the tensions.
            for (e, edge) in edges.iter().enumerate() {
                let r = crate::formation::distance_between(x, n, edge.i, edge.j);
                t[e] = tension_of(e, (r / edge.distance).clamp(RHO_RANGE.0, RHO_RANGE.1));
            }
            try_tensions(&t, index % 2, found)?;
        }
    }
    let images = mirror_images(formation, goals, gains, options, scale, found)?;
    Ok(starts + random + positions + images)
}

/// Where the goals' affine hull has fewer than `n` dimensions, the problem is symmetric under the
/// reflection through it, so the mirror image of every equilibrium off the hull is one too: tried
/// as a start (found by the half that found the original). Returns the number tried.
fn mirror_images(
    formation: &Formation,
    goals: &[f64],
    gains: &Gains,
    options: &SolverOptions,
    scale: f64,
    found: &mut Found,
) -> Result<usize> {
    let (na, n) = (formation.n_agents(), formation.n_dims());
    let c = DVector::from_fn(n, |d, _| {
        (0..na).map(|i| goals[i * n + d]).sum::<f64>() / na as f64
    });
    let centred = DMatrix::from_fn(n, na, |d, i| goals[i * n + d] - c[d]);
    let svd = centred.svd(true, false);
    let Some(u) = svd.u else {
        return Ok(0);
    };
    let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let mut hull = DMatrix::zeros(n, n);
    let mut rank = 0;
    for (k, &sv) in svd.singular_values.iter().enumerate() {
        if sv > 1e-9 * largest.max(scale) {
            hull += u.column(k) * u.column(k).transpose();
            rank += 1;
        }
    }
    if rank == n {
        return Ok(0);
    }
    // Reflection through the hull: p -> c + (2 P - I)(p - c).
    let reflect = &hull * 2.0 - DMatrix::identity(n, n);
    let mut tried = 0;
    let mut k = 0;
    while k < found.all.len() {
        let x = &found.all[k].position;
        let mut image = vec![0.0; na * n];
        let mut moved = false;
        for i in 0..na {
            let p = DVector::from_column_slice(&x[i * n..(i + 1) * n]) - &c;
            let q = &reflect * &p + &c;
            moved |= (&q - (&p + &c)).amax() > options.dedupe_tol * scale;
            image[i * n..(i + 1) * n].copy_from_slice(q.as_slice());
        }
        if moved {
            let half = usize::from(!found.a.contains(&k));
            found.offer(formation, goals, &image, false, gains, options, scale, half)?;
            tried += 1;
        }
        k += 1;
    }
    Ok(tried)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tension Jacobian against central differences of the residual.
    #[test]
    fn the_tension_jacobian_matches_finite_differences() {
        let goals = [0.0, 0.0, 1.0, 0.2, 0.3, 0.9];
        let f = Formation::from_positions(
            &[0.0, 0.0, 0.8, 0.0, 0.4, 0.7],
            2,
            &[(0, 1), (1, 2), (0, 2)],
            1.0,
        )
        .unwrap();
        let tensions = Tensions {
            formation: &f,
            g: DMatrix::from_row_slice(3, 2, &goals),
            b: incidence(&f),
            k: 2.0,
        };
        let t = [0.3, -0.4, 0.7];
        let (_, jac, _) = tensions.residual(&t).unwrap();
        let h = 1e-6;
        for e in 0..3 {
            let (mut p, mut m) = (t, t);
            p[e] += h;
            m[e] -= h;
            let (fp, _, _) = tensions.residual(&p).unwrap();
            let (fm, _, _) = tensions.residual(&m).unwrap();
            for r in 0..3 {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!(
                    (fd - jac[(r, e)]).abs() < 1e-6,
                    "J[{r},{e}] {} vs {fd}",
                    jac[(r, e)]
                );
            }
        }
    }
}
