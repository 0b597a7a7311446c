//! User models for the custom-prior tests: the shipped networks behind the public traits (so a
//! run through the plug-in path can be compared with the shipped one byte for byte), the exact
//! denoisers of a few grasps, and models whose outputs are broken on purpose.

use std::sync::{Arc, Mutex};

use grasp_priors::config::DdpmScheduleConfig;
use grasp_priors::{
    DagDiffConfig, DagDiffPrior, DdpmSchedule, EmpiricalNoise, EmpiricalScore, EpsNet,
    GraspGenConfig, GraspGenPrior, NoisePredictor, ScoreNet, ScorePredictor, Weights,
};
use grasp_steer::custom::SE3;
use grasp_steer::{EpsModel, LangevinSchedule, ObjectCondition, ScoreModel};
use nalgebra::Vector6;

/// The shipped ε-network, conditioned on the first object it is asked about.
pub struct ShippedEps {
    config: GraspGenConfig,
    inner: Mutex<(EpsNet, Option<GraspGenPrior>)>,
}

impl ShippedEps {
    pub fn new() -> Arc<Self> {
        let (net, config) = Weights::Shipped.load::<EpsNet>().unwrap();
        Arc::new(Self {
            config,
            inner: Mutex::new((net, None)),
        })
    }
}

impl EpsModel for ShippedEps {
    fn name(&self) -> String {
        "shipped-graspgen-via-trait".into()
    }
    fn schedule(&self) -> DdpmScheduleConfig {
        self.config.schedule.clone()
    }
    fn kappa(&self) -> f64 {
        self.config.kappa
    }
    fn fit_steps(&self) -> usize {
        self.config.fit_steps
    }
    fn eps(
        &self,
        t: usize,
        x_t: &[[f64; 6]],
        object: &ObjectCondition,
    ) -> Result<Vec<[f64; 6]>, String> {
        let mut inner = self.inner.lock().unwrap();
        let (net, conditioned) = &mut *inner;
        if conditioned.is_none() {
            *conditioned = Some(
                GraspGenPrior::new(net, &self.config, &object.cloud).map_err(|e| e.to_string())?,
            );
        }
        let xs: Vec<Vector6<f64>> = x_t.iter().map(|x| Vector6::from(*x)).collect();
        let mut out = Vec::new();
        conditioned
            .as_ref()
            .unwrap()
            .predictor()
            .predict_noise(t, &xs, &mut out);
        Ok(out.iter().map(|e| std::array::from_fn(|d| e[d])).collect())
    }
}

/// The shipped score network, conditioned on the first object it is asked about.
pub struct ShippedScore {
    config: DagDiffConfig,
    inner: Mutex<(ScoreNet, Option<DagDiffPrior>)>,
}

impl ShippedScore {
    pub fn new() -> Arc<Self> {
        let (net, config) = Weights::Shipped.load::<ScoreNet>().unwrap();
        Arc::new(Self {
            config,
            inner: Mutex::new((net, None)),
        })
    }
}

impl ScoreModel for ShippedScore {
    fn name(&self) -> String {
        "shipped-dagdiff-via-trait".into()
    }
    fn schedule(&self) -> LangevinSchedule {
        LangevinSchedule::from(&self.config)
    }
    fn kappa(&self) -> f64 {
        self.config.kappa
    }
    fn score(
        &self,
        t: usize,
        sigma: f64,
        x_t: &[[SE3; 2]],
        object: &ObjectCondition,
    ) -> Result<Vec<[f64; 12]>, String> {
        let mut inner = self.inner.lock().unwrap();
        let (net, conditioned) = &mut *inner;
        if conditioned.is_none() {
            *conditioned = Some(
                DagDiffPrior::new(net, &self.config, &object.cloud).map_err(|e| e.to_string())?,
            );
        }
        let mut out = Vec::new();
        conditioned
            .as_ref()
            .unwrap()
            .predictor()
            .predict_score(t, sigma, x_t, &mut out);
        Ok(out)
    }
}

/// The exact ε of a few world grasps (smoothed by a small kernel), `grasp_priors::oracle`.
pub struct FewGrasps {
    pub grasps: Vec<SE3>,
}

