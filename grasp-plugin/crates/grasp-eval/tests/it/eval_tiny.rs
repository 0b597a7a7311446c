//! A tiny end-to-end evaluation: two generated large-scale scenes, the real sampling-baseline
//! runner with hold tests, the harness writing results.jsonl and table.md, and a resume.

use grasp_eval::MethodRunner;
use grasp_eval::large_scale::{LargeScaleConfig, generate};
use grasp_eval::records::{RESULTS_FILE, read_records};
use grasp_eval::runner::SamplerRunner;
use grasp_eval::sampler::SamplerConfig;
use grasp_eval::suite::{RunInfo, run_suite};
use grasp_physics::HoldConfig;
use grasp_train::data::pipeline::ArmKind;

#[test]
fn tiny_suite_runs_end_to_end_and_resumes() {
    let dir = std::env::temp_dir().join(format!("s2g_eval_tiny_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let sampler = SamplerConfig {
        surface_points: 120,
        ..SamplerConfig::default()
    };
    let config = LargeScaleConfig {
        objects: 1,
        scenes_per_object: 2,
        max_attempts: 8,
        sampler: sampler.clone(),
        ..LargeScaleConfig::paper(ArmKind::Single, 21)
    };
    let (kept, dropped) = generate(&config, &config.slots(), &dir.join("scenes")).unwrap();
    assert_eq!(kept.len() + dropped.len(), 2);
    assert!(
        !kept.is_empty(),
        "no feasible scene among 2 slots x 8 attempts"
    );
    let scenes: Vec<_> = kept.into_iter().map(|(_, c)| c).collect();

    let runner = SamplerRunner {
        sampler,
        hold: Some(HoldConfig::default()),
    };
    let info = RunInfo {
        title: "tiny".into(),
        methods: runner.methods(),
        n: 5,
        seed: 1,
        scenes: "tiny".into(),
        shard: None,
    };
    let out = dir.join("run");
    let s = run_suite(&info, &scenes, &runner, &out, false).unwrap();
    assert_eq!((s.ran, s.failed), (3 * scenes.len(), 0));
    let records = read_records(&out.join(RESULTS_FILE)).unwrap();
    assert_eq!(records.len(), 3 * scenes.len());
    for r in &records {
        let m = r.metrics.as_ref().unwrap();
        assert!(m.count <= 5);
        // Every returned grasp was hold-tested, so SR_hold is defined whenever grasps exist.
        assert_eq!(m.sr_hold.is_some(), m.count > 0, "{}/{}", r.scene, r.method);
        if r.method == "sampler-reject" {
            assert!(r.grasps.iter().all(|g| g.feasibility > 0.0));
        }
    }
    let png = std::fs::read(out.join("metrics.png")).unwrap();
    assert!(
        png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 1000,
        "metrics.png is a PNG"
    );
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    for m in SamplerRunner::METHODS {
        assert!(table.contains(&format!("| {m} |")), "{table}");
    }
    let again = run_suite(&info, &scenes, &runner, &out, false).unwrap();
    assert_eq!((again.ran, again.skipped), (0, 3 * scenes.len()));
    std::fs::remove_dir_all(&dir).ok();
}
