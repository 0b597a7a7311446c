//! Properties of `LogWeights` and the resamplers over arbitrary inputs, NaN and infinities
//! included: nothing panics, nothing NaN comes out, weights are normalised, ESS ∈ [1, N], and
//! every scheme returns `n` indices of particles with positive weight.

use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::{LogWeights, Resampler, Scheme};

fn log_weight() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -50.0..50.0f64,
        1 => Just(f64::NEG_INFINITY),
        1 => Just(f64::NAN),
        1 => -1e300..1e300f64,
    ]
}

proptest! {
    #[test]
    fn weights_are_normalised_and_finite(raw in prop::collection::vec(log_weight(), 1..200)) {
        let w = LogWeights::from_log_unnormalized(&raw);
        prop_assert_eq!(w.len(), raw.len());
        let sum: f64 = w.normalized().iter().sum();
        prop_assert!((sum - 1.0).abs() < 1e-9, "sum {}", sum);
        prop_assert!(w.normalized().iter().all(|p| p.is_finite() && *p >= 0.0));
        prop_assert!(w.log_normalized().iter().all(|l| !l.is_nan() && *l <= 1e-12));
        let ess = w.ess();
        prop_assert!((1.0..=raw.len() as f64 + 1e-9).contains(&ess), "ESS {}", ess);
        prop_assert_eq!(w.nan_count(), raw.iter().filter(|x| x.is_nan()).count());
        let all_dead = raw.iter().all(|x| x.is_nan() || *x == f64::NEG_INFINITY);
        prop_assert_eq!(w.fell_back_to_uniform(), all_dead);
    }

    #[test]
    fn resamplers_return_n_live_indices(raw in prop::collection::vec(log_weight(), 1..100), n in 0usize..300, seed in 0u64..1000) {
        let w = LogWeights::from_log_unnormalized(&raw);
        let mut rng = StdRng::seed_from_u64(seed);
        let mut anc = Vec::new();
        for scheme in Scheme::ALL {
            scheme.resample(&w, n, &mut rng, &mut anc);
            prop_assert_eq!(anc.len(), n, "{}", scheme);
            for &a in &anc {
                prop_assert!(a < raw.len());
                prop_assert!(w.normalized()[a] > 0.0, "{} picked zero-weight particle {}", scheme, a);
            }
        }
    }
}
