"""Benchmark: start-up time of the command line (wall time and imports per subcommand).

Goals: ``granmix theory`` on the paper's mixture under 0.4 s wall, ``granmix show
RUN.nc`` under 1 s. Each command runs ``--repeat`` times in a fresh interpreter
(best wall time and the CPU time of that run); ``python -X importtime`` then lists
the modules whose import costs most, which says what a subcommand should not load.
Baseline, in the same run: ``python -c pass`` (the interpreter alone) and ``import
numpy``. On a loaded machine the wall times grow with the load; the CPU times
(user + sys) move less.

Run:  python benchmarks/bench_startup.py [--repeat 5] [--out FILE [--force] | --no-write]

The table goes to ``--out`` (default benchmarks/results/startup.md); an existing
file is refused before any timing unless ``--force``.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402


def timed(argv: list[str], repeat: int) -> tuple[float, float]:
    """Best wall time of ``repeat`` runs, and the CPU time (user + sys) of the fastest."""
    best = (float("inf"), float("inf"))
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        best = min(best, (wall, cpu))
    return best


def heaviest_imports(argv: list[str], top: int = 6) -> list[tuple[str, float]]:
    """The top-level packages a command imports, by cumulative import time (s)."""
    done = subprocess.run([sys.executable, "-X", "importtime", *argv], check=True,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    totals: dict[str, float] = {}
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cumulative, name = (part.strip() for part in line.split(":", 1)[1].split("|"))
        if not name.startswith(" ") and "." not in name:  # a top-level import
            totals[name] = totals.get(name, 0.0) + int(cumulative) / 1e6
    return sorted(totals.items(), key=lambda item: -item[1])[:top]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    add_arguments(parser, Path(__file__).parent / "results" / "startup.md")
    args = parser.parse_args()
    check_before_timing(parser, args)
    python = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run.nc"
        # a small run to show (numba compiles once here, not in the timings)
        subprocess.run([python, "-m", "granmix", "simulate", "--n-particles", "200",
                        "--t-run", "200", "--quiet", "--out", str(run)], check=True)
        commands = [
            ("python -c pass (baseline)", ["-c", "pass"], None),
            ("python -c 'import numpy' (baseline)", ["-c", "import numpy"], None),
            ("granmix --help", ["-m", "granmix", "--help"], None),
            ("granmix theory (paper's mixture)", ["-m", "granmix", "theory"], 0.4),
            ("granmix show RUN.nc", ["-m", "granmix", "show", str(run)], 1.0),
        ]
        rows = []
        for label, argv, goal in commands:
            wall, cpu = timed([python, *argv], args.repeat)
            imports = heaviest_imports(argv) if argv[0] == "-m" else []
            rows.append((label, wall, cpu, goal, imports))
    lines = [
        "# Start-up time of the command line",
        "",
        f"`python benchmarks/bench_startup.py` (best of {args.repeat}; host {os.uname().nodename}, "
        f"load average {os.getloadavg()[0]:.1f} at the end)",
        "",
        "| command | wall (s) | CPU user+sys (s) | goal (s, wall) | heaviest imports (cumulative s) |",
        "|---|---|---|---|---|",
    ]
    for label, wall, cpu, goal, imports in rows:
        shown = ", ".join(f"{name} {seconds:.2f}" for name, seconds in imports)
        lines.append(f"| {label} | {wall:.3f} | {cpu:.3f} | "
                     f"{'' if goal is None else goal} | {shown} |")
    text = "\n".join(lines) + "\n"
    print(text)
    write_results(parser, args, text)


if __name__ == "__main__":
    main()
