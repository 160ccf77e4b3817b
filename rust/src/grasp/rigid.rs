//! Rigid grips: the internal part of the grip wrenches (forces and moments), and its named modes
//! for two grips. Derivations in the facade's docs (`mod.rs`).

use nalgebra::{DMatrix, Vector3};

use super::projector::NullProjector;
use super::{check_points, mat_vec_into};
use crate::error::{Error, Result};

/// N rigid grips on one object: the split of their wrenches into motion and internal parts.
///
/// Wrenches are flat, `6N` values: grip `k`'s force (N) at `6k..6k+3`, its moment about the grip
/// point (N m) at `6k+3..6k+6`, both what the object exerts on the grip, world frame.
#[derive(Debug, Clone)]
pub struct RigidGrasp {
    points: Vec<Vector3<f64>>,
    centroid: Vector3<f64>,
    length_scale: f64,
    projector: DMatrix<f64>,
    internal_dim: usize,
}

/// The split of grip wrenches: `motion + internal` is the input, bit for bit up to one rounding.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchSplit {
    /// The part that moves the object (`6N`, N and N m).
    pub motion: Vec<f64>,
    /// The internal part (`6N`): balanced among the grips, `G internal = 0`.
    pub internal: Vec<f64>,
}

/// The internal wrench of two rigid grips in its six modes (`u`: unit vector from grip 0 to
/// grip 1). Each mode's sign is stated for grip 0; grip 1 feels the opposite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairInternal {
    /// Axial force (N), positive = tension (the object pulls the grips toward each other):
    /// `(f0 - f1) . u / 2`, as the scene's `internal_force` (metric-independent).
    pub axial_force: f64,
    /// Twist (N m) about `u`: the moment the object exerts on grip 0 about `u`,
    /// `(m0 - m1) . u / 2` (metric-independent).
    pub twist: f64,
    /// Opposed bending moments (N m, perpendicular to `u`) on grip 0: `((m0 - m1) / 2)` without
    /// its `u` part (metric-independent).
    pub bending: Vector3<f64>,
    /// Opposed transverse forces (N, perpendicular to `u`) on grip 0, with the moments that
    /// balance them: `[(f0 - f1)_perp + (m0 + m1) x d / (2 L^2)] / (2 + |d|^2 / (2 L^2))`, `d` the
    /// vector from grip 0 to grip 1 -- the one mode that depends on the length scale `L`.
    pub shear: Vector3<f64>,
}

