//! The arm's Cartesian impedance controller as pure math on nalgebra matrices (no rapier): the
//! joint torques of [`super::ArmConfig`]'s control law from the Jacobians, the mass matrix and
//! the state that `arm.rs` reads out of the multibody each step (1 kHz at `dt = 1 ms`).
//!
//! An arm has any number of joints ([`super::ArmModel`]), so joint-space quantities are
//! dynamically sized; every one of them lives in [`ArmState`], allocated when the arm is built,
//! and each step updates them in place (`gemm`, `gemv`, Cholesky solves into kept buffers), so
//! the controller allocates nothing per step (`tests/no_alloc.rs`).

use std::ops::AddAssign;

use nalgebra::{Cholesky, DMatrix, DVector, Matrix3xX, Matrix6, Matrix6xX, MatrixXx6, SVector};
use nalgebra::{UnitQuaternion, Vector3, Vector6};

use super::arm_config::ArmConfig;

/// Joint-space vector (rad, rad/s or N m), one entry per joint.
pub(crate) type Joints = DVector<f64>;
/// Joint-space matrix, e.g. the mass matrix `M(q)` (kg m²).
pub(crate) type JointMatrix = DMatrix<f64>;
/// Geometric Jacobian of one point of a link, `6 x n`: rows 0..3 its linear velocity (m/s per
/// rad/s), rows 3..6 the link's angular velocity (world frame).
pub(crate) type Jacobian = Matrix6xX<f64>;

/// What the controller reads from the arm at the start of a step, and its working storage.
pub(crate) struct ArmState {
    /// Joint angles `q` (rad).
    pub q: Joints,
    /// Joint velocities `q'` (rad/s).
    pub qd: Joints,
    /// Jacobian of the grip (the tool point on the last link).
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
    /// `M^-1` (valid when `has_operational`).
    m_inv: JointMatrix,
    /// The operational-space inertia `Lambda_6 = (J M^-1 J^T)^-1` (kg, kg m²; valid when
    /// `has_operational`).
    lambda: Matrix6<f64>,
    /// Whether `m_inv` and `lambda` hold this step's values: false at a singularity, with fewer
    /// than six joints, or before [`ArmState::update_operational_space`].
    has_operational: bool,
    /// Scratch: the Cholesky factor's storage (n x n).
    factor: JointMatrix,
    /// Scratch: `J^T` and `M^-1 J^T` (n x 6).
    jt: MatrixXx6<f64>,
    mj: MatrixXx6<f64>,
    /// Scratch: a link's `I_i J_w,i` (3 x n), for [`ArmState::add_link`].
    inertia_jw: Matrix3xX<f64>,
    /// Scratch: a Jacobian difference (6 x n).
    diff: Jacobian,
    /// Scratch: joint-space vectors for the torques.
    task: Joints,
    tau0: Joints,
    m_inv_tau: Joints,
}

impl ArmState {
    /// A state at rest for an arm of `n` joints, before the first read-out.
    pub fn new(n: usize, rotation: UnitQuaternion<f64>) -> Self {
        Self {
            q: Joints::zeros(n),
            qd: Joints::zeros(n),
            jacobian: Jacobian::zeros(n),
            mass_matrix: JointMatrix::identity(n, n),
            gravity_torque: Joints::zeros(n),
            bias_torque: Joints::zeros(n),
            grip_bias: SVector::zeros(),
            rotation,
            m_inv: JointMatrix::identity(n, n),
            lambda: Matrix6::identity(),
            has_operational: false,
            factor: JointMatrix::zeros(n, n),
            jt: MatrixXx6::zeros(n),
            mj: MatrixXx6::zeros(n),
            inertia_jw: Matrix3xX::zeros(n),
            diff: Jacobian::zeros(n),
            task: Joints::zeros(n),
            tau0: Joints::zeros(n),
            m_inv_tau: Joints::zeros(n),
        }
    }

    /// Clears the sums that [`ArmState::add_link`] builds.
    pub fn clear_sums(&mut self) {
        self.mass_matrix.fill(0.0);
        self.gravity_torque.fill(0.0);
        self.bias_torque.fill(0.0);
    }

