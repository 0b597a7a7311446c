//! The fast normalisation and the systematic, stratified and SSP schemes against plain
//! reference implementations (the straightforward loops they replaced): for the same input and
//! seed they must give the same bits, the same ancestors, and leave the generator at the same
//! position, so that fixed-seed runs of the pipeline are unchanged. The references use
//! `f64::exp` and draw one `random::<f64>()` per uniform; the library fetches its uniforms a
//! batch at a time, which for `StdRng` yields the same numbers.

use rand::rngs::StdRng;
use rand::{Rng, RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use smc_core::LogWeights;
use smc_core::resample::{ssp, stratified, systematic};

/// Normalised linear and log weights and the log-sum, by the plain three-pass loop (uniform
/// when every weight is dead).
fn reference_weights(log_w: &[f64]) -> (Vec<f64>, Vec<f64>, f64) {
    let l: Vec<f64> = log_w
        .iter()
        .map(|&x| if x.is_nan() { f64::NEG_INFINITY } else { x })
        .collect();
    let max = l
        .iter()
        .fold(f64::NEG_INFINITY, |m, &x| if x > m { x } else { m });
    if max == f64::NEG_INFINITY {
        let n = log_w.len() as f64;
        return (vec![1.0 / n; log_w.len()], vec![-n.ln(); log_w.len()], max);
    }
    let e: Vec<f64> = l.iter().map(|&x| (x - max).exp()).collect();
    let mut sum = 0.0;
    for &x in &e {
        sum += x;
    }
    let ls = sum.ln();
    let w = e.iter().map(|&x| x * (1.0 / sum)).collect();
    let lw = l.iter().map(|&x| (x - max) - ls).collect();
    (w, lw, max + ls)
}

fn last_positive(w: &[f64]) -> usize {
    w.iter().rposition(|&x| x > 0.0).unwrap_or(w.len() - 1)
}

/// Offspring positions `⌈n C_{j−1} − V⌉`, expanded one particle at a time.
fn reference_systematic(w: &[f64], n: usize, rng: &mut dyn Rng) -> Vec<usize> {
    let v: f64 = rng.random();
    let last = last_positive(w);
    let mut out = Vec::new();
    let mut cumulative = 0.0;
    for (j, &wj) in w[..=last].iter().enumerate() {
        cumulative += wj;
        let end = if j == last {
            n
        } else {
            ((n as f64 * cumulative - v).ceil().max(0.0) as usize).min(n)
        };
        while out.len() < end {
            out.push(j);
        }
    }
    out
}

/// Point-by-point inversion of the cumulative weights at `u_i = (i + V_i) / n`.
fn reference_stratified(w: &[f64], n: usize, rng: &mut dyn Rng) -> Vec<usize> {
    let inv = 1.0 / n as f64;
    let last = w.len() - 1;
    let (mut j, mut cumulative, mut out) = (0, w[0], Vec::new());
    for i in 0..n {
        let u = (i as f64 + rng.random::<f64>()) * inv;
        while u >= cumulative && j < last {
            j += 1;
            cumulative += w[j];
        }
        while w[j] <= 0.0 && j > 0 {
            j -= 1;
        }
        out.push(j);
    }
    out
}

/// SSP with one branch per decision and a uniform drawn only when a pair has mass.
fn reference_ssp(w: &[f64], n: usize, rng: &mut dyn Rng) -> Vec<usize> {
    let nf = n as f64;
    let mut out = Vec::new();
    let mut open: Option<(usize, f64)> = None;
    for (j, &wj) in w.iter().enumerate() {
        let x = nf * wj;
        let whole = x.floor();
        let b = x - whole;
        out.extend(std::iter::repeat_n(j, whole as usize));
        let Some((i, a)) = open else {
            open = Some((j, b));
            continue;
        };
        let s = a + b;
        open = if s < 1.0 {
            let i_keeps = s > 0.0 && rng.random::<f64>() * s < a;
            Some(if i_keeps { (i, s) } else { (j, s) })
        } else {
            let i_up = rng.random::<f64>() * (2.0 - s) < 1.0 - b;
            let (up, rest) = if i_up { (i, j) } else { (j, i) };
            out.push(up);
            Some((rest, s - 1.0))
        };
    }
    if let Some((i, _)) = open {
        while out.len() < n {
            out.push(i);
        }
    }
    out.truncate(n);
    out
}

fn inputs(len: usize, kind: usize, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..len)
        .map(|i| match kind {
            0 => -5.0 * rng.random::<f64>(),
            1 => 3.0 * Distribution::<f64>::sample(&StandardNormal, &mut rng),
            // Dropped and NaN particles among spread-out ones.
            2 if i % 7 == 3 => f64::NEG_INFINITY,
            2 if i % 11 == 0 => f64::NAN,
            2 => 40.0 * rng.random::<f64>(),
            // So uneven that many shifted logs fall below −512 (the C library's special range).
            3 => 300.0 * Distribution::<f64>::sample(&StandardNormal, &mut rng),
            4 => (i % 5) as f64,
            _ => 0.0,
        })
        .collect()
}

#[test]
fn normalisation_and_low_variance_schemes_match_the_reference_loops() {
    type Scheme = fn(&LogWeights, usize, &mut dyn Rng, &mut Vec<usize>);
    type Reference = fn(&[f64], usize, &mut dyn Rng) -> Vec<usize>;
    let schemes: [(&str, Scheme, Reference); 3] = [
        ("systematic", systematic, reference_systematic),
        ("stratified", stratified, reference_stratified),
        ("ssp", ssp, reference_ssp),
    ];
    let mut ancestors = Vec::new();
    for len in [1, 2, 3, 7, 33, 64, 65, 1000, 4099, 100_000] {
        for kind in 0..6 {
            let raw = inputs(len, kind, len as u64 + kind as u64);
            let weights = LogWeights::from_log_unnormalized(&raw);
            let (w, lw, log_sum) = reference_weights(&raw);
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(weights.normalized()),
                bits(&w),
                "weights, len {len} kind {kind}"
            );
            assert_eq!(
                bits(weights.log_normalized()),
                bits(&lw),
                "log weights, len {len} kind {kind}"
            );
            assert_eq!(weights.log_sum().to_bits(), log_sum.to_bits());
            for (name, scheme, reference) in schemes {
                for n in [1, len / 2 + 1, len, 2 * len + 3] {
                    let mut fast_rng = StdRng::seed_from_u64(9);
                    let mut ref_rng = StdRng::seed_from_u64(9);
                    scheme(&weights, n, &mut fast_rng, &mut ancestors);
                    let expected = reference(&w, n, &mut ref_rng);
                    assert!(ancestors == expected, "{name}: len {len} kind {kind} n {n}");
                    assert_eq!(
                        fast_rng.random::<u64>(),
                        ref_rng.random::<u64>(),
                        "{name} used a different number of draws: len {len} kind {kind} n {n}"
                    );
                }
            }
        }
    }
}
