//! A user's model with a bad output (NaN, infinity, a missing row, an error, a panic) or an
//! unusable schedule stops the run with an error naming the model, never a panic or NaN grasps.

use std::sync::Arc;

use grasp_core::scene::builtin;
use grasp_priors::config::DdpmScheduleConfig;
use grasp_steer::custom::SE3;
use grasp_steer::{
    EpsModel, LangevinSchedule, Method, ObjectCondition, ScoreModel, Steer2Grasp, SteerConfig,
    SteerError,
};

use super::models::{Broken, Fault};

fn single(model: Broken, method: Method) -> String {
    let err = Steer2Grasp::single(builtin::load("single_arm_shelf").unwrap())
        .custom_prior(Arc::new(model) as Arc<dyn EpsModel>)
        .method(method)
        .config(SteerConfig {
            n: 4,
            oversample_m: 4,
            ..SteerConfig::single_arm()
        })
        .run(0)
        .unwrap_err();
    assert!(matches!(err, SteerError::CustomPrior { .. }), "{err:?}");
    err.to_string()
}

#[test]
fn bad_eps_outputs_are_named_errors_for_every_method() {
    for method in Method::ALL {
        let e = single(
            Broken {
                fault: Fault::Nan,
                from: 7,
            },
            method,
        );
        assert!(
            e.contains("custom prior `broken`")
                && e.contains("NaN for state 1, entry 2, at level 7"),
            "{method:?}: {e}"
        );
    }
    let cases = [
        (Fault::Infinite, "inf for state 0, entry 0, at level 10"),
        (Fault::OneRowShort, "3 row(s) for 4 state(s) at level 10"),
        (Fault::Error, "eps failed at level 10: the GPU went away"),
        (Fault::Panic, "panicked: index out of range in my network"),
    ];
    for (fault, expected) in cases {
        let e = single(Broken { fault, from: 10 }, Method::Fk);
        assert!(e.contains(expected), "{fault:?}: {e}");
    }
}

#[test]
fn bad_score_outputs_are_named_errors() {
    let config = SteerConfig {
        n: 3,
        oversample_m: 3,
        ..SteerConfig::dual_arm()
    };
    for (fault, expected) in [
        (
            Fault::Nan,
            "score returned NaN for state 1, entry 2, at level 100",
        ),
        (Fault::OneRowShort, "2 row(s) for 3 state(s) at level 100"),
    ] {
        let err = Steer2Grasp::dual(builtin::load("dual_arm_box").unwrap())
            .custom_prior(Arc::new(Broken { fault, from: 100 }) as Arc<dyn ScoreModel>)
            .method(Method::Fk)
            .config(config.clone())
            .run(0)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("custom prior `broken`") && err.contains(expected),
            "{fault:?}: {err}"
        );
    }
}

/// A model whose schedule or κ is unusable.
struct BadSchedule {
    kappa: f64,
    beta_end: f64,
}

impl EpsModel for BadSchedule {
    fn name(&self) -> String {
        "bad-schedule".into()
    }
    fn schedule(&self) -> DdpmScheduleConfig {
        DdpmScheduleConfig {
            beta_end: self.beta_end,
            ..DdpmScheduleConfig::default()
        }
    }
    fn kappa(&self) -> f64 {
        self.kappa
    }
    fn eps(&self, _: usize, x: &[[f64; 6]], _: &ObjectCondition) -> Result<Vec<[f64; 6]>, String> {
        Ok(vec![[0.0; 6]; x.len()])
    }
}

impl ScoreModel for BadSchedule {
    fn name(&self) -> String {
        "bad-schedule".into()
    }
    fn schedule(&self) -> LangevinSchedule {
        LangevinSchedule {
            sigma_min: 2.0,
            ..LangevinSchedule::default()
        }
    }
    fn kappa(&self) -> f64 {
        self.kappa
    }
    fn score(
        &self,
        _: usize,
        _: f64,
        x: &[[SE3; 2]],
        _: &ObjectCondition,
    ) -> Result<Vec<[f64; 12]>, String> {
        Ok(vec![[0.0; 12]; x.len()])
    }
}

#[test]
fn an_unusable_schedule_or_kappa_is_refused_before_sampling() {
    let run = |model: BadSchedule| {
        Steer2Grasp::single(builtin::load("single_arm_shelf").unwrap())
            .custom_prior(Arc::new(model) as Arc<dyn EpsModel>)
            .run(0)
            .unwrap_err()
            .to_string()
    };
    let e = run(BadSchedule {
        kappa: 5.0,
        beta_end: 1.5,
    });
    assert!(
        e.contains("custom prior `bad-schedule`: unusable schedule"),
        "{e}"
    );
    let e = run(BadSchedule {
        kappa: f64::NAN,
        beta_end: 0.9,
    });
    assert!(e.contains("custom prior `bad-schedule`"), "{e}");
    let e = Steer2Grasp::dual(builtin::load("dual_arm_box").unwrap())
        .custom_prior(Arc::new(BadSchedule {
            kappa: 1.8,
            beta_end: 0.9,
        }) as Arc<dyn ScoreModel>)
        .run(0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sigma_min < sigma_max"), "{e}");
}
