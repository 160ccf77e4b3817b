//! Learning from hard demonstrations: a W-shaped stroke with sharp corners, a slow start and end
//! and a fast middle, sampled at 500 Hz with sensor noise (the Rust counterpart of the hardest
//! strokes of `tests/demos_hard.py`; docs/learning.md has the analysis).
//!
//! The invariants: the target forcing over the first samples does not carry the end formulas'
//! noise (first-order end differences), so a 50-kernel fit replays the stroke to a few per cent
//! of its range with every regression; LWPR with the kernel-budget defaults stays within 1.5 times
//! the ridge error; the fit report's replay error is the independent replay's error and flags a
//! poor fit.

use coopdmp::dmp::learn::gradient;
use coopdmp::dmp::lwpr::LwprParams;
use coopdmp::dmp::{
    Demo, DiscreteDmp, DiscreteParams, FitOptions, Formulation, Regression, StreamOptions, POOR_FIT,
};

/// Deterministic standard normal numbers (64-bit LCG, Knuth's MMIX constants, Box-Muller).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// A W through five corners (0.2 m wide, 0.05 m high), traversed along its arc length with a
/// minimum-jerk profile (at rest at both ends, fastest in the middle), `rate` Hz for `duration`
/// s, white noise of `noise` m on every coordinate.
fn w_stroke(rate: f64, duration: f64, noise: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let corners: [[f64; 2]; 5] = [
        [0.0, 0.05],
        [0.05, 0.0],
        [0.1, 0.0375],
        [0.15, 0.0],
        [0.2, 0.05],
    ];
    let seg: Vec<f64> = corners
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .collect();
    let total: f64 = seg.iter().sum();
    let samples = (duration * rate).round() as usize + 1;
    let mut rng = Rng(seed);
    let (mut t, mut y) = (Vec::new(), Vec::new());
    for i in 0..samples {
        let ti = i as f64 / rate;
        let u = (ti / duration).min(1.0);
        // The arc length covered: 10 u^3 - 15 u^4 + 6 u^5 of the total, plus a 3 % uniform part
        // so that the pen never quite stops.
        let mj = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let mut l = (0.97 * mj + 0.03 * u) * total;
        let mut j = 0;
        while j + 1 < seg.len() && l > seg[j] {
            l -= seg[j];
            j += 1;
        }
        let a = (l / seg[j]).min(1.0);
        t.push(ti);
        for k in 0..2 {
            let p = corners[j][k] + a * (corners[j + 1][k] - corners[j][k]);
            y.push(p + noise * rng.normal());
        }
    }
    (t, y)
}

fn fit(
    t: &[f64],
    y: &[f64],
    formulation: Formulation,
    regression: Regression,
) -> (DiscreteDmp, f64) {
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        n_basis: 50,
        formulation,
        ..DiscreteParams::default()
    })
    .unwrap();
    let demo = Demo::new("demo", t, y, 2, None, None).unwrap();
    let report = dmp
        .fit(
            &[demo],
            &FitOptions {
                regression,
                tau_from_demo: true,
            },
        )
        .unwrap();
    (dmp, report.replay_error[0])
}

/// The replay error measured here, independently of the fit report: RK4 with two steps per
/// sample from the demo's start, with the first interval's velocity, compared at the samples.
fn replay(dmp: &mut DiscreteDmp, t: &[f64], y: &[f64]) -> f64 {
    let n = 2;
    let last = t.len() - 1;
    let v0: Vec<f64> = (0..n).map(|k| (y[n + k] - y[k]) / (t[1] - t[0])).collect();
    dmp.reset(Some(&y[..n]), Some(&y[last * n..]), Some(&v0))
        .unwrap();
    let mut exec = *dmp.execution();
    exec.step.scheme = coopdmp::integrate::Scheme::Rk4;
    exec.step.substeps = 2;
    dmp.set_execution(exec).unwrap();
    let mut sq = 0.0;
    for i in 1..t.len() {
        dmp.step(t[i] - t[i - 1], None).unwrap();
        let x = dmp.position();
        sq += (0..n).map(|k| (x[k] - y[i * n + k]).powi(2)).sum::<f64>();
    }
    (sq / t.len() as f64).sqrt() / 0.2
}

#[test]
fn end_derivatives_are_first_order_one_sided_differences() {
    // Non-uniform grid: inside, the three-point formula is exact for a parabola; at the ends the
    // one-sided difference is the slope of the first (last) interval.
    let t = [0.0, 0.1, 0.25, 0.45, 0.5];
    let y: Vec<f64> = t.iter().map(|&x| 3.0 * x * x - x + 2.0).collect();
    let yd = gradient(&t, &y, 1);
    for i in 1..4 {
        assert!(
            (yd[i] - (6.0 * t[i] - 1.0)).abs() < 1e-12,
            "inside, i = {i}"
        );
    }
    assert!((yd[0] - (y[1] - y[0]) / 0.1).abs() < 1e-12);
    assert!((yd[4] - (y[4] - y[3]) / 0.05).abs() < 1e-12);
}

