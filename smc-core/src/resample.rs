//! Resampling schemes: each is one short O(N) function with the same signature,
//!
//! ```text
//! fn scheme(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>)
//! ```
//!
//! which clears `ancestors` and fills it with `n` ancestor indices drawn so that particle `i` has
//! `n · W_i` offspring in expectation. Offspring order carries no meaning. The functions work from
//! the normalised weights that [`LogWeights`] computed once with a max shift, so they never see an
//! overflow, and they do not allocate beyond growing `ancestors`.

use std::fmt;
use std::str::FromStr;

use rand::{Rng, RngExt};

use crate::weights::LogWeights;

/// A resampling scheme usable by the engine.
///
/// Implemented by [`Scheme`] and by any function or closure with the common signature, so a user
/// scheme plugs in without a new type.
pub trait Resampler: Send + Sync {
    /// Clears `ancestors` and fills it with `n` indices into the population of `weights`.
    fn resample(
        &self,
        weights: &LogWeights,
        n: usize,
        rng: &mut dyn Rng,
        ancestors: &mut Vec<usize>,
    );
}

impl<F> Resampler for F
where
    F: Fn(&LogWeights, usize, &mut dyn Rng, &mut Vec<usize>) + Send + Sync,
{
    fn resample(
        &self,
        weights: &LogWeights,
        n: usize,
        rng: &mut dyn Rng,
        ancestors: &mut Vec<usize>,
    ) {
        self(weights, n, rng, ancestors)
    }
}

/// The built-in schemes, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Scheme {
    /// Independent draws from the categorical distribution: the highest variance.
    Multinomial,
    /// One uniform per stratum `[i/n, (i+1)/n)`.
    Stratified,
    /// One uniform shared by all strata: low variance, the usual default.
    #[default]
    Systematic,
    /// `⌊n W_i⌋` deterministic copies, the remainder drawn multinomially.
    Residual,
    /// Srinivasan sampling process: `⌊n W_i⌋` or `⌊n W_i⌋ + 1` offspring, negatively correlated.
    Ssp,
}

impl Scheme {
    /// Every built-in scheme, for tests and benchmarks that run over all of them.
    pub const ALL: [Scheme; 5] = [
        Scheme::Multinomial,
        Scheme::Stratified,
        Scheme::Systematic,
        Scheme::Residual,
        Scheme::Ssp,
    ];

    /// The scheme's lower-case name, as accepted by [`FromStr`].
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Multinomial => "multinomial",
            Scheme::Stratified => "stratified",
            Scheme::Systematic => "systematic",
            Scheme::Residual => "residual",
            Scheme::Ssp => "ssp",
        }
    }
}

impl Resampler for Scheme {
    fn resample(
        &self,
        weights: &LogWeights,
        n: usize,
        rng: &mut dyn Rng,
        ancestors: &mut Vec<usize>,
    ) {
        match self {
            Scheme::Multinomial => multinomial(weights, n, rng, ancestors),
            Scheme::Stratified => stratified(weights, n, rng, ancestors),
            Scheme::Systematic => systematic(weights, n, rng, ancestors),
            Scheme::Residual => residual(weights, n, rng, ancestors),
            Scheme::Ssp => ssp(weights, n, rng, ancestors),
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error of parsing an unknown scheme name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown resampling scheme `{0}` (expected one of multinomial, stratified, systematic, residual, ssp)"
)]
pub struct UnknownScheme(pub String);

impl FromStr for Scheme {
    type Err = UnknownScheme;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Scheme::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownScheme(s.to_owned()))
    }
}

/// Multinomial resampling in O(N + n): the `n` order statistics of uniforms are generated in
/// decreasing order (`u₍ₖ₎ = u₍ₖ₊₁₎ · V^{1/k}`), so one backward sweep of the cumulative weights
/// suffices and no sort is needed.
pub fn multinomial(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    categorical_sorted(weights.normalized(), 1.0, n, rng, ancestors);
}

/// Stratified resampling: `u_i = (i + V_i) / n` with independent `V_i ~ U[0, 1)`.
pub fn stratified(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    let inv = 1.0 / n as f64;
    invert_increasing(
        weights.normalized(),
        n,
        |i| (i as f64 + rng.random::<f64>()) * inv,
        ancestors,
    );
}

