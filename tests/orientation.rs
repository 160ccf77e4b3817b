//! Orientations against independent truth: the log and exp maps are each other's inverses
//! (near the identity and near the angle pi too), Shepperd's method inverts the matrix of a
//! quaternion, the quaternion DMP stays on the unit sphere, reduces exactly to the scalar
//! discrete DMP of the angle for a rotation about a fixed axis, reproduces the demonstration it
//! was fitted to (whatever signs the recording gave its samples), scales in time and follows a
//! new goal, and learns by LWPR as the scalar DMP does; the pose DMP runs both parts on one
//! phase.

use coopdmp::dmp::lwpr::LwprParams;
use coopdmp::dmp::{
    Demo, DiscreteDmp, DiscreteParams, Feedback, FitOptions, ForcingModel, Formulation, PhaseMode,
    Regression, Transformation,
};
use coopdmp::orientation::{
    angle_between, closest, conj, dot, error, exp, log, make_continuous, matrix_from_quat, mul,
    norm, quat_from_matrix, unit, OrientationDemo, PoseDmp, PoseParams, Quat, QuaternionDmp,
    QuaternionParams, IDENTITY,
};
use coopdmp::Error;
use std::f64::consts::PI;

/// xorshift64*, seeded: the same "random" rotations every run.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
    /// Uniform on the sphere S^3 (normalised Gaussian 4-vector).
    fn quat(&mut self) -> Quat {
        let q = [self.normal(), self.normal(), self.normal(), self.normal()];
        let n = norm(&q);
        q.map(|v| v / n)
    }
    fn axis(&mut self) -> [f64; 3] {
        let a = [self.normal(), self.normal(), self.normal()];
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        a.map(|v| v / n)
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn scaled(v: &[f64; 3], c: f64) -> [f64; 3] {
    v.map(|x| x * c)
}

#[test]
fn exp_inverts_log_and_log_inverts_exp_including_tiny_angles_and_the_angle_pi() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..2000 {
        let q = rng.quat();
        assert!(max_diff(&exp(&log(&q)), &q) < 4e-16 * 4.0, "{q:?}");
    }
    // Half angles |v| from 1e-12 (the series branch) across its edge 1e-4 to pi/2 (rotation by
    // pi) and beyond, towards pi (w -> -1).
    let halves = [
        0.0,
        1e-12,
        1e-8,
        9.99e-5,
        1e-4,
        1.0001e-4,
        0.3,
        1.0,
        PI / 2.0 - 1e-9,
        PI / 2.0,
        PI / 2.0 + 1e-9,
        2.5,
        3.0,
        PI - 1e-6,
    ];
    for &a in &halves {
        for _ in 0..20 {
            let v = scaled(&rng.axis(), a);
            let back = log(&exp(&v));
            let tol = if a > 3.0 { 1e-9 } else { 1e-15 };
            assert!(
                max_diff(&back, &v) <= tol * a.max(1.0),
                "|v| = {a}: {v:?} -> {back:?}"
            );
            assert!((norm(&exp(&v)) - 1.0).abs() < 1e-15);
        }
    }
    // The series agree with the closed forms on both sides of their switch.
    for a in [9.9999e-5, 1.00001e-4] {
        let v = [a, 0.0, 0.0];
        assert!((exp(&v)[1] - a.sin()).abs() < 1e-19);
        assert!((exp(&v)[0] - a.cos()).abs() < 1e-16);
    }
    // The rotation by pi (w = 0) and the one sign-less point.
    assert_eq!(log(&[0.0, 0.0, 1.0, 0.0]), [0.0, PI / 2.0, 0.0]);
    assert_eq!(log(&[-1.0, 0.0, 0.0, 0.0]), [PI, 0.0, 0.0]);
    assert_eq!(log(&IDENTITY), [0.0; 3]);
}

#[test]
fn products_conjugates_and_the_rotation_vector_between_two_orientations() {
    let mut rng = Rng(7);
    for _ in 0..200 {
        let (a, b) = (rng.quat(), rng.quat());
        assert!(max_diff(&mul(&a, &conj(&a)), &IDENTITY) < 1e-15);
        // 2 log(a conj b) turns b into a.
        let e = error(&a, &b);
        let turned = mul(&exp(&scaled(&e, 0.5)), &b);
        assert!(max_diff(&turned, &a) < 1e-14);
        // The angle between rotations ignores signs and equals the angle of R_a^T R_b.
        let neg = a.map(|v| -v);
        let ang = angle_between(&neg, &b);
        assert!((ang - angle_between(&a, &b)).abs() < 1e-14);
        let cos = 2.0 * dot(&a, &b).powi(2) - 1.0;
        assert!((ang.cos() - cos).abs() < 1e-12, "{ang} vs acos({cos})");
    }
}

