"""The results file of a benchmark script: ``--out FILE [--force] | --no-write``.

Every script here writes its table to ``--out`` (default its file in
benchmarks/results/). An existing file is never replaced silently: it is refused
before any timing unless ``--force`` (several hold hand-written sections about
earlier versions: write a new file and merge by hand), and the table is written
atomically (:func:`granmix.io.atomic_write_text`). ``--no-write`` only prints it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from granmix.errors import OutputError
from granmix.io import atomic_write_text, check_output_path

RESULTS_DIR = Path(__file__).parent / "results"


def add_arguments(parser: argparse.ArgumentParser, default: Path,
                  *, old_write: bool = False) -> None:
    """Add ``--out`` (default ``default``), ``--force`` and ``--no-write`` to ``parser``.

    ``old_write`` also accepts ``--write``, which scripts that wrote only on request
    had; writing is now the default, so it only excludes ``--no-write``.
    """
    parser.add_argument("--out", type=Path, default=default,
                        help=f"the results file (default {_shown(default)})")
    parser.add_argument("--force", action="store_true", help="replace an existing --out")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--no-write", action="store_true", help="print the table only")
    if old_write:
        group.add_argument("--write", action="store_true",
                           help="write --out (the default; kept for older command lines)")


def check_before_timing(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Exit with status 2 and a one-line message when ``args.out`` cannot be written
    (an existing file without ``--force``, a missing directory, ...); call it before any work."""
    if args.no_write:
        return
    try:
        check_output_path(args.out, force=args.force)
    except OutputError as error:
        parser.exit(2, f"{parser.prog}: {error}\n")


def write_results(parser: argparse.ArgumentParser, args: argparse.Namespace, text: str) -> None:
    """Write ``text`` to ``args.out`` atomically, unless ``--no-write``; print the table
    before calling it (a file that appeared during the run is refused, status 2)."""
    if args.no_write:
        return
    try:
        atomic_write_text(args.out, text, force=args.force)
    except OutputError as error:
        parser.exit(2, f"{parser.prog}: {error} (the table is printed above)\n")
    print(f"written to {args.out}")


def _shown(path: Path) -> str:
    try:
        return str(path.relative_to(RESULTS_DIR.parent.parent))
    except ValueError:
        return str(path)
