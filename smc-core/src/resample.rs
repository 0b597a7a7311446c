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
use rand_distr::{Distribution, Exp1};

use crate::draws::{WORDS, Words};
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

/// Multinomial resampling: `n` independent draws from the categorical distribution `W`.
///
/// The draws are made in sorted order without sorting, by exponential spacings: with
/// `E_1, …, E_{n+1}` independent `Exp(1)` and `S_k = E_1 + … + E_k`, the ratios `S_k / S_{n+1}`
/// are distributed as the order statistics of `n` uniforms. One pass draws the `S_k`, one merge
/// pass against the cumulative weights turns them into ancestors (in increasing order).
pub fn multinomial(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    let w = weights.normalized();
    categorical_sorted_by(w.len(), 1.0, n, rng, ancestors, |i| w[i]);
}

/// Stratified resampling: `u_i = (i + V_i) / n` with independent `V_i ~ U[0, 1)`.
///
/// Each particle writes its index over the output positions it owns, from the number of points
/// below the cumulative weight `C_{j−1}` on. Point `i` lies in `[i/n, (i+1)/n)`, so that count is
/// `⌊n C_{j−1}⌋` corrected by comparing the (at most three) points around it, which are drawn in
/// order into a small ring. No data-dependent branch, the same `n` uniforms in the same order
/// and the same ancestors as a point-by-point inversion of the cumulative weights.
pub fn stratified(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    let w = weights.normalized();
    if w.is_empty() || n == 0 {
        return;
    }
    let last = last_positive(w);
    ancestors.resize(n + COPIES, 0);
    let mut points = Strata::new(n, rng);
    let mut cumulative = 0.0;
    let mut start = 0usize;
    for (j, &wj) in w[..=last].iter().enumerate() {
        cumulative += wj;
        let next = if j == last {
            n
        } else {
            points.count_below(cumulative)
        };
        put_copies(ancestors, start, j, next - start, n);
        start = next;
    }
    points.draw_through(n - 1);
    ancestors.truncate(n);
}

/// The points `u_i = (i + V_i) / n` of [`stratified`], drawn in order on demand; the last
/// [`Strata::RING`] of them are kept.
struct Strata<'a> {
    n: usize,
    nf: f64,
    inv: f64,
    drawn: usize,
    ring: [f64; Strata::RING],
    words: Words<'a>,
}

impl<'a> Strata<'a> {
    /// Points kept: a power of two, more than [`WORDS`] + 2.
    const RING: usize = 64;

    fn new(n: usize, rng: &'a mut dyn Rng) -> Self {
        Strata {
            n,
            nf: n as f64,
            inv: 1.0 / n as f64,
            drawn: 0,
            ring: [0.0; Strata::RING],
            words: Words::new(rng),
        }
    }

    /// Draws the points up to and including index `hi` (`< n`), a batch at a time.
    fn draw_through(&mut self, hi: usize) {
        while self.drawn <= hi {
            let stop = (self.drawn + WORDS).min(self.n);
            self.words.fetch(stop - self.drawn);
            for i in self.drawn..stop {
                self.ring[i % Self::RING] = (i as i64 as f64 + self.words.uniform()) * self.inv;
            }
            self.drawn = stop;
        }
    }

    /// `#{i : u_i < c}` for `c ≥ 0`. Every point below index `⌊n c⌋ − 1` is below `c` and every
    /// point above `⌊n c⌋ + 1` is not (round-off moves `n c` by far less than one stratum), so
    /// only those three are compared.
    #[inline(always)]
    fn count_below(&mut self, c: f64) -> usize {
        let lo = floor_index(c * self.nf).saturating_sub(1).min(self.n - 1);
        let hi = (lo + 2).min(self.n - 1);
        if hi >= self.drawn {
            self.draw_through(hi);
        }
        let mut count = lo;
        for i in lo..lo + 3 {
            count += (i <= hi && self.ring[i % Self::RING] < c) as usize;
        }
        count
    }
}

/// Systematic resampling: `u_i = (i + V) / n` with one `V ~ U[0, 1)`.
///
/// Particle `j` receives the points in `[n C_{j−1}, n C_j)` (with `C` the cumulative weights),
/// that is the output positions from `⌈n C_{j−1} − V⌉` up to `⌈n C_j − V⌉`, computed in closed
/// form and written by [`put_copies`]: one pass, no data-dependent branch for the usual small
/// offspring counts.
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
    let last = last_positive(w);
    ancestors.resize(n + COPIES, 0);
    let mut cumulative = 0.0;
    let mut start = 0usize;
    for (j, &wj) in w[..=last].iter().enumerate() {
        cumulative += wj;
        let next = if j == last {
            n
        } else {
            ceil_index(nf * cumulative - v).min(n)
        };
        put_copies(ancestors, start, j, next - start, n);
        start = next;
    }
    ancestors.truncate(n);
}

