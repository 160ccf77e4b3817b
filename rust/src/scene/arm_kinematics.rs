//! Geometry of the LWR 4+-like arm and its forward kinematics, pure nalgebra (no rapier): where
//! the joints, link centres of mass and the grip are, for the base placement and the multibody
//! build in `arm.rs`.
//!
//! At the zero posture the arm stands straight up along the base's z axis. Joint `i` sits at
//! height `JOINT_HEIGHTS[i]` and turns about `AXES[i]` (alternating z and y, as the LWR's
//! A1..A7); link `i` is the body that joint `i` moves. Link frames sit at their joint with the
//! base's orientation at the zero posture, so
//!
//! ```text
//! T_link_i(q) = T_link_{i-1}(q) * Trans(0, 0, h_i - h_{i-1}) * Rot(axis_i, q_i)
//! ```
//!
//! The LWR's A4 turns about -y; here every y joint turns about +y, which only flips the sign of
//! `q_4` (the limits are symmetric).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::arm_config::{ArmConfig, ARM_JOINTS};
use crate::error::{Error, Result};

/// Joint axes in the link frames (and in the base frame at the zero posture).
pub(crate) const AXES: [Vector3<f64>; ARM_JOINTS] = {
    let z = Vector3::new(0.0, 0.0, 1.0);
    let y = Vector3::new(0.0, 1.0, 0.0);
    [z, y, z, y, z, y, z]
};

/// Height of joint `i` above the base at the zero posture (m): A2 at 0.31 m (shoulder), A4 at
/// 0.31 + 0.40 (elbow), A6 and A7 at 0.71 + 0.39 (wrist); A3 and A5 turn about the link's
/// own axis, so their height only splits the upper and lower arm into two bodies.
pub(crate) const JOINT_HEIGHTS: [f64; ARM_JOINTS] = [0.0, 0.31, 0.51, 0.71, 0.905, 1.10, 1.10];

/// Distance from the wrist (A6, A7) to the flange along the last link (m).
pub(crate) const FLANGE_OFFSET: f64 = 0.078;

/// Centre of mass of link `i` on its own z axis (m from its joint): mid-segment, except the
/// last link, whose centre of mass *is* the grip point on the flange. The beam's joint attaches
/// there, so the joint's force read-out stays exact and the grip has no lever arm.
pub(crate) const COM_HEIGHTS: [f64; ARM_JOINTS] =
    [0.155, 0.1, 0.1, 0.0975, 0.0975, 0.0, FLANGE_OFFSET];

/// Length of the cylinder each link's inertia is computed for (m).
const INERTIA_LENGTHS: [f64; ARM_JOINTS] = [0.31, 0.2, 0.2, 0.195, 0.195, 0.1, 0.1];

/// Radius of the links' inertia cylinders (m); the LWR's links are about 12 cm thick.
const LINK_RADIUS: f64 = 0.06;

/// Principal moments of inertia (kg m²) of link `i` of mass `mass` about its own x, y, z axes
/// (through its centre of mass): a solid cylinder along z, `I_z = m r² / 2`,
/// `I_x = I_y = m (3 r² + l²) / 12`.
pub(crate) fn link_inertia(i: usize, mass: f64) -> Vector3<f64> {
    let (r, l) = (LINK_RADIUS, INERTIA_LENGTHS[i]);
    let across = mass * (3.0 * r * r + l * l) / 12.0;
    Vector3::new(across, across, mass * r * r / 2.0)
}

/// Offset of joint `i` from joint `i - 1` in link `i - 1`'s frame (from the base for `i = 0`).
pub(crate) fn joint_offset(i: usize) -> Vector3<f64> {
    let below = if i == 0 { 0.0 } else { JOINT_HEIGHTS[i - 1] };
    Vector3::new(0.0, 0.0, JOINT_HEIGHTS[i] - below)
}

/// The link frames at posture `q` (rad), relative to the base.
pub(crate) fn link_frames(q: &[f64; ARM_JOINTS]) -> [Isometry3<f64>; ARM_JOINTS] {
    let mut frame = Isometry3::identity();
    std::array::from_fn(|i| {
        let turn = UnitQuaternion::from_scaled_axis(AXES[i] * q[i]);
        frame = frame * Translation3::from(joint_offset(i)) * turn;
        frame
    })
}

