//! The carried plate of a scene with three or more carriers: a flat polygonal prism, uniform or
//! with a given inertia, held at N >= 3 grip points of its plane through rotationally free
//! (spherical) grips, as the beam is held at its two ends (Section IV-D, generalised).
//!
//! Geometry in the *plate frame*: the outline's plane is `z = 0`, `x` and `y` as the vertices
//! give them. The rigid body that carries the plate uses its *body frame*: the origin at the
//! area centroid (the centre of mass of a uniform plate) and the axes the principal axes of
//! inertia (the plate frame turned about `z`, since `z` is principal for any flat prism).
//!
//! Mass properties of a uniform polygonal prism of mass `m`, thickness `h`, area `A` (the
//! standard polygon area moments from Green's theorem, sums over the edges `(i, i + 1)` with
//! `c_i = x_i y_{i+1} - x_{i+1} y_i`):
//!
//! ```text
//! A      = 1/2  sum c_i
//! C      = 1/(6A) sum (p_i + p_{i+1}) c_i                     area centroid
//! S_yy   = 1/12 sum (y_i² + y_i y_{i+1} + y_{i+1}²) c_i - A C_y²       (int y² dA about C)
//! S_xx   = 1/12 sum (x_i² + x_i x_{i+1} + x_{i+1}²) c_i - A C_x²
//! S_xy   = 1/24 sum (x_i y_{i+1} + 2 x_i y_i + 2 x_{i+1} y_{i+1} + x_{i+1} y_i) c_i - A C_x C_y
//! I      = m [ S_yy/A + h²/12,  -S_xy/A,          0
//!              -S_xy/A,          S_xx/A + h²/12,  0
//!              0,                0,               (S_xx + S_yy)/A ]
//! ```
//!
//! An equilateral triangle of side `s` gets `I_zz = m s² / 12` (the unit test below).

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::error::{check, Error, Result};

/// A flat plate of polygonal outline (see the module docs for the frames and the inertia).
#[derive(Debug, Clone, PartialEq)]
pub struct PlateConfig {
    /// The outline's vertices in the plate plane (m, plate frame `x`, `y`), in order around it
    /// (either sense), a simple polygon of at least 3 vertices.
    /// [`PlateConfig::regular`] makes a regular polygon.
    pub vertices: Vec<[f64; 2]>,
    /// Thickness (m), centred on the plane; only enters the inertia about the in-plane axes.
    /// Typical 0.01 m.
    pub thickness: f64,
    /// Mass (kg). Its weight `m g` is what the grips carry when gravity is on. Typical 2 kg.
    pub mass: f64,
    /// Where the carriers hold the plate (m, plate frame `x`, `y`), one per carrier, in the
    /// carriers' order; at least 3 and not all on one line. `None` takes the vertices.
    pub grips: Option<Vec<[f64; 2]>>,
    /// The inertia tensor about the area centroid (kg m², plate frame axes), symmetric positive
    /// definite with `z` principal (zero `xz`, `yz` entries); `None` takes the uniform prism's.
    pub inertia: Option<Matrix3<f64>>,
}

impl Default for PlateConfig {
    /// The issue's plate: an equilateral triangle of 0.5 m sides, 2 kg, 1 cm thick, held at its
    /// corners.
    fn default() -> Self {
        Self::regular(3, 0.5, 2.0, 0.01)
    }
}

/// The plate as the rigid body sees it: its mass, principal moments and the grips in the body
/// frame (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlateBody {
    /// Mass (kg).
    pub(crate) mass: f64,
    /// Principal moments of inertia (kg m²) about the body axes.
    pub(crate) principal_inertia: Vector3<f64>,
    /// Grip points in the body frame (m).
    pub(crate) grips: Vec<Vector3<f64>>,
}

