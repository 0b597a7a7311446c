//! The rigid-motion group SE(3) with tangent order `[ρ (translation), φ (rotation)]`.

use std::ops::Mul;

use nalgebra::{
    Isometry3, Matrix3, Matrix4, Matrix6, Point3, RowVector4, Translation3, Vector3, Vector6,
};
use rand::{Rng, RngExt};

use crate::error::{ConversionError, DEFAULT_TOLERANCE};
use crate::lie::LieGroup;
use crate::so3::{
    self, JAC_TAYLOR_THETA2, SO3, coeff_a, coeff_b, coeff_c, hat, left_jacobian_inverse,
};

/// A rigid motion `p ↦ R·p + t`: an element of SE(3).
///
/// The fields are public because any (rotation, translation) pair is a valid element; the
/// rotation carries its own invariant. The exponential coordinates are `ξ = [ρ, φ]` and
/// `Exp(ξ) = (Exp(φ), V(φ)·ρ)` with `V = Jl_SO3(φ)`, so `ρ` is *not* the translation unless
/// `φ = 0` (that decoupled chart is [`crate::R3xSO3`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct SE3 {
    /// The rotation `R`.
    pub rotation: SO3,
    /// The translation `t`, applied after the rotation.
    pub translation: Vector3<f64>,
}

/// Splits `[ρ, φ]` into its translational and rotational parts.
#[inline]
pub fn split_tangent(xi: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        xi.fixed_rows::<3>(0).into_owned(),
        xi.fixed_rows::<3>(3).into_owned(),
    )
}

/// Joins translational and rotational parts into `[ρ, φ]`.
#[inline]
pub fn join_tangent(rho: &Vector3<f64>, phi: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(rho.x, rho.y, rho.z, phi.x, phi.y, phi.z)
}

/// `(θ²/2 + cos θ − 1)/θ⁴`, written with `cos θ − 1 = −2 sin²(θ/2)` to lose fewer digits.
fn coeff_d(theta2: f64) -> f64 {
    if theta2 < JAC_TAYLOR_THETA2 {
        let t2 = theta2;
        1.0 / 24.0 - t2 / 720.0 + t2 * t2 / 40320.0 - t2 * t2 * t2 / 3_628_800.0
    } else {
        let s = (0.5 * theta2.sqrt()).sin();
        (0.5 * theta2 - 2.0 * s * s) / (theta2 * theta2)
    }
}

/// `(2θ − 3 sin θ + θ cos θ)/(2θ⁵)`.
fn coeff_e(theta2: f64) -> f64 {
    if theta2 < JAC_TAYLOR_THETA2 {
        let t2 = theta2;
        1.0 / 120.0 - t2 / 2520.0 + t2 * t2 / 120_960.0 - t2 * t2 * t2 / 9_979_200.0
    } else {
        let theta = theta2.sqrt();
        let (s, c) = theta.sin_cos();
        (2.0 * theta - 3.0 * s + theta * c) / (2.0 * theta2 * theta2 * theta)
    }
}

/// The coupling block `Q(ρ, φ)` of the SE(3) left Jacobian (Barfoot, *State Estimation for
/// Robotics*, eq. 7.86): the derivative of the translation of `Exp` with respect to `φ`.
fn q_block(rho: &Vector3<f64>, phi: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = phi.norm_squared();
    let p = hat(phi);
    let r = hat(rho);
    let pr = p * r;
    let rp = r * p;
    let prp = pr * p;
    let pp = p * p;
    r * 0.5
        + (pr + rp + prp) * coeff_b(t2)
        + (pp * r + r * pp - prp * 3.0) * coeff_d(t2)
        + (prp * p + p * prp) * coeff_e(t2)
}

/// Assembles `[[a, b], [0, d]]` from 3×3 blocks.
fn upper_block(a: &Matrix3<f64>, b: &Matrix3<f64>, d: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(b);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(d);
    m
}

impl SE3 {
    /// An element from its rotation and translation.
    pub fn new(rotation: SO3, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vector3<f64>) -> Self {
        Self::new(SO3::identity(), translation)
    }

    /// A pure rotation about the origin.
    pub fn from_rotation(rotation: SO3) -> Self {
        Self::new(rotation, Vector3::zeros())
    }