/// Pose of the grip (the last link's centre of mass on the flange, oriented like the last link)
/// at posture `q`, relative to the base.
pub(crate) fn grip_pose(q: &[f64; ARM_JOINTS]) -> Isometry3<f64> {
    let last = link_frames(q)[ARM_JOINTS - 1];
    last * Translation3::new(0.0, 0.0, COM_HEIGHTS[ARM_JOINTS - 1])
}

/// Points along arm `base`'s chain at posture `q` (rad), world (m): the base, the seven joints
/// (A1 at the base, A6 and A7 together at the wrist) and the grip, base first. A polyline
/// through them draws the arm.
pub fn arm_points(base: &Isometry3<f64>, q: &[f64; ARM_JOINTS]) -> [Vector3<f64>; ARM_JOINTS + 2] {
    let frames = link_frames(q);
    let grip = grip_pose(q);
    std::array::from_fn(|i| match i {
        0 => base.translation.vector,
        i if i <= ARM_JOINTS => (base * frames[i - 1]).translation.vector,
        _ => (base * grip).translation.vector,
    })
}

/// Base pose of an arm whose rest posture must put the grip on `grip` (m, world), with the base
/// upright (z up) and turned about z so that the rest posture reaches along the horizontal
/// direction `toward` (need not be normalised; only its x, y are used).
pub(crate) fn base_pose(
    rest: &[f64; ARM_JOINTS],
    grip: &Vector3<f64>,
    toward: &Vector3<f64>,
) -> Isometry3<f64> {
    let reach = grip_pose(rest).translation.vector;
    // Yaw that turns the rest posture's horizontal reach onto `toward`.
    let yaw = toward.y.atan2(toward.x) - reach.y.atan2(reach.x);
    let rotation = UnitQuaternion::from_scaled_axis(Vector3::z() * yaw);
    Isometry3::from_parts(Translation3::from(grip - rotation * reach), rotation)
}

/// Which way arm `k`'s grip at `start[k]` reaches at the start (the rest posture's horizontal
/// reach is turned onto it): towards the other grip of a pair, towards the grips' centroid for
/// three or more, so that every base stands outboard.
pub(crate) fn inward(start: &[Vector3<f64>], k: usize) -> Vector3<f64> {
    if start.len() == 2 {
        start[1 - k] - start[k]
    } else {
        start.iter().sum::<Vector3<f64>>() / start.len() as f64 - start[k]
    }
}

/// Base pose (world) and start posture (rad) of arm `k` of those whose grips start at `start`:
/// outboard at the rest posture ([`base_pose`], facing [`inward`]) without `config.bases`, else
/// at the given base facing its grip, with the posture solved for. Errors if a given base cannot
/// reach its grip.
pub(crate) fn placement(
    config: &ArmConfig,
    start: &[Vector3<f64>],
    k: usize,
) -> Result<(Isometry3<f64>, [f64; ARM_JOINTS])> {
    let rest = config.rest_posture;
    let Some(bases) = &config.bases else {
        return Ok((base_pose(&rest, &start[k], &inward(start, k)), rest));
    };
    let toward = start[k] - bases[k];
    let rotation = UnitQuaternion::from_scaled_axis(Vector3::z() * toward.y.atan2(toward.x));
    let base = Isometry3::from_parts(Translation3::from(bases[k]), rotation);
    let target = Isometry3::from_parts(
        Translation3::from(rotation.inverse() * toward),
        grip_pose(&rest).rotation,
    );
    let posture = solve_posture(&target, &rest, &config.joint_limits).ok_or_else(|| {
        Error::invalid(
            format!("arm.bases[{k}]"),
            format!("a base from which start[{k}] is reachable (about 0.8 m)"),
            format!("{:?}", bases[k].as_slice()),
        )
    })?;
    Ok((base, posture))
}

