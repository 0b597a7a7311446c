//! Group axioms, exp/log, adjoint and Jacobian identities, run identically over every group
//! (jaxlie style): each check is a generic function, and `group_tests!` instantiates all of them
//! for one group under proptest.

use std::f64::consts::PI;

use crate::common::*;
use manifolds::{LieGroup, SE3, SO3};
use nalgebra::{DMatrix, Matrix3};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

type R = Result<(), TestCaseError>;

/// Scale factor for tolerances: errors grow with the size of translations and tangents.
fn mag<G: Case>(x: &G) -> f64 {
    1.0 + max_abs(&x.mat())
}

fn check_valid_rotation(r: &Matrix3<f64>, what: &str) -> R {
    let ortho = (r.transpose() * r - Matrix3::identity()).amax();
    let det = r.determinant();
    prop_assert!(ortho < 1e-13, "{what}: ‖RᵀR − I‖ = {ortho:e}");
    prop_assert!((det - 1.0).abs() < 1e-13, "{what}: det = {det}");
    Ok(())
}

pub fn closure<G: Case>(x: G, y: G, v: G::Tangent) -> R {
    check_valid_rotation(&x.compose(&y).rot(), "compose")?;
    check_valid_rotation(&x.inverse().rot(), "inverse")?;
    check_valid_rotation(&G::exp(&v).rot(), "exp")?;
    check_valid_rotation(&x.rplus(&v).rot(), "rplus")?;
    // The matrix representation must compose like the group.
    let m = x.mat() * y.mat();
    let tol = 1e-12 * mag(&x) * mag(&y);
    prop_assert!(max_abs(&(x.compose(&y).mat() - m)) < tol);
    Ok(())
}

pub fn identity<G: Case>(x: G) -> R {
    let e = G::identity();
    let n = e.mat().nrows();
    prop_assert!(max_abs(&(e.mat() - DMatrix::identity(n, n))) == 0.0);
    prop_assert!(dist(&x.compose(&e), &x) < 1e-14 * mag(&x));
    prop_assert!(dist(&e.compose(&x), &x) < 1e-14 * mag(&x));
    prop_assert!(dist(&G::exp(&G::Tangent::default()), &e) == 0.0);
    prop_assert!(G::tangent_norm(&e.log()) == 0.0);
    Ok(())
}

pub fn inverse<G: Case>(x: G) -> R {
    let e = G::identity();
    let tol = 1e-13 * mag(&x) * mag(&x);
    prop_assert!(dist(&x.compose(&x.inverse()), &e) < tol);
    prop_assert!(dist(&x.inverse().compose(&x), &e) < tol);
    prop_assert!(dist(&x.inverse().inverse(), &x) < tol);
    // Against the matrix inverse: an independent computation.
    let inv = x.mat().try_inverse().unwrap();
    prop_assert!(max_abs(&(x.inverse().mat() - inv)) < tol);
    Ok(())
}

pub fn associativity<G: Case>(x: G, y: G, z: G) -> R {
    let a = x.compose(&y).compose(&z);
    let b = x.compose(&y.compose(&z));
    prop_assert!(dist(&a, &b) < 1e-13 * mag(&x) * mag(&y) * mag(&z));
    Ok(())
}

pub fn exp_log<G: Case>(x: G) -> R {
    let v = x.log();
    prop_assert!(
        angle::<G>(&v) <= PI + 1e-15,
        "principal log angle {}",
        angle::<G>(&v)
    );
    let y = G::exp(&v);
    prop_assert!(
        dist(&x, &y) < 1e-13 * mag(&x),
        "exp(log x) off by {:e}",
        dist(&x, &y)
    );
    Ok(())
}

pub fn log_exp<G: Case>(v: G::Tangent) -> R {
    let x = G::exp(&v);
    let w = x.log();
    let theta = angle::<G>(&v);
    let scale = 1.0 + G::tangent_norm(&v);
    if theta < PI - 1e-6 {
        let d = tdist::<G>(&v, &w);
        prop_assert!(
            d < 1e-13 * scale * scale,
            "log(exp v) != v: {d:e}, θ = {theta}"
        );
    } else {
        // At and beyond π the principal log is a different tangent; compare elements.
        prop_assert!(dist(&G::exp(&w), &x) < 1e-13 * mag(&x));
    }
    Ok(())
}

/// `Exp` against a generic matrix exponential of `hat(v)`.
pub fn exp_matches_matrix_exponential<G: Case>(v: G::Tangent) -> R {
    let oracle = expm(&G::hat(&v));
    let d = max_abs(&(G::exp(&v).mat() - &oracle));
    prop_assert!(d < 1e-12 * (1.0 + max_abs(&oracle)), "exp vs expm: {d:e}");
    Ok(())
}

