//! `RigidGrasp` and `PointGrasp`: conversion around [`crate::grasp`], no math.
//!
//! Grip points cross as `(N, 3)` arrays, wrenches as `(N, 6)` (force then moment per grip) and
//! forces as `(N, 3)`; the core's flat vectors are row-major copies of them.

use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::conv;
use crate::grasp as core;

fn points(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Vector3<f64>>> {
    let (v, _, _) = conv::finite_matrix(obj, "points", None, Some(3))?;
    Ok(v.chunks(3).map(Vector3::from_column_slice).collect())
}

fn points_array<'py>(py: Python<'py>, p: &[Vector3<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = p.iter().flat_map(|x| [x.x, x.y, x.z]).collect();
    Ok(conv::to_array2(py, flat, p.len(), 3)?.into_any())
}

/// Rigid grips on one object: the split of their wrenches into the part that moves the object
/// and the internal part that only stresses it (grasp-matrix null space; see the docs of
/// ``coopdmp.grasp`` in the Rust crate for the derivation).
///
/// Parameters
/// ----------
/// points : array_like, shape (N, 3)
///     Grip points (m, world frame), 2 <= N <= 64, pairwise distinct.
/// length_scale : float, optional
///     L (m): moments count like forces of ``|m| / L`` in the split. Default: the RMS distance of
///     the grips from their centroid (half the grip distance for two grips). Only the shear modes
///     depend on it.
///
/// Raises
/// ------
/// InvalidArgumentError
///     Points of another shape, non-finite, too few or too many, or two of them coincident; a
///     ``length_scale`` that is not finite and > 0.
///
/// Wrenches are ``(N, 6)``: per grip the force (N) and the moment about the grip point (N m)
/// that the object exerts on the grip, world frame.
#[pyclass(frozen, module = "coopdmp._core", name = "RigidGrasp")]
pub struct PyRigidGrasp {
    inner: core::RigidGrasp,
}

impl PyRigidGrasp {
    fn wrenches(&self, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let n = self.inner.n_grips();
        Ok(conv::finite_matrix(obj, "wrenches", Some(n), Some(6))?.0)
    }
}

#[pymethods]
impl PyRigidGrasp {
    #[new]
    #[pyo3(signature = (points, length_scale = None))]
    fn new(
        points: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::length_scale)] length_scale: Option<f64>,
    ) -> PyResult<Self> {
        Ok(PyRigidGrasp {
            inner: core::RigidGrasp::new(&self::points(points)?, length_scale)?,
        })
    }

    /// Number of grips N.
    #[getter]
    fn n_grips(&self) -> usize {
        self.inner.n_grips()
    }

    /// The grip points (m), shape (N, 3).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        points_array(py, self.inner.points())
    }

    /// The length scale L of the split's metric (m).
    #[getter]
    fn length_scale(&self) -> f64 {
        self.inner.length_scale()
    }

    /// The grips' centroid (m), the reference point of :meth:`grasp_matrix` and
    /// :meth:`net_wrench`.
    #[getter]
    fn centroid<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        conv::to_array1(py, self.inner.centroid().as_slice()).into_any()
    }

    /// Dimension of the internal wrenches, 6N - 6.
    #[getter]
    fn internal_dim(&self) -> usize {
        self.inner.internal_dim()
    }

    /// The grasp matrix G (6, 6N) about the centroid: ``G @ wrenches.ravel()`` is the net force
    /// and moment.
    fn grasp_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = self.inner.grasp_matrix();
        let flat: Vec<f64> = g
            .row_iter()
            .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
            .collect();
        Ok(conv::to_array2(py, flat, g.nrows(), g.ncols())?.into_any())
    }

    /// Net force and moment of the grips' wrenches about the centroid.
    ///
    /// Parameters
    /// ----------
    /// wrenches : array_like, shape (N, 6)
    ///     Per grip the force (N) and the moment about the grip point (N m), finite.
    ///
    /// Returns
    /// -------
    /// ndarray, shape (6,)
    ///     Net force (N), then net moment about the centroid (N m).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Wrenches of another shape or with a non-finite entry.
    fn net_wrench<'py>(
        &self,
        py: Python<'py>,
        wrenches: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let w = self.inner.net_wrench(&self.wrenches(wrenches)?)?;
        Ok(conv::to_array1(py, &w).into_any())
    }

    /// Split the grips' wrenches into the part that moves the object and the internal part.
    ///
    /// Parameters
    /// ----------
    /// wrenches : array_like, shape (N, 6)
    ///     Per grip the force (N) and the moment about the grip point (N m), finite.
    ///
    /// Returns
    /// -------
    /// motion, internal : ndarray, shape (N, 6)
    ///     ``motion + internal`` is the input; ``internal`` has zero net force and moment.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Wrenches of another shape or with a non-finite entry.
    fn split<'py>(
        &self,
        py: Python<'py>,
        wrenches: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let s = self.inner.split(&self.wrenches(wrenches)?)?;
        let n = self.inner.n_grips();
        let motion = conv::to_array2(py, s.motion, n, 6)?;
        let internal = conv::to_array2(py, s.internal, n, 6)?;
        PyTuple::new(py, [motion, internal])
    }

    /// The six internal modes of the wrenches of two grips.
    ///
    /// Parameters
    /// ----------
    /// wrenches : array_like, shape (2, 6)
    ///     Per grip the force (N) and the moment about the grip point (N m), finite.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``axial_force`` (float, N, > 0 = tension, the scene's ``internal_force``), ``twist``
    ///     (float, N m about the axis from grip 0 to grip 1, on grip 0), ``bending`` (shape (3,),
    ///     N m) and ``shear`` (shape (3,), N), both on grip 0 and perpendicular to the axis.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A grasp of more than two grips, or wrenches of another shape or non-finite.
    fn pair_internal<'py>(
        &self,
        py: Python<'py>,
        wrenches: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner.pair_internal(&self.wrenches(wrenches)?)?;
        let d = PyDict::new(py);
        d.set_item("axial_force", m.axial_force)?;
        d.set_item("twist", m.twist)?;
        d.set_item("bending", conv::to_array1(py, m.bending.as_slice()))?;
        d.set_item("shear", conv::to_array1(py, m.shear.as_slice()))?;
        Ok(d)
    }

    /// What rebuilds this grasp: ``{"points": (N, 3), "length_scale": L}``.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("points", points_array(py, self.inner.points())?)?;
        d.set_item("length_scale", self.inner.length_scale())?;
        Ok(d)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let args = (
            points_array(py, me.inner.points())?,
            me.inner.length_scale(),
        );
        PyTuple::new(
            py,
            [
                slf.get_type().into_any(),
                args.into_pyobject(py)?.into_any(),
            ],
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "RigidGrasp(n_grips={}, length_scale={})",
            self.inner.n_grips(),
            self.inner.length_scale()
        )
    }
}

