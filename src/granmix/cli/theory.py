"""``granmix theory``: the exact stationary state of a mixture."""

from __future__ import annotations

import argparse
import math
import sys

from ..errors import ParameterError
from .common import add_model_arguments, json_text, model_from_args, sentence

HELP = "exact stationary temperatures, moments and Sonine coefficients"

DESCRIPTION = sentence(HELP) + """ (the paper's sections 3-4, to any order), in d = 1
(the paper) or d > 1 dimensions (--dimension; isotropic moments <|v|^n>, n even).

Without a bath (no [bath] section, or --friction 0 --noise 0) the gas cools freely
and its homogeneous cooling state (HCS) is stationary in scaled variables:
'temperatures' are then T_a / T_g, 'moments' those of the velocities scaled to
T_g = 1 (<|v|^n> / T_g^(n/2)), 'global_temperature' is 1, and the output adds
'cooling_rate' (Lambda tau_c, with dT_g/dt = -Lambda T_g: the literature's zeta;
granmix's zeta is m1/m2) and 'tail_exponents' p_a (f_a(c) ~ |c|^-(d + p_a);
"infinite": no power-law tail). The HCS has power-law tails, so moments of order
>= p_a do not exist: 'moments' and 'sonine' stop below them and 'missing_moments'
names the first missing order and why. Every output adds 'dimension'; in d > 1 the
odd entries of 'moments' are null (the hierarchy holds the even orders only).

Hard spheres ([collisions] kernel = "hard_spheres", or --kernel hard_spheres with
--diameters and --density) have no exact theory: the output is the Maxwellian
approximation (temperatures, their ratio, partial cooling rates, collision
frequencies) and the first Sonine approximation (a_2 per species, the temperatures
and their ratio with it, the cooling rate; Haff's law in free cooling), every
number labelled."""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "theory", help=HELP, description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_model_arguments(parser)
    parser.add_argument("--order", type=int, default=None,
                        help="highest moment order (even, >= 2); default 8 or [theory] order")
    parser.add_argument("--exact", action="store_true",
                        help="exact rational arithmetic; fractions printed as strings such as '9/10'")
    parser.add_argument("--particles", type=int, default=None, metavar="N",
                        help="also the exact stationary temperatures of a system of N particles "
                             "(species counts as granmix simulate assigns them)")
    parser.add_argument("--json", action="store_true", help="print a JSON object instead of a table")
    parser.set_defaults(func=run)


def _plain(x, exact: bool):
    if exact:
        return str(x)
    return float(x)


