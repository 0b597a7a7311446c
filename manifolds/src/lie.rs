//! The [`LieGroup`] trait shared by every group in the crate.

use std::fmt::Debug;
use std::ops::{Add, Index, Mul, Neg, Sub};

use rand::Rng;

/// A matrix Lie group with its exponential coordinates, in the crate's conventions
/// (right-plus, tangent order [translation, rotation]; see the crate documentation).
///
/// Every group exposes the same operations so that generic code — the [`Manifold`] spaces, the
/// property tests, future groups — is written once. Tangent vectors and tangent-space matrices
/// are fixed-size nalgebra types chosen per group (`Vector3`/`Matrix3` for [`SO3`],
/// `Vector6`/`Matrix6` for [`SE3`]); the bounds below are the arithmetic generic code needs.
///
/// [`Manifold`]: smc_core::Manifold
/// [`SO3`]: crate::SO3
/// [`SE3`]: crate::SE3
pub trait LieGroup: Copy + Debug + Send + Sync + 'static {
    /// Dimension of the tangent space (degrees of freedom).
    const DOF: usize;

    /// A tangent vector (an element of the Lie algebra in exponential coordinates).
    type Tangent: Copy
        + Debug
        + Default
        + PartialEq
        + Send
        + Sync
        + Add<Output = Self::Tangent>
        + Sub<Output = Self::Tangent>
        + Neg<Output = Self::Tangent>
        + Mul<f64, Output = Self::Tangent>
        + Index<usize, Output = f64>;

    /// A linear map on the tangent space: adjoints and Jacobians (`DOF × DOF`).
    type TangentMatrix: Copy
        + Debug
        + Send
        + Sync
        + Mul<Self::Tangent, Output = Self::Tangent>
        + Mul<Output = Self::TangentMatrix>
        + Index<(usize, usize), Output = f64>;

    /// What the group acts on (3-D points for both SO(3) and SE(3)).
    type Target: Copy + Debug;

    /// The neutral element.
    fn identity() -> Self;

    /// The exponential map from exponential coordinates to the group.
    fn exp(tangent: &Self::Tangent) -> Self;

    /// The principal logarithm, inverse of [`LieGroup::exp`] on the principal domain
    /// (rotation angle in `[0, π]`).
    fn log(&self) -> Self::Tangent;

    /// Group product `self · other` (apply `other` first, then `self`, when acting on points).
    fn compose(&self, other: &Self) -> Self;

    /// Group inverse.
    fn inverse(&self) -> Self;

    /// The group action on a target, e.g. `R·p` or `R·p + t`.
    fn act(&self, target: &Self::Target) -> Self::Target;

    /// The adjoint matrix `Ad_X`, defined by `X · Exp(v) = Exp(Ad_X · v) · X`.
    fn adjoint(&self) -> Self::TangentMatrix;

    /// Right Jacobian `Jr(v)`: `Exp(v + δ) ≈ Exp(v) · Exp(Jr(v) · δ)`.
    fn right_jacobian(tangent: &Self::Tangent) -> Self::TangentMatrix;

    /// Inverse of [`LieGroup::right_jacobian`]; singular where the rotation angle is a non-zero
    /// multiple of `2π`.
    fn right_jacobian_inverse(tangent: &Self::Tangent) -> Self::TangentMatrix;

    /// Left Jacobian `Jl(v)`: `Exp(v + δ) ≈ Exp(Jl(v) · δ) · Exp(v)`.
    fn left_jacobian(tangent: &Self::Tangent) -> Self::TangentMatrix;

    /// Inverse of [`LieGroup::left_jacobian`]; singular where the rotation angle is a non-zero
    /// multiple of `2π`.
    fn left_jacobian_inverse(tangent: &Self::Tangent) -> Self::TangentMatrix;

    /// Builds a tangent vector from a slice.
    ///
    /// # Panics
    /// If `slice.len() != Self::DOF`; that is a programming error, not bad data.
    fn tangent_from_slice(slice: &[f64]) -> Self::Tangent;

    /// Borrows a tangent vector as a slice of length `Self::DOF`.
    fn tangent_as_slice(tangent: &Self::Tangent) -> &[f64];

    /// Samples an element. For compact groups (SO(3)) this is the Haar (uniform) measure; for
    /// non-compact groups the documentation of the implementation states the distribution.
    fn sample_uniform(rng: &mut dyn Rng) -> Self;

    /// Re-projects onto the group, undoing floating-point drift after many compositions.
    fn normalize(&self) -> Self;

    /// `self ⊕ v = self · Exp(v)`.
    fn rplus(&self, tangent: &Self::Tangent) -> Self {
        self.compose(&Self::exp(tangent))
    }

    /// `self ⊖ base = Log(base⁻¹ · self)`, so `base.rplus(&self.rminus(&base)) == self`.
    fn rminus(&self, base: &Self) -> Self::Tangent {
        base.inverse().compose(self).log()
    }

    /// `self⁻¹ · other`: the motion from `self` to `other` expressed in `self`'s frame.
    fn between(&self, other: &Self) -> Self {
        self.inverse().compose(other)
    }

    /// Euclidean norm of a tangent vector.
    fn tangent_norm(tangent: &Self::Tangent) -> f64 {
        Self::tangent_as_slice(tangent)
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt()
    }

    /// Whether two elements are within `tol` of each other in the geodesic sense
    /// (`‖Log(self⁻¹ · other)‖ ≤ tol`). Insensitive to the quaternion double cover, unlike
    /// comparing stored coordinates.
    fn approx_eq(&self, other: &Self, tol: f64) -> bool {
        Self::tangent_norm(&self.between(other).log()) <= tol
    }
}
