//! Discrete and periodic DMPs against independent truth: the demonstration they were fitted to,
//! the goal they must reach, closed-form phases and the time-scaling property of eqs (1)-(4).

use coopdmp::dmp::{
    Demo, DiscreteDmp, DiscreteParams, Feedback, FitOptions, Formulation, PeriodicDmp,
    PeriodicFitOptions, PeriodicParams, PhaseMode, Regression,
};
use coopdmp::integrate::{Scheme, StepConfig};
use coopdmp::Error;
use std::f64::consts::PI;

/// A smooth 2-D point-to-point demonstration (minimum-jerk blend plus a bump), T = 2 s.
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

fn range(y: &[f64], n: usize, k: usize) -> f64 {
    let col: Vec<f64> = y.iter().skip(k).step_by(n).copied().collect();
    col.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - col.iter().cloned().fold(f64::INFINITY, f64::min)
}

fn fitted(formulation: Formulation, regression: Regression) -> (DiscreteDmp, Vec<f64>, Vec<f64>) {
    let (t, y) = demo_2d(1001);
    let params = DiscreteParams {
        n_dims: 2,
        n_basis: 50,
        formulation,
        ..DiscreteParams::default()
    };
    let mut dmp = DiscreteDmp::new(&params).unwrap();
    let demo = Demo::new("demo", &t, &y, 2, None, None).unwrap();
    dmp.fit(
        &[demo],
        &FitOptions {
            regression,
            tau_from_demo: true,
        },
    )
    .unwrap();
    (dmp, t, y)
}

fn rms_error(dmp: &mut DiscreteDmp, y: &[f64], dt: f64, steps: usize) -> Vec<f64> {
    let roll = dmp.rollout(dt, steps).unwrap();
    let n = 2;
    (0..n)
        .map(|k| {
            let se: f64 = (0..=steps)
                .map(|i| (roll.x[i * n + k] - y[i * n + k]).powi(2))
                .sum();
            (se / (steps + 1) as f64).sqrt() / range(y, n, k)
        })
        .collect()
}

#[test]
fn fit_reproduces_a_smooth_2d_demonstration_within_one_percent_of_its_range() {
    for formulation in [
        Formulation::Paper,
        Formulation::Ijspeert2013,
        Formulation::Pastor2009,
    ] {
        for regression in [Regression::default(), Regression::Lwr] {
            let (mut dmp, _t, y) = fitted(formulation, regression);
            let err = rms_error(&mut dmp, &y, 2e-3, 1000);
            for e in err {
                assert!(e < 0.01, "{formulation:?} {regression:?}: relative RMS {e}");
            }
        }
    }
}

#[test]
fn reaches_the_goal_from_any_start() {
    let (mut dmp, _t, _y) = fitted(Formulation::Paper, Regression::default());
    let goal = dmp.goal().to_vec();
    for start in [[-3.0, 2.0], [0.5, -0.2], [10.0, 10.0], [goal[0], goal[1]]] {
        dmp.reset(Some(&start), None, None).unwrap();
        dmp.rollout(1e-3, 8000).unwrap();
        for k in 0..2 {
            assert!(
                (dmp.position()[k] - goal[k]).abs() < 1e-3,
                "start {start:?}: x = {:?}",
                dmp.position()
            );
        }
    }
}

#[test]
fn a_goal_changed_mid_run_is_reached() {
    for formulation in [Formulation::Paper, Formulation::Pastor2009] {
        let (mut dmp, _t, _y) = fitted(formulation, Regression::default());
        dmp.reset(None, None, None).unwrap();
        dmp.rollout(1e-3, 700).unwrap();
        let new_goal = [1.0, 0.4];
        dmp.set_goal(&new_goal).unwrap();
        dmp.rollout(1e-3, 8000).unwrap();
        for k in 0..2 {
            assert!((dmp.position()[k] - new_goal[k]).abs() < 1e-3);
        }
    }
}

