//! Grasps: how the wrenches at N grips on one rigid object split into the part that moves the
//! object and the internal part that only stresses it (paper Section IV measures the internal
//! force of a beam held by two robots; this module does it for any number of grips, with or
//! without moments).
//!
//! Convention (the scene's, [`crate::scene::Record::grip_force`]): the wrench of grip `k` is
//! what the *object exerts on grip `k`*, force `f_k` (N) then moment `m_k` (N m) about the grip
//! point `p_k` (m), world frame. The split is linear, so wrenches of the other sign split the
//! same way with every part negated.
//!
//! - The grasp matrix `G` (6 x 6N) maps the grip wrenches to their resultant about a reference
//!   point `c`: `F = sum f_k`, `M = sum m_k + (p_k - c) x f_k`. Internal wrenches are those with
//!   `G w = 0`: they balance among themselves and do not move the object.
//! - [`RigidGrasp`] (`rigid.rs`): rigid grips (forces and moments). The internal part is the
//!   projection of `w` onto the null space of `G`, orthogonal in the metric
//!   `<w, w'> = sum f_k . f'_k + m_k . m'_k / L^2` with a length scale `L` (m). The null space
//!   does not depend on the reference point (moving `c` multiplies `G` by an invertible matrix
//!   from the left), so neither does the internal part; it depends on the metric, i.e. on `L`
//!   (Walker, Freeman, Marcus, IJRR 1991 and Erhart, Hirche, IEEE T-RO 2015 discuss this choice).
//!   We take `L` = the RMS distance of the grips from their centroid unless told otherwise. For
//!   two grips, [`PairInternal`] names the six internal modes: the axial force (the squeeze the
//!   scene has always reported), the twist about the axis and the two bending moments (all three
//!   independent of `L`), and the two shear forces (the only part that depends on `L`).
//! - [`PointGrasp`] (`point.rs`): point grips (forces only, the rotationally free grips of the
//!   paper's scene). The internal forces are spanned by the transposed rigidity matrix of the
//!   grip framework: a tension `t_ij` per edge pulls grips `i` and `j` toward each other along
//!   their line. With N grips in general position in 3-D there are `3N - 6` independent internal
//!   forces and `N(N-1)/2` edges: the tensions are unique for N <= 4 and, for N >= 5, we report
//!   the minimum-norm tensions that recombine to the internal forces. Grips in one plane with
//!   N >= 4 have internal forces across the plane that no tension reaches; those are reported as
//!   the residual.
//!
//! ```
//! use coopdmp::grasp::PointGrasp;
//! use nalgebra::Vector3;
//!
//! // A triangle of grips 0.5 m apart; the object pulls each grip toward the centre by 1 N.
//! let h = 0.5 * 3f64.sqrt() / 2.0;
//! let p = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.5, 0.0, 0.0), Vector3::new(0.25, h, 0.0)];
//! let grasp = PointGrasp::new(&p, None)?;
//! let c = (p[0] + p[1] + p[2]) / 3.0;
//! let forces: Vec<f64> = p.iter().flat_map(|pk| (c - pk).normalize().iter().copied().collect::<Vec<_>>()).collect();
//! let split = grasp.split(&forces)?;
//! // Each edge carries 1 / sqrt(3) N of tension; nothing moves the object.
//! for t in &split.tensions {
//!     assert!((t - 1.0 / 3f64.sqrt()).abs() < 1e-12);
//! }
//! assert!(split.motion.iter().all(|v| v.abs() < 1e-12));
//! # Ok::<(), coopdmp::Error>(())
//! ```

mod point;
mod projector;
mod rigid;

pub use point::{ForceSplit, PointGrasp};
pub use rigid::{PairInternal, RigidGrasp, WrenchSplit};

/// Most grips one grasp takes: its projector is a dense `6N x 6N` matrix.
pub const MAX_GRIPS: usize = 64;

/// Two grips closer than `GRIP_GAP_RTOL` times the RMS distance of all grips from their centroid
/// count as one point, and the layout is refused: the split of their forces is ill-conditioned
/// (the condition number of the grasp matrix grows as the inverse of the gap).
pub const GRIP_GAP_RTOL: f64 = 1e-6;

use nalgebra::Vector3;

use crate::error::{Error, Result};

/// Checks a grip layout: 2 to [`MAX_GRIPS`] finite points, no two closer than
/// [`GRIP_GAP_RTOL`] times the layout's RMS size. Returns the centroid and the
/// RMS distance from it (m).
fn check_points(points: &[Vector3<f64>]) -> Result<(Vector3<f64>, f64)> {
    if points.len() < 2 || points.len() > MAX_GRIPS {
        return Err(Error::invalid(
            "points",
            format!("2 to {MAX_GRIPS} grip points"),
            format!("{} points", points.len()),
        ));
    }
    for (k, p) in points.iter().enumerate() {
        crate::check::all_bounded(&format!("points[{k}]"), p.as_slice())?;
    }
    let n = points.len() as f64;
    let centroid = points.iter().sum::<Vector3<f64>>() / n;
    let rms = (points
        .iter()
        .map(|p| (p - centroid).norm_squared())
        .sum::<f64>()
        / n)
        .sqrt();
    let min_gap = GRIP_GAP_RTOL * rms;
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            let gap = (points[i] - points[j]).norm();
            if gap <= min_gap {
                return Err(Error::invalid(
                    format!("points[{i}], points[{j}]"),
                    "distinct grip points",
                    format!("{gap:e} m apart"),
                ));
            }
        }
    }
    Ok((centroid, rms))
}

/// `out = m * x` for a dense matrix and slices, without allocating.
///
/// Column by column over the matrix's column-major storage: each `out[i]` adds its terms in
/// column order (the same bits as a column iterator), while the inner loop over a contiguous
/// column vectorises; a column view iterator cost about 15 instructions per term (the scene's
/// tension split runs three of these every step).
fn mat_vec_into(m: &nalgebra::DMatrix<f64>, x: &[f64], out: &mut [f64]) {
    debug_assert_eq!(m.ncols(), x.len());
    debug_assert_eq!(m.nrows(), out.len());
    out.fill(0.0);
    if out.is_empty() {
        return;
    }
    for (col, &xc) in m.as_slice().chunks_exact(out.len()).zip(x) {
        if xc != 0.0 {
            for (o, &a) in out.iter_mut().zip(col) {
                *o += a * xc;
            }
        }
    }
}
