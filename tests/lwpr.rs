//! LWPR against batch regressions on a noisy 1-D function, and its structural guarantees: fields
//! gather where the function curves, updates never allocate once the fields exist, bad input is
//! refused with the argument's name.

/// Counts this thread's heap allocations, so a test can assert that a stretch of code made none
/// (tests run on several threads; each counts its own).
struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCS.with(|c| c.get())
}

use coopdmp::dmp::lwpr::{FieldInfo, Lwpr, LwprParams};
use coopdmp::Error;
use nalgebra::{DMatrix, DVector};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::f64::consts::PI;

/// Deterministic uniform numbers in [0, 1) (a 64-bit LCG, Knuth's MMIX constants).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal by Box-Muller.
    fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

/// The test function: a sine whose frequency grows with x, so the curvature grows too
/// (|f''| ~ (6 pi x)^2 at large x, ~ 3 pi at x = 0).
fn truth(x: f64) -> f64 {
    (3.0 * PI * x * x).sin()
}

const NOISE: f64 = 0.1;

fn samples(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng(seed);
    let x: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
    let y = x.iter().map(|&x| truth(x) + NOISE * rng.normal()).collect();
    (x, y)
}

/// Normalised MSE against the noise-free function on a grid: MSE / variance of the truth.
fn nmse(predict: impl Fn(f64) -> f64) -> f64 {
    let grid: Vec<f64> = (0..=500).map(|i| i as f64 / 500.0).collect();
    let t: Vec<f64> = grid.iter().map(|&x| truth(x)).collect();
    let mean = t.iter().sum::<f64>() / t.len() as f64;
    let var = t.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / t.len() as f64;
    let mse = grid
        .iter()
        .zip(&t)
        .map(|(&x, &v)| (predict(x) - v).powi(2))
        .sum::<f64>()
        / t.len() as f64;
    mse / var
}

/// Batch ridge regression on k normalised Gaussian kernels evenly spaced over [0, 1] crossing at
/// half height (the representation of the DMP's RBF forcing).
fn ridge(x: &[f64], y: &[f64], k: usize) -> impl Fn(f64) -> f64 {
    let centres: Vec<f64> = (0..k).map(|i| i as f64 / (k - 1) as f64).collect();
    let gap = 1.0 / (k - 1) as f64;
    let h = -4.0 * 0.5f64.ln() / (gap * gap);
    let feats = move |x: f64| {
        let psi: Vec<f64> = centres
            .iter()
            .map(|c| (-h * (x - c) * (x - c)).exp())
            .collect();
        let s: f64 = psi.iter().sum();
        DVector::from_iterator(psi.len(), psi.into_iter().map(|p| p / s))
    };
    let mut a = DMatrix::<f64>::zeros(k, k);
    let mut b = DVector::<f64>::zeros(k);
    for (&xi, &yi) in x.iter().zip(y) {
        let f = feats(xi);
        a += &f * f.transpose();
        b += &f * yi;
    }
    let ridge = 1e-9 * a.trace() / k as f64;
    for i in 0..k {
        a[(i, i)] += ridge;
    }
    let w = a.lu().solve(&b).unwrap();
    move |x: f64| feats(x).dot(&w)
}

/// The settings of the comparison: fields start narrow (init_d = 3000, half width 0.02 of the
/// range), widen where the function is smooth and are pruned where two overlap above 0.9.
fn comparison_params() -> LwprParams {
    LwprParams {
        init_d: 3000.0,
        w_prune: 0.9,
        init_alpha: 2.0,
        ..LwprParams::default()
    }
}

fn trained(params: LwprParams, x: &[f64], y: &[f64]) -> Lwpr {
    let mut model = Lwpr::new(params, 256).unwrap();
    model.update_batch(x, y).unwrap();
    model
}