    /// The 4×4 homogeneous matrix `[[R, t], [0, 1]]`.
    pub fn to_matrix4(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.rotation.to_matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// Accepts a homogeneous matrix with a rotation block (see [`SO3::from_matrix`]) and last
    /// row `[0, 0, 0, 1]`, both within [`DEFAULT_TOLERANCE`].
    pub fn from_matrix4(m: &Matrix4<f64>) -> Result<Self, ConversionError> {
        Self::from_matrix4_with_tolerance(m, DEFAULT_TOLERANCE)
    }

    /// Like [`SE3::from_matrix4`] with an explicit tolerance (used for both checks).
    pub fn from_matrix4_with_tolerance(
        m: &Matrix4<f64>,
        tolerance: f64,
    ) -> Result<Self, ConversionError> {
        if !m.iter().all(|x| x.is_finite()) {
            return Err(ConversionError::NotFinite);
        }
        let last: RowVector4<f64> = m.fixed_view::<1, 4>(3, 0).into_owned();
        let deviation = (last - RowVector4::new(0.0, 0.0, 0.0, 1.0)).amax();
        if deviation > tolerance {
            return Err(ConversionError::NotHomogeneous {
                last_row: [last[0], last[1], last[2], last[3]],
                tolerance,
            });
        }
        let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let rotation = SO3::from_matrix_with_tolerance(&r, tolerance)?;
        Ok(Self::new(rotation, m.fixed_view::<3, 1>(0, 3).into_owned()))
    }

    /// Converts to nalgebra's rigid-motion type (lossless).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.translation),
            self.rotation.to_quaternion(),
        )
    }

    /// Converts from nalgebra's rigid-motion type (lossless, cannot fail).
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        Self::new(SO3::from_quaternion(iso.rotation), iso.translation.vector)
    }

    /// `hat(ξ) = [[φ^, ρ], [0, 0]]`, the se(3) matrix of `ξ = [ρ, φ]`.
    pub fn hat(xi: &Vector6<f64>) -> Matrix4<f64> {
        let (rho, phi) = split_tangent(xi);
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&hat(&phi));
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&rho);
        m
    }

    /// Applies the motion to a point (same as [`LieGroup::act`]).
    pub fn act_point(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.act(&p.coords))
    }
}

impl LieGroup for SE3 {
    const DOF: usize = 6;
    type Tangent = Vector6<f64>;
    type TangentMatrix = Matrix6<f64>;
    type Target = Vector3<f64>;

    #[inline]
    fn identity() -> Self {
        Self::new(SO3::identity(), Vector3::zeros())
    }

    #[inline]
    fn exp(xi: &Vector6<f64>) -> Self {
        let (rho, phi) = split_tangent(xi);
        let t2 = phi.norm_squared();
        // One sin_cos serves both the rotation and V(φ) = I + a[φ]× + b[φ]×².
        let (rotation, a, b) = if t2 < JAC_TAYLOR_THETA2 {
            (SO3::exp(&phi), coeff_a(t2), coeff_b(t2))
        } else {
            let theta = t2.sqrt();
            let (sh, ch) = (0.5 * theta).sin_cos();
            (
                SO3::from_half_angle(&phi, sh / theta, ch),
                2.0 * sh * sh / t2,
                (theta - 2.0 * sh * ch) / (t2 * theta),
            )
        };
        // t = V(φ)·ρ with cross products instead of a 3×3 matrix.
        let pr = phi.cross(&rho);
        let translation = rho + pr * a + phi.cross(&pr) * b;
        Self::new(rotation, translation)
    }

    #[inline]
    fn log(&self) -> Vector6<f64> {
        let (phi, half) = self.rotation.log_parts();
        let t2 = phi.norm_squared();
        // ρ = V⁻¹(φ)·t = t − ½ φ×t + c φ×(φ×t), with c = (1 − (θ/2)cot(θ/2))/θ²; outside the
        // series range cot(θ/2) = w/|v| comes from the quaternion for free.
        let c = match half {
            Some((theta, cot_half)) if t2 >= JAC_TAYLOR_THETA2 => {
                (1.0 - 0.5 * theta * cot_half) / t2
            }
            _ => coeff_c(t2),
        };
        let t = &self.translation;
        let pt = phi.cross(t);
        let rho = t - pt * 0.5 + phi.cross(&pt) * c;
        join_tangent(&rho, &phi)
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        Self::new(
            self.rotation.compose(&other.rotation),
            self.rotation.act(&other.translation) + self.translation,
        )
    }

    #[inline]
    fn inverse(&self) -> Self {
        let r_inv = self.rotation.inverse();
        Self::new(r_inv, -r_inv.act(&self.translation))
    }

