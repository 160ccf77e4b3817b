//! The orientation equilibria of a pose team (the rotational eq 20, [`crate::pose_team`]) and
//! their stability.
//!
//! At `s = 0` the orientation part of the pose team rests where, for every agent `i`,
//!
//! ```text
//! F_i(q) = 2 log(G_i conj q_i) + (kappa_R / beta) c^R_i(q) = 0     (rad)
//! ```
//!
//! (`G_i` the goal orientation, `c^R` the orientation cooperation term of
//! [`crate::cooperative`]'s `orientation.rs`), with `eta_i* = beta 2 log(G_i conj q_i*)`. The
//! unknowns live on the sphere: Newton works in world-frame rotation vectors, `q_i <- exp(w_i /
//! 2) q_i`, with the Jacobian `dF/dw` by central differences (step 1e-6 rad: an error of about
//! 1e-10 relative, which slows Newton's last iterations but not where it converges: `F` itself is
//! exact, and the tests reach the 1e-11 rad of [`SolverOptions::tol`]). Stability from the
//! eigenvalues of the linearised `(eta, w)` system,
//!
//! ```text
//! tau eta' = alpha (beta dE/dw w - eta),   tau w' = eta + kappa_R dc^R/dw w
//! ```
//!
//! (`E_i = 2 log(G_i conj q_i)`, both Jacobians by central differences), the phase left out as
//! for positions. A goal-consistent team (`conj(G_j) G_i = q_ij` on every edge) has `c^R(G) =
//! 0`: `q* = G` is an equilibrium, the desired one. Goals are taken the short way round
//! (`G_i` flipped to the hemisphere of `q_i`); the DMP's own goal error (no flip) is the same
//! wherever `q_i` and its goal share a hemisphere, as they do along a movement of less than a
//! half turn.
//!
//! For two agents whose goals miss the edge's relative orientation by `theta` about one axis,
//! each settles `k delta theta / (1 + 2 k delta)` short of its goal (`k = kappa_R / beta`),
//! turned towards the other, and the edge keeps an error `theta / (1 + 2 k delta)`
//! (`docs/pose_coupling.md`; `tests/pose_team.rs` checks both).

use nalgebra::{DMatrix, DVector};

use super::{classify, eigenvalues, Gains, SolverOptions, SplitMix64, Stability, MAX_STARTS};
use crate::cooperative::{orientation_coupling_into, relative_orientation_error};
use crate::error::{Error, Result};
use crate::formation::Formation;
use crate::orientation::{angle_between, closest, error, exp, mul, unit, Quat};
use nalgebra::Complex;

/// Random starts [`orientation_starts`] adds to the goals by default.
pub const ORIENTATION_STARTS: usize = 16;

/// Central-difference step (rad) of the Jacobians.
const FD_STEP: f64 = 1e-6;

/// One orientation equilibrium of a pose team.
#[derive(Debug, Clone, PartialEq)]
pub struct OrientationEquilibrium {
    /// `q*`, one unit quaternion per agent (w x y z, in the hemisphere of its goal).
    pub orientations: Vec<Quat>,
    /// `max |F(q*)|` (rad).
    pub residual: f64,
    /// Newton iterations from its first start.
    pub iterations: usize,
    /// Every edge holds its relative orientation (angle within `desired_tol` rad).
    pub is_desired: bool,
    /// Every agent within `desired_tol` rad of its goal.
    pub at_goal: bool,
    /// The largest edge angle from its relative orientation (rad).
    pub relative_error: f64,
    /// Eigenvalues (1/s) of the linearised `(eta, w)` system, sorted by real then imaginary part.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Their classification.
    pub stability: Stability,
}

struct Problem<'a> {
    formation: &'a Formation,
    relative: &'a [Quat],
    goals: &'a [Quat],
    gains: Gains,
}