/// One pass over 20 000 noisy samples (sigma = 0.1, 14 % of the function's RMS) in random
/// order, for seven seeds. LWPR's nMSE must be within 2x that of batch ridge regression on the
/// same data with as many evenly spaced kernels as LWPR made fields. Measured:
/// 14-16 fields, LWPR 0.0030-0.0049, ridge 0.0026-0.0040, ratio 0.87-1.81; for scale,
/// the noise of one sample has nMSE 0.02 and ridge with half the kernels 0.046.
#[test]
fn lwpr_reaches_the_accuracy_of_batch_ridge_with_the_same_number_of_fields() {
    for seed in 1..=7 {
        let (x, y) = samples(20_000, seed);
        let model = trained(comparison_params(), &x, &y);
        let k = model.n_fields();
        let e_lwpr = nmse(|x| model.predict_mean(x));
        let e_ridge = nmse(ridge(&x, &y, k));
        println!("seed {seed}, fields {k}: nMSE lwpr {e_lwpr:.5}, ridge {e_ridge:.5}");
        assert!((8..=30).contains(&k), "{k} fields");
        assert!(e_lwpr < 2.0 * e_ridge, "lwpr {e_lwpr} vs ridge {e_ridge}");
        assert!(e_lwpr < 0.01, "{e_lwpr}");
    }
}

/// The curvature of sin(3 pi x^2) grows about tenfold from the lower to the upper half of [0, 1]:
/// the leave-one-out descent keeps fields narrow there and widens (and prunes) them where the
/// function is nearly straight, so the upper half ends with more and narrower fields (measured:
/// 8-10 fields above 0.5, 5-6 below, mean D about 680 against 370, for seeds 1-7).
#[test]
fn fields_gather_where_the_curvature_is_larger() {
    for seed in 1..=7 {
        let (x, y) = samples(20_000, seed);
        let model = trained(comparison_params(), &x, &y);
        let info = model.field_info();
        let (lo, hi): (Vec<_>, Vec<_>) = info.iter().partition(|f| f.centre < 0.5);
        let mean_d = |v: &[&FieldInfo]| v.iter().map(|f| f.d).sum::<f64>() / v.len() as f64;
        println!(
            "seed {seed}: lower half {} fields (mean D {:.0}), upper half {} (mean D {:.0})",
            lo.len(),
            mean_d(&lo),
            hi.len(),
            mean_d(&hi)
        );
        assert!(hi.len() >= lo.len() + 2, "{} vs {}", hi.len(), lo.len());
        assert!(mean_d(&hi) > 1.2 * mean_d(&lo));
    }
}

#[test]
fn the_confidence_bound_is_near_the_noise_inside_the_data_and_grows_outside() {
    let (x, y) = samples(5_000, 3);
    let model = trained(LwprParams::default(), &x, &y);
    let (_, inside) = model.predict(0.3);
    let (_, outside) = model.predict(1.5);
    assert!(inside > 0.3 * NOISE && inside < 3.0 * NOISE, "{inside}");
    assert!(outside > 2.0 * inside, "{outside} vs {inside}");
    let empty = Lwpr::new(LwprParams::default(), 0).unwrap();
    assert_eq!(empty.predict(0.5), (0.0, f64::INFINITY));
}

#[test]
fn updates_and_predictions_do_not_allocate_once_the_fields_exist() {
    let (x, y) = samples(4_000, 11);
    let mut model = trained(LwprParams::default(), &x[..2_000], &y[..2_000]);
    let fields = model.n_fields();
    let before = allocations();
    let mut acc = 0.0;
    for i in 2_000..4_000 {
        model.update(x[i], y[i]).unwrap();
        acc += model.predict_mean(x[i]) + model.predict(x[i]).1;
    }
    assert_eq!(allocations() - before, 0);
    assert_eq!(model.n_fields(), fields);
    assert!(acc.is_finite());
}

#[test]
fn the_same_stream_gives_the_same_bits() {
    let (x, y) = samples(3_000, 5);
    let a = trained(comparison_params(), &x, &y);
    let b = trained(comparison_params(), &x, &y);
    assert_eq!(a, b);
    assert_eq!(a.predict(0.42).0.to_bits(), b.predict(0.42).0.to_bits());
}