/// `r x` as a matrix.
fn skew(r: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

impl RigidGrasp {
    /// Rigid grips at `points` (m, world frame). `length_scale` (m) weighs moments against
    /// forces in the split (`|m| / L` counts like a force); `None` takes the RMS distance of the
    /// grips from their centroid (half the grip distance for two grips).
    ///
    /// # Errors
    /// Fewer than 2 or more than [`super::MAX_GRIPS`] points, non-finite or coinciding points, a
    /// non-positive or non-finite `length_scale`.
    pub fn new(points: &[Vector3<f64>], length_scale: Option<f64>) -> Result<Self> {
        let (centroid, rms) = check_points(points)?;
        let length_scale = match length_scale {
            Some(l) => crate::check::positive("length_scale", l)?,
            None => rms,
        };
        let mut grasp = RigidGrasp {
            points: points.to_vec(),
            centroid,
            length_scale,
            projector: DMatrix::zeros(0, 0),
            internal_dim: 0,
        };
        let metric: Vec<f64> = (0..6 * points.len())
            .map(|i| {
                if i % 6 < 3 {
                    1.0
                } else {
                    1.0 / (length_scale * length_scale)
                }
            })
            .collect();
        let p = NullProjector::new(&grasp.grasp_matrix(), &metric)?;
        grasp.projector = p.matrix;
        grasp.internal_dim = p.dim;
        Ok(grasp)
    }

    /// Number of grips N.
    pub fn n_grips(&self) -> usize {
        self.points.len()
    }

    /// The grip points (m).
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// The length scale `L` of the metric (m).
    pub fn length_scale(&self) -> f64 {
        self.length_scale
    }

    /// The centroid of the grips (m): the reference point of [`Self::grasp_matrix`] and
    /// [`Self::net_wrench`].
    pub fn centroid(&self) -> Vector3<f64> {
        self.centroid
    }

    /// Dimension of the internal wrenches: `6N - 6` for any non-degenerate layout (two grips
    /// included: rigid grips also resist the twist about their axis).
    pub fn internal_dim(&self) -> usize {
        self.internal_dim
    }

    /// The grasp matrix `G` (6 x 6N) about the centroid: `G w` = (net force, net moment).
    pub fn grasp_matrix(&self) -> DMatrix<f64> {
        let n = self.points.len();
        let mut g = DMatrix::zeros(6, 6 * n);
        for (k, p) in self.points.iter().enumerate() {
            let s = skew(&(p - self.centroid));
            for i in 0..3 {
                g[(i, 6 * k + i)] = 1.0;
                g[(3 + i, 6 * k + 3 + i)] = 1.0;
                for j in 0..3 {
                    g[(3 + i, 6 * k + j)] = s[(i, j)];
                }
            }
        }
        g
    }

    fn check_wrenches(&self, wrenches: &[f64]) -> Result<()> {
        crate::check::len("wrenches", wrenches, 6 * self.points.len())?;
        crate::check::all_bounded("wrenches", wrenches)
    }

    /// The net wrench about the centroid: `[F, M]` (N, N m).
    ///
    /// # Errors
    /// `wrenches` not of length `6N` or not finite.
    pub fn net_wrench(&self, wrenches: &[f64]) -> Result<[f64; 6]> {
        self.check_wrenches(wrenches)?;
        let mut f = Vector3::zeros();
        let mut m = Vector3::zeros();
        for (k, p) in self.points.iter().enumerate() {
            let fk = Vector3::from_column_slice(&wrenches[6 * k..6 * k + 3]);
            let mk = Vector3::from_column_slice(&wrenches[6 * k + 3..6 * k + 6]);
            f += fk;
            m += mk + (p - self.centroid).cross(&fk);
        }
        Ok([f.x, f.y, f.z, m.x, m.y, m.z])
    }

    /// The internal part of `wrenches` into `internal` (`6N`), without allocating: for the
    /// control loop.
    ///
    /// # Errors
    /// Wrong lengths or non-finite wrenches.
    pub fn internal_into(&self, wrenches: &[f64], internal: &mut [f64]) -> Result<()> {
        self.check_wrenches(wrenches)?;
        crate::check::len("internal", internal, wrenches.len())?;
        mat_vec_into(&self.projector, wrenches, internal);
        Ok(())
    }

    /// The split of `wrenches` into motion and internal parts.
    ///
    /// # Errors
    /// As [`Self::internal_into`].
    pub fn split(&self, wrenches: &[f64]) -> Result<WrenchSplit> {
        let mut internal = vec![0.0; wrenches.len()];
        self.internal_into(wrenches, &mut internal)?;
        let motion = wrenches.iter().zip(&internal).map(|(w, i)| w - i).collect();
        Ok(WrenchSplit { motion, internal })
    }

    /// The six internal modes of two rigid grips (see [`PairInternal`]).
    ///
    /// # Errors
    /// A grasp of more than two grips; wrenches as [`Self::internal_into`].
    pub fn pair_internal(&self, wrenches: &[f64]) -> Result<PairInternal> {
        if self.points.len() != 2 {
            return Err(Error::invalid(
                "grasp",
                "a grasp of two grips (pair_internal names the modes of a pair)",
                format!("{} grips", self.points.len()),
            ));
        }
        let mut w = [0.0; 12];
        self.internal_into(wrenches, &mut w)?;
        let u = (self.points[1] - self.points[0]).normalize();
        let f0 = Vector3::new(w[0], w[1], w[2]);
        let m0 = Vector3::new(w[3], w[4], w[5]);
        let m1 = Vector3::new(w[9], w[10], w[11]);
        let perp = |v: Vector3<f64>| v - u * v.dot(&u);
        Ok(PairInternal {
            axial_force: f0.dot(&u),
            twist: m0.dot(&u),
            bending: perp((m0 - m1) / 2.0),
            shear: perp(f0),
        })
    }
}