#[test]
fn doubling_tau_plays_the_same_path_in_twice_the_time() {
    let (mut dmp, _t, y) = fitted(Formulation::Paper, Regression::default());
    let rk4 = StepConfig {
        scheme: Scheme::Rk4,
        substeps: 1,
    };
    let mut exec = *dmp.execution();
    exec.step = rk4;
    dmp.set_execution(exec).unwrap();
    let tau = dmp.transformation().tau;
    dmp.reset(None, None, None).unwrap();
    let fast = dmp.rollout(1e-3, 3000).unwrap();
    dmp.set_tau(2.0 * tau).unwrap();
    dmp.reset(None, None, None).unwrap();
    let slow = dmp.rollout(1e-3, 6000).unwrap();
    let tol = 1e-3 * range(&y, 2, 0).min(range(&y, 2, 1));
    for i in 0..=3000 {
        for k in 0..2 {
            let d = (fast.x[i * 2 + k] - slow.x[2 * i * 2 + k]).abs();
            assert!(d < tol, "sample {i} dof {k}: {d}");
        }
    }
}

#[test]
fn paper_preset_reads_tau_as_a_rate_so_the_phase_decays_as_exp_minus_0_2_t() {
    let params = DiscreteParams::paper(1, 20);
    assert_eq!(params.transformation.tau, 0.05);
    let mut dmp = DiscreteDmp::new(&params).unwrap();
    let mut exec = *dmp.execution();
    exec.step.scheme = Scheme::Rk4;
    dmp.set_execution(exec).unwrap();
    dmp.reset(Some(&[0.0]), Some(&[1.0]), None).unwrap();
    let roll = dmp.rollout(1e-3, 10_000).unwrap();
    for i in (0..=10_000).step_by(500) {
        let expect = (-0.2 * roll.t[i]).exp();
        assert!((roll.phase[i] - expect).abs() < 1e-9);
    }
    // The slow pole of s^2 + 100 s + 20 = 0 is -0.2005 1/s: after 10 s without forcing the
    // remaining distance to the goal is close to exp(-2.005) (fast pole long gone).
    let remaining = 1.0 - roll.x[10_000];
    let slow_pole = (-100.0 + (100.0f64 * 100.0 - 80.0).sqrt()) / 2.0;
    let fast_pole = (-100.0 - (100.0f64 * 100.0 - 80.0).sqrt()) / 2.0;
    let c = fast_pole / (fast_pole - slow_pole);
    let expect = c * (slow_pole * 10.0).exp();
    assert!((remaining - expect).abs() < 1e-6, "{remaining} vs {expect}");
}

#[test]
fn ijspeert_formulation_refuses_a_demo_whose_goal_equals_its_start_and_pastor_learns_it() {
    let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
    let y: Vec<f64> = t.iter().map(|&ti| (PI * ti / 1.99).sin().powi(2)).collect();
    let demo = Demo::new("demo", &t, &y, 1, None, None).unwrap();
    let mut ij = DiscreteDmp::new(&DiscreteParams {
        n_basis: 20,
        formulation: Formulation::Ijspeert2013,
        ..DiscreteParams::default()
    })
    .unwrap();
    let err = ij
        .fit(
            std::slice::from_ref(&demo),
            &FitOptions {
                tau_from_demo: true,
                ..FitOptions::default()
            },
        )
        .unwrap_err();
    assert!(err.to_string().contains("ijspeert2013"), "{err}");
    let mut pastor = DiscreteDmp::new(&DiscreteParams {
        n_basis: 20,
        formulation: Formulation::Pastor2009,
        ..DiscreteParams::default()
    })
    .unwrap();
    pastor
        .fit(
            &[demo],
            &FitOptions {
                tau_from_demo: true,
                ..FitOptions::default()
            },
        )
        .unwrap();
    let roll = pastor.rollout(0.001, 1990).unwrap();
    let rms = ((0..200)
        .map(|i| (roll.x[10 * i] - y[i]).powi(2))
        .sum::<f64>()
        / 200.0)
        .sqrt();
    assert!(rms < 0.01, "{rms}");
}