/// Point grips (forces only, rotationally free) on one object: the split of their forces into
/// the part that moves the object, the internal part, and that part as a tension per edge of
/// the grip graph.
///
/// Parameters
/// ----------
/// points : array_like, shape (N, 3)
///     Grip points (m, world frame), 2 <= N <= 64, pairwise distinct.
/// edges : sequence of (int, int), optional
///     The grip graph. Default: every pair ``(i, j)``, ``i < j``, in lexicographic order.
///
/// Raises
/// ------
/// InvalidArgumentError
///     Points of another shape, non-finite, too few or too many, or two of them coincident;
///     no edge, an edge naming a grip twice or beyond N, or an edge given twice.
///
/// Forces are ``(N, 3)``: what the object exerts on each grip (N), world frame. Tensions are
/// unique for up to four grips in general position; beyond, the least-norm tensions are given
/// (:attr:`tensions_unique`). Grips in one plane with N >= 4 have internal forces across the
/// plane that no tension reaches: they come back as ``residual`` (:attr:`tensions_span`).
#[pyclass(frozen, module = "coopdmp._core", name = "PointGrasp")]
pub struct PyPointGrasp {
    inner: core::PointGrasp,
}

#[pymethods]
impl PyPointGrasp {
    #[new]
    #[pyo3(signature = (points, edges = None))]
    fn new(points: &Bound<'_, PyAny>, edges: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let p = self::points(points)?;
        let e = edges.map(super::formation::pairs).transpose()?;
        Ok(PyPointGrasp {
            inner: core::PointGrasp::new(&p, e.as_deref())?,
        })
    }

    /// Number of grips N.
    #[getter]
    fn n_grips(&self) -> usize {
        self.inner.n_grips()
    }

    /// The grip points (m), shape (N, 3).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        points_array(py, self.inner.points())
    }

    /// The grip graph's edges, in the order of the tensions.
    #[getter]
    fn edges(&self) -> Vec<(usize, usize)> {
        self.inner.edges().to_vec()
    }

    /// Dimension of the internal forces (3N - 6 in general position, 1 for two grips).
    #[getter]
    fn internal_dim(&self) -> usize {
        self.inner.internal_dim()
    }

    /// Whether the tensions are unique.
    #[getter]
    fn tensions_unique(&self) -> bool {
        self.inner.tensions_unique()
    }

    /// Whether every internal force is a combination of edge tensions.
    #[getter]
    fn tensions_span(&self) -> bool {
        self.inner.tensions_span()
    }

    /// Split the grips' forces into motion, internal and edge tensions.
    ///
    /// Parameters
    /// ----------
    /// forces : array_like, shape (N, 3)
    ///     What the object exerts on each grip (N, world frame), finite.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``motion``, ``internal`` and ``residual`` (each shape (N, 3), N; ``motion +
    ///     internal`` is the input, ``residual`` the internal part no tension reaches) and
    ///     ``tensions`` (shape (E,), N, in the order of :attr:`edges`; positive = the object
    ///     pulls the edge's grips together).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Forces of another shape or with a non-finite entry.
    fn split<'py>(
        &self,
        py: Python<'py>,
        forces: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.inner.n_grips();
        let (f, _, _) = conv::finite_matrix(forces, "forces", Some(n), Some(3))?;
        let s = self.inner.split(&f)?;
        let d = PyDict::new(py);
        d.set_item("motion", conv::to_array2(py, s.motion, n, 3)?)?;
        d.set_item("internal", conv::to_array2(py, s.internal, n, 3)?)?;
        d.set_item("tensions", conv::to_array1(py, &s.tensions))?;
        d.set_item("residual", conv::to_array2(py, s.residual, n, 3)?)?;
        Ok(d)
    }

    /// What rebuilds this grasp: ``{"points": (N, 3), "edges": [(i, j), ...]}``.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("points", points_array(py, self.inner.points())?)?;
        d.set_item("edges", self.inner.edges().to_vec())?;
        Ok(d)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let args = (
            points_array(py, me.inner.points())?,
            me.inner.edges().to_vec(),
        );
        PyTuple::new(
            py,
            [
                slf.get_type().into_any(),
                args.into_pyobject(py)?.into_any(),
            ],
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "PointGrasp(n_grips={}, n_edges={})",
            self.inner.n_grips(),
            self.inner.edges().len()
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRigidGrasp>()?;
    m.add_class::<PyPointGrasp>()?;
    Ok(())
}
