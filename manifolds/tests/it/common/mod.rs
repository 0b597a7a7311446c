//! Shared helpers for the property tests: element samplers, an independent matrix exponential,
//! and a per-group adapter exposing matrix representations.
#![allow(dead_code)]

use std::f64::consts::PI;

use manifolds::{LieGroup, SE3, SO3};
use nalgebra::{DMatrix, Matrix3, Unit, Vector3};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};

/// The ways the tests draw group elements and tangents; each probes a different branch.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// `sample_uniform`: generic elements, rotation angles across `[0, π]`.
    Uniform,
    /// `Exp` of an `N(0, σ²I)` tangent with σ = 1: angles up to ~4 (beyond π too).
    Gaussian,
    /// `Exp` of a σ = 0.05 tangent: exercises the Jacobian series branch (θ < 0.1).
    Small,
    /// `Exp` of a σ = 1e-7 tangent: the exp/log Taylor branches.
    Tiny,
    /// Rotation angle in `[π − 1e-9, π]`: the log's w ≈ 0 / sign-flip regime.
    NearPi,
}

/// Proptest strategy over (kind, seed).
pub fn kind_seed() -> impl Strategy<Value = (Kind, u64)> {
    (
        prop_oneof![
            Just(Kind::Uniform),
            Just(Kind::Gaussian),
            Just(Kind::Small),
            Just(Kind::Tiny),
            Just(Kind::NearPi),
        ],
        any::<u64>(),
    )
}

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

pub fn normal(rng: &mut dyn Rng) -> f64 {
    StandardNormal.sample(&mut *rng)
}

pub fn gaussian_vec(rng: &mut dyn Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| scale * normal(rng)).collect()
}

pub fn random_axis(rng: &mut dyn Rng) -> Unit<Vector3<f64>> {
    loop {
        let v = Vector3::new(normal(rng), normal(rng), normal(rng));
        if v.norm() > 1e-3 {
            return Unit::new_normalize(v);
        }
    }
}

/// A rotation vector with angle in `[π − 1e-9, π]`.
pub fn near_pi_phi(rng: &mut dyn Rng) -> Vector3<f64> {
    let axis = random_axis(rng);
    axis.into_inner() * (PI - 1e-9 * rng.random::<f64>())
}

/// Max-abs entry of a matrix difference.
pub fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0_f64, |a, x| a.max(x.abs()))
}

/// Matrix exponential by scaling and squaring with a long Taylor series: slow and generic, which
/// makes it an independent oracle for the closed-form `Exp`.
pub fn expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let norm = a.norm();
    let mut squarings = 0;
    let mut scale = 1.0;
    while norm * scale > 0.25 {
        scale *= 0.5;
        squarings += 1;
    }
    let a = a * scale;
    let mut term = DMatrix::<f64>::identity(n, n);
    let mut sum = term.clone();
    for k in 1..30 {
        term = &term * &a / k as f64;
        sum += &term;
    }
    for _ in 0..squarings {
        sum = &sum * &sum;
    }
    sum
}

/// What the generic tests need to know about a group beyond [`LieGroup`].
pub trait Case: LieGroup {
    /// Matrix representation (3×3 for SO(3), 4×4 homogeneous for SE(3)).
    fn mat(&self) -> DMatrix<f64>;
    /// The rotation block, for the closure checks.
    fn rot(&self) -> Matrix3<f64>;
    /// The Lie-algebra matrix `hat(v)` in the same representation as `mat`.
    fn hat(v: &Self::Tangent) -> DMatrix<f64>;
    /// The rotational part of a tangent.
    fn phi(v: &Self::Tangent) -> Vector3<f64>;
    /// A tangent whose rotational part has angle in `[π − 1e-9, π]`.
    fn near_pi_tangent(rng: &mut dyn Rng) -> Self::Tangent;
    /// Embeds a target point in the representation `mat` acts on.
    fn apply_mat(m: &DMatrix<f64>, p: &Self::Target) -> Self::Target;
    /// A random target point.
    fn random_target(rng: &mut dyn Rng) -> Self::Target;
    /// Distance between targets.
    fn target_dist(a: &Self::Target, b: &Self::Target) -> f64;
}