#[test]
fn pruning_removes_near_duplicate_fields() {
    let (x, y) = samples(5_000, 13);
    let loose = trained(
        LwprParams {
            w_gen: 0.6,
            ..LwprParams::default()
        },
        &x,
        &y,
    );
    let pruned = trained(
        LwprParams {
            w_gen: 0.6,
            w_prune: 0.65,
            ..LwprParams::default()
        },
        &x,
        &y,
    );
    assert!(
        pruned.n_fields() < loose.n_fields(),
        "{} vs {}",
        pruned.n_fields(),
        loose.n_fields()
    );
}

fn name_of(e: Error) -> String {
    match e {
        Error::InvalidArgument { name, .. } => name,
        other => panic!("not an argument error: {other}"),
    }
}

#[test]
fn bad_input_gives_errors_that_name_the_argument() {
    let mut model = Lwpr::new(LwprParams::default(), 8).unwrap();
    assert_eq!(name_of(model.update(f64::NAN, 1.0).unwrap_err()), "x");
    assert_eq!(name_of(model.update(0.5, f64::INFINITY).unwrap_err()), "y");
    assert_eq!(
        name_of(model.update_weighted(0.5, 1.0, 0.0).unwrap_err()),
        "rho"
    );
    assert_eq!(
        name_of(model.update_batch(&[0.1, 0.2], &[1.0]).unwrap_err()),
        "y"
    );
    assert_eq!(
        name_of(
            model
                .update_batch(&[0.1, f64::NAN], &[1.0, 2.0])
                .unwrap_err()
        ),
        "x[1]"
    );
    assert_eq!(model.n_updates(), 0, "a refused sample must not be learned");
    let bad = |p: LwprParams| name_of(Lwpr::new(p, 8).unwrap_err());
    let d = LwprParams::default();
    assert_eq!(bad(LwprParams { w_gen: 0.0, ..d }), "w_gen");
    assert_eq!(
        bad(LwprParams {
            w_gen: f64::NAN,
            ..d
        }),
        "w_gen"
    );
    assert_eq!(bad(LwprParams { w_prune: 0.05, ..d }), "w_prune");
    assert_eq!(bad(LwprParams { penalty: -1.0, ..d }), "penalty");
    assert_eq!(
        bad(LwprParams {
            init_lambda: 1.5,
            ..d
        }),
        "init_lambda"
    );
    assert_eq!(
        bad(LwprParams {
            final_lambda: 0.0,
            ..d
        }),
        "final_lambda"
    );
    assert_eq!(
        bad(LwprParams {
            tau_lambda: 1.0,
            ..d
        }),
        "tau_lambda"
    );
    assert_eq!(bad(LwprParams { init_d: 0.0, ..d }), "init_d");
    assert_eq!(
        bad(LwprParams {
            init_alpha: f64::NAN,
            ..d
        }),
        "init_alpha"
    );
    assert_eq!(bad(LwprParams { norm_in: -1.0, ..d }), "norm_in");
    assert_eq!(bad(LwprParams { meta: true, ..d }), "meta");
    assert_eq!(name_of(Lwpr::new(d, usize::MAX).unwrap_err()), "capacity");
}

// ---- LWPR as the forcing term of a discrete DMP -------------------------------------------

use coopdmp::dmp::{
    Demo, DiscreteDmp, DiscreteParams, FitOptions, ForcingModel, Formulation, PeriodicDmp,
    PeriodicFitOptions, PeriodicParams, Regression, StreamOptions,
};