/// Systematic resampling: `u_i = (i + V) / n` with one `V ~ U[0, 1)`.
///
/// Particle `j` receives the points in `[n C_{j−1}, n C_j)` (with `C` the cumulative weights),
/// that is the output positions from `⌈n C_{j−1} − V⌉` up to `⌈n C_j − V⌉`. Rather than expanding
/// those counts with a data-dependent inner loop (whose unpredictable branches would dominate the
/// cost), each particle writes its index at the first position it owns and a running maximum
/// fills the rest: two branch-free passes.
pub fn systematic(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    let w = weights.normalized();
    if w.is_empty() || n == 0 {
        return;
    }
    let v: f64 = rng.random();
    let nf = n as f64;
    // The last particle with positive weight also takes any points that round-off leaves past
    // the end of the cumulative sum.
    let last = w.iter().rposition(|&x| x > 0.0).unwrap_or(w.len() - 1);
    // One spare slot: particles whose range starts at n write there.
    ancestors.resize(n + 1, 0);
    let mut cumulative = 0.0;
    let mut start = 0usize;
    for (j, &wj) in w[..=last].iter().enumerate() {
        cumulative += wj;
        // Particles with no points share a start with the next particle that has some, and are
        // overwritten by it because it comes later.
        ancestors[start] = j;
        start = if j == last {
            n
        } else {
            ceil_index(nf * cumulative - v).min(n)
        };
    }
    ancestors.truncate(n);
    let mut running = 0;
    for a in ancestors.iter_mut() {
        running = running.max(*a);
        *a = running;
    }
}

/// `⌈x⌉` for `x ≥ 0` (0 below), without `f64::ceil`: on the x86-64 baseline that is a libm
/// call, which would be the most expensive operation of the systematic sweep.
#[inline(always)]
fn ceil_index(x: f64) -> usize {
    let t = x as usize; // truncates; saturates at 0 for negative x and NaN
    t + ((t as f64) < x) as usize
}

/// Residual resampling: `⌊n W_i⌋` copies of each particle, then `n − Σ⌊n W_i⌋` multinomial draws
/// from the residual weights `n W_i − ⌊n W_i⌋`.
pub fn residual(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    let w = weights.normalized();
    let nf = n as f64;
    let mut residual_total = 0.0;
    for (i, &wi) in w.iter().enumerate() {
        let copies = (nf * wi).floor();
        residual_total += nf * wi - copies;
        ancestors.extend(std::iter::repeat_n(i, copies as usize));
    }
    let remaining = n.saturating_sub(ancestors.len());
    // The residual weights are recomputed on the fly rather than stored, so nothing allocates.
    categorical_sorted_by(w.len(), residual_total, remaining, rng, ancestors, |i| {
        nf * w[i] - (nf * w[i]).floor()
    });
    ancestors.truncate(n);
}

/// Srinivasan sampling process (SSP). Every particle starts with `⌊n W_i⌋` offspring and a
/// fractional part; fractional parts are paired off one at a time so that one of each pair is
/// settled to 0 or 1 while both keep their expectation. Each particle ends with `⌊n W_i⌋` or
/// `⌊n W_i⌋ + 1` offspring.
pub fn ssp(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    let nf = n as f64;
    // The one particle whose fractional part is still open, and that part.
    let mut open: Option<(usize, f64)> = None;
    for (j, &wj) in weights.normalized().iter().enumerate() {
        let x = nf * wj;
        let whole = x.floor();
        let b = x - whole;
        ancestors.extend(std::iter::repeat_n(j, whole as usize));
        let Some((i, a)) = open else {
            open = Some((j, b));
            continue;
        };
        let s = a + b;
        open = if s < 1.0 {
            // One of the two takes the whole mass s, the other drops to 0.
            let i_keeps = s > 0.0 && rng.random::<f64>() * s < a;
            Some(if i_keeps { (i, s) } else { (j, s) })
        } else {
            // One of the two is rounded up to a full offspring, the other keeps s − 1.
            let i_rounds_up = rng.random::<f64>() * (2.0 - s) < 1.0 - b;
            let (up, rest) = if i_rounds_up { (i, j) } else { (j, i) };
            ancestors.push(up);
            Some((rest, s - 1.0))
        };
    }
    // The open part ends near 0 or 1 (the fractional parts sum to an integer): the particle
    // holding it takes whatever offspring round-off left unassigned.
    if let Some((i, _)) = open {
        while ancestors.len() < n {
            ancestors.push(i);
        }
    }
    ancestors.truncate(n);
}

/// Draws `m` indices from the unnormalised categorical distribution `probs` (total `total`) and
/// appends them, in decreasing index order.
fn categorical_sorted(
    probs: &[f64],
    total: f64,
    m: usize,
    rng: &mut dyn Rng,
    out: &mut Vec<usize>,
) {
    categorical_sorted_by(probs.len(), total, m, rng, out, |i| probs[i]);
}

