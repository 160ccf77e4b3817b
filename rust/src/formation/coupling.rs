//! The cooperation term `c(x)` of the cooperative DMPs, its potential and its Jacobian.
//!
//! For agent `i` (eq 10, and the line after eq 17):
//!
//! `c_i(x) = -sum_{j in N_i} delta_ij (x_i - x_j) / |x_i - x_j| (|x_i - x_j| - d_ij)`,
//!
//! the negative gradient of the formation potential `P(x) = sum_edges delta_ij V_ij` with
//! `V_ij = 1/2 (|x_i - x_j| - d_ij)^2` (eq 9). Units: `c` in m (a distance error weighted by the
//! dimensionless `delta`), `P` in m².
//!
//! ## Coinciding agents
//!
//! Where two agents of an edge coincide (`|x_i - x_j| <= COINCIDENCE_RTOL * d_ij`) the direction
//! `(x_i - x_j)/|x_i - x_j|` is undefined, and that edge contributes **nothing** (its unit vector
//! is taken as zero), to `c`, to the Jacobian and, through the potential's value `delta d²/2`,
//! continuously to `P`. Why zero rather than a fixed push-apart direction:
//! - at `x_i = x_j` the potential has a cone point, and zero is the smallest element of its
//!   generalised gradient (every vector of length `<= delta d` is one): the least-biased choice;
//! - a fixed direction (say world +x) would be a direction the task never asked for, and would
//!   drive real end-effectors sideways along it in full at `delta d` per unit gain, while zero
//!   keeps the law equivariant under rotations and keeps `sum_i c_i = 0`;
//! - the coincident state is an unstable balance: the DMP's goal attraction (eq 15, goals that
//!   are formation-consistent never coincide) or any perturbation separates the agents, and the
//!   ordinary law then restores `d_ij` at once.

use nalgebra::DMatrix;

use crate::error::{check, Error, Result};

use super::graph::{check_dense, distance_between, Formation};

/// Two agents of an edge closer than `COINCIDENCE_RTOL * d_ij` count as coinciding (see the module
/// docs). Relative to `d_ij` so the test does not depend on the unit of length.
pub const COINCIDENCE_RTOL: f64 = 1e-12;

impl Formation {
    /// Writes the cooperation term `c(x)` (eq 10) of all agents into `out`, flat `N * n` in m.
    ///
    /// The hot-path form for the 1 kHz loop: one pass over the edges, no allocation. Only the
    /// lengths of `x` and `out` are checked (an error if either is not `N * n`); a non-finite
    /// `x` gives a non-finite `c`, which the integrator reports as a divergence.
    pub fn coupling_into(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        let len = self.state_len();
        check::len("x", x, len)?;
        check::len("out", out, len)?;
        out.fill(0.0);
        let n = self.n_dims();
        for e in self.edges() {
            let (xi, xj) = (&x[e.i * n..][..n], &x[e.j * n..][..n]);
            let mut u = [0.0; 3];
            for k in 0..n {
                u[k] = xi[k] - xj[k];
            }
            let Some(w) = edge_weight(&u[..n], e.distance, e.gain) else {
                continue;
            };
            for k in 0..n {
                out[e.i * n + k] -= w * u[k];
                out[e.j * n + k] += w * u[k];
            }
        }
        Ok(())
    }