/// The smooth 2-D demonstration of tests/dmp.rs (minimum-jerk blend plus a bump), T = 2 s.
fn demo_2d(samples: usize) -> (Vec<f64>, Vec<f64>) {
    let duration = 2.0;
    let mut t = Vec::new();
    let mut y = Vec::new();
    for i in 0..samples {
        let ti = duration * i as f64 / (samples - 1) as f64;
        let u = ti / duration;
        let mj = 10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5);
        t.push(ti);
        y.push(0.1 + 0.5 * mj + 0.08 * (PI * u).sin().powi(2) * (2.0 * PI * u).sin());
        y.push(-0.2 + 0.3 * mj + 0.1 * (PI * u).sin().powi(3));
    }
    (t, y)
}

fn params_2d(formulation: Formulation) -> DiscreteParams {
    DiscreteParams {
        n_dims: 2,
        n_basis: 50,
        formulation,
        ..DiscreteParams::default()
    }
}

/// RMS over the demonstration of rollout minus demonstration, relative to each DoF's range.
fn relative_rms(dmp: &mut DiscreteDmp, t: &[f64], y: &[f64]) -> Vec<f64> {
    let dt = t[1] - t[0];
    let steps = t.len() - 1;
    let roll = dmp.rollout(dt, steps).unwrap();
    (0..2)
        .map(|k| {
            let col: Vec<f64> = y.iter().skip(k).step_by(2).copied().collect();
            let range = col.iter().cloned().fold(f64::MIN, f64::max)
                - col.iter().cloned().fold(f64::MAX, f64::min);
            let se: f64 = (0..=steps)
                .map(|i| (roll.x[i * 2 + k] - y[i * 2 + k]).powi(2))
                .sum();
            (se / (steps + 1) as f64).sqrt() / range
        })
        .collect()
}

fn lwpr_fit(formulation: Formulation, t: &[f64], y: &[f64]) -> DiscreteDmp {
    let mut dmp = DiscreteDmp::new(&params_2d(formulation)).unwrap();
    let demo = Demo::new("demo", t, y, 2, None, None).unwrap();
    let opts = FitOptions {
        regression: Regression::Lwpr(LwprParams::default()),
        tau_from_demo: true,
    };
    dmp.fit(&[demo], &opts).unwrap();
    dmp
}

fn n_fields(dmp: &DiscreteDmp) -> Vec<usize> {
    match dmp.shape().forcing_model() {
        ForcingModel::Lwpr(m) => m.models().iter().map(Lwpr::n_fields).collect(),
        ForcingModel::Rbf => panic!("not an LWPR DMP"),
    }
}

/// The batch test of tests/dmp.rs (RMS under 1 % of the range) with LWPR as the regression.
#[test]
fn batch_lwpr_fit_reproduces_a_smooth_2d_demonstration_within_one_percent() {
    let (t, y) = demo_2d(1001);
    for formulation in [
        Formulation::Paper,
        Formulation::Ijspeert2013,
        Formulation::Pastor2009,
    ] {
        let mut dmp = lwpr_fit(formulation, &t, &y);
        let err = relative_rms(&mut dmp, &t, &y);
        println!(
            "{formulation:?}: fields {:?}, relative RMS {err:?}",
            n_fields(&dmp)
        );
        assert!(err.iter().all(|&e| e < 0.01), "{formulation:?}: {err:?}");
    }
}

