"""Benchmark: exact stationary distributions of a binary mixture on 2000 points.

Timed, from cold caches, for three binary mixtures: the paper's figdistrib
mixture (Gamma = 1/200) and two Gamma = 0 mixtures. Baseline, measured in the
same run: the characteristic functions (same solver) inverted by a direct
Fourier integral on the same 2000 velocities,
P(v) = pi^-1 int_0^K cos(kv) P^(k) dk (trapezoid, 2^14 nodes up to where
|P^| < 1e-16). The baseline is fast but loses the tail to cancellation: its
absolute error is ~1e-17, so its relative error is O(1) once P/P(0) < ~1e-15 and
it goes negative.

Run:  python benchmarks/bench_distributions.py [--out FILE [--force] | --no-write]

The table goes to ``--out`` (default benchmarks/results/distributions.md); an
existing file is refused before any timing unless ``--force``.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from datetime import datetime, timezone
from fractions import Fraction as F
from pathlib import Path

import numpy as np

from granmix import Model
from granmix.theory import characteristic, distributions, tails
from granmix.theory.characteristic import characteristic_function

sys.path.insert(0, str(Path(__file__).parent))
from results_file import (  # noqa: E402
    RESULTS_DIR, add_arguments, check_before_timing, write_results)

MODELS = {
    "paper figdistrib (Gamma = 1/200)": Model.binary(
        m1=1, m2=F(1, 2), p=F(1, 2), r=F(1, 2), friction=F(1, 200), bath_temperature=1, tau_c=25),
    "Gamma = 0, m = (1, 1/3), r11 = 1/2, r22 = 0, r12 = 4/5": Model.binary(
        m1=1, m2=F(1, 3), p=F(1, 2), r11=F(1, 2), r22=0, r12=F(4, 5), friction=0,
        noise=F(1, 1000), tau_c=25),
    "Gamma = 0, m = (1, 1/2), r = 4/5": Model.binary(
        m1=1, m2=F(1, 2), p=F(1, 2), r=F(4, 5), friction=0, noise=F(1, 1000), tau_c=25),
}
POINTS = 2000
NODES = 2**14


def clear_caches() -> None:
    distributions._exact_cached.cache_clear()
    characteristic._solve_real_cached.cache_clear()
    tails._SERIES.clear()


def velocities(model) -> np.ndarray:
    """2000 velocities out to where the widest species' P/P(0) ~ 1e-20."""
    solved = distributions.exact_distribution(model)
    reach = min(grid.v[-1] for grid in solved.grids)
    return np.linspace(-0.95 * reach, 0.95 * reach, POINTS)


def fourier_baseline(model, v) -> np.ndarray:
    """Direct Fourier integral of the characteristic functions on v (the naive inversion)."""
    k_max = 1.0
    while np.max(np.abs(characteristic_function(model, [k_max]))) > 1e-16:
        k_max *= 1.5
    k = np.linspace(0.0, k_max, NODES)
    weights = np.full(NODES, k[1] - k[0])
    weights[0] *= 0.5
    weights[-1] *= 0.5
    values = characteristic_function(model, k) * weights / np.pi  # (S, NODES)
    out = np.empty((model.n_species, len(v)))
    for start in range(0, len(v), 256):
        out[:, start:start + 256] = values @ np.cos(np.outer(k, v[start:start + 256]))
    return out


def timed(function):
    start = time.perf_counter()
    value = function()
    return time.perf_counter() - start, value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, RESULTS_DIR / "distributions.md")
    args = parser.parse_args()
    check_before_timing(parser, args)
    # compile the numba kernels outside the timings
    distributions.stationary_distribution(MODELS["paper figdistrib (Gamma = 1/200)"], [0.0])
    lines = [
        f"`python benchmarks/bench_distributions.py` on "
        f"{datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()}, "
        f"{os.cpu_count()} cores shared with other jobs (load average {os.getloadavg()[0]:.1f}); "
        f"each row from cold caches (characteristic functions, moments, velocity grids), one run.",
        "",
        f"| mixture | granmix: both P_a on {POINTS} points (s) | baseline: same characteristic "
        f"functions, direct Fourier integral (s) | granmix / baseline | baseline: smallest "
        f"P/P(0) within 1e-3 relative | baseline: most negative P/P(0) | granmix: smallest "
        f"P/P(0) among the {POINTS} points |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, model in MODELS.items():
        clear_caches()
        v = velocities(model)
        clear_caches()
        seconds, exact = timed(lambda: distributions.stationary_distribution(model, v))
        clear_caches()
        base_seconds, naive = timed(lambda: fourier_baseline(model, v))
        reached, negative, floor = [], [], []
        for a in range(model.n_species):
            peak = exact[a].max()
            height = exact[a] / peak
            bad = np.abs(naive[a] / exact[a] - 1) > 1e-3
            reached.append(float(height[~bad].min()) if (~bad).any() else 1.0)
            negative.append(float(min(naive[a].min() / peak, 0.0)))
            floor.append(float(height.min()))
        lines.append(
            f"| {name} | {seconds:.2f} | {base_seconds:.2f} | {seconds / base_seconds:.1f}x | "
            + " / ".join(f"{x:.0e}" for x in reached) + " | "
            + " / ".join(f"{x:.0e}" for x in negative) + " | "
            + " / ".join(f"{x:.0e}" for x in floor) + " |"
        )
        print(lines[-1], flush=True)
    lines += [
        "",
        "Target: a binary mixture's two distributions on 2000 points in under a few "
        "seconds. Per-species columns read species 1 / species 2. The baseline is accurate in "
        "the bulk but its tail stops at ~1e-15 of the peak (cancellation in the cosine sum); "
        "granmix keeps relative accuracy ~1e-10 down to the end of its grid. The velocities span "
        "+-0.95 of the narrower species' solved range, so the wider species stops higher.",
        "",
        "History: before the velocity-space gain became a correlation on a common aligned grid "
        "(and its iteration Anderson-mixed), the three rows took 0.72 / 2.60 / 7.42 s against "
        "0.39 / 0.30 / 0.46 s for the new code, both timed in one process at load ~1 on 2026-12-15 "
        "(same 2000 velocities, cold caches; results equal to 4e-14 relative where "
        "P/P(0) > 1e-16, 1e-10 at the grid floor 1e-24). The row with r = 4/5 took 34 velocity-space "
        "iterations (slow energy-exchange mode, factor ~0.8 per step), now 16.",
    ]
    print("\n".join(lines))
    write_results(parser, args, "# Exact distributions: speed and tail accuracy\n\n"
                  + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
