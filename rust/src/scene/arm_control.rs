//! The arm's Cartesian impedance controller as pure math on nalgebra matrices (no rapier): the
//! joint torques of [`super::ArmConfig`]'s control law from the Jacobians, the mass matrix and
//! the state that `arm.rs` reads out of the multibody each step (1 kHz at `dt = 1 ms`).

use std::ops::AddAssign;

use nalgebra::{Matrix6, SMatrix, SVector, UnitQuaternion, Vector3};

use super::arm_config::{ArmConfig, ARM_JOINTS};

/// Joint-space vector (rad, rad/s or N m).
pub(crate) type Joints = SVector<f64, ARM_JOINTS>;
/// Joint-space matrix, e.g. the mass matrix `M(q)` (kg m²).
pub(crate) type JointMatrix = SMatrix<f64, ARM_JOINTS, ARM_JOINTS>;
/// Geometric Jacobian of one link, `6 x 7`: rows 0..3 the linear velocity of its centre of mass
/// (m/s per rad/s), rows 3..6 its angular velocity (world frame).
pub(crate) type Jacobian = SMatrix<f64, 6, ARM_JOINTS>;

/// What the controller reads from the arm at the start of a step.
pub(crate) struct ArmState {
    /// Joint angles `q` (rad).
    pub q: Joints,
    /// Joint velocities `q'` (rad/s).
    pub qd: Joints,
    /// Jacobian of the grip (the last link's centre of mass).
    pub jacobian: Jacobian,
    /// Mass matrix `M(q) = sum_i J_i^T diag(m_i I, I_i) J_i` (kg m²).
    pub mass_matrix: JointMatrix,
    /// Gravity compensation `g(q) = -sum_i J_v,i^T m_i g` (N m): the torques that hold the links'
    /// weight.
    pub gravity_torque: Joints,
    /// Coriolis and centrifugal compensation `c(q, q') = sum_i J_i^T (m_i J_v,i' q',
    /// I_i J_w,i' q' + w_i x I_i w_i)` (N m): the torques that keep the links' velocity-product
    /// forces from acting on the grip. Zero at rest.
    pub bias_torque: Joints,
    /// The grip's velocity-product acceleration `J' q'` (m/s², then rad/s²): how the grip
    /// moves at zero joint acceleration.
    pub grip_bias: SVector<f64, 6>,
    /// Orientation of the grip now, world frame.
    pub rotation: UnitQuaternion<f64>,
    /// `M^-1` and the operational-space inertia `Lambda_6 = (J M^-1 J^T)^-1` (kg, kg m²), set
    /// by [`ArmState::update_operational_space`]; `None` at a singularity.
    pub operational: Option<(JointMatrix, Matrix6<f64>)>,
}

impl ArmState {
    /// Computes `operational` from `mass_matrix` and `jacobian` (once per step: the
    /// feed-forward and the null space both need it). Near a singularity (stretched arm, wrist
    /// on the first axis) `J M^-1 J^T` loses rank and `Lambda_6` grows without bound along the
    /// lost direction; beyond a condition number of [`MAX_CONDITION`] the operational-space
    /// terms are dropped and the arm falls back to the plain `J^T` impedance, which stays
    /// bounded there.
    pub fn update_operational_space(&mut self) {
        self.operational = self.mass_matrix.cholesky().and_then(|c| {
            let m_inv = c.inverse();
            let j = &self.jacobian;
            let inverse_lambda = j * m_inv * j.transpose();
            // Not positive definite in floating point: far beyond any condition bound.
            let lambda = inverse_lambda.cholesky()?.inverse();
            // The condition number is at most trace(A) trace(A^-1) (each trace bounds its
            // largest eigenvalue); only when that bound does not settle it are the eigenvalues
            // computed. Same decision as always computing them, at a fraction of the cost.
            if inverse_lambda.trace() * lambda.trace() >= MAX_CONDITION {
                let eigen = inverse_lambda.symmetric_eigenvalues();
                if eigen.min() * MAX_CONDITION < eigen.max() {
                    return None;
                }
            }
            Some((m_inv, lambda))
        });
    }
}

/// Largest condition number of `J M^-1 J^T` (mixed units, m²/kg and 1/(kg m²)) for which the
/// operational-space terms are used. The LWR-like arm's rest posture has 3.5e3, the elbow
/// opened to 30° from stretched 7e3, to 10° 4e4, to 3° 5e5: the switch comes about 6° from a
/// stretched elbow.
pub(crate) const MAX_CONDITION: f64 = 1e5;