#[test]
fn shepperds_method_inverts_the_rotation_matrix_of_random_and_half_turn_rotations() {
    let mut rng = Rng(42);
    let mut qs: Vec<Quat> = (0..2000).map(|_| rng.quat()).collect();
    // Half turns (trace -1, where the trace formula loses everything) and near them.
    for axis in [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        rng.axis(),
    ] {
        for a in [PI / 2.0, PI / 2.0 - 1e-7] {
            qs.push(exp(&scaled(&axis, a)));
        }
    }
    for q in &qs {
        let r = matrix_from_quat(q);
        let back = quat_from_matrix("r", &r).unwrap();
        assert!(back[0] >= 0.0);
        assert!(
            max_diff(&back, &closest(q, &back)) < 1e-15 * 8.0,
            "{q:?} -> {back:?}"
        );
        assert!(max_diff(&matrix_from_quat(&back), &r) < 1e-15 * 8.0);
        // R v = q v conj(q) for a test vector.
        let v = [0.3, -1.2, 0.7];
        let qv = mul(&mul(q, &[0.0, v[0], v[1], v[2]]), &conj(q));
        let rv: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| r[3 * i + j] * v[j]).sum())
            .collect();
        assert!(max_diff(&rv, &qv[1..]) < 1e-14);
    }
}

#[test]
fn non_unit_non_finite_and_misshapen_rotations_are_refused_by_name() {
    let named = |r: coopdmp::Result<Quat>, n: &str| match r {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, n),
        other => panic!("{other:?}"),
    };
    // Within the tolerance: normalised.
    let typed = (std::f64::consts::FRAC_1_SQRT_2 * 1e4).round() / 1e4; // 0.7071, as typed
    let q = unit("goal", &[typed, 0.0, 0.0, typed]).unwrap();
    assert!((norm(&q) - 1.0).abs() < 1e-15);
    named(unit("goal", &[1.01, 0.0, 0.0, 0.0]), "goal");
    named(unit("goal", &[0.0; 4]), "goal");
    named(unit("goal", &[1.0, f64::NAN, 0.0, 0.0]), "goal[1]");
    named(unit("goal", &[1.0, 0.0, 0.0]), "goal");
    let mut r = matrix_from_quat(&IDENTITY);
    r[4] = -1.0; // a reflection
    named(quat_from_matrix("r", &r), "r");
    r[4] = 1.1; // not orthonormal
    named(quat_from_matrix("r", &r), "r");
    r[4] = f64::INFINITY;
    named(quat_from_matrix("r", &r), "r[1][1]");
    named(quat_from_matrix("r", &r[..8]), "r");
}

#[test]
fn sign_continuity_flips_each_sample_to_its_predecessors_hemisphere() {
    let mut qs: Vec<Quat> = (0..50).map(|i| exp(&[0.0, 0.0, 0.05 * i as f64])).collect();
    let want = qs.clone();
    for i in (3..50).step_by(4) {
        qs[i] = qs[i].map(|v| -v);
    }
    assert_eq!(make_continuous(&mut qs), 12);
    assert_eq!(qs, want);
}

fn params(n_basis: usize) -> QuaternionParams {
    QuaternionParams {
        n_basis,
        ..QuaternionParams::default()
    }
}

#[test]
fn the_state_stays_on_the_unit_sphere_over_a_long_forced_rollout() {
    let mut d = QuaternionDmp::new(&params(30)).unwrap();
    let w: Vec<f64> = (0..90).map(|k| 40.0 * (k as f64 * 0.7).sin()).collect();
    d.set_weights(&w).unwrap();
    let mut rng = Rng(3);
    d.reset(
        Some(&rng.quat()),
        Some(&rng.quat()),
        Some(&[2.0, -1.0, 3.0]),
    )
    .unwrap();
    let mut worst = 0.0_f64;
    for _ in 0..100_000 {
        d.step(1e-3, None).unwrap();
        worst = worst.max((norm(d.orientation()) - 1.0).abs());
    }
    assert!(worst < 1e-12, "norm drift {worst:e}");
}

#[test]
fn with_zero_weights_the_dmp_converges_to_its_goal_from_anywhere() {
    let mut rng = Rng(11);
    for _ in 0..10 {
        let mut d = QuaternionDmp::new(&params(10)).unwrap();
        let (s, g) = (rng.quat(), rng.quat());
        d.reset(Some(&s), Some(&g), None).unwrap();
        d.rollout(1e-3, 3000).unwrap();
        assert!(angle_between(d.orientation(), &g) < 1e-6);
        // The quaternion reached, not its antipode: the path ran on the sphere.
        assert!(max_diff(d.orientation(), d.goal()) < 1e-6);
    }
}