    /// Adds one link of mass `m` (kg) and world inertia `inertia` (kg m², about its centre of
    /// mass) with centre-of-mass Jacobian `jac`, previous Jacobian `previous` (`None` on the
    /// first step) and step `dt` (s) to the mass matrix, the gravity torques under `gravity`
    /// (m/s²) and the velocity-product torques; returns the link's `J' q'`.
    pub fn add_link(
        &mut self,
        jac: &Jacobian,
        previous: Option<&Jacobian>,
        m: f64,
        inertia: &nalgebra::Matrix3<f64>,
        gravity: &Vector3<f64>,
        dt: f64,
    ) -> Vector6<f64> {
        let (jv, jw) = (jac.fixed_rows::<3>(0), jac.fixed_rows::<3>(3));
        self.mass_matrix.gemm_tr(m, &jv, &jv, 1.0);
        self.inertia_jw.gemm(1.0, inertia, &jw, 0.0);
        self.mass_matrix.gemm_tr(1.0, &jw, &self.inertia_jw, 1.0);
        self.gravity_torque.gemv_tr(-m, &jv, gravity, 1.0);
        // Velocity-product terms: the link's acceleration at zero joint acceleration, J' q'
        // (finite difference over the step), and the gyroscopic torque w x I w.
        let bias = match previous {
            Some(p) => self.velocity_product(jac, p, dt),
            None => Vector6::zeros(),
        };
        let omega: Vector3<f64> = jw * &self.qd;
        let linear = bias.fixed_rows::<3>(0) * m;
        let angular = inertia * bias.fixed_rows::<3>(3) + omega.cross(&(inertia * omega));
        self.bias_torque.gemv_tr(1.0, &jv, &linear, 1.0);
        self.bias_torque.gemv_tr(1.0, &jw, &angular, 1.0);
        bias
    }

    /// `(J - J_prev) q' / dt`: a point's velocity-product acceleration `J' q'`.
    pub fn velocity_product(
        &mut self,
        jac: &Jacobian,
        previous: &Jacobian,
        dt: f64,
    ) -> Vector6<f64> {
        self.diff.copy_from(jac);
        self.diff -= previous;
        &self.diff * &self.qd / dt
    }

    /// `M^-1` and the operational-space inertia `Lambda_6`, when this step has them.
    pub fn operational(&self) -> Option<(&JointMatrix, &Matrix6<f64>)> {
        self.has_operational.then_some((&self.m_inv, &self.lambda))
    }

    /// Computes `M^-1` and `Lambda_6 = (J M^-1 J^T)^-1` from `mass_matrix` and `jacobian`
    /// (once per step: the feed-forward and the null space both need them). Near a singularity
    /// (stretched arm, wrist on the first axis) `J M^-1 J^T` loses rank and `Lambda_6` grows
    /// without bound along the lost direction; beyond a condition number of [`MAX_CONDITION`]
    /// the operational-space terms are dropped and the arm falls back to the plain `J^T`
    /// impedance, which stays bounded there. With fewer than six joints `J M^-1 J^T` has rank
    /// below 6 always: the same fallback.
    pub fn update_operational_space(&mut self) {
        self.has_operational = false;
        let n = self.q.len();
        if n < 6 {
            return;
        }
        self.factor.copy_from(&self.mass_matrix);
        let storage = std::mem::replace(&mut self.factor, JointMatrix::zeros(0, 0));
        let Some(cholesky) = Cholesky::new(storage) else {
            self.factor = JointMatrix::zeros(n, n);
            return;
        };
        self.m_inv.fill_with_identity();
        cholesky.solve_mut(&mut self.m_inv);
        self.factor = cholesky.unpack_dirty();
        // J M^-1 J^T = J (M^-1 J^T), column by column: nalgebra's `gemm` hands matrices over
        // 5 x 5 to `matrixmultiply`, which allocates a packing buffer on every call.
        self.jt.tr_copy_from(&self.jacobian);
        for c in 0..6 {
            self.mj
                .column_mut(c)
                .gemv(1.0, &self.m_inv, &self.jt.column(c), 0.0);
        }
        let inverse_lambda = Matrix6::from_fn(|r, c| self.jt.column(r).dot(&self.mj.column(c)));
        // Not positive definite in floating point: far beyond any condition bound.
        let Some(lambda) = inverse_lambda.cholesky().map(|c| c.inverse()) else {
            return;
        };
        // The condition number is at most trace(A) trace(A^-1) (each trace bounds its largest
        // eigenvalue); only when that bound does not settle it are the eigenvalues computed.
        // Same decision as always computing them, at a fraction of the cost.
        if inverse_lambda.trace() * lambda.trace() >= MAX_CONDITION {
            let eigen = inverse_lambda.symmetric_eigenvalues();
            if eigen.min() * MAX_CONDITION < eigen.max() {
                return;
            }
        }
        self.lambda = lambda;
        self.has_operational = true;
    }
}

