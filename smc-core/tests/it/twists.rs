//! Twists of the level (`Potential::reward_at`): the context they see, and the target they keep.
//!
//! A twist may do anything at the intermediate events; with a final event at `t = 0` the target
//! is the tilt by its value there (Eq. 3). The tempered reward `r(x̂_0) · (1 − t/T)` equals `r`
//! at `t = 0`, so the steered population must match the same closed-form tilt as the plain
//! Tweedie twist, with the tolerances of `exact_tilt` (a Student t over repeated runs, failing
//! above 5). A twist that is wrong at `t = 0` (twice the reward, the tilt at `τ/2`) must fail.

use std::cell::RefCell;

use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::{Potential, Schedule, Smc, SmcConfig, Tempered, TwistContext};

use crate::exact_tilt::{
    N, REPEATS, T_LIMIT, TAU, estimates_of, exact_values, prior, reward, tilted, worst_t_of,
};

fn intermittent() -> Schedule {
    Schedule::intermittent([45, 35, 25, 15, 8, 3])
}

/// The worst t statistic of `potential`'s runs against the exact tilt at `TAU`.
fn worst_t<V: Potential<f64>>(potential: &V, seed: u64) -> (f64, Vec<f64>, Vec<f64>) {
    let (target, z) = tilted(TAU);
    let exact = exact_values(&target, z);
    let p = prior();
    let runs: Vec<Vec<f64>> = (0..REPEATS as u64)
        .map(|r| {
            let out = Smc::new(&p, potential, SmcConfig::new(N, TAU, intermittent()))
                .run(&mut StdRng::seed_from_u64(seed * 1000 + r))
                .unwrap();
            estimates_of(&out, &target)
        })
        .collect();
    let (t, means) = worst_t_of(&runs, &exact);
    (t, means, exact)
}

#[test]
fn a_tempered_twist_matches_the_exact_tilt() {
    let (t, means, exact) = worst_t(&Tempered(reward()), 30);
    eprintln!("tempered: worst t = {t:.2}");
    assert!(
        t < T_LIMIT,
        "worst t = {t:.2}; estimated {means:.4?}, exact {exact:.4?}"
    );
}

/// `r(x̂_0) · (2 − t/T)`: twice the reward at `t = 0`.
struct TwiceAtTheEnd(smc_core::exact::QuadraticReward);

impl Potential<f64> for TwiceAtTheEnd {
    fn reward(&self, states: &[f64], out: &mut [f64]) {
        self.0.reward(states, out)
    }
    fn reward_at(&self, ctx: &TwistContext<'_, f64>, out: &mut [f64]) {
        self.0.reward(ctx.denoised, out);
        let scale = 2.0 - ctx.noise_fraction();
        out.iter_mut().for_each(|r| *r *= scale);
    }
}

#[test]
fn a_twist_that_is_wrong_at_level_zero_is_detected() {
    let (t, means, _) = worst_t(&TwiceAtTheEnd(reward()), 31);
    eprintln!("wrong twist: worst t = {t:.2}");
    assert!(t > 4.0 * T_LIMIT, "not told apart: t = {t:.2}, {means:.4?}");
}

/// One event as a twist saw it: level, `T`, whether last, `x_t` and `x̂_0`.
type Seen = (usize, usize, bool, Vec<f64>, Vec<f64>);

/// Records what the engine shows it, and scores like the plain reward.
struct Recording {
    seen: RefCell<Vec<Seen>>,
}

impl Potential<f64> for Recording {
    fn reward(&self, states: &[f64], out: &mut [f64]) {
        reward().reward(states, out)
    }
    fn reward_at(&self, ctx: &TwistContext<'_, f64>, out: &mut [f64]) {
        self.seen.borrow_mut().push((
            ctx.level,
            ctx.num_steps,
            ctx.is_last,
            ctx.states.to_vec(),
            ctx.denoised.to_vec(),
        ));
        self.reward(ctx.denoised, out)
    }
}

#[test]
fn a_twist_sees_the_level_the_noisy_states_and_their_estimates() {
    let p = prior();
    let recording = Recording {
        seen: RefCell::new(Vec::new()),
    };
    let config = SmcConfig::new(50, TAU, Schedule::intermittent([30, 12]));
    let traced = Smc::new(&p, &recording, config.clone())
        .run(&mut StdRng::seed_from_u64(7))
        .unwrap();
    let seen = recording.seen.into_inner();
    let levels: Vec<(usize, usize, bool)> = seen.iter().map(|s| (s.0, s.1, s.2)).collect();
    assert_eq!(
        levels,
        vec![(30, 50, false), (12, 50, false), (0, 50, true)]
    );
    for (level, _, _, states, denoised) in &seen {
        assert_eq!(states.len(), 50);
        for (x, d) in states.iter().zip(denoised) {
            let expected = if *level == 0 {
                *x
            } else {
                p.posterior_mean(*level, *x)
            };
            assert_eq!(*d, expected);
        }
    }
    // The default `reward_at` is the reward of x̂_0: the plain reward gives the same run.
    let plain = Smc::new(&p, &reward(), config)
        .run(&mut StdRng::seed_from_u64(7))
        .unwrap();
    assert_eq!(plain.particles, traced.particles);
    assert_eq!(plain.diagnostics, traced.diagnostics);
    // The last event sees x_0 before its resampling: the output is its resampled copy.
    let ancestors = &plain.genealogy.last().unwrap().ancestors;
    let resampled: Vec<f64> = ancestors.iter().map(|&a| seen[2].3[a]).collect();
    assert_eq!(resampled, plain.particles);
}

#[test]
fn tempering_scales_by_the_remaining_fraction_and_is_exact_at_level_zero() {
    let states = [1.0, 2.0, 4.0];
    let tempered = Tempered(|x: &f64| -x);
    let mut out = [0.0; 3];
    for (level, scale) in [(0, 1.0), (5, 0.5), (10, 0.0)] {
        let ctx = TwistContext {
            level,
            num_steps: 10,
            is_last: level == 0,
            states: &states,
            denoised: &states,
        };
        tempered.reward_at(&ctx, &mut out);
        assert_eq!(out, [-scale, -2.0 * scale, -4.0 * scale]);
    }
    tempered.reward(&states, &mut out);
    assert_eq!(out, [-1.0, -2.0, -4.0]);
}
