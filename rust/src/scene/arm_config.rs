//! The robot model of a scene: the reference point masses, or two 7-DoF arms shaped like the
//! paper's KUKA LWR 4+ (Section IV-A, Fig. 3) with the settings of their Cartesian impedance
//! controller. Public fields, `Default`, one `validate` that names the bad field.

use nalgebra::Vector3;

use crate::error::{check, Error, Result};

/// Number of revolute joints of one arm.
pub const ARM_JOINTS: usize = 7;

/// What carries the two grips of a scene.
// A configuration value read once per scene: boxing the arm's 250 bytes would cost `Copy` and
// the plain literal `Robot::Lwr(ArmConfig { .. })` for nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Robot {
    /// One rigid body of mass `m` per grip, driven by the force of eq (11): the closed loop is
    /// eq (11) exactly. The reference model of every test.
    #[default]
    Point,
    /// Two articulated LWR-like arms whose flanges hold the grips (see [`ArmConfig`]).
    Lwr(ArmConfig),
}

impl Robot {
    /// The default LWR arms.
    pub fn lwr() -> Self {
        Self::Lwr(ArmConfig::default())
    }

    /// `"point"` or `"lwr"` (default arms), as a command line or a binding names the model
    /// (`coopdmp reproduce --robot lwr`).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "point" => Ok(Self::Point),
            "lwr" => Ok(Self::lwr()),
            other => Err(Error::invalid("robot", "\"point\" or \"lwr\"", other)),
        }
    }

    /// The substeps per step a scene with this robot uses by default: 8 for point masses (the
    /// fewest whose force ring after a force step stays within 2 %, see
    /// [`SceneConfig::solver_iterations`](super::SceneConfig::solver_iterations)), 2 for arms,
    /// whose cost is mostly rapier rebuilding the mass matrices once per substep. With the joint-limit guard ([`ArmConfig::limit_band`]) every arm test
    /// holds at 2 as at 4; 2 makes the arm scene about 20 times faster than real time
    /// (`benches/arms.rs`).
    pub fn default_solver_iterations(&self) -> usize {
        match self {
            Self::Point => 8,
            Self::Lwr(_) => 2,
        }
    }

    /// The name [`Robot::from_name`] reads: `"point"` or `"lwr"`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Point => "point",
            Self::Lwr(_) => "lwr",
        }
    }
}

