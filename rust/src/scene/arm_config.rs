//! The robot model of a scene: the reference point masses, or articulated arms (the built-in
//! one shaped like the paper's KUKA LWR 4+, Section IV-A, Fig. 3, or any serial arm from URDF)
//! with the settings of their Cartesian impedance controller. Public fields, `Default`, one
//! `validate` that names the bad field.

use nalgebra::Vector3;

use super::arm_model::ArmModel;
use crate::error::{check, Error, Result};

/// Number of revolute joints of the built-in LWR-like arm ([`ArmModel::lwr`]).
pub const ARM_JOINTS: usize = 7;

/// What carries the two grips of a scene.
// A configuration value read once per scene: boxing the arm's 250 bytes would cost `Copy` and
// the plain literal `Robot::Arm(ArmConfig { .. })` for nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Robot {
    /// One rigid body of mass `m` per grip, driven by the force of eq (11): the closed loop is
    /// eq (11) exactly. The reference model of every test.
    #[default]
    Point,
    /// One articulated arm per grip, the grip on its tool frame (see [`ArmConfig`]): the
    /// built-in LWR-like arm ([`Robot::lwr`]) or any serial arm read from URDF
    /// ([`ArmModel::from_urdf`]).
    Arm(ArmConfig),
}

impl Robot {
    /// The default LWR arms.
    pub fn lwr() -> Self {
        Self::Arm(ArmConfig::default())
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
            Self::Arm(_) => 2,
        }
    }

    /// `"point"`, or the arm model's name (`"lwr"` for the built-in arm, the URDF's `<robot
    /// name>` otherwise): what [`Robot::from_name`] reads for the two built-in models.
    pub fn name(&self) -> &str {
        match self {
            Self::Point => "point",
            Self::Arm(arm) => &arm.model.name,
        }
    }
}

/// One arm type, used for every grip: a serial chain of revolute joints ([`ArmModel`]: the
/// built-in LWR 4+-like arm by default, or one read from URDF) on a base fixed to the shared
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
/// with `J` the grip's 6 x n Jacobian (n joints), `M(q)` the joint-space mass matrix,
/// `Lambda_6 = (J M^-1 J^T)^-1` the operational-space inertia and `J'` the Jacobian's change
/// over the last step divided by `dt`. `K` and `D` are the scene's `gains.stiffness` and
/// `gains.damping`; the arm's own inertia replaces `gains.mass`, as on a torque-controlled arm
/// that shapes stiffness and damping but not inertia (no force sensor in the loop). `g(q)`
/// compensates the links' weight, so only the beam's weight reaches the grips, and `c(q, q')`
/// the Coriolis and centrifugal torques. The grip's closed loop is then `Lambda(q) e'' + D e' +
/// K e = zeta` (eq 11 with `M = Lambda(q)`, a few kg): a DMP path is followed without error, a
/// force `zeta` at rest deflects the grip by `K^-1 zeta`. With six joints the null space is
/// empty and `tau_0` does nothing; with fewer, `Lambda_6` does not exist and the arm uses the
/// plain `J^T` impedance (as at a singularity).
///
/// Placement: arm `k`'s base stands on the line between the two start grips, outboard of grip
/// `k`, turned so that its rest posture puts the flange exactly on `start[k]`: the arms face
/// each other across the beam, as on the paper's platform, and a carrying motion of ±0.6 m
/// across the beam stays inside both workspaces (reach of the built-in arm's wrist 0.79 m).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmConfig {
    /// The arm: joints, limits, link inertias and tool frame. Default [`ArmModel::lwr`].
    pub model: ArmModel,
    /// Rest posture `q_rest` (rad, one angle per joint): the start posture and the null-space
    /// target. Default for the built-in arm `(0, 15, 0, 105, 0, -30, 0)` degrees: elbow up,
    /// wrist 0.48 m from the shoulder, flange pointing horizontally at the other arm; for a
    /// URDF arm ([`ArmConfig::for_model`]) the zero posture moved inside the limits, which is
    /// rarely a good one: give the posture that reaches the start grips.
    pub rest_posture: Vec<f64>,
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
    /// Reflected rotor inertia of each joint (kg m², one per joint, >= 0; rapier's multibody
    /// `armature`, MuJoCo's): a geared motor's rotor turns `r` times faster than its joint
    /// and adds `r² I_rotor` to the joint's inertia, which a URDF does not state. Default 0 (the
    /// built-in arm's links carry its inertia). The controller includes it in `M(q)`. Light
    /// wrists need it: the controller's damping acts explicitly, once per 1 ms step, and is
    /// stable only while `dt` times the largest eigenvalue of `M^-1 J^T diag(D, D_r) J` stays
    /// below 2; the scene refuses an arm above 1 (`arm.armature` named), so give a wrist of a
    /// few grams' link inertia the 0.01..0.1 kg m² of its real drive.
    pub armature: Vec<f64>,
    /// Where the bases stand (m, world), one per arm, each upright and turned to face its
    /// start grip; the start posture is then solved for (inverse kinematics from the rest
    /// posture, same flange orientation relative to the base). `None` (default): outboard of
    /// the grips at the rest posture (see above). Place them near the middle of each grip's
    /// path when it moves more than about 0.6 m, as the paper's mobile platform would.
    pub bases: Option<Vec<Vector3<f64>>>,
}

