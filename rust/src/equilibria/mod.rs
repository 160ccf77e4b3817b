//! The equilibria of the cooperative DMPs (eq 20) and their stability.
//!
//! Once the phase has decayed (`s* = 0`, so `f = 0`), eqs (15)-(16) rest where
//! `z* = -kappa c(x*)` (eq 19) and (eq 18 with it)
//!
//! `x* = g + (kappa / beta) c(x*)`   (eq 20).
//!
//! Besides the desired equilibrium `x* = g` (for formation-consistent goals `c(g) = 0`) there are
//! undesired ones where goal attraction and cooperation cancel (paper Fig. 2). This module finds
//! them by Newton's method on `F(x) = x - g - (kappa/beta) c(x)` with the analytic Jacobian
//! `I - (kappa/beta) dc/dx`, from given or from seeded, sampled starts, and classifies each by the
//! eigenvalues of the linearised full system in `(z, x)`:
//!
//! `tau z' = alpha (beta (g - x) - z)`, `tau x' = z + kappa c(x)`.
//!
//! The phase `s` is left out: at `s = 0` its row of the Jacobian is `-gamma/tau` alone (eq 17 is
//! proportional to `s`), so it adds the eigenvalue `-gamma/tau < 0` and changes nothing else.
//! Rigid motions of the whole formation do not show up as zero eigenvalues here, unlike in pure
//! formation control: the goals pin position and orientation.
//!
//! [`search_equilibria`] (`search.rs`) looks for every equilibrium: exactly in one dimension (an
//! enumeration of the piecewise-linear pieces), from a grid of edge-tension starts otherwise, and
//! says how complete the search is.
//!
//! [`find_orientation_equilibria`] (`orientation.rs`) does the same for the orientation part of a
//! [`crate::pose_team::PoseTeam`] (the rotational eq 20).
//!
//! Gains are scalars shared by all agents and DoFs (the paper's Table I uses equal values); the
//! per-agent `alpha_i,k` etc. of eqs (15)-(17) are not supported here. Matrices are dense
//! (`N n x N n` and `2 N n x 2 N n`): this is an analysis tool for teams of tens of agents.

mod orientation;
mod search;

pub use orientation::{
    find_orientation_equilibria, orientation_starts, OrientationEquilibrium, ORIENTATION_STARTS,
};
pub use search::{
    default_equilibria, search_equilibria, SearchMethod, SearchOptions, SearchReport,
    DEFAULT_STARTS, MAX_EXACT_EDGES, RHO_RANGE, SEARCH_AGENTS,
};

use nalgebra::{Complex, DMatrix, DVector, Schur};

use crate::error::{check, Error, Result};
use crate::formation::{distance_between, Formation, MAX_DENSE_ENTRIES};

/// The gains of eqs (15)-(16) that shape the equilibria and their stability, one value for all
/// agents and DoFs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Damping `alpha` of the transformation system (eq 15), dimensionless, > 0; Table I: 5.
    pub alpha: f64,
    /// Stiffness `beta` towards the goal (eq 15), dimensionless, > 0; Table I: 0.01, the paper's
    /// equilibrium analysis: 1.
    pub beta: f64,
    /// Cooperation weight `kappa` in the velocity (eq 16), dimensionless, > 0; Table I: 10.
    pub kappa: f64,
    /// Time constant `tau` (eqs 15-16), in s, > 0; it scales the eigenvalues, not their signs.
    /// Typical 0.05 s (Table I's "20 1/s" read as a rate, see the crate docs) to 1 s.
    pub tau: f64,
}

impl Default for Gains {
    /// The paper's equilibrium analysis (`beta = kappa = 1`) with `alpha = 5`, `tau = 1 s`.
    fn default() -> Self {
        Gains {
            alpha: 5.0,
            beta: 1.0,
            kappa: 1.0,
            tau: 1.0,
        }
    }
}

