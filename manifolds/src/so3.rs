//! The rotation group SO(3), stored as a unit quaternion.
//!
//! Why a quaternion rather than a rotation matrix: 4 numbers instead of 9, a composition costs
//! 16 multiplications instead of 27, drift is undone by a single normalization rather than a
//! polar decomposition, and exp/log are closed forms in the half angle. The price is the
//! double cover (`q ≡ −q`), which [`LieGroup::log`] and [`LieGroup::approx_eq`] handle, and a
//! slightly costlier point rotation; call [`SO3::to_matrix`] once when rotating many points.

use std::f64::consts::PI;
use std::ops::Mul;

use nalgebra::{Matrix3, Point3, Quaternion, Unit, UnitQuaternion, Vector3};
use rand::{Rng, RngExt};

use crate::error::{ConversionError, DEFAULT_TOLERANCE};
use crate::lie::LieGroup;

/// Below this squared angle the exponential uses its Taylor expansion; `sin(θ/2)/θ` itself is
/// well conditioned, the branch only avoids `0/0` at θ = 0 (truncation error ~θ⁶ ≈ 1e-24).
const EXP_TAYLOR_THETA2: f64 = 1e-8;
/// Below this squared norm of the quaternion's vector part the logarithm uses its Taylor
/// expansion (truncation error ~n⁴ ≈ 1e-24).
const LOG_TAYLOR_N2: f64 = 1e-12;
/// Below this squared angle the Jacobian coefficients use series. Their closed forms suffer
/// cancellation of order ε/θ²…ε/θ⁴; with series through θ⁶ the truncation at θ = 0.1 is ~1e-17.
pub(crate) const JAC_TAYLOR_THETA2: f64 = 1e-2;

/// A rotation of 3-D space: an element of SO(3).
///
/// Construct with [`LieGroup::exp`], [`SO3::from_quaternion`], [`SO3::from_matrix`],
/// [`SO3::from_axis_angle`] or [`SO3::random_uniform`]. Equality is geodesic
/// ([`LieGroup::approx_eq`]); there is deliberately no `PartialEq`, because comparing stored
/// quaternions would call `q` and `−q` different.
#[derive(Clone, Copy, Debug)]
pub struct SO3 {
    q: UnitQuaternion<f64>,
}

