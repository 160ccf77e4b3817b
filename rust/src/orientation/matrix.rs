//! Rotation matrices from and to unit quaternions.
//!
//! Matrices are `[f64; 9]`, row-major (`R[i][j]` at `3 i + j`, numpy's C order of a `(3, 3)`
//! array), and act on column vectors: `v' = R v` is `q v conj(q)` for the quaternion `q` of `R`.

use super::quaternion::{renormalise, Quat, NORM_TOLERANCE};
use crate::error::{Error, Result};

/// The rotation matrix of the unit quaternion `q`.
pub fn matrix_from_quat(q: &Quat) -> [f64; 9] {
    let [w, x, y, z] = *q;
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    [
        1.0 - 2.0 * (yy + zz),
        2.0 * (xy - wz),
        2.0 * (xz + wy),
        2.0 * (xy + wz),
        1.0 - 2.0 * (xx + zz),
        2.0 * (yz - wx),
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        1.0 - 2.0 * (xx + yy),
    ]
}

/// The unit quaternion (with `w >= 0`) of a rotation matrix, by Shepperd's method (Shepperd
/// 1978, J. Guidance and Control 1(3)): of `w, x, y, z` the component with the largest magnitude
/// is taken from a square root of the diagonal, the other three from sums and differences of
/// the off-diagonal entries divided by it, so no division is by a small number (the plain
/// trace formula loses every digit near a rotation by pi).
///
/// `m` must be a rotation: finite, `R^T R = I` to within [`NORM_TOLERANCE`] in every entry and
/// `det R > 0` (a reflection is refused). `name` names the argument in errors.
pub fn quat_from_matrix(name: &str, m: &[f64]) -> Result<Quat> {
    if m.len() != 9 {
        return Err(Error::invalid(
            name,
            "a 3 x 3 rotation matrix (9 values)",
            format!("{} values", m.len()),
        ));
    }
    if let Some(k) = m.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            format!("{name}[{}][{}]", k / 3, k % 3),
            "a finite value",
            m[k],
        ));
    }
    let r = |i: usize, j: usize| m[3 * i + j];
    let mut worst = 0.0_f64;
    for i in 0..3 {
        for j in 0..3 {
            let g: f64 = (0..3).map(|k| r(k, i) * r(k, j)).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((g - want).abs());
        }
    }
    if worst > NORM_TOLERANCE {
        return Err(Error::invalid(
            name,
            format!("a rotation matrix (R^T R = I within {NORM_TOLERANCE:e}, NORM_TOLERANCE)"),
            format!("a matrix with |R^T R - I| = {worst:e}"),
        ));
    }
    let det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1))
        - r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0))
        + r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
    if det <= 0.0 {
        return Err(Error::invalid(
            name,
            "a rotation matrix (det R = +1)",
            format!("det R = {det} (a reflection)"),
        ));
    }
    let tr = r(0, 0) + r(1, 1) + r(2, 2);
    let q = if tr >= r(0, 0) && tr >= r(1, 1) && tr >= r(2, 2) {
        let w = 0.5 * (1.0 + tr).sqrt();
        let f = 0.25 / w;
        [
            w,
            f * (r(2, 1) - r(1, 2)),
            f * (r(0, 2) - r(2, 0)),
            f * (r(1, 0) - r(0, 1)),
        ]
    } else if r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2) {
        let x = 0.5 * (1.0 + r(0, 0) - r(1, 1) - r(2, 2)).sqrt();
        let f = 0.25 / x;
        [
            f * (r(2, 1) - r(1, 2)),
            x,
            f * (r(0, 1) + r(1, 0)),
            f * (r(0, 2) + r(2, 0)),
        ]
    } else if r(1, 1) >= r(2, 2) {
        let y = 0.5 * (1.0 - r(0, 0) + r(1, 1) - r(2, 2)).sqrt();
        let f = 0.25 / y;
        [
            f * (r(0, 2) - r(2, 0)),
            f * (r(0, 1) + r(1, 0)),
            y,
            f * (r(1, 2) + r(2, 1)),
        ]
    } else {
        let z = 0.5 * (1.0 - r(0, 0) - r(1, 1) + r(2, 2)).sqrt();
        let f = 0.25 / z;
        [
            f * (r(1, 0) - r(0, 1)),
            f * (r(0, 2) + r(2, 0)),
            f * (r(1, 2) + r(2, 1)),
            z,
        ]
    };
    let q = if q[0] < 0.0 { q.map(|v| -v) } else { q };
    Ok(renormalise(&q))
}