impl Problem<'_> {
    /// `E_i = 2 log(G_i conj q_i)` (goal the short way) and `c^R` at `q`.
    fn parts(&self, q: &[Quat], e: &mut [[f64; 3]], c: &mut [[f64; 3]]) {
        for ((ei, g), qi) in e.iter_mut().zip(self.goals).zip(q) {
            *ei = error(&closest(g, qi), qi);
        }
        orientation_coupling_into(self.formation, self.relative, q, c);
    }

    /// `F(q)` flat `3 N`.
    fn residual(&self, q: &[Quat], out: &mut [f64]) {
        let n = q.len();
        let (mut e, mut c) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
        self.parts(q, &mut e, &mut c);
        let k = self.gains.kappa / self.gains.beta;
        for i in 0..n {
            for a in 0..3 {
                out[3 * i + a] = e[i][a] + k * c[i][a];
            }
        }
    }

    /// `dE/dw` and `dc^R/dw` (`3N x 3N` each) at `q` by central differences.
    fn jacobians(&self, q: &[Quat]) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = q.len();
        let m = 3 * n;
        let (mut je, mut jc) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
        let (mut ep, mut cp) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
        let (mut em, mut cm) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
        let mut trial = q.to_vec();
        for col in 0..m {
            let (agent, axis) = (col / 3, col % 3);
            let mut w = [0.0; 3];
            w[axis] = 0.5 * FD_STEP;
            trial[agent] = mul(&exp(&w), &q[agent]);
            self.parts(&trial, &mut ep, &mut cp);
            w[axis] = -0.5 * FD_STEP;
            trial[agent] = mul(&exp(&w), &q[agent]);
            self.parts(&trial, &mut em, &mut cm);
            trial[agent] = q[agent];
            for row in 0..m {
                let (i, a) = (row / 3, row % 3);
                je[(row, col)] = (ep[i][a] - em[i][a]) / (2.0 * FD_STEP);
                jc[(row, col)] = (cp[i][a] - cm[i][a]) / (2.0 * FD_STEP);
            }
        }
        (je, jc)
    }

    /// Damped Newton from `start`: `(q, max |F|, iterations)` or `None`.
    fn newton(&self, start: &[Quat], options: &SolverOptions) -> Option<(Vec<Quat>, f64, usize)> {
        let m = 3 * start.len();
        let k = self.gains.kappa / self.gains.beta;
        let mut q = start.to_vec();
        let mut f = vec![0.0; m];
        let mut f_trial = vec![0.0; m];
        self.residual(&q, &mut f);
        for iteration in 0..options.max_iter {
            let res = max_abs(&f);
            if res <= options.tol {
                return Some((q, res, iteration));
            }
            let (je, jc) = self.jacobians(&q);
            let jac = je + jc * k;
            let rhs = -DVector::from_column_slice(&f);
            let step = jac.lu().solve(&rhs)?;
            let norm = l2(&f);
            let mut t = 1.0;
            let mut trial = q.clone();
            loop {
                for (i, (tq, qi)) in trial.iter_mut().zip(&q).enumerate() {
                    let w = [
                        0.5 * t * step[3 * i],
                        0.5 * t * step[3 * i + 1],
                        0.5 * t * step[3 * i + 2],
                    ];
                    *tq = mul(&exp(&w), qi);
                }
                self.residual(&trial, &mut f_trial);
                if l2(&f_trial) <= (1.0 - 1e-4 * t) * norm {
                    break;
                }
                t *= 0.5;
                if t < 1e-12 {
                    // Stalled at round-off: accept if close enough.
                    return (res <= 1e3 * options.tol).then_some((q, res, iteration));
                }
            }
            q = trial;
            std::mem::swap(&mut f, &mut f_trial);
        }
        let res = max_abs(&f);
        (res <= options.tol).then_some((q, res, options.max_iter))
    }

    fn describe(
        &self,
        mut q: Vec<Quat>,
        residual: f64,
        iterations: usize,
        options: &SolverOptions,
    ) -> Result<OrientationEquilibrium> {
        for (qi, g) in q.iter_mut().zip(self.goals) {
            *qi = closest(qi, g);
        }
        let n = q.len();
        let m = 3 * n;
        let (je, jc) = self.jacobians(&q);
        let Gains {
            alpha,
            beta,
            kappa,
            tau,
        } = self.gains;
        let mut a = DMatrix::zeros(2 * m, 2 * m);
        for r in 0..m {
            a[(r, r)] = -alpha / tau;
            a[(m + r, r)] = 1.0 / tau;
            for col in 0..m {
                a[(r, m + col)] = alpha * beta / tau * je[(r, col)];
                a[(m + r, m + col)] = kappa / tau * jc[(r, col)];
            }
        }
        let mut eigenvalues = eigenvalues(a)?;
        eigenvalues.sort_by(|p, q| p.re.total_cmp(&q.re).then(p.im.total_cmp(&q.im)));
        let stability = classify(&eigenvalues, options.marginal_tol);
        let relative_error = relative_orientation_error(self.formation, self.relative, &q);
        let at_goal = q
            .iter()
            .zip(self.goals)
            .all(|(a, b)| angle_between(a, b) <= options.desired_tol);
        Ok(OrientationEquilibrium {
            orientations: q,
            residual,
            iterations,
            is_desired: relative_error <= options.desired_tol,
            at_goal,
            relative_error,
            eigenvalues,
            stability,
        })
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().map(|a| a.abs()).fold(0.0, f64::max)
}

