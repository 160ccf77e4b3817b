//! The impedance law of eq (11) against the physics it promises.
//!
//! A point mass `M` driven by `Impedance::force` must obey `M e'' + D e' + K e = zeta`. With the
//! paper's gains (omega = 4 rad/s, damping ratio 1.5) a step in the desired position decays as the
//! sum of two real exponentials; we integrate the point mass with a fine RK4 written here (not the
//! crate's integrator, so the test does not share code with what it checks) and compare.

use coopdmp::impedance::{DesiredState, Impedance, ImpedanceGains, RotationalGains};
use coopdmp::Error;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// `e(t)` of `M e'' + D e' + K e = 0` with `e(0) = e0`, `e'(0) = 0`, overdamped, per axis.
fn overdamped_step(e0: f64, m: f64, d: f64, k: f64, t: f64) -> f64 {
    let omega = (k / m).sqrt();
    let ratio = d / (2.0 * (k * m).sqrt());
    assert!(ratio > 1.0);
    let root = (ratio * ratio - 1.0).sqrt();
    let (l1, l2) = (omega * (ratio - root), omega * (ratio + root));
    e0 * (l2 * (-l1 * t).exp() - l1 * (-l2 * t).exp()) / (l2 - l1)
}

#[test]
fn paper_gains_have_the_stated_frequency_and_damping_ratio() {
    let g = ImpedanceGains::default();
    let (m, d, k) = (g.mass[(0, 0)], g.damping[(0, 0)], g.stiffness[(0, 0)]);
    assert_eq!((k / m).sqrt(), 4.0);
    assert_eq!(d / (2.0 * (k * m).sqrt()), 1.5);
    assert_eq!(ImpedanceGains::from_frequency(10.0, 4.0, 1.5).unwrap(), g);
    assert_eq!(g.scalar_mass(), Some(10.0));
}

#[test]
fn point_mass_follows_closed_form_after_a_step() {
    let imp = Impedance::new(ImpedanceGains::paper()).unwrap();
    let step = Vector3::new(0.1, -0.2, 0.05);
    let desired = DesiredState::at_rest(step);
    let (mut x, mut v) = (Vector3::zeros(), Vector3::zeros());
    let h = 1e-4;
    let accel = |x: &Vector3<f64>, v: &Vector3<f64>| imp.force(&desired, x, v) / 10.0;
    let mut worst: f64 = 0.0;
    for i in 1..=30_000 {
        let (k1x, k1v) = (v, accel(&x, &v));
        let (x2, v2) = (x + k1x * (h / 2.0), v + k1v * (h / 2.0));
        let (k2x, k2v) = (v2, accel(&x2, &v2));
        let (x3, v3) = (x + k2x * (h / 2.0), v + k2v * (h / 2.0));
        let (k3x, k3v) = (v3, accel(&x3, &v3));
        let (x4, v4) = (x + k3x * h, v + k3v * h);
        let (k4x, k4v) = (v4, accel(&x4, &v4));
        x += (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
        v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        let t = i as f64 * h;
        for axis in 0..3 {
            let e = overdamped_step(-step[axis], 10.0, 120.0, 160.0, t);
            worst = worst.max((x[axis] - step[axis] - e).abs());
        }
    }
    assert!(worst < 1e-10, "worst deviation {worst:e} m");
}

#[test]
fn force_realises_eq_11_for_anisotropic_gains() {
    // A rotated diagonal: symmetric positive definite but far from isotropic.
    let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
    let spd =
        |a: f64, b: f64, c: f64| r * Matrix3::from_diagonal(&Vector3::new(a, b, c)) * r.transpose();
    let gains = ImpedanceGains {
        mass: spd(2.0, 5.0, 9.0),
        damping: spd(0.0, 30.0, 80.0),
        stiffness: spd(100.0, 200.0, 50.0),
    };
    let imp = Impedance::new(gains).unwrap();
    let desired = DesiredState {
        x: Vector3::new(0.3, 0.1, -0.4),
        v: Vector3::new(-0.2, 0.5, 0.1),
        a: Vector3::new(1.0, -2.0, 0.3),
    };
    let (x, v) = (Vector3::new(0.25, 0.2, -0.1), Vector3::new(0.1, 0.0, -0.3));
    let zeta = Vector3::new(4.0, -7.0, 2.5);
    // The body's acceleration under command + external force.
    let a = gains.mass.try_inverse().unwrap() * (imp.force(&desired, &x, &v) + zeta);
    let lhs = gains.mass * (a - desired.a)
        + gains.damping * (v - desired.v)
        + gains.stiffness * (x - desired.x);
    assert!(
        (lhs - zeta).amax() < 1e-12,
        "residual {:e}",
        (lhs - zeta).amax()
    );
}

fn invalid_name(err: Error) -> String {
    match err {
        Error::InvalidArgument { name, .. } => name,
        other => panic!("expected InvalidArgument, got {other:?}"),
    }
}

#[test]
fn bad_gains_are_rejected_with_the_matrix_named() {
    let mut g = ImpedanceGains::paper();
    g.stiffness[(0, 1)] = 5.0;
    let err = Impedance::new(g).unwrap_err();
    assert!(
        err.to_string()
            .contains("stiffness: expected a symmetric matrix"),
        "{err}"
    );

    let mut g = ImpedanceGains::paper();
    g.mass[(2, 2)] = -1.0;
    let err = Impedance::new(g).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("mass: expected a symmetric positive definite matrix"),
        "{err}"
    );

    let mut g = ImpedanceGains::paper();
    g.damping[(1, 1)] = -0.5;
    assert_eq!(invalid_name(Impedance::new(g).unwrap_err()), "damping");

    let mut g = ImpedanceGains::paper();
    g.stiffness[(1, 1)] = 0.0; // semi-definite is not enough for K
    assert_eq!(invalid_name(Impedance::new(g).unwrap_err()), "stiffness");

    let mut g = ImpedanceGains::paper();
    g.damping[(2, 1)] = f64::NAN;
    let err = Impedance::new(g).unwrap_err();
    assert_eq!(
        err.to_string(),
        "damping[2, 1]: expected a finite value, got NaN"
    );

    // Zero damping is allowed (semi-definite).
    assert!(ImpedanceGains::isotropic(10.0, 0.0, 160.0).is_ok());
    assert!(ImpedanceGains::isotropic(0.0, 120.0, 160.0).is_err());
    assert!(ImpedanceGains::from_frequency(10.0, -4.0, 1.5).is_err());
}

