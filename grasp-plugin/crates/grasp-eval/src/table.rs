//! The markdown table in the layout of paper Tables I/II: methods as rows; Reach, Coll, CS@10,
//! CS@all, SR_hold, SR_hold+CS@10, SR_hold+CS@all, SR_task, #grasps, time, peak memory. Per
//! column the best value is **bold** and the second best <u>underlined</u> (the paper's green and
//! orange), compared at the printed precision so that equal-looking numbers get equal marks.

use std::collections::BTreeMap;

use serde::Serialize;

use super::metrics::{MeanMetrics, SceneMetrics};
use super::records::Record;

/// One table row: a method's averages.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodRow {
    /// Method name.
    pub method: String,
    /// Scene-averaged metrics over successful runs.
    pub metrics: MeanMetrics,
    /// Mean generation time per scene (s).
    pub seconds: Option<f64>,
    /// Largest peak memory recorded (bytes).
    pub peak_memory_bytes: Option<u64>,
    /// Runs that failed.
    pub failed: usize,
}

/// Builds the rows for `methods` (in that order) from the records.
pub fn rows(methods: &[String], records: &BTreeMap<(String, String), Record>) -> Vec<MethodRow> {
    methods
        .iter()
        .map(|m| {
            let mine: Vec<&Record> = records.values().filter(|r| &r.method == m).collect();
            let ok: Vec<&SceneMetrics> = mine.iter().filter_map(|r| r.metrics.as_ref()).collect();
            let secs: Vec<f64> = mine
                .iter()
                .filter(|r| r.metrics.is_some())
                .filter_map(|r| r.seconds)
                .collect();
            MethodRow {
                method: m.clone(),
                metrics: MeanMetrics::of(&ok),
                seconds: (!secs.is_empty()).then(|| secs.iter().sum::<f64>() / secs.len() as f64),
                peak_memory_bytes: mine.iter().filter_map(|r| r.peak_memory_bytes).max(),
                failed: mine.iter().filter(|r| r.metrics.is_none()).count(),
            }
        })
        .collect()
}

/// Whether larger is better in a column (`None`: not ranked).
#[derive(Clone, Copy, PartialEq)]
enum Better {
    High,
    Low,
    Unranked,
}

/// Marks best/second-best among printed values; ties share a mark.
fn mark(cells: &[Option<String>], better: Better) -> Vec<String> {
    let parsed: Vec<Option<f64>> = cells
        .iter()
        .map(|c| c.as_ref().and_then(|s| s.parse().ok()))
        .collect();
    let mut distinct: Vec<f64> = parsed.iter().flatten().copied().collect();
    distinct.sort_by(|a, b| match better {
        Better::Low => a.total_cmp(b),
        _ => b.total_cmp(a),
    });
    distinct.dedup();
    cells
        .iter()
        .zip(&parsed)
        .map(|(c, v)| match (c, v) {
            (None, _) => "—".to_string(),
            (Some(s), Some(v)) if better != Better::Unranked && distinct.first() == Some(v) => {
                format!("**{s}**")
            }
            (Some(s), Some(v))
                if better != Better::Unranked
                    && distinct.len() > 1
                    && distinct.get(1) == Some(v) =>
            {
                format!("<u>{s}</u>")
            }
            (Some(s), _) => s.clone(),
        })
        .collect()
}