/// Polygon area moments about the plate frame's origin: `(A, int x dA, int y dA, int x² dA,
/// int y² dA, int xy dA)`, signed by the vertices' sense.
fn area_moments(v: &[[f64; 2]]) -> [f64; 6] {
    let mut m = [0.0; 6];
    for i in 0..v.len() {
        let [x0, y0] = v[i];
        let [x1, y1] = v[(i + 1) % v.len()];
        let c = x0 * y1 - x1 * y0;
        m[0] += c / 2.0;
        m[1] += (x0 + x1) * c / 6.0;
        m[2] += (y0 + y1) * c / 6.0;
        m[3] += (x0 * x0 + x0 * x1 + x1 * x1) * c / 12.0;
        m[4] += (y0 * y0 + y0 * y1 + y1 * y1) * c / 12.0;
        m[5] += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * c / 24.0;
    }
    m
}

impl PlateConfig {
    /// A regular polygon of `sides` sides of `side` m, `mass` kg, `thickness` m, one vertex on
    /// the plate frame's `+y` axis and its centre at the origin, held at its vertices.
    pub fn regular(sides: usize, side: f64, mass: f64, thickness: f64) -> Self {
        let n = sides.max(1) as f64;
        let radius = side / (2.0 * (std::f64::consts::PI / n).sin());
        let vertices = (0..sides)
            .map(|k| {
                let a = std::f64::consts::FRAC_PI_2 + 2.0 * std::f64::consts::PI * k as f64 / n;
                [radius * a.cos(), radius * a.sin()]
            })
            .collect();
        Self {
            vertices,
            thickness,
            mass,
            grips: None,
            inertia: None,
        }
    }

    /// The grip points in the plate frame (m): `grips`, else the vertices.
    pub fn grip_points(&self) -> &[[f64; 2]] {
        self.grips.as_deref().unwrap_or(&self.vertices)
    }

    /// Number of grips, the number of carriers this plate needs.
    pub fn n_grips(&self) -> usize {
        self.grip_points().len()
    }