#[test]
fn feedback_slows_the_phase_while_the_error_is_large_and_lets_it_resume() {
    let params = DiscreteParams {
        n_dims: 1,
        n_basis: 10,
        execution: coopdmp::dmp::Execution {
            feedback: Feedback {
                alpha_err: 5.0,
                gamma_err: 1e4,
            },
            ..Default::default()
        },
        ..DiscreteParams::default()
    };
    let mut dmp = DiscreteDmp::new(&params).unwrap();
    dmp.reset(Some(&[0.0]), Some(&[1.0]), None).unwrap();
    let mut open = dmp.clone();
    let dt = 1e-3;
    // Held 5 cm behind for 0.3 s: the phase barely moves.
    for _ in 0..300 {
        let held = [dmp.position()[0] - 0.05];
        dmp.step(dt, Some(&held)).unwrap();
        open.step(dt, None).unwrap();
    }
    let slowed = 1.0 - dmp.phase()[0];
    let free = 1.0 - open.phase()[0];
    assert!(slowed < 0.1 * free, "slowed {slowed}, free {free}");
    // Released (measurement equals the state): the phase rate is the free one again.
    let before = dmp.phase()[0];
    let m = [dmp.position()[0]];
    dmp.step(dt, Some(&m)).unwrap();
    let rate = (dmp.phase()[0] - before) / dt;
    let free_rate = -params.gamma * before / params.transformation.tau;
    assert!((rate - free_rate).abs() < 0.01 * free_rate.abs());
    for _ in 0..5000 {
        let m = [dmp.position()[0]];
        dmp.step(dt, Some(&m)).unwrap();
    }
    assert!((dmp.position()[0] - 1.0).abs() < 1e-3);
}

#[test]
fn shared_phase_mode_slows_all_dofs_by_the_error_norm() {
    let params = DiscreteParams {
        n_dims: 2,
        n_basis: 10,
        execution: coopdmp::dmp::Execution {
            feedback: Feedback {
                alpha_err: 0.0,
                gamma_err: 100.0,
            },
            phase_mode: PhaseMode::Shared,
            ..Default::default()
        },
        ..DiscreteParams::default()
    };
    let mut dmp = DiscreteDmp::new(&params).unwrap();
    dmp.reset(Some(&[0.0, 0.0]), Some(&[1.0, 1.0]), None)
        .unwrap();
    let m = [0.1, 0.0];
    dmp.step(1e-3, Some(&m)).unwrap();
    let ph = dmp.phase();
    assert_eq!(ph[0], ph[1]);
    // rate / (1 + 100 * 0.01) = half the free rate
    let expect = 1.0 - 1e-3 * params.gamma / params.transformation.tau / 2.0;
    assert!((ph[0] - expect).abs() < 1e-12);
}

fn periodic_demo(omega: f64, cycles: f64, samples_per_s: usize) -> (Vec<f64>, Vec<f64>) {
    let duration = cycles * 2.0 * PI / omega;
    let n = (duration * samples_per_s as f64) as usize;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / samples_per_s as f64).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&ti| 0.3 + 0.2 * (omega * ti).sin() + 0.05 * (2.0 * omega * ti + 0.5).cos())
        .collect();
    (t, y)
}

