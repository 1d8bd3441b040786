"""Wall time of ``granmix reproduce``: cold cache (numba compiling) and warm, serial and on Dask.

Each run is a fresh process ``python -m granmix reproduce --out TMP --quiet`` (the README's
first command, with ``--quick`` or ``--workers N`` as listed). "cold" gives it an empty
``NUMBA_CACHE_DIR``, so every compiled kernel is compiled first (what a fresh
``pip install -e .`` pays on its first run); "warm" reuses the cache the cold run filled.
The CSV files of every run are compared with the first run's: the numbers do not depend
on the cache or on serial against Dask.

Run::

    python benchmarks/bench_reproduce.py                  # every case (about 30 minutes on 2 cores)
    python benchmarks/bench_reproduce.py --quick-only     # the --quick cases only
    python benchmarks/bench_reproduce.py [--out FILE [--force] | --no-write]

The table goes to ``--out`` (default benchmarks/results/reproduce.md); an existing
file is refused before any run unless ``--force``; ``--no-write`` only prints it
(``--write``, which used to ask for the file, is the default now and still accepted).

On a shared machine the wall times vary with the load (the table records the load average);
the CPU time (of the run and of every process it started) does not: on an idle machine a
serial run's wall time is about its CPU time, a run on W free cores about CPU / W plus Dask's
start-up.
"""

from __future__ import annotations

import argparse
import datetime as dt
import filecmp
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402

#: (name, cache, extra arguments) in the order they run: a cold run fills the cache of
#: the warm runs after it
CASES = [
    ("full, Dask (default)", "cold", []),
    ("full, Dask (default)", "warm", []),
    ("full, serial", "warm", ["--workers", "0"]),
    ("--quick, serial (default)", "cold", ["--quick"]),
    ("--quick, serial (default)", "warm", ["--quick"]),
]


def run_case(arguments: list[str], cache: Path, out: Path) -> tuple[float, float]:
    """(wall seconds, CPU seconds of the run and every process it started: Dask workers too)."""
    import resource

    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "granmix", "reproduce", "--out", str(out), "--quiet",
                    *arguments], env=env, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def same_csvs(first: Path, other: Path) -> bool:
    names = sorted(p.name for p in first.glob("*.csv"))
    return names == sorted(p.name for p in other.glob("*.csv")) and all(
        filecmp.cmp(first / n, other / n, shallow=False) for n in names)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick-only", action="store_true")
    add_arguments(parser, Path(__file__).parent / "results" / "reproduce.md", old_write=True)
    args = parser.parse_args()
    check_before_timing(parser, args)
    cases = [c for c in CASES if not args.quick_only or "--quick" in c[2]]
    rows, first = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for k, (name, cache_state, extra) in enumerate(cases):
            mode = "quick" if "--quick" in extra else "full"
            cache = tmp / f"cache-{mode}"
            if cache_state == "cold":
                cache = tmp / f"cache-{mode}-{k}"
                cache.mkdir()
                cold_cache = cache
            else:
                cache = cold_cache
            out = tmp / f"out-{k}"
            load = os.getloadavg()[0]
            seconds, cpu = run_case(extra, cache, out)
            first.setdefault(mode, out)
            same = same_csvs(first[mode], out)
            rows.append((name, cache_state, seconds, cpu, load, same))
            print(f"{name:28s} {cache_state:5s} {seconds:8.1f} s wall, {cpu:8.1f} s CPU (load "
                  f"{load:.1f}; CSVs {'identical' if same else 'DIFFER'})", flush=True)
    table = ["| run | numba cache | wall time (s) | CPU time (s, all processes) | load average at start "
             "| CSVs as the first run's |", "|---|---|---|---|---|---|"]
    table += [f"| {n} | {c} | {s:.0f} | {cpu:.0f} | {load:.1f} | {'yes' if same else 'NO'} |"
              for n, c, s, cpu, load, same in rows]
    text = "\n".join(table)
    print(text)
    if not args.no_write:
        from granmix import __version__

        command = "python benchmarks/bench_reproduce.py" + (
            " --quick-only" if args.quick_only else "")
        header = (f"# granmix reproduce: wall time\n\n`{command}`, "
                  f"granmix {__version__}, {dt.date.today()}, {platform.processor() or platform.machine()}, "
                  f"{os.cpu_count()} cores (shared: see the load average), Python "
                  f"{platform.python_version()}.\n\n")
        write_results(parser, args, header + text + "\n")
    return 0 if all(r[-1] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
