//! Conversions from and to nalgebra types, their error paths, the quaternion double cover, the
//! uniform sampler's distribution, and the documented edge cases (θ = π, θ → 2π).

use std::f64::consts::PI;

use crate::common::*;
use manifolds::{ConversionError, LieGroup, SE3, SO3};
use nalgebra::{
    Isometry3, Matrix3, Matrix4, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3,
};
use proptest::prelude::*;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 300,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    /// Matrix → SO3 → matrix is exact to rounding, for all samplers (Shepperd's branches are
    /// all reached: near-π rotations have negative trace).
    #[test]
    fn so3_matrix_round_trip((k, s) in kind_seed()) {
        let x: SO3 = element(k, &mut rng(s));
        let m = x.to_matrix();
        let y = SO3::from_matrix(&m).unwrap();
        prop_assert!((y.to_matrix() - m).amax() < 1e-15 * 4.0);
    }

    /// Quaternion round trip, and the sign of the stored quaternion never matters.
    #[test]
    fn so3_quaternion_double_cover((k, s) in kind_seed()) {
        let x: SO3 = element(k, &mut rng(s));
        let q = x.to_quaternion();
        let neg = SO3::from_quaternion(UnitQuaternion::new_unchecked(-q.into_inner()));
        prop_assert!((neg.to_matrix() - x.to_matrix()).amax() < 1e-15 * 4.0);
        prop_assert!(neg.approx_eq(&x, 1e-12));
        // log picks the w ≥ 0 representative, so both signs give the same tangent below π.
        if x.angle() < PI - 1e-6 {
            prop_assert!((neg.log() - x.log()).amax() < 1e-15 * 8.0);
        }
        prop_assert!((SO3::from_quaternion(q).to_quaternion().coords - q.coords).amax() == 0.0);
    }

    /// The angle accessor agrees with the log, and the log's angle is in [0, π].
    #[test]
    fn so3_angle_matches_log((k, s) in kind_seed()) {
        let x: SO3 = element(k, &mut rng(s));
        let a = x.angle();
        prop_assert!((0.0..=PI).contains(&a));
        prop_assert!((x.log().norm() - a).abs() < 1e-14);
    }

    /// SE3 ↔ 4×4 ↔ Isometry3 are lossless, and all three act on points the same way.
    #[test]
    fn se3_representations_agree((k, s) in kind_seed()) {
        let mut r = rng(s);
        let x: SE3 = element(k, &mut r);
        let m = x.to_matrix4();
        let y = SE3::from_matrix4(&m).unwrap();
        prop_assert!((y.to_matrix4() - m).amax() < 1e-14 * (1.0 + m.amax()));
        let iso: Isometry3<f64> = x.into();
        let z: SE3 = iso.into();
        prop_assert!((z.to_matrix4() - m).amax() == 0.0);
        let p = Point3::new(normal(&mut r), normal(&mut r), normal(&mut r));
        let tol = 1e-14 * (1.0 + m.amax()) * (1.0 + p.coords.amax());
        prop_assert!((x * p - iso * p).norm() < tol);
        prop_assert!((x.act_point(&p).coords - (m * p.to_homogeneous()).xyz()).norm() < tol);
        prop_assert!((x.rotation * p - iso.rotation * p).norm() < tol);
    }

    /// Matrices carrying f32-level noise are accepted (and projected); grossly wrong ones are not.
    #[test]
    fn so3_from_matrix_tolerance((k, s) in kind_seed()) {
        let mut r = rng(s);
        let x: SO3 = element(k, &mut r);
        let noise = Matrix3::from_fn(|_, _| 1e-7 * normal(&mut r));
        let y = SO3::from_matrix(&(x.to_matrix() + noise)).unwrap();
        let rm = y.to_matrix();
        prop_assert!((rm.transpose() * rm - Matrix3::identity()).amax() < 1e-14);
        prop_assert!(y.approx_eq(&x, 1e-5));
        let scaled = x.to_matrix() * 1.01;
        let is_not_orthonormal = matches!(
            SO3::from_matrix(&scaled),
            Err(ConversionError::NotOrthonormal { .. })
        );
        prop_assert!(is_not_orthonormal);
    }
}