pub fn adjoint<G: Case>(x: G, v: G::Tangent) -> R {
    let lhs = x.compose(&G::exp(&v));
    let rhs = G::exp(&(x.adjoint() * v)).compose(&x);
    let tol = 1e-12 * mag(&x) * mag(&lhs);
    prop_assert!(
        dist(&lhs, &rhs) < tol,
        "X·exp(v) vs exp(Ad v)·X: {:e}",
        dist(&lhs, &rhs)
    );
    // Infinitesimal form, independent of exp: hat(Ad v) = X hat(v) X⁻¹.
    let conj = x.mat() * G::hat(&v) * x.inverse().mat();
    let d = max_abs(&(G::hat(&(x.adjoint() * v)) - conj));
    prop_assert!(d < 1e-12 * mag(&x) * mag(&x) * (1.0 + G::tangent_norm(&v)));
    // Ad is a homomorphism.
    let y = G::exp(&v);
    let ad_xy = (x.compose(&y)).adjoint() * basis::<G>(0);
    let ad_x_ad_y = x.adjoint() * (y.adjoint() * basis::<G>(0));
    prop_assert!(tdist::<G>(&ad_xy, &ad_x_ad_y) < tol);
    Ok(())
}

const FD_STEP: f64 = 1e-5;

/// Central differences of `δ ↦ Log(Exp(v)⁻¹ · Exp(v + δ))`, one column per basis direction.
pub fn right_jacobian_fd<G: Case>(v: G::Tangent) -> R {
    let jr = G::right_jacobian(&v);
    let x_inv = G::exp(&v).inverse();
    let scale = 1.0 + G::tangent_norm(&v);
    for i in 0..G::DOF {
        let e = basis::<G>(i) * FD_STEP;
        let plus = x_inv.compose(&G::exp(&(v + e))).log();
        let minus = x_inv.compose(&G::exp(&(v - e))).log();
        let fd = (plus - minus) * (0.5 / FD_STEP);
        let d = tdist::<G>(&fd, &column::<G>(&jr, i));
        prop_assert!(
            d < 1e-8 * scale * scale,
            "Jr column {i}: {d:e} (|v| = {scale})"
        );
    }
    Ok(())
}

/// Central differences of `δ ↦ Log(Exp(v + δ) · Exp(v)⁻¹)`.
pub fn left_jacobian_fd<G: Case>(v: G::Tangent) -> R {
    let jl = G::left_jacobian(&v);
    let x_inv = G::exp(&v).inverse();
    let scale = 1.0 + G::tangent_norm(&v);
    for i in 0..G::DOF {
        let e = basis::<G>(i) * FD_STEP;
        let plus = G::exp(&(v + e)).compose(&x_inv).log();
        let minus = G::exp(&(v - e)).compose(&x_inv).log();
        let fd = (plus - minus) * (0.5 / FD_STEP);
        let d = tdist::<G>(&fd, &column::<G>(&jl, i));
        prop_assert!(
            d < 1e-8 * scale * scale,
            "Jl column {i}: {d:e} (|v| = {scale})"
        );
    }
    Ok(())
}

/// `Jr(v) = Jl(−v)` and `Jl(v) = Ad_{Exp v} Jr(v)`.
pub fn jacobian_relations<G: Case>(v: G::Tangent) -> R {
    let jr = G::right_jacobian(&v);
    let jl_neg = G::left_jacobian(&-v);
    let ad = G::exp(&v).adjoint();
    let jl = G::left_jacobian(&v);
    let scale = 1.0 + G::tangent_norm(&v);
    for i in 0..G::DOF {
        let a = column::<G>(&jr, i);
        prop_assert!(tdist::<G>(&a, &column::<G>(&jl_neg, i)) < 1e-14 * scale * scale);
        let b = ad * a;
        prop_assert!(tdist::<G>(&b, &column::<G>(&jl, i)) < 1e-12 * scale * scale * scale);
    }
    Ok(())
}

/// The inverse Jacobians are matrix inverses (both sides), away from the 2π singularity.
pub fn jacobian_inverses<G: Case>(v: G::Tangent) -> R {
    if angle::<G>(&v) > 1.5 * PI {
        return Ok(());
    }
    let scale = 1.0 + G::tangent_norm(&v);
    let tol = 1e-12 * scale.powi(4);
    let pairs = [
        (
            G::right_jacobian(&v),
            G::right_jacobian_inverse(&v),
            "right",
        ),
        (G::left_jacobian(&v), G::left_jacobian_inverse(&v), "left"),
    ];
    for (j, ji, side) in pairs {
        for i in 0..G::DOF {
            let e = basis::<G>(i);
            let d1 = tdist::<G>(&(j * (ji * e)), &e);
            let d2 = tdist::<G>(&(ji * (j * e)), &e);
            prop_assert!(
                d1 < tol && d2 < tol,
                "{side} J·J⁻¹ column {i}: {d1:e}, {d2:e}"
            );
        }
    }
    Ok(())
}

