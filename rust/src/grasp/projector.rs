//! The one numerical kernel of the grasp split: the projector onto the null space of a wide
//! matrix, orthogonal in a diagonal metric.

use nalgebra::DMatrix;

use crate::error::{Error, Result};

/// Singular values below `NULL_RTOL` times the largest count as zero.
pub(super) const NULL_RTOL: f64 = 1e-10;

/// The null space of `g` (`r x c`) in the metric `diag(metric)` (`c` positive weights).
pub(super) struct NullProjector {
    /// `P` (`c x c`): `P w` is the part of `w` with `g P w = 0`, and `w - P w` is
    /// metric-orthogonal to every null vector.
    pub(super) matrix: DMatrix<f64>,
    /// Dimension of the null space.
    pub(super) dim: usize,
}

impl NullProjector {
    /// With `S = diag(metric)^(1/2)`, the null space of `g` is `S^-1` times that of `g S^-1`,
    /// whose Euclidean projector is `I - V V^T` (`V`: right singular vectors of nonzero singular
    /// values). So `P = S^-1 (I - V V^T) S`.
    pub(super) fn new(g: &DMatrix<f64>, metric: &[f64]) -> Result<Self> {
        let c = g.ncols();
        debug_assert_eq!(metric.len(), c);
        let scale: Vec<f64> = metric.iter().map(|m| m.sqrt()).collect();
        let mut gs = g.clone();
        for (j, mut col) in gs.column_iter_mut().enumerate() {
            col /= scale[j];
        }
        let max_sweeps = 100 * (g.nrows() + c);
        let svd =
            nalgebra::SVD::try_new(gs, false, true, f64::EPSILON, max_sweeps).ok_or_else(|| {
                Error::invalid(
                    "points",
                    "a grip layout whose grasp matrix has a converging SVD",
                    "no convergence",
                )
            })?;
        let v_t = svd.v_t.as_ref().expect("v_t was requested");
        let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
        let mut matrix = DMatrix::identity(c, c);
        let mut rank = 0;
        for (k, &s) in svd.singular_values.iter().enumerate() {
            if s > NULL_RTOL * largest {
                rank += 1;
                let v = v_t.row(k);
                matrix -= v.transpose() * v;
            }
        }
        for i in 0..c {
            for j in 0..c {
                matrix[(i, j)] *= scale[j] / scale[i];
            }
        }
        Ok(NullProjector {
            matrix,
            dim: c - rank,
        })
    }
}
