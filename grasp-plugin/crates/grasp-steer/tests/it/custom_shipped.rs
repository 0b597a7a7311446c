//! A user's model that wraps the shipped network gives, through the plug-in path, the shipped
//! prior's run record byte for byte (only `prior` differs), for every method.

use std::sync::Arc;

use grasp_core::scene::builtin;
use grasp_steer::{EpsModel, Method, PriorRecord, RunOutput, ScoreModel, Steer2Grasp, SteerConfig};

use super::models::{ShippedEps, ShippedScore};

/// The record as JSON without timing, with `prior` set to the shipped one's.
fn normalised(mut out: RunOutput) -> String {
    out.prior = PriorRecord::from("shipped");
    out.to_json(false)
}

#[test]
fn single_arm_every_method_matches_the_shipped_prior_byte_for_byte() {
    let model = ShippedEps::new();
    let config = SteerConfig {
        n: 8,
        oversample_m: 16,
        ..SteerConfig::single_arm()
    };
    for method in Method::ALL {
        let run = Steer2Grasp::single(builtin::load("single_arm_shelf").unwrap())
            .method(method)
            .config(config.clone());
        let shipped = run.run(5).unwrap();
        let custom = run
            .clone()
            .custom_prior(Arc::clone(&model) as Arc<dyn EpsModel>)
            .run(5)
            .unwrap();
        assert_eq!(
            custom.prior,
            PriorRecord::custom("shipped-graspgen-via-trait"),
            "{method:?}"
        );
        assert_eq!(shipped.prior, PriorRecord::from("shipped"));
        assert!(!shipped.grasps.is_empty() || method == Method::Rejection);
        assert_eq!(
            normalised(custom),
            normalised(shipped),
            "{method:?}: the plug-in path changed the record"
        );
    }
}

#[test]
fn dual_arm_every_method_matches_the_shipped_prior_byte_for_byte() {
    let model = ShippedScore::new();
    let config = SteerConfig {
        n: 4,
        oversample_m: 6,
        ..SteerConfig::dual_arm()
    };
    for method in Method::ALL {
        let run = Steer2Grasp::dual(builtin::load("dual_arm_box").unwrap())
            .method(method)
            .config(config.clone());
        let shipped = run.run(2).unwrap();
        let custom = run
            .clone()
            .custom_prior(Arc::clone(&model) as Arc<dyn ScoreModel>)
            .run(2)
            .unwrap();
        let json = custom.to_json(false);
        assert!(
            json.contains(r#""prior": {"#) && json.contains(r#""kind": "custom""#),
            "{method:?}: {}",
            &json[..json.len().min(600)]
        );
        assert_eq!(
            normalised(custom),
            normalised(shipped),
            "{method:?}: the plug-in path changed the record"
        );
    }
}

#[test]
fn the_custom_prior_record_reads_back_and_weights_stay_a_string() {
    let json = serde_json::to_string(&PriorRecord::custom("m")).unwrap();
    assert_eq!(json, r#"{"kind":"custom","name":"m"}"#);
    let back: PriorRecord = serde_json::from_str(&json).unwrap();
    assert_eq!(back, PriorRecord::custom("m"));
    assert_eq!(
        serde_json::to_string(&PriorRecord::from("shipped")).unwrap(),
        r#""shipped""#
    );
}