/// About one fixed axis `n`, `q = exp(theta n / 2)` and the quaternion DMP is the 1-D discrete
/// DMP of `theta` (rad) with the same gains: `2 log(g conj q) = (theta_g - theta) n`, `eta = tau
/// theta' n`, the forcing `n F(s)` for weights `n w`. With the same semi-implicit Euler step the
/// two agree to rounding, forcing included.
#[test]
fn about_a_fixed_axis_the_quaternion_dmp_is_the_scalar_dmp_of_the_angle() {
    let mut rng = Rng(5);
    let n = rng.axis();
    let (theta0, theta_g) = (0.3, 2.4);
    let w1: Vec<f64> = (0..20).map(|k| 30.0 * (k as f64 * 0.9).cos()).collect();
    let tr = Transformation {
        alpha: 25.0,
        beta: 6.25,
        tau: 1.5,
    };
    for formulation in [
        Formulation::Paper,
        Formulation::Pastor2009,
        Formulation::Ijspeert2013,
    ] {
        let mut scalar = DiscreteDmp::new(&DiscreteParams {
            n_dims: 1,
            n_basis: 20,
            transformation: tr,
            formulation,
            ..DiscreteParams::default()
        })
        .unwrap();
        scalar.set_weights(&w1).unwrap();
        scalar
            .reset(Some(&[theta0]), Some(&[theta_g]), Some(&[0.4]))
            .unwrap();
        let mut quat = QuaternionDmp::new(&QuaternionParams {
            n_basis: 20,
            transformation: tr,
            formulation,
            ..QuaternionParams::default()
        })
        .unwrap();
        // Ijspeert's forcing is scaled per component by 2 log(g conj q0) = (theta_g - theta0) n,
        // which already points along n: its weights are w in every component.
        let c = |k: usize| match formulation {
            Formulation::Ijspeert2013 => 1.0,
            _ => n[k],
        };
        let w3: Vec<f64> = (0..3)
            .flat_map(|k| w1.iter().map(move |w| c(k) * w))
            .collect();
        quat.set_weights(&w3).unwrap();
        let q = |th: f64| exp(&scaled(&n, th / 2.0));
        quat.reset(Some(&q(theta0)), Some(&q(theta_g)), Some(&scaled(&n, 0.4)))
            .unwrap();
        let mut worst = 0.0_f64;
        for _ in 0..3000 {
            scalar.step(1e-3, None).unwrap();
            quat.step(1e-3, None).unwrap();
            let l = log(quat.orientation());
            let theta = 2.0 * (l[0] * n[0] + l[1] * n[1] + l[2] * n[2]);
            worst = worst.max((theta - scalar.position()[0]).abs());
            let om = quat.angular_velocity();
            let along: f64 = (0..3).map(|k| om[k] * n[k]).sum();
            worst = worst.max((along - scalar.velocity()[0]).abs() * 1e-2);
            assert!((quat.phase() - scalar.phase()[0]).abs() == 0.0);
        }
        assert!(worst < 1e-11, "{formulation:?}: {worst:e}");
    }
}

/// A smooth demonstration: a quarter turn about a tilted axis composed with a swing about x,
/// T = 1.5 s, 751 samples.
fn smooth_demo() -> (Vec<f64>, Vec<Quat>) {
    let q0 = exp(&[0.1, -0.2, 0.3]);
    let samples = 751;
    let mut t = Vec::new();
    let mut q = Vec::new();
    for i in 0..samples {
        let ti = 1.5 * i as f64 / (samples - 1) as f64;
        let u = ti / 1.5;
        let mj = 10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5);
        let a = exp(&scaled(&[0.0, 0.6, 0.8], 0.5 * 1.6 * mj));
        let b = exp(&[0.25 * (PI * u).sin().powi(2), 0.0, 0.0]);
        t.push(ti);
        q.push(mul(&mul(&a, &b), &q0));
    }
    (t, q)
}

fn flat(q: &[Quat]) -> Vec<f64> {
    q.iter().flatten().copied().collect()
}

#[test]
fn a_fitted_dmp_reproduces_its_smooth_demonstration() {
    let (t, q) = smooth_demo();
    let demo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    let mut d = QuaternionDmp::new(&params(50)).unwrap();
    let opts = FitOptions {
        tau_from_demo: true,
        ..FitOptions::default()
    };
    let report = d.fit(&[demo], &opts).unwrap();
    assert_eq!(d.transformation().tau, 1.5);
    // The largest angle (rad) between replay and demonstration at its samples, replayed from its
    // start by the user's step of dt.
    let replay = |dt: f64| {
        let mut c = d.clone();
        c.reset(None, None, None).unwrap();
        let per = (2e-3 / dt).round() as usize;
        let mut worst = 0.0_f64;
        for qi in &q[1..] {
            for _ in 0..per {
                c.step(dt, None).unwrap();
            }
            worst = worst.max(angle_between(c.orientation(), qi));
        }
        worst
    };
    let (coarse, fine) = (replay(1e-3), replay(1e-4));
    // Measured: 2.4e-3 rad at dt = 1 ms, 2.6e-4 rad at 0.1 ms (0.015 deg on a 1.6 rad turn):
    // the error is the first-order step's, falling 10x with dt; the fit itself is closer still.
    assert!(fine < 4e-4, "{fine:e}");
    assert!(
        coarse < 3e-3 && coarse / fine > 5.0,
        "{coarse:e} / {fine:e}"
    );
    assert!(report.replay_error[0] < 2e-4, "{:?}", report.replay_error);
}