/// `lambda_max(M^-1 J^T diag(D, D_r) J)` (1/s): the fastest rate at which the grip's
/// damping `D` (N s/m, 3 x 3) and rotational damping `d_r` (N m s/rad) brake the joints at the
/// posture of `state`. The controller applies them explicitly once per step, which is stable
/// while this rate times `dt` stays below 2 (the damped mode's factor `1 - rate dt` per step).
/// `None` if `M` is not positive definite.
pub(crate) fn damping_rate(state: &ArmState, d: &nalgebra::Matrix3<f64>, d_r: f64) -> Option<f64> {
    let mut d6 = Matrix6::zeros();
    d6.fixed_view_mut::<3, 3>(0, 0).copy_from(d);
    d6.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(nalgebra::Matrix3::identity() * d_r));
    let c = state.jacobian.transpose() * d6 * &state.jacobian;
    // M = L L^T: the eigenvalues of M^-1 C are those of L^-1 C L^-T, symmetric.
    let l = state.mass_matrix.clone().cholesky()?.l();
    let x = l.solve_lower_triangular(&c)?;
    let a = l.solve_lower_triangular(&x.transpose())?;
    let a = (&a + a.transpose()) * 0.5;
    Some(a.symmetric_eigenvalues().max())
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
    let (_, lambda) = state.operational()?;
    let mut acc = -state.grip_bias;
    acc.fixed_rows_mut::<3>(0).add_assign(a);
    Some(lambda * acc)
}

/// Joint torques (N m, into `tau`) of the control law in [`ArmConfig`] for the Cartesian grip
/// force `force` (N, world; the impedance command of eq (11), or zero while held) and the
/// feed-forward torque `torque_ff` (N m) of [`feed_forward`], holding the orientation `target`
/// (when `Some`: the arm's own `K_r theta - D_r w`; `None` with rigid grips, whose rotational
/// impedance the caller has put in `torque_ff`) and the rest posture in the null space, plus
/// gravity, Coriolis and centrifugal compensation.
pub(crate) fn joint_torques(
    config: &ArmConfig,
    state: &mut ArmState,
    force: &Vector3<f64>,
    torque_ff: &Vector3<f64>,
    target: Option<&UnitQuaternion<f64>>,
    tau: &mut Joints,
) {
    let j = &state.jacobian;
    let torque = match target {
        Some(target) => {
            let omega: Vector3<f64> = j.fixed_rows::<3>(3) * &state.qd;
            // Rotation vector of the turn from now back to the target orientation.
            let theta = (target * state.rotation.inverse()).scaled_axis();
            torque_ff + theta * config.rotational_stiffness - omega * config.rotational_damping
        }
        None => *torque_ff,
    };
    let mut wrench = SVector::<f64, 6>::zeros();
    wrench.fixed_rows_mut::<3>(0).copy_from(force);
    wrench.fixed_rows_mut::<3>(3).copy_from(&torque);
    state.task.gemv_tr(1.0, j, &wrench, 0.0);

    for i in 0..state.tau0.len() {
        state.tau0[i] = -(state.q[i] - config.rest_posture[i]) * config.null_stiffness
            - state.qd[i] * config.null_damping;
    }
    tau.copy_from(&state.task);
    null_space_torque(state, tau);
    guard_limits(config, state, tau);
    *tau += &state.gravity_torque;
    *tau += &state.bias_torque;
}

/// Adds `N^T tau_0` to `tau`, with `N^T = I - J^T Lambda_6 J M^-1` and `Lambda_6 = (J M^-1
/// J^T)^-1`: the torques it passes make no force or torque at the grip for the arm's own
/// dynamics (Khatib's dynamically consistent null space), so the posture term cannot disturb the
/// impedance. Evaluated right to left, `tau_0 - J^T (Lambda_6 (J (M^-1 tau_0)))`, never forming
/// the n x n projector. Nothing at a singularity, where the posture term is dropped.
fn null_space_torque(state: &mut ArmState, tau: &mut Joints) {
    if !state.has_operational {
        return;
    }
    state.m_inv_tau.gemv(1.0, &state.m_inv, &state.tau0, 0.0);
    let at_grip: Vector6<f64> = state.lambda * (&state.jacobian * &state.m_inv_tau);
    *tau += &state.tau0;
    tau.gemv_tr(-1.0, &state.jacobian, &at_grip, 1.0);
}