#[test]
fn so3_from_matrix_rejects_reflections_and_nan() {
    let reflection = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    match SO3::from_matrix(&reflection) {
        Err(ConversionError::Reflection { determinant }) => assert_eq!(determinant, -1.0),
        other => panic!("expected Reflection, got {other:?}"),
    }
    let mut m = Matrix3::identity();
    m[(1, 2)] = f64::NAN;
    assert_eq!(
        SO3::from_matrix(&m).unwrap_err(),
        ConversionError::NotFinite
    );
    m[(1, 2)] = f64::INFINITY;
    assert_eq!(
        SO3::from_matrix(&m).unwrap_err(),
        ConversionError::NotFinite
    );
    assert!(matches!(
        SO3::from_matrix(&Matrix3::zeros()),
        Err(ConversionError::NotOrthonormal { .. })
    ));
    // A shear is not a rotation even though its determinant is 1.
    let shear = Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(matches!(
        SO3::from_matrix(&shear),
        Err(ConversionError::NotOrthonormal { .. })
    ));
    // Explicit tolerance: the shear passes a (silly) loose one, and is then projected.
    let projected = SO3::from_matrix_with_tolerance(&shear, 0.2).unwrap();
    let rm = projected.to_matrix();
    assert!((rm.transpose() * rm - Matrix3::identity()).amax() < 1e-15);
    // Errors explain themselves.
    let msg = SO3::from_matrix(&reflection).unwrap_err().to_string();
    assert!(msg.contains("reflection"), "{msg}");
}

#[test]
fn se3_from_matrix4_rejects_bad_input() {
    let good = SE3::new(
        SO3::exp(&Vector3::new(0.3, -0.2, 1.0)),
        Vector3::new(1.0, 2.0, 3.0),
    )
    .to_matrix4();
    assert!(SE3::from_matrix4(&good).is_ok());

    let mut bad_row = good;
    bad_row[(3, 2)] = 0.1;
    match SE3::from_matrix4(&bad_row) {
        Err(ConversionError::NotHomogeneous { last_row, .. }) => {
            assert_eq!(last_row, [0.0, 0.0, 0.1, 1.0])
        }
        other => panic!("expected NotHomogeneous, got {other:?}"),
    }
    let mut bad_scale = good;
    bad_scale[(3, 3)] = 2.0;
    assert!(matches!(
        SE3::from_matrix4(&bad_scale),
        Err(ConversionError::NotHomogeneous { .. })
    ));

    // Non-rigid: a scaled rotation block.
    let mut scaled = good;
    for i in 0..3 {
        for j in 0..3 {
            scaled[(i, j)] *= 1.5;
        }
    }
    assert!(matches!(
        SE3::from_matrix4(&scaled),
        Err(ConversionError::NotOrthonormal { .. })
    ));
    // Reflection block.
    let mut mirror = Matrix4::identity();
    mirror[(0, 0)] = -1.0;
    assert!(matches!(
        SE3::from_matrix4(&mirror),
        Err(ConversionError::Reflection { .. })
    ));
    let mut nan = good;
    nan[(0, 3)] = f64::NAN;
    assert_eq!(
        SE3::from_matrix4(&nan).unwrap_err(),
        ConversionError::NotFinite
    );
    assert!(
        SE3::from_matrix4(&bad_row)
            .unwrap_err()
            .to_string()
            .contains("last row")
    );
}

#[test]
fn isometry_from_nalgebra_parts() {
    let rot = UnitQuaternion::from_euler_angles(0.1, -0.7, 2.0);
    let iso = Isometry3::from_parts(Translation3::new(0.5, -1.0, 2.0), rot);
    let x = SE3::from_isometry(&iso);
    let p = Point3::new(0.3, 0.2, -0.1);
    assert!((x * p - iso * p).norm() < 1e-15);
    assert!((x.to_matrix4() - iso.to_homogeneous()).amax() < 1e-15);
    assert!((SO3::from(rot).to_matrix() - rot.to_rotation_matrix().into_inner()).amax() < 1e-15);
}

