//! Weight averaging: the parameter-wise mean of several trained networks of one architecture.
//!
//! Averaging the checkpoints of the last epochs of one run (stochastic weight averaging,
//! Izmailov et al. 2018; an exponential moving average of the weights is the same idea applied
//! at every step) gives a network at the centre of the region the optimiser wanders through at
//! the end of training. For a diffusion model that smooths the noise of the last updates out of
//! the predicted ε. The checkpoints must come from one run (or one warm start): networks
//! trained from different initialisations sit in different basins, and their mean is not a
//! trained network.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};

use grasp_priors::checkpoint::{Checkpoint, LearnedModel};
use grasp_priors::error::PriorError;

/// Loads the checkpoints `inputs` (at least one, all of kind `M` with the same configuration)
/// and returns their parameter-wise mean with that configuration.
pub fn average_checkpoints<M: LearnedModel>(
    inputs: &[Checkpoint],
    device: &Device,
) -> Result<(M, M::Config), PriorError> {
    let (first, rest) = inputs
        .split_first()
        .ok_or_else(|| PriorError::InvalidConfig("no checkpoint to average".into()))?;
    let (model, config) = first.load::<M>(device)?;
    let mut others = Vec::with_capacity(rest.len());
    for input in rest {
        let (other, other_config) = input.load::<M>(device)?;
        if other_config != config {
            return Err(PriorError::Mismatch {
                path: input.meta.clone(),
                expected: M::KIND.name().into(),
                message: format!(
                    "its configuration differs from that of {}",
                    first.meta.display()
                ),
            });
        }
        others.push(other);
    }
    Ok((mean_of(model, &others), config))
}

/// The parameter-wise mean of `first` and `others`, which must share one architecture (one
/// configuration): `first`'s parameter ids are kept.
pub fn mean_of<M: Module>(first: M, others: &[M]) -> M {
    let mut sums = ParameterSums::default();
    for other in others {
        sums.cursor = 0;
        other.visit(&mut sums);
    }
    let mut mapper = AddAndScale {
        sums: sums.flat,
        cursor: 0,
        scale: 1.0 / (others.len() + 1) as f32,
    };
    first.map(&mut mapper)
}

/// Running sums of the float parameters of the visited networks, flattened, in visiting order
/// (the same for every network of one architecture).
#[derive(Default)]
struct ParameterSums {
    flat: Vec<Tensor<1>>,
    cursor: usize,
}

impl ModuleVisitor for ParameterSums {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let value = param.val();
        let count = value.shape().num_elements();
        let flat = value.reshape([count]);
        match self.flat.get_mut(self.cursor) {
            Some(sum) => *sum = sum.clone() + flat,
            None => self.flat.push(flat),
        }
        self.cursor += 1;
    }
}

/// Adds the sum of the other networks to each parameter of the first and scales by `1 / n`.
struct AddAndScale {
    sums: Vec<Tensor<1>>,
    cursor: usize,
    scale: f32,
}

impl ModuleMapper for AddAndScale {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let sum = self.sums.get(self.cursor).cloned();
        self.cursor += 1;
        let scale = self.scale;
        param.map(|value| {
            let shape = value.shape();
            match sum {
                Some(sum) => (value + sum.reshape(shape)).mul_scalar(scale),
                // No other network (a mean of one): the parameter itself.
                None => value,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_priors::config::GraspGenConfig;
    use grasp_priors::graspgen::EpsNet;
    use grasp_priors::training_device;

    fn small() -> GraspGenConfig {
        GraspGenConfig {
            head: vec![16],
            ..GraspGenConfig::default()
        }
    }

    fn values(model: &EpsNet) -> Vec<f32> {
        struct Collect(Vec<f32>);
        impl ModuleVisitor for Collect {
            fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
                self.0.extend(param.val().into_data().iter::<f32>());
            }
        }
        let mut collect = Collect(Vec::new());
        model.visit(&mut collect);
        collect.0
    }

    #[test]
    fn the_mean_of_three_networks_is_their_parameter_wise_mean() {
        let device = training_device();
        let nets: Vec<EpsNet> = (0..3)
            .map(|seed| EpsNet::new(&small(), seed, &device).unwrap())
            .collect();
        let expected: Vec<f32> = {
            let v: Vec<Vec<f32>> = nets.iter().map(values).collect();
            (0..v[0].len())
                .map(|i| (v[0][i] + v[1][i] + v[2][i]) / 3.0)
                .collect()
        };
        assert!(expected.len() > 1000);
        let mean = mean_of(nets[0].clone(), &nets[1..]);
        let got = values(&mean);
        assert_eq!(got.len(), expected.len());
        let worst = got
            .iter()
            .zip(&expected)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-6, "largest deviation from the mean {worst}");
        // Differently seeded networks differ, so the mean is not just one of them.
        assert!(
            values(&nets[0])
                .iter()
                .zip(&got)
                .any(|(a, b)| (a - b).abs() > 1e-3)
        );
    }

    #[test]
    fn a_mean_of_one_network_is_that_network() {
        let device = training_device();
        let net = EpsNet::new(&small(), 7, &device).unwrap();
        assert_eq!(values(&mean_of(net.clone(), &[])), values(&net));
    }

    #[test]
    fn checkpoints_of_other_configurations_or_none_at_all_are_errors() {
        let device = training_device();
        let dir = std::env::temp_dir().join(format!("s2g_average_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (Checkpoint::at(dir.join("a")), Checkpoint::at(dir.join("b")));
        let config_a = small();
        let config_b = GraspGenConfig {
            kappa: config_a.kappa * 2.0,
            ..small()
        };
        a.save(&EpsNet::new(&config_a, 0, &device).unwrap(), &config_a)
            .unwrap();
        b.save(&EpsNet::new(&config_b, 1, &device).unwrap(), &config_b)
            .unwrap();
        let err = average_checkpoints::<EpsNet>(&[a.clone(), b.clone()], &device)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("b.json") && err.contains("configuration differs"),
            "{err}"
        );
        assert!(average_checkpoints::<EpsNet>(&[], &device).is_err());
        let (_, config) = average_checkpoints::<EpsNet>(&[a.clone(), a], &device).unwrap();
        assert_eq!(config.kappa, config_a.kappa);
        std::fs::remove_dir_all(&dir).ok();
    }
}