    /// `R·p + t`: the vector holds a point's coordinates. (There is deliberately no
    /// `SE3 * Vector3` operator: nalgebra's `Isometry3 * Vector3` rotates without translating,
    /// and the same expression must not mean two things; use `SE3 * Point3`.)
    #[inline]
    fn act(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.act(p) + self.translation
    }

    /// `[[R, [t]×R], [0, R]]` in the `[ρ, φ]` order.
    fn adjoint(&self) -> Matrix6<f64> {
        let r = self.rotation.to_matrix();
        upper_block(&r, &(hat(&self.translation) * r), &r)
    }

    fn right_jacobian(xi: &Vector6<f64>) -> Matrix6<f64> {
        Self::left_jacobian(&-xi)
    }

    fn right_jacobian_inverse(xi: &Vector6<f64>) -> Matrix6<f64> {
        Self::left_jacobian_inverse(&-xi)
    }

    /// `[[Jl(φ), Q(ρ, φ)], [0, Jl(φ)]]` with the SO(3) left Jacobian on the diagonal.
    fn left_jacobian(xi: &Vector6<f64>) -> Matrix6<f64> {
        let (rho, phi) = split_tangent(xi);
        let j = so3::left_jacobian(&phi);
        upper_block(&j, &q_block(&rho, &phi), &j)
    }

    /// `[[Jl⁻¹, −Jl⁻¹ Q Jl⁻¹], [0, Jl⁻¹]]`: block inversion of the left Jacobian. Inherits the
    /// SO(3) inverse's singularity at rotation angles `2πk`, `k ≠ 0`.
    fn left_jacobian_inverse(xi: &Vector6<f64>) -> Matrix6<f64> {
        let (rho, phi) = split_tangent(xi);
        let ji = left_jacobian_inverse(&phi);
        let q = q_block(&rho, &phi);
        upper_block(&ji, &(-(ji * q * ji)), &ji)
    }

    #[inline]
    fn tangent_from_slice(slice: &[f64]) -> Vector6<f64> {
        // Fixed-size conversion: nalgebra's from_column_slice goes through a generic iterator
        // and was measured to cost more than the exponential itself.
        let s: &[f64; 6] = slice.try_into().expect("SE3 tangent must have length 6");
        Vector6::new(s[0], s[1], s[2], s[3], s[4], s[5])
    }

    #[inline]
    fn tangent_as_slice(tangent: &Vector6<f64>) -> &[f64] {
        tangent.as_slice()
    }

    /// Uniform rotation and translation uniform in the cube `[−1, 1]³` (SE(3) has no uniform
    /// distribution; the unit cube matches jaxlie and suits tests).
    fn sample_uniform(rng: &mut dyn Rng) -> Self {
        let rotation = SO3::random_uniform(rng);
        let mut u = || 2.0 * rng.random::<f64>() - 1.0;
        let translation = Vector3::new(u(), u(), u());
        Self::new(rotation, translation)
    }

    fn normalize(&self) -> Self {
        Self::new(self.rotation.normalize(), self.translation)
    }
}

impl Mul for SE3 {
    type Output = SE3;
    fn mul(self, rhs: SE3) -> SE3 {
        self.compose(&rhs)
    }
}

impl Mul<Point3<f64>> for SE3 {
    type Output = Point3<f64>;
    fn mul(self, rhs: Point3<f64>) -> Point3<f64> {
        self.act_point(&rhs)
    }
}

impl From<Isometry3<f64>> for SE3 {
    fn from(iso: Isometry3<f64>) -> Self {
        Self::from_isometry(&iso)
    }
}

impl From<SE3> for Isometry3<f64> {
    fn from(x: SE3) -> Self {
        x.to_isometry()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn q_coefficient_series_match_closed_forms() {
        for &theta in &[0.05_f64, 0.08, 0.0999] {
            let t2 = theta * theta;
            let d = (t2 / 2.0 + theta.cos() - 1.0) / (t2 * t2);
            let e =
                (2.0 * theta - 3.0 * theta.sin() + theta * theta.cos()) / (2.0 * t2 * t2 * theta);
            assert!((coeff_d(t2) - d).abs() < 1e-6 * d, "d at {theta}");
            assert!((coeff_e(t2) - e).abs() < 1e-5 * e, "e at {theta}");
        }
        let lo = JAC_TAYLOR_THETA2 * (1.0 - 1e-13);
        let hi = JAC_TAYLOR_THETA2 * (1.0 + 1e-13);
        assert!((coeff_d(lo) - coeff_d(hi)).abs() < 1e-11);
        assert!((coeff_e(lo) - coeff_e(hi)).abs() < 1e-9);
    }
}
