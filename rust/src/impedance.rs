//! The Cartesian impedance law of the paper, eq (11).
//!
//! ```text
//! M e'' + D e' + K e = zeta,      e = x_actual - x_desired          (11)
//! ```
//!
//! `M`, `D`, `K` are the (3 x 3) mass, damping and stiffness matrices, `zeta` the external force on
//! the end-effector (from the carried object, a push, a contact). The desired trajectory `x`, `x'`,
//! `x''` comes from the DMPs.
//!
//! A body of mass matrix `M` realises (11) in closed loop when it is driven by the force command
//! of [`Impedance::force`]:
//!
//! ```text
//! F = M x_d'' - D (x' - x_d') - K (x - x_d)
//! ```
//!
//! because then `M x'' = F + zeta` gives `M (x'' - x_d'') + D e' + K e = zeta`. Gravity acting on
//! the body itself is not part of (11): the physics scene adds `-m g` to the command (gravity
//! compensation), so that only the weight of the carried object shows up in `zeta`.
//!
//! Everything here is fixed-size (`Matrix3`, `Vector3`): no allocation, no rapier.

use nalgebra::{Cholesky, Matrix3, SymmetricEigen, Vector3};

use crate::error::{Error, Result};

/// Relative tolerance of the symmetry and semi-definiteness checks, scaled by the matrix's
/// largest entry: gains typed by hand are symmetric to rounding, not bit for bit after a rotation.
const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// The gains of eq (11). Public fields, `Default` = the paper's Table I.
///
/// With isotropic gains `M = m I`, `D = d I`, `K = k I` each axis is a mass-spring-damper with
/// natural frequency `omega = sqrt(k / m)` and damping ratio `d / (2 sqrt(k m))`; the paper's values
/// give `omega = 4 rad/s` and a damping ratio of 1.5 (overdamped, no overshoot after a step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpedanceGains {
    /// Apparent mass `M` (kg), symmetric positive definite. Larger: the end-effector reacts more
    /// slowly to a force. Paper: `10 I`. The physics scene requires `M = m I` and gives its
    /// end-effector bodies the mass `m`.
    pub mass: Matrix3<f64>,
    /// Damping `D` (N s/m), symmetric positive semi-definite. Larger: slower, less oscillatory
    /// return to the desired trajectory and more force per unit of velocity error. Paper: `120 I`.
    pub damping: Matrix3<f64>,
    /// Stiffness `K` (N/m), symmetric positive definite. A constant force `F` deflects the
    /// end-effector by `K^-1 F` at rest; two grips squeezing a rigid beam by `Delta` push with
    /// `K Delta / 2` each (springs in series). Paper: `160 I`.
    pub stiffness: Matrix3<f64>,
}

impl Default for ImpedanceGains {
    /// The paper's Table I: `M = 10 I` kg, `D = 120 I` N s/m, `K = 160 I` N/m.
    fn default() -> Self {
        Self::paper()
    }
}

impl ImpedanceGains {
    /// The paper's Table I: `M = 10 I` kg, `D = 120 I` N s/m, `K = 160 I` N/m
    /// (`omega = 4 rad/s`, damping ratio 1.5).
    pub fn paper() -> Self {
        Self {
            mass: Matrix3::identity() * 10.0,
            damping: Matrix3::identity() * 120.0,
            stiffness: Matrix3::identity() * 160.0,
        }
    }

    /// Isotropic gains `M = m I`, `D = d I`, `K = k I` (kg, N s/m, N/m), validated.
    pub fn isotropic(mass: f64, damping: f64, stiffness: f64) -> Result<Self> {
        let gains = Self {
            mass: Matrix3::identity() * mass,
            damping: Matrix3::identity() * damping,
            stiffness: Matrix3::identity() * stiffness,
        };
        gains.validate()?;
        Ok(gains)
    }

    /// Isotropic gains from a mass `m` (kg), a natural frequency `omega` (rad/s) and a damping
    /// ratio (–): `K = m omega^2 I`, `D = 2 ratio m omega I`. `(10, 4, 1.5)` gives the paper's gains.
    pub fn from_frequency(mass: f64, omega: f64, damping_ratio: f64) -> Result<Self> {
        crate::error::check::positive("mass", mass)?;
        crate::error::check::positive("omega", omega)?;
        crate::error::check::non_negative("damping_ratio", damping_ratio)?;
        Self::isotropic(
            mass,
            2.0 * damping_ratio * mass * omega,
            mass * omega * omega,
        )
    }

