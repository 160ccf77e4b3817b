//! The quaternion logarithm and exponential (Ude et al. 2014, eqs 17-18 of their paper; here
//! written with the half angle).
//!
//! For a unit quaternion `q = (cos(theta / 2), sin(theta / 2) n)` (rotation by `theta` about the
//! unit axis `n`), `log(q) = n theta / 2`, a 3-vector of norm `theta / 2` in `[0, pi]`, and
//! `exp(v) = (cos|v|, sin|v| v / |v|)`, its inverse for `|v| < pi`. So `2 log(a conj(b))` is the
//! rotation vector (axis times angle, rad) taking `b` to `a`, and `q(t + h) = exp(h omega / 2)
//! q(t)` turns `q` by the angular velocity `omega` (rad/s, world frame) for `h` seconds.
//!
//! Both are evaluated robustly:
//! - near the identity (`|v|` or `|x, y, z|` below 1e-4) by their Taylor series, so that there
//!   is no 0/0 and the derivative at 0 is exact;
//! - at the rotation angle pi (`w = 0`) `log` uses `atan2`, which is well conditioned there
//!   (`acos(w)` is not near `w = +-1`, `asin` not near `w = 0`).
//!
//! `log` maps the whole sphere onto the closed ball of radius pi: quaternions with `w < 0`
//! (rotations written the long way, half angle above pi/2) give `|log q| > pi/2`. Only
//! `q = [-1, 0, 0, 0]` has no axis; its log is `[pi, 0, 0]` (any axis would do).

use super::quaternion::Quat;

/// Below this norm of the vector part (or of `v`), the series are used. At 1e-4 the first
/// neglected term is below 1e-17 relative.
const SERIES_BELOW: f64 = 1e-4;

/// `exp(v) = (cos|v|, sin|v| v / |v|)`, a unit quaternion for every finite `v`.
#[inline]
pub fn exp(v: &[f64; 3]) -> Quat {
    let a2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let a = a2.sqrt();
    let (sinc, cos) = if a < SERIES_BELOW {
        // sin(a)/a = 1 - a^2/6 + a^4/120, cos(a) = 1 - a^2/2 + a^4/24
        (
            1.0 - a2 / 6.0 * (1.0 - a2 / 20.0),
            1.0 - a2 / 2.0 * (1.0 - a2 / 12.0),
        )
    } else {
        let (s, c) = a.sin_cos();
        (s / a, c)
    };
    [cos, sinc * v[0], sinc * v[1], sinc * v[2]]
}

/// `log(q) = n theta / 2` for a unit quaternion `q`, norm in `[0, pi]` (see the module docs).
#[inline]
pub fn log(q: &Quat) -> [f64; 3] {
    let [w, x, y, z] = *q;
    let s2 = x * x + y * y + z * z;
    let s = s2.sqrt();
    let scale = if s < SERIES_BELOW {
        if w > 0.0 {
            // atan(s/w)/s = (1/w) (1 - r^2/3 + r^4/5), r = s/w
            let r2 = s2 / (w * w);
            (1.0 - r2 / 3.0 * (1.0 - 0.6 * r2)) / w
        } else if s > 0.0 {
            // w near -1: the half angle is near pi, atan2 is exact enough here.
            s.atan2(w) / s
        } else {
            return [std::f64::consts::PI, 0.0, 0.0];
        }
    } else {
        s.atan2(w) / s
    };
    [scale * x, scale * y, scale * z]
}

/// `2 log(a conj(b))`: the rotation vector (rad) from `b` to `a` along the path through their
/// own hemisphere (the goal error of Ude et al. 2014 for `a = g`, `b = q`).
#[inline]
pub fn error(a: &Quat, b: &Quat) -> [f64; 3] {
    let l = log(&super::quaternion::mul(a, &super::quaternion::conj(b)));
    [2.0 * l[0], 2.0 * l[1], 2.0 * l[2]]
}

/// The rotation angle (rad, in `[0, pi]`) between the rotations `a` and `b`, whatever their signs.
pub fn angle_between(a: &Quat, b: &Quat) -> f64 {
    let d = super::quaternion::closest(a, b);
    let e = error(&d, b);
    (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
}