/// The posture (rad) that puts the grip at `target` (relative to the base), found by damped
/// least squares from `seed` with the redundancy pulled towards `seed`, inside `limits` (rad).
/// `None` when no posture within the limits reaches it to 1e-9 m and 1e-9 rad.
pub(crate) fn solve_posture(
    target: &Isometry3<f64>,
    seed: &[f64; ARM_JOINTS],
    limits: &[f64; ARM_JOINTS],
) -> Option<[f64; ARM_JOINTS]> {
    use nalgebra::{Matrix6, SMatrix, SVector};
    let error = |q: &[f64; ARM_JOINTS]| {
        let pose = grip_pose(q);
        let mut e = SVector::<f64, 6>::zeros();
        e.fixed_rows_mut::<3>(0)
            .copy_from(&(target.translation.vector - pose.translation.vector));
        e.fixed_rows_mut::<3>(3)
            .copy_from(&(target.rotation * pose.rotation.inverse()).scaled_axis());
        e
    };
    let mut q = *seed;
    for _ in 0..500 {
        let e = error(&q);
        if e.fixed_rows::<3>(0).norm() < 1e-9 && e.fixed_rows::<3>(3).norm() < 1e-9 {
            return Some(q);
        }
        // Central differences of the error: the Jacobian with a minus sign, accurate to 1e-10.
        let h = 1e-6;
        let mut j = SMatrix::<f64, 6, ARM_JOINTS>::zeros();
        for i in 0..ARM_JOINTS {
            let (mut up, mut down) = (q, q);
            up[i] += h;
            down[i] -= h;
            j.set_column(i, &((error(&down) - error(&up)) / (2.0 * h)));
        }
        // Exact pseudo-inverse, so the pull towards the seed stays in the null space and the
        // fixed point is e = 0; steps are capped at 0.1 rad to stay in the linear range.
        let jjt: Matrix6<f64> = j * j.transpose();
        let pinv = j.transpose() * jjt.try_inverse()?;
        let toward_seed = SVector::<f64, ARM_JOINTS>::from_fn(|i, _| seed[i] - q[i]);
        let null = (SMatrix::<f64, ARM_JOINTS, ARM_JOINTS>::identity() - pinv * j) * toward_seed;
        let mut step = pinv * e + null * 0.1;
        let size = step.amax();
        if size > 0.1 {
            step *= 0.1 / size;
        }
        for i in 0..ARM_JOINTS {
            q[i] = (q[i] + step[i]).clamp(-limits[i], limits[i]);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zero_posture_stands_straight_up() {
        let grip = grip_pose(&[0.0; ARM_JOINTS]);
        let expected = JOINT_HEIGHTS[6] + FLANGE_OFFSET;
        assert!((grip.translation.vector - Vector3::z() * expected).norm() < 1e-15);
    }

    #[test]
    fn the_shoulder_tilts_the_arm_towards_plus_x() {
        // Joint 2 turns about +y: a positive angle tips the upper arm towards +x.
        let mut q = [0.0; ARM_JOINTS];
        q[1] = std::f64::consts::FRAC_PI_2;
        let grip = grip_pose(&q).translation.vector;
        let length = JOINT_HEIGHTS[6] + FLANGE_OFFSET - JOINT_HEIGHTS[1];
        assert!((grip - Vector3::new(length, 0.0, JOINT_HEIGHTS[1])).norm() < 1e-12);
    }

    #[test]
    fn the_posture_solver_reaches_a_grip_pose_from_the_rest_posture() {
        let config = super::super::arm_config::ArmConfig::default();
        let rest = config.rest_posture;
        let target = Translation3::new(0.15, 0.2, -0.1) * grip_pose(&rest);
        let q = solve_posture(&target, &rest, &config.joint_limits).unwrap();
        let reached = grip_pose(&q);
        assert!((reached.translation.vector - target.translation.vector).norm() < 1e-9);
        assert!(reached.rotation.angle_to(&target.rotation) < 1e-9);
        // Out of reach: none.
        let far = Translation3::new(2.0, 0.0, 0.0) * grip_pose(&rest);
        assert!(solve_posture(&far, &rest, &config.joint_limits).is_none());
    }

    #[test]
    fn the_base_pose_puts_the_rest_grip_on_target() {
        let rest = super::super::arm_config::ArmConfig::default().rest_posture;
        let grip = Vector3::new(0.3, -0.2, 0.1);
        let base = base_pose(&rest, &grip, &Vector3::new(0.0, 1.0, 0.0));
        let reached = base * grip_pose(&rest);
        assert!((reached.translation.vector - grip).norm() < 1e-12);
        // The rest posture reaches along +y, level: the base is straight behind (-y), lower.
        let behind = grip - base.translation.vector;
        assert!(
            behind.x.abs() < 1e-12 && behind.y > 0.3 && behind.z > 0.3,
            "{behind}"
        );
    }
}
