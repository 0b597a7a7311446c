//! Lie groups and product spaces for steering frozen diffusion models. They are the state
//! spaces of the paper's priors: grasp poses in SE(3) (Sec. III) and pairs in SE(3)×SE(3), in
//! whose tangent spaces duplicates are perturbed after resampling (Sec. IV-A, Eq. 9).
//!
//! May depend on `smc-core` (for the [`smc_core::Manifold`] trait the spaces implement),
//! nalgebra and rand; never on anything about grasps.
//!
//! The crate has two layers:
//!
//! * **Groups** ([`SO3`], [`SE3`]) implement [`LieGroup`], one jaxlie-style interface
//!   (identity, exp/log, compose, inverse, action, adjoint, Jacobians) so that generic code and
//!   the property tests treat every group the same way.
//! * **Spaces** ([`SO3Space`], [`SE3Space`], [`R3xSO3`], [`Euclidean`], [`EuclideanDyn`],
//!   [`Product`], [`Power`]) implement [`smc_core::Manifold`], the only geometry the SMC engine
//!   sees. A space is a small value describing *how* to move (which chart, which dimension);
//!   its points are group elements or vectors.
//!
//! # Conventions (stated once, used everywhere)
//!
//! * **Scalars** are `f64`; boundary types are nalgebra 0.35.
//! * **Right-plus.** `x ⊕ v = x · Exp(v)` and `y ⊖ x = Log(x⁻¹ · y)`. Tangent vectors live in
//!   the body frame of `x`, matching [`smc_core::Manifold`].
//! * **Tangent order [translation, rotation].** An se(3) vector is `ξ = [ρ, φ]` with `ρ` the
//!   translational and `φ` the rotational (axis·angle) part, so
//!   `hat(ξ) = [[φ^, ρ], [0, 0]]`. Adjoints and Jacobians of [`SE3`] use the same block order.
//! * **Exp / Log.** [`LieGroup::log`] returns the principal logarithm: for rotations the angle is
//!   in `[0, π]`. At exactly `π` both `±π·axis` are valid answers and either may be returned, so
//!   comparisons near `π` should be made between group elements, not raw tangents.
//! * **Adjoint.** `X · Exp(v) = Exp(Ad_X · v) · X`.
//! * **Jacobians.** The right Jacobian satisfies `Exp(v + δ) ≈ Exp(v) · Exp(Jr(v) · δ)` and the
//!   left Jacobian `Exp(v + δ) ≈ Exp(Jl(v) · δ) · Exp(v)`, to first order in `δ`. Consequently
//!   `Jr(v) = Jl(−v)` and `Jl(v) = Ad_{Exp(v)} · Jr(v)`. The inverse Jacobians are the matrix
//!   inverses, singular where the rotation angle is a non-zero multiple of `2π`.
//! * **Quaternions** are Hamilton, scalar-first in meaning (nalgebra's `UnitQuaternion`), and
//!   double-cover rotations: `q` and `−q` are the same [`SO3`] element.

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod error;
pub mod lie;
pub mod se3;
pub mod so3;
pub mod spaces;

pub use error::{ConversionError, DEFAULT_TOLERANCE};
pub use lie::LieGroup;
pub use se3::SE3;
pub use so3::SO3;
pub use spaces::{Euclidean, EuclideanDyn, Power, Product, R3xSO3, SE3Space, SO3Space};

/// Re-exported so implementors and users name the same trait without depending on smc-core.
pub use smc_core::Manifold;
