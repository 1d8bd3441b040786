"""Peak memory per particle of a real run (not a test).

Run:  python benchmarks/bench_memory.py [--sizes 1e6,1e7] [--netcdf]
      [--out FILE [--force] | --no-write]

Each measurement is a fresh Python process that imports granmix, compiles
the kernels on a tiny run, then calls :func:`granmix.simulation.simulate`
once at N particles (the paper's mixture, scheme exact or paper, one
replica, a short t_run) and reports its peak resident set size
(``resource.getrusage(RUSAGE_SELF).ru_maxrss``). The same process at
N = 1e3 is the baseline (interpreter, numpy, numba, xarray, compiled
code); bytes per particle = (peak(N) - peak(1e3)) / N. ``--netcdf`` also
writes the result to NetCDF (h5netcdf), as ``granmix simulate`` does.

What a run holds per particle: the state, velocity and the time of its
last update, 2 float64 = 16 bytes; during a snapshot a temporary of v^2,
8 bytes; the result Dataset the final velocities (8 bytes) and the species
label (int16, 2 bytes). Histograms and window sums do not grow with N.
The table goes to ``--out`` (default benchmarks/results/memory.md); an existing
file is refused before any measurement unless ``--force``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "memory.md"

CHILD = r"""
import json, resource, sys, tempfile, os
from granmix.paper import FIGDISTRIB_MODEL
from granmix.simulation import SimulationSettings, simulate
n, scheme, write = int(sys.argv[1]), sys.argv[2], sys.argv[3] == "1"
model = FIGDISTRIB_MODEL.as_float()  # the paper's figdistrib mixture
short = dict(t_equilibrate=2.0, t_run=4.0, sample_every=0.2, batches=2, seed=1, threads=1)
simulate(model, SimulationSettings(n_particles=1000, scheme=scheme, **short))  # compile
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
ds = simulate(model, SimulationSettings(n_particles=n, scheme=scheme, **short))
after_run = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
if write:
    from granmix.io import write_netcdf
    with tempfile.TemporaryDirectory(dir=os.environ.get("TMPDIR")) as d:
        write_netcdf(ds, os.path.join(d, "run.nc"))
after_write = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
dataset_bytes = sum(v.nbytes for v in ds.variables.values())
print(json.dumps({"before": before * 1024, "run": after_run * 1024, "write": after_write * 1024,
                  "dataset": dataset_bytes, "collisions": int(ds.attrs["n_collisions"])}))
"""


def measure(n: int, scheme: str, write: bool) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, str(n), scheme, "1" if write else "0"],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e6,1e7", help="particle numbers, comma-separated")
    parser.add_argument("--schemes", default="exact,paper")
    parser.add_argument("--netcdf", action="store_true",
                        help="each measured run also writes its NetCDF (not the results table: "
                             "that is --out / --no-write)")
    add_arguments(parser, RESULTS)
    args = parser.parse_args()
    check_before_timing(parser, args)
    sizes = [int(float(x)) for x in args.sizes.split(",")]
    rows = []
    for scheme in args.schemes.split(","):
        base = measure(1000, scheme, args.netcdf)
        for n in sizes:
            m = measure(n, scheme, args.netcdf)
            row = {
                "scheme": scheme, "N": n,
                "peak_run_MiB": m["run"] / 2**20,
                "run_bytes_per_particle": (m["run"] - base["run"]) / n,
                "base_MiB": base["run"] / 2**20,
                "peak_write_MiB": m["write"] / 2**20,
                # what writing the NetCDF needs beyond the run's own peak (0: within it)
                "write_extra_bytes_per_particle": (m["write"] - m["run"]) / n,
                "dataset_bytes_per_particle": m["dataset"] / n,
            }
            rows.append(row)
            print(json.dumps(row), flush=True)

    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    import numpy

    lines = [
        "# Memory per particle",
        "",
        f"`python benchmarks/bench_memory.py --sizes {args.sizes}{' --netcdf' if args.netcdf else ''}` "
        f"on {now}, {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, numpy {numpy.__version__}.",
        "",
        "Peak RSS of one `simulate()` call in a fresh process (paper's mixture, one replica, "
        "short t_run) minus the same process at N = 1e3; the Dataset column is the nbytes of "
        "the returned Dataset (final velocities, species labels, N-independent arrays).",
        "",
        "| scheme | N | baseline at N = 1e3 (MiB) | peak RSS (MiB) | run: bytes/particle | "
        + ("peak with NetCDF write (MiB) | write beyond the run's peak: bytes/particle | "
           if args.netcdf else "")
        + "result Dataset: bytes/particle |",
        "|---|---:|---:|---:|---:|" + ("---:|---:|" if args.netcdf else "") + "---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['scheme']} | {r['N']:.0e} | {r['base_MiB']:.0f} | {r['peak_run_MiB']:.0f} | "
            f"{r['run_bytes_per_particle']:.1f} | "
            + (f"{r['peak_write_MiB']:.0f} | {r['write_extra_bytes_per_particle']:.1f} | "
               if args.netcdf else "")
            + f"{r['dataset_bytes_per_particle']:.1f} |"
        )
    lines += [
        "",
        "Where the bytes go: the run state is 16 bytes per particle (velocity, last-update "
        "time); while it is alive the result Dataset adds the final velocities (8) and the "
        "species labels (int16, 2): a peak of 26 bytes per particle, 2.6 GB at N = 1e8. "
        "`tests/test_memory.py` asserts the state's 16 (budget 24) and the result's 10 bytes "
        "per particle from array nbytes, a peak RSS of at most 32 bytes per particle at "
        "N = 2e6, and (slow) a whole process below 4 GiB at N = 1e8.",
        "The write's 10 MiB beyond the run at N = 1e6 is the h5netcdf import, not per particle.",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    write_results(parser, args, text)


if __name__ == "__main__":
    main()
