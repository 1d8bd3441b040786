"""The hard-sphere DSMC kernel alone, chunk by chunk (not a test).

Run:  python benchmarks/bench_hard_sphere_kernel.py [CASE ...] [--chunks 8]

CASE: ``fc1`` / ``fc2`` (one species / binary m = (1, 4), free cooling) and ``ou1`` /
``ou2`` (the same in the OU bath Gamma = T_b = 1), N = 1e5, d = 3, r = 0.8, sigma = n = 1,
as in bench_hard_spheres.py; default all four. After two chunks of equilibration, each
measured chunk (one collision per particle) is timed (``time.thread_time``) in the kernel
(``run_events``) and in the chunk's end (synchronisation with a bath, the snapshot pass);
prints the medians: M accepted collisions per second of the kernel and of the whole chunk,
ns per candidate, ms per chunk end, and the time of the start (``HardSphereRun``). For A/B
comparisons of two checkouts run it with each ``PYTHONPATH`` in turn, several times,
alternating (the shared cores' speed moves by 1.5x over hours). Prints only.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from granmix.model import Model
from granmix.simulation.hard_spheres import HardSphereRun, HardSphereSettings

CASES = ("fc1", "fc2", "ou1", "ou2")


def model(case: str) -> Model:
    bath = dict(friction=1.0, bath_temperature=1.0) if case.startswith("ou") else {}
    if case.endswith("1"):
        return Model.hard_spheres(masses=[1.0], restitution=0.8, diameters=[1.0],
                                  density=1.0, dimension=3, **bath)
    return Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.8,
                              diameters=[1.0, 1.0], density=1.0, dimension=3, **bath)


def time_case(case: str, chunks: int, n: int = 100_000) -> str:
    settings = HardSphereSettings(n_particles=n, equilibrate=2, run=chunks, sample_every=1,
                                  batches=2, seed=3)
    start = time.thread_time()
    run = HardSphereRun(model(case), settings)
    start = time.thread_time() - start
    steps = run.chunks()
    next(steps), next(steps)  # the equilibration
    kernel, whole, candidate, end = [], [], [], []
    for _ in range(chunks):
        c0, a0 = int(run.counters[0]), int(run.counters[1])
        t0 = time.thread_time()
        run._events(run.clock[0] + run.dt_chunk, np.iinfo(np.int64).max)
        t1 = time.thread_time()
        run._end_chunk(measure=True)
        run.snapshots_done += 1
        t2 = time.thread_time()
        accepted, candidates = int(run.counters[1]) - a0, int(run.counters[0]) - c0
        kernel.append(accepted / (t1 - t0) / 1e6)
        whole.append(accepted / (t2 - t0) / 1e6)
        candidate.append((t1 - t0) / candidates * 1e9)
        end.append((t2 - t1) * 1e3)
    median = statistics.median
    return (f"{case}: kernel {median(kernel):.3f} M/s, chunk {median(whole):.3f} M/s, "
            f"{median(candidate):.1f} ns/candidate, chunk end {median(end):.2f} ms, start "
            f"{start * 1e3:.0f} ms, acceptance {run.counters[1] / run.counters[0]:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", default=list(CASES), choices=CASES)
    parser.add_argument("--chunks", type=int, default=8)
    args = parser.parse_args()
    for case in CASES:  # compile, or load the compiled kernels, before any timing
        HardSphereRun(model(case), HardSphereSettings(n_particles=200, equilibrate=1, run=2,
                                                      batches=2)).drive()
    for case in args.cases:
        print(time_case(case, args.chunks), flush=True)


if __name__ == "__main__":
    main()
