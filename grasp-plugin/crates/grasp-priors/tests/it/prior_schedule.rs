//! Noise schedules against closed-form values.

use grasp_priors::config::{DagDiffConfig, DdpmScheduleConfig};
use grasp_priors::{DdpmSchedule, VeSchedule};
use std::f64::consts::FRAC_PI_2;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn translation_betas_are_scaled_linear_and_alpha_bar_is_their_product() {
    let cfg = DdpmScheduleConfig::default();
    let s = DdpmSchedule::new(&cfg);
    assert_eq!(s.num_steps(), 10);
    // Endpoints and the midpoint in √β space.
    assert!(close(s.beta(1)[0], cfg.beta_start, 1e-12));
    assert!(close(s.beta(10)[2], cfg.beta_end, 1e-12));
    let mid = ((cfg.beta_start.sqrt() + cfg.beta_end.sqrt()) / 2.0).powi(2);
    let b55 =
        (cfg.beta_start.sqrt() + 4.5 / 9.0 * (cfg.beta_end.sqrt() - cfg.beta_start.sqrt())).powi(2);
    assert!(close(b55, mid, 1e-12));
    // ᾱ_t = Π (1 − β_k), computed here independently from the closed-form β_k.
    let mut ab = 1.0;
    for t in 1..=10 {
        let b = (cfg.beta_start.sqrt()
            + (t - 1) as f64 / 9.0 * (cfg.beta_end.sqrt() - cfg.beta_start.sqrt()))
        .powi(2);
        ab *= 1.0 - b;
        for d in 0..3 {
            assert!(close(s.alpha_bar(t)[d], ab, 1e-12), "t={t} d={d}");
        }
    }
    // The defaults reach almost pure noise at T.
    assert!(s.alpha_bar(10)[0] < 0.01 && s.alpha_bar(10)[0] > 0.001);
    // ... and the first step barely blurs (2 mm at κ = 5): the sample is E[x0 | x_1].
    assert!((1.0 - s.alpha_bar(1)[0]).sqrt() < 0.011);
    assert_eq!(s.alpha_bar(0), [1.0; 6]);
}

#[test]
fn rotation_alpha_bar_is_the_squared_cosine_ratio() {
    let cfg = DdpmScheduleConfig::default();
    let s = DdpmSchedule::new(&cfg);
    let f = |t: f64| (((t / 10.0) + 0.008) / 1.008 * FRAC_PI_2).cos().powi(2);
    for t in 1..10 {
        for d in 3..6 {
            assert!(
                close(s.alpha_bar(t)[d], f(t as f64) / f(0.0), 1e-12),
                "t={t} d={d}"
            );
        }
    }
    // At T the cosine reaches 0 and the cap 0.999 keeps ᾱ_T = 0.001·ᾱ_{T−1}.
    assert!(close(s.beta(10)[4], 0.999, 1e-12));
    assert!(close(s.alpha_bar(10)[5], 0.001 * f(9.0) / f(0.0), 1e-9));
    // Rotations and translations really differ (compositional schedule): at T rotations are
    // almost pure noise while translations keep ~0.4 % of the signal.
    assert!(s.alpha_bar(10)[0] > 100.0 * s.alpha_bar(10)[3]);
    assert!((s.alpha_bar(9)[0] - s.alpha_bar(9)[3]).abs() > 0.01);
}

#[test]
fn posterior_std_and_mean_match_ddpm_formulas() {
    let s = DdpmSchedule::new(&DdpmScheduleConfig::default());
    assert_eq!(s.posterior_std(1), [0.0; 6]);
    for t in 2..=10 {
        let (ab, abp, b) = (s.alpha_bar(t), s.alpha_bar(t - 1), s.beta(t));
        let (c0, ct) = s.posterior_mean_coefficients(t);
        for d in 0..6 {
            let var = b[d] * (1.0 - abp[d]) / (1.0 - ab[d]);
            assert!(close(s.posterior_std(t)[d], var.sqrt(), 1e-12));
            // The posterior of a noise-free x0 must be consistent: plugging x_t = √ᾱ_t x0 gives
            // μ = √ᾱ_{t−1} x0.
            let x0 = 0.37;
            let mu = c0[d] * x0 + ct[d] * ab[d].sqrt() * x0;
            assert!(close(mu, abp[d].sqrt() * x0, 1e-9), "t={t} d={d}");
        }
    }
    assert!(s.noise_scale(10) > s.noise_scale(2) && s.noise_scale(1) == 0.0);
}

#[test]
fn ve_sigma_is_geometric_then_flat() {
    let cfg = DagDiffConfig::default();
    let s = VeSchedule::new(&cfg);
    assert_eq!(s.num_steps(), 225);
    assert!(close(s.sigma(225), cfg.sigma_max, 1e-12));
    assert!(close(s.sigma(26), cfg.sigma_min, 1e-12));
    let ratio = (cfg.sigma_max / cfg.sigma_min).powf(1.0 / 199.0);
    for t in 27..=225 {
        assert!(close(s.sigma(t) / s.sigma(t - 1), ratio, 1e-9), "t={t}");
    }
    for t in 1..=25 {
        assert_eq!(s.sigma(t), cfg.sigma_min);
        assert!(!s.is_noisy(t));
    }
    assert!(s.is_noisy(26));
    // Closed form at one interior level.
    let t = 126;
    let want = cfg.sigma_min * (cfg.sigma_max / cfg.sigma_min).powf(100.0 / 199.0);
    assert!(close(s.sigma(t), want, 1e-12));
}
