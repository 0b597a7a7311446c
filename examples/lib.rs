//! Shared helpers for the examples: argument parsing and the method comparison table.

use std::time::Instant;

use grasp_plugin::steer::{Method, RunOutput, SteerError};

/// The optional first argument as a seed (default 0); exits with a message on garbage.
pub fn seed_from_args() -> u64 {
    match std::env::args().nth(1).map(|s| s.parse()) {
        None => 0,
        Some(Ok(s)) => s,
        Some(Err(e)) => fail(format!("SEED must be a non-negative integer: {e}")),
    }
}

/// Prints `error: …` and exits with status 2.
pub fn fail(e: impl std::fmt::Display) -> ! {
    eprintln!("error: {e}");
    std::process::exit(2)
}

/// Runs each method and prints: method, grasps, reachable %, collision-free %,
/// constraint-satisfying %, time.
pub fn table(
    scene: &str,
    methods: &[Method],
    run: impl Fn(Method) -> Result<RunOutput, SteerError>,
) {
    println!("{scene}");
    println!(
        "{:>11} {:>7} {:>8} {:>8} {:>8} {:>9}",
        "method", "grasps", "reach%", "free%", "CS%", "time s"
    );
    for &m in methods {
        let t = Instant::now();
        let out = run(m).unwrap_or_else(|e| fail(e));
        let s = &out.summary;
        println!(
            "{:>11} {:>7} {:>8.1} {:>8.1} {:>8.1} {:>9.2}",
            m.name(),
            format!("{}/{}", s.count, out.requested),
            100.0 * s.reachable,
            100.0 * s.collision_free,
            100.0 * s.feasible,
            t.elapsed().as_secs_f64()
        );
        for w in &out.warnings {
            println!("{:>11}   warning: {w}", "");
        }
    }
}
