//! The orientation half of pose cooperation: the gains, the edges' desired relative
//! orientations and the orientation cooperation term `c^R` (an extension of eqs 9-10 to unit
//! quaternions; derivation in `docs/pose_coupling.md`, equations in [`crate::pose_team`]).
//!
//! Edge `(i, j)` (`i < j`, as [`Formation::edges`] lists it) carries `q_ij`, agent `i`'s
//! orientation seen from agent `j`'s frame: the team wants `q_i = q_j q_ij`, i.e.
//! `conj(q_j) q_i = q_ij`. The edge's error is the rotation vector (rad, world frame) taking
//! `q_i` to where the edge wants it, the short way round,
//!
//! ```text
//! r_ij = 2 log(q_j q_ij conj(q_i))        (|r_ij| in [0, pi]);  r_ji = -r_ij
//! c^R_i = sum_{j in N_i} delta_ij r_ij    (rad)
//! ```
//!
//! `c^R = -grad V^R` for the potential `V^R = sum_edges delta_ij theta_ij^2 / 2`, `theta_ij =
//! |r_ij|` the angle by which the edge misses its relative orientation (the gradient taken along
//! world-frame rotations `q_i <- exp(w/2) q_i`: `d theta_ij = -r_ij . w / theta_ij` exactly), the
//! rotational twin of eq (9). `delta_ij` is the formation edge's gain (eq 10).

use crate::check;
use crate::error::{Error, Result};
use crate::formation::Formation;
use crate::orientation::{closest, conj, log, mul, unit, Quat, IDENTITY};

/// The orientation coupling of a pose team: its gain and the weighting of radians against
/// metres in the phase slowing (see [`crate::pose_team`] for the equations).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrientationCoupling {
    /// `kappa_R`, dimensionless, >= 0: how strongly `c^R` (rad) turns the DMP orientation,
    /// `tau omega = eta + kappa_R c^R`, the rotational `kappa` of eq (16). Typical: the team's
    /// `kappa` (10 for the paper's discrete movements).
    pub kappa: f64,
    /// `L`, m/rad, >= 0: the length that one radian of orientation error counts as in the phase
    /// slowing of eq (17), `q = eta (|c|^2 + L^2 |c^R|^2)`. Typical 0.1 m/rad, a gripper-sized
    /// lever (1 deg counts as 1.7 mm); 0 keeps orientation errors out of the phase.
    pub length: f64,
}

impl OrientationCoupling {
    /// No orientation coupling: positions are then exactly a [`crate::team::Team`]'s.
    pub fn off() -> Self {
        OrientationCoupling {
            kappa: 0.0,
            length: 0.0,
        }
    }

    /// `kappa_R = kappa` (dimensionless) with `L = length` (m/rad).
    pub fn new(kappa: f64, length: f64) -> Result<Self> {
        let c = OrientationCoupling { kappa, length };
        c.validate()?;
        Ok(c)
    }

    /// Both finite and >= 0.
    pub fn validate(&self) -> Result<()> {
        check::non_negative("orientation_kappa", self.kappa)?;
        check::non_negative("length", self.length)?;
        if self.length > check::MAX_STATE {
            return Err(Error::invalid(
                "length",
                "a length scale <= 1e12 m/rad (MAX_STATE)",
                self.length,
            ));
        }
        Ok(())
    }

    /// Whether it changes anything: a gain or a slowing weight above zero.
    pub fn is_on(&self) -> bool {
        self.kappa != 0.0 || self.length != 0.0
    }
}

/// The desired relative orientations `q_ij = conj(g_j) g_i` of the goals `g` (one per agent),
/// one per edge of `formation` in its order: the goal orientations are then consistent with
/// every edge. Each in the hemisphere `w >= 0`.
pub fn relative_from_goals(formation: &Formation, goals: &[Quat]) -> Vec<Quat> {
    formation
        .edges()
        .iter()
        .map(|e| closest(&mul(&conj(&goals[e.j]), &goals[e.i]), &IDENTITY))
        .collect()
}

/// Flat `4 E` values (w, x, y, z per edge, in the formation's edge order) as unit quaternions,
/// each within [`crate::orientation::NORM_TOLERANCE`] of unit norm (then normalised), refused
/// beyond it as `relative[k]`.
pub fn relative_from_flat(formation: &Formation, flat: &[f64]) -> Result<Vec<Quat>> {
    let e = formation.edges().len();
    if flat.len() != 4 * e {
        return Err(Error::invalid(
            "relative",
            format!("one quaternion (w, x, y, z) per edge: {} values", 4 * e),
            format!("{} values", flat.len()),
        ));
    }
    flat.chunks_exact(4)
        .enumerate()
        .map(|(k, q)| unit(&format!("relative[{k}]"), q))
        .collect()
}

/// `r_ij = 2 log(q_j q_ij conj(q_i))`, the short way (module docs), rad.
#[inline]
pub fn edge_error(qi: &Quat, qj: &Quat, qij: &Quat) -> [f64; 3] {
    let p = closest(&mul(&mul(qj, qij), &conj(qi)), &IDENTITY);
    let l = log(&p);
    [2.0 * l[0], 2.0 * l[1], 2.0 * l[2]]
}

/// Writes `c^R_i` (rad, module docs) of every agent into `out` (one 3-vector per agent) for the
/// orientations `q` (one per agent) and the relative orientations `relative` (one per edge).
/// Lengths are the caller's (a team's own buffers); no allocation.
#[inline]
pub(crate) fn orientation_coupling_into(
    formation: &Formation,
    relative: &[Quat],
    q: &[Quat],
    out: &mut [[f64; 3]],
) {
    out.iter_mut().for_each(|c| *c = [0.0; 3]);
    for (e, qij) in formation.edges().iter().zip(relative) {
        let r = edge_error(&q[e.i], &q[e.j], qij);
        for k in 0..3 {
            out[e.i][k] += e.gain * r[k];
            out[e.j][k] -= e.gain * r[k];
        }
    }
}

/// The largest edge angle `max |r_ij|` (rad): how far `q` is from holding every relative
/// orientation (0 when held, 0 without edges).
pub(crate) fn relative_orientation_error(
    formation: &Formation,
    relative: &[Quat],
    q: &[Quat],
) -> f64 {
    formation
        .edges()
        .iter()
        .zip(relative)
        .map(|(e, qij)| {
            let r = edge_error(&q[e.i], &q[e.j], qij);
            (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
        })
        .fold(0.0, f64::max)
}