    /// Checks the gains: all finite, `M` and `K` symmetric positive definite (Cholesky), `D`
    /// symmetric positive semi-definite (smallest eigenvalue >= 0 up to rounding).
    pub fn validate(&self) -> Result<()> {
        definite("mass", &self.mass)?;
        semi_definite("damping", &self.damping)?;
        definite("stiffness", &self.stiffness)?;
        Ok(())
    }

    /// `Some(m)` when `M = m I` exactly (the only mass a single rigid body can have), else `None`.
    pub fn scalar_mass(&self) -> Option<f64> {
        let m = self.mass[(0, 0)];
        (self.mass == Matrix3::identity() * m).then_some(m)
    }
}

fn finite_symmetric(name: &str, a: &Matrix3<f64>) -> Result<()> {
    if let Some(i) = a.iter().position(|v| !v.is_finite()) {
        // nalgebra stores column-major: entry i is (i % 3, i / 3).
        return Err(Error::invalid(
            format!("{name}[{}, {}]", i % 3, i / 3),
            "a finite value",
            a[i],
        ));
    }
    let scale = a.amax().max(f64::MIN_POSITIVE);
    let asym = (a - a.transpose()).amax();
    if asym > SYMMETRY_TOLERANCE * scale {
        return Err(Error::invalid(
            name,
            "a symmetric matrix",
            format!("max |A - A^T| = {asym:e}"),
        ));
    }
    Ok(())
}

fn definite(name: &str, a: &Matrix3<f64>) -> Result<()> {
    finite_symmetric(name, a)?;
    // Cholesky reads the lower triangle only; symmetrise so an A symmetric to rounding is judged
    // as the matrix the user meant.
    let sym = (a + a.transpose()) * 0.5;
    if Cholesky::new(sym).is_none() {
        let min = SymmetricEigen::new(sym).eigenvalues.min();
        return Err(Error::invalid(
            name,
            "a symmetric positive definite matrix",
            format!("smallest eigenvalue {min:e}"),
        ));
    }
    Ok(())
}

fn semi_definite(name: &str, a: &Matrix3<f64>) -> Result<()> {
    finite_symmetric(name, a)?;
    let sym = (a + a.transpose()) * 0.5;
    let min = SymmetricEigen::new(sym).eigenvalues.min();
    if min < -SYMMETRY_TOLERANCE * a.amax() {
        return Err(Error::invalid(
            name,
            "a symmetric positive semi-definite matrix",
            format!("smallest eigenvalue {min:e}"),
        ));
    }
    Ok(())
}

/// One sample of a desired trajectory, the DMP output that eq (11) tracks.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DesiredState {
    /// Desired position `x` (m, world frame).
    pub x: Vector3<f64>,
    /// Desired velocity `x'` (m/s).
    pub v: Vector3<f64>,
    /// Desired acceleration `x''` (m/s²).
    pub a: Vector3<f64>,
}

impl DesiredState {
    /// At rest at `x`: zero velocity and acceleration (a constant set point).
    pub fn at_rest(x: Vector3<f64>) -> Self {
        Self {
            x,
            v: Vector3::zeros(),
            a: Vector3::zeros(),
        }
    }

    /// From the three flat 3-slices a DMP team hands out (`x`, `x'`, `x''`), checked for length
    /// and finiteness.
    pub fn from_slices(x: &[f64], v: &[f64], a: &[f64]) -> Result<Self> {
        crate::error::check::vector("desired.x", x, 3)?;
        crate::error::check::vector("desired.v", v, 3)?;
        crate::error::check::vector("desired.a", a, 3)?;
        Ok(Self {
            x: Vector3::from_column_slice(x),
            v: Vector3::from_column_slice(v),
            a: Vector3::from_column_slice(a),
        })
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        // Entry by entry, not through chained matrix iterators: the scene checks N states every
        // step, and the iterators took about 25 instructions per entry.
        [&self.x, &self.v, &self.a]
            .iter()
            .all(|w| w.x.is_finite() & w.y.is_finite() & w.z.is_finite())
    }