impl Default for SO3 {
    fn default() -> Self {
        Self::identity()
    }
}

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w` (the `hat` of so(3)).
#[inline]
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The vector of a skew-symmetric matrix (inverse of [`hat`]); uses the antisymmetric part, so
/// slightly non-skew input is projected rather than misread.
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// `(1 − cos θ)/θ²`, via `2 sin²(θ/2)/θ²` which has no cancellation.
#[inline]
pub(crate) fn coeff_a(theta2: f64) -> f64 {
    if theta2 < JAC_TAYLOR_THETA2 {
        let t2 = theta2;
        0.5 - t2 / 24.0 + t2 * t2 / 720.0 - t2 * t2 * t2 / 40320.0
    } else {
        let theta = theta2.sqrt();
        let s = (0.5 * theta).sin();
        2.0 * s * s / theta2
    }
}

/// `(θ − sin θ)/θ³`.
#[inline]
pub(crate) fn coeff_b(theta2: f64) -> f64 {
    if theta2 < JAC_TAYLOR_THETA2 {
        let t2 = theta2;
        1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 - t2 * t2 * t2 / 362_880.0
    } else {
        let theta = theta2.sqrt();
        (theta - theta.sin()) / (theta2 * theta)
    }
}

/// `1/θ² − (1 + cos θ)/(2θ sin θ) = (1 − (θ/2)·cot(θ/2))/θ²`, the `[φ]×²` coefficient of the
/// inverse Jacobians. Diverges like `1/(2π − θ)` as `θ → 2π`; at exactly `2πk`, `k ≠ 0`, it is
/// huge or infinite because the Jacobian is singular there.
#[inline]
pub(crate) fn coeff_c(theta2: f64) -> f64 {
    if theta2 < JAC_TAYLOR_THETA2 {
        let t2 = theta2;
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0 + t2 * t2 * t2 / 1_209_600.0
    } else {
        let half = 0.5 * theta2.sqrt();
        let (s, c) = half.sin_cos();
        (1.0 - half * c / s) / theta2
    }
}

/// SO(3) left Jacobian from its coefficients: `I + a[φ]× + b[φ]×²`.
fn jacobian_from(phi: &Vector3<f64>, a: f64, b: f64) -> Matrix3<f64> {
    let k = hat(phi);
    Matrix3::identity() + k * a + k * k * b
}

/// `Log(R)` of a rotation matrix that is trusted to be orthonormal (no check, so no `Result`):
/// for hot loops that hold matrices, such as IK residuals. Angle in `[0, π]`, finite at `π`.
pub fn log_matrix(m: &Matrix3<f64>) -> Vector3<f64> {
    SO3::from_matrix_unchecked(m).log()
}

/// SO(3) left Jacobian `Jl(φ) = I + (1−cos θ)/θ² [φ]× + (θ−sin θ)/θ³ [φ]×²`, also the `V`
/// matrix of the SE(3) exponential.
pub fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = phi.norm_squared();
    jacobian_from(phi, coeff_a(t2), coeff_b(t2))
}

/// SO(3) inverse left Jacobian `Jl⁻¹(φ) = I − ½[φ]× + c(θ)[φ]×²`. Finite for `θ < 2π`; see
/// [`LieGroup::left_jacobian_inverse`] for the behaviour near `2π`.
pub fn left_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = phi.norm_squared();
    jacobian_from(phi, -0.5, coeff_c(t2))
}

impl SO3 {
    /// Wraps a unit quaternion. Any unit quaternion is a rotation, so this cannot fail.
    pub fn from_quaternion(q: UnitQuaternion<f64>) -> Self {
        Self { q }
    }

    /// The stored unit quaternion (its sign is unspecified: `q` and `−q` are the same rotation).
    pub fn to_quaternion(&self) -> UnitQuaternion<f64> {
        self.q
    }

    /// Rotation by `angle` radians about `axis` (right-hand rule).
    pub fn from_axis_angle(axis: &Unit<Vector3<f64>>, angle: f64) -> Self {
        Self::exp(&(axis.into_inner() * angle))
    }

    /// The rotation angle in `[0, π]`.
    pub fn angle(&self) -> f64 {
        let q = self.q.quaternion();
        2.0 * q.imag().norm().atan2(q.w.abs())
    }

    /// The 3×3 rotation matrix.
    pub fn to_matrix(&self) -> Matrix3<f64> {
        self.q.to_rotation_matrix().into_inner()
    }

    /// Accepts `m` as a rotation if `‖mᵀm − I‖_F ≤` [`DEFAULT_TOLERANCE`] and `det m > 0`.
    pub fn from_matrix(m: &Matrix3<f64>) -> Result<Self, ConversionError> {
        Self::from_matrix_with_tolerance(m, DEFAULT_TOLERANCE)
    }

    /// Like [`SO3::from_matrix`] with an explicit orthonormality tolerance. Accepted matrices
    /// are projected onto SO(3) (through a normalized quaternion), so small errors do not leak
    /// into the group element.
    pub fn from_matrix_with_tolerance(
        m: &Matrix3<f64>,
        tolerance: f64,
    ) -> Result<Self, ConversionError> {
        if !m.iter().all(|x| x.is_finite()) {
            return Err(ConversionError::NotFinite);
        }
        let error = (m.transpose() * m - Matrix3::identity()).norm();
        if error > tolerance {
            return Err(ConversionError::NotOrthonormal { error, tolerance });
        }
        let determinant = m.determinant();
        if determinant <= 0.0 {
            return Err(ConversionError::Reflection { determinant });
        }
        Ok(Self::from_matrix_unchecked(m))
    }

    /// Shepperd's method: pick the largest of `w, x, y, z` to divide by, so the conversion never
    /// divides by a small number.
    fn from_matrix_unchecked(m: &Matrix3<f64>) -> Self {
        let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
        let trace = m00 + m11 + m22;
        let (w, x, y, z);
        if trace > 0.0 {
            let s = 2.0 * (1.0 + trace).sqrt();
            w = 0.25 * s;
            x = (m[(2, 1)] - m[(1, 2)]) / s;
            y = (m[(0, 2)] - m[(2, 0)]) / s;
            z = (m[(1, 0)] - m[(0, 1)]) / s;
        } else if m00 > m11 && m00 > m22 {
            let s = 2.0 * (1.0 + m00 - m11 - m22).sqrt();
            w = (m[(2, 1)] - m[(1, 2)]) / s;
            x = 0.25 * s;
            y = (m[(0, 1)] + m[(1, 0)]) / s;
            z = (m[(0, 2)] + m[(2, 0)]) / s;
        } else if m11 > m22 {
            let s = 2.0 * (1.0 + m11 - m00 - m22).sqrt();
            w = (m[(0, 2)] - m[(2, 0)]) / s;
            x = (m[(0, 1)] + m[(1, 0)]) / s;
            y = 0.25 * s;
            z = (m[(1, 2)] + m[(2, 1)]) / s;
        } else {
            let s = 2.0 * (1.0 + m22 - m00 - m11).sqrt();
            w = (m[(1, 0)] - m[(0, 1)]) / s;
            x = (m[(0, 2)] + m[(2, 0)]) / s;
            y = (m[(1, 2)] + m[(2, 1)]) / s;
            z = 0.25 * s;
        }
        Self {
            q: UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z)),
        }
    }

    /// A rotation drawn from the uniform (Haar) distribution on SO(3), by Shoemake's method:
    /// three uniforms mapped to a quaternion uniform on the 3-sphere.
    pub fn random_uniform(rng: &mut dyn Rng) -> Self {
        let u1: f64 = rng.random();
        let u2: f64 = rng.random();
        let u3: f64 = rng.random();
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (s2, c2) = (2.0 * PI * u2).sin_cos();
        let (s3, c3) = (2.0 * PI * u3).sin_cos();
        // Quaternion::new takes (w, i, j, k).
        Self {
            q: UnitQuaternion::new_unchecked(Quaternion::new(b * c3, a * s2, a * c2, b * s3)),
        }
    }

    /// `q = (cos(θ/2), sin(θ/2)/θ · φ)` from precomputed `sin(θ/2)/θ` and `cos(θ/2)`, so SE(3)
    /// can share one `sin_cos` between the rotation and the `V` matrix.
    #[inline]
    pub(crate) fn from_half_angle(phi: &Vector3<f64>, sinc_half: f64, cos_half: f64) -> Self {
        let s = sinc_half;
        Self {
            q: UnitQuaternion::new_unchecked(Quaternion::new(
                cos_half,
                s * phi.x,
                s * phi.y,
                s * phi.z,
            )),
        }
    }

    /// The exponential's Taylor branch (`θ² <` 1e-8), which needs no trigonometry.
    #[inline]
    fn exp_taylor(phi: &Vector3<f64>, t2: f64) -> Self {
        Self::from_half_angle(
            phi,
            0.5 - t2 / 48.0 + t2 * t2 / 3840.0,
            1.0 - t2 / 8.0 + t2 * t2 / 384.0,
        )
    }

    /// The logarithm plus, outside its Taylor branch, `(θ, cot(θ/2))`, which SE(3)'s log reuses
    /// for `V⁻¹` instead of calling trigonometric functions again.
    #[inline]
    pub(crate) fn log_parts(&self) -> (Vector3<f64>, Option<(f64, f64)>) {
        let q = self.q.quaternion();
        // Choose the representative with w ≥ 0 so that θ = 2·atan2(|v|, w) ∈ [0, π]; at w = 0
        // (θ = π) both signs are valid logarithms.
        let (w, v) = if q.w < 0.0 {
            (-q.w, -q.imag())
        } else {
            (q.w, q.imag())
        };
        let n2 = v.norm_squared();
        if n2 < LOG_TAYLOR_N2 {
            // θ/n = 2·atan(n/w)/n ≈ (2/w)(1 − n²/(3w²)); w ≈ 1 here.
            (v * (2.0 / w * (1.0 - n2 / (3.0 * w * w))), None)
        } else {
            let n = n2.sqrt();
            let theta = 2.0 * n.atan2(w);
            (v * (theta / n), Some((theta, w / n)))
        }
    }

    /// `[φ]×`, the so(3) hat of a tangent vector.
    pub fn hat(phi: &Vector3<f64>) -> Matrix3<f64> {
        hat(phi)
    }

    /// Rotates a point (same as [`LieGroup::act`]).
    pub fn act_point(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.q * p.coords)
    }
}

impl LieGroup for SO3 {
    const DOF: usize = 3;
    type Tangent = Vector3<f64>;
    type TangentMatrix = Matrix3<f64>;
    type Target = Vector3<f64>;

    #[inline]
    fn identity() -> Self {
        Self {
            q: UnitQuaternion::identity(),
        }
    }

    #[inline]
    fn exp(phi: &Vector3<f64>) -> Self {
        let t2 = phi.norm_squared();
        if t2 < EXP_TAYLOR_THETA2 {
            Self::exp_taylor(phi, t2)
        } else {
            let theta = t2.sqrt();
            let (sh, ch) = (0.5 * theta).sin_cos();
            Self::from_half_angle(phi, sh / theta, ch)
        }
    }

    #[inline]
    fn log(&self) -> Vector3<f64> {
        self.log_parts().0
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        Self {
            q: self.q * other.q,
        }
    }

    #[inline]
    fn inverse(&self) -> Self {
        Self {
            q: self.q.conjugate(),
        }
    }

    #[inline]
    fn act(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.q * v
    }

    fn adjoint(&self) -> Matrix3<f64> {
        self.to_matrix()
    }

    fn right_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
        left_jacobian(&-phi)
    }

    /// See [`LieGroup::left_jacobian_inverse`] for the behaviour near `θ = 2π`.
    fn right_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
        left_jacobian_inverse(&-phi)
    }

    fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
        left_jacobian(phi)
    }

    /// `I − ½[φ]× + c(θ)[φ]×²` with `c = (1 − (θ/2)cot(θ/2))/θ²`.
    ///
    /// Near `2π`: the Jacobian is singular at `θ = 2πk` (`k ≠ 0`), and `c` grows like
    /// `1/(θ(2π − θ))`, so entries blow up and are `±inf` or ~1e16 at exactly `2π`. Tangents
    /// from [`LieGroup::log`] have `θ ≤ π`, where `c ≤ 1/π²` and everything is well conditioned.
    fn left_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
        left_jacobian_inverse(phi)
    }

    #[inline]
    fn tangent_from_slice(slice: &[f64]) -> Vector3<f64> {
        let s: &[f64; 3] = slice.try_into().expect("SO3 tangent must have length 3");
        Vector3::new(s[0], s[1], s[2])
    }

    #[inline]
    fn tangent_as_slice(tangent: &Vector3<f64>) -> &[f64] {
        tangent.as_slice()
    }

    fn sample_uniform(rng: &mut dyn Rng) -> Self {
        Self::random_uniform(rng)
    }

    fn normalize(&self) -> Self {
        Self {
            q: UnitQuaternion::new_normalize(self.q.into_inner()),
        }
    }
}

impl Mul for SO3 {
    type Output = SO3;
    fn mul(self, rhs: SO3) -> SO3 {
        self.compose(&rhs)
    }
}

impl Mul<Vector3<f64>> for SO3 {
    type Output = Vector3<f64>;
    fn mul(self, rhs: Vector3<f64>) -> Vector3<f64> {
        self.act(&rhs)
    }
}

impl Mul<Point3<f64>> for SO3 {
    type Output = Point3<f64>;
    fn mul(self, rhs: Point3<f64>) -> Point3<f64> {
        self.act_point(&rhs)
    }
}

impl From<UnitQuaternion<f64>> for SO3 {
    fn from(q: UnitQuaternion<f64>) -> Self {
        Self::from_quaternion(q)
    }
}

impl From<SO3> for UnitQuaternion<f64> {
    fn from(r: SO3) -> Self {
        r.to_quaternion()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Series and closed forms must agree where both are accurate, on both sides of the switch;
    /// this catches a wrong series coefficient that the tiny-angle tests could not see.
    #[test]
    fn coefficient_series_match_closed_forms() {
        for &theta in &[0.03_f64, 0.06, 0.0999] {
            let t2 = theta * theta;
            let a = (1.0 - theta.cos()) / t2;
            let b = (theta - theta.sin()) / (t2 * theta);
            let c = 1.0 / t2 - (1.0 + theta.cos()) / (2.0 * theta * theta.sin());
            assert!((coeff_a(t2) - a).abs() < 1e-12 * a, "a at {theta}");
            assert!((coeff_b(t2) - b).abs() < 1e-8 * b, "b at {theta}");
            assert!((coeff_c(t2) - c).abs() < 1e-7 * c, "c at {theta}");
        }
        // Continuity across the switch.
        let lo = JAC_TAYLOR_THETA2 * (1.0 - 1e-13);
        let hi = JAC_TAYLOR_THETA2 * (1.0 + 1e-13);
        for f in [coeff_a, coeff_b, coeff_c] {
            assert!((f(lo) - f(hi)).abs() < 1e-13, "{} vs {}", f(lo), f(hi));
        }
    }

    #[test]
    fn log_at_exactly_pi_is_finite() {
        let axis = Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5));
        let r = SO3::from_quaternion(UnitQuaternion::new_unchecked(Quaternion::new(
            0.0, axis.x, axis.y, axis.z,
        )));
        let v = r.log();
        assert!(v.iter().all(|x| x.is_finite()));
        assert!((v.norm() - PI).abs() < 1e-15);
        assert!((v.normalize() - axis.into_inner()).norm() < 1e-15);
    }
}