/// As [`categorical_sorted`], with the weights given by a function of the index.
fn categorical_sorted_by(
    len: usize,
    total: f64,
    m: usize,
    rng: &mut dyn Rng,
    out: &mut Vec<usize>,
    prob: impl Fn(usize) -> f64,
) {
    if len == 0 || m == 0 {
        return;
    }
    let mut j = len - 1;
    let mut upper = total; // Σ_{i ≤ j} prob(i)
    let mut lower = upper - prob(j);
    let mut u = 1.0;
    for k in (1..=m).rev() {
        // 1 − V lies in (0, 1], so u never collapses to 0 through a zero draw.
        u *= (1.0 - rng.random::<f64>()).powf(1.0 / k as f64);
        let target = u * total;
        while target < lower && j > 0 {
            j -= 1;
            upper = lower;
            lower = upper - prob(j);
        }
        // Skip zero-weight particles that round-off could otherwise select.
        while prob(j) <= 0.0 && j > 0 {
            j -= 1;
            upper = lower;
            lower = upper - prob(j);
        }
        out.push(j);
    }
}

/// Appends, for each of `m` increasing points `u(i) ∈ [0, 1)`, the index whose cumulative-weight
/// interval contains it.
fn invert_increasing(w: &[f64], m: usize, mut u: impl FnMut(usize) -> f64, out: &mut Vec<usize>) {
    if w.is_empty() {
        return;
    }
    let last = w.len() - 1;
    let mut j = 0;
    let mut cumulative = w[0];
    for i in 0..m {
        let ui = u(i);
        while ui >= cumulative && j < last {
            j += 1;
            cumulative += w[j];
        }
        // Round-off in the cumulative sum may leave the last point past the end: it belongs to
        // the last particle with positive weight.
        while w[j] <= 0.0 && j > 0 {
            j -= 1;
        }
        out.push(j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    fn weights(raw: &[f64]) -> LogWeights {
        let logs: Vec<f64> = raw.iter().map(|w| w.ln()).collect();
        LogWeights::from_log_unnormalized(&logs)
    }

    fn offspring(anc: &[usize], len: usize) -> Vec<usize> {
        let mut c = vec![0; len];
        for &a in anc {
            c[a] += 1;
        }
        c
    }

    /// Per-particle variance of the offspring count, exact or an upper bound, for each scheme;
    /// the unbiasedness test derives its tolerance from it.
    fn offspring_variance(scheme: Scheme, w: &[f64], n: usize) -> Vec<f64> {
        let nf = n as f64;
        let frac = |wi: f64| nf * wi - (nf * wi).floor();
        let residual_mass: f64 = w.iter().map(|&wi| frac(wi)).sum();
        w.iter()
            .map(|&wi| match scheme {
                // Binomial(n, w_i); stratified is bounded by it (Cauchy–Schwarz over strata).
                Scheme::Multinomial | Scheme::Stratified => nf * wi * (1.0 - wi),
                // Count is ⌊nw⌋ + Bernoulli(frac).
                Scheme::Systematic | Scheme::Ssp => frac(wi) * (1.0 - frac(wi)),
                // ⌊nw⌋ + Binomial(R, frac/R).
                Scheme::Residual => {
                    let r = residual_mass.round();
                    if r > 0.0 {
                        frac(wi) * (1.0 - frac(wi) / r)
                    } else {
                        0.0
                    }
                }
            })
            .collect()
    }

    #[test]
    fn every_scheme_is_unbiased() {
        let raw = [0.31, 0.02, 0.17, 0.0, 0.05, 0.25, 0.11, 0.09];
        let w = weights(&raw);
        let n = 13;
        let reps = 20_000;
        for scheme in Scheme::ALL {
            let mut rng = StdRng::seed_from_u64(7);
            let mut sum = vec![0.0; raw.len()];
            let mut anc = Vec::new();
            for _ in 0..reps {
                scheme.resample(&w, n, &mut rng, &mut anc);
                assert_eq!(anc.len(), n, "{scheme}: wrong number of offspring");
                for (s, c) in sum.iter_mut().zip(offspring(&anc, raw.len())) {
                    *s += c as f64;
                }
            }
            let var = offspring_variance(scheme, w.normalized(), n);
            for i in 0..raw.len() {
                let mean = sum[i] / reps as f64;
                let expected = n as f64 * w.normalized()[i];
                // Five standard errors of the mean over `reps` independent draws: a false alarm
                // over all 40 checks has probability below 3e-5.
                let tol = 5.0 * (var[i] / reps as f64).sqrt() + 1e-12;
                assert!(
                    (mean - expected).abs() <= tol,
                    "{scheme}: particle {i} mean offspring {mean}, expected {expected} ± {tol}"
                );
            }
        }
    }

    #[test]
    fn low_variance_schemes_give_floor_or_floor_plus_one() {
        let raw = [0.31, 0.02, 0.17, 0.001, 0.05, 0.25, 0.11, 0.089];
        let w = weights(&raw);
        for scheme in [Scheme::Systematic, Scheme::Ssp] {
            let mut rng = StdRng::seed_from_u64(3);
            let mut anc = Vec::new();
            for n in [1, 7, 8, 50, 333] {
                for _ in 0..500 {
                    scheme.resample(&w, n, &mut rng, &mut anc);
                    for (i, c) in offspring(&anc, raw.len()).into_iter().enumerate() {
                        let lo = (n as f64 * w.normalized()[i]).floor() as usize;
                        assert!(
                            c == lo || c == lo + 1,
                            "{scheme}: n={n}, particle {i} got {c}, floor {lo}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn residual_keeps_the_deterministic_copies() {
        let w = weights(&[0.5, 0.3, 0.2]);
        let mut rng = StdRng::seed_from_u64(1);
        let mut anc = Vec::new();
        for _ in 0..200 {
            residual(&w, 10, &mut rng, &mut anc);
            assert_eq!(offspring(&anc, 3), vec![5, 3, 2]);
        }
    }

    #[test]
    fn zero_weight_particles_are_never_chosen() {
        let w = LogWeights::from_log_unnormalized(&[
            f64::NEG_INFINITY,
            0.0,
            f64::NEG_INFINITY,
            0.0,
            f64::NEG_INFINITY,
        ]);
        let mut rng = StdRng::seed_from_u64(5);
        let mut anc = Vec::new();
        for scheme in Scheme::ALL {
            for _ in 0..200 {
                scheme.resample(&w, 9, &mut rng, &mut anc);
                assert!(anc.iter().all(|&a| a == 1 || a == 3), "{scheme}: {anc:?}");
            }
        }
    }

    #[test]
    fn degenerate_and_single_particle_populations() {
        let mut rng = StdRng::seed_from_u64(5);
        let mut anc = Vec::new();
        let one = LogWeights::uniform(1);
        let dominant = LogWeights::from_log_unnormalized(&[-800.0, 0.0, -800.0]);
        for scheme in Scheme::ALL {
            scheme.resample(&one, 4, &mut rng, &mut anc);
            assert_eq!(anc, vec![0; 4], "{scheme}");
            scheme.resample(&dominant, 6, &mut rng, &mut anc);
            assert_eq!(anc, vec![1; 6], "{scheme}");
            scheme.resample(&dominant, 0, &mut rng, &mut anc);
            assert!(anc.is_empty());
        }
    }

    #[test]
    fn same_seed_same_ancestors() {
        let w = weights(&[0.2, 0.3, 0.5]);
        for scheme in Scheme::ALL {
            let run = |seed| {
                let mut anc = Vec::new();
                scheme.resample(&w, 25, &mut StdRng::seed_from_u64(seed), &mut anc);
                anc
            };
            assert_eq!(run(9), run(9));
        }
    }

    #[test]
    fn ceil_index_matches_ceil() {
        for x in [
            0.0,
            1e-12,
            0.5,
            1.0,
            1.0 + 1e-12,
            2.999_999,
            3.0,
            1e6 - 0.5,
            7.25,
        ] {
            assert_eq!(ceil_index(x), x.ceil() as usize, "{x}");
        }
        assert_eq!(ceil_index(-0.3), 0);
        assert_eq!(ceil_index(f64::NAN), 0);
    }

    #[test]
    fn names_round_trip() {
        for scheme in Scheme::ALL {
            assert_eq!(scheme.name().parse::<Scheme>().unwrap(), scheme);
        }
        assert!(
            "bogus"
                .parse::<Scheme>()
                .unwrap_err()
                .to_string()
                .contains("bogus")
        );
    }

    #[test]
    fn closures_are_resamplers() {
        let keep_first = |_: &LogWeights, n: usize, _: &mut dyn Rng, out: &mut Vec<usize>| {
            out.clear();
            out.resize(n, 0);
        };
        let mut anc = Vec::new();
        keep_first.resample(
            &LogWeights::uniform(3),
            2,
            &mut StdRng::seed_from_u64(0),
            &mut anc,
        );
        assert_eq!(anc, vec![0, 0]);
    }
}