#[test]
fn desired_state_checks_its_input() {
    assert!(DesiredState::from_slices(&[0.0; 3], &[0.0; 3], &[0.0; 2]).is_err());
    let err =
        DesiredState::from_slices(&[0.0, f64::INFINITY, 0.0], &[0.0; 3], &[0.0; 3]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "desired.x[1]: expected a finite value, got inf"
    );
    let mut d = DesiredState::default();
    d.a[2] = f64::NAN;
    assert_eq!(
        d.check_finite("desired[1]").unwrap_err().to_string(),
        "desired[1].a[2]: expected a finite value, got NaN"
    );
}

#[test]
fn rotational_spring_is_k_r_sin_theta_and_the_gradient_of_its_energy() {
    let gains = RotationalGains::default();
    let q_d = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9);
    let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
    for theta in [0.01, 0.7, 2.0, 3.0] {
        // q is q_d turned back by theta about the axis: the spring turns it forward.
        let q = UnitQuaternion::from_scaled_axis(-axis * theta) * q_d;
        let moment = gains.elastic_moment(&q_d, &q);
        let expected = axis * (gains.stiffness * theta.sin());
        assert!((moment - expected).norm() < 1e-12, "{theta}: {moment:?}");
        // The same for either sign of the measured quaternion.
        let flipped = UnitQuaternion::new_unchecked(-q.into_inner());
        assert!((gains.elastic_moment(&q_d, &flipped) - moment).norm() < 1e-12);
        // Moment = -dV/dphi along the axis (central differences of the energy).
        let h = 1e-6;
        let turn = |phi: f64| UnitQuaternion::from_scaled_axis(axis * phi) * q;
        let dv = (gains.spring_energy(&q_d, &turn(h)) - gains.spring_energy(&q_d, &turn(-h)))
            / (2.0 * h);
        assert!((dv + moment.dot(&axis)).abs() < 1e-7, "{theta}: {dv}");
    }
    assert_eq!(gains.spring_energy(&q_d, &q_d), 0.0);
    let bad = RotationalGains {
        stiffness: -1.0,
        ..gains
    };
    match bad.validate() {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "rotation.stiffness"),
        other => panic!("{other:?}"),
    }
}