impl Gains {
    fn validate(&self) -> Result<()> {
        for (name, g) in [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("kappa", self.kappa),
        ] {
            check::in_range(name, g, check::GAIN_RANGE, "")?;
        }
        check::time_constant("tau", self.tau)?;
        Ok(())
    }
}

/// Tolerances and limits of the solver. Relative tolerances are scaled by the problem's length
/// scale `L = max(max |g|, max d_ij)` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Newton stops when `max |F(x)| <= tol * L`; default 1e-11.
    pub tol: f64,
    /// Newton iterations per start; default 100.
    pub max_iter: usize,
    /// Two solutions are the same when `max |x_a - x_b| <= dedupe_tol * L`; default 1e-6.
    pub dedupe_tol: f64,
    /// An equilibrium is the desired one when every edge length is within `desired_tol * d_ij`
    /// of `d_ij`; default 1e-6.
    pub desired_tol: f64,
    /// An eigenvalue counts as marginal when `|Re| <= marginal_tol * max |lambda|`; default 1e-9.
    pub marginal_tol: f64,
    /// A Newton limit with two agents of an edge closer than `coincide_tol * d_ij` is dropped;
    /// default 1e-6. Near coincidence the pair's term has magnitude `delta (d - r)` in a direction
    /// that flips through `r = 0`: `F` has no root there, only a limit that Newton creeps towards
    /// (with Jacobian entries growing like `d / r`), which is no equilibrium of the DMPs.
    pub coincide_tol: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            tol: 1e-11,
            max_iter: 100,
            dedupe_tol: 1e-6,
            desired_tol: 1e-6,
            marginal_tol: 1e-9,
            coincide_tol: 1e-6,
        }
    }
}

impl SolverOptions {
    fn validate(&self) -> Result<()> {
        check::positive("tol", self.tol)?;
        check::positive("dedupe_tol", self.dedupe_tol)?;
        check::positive("desired_tol", self.desired_tol)?;
        check::positive("marginal_tol", self.marginal_tol)?;
        check::positive("coincide_tol", self.coincide_tol)?;
        if self.max_iter == 0 {
            return Err(Error::invalid("max_iter", "at least 1", 0));
        }
        if self.max_iter > MAX_ITER {
            return Err(Error::invalid(
                "max_iter",
                format!("at most {MAX_ITER} (MAX_ITER)"),
                self.max_iter,
            ));
        }
        Ok(())
    }
}

/// The most Newton iterations per start (Newton converges in tens where it converges at all):
/// a bound so that a mistyped count is an error, not a hang.
pub const MAX_ITER: usize = 10_000;

/// The most starts one search may run, for the same reason.
pub const MAX_STARTS: usize = 100_000;

/// Local stability of an equilibrium from the eigenvalues `lambda` of the linearised `(z, x)`
/// system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stability {
    /// All `Re lambda < 0`: attracting.
    Stable,
    /// No `Re lambda > 0` but some `Re lambda ≈ 0`: linearisation inconclusive.
    Marginal,
    /// Some `Re lambda > 0`, some `< 0`: repelling along a few directions (e.g. sideways in 2-D).
    Saddle,
    /// All `Re lambda > 0`, or none negative with some positive.
    Unstable,
}

/// One equilibrium of eq (20).
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// `x*`, flat `N * n` in m.
    pub position: Vec<f64>,
    /// `max |F(x*)|`, in m.
    pub residual: f64,
    /// Newton iterations it took from its first start.
    pub iterations: usize,
    /// All edge distances held (relative `desired_tol`): the desired formation. For
    /// formation-consistent goals this is `x* = g`.
    pub is_desired: bool,
    /// `x* = g` to `desired_tol * L`.
    pub at_goal: bool,
    /// Largest relative edge-length error, see [`Formation::formation_error`].
    pub formation_error: f64,
    /// Eigenvalues (1/s) of the linearised `(z, x)` system, sorted by real then imaginary part.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Classification of `eigenvalues`.
    pub stability: Stability,
}

