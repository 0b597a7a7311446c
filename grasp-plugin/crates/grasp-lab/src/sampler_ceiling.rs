//! What the single-arm DDPM sampler itself loses on a smooth grasp density.
//!
//! The oracle of [`prior_quality`](super::prior_quality) is the exact ε of each held-out
//! object's ground-truth grasps as points. Its posterior at the last level singles out the one
//! data grasp a state is nearest and snaps to it, which a network that has learned a continuous
//! density cannot do. Here the same points are smoothed by a Gaussian kernel of a given
//! bandwidth ([`EmpiricalNoise::with_bandwidth`]) and, per bandwidth, three sets of samples go
//! through the physics hold test:
//!
//! * exact draws from the smoothed density (a data grasp plus the kernel's noise): what a
//!   sampler without discretisation error would return from that density;
//! * plain DDPM with the density's exact ε (`T` steps, no fit step);
//! * the same followed by the configured fit steps.
//!
//! The gap between the first and the second is the sampler's discretisation error on a density
//! that smooth, with no network error at all.

use nalgebra::Vector6;
use serde::Serialize;

use super::prior_quality::{count_holding, hold_body, object_rng};
use grasp_core::robot::Gripper;
use grasp_physics::HoldConfig;
use grasp_priors::{DdpmSchedule, EmpiricalNoise, GraspGenPrior, ObjectFrame, PriorError};
use grasp_train::data::training_set::LoadedObject;
use manifolds::SE3;

/// A kernel bandwidth in physical units: the same standard deviation on each translation axis
/// and on each rotation-vector component.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bandwidth {
    /// Translation standard deviation per axis, metres.
    pub translation_m: f64,
    /// Rotation standard deviation per rotation-vector component, radians.
    pub rotation_rad: f64,
}

impl Bandwidth {
    /// The bandwidth in the GraspGen chart (`κ·t` and `log R / π`).
    pub fn in_chart(&self, kappa: f64) -> [f64; 6] {
        let (t, r) = (
            self.translation_m * kappa,
            self.rotation_rad / std::f64::consts::PI,
        );
        [t, t, t, r, r, r]
    }
}

/// Hold rates of the three sample sets at one bandwidth.
#[derive(Clone, Debug, Serialize)]
pub struct CeilingRow {
    /// The kernel bandwidth.
    pub bandwidth: Bandwidth,
    /// Share of exact draws from the smoothed density that hold.
    pub density_hold_rate: f64,
    /// Share of plain DDPM samples (exact ε of the smoothed density, no fit step) that hold.
    pub ddpm_hold_rate: f64,
    /// Share of DDPM samples followed by the fit steps that hold.
    pub fit_hold_rate: f64,
    /// Per object: id and the three rates in the order above.
    pub per_object: Vec<(String, f64, f64, f64)>,
}

/// The sweep over bandwidths.
#[derive(Clone, Debug, Serialize)]
pub struct SamplerCeiling {
    /// Objects with at least one ground-truth positive (the others have no density).
    pub objects: usize,
    /// Objects left out because they have no positive.
    pub objects_without_positives: usize,
    /// Samples hold-tested per object and set.
    pub samples_per_object: usize,
    /// DDPM levels `T`.
    pub num_steps: usize,
    /// Fit steps of the third set.
    pub fit_steps: usize,
    /// One row per bandwidth, in the order given.
    pub rows: Vec<CeilingRow>,
}

/// Runs the sweep on `objects` (their positives define each density) under `schedule` and the
/// chart scale `kappa`. `on_object` is called after each object of each bandwidth (a progress
/// hook). Same `seed`, same result.
#[allow(clippy::too_many_arguments)]
pub fn sampler_ceiling(
    objects: &[LoadedObject],
    schedule: &DdpmSchedule,
    kappa: f64,
    gripper: &Gripper,
    bandwidths: &[Bandwidth],
    fit_steps: usize,
    samples: usize,
    seed: u64,
    on_object: &mut dyn FnMut(),
) -> Result<SamplerCeiling, PriorError> {
    let hold = HoldConfig::default();
    let mut graspable = Vec::new();
    for o in objects {
        let positives: Vec<SE3> = o.grasps.positives().copied().collect();
        let frame = ObjectFrame::of_cloud(&o.grasps.cloud, kappa)?;
        let Some(points) = EmpiricalNoise::new(&positives, &frame, schedule.clone()) else {
            continue;
        };
        graspable.push((o, frame, points, hold_body(o)));
    }
    let mut rows = Vec::with_capacity(bandwidths.len());
    for bandwidth in bandwidths {
        let mut per_object = Vec::with_capacity(graspable.len());
        let mut held = [0usize; 3];
        for (k, (o, frame, points, body)) in graspable.iter().enumerate() {
            let density = points.clone().with_bandwidth(bandwidth.in_chart(kappa))?;
            // One stream per object, the same at every bandwidth, so rows are paired.
            let mut rng = object_rng(seed, k);
            let exact: Vec<SE3> = density
                .sample_density(samples, &mut rng)
                .iter()
                .map(|x: &Vector6<f64>| frame.decode(x))
                .collect();
            let plain = GraspGenPrior::with_predictor(density, schedule.clone(), *frame);
            let ddpm = plain.sample(samples, &mut rng);
            let fitted = plain.with_fit_steps(fit_steps).sample(samples, &mut rng);
            let mut rates = [0.0; 3];
            for (set, poses) in [exact, ddpm, fitted].iter().enumerate() {
                let passed = count_holding(body.as_ref(), gripper, poses, &hold);
                held[set] += passed;
                rates[set] = passed as f64 / samples.max(1) as f64;
            }
            per_object.push((o.id.clone(), rates[0], rates[1], rates[2]));
            on_object();
        }
        let tested = (graspable.len() * samples).max(1) as f64;
        rows.push(CeilingRow {
            bandwidth: *bandwidth,
            density_hold_rate: held[0] as f64 / tested,
            ddpm_hold_rate: held[1] as f64 / tested,
            fit_hold_rate: held[2] as f64 / tested,
            per_object,
        });
    }
    Ok(SamplerCeiling {
        objects: graspable.len(),
        objects_without_positives: objects.len() - graspable.len(),
        samples_per_object: samples,
        num_steps: schedule.num_steps(),
        fit_steps,
        rows,
    })
}