fn l2(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// Unit quaternions, one per `what[k]`, each within
/// [`crate::orientation::NORM_TOLERANCE`] (normalised).
fn units(what: &str, qs: &[Quat]) -> Result<Vec<Quat>> {
    qs.iter()
        .enumerate()
        .map(|(k, q)| unit(&format!("{what}[{k}]"), q))
        .collect()
}

/// Finds the distinct orientation equilibria (module docs) reached from `starts` (`k N`
/// orientations: `k` starts one after another), in the order first found; starts from which
/// Newton fails are skipped. `relative` holds one `q_ij` per edge of `formation` (its order),
/// `goals` one goal orientation per agent, `gains.kappa` is `kappa_R`. Two solutions are the
/// same when every agent's orientations are within `dedupe_tol` rad.
pub fn find_orientation_equilibria(
    formation: &Formation,
    relative: &[Quat],
    goals: &[Quat],
    starts: &[Quat],
    gains: &Gains,
    options: &SolverOptions,
) -> Result<Vec<OrientationEquilibrium>> {
    gains.validate()?;
    options.validate()?;
    let n = formation.n_agents();
    if goals.len() != n {
        return Err(Error::invalid(
            "goals",
            format!("one orientation per agent ({n})"),
            format!("{} orientations", goals.len()),
        ));
    }
    if relative.len() != formation.edges().len() {
        return Err(Error::invalid(
            "relative",
            format!("one orientation per edge ({})", formation.edges().len()),
            format!("{} orientations", relative.len()),
        ));
    }
    if starts.is_empty() || starts.len() % n != 0 {
        return Err(Error::invalid(
            "starts",
            format!("a positive multiple of N = {n} orientations"),
            format!("{} orientations", starts.len()),
        ));
    }
    if starts.len() / n > MAX_STARTS {
        return Err(Error::invalid(
            "starts",
            format!("at most {MAX_STARTS} starts (MAX_STARTS)"),
            starts.len() / n,
        ));
    }
    let goals = units("goals", goals)?;
    let relative = units("relative", relative)?;
    let starts = units("starts", starts)?;
    let problem = Problem {
        formation,
        relative: &relative,
        goals: &goals,
        gains: *gains,
    };
    let mut found: Vec<OrientationEquilibrium> = Vec::new();
    for start in starts.chunks_exact(n) {
        let Some((q, residual, iterations)) = problem.newton(start, options) else {
            continue;
        };
        let same = |e: &OrientationEquilibrium| {
            e.orientations
                .iter()
                .zip(&q)
                .all(|(a, b)| angle_between(a, b) <= options.dedupe_tol)
        };
        if !found.iter().any(same) {
            found.push(problem.describe(q, residual, iterations, options)?);
        }
    }
    Ok(found)
}

/// `count + 1` deterministic starts (`(count + 1) N` orientations): the goals first, then each
/// goal turned by a random rotation vector drawn uniformly from the ball of radius pi/2 rad
/// (splitmix64 seeded by `seed`, the same bits everywhere).
pub fn orientation_starts(goals: &[Quat], count: usize, seed: u64) -> Vec<Quat> {
    let mut rng = SplitMix64(seed);
    let mut out = goals.to_vec();
    for _ in 0..count {
        for g in goals {
            let w = loop {
                let w = [0, 1, 2].map(|_| 2.0 * rng.next_unit() - 1.0);
                if w.iter().map(|a| a * a).sum::<f64>() <= 1.0 {
                    break w;
                }
            };
            let half = std::f64::consts::FRAC_PI_4;
            out.push(mul(&exp(&w.map(|a| half * a)), g));
        }
    }
    out
}