impl Default for ArmConfig {
    fn default() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Self {
            rest_posture: [0.0, 15.0, 0.0, 105.0, 0.0, -30.0, 0.0]
                .map(|a| a * deg)
                .to_vec(),
            ..Self::inside_limits(ArmModel::lwr())
        }
    }
}

impl ArmConfig {
    /// The default gains for the arm `model`, at rest in the zero posture moved inside the
    /// limits (each angle clamped to 5° plus the guard band inside its range); set
    /// `rest_posture` to one that reaches the start grips. The built-in arm (read from its
    /// URDF file, say) gets [`ArmConfig::default`], its rest posture included.
    pub fn for_model(model: ArmModel) -> Self {
        if model == ArmModel::lwr() {
            return Self::default();
        }
        Self::inside_limits(model)
    }

    /// [`ArmConfig::for_model`] for any model: the zero posture moved inside the limits.
    fn inside_limits(model: ArmModel) -> Self {
        let deg = std::f64::consts::PI / 180.0;
        let limit_band = 5.0 * deg;
        let margin = limit_band + 5.0 * deg;
        let rest_posture = model
            .joints
            .iter()
            .map(|j| {
                if j.upper - j.lower > 2.0 * margin {
                    0.0_f64.clamp(j.lower + margin, j.upper - margin)
                } else {
                    0.5 * (j.lower + j.upper)
                }
            })
            .collect();
        Self {
            armature: vec![0.0; model.dof()],
            model,
            rest_posture,
            rotational_stiffness: 30.0,
            rotational_damping: 2.0,
            null_stiffness: 10.0,
            null_damping: 2.0,
            limit_band,
            limit_frequency: 10.0,
            bases: None,
        }
    }

    /// Number of joints of one arm.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Checks every field: the model ([`ArmModel::validate`]), one rest angle per joint inside
    /// its limits, gains finite and >= 0 (stiffnesses > 0), a guard band narrower than half of
    /// every joint's range.
    pub fn validate(&self) -> Result<()> {
        self.model.validate()?;
        let n = self.model.dof();
        if self.rest_posture.len() != n {
            return Err(Error::invalid(
                "arm.rest_posture",
                format!("{n} angles, one per joint of '{}'", self.model.name),
                self.rest_posture.len(),
            ));
        }
        for (i, j) in self.model.joints.iter().enumerate() {
            let q = check::finite(&format!("arm.rest_posture[{i}]"), self.rest_posture[i])?;
            if q <= j.lower || q >= j.upper {
                return Err(Error::invalid(
                    format!("arm.rest_posture[{i}]"),
                    format!("an angle inside the limits ({}, {}) rad", j.lower, j.upper),
                    q,
                ));
            }
        }
        if self.armature.len() != n {
            return Err(Error::invalid(
                "arm.armature",
                format!("{n} inertias, one per joint"),
                self.armature.len(),
            ));
        }
        for (i, &a) in self.armature.iter().enumerate() {
            check::non_negative(&format!("arm.armature[{i}]"), a)?;
        }
        check::positive("arm.rotational_stiffness", self.rotational_stiffness)?;
        check::non_negative("arm.rotational_damping", self.rotational_damping)?;
        check::positive("arm.null_stiffness", self.null_stiffness)?;
        check::non_negative("arm.null_damping", self.null_damping)?;
        let band = check::non_negative("arm.limit_band", self.limit_band)?;
        let narrowest = self
            .model
            .joints
            .iter()
            .map(|j| 0.5 * (j.upper - j.lower))
            .fold(f64::INFINITY, f64::min);
        if band >= narrowest {
            return Err(Error::invalid(
                "arm.limit_band",
                format!("a band narrower than half the smallest joint range, {narrowest} rad"),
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

    /// Total mass of one arm's moving links (kg).
    pub fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }
}
