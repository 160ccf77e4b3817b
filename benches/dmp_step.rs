//! One step of a fitted 6-DoF discrete DMP (50 kernels), semi-implicit Euler and RK4; one step of
//! a fitted quaternion DMP and of a pose DMP (50 kernels, exponential-map Euler).

use coopdmp::dmp::{Demo, DiscreteDmp, DiscreteParams, FitOptions};
use coopdmp::integrate::Scheme;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn fitted(scheme: Scheme) -> DiscreteDmp {
    let n = 6;
    let samples = 1000;
    let t: Vec<f64> = (0..samples)
        .map(|i| i as f64 / (samples - 1) as f64)
        .collect();
    let y: Vec<f64> = t
        .iter()
        .flat_map(|&ti| (0..n).map(move |k| (ti * (k + 1) as f64).sin()))
        .collect();
    let mut params = DiscreteParams {
        n_dims: n,
        n_basis: 50,
        ..DiscreteParams::default()
    };
    params.execution.step.scheme = scheme;
    let mut dmp = DiscreteDmp::new(&params).unwrap();
    let demo = Demo::new("demo", &t, &y, n, None, None).unwrap();
    dmp.fit(
        &[demo],
        &FitOptions {
            tau_from_demo: true,
            ..FitOptions::default()
        },
    )
    .unwrap();
    dmp
}

fn bench_step(c: &mut Criterion) {
    for (name, scheme) in [("euler", Scheme::SemiImplicitEuler), ("rk4", Scheme::Rk4)] {
        let mut dmp = fitted(scheme);
        c.bench_function(&format!("dmp_step_6dof_50k_{name}"), |b| {
            b.iter(|| {
                if dmp.time() > 0.9 {
                    dmp.reset(None, None, None).unwrap();
                }
                dmp.step(black_box(1e-3), None).unwrap();
                black_box(dmp.position()[0])
            })
        });
    }
}

fn bench_orientation_step(c: &mut Criterion) {
    use coopdmp::orientation::{
        exp, mul, OrientationDemo, PoseDmp, PoseParams, QuaternionDmp, QuaternionParams,
    };
    let samples = 1000;
    let t: Vec<f64> = (0..samples)
        .map(|i| i as f64 / (samples - 1) as f64)
        .collect();
    let q: Vec<f64> = t
        .iter()
        .flat_map(|&ti| {
            mul(
                &exp(&[0.4 * ti, 0.0, 0.3 * ti * ti]),
                &exp(&[0.0, 0.2 * ti, 0.0]),
            )
        })
        .collect();
    let y: Vec<f64> = t.iter().flat_map(|&ti| [ti, ti * ti, ti.sin()]).collect();
    let odemo = OrientationDemo::from_quaternions("demo", &t, &q).unwrap();
    let pdemo = Demo::new("demo", &t, &y, 3, None, None).unwrap();
    let opts = FitOptions {
        tau_from_demo: true,
        ..FitOptions::default()
    };
    let mut quat = QuaternionDmp::new(&QuaternionParams::default()).unwrap();
    quat.fit(std::slice::from_ref(&odemo), &opts).unwrap();
    c.bench_function("quaternion_dmp_step_50k", |b| {
        b.iter(|| {
            if quat.time() > 0.9 {
                quat.reset(None, None, None).unwrap();
            }
            quat.step(black_box(1e-3), None).unwrap();
            black_box(quat.orientation()[0])
        })
    });
    let mut pose = PoseDmp::new(&PoseParams::default()).unwrap();
    pose.fit(&[pdemo], &[odemo], &opts).unwrap();
    c.bench_function("pose_dmp_step_50k", |b| {
        b.iter(|| {
            if pose.time() > 0.9 {
                pose.reset(None, None, None, None).unwrap();
            }
            pose.step(black_box(1e-3), None, None).unwrap();
            black_box(pose.orientation()[0])
        })
    });
}

criterion_group!(benches, bench_step, bench_orientation_step);
criterion_main!(benches);
