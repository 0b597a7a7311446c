//! `Manifold` laws for every space, including products and powers, plus the chart-specific
//! formulas (coupled SE(3) vs decoupled R³×SO(3)) and componentwise behaviour of products.

use crate::common::*;
use manifolds::{
    Euclidean, EuclideanDyn, LieGroup, Manifold, Power, Product, R3xSO3, SE3, SE3Space, SO3,
    SO3Space,
};
use nalgebra::{DMatrix, DVector, SVector, Vector3, Vector6};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use rand::Rng;

type R = Result<(), TestCaseError>;

/// What the generic space tests need: a sampler and a distance that does not go through the
/// `local` under test.
trait SpaceCase: Manifold {
    fn sample(&self, kind: Kind, rng: &mut dyn Rng) -> Self::Point;
    fn dist(&self, a: &Self::Point, b: &Self::Point) -> f64;
    /// Size of a point, to scale tolerances.
    fn size(&self, a: &Self::Point) -> f64;
}

fn group_point<G: Case>(kind: Kind, rng: &mut dyn Rng) -> G {
    element::<G>(kind, rng)
}

impl SpaceCase for SO3Space {
    fn sample(&self, kind: Kind, rng: &mut dyn Rng) -> SO3 {
        group_point(kind, rng)
    }
    fn dist(&self, a: &SO3, b: &SO3) -> f64 {
        crate::common::dist(a, b)
    }
    fn size(&self, _: &SO3) -> f64 {
        1.0
    }
}

fn se3_size(a: &SE3) -> f64 {
    1.0 + a.translation.amax()
}

impl SpaceCase for SE3Space {
    fn sample(&self, kind: Kind, rng: &mut dyn Rng) -> SE3 {
        group_point(kind, rng)
    }
    fn dist(&self, a: &SE3, b: &SE3) -> f64 {
        crate::common::dist(a, b)
    }
    fn size(&self, a: &SE3) -> f64 {
        se3_size(a)
    }
}

impl SpaceCase for R3xSO3 {
    fn sample(&self, kind: Kind, rng: &mut dyn Rng) -> SE3 {
        group_point(kind, rng)
    }
    fn dist(&self, a: &SE3, b: &SE3) -> f64 {
        crate::common::dist(a, b)
    }
    fn size(&self, a: &SE3) -> f64 {
        se3_size(a)
    }
}

impl<const N: usize> SpaceCase for Euclidean<N> {
    fn sample(&self, _: Kind, rng: &mut dyn Rng) -> SVector<f64, N> {
        SVector::from_column_slice(&gaussian_vec(rng, N, 3.0))
    }
    fn dist(&self, a: &SVector<f64, N>, b: &SVector<f64, N>) -> f64 {
        (a - b).amax()
    }
    fn size(&self, a: &SVector<f64, N>) -> f64 {
        1.0 + a.amax()
    }
}

impl SpaceCase for EuclideanDyn {
    fn sample(&self, _: Kind, rng: &mut dyn Rng) -> DVector<f64> {
        DVector::from_vec(gaussian_vec(rng, self.dim, 3.0))
    }
    fn dist(&self, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        (a - b).amax()
    }
    fn size(&self, a: &DVector<f64>) -> f64 {
        1.0 + a.amax()
    }
}

impl<A: SpaceCase, B: SpaceCase> SpaceCase for Product<A, B> {
    fn sample(&self, kind: Kind, rng: &mut dyn Rng) -> Self::Point {
        (self.first.sample(kind, rng), self.second.sample(kind, rng))
    }
    fn dist(&self, a: &Self::Point, b: &Self::Point) -> f64 {
        self.first
            .dist(&a.0, &b.0)
            .max(self.second.dist(&a.1, &b.1))
    }
    fn size(&self, a: &Self::Point) -> f64 {
        self.first.size(&a.0).max(self.second.size(&a.1))
    }
}