/// `⌈x⌉` for `x ≥ 0` (0 below and for NaN), without `f64::ceil` (a libm call on the x86-64
/// baseline) and through signed conversions (one instruction each, where unsigned ones take
/// several).
#[inline(always)]
fn ceil_index(x: f64) -> usize {
    let t = x as i64; // truncates; NaN gives 0
    (t + ((t as f64) < x) as i64).max(0) as usize
}

/// `⌊x⌋` for `x ≥ 0` (0 below and for NaN), as [`ceil_index`]; equal to `x.floor() as usize`.
#[inline(always)]
fn floor_index(x: f64) -> usize {
    (x as i64).max(0) as usize
}

/// `(⌊x⌋, x − ⌊x⌋)` for `x ≥ 0`, bit-identical to `x.floor()` and `x - x.floor()`.
#[inline(always)]
fn whole_and_fraction(x: f64) -> (usize, f64) {
    let t = (x as i64).max(0);
    (t as usize, x - t as f64)
}

/// The index of the last positive weight (the last index if there is none).
fn last_positive(w: &[f64]) -> usize {
    w.iter().rposition(|&x| x > 0.0).unwrap_or(w.len() - 1)
}

/// Copies written unconditionally by [`put_copies`], so that the common small counts take no
/// data-dependent branch.
const COPIES: usize = 4;

/// Writes `count` copies of `j` from `out[pos]` on, none at or past `end`, and returns the next
/// position (at most `end`). The first [`COPIES`] slots are always written (whatever comes next
/// overwrites the extra ones), so `out` needs [`COPIES`] slots past `end`.
#[inline(always)]
fn put_copies(out: &mut [usize], pos: usize, j: usize, count: usize, end: usize) -> usize {
    out[pos..pos + COPIES].fill(j);
    let stop = pos.saturating_add(count).min(end);
    if stop > pos + COPIES {
        out[pos + COPIES..stop].fill(j);
    }
    stop
}

/// Residual resampling: `⌊n W_i⌋` deterministic copies of each particle, then the remaining
/// `n − Σ⌊n W_i⌋` drawn multinomially (as [`multinomial`]) from the residual weights
/// `n W_i − ⌊n W_i⌋`.
pub fn residual(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    let w = weights.normalized();
    if w.is_empty() || n == 0 {
        return;
    }
    let nf = n as f64;
    ancestors.resize(n + COPIES, 0);
    let mut pos = 0;
    let mut residual_total = 0.0;
    for (i, &wi) in w.iter().enumerate() {
        let (copies, rest) = whole_and_fraction(nf * wi);
        residual_total += rest;
        pos = put_copies(ancestors, pos, i, copies, n);
    }
    ancestors.truncate(pos);
    let remaining = n - pos;
    if residual_total > 0.0 {
        // The residual weights are recomputed on the fly rather than stored: nothing allocates.
        categorical_sorted_by(w.len(), residual_total, remaining, rng, ancestors, |i| {
            whole_and_fraction(nf * w[i]).1
        });
    } else {
        // Only round-off leaves offspring unassigned with no residual mass.
        ancestors.resize(n, last_positive(w));
    }
}

