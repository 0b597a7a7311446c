//! The early ESS-collapse warning (`SmcOutput::warnings`): a sharp tilt at an early event on a
//! bimodal prior trips it; a mild one, or a sharp one late in the run, does not.

use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::exact::{GaussianMixture, GaussianMixtureDdpm, QuadraticReward, VpSchedule};
use smc_core::{EARLY_ESS_COLLAPSE_FRACTION, Schedule, Smc, SmcConfig, SmcOutput, SmcWarning};

fn bimodal() -> GaussianMixtureDdpm {
    GaussianMixtureDdpm {
        data: GaussianMixture::new(&[0.5, 0.5], &[-2.0, 2.0], &[0.3, 0.3]).unwrap(),
        schedule: VpSchedule::linear(50, 0.005, 0.25),
    }
}

fn run(temperature: f64, events: &[usize]) -> SmcOutput<f64> {
    let reward = QuadraticReward {
        center: 2.0,
        curvature: 1.0,
    };
    let config = SmcConfig::new(500, temperature, Schedule::intermittent(events.to_vec()));
    Smc::new(&bimodal(), &reward, config)
        .run(&mut StdRng::seed_from_u64(5))
        .unwrap()
}

#[test]
fn a_sharp_early_tilt_on_a_bimodal_prior_warns() {
    let out = run(0.01, &[45, 30, 10]);
    let warnings = out.warnings();
    assert!(!warnings.is_empty(), "{:?}", out.diagnostics);
    let SmcWarning::EarlyEssCollapse {
        level,
        num_steps,
        ess,
        n_particles,
    } = warnings[0];
    assert_eq!((level, num_steps, n_particles), (45, 50, 500));
    assert!(ess < EARLY_ESS_COLLAPSE_FRACTION * 500.0);
    assert!(warnings.iter().all(|w| match w {
        SmcWarning::EarlyEssCollapse { level, .. } => 2 * level > 50,
    }));
    let message = warnings[0].to_string();
    assert!(
        message.contains("ESS collapsed") && message.contains("level 45"),
        "{message}"
    );
    let flagged = out.diagnostics.iter().find(|d| d.level == 45).unwrap();
    assert!(flagged.is_early_ess_collapse(500, 50));
}

#[test]
fn a_mild_tilt_does_not_warn() {
    let out = run(10.0, &[45, 30, 10]);
    assert!(out.warnings().is_empty(), "{:?}", out.warnings());
    assert!(out.diagnostics.iter().all(|d| d.ess > 0.5 * 500.0));
}

#[test]
fn a_sharp_tilt_late_in_the_run_does_not_warn() {
    // Level 25 is not early for T = 50 (the warning needs t > T/2).
    let out = run(1e-4, &[25, 10]);
    let late = out.diagnostics.iter().find(|d| d.level == 25).unwrap();
    assert!(late.ess < EARLY_ESS_COLLAPSE_FRACTION * 500.0, "{late:?}");
    assert!(out.warnings().is_empty(), "{:?}", out.warnings());
}

#[test]
fn plain_sampling_never_warns() {
    let out = Smc::new(
        &bimodal(),
        &|_: &f64| 0.0,
        SmcConfig::new(10, 1.0, Schedule::never()),
    )
    .run(&mut StdRng::seed_from_u64(0))
    .unwrap();
    assert!(out.warnings().is_empty());
}
