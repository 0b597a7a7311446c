"""Rust (smc-core) vs Chopin's `particles`: normalise + resample, every scheme, one table.

    python3 tools/bench-resampling/run.py [--rounds 7] [--reps 3] [--sizes 10000,1000000]
                                          [--out FILE]

Builds smc-core's `vs_particles` bench (cargo, `--features bench`), then runs `--rounds` rounds,
each one Rust round (a process) and one particles round (in this process), alternating which
goes first, so both languages see the same machine load. Each round times every (scheme, size)
`--reps` times; the table gives the median over all rounds and repetitions, and the speed-up
(particles' median over Rust's). The machine, the versions and the load (`uptime`, before and
after) are printed with it. Without particles installed the Python side is skipped with a
message and only the Rust column is filled.
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import particles_bench  # noqa: E402


def build():
    """Builds the bench and returns the path of its executable."""
    cmd = ["cargo", "bench", "-p", "smc-core", "--features", "bench", "--bench", "vs_particles",
           "--no-run", "--message-format=json"]
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "vs_particles":
            if msg.get("executable"):
                return msg["executable"]
    raise SystemExit("cargo did not report the vs_particles executable")


def rust_round(exe, sizes, reps):
    """One Rust round: {(scheme, n): [seconds, ...]}."""
    out = subprocess.run([exe, "--reps", str(reps), "--sizes", ",".join(map(str, sizes))],
                         check=True, capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        f = line.split()
        if f and f[0] == "rust":
            res[(f[1], int(f[2]))] = [float(t) for t in f[3:]]
    return res


def sh(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, shell=True).stdout.strip()
    except OSError:
        return "?"


def machine():
    model = sh("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2").strip() or platform.processor()
    return f"{model}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}"


def fmt(t):
    return "-" if t is None else (f"{t * 1e3:.2f} ms" if t >= 1e-3 else f"{t * 1e6:.0f} µs")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--sizes", default="10000,1000000")
    p.add_argument("--out", help="also write the report to this file")
    a = p.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]

    exe = build()
    have_particles = particles_bench.available() is not None
    if not have_particles:
        print("particles is not installed (pip install particles): timing the Rust side only")
    load_before = sh("uptime")
    rust, py = {}, {}
    started = time.time()
    for r in range(a.rounds):
        sides = ["rust", "particles"] if r % 2 == 0 else ["particles", "rust"]
        for side in sides:
            if side == "rust":
                res, into = rust_round(exe, sizes, a.reps), rust
            elif have_particles:
                res, into = particles_bench.round_(sizes, a.reps), py
            else:
                continue
            for k, v in res.items():
                into.setdefault(k, []).extend(v)
        print(f"round {r + 1}/{a.rounds} done", file=sys.stderr)
    load_after = sh("uptime")

    lines = [
        "normalise + resample, n log-weights -5 U, n offspring; median over "
        f"{a.rounds} alternating rounds x {a.reps} repetitions ({time.time() - started:.0f} s)",
        f"machine: {machine()}",
        f"rust: {sh('rustc --version')}, smc-core release profile (bench)",
        "python: " + (f"{platform.python_version()}, {particles_bench.versions()}"
                      if have_particles else "particles not installed"),
        f"load before: {load_before}",
        f"load after:  {load_after}",
        "",
        "| scheme | n | smc-core | particles | speed-up |",
        "|---|---|---|---|---|",
    ]
    for n in sizes:
        for name in particles_bench.SCHEMES:
            t_r = statistics.median(rust[(name, n)])
            t_p = statistics.median(py[(name, n)]) if (name, n) in py else None
            ratio = f"{t_p / t_r:.2f}x" if t_p else "-"
            lines.append(f"| {name} | {n:,} | {fmt(t_r)} | {fmt(t_p)} | {ratio} |")
    report = "\n".join(lines)
    print(report)
    if a.out:
        with open(a.out, "w") as f:
            f.write(report + "\n")


if __name__ == "__main__":
    main()
