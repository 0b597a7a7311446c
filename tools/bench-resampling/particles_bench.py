"""Times normalise + resample with Chopin's `particles` (particles.resampling), the Python side
of the comparison that run.py drives.

One call of `round_()` is one round: for every size and scheme, one warm-up call (numba compiles
`inverse_cdf` and `ssp` on first use), then `reps` timings. The work timed mirrors the Rust side
(smc-core/benches/vs_particles.rs): `n` log-weights `-5 U`, `U ~ U[0, 1)`,
`W = exp_and_normalise(lw)` then the scheme with `M = n` offspring. Small inputs are repeated
inside one timing (10^6 / n times, at most 1000), as on the Rust side.

Standalone: `python3 particles_bench.py [--reps 5] [--sizes 10000,1000000]` prints
`particles <scheme> <n> <seconds> ...` lines, the Rust side's format.
"""

import argparse
import time

SCHEMES = ["multinomial", "stratified", "systematic", "residual", "ssp"]


def available():
    """The `particles.resampling` module, or None when particles is not installed."""
    try:
        import particles.resampling as rs
    except ImportError:
        return None
    return rs


def versions():
    """Versions of particles, numpy and numba, for the report."""
    from importlib.metadata import version

    return ", ".join(f"{p} {version(p)}" for p in ["particles", "numpy", "numba"])


def round_(sizes, reps):
    """One round: {(scheme, n): [seconds per call, one entry per repetition]}."""
    import numpy as np

    rs = available()
    out = {}
    for n in sizes:
        lw = -5.0 * np.random.default_rng(1).random(n)
        inner = min(max(1_000_000 // n, 1), 1000)
        for name in SCHEMES:
            scheme = getattr(rs, name)
            scheme(rs.exp_and_normalise(lw))  # warm-up (and JIT compilation on first use)
            times = []
            for _ in range(reps):
                t = time.perf_counter()
                for _ in range(inner):
                    scheme(rs.exp_and_normalise(lw))
                times.append((time.perf_counter() - t) / inner)
            out[(name, n)] = times
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--sizes", default="10000,1000000")
    a = p.parse_args()
    if available() is None:
        print("particles is not installed (pip install particles): nothing to time")
        return
    sizes = [int(s) for s in a.sizes.split(",")]
    for (name, n), times in round_(sizes, a.reps).items():
        print("particles", name, n, " ".join(f"{t:.9f}" for t in times))


if __name__ == "__main__":
    main()