#[test]
fn exp_and_log_at_exactly_pi_and_zero() {
    let axis = Unit::new_normalize(Vector3::new(0.2, 0.9, -0.4));
    let x = SO3::from_axis_angle(&axis, PI);
    let v = x.log();
    assert!(v.iter().all(|t| t.is_finite()));
    assert!((v.norm() - PI).abs() < 1e-14);
    // Either sign of the axis is a valid logarithm at π; exp must map back.
    assert!((SO3::exp(&v).to_matrix() - x.to_matrix()).amax() < 1e-15 * 4.0);
    assert!(v.normalize().dot(&axis).abs() > 1.0 - 1e-15);

    // w < 0 just past π: the log wraps to the short way round (angle 2π − θ, opposite axis).
    let q = SO3::from_quaternion(UnitQuaternion::new_unchecked(Quaternion::new(
        -1e-3,
        axis.x * (1.0f64 - 1e-6).sqrt(),
        axis.y * (1.0f64 - 1e-6).sqrt(),
        axis.z * (1.0f64 - 1e-6).sqrt(),
    )));
    let w = q.log();
    assert!(w.norm() <= PI);
    assert!(w.dot(&axis) < 0.0);
    assert!((SO3::exp(&w).to_matrix() - q.to_matrix()).amax() < 1e-14);

    let se3 = SE3::new(x, Vector3::new(1.0, -2.0, 0.5));
    let xi = se3.log();
    assert!(xi.iter().all(|t| t.is_finite()));
    assert!((SE3::exp(&xi).to_matrix4() - se3.to_matrix4()).amax() < 1e-14);

    assert_eq!(SO3::identity().log(), Vector3::zeros());
    assert!(SO3::exp(&Vector3::zeros()).to_quaternion().w == 1.0);
    assert!(SO3::exp(&Vector3::new(1e-300, 0.0, 0.0)).log().x == 1e-300);
}

#[test]
fn inverse_jacobian_near_two_pi_blows_up_as_documented() {
    let axis = Vector3::new(0.0, 0.6, 0.8);
    let at = |theta: f64| SO3::left_jacobian_inverse(&(axis * theta)).amax();
    // Well conditioned on the principal domain…
    assert!(at(PI) < 3.0);
    // …growing like 1/(2π − θ) …
    let g1 = at(2.0 * PI - 1e-2);
    let g2 = at(2.0 * PI - 1e-3);
    assert!(g1.is_finite() && g2.is_finite());
    assert!(g2 / g1 > 8.0 && g2 / g1 < 12.0, "{g1} {g2}");
    // …and huge or infinite at exactly 2π, where the Jacobian itself is singular.
    let j = SO3::left_jacobian(&(axis * (2.0 * PI)));
    assert!(j.determinant().abs() < 1e-12);
    let g = at(2.0 * PI);
    assert!(g.is_nan() || g >= 1e12, "{g}");
    // The forward Jacobians stay finite everywhere.
    assert!(
        SO3::right_jacobian(&(axis * (2.0 * PI)))
            .iter()
            .all(|t| t.is_finite())
    );
}

/// Haar measure checks with a fixed seed: E[R] = 0, and the angle has density (1 − cos θ)/π,
/// i.e. P(θ ≤ a) = (a − sin a)/π.
#[test]
fn random_uniform_is_haar() {
    let mut r = rng(7);
    let n = 40_000;
    let mut mean = Matrix3::zeros();
    let mut below = [0usize; 3];
    let cuts = [PI / 4.0, PI / 2.0, 3.0 * PI / 4.0];
    for _ in 0..n {
        let x = SO3::random_uniform(&mut r);
        mean += x.to_matrix();
        let a = x.angle();
        for (c, b) in cuts.iter().zip(below.iter_mut()) {
            if a <= *c {
                *b += 1;
            }
        }
    }
    mean /= n as f64;
    // Each entry has variance 1/3; 5σ over 40 000 samples is 0.0144.
    assert!(mean.amax() < 0.0144, "mean rotation {mean}");
    for (c, b) in cuts.iter().zip(below) {
        let p = (c - c.sin()) / PI;
        let f = b as f64 / n as f64;
        let sigma = (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (f - p).abs() < 5.0 * sigma,
            "P(θ ≤ {c}) = {f}, expected {p}"
        );
    }
    // SE3's sampler puts translations in the unit cube.
    for _ in 0..100 {
        let x = SE3::sample_uniform(&mut r);
        assert!(x.translation.amax() <= 1.0);
    }
}