impl EpsModel for FewGrasps {
    fn name(&self) -> String {
        format!("exact-eps-of-{}-grasps", self.grasps.len())
    }
    fn schedule(&self) -> DdpmScheduleConfig {
        DdpmScheduleConfig::default()
    }
    fn kappa(&self) -> f64 {
        5.0
    }
    fn eps(
        &self,
        t: usize,
        x_t: &[[f64; 6]],
        object: &ObjectCondition,
    ) -> Result<Vec<[f64; 6]>, String> {
        let schedule = DdpmSchedule::new(&self.schedule());
        let oracle = EmpiricalNoise::new(&self.grasps, &object.frame, schedule)
            .ok_or("no grasps")?
            .with_bandwidth([0.02, 0.02, 0.02, 0.01, 0.01, 0.01])
            .map_err(|e| e.to_string())?;
        let xs: Vec<Vector6<f64>> = x_t.iter().map(|x| Vector6::from(*x)).collect();
        let mut out = Vec::new();
        oracle.predict_noise(t, &xs, &mut out);
        Ok(out.iter().map(|e| std::array::from_fn(|d| e[d])).collect())
    }
}

/// The exact score of a few world grasp pairs, `grasp_priors::oracle`.
pub struct FewPairs {
    pub pairs: Vec<[SE3; 2]>,
}

impl ScoreModel for FewPairs {
    fn name(&self) -> String {
        format!("exact-score-of-{}-pairs", self.pairs.len())
    }
    fn schedule(&self) -> LangevinSchedule {
        LangevinSchedule::default()
    }
    fn kappa(&self) -> f64 {
        1.8
    }
    fn score(
        &self,
        t: usize,
        sigma: f64,
        x_t: &[[SE3; 2]],
        object: &ObjectCondition,
    ) -> Result<Vec<[f64; 12]>, String> {
        let oracle = EmpiricalScore::new(&self.pairs, object.frame).ok_or("no pairs")?;
        let mut out = Vec::new();
        oracle.predict_score(t, sigma, x_t, &mut out);
        Ok(out)
    }
}

/// How a [`Broken`] model goes wrong, from level `from` down.
#[derive(Clone, Copy, Debug)]
pub enum Fault {
    Nan,
    Infinite,
    OneRowShort,
    Error,
    Panic,
}

/// A model that predicts zeros until level `from`, then fails with `fault`.
pub struct Broken {
    pub fault: Fault,
    pub from: usize,
}

impl Broken {
    fn rows<const W: usize>(&self, t: usize, n: usize) -> Result<Vec<[f64; W]>, String> {
        if t > self.from {
            return Ok(vec![[0.0; W]; n]);
        }
        match self.fault {
            Fault::Nan => Ok((0..n)
                .map(|i| std::array::from_fn(|d| if i == 1 && d == 2 { f64::NAN } else { 0.0 }))
                .collect()),
            Fault::Infinite => Ok(vec![[f64::INFINITY; W]; n]),
            Fault::OneRowShort => Ok(vec![[0.0; W]; n - 1]),
            Fault::Error => Err("the GPU went away".into()),
            Fault::Panic => panic!("index out of range in my network"),
        }
    }
}

impl EpsModel for Broken {
    fn name(&self) -> String {
        "broken".into()
    }
    fn schedule(&self) -> DdpmScheduleConfig {
        DdpmScheduleConfig::default()
    }
    fn kappa(&self) -> f64 {
        5.0
    }
    fn eps(
        &self,
        t: usize,
        x_t: &[[f64; 6]],
        _: &ObjectCondition,
    ) -> Result<Vec<[f64; 6]>, String> {
        self.rows(t, x_t.len())
    }
}

impl ScoreModel for Broken {
    fn name(&self) -> String {
        "broken".into()
    }
    fn schedule(&self) -> LangevinSchedule {
        LangevinSchedule::default()
    }
    fn kappa(&self) -> f64 {
        1.8
    }
    fn score(
        &self,
        t: usize,
        _: f64,
        x_t: &[[SE3; 2]],
        _: &ObjectCondition,
    ) -> Result<Vec<[f64; 12]>, String> {
        self.rows(t, x_t.len())
    }
}