#[test]
fn periodic_fit_reproduces_the_demo_after_one_cycle_and_its_phase_advances_at_omega() {
    let omega = 2.0;
    let (t, y) = periodic_demo(omega, 3.0, 500);
    for est in [Some(omega), None] {
        let mut dmp = PeriodicDmp::new(&PeriodicParams {
            n_basis: 30,
            ..PeriodicParams::default()
        })
        .unwrap();
        let demo = Demo::new("demo", &t, &y, 1, None, None).unwrap();
        dmp.fit(
            &[demo],
            &PeriodicFitOptions {
                omega: est,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(
            (dmp.omega() - omega).abs() < 1e-3 * omega,
            "omega {}",
            dmp.omega()
        );
        let dt = 2e-3;
        let steps = (4.0 * 2.0 * PI / omega / dt) as usize;
        let roll = dmp.rollout(dt, steps).unwrap();
        let period = 2.0 * PI / omega;
        let amplitude = 0.25;
        let mut se = 0.0;
        let mut count = 0;
        for i in 0..=steps {
            let ti = roll.t[i];
            if ti < period {
                continue;
            }
            let truth = 0.3 + 0.2 * (omega * ti).sin() + 0.05 * (2.0 * omega * ti + 0.5).cos();
            se += (roll.x[i] - truth).powi(2);
            count += 1;
        }
        let rms = (se / count as f64).sqrt();
        assert!(rms < 0.02 * amplitude, "rms {rms}");
        let last = roll.phase[steps];
        assert!((last - dmp.omega() * roll.t[steps]).abs() < 1e-9);
    }
}

#[test]
fn periodic_paper_preset_has_omega_one() {
    let p = PeriodicParams::paper(2, 20);
    assert_eq!(p.omega, 1.0);
    let dmp = PeriodicDmp::new(&p).unwrap();
    assert!((dmp.period() - 2.0 * PI).abs() < 1e-15);
}

#[test]
fn bad_input_gives_errors_that_name_the_argument() {
    let check = |r: Result<DiscreteDmp, Error>, name: &str| {
        let msg = r.unwrap_err().to_string();
        assert!(msg.starts_with(name), "{msg}");
    };
    let base = DiscreteParams::default();
    let mut p = base;
    p.transformation.tau = 0.0;
    check(DiscreteDmp::new(&p), "tau");
    p = base;
    p.transformation.alpha = f64::NAN;
    check(DiscreteDmp::new(&p), "alpha");
    p = base;
    p.n_basis = 0;
    check(DiscreteDmp::new(&p), "n_basis");
    p = base;
    p.overlap = 1.5;
    check(DiscreteDmp::new(&p), "overlap");
    p = base;
    p.execution.step.substeps = 0;
    check(DiscreteDmp::new(&p), "substeps");
    let mut dmp = DiscreteDmp::new(&base).unwrap();
    assert!(dmp
        .step(0.0, None)
        .unwrap_err()
        .to_string()
        .starts_with("dt"));
    assert!(dmp.step(f64::INFINITY, None).is_err());
    assert!(dmp
        .step(1e-3, Some(&[1.0, 2.0]))
        .unwrap_err()
        .to_string()
        .starts_with("measured"));
    assert!(dmp
        .set_goal(&[f64::NAN])
        .unwrap_err()
        .to_string()
        .starts_with("goal[0]"));
    assert!(dmp.set_weights(&[0.0; 3]).is_err());
    let t = [0.0, 0.1, 0.1, 0.3];
    let y = [0.0; 4];
    let e = Demo::new("demo", &t, &y, 1, None, None).unwrap_err();
    assert!(e.to_string().contains("strictly increasing"), "{e}");
    let e = Demo::new("demo", &[0.0, 0.1, 0.2], &[0.0, 1.0], 1, None, None).unwrap_err();
    assert!(
        e.to_string().starts_with("demo.y: expected shape (3, 1)"),
        "{e}"
    );
    let e = Demo::new(
        "demo",
        &[0.0, 0.1, 0.2],
        &[0.0, f64::NAN, 1.0],
        1,
        None,
        None,
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("demo.y[1]"), "{e}");
    let few = Demo::new("demo", &[0.0, 0.1, 0.2], &[0.0, 0.5, 1.0], 1, None, None).unwrap();
    let e = dmp.fit(&[few], &FitOptions::default()).unwrap_err();
    assert!(e.to_string().contains("n_basis = 50"), "{e}");
    let mut per = PeriodicDmp::new(&PeriodicParams::default()).unwrap();
    let e = per.set_omega(-1.0).unwrap_err();
    assert!(e.to_string().starts_with("omega"));
}

#[test]
fn windowed_kernel_evaluation_equals_the_sum_over_all_kernels_bit_for_bit() {
    use coopdmp::dmp::basis::{GaussianBasis, CUTOFF_EXPONENT};
    for (w, s_min) in [(50usize, 0.01), (5, 0.01), (2, 0.5), (1, 0.3), (100, 1e-4)] {
        let basis = GaussianBasis::new(w, s_min, 0.5).unwrap();
        let weights: Vec<f64> = (0..w).map(|i| (i as f64 * 1.3).sin() * 10.0).collect();
        for j in 0..=2000 {
            let s = -0.1 + 1.3 * j as f64 / 2000.0;
            let (mut num, mut den) = (0.0, 0.0);
            for i in 0..w {
                let d = s - basis.centres()[i];
                let e = basis.widths()[i] * d * d;
                if e < CUTOFF_EXPONENT {
                    let psi = (-e).exp();
                    num += weights[i] * psi;
                    den += psi;
                }
            }
            if den > 0.0 {
                let full: f64 = num / den;
                assert_eq!(
                    basis.weighted_mean(s, &weights).to_bits(),
                    full.to_bits(),
                    "W={w} s={s}"
                );
            }
        }
    }
}

#[test]
fn one_kernel_evaluation_for_dofs_of_equal_phase_gives_each_dofs_own_sum_bit_for_bit() {
    use coopdmp::dmp::basis::{GaussianBasis, VonMisesBasis};
    let (w, rows) = (50usize, 3usize);
    let weights: Vec<f64> = (0..w * rows)
        .map(|i| (i as f64 * 0.71).sin() * 30.0)
        .collect();
    let gauss = GaussianBasis::new(w, 0.01, 0.5).unwrap();
    let von_mises = VonMisesBasis::new(w, 0.5).unwrap();
    let mut out = vec![0.0; rows];
    for j in 0..=3000 {
        // Past both ends too, where the Gaussian sum falls back to the nearest weight.
        let s = -0.2 + 1.5 * j as f64 / 3000.0;
        gauss.weighted_means(s, &weights, &mut out);
        for r in 0..rows {
            let alone = gauss.weighted_mean(s, &weights[r * w..(r + 1) * w]);
            assert_eq!(out[r].to_bits(), alone.to_bits(), "gauss s={s} row {r}");
        }
        let phi = 8.0 * s;
        von_mises.weighted_means(phi, &weights, &mut out);
        for r in 0..rows {
            let alone = von_mises.weighted_mean(phi, &weights[r * w..(r + 1) * w]);
            assert_eq!(
                out[r].to_bits(),
                alone.to_bits(),
                "von Mises phi={phi} row {r}"
            );
        }
    }
}

#[test]
fn forcing_of_all_dofs_at_once_equals_the_forcing_of_each_dof_bit_for_bit() {
    use coopdmp::dmp::Shape;
    let n = 6;
    let weights: Vec<f64> = (0..n * 50)
        .map(|i| (i as f64 * 0.37).cos() * 25.0)
        .collect();
    // Runs of equal phases, a lone phase, and phases equal but not adjacent.
    let phases = [
        [0.7, 0.7, 0.7, 0.7, 0.7, 0.7],
        [0.7, 0.7, 0.3, 0.3, 0.3, 0.7],
        [0.9, 0.5, 0.9, 0.5, 0.02, 0.02],
    ];
    let goal: Vec<f64> = (0..n).map(|k| 0.3 * k as f64 - 0.5).collect();
    let start: Vec<f64> = (0..n).map(|k| -0.2 * k as f64).collect();
    let mut out = vec![0.0; n];
    for formulation in [
        Formulation::Paper,
        Formulation::Ijspeert2013,
        Formulation::Pastor2009,
    ] {
        let mut dmp = DiscreteDmp::new(&DiscreteParams {
            n_dims: n,
            n_basis: 50,
            formulation,
            ..DiscreteParams::default()
        })
        .unwrap();
        dmp.set_weights(&weights).unwrap();
        dmp.reset(Some(&start), Some(&goal), None).unwrap();
        let (shape, tr) = (dmp.shape(), dmp.transformation());
        for ph in &phases {
            shape.forcing_all(ph, &goal, tr, &mut out);
            for k in 0..n {
                let alone = shape.forcing(k, ph[k], goal[k], tr);
                assert_eq!(
                    out[k].to_bits(),
                    alone.to_bits(),
                    "{formulation:?} {ph:?} {k}"
                );
            }
        }
    }
    let mut per = PeriodicDmp::new(&PeriodicParams {
        n_dims: n,
        n_basis: 50,
        ..PeriodicParams::default()
    })
    .unwrap();
    per.set_weights(&weights).unwrap();
    let (shape, tr) = (per.shape(), per.transformation());
    for ph in &phases {
        let ph: Vec<f64> = ph.iter().map(|p| 9.0 * p).collect();
        shape.forcing_all(&ph, &goal, tr, &mut out);
        for k in 0..n {
            let alone = shape.forcing(k, ph[k], goal[k], tr);
            assert_eq!(out[k].to_bits(), alone.to_bits(), "periodic {ph:?} {k}");
        }
    }
}