/// The joint-limit guard of [`ArmConfig::limit_band`], applied to the control torques `tau`
/// (N m, without the gravity and Coriolis compensation).
fn guard_limits(config: &ArmConfig, state: &ArmState, tau: &mut Joints) {
    let band = config.limit_band;
    if band <= 0.0 {
        return;
    }
    let w = 2.0 * std::f64::consts::PI * config.limit_frequency;
    for (i, joint) in config.model.joints.iter().enumerate() {
        let q = state.q[i];
        // How deep into the band before the nearer limit, and +1 towards that limit.
        let (depth, towards) = if q > joint.upper - band {
            (q - (joint.upper - band), 1.0)
        } else if q < joint.lower + band {
            ((joint.lower + band) - q, -1.0)
        } else {
            continue;
        };
        if tau[i] * towards > 0.0 {
            tau[i] *= (1.0 - depth / band).max(0.0);
        }
        let speed = (state.qd[i] * towards).max(0.0);
        tau[i] -= towards * state.mass_matrix[(i, i)] * (w * w * depth + 2.0 * w * speed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 7-joint state with a full-rank Jacobian and a diagonal mass matrix.
    fn state() -> ArmState {
        let mut s = ArmState::new(7, UnitQuaternion::identity());
        for i in 0..6 {
            s.jacobian[(i, i)] = 1.0 + i as f64 * 0.1;
        }
        s.jacobian[(0, 6)] = 0.5;
        s.mass_matrix = JointMatrix::from_diagonal(&Joints::from_fn(7, |i, _| 1.0 + i as f64));
        s.update_operational_space();
        s
    }

    #[test]
    fn null_space_torques_make_no_grip_acceleration() {
        // J M^-1 N^T tau0 = 0: the posture term does not accelerate the grip.
        let mut s = state();
        s.tau0 = Joints::from_fn(7, |i, _| (i as f64 - 3.0) * 0.7);
        let mut passed = Joints::zeros(7);
        null_space_torque(&mut s, &mut passed);
        let m_inv = s.mass_matrix.clone().try_inverse().unwrap();
        let acc = &s.jacobian * m_inv * &passed;
        assert!(acc.norm() < 1e-12, "{acc}");
        assert!(passed.norm() > 0.1);
        // The same as the explicit projector I - J^T Lambda_6 J M^-1.
        let (m_inv, lambda) = s.operational().unwrap();
        let projector =
            JointMatrix::identity(7, 7) - s.jacobian.transpose() * lambda * &s.jacobian * m_inv;
        assert!((projector * &s.tau0 - &passed).norm() < 1e-12);
    }

    #[test]
    fn a_grip_force_maps_through_the_jacobian_transpose() {
        let mut s = state();
        let config = ArmConfig {
            rest_posture: vec![0.0; 7],
            ..ArmConfig::default()
        };
        let force = Vector3::new(1.0, -2.0, 3.0);
        let mut tau = Joints::zeros(7);
        joint_torques(
            &config,
            &mut s,
            &force,
            &Vector3::zeros(),
            Some(&UnitQuaternion::identity()),
            &mut tau,
        );
        let expected = s.jacobian.fixed_rows::<3>(0).transpose() * force;
        assert!((tau - expected).norm() < 1e-12);
    }

    #[test]
    fn the_guard_fades_the_push_into_a_limit_and_pushes_back() {
        let config = ArmConfig::default();
        let mut s = state();
        let limit = config.model.joints[2].upper;
        let band = config.limit_band;
        let push = Joints::from_element(7, 5.0);
        // Outside the band nothing changes, whichever way the torque points.
        s.q[2] = limit - 1.5 * band;
        let mut tau = push.clone();
        guard_limits(&config, &s, &mut tau);
        assert_eq!(tau, push);
        // At the limit, moving on into it: the push is gone and the bumper pushes back.
        s.q[2] = limit;
        s.qd[2] = 0.3;
        let mut tau = push.clone();
        guard_limits(&config, &s, &mut tau);
        assert!(tau[2] < -s.mass_matrix[(2, 2)] * 100.0, "{}", tau[2]);
        // Half-way into the band at rest: half the push, less the spring.
        s.q[2] = -(limit - 0.5 * band);
        s.qd[2] = 0.0;
        let mut tau = -push.clone();
        guard_limits(&config, &s, &mut tau);
        assert!(tau[2] > -2.5 + 1e-9, "{}", tau[2]);
        // A torque away from the limit is kept, and only the spring is added to it.
        let mut away = push.clone();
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
            for c in 0..7 {
                s.jacobian[(4, c)] *= shrink;
            }
            s.update_operational_space();
            let m_inv = s.mass_matrix.clone().try_inverse().unwrap();
            let eigen: nalgebra::Vector6<f64> =
                (&s.jacobian * m_inv * s.jacobian.transpose()).symmetric_eigenvalues();
            let expected = eigen.min() > 0.0 && eigen.max() / eigen.min() <= MAX_CONDITION;
            assert_eq!(s.operational().is_some(), expected, "shrink {shrink:e}");
            kept += usize::from(expected);
        }
        assert!(kept > 5 && kept < 55, "{kept}");
    }
}
