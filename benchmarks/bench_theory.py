"""Benchmark: the exact theory at the paper's parameters.

Baseline, measured in the same run: integrating the moment hierarchy in time
until it is stationary (what one would do without the order-by-order linear
solve).

Run:  python benchmarks/bench_theory.py [--out FILE [--force] | --no-write]

The table goes to ``--out`` (default benchmarks/results/theory.md); an existing
file is refused before any timing unless ``--force``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from granmix.paper import FIGDISTRIB_MODEL
from granmix.theory import moment_evolution, relaxation_time, stationary_moments

sys.path.insert(0, str(Path(__file__).parent))
from results_file import (  # noqa: E402
    RESULTS_DIR, add_arguments, check_before_timing, write_results)


def best_of(function, repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, RESULTS_DIR / "theory.md")
    args = parser.parse_args()
    check_before_timing(parser, args)
    model = FIGDISTRIB_MODEL.as_float()  # the paper's figdistrib mixture
    tau = relaxation_time(model)
    baseline = best_of(lambda: moment_evolution(model, [0, 60 * tau], order=8,
                                                initial_temperatures=[1, 1]), repeat=3)
    rows = [("time integration to 60 tau, order 8 (baseline)", baseline)]
    for label, call in [
        ("stationary_moments, order 8, float", lambda: stationary_moments(model, 8)),
        ("stationary_moments, order 40, float", lambda: stationary_moments(model, 40)),
        ("stationary_moments, order 8, exact", lambda: stationary_moments(model, 8, arithmetic="exact")),
        ("stationary_moments, order 200, mpmath 60 digits",
         lambda: stationary_moments(model, 200, arithmetic="mpmath", dps=60)),
    ]:
        rows.append((label, best_of(call)))
    evolved = moment_evolution(model, [0, 60 * tau], order=8, initial_temperatures=[1, 1])[-1]
    check = np.abs(evolved[:, 2::2] / stationary_moments(model, 8)[:, 2::2] - 1)
    lines = ["| computation | best time (ms) | speed-up over baseline |", "|---|---:|---:|"]
    for label, seconds in rows:
        lines.append(f"| {label} | {seconds * 1e3:.3f} | {baseline / seconds:.1f} |")
    lines.append("")
    lines.append(f"Largest relative difference baseline vs direct solve (orders 2-8): "
                 f"{check.max():.1e}")
    table = "\n".join(lines)
    print(table)
    write_results(parser, args, "# Theory benchmark (paper mixture m = (1, 0.5), r = 0.5, "
                  "Gamma = 1/200, T_b = 1, tau_c = 25)\n\n" + table + "\n")


if __name__ == "__main__":
    main()