/// Learning while recording at 1 kHz, by online finite differences or with given derivatives,
/// reproduces the demonstration within the batch tolerance (1 % of the range; measured 0.31 % and
/// 0.51 % for the two DoFs, every formulation, against 0.31 % / 0.56 % for the batch LWPR fit),
/// and the samples are learned without a single allocation.
#[test]
fn a_dmp_learned_from_a_streamed_demonstration_reproduces_it() {
    let (t, y) = demo_2d(2001);
    let demo = Demo::new("demo", &t, &y, 2, None, None).unwrap();
    for formulation in [
        Formulation::Paper,
        Formulation::Ijspeert2013,
        Formulation::Pastor2009,
    ] {
        for given in [false, true] {
            let mut dmp = DiscreteDmp::new(&params_2d(formulation)).unwrap();
            let opts = StreamOptions {
                duration: Some(2.0),
                ..StreamOptions::default()
            };
            let mut stream = dmp.begin_stream(&opts).unwrap();
            let before = allocations();
            for i in 0..t.len() {
                let row = &y[2 * i..2 * i + 2];
                if given {
                    let (v, a) = (&demo.yd[2 * i..2 * i + 2], &demo.ydd[2 * i..2 * i + 2]);
                    stream.sample(t[i], row, Some(v), Some(a)).unwrap();
                } else {
                    stream.sample(t[i], row, None, None).unwrap();
                }
            }
            // Fields are created along the way, within the preallocated capacity.
            assert_eq!(allocations() - before, 0, "allocations while streaming");
            let report = stream.finish(&mut dmp).unwrap();
            assert_eq!(report.n_samples, t.len());
            assert_eq!(dmp.goal(), &y[y.len() - 2..]);
            assert_eq!(dmp.start(), &y[..2]);
            let err = relative_rms(&mut dmp, &t, &y);
            println!("{formulation:?} given {given}: fields {:?}, online forcing rms {:?}, relative RMS {err:?}", n_fields(&dmp), report.forcing_rms);
            assert!(
                err.iter().all(|&e| e < 0.01),
                "{formulation:?} {given}: {err:?}"
            );
        }
    }
}

/// Three demonstrations of different durations and amplitudes: the spread is reported, the DMP
/// starts and ends at their means, and its path stays within the spread of the mean path.
#[test]
fn lwpr_fit_from_several_demonstrations_reports_their_spread() {
    let mut demos = Vec::new();
    let mut paths = Vec::new();
    for (j, (dur, scale)) in [(2.0, 1.0), (2.4, 1.05), (1.8, 0.95)]
        .into_iter()
        .enumerate()
    {
        let (t, y) = demo_2d(1001);
        let t: Vec<f64> = t.iter().map(|v| v * dur / 2.0).collect();
        let y: Vec<f64> = y.iter().map(|v| v * scale).collect();
        demos.push(Demo::new(&format!("demos[{j}]"), &t, &y, 2, None, None).unwrap());
        paths.push(y);
    }
    let mut dmp = DiscreteDmp::new(&params_2d(Formulation::Paper)).unwrap();
    let opts = FitOptions {
        regression: Regression::Lwpr(LwprParams::default()),
        tau_from_demo: true,
    };
    let report = dmp.fit(&demos, &opts).unwrap();
    assert_eq!(report.n_samples, 3003);
    assert!(
        report.spread.iter().all(|&s| s > 1e-3 && s < 0.05),
        "{:?}",
        report.spread
    );
    let mean: Vec<f64> = (0..paths[0].len())
        .map(|i| paths.iter().map(|p| p[i]).sum::<f64>() / 3.0)
        .collect();
    assert!((dmp.goal()[0] - mean[mean.len() - 2]).abs() < 1e-12);
    let t: Vec<f64> = (0..1001).map(|i| 2.0 * i as f64 / 1000.0).collect();
    let err = relative_rms(&mut dmp, &t, &mean);
    println!(
        "spread {:?}, relative RMS to the mean path {err:?}",
        report.spread
    );
    assert!(err.iter().all(|&e| e < 0.02), "{err:?}");
}

/// The 1 kHz step of a DMP with an LWPR forcing term allocates nothing (the same step code as
/// the RBF DMP; the models are only read).
#[test]
fn stepping_an_lwpr_dmp_does_not_allocate_and_repeats_bit_for_bit() {
    let (t, y) = demo_2d(1001);
    let mut dmp = lwpr_fit(Formulation::Paper, &t, &y);
    let before = allocations();
    for _ in 0..3000 {
        dmp.step(1e-3, None).unwrap();
    }
    assert_eq!(allocations() - before, 0);
    let end = dmp.position().to_vec();
    assert!((end[0] - y[y.len() - 2]).abs() < 2e-3, "{end:?}");
    dmp.reset(None, None, None).unwrap();
    let a = dmp.rollout(1e-3, 2500).unwrap();
    dmp.reset(None, None, None).unwrap();
    let b = dmp.rollout(1e-3, 2500).unwrap();
    assert_eq!(a, b);
    let again = lwpr_fit(Formulation::Paper, &t, &y);
    assert_eq!(again.shape(), dmp.shape());
}

