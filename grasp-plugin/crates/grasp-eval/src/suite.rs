//! The harness: every method on every scene (rayon over scenes, methods in turn within a
//! scene), one JSON line per (scene, method) appended to `<out>/results.jsonl`, resume by key,
//! deterministic shards, and `<out>/table.md` written atomically at the end. `<out>/run.json`
//! records the settings so that a resume with different settings, or a merge of unrelated runs,
//! is refused with the differing field named.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::case::EvalScene;
use super::error::{EvalError, io_err, write_atomic};
use super::large_scale::stream_seed;
use super::memory::peak_rss_bytes;
use super::metrics::scene_metrics;
use super::records::{RESULTS_FILE, Record, ResultsLog, latest, merge_dirs, read_records};
use super::runner::MethodRunner;
use super::table;

/// Domain tag of the per-scene method seeds (ASCII "s2g-meth").
pub const METHOD_STREAM: u64 = 0x7332_672d_6d65_7468;

/// `--shard i/n`: this process runs the scenes at canonical positions `p` with `p mod n = i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole run as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether the scene at canonical position `position` belongs to this shard.
    pub fn contains(&self, position: usize) -> bool {
        position % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = EvalError;
    fn from_str(s: &str) -> Result<Self, EvalError> {
        let bad = |why: &str| {
            EvalError::Input(format!(
                "--shard `{s}`: {why} (expected i/n with 0 <= i < n, e.g. 0/4)"
            ))
        };
        let (i, n) = s.split_once('/').ok_or_else(|| bad("no `/`"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| bad("i is not a non-negative integer"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("n is not a positive integer"))?;
        if count == 0 || index >= count {
            return Err(bad("out of range"));
        }
        Ok(Shard { index, count })
    }
}

/// The settings of one run directory (`run.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunInfo {
    /// Table title, e.g. `large-scale, single arm, panda`.
    pub title: String,
    /// Methods in table order.
    pub methods: Vec<String>,
    /// Grasps (pairs) per scene.
    pub n: usize,
    /// Run seed.
    pub seed: u64,
    /// Free-form description of the scene set (suite, arm, robot, scene count) for merge checks.
    pub scenes: String,
    /// The shard of the scene set this directory covers (`None`: the whole set, as `0/1`).
    /// `eval merge` uses it to refuse missing and duplicate shards.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
}

impl RunInfo {
    /// Names the first field where `other` differs (shards may differ in nothing).
    fn mismatch(&self, other: &RunInfo) -> Option<String> {
        let f = |name: &str, a: String, b: String| (a != b).then(|| format!("{name}: {a} vs {b}"));
        f("title", self.title.clone(), other.title.clone())
            .or_else(|| f("methods", self.methods.join(","), other.methods.join(",")))
            .or_else(|| f("n", self.n.to_string(), other.n.to_string()))
            .or_else(|| f("seed", self.seed.to_string(), other.seed.to_string()))
            .or_else(|| f("scenes", self.scenes.clone(), other.scenes.clone()))
    }

    /// The shard, `0/1` when none is recorded.
    pub fn shard(&self) -> Shard {
        self.shard.unwrap_or(Shard::ALL)
    }

    fn load(dir: &Path) -> Result<Option<RunInfo>, EvalError> {
        let path = dir.join("run.json");
        match std::fs::read_to_string(&path) {
            Ok(t) => serde_json::from_str(&t)
                .map(Some)
                .map_err(|e| EvalError::Parse {
                    path,
                    line: e.line(),
                    message: e.to_string(),
                }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(io_err(&path)(e)),
        }
    }
}

/// FNV-1a of a scene id: the per-scene seed must not depend on the scene's position, which
/// changes with sharding.
fn id_hash(id: &str) -> u64 {
    id.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

/// The seed every method gets in scene `id` (the same for all methods: common random numbers
/// make method differences less noisy).
pub fn scene_seed(seed: u64, id: &str) -> u64 {
    stream_seed(seed, METHOD_STREAM, &[id_hash(id)])
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunSummary {
    /// (scene, method) runs executed now.
    pub ran: usize,
    /// Runs skipped because `results.jsonl` already had them.
    pub skipped: usize,
    /// Runs that failed now.
    pub failed: usize,
}

/// Runs `info.methods` on `scenes` (already restricted to this shard) into `out`.
pub fn run_suite(
    info: &RunInfo,
    scenes: &[EvalScene],
    runner: &dyn MethodRunner,
    out: &Path,
    progress: bool,
) -> Result<RunSummary, EvalError> {
    let known = runner.methods();
    if let Some(m) = info.methods.iter().find(|m| !runner.accepts(m)) {
        return Err(EvalError::Input(format!(
            "--methods: unknown method `{m}` (known: {})",
            known.join(", ")
        )));
    }
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    match RunInfo::load(out)? {
        Some(prev) => {
            if let Some(d) = prev.mismatch(info) {
                return Err(EvalError::Input(format!(
                    "{}: resuming with different settings ({d}); use another --out",
                    out.join("run.json").display()
                )));
            }
            if prev.shard() != info.shard() {
                return Err(EvalError::Input(format!(
                    "{}: resuming shard {} as shard {}; use another --out",
                    out.join("run.json").display(),
                    prev.shard(),
                    info.shard()
                )));
            }
        }
        None => write_atomic(
            &out.join("run.json"),
            serde_json::to_string_pretty(info)
                .map_err(|e| EvalError::Input(e.to_string()))?
                .as_bytes(),
        )?,
    }
    let done: BTreeMap<(String, String), Record> = latest(read_records(&out.join(RESULTS_FILE))?)
        .into_iter()
        .filter(|(_, r)| r.error.is_none())
        .collect();
    let log = ResultsLog::open(out)?;
    let total = (scenes.len() * info.methods.len()) as u64;
    let bar = ProgressBar::with_draw_target(
        Some(total),
        if progress {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let results: Vec<Result<RunSummary, EvalError>> = scenes
        .par_iter()
        .map(|scene| {
            let mut s = RunSummary::default();
            let seed = scene_seed(info.seed, &scene.id);
            for method in &info.methods {
                if done.contains_key(&(scene.id.clone(), method.clone())) {
                    s.skipped += 1;
                    bar.inc(1);
                    continue;
                }
                let start = Instant::now();
                let result = runner.run(scene, method, info.n, seed);
                let wall = start.elapsed().as_secs_f64();
                let mut record = Record {
                    scene: scene.id.clone(),
                    method: method.clone(),
                    n: info.n,
                    seed,
                    metrics: None,
                    seconds: None,
                    peak_memory_bytes: None,
                    error: None,
                    grasps: vec![],
                };
                match result {
                    Ok(output) => {
                        let context = format!("scene {} / method {method}", scene.id);
                        match scene_metrics(&output.grasps, &context) {
                            Ok(m) => record.metrics = Some(m),
                            Err(e) => record.error = Some(e.to_string()),
                        }
                        record.seconds = Some(output.generation_seconds.unwrap_or(wall));
                        record.peak_memory_bytes = output.peak_memory_bytes.or_else(peak_rss_bytes);
                        record.grasps = output.grasps;
                    }
                    Err(e) => record.error = Some(e),
                }
                s.failed += record.error.is_some() as usize;
                s.ran += 1;
                log.append(&record)?;
                bar.inc(1);
            }
            Ok(s)
        })
        .collect();
    bar.finish_and_clear();
    let mut summary = RunSummary::default();
    for r in results {
        let r = r?;
        summary.ran += r.ran;
        summary.skipped += r.skipped;
        summary.failed += r.failed;
    }
    write_table(info, &latest(read_records(&out.join(RESULTS_FILE))?), out)?;
    Ok(summary)
}

/// Writes `<out>/table.md` and the bar chart `<out>/metrics.png` from records. When every
/// record is a failure there is nothing to plot: the error then gives the first failure (by
/// scene id, then method) and points at `results.jsonl` for the others.
pub fn write_table(
    info: &RunInfo,
    records: &BTreeMap<(String, String), Record>,
    out: &Path,
) -> Result<(), EvalError> {
    let rows = table::rows(&info.methods, records);
    let text = table::render(&info.title, &rows);
    write_atomic(&out.join("table.md"), text.as_bytes())?;
    if let Some(first) = every_run_failed(records) {
        return Err(EvalError::Input(format!(
            "every one of the {} run(s) failed; the first, scene {} / method {}: {} (each \
             run's error is in {})",
            records.len(),
            first.scene,
            first.method,
            first.error.as_deref().unwrap_or_default(),
            out.join(RESULTS_FILE).display()
        )));
    }
    write_metrics_plot(&info.title, &rows, &out.join("metrics.png"))
}

/// The first failed record when there are records and every one of them failed.
fn every_run_failed(records: &BTreeMap<(String, String), Record>) -> Option<&Record> {
    if records.values().all(|r| r.error.is_some()) {
        records.values().next()
    } else {
        None
    }
}

/// One group of bars per method: Reach, Coll, CS@10, CS@all and SR_hold in percent (an
/// undefined rate draws no bar).
fn write_metrics_plot(
    title: &str,
    rows: &[table::MethodRow],
    path: &Path,
) -> Result<(), EvalError> {
    let pct = |f: &dyn Fn(&table::MethodRow) -> Option<f64>| -> Vec<f64> {
        rows.iter()
            .map(|r| f(r).map_or(f64::NAN, |v| 100.0 * v))
            .collect()
    };
    // The bitmap font has no em dash; labels on bars would overlap at five bars per group.
    grasp_viz::plot::BarChart::new(&title.replace('—', "-"))
        .y_label("%")
        .value_labels(false)
        .groups(rows.iter().map(|r| r.method.clone()))
        .series("Reach", pct(&|r| r.metrics.reach.value))
        .series("Coll", pct(&|r| r.metrics.coll.value))
        .series("CS at 10", pct(&|r| r.metrics.cs_at_10.value))
        .series("CS at all", pct(&|r| r.metrics.cs_at_all.value))
        .series("SR hold", pct(&|r| r.metrics.sr_hold.value))
        .save(path, (960, 480))
        .map(|_| ())
        .map_err(|e| EvalError::Input(format!("{}: {e}", path.display())))
}

/// `eval merge`: joins shard directories into `out` (records sorted by key, `run.json`,
/// `table.md`). Refused, naming the directories: inputs of different runs (`run.json` settings,
/// or `inputs.json` inputs other than the shard), shards of different counts, a shard given twice
/// or missing, a directory still locked by a running (or crashed) shard, a results file whose
/// last line is cut off, and a (scene, method) found in two shards.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<usize, EvalError> {
    let first = dirs
        .first()
        .ok_or_else(|| EvalError::Input("merge: give at least one run directory".into()))?;
    let mut infos = Vec::new();
    for d in dirs {
        let info = RunInfo::load(d)?.ok_or_else(|| {
            EvalError::Input(format!(
                "{}: no run.json (not a run directory)",
                d.display()
            ))
        })?;
        let lock = d.join(grasp_core::io::run_folder::LOCK_FILE);
        if lock.exists() {
            return Err(EvalError::Input(format!(
                "merge: {} is locked ({}): its shard is still running, or was killed; finish \
                 or resume it before merging",
                d.display(),
                lock.display()
            )));
        }
        infos.push(info);
    }
    let info = RunInfo {
        shard: None,
        ..infos[0].clone()
    };
    for (d, other) in dirs.iter().zip(&infos).skip(1) {
        if let Some(m) = info.mismatch(other) {
            return Err(EvalError::Input(format!(
                "merge: {} and {} are different runs ({m})",
                first.display(),
                d.display()
            )));
        }
    }
    check_inputs_agree(dirs)?;
    check_shards_complete(dirs, &infos)?;
    let records = merge_dirs(dirs)?;
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let mut text = String::new();
    for r in records.values() {
        text.push_str(&serde_json::to_string(r).map_err(|e| EvalError::Input(e.to_string()))?);
        text.push('\n');
    }
    write_atomic(&out.join(RESULTS_FILE), text.as_bytes())?;
    write_atomic(
        &out.join("run.json"),
        serde_json::to_string_pretty(&info)
            .map_err(|e| EvalError::Input(e.to_string()))?
            .as_bytes(),
    )?;
    write_table(&info, &records, out)?;
    Ok(records.len())
}

/// The `inputs.json` of every directory that has one must agree in all but the shard.
fn check_inputs_agree(dirs: &[PathBuf]) -> Result<(), EvalError> {
    use grasp_core::io::run_folder::Inputs;
    let mut first: Option<(Inputs, &PathBuf)> = None;
    for d in dirs {
        let Some(inputs) = Inputs::load(d).map_err(|e| EvalError::Input(e.to_string()))? else {
            continue;
        };
        let inputs = inputs.with("shard", "any");
        match &first {
            None => first = Some((inputs, d)),
            Some((a, from)) => {
                let changes = inputs.changes_from(a);
                if !changes.is_empty() {
                    return Err(EvalError::Input(format!(
                        "merge: {} and {} are shards of different runs ({}, from the first to \
                         the second)",
                        from.display(),
                        d.display(),
                        changes.join("; ")
                    )));
                }
            }
        }
    }
    Ok(())
}

/// The directories' shards must be `0/n … n-1/n`, each once.
fn check_shards_complete(dirs: &[PathBuf], infos: &[RunInfo]) -> Result<(), EvalError> {
    let count = infos[0].shard().count;
    let mut seen: Vec<Option<&PathBuf>> = vec![None; count];
    for (d, info) in dirs.iter().zip(infos) {
        let shard = info.shard();
        if shard.count != count {
            return Err(EvalError::Input(format!(
                "merge: {} is shard {} but {} is shard {}: shards of one run have one count",
                dirs[0].display(),
                infos[0].shard(),
                d.display(),
                shard
            )));
        }
        if let Some(prev) = seen[shard.index].replace(d) {
            return Err(EvalError::Input(format!(
                "merge: shard {shard} given twice, as {} and {}",
                prev.display(),
                d.display()
            )));
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|&i| seen[i].is_none())
        .map(|i| Shard { index: i, count }.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(EvalError::Input(format!(
            "merge: shard(s) {} missing: give every shard's directory (got {} of {count})",
            missing.join(", "),
            count - missing.len()
        )));
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::outcome::{CollisionFlags, GraspOutcome};
    use super::super::runner::MethodOutput;
    use super::*;
    use grasp_train::data::pipeline::ArmKind;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A deterministic fake: method `good` is reachable and collision-free more often than
    /// `bad`; everything is a pure function of (scene, method, seed).
    pub(crate) struct FakeRunner {
        pub calls: AtomicUsize,
        pub fail_scene: Option<String>,
    }

    impl MethodRunner for FakeRunner {
        fn methods(&self) -> Vec<String> {
            vec!["good".into(), "bad".into()]
        }
        fn run(
            &self,
            scene: &EvalScene,
            method: &str,
            n: usize,
            seed: u64,
        ) -> Result<MethodOutput, String> {
            self.calls.fetch_add(1, Ordering::Relaxed);
            if self.fail_scene.as_deref() == Some(scene.id.as_str()) {
                return Err("boom".into());
            }
            let p = if method == "good" { 4 } else { 2 };
            let grasps = (0..n)
                .map(|i| {
                    let h = stream_seed(seed, id_hash(method), &[i as u64]);
                    GraspOutcome {
                        reachable: h % 5 < p,
                        collisions: CollisionFlags {
                            env: (h >> 8) % 5 >= p,
                            ..Default::default()
                        },
                        quality: ((h >> 16) % 1000) as f64,
                        feasibility: ((h >> 32) % 1000) as f64,
                        hold: Some((h >> 48).is_multiple_of(2)),
                        poses: vec![],
                    }
                })
                .collect();
            Ok(MethodOutput {
                grasps,
                generation_seconds: Some(0.5),
                peak_memory_bytes: Some(1 << 20),
            })
        }
    }

    pub(crate) fn fake_scenes(k: usize) -> Vec<EvalScene> {
        let base =
            grasp_core::scene::builtin::curated(grasp_core::scene::builtin::Arms::Single, "panda")
                [0]
            .load()
            .unwrap();
        (0..k)
            .map(|i| {
                EvalScene::from_scene(&format!("s{i:02}"), ArmKind::Single, base.clone(), 500.0)
                    .unwrap()
            })
            .collect()
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("s2g_suite_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn info() -> RunInfo {
        RunInfo {
            title: "fake".into(),
            methods: vec!["good".into(), "bad".into()],
            n: 20,
            seed: 3,
            scenes: "fake 5".into(),
            shard: None,
        }
    }

    #[test]
    fn shards_merged_equal_an_unsharded_run_and_resume_skips_done_keys() {
        let scenes = fake_scenes(5);
        let runner = FakeRunner {
            calls: AtomicUsize::new(0),
            fail_scene: None,
        };
        let whole = tmp("whole");
        let s = run_suite(&info(), &scenes, &runner, &whole, false).unwrap();
        assert_eq!((s.ran, s.skipped, s.failed), (10, 0, 0));
        // Resume: nothing runs again.
        let again = run_suite(&info(), &scenes, &runner, &whole, false).unwrap();
        assert_eq!((again.ran, again.skipped), (0, 10));
        assert_eq!(runner.calls.load(Ordering::Relaxed), 10);

        let dirs: Vec<PathBuf> = (0..3).map(|i| tmp(&format!("shard{i}"))).collect();
        for (i, d) in dirs.iter().enumerate() {
            let shard = Shard { index: i, count: 3 };
            let mine: Vec<EvalScene> = scenes
                .iter()
                .enumerate()
                .filter(|(p, _)| shard.contains(*p))
                .map(|(_, s)| s.clone())
                .collect();
            let sharded = RunInfo {
                shard: Some(shard),
                ..info()
            };
            run_suite(&sharded, &mine, &runner, d, false).unwrap();
        }
        let merged = tmp("merged");
        // One shard missing, one given twice, and a cut-off last line are refused: they used to
        // merge silently into fewer records.
        let e = merge(&dirs[..2], &merged).unwrap_err().to_string();
        assert!(
            e.contains("shard(s) 2/3 missing") && e.contains("got 2 of 3"),
            "{e}"
        );
        let twice = [dirs[0].clone(), dirs[1].clone(), dirs[1].clone()];
        let e = merge(&twice, &merged).unwrap_err().to_string();
        assert!(e.contains("shard 1/3 given twice"), "{e}");
        let results = dirs[2].join(RESULTS_FILE);
        let intact = std::fs::read(&results).unwrap();
        std::fs::write(&results, &intact[..intact.len() - 10]).unwrap();
        let e = merge(&dirs, &merged).unwrap_err().to_string();
        assert!(
            e.contains("cut off") && e.contains(&results.display().to_string()),
            "{e}"
        );
        std::fs::write(&results, &intact).unwrap();
        let lock = dirs[0].join(grasp_core::io::run_folder::LOCK_FILE);
        std::fs::write(&lock, "1").unwrap();
        let e = merge(&dirs, &merged).unwrap_err().to_string();
        assert!(e.contains("is locked"), "{e}");
        std::fs::remove_file(&lock).unwrap();
        assert_eq!(merge(&dirs, &merged).unwrap(), 10);
        let a = latest(read_records(&whole.join(RESULTS_FILE)).unwrap());
        let b = latest(read_records(&merged.join(RESULTS_FILE)).unwrap());
        assert_eq!(a, b);
        let table = std::fs::read_to_string(whole.join("table.md")).unwrap();
        assert_eq!(
            table,
            std::fs::read_to_string(merged.join("table.md")).unwrap()
        );
        // The better fake method gets the bold CS@all.
        let good_row = table.lines().find(|l| l.starts_with("| good ")).unwrap();
        assert!(
            good_row.split('|').nth(5).unwrap().contains("**"),
            "{good_row}"
        );
        for d in dirs.iter().chain([&whole, &merged]) {
            std::fs::remove_dir_all(d).ok();
        }
    }

    #[test]
    fn failures_are_recorded_then_retried_and_settings_changes_refused() {
        let scenes = fake_scenes(2);
        let dir = tmp("fail");
        let flaky = FakeRunner {
            calls: AtomicUsize::new(0),
            fail_scene: Some("s01".into()),
        };
        let s = run_suite(&info(), &scenes, &flaky, &dir, false).unwrap();
        assert_eq!((s.ran, s.failed), (4, 2));
        let fixed = FakeRunner {
            calls: AtomicUsize::new(0),
            fail_scene: None,
        };
        let s = run_suite(&info(), &scenes, &fixed, &dir, false).unwrap();
        assert_eq!((s.ran, s.skipped, s.failed), (2, 2, 0));
        let e = run_suite(&RunInfo { n: 7, ..info() }, &scenes, &fixed, &dir, false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("different settings (n: 20 vs 7)"), "{e}");
        let e = run_suite(
            &RunInfo {
                methods: vec!["nope".into()],
                ..info()
            },
            &scenes,
            &fixed,
            &dir,
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown method `nope`"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_run_whose_every_scene_fails_reports_the_first_error() {
        let scenes = fake_scenes(1);
        let dir = tmp("all_fail");
        let broken = FakeRunner {
            calls: AtomicUsize::new(0),
            fail_scene: Some("s00".into()),
        };
        let e = run_suite(&info(), &scenes, &broken, &dir, false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("every one of the 2 run(s) failed")
                && e.contains("scene s00 / method bad: boom")
                && e.contains(RESULTS_FILE)
                && !e.contains("nothing to plot"),
            "{e}"
        );
        // The records are kept, so a fixed runner resumes them.
        let fixed = FakeRunner {
            calls: AtomicUsize::new(0),
            fail_scene: None,
        };
        let s = run_suite(&info(), &scenes, &fixed, &dir, false).unwrap();
        assert_eq!((s.ran, s.failed), (2, 0));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn shard_specs_parse_or_name_the_problem() {
        assert_eq!(
            "1/4".parse::<Shard>().unwrap(),
            Shard { index: 1, count: 4 }
        );
        for bad in ["4/4", "1", "a/2", "0/0"] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.starts_with(&format!("--shard `{bad}`")), "{e}");
        }
        // Every position lands in exactly one shard.
        for p in 0..20 {
            assert_eq!(
                (0..3)
                    .filter(|&i| Shard { index: i, count: 3 }.contains(p))
                    .count(),
                1
            );
        }
    }
}