    /// The displacement form of the cooperation term for edges that want a relative position
    /// (a rigid grasp: the pose team's `relative_positions`, `docs/pose_coupling.md`): edge `k`
    /// = `(i, j)` wants `x_i - x_j = o_k` (`offsets`, flat `E * n`, m, in edge order), and
    ///
    /// `c_i = -sum_{j in N_i} delta_ij (x_i - x_j - o_ij)`   (`o_ji = -o_ij`),
    ///
    /// the negative gradient of `P_o(x) = sum_edges delta_ij |x_i - x_j - o_ij|² / 2`. Where
    /// `|o_ij| = d_ij` it vanishes exactly where eq (9)'s potential does and in the same
    /// direction; it also pulls across the edge, which eq (9) cannot see. Like
    /// [`Formation::coupling_into`], the hot-path form: only lengths are checked.
    pub fn offset_coupling_into(&self, x: &[f64], offsets: &[f64], out: &mut [f64]) -> Result<()> {
        let len = self.state_len();
        let n = self.n_dims();
        check::len("x", x, len)?;
        check::len("offsets", offsets, self.edges().len() * n)?;
        check::len("out", out, len)?;
        out.fill(0.0);
        for (k, e) in self.edges().iter().enumerate() {
            for d in 0..n {
                let u = x[e.i * n + d] - x[e.j * n + d] - offsets[k * n + d];
                out[e.i * n + d] -= e.gain * u;
                out[e.j * n + d] += e.gain * u;
            }
        }
        Ok(())
    }

    /// The cooperation term `c(x)` (eq 10) as a new vector, flat `N * n` in m. Checks that `x` has
    /// length `N * n` and is finite.
    pub fn coupling(&self, x: &[f64]) -> Result<Vec<f64>> {
        self.check_positions("x", x)?;
        let mut out = vec![0.0; self.state_len()];
        self.coupling_into(x, &mut out)?;
        finite_result("coupling", &out)?;
        Ok(out)
    }

    /// The formation potential `P(x) = sum_edges delta_ij 1/2 (|x_i - x_j| - d_ij)^2` (eq 9
    /// weighted by the gains of eq 10), in m². `c = -grad P` wherever no agents coincide.
    pub fn potential(&self, x: &[f64]) -> Result<f64> {
        self.check_positions("x", x)?;
        let n = self.n_dims();
        let p = self
            .edges()
            .iter()
            .map(|e| {
                let r = distance_between(x, n, e.i, e.j);
                0.5 * e.gain * (r - e.distance).powi(2)
            })
            .sum();
        finite_result("potential", &[p])?;
        Ok(p)
    }

    /// The largest relative distance error `max_edges |(|x_i - x_j| - d_ij)| / d_ij`, the
    /// measure of how well `x` holds the formation (0 when held; 0 for a graph with no edges).
    pub fn formation_error(&self, x: &[f64]) -> Result<f64> {
        self.check_positions("x", x)?;
        Ok(self.formation_error_unchecked(x))
    }

    /// [`Formation::formation_error`] for positions of the formation's length (a team's own
    /// state, recorded every row); no check.
    pub(crate) fn formation_error_unchecked(&self, x: &[f64]) -> f64 {
        let n = self.n_dims();
        self.edges()
            .iter()
            .map(|e| {
                let r = distance_between(x, n, e.i, e.j);
                (r - e.distance).abs() / e.distance
            })
            .fold(0.0, f64::max)
    }

    /// The edges whose desired distance `x` does not hold within `rel_tol` (relative to
    /// `d_ij`): `(i, j, d_ij, |x_i - x_j|)` in m, in edge order. For goals, where a mismatch
    /// means the team cannot reach its goals and hold the formation at once (eq 20).
    pub fn mismatched_edges(
        &self,
        x: &[f64],
        rel_tol: f64,
    ) -> Result<Vec<(usize, usize, f64, f64)>> {
        self.check_positions("x", x)?;
        let n = self.n_dims();
        Ok(self
            .edges()
            .iter()
            .filter_map(|e| {
                let r = distance_between(x, n, e.i, e.j);
                ((r - e.distance).abs() > rel_tol * e.distance).then_some((e.i, e.j, e.distance, r))
            })
            .collect())
    }

    /// The edges `(i, j)` whose two agents are at the same position in `x`: the direction of
    /// their coupling (eq 10) is undefined there and the edge contributes nothing until they
    /// part.
    pub fn coinciding_edges(&self, x: &[f64]) -> Result<Vec<(usize, usize)>> {
        self.check_positions("x", x)?;
        let n = self.n_dims();
        Ok(self
            .edges()
            .iter()
            .filter(|e| distance_between(x, n, e.i, e.j) == 0.0)
            .map(|e| (e.i, e.j))
            .collect())
    }

