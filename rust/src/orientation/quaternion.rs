//! Unit quaternions as `[w, x, y, z]`: product, conjugate, normalisation within a tolerance, and
//! sign continuity of recorded sequences.

use crate::error::{Error, Result};

/// A quaternion `[w, x, y, z]` (scalar first; see the module docs of [`super`]).
pub type Quat = [f64; 4];

/// The identity rotation `[1, 0, 0, 0]`.
pub const IDENTITY: Quat = [1.0, 0.0, 0.0, 0.0];

/// How far from 1 the norm of a quaternion given as a unit quaternion may be: `| |q| - 1 | <=
/// 1e-3` (relative to the unit norm). Within it the quaternion is divided by its norm (which
/// does not change the rotation it stands for); beyond it it is refused, since it is not meant as
/// a rotation (Euler angles, a sum of quaternions, an unfilled buffer). 1e-3 accepts values typed
/// with 4 decimals (`[0.7071, 0, 0, 0.7071]` is 1.4e-5 off) and data stored in float32 (1e-7),
/// and refuses every quaternion whose norm is visibly wrong.
pub const NORM_TOLERANCE: f64 = 1e-3;

/// Hamilton product `a b` (rotation `b` first, then `a`).
#[inline]
pub fn mul(a: &Quat, b: &Quat) -> Quat {
    let [aw, ax, ay, az] = *a;
    let [bw, bx, by, bz] = *b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]
}

/// Conjugate `[w, -x, -y, -z]`: the inverse of a unit quaternion.
#[inline]
pub fn conj(q: &Quat) -> Quat {
    [q[0], -q[1], -q[2], -q[3]]
}

/// Four-dimensional dot product; `dot(a, b) < 0` means `a` and `-b` are closer on the sphere.
#[inline]
pub fn dot(a: &Quat, b: &Quat) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// Euclidean norm `|q|`.
#[inline]
pub fn norm(q: &Quat) -> f64 {
    dot(q, q).sqrt()
}

/// `q / |q|`, for a quaternion already known to be within rounding of the unit sphere (the
/// state after a step; no check).
#[inline]
pub(crate) fn renormalise(q: &Quat) -> Quat {
    let n = norm(q);
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

/// The quaternion `q` (4 values) as a unit quaternion: finite, its norm within
/// [`NORM_TOLERANCE`] of 1, divided by its norm. `name` is the argument's name in the error.
pub fn unit(name: &str, q: &[f64]) -> Result<Quat> {
    if q.len() != 4 {
        return Err(Error::invalid(
            name,
            "a quaternion of 4 values (w, x, y, z)",
            format!("{} values", q.len()),
        ));
    }
    if let Some(k) = q.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            format!("{name}[{k}]"),
            "a finite value",
            q[k],
        ));
    }
    let q = [q[0], q[1], q[2], q[3]];
    let n = norm(&q);
    if (n - 1.0).abs().is_nan() || (n - 1.0).abs() > NORM_TOLERANCE {
        return Err(Error::invalid(
            name,
            format!(
                "a unit quaternion (w, x, y, z), norm within {NORM_TOLERANCE:e} of 1 \
                 (NORM_TOLERANCE)"
            ),
            format!("norm {n}"),
        ));
    }
    Ok(renormalise(&q))
}

/// `q` or `-q` (the same rotation), whichever lies in the hemisphere of `reference`
/// (`dot >= 0`).
#[inline]
pub fn closest(q: &Quat, reference: &Quat) -> Quat {
    if dot(q, reference) < 0.0 {
        [-q[0], -q[1], -q[2], -q[3]]
    } else {
        *q
    }
}

/// Sign continuity of a recorded sequence: flips each `q[k]` to the hemisphere of `q[k - 1]`
/// (after its own flip), so that consecutive samples of a smooth rotation are close on the
/// sphere. A sensor may hand out `q` or `-q` for the same rotation; the DMP, which lives on the
/// sphere, needs one continuous path. Returns how many samples were flipped.
pub fn make_continuous(qs: &mut [Quat]) -> usize {
    let mut flipped = 0;
    for k in 1..qs.len() {
        let prev = qs[k - 1];
        if dot(&qs[k], &prev) < 0.0 {
            qs[k] = qs[k].map(|v| -v);
            flipped += 1;
        }
    }
    flipped
}