/// Srinivasan sampling process (SSP). Every particle starts with `⌊n W_i⌋` offspring and a
/// fractional part; fractional parts are paired off one at a time so that one of each pair is
/// settled to 0 or 1 while both keep their expectation. Each particle ends with `⌊n W_i⌋` or
/// `⌊n W_i⌋ + 1` offspring.
///
/// Both outcomes of each pairing are computed and one is selected, so the only branch on the
/// data is whether a pairing draws a uniform (not when its mass is 0), which is predictable.
/// The open mass after each pairing is the fractional part of the running sum of fractional
/// parts, whatever the draws, so each block of particles first counts the uniforms it will use
/// and fetches exactly those.
pub fn ssp(weights: &LogWeights, n: usize, rng: &mut dyn Rng, ancestors: &mut Vec<usize>) {
    ancestors.clear();
    let w = weights.normalized();
    if w.is_empty() || n == 0 {
        return;
    }
    let nf = n as f64;
    ancestors.resize(n + COPIES, 0);
    let (whole, b) = whole_and_fraction(nf * w[0]);
    let mut pos = put_copies(ancestors, 0, 0, whole, n);
    // The one particle whose fractional part `a` is still open.
    let mut open = 0;
    let mut a = b;
    let mut words = Words::new(rng);
    for (block, chunk) in w[1..].chunks(WORDS).enumerate() {
        let mut a_ahead = a;
        let mut draws = 0;
        for &wj in chunk {
            let s = a_ahead + whole_and_fraction(nf * wj).1;
            draws += (s > 0.0) as usize;
            a_ahead = if s < 1.0 { s } else { s - 1.0 };
        }
        words.fetch(draws);
        for (k, &wj) in chunk.iter().enumerate() {
            let j = 1 + block * WORDS + k;
            let (whole, b) = whole_and_fraction(nf * wj);
            pos = put_copies(ancestors, pos, j, whole, n);
            let s = a + b;
            let u = if s > 0.0 { words.uniform() } else { 0.0 };
            // s < 1: one of the two takes the whole mass s, the other drops to 0.
            let i_keeps = (s > 0.0) & (u * s < a);
            // s ≥ 1: one of the two is rounded up to a full offspring, the other keeps s − 1.
            let i_rounds_up = u * (2.0 - s) < 1.0 - b;
            let below = s < 1.0;
            let (up, rest) = if i_rounds_up { (open, j) } else { (j, open) };
            ancestors[pos] = up;
            pos = (pos + !below as usize).min(n);
            open = match (below, i_keeps) {
                (true, true) => open,
                (true, false) => j,
                (false, _) => rest,
            };
            a = if below { s } else { s - 1.0 };
        }
    }
    // The open part ends near 0 or 1 (the fractional parts sum to an integer): the particle
    // holding it takes whatever offspring round-off left unassigned.
    ancestors[pos..n].fill(open);
    ancestors.truncate(n);
}

/// `f64` values stored per `usize` slot when [`categorical_sorted_by`] keeps its partial sums in
/// the output buffer: one on 64-bit targets.
const SLOTS: usize = std::mem::size_of::<u64>().div_ceil(std::mem::size_of::<usize>());

/// Stores `x` at element `k` of `buf`, read as an array of `f64` in [`SLOTS`] slots each.
#[inline(always)]
fn put_f64(buf: &mut [usize], k: usize, x: f64) {
    let bits = x.to_bits();
    for s in 0..SLOTS {
        buf[k * SLOTS + s] = (bits >> (s as u32 * usize::BITS)) as usize;
    }
}

/// Reads element `k` stored by [`put_f64`].
#[inline(always)]
fn get_f64(buf: &[usize], k: usize) -> f64 {
    let mut bits = 0u64;
    for s in 0..SLOTS {
        bits |= (buf[k * SLOTS + s] as u64) << (s as u32 * usize::BITS);
    }
    f64::from_bits(bits)
}

/// Appends `m` independent draws from the categorical distribution with unnormalised weights
/// `prob(0), …, prob(len − 1)` (total `total`) to `out`, in increasing order.
///
/// Exponential spacings (see [`multinomial`]): the partial sums `S_k` are kept, as `f64` bits, in
/// the slots that will receive the draws, and the merge overwrites each with its ancestor after
/// reading it, so nothing allocates beyond growing `out`. A point past the end of the cumulative
/// sum (round-off) goes to the last index with positive weight, so zero weights are never drawn.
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
    let base = out.len();
    out.resize(base + m * SLOTS, 0);
    let sums = &mut out[base..];
    let mut words = Words::new(rng);
    let mut s = 0.0;
    for k in 0..m {
        s += Distribution::<f64>::sample(&Exp1, &mut words);
        put_f64(sums, k, s);
    }
    let scale = total / (s + Distribution::<f64>::sample(&Exp1, &mut words));
    let last = (0..len).rev().find(|&i| prob(i) > 0.0).unwrap_or(len - 1);
    // The last index's bound is +∞, so the merge stops there without a second test.
    let bound = |j: usize, c: f64| if j == last { f64::INFINITY } else { c };
    let mut j = 0;
    let mut cumulative = prob(0);
    let mut upper = bound(0, cumulative);
    for k in 0..m {
        let target = get_f64(sums, k) * scale;
        while target >= upper {
            j += 1;
            cumulative += prob(j);
            upper = bound(j, cumulative);
        }
        sums[k] = j;
    }
    out.truncate(base + m);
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