    /// The Jacobian `dc/dx` (`N n x N n`, dense, 1/1 as `c` and `x` are both in m), analytic.
    ///
    /// For an edge with `u = x_i - x_j`, `r = |u|`, `e = u / r`, the block
    /// `K = delta ((1 - d/r) I + (d/r) e e^T)` enters `-K` at `(i, i)` and `(j, j)` and `+K` at
    /// `(i, j)` and `(j, i)`. The matrix is symmetric (it is `-Hessian P`). Along `e` the stiffness
    /// is `delta`; across it, `delta (1 - d/r)`, negative for a squeezed edge (`r < d`): the source
    /// of the saddles among the undesired equilibria. Coinciding pairs contribute nothing (module
    /// docs). Dense because it is meant for the equilibria of small teams, not the 1 kHz loop.
    pub fn coupling_jacobian(&self, x: &[f64]) -> Result<DMatrix<f64>> {
        self.check_positions("x", x)?;
        check_dense("coupling Jacobian", self.state_len(), self.state_len())?;
        let n = self.n_dims();
        let mut jac = DMatrix::zeros(self.state_len(), self.state_len());
        for e in self.edges() {
            let mut u = [0.0; 3];
            for k in 0..n {
                u[k] = x[e.i * n + k] - x[e.j * n + k];
            }
            let Some(r) = separation(&u[..n], e.distance) else {
                continue;
            };
            let ratio = e.distance / r;
            for a in 0..n {
                for b in 0..n {
                    let identity = if a == b { 1.0 - ratio } else { 0.0 };
                    let k_ab = e.gain * (identity + ratio * u[a] * u[b] / (r * r));
                    let (ia, ib, ja, jb) = (e.i * n + a, e.i * n + b, e.j * n + a, e.j * n + b);
                    jac[(ia, ib)] -= k_ab;
                    jac[(ja, jb)] -= k_ab;
                    jac[(ia, jb)] += k_ab;
                    jac[(ja, ib)] += k_ab;
                }
            }
        }
        finite_result("coupling Jacobian", jac.as_slice())?;
        Ok(jac)
    }
}

/// Positions are bounded by `MAX_STATE` and distances too, so only gains beyond about 1e290
/// can overflow a result: an error naming them rather than a silent inf or NaN.
fn finite_result(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(v) => Err(Error::invalid(
            "gains",
            format!("edge gains small enough for a finite {what}"),
            format!("{what} {v}"),
        )),
    }
}

/// The weight `delta (r - d) / r` of one edge's term `-delta (r - d) u / r` in `c_i` (eq 10),
/// with `u = x_i - x_j` (m), `r = |u|`, `distance` = `d_ij` (m) and `gain` = `delta_ij`: the pull on
/// `i` towards `j` when stretched, the push when squeezed. `None` for coinciding agents (module
/// docs). The one place this is computed, for the team ([`Formation::coupling_into`]) and the
/// distributed agent (`crate::agent`), so both get the same bits.
#[inline]
pub(crate) fn edge_weight(u: &[f64], distance: f64, gain: f64) -> Option<f64> {
    let r = separation(u, distance)?;
    Some(gain * (r - distance) / r)
}

/// `|u|` (m) for the difference `u = x_i - x_j` of an edge with desired distance `distance`, or
/// `None` where the agents coincide (`|u| <= COINCIDENCE_RTOL * d_ij`, module docs). A NaN
/// `|u|` is not a coincidence: it passes on, so a non-finite state gives a non-finite `c`.
#[inline]
fn separation(u: &[f64], distance: f64) -> Option<f64> {
    let r = norm(u);
    if r <= COINCIDENCE_RTOL * distance {
        None
    } else {
        Some(r)
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}