pub fn action<G: Case>(x: G, y: G, p: G::Target) -> R {
    let tol = 1e-12 * mag(&x) * mag(&y) * (1.0 + G::target_dist(&p, &G::act(&G::identity(), &p)));
    let direct = G::apply_mat(&x.mat(), &p);
    prop_assert!(G::target_dist(&x.act(&p), &direct) < tol * (1.0 + max_abs(&x.mat())));
    let composed = x.compose(&y).act(&p);
    let sequential = x.act(&y.act(&p));
    prop_assert!(G::target_dist(&composed, &sequential) < tol * (2.0 + max_abs(&x.mat())));
    prop_assert!(G::target_dist(&x.inverse().act(&x.act(&p)), &p) < tol * mag(&x));
    prop_assert!(G::target_dist(&G::identity().act(&p), &p) == 0.0);
    Ok(())
}

pub fn rplus_rminus<G: Case>(x: G, y: G) -> R {
    let d = y.rminus(&x);
    prop_assert!(dist(&x.rplus(&d), &y) < 1e-12 * mag(&x) * mag(&y));
    prop_assert!(y.approx_eq(&x.rplus(&d), 1e-12 * mag(&x) * mag(&y)));
    prop_assert!(!x.approx_eq(&y, 0.5 * G::tangent_norm(&d)));
    prop_assert!(dist(&x.between(&y), &x.inverse().compose(&y)) == 0.0);
    Ok(())
}

pub fn normalize_is_harmless<G: Case>(x: G) -> R {
    prop_assert!(dist(&x.normalize(), &x) < 1e-15 * mag(&x));
    Ok(())
}

/// Enough cases to hit every sampler kind many times; no regression files (seeds are in the
/// failure message).
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 400,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

macro_rules! group_tests {
    ($module:ident, $G:ty) => {
        mod $module {
            use super::*;

            fn el(ks: (Kind, u64)) -> $G {
                element::<$G>(ks.0, &mut rng(ks.1))
            }
            fn tan(ks: (Kind, u64)) -> <$G as LieGroup>::Tangent {
                tangent::<$G>(ks.0, &mut rng(ks.1))
            }

            proptest! {
                #![proptest_config(config())]

                #[test]
                fn closure(a in kind_seed(), b in kind_seed(), c in kind_seed()) {
                    super::closure::<$G>(el(a), el(b), tan(c))?;
                }
                #[test]
                fn identity(a in kind_seed()) { super::identity::<$G>(el(a))?; }
                #[test]
                fn inverse(a in kind_seed()) { super::inverse::<$G>(el(a))?; }
                #[test]
                fn associativity(a in kind_seed(), b in kind_seed(), c in kind_seed()) {
                    super::associativity::<$G>(el(a), el(b), el(c))?;
                }
                #[test]
                fn exp_log(a in kind_seed()) { super::exp_log::<$G>(el(a))?; }
                #[test]
                fn log_exp(a in kind_seed()) { super::log_exp::<$G>(tan(a))?; }
                #[test]
                fn exp_matches_matrix_exponential(a in kind_seed()) {
                    super::exp_matches_matrix_exponential::<$G>(tan(a))?;
                }
                #[test]
                fn adjoint(a in kind_seed(), b in kind_seed()) {
                    super::adjoint::<$G>(el(a), tan(b))?;
                }
                #[test]
                fn right_jacobian_fd(a in kind_seed()) {
                    super::right_jacobian_fd::<$G>(tan(a))?;
                }
                #[test]
                fn left_jacobian_fd(a in kind_seed()) {
                    super::left_jacobian_fd::<$G>(tan(a))?;
                }
                #[test]
                fn jacobian_relations(a in kind_seed()) {
                    super::jacobian_relations::<$G>(tan(a))?;
                }
                #[test]
                fn jacobian_inverses(a in kind_seed()) {
                    super::jacobian_inverses::<$G>(tan(a))?;
                }
                #[test]
                fn action(a in kind_seed(), b in kind_seed(), s in any::<u64>()) {
                    let p = <$G as Case>::random_target(&mut rng(s));
                    super::action::<$G>(el(a), el(b), p)?;
                }
                #[test]
                fn rplus_rminus(a in kind_seed(), b in kind_seed()) {
                    super::rplus_rminus::<$G>(el(a), el(b))?;
                }
                #[test]
                fn normalize_is_harmless(a in kind_seed()) {
                    super::normalize_is_harmless::<$G>(el(a))?;
                }
            }
        }
    };
}

group_tests!(so3, SO3);
group_tests!(se3, SE3);
