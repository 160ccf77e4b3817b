//! Point grips (forces only): the internal forces as tensions along the edges of the grip
//! framework. Derivations in the facade's docs (`mod.rs`).

use nalgebra::{DMatrix, Vector3};

use super::projector::{NullProjector, NULL_RTOL};
use super::{check_points, mat_vec_into};
use crate::error::{Error, Result};

/// N point grips on one object: the split of their forces into the motion part, the internal
/// part, and the internal part as a tension per edge of the grip graph.
///
/// Forces are flat, `3N` values (N): what the object exerts on grip `k` at `3k..3k+3`.
#[derive(Debug, Clone)]
pub struct PointGrasp {
    points: Vec<Vector3<f64>>,
    edges: Vec<(usize, usize)>,
    projector: DMatrix<f64>,
    internal_dim: usize,
    /// `U` (`3N x E`): column `e` of edge `(i, j)` holds `u_ij = (p_j - p_i)/|p_j - p_i|` at grip
    /// `i` and `-u_ij` at grip `j`: the grip forces of a unit tension.
    edge_forces: DMatrix<f64>,
    /// `U^+` (`E x 3N`), the pseudo-inverse: minimum-norm tensions.
    tension_map: DMatrix<f64>,
    edge_rank: usize,
}

/// The split of point-grip forces. `motion + internal` is the input up to one rounding, and
/// `U tensions + residual = internal`.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceSplit {
    /// The part that moves the object (`3N`, N).
    pub motion: Vec<f64>,
    /// The internal part (`3N`, N): zero net force and zero net moment.
    pub internal: Vec<f64>,
    /// Tension per edge (N), in the order of [`PointGrasp::edges`]; positive = the object pulls
    /// the edge's grips toward each other. The minimum-norm solution where it is not unique.
    pub tensions: Vec<f64>,
    /// The internal forces no tension reaches (`3N`, N): zero unless
    /// [`PointGrasp::tensions_span`] is false (grips in one plane, N >= 4, forces across it).
    pub residual: Vec<f64>,
}

