//! Property tests of the parsers above `grasp-core` on arbitrary and mutated input: run records
//! (what `render` reads), evaluation results (`results.jsonl`, as resume and `eval merge` read
//! them), `run.json`, weight descriptions (`FILE.json` of a weight pair) and steer configs. Each
//! must return an error or a value, never panic, and each case must finish in under a second.

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;

use crate::records::{read_complete_records, read_records};
use crate::suite::RunInfo;
use grasp_priors::checkpoint::load_from_memory;
use grasp_priors::shipped::Shipped;
use grasp_priors::{Discriminator, inference_device};
use grasp_steer::SteerConfig;

const LIMIT: Duration = Duration::from_secs(1);

/// Replacement characters that break structure or numbers but add no digit, so a mutated
/// weight description never asks for a larger network than the shipped one.
const ALPHABET: &[u8] = b"e-+.,[]{}\":\n xtn";

fn mutate(text: &str, edits: &[(usize, u8)]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(pos, pick) in edits {
        let i = pos % bytes.len().max(1);
        if i < bytes.len() {
            bytes[i] = ALPHABET[pick as usize % ALPHABET.len()];
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn timed<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    let start = Instant::now();
    let out = f();
    let took = start.elapsed();
    prop_assert!(took < LIMIT, "{what} took {took:?}");
    Ok(out)
}

fn edits() -> impl Strategy<Value = Vec<(usize, u8)>> {
    prop::collection::vec((any::<usize>(), any::<u8>()), 1..6)
}

const RECORD: &str = r#"{"scene":"s00","method":"fk","n":2,"seed":1,"metrics":null,"seconds":0.5,"peak_memory_bytes":10,"error":"x","grasps":[]}"#;

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn run_records_never_panic(text in ".{0,300}", e in edits()) {
        let p = Path::new("run.json");
        timed("run record", || grasp_viz::render::run::parse_run(&text, p).map(|_| ()).ok())?;
        let framed = format!("{{\"schema\": \"{}\", {text}", grasp_steer::SCHEMA);
        timed("run record", || grasp_viz::render::run::parse_run(&framed, p).map(|_| ()).ok())?;
        let mutated = mutate(&framed, &e);
        timed("run record", || grasp_viz::render::run::parse_run(&mutated, p).map(|_| ()).ok())?;
    }

    #[test]
    fn results_logs_and_run_settings_never_panic(text in ".{0,300}", e in edits()) {
        let dir = std::env::temp_dir().join(format!(
            "s2g-eval-fuzz-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("results.jsonl");
        for body in [text.clone(), format!("{RECORD}\n{}", mutate(RECORD, &e))] {
            std::fs::write(&path, &body).unwrap();
            timed("results", || read_records(&path).map(|_| ()).ok())?;
            timed("results", || read_complete_records(&path).map(|_| ()).ok())?;
        }
        timed("run.json", || serde_json::from_str::<RunInfo>(&text).ok())?;
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn weight_descriptions_and_steer_configs_never_panic(text in ".{0,300}", e in edits(), cut in any::<usize>()) {
        let device = inference_device();
        let w = Discriminator::SHIPPED_WEIGHTS;
        let label = Path::new("fuzz.json");
        timed("weights json", || load_from_memory::<Discriminator>(&text, w, label, &device).map(|_| ()).ok())?;
        let meta = Discriminator::SHIPPED_META;
        let truncated = &meta[..cut % meta.len()];
        timed("weights json", || load_from_memory::<Discriminator>(truncated, w, label, &device).map(|_| ()).ok())?;
        let mutated = mutate(meta, &e);
        timed("weights json", || load_from_memory::<Discriminator>(&mutated, w, label, &device).map(|_| ()).ok())?;
        let base = SteerConfig::single_arm();
        let p = Path::new("steer.toml");
        timed("steer toml", || SteerConfig::from_toml_str(&text, &base, p).map(|_| ()).ok())?;
        let steer = mutate("particles = 64\ntau = 0.3\nsteps = [10, 5, 1]\nseed = 3\n", &e);
        timed("steer toml", || SteerConfig::from_toml_str(&steer, &base, p).map(|_| ()).ok())?;
    }
}
