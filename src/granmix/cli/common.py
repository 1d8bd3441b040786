"""Pieces shared by the subcommands: the model from a config file and flags."""

from __future__ import annotations

import argparse
import json
import math
import shlex
from typing import Any

from ..config import PAPER_MIXTURE, SIMULATION_SCHEMA, load_config, merged, model_from_config
from ..errors import ParameterError
from ..model import Model


def sentence(text: str) -> str:
    """``text`` with its first letter upper case (``str.capitalize`` would lower the rest: P_a, CSV)."""
    return text[:1].upper() + text[1:]


def _numbers(text: str, name: str) -> list[float]:
    try:
        return [float(part) for part in text.split(",")]
    except ValueError:
        raise ParameterError(
            f"--{name} = {text!r}: expected comma-separated numbers, e.g. 1,0.5"
        ) from None


def _matrix(text: str) -> Any:
    rows = [row for row in text.split(";")]
    if len(rows) == 1 and "," not in rows[0]:
        return _numbers(rows[0], "restitution")[0]
    return [_numbers(row, "restitution") for row in rows]


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    """CONFIG and the flags that override its [mixture], [bath] and [collisions]."""
    parser.add_argument(
        "config", nargs="?", metavar="CONFIG.toml",
        help="TOML config ([mixture], [bath], [collisions], ...; no [bath] section: free cooling); "
        "default: the paper's mixture m = (1, 0.5), p = 1/2, r = 0.5, Gamma = 1/200, T_b = 1, tau_c = 25",
    )
    add_model_flags(parser)


def add_model_flags(parser: argparse.ArgumentParser, *, what: str = "the config") -> None:
    """The flags that override a config's [mixture], [bath] and [collisions]."""
    group = parser.add_argument_group(f"model (override {what})")
    group.add_argument("--masses", metavar="M1,M2,..", help="masses m_a > 0")
    group.add_argument("--fractions", metavar="X1,X2,..", help="number fractions x_a, summing to 1")
    group.add_argument(
        "--restitution", metavar="R | R11,R12;R21,R22",
        help="one restitution coefficient for every pair, or the symmetric matrix row by row",
    )
    group.add_argument("--dimension", type=int, metavar="D",
                       help="number of velocity components d >= 1 (default 1 or [mixture] dimension)")
    group.add_argument("--friction", type=float, metavar="GAMMA",
                       help="bath friction Gamma >= 0 (--friction 0 --noise 0: no bath, free cooling)")
    noise = group.add_mutually_exclusive_group()
    noise.add_argument("--noise", type=float, metavar="D", help="bath noise strength D > 0")
    noise.add_argument(
        "--bath-temperature", type=float, metavar="T_B", help="bath temperature T_b = D / Gamma"
    )
    group.add_argument("--tau-c", type=float, metavar="TAU_C", help="mean collision time tau_c > 0")
    group.add_argument("--kernel", metavar="{maxwell,hard_spheres}",
                       help="collision kernel ([collisions] kernel; default maxwell)")
    group.add_argument("--diameters", metavar="S1,S2,..",
                       help="hard spheres: diameters sigma_a > 0, one per species")
    group.add_argument("--density", type=float, metavar="DENSITY",
                       help="hard spheres: number density n > 0")
    group.add_argument("--contact-value", type=float, metavar="CHI",
                       help="hard spheres: contact value chi > 0 of the pair correlation "
                            "(default 1)")


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None