def theory_summary(model, order: int, *, exact: bool) -> dict:
    """The stationary state as JSON-ready values (the keys of ``granmix theory --json``).

    A freely cooling model gives its homogeneous cooling state (:func:`cooling_summary`).
    """
    if model.is_cooling:
        return cooling_summary(model, order, exact=exact)
    from ..theory import (
        global_temperature, relaxation_time, sonine_coefficients, stationary_moments,
        temperature_ratio, temperatures,
    )

    arithmetic = "exact" if exact else "float"
    moments = stationary_moments(model, order, arithmetic=arithmetic)
    rows = [list(row) for row in moments]
    # a_0 = 1 and a_1 = 0 by construction: the list starts at a_2
    sonine = [sonine_coefficients(row, order // 2, dimension=model.dimension)[2:] for row in rows]
    summary = {
        "parameters": model.exact().describe() if exact else model.as_float().describe(),
        # lists over species follow "species" (1-based, as on the command line)
        "species": list(range(1, model.n_species + 1)),
        "temperatures": [_plain(t, exact) for t in temperatures(model, arithmetic=arithmetic)],
        "global_temperature": _plain(global_temperature(model, arithmetic=arithmetic), exact),
        **_moment_lists(rows, sonine, model, exact),
        "relaxation_time": relaxation_time(model),
    }
    if model.n_species == 2:
        summary["temperature_ratio"] = _plain(temperature_ratio(model, arithmetic=arithmetic), exact)
    summary["dimension"] = model.dimension
    return summary


def _moment_lists(rows: list, sonine: list, model, exact: bool) -> dict:
    """``moments`` and ``sonine`` with their orders: ``{"orders": [...], "values": [[...], ...]}``."""
    return {
        "moments": {"orders": list(range(len(rows[0]))),
                    "values": [[_moment(m, n, model, exact) for n, m in enumerate(row)] for row in rows]},
        "sonine": {"orders": list(range(2, len(sonine[0]) + 2)),
                   "values": [[_plain(a, exact) for a in row] for row in sonine]},
    }


def _moment(value, n: int, model, exact: bool):
    """One moment; None (JSON null) at the odd orders of d > 1, which the hierarchy does not hold."""
    if model.dimension != 1 and n % 2:
        return None
    return _plain(value, exact)


def _finite_or_name(x: float):
    return float(x) if math.isfinite(x) else "infinite"


def cooling_summary(model, order: int, *, exact: bool) -> dict:
    """The homogeneous cooling state as JSON-ready values (``granmix theory`` without a bath).

    ``temperatures`` are :math:`T_a/T_g`, ``moments`` those at :math:`T_g = 1`
    (:func:`granmix.theory.existing_cooling_moments`, up to the highest order that
    exists), ``cooling_rate`` is :math:`\\Lambda\\tau_c` (:math:`\\dot T_g = -\\Lambda T_g`),
    ``tail_exponents`` the :math:`p_a` of :func:`granmix.theory.tail_exponents`
    ("infinite" where there is no power-law tail).
    """
    from ..errors import ParameterError as _Refused
    from ..theory import (
        cooling_rate, existing_cooling_moments, relaxation_time, sonine_coefficients,
        tail_exponents,
    )

    arithmetic = "exact" if exact else "float"
    try:
        moments, first_missing, reason = existing_cooling_moments(model, order, arithmetic=arithmetic)
        rate = cooling_rate(model, arithmetic=arithmetic) * (model.exact().tau_c if exact else float(model.tau_c))
    except _Refused as error:
        if exact and "mpmath" in str(error):
            raise ParameterError(
                "--exact: the cooling rate of this mixture is irrational (a root of a polynomial "
                "of degree >= 2); run without --exact"
            ) from None
        raise
    rows = [list(row) for row in moments]
    highest = len(rows[0]) - 1
    masses = model.exact().masses if exact else model.as_float().masses
    d = model.dimension
    ratios = [m * row[2] / d for m, row in zip(masses, rows)]
    sonine = [sonine_coefficients(row, highest // 2, dimension=d)[2:] for row in rows]
    summary = {
        "parameters": model.exact().describe() if exact else model.as_float().describe(),
        "species": list(range(1, model.n_species + 1)),
        "temperatures": [_plain(t, exact) for t in ratios],
        "global_temperature": _plain(1, exact),
        **_moment_lists(rows, sonine, model, exact),
        # T_g ~ exp(-2t/tau); elastic collisions do not cool: "infinite" (JSON has no inf)
        "relaxation_time": _finite_or_name(relaxation_time(model)),
    }
    if model.n_species == 2:
        summary["temperature_ratio"] = _plain(ratios[0] / ratios[1], exact)
    summary["dimension"] = d
    summary["cooling_rate"] = _plain(rate, exact)
    summary["tail_exponents"] = [float(p) if math.isfinite(p) else "infinite"
                                 for p in tail_exponents(model)]
    if first_missing is not None:
        summary["missing_moments"] = {"from_order": first_missing, "reason": reason}
    return summary


def finite_size_summary(model, n_particles: int) -> dict:
    """The stationary temperatures of ``n_particles`` particles (``--particles``)."""
    from ..model import species_counts
    from ..theory import finite_size_temperatures

    if isinstance(n_particles, bool) or n_particles < 2:
        raise ParameterError(f"--particles {n_particles!r}: expected a number of particles >= 2")
    counts = species_counts(model.as_float().fractions, n_particles)
    return {"n_particles": n_particles, "counts": [int(n) for n in counts],
            "frame": "centre of mass" if model.as_float().bath.friction == 0 else "laboratory",
            "temperatures": [float(t) for t in finite_size_temperatures(model, counts)]}


def _table(model, summary: dict, order: int) -> str:
    lines = []
    p = summary["parameters"]
    cooling = "cooling_rate" in summary
    where = "" if model.dimension == 1 else f", d = {model.dimension}"
    if cooling:
        lines.append(f"granmix theory: {model.n_species} species{where}, no bath (free cooling): "
                     f"the homogeneous cooling state, scaled to T_g = 1, tau_c = {p['tau_c']}")
    else:
        lines.append(
            f"granmix theory: {model.n_species} species{where}, friction Gamma = {p['friction']}, "
            f"noise D = {p['noise']}, T_b = {model.bath_temperature:g}, tau_c = {p['tau_c']}"
        )
    header = ["", *[f"species {a + 1}" for a in range(model.n_species)]]
    rows = [
        ["mass m_a", *p["masses"]],
        ["fraction x_a", *p["fractions"]],
        ["T_a / T_g" if cooling else "temperature T_a", *summary["temperatures"]],
    ]
    finite = summary.get("finite_size")
    if finite is not None:
        rows.append([f"T_a at N = {finite['n_particles']}",
                     *[t if t == t else "n/a" for t in finite["temperatures"]]])
    moment = "<|v|^{}>" if model.dimension != 1 else "mu_{}"
    moments, sonine = summary["moments"], summary["sonine"]
    highest = moments["orders"][-1]
    for n in range(2, order + 1, 2):
        if n > highest:
            rows.append([moment.format(n), *["infinite" if cooling and _infinite(summary) else
                                             "does not exist"] * model.n_species])
            continue
        rows.append([moment.format(n), *[row[n] for row in moments["values"]]])
    for n in range(2, order // 2 + 1):
        if n > highest // 2:
            rows.append([f"a_{n}", *["does not exist"] * model.n_species])
            continue
        rows.append([f"a_{n}", *[row[n - 2] for row in sonine["values"]]])
    if cooling:
        rows.append(["tail exponent p_a", *summary["tail_exponents"]])
    text = [[str(c) if isinstance(c, str) else f"{c:.10g}" for c in row] for row in rows]
    widths = [max(len(r[i]) for r in [header, *text]) for i in range(len(header))]
    for row in [header, *text]:
        lines.append("  ".join(cell.ljust(w) if i == 0 else cell.rjust(w)
                               for i, (cell, w) in enumerate(zip(row, widths))))
    if cooling:
        lines.append(f"cooling rate Lambda tau_c = {summary['cooling_rate']} "
                     "(dT_g/dt = -Lambda T_g); moments at T_g = 1")
        if "missing_moments" in summary:
            missing = summary["missing_moments"]
            lines.append(f"moments of order >= {missing['from_order']}: {missing['reason']}")
    else:
        lines.append(f"global temperature T_g = {summary['global_temperature']}")
    if "temperature_ratio" in summary:
        lines.append(f"temperature ratio T1/T2 = {summary['temperature_ratio']}")
    if finite is not None:
        lines.append(f"T_a at N: exact for {finite['n_particles']} particles "
                     f"({', '.join(map(str, finite['counts']))} per species, "
                     f"{finite['frame']} frame; the rest is N -> infinity)")
    tau = summary["relaxation_time"]
    lines.append(f"temperature relaxation time tau = {tau:.6g}"
                 if not isinstance(tau, str) and math.isfinite(tau) else
                 "temperature relaxation time tau = inf")
    return "\n".join(lines)


def _infinite(summary: dict) -> bool:
    return "infinite" in summary.get("missing_moments", {}).get("reason", "")


def run(args: argparse.Namespace) -> int:
    config, model = model_from_args(args, hard_spheres=True)
    if model.is_hard_spheres:  # approximations only (granmix.theory.hard_spheres)
        from .hard_spheres import run_theory

        return run_theory(args, config, model)
    order = args.order if args.order is not None else config.get("theory", {}).get("order", 8)
    if isinstance(order, bool) or not isinstance(order, int) or order < 2 or order % 2:
        raise ParameterError(f"order = {order!r}: expected an even integer >= 2")
    exact = args.exact or config.get("theory", {}).get("arithmetic") == "exact"
    if exact and order > MAX_EXACT_ORDER:
        raise ParameterError(
            f"order = {order}: exact rational arithmetic takes minutes beyond order "
            f"{MAX_EXACT_ORDER} (its fractions grow to thousands of digits); use the float "
            "arithmetic (without --exact), or a lower order")
    limit = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(0)  # an exact fraction may well have more than 4300 digits
    try:
        summary = theory_summary(model, order, exact=exact)
        if args.particles is not None:
            summary["finite_size"] = finite_size_summary(model, args.particles)
        _check_finite(summary)
        text = json_text(summary) if args.json else _table(model, summary, order)
    finally:
        sys.set_int_max_str_digits(limit)
    print(text)
    return 0


#: the highest order --exact computes in reasonable time (128: about 25 s, 200: over 3 minutes)
MAX_EXACT_ORDER = 128


def _check_finite(summary: dict) -> None:
    """Refuse to print a result float64 could not hold (NaN or inf): say which."""
    for key in ("temperatures", "sonine"):
        for a, value in enumerate(summary[key]):
            values = value if isinstance(value, list) else [value]
            for k, x in enumerate(values):
                if isinstance(x, float) and not math.isfinite(x):
                    name = "T" if key == "temperatures" else f"a_{k + 1}"
                    raise ParameterError(
                        f"{name} of species {a + 1} = {x}: not representable in float64 for "
                        "these parameters; try --exact, or parameters nearer 1")
