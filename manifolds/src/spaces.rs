//! Spaces implementing [`smc_core::Manifold`]: the charts the SMC engine moves particles in.
//!
//! A space says *how* to move; several spaces share a point type. [`SE3Space`] and [`R3xSO3`]
//! both have `SE3` points but different retractions, which is exactly the difference between
//! diffusion models trained on se(3) (coupled) and on R³ × SO(3) (decoupled) noise.

use nalgebra::{DVector, SVector, Vector3, Vector6};
use smc_core::Manifold;

use crate::lie::LieGroup;
use crate::se3::{SE3, join_tangent};
use crate::so3::SO3;

/// Implements `Manifold` for a unit-struct space over a Lie group with the right-plus chart.
macro_rules! group_space {
    ($space:ident, $group:ty) => {
        impl Manifold for $space {
            type Point = $group;

            fn tangent_dim(&self) -> usize {
                <$group as LieGroup>::DOF
            }

            #[inline]
            fn retract(&self, x: &$group, v: &[f64]) -> $group {
                x.rplus(&<$group as LieGroup>::tangent_from_slice(v))
            }

            #[inline]
            fn local(&self, x: &$group, y: &$group, out: &mut [f64]) {
                out.copy_from_slice(<$group as LieGroup>::tangent_as_slice(&y.rminus(x)));
            }
        }
    };
}

/// SO(3) with `retract(R, φ) = R·Exp(φ)` (body-frame rotation increments).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SO3Space;
group_space!(SO3Space, SO3);

/// SE(3) with `retract(X, ξ) = X·Exp(ξ)`, `ξ = [ρ, φ]`: translation and rotation coupled through
/// the SE(3) exponential, the body-frame screw motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SE3Space;
group_space!(SE3Space, SE3);

/// Rigid poses in the decoupled R³ × SO(3) chart used by GraspGen and DAGDiff:
/// `retract((R, t), [v_t, v_r]) = (R·Exp(v_r), t + v_t)`.
///
/// The translation increment is in the world frame and independent of the rotation, unlike
/// [`SE3Space`]; use this space when the diffusion model's noise was added that way, or the
/// rejuvenation kernel will not match the model's forward process.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct R3xSO3;

impl R3xSO3 {
    /// The 6-vector chart `[t, Log R]` of a pose (translation first, like every tangent here).
    pub fn to_vector(x: &SE3) -> Vector6<f64> {
        join_tangent(&x.translation, &x.rotation.log())
    }

    /// The pose `(Exp(r), t)` of a chart vector `[t, r]`; inverse of [`R3xSO3::to_vector`]
    /// (exactly so for `|r| < π`; vectors with `|r| ≥ π` map to the same pose as their
    /// principal representative).
    pub fn from_vector(v: &Vector6<f64>) -> SE3 {
        let t = Vector3::new(v[0], v[1], v[2]);
        let r = Vector3::new(v[3], v[4], v[5]);
        SE3::new(SO3::exp(&r), t)
    }
}

impl Manifold for R3xSO3 {
    type Point = SE3;

    fn tangent_dim(&self) -> usize {
        6
    }

    #[inline]
    fn retract(&self, x: &SE3, v: &[f64]) -> SE3 {
        let vt = Vector3::new(v[0], v[1], v[2]);
        let vr = Vector3::new(v[3], v[4], v[5]);
        debug_assert_eq!(v.len(), 6);
        SE3::new(x.rotation.rplus(&vr), x.translation + vt)
    }

    #[inline]
    fn local(&self, x: &SE3, y: &SE3, out: &mut [f64]) {
        let dt = y.translation - x.translation;
        let dr = y.rotation.rminus(&x.rotation);
        out[..3].copy_from_slice(dt.as_slice());
        out[3..6].copy_from_slice(dr.as_slice());
        debug_assert_eq!(out.len(), 6);
    }
}

/// The flat space Rᴺ with `retract(x, v) = x + v`, for fixed-size state such as gripper widths.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Euclidean<const N: usize>;

impl<const N: usize> Manifold for Euclidean<N> {
    type Point = SVector<f64, N>;

    fn tangent_dim(&self) -> usize {
        N
    }

