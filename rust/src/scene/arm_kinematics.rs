//! Where an arm's joints and grip are at a posture, where its base goes, and the posture that
//! puts the grip on a pose: pure nalgebra (no rapier), for any [`ArmModel`], for the base
//! placement and the multibody build in `arm.rs` and for the replay of recorded joint angles.

use nalgebra::{DMatrix, DVector, Isometry3, Translation3, UnitQuaternion, Vector3};

use super::arm_config::ArmConfig;
use super::arm_model::ArmModel;
use crate::error::{Error, Result};

/// Points along an arm with base pose `base` at posture `q` (rad, one per joint), world (m):
/// the base, each joint and the grip, base first (`dof + 2` points). A polyline through them
/// draws the arm.
pub fn arm_points(model: &ArmModel, base: &Isometry3<f64>, q: &[f64]) -> Vec<Vector3<f64>> {
    let frames = model.link_frames(q);
    let grip = frames[frames.len() - 1] * model.tool;
    std::iter::once(base.translation.vector)
        .chain(frames.iter().map(|f| (base * f).translation.vector))
        .chain(std::iter::once((base * grip).translation.vector))
        .collect()
}

/// Base pose of an arm whose rest posture must put the grip on `grip` (m, world), with the base
/// upright (z up) and turned about z so that the rest posture reaches along the horizontal
/// direction `toward` (need not be normalised; only its x, y are used).
pub(crate) fn base_pose(
    model: &ArmModel,
    rest: &[f64],
    grip: &Vector3<f64>,
    toward: &Vector3<f64>,
) -> Isometry3<f64> {
    let reach = model.grip_pose(rest).translation.vector;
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
) -> Result<(Isometry3<f64>, Vec<f64>)> {
    let (model, rest) = (&config.model, &config.rest_posture);
    let Some(bases) = &config.bases else {
        return Ok((
            base_pose(model, rest, &start[k], &inward(start, k)),
            rest.clone(),
        ));
    };
    let toward = start[k] - bases[k];
    let rotation = UnitQuaternion::from_scaled_axis(Vector3::z() * toward.y.atan2(toward.x));
    let base = Isometry3::from_parts(Translation3::from(bases[k]), rotation);
    let target = Isometry3::from_parts(
        Translation3::from(rotation.inverse() * toward),
        model.grip_pose(rest).rotation,
    );
    let posture = solve_posture(model, &target, rest).ok_or_else(|| {
        Error::invalid(
            format!("arm.bases[{k}]"),
            format!(
                "a base from which start[{k}] is reachable by '{}'",
                model.name
            ),
            format!("{:?}", bases[k].as_slice()),
        )
    })?;
    Ok((base, posture))
}

/// The posture (rad) that puts the grip at `target` (relative to the base), found by damped
/// least squares from `seed` with the redundancy pulled towards `seed`, inside the model's
/// limits. `None` when no posture within the limits reaches it to 1e-9 m and 1e-9 rad.
pub(crate) fn solve_posture(
    model: &ArmModel,
    target: &Isometry3<f64>,
    seed: &[f64],
) -> Option<Vec<f64>> {
    let n = model.dof();
    let error = |q: &[f64]| {
        let pose = model.grip_pose(q);
        let mut e = DVector::<f64>::zeros(6);
        e.fixed_rows_mut::<3>(0)
            .copy_from(&(target.translation.vector - pose.translation.vector));
        e.fixed_rows_mut::<3>(3)
            .copy_from(&(target.rotation * pose.rotation.inverse()).scaled_axis());
        e
    };
    let mut q = seed.to_vec();
    for _ in 0..500 {
        let e = error(&q);
        if e.fixed_rows::<3>(0).norm() < 1e-9 && e.fixed_rows::<3>(3).norm() < 1e-9 {
            return Some(q);
        }
        // Central differences of the error: the Jacobian with a minus sign, accurate to 1e-10.
        let h = 1e-6;
        let mut j = DMatrix::<f64>::zeros(6, n);
        for i in 0..n {
            let (mut up, mut down) = (q.clone(), q.clone());
            up[i] += h;
            down[i] -= h;
            j.set_column(i, &((error(&down) - error(&up)) / (2.0 * h)));
        }
        // Exact pseudo-inverse, so the pull towards the seed stays in the null space and the
        // fixed point is e = 0 (for six joints or fewer, J^T (J J^T)^-1 with n = 6, else the
        // least-squares J^+ = (J^T J)^-1 J^T); steps are capped at 0.1 rad to stay in the
        // linear range.
        let pinv = if n >= 6 {
            j.transpose() * (&j * j.transpose()).try_inverse()?
        } else {
            (j.transpose() * &j).try_inverse()? * j.transpose()
        };
        let toward_seed = DVector::<f64>::from_fn(n, |i, _| seed[i] - q[i]);
        let null = (DMatrix::<f64>::identity(n, n) - &pinv * &j) * toward_seed;
        let mut step = pinv * e + null * 0.1;
        let size = step.amax();
        if size > 0.1 {
            step *= 0.1 / size;
        }
        for (i, joint) in model.joints.iter().enumerate() {
            q[i] = (q[i] + step[i]).clamp(joint.lower, joint.upper);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_posture_solver_reaches_a_grip_pose_from_the_rest_posture() {
        let config = ArmConfig::default();
        let (model, rest) = (&config.model, &config.rest_posture);
        let target = Translation3::new(0.15, 0.2, -0.1) * model.grip_pose(rest);
        let q = solve_posture(model, &target, rest).unwrap();
        let reached = model.grip_pose(&q);
        assert!((reached.translation.vector - target.translation.vector).norm() < 1e-9);
        assert!(reached.rotation.angle_to(&target.rotation) < 1e-9);
        // Out of reach: none.
        let far = Translation3::new(2.0, 0.0, 0.0) * model.grip_pose(rest);
        assert!(solve_posture(model, &far, rest).is_none());
    }

    #[test]
    fn the_base_pose_puts_the_rest_grip_on_target() {
        let config = ArmConfig::default();
        let grip = Vector3::new(0.3, -0.2, 0.1);
        let base = base_pose(
            &config.model,
            &config.rest_posture,
            &grip,
            &Vector3::new(0.0, 1.0, 0.0),
        );
        let reached = base * config.model.grip_pose(&config.rest_posture);
        assert!((reached.translation.vector - grip).norm() < 1e-12);
        // The rest posture reaches along +y, level: the base is straight behind (-y), lower.
        let behind = grip - base.translation.vector;
        assert!(
            behind.x.abs() < 1e-12 && behind.y > 0.3 && behind.z > 0.3,
            "{behind}"
        );
    }

    #[test]
    fn the_arm_points_end_on_the_grip() {
        let config = ArmConfig::default();
        let base = Isometry3::translation(0.1, 0.2, 0.3);
        let points = arm_points(&config.model, &base, &config.rest_posture);
        assert_eq!(points.len(), config.dof() + 2);
        let grip = base * config.model.grip_pose(&config.rest_posture);
        assert_eq!(points[0], base.translation.vector);
        assert!((points[points.len() - 1] - grip.translation.vector).norm() < 1e-15);
    }
}
