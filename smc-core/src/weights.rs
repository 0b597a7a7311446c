//! Importance weights, always held in log space.
//!
//! [`LogWeights`] is the one type through which weights move in this crate. It is built once from
//! unnormalised log-weights, is immutable afterwards, and carries both the normalised log-weights
//! and the normalised linear weights so that resamplers and diagnostics never redo the
//! log-sum-exp. NaN inputs are treated as `−∞` (the particle is dropped), and a population in
//! which every weight is `−∞` falls back to uniform weights and says so through
//! [`LogWeights::fell_back_to_uniform`], so a degenerate step never panics or produces NaN.

use crate::vexp;

/// Normalised importance weights of a particle population.
#[derive(Debug, Clone, PartialEq)]
pub struct LogWeights {
    /// `log W_i`, normalised so that `Σ exp(log W_i) = 1`.
    log_normalized: Vec<f64>,
    /// `W_i = exp(log W_i)`.
    normalized: Vec<f64>,
    /// `log Σ_i exp(ℓ_i)` of the unnormalised input `ℓ` (−∞ when everything was −∞).
    log_sum: f64,
    /// Number of inputs that were NaN and were replaced by −∞.
    nan_count: usize,
    /// Whether every input was −∞ (or NaN) so that uniform weights were substituted.
    fell_back: bool,
}

impl LogWeights {
    /// Uniform weights `1/n` over `n` particles.
    ///
    /// `n = 0` gives an empty population (a valid value; the engine rejects `N = 0` earlier).
    pub fn uniform(n: usize) -> Self {
        Self::uniform_from_buffers(n, Vec::new(), Vec::new())
    }

    /// As [`LogWeights::uniform`], reusing the buffers of `recycled`.
    pub fn uniform_in(n: usize, recycled: LogWeights) -> Self {
        Self::uniform_from_buffers(n, recycled.log_normalized, recycled.normalized)
    }

    /// Normalises unnormalised log-weights `ℓ_i` with a max shift, so no term overflows.
    pub fn from_log_unnormalized(log_w: &[f64]) -> Self {
        Self::from_log_unnormalized_in(log_w, Self::uniform(0))
    }

    /// As [`LogWeights::from_log_unnormalized`], reusing the buffers of `recycled` so that a loop
    /// that reweights every step does not allocate.
    pub fn from_log_unnormalized_in(log_w: &[f64], recycled: LogWeights) -> Self {
        let LogWeights {
            mut log_normalized,
            mut normalized,
            ..
        } = recycled;
        log_normalized.clear();
        normalized.clear();
        // Three passes, each branch-free and vectorised: max and NaN count (read only), exp and
        // sum (`vexp`: glibc's `exp`, bit for bit, several lanes at a time), then the scaling.
        // The sum runs in index order, so the weights are bit-identical to a plain loop's.
        let (max, nan_count) = max_and_nan_count(log_w);
        if max == f64::NEG_INFINITY || log_w.is_empty() {
            let mut w = Self::uniform_from_buffers(log_w.len(), log_normalized, normalized);
            w.nan_count = nan_count;
            w.fell_back = !log_w.is_empty();
            return w;
        }
        if max == f64::INFINITY {
            // +∞ weights dominate everything else: share the mass among them alone.
            let k = log_w.iter().filter(|l| **l == f64::INFINITY).count() as f64;
            for &l in log_w {
                let top = l == f64::INFINITY;
                normalized.push(if top { 1.0 / k } else { 0.0 });
                log_normalized.push(if top { -k.ln() } else { f64::NEG_INFINITY });
            }
            return Self {
                log_normalized,
                normalized,
                log_sum: f64::INFINITY,
                nan_count,
                fell_back: false,
            };
        }
        let sum = vexp::exp_shifted_sum(log_w, max, &mut normalized);
        let log_sum_shift = sum.ln();
        let inv = 1.0 / sum;
        for w in normalized.iter_mut() {
            *w *= inv;
        }
        // Subtract max and log-sum separately: their sum can be large, and l − (max + ls)
        // would lose the digits that l − max keeps.
        log_normalized.extend(
            log_w
                .iter()
                .map(|&l| (if l.is_nan() { f64::NEG_INFINITY } else { l } - max) - log_sum_shift),
        );
        Self {
            log_normalized,
            normalized,
            log_sum: max + log_sum_shift,
            nan_count,
            fell_back: false,
        }
    }

