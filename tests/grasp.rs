//! The grasp split against statics derived by hand: the internal part of grip wrenches balances
//! itself (zero net force and moment), is a projection, does not depend on where the object sits,
//! and for two rigid grips matches the six closed-form modes derived in `rust/src/grasp/mod.rs`;
//! point-grip internal forces are edge tensions, recovered exactly where unique and with the
//! least norm where not.

use coopdmp::grasp::{PointGrasp, RigidGrasp, MAX_GRIPS};
use coopdmp::Error;
use nalgebra::{Rotation3, Vector3};

fn pseudo_random(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed ^ 0x2545_F491_4F6C_DD1D;
    (0..len)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        })
        .collect()
}

fn points(flat: &[f64]) -> Vec<Vector3<f64>> {
    flat.chunks(3).map(Vector3::from_column_slice).collect()
}

fn v(w: &[f64], k: usize) -> Vector3<f64> {
    Vector3::from_column_slice(&w[3 * k..3 * k + 3])
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, a| m.max(a.abs()))
}

#[test]
fn rigid_internal_wrenches_balance_and_form_a_projection() {
    for seed in 0..20 {
        let n = 2 + (seed as usize % 5);
        let p = points(&pseudo_random(3 * n, seed));
        let grasp = RigidGrasp::new(&p, None).unwrap();
        assert_eq!(grasp.internal_dim(), 6 * n - 6);
        let w = pseudo_random(6 * n, 100 + seed);
        let split = grasp.split(&w).unwrap();
        let net = grasp.net_wrench(&split.internal).unwrap();
        assert!(max_abs(&net) < 1e-12, "net internal wrench {net:?}");
        // The motion part carries the whole net wrench.
        let (a, b) = (
            grasp.net_wrench(&w).unwrap(),
            grasp.net_wrench(&split.motion).unwrap(),
        );
        for k in 0..6 {
            assert!((a[k] - b[k]).abs() < 1e-12);
        }
        // Projecting twice changes nothing.
        let again = grasp.split(&split.internal).unwrap();
        for (x, y) in again.internal.iter().zip(&split.internal) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}

#[test]
fn two_rigid_grips_split_into_the_six_closed_form_modes() {
    for seed in 0..30 {
        let p = points(&pseudo_random(6, seed));
        let length = if seed % 2 == 0 {
            None
        } else {
            Some(0.1 + seed as f64 * 0.05)
        };
        let grasp = RigidGrasp::new(&p, length).unwrap();
        let l = grasp.length_scale();
        let w = pseudo_random(12, 50 + seed);
        let (f0, m0, f1, m1) = (v(&w, 0), v(&w, 1), v(&w, 2), v(&w, 3));
        let d = p[1] - p[0];
        let u = d.normalize();
        let perp = |x: Vector3<f64>| x - u * x.dot(&u);
        let modes = grasp.pair_internal(&w).unwrap();
        assert!((modes.axial_force - (f0 - f1).dot(&u) / 2.0).abs() < 1e-12);
        assert!((modes.twist - (m0 - m1).dot(&u) / 2.0).abs() < 1e-12);
        assert!((modes.bending - perp((m0 - m1) / 2.0)).norm() < 1e-12);
        let k = d.norm_squared() / (2.0 * l * l);
        let shear = (perp(f0 - f1) + (m0 + m1).cross(&d) / (2.0 * l * l)) / (2.0 + k);
        assert!(
            (modes.shear - shear).norm() < 1e-12,
            "{:?} vs {shear:?}",
            modes.shear
        );
    }
}

#[test]
fn an_opposed_twist_is_all_internal_and_an_even_weight_share_is_all_motion() {
    let p = [Vector3::new(-0.5, 0.0, 1.0), Vector3::new(0.5, 0.0, 1.0)];
    let grasp = RigidGrasp::new(&p, None).unwrap();
    assert_eq!(grasp.length_scale(), 0.5);
    // Desired orientations turned against each other about the beam axis: the object twists
    // grip 0 by +0.3 N m and grip 1 by -0.3 N m.
    let twist = [0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, -0.3, 0.0, 0.0];
    let split = grasp.split(&twist).unwrap();
    assert!(max_abs(&split.motion) < 1e-15);
    let modes = grasp.pair_internal(&twist).unwrap();
    assert!((modes.twist - 0.3).abs() < 1e-15);
    assert!(modes.axial_force.abs() < 1e-15 && modes.shear.norm() < 1e-15);
    // A 2 kg beam held still with its centre between the grips: each grip carries m g / 2 and
    // nothing is internal.
    let half = 2.0 * 9.81 / 2.0;
    let weight = [
        0.0, 0.0, -half, 0.0, 0.0, 0.0, 0.0, 0.0, -half, 0.0, 0.0, 0.0,
    ];
    let split = grasp.split(&weight).unwrap();
    assert!(max_abs(&split.internal) < 1e-14);
    assert_eq!(grasp.net_wrench(&weight).unwrap()[2], -2.0 * half);
}

#[test]
fn the_internal_part_moves_and_turns_with_the_object() {
    let p = points(&pseudo_random(9, 7));
    let w = pseudo_random(18, 8);
    let base = RigidGrasp::new(&p, None).unwrap().split(&w).unwrap();
    let rot = Rotation3::from_euler_angles(0.3, -1.1, 2.0);
    let shift = Vector3::new(5.0, -3.0, 0.5);
    let moved: Vec<_> = p.iter().map(|x| rot * x + shift).collect();
    let turned: Vec<f64> = (0..6)
        .flat_map(|k| (rot * v(&w, k)).as_slice().to_vec())
        .collect();
    let split = RigidGrasp::new(&moved, None)
        .unwrap()
        .split(&turned)
        .unwrap();
    for k in 0..6 {
        assert!((v(&split.internal, k) - rot * v(&base.internal, k)).norm() < 1e-12);
    }
}

#[test]
fn two_point_grips_give_the_scenes_axial_force() {
    for seed in 0..20 {
        let p = points(&pseudo_random(6, seed));
        let grasp = PointGrasp::new(&p, None).unwrap();
        assert_eq!(grasp.internal_dim(), 1);
        assert!(grasp.tensions_unique() && grasp.tensions_span());
        let f = pseudo_random(6, 30 + seed);
        let u = (p[1] - p[0]).normalize();
        let split = grasp.split(&f).unwrap();
        let axial = (v(&f, 0) - v(&f, 1)).dot(&u) / 2.0;
        assert!((split.tensions[0] - axial).abs() < 1e-12);
        assert!((v(&split.internal, 0) - u * axial).norm() < 1e-12);
        assert!(max_abs(&split.residual) < 1e-12);
    }
}

/// Grip forces of the tensions `t` on the edges.
fn tension_forces(p: &[Vector3<f64>], edges: &[(usize, usize)], t: &[f64]) -> Vec<f64> {
    let mut f = vec![0.0; 3 * p.len()];
    for (&(i, j), &tk) in edges.iter().zip(t) {
        let u = (p[j] - p[i]).normalize();
        for a in 0..3 {
            f[3 * i + a] += tk * u[a];
            f[3 * j + a] -= tk * u[a];
        }
    }
    f
}

#[test]
fn tensions_of_a_triangle_and_a_tetrahedron_are_recovered_exactly() {
    let h = 0.5 * 3f64.sqrt() / 2.0;
    let triangle = [
        Vector3::new(0.0, 0.0, 0.8),
        Vector3::new(0.5, 0.0, 0.8),
        Vector3::new(0.25, h, 0.8),
    ];
    let tetra = points(&pseudo_random(12, 3));
    for p in [&triangle[..], &tetra[..]] {
        let grasp = PointGrasp::new(p, None).unwrap();
        assert_eq!(grasp.internal_dim(), 3 * p.len() - 6);
        assert!(grasp.tensions_unique() && grasp.tensions_span());
        let t = pseudo_random(grasp.edges().len(), 11);
        // Tensions plus a net load that moves the object (the weight at every grip).
        let mut f = tension_forces(p, grasp.edges(), &t);
        for k in 0..p.len() {
            f[3 * k + 2] -= 2.0 * 9.81 / p.len() as f64;
        }
        let split = grasp.split(&f).unwrap();
        for (a, b) in split.tensions.iter().zip(&t) {
            assert!((a - b).abs() < 1e-11, "{a} vs {b}");
        }
        for k in 0..p.len() {
            let m = v(&split.motion, k);
            assert!((m - Vector3::new(0.0, 0.0, -2.0 * 9.81 / p.len() as f64)).norm() < 1e-11);
        }
    }
}

#[test]
fn redundant_tensions_are_the_least_norm_ones_that_recombine() {
    let p = points(&pseudo_random(15, 21));
    let grasp = PointGrasp::new(&p, None).unwrap();
    assert_eq!(grasp.edges().len(), 10);
    assert_eq!(grasp.internal_dim(), 9);
    assert!(!grasp.tensions_unique() && grasp.tensions_span());
    for seed in 0..10 {
        let t = pseudo_random(10, 40 + seed);
        let f = tension_forces(&p, grasp.edges(), &t);
        let split = grasp.split(&f).unwrap();
        let back = tension_forces(&p, grasp.edges(), &split.tensions);
        for (a, b) in back.iter().zip(&f) {
            assert!((a - b).abs() < 1e-11);
        }
        let norm = |x: &[f64]| x.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(norm(&split.tensions) <= norm(&t) + 1e-12);
        // Least norm: the found tensions are orthogonal to the self-stress-free direction, so
        // any other solution t differs from them by a vector orthogonal to them.
        let diff: Vec<f64> = t.iter().zip(&split.tensions).map(|(a, b)| a - b).collect();
        let dot: f64 = diff.iter().zip(&split.tensions).map(|(a, b)| a * b).sum();
        assert!(dot.abs() < 1e-10, "dot {dot}");
    }
}

#[test]
fn a_square_plates_cross_plane_internal_load_is_residual_not_tension() {
    let p = [
        Vector3::new(1.0, 1.0, 0.0),
        Vector3::new(-1.0, 1.0, 0.0),
        Vector3::new(-1.0, -1.0, 0.0),
        Vector3::new(1.0, -1.0, 0.0),
    ];
    let grasp = PointGrasp::new(&p, None).unwrap();
    assert_eq!(grasp.internal_dim(), 6);
    assert!(!grasp.tensions_span() && !grasp.tensions_unique());
    // Corners pushed up and down in turn: no net force or moment, and no edge in the plate's
    // plane can carry it.
    let f = [0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0];
    let split = grasp.split(&f).unwrap();
    assert!(max_abs(&split.motion) < 1e-12);
    assert!(max_abs(&split.tensions) < 1e-12);
    for (r, x) in split.residual.iter().zip(&f) {
        assert!((r - x).abs() < 1e-12);
    }
    // A plate held still, symmetric: m g / N in each grip and no tension.
    let w = [0.0, 0.0, -4.905];
    let f: Vec<f64> = (0..4).flat_map(|_| w).collect();
    let split = grasp.split(&f).unwrap();
    assert!(max_abs(&split.internal) < 1e-12);
}

#[test]
fn bad_layouts_and_wrenches_are_refused_by_name() {
    let msg = |e: Error| e.to_string();
    let one = [Vector3::new(0.0, 0.0, 0.0)];
    assert!(msg(RigidGrasp::new(&one, None).unwrap_err()).contains("points"));
    let too_many = vec![Vector3::new(0.0, 0.0, 0.0); MAX_GRIPS + 1];
    assert!(msg(PointGrasp::new(&too_many, None).unwrap_err()).contains("points"));
    let same = [Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.1, 0.2, 0.3)];
    assert!(msg(RigidGrasp::new(&same, None).unwrap_err()).contains("points[0], points[1]"));
    let nan = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(f64::NAN, 0.0, 0.0),
    ];
    assert!(msg(PointGrasp::new(&nan, None).unwrap_err()).contains("points[1]"));
    let p = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    assert!(msg(RigidGrasp::new(&p, Some(0.0)).unwrap_err()).contains("length_scale"));
    for edges in [&[][..], &[(0, 0)][..], &[(0, 2)][..], &[(0, 1), (1, 0)][..]] {
        assert!(msg(PointGrasp::new(&p, Some(edges)).unwrap_err()).contains("edges"));
    }
    let rigid = RigidGrasp::new(&p, None).unwrap();
    assert!(msg(rigid.split(&[0.0; 6]).unwrap_err()).contains("wrenches"));
    let mut w = [0.0; 12];
    w[4] = f64::INFINITY;
    assert!(msg(rigid.split(&w).unwrap_err()).contains("wrenches[4]"));
    let three = [p[0], p[1], Vector3::new(0.0, 1.0, 0.0)];
    let e = RigidGrasp::new(&three, None)
        .unwrap()
        .pair_internal(&[0.0; 18]);
    assert!(msg(e.unwrap_err()).contains("two grips"));
    let point = PointGrasp::new(&p, None).unwrap();
    let mut wrong = PointGrasp::new(&three, None).unwrap().zero_split();
    assert!(msg(point.split_into(&[0.0; 6], &mut wrong).unwrap_err()).contains("out"));
}