/// The picture's x axis: the kernel size when one number describes every sweep point (both
/// parts equal, or one part zero throughout), else the sweep point's index.
pub fn sweep_axis(translation_mm: &[f64], rotation_deg: &[f64]) -> (&'static str, Vec<f64>) {
    if translation_mm == rotation_deg {
        (
            "kernel: mm per axis = degrees per component",
            translation_mm.to_vec(),
        )
    } else if rotation_deg.iter().all(|r| *r == 0.0) {
        (
            "kernel: translation, mm per axis (no rotation kernel)",
            translation_mm.to_vec(),
        )
    } else if translation_mm.iter().all(|t| *t == 0.0) {
        (
            "kernel: rotation, degrees per component (no translation kernel)",
            rotation_deg.to_vec(),
        )
    } else {
        (
            "sweep point (kernels in the order given)",
            (0..translation_mm.len()).map(|i| i as f64).collect(),
        )
    }
}

/// Pairs the two lists into bandwidths; their lengths must match and every entry must be a
/// finite, non-negative number.
pub fn bandwidths(translation_mm: &[f64], rotation_deg: &[f64]) -> Result<Vec<Bandwidth>, String> {
    if translation_mm.len() != rotation_deg.len() {
        return Err(format!(
            "--translation-mm has {} entries and --rotation-deg {}; they are paired, so give as many of each",
            translation_mm.len(),
            rotation_deg.len()
        ));
    }
    if translation_mm.is_empty() {
        return Err("give at least one bandwidth (--translation-mm and --rotation-deg)".into());
    }
    for (flag, values) in [
        ("--translation-mm", translation_mm),
        ("--rotation-deg", rotation_deg),
    ] {
        if let Some(v) = values.iter().find(|v| !v.is_finite() || **v < 0.0) {
            return Err(format!("{flag}: {v} is not a finite number ≥ 0"));
        }
    }
    Ok(translation_mm
        .iter()
        .zip(rotation_deg)
        .map(|(t, r)| Bandwidth {
            translation_m: t * 1e-3,
            rotation_rad: r.to_radians(),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bandwidths_map_to_chart_units() {
        let b = Bandwidth {
            translation_m: 0.01,
            rotation_rad: std::f64::consts::PI / 10.0,
        };
        let h = b.in_chart(5.0);
        for d in 0..3 {
            assert!((h[d] - 0.05).abs() < 1e-15, "{h:?}");
            assert!((h[d + 3] - 0.1).abs() < 1e-15, "{h:?}");
        }
    }

    #[test]
    fn bandwidth_lists_must_pair_and_be_non_negative() {
        assert!(
            bandwidths(&[1.0, 2.0], &[1.0])
                .unwrap_err()
                .contains("paired")
        );
        assert!(bandwidths(&[], &[]).is_err());
        assert!(
            bandwidths(&[1.0], &[-2.0])
                .unwrap_err()
                .contains("--rotation-deg: -2")
        );
        let b = bandwidths(&[5.0], &[180.0]).unwrap();
        assert!((b[0].translation_m - 0.005).abs() < 1e-15);
        assert!((b[0].rotation_rad - std::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn the_picture_uses_one_kernel_size_where_one_describes_the_sweep() {
        assert_eq!(sweep_axis(&[1.0, 2.0], &[1.0, 2.0]).1, vec![1.0, 2.0]);
        assert_eq!(sweep_axis(&[1.0, 2.0], &[0.0, 0.0]).1, vec![1.0, 2.0]);
        assert_eq!(sweep_axis(&[0.0, 0.0], &[3.0, 4.0]).1, vec![3.0, 4.0]);
        assert_eq!(sweep_axis(&[0.0, 5.0], &[5.0, 0.0]).1, vec![0.0, 1.0]);
    }
}
