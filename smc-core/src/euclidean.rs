//! Flat spaces for plain arrays and vectors, so that a model whose state is `[f32; 8]` or
//! `Vec<f64>` gets the rejuvenation move of Eq. 9 without writing a [`Manifold`].
//!
//! `retract(x, v) = x + v` and `local(x, y) = y − x`, coordinate by coordinate, computed in `f64`
//! (the tangent type of every [`Manifold`]) and rounded back to the coordinate type. For `f32`
//! points `local` is exact (the difference of two `f32` is an `f64` without rounding in any
//! practical range), so `retract(x, local(x, y)) == y` holds bit for bit; for `f64` it holds up
//! to one rounding per coordinate.
//!
//! (The `manifolds` crate has a `Euclidean<N>` over nalgebra vectors; this one is for states
//! that are plain Rust arrays, and lives here so a model needs no other crate.)

use std::fmt;
use std::marker::PhantomData;

use crate::manifold::Manifold;

/// A coordinate type of a flat space: `f32` or `f64`.
pub trait Coordinate: Copy + Send + Sync + fmt::Debug + 'static {
    /// The value as `f64` (exact for `f32` and `f64`).
    fn to_f64(self) -> f64;
    /// The nearest value to `v`.
    fn from_f64(v: f64) -> Self;
}

impl Coordinate for f64 {
    fn to_f64(self) -> f64 {
        self
    }
    fn from_f64(v: f64) -> Self {
        v
    }
}

impl Coordinate for f32 {
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn from_f64(v: f64) -> Self {
        v as f32
    }
}

/// The flat space `R^D` whose points are arrays `[T; D]` (`T` is `f64` unless given):
/// `Euclidean::<8, f32>::new()` for `[f32; 8]`, `Euclidean::<3>::new()` for `[f64; 3]`.
pub struct Euclidean<const D: usize, T = f64>(PhantomData<fn() -> T>);

impl<const D: usize, T> Euclidean<D, T> {
    /// The space `R^D`.
    pub const fn new() -> Self {
        Euclidean(PhantomData)
    }
}

impl<const D: usize, T> Default for Euclidean<D, T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize, T> Clone for Euclidean<D, T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<const D: usize, T> Copy for Euclidean<D, T> {}

impl<const D: usize, T> fmt::Debug for Euclidean<D, T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Euclidean<{D}, {}>", std::any::type_name::<T>())
    }
}

impl<const D: usize, T: Coordinate> Manifold for Euclidean<D, T> {
    type Point = [T; D];

    fn tangent_dim(&self) -> usize {
        D
    }

    fn retract(&self, x: &[T; D], v: &[f64]) -> [T; D] {
        debug_assert_eq!(v.len(), D);
        let mut y = *x;
        add(&mut y, v);
        y
    }

    fn local(&self, x: &[T; D], y: &[T; D], out: &mut [f64]) {
        debug_assert_eq!(out.len(), D);
        subtract(x, y, out);
    }
}

/// The flat space `R^d` whose points are `Vec<T>` of length `dim` (`T` is `f64` unless given),
/// for a dimension known only at run time.
pub struct EuclideanVec<T = f64> {
    dim: usize,
    coordinate: PhantomData<fn() -> T>,
}

impl<T> EuclideanVec<T> {
    /// The space `R^dim`.
    pub const fn new(dim: usize) -> Self {
        EuclideanVec {
            dim,
            coordinate: PhantomData,
        }
    }

    /// The dimension `d`.
    pub fn dim(&self) -> usize {
        self.dim
    }
}

impl<T> Clone for EuclideanVec<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for EuclideanVec<T> {}

impl<T> fmt::Debug for EuclideanVec<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "EuclideanVec<{}>({})",
            std::any::type_name::<T>(),
            self.dim
        )
    }
}

impl<T: Coordinate> Manifold for EuclideanVec<T> {
    type Point = Vec<T>;

    fn tangent_dim(&self) -> usize {
        self.dim
    }

    fn retract(&self, x: &Vec<T>, v: &[f64]) -> Vec<T> {
        debug_assert_eq!(x.len(), self.dim);
        debug_assert_eq!(v.len(), self.dim);
        let mut y = x.clone();
        add(&mut y, v);
        y
    }

    fn local(&self, x: &Vec<T>, y: &Vec<T>, out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.dim);
        debug_assert_eq!(y.len(), self.dim);
        debug_assert_eq!(out.len(), self.dim);
        subtract(x, y, out);
    }
}

/// `y ← y + v`, coordinate by coordinate.
fn add<T: Coordinate>(y: &mut [T], v: &[f64]) {
    for (yi, vi) in y.iter_mut().zip(v) {
        *yi = T::from_f64(yi.to_f64() + vi);
    }
}

/// `out ← y − x`, coordinate by coordinate.
fn subtract<T: Coordinate>(x: &[T], y: &[T], out: &mut [f64]) {
    for ((o, xi), yi) in out.iter_mut().zip(x).zip(y) {
        *o = yi.to_f64() - xi.to_f64();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn debug_names_the_space() {
        assert_eq!(
            format!("{:?}", Euclidean::<8, f32>::new()),
            "Euclidean<8, f32>"
        );
        assert_eq!(
            format!("{:?}", EuclideanVec::<f64>::new(3)),
            "EuclideanVec<f64>(3)"
        );
    }
}
