//! The engine steering states that live on Lie groups: `smc-core`'s generic rejuvenation move
//! over `manifolds`' spaces, and a full run on SE(3).

use manifolds::{LieGroup, Power, R3xSO3, SE3, SE3Space};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use smc_core::{
    Manifold, MoveContext, Prior, Rejuvenator, Schedule, Smc, SmcConfig, TangentPerturbation,
};

/// Applies the paper's Eq. 9 move to `m` copies of `x` (all but the first marked duplicate) and
/// checks that the tangent displacements are N(0, (γσ)²) per coordinate.
fn check_perturbation_statistics<M: Manifold + Copy>(space: M, x: M::Point, seed: u64) {
    let (gamma, sigma) = (0.5, 0.1);
    let std = gamma * sigma;
    let m = 4000;
    let mut states = vec![x.clone(); m];
    let mut duplicate = vec![true; m];
    duplicate[0] = false;
    let ctx = MoveContext {
        level: 3,
        noise_scale: sigma,
        is_last: false,
    };
    TangentPerturbation {
        manifold: space,
        gamma,
    }
    .rejuvenate(
        &ctx,
        &mut states,
        &duplicate,
        &mut StdRng::seed_from_u64(seed),
    );

    let dim = space.tangent_dim();
    let mut v = vec![0.0; dim];
    space.local(&x, &states[0], &mut v);
    assert!(
        v.iter().all(|c| c.abs() < 1e-12),
        "the first offspring must not move: {v:?}"
    );

    let n = (m - 1) as f64;
    let mut sum = vec![0.0; dim];
    let mut sum_sq = vec![0.0; dim];
    for s in &states[1..] {
        space.local(&x, s, &mut v);
        for k in 0..dim {
            sum[k] += v[k];
            sum_sq[k] += v[k] * v[k];
        }
    }
    for k in 0..dim {
        let mean = sum[k] / n;
        let var = sum_sq[k] / n;
        // Five standard errors: sd of the mean is std/√n; sd of the mean square is std²·√(2/n).
        assert!(
            mean.abs() < 5.0 * std / n.sqrt(),
            "coordinate {k}: mean {mean}"
        );
        assert!(
            (var - std * std).abs() < 5.0 * std * std * (2.0 / n).sqrt(),
            "coordinate {k}: variance {var}, expected {}",
            std * std
        );
    }
}

fn some_pose() -> SE3 {
    SE3::exp(&nalgebra::Vector6::new(0.3, -0.2, 0.5, 0.4, -1.1, 2.0))
}

#[test]
fn rejuvenation_on_the_grasp_chart_has_the_requested_spread() {
    check_perturbation_statistics(R3xSO3, some_pose(), 1);
}

#[test]
fn rejuvenation_on_se3_has_the_requested_spread() {
    check_perturbation_statistics(SE3Space, some_pose(), 2);
}

#[test]
fn rejuvenation_on_a_grasp_pair_perturbs_all_twelve_coordinates() {
    let pair = [
        some_pose(),
        SE3::exp(&nalgebra::Vector6::new(-0.4, 0.1, 0.2, 2.9, 0.1, -0.3)),
    ];
    check_perturbation_statistics(Power::<R3xSO3, 2>::new(R3xSO3), pair, 3);
}

/// A toy "diffusion" on SE(3): start far from the identity and contract towards it with shrinking
/// noise, so the final poses spread around the identity.
struct ContractingWalk;

impl Prior for ContractingWalk {
    type State = SE3;
    fn num_steps(&self) -> usize {
        20
    }
    fn init(&self, n: usize, rng: &mut dyn rand::Rng) -> Vec<SE3> {
        (0..n)
            .map(|_| SE3Space.perturb(&SE3::identity(), 1.0, rng))
            .collect()
    }
    fn step(&self, t: usize, xs: &mut [SE3], rng: &mut dyn rand::Rng) {
        for x in xs.iter_mut() {
            let mut v = x.log() * 0.85;
            for k in 0..6 {
                let z: f64 = StandardNormal.sample(&mut *rng);
                v[k] += self.noise_scale(t) * 0.3 * z;
            }
            *x = SE3::exp(&v);
        }
    }
    fn denoise(&self, t: usize, xs: &[SE3], out: &mut Vec<SE3>) {
        // The walk's mean after t more contractions.
        out.clear();
        out.extend(
            xs.iter()
                .map(|x| SE3::exp(&(x.log() * 0.85f64.powi(t as i32)))),
        );
    }
    fn noise_scale(&self, t: usize) -> f64 {
        t as f64 / 20.0
    }
}

#[test]
fn steering_on_se3_moves_the_population_towards_the_rewarded_pose() {
    let goal = SE3::exp(&nalgebra::Vector6::new(0.2, 0.0, 0.0, 0.0, 0.0, 0.3));
    let reward = move |x: &SE3| -> f64 { -(goal.inverse().compose(x)).log().norm() };
    let mean_reward = |xs: &[SE3]| xs.iter().map(&reward).sum::<f64>() / xs.len() as f64;

    let plain = Smc::new(
        &ContractingWalk,
        &reward,
        SmcConfig::new(300, 0.02, Schedule::never()),
    )
    .run(&mut StdRng::seed_from_u64(5))
    .unwrap();
    let run = || {
        Smc::new(
            &ContractingWalk,
            &reward,
            SmcConfig::new(300, 0.02, Schedule::intermittent([15, 10, 5, 2])),
        )
        .with_rejuvenator(TangentPerturbation {
            manifold: R3xSO3,
            gamma: 0.3,
        })
        .run(&mut StdRng::seed_from_u64(5))
        .unwrap()
    };
    let steered = run();
    let (rp, rs) = (
        mean_reward(&plain.particles),
        mean_reward(&steered.particles),
    );
    eprintln!("mean reward: plain {rp:.3}, steered {rs:.3}");
    assert!(
        rs > rp + 0.1,
        "steering did not help: plain {rp:.3}, steered {rs:.3}"
    );
    assert!(steered.diagnostics.iter().all(|d| d.ess.is_finite()));
    // Same seed, same poses.
    let again = run();
    for (a, b) in steered.particles.iter().zip(&again.particles) {
        assert_eq!(a.to_matrix4(), b.to_matrix4());
    }
}
