//! Peak memory, measured honestly.
//!
//! The paper reports peak GPU memory; this CPU implementation has no GPU, so the nearest
//! equivalent is the process's resident-set high-water mark, `VmHWM` in `/proc/self/status`.
//! Its limits, which the table footnote repeats:
//! * it is **process-wide** and only ever grows: with scenes running in parallel (rayon), and
//!   methods sharing one process, a method's value includes everything the process allocated
//!   before and alongside it;
//! * the harness records `VmHWM` after each (scene, method) run and the table shows, per method,
//!   the largest value seen, so the first method to run pays for loading, and later methods
//!   inherit earlier peaks.
//!
//! For an isolated per-method figure, run one method per process (`--methods X`) with one
//! thread (`RAYON_NUM_THREADS=1`). A runner that tracks its own allocations can report them in
//! [`super::MethodOutput::peak_memory_bytes`], which the harness then uses instead.
//! On systems without `/proc` the value is `None` and the table shows "—".

/// Reads a `kB` field such as `VmHWM` from `/proc/self/status`, in bytes.
pub fn status_bytes(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    parse_status_field(&text, field)
}

/// Parses `field:   1234 kB` out of `/proc/<pid>/status` text, in bytes.
pub fn parse_status_field(text: &str, field: &str) -> Option<u64> {
    text.lines().find_map(|line| {
        let rest = line.strip_prefix(field)?.strip_prefix(':')?;
        let kb: u64 = rest.trim().strip_suffix("kB")?.trim().parse().ok()?;
        Some(kb * 1024)
    })
}

/// The process's resident-set high-water mark (`VmHWM`), in bytes.
pub fn peak_rss_bytes() -> Option<u64> {
    status_bytes("VmHWM")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_status_lines() {
        let text = "Name:\tx\nVmPeak:\t  2048 kB\nVmHWM:\t    1500 kB\n";
        assert_eq!(parse_status_field(text, "VmHWM"), Some(1500 * 1024));
        assert_eq!(parse_status_field(text, "VmRSS"), None);
        // A prefix of another field's name must not match it.
        assert_eq!(parse_status_field(text, "VmP"), None);
    }
}