/// The wrench (N, N m) that gives the grip the acceleration `a` (m/s²) and no angular
/// acceleration for the arm's own dynamics: `Lambda_6 ((a, 0) - J' q')` with the operational
/// space inertia `Lambda_6 = (J M^-1 J^T)^-1`. Feeding the rotation forward too matters: the
/// wrist must counter-turn while the grip translates, and a rotational stiffness alone would
/// lag and drag the grip along. `None` at a singularity.
pub(crate) fn feed_forward(state: &ArmState, a: &Vector3<f64>) -> Option<SVector<f64, 6>> {
    let (_, lambda) = state.operational.as_ref()?;
    let mut acc = -state.grip_bias;
    acc.fixed_rows_mut::<3>(0).add_assign(a);
    Some(lambda * acc)
}

/// Joint torques (N m) of the control law in [`ArmConfig`] for the Cartesian grip force `force`
/// (N, world; the impedance command of eq (11), or zero while held) and the feed-forward torque
/// `torque_ff` (N m) of [`feed_forward`], holding the orientation `target` (when `Some`: the
/// arm's own `K_r theta - D_r w`; `None` with rigid grips, whose rotational impedance the caller
/// has put in `torque_ff`) and the rest posture in the null space, plus gravity, Coriolis and
/// centrifugal compensation.
pub(crate) fn joint_torques(
    config: &ArmConfig,
    state: &ArmState,
    force: &Vector3<f64>,
    torque_ff: &Vector3<f64>,
    target: Option<&UnitQuaternion<f64>>,
) -> Joints {
    let j = &state.jacobian;
    let torque = match target {
        Some(target) => {
            let omega: Vector3<f64> = j.fixed_rows::<3>(3) * state.qd;
            // Rotation vector of the turn from now back to the target orientation.
            let theta = (target * state.rotation.inverse()).scaled_axis();
            torque_ff + theta * config.rotational_stiffness - omega * config.rotational_damping
        }
        None => *torque_ff,
    };
    let mut wrench = SVector::<f64, 6>::zeros();
    wrench.fixed_rows_mut::<3>(0).copy_from(force);
    wrench.fixed_rows_mut::<3>(3).copy_from(&torque);
    let task = j.transpose() * wrench;

    let rest = Joints::from_column_slice(&config.rest_posture);
    let tau0 = -(state.q - rest) * config.null_stiffness - state.qd * config.null_damping;
    let mut control = task + null_space_projection(state).map_or(Joints::zeros(), |n| n * tau0);
    guard_limits(config, state, &mut control);
    control + state.gravity_torque + state.bias_torque
}

/// The joint-limit guard of [`ArmConfig::limit_band`], applied to the control torques `tau`
/// (N m, without the gravity and Coriolis compensation).
fn guard_limits(config: &ArmConfig, state: &ArmState, tau: &mut Joints) {
    let band = config.limit_band;
    if band <= 0.0 {
        return;
    }
    let w = 2.0 * std::f64::consts::PI * config.limit_frequency;
    for i in 0..ARM_JOINTS {
        let depth = state.q[i].abs() - (config.joint_limits[i] - band);
        if depth <= 0.0 {
            continue;
        }
        // +1 towards the nearer limit.
        let towards = state.q[i].signum();
        if tau[i] * towards > 0.0 {
            tau[i] *= (1.0 - depth / band).max(0.0);
        }
        let speed = (state.qd[i] * towards).max(0.0);
        tau[i] -= towards * state.mass_matrix[(i, i)] * (w * w * depth + 2.0 * w * speed);
    }
}

