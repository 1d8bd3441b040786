"""The ``granmix`` command line.

Each subcommand lives in its own module ``granmix.cli.<name>`` with
``register(subparsers)``, which adds its parser and sets ``func=run``. Heavy
imports happen inside ``run`` so that ``granmix --help`` stays quick.
Errors caused by the user's input are :class:`granmix.GranmixError`: they are
printed on one line and the command exits with status 2.
"""

from __future__ import annotations

import os

# One BLAS thread: the command line's linear algebra is small (at most a few hundred
# unknowns), and on a busy machine a second BLAS thread that waits for a core made
# `granmix show`'s exact finite-N theory 20 times slower (scipy.linalg.expm of a 275 x 275
# matrix: 0.06 s with one thread, 1.3 s with two at load 11 on 2 cores). Set before numpy
# is imported; a value the user set is kept.
for _variable in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")
del _variable

import argparse  # noqa: E402
import importlib  # noqa: E402
import sys  # noqa: E402
import warnings  # noqa: E402

from .._version import __version__
from ..errors import GranmixError

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMANDS = ["theory", "sweep", "simulate", "reproduce", "atlas", "pdf"]  # "sweep" registers the commands sweep and plot

DESCRIPTION = """\
Kinetic theory and Monte Carlo simulation of granular gas mixtures (masses
m_a, number fractions x_a, restitution r_ab) driven by an Ornstein-Uhlenbeck
bath (friction Gamma, noise D) or cooling freely, with two collision kernels:
inelastic Maxwell molecules (collision time tau_c; exact theory, after Marconi &
Puglisi, Phys. Rev. E 66, 011301 (2002)) and inelastic hard spheres (diameters
sigma_a, density n; approximate theory, --kernel hard_spheres).
"""

EPILOG = """\
examples:
  granmix theory                         exact theory of the paper's mixture
  granmix theory config.toml --order 16 --exact --json
run 'granmix COMMAND --help' for the options of a command.
"""


class _Parser(argparse.ArgumentParser):
    """argparse's own errors (a bad flag value, a missing --out) in granmix's one-line form.

    Abbreviated flags are refused: ``--mass 1,2`` must not silently mean ``--masses``.
    Subcommand parsers are made by ``add_parser`` with this class, so the rule holds
    everywhere.
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):
        command = self.prog.removeprefix("granmix").strip()
        where = f"{command}: " if command else ""
        self.exit(2, f"granmix: error: {where}{message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="granmix",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"granmix {__version__}")
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
    return parser


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"granmix: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``granmix`` script; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help, --version, or a one-line error already printed
        return int(stop.code or 0)
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    # as typed, for the command a run prints to resume it (granmix.cli.common.resume_command)
    args.command_line = list(sys.argv[1:] if argv is None else argv)
    warnings.showwarning = _one_line_warning
    try:
        return int(args.func(args) or 0)
    except GranmixError as error:
        print(f"granmix: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("granmix: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return _reader_left()


def _reader_left() -> int:
    """The reader of stdout closed it (``granmix theory --json | head``): normal use.

    Python would report the failed flush at exit; pointing stdout at /dev/null
    first lets the command end quietly, with status 0.
    """
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
