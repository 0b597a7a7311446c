//! The flat spaces for plain arrays and vectors satisfy the manifold axioms: `local(x, x) = 0`,
//! `retract(x, local(x, y)) = y` (exactly for `f32`, to one rounding for `f64`),
//! `local(x, retract(x, v)) = v` and `retract(x, 0) = x`; and they work as the rejuvenation move.

use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::{Euclidean, EuclideanVec, Manifold};

/// `|a − b| ≤ 4 ulp` of `scale` (the largest coordinate involved: `x + (y − x)` rounds at the
/// magnitude of `x`, not of `y`), with a floor of 1 for values near zero.
fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * scale.max(1.0)
}

/// The largest magnitude among the coordinates of `x` and `y`.
fn scale(x: &[f64], y: &[f64]) -> f64 {
    x.iter().chain(y).fold(0.0, |m, v| m.max(v.abs()))
}

proptest! {
    #[test]
    fn f64_arrays(x in prop::array::uniform3(-1e3..1e3f64), y in prop::array::uniform3(-1e3..1e3f64)) {
        let m = Euclidean::<3>::new();
        prop_assert_eq!(m.tangent_dim(), 3);
        let mut v = [1.0; 3];
        m.local(&x, &x, &mut v);
        prop_assert_eq!(v, [0.0; 3]);
        m.local(&x, &y, &mut v);
        let back = m.retract(&x, &v);
        let s = scale(&x, &y);
        prop_assert!(back.iter().zip(&y).all(|(a, b)| close(*a, *b, s)), "{:?} vs {:?}", back, y);
        prop_assert_eq!(m.retract(&x, &[0.0; 3]), x);
        let moved = m.retract(&x, &y);
        let mut w = [0.0; 3];
        m.local(&x, &moved, &mut w);
        prop_assert!(w.iter().zip(&y).all(|(a, b)| (a - b).abs() <= 1e-9 * b.abs().max(1.0)));
    }

    #[test]
    fn f32_arrays_round_trip_exactly(x in prop::array::uniform8(-1e4..1e4f32), y in prop::array::uniform8(-1e4..1e4f32)) {
        let m = Euclidean::<8, f32>::new();
        prop_assert_eq!(m.tangent_dim(), 8);
        let mut v = [1.0; 8];
        m.local(&x, &x, &mut v);
        prop_assert_eq!(v, [0.0; 8]);
        m.local(&x, &y, &mut v);
        prop_assert_eq!(m.retract(&x, &v), y);
        prop_assert_eq!(m.retract(&x, &[0.0; 8]), x);
    }

    #[test]
    fn vectors(x in prop::collection::vec(-1e3..1e3f64, 5), y in prop::collection::vec(-1e3..1e3f64, 5)) {
        let m = EuclideanVec::<f64>::new(5);
        prop_assert_eq!(m.tangent_dim(), 5);
        let mut v = vec![1.0; 5];
        m.local(&x, &x, &mut v);
        prop_assert!(v.iter().all(|vi| *vi == 0.0));
        m.local(&x, &y, &mut v);
        let back = m.retract(&x, &v);
        let s = scale(&x, &y);
        prop_assert!(back.iter().zip(&y).all(|(a, b)| close(*a, *b, s)));
        let xf: Vec<f32> = x.iter().map(|v| *v as f32).collect();
        let yf: Vec<f32> = y.iter().map(|v| *v as f32).collect();
        let mf = EuclideanVec::<f32>::new(5);
        mf.local(&xf, &yf, &mut v);
        prop_assert_eq!(mf.retract(&xf, &v), yf);
    }
}

#[test]
fn perturbation_moves_every_coordinate_by_the_requested_spread() {
    let m = Euclidean::<4, f32>::new();
    let mut rng = StdRng::seed_from_u64(0);
    let x = [1.0f32, -2.0, 0.5, 3.0];
    let n = 20_000;
    let mut sum_sq = [0.0f64; 4];
    let mut v = [0.0; 4];
    for _ in 0..n {
        let y = m.perturb(&x, 0.1, &mut rng);
        m.local(&x, &y, &mut v);
        for (s, vi) in sum_sq.iter_mut().zip(&v) {
            *s += vi * vi;
        }
    }
    // The sample variance of 20 000 normal draws is within 5 % of 0.01 far beyond 5 sigma
    // (its relative standard error is √(2/n) = 1 %).
    for s in sum_sq {
        let var = s / n as f64;
        assert!((var / 0.01 - 1.0).abs() < 0.05, "variance {var}");
    }
}
