"""Where the time of a collision of the exact scheme goes (not a test).

Run:  python benchmarks/bench_exact_floor.py [--sizes 1e5,1e6]
      [--out FILE [--force] | --no-write]

The numpy baseline of ``bench_simulation.py`` and three loops over the same
collisions of the paper's mixture, timed in the same run (one thread, CPU time):

* granmix ``exact`` without measuring (:func:`kernels.run_exact`);
* the same event loop fed with random numbers drawn beforehand into arrays
  (pairs, two normals and a waiting time per collision): what a collision
  costs without its generator -- a floor no generator can beat;
* drawing those numbers alone (granmix's xoshiro256++ and ziggurats).

The issue's target, 40 x the baseline while measuring, is a time per pair
collision; the table sets it beside the floor and the generator. The table
goes to ``--out`` (default benchmarks/results/exact_floor.md); an existing file
is refused before any timing unless ``--force``.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

from bench_simulation import TAU_C, _measuring_run, time_baseline, time_exact
from granmix.simulation.intrinsics import prefetch_row, store_row
from granmix.simulation.kernels import collide_pair, draw_pair, pair_thresholds, species_of
from granmix.simulation.ou import ou_constants, ou_pair
from granmix.simulation.rng import exponential, normal_pair

sys.path.insert(0, str(Path(__file__).parent))
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "exact_floor.md"
_clock = time.thread_time
#: pre-drawn collisions, reused cyclically (the rows they touch still vary)
BLOCK = 1 << 16


@njit(nogil=True)
def predrawn_loop(state, bounds, w, friction, stat_var, mean_gap, pairs, normals, gaps, count):
    """The exact scheme's event (prefetch, two exact OU updates, collision, two stores)
    with every random number read from arrays."""
    t = 0.0
    k = 0
    size = gaps.shape[0]
    constants = ou_constants()
    for _ in range(count):
        i = pairs[k, 0]
        j = pairs[k, 1]
        ahead = k + 16 if k + 16 < size else k + 16 - size
        prefetch_row(state, pairs[ahead, 0])
        prefetch_row(state, pairs[ahead, 1])
        a = species_of(i, bounds)
        b = species_of(j, bounds)
        v_i, v_j, kick_i, kick_j = ou_pair(state, i, j, t, friction[a], friction[b],
                                            stat_var[a], stat_var[b], normals[k, 0],
                                            normals[k, 1], constants)
        v_i, v_j = collide_pair(v_i, v_j, w[a, b], w[b, a])
        store_row(state, i, v_i, t)
        store_row(state, j, v_j, t)
        t += gaps[k] * mean_gap
        k = k + 1 if k + 1 < size else 0
    return t


@njit(nogil=True)
def draw_collisions(rng, n, pairs, normals, gaps):
    """The random numbers of ``len(gaps)`` collisions, as :func:`kernels.run_exact` draws them."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    threshold_i, threshold_j = pair_thresholds(n)
    for k in range(gaps.shape[0]):
        pairs[k, 0], pairs[k, 1], s0, s1, s2, s3 = draw_pair(n, threshold_i, threshold_j,
                                                              s0, s1, s2, s3)
        normals[k, 0], normals[k, 1], s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
        gaps[k], s0, s1, s2, s3 = exponential(s0, s1, s2, s3)
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3


def time_floor(n: int, count: int) -> tuple[float, float]:
    """(particle collisions per second of the pre-drawn loop, seconds per pair to draw)."""
    run = _measuring_run(n, "exact", 1.0)
    rep = run.replicas[0]
    rng = rep.rng.copy()
    pairs = np.empty((BLOCK, 2), dtype=np.int64)
    normals = np.empty((BLOCK, 2))
    gaps = np.empty(BLOCK)
    draw_collisions(rng, n, pairs, normals, gaps)  # pages touched, code warm
    start = _clock()
    for _ in range(16):
        draw_collisions(rng, n, pairs, normals, gaps)
    drawing = (_clock() - start) / (16 * BLOCK)
    state = rep.state
    state[:, 1] = 0.0
    start = _clock()
    predrawn_loop(state, run.bounds, run.partner_w, run.friction, run.stat_var, run.mean_gap,
                  pairs, normals, gaps, count)
    return 2 * count / (_clock() - start), drawing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e4,1e5,1e6,1e7")
    parser.add_argument("--repeat", type=int, default=3)
    add_arguments(parser, RESULTS)
    args = parser.parse_args()
    check_before_timing(parser, args)
    work = 2e7
    time_floor(1000, 1000)
    time_exact(1000, 50.0, False)
    time_exact(1000, 50.0, True)
    rows = []
    for n in (int(float(x)) for x in args.sizes.split(",")):
        best = lambda f, *a: max(f(*a) for _ in range(args.repeat))  # noqa: E731
        baseline = best(time_baseline, n, max(4, int(work * TAU_C / n) // 16))
        t_exact = work * TAU_C / n
        bare = best(time_exact, n, t_exact, False)
        measuring = best(time_exact, n, t_exact, True)
        floors = [time_floor(n, int(work / 2)) for _ in range(args.repeat)]
        floor = max(f[0] for f in floors)
        drawing = min(f[1] for f in floors)
        rows.append((n, baseline, bare, measuring, floor, drawing))
        print(f"N = {n:.0e}: baseline {baseline / 1e6:.3g} M/s; exact bare {bare / baseline:.1f}x, "
              f"measuring {measuring / baseline:.1f}x; pre-drawn loop {floor / baseline:.1f}x; "
              f"drawing {drawing * 1e9:.1f} ns per pair", flush=True)
    table = render(rows)
    print(table)
    write_results(parser, args, table)


def render(rows) -> str:
    ns = lambda rate: 2e9 / rate  # noqa: E731  (particle collisions/s -> ns per pair)
    lines = [
        "# Where a collision of the exact scheme spends its time",
        "",
        f"`python benchmarks/bench_exact_floor.py` on "
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, {os.cpu_count()} "
        f"cores (load average {os.getloadavg()[0]:.1f}); one thread, CPU time, best of 3. "
        "Times in ns per pair collision; x = times the numpy baseline's speed, same run.",
        "",
        "| N | baseline | 40x target | exact, measuring | exact, not measuring "
        "| loop with pre-drawn numbers (floor) | drawing the numbers alone |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for n, baseline, bare, measuring, floor, drawing in rows:
        lines.append(
            f"| {n:.0e} | {ns(baseline):.0f} | {ns(40 * baseline):.1f} "
            f"| {ns(measuring):.1f} ({measuring / baseline:.1f}x) "
            f"| {ns(bare):.1f} ({bare / baseline:.1f}x) "
            f"| {ns(floor):.1f} ({floor / baseline:.1f}x) | {drawing * 1e9:.1f} |")
    lines += [
        "",
        "The floor is the event without its generator: the two rows' loads and stores, two",
        "exact OU updates and the collision. The generator's share (two normals, a waiting",
        "time and a pair per collision; ziggurat first tries, a 64-bit draw for both indices)",
        "is the gap between the floor and the kernel without measuring; measuring (power sums",
        "to c^16 and two histograms per sample, two samples per collision) adds the rest.",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
