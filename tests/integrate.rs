//! Convergence order of the fixed-step schemes on a DMP, measured against a fine reference.
//! Halving dt must shrink the error by about 2 (semi-implicit Euler) and 16 (RK4).

use coopdmp::dmp::{DiscreteDmp, DiscreteParams};
use coopdmp::integrate::{Scheme, StepConfig};

fn dmp_with(scheme: Scheme, substeps: usize) -> DiscreteDmp {
    let mut params = DiscreteParams {
        n_dims: 1,
        n_basis: 10,
        ..DiscreteParams::default()
    };
    params.execution.step = StepConfig { scheme, substeps };
    let mut dmp = DiscreteDmp::new(&params).unwrap();
    let w: Vec<f64> = (0..10).map(|i| 20.0 * ((i as f64) * 0.7).sin()).collect();
    dmp.set_weights(&w).unwrap();
    dmp.reset(Some(&[0.0]), Some(&[1.0]), None).unwrap();
    dmp
}

/// Position at t = 0.5 s with step dt.
fn x_at_half(scheme: Scheme, dt: f64) -> f64 {
    let mut dmp = dmp_with(scheme, 1);
    let steps = (0.5 / dt).round() as usize;
    for _ in 0..steps {
        dmp.step(dt, None).unwrap();
    }
    dmp.position()[0]
}

#[test]
fn semi_implicit_euler_is_first_order_and_rk4_fourth_order() {
    let reference = x_at_half(Scheme::Rk4, 1e-5);
    let ratio = |scheme, dt: f64| {
        let e1 = (x_at_half(scheme, dt) - reference).abs();
        let e2 = (x_at_half(scheme, dt / 2.0) - reference).abs();
        e1 / e2
    };
    let euler = ratio(Scheme::SemiImplicitEuler, 4e-3);
    assert!((1.8..2.2).contains(&euler), "Euler ratio {euler}");
    let rk4 = ratio(Scheme::Rk4, 2e-2);
    assert!((13.0..19.0).contains(&rk4), "RK4 ratio {rk4}");
}

#[test]
fn rk4_at_one_millisecond_matches_a_ten_microsecond_reference_to_1e_6() {
    let mut coarse = dmp_with(Scheme::Rk4, 1);
    let mut fine = dmp_with(Scheme::Rk4, 100);
    for _ in 0..1000 {
        coarse.step(1e-3, None).unwrap();
        fine.step(1e-3, None).unwrap();
        assert!((coarse.position()[0] - fine.position()[0]).abs() < 1e-6);
    }
}

#[test]
fn substeps_equal_smaller_steps_bit_for_bit() {
    let mut a = dmp_with(Scheme::SemiImplicitEuler, 4);
    let mut b = dmp_with(Scheme::SemiImplicitEuler, 1);
    for _ in 0..100 {
        a.step(4e-3, None).unwrap();
        for _ in 0..4 {
            b.step(1e-3, None).unwrap();
        }
    }
    assert_eq!(a.position()[0].to_bits(), b.position()[0].to_bits());
}

#[test]
fn time_reads_exact_multiples_of_a_fixed_step() {
    // Regression: a running sum of dt read 2.4999999999998357 after 2500 steps of 1 ms.
    let mut dmp = dmp_with(Scheme::SemiImplicitEuler, 1);
    let roll = dmp.rollout(1e-3, 2500).unwrap();
    assert_eq!(roll.t[2500], 2500.0 * 1e-3);
    assert_eq!(dmp.time(), 2.5);
    // A change of step continues from the current time.
    dmp.step(0.01, None).unwrap();
    assert_eq!(dmp.time(), 2.5 + 0.01);
}