    /// Checks that every entry is finite; `name` prefixes the message (`"desired[1]"`).
    pub fn check_finite(&self, name: &str) -> Result<()> {
        for (field, value) in [("x", &self.x), ("v", &self.v), ("a", &self.a)] {
            if let Some(i) = value.iter().position(|c| !c.is_finite()) {
                return Err(Error::invalid(
                    format!("{name}.{field}[{i}]"),
                    "a finite value",
                    value[i],
                ));
            }
        }
        Ok(())
    }
}

/// The impedance controller of eq (11) with validated gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impedance {
    gains: ImpedanceGains,
}

impl Impedance {
    /// Validates `gains` (see [`ImpedanceGains::validate`]).
    pub fn new(gains: ImpedanceGains) -> Result<Self> {
        gains.validate()?;
        Ok(Self { gains })
    }

    /// The gains.
    pub fn gains(&self) -> &ImpedanceGains {
        &self.gains
    }

    /// The force command (N) that makes a body of mass matrix `M` realise eq (11):
    /// `F = M x_d'' - D (v - x_d') - K (x - x_d)`, with `x` (m) and `v` (m/s) measured. Gravity on
    /// the body itself is the caller's to compensate.
    pub fn force(
        &self,
        desired: &DesiredState,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.force_with_feed_forward(&(self.gains.mass * desired.a), desired, x, v)
    }

    /// Eq (11) with the inertial term `M x_d''` replaced by `feed_forward` (N), for a body whose
    /// inertia is not `M` (an arm's operational-space inertia):
    /// `F = feed_forward - D (v - x_d') - K (x - x_d)`.
    pub fn force_with_feed_forward(
        &self,
        feed_forward: &Vector3<f64>,
        desired: &DesiredState,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> Vector3<f64> {
        let g = &self.gains;
        feed_forward - g.damping * (v - desired.v) - g.stiffness * (x - desired.x)
    }

    /// The potential energy of the impedance spring, `e^T K e / 2` (J), with `e = x - x_d` (m).
    /// With a constant set point and `D` semi-definite, this plus the kinetic energy never grows.
    pub fn spring_energy(&self, error: &Vector3<f64>) -> f64 {
        0.5 * error.dot(&(self.gains.stiffness * error))
    }
}

/// The rotational half of a 6-D Cartesian impedance (Caccavale, Chiacchio, Marino, Villani,
/// IEEE/ASME T-Mech 2008, the quaternion-based law with an isotropic stiffness), for a rigid
/// body of isotropic inertia `I`:
///
/// ```text
/// I (w' - w_d') + D_R (w - w_d) + K_R 2 eta eps = mu,     (eta, eps) = q_d * conj(q)
/// ```
///
/// `(eta, eps)` the error quaternion from the measured orientation `q` to the desired `q_d`
/// (world frame; either sign, the product `eta eps` is the same), and `mu` the external moment. The elastic
/// moment `2 K_R eta eps = K_R sin(theta) n` (`theta`, `n`: angle and axis of the error) is
/// Caccavale's `2 E(eta, eps)^T K_o eps` for `K_o = K_R I`; near the goal it is `K_R theta n`,
/// eq (11)'s spring turned by an angle. The body realises it in closed loop when driven by the
/// torque of [`RotationalGains::torque`]. Units: `I` kg m², `D_R` N m s/rad, `K_R` N m/rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationalGains {
    /// Isotropic rotational inertia `I` (kg m²) of the carrier body; the scene gives its rigid
    /// carriers this inertia, so the loop realises the law exactly. Default 0.1 kg m².
    pub inertia: f64,
    /// Rotational damping `D_R` (N m s/rad), >= 0. Default 1.2: with the default inertia and
    /// stiffness the paper's translational dynamics, `omega = 4 rad/s`, damping ratio 1.5.
    pub damping: f64,
    /// Rotational stiffness `K_R` (N m/rad), > 0. Two rigid grips whose desired orientations are
    /// twisted by `2 delta` against each other about the object's axis hold it with an internal
    /// moment `K_R sin(delta)` each. Default 1.6.
    pub stiffness: f64,
}