impl Case for SO3 {
    fn mat(&self) -> DMatrix<f64> {
        let m = self.to_matrix();
        DMatrix::from_column_slice(3, 3, m.as_slice())
    }
    fn rot(&self) -> Matrix3<f64> {
        self.to_matrix()
    }
    fn hat(v: &Vector3<f64>) -> DMatrix<f64> {
        let m = SO3::hat(v);
        DMatrix::from_column_slice(3, 3, m.as_slice())
    }
    fn phi(v: &Vector3<f64>) -> Vector3<f64> {
        *v
    }
    fn near_pi_tangent(rng: &mut dyn Rng) -> Vector3<f64> {
        near_pi_phi(rng)
    }
    fn apply_mat(m: &DMatrix<f64>, p: &Vector3<f64>) -> Vector3<f64> {
        let r = m * DMatrix::from_column_slice(3, 1, p.as_slice());
        Vector3::new(r[0], r[1], r[2])
    }
    fn random_target(rng: &mut dyn Rng) -> Vector3<f64> {
        Vector3::new(normal(rng), normal(rng), normal(rng))
    }
    fn target_dist(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        (a - b).norm()
    }
}

impl Case for SE3 {
    fn mat(&self) -> DMatrix<f64> {
        let m = self.to_matrix4();
        DMatrix::from_column_slice(4, 4, m.as_slice())
    }
    fn rot(&self) -> Matrix3<f64> {
        self.rotation.to_matrix()
    }
    fn hat(v: &nalgebra::Vector6<f64>) -> DMatrix<f64> {
        let m = SE3::hat(v);
        DMatrix::from_column_slice(4, 4, m.as_slice())
    }
    fn phi(v: &nalgebra::Vector6<f64>) -> Vector3<f64> {
        Vector3::new(v[3], v[4], v[5])
    }
    fn near_pi_tangent(rng: &mut dyn Rng) -> nalgebra::Vector6<f64> {
        let phi = near_pi_phi(rng);
        nalgebra::Vector6::new(normal(rng), normal(rng), normal(rng), phi.x, phi.y, phi.z)
    }
    fn apply_mat(m: &DMatrix<f64>, p: &Vector3<f64>) -> Vector3<f64> {
        let r = m * DMatrix::from_column_slice(4, 1, &[p.x, p.y, p.z, 1.0]);
        Vector3::new(r[0], r[1], r[2])
    }
    fn random_target(rng: &mut dyn Rng) -> Vector3<f64> {
        Vector3::new(normal(rng), normal(rng), normal(rng))
    }
    fn target_dist(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        (a - b).norm()
    }
}

/// A tangent drawn according to `kind` (Uniform falls back to σ = 1 Gaussians scaled by π/2).
pub fn tangent<G: Case>(kind: Kind, rng: &mut dyn Rng) -> G::Tangent {
    let scale = match kind {
        Kind::Uniform => 1.5,
        Kind::Gaussian => 1.0,
        Kind::Small => 0.05,
        Kind::Tiny => 1e-7,
        Kind::NearPi => return G::near_pi_tangent(rng),
    };
    G::tangent_from_slice(&gaussian_vec(rng, G::DOF, scale))
}

/// A group element drawn according to `kind`.
pub fn element<G: Case>(kind: Kind, rng: &mut dyn Rng) -> G {
    match kind {
        Kind::Uniform => G::sample_uniform(rng),
        other => G::exp(&tangent::<G>(other, rng)),
    }
}

/// Rotation angle of a tangent's rotational part.
pub fn angle<G: Case>(v: &G::Tangent) -> f64 {
    G::phi(v).norm()
}

/// Matrix distance between elements (the representation, so no double-cover ambiguity and no
/// reliance on the log under test).
pub fn dist<G: Case>(a: &G, b: &G) -> f64 {
    max_abs(&(a.mat() - b.mat()))
}

/// Max-abs difference of tangents.
pub fn tdist<G: LieGroup>(a: &G::Tangent, b: &G::Tangent) -> f64 {
    G::tangent_as_slice(a)
        .iter()
        .zip(G::tangent_as_slice(b))
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Basis vector `e_i` of the tangent space.
pub fn basis<G: LieGroup>(i: usize) -> G::Tangent {
    let mut v = vec![0.0; G::DOF];
    v[i] = 1.0;
    G::tangent_from_slice(&v)
}

/// Column `i` of a tangent matrix, as a tangent.
pub fn column<G: LieGroup>(m: &G::TangentMatrix, i: usize) -> G::Tangent {
    *m * basis::<G>(i)
}