#[test]
fn the_first_samples_acceleration_has_a_third_of_the_second_order_formulas_noise() {
    // Pure white noise on a uniform grid: the acceleration of sample 0 is
    // (y0 - 2 y1 + y2) / (2 h^2), standard deviation sqrt(1.5) sigma / h^2 = 1.22 (the second-
    // order one-sided formulas give (5 y0 - 11 y1 + 7 y2 - y3) / (4 h^2), 3.5).
    let h = 0.002;
    let (mut rng, runs) = (Rng(7), 4000);
    let mut acc = 0.0;
    for _ in 0..runs {
        let t: Vec<f64> = (0..6).map(|i| i as f64 * h).collect();
        let y: Vec<f64> = (0..6).map(|_| rng.normal()).collect();
        let d = Demo::new("noise", &t, &y, 1, None, None).unwrap();
        let expected = (y[0] - 2.0 * y[1] + y[2]) / (2.0 * h * h);
        assert!((d.ydd[0] - expected).abs() < 1e-9 * expected.abs().max(1.0));
        acc += (d.ydd[0] * h * h).powi(2);
    }
    let sd = (acc / runs as f64).sqrt();
    assert!((sd - 1.5f64.sqrt()).abs() < 0.06, "noise gain {sd}");
}

#[test]
fn a_noisy_w_is_replayed_to_three_percent_with_every_batch_regression_and_formulation() {
    let (t, y) = w_stroke(500.0, 1.4, 4e-4, 11);
    for formulation in [
        Formulation::Paper,
        Formulation::Pastor2009,
        Formulation::Ijspeert2013,
    ] {
        let (mut ridge, ridge_err) = fit(&t, &y, formulation, Regression::default());
        let (_, lwr_err) = fit(&t, &y, formulation, Regression::Lwr);
        let (_, lwpr_err) = fit(
            &t,
            &y,
            formulation,
            Regression::Lwpr(LwprParams::for_kernels(50)),
        );
        assert!(ridge_err < 0.015, "{formulation:?} ridge {ridge_err}");
        assert!(lwr_err < 0.03, "{formulation:?} lwr {lwr_err}");
        assert!(
            lwpr_err < 1.5 * ridge_err,
            "{formulation:?} lwpr {lwpr_err} against ridge {ridge_err}"
        );
        // The report's number is the replay's: measured here with another step, it agrees.
        let independent = replay(&mut ridge, &t, &y);
        assert!(
            (independent - ridge_err).abs() < 0.02 * ridge_err,
            "report {ridge_err}, independent {independent}"
        );
    }
}

#[test]
fn lwpr_with_the_general_defaults_does_worse_than_with_the_kernel_budget_defaults() {
    // The regression this fixes: one pass of LWPR with init_d = 1000 and an adapted metric.
    let (t, y) = w_stroke(500.0, 1.4, 4e-4, 11);
    let (_, budget) = fit(
        &t,
        &y,
        Formulation::Paper,
        Regression::Lwpr(LwprParams::for_kernels(50)),
    );
    let (_, general) = fit(
        &t,
        &y,
        Formulation::Paper,
        Regression::Lwpr(LwprParams::default()),
    );
    assert!(
        budget < 0.02 && general > 2.0 * budget,
        "{budget} {general}"
    );
}

#[test]
fn kernel_budget_defaults_give_about_as_many_fields_as_kernels() {
    let p = LwprParams::for_kernels(50);
    assert!((p.init_d - 2.0 * 10f64.ln() * 49.0 * 49.0).abs() < 1e-9);
    assert_eq!(p.init_alpha, 0.0);
    let (t, y) = w_stroke(200.0, 1.0, 0.0, 1);
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        n_basis: 50,
        ..DiscreteParams::default()
    })
    .unwrap();
    let demo = Demo::new("demo", &t, &y, 2, None, None).unwrap();
    dmp.fit(
        &[demo],
        &FitOptions {
            regression: Regression::Lwpr(p),
            tau_from_demo: true,
        },
    )
    .unwrap();
    let coopdmp::dmp::ForcingModel::Lwpr(m) = dmp.shape().forcing_model() else {
        panic!("an LWPR forcing");
    };
    // A field is created at the first sample past the spacing 1/49 of the movement, so at 200 Hz
    // (201 samples) every ceil(200 / 49) = 5th sample: 41 fields, the kernel spacing rounded
    // up to whole samples.
    let every = (200.0_f64 / 49.0).ceil() as usize;
    let expected = 200 / every + 1;
    assert_eq!(expected, 41);
    for k in 0..2 {
        let fields = m.model(k).n_fields();
        assert!(fields.abs_diff(expected) <= 1, "{fields} fields");
    }
}

#[test]
fn a_streamed_noisy_w_is_replayed_to_a_few_percent() {
    let (t, y) = w_stroke(500.0, 1.4, 4e-4, 11);
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        n_basis: 50,
        ..DiscreteParams::default()
    })
    .unwrap();
    let mut stream = dmp
        .begin_stream(&StreamOptions {
            lwpr: LwprParams::for_kernels(50),
            duration: Some(1.4),
        })
        .unwrap();
    for (i, &ti) in t.iter().enumerate() {
        stream.sample(ti, &y[2 * i..2 * i + 2], None, None).unwrap();
    }
    let report = stream.finish(&mut dmp).unwrap();
    assert!(report.replay_error.is_empty());
    let err = replay(&mut dmp, &t, &y);
    assert!(err < 0.05, "streamed replay error {err}");
}

#[test]
fn too_few_kernels_for_a_w_is_reported_as_a_poor_fit() {
    let (t, y) = w_stroke(200.0, 1.0, 0.0, 1);
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        n_basis: 4,
        ..DiscreteParams::default()
    })
    .unwrap();
    let demo = Demo::new("demo", &t, &y, 2, None, None).unwrap();
    let report = dmp
        .fit(
            &[demo],
            &FitOptions {
                regression: Regression::default(),
                tau_from_demo: true,
            },
        )
        .unwrap();
    assert!(
        report.replay_error[0] > POOR_FIT,
        "{:?}",
        report.replay_error
    );
    let (_, good) = fit(&t, &y, Formulation::Paper, Regression::default());
    assert!(good < 0.2 * POOR_FIT, "{good}");
}