impl Default for RotationalGains {
    /// `I = 0.1 kg m²`, `D_R = 1.2 N m s/rad`, `K_R = 1.6 N m/rad`: the paper's `omega = 4
    /// rad/s` and damping ratio 1.5 (Table I's `K / M` and `D / M`) about every axis.
    fn default() -> Self {
        Self {
            inertia: 0.1,
            damping: 1.2,
            stiffness: 1.6,
        }
    }
}

impl RotationalGains {
    /// Checks `I > 0`, `D_R >= 0` and `K_R > 0` (within the gain range), all finite.
    pub fn validate(&self) -> Result<()> {
        crate::check::positive_gain("rotation.inertia", self.inertia)?;
        crate::check::non_negative("rotation.damping", self.damping)?;
        crate::check::positive_gain("rotation.stiffness", self.stiffness)?;
        Ok(())
    }

    /// The elastic moment `2 K_R eta eps` (N m, world) turning orientation `q` toward `q_d`
    /// the short way; zero at the goal and half a turn from it.
    pub fn elastic_moment(
        &self,
        q_d: &nalgebra::UnitQuaternion<f64>,
        q: &nalgebra::UnitQuaternion<f64>,
    ) -> Vector3<f64> {
        // `eta eps` is the same for both signs of the error quaternion: the law takes the
        // short way by itself (`sin(theta) < 0` past half a turn).
        let e = q_d * q.inverse();
        e.imag() * (2.0 * self.stiffness * e.w)
    }

    /// The torque command (N m, world) that makes a body of isotropic inertia `I` realise the
    /// law: `tau = I w_d' - D_R (w - w_d) + 2 K_R eta eps`, with the measured orientation `q`
    /// and angular velocity `omega` (rad/s, world).
    pub fn torque(
        &self,
        desired: &DesiredOrientation,
        q: &nalgebra::UnitQuaternion<f64>,
        omega: &Vector3<f64>,
    ) -> Vector3<f64> {
        desired.alpha * self.inertia - (omega - desired.omega) * self.damping
            + self.elastic_moment(&desired.q, q)
    }

    /// The potential energy of the rotational spring, `2 K_R (1 - eta²) = K_R (1 - cos theta)`
    /// (J): zero at the goal, `K_R theta² / 2` near it, and its gradient is the elastic moment
    /// `K_R sin(theta)`.
    pub fn spring_energy(
        &self,
        q_d: &nalgebra::UnitQuaternion<f64>,
        q: &nalgebra::UnitQuaternion<f64>,
    ) -> f64 {
        let eta = (q_d * q.inverse()).w;
        2.0 * self.stiffness * (1.0 - eta * eta)
    }
}

/// One sample of a desired orientation trajectory: what the rotational impedance tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesiredOrientation {
    /// Desired orientation (world frame).
    pub q: nalgebra::UnitQuaternion<f64>,
    /// Desired angular velocity (rad/s, world frame).
    pub omega: Vector3<f64>,
    /// Desired angular acceleration (rad/s², world frame).
    pub alpha: Vector3<f64>,
}

impl Default for DesiredOrientation {
    /// At rest at the identity.
    fn default() -> Self {
        Self::at_rest(nalgebra::UnitQuaternion::identity())
    }
}

impl DesiredOrientation {
    /// At rest at `q`: zero angular velocity and acceleration.
    pub fn at_rest(q: nalgebra::UnitQuaternion<f64>) -> Self {
        Self {
            q,
            omega: Vector3::zeros(),
            alpha: Vector3::zeros(),
        }
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.q.coords.iter().all(|c| c.is_finite())
            && self.omega.iter().chain(&self.alpha).all(|c| c.is_finite())
    }

    /// Checks that every entry is finite; `name` prefixes the message (`"orientation[1]"`).
    pub fn check_finite(&self, name: &str) -> Result<()> {
        if let Some(i) = self.q.coords.iter().position(|c| !c.is_finite()) {
            return Err(Error::invalid(
                format!("{name}.q"),
                "a finite unit quaternion",
                format!("component {i} = {}", self.q.coords[i]),
            ));
        }
        for (field, value) in [("omega", &self.omega), ("alpha", &self.alpha)] {
            if let Some(i) = value.iter().position(|c| !c.is_finite()) {
                return Err(Error::invalid(
                    format!("{name}.{field}[{i}]"),
                    "a finite value",
                    value[i],
                ));
            }
        }
        Ok(())
    }
}