    /// Checks every field; the error names the first bad one (`plate.vertices[2]`,
    /// `plate.mass`, ...).
    pub fn validate(&self) -> Result<()> {
        if self.vertices.len() < 3 {
            return Err(Error::invalid(
                "plate.vertices",
                "at least 3 vertices",
                self.vertices.len(),
            ));
        }
        for (k, v) in self.vertices.iter().enumerate() {
            check::all_bounded(&format!("plate.vertices[{k}]"), v)?;
        }
        check::positive("plate.thickness", self.thickness)?;
        check::mass("plate.mass", self.mass)?;
        let m = area_moments(&self.vertices);
        let size = self
            .vertices
            .iter()
            .map(|v| v[0].abs().max(v[1].abs()))
            .fold(0.0, f64::max);
        // NaN areas fail the comparison and are refused too.
        if m[0].abs().partial_cmp(&(1e-9 * size * size)) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::invalid(
                "plate.vertices",
                "a polygon of non-zero area",
                format!("area {:e} m²", m[0].abs()),
            ));
        }
        let grips = self.grip_points();
        if grips.len() < 3 {
            return Err(Error::invalid(
                "plate.grips",
                "at least 3 grip points (two carriers hold a beam)",
                grips.len(),
            ));
        }
        for (k, g) in grips.iter().enumerate() {
            check::all_bounded(&format!("plate.grips[{k}]"), g)?;
        }
        let p: Vec<Vector2<f64>> = grips.iter().map(|g| Vector2::new(g[0], g[1])).collect();
        let spread = p.iter().map(|q| (q - p[0]).norm()).fold(0.0, f64::max);
        let area = (1..p.len())
            .flat_map(|i| (i + 1..p.len()).map(move |j| (i, j)))
            .map(|(i, j)| (p[i] - p[0]).perp(&(p[j] - p[0])).abs())
            .fold(0.0, f64::max);
        if area.partial_cmp(&(1e-6 * spread * spread)) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::invalid(
                "plate.grips",
                "grip points not all on one line (a line of grips cannot hold a plate's tilt)",
                "collinear points",
            ));
        }
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                if (p[i] - p[j]).norm() <= 1e-6 * spread {
                    return Err(Error::invalid(
                        format!("plate.grips[{i}], plate.grips[{j}]"),
                        "distinct grip points",
                        "the same point",
                    ));
                }
            }
        }
        if let Some(inertia) = &self.inertia {
            check::all_bounded("plate.inertia", inertia.as_slice())?;
            let symmetric = (inertia - inertia.transpose()).abs().max() <= 1e-12 * inertia.norm();
            let z_principal = inertia[(0, 2)] == 0.0 && inertia[(1, 2)] == 0.0;
            let spd = inertia.cholesky().is_some();
            if !(symmetric && z_principal && spd) {
                return Err(Error::invalid(
                    "plate.inertia",
                    "a symmetric positive definite 3 x 3 tensor with zero xz and yz entries",
                    format!("{:?}", inertia.as_slice()),
                ));
            }
        }
        Ok(())
    }

    /// Area centroid of the outline (m, plate frame).
    pub fn centroid(&self) -> Vector2<f64> {
        let m = area_moments(&self.vertices);
        Vector2::new(m[1] / m[0], m[2] / m[0])
    }

    /// The inertia tensor about the area centroid (kg m², plate frame): `inertia`, else the
    /// uniform prism's (module docs).
    pub fn inertia_tensor(&self) -> Matrix3<f64> {
        if let Some(inertia) = self.inertia {
            return inertia;
        }
        let [a, sx, sy, sxx, syy, sxy] = area_moments(&self.vertices);
        let (cx, cy) = (sx / a, sy / a);
        let (sxx, syy, sxy) = (sxx - a * cx * cx, syy - a * cy * cy, sxy - a * cx * cy);
        let (m, h2) = (self.mass, self.thickness * self.thickness / 12.0);
        Matrix3::new(
            m * (syy / a + h2),
            -m * sxy / a,
            0.0,
            -m * sxy / a,
            m * (sxx / a + h2),
            0.0,
            0.0,
            0.0,
            m * (sxx + syy) / a,
        )
    }

    /// The grips where a plate of this shape lies flat (plate frame `x`, `y` = world `x`, `y`)
    /// with its area centroid at `center` (m): a start for [`super::SceneConfig::with_plate`].
    pub fn grip_positions(&self, center: &Vector3<f64>) -> Vec<Vector3<f64>> {
        let c = self.centroid();
        self.grip_points()
            .iter()
            .map(|g| center + Vector3::new(g[0] - c.x, g[1] - c.y, 0.0))
            .collect()
    }

    /// Mass, principal moments and body-frame grips (call after [`Self::validate`]). The body
    /// axes are the plate frame's turned about `z` by `phi`, `tan 2 phi = 2 I_xy / (I_xx -
    /// I_yy)`, which makes the in-plane tensor diagonal (`phi = 0` for a regular polygon).
    pub(crate) fn body(&self) -> PlateBody {
        let i = self.inertia_tensor();
        // Equal in-plane moments (a regular polygon) leave the axes free: keep the plate's, so
        // that rounding in `I_xy` and `I_xx - I_yy` does not pick an arbitrary angle.
        let scale = 1e-12 * (i[(0, 0)] + i[(1, 1)]);
        let degenerate = i[(0, 1)].abs() <= scale && (i[(0, 0)] - i[(1, 1)]).abs() <= scale;
        let phi = if degenerate {
            0.0
        } else {
            0.5 * (2.0 * i[(0, 1)]).atan2(i[(0, 0)] - i[(1, 1)])
        };
        let (s, c) = phi.sin_cos();
        // Moments about the turned axes e1 = (c, s), e2 = (-s, c): e^T I e.
        let along = |ex: f64, ey: f64| {
            ex * ex * i[(0, 0)] + 2.0 * ex * ey * i[(0, 1)] + ey * ey * i[(1, 1)]
        };
        let center = self.centroid();
        let grips = self
            .grip_points()
            .iter()
            .map(|g| {
                let (dx, dy) = (g[0] - center.x, g[1] - center.y);
                Vector3::new(c * dx + s * dy, -s * dx + c * dy, 0.0)
            })
            .collect();
        PlateBody {
            mass: self.mass,
            principal_inertia: Vector3::new(along(c, s), along(-s, c), i[(2, 2)]),
            grips,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_equilateral_triangle_has_the_polar_moment_m_s2_over_12_about_its_centroid() {
        let plate = PlateConfig::regular(3, 0.5, 2.0, 0.01);
        plate.validate().unwrap();
        let i = plate.inertia_tensor();
        let s2 = 0.25;
        assert!((i[(2, 2)] - 2.0 * s2 / 12.0).abs() < 1e-15, "{}", i[(2, 2)]);
        // In-plane: half the polar moment each (perpendicular axis theorem) plus the thickness.
        let h = 2.0 * 1e-4 / 12.0;
        assert!((i[(0, 0)] - (i[(2, 2)] / 2.0 + h)).abs() < 1e-15);
        assert!((i[(1, 1)] - i[(0, 0)]).abs() < 1e-15);
        assert!(i[(0, 1)].abs() < 1e-15);
        assert!(plate.centroid().norm() < 1e-15);
        // Grips 0.5 m apart, at the circumradius s / sqrt(3).
        let body = plate.body();
        for (k, g) in body.grips.iter().enumerate() {
            assert!((g.norm() - 0.5 / 3f64.sqrt()).abs() < 1e-15);
            let next = body.grips[(k + 1) % 3];
            assert!(((g - next).norm() - 0.5).abs() < 1e-15);
        }
    }

    #[test]
    fn a_rectangle_turned_in_its_plane_has_the_same_principal_moments() {
        // A 0.4 x 0.2 m rectangle has m (b² + h²)/12 about its in-plane axes; turned by 0.3 rad
        // in the plate frame and shifted, the body frame finds the same moments.
        let (a, b, m) = (0.4, 0.2, 3.0);
        let (s, c) = 0.3f64.sin_cos();
        let vertices = [[0.0, 0.0], [a, 0.0], [a, b], [0.0, b]]
            .map(|[x, y]| [c * x - s * y + 1.0, s * x + c * y - 2.0])
            .to_vec();
        let plate = PlateConfig {
            vertices,
            thickness: 0.01,
            mass: m,
            grips: None,
            inertia: None,
        };
        plate.validate().unwrap();
        let body = plate.body();
        let h2 = 1e-4;
        let mut moments = [body.principal_inertia.x, body.principal_inertia.y];
        moments.sort_by(f64::total_cmp);
        assert!((moments[0] - m * (b * b + h2) / 12.0).abs() < 1e-12);
        assert!((moments[1] - m * (a * a + h2) / 12.0).abs() < 1e-12);
        assert!((body.principal_inertia.z - m * (a * a + b * b) / 12.0).abs() < 1e-12);
        // Grips keep their distances.
        assert!(((body.grips[0] - body.grips[2]).norm() - (a * a + b * b).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn bad_plates_are_refused_by_name() {
        let err = |p: PlateConfig| p.validate().unwrap_err().to_string();
        let mut p = PlateConfig::default();
        p.vertices.truncate(2);
        assert!(err(p).starts_with("plate.vertices: expected at least 3"));
        let p = PlateConfig {
            grips: Some(vec![[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]]),
            ..PlateConfig::default()
        };
        assert!(err(p).starts_with("plate.grips: expected grip points not all on one line"));
        let p = PlateConfig {
            mass: -1.0,
            ..PlateConfig::default()
        };
        assert!(err(p).starts_with("plate.mass"));
        let mut p = PlateConfig::default();
        p.vertices[1][0] = f64::NAN;
        assert!(err(p).starts_with("plate.vertices[1]"));
        let p = PlateConfig {
            inertia: Some(Matrix3::identity() * -1.0),
            ..PlateConfig::default()
        };
        assert!(err(p).starts_with("plate.inertia"));
    }
}
