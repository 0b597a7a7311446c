//! Errors for conversions from unconstrained representations (matrices) into group elements.

use std::fmt;

/// Default tolerance for accepting a matrix as a rotation or rigid transform.
///
/// Loose enough for matrices that went through `f32` (network outputs and file formats carry
/// about 1e-7 of error per entry, so `‖mᵀm − I‖_F` reaches a few 1e-7 and, in the tails, 1e-6:
/// hence a tenfold margin above that), tight enough to reject anything that is not meant to be
/// a rotation. Use the `*_with_tolerance` constructors to choose another value.
pub const DEFAULT_TOLERANCE: f64 = 1e-5;

/// Why a matrix could not be turned into a group element.
#[derive(Clone, Debug, PartialEq)]
pub enum ConversionError {
    /// Some entry is NaN or infinite.
    NotFinite,
    /// `‖RᵀR − I‖_F` exceeds the tolerance: the matrix is not orthonormal.
    NotOrthonormal {
        /// The measured Frobenius norm of `RᵀR − I`.
        error: f64,
        /// The tolerance it was compared against.
        tolerance: f64,
    },
    /// The matrix is orthonormal but has determinant −1 (a reflection, not a rotation).
    Reflection {
        /// The measured determinant.
        determinant: f64,
    },
    /// The last row of a homogeneous transform is not `[0, 0, 0, 1]` within tolerance.
    NotHomogeneous {
        /// The last row as found.
        last_row: [f64; 4],
        /// The tolerance it was compared against.
        tolerance: f64,
    },
}

impl fmt::Display for ConversionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => write!(f, "matrix has a NaN or infinite entry"),
            Self::NotOrthonormal { error, tolerance } => write!(
                f,
                "matrix is not a rotation: ‖RᵀR − I‖_F = {error:e} exceeds tolerance {tolerance:e}"
            ),
            Self::Reflection { determinant } => write!(
                f,
                "matrix is a reflection, not a rotation: determinant {determinant} (expected +1)"
            ),
            Self::NotHomogeneous {
                last_row,
                tolerance,
            } => write!(
                f,
                "last row of homogeneous transform is {last_row:?}, expected [0, 0, 0, 1] \
                 within {tolerance:e}"
            ),
        }
    }
}

impl std::error::Error for ConversionError {}
