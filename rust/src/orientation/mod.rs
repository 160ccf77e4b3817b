//! Orientations: unit quaternions, their log and exp maps, rotation matrices, and the
//! orientation and pose DMPs built on them (issue 17).
//!
//! ## Conventions (stated once, used everywhere in coopdmp)
//!
//! - A quaternion is `[w, x, y, z]`, scalar first, as pytransform3d and movement_primitives
//!   write it (scipy's `Rotation` writes `[x, y, z, w]`: the Python functions `quat_from_scipy`
//!   and `quat_to_scipy` reorder). Products are Hamilton's ([`mul`]): `a b` rotates by `b`, then
//!   `a`.
//! - A rotation by `theta` (rad) about the unit axis `n` is `q = (cos(theta/2), sin(theta/2) n)`,
//!   and acts on vectors as `v' = q v conj(q)` = `R v` ([`matrix_from_quat`]).
//! - `log(q) = n theta / 2` (the half angle; `|log q|` in `[0, pi]`) and `exp` its inverse
//!   ([`log`], [`exp`]); `2 log(a conj(b))` is the rotation vector from `b` to `a`
//!   ([`error`]). Angular velocities `omega` are in the world frame: `q' = omega q / 2`.
//! - A quaternion given as a rotation is accepted within [`NORM_TOLERANCE`] of unit norm (and
//!   normalised), refused beyond it with an error naming the argument ([`unit`]).
//! - `q` and `-q` are the same rotation. Recorded sequences are made continuous
//!   ([`make_continuous`]); a new goal or start of a DMP takes the sign nearest to the one it
//!   replaces, a measured orientation the sign nearest to the DMP's state.
//!
//! ## Items
//!
//! - [`Quat`], [`mul`], [`conj`], [`unit`], [`closest`], [`make_continuous`]: the type, product,
//!   conjugate, normalisation, hemispheres and continuity.
//! - [`log`], [`exp`], [`error`], [`angle_between`]: the maps, robust near the identity and at
//!   the angle pi.
//! - [`quat_from_matrix`] (Shepperd's method), [`matrix_from_quat`].
//! - [`QuaternionDmp`]: the discrete DMP of Ude, Nemec, Petric, Morimoto (ICRA 2014), learned
//!   from [`OrientationDemo`]s (quaternions or rotation matrices) by ridge or LWR regression;
//!   both orientation DMPs are one [`OrientationDmp`] over the position DMPs' shapes.
//! - [`PeriodicQuaternionDmp`]: the rhythmic one (Abu-Dakka, Saveriano, Peternel, arXiv
//!   2110.10510), on the periodic kernels and phase of eqs (5)-(8).
//! - [`PoseDmp`]: position and orientation on one phase.
//! - [`OrientationRollout`], [`PoseRollout`]: their records.
//!
//! ```
//! use coopdmp::orientation::{exp, log, matrix_from_quat, quat_from_matrix};
//!
//! // A quarter turn about z.
//! let q = exp(&[0.0, 0.0, std::f64::consts::FRAC_PI_4]);
//! let r = matrix_from_quat(&q);
//! assert!((r[1] - -1.0).abs() < 1e-15); // R[0][1] = -1: x goes to y
//! let back = quat_from_matrix("r", &r)?;
//! assert!((log(&back)[2] - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
//! # Ok::<(), coopdmp::Error>(())
//! ```

mod dmp;
mod learn;
mod logexp;
mod matrix;
mod periodic;
mod pose;
mod quaternion;
mod rollout;

pub(crate) use dmp::check_substeps;
pub use dmp::{OrientationDmp, QuaternionDmp, QuaternionParams};
pub use learn::{OrientationDemo, OrientationFitReport};
pub use logexp::{angle_between, error, exp, log};
pub use matrix::{matrix_from_quat, quat_from_matrix};
pub use periodic::{PeriodicQuaternionDmp, PeriodicQuaternionParams};
pub use pose::{PoseDmp, PoseFitReport, PoseParams};
pub use quaternion::{
    closest, conj, dot, make_continuous, mul, norm, unit, Quat, IDENTITY, NORM_TOLERANCE,
};
pub use rollout::{OrientationRollout, PoseRollout};