/// The Jacobian (`2 N n x 2 N n`, in 1/s) of the `(z, x)` system at `x`, state ordered
/// `[z (N n); x (N n)]`: `[[-alpha/tau I, -alpha beta/tau I], [I/tau, kappa/tau dc/dx]]`.
pub fn system_jacobian(formation: &Formation, x: &[f64], gains: &Gains) -> Result<DMatrix<f64>> {
    gains.validate()?;
    let m = formation.state_len();
    let side = m.saturating_mul(2);
    if side.checked_mul(side).is_none_or(|e| e > MAX_DENSE_ENTRIES) {
        return Err(Error::invalid(
            "x",
            format!("a state small enough for a dense system Jacobian (at most {MAX_DENSE_ENTRIES} entries)"),
            format!("N * n = {m}"),
        ));
    }
    let jc = formation.coupling_jacobian(x)?;
    let mut a = DMatrix::zeros(2 * m, 2 * m);
    for k in 0..m {
        a[(k, k)] = -gains.alpha / gains.tau;
        a[(k, m + k)] = -gains.alpha * gains.beta / gains.tau;
        a[(m + k, k)] = 1.0 / gains.tau;
    }
    a.view_mut((m, m), (m, m))
        .copy_from(&(jc * (gains.kappa / gains.tau)));
    Ok(a)
}

/// Classifies eigenvalues: `marginal_tol` is relative to the largest modulus.
pub fn classify(eigenvalues: &[Complex<f64>], marginal_tol: f64) -> Stability {
    let scale = eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let tol = marginal_tol * scale;
    let positive = eigenvalues.iter().filter(|l| l.re > tol).count();
    let negative = eigenvalues.iter().filter(|l| l.re < -tol).count();
    match (positive, negative) {
        (0, n) if n == eigenvalues.len() => Stability::Stable,
        (0, _) => Stability::Marginal,
        (_, 0) => Stability::Unstable,
        _ => Stability::Saddle,
    }
}

/// Runs Newton from one start (flat `N * n`, m) and returns the equilibrium reached, or `None`
/// when Newton does not converge in `max_iter` steps, stalls, or ends with coinciding agents
/// (see [`SolverOptions::coincide_tol`]).
pub fn equilibrium_from(
    formation: &Formation,
    goals: &[f64],
    start: &[f64],
    gains: &Gains,
    options: &SolverOptions,
) -> Result<Option<Equilibrium>> {
    validate(formation, goals, gains, options)?;
    formation.check_positions("start", start)?;
    let scale = length_scale(formation, goals);
    match solve(formation, goals, start, gains, options, scale)? {
        Some((x, residual, iterations)) => Ok(Some(describe(
            formation, goals, x, residual, iterations, gains, options, scale,
        )?)),
        None => Ok(None),
    }
}

/// Finds the distinct equilibria reached from `starts` (flat, `k * N * n` values: `k` starts one
/// after another), in the order first found. Starts from which Newton fails (as in
/// [`equilibrium_from`]) are skipped.
pub fn find_equilibria(
    formation: &Formation,
    goals: &[f64],
    starts: &[f64],
    gains: &Gains,
    options: &SolverOptions,
) -> Result<Vec<Equilibrium>> {
    validate(formation, goals, gains, options)?;
    let m = formation.state_len();
    if starts.is_empty() || starts.len() % m != 0 {
        return Err(Error::invalid(
            "starts",
            format!("a positive multiple of N * n = {m} values"),
            format!("length {}", starts.len()),
        ));
    }
    check::all_bounded("starts", starts)?;
    if starts.len() / m > MAX_STARTS {
        return Err(Error::invalid(
            "starts",
            format!("at most {MAX_STARTS} starts (MAX_STARTS)"),
            starts.len() / m,
        ));
    }
    let scale = length_scale(formation, goals);
    let mut found: Vec<Equilibrium> = Vec::new();
    for (k, start) in starts.chunks_exact(m).enumerate() {
        crate::cancel::check(k)?;
        let Some((x, residual, iterations)) =
            solve(formation, goals, start, gains, options, scale)?
        else {
            continue;
        };
        let tol = options.dedupe_tol * scale;
        if !found.iter().any(|e| search::same(&e.position, &x, tol)) {
            found.push(describe(
                formation, goals, x, residual, iterations, gains, options, scale,
            )?);
        }
    }
    Ok(found)
}