/// One arm type, used for both arms: an LWR 4+-like chain of seven revolute joints (axes z, y,
/// z, y, z, y, z of the base at the zero posture; shoulder 0.31 m above the base, upper arm
/// 0.40 m, forearm 0.39 m, flange 0.078 m beyond the wrist) on a base fixed to the shared
/// platform, under the Cartesian impedance controller
///
/// ```text
/// tau = J^T (F, T_ff + T) + N^T tau_0 + g(q) + c(q, q')
/// (F_ff, T_ff) = Lambda_6 ((x_d'', 0) - J' q')       operational-space feed-forward
/// F     = F_ff - D (x' - x_d') - K (x - x_d)           eq (11) with the arm's own inertia
/// T     = K_r theta - D_r w                           orientation held (theta: the rotation
///                                                     vector from now back to the start)
/// tau_0 = -K_n (q - q_rest) - D_n q'                  elbow kept near the rest posture
/// N^T   = I - J^T Lambda_6 J M^-1                     dynamically consistent null space
/// ```
///
/// (with a rigid grip, `Grip::Rigid`, the orientation follows the scene's desired one instead,
/// under `SceneConfig::rotation`'s gains: `(F_ff, T_ff) = Lambda_6 ((x_d'', w_d') - J' q')` and
/// `T = -D_R (w - w_d) + 2 K_R eta eps`, Caccavale et al.; `K_r` and `D_r` unused there)
/// and, joint by joint, a guard in the last `limit_band` before each limit (see
/// [`ArmConfig::limit_band`]): the control torque that pushes the joint on towards the limit
/// fades out linearly across the band, and a spring-damper of the joint's own inertia pushes it
/// back, so that the controller itself never drives a joint into its mechanical stop.
///
/// with `J` the grip's 6 x 7 Jacobian, `M(q)` the joint-space mass matrix, `Lambda_6 = (J M^-1
/// J^T)^-1` the operational-space inertia and `J'` the Jacobian's change over the last step
/// divided by `dt`. `K` and `D` are the scene's `gains.stiffness` and `gains.damping`; the arm's
/// own inertia replaces `gains.mass`, as on a torque-controlled arm that shapes stiffness and
/// damping but not inertia (no force sensor in the loop). `g(q)` compensates the links' weight,
/// so only the beam's weight reaches the grips, and `c(q, q')` the Coriolis and centrifugal
/// torques. The grip's closed loop is then `Lambda(q) e'' + D e' + K e = zeta` (eq 11 with
/// `M = Lambda(q)`, a few kg): a DMP path is followed without error, a force `zeta` at rest
/// deflects the grip by `K^-1 zeta`.
///
/// Placement: arm `k`'s base stands on the line between the two start grips, outboard of grip
/// `k`, turned so that its rest posture puts the flange exactly on `start[k]`: the arms face
/// each other across the beam, as on the paper's platform, and a carrying motion of ±0.6 m
/// across the beam stays inside both workspaces (reach of the wrist 0.79 m).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmConfig {
    /// Rest posture `q_rest` (rad): the start posture and the null-space target. Default
    /// `(0, 15, 0, 105, 0, -30, 0)` degrees: elbow up, wrist 0.48 m from the shoulder, flange
    /// pointing horizontally at the other arm.
    pub rest_posture: [f64; ARM_JOINTS],
    /// Symmetric joint limits `|q_i| <= limit_i` (rad), enforced by rapier's joint-limit rows.
    /// LWR 4+: ±170°, ±120°, ±170°, ±120°, ±170°, ±120°, ±170°.
    pub joint_limits: [f64; ARM_JOINTS],
    /// Link masses (kg), base side first; the last link carries the grip at its centre of mass.
    /// Default `2.7, 2.7, 2.6, 2.6, 2.0, 1.8, 1.6`: 16 kg like the LWR 4+.
    pub link_masses: [f64; ARM_JOINTS],
    /// Rotational stiffness `K_r` (N m/rad) holding the flange's start orientation; the paper's
    /// DMPs plan positions only. Typical 30 N m/rad: 0.1 N m tilts the flange by 0.2°.
    pub rotational_stiffness: f64,
    /// Rotational damping `D_r` (N m s/rad) of the orientation. Typical 2 N m s/rad.
    pub rotational_damping: f64,
    /// Null-space stiffness `K_n` (N m/rad) pulling the posture towards `rest_posture` without
    /// moving the flange. Typical 10 N m/rad.
    pub null_stiffness: f64,
    /// Null-space damping `D_n` (N m s/rad). Typical 2 N m s/rad.
    pub null_damping: f64,
    /// Width of the joint-limit guard band (rad); 0 turns the guard off. Default 5°. Inside
    /// the band, at a depth `s` (0 at its inner edge, `limit_band` at the limit), the part of
    /// `J^T (F, T) + N^T tau_0` that pushes towards the limit is scaled by `1 - s / limit_band`
    /// and the joint gets `-M_ii (w^2 s + 2 w max(q_i' towards the limit, 0))`, a critically
    /// damped one-sided bumper of angular frequency `w = 2 pi limit_frequency` on the joint's
    /// own inertia `M_ii`. Gravity and Coriolis compensation are untouched. Why: rapier's limit
    /// rows only engage once a joint is past its limit, so a joint driven into its stop
    /// overshoots by about its speed times the substep; the guard slows it before the stop.
    pub limit_band: f64,
    /// Frequency of the guard's bumper (Hz). Default 10 Hz: `w dt = 0.06` at 1 kHz, well inside
    /// the stable range of the explicit 1 kHz torque update.
    pub limit_frequency: f64,
    /// Where the two bases stand (m, world), each upright and turned to face its start grip;
    /// the start posture is then solved for (inverse kinematics from the rest posture, same
    /// flange orientation relative to the base). `None` (default): outboard on the line between
    /// the grips, at the rest posture (see above). Place them near the middle of each grip's
    /// path when it moves more than about 0.6 m, as the paper's mobile platform would.
    pub bases: Option<Vec<Vector3<f64>>>,
}