impl PointGrasp {
    /// Point grips at `points` (m) with the grip graph `edges` (pairs of grip indices); `None`
    /// takes every pair `(i, j)`, `i < j`, in lexicographic order.
    ///
    /// # Errors
    /// Points as [`super::RigidGrasp::new`]; an edge with an index out of range, a loop `(i, i)`,
    /// a repeated edge, or no edge at all.
    pub fn new(points: &[Vector3<f64>], edges: Option<&[(usize, usize)]>) -> Result<Self> {
        check_points(points)?;
        let n = points.len();
        let edges: Vec<(usize, usize)> = match edges {
            Some(e) => check_edges(e, n)?,
            None => (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .collect(),
        };
        let centroid = points.iter().sum::<Vector3<f64>>() / n as f64;
        let mut g = DMatrix::zeros(6, 3 * n);
        for (k, p) in points.iter().enumerate() {
            let r = p - centroid;
            for i in 0..3 {
                g[(i, 3 * k + i)] = 1.0;
            }
            // Rows 3..6: r x f.
            g[(3, 3 * k + 1)] = -r.z;
            g[(3, 3 * k + 2)] = r.y;
            g[(4, 3 * k)] = r.z;
            g[(4, 3 * k + 2)] = -r.x;
            g[(5, 3 * k)] = -r.y;
            g[(5, 3 * k + 1)] = r.x;
        }
        let projector = NullProjector::new(&g, &vec![1.0; 3 * n])?;
        let mut edge_forces = DMatrix::zeros(3 * n, edges.len());
        for (e, &(i, j)) in edges.iter().enumerate() {
            let u = (points[j] - points[i]).normalize();
            for a in 0..3 {
                edge_forces[(3 * i + a, e)] = u[a];
                edge_forces[(3 * j + a, e)] = -u[a];
            }
        }
        let max_sweeps = 100 * (3 * n + edges.len());
        let svd = nalgebra::SVD::try_new(edge_forces.clone(), true, true, f64::EPSILON, max_sweeps)
            .ok_or_else(|| {
                Error::invalid(
                    "points",
                    "a grip framework whose edge matrix has a converging SVD",
                    "no convergence",
                )
            })?;
        let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
        let eps = NULL_RTOL * largest;
        let edge_rank = svd.singular_values.iter().filter(|&&s| s > eps).count();
        let tension_map = svd.pseudo_inverse(eps).map_err(|why| {
            Error::invalid("points", "a grip framework with a pseudo-inverse", why)
        })?;
        Ok(PointGrasp {
            points: points.to_vec(),
            edges,
            projector: projector.matrix,
            internal_dim: projector.dim,
            edge_forces,
            tension_map,
            edge_rank,
        })
    }

    /// Number of grips N.
    pub fn n_grips(&self) -> usize {
        self.points.len()
    }

    /// The grip points (m).
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// The edges of the grip graph, in the order of [`ForceSplit::tensions`].
    pub fn edges(&self) -> &[(usize, usize)] {
        &self.edges
    }

    /// Dimension of the internal forces: `3N - 6` for grips in general position, 1 for two grips
    /// (and `3N - 5` for any collinear layout).
    pub fn internal_dim(&self) -> usize {
        self.internal_dim
    }

    /// Whether the tensions are unique (the edge forces are independent: N <= 4 in general
    /// position with every pair an edge, or a graph with no redundant edge).
    pub fn tensions_unique(&self) -> bool {
        self.edge_rank == self.edges.len()
    }

    /// Whether every internal force is a combination of edge tensions (false for grips in one
    /// plane with N >= 4, or a graph that is not rigid).
    pub fn tensions_span(&self) -> bool {
        self.edge_rank == self.internal_dim
    }

    /// A split of the right sizes, all zero: the buffer for [`Self::split_into`].
    pub fn zero_split(&self) -> ForceSplit {
        let len = 3 * self.points.len();
        ForceSplit {
            motion: vec![0.0; len],
            internal: vec![0.0; len],
            tensions: vec![0.0; self.edges.len()],
            residual: vec![0.0; len],
        }
    }

    /// The split of `forces` into `out` (made by [`Self::zero_split`]), without allocating.
    ///
    /// # Errors
    /// `forces` not of length `3N` or not finite; `out` of another grasp's sizes.
    pub fn split_into(&self, forces: &[f64], out: &mut ForceSplit) -> Result<()> {
        let len = 3 * self.points.len();
        crate::check::len("forces", forces, len)?;
        crate::check::all_bounded("forces", forces)?;
        if out.motion.len() != len
            || out.internal.len() != len
            || out.residual.len() != len
            || out.tensions.len() != self.edges.len()
        {
            return Err(Error::invalid(
                "out",
                format!(
                    "a split of {len} forces and {} tensions (PointGrasp::zero_split)",
                    self.edges.len()
                ),
                format!(
                    "{} forces and {} tensions",
                    out.internal.len(),
                    out.tensions.len()
                ),
            ));
        }
        mat_vec_into(&self.projector, forces, &mut out.internal);
        mat_vec_into(&self.tension_map, &out.internal, &mut out.tensions);
        mat_vec_into(&self.edge_forces, &out.tensions, &mut out.residual);
        for k in 0..len {
            out.motion[k] = forces[k] - out.internal[k];
            out.residual[k] = out.internal[k] - out.residual[k];
        }
        Ok(())
    }

    /// The split of `forces` (see [`ForceSplit`]).
    ///
    /// # Errors
    /// As [`Self::split_into`].
    pub fn split(&self, forces: &[f64]) -> Result<ForceSplit> {
        let mut out = self.zero_split();
        self.split_into(forces, &mut out)?;
        Ok(out)
    }
}

fn check_edges(edges: &[(usize, usize)], n: usize) -> Result<Vec<(usize, usize)>> {
    if edges.is_empty() {
        return Err(Error::invalid("edges", "at least one edge", "none"));
    }
    let mut seen = std::collections::BTreeSet::new();
    for (k, &(i, j)) in edges.iter().enumerate() {
        if i >= n || j >= n || i == j {
            return Err(Error::invalid(
                format!("edges[{k}]"),
                format!("two different grip indices below {n}"),
                format!("({i}, {j})"),
            ));
        }
        if !seen.insert((i.min(j), i.max(j))) {
            return Err(Error::invalid(
                format!("edges[{k}]"),
                "each pair of grips once",
                format!("({i}, {j}) again"),
            ));
        }
    }
    Ok(edges.to_vec())
}
