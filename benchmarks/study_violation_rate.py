"""How often the hard-sphere DSMC's bath margin is exceeded, against the margin (not a test).

Run:  python benchmarks/study_violation_rate.py [--n 1e4] [--collisions 200] [--long 2000]
      [--out FILE [--force] | --no-write]  (about a minute on a shared core)

With an Ornstein-Uhlenbeck bath a particle's speed bound carries a margin for the noise
until its next update, ``margin`` standard deviations of one component's bath increment
over the mean time between two updates of a particle (default
:data:`granmix.simulation.hard_spheres.BATH_MARGIN`). The noise is unbounded, so the
bound can be exceeded (a violation, counted). This study runs the strong bath of the
speed benchmark (one species, d = 3, r = 0.8, Gamma = T_b = 1, and the binary mixture
m = (1, 4)) at smaller margins, where violations are frequent enough to count, and with
the default margin for many more collisions. The table goes to ``--out`` (default
benchmarks/results/violation_rate.md); an existing file is refused before any run
unless ``--force``.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import sys
from pathlib import Path

import numpy as np

import granmix.simulation.hard_spheres as hs
from granmix.model import Model

sys.path.insert(0, str(Path(__file__).parent))
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "violation_rate.md"
#: the margins run short (the default runs long)
MARGINS = (1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 6.0)


def model(species: int) -> Model:
    """The speed benchmark's bath: d = 3, sigma = n = 1, r = 0.8, Gamma = T_b = 1."""
    if species == 1:
        return Model.hard_spheres(masses=[1.0], restitution=0.8, diameters=[1.0], density=1.0,
                                  friction=1.0, bath_temperature=1.0)
    return Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.8,
                              diameters=[1.0, 1.0], density=1.0, friction=1.0,
                              bath_temperature=1.0)


def violations(m: Model, margin: float, n: int, collisions: float, seed: int):
    """(violations, accepted collisions, candidates) of one run with the bath margin ``margin``."""
    kernel = hs.run_events
    # the margin is the kernel's 20th argument
    hs.run_events = lambda *args: kernel(*args[:19], margin, *args[20:])
    try:
        result = hs.simulate_hard_spheres(m, hs.HardSphereSettings(
            n_particles=n, equilibrate=5, run=collisions, sample_every=1, batches=2,
            seed=seed))
    finally:
        hs.run_events = kernel
    return result.violations, result.collisions, result.candidates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=float, default=1e4)
    parser.add_argument("--collisions", type=float, default=200,
                        help="collisions per particle at each small margin")
    parser.add_argument("--long", type=float, default=2000,
                        help="collisions per particle at the default margin")
    add_arguments(parser, RESULTS)
    args = parser.parse_args()
    check_before_timing(parser, args)
    n = int(args.n)
    rows = []
    for species in (1, 2):
        m = model(species)
        for margin in MARGINS + (hs.BATH_MARGIN,):
            length = args.long if margin == hs.BATH_MARGIN else args.collisions
            count, accepted, candidates = violations(m, margin, n, length, seed=3)
            rows.append((species, margin, count, accepted, candidates))
            print(f"species {species}, margin {margin:g}: {count} violations in {accepted} "
                  f"collisions ({count / accepted:.3g} per collision), acceptance "
                  f"{accepted / candidates:.3f}", flush=True)
    text = render(rows, args)
    print(text)
    write_results(parser, args, text)


def render(rows, args) -> str:
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = ["# Bound violations of the hard-sphere DSMC against the bath margin", "",
             f"`python benchmarks/study_violation_rate.py` on {stamp}, {platform.machine()}, "
             f"load average {os.getloadavg()[0]:.1f}; N = {int(args.n)}, d = 3, r = 0.8, "
             "sigma = n = 1, OU bath Gamma = T_b = 1 (the speed benchmark's strong bath), "
             "seed 3; one species m = 1 and the binary m = (1, 4), x = (1/2, 1/2). "
             f"{args.collisions:g} collisions per particle at each small margin, "
             f"{args.long:g} at the default.", "",
             "| species | margin (standard deviations) | violations | collisions | "
             "per collision | acceptance |", "|---:|---:|---:|---:|---:|---:|"]
    for species, margin, count, accepted, candidates in rows:
        rate = f"{count / accepted:.2e}" if count else f"0 (< {3 / accepted:.1e}, 95 %)"
        lines.append(f"| {species} | {margin:g} | {count} | {accepted} | {rate} | "
                     f"{accepted / candidates:.3f} |")
    for species in (1, 2):
        # the tail: margins from 2 with at least 5 violations (Poisson errors under 45 %)
        counted = [(mg, c / a) for s, mg, c, a, _ in rows
                   if s == species and c >= 5 and mg >= 2]
        if len(counted) >= 3:
            margins, rates = np.array(counted).T
            linear = np.polyfit(margins, np.log(rates), 1)
            square = np.polyfit(margins ** 2, np.log(rates), 1)
            at = sorted({6.0, hs.BATH_MARGIN})
            lines += ["", f"Species {species}, margins {margins.min():g}-{margins.max():g}: "
                          f"log(rate) falls by {-linear[0]:.2f} per standard deviation, "
                          f"straight in the margin (an exponential tail: the noise since a "
                          f"particle's last update is Gaussian with a variance that grows "
                          f"with its age, and the ages are spread); extrapolated so to the "
                          f"margins " + " and ".join(f"{m:g}" for m in at) + " (the default "
                          f"{hs.BATH_MARGIN:g}): "
                          + " and ".join(f"{math.exp(np.polyval(linear, m)):.1e}" for m in at)
                          + " per collision (a Gaussian tail, straight in margin^2, would give "
                          + " and ".join(f"{math.exp(np.polyval(square, m ** 2)):.1e}"
                                         for m in at) + ")."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