#[test]
fn writing_weights_returns_an_lwpr_dmp_to_rbf() {
    let (t, y) = demo_2d(1001);
    let mut dmp = lwpr_fit(Formulation::Paper, &t, &y);
    let w = vec![0.0; 2 * 50];
    dmp.set_weights(&w).unwrap();
    assert_eq!(dmp.shape().forcing_model(), &ForcingModel::Rbf);
}

#[test]
fn periodic_dmps_refuse_lwpr_with_a_clear_error() {
    let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.01).collect();
    let y: Vec<f64> = t.iter().map(|&t| (2.0 * PI * t).sin()).collect();
    let demo = Demo::new("demo", &t, &y, 1, None, None).unwrap();
    let mut dmp = PeriodicDmp::new(&PeriodicParams::default()).unwrap();
    let opts = PeriodicFitOptions {
        regression: Regression::Lwpr(LwprParams::default()),
        omega: Some(2.0 * PI),
    };
    assert_eq!(name_of(dmp.fit(&[demo], &opts).unwrap_err()), "regression");
}

#[test]
fn bad_stream_input_is_refused_and_changes_nothing() {
    let mut dmp = DiscreteDmp::new(&params_2d(Formulation::Paper)).unwrap();
    let before = dmp.shape().clone();
    let bad = StreamOptions {
        duration: Some(-1.0),
        ..StreamOptions::default()
    };
    assert_eq!(name_of(dmp.begin_stream(&bad).unwrap_err()), "duration");
    let bad = StreamOptions {
        lwpr: LwprParams {
            w_gen: 2.0,
            ..LwprParams::default()
        },
        duration: None,
    };
    assert_eq!(name_of(dmp.begin_stream(&bad).unwrap_err()), "w_gen");
    let mut st = dmp.begin_stream(&StreamOptions::default()).unwrap();
    assert_eq!(
        name_of(st.sample(0.0, &[f64::NAN, 0.0], None, None).unwrap_err()),
        "y[0]"
    );
    assert_eq!(
        name_of(
            st.sample(f64::INFINITY, &[0.0, 0.0], None, None)
                .unwrap_err()
        ),
        "t"
    );
    assert_eq!(
        name_of(st.sample(0.0, &[0.0], None, None).unwrap_err()),
        "y"
    );
    st.sample(0.0, &[0.0, 0.0], None, None).unwrap();
    assert_eq!(
        name_of(st.sample(0.0, &[0.0, 0.0], None, None).unwrap_err()),
        "t"
    );
    assert_eq!(
        name_of(
            st.sample(0.1, &[0.0, 0.0], Some(&[0.0, 0.0]), None)
                .unwrap_err()
        ),
        "yd"
    );
    assert_eq!(
        name_of(
            st.sample(0.1, &[0.0, 0.0], Some(&[0.0, 0.0]), Some(&[0.0, 0.0]))
                .unwrap_err()
        ),
        "yd"
    );
    assert_eq!(st.len(), 1);
    st.sample(0.1, &[0.1, 0.0], None, None).unwrap();
    let short = st.clone();
    assert_eq!(name_of(short.finish(&mut dmp).unwrap_err()), "stream");
    st.sample(0.2, &[0.2, 0.0], None, None).unwrap();
    let mut other = DiscreteDmp::new(&DiscreteParams::default()).unwrap();
    assert_eq!(name_of(st.clone().finish(&mut other).unwrap_err()), "dmp");
    assert_eq!(
        dmp.shape(),
        &before,
        "refused calls must leave the DMP as it was"
    );
    st.finish(&mut dmp).unwrap();
    assert!(matches!(dmp.shape().forcing_model(), ForcingModel::Lwpr(_)));
}

