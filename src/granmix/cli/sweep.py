"""``granmix sweep`` (parameter sweeps on Dask) and ``granmix plot`` (draw one)."""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import time

from .common import add_model_flags, sentence, with_flags
from ..errors import ParameterError

SWEEP_HELP = "sweep the theory (and simulations) over a grid of parameters, on Dask"
PLOT_HELP = ("line plot of a sweep (theory as lines, simulation with error bars), or a "
             "run's distributions against the theory")

SWEEP_EPILOG = """\
A sweep file is a config (the sections of 'granmix theory' / 'granmix simulate')
plus a [sweep] section, e.g.
  [sweep]
  zeta = {logspace = [-1, 1, 21]}     # axis: 21 values 0.1 .. 10
  r = [0.5, 0.8]                      # axis: listed values
  simulate = false                    # true: each point also runs a simulation
  seed = 2002
Axes: zeta (m2 = m1/zeta), m1, m2, masses, p, fractions, r, r11, r22, r12,
restitution, friction, noise, bath_temperature, tau_c, dimension (d = 1, 2, ..),
cooling = [false, true] (true: no bath, the homogeneous cooling state: T_a/T_g,
moments at T_g = 1, theory_cooling_rate and theory_tail_exponent), and any
[simulation] key (n_particles, t_run, replicas, scheme, ...) with simulate = true.
Hard spheres ([collisions] kernel = "hard_spheres"): the same axes but tau_c,
plus diameters (one list per point), density and contact_value; the theory
variables are APPROXIMATIONS and say which in their names (theory_<q>_maxwellian,
theory_<q>_first_sonine: temperature, temperature_ratio, sonine_a2, cooling_rate,
...), NaN with the reason in theory_notes where one has no solution; with
simulate = true each point runs the exact DSMC (t_equilibrate, t_run and
sample_every in collisions per particle; no dt, replicas, threads, histogram_v_max),
keeping sim_acceptance_rate and sim_violation_rate beside the estimates.
Rules: rule = "restitution_asymmetry" with axis x (r22 = r11 - x,
r12 = (r11 + r22)/2); rule = "restitution_ratio" with axis y (r22 = y r11).
Other keys: combine = "zip", order, chunk_size.
Finished points are kept in OUT.parts/ until OUT is written: rerunning an
interrupted command computes only the missing points.
Cluster: 'dask scheduler' (prints its address), then on each machine
'dask worker tcp://HOST:8786 --nworkers -1 --nthreads 1' (one single-threaded
worker process per core; without --nworkers, dask starts one process), then
--scheduler tcp://HOST:8786. On one machine: 'dask scheduler --host 127.0.0.1'.
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "sweep", help=SWEEP_HELP, description=sentence(SWEEP_HELP) + ".",
        epilog=SWEEP_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("sweep_file", metavar="SWEEP.toml", help="the sweep file")
    parser.add_argument("--out", required=True, metavar="SWEEP.nc", help="output NetCDF file")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="address of a running Dask scheduler (default: start a local cluster)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="worker processes of the local cluster (default: one per core)")
    parser.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    parser.add_argument("--force", action="store_true", help="overwrite an existing output file")
    parser.add_argument("--restart", action="store_true",
                        help="discard stored parts (also of a changed sweep file) and start over")
    parser.add_argument("--retry-failed", action="store_true",
                        help="recompute the points stored as failed")
    parser.add_argument("--keep-parts", action="store_true",
                        help="keep OUT.parts/ after the output is written")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_model_flags(parser, what="the sweep file's base model; a swept parameter stays swept")
    parser.set_defaults(func=run)

    plot = subparsers.add_parser(
        "plot", help=PLOT_HELP, description=sentence(PLOT_HELP) + ".",
    )
    plot.add_argument("sweep_nc", metavar="FILE.nc",
                      help="a sweep (written by 'granmix sweep': needs --x and --y; hard "
                           "spheres: the Maxwellian (solid) and first Sonine (dashed) "
                           "approximations beside the DSMC) or a run (written by 'granmix "
                           "simulate': its histograms against the exact P_a(v) and the derived "
                           "tails, its moments against the theory; hard spheres: its distribution "
                           "of |c| against the Maxwellian and first Sonine approximations)")
    plot.add_argument("--x", help="the sweep axis on the abscissa (sweeps)")
    plot.add_argument("--y",
                      help="a quantity (temperature_ratio, temperature, moment, sonine, "
                           "global_temperature, wall_time; hard spheres also sonine_a2, "
                           "cooling_rate, acceptance_rate, ...) or a variable's full name "
                           "(sweeps)")
    plot.add_argument("--sonine-orders", metavar="N1,N2,..", default="",
                      help="a run: also draw these Sonine truncations of P_a(v) (e.g. 2,4,8)")
    plot.add_argument("--hue", help="a dimension drawn as one line per value")
    plot.add_argument("--sel", action="append", default=[], metavar="DIM=VALUE",
                      help="fix another dimension (nearest value); repeatable")
    scale = plot.add_mutually_exclusive_group()
    scale.add_argument("--logx", dest="logx", action="store_true", default=None,
                       help="logarithmic abscissa (default: when the axis is geometric)")
    scale.add_argument("--linx", dest="logx", action="store_false", help="linear abscissa")
    plot.add_argument("--out", required=True, metavar="PLOT.png", help="image file (png, pdf, svg)")
    plot.add_argument("--force", action="store_true", help="overwrite an existing image")
    plot.set_defaults(func=run_plot)


@contextlib.contextmanager
def _sigterm_interrupts(received: list[int] | None = None):
    """SIGTERM as KeyboardInterrupt, so that the cluster shuts down and parts stay whole."""

    def interrupt(signum, frame):
        if received is not None:
            received.append(signum)
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run(args: argparse.Namespace) -> int:
    from ..io import OutputLock, check_output_path
    from ..sweep import load_sweep, run_sweep

    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers {args.workers}: must be >= 1")
    check_output_path(args.out, force=args.force)
    spec = _spec_with_flags(args) if _model_flags_given(args) else load_sweep(args.sweep_file)
    start = time.perf_counter()
    received: list[int] = []
    try:
        # the lock on OUT covers OUT.parts/ too: one sweep writes them at a time
        with OutputLock(args.out), _sigterm_interrupts(received):
            dataset = _run(args, spec, run_sweep)
    except KeyboardInterrupt:
        # the sweep said what it stored and how to go on: one line, the signal's status
        return 128 + (received[0] if received else signal.SIGINT)
    attrs = dataset.attrs
    dims = " x ".join(f"{d} {n}" for d, n in zip(spec.dims, spec.shape))
    print(
        f"granmix sweep: wrote {args.out}: {attrs['n_points']} points ({dims}), "
        f"{attrs['n_ok']} ok, {attrs['n_failed']} failed, in {time.perf_counter() - start:.1f} s"
    )
    if attrs["n_points"] > 0 and attrs["n_ok"] == 0:
        print(f"granmix sweep: every point failed (see the error variable of {args.out})",
              file=sys.stderr)
        return 1
    return 0


def _run(args, spec, run_sweep):
    return run_sweep(
        spec,
        output=args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        serial=args.serial,
        progress=not args.quiet,
        force=args.force,
        restart=args.restart,
        retry_failed=args.retry_failed,
        keep_parts=args.keep_parts,
    )


_MODEL_FLAGS = ("masses", "fractions", "restitution", "friction", "noise", "bath_temperature",
                "tau_c", "kernel", "diameters", "density", "contact_value")


def _model_flags_given(args) -> bool:
    return any(getattr(args, name, None) is not None for name in _MODEL_FLAGS)


def _spec_with_flags(args):
    """The sweep file with the model flags applied to its base config (the sweep's
    digest covers the base, so stored parts of the unchanged file are not reused)."""
    from pathlib import Path

    from ..config import load_config
    from ..sweep import parse_sweep

    config = with_flags(load_config(args.sweep_file), args)
    text = Path(args.sweep_file).read_text(encoding="utf-8")
    return parse_sweep(config, text=text, source=str(args.sweep_file))


def _selection(items: list[str]) -> dict:
    out = {}
    for item in items:
        if "=" not in item:
            raise ParameterError(f"--sel {item}: expected DIM=VALUE, e.g. --sel r=0.5")
        dim, value = item.split("=", 1)
        try:
            out[dim.strip()] = float(value)
        except ValueError:
            out[dim.strip()] = value.strip()
    return out


def _plot_run(dataset, args: argparse.Namespace, out, kind: str) -> int:
    """``granmix plot RUN.nc``: one simulation against the exact theory (paper style)."""
    from .. import figures
    from .plot_run import run_plot_data, sonine_orders_argument

    data = run_plot_data(dataset, sonine_orders=sonine_orders_argument(args.sonine_orders))
    figure = figures.velocity_figure(title=f"granmix run {args.sweep_nc}", **data)
    _write_figure(figure, args, out, kind)
    return 0


def _plot_hard_sphere_run(dataset, args: argparse.Namespace, out, kind: str) -> int:
    """``granmix plot RUN.nc`` for a hard-sphere run: the snapshots' distribution of |c|
    (or, without histograms, the moments over the Maxwellian's) against the approximations
    (``granmix.cli.plot_run``)."""
    from .. import figures
    from .plot_run import hard_sphere_distribution_data, hard_sphere_moment_data

    if args.sonine_orders:
        raise ParameterError(f"--sonine-orders {args.sonine_orders}: a hard-sphere run has no "
                             "exact P_a(v) to truncate; leave it out")
    # the distribution of |c| where the run has its histograms (older files: the moments)
    data = (hard_sphere_distribution_data(dataset) if "c_scale" in dataset
            else hard_sphere_moment_data(dataset))
    figure = figures.curve_figure(title=f"granmix run {args.sweep_nc}", **data)
    _write_figure(figure, args, out, kind)
    return 0


def _write_figure(figure, args, out, kind: str) -> None:
    import io

    from .. import figures
    from ..io import atomic_write_bytes

    if kind in ("png", "pdf"):
        png, pdf = figures.render(figure, metadata={"Subject": f"granmix plot {args.sweep_nc}"})
        content = png if kind == "png" else pdf
    else:
        buffer = io.BytesIO()
        figure.savefig(buffer, format=kind, bbox_inches="tight", dpi=figures.DPI)
        content = buffer.getvalue()
    atomic_write_bytes(out, content, force=args.force)
    print(f"granmix plot: wrote {out}")


def run_plot(args: argparse.Namespace) -> int:
    from pathlib import Path

    import xarray as xr

    from ..errors import OutputError
    from ..io import atomic_write, check_output_path
    from ..sweep import plot_sweep

    out = check_output_path(args.out, force=args.force)
    kind = out.suffix.lstrip(".").lower()
    if kind not in ("png", "pdf", "svg", "jpg", "jpeg", "eps", "ps"):
        raise OutputError(f"--out {args.out}: unknown image type {out.suffix!r}; use .png, .pdf or .svg")
    path = Path(args.sweep_nc)
    if not path.is_file():
        raise ParameterError(f"{path}: no such sweep file (write one with granmix sweep)")
    try:
        dataset = xr.load_dataset(path)
    except (OSError, ValueError) as error:
        raise ParameterError(f"{path}: not a readable NetCDF sweep ({error})") from None
    if dataset.attrs.get("title") != "granmix parameter sweep":
        for flag in ("x", "y", "hue", "sel"):
            if getattr(args, flag, None):
                raise ParameterError(f"--{flag}: a run file ({path}) is drawn against its "
                                     "theory as it is; --x, --y, --hue and --sel are for sweeps")
        if dataset.attrs.get("kernel") == "hard_spheres" and "moment" in dataset:
            return _plot_hard_sphere_run(dataset, args, out, kind)
        if "model" in dataset.attrs and "histogram_v" in dataset:
            return _plot_run(dataset, args, out, kind)
        raise ParameterError(f"{path}: not written by granmix sweep or granmix simulate")
    for flag in ("x", "y"):
        if getattr(args, flag) is None:
            raise ParameterError(f"--{flag}: needed to plot a sweep ({path})")
    figure = plot_sweep(
        dataset, x=args.x, y=args.y, hue=args.hue, sel=_selection(args.sel), logx=args.logx
    )
    atomic_write(out, lambda tmp: figure.savefig(tmp, format=kind, dpi=150), force=args.force)
    print(f"granmix plot: wrote {out}")
    return 0