    fn retract(&self, x: &SVector<f64, N>, v: &[f64]) -> SVector<f64, N> {
        x + SVector::<f64, N>::from_column_slice(v)
    }

    fn local(&self, x: &SVector<f64, N>, y: &SVector<f64, N>, out: &mut [f64]) {
        out.copy_from_slice((y - x).as_slice());
    }
}

/// The flat space Rᵈ with the dimension chosen at run time (e.g. a latent vector whose size
/// comes from a model config). Points must have length `dim`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EuclideanDyn {
    /// The dimension `d`.
    pub dim: usize,
}

impl EuclideanDyn {
    /// The space Rᵈ.
    pub fn new(dim: usize) -> Self {
        Self { dim }
    }
}

impl Manifold for EuclideanDyn {
    type Point = DVector<f64>;

    fn tangent_dim(&self) -> usize {
        self.dim
    }

    fn retract(&self, x: &DVector<f64>, v: &[f64]) -> DVector<f64> {
        debug_assert_eq!(x.len(), self.dim);
        debug_assert_eq!(v.len(), self.dim);
        let mut y = x.clone();
        for (yi, vi) in y.iter_mut().zip(v) {
            *yi += vi;
        }
        y
    }

    fn local(&self, x: &DVector<f64>, y: &DVector<f64>, out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.dim);
        debug_assert_eq!(y.len(), self.dim);
        debug_assert_eq!(out.len(), self.dim);
        for ((o, xi), yi) in out.iter_mut().zip(x.iter()).zip(y.iter()) {
            *o = yi - xi;
        }
    }
}

/// The product `A × B`: points are pairs, tangents are `[tangent of A, tangent of B]`, and every
/// operation acts componentwise. Nest it for more factors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Product<A, B> {
    /// The first factor.
    pub first: A,
    /// The second factor.
    pub second: B,
}

impl<A, B> Product<A, B> {
    /// The product of two spaces.
    pub fn new(first: A, second: B) -> Self {
        Self { first, second }
    }
}

impl<A: Manifold, B: Manifold> Manifold for Product<A, B> {
    type Point = (A::Point, B::Point);

    fn tangent_dim(&self) -> usize {
        self.first.tangent_dim() + self.second.tangent_dim()
    }

    fn retract(&self, x: &Self::Point, v: &[f64]) -> Self::Point {
        let (va, vb) = v.split_at(self.first.tangent_dim());
        (self.first.retract(&x.0, va), self.second.retract(&x.1, vb))
    }

    fn local(&self, x: &Self::Point, y: &Self::Point, out: &mut [f64]) {
        let (oa, ob) = out.split_at_mut(self.first.tangent_dim());
        self.first.local(&x.0, &y.0, oa);
        self.second.local(&x.1, &y.1, ob);
    }
}

/// The power `Mᴷ`: `K` copies of one space, e.g. `Power<SE3Space, 2>` for a dual-arm grasp pair.
/// Points are arrays; the tangent is the concatenation of the `K` factor tangents.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Power<M, const K: usize> {
    /// The factor space, shared by all `K` copies.
    pub base: M,
}

impl<M, const K: usize> Power<M, K> {
    /// `K` copies of `base`.
    pub fn new(base: M) -> Self {
        Self { base }
    }
}

impl<M: Manifold, const K: usize> Manifold for Power<M, K> {
    type Point = [M::Point; K];

    fn tangent_dim(&self) -> usize {
        K * self.base.tangent_dim()
    }

    fn retract(&self, x: &Self::Point, v: &[f64]) -> Self::Point {
        let d = self.base.tangent_dim();
        debug_assert_eq!(v.len(), K * d);
        std::array::from_fn(|i| self.base.retract(&x[i], &v[i * d..(i + 1) * d]))
    }

    fn local(&self, x: &Self::Point, y: &Self::Point, out: &mut [f64]) {
        let d = self.base.tangent_dim();
        debug_assert_eq!(out.len(), K * d);
        for (i, chunk) in out.chunks_exact_mut(d.max(1)).take(K).enumerate() {
            self.base.local(&x[i], &y[i], chunk);
        }
    }
}