/// `N^T = I - J^T Lambda_6 J M^-1`, with `Lambda_6 = (J M^-1 J^T)^-1`: the torques it passes make
/// no force or torque at the grip for the arm's own dynamics (Khatib's dynamically consistent
/// null space), so the posture term cannot disturb the impedance. `None` at a singularity, where
/// the posture term is dropped.
fn null_space_projection(state: &ArmState) -> Option<JointMatrix> {
    let (m_inv, lambda) = state.operational.as_ref()?;
    let j = &state.jacobian;
    Some(JointMatrix::identity() - j.transpose() * lambda * j * m_inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 7-joint state with a full-rank Jacobian and a diagonal mass matrix.
    fn state() -> ArmState {
        let mut jacobian = Jacobian::zeros();
        for i in 0..6 {
            jacobian[(i, i)] = 1.0 + i as f64 * 0.1;
        }
        jacobian[(0, 6)] = 0.5;
        let mut s = ArmState {
            q: Joints::zeros(),
            qd: Joints::zeros(),
            jacobian,
            mass_matrix: JointMatrix::from_diagonal(&Joints::from_fn(|i, _| 1.0 + i as f64)),
            gravity_torque: Joints::zeros(),
            bias_torque: Joints::zeros(),
            grip_bias: SVector::zeros(),
            rotation: UnitQuaternion::identity(),
            operational: None,
        };
        s.update_operational_space();
        s
    }

    #[test]
    fn null_space_torques_make_no_grip_acceleration() {
        // J M^-1 N^T tau0 = 0: the posture term does not accelerate the grip.
        let s = state();
        let n = null_space_projection(&s).unwrap();
        let tau0 = Joints::from_fn(|i, _| (i as f64 - 3.0) * 0.7);
        let m_inv = s.mass_matrix.try_inverse().unwrap();
        let acc = s.jacobian * m_inv * n * tau0;
        assert!(acc.norm() < 1e-12, "{acc}");
        assert!((n * tau0).norm() > 0.1);
    }

    #[test]
    fn a_grip_force_maps_through_the_jacobian_transpose() {
        let s = state();
        let config = ArmConfig {
            rest_posture: [0.0; ARM_JOINTS],
            ..ArmConfig::default()
        };
        let force = Vector3::new(1.0, -2.0, 3.0);
        let tau = joint_torques(
            &config,
            &s,
            &force,
            &Vector3::zeros(),
            Some(&UnitQuaternion::identity()),
        );
        let expected = s.jacobian.fixed_rows::<3>(0).transpose() * force;
        assert!((tau - expected).norm() < 1e-12);
    }

    #[test]
    fn the_guard_fades_the_push_into_a_limit_and_pushes_back() {
        let config = ArmConfig::default();
        let mut s = state();
        let limit = config.joint_limits[2];
        let band = config.limit_band;
        let push = Joints::from_element(5.0);
        // Outside the band nothing changes, whichever way the torque points.
        s.q[2] = limit - 1.5 * band;
        let mut tau = push;
        guard_limits(&config, &s, &mut tau);
        assert_eq!(tau, push);
        // At the limit, moving on into it: the push is gone and the bumper pushes back.
        s.q[2] = limit;
        s.qd[2] = 0.3;
        let mut tau = push;
        guard_limits(&config, &s, &mut tau);
        assert!(tau[2] < -s.mass_matrix[(2, 2)] * 100.0, "{}", tau[2]);
        // Half-way into the band at rest: half the push, less the spring.
        s.q[2] = -(limit - 0.5 * band);
        s.qd[2] = 0.0;
        let mut tau = -push;
        guard_limits(&config, &s, &mut tau);
        assert!(tau[2] > -2.5 + 1e-9, "{}", tau[2]);
        // A torque away from the limit is kept, and only the spring is added to it.
        let mut away = push;
        guard_limits(&config, &s, &mut away);
        assert!(away[2] > push[2]);
        // The other joints are untouched throughout.
        assert_eq!(tau.remove_row(2), (-push).remove_row(2));
    }

    #[test]
    fn the_singularity_switch_is_the_eigenvalue_condition_bound() {
        // Whatever shortcut update_operational_space takes, it keeps the operational-space terms
        // exactly when cond(J M^-1 J^T) <= MAX_CONDITION: Jacobians from well conditioned to
        // singular (one row shrinking to zero), on both sides of the bound.
        let mut kept = 0;
        for e in 0..60 {
            let mut s = state();
            let shrink = 10f64.powf(-0.15 * e as f64);
            for c in 0..ARM_JOINTS {
                s.jacobian[(4, c)] *= shrink;
            }
            s.update_operational_space();
            let m_inv = s.mass_matrix.try_inverse().unwrap();
            let eigen = (s.jacobian * m_inv * s.jacobian.transpose()).symmetric_eigenvalues();
            let expected = eigen.min() > 0.0 && eigen.max() / eigen.min() <= MAX_CONDITION;
            assert_eq!(s.operational.is_some(), expected, "shrink {shrink:e}");
            kept += usize::from(expected);
        }
        assert!(kept > 5 && kept < 55, "{kept}");
    }
}