impl<M: SpaceCase, const K: usize> SpaceCase for Power<M, K> {
    fn sample(&self, kind: Kind, rng: &mut dyn Rng) -> Self::Point {
        std::array::from_fn(|_| self.base.sample(kind, rng))
    }
    fn dist(&self, a: &Self::Point, b: &Self::Point) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| self.base.dist(x, y))
            .fold(0.0, f64::max)
    }
    fn size(&self, a: &Self::Point) -> f64 {
        a.iter().map(|x| self.base.size(x)).fold(1.0, f64::max)
    }
}

fn local_vec<M: Manifold>(m: &M, x: &M::Point, y: &M::Point) -> Vec<f64> {
    let mut out = vec![f64::NAN; m.tangent_dim()];
    m.local(x, y, &mut out);
    out
}

fn vdist(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// `retract(x, local(x, y)) = y`, for arbitrary pairs (including near-π differences).
fn retract_local<M: SpaceCase>(m: &M, kx: Kind, ky: Kind, seed: u64) -> R {
    let mut r = rng(seed);
    let x = m.sample(kx, &mut r);
    let y = m.sample(ky, &mut r);
    let v = local_vec(m, &x, &y);
    prop_assert!(
        v.iter().all(|t| t.is_finite()),
        "local wrote non-finite or skipped entries"
    );
    let back = m.retract(&x, &v);
    let d = m.dist(&back, &y);
    prop_assert!(
        d < 1e-12 * m.size(&x) * m.size(&y),
        "retract(x, local(x, y)) off by {d:e}"
    );
    Ok(())
}

/// `local(x, retract(x, v)) = v` for tangents inside the injectivity radius.
fn local_retract<M: SpaceCase>(m: &M, kx: Kind, seed: u64) -> R {
    let mut r = rng(seed);
    let x = m.sample(kx, &mut r);
    let v = gaussian_vec(&mut r, m.tangent_dim(), 0.3);
    let y = m.retract(&x, &v);
    let w = local_vec(m, &x, &y);
    let scale = 1.0 + v.iter().fold(0.0_f64, |a, t| a.max(t.abs()));
    let d = vdist(&v, &w);
    prop_assert!(
        d < 1e-12 * scale * m.size(&x),
        "local(x, retract(x, v)) off by {d:e}"
    );
    Ok(())
}

/// Zero tangent is the identity move, `local(x, x) = 0`, and `perturb` with zero std is a no-op.
fn zero_laws<M: SpaceCase>(m: &M, kx: Kind, seed: u64) -> R {
    let mut r = rng(seed);
    let x = m.sample(kx, &mut r);
    let zero = vec![0.0; m.tangent_dim()];
    prop_assert!(m.dist(&m.retract(&x, &zero), &x) < 1e-15 * m.size(&x));
    let v = local_vec(m, &x, &x);
    prop_assert!(vdist(&v, &zero) < 1e-15 * m.size(&x));
    prop_assert!(m.dist(&m.perturb(&x, 0.0, &mut r), &x) < 1e-15 * m.size(&x));
    // A non-zero perturbation moves by about std·√dim.
    let y = m.perturb(&x, 1e-3, &mut r);
    let step = local_vec(m, &x, &y);
    let norm = step.iter().map(|t| t * t).sum::<f64>().sqrt();
    prop_assert!(norm > 0.0 && norm < 1e-3 * (10.0 + 3.0 * (m.tangent_dim() as f64).sqrt()));
    Ok(())
}

fn proptest_config() -> ProptestConfig {
    ProptestConfig {
        cases: 200,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

macro_rules! space_tests {
    ($module:ident, $space:expr, $dim:expr) => {
        mod $module {
            use super::*;

            #[test]
            fn tangent_dim() {
                assert_eq!($space.tangent_dim(), $dim);
            }

            proptest! {
                #![proptest_config(proptest_config())]

                #[test]
                fn retract_local((kx, s) in kind_seed(), (ky, _) in kind_seed()) {
                    super::retract_local(&$space, kx, ky, s)?;
                }
                #[test]
                fn local_retract((kx, s) in kind_seed()) {
                    super::local_retract(&$space, kx, s)?;
                }
                #[test]
                fn zero_laws((kx, s) in kind_seed()) {
                    super::zero_laws(&$space, kx, s)?;
                }
            }
        }
    };
}

space_tests!(so3_space, SO3Space, 3);
space_tests!(se3_space, SE3Space, 6);
space_tests!(r3xso3, R3xSO3, 6);
space_tests!(euclidean4, Euclidean::<4>, 4);
space_tests!(euclidean_dyn, EuclideanDyn::new(5), 5);
space_tests!(product_se3_r2, Product::new(SE3Space, Euclidean::<2>), 8);
space_tests!(product_r3xso3_so3, Product::new(R3xSO3, SO3Space), 9);
space_tests!(power_se3_2, Power::<SE3Space, 2>::new(SE3Space), 12);
space_tests!(power_r3xso3_2, Power::<R3xSO3, 2>::new(R3xSO3), 12);
space_tests!(
    power_of_product,
    Power::<_, 3>::new(Product::new(SO3Space, EuclideanDyn::new(2))),
    15
);

/// `X · expm(hat(v))` in matrices, the oracle for the right-plus retraction.
fn retract_oracle<G: Case>(x: &G, v: &G::Tangent) -> DMatrix<f64> {
    x.mat() * expm(&G::hat(v))
}

proptest! {
    #![proptest_config(proptest_config())]

    /// SE3Space is the coupled right-plus: X·Exp([ρ, φ]), checked against the matrix exponential.
    #[test]
    fn se3_space_is_right_plus((kx, s) in kind_seed()) {
        let mut r = rng(s);
        let x: SE3 = element(kx, &mut r);
        let v = tangent::<SE3>(Kind::Gaussian, &mut r);
        let y = SE3Space.retract(&x, v.as_slice());
        let d = max_abs(&(y.mat() - retract_oracle(&x, &v)));
        prop_assert!(d < 1e-11 * (1.0 + max_abs(&x.mat())), "{d:e}");
    }

    /// SO3Space is R·Exp(φ) against the matrix exponential.
    #[test]
    fn so3_space_is_right_plus((kx, s) in kind_seed()) {
        let mut r = rng(s);
        let x: SO3 = element(kx, &mut r);
        let v = tangent::<SO3>(Kind::Gaussian, &mut r);
        let y = SO3Space.retract(&x, v.as_slice());
        prop_assert!(max_abs(&(y.mat() - retract_oracle(&x, &v))) < 1e-12);
    }

    /// R3xSO3 moves the translation additively in the world frame and the rotation on the right,
    /// independently; it differs from SE3Space whenever R ≠ I or φ ≠ 0.
    #[test]
    fn r3xso3_is_decoupled((kx, s) in kind_seed()) {
        let mut r = rng(s);
        let x: SE3 = element(kx, &mut r);
        let v = tangent::<SE3>(Kind::Gaussian, &mut r);
        let y = R3xSO3.retract(&x, v.as_slice());
        let vt = Vector3::new(v[0], v[1], v[2]);
        let vr = Vector3::new(v[3], v[4], v[5]);
        prop_assert!((y.translation - (x.translation + vt)).amax() == 0.0);
        let rot_oracle = x.rotation.mat() * expm(&<SO3 as Case>::hat(&vr));
        prop_assert!(max_abs(&(y.rotation.mat() - rot_oracle)) < 1e-12);
        let coupled = SE3Space.retract(&x, v.as_slice());
        prop_assert!((coupled.translation - y.translation).norm() > 1e-9);
        // local splits the same way.
        let w = local_vec(&R3xSO3, &x, &y);
        prop_assert!((Vector3::new(w[0], w[1], w[2]) - vt).amax() < 1e-14 * (1.0 + x.translation.amax()));
    }

    /// The chart [t, Log R] round-trips, and R3xSO3's local is the chart difference when the
    /// base point is the identity rotation.
    #[test]
    fn r3xso3_chart((kx, s) in kind_seed()) {
        let mut r = rng(s);
        let x: SE3 = element(kx, &mut r);
        let c = R3xSO3::to_vector(&x);
        prop_assert!(c.fixed_rows::<3>(0) == x.translation.fixed_rows::<3>(0));
        let back = R3xSO3::from_vector(&c);
        prop_assert!(crate::common::dist(&back, &x) < 1e-13 * (1.0 + x.translation.amax()));
        let base = SE3::from_translation(Vector3::zeros());
        let w = local_vec(&R3xSO3, &base, &x);
        prop_assert!(vdist(&w, c.as_slice()) < 1e-13 * (1.0 + x.translation.amax()));
        let v = Vector6::from_column_slice(&gaussian_vec(&mut r, 6, 0.5));
        prop_assert!((R3xSO3::to_vector(&R3xSO3::from_vector(&v)) - v).amax() < 1e-14);
    }

    /// Products retract and local componentwise, on the right slices of the tangent.
    #[test]
    fn product_is_componentwise((kx, s) in kind_seed()) {
        let m = Product::new(SE3Space, Euclidean::<2>);
        let mut r = rng(s);
        let x = m.sample(kx, &mut r);
        let y = m.sample(kx, &mut r);
        let v = gaussian_vec(&mut r, 8, 1.0);
        let p = m.retract(&x, &v);
        let a = SE3Space.retract(&x.0, &v[..6]);
        let b = Euclidean::<2>.retract(&x.1, &v[6..]);
        prop_assert!(SE3Space.dist(&p.0, &a) == 0.0 && Euclidean::<2>.dist(&p.1, &b) == 0.0);
        let w = local_vec(&m, &x, &y);
        prop_assert!(w[..6] == local_vec(&SE3Space, &x.0, &y.0)[..]);
        prop_assert!(w[6..] == local_vec(&Euclidean::<2>, &x.1, &y.1)[..]);
    }

    /// Powers retract and local elementwise on consecutive tangent blocks, for both SE(3)
    /// charts; the two arms of a grasp pair never interact.
    #[test]
    fn power_is_componentwise((kx, s) in kind_seed()) {
        let mut r = rng(s);
        let v = gaussian_vec(&mut r, 12, 1.0);
        let m = Power::<SE3Space, 2>::new(SE3Space);
        let x = m.sample(kx, &mut r);
        let y = m.sample(kx, &mut r);
        let p = m.retract(&x, &v);
        let w = local_vec(&m, &x, &y);
        for i in 0..2 {
            let block = &v[6 * i..6 * (i + 1)];
            prop_assert!(SE3Space.dist(&p[i], &SE3Space.retract(&x[i], block)) == 0.0);
            prop_assert!(w[6 * i..6 * (i + 1)] == local_vec(&SE3Space, &x[i], &y[i])[..]);
        }
        let m = Power::<R3xSO3, 2>::new(R3xSO3);
        let p = m.retract(&x, &v);
        let w = local_vec(&m, &x, &y);
        for i in 0..2 {
            let block = &v[6 * i..6 * (i + 1)];
            prop_assert!(R3xSO3.dist(&p[i], &R3xSO3.retract(&x[i], block)) == 0.0);
            prop_assert!(w[6 * i..6 * (i + 1)] == local_vec(&R3xSO3, &x[i], &y[i])[..]);
        }
    }
}

#[test]
fn euclidean_dyn_is_vector_addition() {
    let m = EuclideanDyn::new(3);
    let x = DVector::from_vec(vec![1.0, 2.0, 3.0]);
    let y = m.retract(&x, &[0.5, -1.0, 2.0]);
    assert_eq!(y.as_slice(), &[1.5, 1.0, 5.0]);
    assert_eq!(local_vec(&m, &x, &y), vec![0.5, -1.0, 2.0]);
}

#[test]
fn se3_space_and_r3xso3_agree_at_identity_rotation_for_pure_translation() {
    // With R = I and φ = 0 both charts translate by v_t: the only place they coincide.
    let x = SE3::from_translation(Vector3::new(1.0, 2.0, 3.0));
    let v = [0.1, -0.2, 0.3, 0.0, 0.0, 0.0];
    let a = SE3Space.retract(&x, &v);
    let b = R3xSO3.retract(&x, &v);
    assert!(crate::common::dist(&a, &b) < 1e-15);
    assert!(a.rotation.approx_eq(&SO3::identity(), 0.0));
}
