"""Speed-up of a 16-point simulation sweep on a Dask LocalCluster over serial execution.

Both runs happen in the same process, one after the other, on the same
sweep (4 mass ratios x 4 restitutions, the paper's bath, scheme ``exact``,
one replica per point, one thread per point), and must give identical
numbers. The cluster time includes starting and stopping the cluster (the
cost a user pays); the time of the tasks alone is reported beside it.

Run::

    python benchmarks/bench_sweep.py [--n-particles 10000] [--t-run 300000] [--workers W]
        [--out FILE [--force] | --no-write]

The table goes to ``--out`` (default benchmarks/results/sweep.md); an existing file
is refused before any run unless ``--force``; ``--no-write`` only prints it
(``--write``, which used to ask for the file, is the default now and still accepted).

On a machine with C free cores expect a speed-up of at most C (2 cores: <= 2x).
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import xarray as xr

from granmix import __version__
from granmix.sweep import load_sweep, run_sweep
from granmix.sweep.execute import default_workers

sys.path.insert(0, str(Path(__file__).parent))
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402

SWEEP = """\
# 16 simulation points of the paper's mixture family (benchmarks/bench_sweep.py)
[mixture]
masses = [1.0, 0.5]
fractions = [0.5, 0.5]
restitution = 0.5
[bath]
friction = 0.005
temperature = 1.0
[collisions]
tau_c = 25.0
[simulation]
scheme = "exact"
n_particles = {n_particles}
t_equilibrate = 2000.0
t_run = {t_run}
replicas = 1
threads = 1
moments_order = 8
[sweep]
zeta = [0.25, 0.5, 2.0, 4.0]
r = [0.3, 0.5, 0.7, 0.9]
simulate = true
seed = 2002
"""

RESULTS = Path(__file__).resolve().parent / "results" / "sweep.md"


def _numbers(dataset: xr.Dataset) -> xr.Dataset:
    return dataset.drop_vars(["wall_time", "cpu_time"]).drop_attrs()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-particles", type=int, default=10_000)
    # points of a few seconds: the cluster's fixed costs (~2 s to start and stop, ~2 s a
    # worker to import granmix and load the kernels) must not be all that is measured
    parser.add_argument("--t-run", type=float, default=300_000.0,
                        help="simulated time per point (sets the cost of a point)")
    parser.add_argument("--workers", type=int, default=None, help="default: one per core")
    add_arguments(parser, RESULTS, old_write=True)
    args = parser.parse_args(argv)
    check_before_timing(parser, args)

    workers = args.workers or default_workers()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        path.write_text(SWEEP.format(n_particles=args.n_particles, t_run=args.t_run))
        spec = load_sweep(path)
        # warm-up: compile (or load the numba cache) outside the timed runs
        run_sweep(load_sweep_small(path, tmp), serial=True, progress=False, echo=None)
        warm = fresh_process_warmup(path)

        load_before = os.getloadavg()[0]
        start = time.perf_counter()
        serial = run_sweep(spec, serial=True, progress=False, echo=None)
        serial_s = time.perf_counter() - start

        start = time.perf_counter()
        own_cpu = time.process_time()  # this process hosts the scheduler and the client
        ready = []  # run_sweep echoes one line once the cluster is up
        cluster = run_sweep(spec, workers=workers, progress=False,
                            echo=lambda line: ready.append(time.perf_counter()))
        cluster_s = time.perf_counter() - start
        own_cpu = time.process_time() - own_cpu
        startup_s = ready[0] - start if ready else float("nan")
        load_after = os.getloadavg()[0]

    identical = _numbers(serial).identical(_numbers(cluster))
    points = spec.n_points
    point_s = float(serial.wall_time.mean())
    cluster_point_s = float(cluster.wall_time.mean())
    point_cpu_s = float(serial.cpu_time.mean())
    cluster_cpu_s = float(cluster.cpu_time.mean())
    # the same point's CPU time on a worker over serially: ~1 for most points (above 1 when
    # both cores share caches and memory bandwidth), far above 1 for each worker's first
    # task, which also imports granmix and loads the compiled kernels from numba's cache
    slowdown = float(np.median((cluster.cpu_time / serial.cpu_time).values.ravel()))
    split_s = float(serial.cpu_time.sum()) / min(workers, points)  # a perfect split of the work
    collisions = args.n_particles * args.t_run / (2 * 25.0)
    rows = [
        ("serial (this process, 1 thread)", serial_s, 1.0),
        (f"LocalCluster, {workers} workers x 1 thread (incl. start/stop)", cluster_s, serial_s / cluster_s),
        (f"LocalCluster, the tasks alone (minus {startup_s:.1f} s start)", cluster_s - startup_s,
         serial_s / (cluster_s - startup_s)),
    ]
    lines = [
        "# Sweep benchmark: 16 simulation points, LocalCluster against serial",
        "",
        f"`python benchmarks/bench_sweep.py` on {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC, "
        f"granmix {__version__}, {platform.node()} ({os.cpu_count()} cores, Python "
        f"{platform.python_version()}).",
        "",
        f"Sweep: zeta x r = 4 x 4 points, scheme exact, N = {args.n_particles}, t_run = {args.t_run:g} "
        f"(~{collisions:.3g} collisions per point), 1 replica and 1 thread per point; "
        f"mean wall / CPU time of a point: {point_s:.2f} / {point_cpu_s:.2f} s serially, "
        f"{cluster_point_s:.2f} / {cluster_cpu_s:.2f} s on a worker (wall above CPU: the core "
        "was shared with other work).",
        "",
        "| execution | wall time (s) | speed-up |",
        "|---|---:|---:|",
        *[f"| {name} | {seconds:.1f} | {ratio:.2f}x |" for name, seconds, ratio in rows],
        "",
        f"Identical numbers serial and on the cluster: {'yes' if identical else 'NO'}. "
        f"Load average (1 min) before/after: {load_before:.1f} / {load_after:.1f} "
        "(the machine is shared: a load above the core count lowers the speed-up).",
        "",
        f"Where the cluster's time goes: a perfect split of the serial CPU work over {workers} "
        f"workers would take {split_s:.1f} s; the cluster run took {cluster_s - split_s:.1f} s more: "
        f"{startup_s:.1f} s to start the worker processes; the warm-up of each fresh worker, in "
        f"parallel (a fresh process here: {warm['imports']:.1f} s of CPU to import granmix.sweep, "
        f"then {warm['first'] - warm['second']:.1f} s more for its first point than for the same "
        "point again: importing the theory and the simulation, and loading the compiled kernels "
        "from numba's on-disk cache, `cache=True`; compiling them instead takes ~20 s); the "
        "median point needing "
        f"{slowdown:.2f}x its serial CPU time on a worker (two busy cores share caches and memory "
        f"bandwidth); the scheduler and client in this process ({own_cpu:.1f} s of CPU); stopping "
        "the cluster; and any other load on the machine. Each worker runs one "
        "task at a time (1 thread, NUMBA_NUM_THREADS = OMP_NUM_THREADS = 1, simulation threads = 1).",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    write_results(parser, args, text)
    return 0 if identical else 1


WARMUP = """\
import json, sys, time
start = time.process_time()
from granmix.sweep import load_sweep
from granmix.sweep.evaluate import evaluate_point
from granmix.sweep.runner import point_payload
imported = time.process_time()
spec = load_sweep(sys.argv[1])
first = evaluate_point(point_payload(spec, 0))["cpu_time"]
second = evaluate_point(point_payload(spec, 0))["cpu_time"]  # the same point again
print(json.dumps({"imports": imported - start, "first": first, "second": second}))
"""


def fresh_process_warmup(path: Path) -> dict:
    """CPU seconds a fresh process (as a new Dask worker) spends on imports and on two points."""
    import json
    import subprocess

    done = subprocess.run([sys.executable, "-c", WARMUP, str(path)], capture_output=True,
                          text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def load_sweep_small(path: Path, tmp: str):
    """One cheap point of the same sweep, to compile before timing."""
    small = Path(tmp) / "warm.toml"
    text = path.read_text()
    text = text.replace("zeta = [0.25, 0.5, 2.0, 4.0]", "zeta = [0.5]").replace(
        "r = [0.3, 0.5, 0.7, 0.9]", "r = [0.5]")
    text = "\n".join(l for l in text.splitlines() if not l.startswith("t_run"))
    small.write_text(text.replace("[simulation]", "[simulation]\nt_run = 10000.0"))
    return load_sweep(small)


if __name__ == "__main__":
    sys.exit(main())