    fn uniform_from_buffers(
        n: usize,
        mut log_normalized: Vec<f64>,
        mut normalized: Vec<f64>,
    ) -> Self {
        log_normalized.clear();
        normalized.clear();
        if n > 0 {
            let lw = -(n as f64).ln();
            log_normalized.resize(n, lw);
            normalized.resize(n, 1.0 / n as f64);
        }
        Self {
            log_normalized,
            normalized,
            log_sum: f64::NEG_INFINITY,
            nan_count: 0,
            fell_back: false,
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.normalized.len()
    }

    /// Whether the population is empty.
    pub fn is_empty(&self) -> bool {
        self.normalized.is_empty()
    }

    /// Normalised log-weights `log W_i`.
    pub fn log_normalized(&self) -> &[f64] {
        &self.log_normalized
    }

    /// Normalised linear weights `W_i`, summing to one.
    pub fn normalized(&self) -> &[f64] {
        &self.normalized
    }

    /// `log Σ_i exp(ℓ_i)` of the unnormalised input: the quantity a normalising-constant estimate
    /// accumulates. `−∞` when every input was `−∞`, and for [`LogWeights::uniform`].
    pub fn log_sum(&self) -> f64 {
        self.log_sum
    }

    /// Effective sample size `1 / Σ W_i²`, in `[1, N]` for a non-empty population.
    pub fn ess(&self) -> f64 {
        let s: f64 = self.normalized.iter().map(|w| w * w).sum();
        if s > 0.0 {
            (1.0 / s).clamp(1.0, self.len() as f64)
        } else {
            0.0
        }
    }

    /// How many inputs were NaN (each was treated as `−∞`).
    pub fn nan_count(&self) -> usize {
        self.nan_count
    }

    /// Whether every input was `−∞` or NaN and uniform weights were substituted.
    pub fn fell_back_to_uniform(&self) -> bool {
        self.fell_back
    }

    /// Weighted mean `Σ W_i f_i` of per-particle values.
    pub fn weighted_mean(&self, values: impl IntoIterator<Item = f64>) -> f64 {
        self.normalized.iter().zip(values).map(|(w, v)| w * v).sum()
    }
}

/// The largest non-NaN value of `x` (−∞ if none) and the number of NaNs, in four interleaved
/// lanes so the pass vectorises. The maximum is the same value a sequential scan finds; only the
/// sign of a zero maximum could depend on the order, so that case is rescanned in order.
fn max_and_nan_count(x: &[f64]) -> (f64, usize) {
    let mut lanes = [f64::NEG_INFINITY; 4];
    let mut nans = [0usize; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            lanes[k] = if c[k] > lanes[k] { c[k] } else { lanes[k] };
            nans[k] += c[k].is_nan() as usize;
        }
    }
    let mut max = lanes[0];
    for m in &lanes[1..] {
        max = if *m > max { *m } else { max };
    }
    let mut nan_count: usize = nans.iter().sum();
    for &l in chunks.remainder() {
        max = if l > max { l } else { max };
        nan_count += l.is_nan() as usize;
    }
    if max == 0.0 {
        max = f64::NEG_INFINITY;
        for &l in x {
            max = if l > max { l } else { max };
        }
    }
    (max, nan_count)
}

/// `log Σ exp(x_i)` with a max shift; `−∞` for an empty slice or all `−∞`.
pub fn log_sum_exp(x: &[f64]) -> f64 {
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        return max;
    }
    max + x.iter().map(|v| (v - max).exp()).sum::<f64>().ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalises_with_max_shift() {
        // Values that overflow exp() unless shifted.
        let w = LogWeights::from_log_unnormalized(&[1000.0, 1000.0 + 2f64.ln()]);
        assert!((w.normalized()[0] - 1.0 / 3.0).abs() < 1e-12);
        assert!((w.normalized()[1] - 2.0 / 3.0).abs() < 1e-12);
        assert!((w.log_sum() - (1000.0 + 3f64.ln())).abs() < 1e-12);
        let s: f64 = w.normalized().iter().sum();
        assert!((s - 1.0).abs() < 1e-15);
        for (l, p) in w.log_normalized().iter().zip(w.normalized()) {
            assert!((l.exp() - p).abs() < 1e-15);
        }
    }

    #[test]
    fn nan_is_dropped_and_counted() {
        let w = LogWeights::from_log_unnormalized(&[0.0, f64::NAN, 0.0]);
        assert_eq!(w.nan_count(), 1);
        assert_eq!(w.normalized(), &[0.5, 0.0, 0.5]);
        assert!(!w.fell_back_to_uniform());
    }

    #[test]
    fn all_negative_infinity_falls_back_to_uniform() {
        let w =
            LogWeights::from_log_unnormalized(&[f64::NEG_INFINITY, f64::NAN, f64::NEG_INFINITY]);
        assert!(w.fell_back_to_uniform());
        assert_eq!(w.nan_count(), 1);
        for p in w.normalized() {
            assert!((p - 1.0 / 3.0).abs() < 1e-15);
        }
        assert_eq!(w.log_sum(), f64::NEG_INFINITY);
        assert!((w.ess() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn positive_infinity_takes_all_mass() {
        let w = LogWeights::from_log_unnormalized(&[0.0, f64::INFINITY, 5.0, f64::INFINITY]);
        assert_eq!(w.normalized(), &[0.0, 0.5, 0.0, 0.5]);
        assert_eq!(w.log_sum(), f64::INFINITY);
    }

    #[test]
    fn ess_bounds() {
        let w = LogWeights::uniform(10);
        assert!((w.ess() - 10.0).abs() < 1e-9);
        let w = LogWeights::from_log_unnormalized(&[0.0, f64::NEG_INFINITY, f64::NEG_INFINITY]);
        assert!((w.ess() - 1.0).abs() < 1e-12);
        let w = LogWeights::from_log_unnormalized(&[0.0, 3f64.ln()]);
        // W = (1/4, 3/4): ESS = 1 / (1/16 + 9/16) = 1.6.
        assert!((w.ess() - 1.6).abs() < 1e-12);
    }

    #[test]
    fn recycling_gives_the_same_answer() {
        let a = LogWeights::from_log_unnormalized(&[0.1, -3.0, 2.0]);
        let b = LogWeights::from_log_unnormalized_in(&[0.1, -3.0, 2.0], LogWeights::uniform(17));
        assert_eq!(a, b);
    }

    #[test]
    fn log_sum_exp_matches_naive() {
        let x = [0.3, -1.2, 2.5];
        let naive = x.iter().map(|v: &f64| v.exp()).sum::<f64>().ln();
        assert!((log_sum_exp(&x) - naive).abs() < 1e-14);
        assert_eq!(log_sum_exp(&[]), f64::NEG_INFINITY);
    }
}
