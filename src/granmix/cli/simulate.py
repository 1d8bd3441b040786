"""``granmix simulate`` (Monte Carlo run to NetCDF) and ``granmix show`` (its summary)."""

from __future__ import annotations

import argparse
import math
import signal
import sys
from pathlib import Path

from ..errors import (CheckpointError, GranmixError, NoStationaryStateError, OutputError,
                      ParameterError)
from .common import (
    add_model_arguments,
    add_simulation_arguments,
    is_partial_run,
    json_text,
    model_from_args,
    report_finished_run,
    resume_command,
    simulation_flag,
    simulation_overrides,
)

HELP_SIMULATE = "Monte Carlo simulation (schemes exact and paper) to a NetCDF file"
HELP_SHOW = "summary of a saved simulation, theory beside simulation"

EPILOG_SIMULATE = """\
The [simulation] section of CONFIG.toml sets n_particles, scheme (exact | paper),
dt, t_equilibrate, t_run, sample_every, seed, replicas, moments_order,
initial_temperatures, initial_state, histogram_bins, histogram_c_max,
histogram_v_max, batches, checkpoint_every (wall seconds), threads; each has a
flag that overrides the file (n_particles: --n-particles). Defaults: t_equilibrate = 5 tau and t_run = 100 tau (at least 200 tau_c), tau
the temperature relaxation time of the exact theory (granmix theory prints it).

Hard spheres ([collisions] kernel = "hard_spheres"): t_equilibrate, t_run and
sample_every count collisions per particle (default 20, 200, 1); replicas,
threads, dt, initial_state and histogram_v_max are refused (the histograms are of
c = (v - u)/sqrt(2 T_a/m_a), from the snapshots); granmix show sets
the measured values beside the approximate theory (labelled as approximations).

A checkpoint is written every checkpoint_every seconds and on SIGINT/SIGTERM,
after which the command stops, saves what it measured in OUT.partial.nc and
prints how to resume: the same command (its flags too) with --resume CHECKPOINT,
e.g.  granmix simulate CONFIG.toml --out OUT --seed 2 --resume CHECKPOINT
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help=HELP_SIMULATE, description=HELP_SIMULATE + ".",
        epilog=EPILOG_SIMULATE, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_model_arguments(parser)
    parser.add_argument("--out", metavar="RUN.nc",
                        help="output NetCDF file (default: none, the results on standard output)")
    parser.add_argument("--json", action="store_true",
                        help="print the stationary estimates (and the theory) as JSON")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar, and no table when --out names a file")
    parser.add_argument("--force", action="store_true", help="overwrite an existing output")
    parser.add_argument("--resume", metavar="CHECKPOINT",
                        help="continue the run saved in this checkpoint (CONFIG optional)")
    parser.add_argument("--checkpoint", metavar="PATH",
                        help="checkpoint file (default: OUT.ckpt)")
    add_simulation_arguments(parser)
    parser.set_defaults(func=run)

    show = subparsers.add_parser("show", help=HELP_SHOW, description=HELP_SHOW + ".")
    show.add_argument("run", metavar="RUN.nc", help="a NetCDF written by granmix simulate")
    show.add_argument("--json", action="store_true", help="print JSON instead of a table")
    show.set_defaults(func=run_show)


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def _settings_from_config(config, args):
    from ..simulation import SimulationSettings

    # the flags are in config already (config_from_args)
    return SimulationSettings.from_mapping(config.get("simulation", {}))


def _resume_changes(args) -> dict:
    """The flags a run resumed without its config may change: how it runs, not its numbers."""
    from ..simulation.settings import IDENTITY_EXCLUDED

    changes = simulation_overrides(args)
    fixed = [key for key in changes if key not in IDENTITY_EXCLUDED]
    if fixed:
        raise ParameterError(
            f"{simulation_flag(fixed[0])} {changes[fixed[0]]}: a resumed run keeps the "
            "settings of its checkpoint; only "
            + " and ".join(simulation_flag(k) for k in IDENTITY_EXCLUDED) + " may change")
    return changes


def _finite_size(model, ds, order: int) -> dict | None:
    """The exact values for this run's N particles over its measuring window
    (:func:`granmix.theory.finite_size_run`), or None (an earlier run's final state)."""
    from ..simulation.run_file import finite_size_inputs
    from ..theory import finite_size_run

    inputs = finite_size_inputs(ds)
    return None if inputs is None else finite_size_run(model, order=order, **inputs)


def _theory(model, order: int, ds=None) -> dict | None:
    """The exact theory's values for the summary, or ``{"error": ...}`` where none exists.

    Driven: the stationary state (N -> infinity) in the model's dimension, and where the
    finite-N theory applies (d = 1 with a bath, :func:`_finite_size`) the exact values for
    the run's N particles as ``finite_size``. Free cooling: the homogeneous cooling state
    (:func:`_cooling_theory`).
    """
    if model.is_cooling:
        return _cooling_theory(model, order)
    from ..theory import sonine_coefficients, stationary_moments, temperature_ratio, temperatures

    try:
        moments = stationary_moments(model, order)
    except (NoStationaryStateError, ParameterError) as error:
        return {"error": str(error)}
    out = {
        "temperatures": [float(t) for t in temperatures(model)],
        "moments": [[float(row[n]) for n in range(2, order + 1, 2)] for row in moments],
        "sonine": [[float(a) for a in sonine_coefficients(
            list(row), order // 2, dimension=model.dimension)[2:]] for row in moments],
    }  # orders as the simulation's (summary() labels them)
    if model.n_species == 2:
        out["temperature_ratio"] = float(temperature_ratio(model))
    finite = None
    # the finite-N theory is that of the scalar (d = 1) model: no column in d > 1
    if ds is not None and model.dimension == 1:
        try:
            finite = _finite_size(model, ds, order)
        except ParameterError:  # e.g. a file of fewer than 2 particles: no finite-N column
            finite = None
    if finite is not None:
        out["finite_size"] = finite
    return out


def _cooling_theory(model, order: int) -> dict:
    """The homogeneous cooling state's values beside a freely cooling run.

    As the run measures them, in the scaled velocities v / sqrt(T_g): ``temperatures``
    T_a / T_g, ``moments`` <|v|^n> at T_g = 1 (the orders that exist: the HCS has power-law
    tails, and ``missing_moments`` names the first order that does not), ``sonine`` in the
    basis of order d/2 - 1, ``cooling_rate`` Lambda tau_c (dT_g/dt = -Lambda T_g) and
    ``tail_exponents`` p_a (f_a(c) ~ |c|^-(d + p_a); "infinite": no power-law tail), the
    keys of ``granmix theory --json``.
    """
    from ..theory import cooling_rate, existing_cooling_moments, sonine_coefficients, tail_exponents

    d = model.dimension
    try:
        moments, first_missing, reason = existing_cooling_moments(model, order)
        rate = float(cooling_rate(model)) * float(model.tau_c)
    except (NoStationaryStateError, ParameterError) as error:
        return {"error": str(error)}
    highest = moments.shape[1] - 1
    masses = model.as_float().masses
    ratios = [float(m) * float(row[2]) / d for m, row in zip(masses, moments)]
    out = {
        "temperatures": ratios,
        "moments": [[float(row[n]) for n in range(2, highest + 1, 2)] for row in moments],
        "sonine": [[float(a) for a in sonine_coefficients(list(row), highest // 2,
                                                           dimension=d)[2:]] for row in moments],
        "cooling_rate": rate,
        "tail_exponents": [float(p) if math.isfinite(p) else "infinite"
                           for p in tail_exponents(model)],
    }
    if model.n_species == 2:
        out["temperature_ratio"] = ratios[0] / ratios[1]
    if first_missing is not None:
        out["missing_moments"] = {"from_order": int(first_missing), "reason": reason}
    return out


def summary(ds) -> dict:
    """JSON-ready estimates of a simulation Dataset, with the exact theory.

    Lists over species follow ``"species"`` (1-based); ``"moments"`` and ``"sonine"``
    (also the theory's and the finite-N theory's) are ``{"orders": [...], "values":
    [per species, per order]}``, each value a ``[estimate, error]`` pair for the simulation.
    """
    info = _summary_lists(ds)
    orders = {"moments": info.pop("moment_orders"), "sonine": info.pop("sonine_orders")}
    flags = {"moments": info.pop("moment_errors_reliable"),
             "sonine": info.pop("sonine_errors_reliable")}
    for key in ("moments", "sonine"):
        info[key] = {"orders": orders[key], "values": info[key], "error_reliable": flags[key]}
        for theory in (info["theory"], (info["theory"] or {}).get("finite_size")):
            if theory and key in theory:
                theory[key] = {"orders": orders[key][:len(theory[key][0]) if theory[key] else 0],
                               "values": theory[key]}
    return {"species": [int(a) for a in ds.species.values], **info}


def _run_kind(ds) -> tuple[int, bool]:
    """``(d, cooling)`` of a run file (files before d dimensions: d = 1, driven)."""
    return int(ds.attrs.get("dimension", 1)), bool(int(ds.attrs.get("cooling", 0)))


def _summary_lists(ds) -> dict:
    """The estimates with plain lists (the form :func:`table` reads)."""
    from ..simulation.run_file import model_of

    pair = lambda value, error: [float(value), float(error)]  # noqa: E731
    S = ds.sizes["species"]
    out = {
        "temperatures": [pair(ds.temperature[a], ds.temperature_error[a]) for a in range(S)],
        "moments": [[pair(ds.moment[a, k], ds.moment_error[a, k])
                     for k in range(ds.sizes["order"])] for a in range(S)],
        "sonine": [[pair(ds.sonine[a, k], ds.sonine_error[a, k])
                    for k in range(ds.sizes["sonine_order"])] for a in range(S)],
        "moment_errors_reliable": _flags(ds, "moment_error_reliable", "order"),
        "sonine_errors_reliable": _flags(ds, "sonine_error_reliable", "sonine_order"),
        "moment_orders": [int(n) for n in ds.order.values],
        "sonine_orders": [int(n) for n in ds.sonine_order.values],
    }
    if "temperature_ratio" in ds:
        out["temperature_ratio"] = pair(ds.temperature_ratio, ds.temperature_ratio_error)
    out["dimension"], cooling = _run_kind(ds)
    if cooling and "cooling_rate" in ds:  # Lambda tau_c, as granmix theory gives it
        out["cooling_rate"] = pair(ds.cooling_rate, ds.cooling_rate_error)
    model = model_of(ds)
    out["theory"] = _theory(model, int(ds.order.values[-1]), ds)
    out["run"] = {key: _plain_attr(ds.attrs[key]) for key in (
        "scheme", "seed", "n_particles", "replicas", "t_equilibrate", "t_run_measured",
        "n_collisions", "wall_time", "n_batches", "error_method", "complete")
        if key in ds.attrs}
    return out


def _flags(ds, name: str, dim: str) -> list[list[bool]]:
    """Per species and order, whether the error bar rests on enough samples (all True in older files)."""
    if name not in ds:
        return [[True] * ds.sizes[dim] for _ in range(ds.sizes["species"])]
    return [[bool(x) for x in row] for row in ds[name].values]


def _plain_attr(value):
    try:
        return value.item()
    except AttributeError:
        return value


def _cell(value_error, theory=None, reliable: bool = True) -> list[str]:
    """``[simulation, theory, z]``; a theory given as text (``"infinite"``) has no z."""
    value, error = value_error
    shown = theory if isinstance(theory, str) else "" if theory is None else f"{theory:.6g}"
    if not math.isfinite(value):
        return ["n/a", shown, ""]
    text = f"{value:.6g} +- {error:.2g}" + ("" if reliable else " *")
    if theory is None or isinstance(theory, str):
        return [text, shown, ""]
    z = (value - theory) / error if error > 0 else math.inf
    return [text, f"{theory:.6g}", f"{z:+.1f}"]


def table(ds) -> str:
    """The summary printed by ``granmix show`` (and by ``simulate`` without --json)."""
    from ..simulation.estimators import RELIABLE_EFFECTIVE_SAMPLES

    info = _summary_lists(ds)
    theory = info["theory"] if "error" not in (info["theory"] or {}) else None
    run = info["run"]
    d, cooling = _run_kind(ds)
    kind = (f"d = {d}, " if d != 1 else "") + ("free cooling, " if cooling else "")
    lines = [
        f"granmix simulation: {kind}scheme {run.get('scheme')}, N = {run.get('n_particles')} x "
        f"{run.get('replicas')} replicas, seed {run.get('seed')}, measured t = "
        f"{run.get('t_run_measured'):.6g} after {run.get('t_equilibrate'):.6g}, "
        f"{run.get('n_collisions')} collisions in {run.get('wall_time'):.3g} s, "
        f"{run.get('n_batches')} batches" + ("" if run.get("complete", 1) else " (PARTIAL)"),
    ]
    finite = theory.get("finite_size") if theory else None
    rows = [["", "species", "simulation", "theory", "z"]
            + (["theory at N", "z(N)"] if finite else [])]

    def add(label, a, value_error, infinite, at_n, reliable=True):
        row = [label, a, *_cell(value_error, infinite, reliable)]
        if finite:
            row += _cell(value_error, at_n, reliable)[1:] if at_n is not None else ["", ""]
        rows.append(row)

    def at_n(key, a, k=None):
        if not finite or key not in finite:
            return None
        value = finite[key] if a is None else finite[key][a]
        return value if k is None else (value[k] if k < len(value) else None)

    def exact(key, a, k):
        """The theory's order-k entry of ``key`` for species a; where the theory stops
        (an HCS moment beyond the power-law tail) what it says instead of a number."""
        if not theory:
            return None
        row = theory[key][a]
        if k < len(row):
            return row[k]
        missing = theory.get("missing_moments")
        if missing is None:
            return None
        return "infinite" if key == "moments" and "infinite" in missing["reason"] else "does not exist"

    S = len(info["temperatures"])
    for a in range(S):
        add("T_a", str(a + 1), info["temperatures"][a],
            theory["temperatures"][a] if theory else None, at_n("temperatures", a))
    if "temperature_ratio" in info:
        add("T1/T2", "", info["temperature_ratio"],
            theory.get("temperature_ratio") if theory else None, at_n("temperature_ratio", None))
    for k, n in enumerate(info["moment_orders"]):
        for a in range(S):
            add(f"mu_{n}", str(a + 1), info["moments"][a][k], exact("moments", a, k),
                at_n("moments", a, k),
                info["moment_errors_reliable"][a][k])
    for k, n in enumerate(info["sonine_orders"]):
        for a in range(S):
            add(f"a_{n}", str(a + 1), info["sonine"][a][k], exact("sonine", a, k),
                at_n("sonine", a, k),
                info["sonine_errors_reliable"][a][k])
    if "cooling_rate" in info:
        add("Lambda tau_c", "", info["cooling_rate"],
            theory.get("cooling_rate") if theory else None, None)
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for row in rows:
        lines.append("  ".join(cell.ljust(w) if i < 2 else cell.rjust(w)
                               for i, (cell, w) in enumerate(zip(row, widths))).rstrip())
    if info["theory"] and "error" in info["theory"]:
        lines.append(f"theory: {info['theory']['error']}")
    lines.append("z = (simulation - theory) / error; errors: "
                 + str(run.get("error_method", "jackknife over batches")))
    if d != 1:
        lines.append(f"d = {d}: mu_n = <|v|^n>, T_a = m_a <|v|^2> / d, a_n in the Sonine basis "
                     "of order d/2 - 1")
    if cooling:
        lines.append("free cooling: the run measures v / sqrt(T_g(t)): T_a is T_a / T_g, mu_n "
                     "the scaled moments; theory: the homogeneous cooling state (HCS), "
                     "Lambda tau_c with dT_g/dt = -Lambda T_g")
        if theory:
            tails = ", ".join(p if isinstance(p, str) else f"{p:.6g}"
                              for p in theory["tail_exponents"])
            lines.append(f"HCS tail exponents p_a = {tails} (f_a(c) ~ |c|^-(d + p_a): "
                         "<|c|^n> exists for n < p_a)")
            if "missing_moments" in theory:
                missing = theory["missing_moments"]
                lines.append(f"HCS moments of order >= {missing['from_order']}: "
                             f"{missing['reason']}")
    if finite:
        lines.append("theory: N -> infinity (the paper's); theory at N: exact for these N "
                     "particles over this run's window (moments to order 8, with friction)")
        largest = _largest_excess(finite["temperatures"], theory["temperatures"])
        if abs(largest) > 0.01:
            lines.append(f"note: at N = {run.get('n_particles')} the finite system's temperatures "
                         f"differ from the N -> infinity theory by up to {100 * largest:+.2g} %: "
                         "compare with the theory at N, or use more particles")
    if not all(all(row) for row in info["moment_errors_reliable"] + info["sonine_errors_reliable"]):
        lines.append(f"* error not reliable: it rests on fewer than {RELIABLE_EFFECTIVE_SAMPLES:.0f} "
                     "effective samples of the tail (a longer run, or a lower moments_order)")
    return "\n".join(lines)


# --------------------------------------------------------------------------
# the commands
# --------------------------------------------------------------------------
def run(args: argparse.Namespace) -> int:
    # SIGINT/SIGTERM are caught once the run is set up (before, the default
    # action ends the process at once: there is nothing yet to save)
    return _simulate(args, [])


def _largest_excess(finite, infinite) -> float:
    """The relative difference ``T_a(N) / T_a(inf) - 1`` of largest size (0 if none)."""
    excess = [f / t - 1 for f, t in zip(finite, infinite) if t > 0 and f == f]
    return max(excess, key=abs, default=0.0)


def _warn_finite_size(run_state) -> None:
    """Warn before a fresh run whose N particles are exactly predicted to differ from the
    N -> infinity theory by more than 1 % (what the run will measure, and why)."""
    import warnings

    from ..theory import finite_size_temperatures, temperatures

    s = run_state.settings
    if s.initial_state is not None:
        return
    try:
        exact = finite_size_temperatures(
            run_state.model, run_state.counts_per_species,
            window=(run_state.t_equilibrate, run_state.t_end),
            initial_temperatures=run_state.initial_temperatures())
        infinite = temperatures(run_state.model)
    except GranmixError:  # no stationary state, or a species without particles
        return
    largest = _largest_excess(exact, infinite)
    if abs(largest) > 0.01:
        warnings.warn(
            f"n_particles = {s.n_particles}: the exact temperatures of this many particles "
            f"differ from the N -> infinity theory by up to {100 * largest:+.2g} % over this "
            "run (velocity correlations and the slow total-momentum mode; granmix show "
            "gives both)", stacklevel=2)


def _partial_path(out: Path) -> Path:
    """Where an interrupted run saves what it measured: OUT.partial.nc beside OUT."""
    return out.with_name(out.stem + ".partial.nc")


def _simulate(args: argparse.Namespace, received: list[int]) -> int:
    from ..io import OutputLock, check_distinct_paths, check_output_path

    out = check_output_path(args.out, force=args.force) if args.out else None
    if args.checkpoint:
        checkpoint = Path(args.checkpoint)
    else:  # without --out nothing is written, a checkpoint neither unless asked for
        checkpoint = out.with_name(out.name + ".ckpt") if out is not None else None
    partial = _partial_path(out) if out is not None else None
    check_distinct_paths({"--out": out, "--checkpoint": checkpoint,
                          "the partial result": partial})
    if args.resume is not None:
        check_distinct_paths({"--out": out, "--resume": args.resume,
                              "the partial result": partial})
    resuming_here = (args.resume is not None and checkpoint is not None
                     and Path(args.resume).resolve() == checkpoint.resolve())
    if checkpoint is not None and not resuming_here:
        check_output_path(checkpoint, force=args.force)
    # an earlier interruption's partial result may be replaced; any other file only with --force
    try:
        if partial is not None:
            check_output_path(partial, force=args.force or is_partial_run(partial))
    except OutputError as error:
        raise OutputError(f"{error} (it is where an interrupted run saves what it measured, "
                          "and it is not an earlier partial result of granmix)") from None
    with OutputLock(out, checkpoint, args.resume):
        return _simulate_locked(args, received, out, checkpoint, partial)


def _simulate_locked(args, received, out: Path, checkpoint: Path, partial: Path) -> int:
    from ..simulation import Run
    from ..simulation.driver import catching_signals
    from ..theory import relaxation_time

    from .hard_spheres import is_hard_sphere_checkpoint, run_simulate

    if args.resume is not None:
        model = settings = config = None
        changes = {}
        if args.config is not None:
            config, model = model_from_args(args, hard_spheres=True)
        if model is not None and model.is_hard_spheres:
            return run_simulate(args, received, out, checkpoint, partial, config, model)
        if args.config is not None:
            settings = _settings_from_config(config, args)
        else:
            changes = _resume_changes(args)
        try:
            run_state = Run.from_checkpoint(
                args.resume, model, settings,
                relaxation_time=relaxation_time(model) if model is not None else None)
        except CheckpointError:
            # without a config the checkpoint says its kernel (read again only then)
            if model is None and is_hard_sphere_checkpoint(args.resume):
                return run_simulate(args, received, out, checkpoint, partial, None, None)
            raise
        if changes:
            run_state.settings = run_state.settings.replace(**changes)
    else:
        config, model = model_from_args(args, hard_spheres=True)
        if model.is_hard_spheres:
            return run_simulate(args, received, out, checkpoint, partial, config, model)
        if model.dimension > 3:
            raise ParameterError(
                f"dimension = {model.dimension}: the simulation supports d = 1, 2, 3 "
                "(the theory, granmix theory, any d)"
            )
        settings = _settings_from_config(config, args)
        run_state = Run.start(model, settings, relaxation_time=relaxation_time(model))
        _warn_finite_size(run_state)
    with catching_signals(received):
        return _drive_and_write(args, received, run_state, out, checkpoint, partial)


def _drive_and_write(args, received, run_state, out: Path, checkpoint: Path, partial: Path) -> int:
    from ..io import one_line, write_netcdf
    from ..simulation import SimulationInterrupted
    from ..simulation.driver import drive

    if not args.quiet:
        s = run_state.settings
        print(f"granmix simulate: scheme {s.scheme}, N = {s.n_particles} x {s.replicas} "
              f"replicas, t = {run_state.t_equilibrate:.6g} + {run_state.t_run:.6g}, "
              f"checkpoint {checkpoint or 'none (no --out)'}", file=sys.stderr, flush=True)
    try:
        ds = drive(run_state, progress=not args.quiet, checkpoint=checkpoint, received=received)
    except SimulationInterrupted as stop:
        name = signal.Signals(stop.signal_number).name
        if partial is None:
            saved = ""
        elif stop.partial is not None:
            try:
                write_netcdf(stop.partial, partial, force=True)  # checked before the run
                saved = f"; measured so far: {partial}"
            except Exception as error:  # the checkpoint holds it all the same
                saved = f"; the partial result was not written ({one_line(error)})"
        else:
            saved = (" (still equilibrating: nothing measured yet)"
                     if run_state.phase == "equilibrate" else
                     " (no measurement window complete yet: nothing to save)")
        if stop.checkpoint is None:
            print(f"granmix: {name} at t = {run_state.simulated_time:.6g} of "
                  f"{run_state.total_time:.6g}: stopped, nothing saved (no --out, no "
                  "--checkpoint)", file=sys.stderr, flush=True)
            return 128 + stop.signal_number
        print(f"granmix: {name} at t = {run_state.simulated_time:.6g} of "
              f"{run_state.total_time:.6g}: checkpoint saved to {stop.checkpoint}{saved}",
              file=sys.stderr)
        print(f"granmix: resume with: {resume_command(args, stop.checkpoint)}",
              file=sys.stderr, flush=True)
        return 128 + stop.signal_number
    return report_finished_run(ds, out, args=args, save=run_state.save, checkpoint=checkpoint,
                               partial=partial, summary=summary, table=table)


def run_show(args: argparse.Namespace) -> int:
    from ..simulation.run_file import RunSummary

    from ..simulation.run_file import is_hard_sphere_run

    ds = RunSummary(args.run)  # not xarray: a quick start
    try:
        if is_hard_sphere_run(ds):
            from .hard_spheres import run_summary, run_table

            text = json_text(run_summary(ds)) if args.json else run_table(ds)
        else:
            text = json_text(summary(ds)) if args.json else table(ds)
    except (KeyError, ValueError, TypeError, IndexError, AttributeError) as error:
        # a variable or attribute missing or unreadable: the file is not a whole run
        from ..io import one_line

        raise GranmixError(f"{args.run}: damaged, or not a run written by granmix simulate "
                           f"({one_line(error)})") from None
    print(text)
    return 0
