"""Speed of the simulation engine against a plain numpy implementation (not a test).

Run:  python benchmarks/bench_simulation.py [--quick] [--sizes 1e4,1e5]
      [--out FILE [--force] | --no-write]

Work is counted as simulated physics, in particle collision times
``N t / tau_c`` (each particle collides once per tau_c on average; one
pair collision is two particle collisions), per CPU second of the one thread
that runs it (``time.thread_time``: wall seconds on an idle machine, and
robust to other jobs sharing the 2 cores; both sides are timed alike), so the
time-stepped and the event-driven schemes are compared on the same work.

* baseline: the paper's split-step scheme written the way a researcher
  would in vectorised numpy (exact OU update of every velocity with
  ``rng.standard_normal``, then the random pairs by fancy indexing; pairs
  that share a particle within one step are not handled, a small error
  that only favours the baseline's speed);
* granmix ``paper``: the same scheme, compiled: as printed, every velocity
  at every step (:func:`granmix.simulation.probes.run_paper_stepwise`), and as granmix runs it,
  with the bath applied lazily (:func:`kernels.run_paper`: k exact OU steps
  compose to one exact OU step over k dt, so the law of the scheme is the
  same; measured with snapshots of all N every 25 steps);
* granmix ``exact``: the event-driven scheme (:func:`kernels.run_exact`),
  with and without measuring (power sums and both histograms), to show
  what measuring costs.

The paper's parameters: m1 = 1, m2 = 0.5, r = 0.5, p = 0.5,
tau_b1 = m1/Gamma = 200, tau_c = 25, T_b = 1, dt = 1. One thread, one replica.
The table goes to ``--out`` (default benchmarks/results/simulation.md); an
existing file is refused before any timing unless ``--force``.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from granmix.paper import FIGDISTRIB_MODEL
from granmix.simulation import Run, SimulationSettings, probes

sys.path.insert(0, str(Path(__file__).parent))
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402

MODEL = FIGDISTRIB_MODEL.as_float()  # the paper's figdistrib mixture
TAU_C, DT = 25.0, 1.0
RESULTS = Path(__file__).parent / "results" / "simulation.md"

#: CPU seconds of the calling thread (every timed loop here is one thread): on an
#: idle machine the wall time, on a loaded one without the time other jobs hold the core
_clock = time.thread_time


# --------------------------------------------------------------------------
# the baseline: vectorised numpy, the paper scheme
# --------------------------------------------------------------------------
def numpy_paper_scheme(n: int, steps: int, seed: int = 0, sample_every: int = 25):
    """The paper's scheme in plain numpy; returns (mean v^2 per species, loop seconds)."""
    rng = np.random.default_rng(seed)
    masses = np.array([1.0, 0.5])
    restitution, friction, t_b = 0.5, 1 / 200, 1.0
    species = np.repeat([0, 1], [n // 2, n - n // 2])
    m = masses[species]
    decay = np.exp(-friction / m * DT)
    kick = np.sqrt(t_b / m * (1 - np.exp(-2 * friction / m * DT)))
    w = (1 + restitution) * masses[None, :] / (masses[:, None] + masses[None, :])
    v = rng.standard_normal(n) * np.sqrt(t_b / m)
    pairs = n * DT / (2 * TAU_C)
    whole, fraction = int(pairs), pairs - int(pairs)
    second = np.zeros(2)
    start = _clock()
    for step in range(steps):
        v = v * decay + kick * rng.standard_normal(n)
        k = whole + (rng.random() < fraction)
        i = rng.integers(0, n, k)
        j = rng.integers(0, n - 1, k)
        j += j >= i
        vi, vj = v[i], v[j]
        g = vi - vj
        si, sj = species[i], species[j]
        v[i] = vi - w[si, sj] * g
        v[j] = vj + w[sj, si] * g
        if (step + 1) % sample_every == 0:
            second += [np.mean(v[species == 0] ** 2), np.mean(v[species == 1] ** 2)]
    return second, _clock() - start


def time_baseline(n: int, steps: int) -> float:
    _, elapsed = numpy_paper_scheme(n, steps)
    return n * steps * DT / TAU_C / elapsed


# --------------------------------------------------------------------------
# granmix kernels (the run loop's own set-up, timed kernel calls only)
# --------------------------------------------------------------------------
def _measuring_run(n: int, scheme: str, t_run: float) -> Run:
    # windows of tau_c = 25 steps: the paper scheme measures a snapshot of all N per window
    settings = SimulationSettings(n_particles=n, scheme=scheme, dt=DT, t_equilibrate=0.0,
                                  t_run=t_run, sample_every=min(TAU_C, t_run / 2), batches=2,
                                  seed=1)
    run = Run.start(MODEL, settings)
    run._begin_measuring(0.0)  # fixes the measurement scale from the initial state
    return run


def time_exact(n: int, t_run: float, measure: bool) -> float:
    run = _measuring_run(n, "exact", t_run)
    rep = run.replicas[0]
    start = _clock()
    run._exact_kernel(rep, t_run, measure)
    elapsed = _clock() - start
    return n * t_run / TAU_C / elapsed


def time_paper(n: int, steps: int) -> float:
    run = _measuring_run(n, "paper", steps * DT)
    rep = run.replicas[0]
    start = _clock()
    run._paper_kernel(rep, steps, True, 0)
    elapsed = _clock() - start
    return n * steps * DT / TAU_C / elapsed


def time_paper_stepwise(n: int, steps: int) -> float:
    run = _measuring_run(n, "paper", steps * DT)
    rep = run.replicas[0]
    start = _clock()
    probes.run_paper_stepwise(
        rep.state, run.bounds, run.partner_w, run.decay, run.kick_sd, run.masses,
        run.total_mass, run.pairs_per_step, steps, rep.rng, rep.ints, True, run.mean_frame,
        run.steps_per_window, 0, rep.sums, rep.counts, rep.hist_v, rep.hist_c,
        *run._histogram_arguments())
    elapsed = _clock() - start
    return n * steps * DT / TAU_C / elapsed


def warm_up() -> None:
    time_exact(1000, 50.0, True)
    time_exact(1000, 50.0, False)
    time_paper(1000, 5)
    time_paper_stepwise(1000, 5)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e4,1e5,1e6,1e7")
    parser.add_argument("--quick", action="store_true", help="a tenth of the work")
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    add_arguments(parser, RESULTS)
    args = parser.parse_args()
    check_before_timing(parser, args)
    sizes = [int(float(x)) for x in args.sizes.split(",")]
    work = 2e6 if args.quick else 2e7  # particle collisions per measurement
    warm_up()
    rows = []
    for n in sizes:
        t_exact = work * TAU_C / n
        steps_paper = max(50, int(round(work * TAU_C / (n * DT))))
        steps_numpy = max(4, steps_paper // 16)
        best = lambda f, *a: max(f(*a) for _ in range(args.repeat))  # noqa: E731
        baseline = best(time_baseline, n, steps_numpy)
        paper = best(time_paper, n, steps_paper)
        stepwise = best(time_paper_stepwise, n, max(4, steps_paper // 8))
        exact = best(time_exact, n, t_exact, True)
        exact_bare = best(time_exact, n, t_exact, False)
        rows.append((n, baseline, stepwise, paper, exact, exact_bare))
        print(f"N = {n:.0e}: numpy {baseline / 1e6:.3g} M/s, paper stepwise "
              f"{stepwise / 1e6:.3g} M/s ({stepwise / baseline:.1f}x), paper {paper / 1e6:.3g} M/s "
              f"({paper / baseline:.1f}x), exact {exact / 1e6:.3g} M/s ({exact / baseline:.1f}x), "
              f"exact without measuring {exact_bare / 1e6:.3g} M/s "
              f"(measuring costs {100 * (1 - exact / exact_bare):.0f} %)", flush=True)
    table = render(rows, args)
    print(table)
    write_results(parser, args, table)


def render(rows, args) -> str:
    import numba

    load = os.getloadavg()
    lines = [
        "# Simulation speed",
        "",
        f"`python benchmarks/bench_simulation.py{' --quick' if args.quick else ''}` on "
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores shared with "
        f"other jobs (load average {load[0]:.1f}), numpy {np.__version__}, numba "
        f"{numba.__version__}; one thread, one replica, best of {args.repeat}.",
        "",
        "Work: particle collision times N t / tau_c (millions per CPU second of the one "
        "thread that runs it, `time.thread_time`, the same for every column); one "
        "pair collision = 2. The paper's mixture: m = (1, 0.5), r = 0.5, p = 0.5, "
        "tau_b1 = 200, tau_c = 25, T_b = 1, dt = 1.",
        "",
        "| N | numpy baseline (paper scheme) | granmix paper, stepwise | stepwise / baseline "
        "| granmix paper (lazy bath) | paper / baseline "
        "| granmix exact, measuring | exact / baseline | exact, not measuring "
        "| cost of measuring |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for n, baseline, stepwise, paper, exact, bare in rows:
        lines.append(
            f"| {n:.0e} | {baseline / 1e6:.3g} | {stepwise / 1e6:.3g} "
            f"| {stepwise / baseline:.1f}x | {paper / 1e6:.3g} | {paper / baseline:.1f}x "
            f"| {exact / 1e6:.3g} | {exact / baseline:.1f}x | {bare / 1e6:.3g} "
            f"| {100 * (1 - exact / bare):.0f} % |"
        )
    lines += [
        "",
        "Targets: exact >= 40x the baseline at every N; about 30 M collisions/s "
        "on one core at N = 1e5 and 1e6 (20 M at 1e7); paper compiled >= 5x the baseline; "
        "measuring < 20 %.",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