/// Renders the table with a title line and the footnotes that say what was measured.
pub fn render(title: &str, rows: &[MethodRow]) -> String {
    let pct = |m: &super::metrics::Mean| m.value.map(|v| format!("{:.2}", 100.0 * v));
    type Col = (
        &'static str,
        Better,
        Box<dyn Fn(&MethodRow) -> Option<String>>,
    );
    let cols: Vec<Col> = vec![
        (
            "Reach. % ↑",
            Better::High,
            Box::new(move |r: &MethodRow| pct(&r.metrics.reach)),
        ),
        (
            "Coll. % ↓",
            Better::Low,
            Box::new(move |r: &MethodRow| pct(&r.metrics.coll)),
        ),
        (
            "CS@10 % ↑",
            Better::High,
            Box::new(move |r: &MethodRow| pct(&r.metrics.cs_at_10)),
        ),
        (
            "CS@all % ↑",
            Better::High,
            Box::new(move |r: &MethodRow| pct(&r.metrics.cs_at_all)),
        ),
        (
            "SR_hold % ↑",
            Better::High,
            Box::new(move |r: &MethodRow| pct(&r.metrics.sr_hold)),
        ),
        (
            "SR_hold+CS@10 % ↑",
            Better::High,
            Box::new(move |r: &MethodRow| pct(&r.metrics.sr_hold_cs_at_10)),
        ),
        (
            "SR_hold+CS@all % ↑",
            Better::High,
            Box::new(move |r: &MethodRow| pct(&r.metrics.sr_hold_cs_at_all)),
        ),
        (
            "SR_task ↑",
            Better::Unranked,
            Box::new(|_: &MethodRow| None),
        ),
        (
            "#grasps",
            Better::Unranked,
            Box::new(|r: &MethodRow| r.metrics.count.value.map(|v| format!("{v:.2}"))),
        ),
        (
            "Time s ↓",
            Better::Low,
            Box::new(|r: &MethodRow| r.seconds.map(|s| format!("{s:.3}"))),
        ),
        (
            "Peak RSS MB ↓",
            Better::Low,
            Box::new(|r: &MethodRow| {
                r.peak_memory_bytes
                    .map(|b| format!("{:.1}", b as f64 / 1_048_576.0))
            }),
        ),
    ];
    let columns: Vec<Vec<String>> = cols
        .iter()
        .map(|(_, b, f)| mark(&rows.iter().map(f).collect::<Vec<_>>(), *b))
        .collect();
    let mut s = format!(
        "## {title}\n\n| Method | {} |\n|---|{}\n",
        cols.iter().map(|c| c.0).collect::<Vec<_>>().join(" | "),
        "---:|".repeat(cols.len())
    );
    for (i, r) in rows.iter().enumerate() {
        let cells: Vec<&str> = columns.iter().map(|c| c[i].as_str()).collect();
        s.push_str(&format!("| {} | {} |\n", r.method, cells.join(" | ")));
    }
    s.push_str("\nMetrics are averaged over scenes (each scene weighs the same); a scene where a rate is undefined (no grasps returned, or hold tests not run) is left out of that rate's mean.\n");
    s.push_str("Best per column **bold**, second best <u>underlined</u>. SR_task needs the motion-planning task test, not implemented yet (—).\n");
    s.push_str("Time: mean generation latency per scene (absolute, not relative to plain sampling). Peak RSS: the process resident-set high-water mark (VmHWM) after the method's runs, process-wide and cumulative — not GPU memory and not isolated per method (see `eval::memory`).\n");
    for r in rows {
        let m = &r.metrics;
        s.push_str(&format!(
            "\n- {}: {} scenes, {} failed runs; defined in {} (Reach), {} (SR_hold), {} (SR_hold+CS@all) scenes.",
            r.method, m.scenes, r.failed, m.reach.defined, m.sr_hold.defined, m.sr_hold_cs_at_all.defined
        ));
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_best_and_second_with_ties_and_direction() {
        let c = |v: &[Option<&str>]| v.iter().map(|x| x.map(str::to_string)).collect::<Vec<_>>();
        assert_eq!(
            mark(
                &c(&[Some("1.00"), Some("3.00"), Some("3.00"), Some("2.00"), None]),
                Better::High
            ),
            vec!["1.00", "**3.00**", "**3.00**", "<u>2.00</u>", "—"]
        );
        assert_eq!(
            mark(&c(&[Some("1.00"), Some("3.00")]), Better::Low),
            vec!["**1.00**", "<u>3.00</u>"]
        );
        assert_eq!(mark(&c(&[Some("5")]), Better::High), vec!["**5**"]);
        assert_eq!(
            mark(&c(&[Some("5"), Some("6")]), Better::Unranked),
            vec!["5", "6"]
        );
    }
}