/// `count` deterministic starts (flat, `count * N * n` values, m): the goals themselves first,
/// then points drawn uniformly, with a splitmix64 generator seeded by `seed`, from the goals'
/// bounding box widened on every side by half its largest extent (at least `margin`, m).
pub fn sampled_starts(
    goals: &[f64],
    n_dims: usize,
    count: usize,
    margin: f64,
    seed: u64,
) -> Result<Vec<f64>> {
    check::non_negative("margin", margin)?;
    if margin > crate::integrate::MAX_STATE {
        return Err(Error::invalid(
            "margin",
            "a value <= 1e12 m (MAX_STATE)",
            margin,
        ));
    }
    if count > MAX_STARTS {
        return Err(Error::invalid(
            "count",
            format!("at most {MAX_STARTS} starts (MAX_STARTS)"),
            count,
        ));
    }
    check::all_bounded("goals", goals)?;
    if n_dims == 0 || goals.is_empty() || goals.len() % n_dims != 0 {
        return Err(Error::invalid(
            "goals",
            format!("a positive multiple of n_dims = {n_dims} values"),
            format!("length {}", goals.len()),
        ));
    }
    let mut lo = vec![f64::INFINITY; n_dims];
    let mut hi = vec![f64::NEG_INFINITY; n_dims];
    for p in goals.chunks_exact(n_dims) {
        for k in 0..n_dims {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let extent = lo.iter().zip(&hi).map(|(a, b)| b - a).fold(0.0, f64::max);
    let widen = (0.5 * extent).max(margin);
    let total = count
        .checked_mul(goals.len())
        .filter(|&t| t <= MAX_DENSE_ENTRIES);
    let Some(total) = total else {
        return Err(Error::invalid(
            "count",
            format!("at most {MAX_DENSE_ENTRIES} values in all"),
            format!("{count} starts of {} values", goals.len()),
        ));
    };
    let mut rng = SplitMix64(seed);
    let mut out = Vec::with_capacity(total);
    if count > 0 {
        out.extend_from_slice(goals);
    }
    for _ in 1..count {
        for _ in 0..goals.len() / n_dims {
            for k in 0..n_dims {
                let (a, b) = (lo[k] - widen, hi[k] + widen);
                out.push(a + (b - a) * rng.next_unit());
            }
        }
    }
    Ok(out)
}

/// splitmix64 (Steele, Lea, Flood 2014): a tiny, fully specified generator, so starts are the
/// same bits on every platform and release.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) from the top 53 bits.
    fn next_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn validate(
    formation: &Formation,
    goals: &[f64],
    gains: &Gains,
    options: &SolverOptions,
) -> Result<()> {
    formation.check_positions("goals", goals)?;
    gains.validate()?;
    options.validate()
}

fn length_scale(formation: &Formation, goals: &[f64]) -> f64 {
    let g = goals.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let d = formation
        .edges()
        .iter()
        .map(|e| e.distance)
        .fold(0.0, f64::max);
    g.max(d).max(f64::MIN_POSITIVE)
}

/// `F(x) = x - g - (kappa/beta) c(x)` into `out`.
fn residual_into(
    formation: &Formation,
    goals: &[f64],
    x: &[f64],
    ratio: f64,
    out: &mut [f64],
) -> Result<()> {
    formation.coupling_into(x, out)?;
    for ((f, xi), gi) in out.iter_mut().zip(x).zip(goals) {
        *f = xi - gi - ratio * *f;
    }
    Ok(())
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().map(|a| a.abs()).fold(0.0, f64::max)
}

/// [`newton`], less the limits with coinciding agents.
fn solve(
    formation: &Formation,
    goals: &[f64],
    start: &[f64],
    gains: &Gains,
    options: &SolverOptions,
    scale: f64,
) -> Result<Option<(Vec<f64>, f64, usize)>> {
    let solution = newton(formation, goals, start, gains, options, scale)?;
    let n = formation.n_dims();
    Ok(solution.filter(|(x, _, _)| {
        formation
            .edges()
            .iter()
            .all(|e| distance_between(x, n, e.i, e.j) > options.coincide_tol * e.distance)
    }))
}

/// Damped Newton: full steps where they reduce `|F|`, halved (backtracking) where not, and a
/// Levenberg-Marquardt step where `dF/dx` is singular. Returns `(x, max |F|, iterations)`.
fn newton(
    formation: &Formation,
    goals: &[f64],
    start: &[f64],
    gains: &Gains,
    options: &SolverOptions,
    scale: f64,
) -> Result<Option<(Vec<f64>, f64, usize)>> {
    let m = formation.state_len();
    let ratio = gains.kappa / gains.beta;
    let mut x = start.to_vec();
    let mut f = vec![0.0; m];
    let mut trial = vec![0.0; m];
    let mut f_trial = vec![0.0; m];
    residual_into(formation, goals, &x, ratio, &mut f)?;
    for iteration in 0..options.max_iter {
        // One dense factorisation per iteration: Ctrl-C (crate::cancel) is seen between them.
        crate::cancel::check(iteration)?;
        let norm = l2(&f);
        if max_abs(&f) <= options.tol * scale {
            return Ok(Some((x, max_abs(&f), iteration)));
        }
        let jac = DMatrix::identity(m, m) - formation.coupling_jacobian(&x)? * ratio;
        let Some(step) = newton_step(jac, &f) else {
            return Ok(None);
        };
        let mut t = 1.0;
        let accepted = loop {
            for k in 0..m {
                trial[k] = x[k] + t * step[k];
            }
            residual_into(formation, goals, &trial, ratio, &mut f_trial)?;
            let trial_norm = l2(&f_trial);
            // Armijo on |F|: a step must shrink the residual by a sliver of its promise.
            if trial_norm.is_finite() && trial_norm <= (1.0 - 1e-4 * t) * norm {
                break true;
            }
            t *= 0.5;
            if t < 1e-12 {
                break false;
            }
        };
        if !accepted {
            // Stalled: at round-off the residual cannot shrink further; accept if close enough.
            let res = max_abs(&f);
            return Ok((res <= 1e3 * options.tol * scale).then_some((x, res, iteration)));
        }
        std::mem::swap(&mut x, &mut trial);
        std::mem::swap(&mut f, &mut f_trial);
    }
    let res = max_abs(&f);
    Ok((res <= options.tol * scale).then_some((x, res, options.max_iter)))
}

/// Solves `J dx = -F`; falls back to `(J^T J + mu I) dx = -J^T F` where `J` is singular.
fn newton_step(jac: DMatrix<f64>, f: &[f64]) -> Option<DVector<f64>> {
    let rhs = -DVector::from_column_slice(f);
    if let Some(dx) = jac.clone().lu().solve(&rhs) {
        if dx.iter().all(|v| v.is_finite()) {
            return Some(dx);
        }
    }
    let jt = jac.transpose();
    let mut normal = &jt * &jac;
    let mu = 1e-10 * normal.diagonal().amax().max(1.0);
    for k in 0..normal.nrows() {
        normal[(k, k)] += mu;
    }
    normal.cholesky().map(|ch| ch.solve(&(jt * rhs)))
}

/// Eigenvalues by a real Schur decomposition with a capped number of QR sweeps.
///
/// Not nalgebra's `complex_eigenvalues()`: it deflates at `|t_k+1,k| <= EPSILON (|t_kk| + ..)`
/// with no iteration cap, and on the repeated eigenvalues of a desired equilibrium (24 x 24, four
/// agents in 3-D) that test is never met at round-off: it hangs. A deflation threshold a few ulps
/// looser converges in a few sweeps and moves simple eigenvalues by about 1e-15 relative.
fn eigenvalues(a: DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let max_sweeps = 200 * a.nrows().max(1);
    for eps in [4.0 * f64::EPSILON, 1e-13] {
        if let Some(schur) = Schur::try_new(a.clone(), eps, max_sweeps) {
            return Ok(block_eigenvalues(&schur.unpack().1));
        }
    }
    Err(Error::invalid(
        "equilibrium",
        "a system Jacobian whose Schur decomposition converges",
        "no convergence",
    ))
}

/// Eigenvalues of a real quasi-triangular Schur form `t`: its 1x1 blocks and the pairs of its
/// 2x2 blocks (wherever the subdiagonal entry is not zero).
///
/// Regression: nalgebra's `complex_eigenvalues()` returned `-2 + NaN i` for a 2x2 block with a
/// double real eigenvalue (two agents at coinciding goals). Here the discriminant's sign picks
/// the real or the complex pair, so finite blocks give finite eigenvalues.
fn block_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            let (a, b, c, d) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
            // Scaled so that the squares cannot overflow (a tiny tau gives entries ~ 1/tau).
            let scale = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
            let (a, b, c, d) = (a / scale, b / scale, c / scale, d / scale);
            let mean = 0.5 * (a + d);
            let half = 0.5 * (a - d);
            let disc = half * half + b * c;
            if disc >= 0.0 {
                let r = disc.sqrt();
                out.push(Complex::new(scale * (mean + r), 0.0));
                out.push(Complex::new(scale * (mean - r), 0.0));
            } else {
                let r = (-disc).sqrt();
                out.push(Complex::new(scale * mean, scale * r));
                out.push(Complex::new(scale * mean, -scale * r));
            }
            i += 2;
        } else {
            out.push(Complex::new(t[(i, i)], 0.0));
            i += 1;
        }
    }
    out
}