/// Regression (issue 15): `predict(1e155)` returned `(3.6e154, NaN)` (the leverage term squares
/// the input) and `update(1e300, 1.0)` made a field at 1e300 with a NaN confidence. Inputs and
/// targets beyond `MAX_STATE` are refused, and a checked prediction is finite.
#[test]
fn lwpr_huge_inputs_are_refused_and_checked_predictions_are_finite() {
    let x: Vec<f64> = (0..50).map(|i| i as f64 / 49.0).collect();
    let y: Vec<f64> = x.iter().map(|v| v.sin()).collect();
    let mut model = trained(LwprParams::default(), &x, &y);
    assert!(model.predict_checked(1e155).is_err());
    let (p, c) = model.predict_checked(coopdmp::MAX_STATE).unwrap();
    assert!(p.is_finite() && c.is_finite());
    let before = model.n_fields();
    assert!(model.update(1e300, 1.0).is_err());
    assert!(model.update(0.5, 1e300).is_err());
    assert!(model.update_batch(&[0.5, 1e300], &[0.0, 0.0]).is_err());
    assert_eq!(model.n_fields(), before);
    let empty = Lwpr::new(LwprParams::default(), 0).unwrap();
    assert_eq!(empty.predict_checked(0.5).unwrap(), (0.0, f64::INFINITY));
}

/// The LWPR pass runs demonstration after demonstration, every DoF's model taking each sample in
/// turn, and counts the demonstrations learned (the progress of `DiscreteDMP.fit`). The models
/// share nothing, so each DoF's model is bit for bit the one a fit of that DoF alone learns:
/// the sample order is the same, only the interleaving of the DoFs differs.
#[test]
fn lwpr_fit_counts_demonstrations_and_each_dof_learns_as_if_alone() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let opts = FitOptions {
        regression: Regression::Lwpr(LwprParams::for_kernels(50)),
        tau_from_demo: true,
    };
    let mut columns: [Vec<Vec<f64>>; 2] = Default::default();
    let mut times = Vec::new();
    let mut demos = Vec::new();
    for (j, (dur, scale)) in [(2.0, 1.0), (2.4, 1.05), (1.8, 0.95)]
        .into_iter()
        .enumerate()
    {
        let (t, y) = demo_2d(401);
        let t: Vec<f64> = t.iter().map(|v| v * dur / 2.0).collect();
        let y: Vec<f64> = y.iter().map(|v| v * scale).collect();
        demos.push(Demo::new(&format!("demos[{j}]"), &t, &y, 2, None, None).unwrap());
        for (k, col) in columns.iter_mut().enumerate() {
            col.push(y.iter().skip(k).step_by(2).copied().collect());
        }
        times.push(t);
    }
    let mut dmp = DiscreteDmp::new(&params_2d(Formulation::Paper)).unwrap();
    let learned = AtomicUsize::new(0);
    dmp.fit_counted(&demos, &opts, &learned).unwrap();
    assert_eq!(learned.load(Ordering::Relaxed), 3);
    let ForcingModel::Lwpr(both) = dmp.shape().forcing_model() else {
        panic!("an LWPR forcing term")
    };
    for (k, col) in columns.iter().enumerate() {
        let alone: Vec<Demo> = times
            .iter()
            .zip(col)
            .map(|(t, y)| Demo::new("demo", t, y, 1, None, None).unwrap())
            .collect();
        let mut one = DiscreteDmp::new(&DiscreteParams {
            n_dims: 1,
            ..params_2d(Formulation::Paper)
        })
        .unwrap();
        one.fit(&alone, &opts).unwrap();
        let ForcingModel::Lwpr(m) = one.shape().forcing_model() else {
            panic!("an LWPR forcing term")
        };
        assert_eq!(both.models()[k], m.models()[0], "DoF {k}");
    }
}
