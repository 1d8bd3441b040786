"""Speed of the exact scheme with d-vector velocities and in free cooling (not a test).

Run:  python benchmarks/bench_dimensions.py [--sizes 1e5,1e7] [--repeat 3]
      [--out FILE [--force] | --no-write]

Work is counted in pair collisions per CPU second of the one thread that
runs it (``time.thread_time``, robust to other jobs on the cores), for the
event-driven scheme while measuring (power sums and histograms), one
replica. The baseline, measured in the same run, is the one-dimensional
driven kernel (:func:`granmix.simulation.kernels.run_exact`) on the same
mixture; the d-dimensional and freely cooling runs use
:func:`granmix.simulation.kernels_nd.run_exact_nd`.

The mixture: the paper's (m = (1, 0.5), r = 0.5, p = 0.5, tau_c = 25) with
its bath (friction, "driven"), or none ("cooling"). Targets: d = 3 driven,
measuring, >= 15 M pair collisions/s at N = 1e5 (>= 10 M at 1e7); free
cooling as fast as driven. Sizes of 1e6 and more are timed once
(``--large-repeat``), each from a fresh state. The table goes to ``--out``
(default benchmarks/results/dimensions.md); an existing file is refused before
any timing unless ``--force`` (that file keeps the hand-written history of
earlier versions: write a new one and merge by hand).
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

from granmix.model import Bath, Mixture, Model
from granmix.paper import FIGDISTRIB_MODEL
from granmix.simulation import Run, SimulationSettings

sys.path.insert(0, str(Path(__file__).parent))
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "dimensions.md"
_clock = time.thread_time
PAPER = FIGDISTRIB_MODEL.as_float()


def model(dimension: int, cooling: bool) -> Model:
    mix = PAPER.mixture
    mixture = Mixture(masses=mix.masses, fractions=mix.fractions,
                      restitution=mix.restitution, dimension=dimension)
    bath = Bath(friction=0.0, noise=0.0) if cooling else PAPER.bath
    return Model(mixture=mixture, bath=bath, tau_c=PAPER.tau_c)


def pair_rate(n: int, dimension: int, cooling: bool, measure: bool, collisions: float) -> float:
    """Millions of pair collisions per CPU second over ``collisions`` pair collisions."""
    m = model(dimension, cooling)
    t_run = collisions * 2.0 * float(m.tau_c) / n
    settings = SimulationSettings(n_particles=n, t_equilibrate=0.0, t_run=t_run,
                                  sample_every=t_run / 4, batches=2, seed=1)
    run = Run.start(m, settings)
    run._begin_measuring(0.0)  # the measurement scale from the initial state
    rep = run.replicas[0]
    start = _clock()
    run._exact_kernel(rep, t_run, measure)
    elapsed = _clock() - start
    return float(rep.ints[1]) / elapsed / 1e6


CASES = [  # (label, dimension, cooling, measure)
    ("d = 1 driven (1D kernel, baseline)", 1, False, True),
    ("d = 2 driven", 2, False, True),
    ("d = 3 driven", 3, False, True),
    ("d = 3 driven, not measuring", 3, False, False),
    ("d = 3 cooling", 3, True, True),
    ("d = 1 cooling", 1, True, True),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e5")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--large-repeat", type=int, default=1,
                        help="timed runs per case at N >= 1e6 (the best is kept)")
    parser.add_argument("--collisions", type=float, default=2e7,
                        help="pair collisions per timed run")
    add_arguments(parser, RESULTS)
    args = parser.parse_args()
    check_before_timing(parser, args)
    sizes = [int(float(x)) for x in args.sizes.split(",")]
    for _, d, cooling, measure in CASES:  # compile (or load from the cache) first
        pair_rate(1000, d, cooling, measure, 1e4)
    rows = []
    for n in sizes:
        # round robin over the cases, the best of each kept: a change in the load of
        # the shared cores then hits every case alike, not one
        rates = {label: 0.0 for label, *_ in CASES}
        for _ in range(args.repeat if n < 10**6 else args.large_repeat):
            for label, d, cooling, measure in CASES:
                rates[label] = max(rates[label],
                                   pair_rate(n, d, cooling, measure, args.collisions))
        for label in rates:
            print(f"N = {n:.0e} {label}: {rates[label]:.1f} M pair collisions/s", flush=True)
        rows.append((n, rates))
    text = render(rows, args)
    print(text)
    write_results(parser, args, text)


def render(rows, args) -> str:
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    import numba

    lines = [
        "# Speed with d-vector velocities and in free cooling", "",
        f"`python benchmarks/bench_dimensions.py` on {now}, {platform.machine()}, "
        f"{os.cpu_count()} cores shared with other jobs (load average {load:.1f}), numpy "
        f"{np.__version__}, numba {numba.__version__}; exact scheme, one thread, one "
        f"replica, best of {args.repeat} (N >= 1e6: of {args.large_repeat}) taken round "
        f"robin over the cases, {args.collisions:.0e} pair collisions each.", "",
        "Millions of pair collisions per CPU second (`time.thread_time`), measuring "
        "unless said; the ratio is to the d = 1 driven kernel in the same run.", "",
    ]
    labels = [label for label, *_ in CASES]
    base = labels[0]
    lines.append("| N | " + " | ".join(labels) + " |")
    lines.append("|---:|" + "---:|" * len(labels))
    for n, rates in rows:
        cells = [f"{rates[base]:.1f}"] + [
            f"{rates[label]:.1f} ({rates[label] / rates[base]:.2f}x)" for label in labels[1:]]
        lines.append(f"| {n:.0e} | " + " | ".join(cells) + " |")
    lines += ["", "Targets: d = 3 driven, measuring, >= 15 M at N = 1e5 and >= 10 M at 1e7; "
              "free cooling as fast as driven (the rescaling is rare).", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