def _vector(text: str) -> list[float]:
    try:
        return [float(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"invalid value {text!r}: expected comma-separated numbers, e.g. 1,0.5") from None


#: how a flag reads each kind of :data:`granmix.config.SIMULATION_SCHEMA`
_FLAG_TYPES = {"integer": (_integer, "N"), "number": (_number, "X"), "string": (str, "TEXT"),
               "vector": (_vector, "X1,X2,..")}


def simulation_flag(key: str) -> str:
    """The flag of a [simulation] key: ``n_particles`` -> ``--n-particles``."""
    return "--" + key.replace("_", "-")


def add_simulation_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per [simulation] key, overriding the config (made from the schema)."""
    group = parser.add_argument_group("simulation (override the config's [simulation])")
    for key, (kind, text) in SIMULATION_SCHEMA.items():
        convert, metavar = _FLAG_TYPES[kind]
        metavar = {"scheme": "{exact,paper}", "initial_state": "RUN.nc"}.get(key, metavar)
        group.add_argument(simulation_flag(key), dest=f"simulation_{key}", type=convert,
                           metavar=metavar, help=text)


def simulation_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The [simulation] keys given as flags (see :func:`add_simulation_arguments`)."""
    return {key: getattr(args, f"simulation_{key}") for key in SIMULATION_SCHEMA
            if getattr(args, f"simulation_{key}", None) is not None}


def config_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The config file (or the paper's mixture) with the command-line overrides applied."""
    base = load_config(args.config) if args.config else merged(PAPER_MIXTURE, {})
    return with_flags(base, args)


def with_flags(base: dict[str, Any], args: argparse.Namespace) -> dict[str, Any]:
    """``base`` (a loaded config, changed in place) with the model and simulation flags applied."""
    overrides: dict[str, dict[str, Any]] = {"mixture": {}, "bath": {}, "collisions": {}}
    if args.masses is not None:
        masses = _numbers(args.masses, "masses")
        fractions = base.get("mixture", {}).get("fractions")
        if (args.fractions is None and len(masses) > 1 and isinstance(fractions, list)
                and len(fractions) != len(masses)):
            raise ParameterError(
                f"--masses {args.masses}: {len(masses)} species, but the config's fractions "
                f"are for {len(fractions)}; give --fractions too")
        overrides["mixture"]["masses"] = masses
        _fit_species_count(base, len(masses))
    if args.fractions is not None:
        overrides["mixture"]["fractions"] = _numbers(args.fractions, "fractions")
    if args.restitution is not None:
        overrides["mixture"]["restitution"] = _matrix(args.restitution)
    if args.dimension is not None:
        overrides["mixture"]["dimension"] = args.dimension
    if args.friction is not None and "bath" not in base and args.noise is None \
            and args.bath_temperature is None:
        raise ParameterError(
            f"--friction {args.friction:g}: the config has no [bath] (free cooling); "
            "give --noise or --bath-temperature too"
        )
    if "bath" not in base and args.friction is None and (
            args.noise is not None or args.bath_temperature is not None):
        flag = (f"--noise {args.noise:g}" if args.noise is not None
                else f"--bath-temperature {args.bath_temperature:g}")
        raise ParameterError(f"{flag}: the config has no [bath] (free cooling); give "
                             "--friction too (0 for white noise)")
    if args.friction is not None:
        overrides["bath"]["friction"] = args.friction
    if args.noise is not None or args.bath_temperature is not None:
        base.setdefault("bath", {}).pop("noise", None)
        base["bath"].pop("temperature", None)
        if args.noise is not None:
            overrides["bath"]["noise"] = args.noise
        else:
            overrides["bath"]["temperature"] = args.bath_temperature
    if args.tau_c is not None:
        overrides["collisions"]["tau_c"] = args.tau_c
    _kernel_flags(base, args, overrides)
    if not overrides["bath"] and "bath" not in base:
        del overrides["bath"]  # no [bath] stays no bath: free cooling
    simulation = simulation_overrides(args)
    if simulation:
        overrides["simulation"] = simulation
    return merged(base, overrides)


def _kernel_flags(base: dict[str, Any], args: argparse.Namespace,
                  overrides: dict[str, dict[str, Any]]) -> None:
    """``--kernel``, ``--diameters``, ``--density``, ``--contact-value`` into ``overrides``.

    A flag that changes the kernel drops the other kernel's keys from ``base`` (a
    Maxwell config's tau_c under ``--kernel hard_spheres``), so the model names only
    what is still missing."""
    kernel = getattr(args, "kernel", None)
    if kernel is not None:
        from ..model import KERNELS

        if kernel not in KERNELS:
            from ..config import did_you_mean

            raise ParameterError(f"--kernel {kernel}: expected one of "
                                 f"{', '.join(KERNELS)}{did_you_mean(kernel, KERNELS)}")
        overrides["collisions"]["kernel"] = kernel
        collisions = base.get("collisions", {})
        mixture = base.get("mixture", {})
        if kernel == "hard_spheres":
            collisions.pop("tau_c", None)
        else:
            for key in ("density", "contact_value"):
                collisions.pop(key, None)
            mixture.pop("diameters", None)
    if getattr(args, "diameters", None) is not None:
        overrides["mixture"]["diameters"] = _numbers(args.diameters, "diameters")
    for name in ("density", "contact_value"):
        if getattr(args, name, None) is not None:
            overrides["collisions"][name] = getattr(args, name)
    # a flag of the other kernel is named as the user gave it (the config's check would
    # name it as a [section] key)
    final = kernel if kernel is not None else base.get("collisions", {}).get("kernel", "maxwell")
    if final == "hard_spheres" and args.tau_c is not None:
        raise ParameterError(f"--tau-c {args.tau_c:g}: not a parameter of the 'hard_spheres' "
                             "kernel (its rate follows from --density and --diameters); "
                             "leave it out")
    if final != "hard_spheres":
        for flag, name in (("--diameters", "diameters"), ("--density", "density"),
                           ("--contact-value", "contact_value")):
            if getattr(args, name, None) is not None:
                raise ParameterError(f"{flag}: not a parameter of the {final!r} kernel; give "
                                     "--kernel hard_spheres (or set it in the config)")


def _fit_species_count(base: dict[str, Any], n_species: int) -> None:
    """``--masses`` with another number of species than the config: the config's
    per-species lists cannot apply. One species needs no fractions (x_1 = 1); a
    restitution matrix with one value throughout stays that value for every pair.
    Whatever does not fit is dropped, so the model names what is missing."""
    mixture = base.get("mixture", {})
    fractions = mixture.get("fractions")
    if isinstance(fractions, list) and len(fractions) != n_species:
        del mixture["fractions"]
    restitution = mixture.get("restitution")
    if isinstance(restitution, list) and len(restitution) != n_species:
        values = {r for row in restitution for r in (row if isinstance(row, list) else [row])}
        if len(values) == 1:
            mixture["restitution"] = values.pop()
        else:
            del mixture["restitution"]


def model_from_args(args: argparse.Namespace, *, hard_spheres: bool = False,
                    command: str = "") -> tuple[dict[str, Any], Model]:
    """The config (flags applied) and its model; a hard-sphere model only where the
    command takes one (``hard_spheres``), else refused in one line naming ``command``."""
    config = config_from_args(args)
    model = model_from_config(config)
    if model.is_hard_spheres and not hard_spheres:
        raise ParameterError(
            f"kernel = 'hard_spheres': granmix {command or 'this command'} runs the Maxwell "
            "kernel only; for hard spheres use granmix theory, simulate and show")
    return config, model



#: flags of granmix simulate that change only what it prints while it runs: left out of
#: the printed resume line (the user adds them again if wanted)
_DISPLAY_FLAGS = ("--quiet",)


def resume_command(args: argparse.Namespace, checkpoint) -> str:
    """The command line that continues this run from ``checkpoint``, quoted for a shell.

    It is the command as the user gave it (``args.command_line``, set by
    :func:`granmix.cli.main`): a resumed run must be given the model and simulation flags
    it was started with, or its checkpoint is refused as written with other settings.
    Its ``--resume`` (if any) is replaced by ``checkpoint``; ``--quiet`` is left out.
    """
    words = getattr(args, "command_line", None)
    if words is None:  # not through main(): the config and --out are all we know
        words = ["simulate", *([args.config] if args.config else []),
                 *(["--out", args.out] if args.out else [])]
    kept: list[str] = []
    rest = list(words)
    while rest:
        word = rest.pop(0)
        if word == "--":  # the positional arguments follow: --resume goes before them
            rest.insert(0, word)
            break
        if word == "--resume":
            rest[:1] = []  # and its value
        elif not word.startswith("--resume=") and word not in _DISPLAY_FLAGS:
            kept.append(word)
    return "granmix " + shlex.join([*kept, "--resume", str(checkpoint), *rest])


def is_partial_run(path) -> bool:
    """Whether ``path`` holds an unfinished run written by granmix simulate (safe to replace)."""
    if not path.is_file():
        return False
    try:
        import xarray as xr

        with xr.open_dataset(path, engine="h5netcdf") as ds:
            return "model" in ds.attrs and int(ds.attrs.get("complete", 1)) == 0
    except Exception:  # anything else is not ours to replace
        return False


def write_finished_run(ds, out, *, args: argparse.Namespace, save, checkpoint, partial) -> None:
    """Write a finished run's file ``out`` atomically, then remove its checkpoint and an
    earlier interruption's partial file.

    If the write fails, the run (still in memory) is kept as the checkpoint, by
    ``save(checkpoint)``, which ``--resume`` turns into the file without simulating
    again; the error says so in one line.
    """
    from ..errors import OutputError
    from ..io import one_line, write_netcdf

    try:
        write_netcdf(ds, out, force=args.force)
    except Exception as error:
        reason = str(error) if isinstance(error, OutputError) else (
            f"{out}: cannot write ({one_line(error)})")
        try:
            save(checkpoint)
        except Exception as also:
            raise OutputError(f"{reason}; the run could not be saved either "
                              f"({one_line(also)})") from None
        raise OutputError(
            f"{reason}; the finished run is saved in {checkpoint}: free space, then write it "
            f"with {resume_command(args, checkpoint)}") from None
    checkpoint.unlink(missing_ok=True)
    if is_partial_run(partial):  # an earlier interruption's, now superseded
        partial.unlink(missing_ok=True)


def report_finished_run(ds, out, *, args: argparse.Namespace, save, checkpoint, partial,
                        summary, table) -> int:
    """The end of a finished ``granmix simulate``: without ``out`` the results are the
    command's output (as ``granmix theory`` prints its own) and the checkpoint goes;
    otherwise the run file is written (:func:`write_finished_run`) and the results printed
    unless ``--quiet``; ``summary(ds)`` for ``--json``, ``table(ds)`` otherwise. Returns 0."""
    if out is None:
        if checkpoint is not None:
            checkpoint.unlink(missing_ok=True)
        print(json_text(summary(ds)) if args.json else table(ds))
        return 0
    write_finished_run(ds, out, args=args, save=save, checkpoint=checkpoint, partial=partial)
    if args.json:
        print(json_text(summary(ds)))
    elif not args.quiet:
        print(table(ds))
    return 0


def finite_or_none(value: Any) -> Any:
    """``value`` with every NaN or infinity (a result that does not exist) replaced by None."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: finite_or_none(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(item) for item in value]
    return value


def json_text(value: Any) -> str:
    """Valid JSON (RFC 8259: no NaN, no Infinity): a result that does not exist is null."""
    return json.dumps(finite_or_none(value), indent=2, allow_nan=False)