#[test]
fn a_demonstration_with_antipodal_sign_flips_fits_exactly_as_without() {
    let (t, q) = smooth_demo();
    let mut flipped = q.clone();
    for i in (5..q.len()).step_by(7) {
        flipped[i] = flipped[i].map(|v| -v);
    }
    // And the whole recording may start on the other sign.
    flipped[0] = flipped[0].map(|v| -v);
    let fit = |qs: &[Quat]| {
        let demo = OrientationDemo::from_quaternions("demo", &t, &flat(qs)).unwrap();
        let mut d = QuaternionDmp::new(&params(40)).unwrap();
        let r = d
            .fit(
                &[demo],
                &FitOptions {
                    tau_from_demo: true,
                    ..FitOptions::default()
                },
            )
            .unwrap();
        (d, r)
    };
    let (a, ra) = fit(&q);
    let (b, rb) = fit(&flipped);
    assert_eq!(ra.flips, vec![0]);
    assert!(rb.flips[0] > 100);
    assert_eq!(a.weights(), b.weights());
    assert_eq!(ra.replay_error, rb.replay_error);
    // From rotation matrices (no sign at all) the same fit, to rounding.
    let m: Vec<f64> = q.iter().flat_map(matrix_from_quat).collect();
    let demo = OrientationDemo::from_matrices("demo", &t, &m).unwrap();
    let mut c = QuaternionDmp::new(&params(40)).unwrap();
    c.fit(
        &[demo],
        &FitOptions {
            tau_from_demo: true,
            ..FitOptions::default()
        },
    )
    .unwrap();
    assert!(max_diff(a.weights(), c.weights()) < 1e-6 * 1e3);
}

#[test]
fn doubling_tau_follows_the_same_path_at_half_speed() {
    let (t, q) = smooth_demo();
    let demo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    let mut fast = QuaternionDmp::new(&params(50)).unwrap();
    fast.fit(
        &[demo],
        &FitOptions {
            tau_from_demo: true,
            ..FitOptions::default()
        },
    )
    .unwrap();
    let mut slow = fast.clone();
    slow.set_tau(3.0).unwrap();
    slow.reset(None, None, None).unwrap();
    fast.reset(None, None, None).unwrap();
    let (rf, rs) = (
        fast.rollout(1e-3, 1500).unwrap(),
        slow.rollout(1e-3, 3000).unwrap(),
    );
    let mut worst = 0.0_f64;
    for i in 0..=1500 {
        worst = worst.max(angle_between(&rf.q_at(i), &rs.q_at(2 * i)));
        // Angular velocity halves.
        for k in 0..3 {
            let (a, b) = (rf.omega[3 * i + k], rs.omega[3 * (2 * i) + k]);
            assert!((a - 2.0 * b).abs() < 1e-2, "{a} vs 2 x {b}");
        }
    }
    // Semi-implicit Euler at dt/tau = 1/1500 and 1/3000: the paths differ by the step's O(dt).
    assert!(worst < 2e-3, "{worst:e}");
}

#[test]
fn a_new_goal_mid_movement_is_reached() {
    let (t, q) = smooth_demo();
    let demo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    let mut d = QuaternionDmp::new(&params(50)).unwrap();
    d.fit(&[demo], &FitOptions::default()).unwrap();
    for _ in 0..500 {
        d.step(1e-3, None).unwrap();
    }
    let new_goal = mul(&exp(&[0.0, 0.0, 0.4]), d.goal());
    // Given with the other sign, as a sensor might: the same rotation, the same movement.
    d.set_goal(&new_goal.map(|v| -v)).unwrap();
    assert_eq!(d.goal(), &new_goal);
    for _ in 0..6000 {
        d.step(1e-3, None).unwrap();
    }
    assert!(angle_between(d.orientation(), &new_goal) < 1e-6);
}

#[test]
fn the_phase_slows_by_the_orientation_error_as_eq_14_says() {
    let mut d = QuaternionDmp::new(&QuaternionParams {
        feedback: Feedback {
            alpha_err: 2.0,
            gamma_err: 100.0,
        },
        ..params(10)
    })
    .unwrap();
    let measured = exp(&[0.0, 0.05, 0.0]); // 0.1 rad off the state (identity)
    let dt = 1e-3;
    d.step(dt, Some(&measured)).unwrap();
    let (gamma, tau) = (100f64.ln(), 1.0);
    let want = 1.0 - dt * gamma / (tau * (1.0 + 100.0 * 0.01));
    assert!((d.phase() - want).abs() < 1e-15, "{} vs {want}", d.phase());
    // The feedback pulls towards the measurement: omega = alpha_err e / tau after a step at rest.
    assert!((d.angular_velocity()[1] - 2.0 * 0.1).abs() < 1e-3);
}