impl Default for ArmConfig {
    fn default() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Self {
            rest_posture: [0.0, 15.0, 0.0, 105.0, 0.0, -30.0, 0.0].map(|a| a * deg),
            joint_limits: [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0].map(|a| a * deg),
            link_masses: [2.7, 2.7, 2.6, 2.6, 2.0, 1.8, 1.6],
            rotational_stiffness: 30.0,
            rotational_damping: 2.0,
            null_stiffness: 10.0,
            null_damping: 2.0,
            limit_band: 5.0 * deg,
            limit_frequency: 10.0,
            bases: None,
        }
    }
}

impl ArmConfig {
    /// Checks every field: limits in `(0, pi]`, the rest posture inside them, masses > 0, gains
    /// finite and >= 0 (stiffnesses > 0).
    pub fn validate(&self) -> Result<()> {
        for i in 0..ARM_JOINTS {
            let limit = check::positive(&format!("arm.joint_limits[{i}]"), self.joint_limits[i])?;
            if limit > std::f64::consts::PI {
                return Err(Error::invalid(
                    format!("arm.joint_limits[{i}]"),
                    "a limit <= pi rad",
                    limit,
                ));
            }
            let q = check::finite(&format!("arm.rest_posture[{i}]"), self.rest_posture[i])?;
            if q.abs() >= limit {
                return Err(Error::invalid(
                    format!("arm.rest_posture[{i}]"),
                    format!("an angle inside the limit ±{limit} rad"),
                    q,
                ));
            }
            check::positive(&format!("arm.link_masses[{i}]"), self.link_masses[i])?;
        }
        check::positive("arm.rotational_stiffness", self.rotational_stiffness)?;
        check::non_negative("arm.rotational_damping", self.rotational_damping)?;
        check::positive("arm.null_stiffness", self.null_stiffness)?;
        check::non_negative("arm.null_damping", self.null_damping)?;
        let band = check::non_negative("arm.limit_band", self.limit_band)?;
        let narrowest = self
            .joint_limits
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if band >= narrowest {
            return Err(Error::invalid(
                "arm.limit_band",
                format!("a band narrower than the smallest joint limit {narrowest} rad"),
                band,
            ));
        }
        check::positive("arm.limit_frequency", self.limit_frequency)?;
        if let Some(bases) = &self.bases {
            for (k, b) in bases.iter().enumerate() {
                check::all_finite(&format!("arm.bases[{k}]"), b.as_slice())?;
            }
        }
        Ok(())
    }

    /// Base positions (m, world) for grips that move from `start` to `goal` along roughly
    /// straight paths: each base 0.48 m to the right of the middle of its grip's path (seen
    /// along the motion) and 0.5 m below it, so that both ends of a path up to 0.8 m long lie
    /// 0.48..0.6 m from the base, well inside the reach, with the elbow bent. A grip that does
    /// not move gets its base 0.48 m behind it (-y). For [`ArmConfig::bases`].
    ///
    /// One base per start and goal (any number of arms); errors if `start` and `goal` differ
    /// in length.
    pub fn bases_beside(
        start: &[Vector3<f64>],
        goal: &[Vector3<f64>],
    ) -> Result<Vec<Vector3<f64>>> {
        if start.len() != goal.len() {
            return Err(Error::invalid(
                "goal",
                format!("{} goals, one per start", start.len()),
                goal.len(),
            ));
        }
        Ok(start
            .iter()
            .zip(goal)
            .map(|(s, g)| {
                let path = (g - s).xy();
                let right = if path.norm() > 1e-9 {
                    Vector3::new(path.y, -path.x, 0.0).normalize()
                } else {
                    -Vector3::y()
                };
                (s + g) * 0.5 + right * 0.48 - Vector3::z() * 0.5
            })
            .collect())
    }

    /// Total mass of the moving links (kg).
    pub fn total_mass(&self) -> f64 {
        self.link_masses.iter().sum()
    }
}