fn l2(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

#[allow(clippy::too_many_arguments)]
fn describe(
    formation: &Formation,
    goals: &[f64],
    x: Vec<f64>,
    residual: f64,
    iterations: usize,
    gains: &Gains,
    options: &SolverOptions,
    scale: f64,
) -> Result<Equilibrium> {
    let formation_error = formation.formation_error(&x)?;
    let at_goal = x
        .iter()
        .zip(goals)
        .all(|(a, b)| (a - b).abs() <= options.desired_tol * scale);
    let mut eigenvalues = eigenvalues(system_jacobian(formation, &x, gains)?)?;
    // A non-finite eigenvalue would be classified as marginal (NaN compares false both ways):
    // refuse it instead; within GAIN_RANGE this means the equilibrium itself is extreme.
    if let Some(l) = eigenvalues
        .iter()
        .find(|l| !(l.re.is_finite() && l.im.is_finite()))
    {
        return Err(Error::invalid(
            "gains",
            "gains and goals whose linearisation has finite eigenvalues",
            format!(
                "an eigenvalue {} + {}i at the equilibrium found",
                l.re, l.im
            ),
        ));
    }
    eigenvalues.sort_by(|p, q| p.re.total_cmp(&q.re).then(p.im.total_cmp(&q.im)));
    let stability = classify(&eigenvalues, options.marginal_tol);
    Ok(Equilibrium {
        position: x,
        residual,
        iterations,
        is_desired: formation_error <= options.desired_tol,
        at_goal,
        formation_error,
        eigenvalues,
        stability,
    })
}