#[test]
fn bad_arguments_are_refused_by_name_and_change_nothing() {
    let mut d = QuaternionDmp::new(&params(10)).unwrap();
    let name_of = |r: coopdmp::Result<()>| match r {
        Err(Error::InvalidArgument { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    assert_eq!(name_of(d.set_goal(&[2.0, 0.0, 0.0, 0.0])), "goal");
    assert_eq!(
        name_of(d.step(1e-3, Some(&[0.0, 0.0, 0.0, f64::NAN]))),
        "measured[3]"
    );
    assert_eq!(name_of(d.step(0.0, None)), "dt");
    assert_eq!(name_of(d.set_tau(0.0)), "tau");
    assert_eq!(name_of(d.set_tau(-1.0)), "tau");
    assert_eq!(name_of(d.reset(None, None, Some(&[0.0, 1.0]))), "omega");
    assert_eq!(name_of(d.set_weights(&[0.0; 29])), "weights");
    assert_eq!(d.orientation(), &IDENTITY);
    assert!(matches!(
        QuaternionDmp::new(&QuaternionParams {
            n_basis: 0,
            ..params(1)
        }),
        Err(Error::InvalidArgument { name, .. }) if name == "n_basis"
    ));
    let t = [0.0, 0.1, 0.2];
    let bad = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0];
    assert!(matches!(
        OrientationDemo::from_quaternions("demos[0]", &t, &bad),
        Err(Error::InvalidArgument { name, .. }) if name == "demos[0].q[2]"
    ));
    assert!(matches!(
        OrientationDemo::from_quaternions("demos[0]", &t, &bad[..8]),
        Err(Error::InvalidArgument { name, .. }) if name == "demos[0].q"
    ));
    assert!(matches!(
        OrientationDemo::from_quaternions("demos[0]", &[0.0, 0.2, 0.1], &[1.0, 0.0, 0.0, 0.0].repeat(3)),
        Err(Error::InvalidArgument { name, .. }) if name == "demos[0].t"
    ));
}

#[test]
fn the_pose_dmp_steps_both_parts_on_one_phase_as_each_would_alone() {
    let (t, q) = smooth_demo();
    let y: Vec<f64> = t
        .iter()
        .flat_map(|&ti| {
            let u = ti / 1.5;
            [0.2 * u, -0.1 * u * u, 0.05 * (PI * u).sin()]
        })
        .collect();
    let pdemo = Demo::new("demo", &t, &y, 3, None, None).unwrap();
    let qdemo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    let mut pose = PoseDmp::new(&PoseParams::default()).unwrap();
    let opts = FitOptions {
        tau_from_demo: true,
        ..FitOptions::default()
    };
    pose.fit(
        std::slice::from_ref(&pdemo),
        std::slice::from_ref(&qdemo),
        &opts,
    )
    .unwrap();
    let mut alone_p = DiscreteDmp::new(&DiscreteParams {
        n_dims: 3,
        execution: coopdmp::dmp::Execution {
            phase_mode: PhaseMode::Shared,
            ..Default::default()
        },
        ..DiscreteParams::default()
    })
    .unwrap();
    alone_p.fit(&[pdemo], &opts).unwrap();
    let mut alone_q = QuaternionDmp::new(&params(50)).unwrap();
    alone_q.fit(&[qdemo], &opts).unwrap();
    for _ in 0..2000 {
        pose.step(1e-3, None, None).unwrap();
        alone_p.step(1e-3, None).unwrap();
        alone_q.step(1e-3, None).unwrap();
        assert_eq!(pose.position(), alone_p.position());
        assert_eq!(pose.orientation(), alone_q.orientation());
        assert_eq!(pose.phase(), alone_q.phase());
    }
    // With both feedbacks the one phase is slowed by both errors (eq 14 on the pose).
    let mut fb = PoseDmp::new(&PoseParams {
        position_feedback: Feedback {
            alpha_err: 0.0,
            gamma_err: 1e4,
        },
        orientation_feedback: Feedback {
            alpha_err: 0.0,
            gamma_err: 100.0,
        },
        ..PoseParams::default()
    })
    .unwrap();
    let dt = 1e-3;
    fb.step(dt, Some(&[0.01, 0.0, 0.0]), Some(&exp(&[0.0, 0.0, 0.05])))
        .unwrap();
    let slowing = 1e4 * 1e-4 + 100.0 * 0.01;
    let want = 1.0 - dt * 100f64.ln() / (1.0 + slowing);
    assert!((fb.phase() - want).abs() < 1e-15);
    assert_eq!(fb.orientation_dmp().phase(), fb.phase());
    // Errors are named.
    assert!(matches!(
        fb.step(dt, None, Some(&[0.5, 0.0, 0.0, 0.0])),
        Err(Error::InvalidArgument { name, .. }) if name == "measured_orientation"
    ));
    assert!(matches!(
        fb.set_tau(f64::NAN),
        Err(Error::InvalidArgument { name, .. }) if name == "tau"
    ));
}

#[test]
fn saved_quaternion_and_pose_dmps_continue_mid_run_bit_for_bit() {
    use coopdmp::io;
    let (t, q) = smooth_demo();
    let demo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    let mut d = QuaternionDmp::new(&QuaternionParams {
        feedback: Feedback {
            alpha_err: 1.5,
            gamma_err: 30.0,
        },
        substeps: 2,
        formulation: Formulation::Pastor2009,
        ..params(20)
    })
    .unwrap();
    d.fit(std::slice::from_ref(&demo), &FitOptions::default())
        .unwrap();
    let measured = exp(&[0.01, 0.0, 0.02]);
    for _ in 0..300 {
        d.step(1e-3, Some(&measured)).unwrap();
    }
    let mut back: QuaternionDmp = io::from_json(&io::to_json(&d)).unwrap();
    assert_eq!(
        back.rollout(1e-3, 500).unwrap(),
        d.rollout(1e-3, 500).unwrap()
    );

    let y: Vec<f64> = t
        .iter()
        .flat_map(|&ti| [0.1 * ti, 0.0, -0.2 * ti * ti])
        .collect();
    let pdemo = Demo::new("demo", &t, &y, 3, None, None).unwrap();
    let mut pose = PoseDmp::new(&PoseParams {
        orientation_feedback: Feedback {
            alpha_err: 0.0,
            gamma_err: 50.0,
        },
        ..PoseParams::default()
    })
    .unwrap();
    pose.fit(&[pdemo], &[demo], &FitOptions::default()).unwrap();
    for _ in 0..200 {
        pose.step(1e-3, None, Some(&measured)).unwrap();
    }
    let text = io::to_json(&pose);
    let mut back: PoseDmp = io::from_json(&text).unwrap();
    assert_eq!(
        back.rollout(1e-3, 400).unwrap(),
        pose.rollout(1e-3, 400).unwrap()
    );
    // A saved goal that is not a unit quaternion is refused where it sits in the file.
    let mut doc: serde_json::Value = serde_json::from_str(&io::to_json(&d)).unwrap();
    doc.as_object_mut().unwrap().remove("checksum");
    doc["goal"] = serde_json::json!([2.0, 0.0, 0.0, 0.0]);
    match io::from_json::<QuaternionDmp>(&doc.to_string()) {
        Err(Error::Config { field, .. }) => assert_eq!(field, "goal"),
        other => panic!("{other:?}"),
    }
}

/// A rhythmic demonstration: two swings about different axes at omega and 2 omega around a
/// tilted centre, `q(t) = exp(r(t) / 2) c`.
fn rhythmic(t: f64, omega: f64) -> Quat {
    let c = exp(&[0.2, 0.1, -0.3]);
    let r = [
        0.3 * (omega * t).sin(),
        0.15 * (2.0 * omega * t + 1.0).sin(),
        0.1 * (omega * t).cos(),
    ];
    mul(&exp(&scaled(&r, 0.5)), &c)
}

#[test]
fn a_periodic_quaternion_dmp_learns_and_repeats_a_rhythmic_orientation() {
    use coopdmp::dmp::PeriodicFitOptions;
    use coopdmp::orientation::{PeriodicQuaternionDmp, PeriodicQuaternionParams};
    let omega = 2.0 * PI / 1.3;
    let t: Vec<f64> = (0..1301).map(|i| i as f64 * 2.6 / 1300.0).collect(); // two cycles
    let q: Vec<Quat> = t.iter().map(|&ti| rhythmic(ti, omega)).collect();
    let demo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    for given in [Some(omega), None] {
        let mut d = PeriodicQuaternionDmp::new(&PeriodicQuaternionParams {
            n_basis: 40,
            ..PeriodicQuaternionParams::default()
        })
        .unwrap();
        d.fit(
            std::slice::from_ref(&demo),
            &PeriodicFitOptions {
                omega: given,
                ..PeriodicFitOptions::default()
            },
        )
        .unwrap();
        // Omega estimated from the demonstration to better than 0.1 %.
        assert!((d.omega() - omega).abs() < 1e-3 * omega, "{}", d.omega());
        // Replayed for four cycles (twice the demonstration) at 0.1 ms steps: within 0.06 deg
        // of the rhythm at every 10 ms, in the first cycle and in the fourth (measured:
        // 6.4e-4 rad at most, with Omega given or estimated).
        let dt = 1e-4;
        let mut worst = 0.0_f64;
        for i in 1..=520 {
            for _ in 0..100 {
                d.step(dt, None).unwrap();
            }
            let want = rhythmic(i as f64 * 0.01 * d.omega() / omega, omega);
            worst = worst.max(angle_between(d.orientation(), &want));
            assert!((norm(d.orientation()) - 1.0).abs() < 1e-13);
        }
        assert!(worst < 1e-3, "omega {given:?}: {worst:e}");
        // Twice the amplitude doubles the forcing; Omega doubled halves the period.
        d.set_amplitude(&[2.0, 2.0, 2.0]).unwrap();
        d.set_omega(2.0 * omega).unwrap();
        assert!((d.period() - 1.3 / 2.0).abs() < 1e-12);
    }
}

#[test]
fn a_saved_periodic_quaternion_dmp_continues_bit_for_bit() {
    use coopdmp::dmp::PeriodicFitOptions;
    use coopdmp::orientation::{PeriodicQuaternionDmp, PeriodicQuaternionParams};
    let omega = 2.0 * PI;
    let t: Vec<f64> = (0..401).map(|i| i as f64 * 2.0 / 400.0).collect();
    let q: Vec<Quat> = t.iter().map(|&ti| rhythmic(ti, omega)).collect();
    let demo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    let mut d = PeriodicQuaternionDmp::new(&PeriodicQuaternionParams {
        n_basis: 15,
        feedback: Feedback {
            alpha_err: 1.0,
            gamma_err: 10.0,
        },
        ..PeriodicQuaternionParams::default()
    })
    .unwrap();
    d.fit(&[demo], &PeriodicFitOptions::default()).unwrap();
    d.set_amplitude(&[1.0, 0.5, 2.0]).unwrap();
    for _ in 0..700 {
        d.step(1e-3, Some(&IDENTITY)).unwrap();
    }
    let text = coopdmp::io::to_json(&d);
    let mut back: PeriodicQuaternionDmp = coopdmp::io::from_json(&text).unwrap();
    assert_eq!(
        back.rollout(1e-3, 300).unwrap(),
        d.rollout(1e-3, 300).unwrap()
    );
    back.reset(None, None, None).unwrap();
    d.reset(None, None, None).unwrap();
    assert_eq!(back.orientation(), d.orientation());
}

#[test]
fn several_demonstrations_are_time_normalised_and_their_ends_averaged() {
    let (t, q) = smooth_demo();
    // A second, slower demonstration of the same movement ending 0.02 rad further about z,
    // recorded with the other sign.
    let slow_t: Vec<f64> = t.iter().map(|&ti| 1.2 * ti).collect();
    let nudge = |i: usize| exp(&[0.0, 0.0, 0.01 * i as f64 / (t.len() - 1) as f64]);
    let q2: Vec<Quat> = (0..t.len())
        .map(|i| mul(&nudge(i), &q[i]).map(|v| -v))
        .collect();
    let demos = [
        OrientationDemo::from_quaternions("demos[0]", &t, &flat(&q)).unwrap(),
        OrientationDemo::from_quaternions("demos[1]", &slow_t, &flat(&q2)).unwrap(),
    ];
    let mut d = QuaternionDmp::new(&params(50)).unwrap();
    let report = d
        .fit(
            &demos,
            &FitOptions {
                tau_from_demo: true,
                ..FitOptions::default()
            },
        )
        .unwrap();
    assert_eq!(d.transformation().tau, 1.5); // the first demonstration's duration
    assert_eq!(report.n_samples, 2 * t.len());
    // The goal lies halfway between the two ends (0.01 rad from each), in the first's sign.
    let g2 = mul(&nudge(t.len() - 1), &q[q.len() - 1]);
    assert!((angle_between(d.goal(), &q[q.len() - 1]) - 0.01).abs() < 1e-6);
    assert!((angle_between(d.goal(), &g2) - 0.01).abs() < 1e-6);
    assert!(dot(d.goal(), &q[q.len() - 1]) > 0.0);
    // One forcing term serves both: each demonstration is replayed from its own ends with about
    // half their difference (0.02 rad at the end, growing along the path) as RMS error
    // (measured: 4.4e-3 and 4.6e-3 rad).
    assert!(
        report.replay_error.iter().all(|&e| e > 2e-3 && e < 6e-3),
        "{:?}",
        report.replay_error
    );
}

/// The paper's learner, LWPR, on orientations: one model per rotation component over the
/// canonical time, as for positions.
fn lwpr_fit() -> FitOptions {
    FitOptions {
        regression: Regression::Lwpr(LwprParams::for_kernels(50)),
        tau_from_demo: true,
    }
}

#[test]
fn about_a_fixed_axis_an_lwpr_fitted_quaternion_dmp_is_the_lwpr_fitted_scalar_dmp_of_the_angle() {
    // Rotating about x, the orientation error 2 log(g conj q) is the angle error along x and the
    // other two components' targets are zero, so the x component's LWPR model sees the scalar
    // DMP's targets (to the rounding of the two finite-difference schemes): both must play the
    // same angle, and the fit must reproduce the demonstration as LWPR does for positions.
    let samples = 751;
    let t: Vec<f64> = (0..samples)
        .map(|i| 1.5 * i as f64 / (samples - 1) as f64)
        .collect();
    let theta: Vec<f64> = t
        .iter()
        .map(|&ti| {
            let u = ti / 1.5;
            0.3 + 1.8 * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5))
                + 0.4 * (PI * u).sin().powi(2)
        })
        .collect();
    let q: Vec<Quat> = theta.iter().map(|&a| exp(&[a / 2.0, 0.0, 0.0])).collect();
    let mut scalar = DiscreteDmp::new(&DiscreteParams {
        n_dims: 1,
        n_basis: 50,
        ..DiscreteParams::default()
    })
    .unwrap();
    let sdemo = Demo::new("demo", &t, &theta, 1, None, None).unwrap();
    scalar.fit(&[sdemo], &lwpr_fit()).unwrap();
    let mut quat = QuaternionDmp::new(&params(50)).unwrap();
    let demo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    let report = quat.fit(&[demo], &lwpr_fit()).unwrap();
    assert!(matches!(
        quat.shape().forcing_model(),
        ForcingModel::Lwpr(_)
    ));
    assert!(quat.weights().iter().all(|&w| w == 0.0));
    assert!(report.forcing_rms[1] == 0.0 && report.forcing_rms[2] == 0.0);
    let (mut apart, mut miss) = (0.0_f64, 0.0_f64);
    for &th in &theta[1..] {
        for _ in 0..2 {
            scalar.step(1e-3, None).unwrap();
            quat.step(1e-3, None).unwrap();
        }
        let angle = 2.0 * log(quat.orientation())[0];
        apart = apart.max((angle - scalar.position()[0]).abs());
        miss = miss.max((angle - th).abs());
        assert!((norm(quat.orientation()) - 1.0).abs() < 1e-12);
    }
    println!("LWPR: quaternion vs scalar {apart:e} rad, replay vs demonstration {miss:e} rad");
    assert!(apart < 1e-9, "{apart:e}");
    assert!(miss < 5e-3, "{miss:e}");
}

#[test]
fn an_lwpr_fitted_quaternion_or_pose_dmp_saves_and_continues_bit_for_bit() {
    use coopdmp::io;
    let (t, q) = smooth_demo();
    let demo = OrientationDemo::from_quaternions("demo", &t, &flat(&q)).unwrap();
    let mut d = QuaternionDmp::new(&params(50)).unwrap();
    let report = d.fit(std::slice::from_ref(&demo), &lwpr_fit()).unwrap();
    // A tilted turn: every component's model learned something, and the replay follows.
    assert!(report.forcing_rms.iter().all(|r| r.is_finite()));
    let worst = {
        let mut c = d.clone();
        c.reset(None, None, None).unwrap();
        let mut worst = 0.0_f64;
        for qi in &q[1..] {
            for _ in 0..2 {
                c.step(1e-3, None).unwrap();
            }
            worst = worst.max(angle_between(c.orientation(), qi));
        }
        worst
    };
    println!("LWPR replay of the tilted turn: {worst:e} rad");
    assert!(worst < 5e-3, "{worst:e}");
    for _ in 0..300 {
        d.step(1e-3, None).unwrap();
    }
    let mut back: QuaternionDmp = io::from_json(&io::to_json(&d)).unwrap();
    assert!(matches!(
        back.shape().forcing_model(),
        ForcingModel::Lwpr(_)
    ));
    assert_eq!(
        back.rollout(1e-3, 500).unwrap(),
        d.rollout(1e-3, 500).unwrap()
    );
    // A ridge-fitted DMP saves as before: no forcing key.
    let mut r = QuaternionDmp::new(&params(50)).unwrap();
    r.fit(std::slice::from_ref(&demo), &FitOptions::default())
        .unwrap();
    assert!(!io::to_json(&r).contains("\"forcing\""));

    let y: Vec<f64> = t
        .iter()
        .flat_map(|&ti| [0.1 * ti, 0.0, -0.2 * ti * ti])
        .collect();
    let pdemo = Demo::new("demo", &t, &y, 3, None, None).unwrap();
    let mut pose = PoseDmp::new(&PoseParams::default()).unwrap();
    pose.fit(&[pdemo], &[demo], &lwpr_fit()).unwrap();
    assert!(matches!(
        pose.orientation_dmp().shape().forcing_model(),
        ForcingModel::Lwpr(_)
    ));
    assert!(matches!(
        pose.position_dmp().shape().forcing_model(),
        ForcingModel::Lwpr(_)
    ));
    for _ in 0..200 {
        pose.step(1e-3, None, None).unwrap();
    }
    let mut back: PoseDmp = io::from_json(&io::to_json(&pose)).unwrap();
    assert_eq!(
        back.rollout(1e-3, 400).unwrap(),
        pose.rollout(1e-3, 400).unwrap()
    );
}
