"""The hard-sphere kernel on the command line: ``theory``, ``simulate`` and ``show``.

Hard spheres have no exact theory: every theoretical number here comes from
:mod:`granmix.theory.hard_spheres` and carries the name of its approximation
("Maxwellian approximation", "first Sonine approximation") in the table and in
the JSON. The simulation is :class:`granmix.simulation.hard_spheres.HardSphereRun`;
its run file is :func:`granmix.simulation.run_file.hard_sphere_dataset`.

The ``[simulation]`` keys of a Maxwell run mean the same here where the scheme
has them (``n_particles``, ``seed``, ``batches``, ``moments_order``,
``checkpoint_every``, ``scheme = "exact"``, ``initial_temperatures`` when all
equal); the durations ``t_equilibrate``, ``t_run`` and ``sample_every`` count
collisions per particle (the kernel has no fixed collision time tau_c: its rate
follows the temperature). Keys the scheme has no use for are refused in one line.
"""

from __future__ import annotations

import math
import signal
import sys
from pathlib import Path
from typing import Any

from ..errors import GranmixError, ParameterError
from .common import json_text, report_finished_run, resume_command, simulation_flag

#: printed, and sent in the JSON, wherever the approximate theory appears
NO_EXACT_THEORY = ("hard spheres have no exact kinetic theory: every theoretical number "
                   "here is an approximation, and says which")

MAXWELLIAN = "Maxwellian approximation"
SONINE = "first Sonine approximation"

# --------------------------------------------------------------------------
# the approximate theory
# --------------------------------------------------------------------------


def _sonine_a2(model) -> tuple[list | None, str | None]:
    """a_2 per species and its label, or (None, why not)."""
    from ..theory import hard_spheres as hs

    try:
        value = hs.sonine_a2(model) if model.n_species == 1 else hs.sonine_mixture_a2(model)
    except ParameterError as error:
        return None, str(error)
    values = [float(x) for x in (value if hasattr(value, "__len__") else [value])]
    return values, SONINE


def _sonine_temperatures(model):
    """The temperatures of the first Sonine approximation (a_2-corrected rates), or None
    where it has no solution."""
    from ..theory import hard_spheres as hs

    try:
        return [float(t) for t in hs.sonine_temperatures(model)]
    except ParameterError:
        return None


def theory_summary(model) -> dict[str, Any]:
    """The approximate theory of a hard-sphere model as JSON-ready values.

    Every quantity is ``{"value" or "values": ..., "approximation": label}``;
    in free cooling the temperatures are :math:`T_a/T` and the rates those at
    :math:`T = 1` (``zeta`` and ``nu`` grow as :math:`\\sqrt T`).
    """
    import numpy as np

    from ..theory import hard_spheres as hs

    m = model.as_float()
    d = m.dimension
    x = np.array(m.fractions)
    temperatures = hs.maxwellian_temperatures(m)  # T_a / T in free cooling
    zeta_a = hs.cooling_rates(m, temperatures)
    nu_ab = hs.collision_frequencies(m, temperatures)
    nu_a = nu_ab.sum(axis=1)
    a2, a2_label = _sonine_a2(m)
    sonine_t = _sonine_temperatures(m)
    one = m.n_species == 1
    nu = float(np.dot(x, nu_a))
    nu_label = MAXWELLIAN
    if one and a2 is not None:  # nu (1 - a_2/16): hs.sonine_collision_integrals
        nu *= 1 - a2[0] / 16
        nu_label = SONINE
    out: dict[str, Any] = {
        "kernel": "hard_spheres",
        "approximate": True,
        "note": NO_EXACT_THEORY,
        "parameters": m.describe(),
        "species": list(range(1, m.n_species + 1)),
        "dimension": d,
        "state": ("homogeneous cooling state, scaled to T = sum_a x_a T_a = 1" if m.is_cooling
                  else "stationary, white noise" if m.bath.friction == 0
                  else "stationary, Ornstein-Uhlenbeck bath"),
        "temperatures": {"values": [float(t) for t in temperatures],
                         "approximation": MAXWELLIAN,
                         "definition": "T_a / T" if m.is_cooling else "T_a (energy)"},
        "temperatures_first_sonine": {"values": sonine_t, "approximation": SONINE,
                                      "definition": "T_a / T" if m.is_cooling
                                      else "T_a (energy)"},
        "partial_cooling_rates": {"values": [float(z) for z in zeta_a],
                                  "approximation": MAXWELLIAN,
                                  "definition": "zeta_a, dT_a/dt|coll = -zeta_a T_a (1/time"
                                                + (", at T = 1)" if m.is_cooling else ")")},
        "collision_frequency": {"value": nu, "approximation": nu_label,
                                # one species: its own nu, with the a_2 correction if any
                                "per_species": [nu] if one else [float(v) for v in nu_a],
                                "per_species_approximation": nu_label if one else MAXWELLIAN,
                                "definition": "nu, collisions per particle per unit time"
                                              + (" at T = 1" if m.is_cooling else "")},
        "sonine_a2": ({"values": a2, "approximation": a2_label} if a2 is not None
                      else {"values": None, "approximation": None, "missing": a2_label}),
    }
    if sonine_t is None:
        del out["temperatures_first_sonine"]
    if m.n_species == 2:
        out["temperature_ratio"] = {"value": float(temperatures[0] / temperatures[1]),
                                    "approximation": MAXWELLIAN}
        if sonine_t is not None:
            out["temperature_ratio_first_sonine"] = {"value": sonine_t[0] / sonine_t[1],
                                                     "approximation": SONINE}
    if m.is_cooling:
        n_chi = m.collisions.density * m.collisions.contact_value
        zeta = hs.hcs_cooling_rate(m, 1.0)  # with the a_2 corrections
        zeta_max = hs.hcs_cooling_rate(m, 1.0, sonine=False)
        # a mixture's nu has no a_2 correction here: zeta / nu is first Sonine in zeta only
        # (zeta / (n chi) and t_0 = 2 / zeta hold no nu)
        label = SONINE if one else f"{SONINE} (zeta; nu {MAXWELLIAN})"
        out["cooling_rate"] = {"value": zeta / nu, "approximation": label,
                               "maxwellian": zeta_max / float(np.dot(x, nu_a)),
                               "definition": "Lambda tau_c = zeta / nu (tau_c = 1/nu, the mean "
                                             "time between collisions of a particle)"}
        out["reduced_cooling_rate"] = {"value": zeta / n_chi, "approximation": SONINE,
                                       "maxwellian": zeta_max / n_chi,
                                       "definition": "zeta / (n chi sqrt(T))"}
        out["reduced_collision_frequency"] = {"value": nu / n_chi, "approximation": nu_label,
                                              "definition": "nu / (n chi sqrt(T))"}
        out["haff"] = {"law": "T(t) = T(0) / (1 + t / t_0)^2, t_0 = 2 / zeta(T(0))",
                       # elastic spheres do not cool: t_0 is infinite
                       "t_0_at_unit_temperature": 2 / zeta if zeta > 0 else math.inf,
                       "approximation": SONINE,
                       "definition": "t_0 at T(0) = 1 (t_0 scales as 1/sqrt(T(0)))"}
    return out


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.10g}"


def theory_table(summary: dict[str, Any]) -> str:
    """The human form of :func:`theory_summary` (``granmix theory`` for hard spheres)."""
    p = summary["parameters"]
    c = p["collisions"]
    S = len(summary["species"])
    cooling = "cooling_rate" in summary
    lines = [
        f"granmix theory: inelastic hard spheres, {S} species, d = {summary['dimension']}, "
        f"density n = {c['density']:g}, contact value chi = {c['contact_value']:g}; "
        + ("no bath (free cooling): the homogeneous cooling state, scaled to T = 1" if cooling
           else f"friction Gamma = {p['friction']:g}, noise D = {p['noise']:g}"),
        f"APPROXIMATE: {NO_EXACT_THEORY}",
    ]
    header = ["", *[f"species {a}" for a in summary["species"]], "approximation"]
    t = summary["temperatures"]
    rows = [
        ["mass m_a", *map(_fmt, p["masses"]), ""],
        ["fraction x_a", *map(_fmt, p["fractions"]), ""],
        ["diameter sigma_a", *map(_fmt, c["diameters"]), ""],
        ["T_a / T" if cooling else "temperature T_a", *map(_fmt, t["values"]),
         t["approximation"]],
        *([["T_a / T" if cooling else "temperature T_a",
            *map(_fmt, summary["temperatures_first_sonine"]["values"]), SONINE]]
          if "temperatures_first_sonine" in summary else []),
        ["cooling rate zeta_a" + (" (T = 1)" if cooling else ""),
         *map(_fmt, summary["partial_cooling_rates"]["values"]), MAXWELLIAN],
        ["collisions nu_a" + (" (T = 1)" if cooling else ""),
         *map(_fmt, summary["collision_frequency"]["per_species"]),
         summary["collision_frequency"]["per_species_approximation"]],
    ]
    a2 = summary["sonine_a2"]
    rows.append(["a_2", *(map(_fmt, a2["values"]) if a2["values"] is not None
                          else ["n/a"] * S),
                 a2["approximation"] or "no approximation in this version"])
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    for row in [header, *rows]:
        lines.append("  ".join(cell.ljust(w) if i in (0, len(row) - 1) else cell.rjust(w)
                               for i, (cell, w) in enumerate(zip(row, widths))).rstrip())
    if a2["values"] is None:
        lines.append(f"a_2: {a2['missing']}")
    if "temperature_ratio" in summary:
        r = summary["temperature_ratio"]
        lines.append(f"temperature ratio T1/T2 = {_fmt(r['value'])} ({r['approximation']})")
        if "temperature_ratio_first_sonine" in summary:
            r = summary["temperature_ratio_first_sonine"]
            lines.append(f"temperature ratio T1/T2 = {_fmt(r['value'])} ({r['approximation']})")
    nu = summary["collision_frequency"]
    lines.append(f"collision frequency nu = {_fmt(nu['value'])} per particle per unit time"
                 + (" at T = 1" if cooling else "") + f" ({nu['approximation']})")
    if cooling:
        rate, reduced, haff = (summary[k] for k in ("cooling_rate", "reduced_cooling_rate",
                                                     "haff"))
        extra = (f"; {MAXWELLIAN}: {_fmt(rate['maxwellian'])}"
                 if rate["approximation"] != MAXWELLIAN else "")
        lines.append(f"cooling rate Lambda tau_c = zeta / nu = {_fmt(rate['value'])} "
                     f"({rate['approximation']}{extra})")
        extra = (f"; {MAXWELLIAN}: {_fmt(reduced['maxwellian'])}"
                 if reduced["approximation"] != MAXWELLIAN else "")
        lines.append(f"zeta / (n chi sqrt(T)) = {_fmt(reduced['value'])} "
                     f"({reduced['approximation']}{extra})")
        lines.append(f"Haff's law T(t) = T(0) / (1 + t/t_0)^2: t_0 = 2 / zeta(T(0)) = "
                     f"{_fmt(haff['t_0_at_unit_temperature'])} at T(0) = 1, scaling as "
                     f"1/sqrt(T(0)) ({haff['approximation']})")
    return "\n".join(lines)


def run_theory(args, config, model) -> int:
    """``granmix theory`` for a hard-sphere model."""
    section = config.get("theory", {})
    for flag, given in (("--exact", args.exact), ("--particles", args.particles is not None),
                        ("--order", args.order is not None),
                        *((f"[theory] {key}", True) for key in section)):
        if given:
            raise ParameterError(
                f"{flag}: the hard-sphere theory has no moment hierarchy to solve (it is "
                "approximate, in floats); leave it out")
    summary = theory_summary(model)
    print(json_text(summary) if args.json else theory_table(summary))
    return 0


# --------------------------------------------------------------------------
# the settings of a run
# --------------------------------------------------------------------------
def settings_from_config(config: dict[str, Any]):
    """The :class:`~granmix.simulation.hard_spheres.HardSphereSettings` of a config's
    ``[simulation]`` (flags applied), refusing the keys the scheme has no use for
    (:func:`granmix.config.hard_sphere_settings_values`)."""
    from ..config import hard_sphere_settings_values
    from ..simulation.hard_spheres import HardSphereSettings

    values = hard_sphere_settings_values(
        config.get("simulation", {}),
        where=lambda key, value: f"[simulation] {key} = {value!r} ({simulation_flag(key)})")
    try:
        return HardSphereSettings(**values)
    except ParameterError as error:
        raise ParameterError(_named_as_in_the_config(str(error))) from None


def _named_as_in_the_config(message: str) -> str:
    """A ``HardSphereSettings`` message with its setting named by its ``[simulation]`` key,
    as the user wrote it (``run`` is ``t_run``, ``equilibrate`` ``t_equilibrate``)."""
    from ..config import HARD_SPHERE_SETTINGS

    for key, name in HARD_SPHERE_SETTINGS.items():
        if key != name and message.startswith(f"{name} = "):
            return key + message[len(name):].replace(f"({name} / ", f"({key} / ")
    return message


# --------------------------------------------------------------------------
# the run file against the approximations
# --------------------------------------------------------------------------
def run_summary(ds) -> dict[str, Any]:
    """JSON-ready estimates of a hard-sphere run file, with the approximate theory.

    Measured values are ``[estimate, error]``; ``"theory"`` is :func:`theory_summary`
    of the run's model; ``"deviation"`` holds ``(measured - approximation) / error``
    for each quantity that has an approximation.
    """
    from ..simulation.run_file import model_of

    pair = lambda value, error: [float(value), float(error)]  # noqa: E731
    S = ds.sizes["species"]
    out: dict[str, Any] = {
        "kernel": "hard_spheres",
        "species": [int(a) for a in ds.species.values],
        "temperatures": [pair(ds.temperature[a], ds.temperature_error[a]) for a in range(S)],
        "moments": {"orders": [int(n) for n in ds.order.values],
                    "values": [[pair(ds.moment[a, k], ds.moment_error[a, k])
                                for k in range(ds.sizes["order"])] for a in range(S)]},
        "sonine": {"orders": [int(n) for n in ds.sonine_order.values],
                   "values": [[pair(ds.sonine[a, k], ds.sonine_error[a, k])
                               for k in range(ds.sizes["sonine_order"])] for a in range(S)]},
    }
    for name in ("temperature_ratio", "collision_frequency", "cooling_rate",
                 "reduced_cooling_rate", "reduced_collision_frequency"):
        if name in ds:
            out[name] = pair(ds[name], ds[f"{name}_error"])
    model = model_of(ds)
    try:
        theory = theory_summary(model)
    except ParameterError as error:  # the approximation's equations have no solution
        theory = {"error": str(error), "note": NO_EXACT_THEORY}
    out["theory"] = theory
    out["deviation"] = _deviations(out, theory)
    out["run"] = {key: _plain(ds.attrs[key]) for key in (
        "scheme", "seed", "n_particles", "collisions_equilibrate", "collisions_run_measured",
        "physical_time", "log_physical_time", "n_collisions", "candidates", "violations", "acceptance_rate",
        "violation_rate", "bound_scheme", "bound_factor", "wall_time", "n_batches",
        "error_method", "frame", "complete") if key in ds.attrs}
    return out


def _plain(value):
    try:
        return value.item()
    except AttributeError:
        return value


def _z(measured, theory) -> float | None:
    """(value - theory) / error, or None where there is none: no theory, a value that does
    not exist, or an exact identity (error 0 and the theory's value, e.g. one species'
    T_a / T = 1, an elastic gas' zeta / nu = 0), which deviates by nothing."""
    if theory is None or measured is None:
        return None
    value, error = measured
    if not (math.isfinite(value) and math.isfinite(theory)):
        return None
    if error > 0:
        return (value - theory) / error
    if math.isclose(value, theory, rel_tol=1e-12, abs_tol=1e-15):
        return None
    return math.inf  # a value without spread that is not the theory's: keep it visible


def _deviations(measured: dict, theory: dict) -> dict[str, Any]:
    """(measured - approximation) / error per quantity with an approximation."""
    if "error" in theory:
        return {}
    out: dict[str, Any] = {
        "temperatures": [_z(m, t) for m, t in zip(measured["temperatures"],
                                                   theory["temperatures"]["values"])]}
    a2 = theory["sonine_a2"]["values"]
    if a2 is not None and measured["sonine"]["orders"][:1] == [2]:
        out["sonine_a2"] = [_z(row[0], t) for row, t in zip(measured["sonine"]["values"], a2)]
    if "temperatures_first_sonine" in theory:
        out["temperatures_first_sonine"] = [
            _z(m, t) for m, t in zip(measured["temperatures"],
                                     theory["temperatures_first_sonine"]["values"])]
    if "temperature_ratio" in measured and "temperature_ratio_first_sonine" in theory:
        out["temperature_ratio_first_sonine"] = _z(
            measured["temperature_ratio"], theory["temperature_ratio_first_sonine"]["value"])
    for name in ("temperature_ratio", "collision_frequency", "cooling_rate",
                 "reduced_cooling_rate", "reduced_collision_frequency"):
        if name in measured and name in theory:
            out[name] = _z(measured[name], theory[name]["value"])
    return out


def _cell(measured, theory=None, label: str = "") -> list[str]:
    value, error = measured
    text = "n/a" if not math.isfinite(value) else f"{value:.6g} +- {error:.2g}"
    if theory is None:
        return [text, "", "", ""]
    z = _z(measured, theory)
    # + 0.0: an elastic gas' a_2 = -0.0 is printed 0
    return [text, f"{theory + 0.0:.6g}", "" if z is None else f"{z:+.1f}", label]


def run_table(ds) -> str:
    """The summary printed by ``granmix show`` (and ``simulate``) for a hard-sphere run."""
    info = run_summary(ds)
    theory = info["theory"] if "error" not in info["theory"] else None
    run = info["run"]
    lines = [
        f"granmix simulation: inelastic hard spheres, scheme exact (thinning), "
        f"N = {run.get('n_particles')}, seed {run.get('seed')}, measured "
        f"{run.get('collisions_run_measured'):.6g} collisions per particle after "
        f"{run.get('collisions_equilibrate'):.6g}, {run.get('n_collisions')} collisions in "
        f"{run.get('wall_time'):.3g} s, {run.get('n_batches')} batches"
        + ("" if run.get("complete", 1) else " (PARTIAL)"),
        f"bound: acceptance {run.get('acceptance_rate'):.3g} collisions per candidate, "
        f"{run.get('violations')} violations ({run.get('violation_rate'):.2g} per collision)",
    ]
    rows = [["", "species", "simulation", "approx. theory", "z", "approximation"]]
    cooling = "cooling_rate" in info
    S = len(info["species"])
    sonine_t = (theory or {}).get("temperatures_first_sonine")
    for a in range(S):
        rows.append(["T_a / T" if cooling else "T_a", str(a + 1), *_cell(
            info["temperatures"][a], theory["temperatures"]["values"][a] if theory else None,
            MAXWELLIAN)])
        if sonine_t is not None:
            rows.append(["T_a / T" if cooling else "T_a", str(a + 1), *_cell(
                info["temperatures"][a], sonine_t["values"][a], SONINE)])
    if "temperature_ratio" in info:
        rows.append(["T1/T2", "", *_cell(
            info["temperature_ratio"],
            theory["temperature_ratio"]["value"] if theory else None, MAXWELLIAN)])
        if theory and "temperature_ratio_first_sonine" in theory:
            rows.append(["T1/T2", "", *_cell(
                info["temperature_ratio"], theory["temperature_ratio_first_sonine"]["value"],
                SONINE)])
    a2 = theory["sonine_a2"] if theory else {"values": None}
    for k, n in enumerate(info["sonine"]["orders"]):
        for a in range(S):
            t = a2["values"][a] if (n == 2 and a2["values"] is not None) else None
            rows.append([f"a_{n}", str(a + 1), *_cell(info["sonine"]["values"][a][k], t,
                                                      a2.get("approximation") or "")])
    for k, n in enumerate(info["moments"]["orders"]):
        for a in range(S):
            rows.append([f"<|v|^{n}>", str(a + 1), *_cell(info["moments"]["values"][a][k])])
    labels = {"collision_frequency": "nu", "cooling_rate": "zeta / nu",
              "reduced_cooling_rate": "zeta/(n chi sqrt T)",
              "reduced_collision_frequency": "nu/(n chi sqrt T)"}
    for name, label in labels.items():
        if name in info:
            t = theory.get(name) if theory else None
            rows.append([label, "", *_cell(info[name], t["value"] if t else None,
                                           t["approximation"] if t else "")])
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for row in rows:
        lines.append("  ".join(cell.ljust(w) if i in (0, 1, 5) else cell.rjust(w)
                               for i, (cell, w) in enumerate(zip(row, widths))).rstrip())
    if theory is None:
        lines.append(f"approximate theory: {info['theory']['error']}")
    lines.append("z = (simulation - approximation) / error: the measured deviation of the "
                 f"APPROXIMATE theory in the run's standard errors ({NO_EXACT_THEORY}); "
                 f"errors: {run.get('error_method')}")
    lines.append("approximate theory: N -> infinity (N particles collide at (N_b - delta_ab) / "
                 "(x_b N) times its rates: for like pairs, 1/N fewer)")
    if cooling:
        lines.append("free cooling: velocities scaled by sqrt(T(t)) (T_a / T, moments at T = 1); "
                     "tau_c = 1/nu, the measured mean time between collisions")
    return "\n".join(lines)


# --------------------------------------------------------------------------
# granmix simulate
# --------------------------------------------------------------------------
def run_simulate(args, received: list[int], out: Path | None, checkpoint: Path | None,
                 partial: Path | None, config=None, model=None) -> int:
    """``granmix simulate`` for a hard-sphere model (or ``--resume`` of its checkpoint)."""
    from ..simulation.driver import catching_signals
    from ..simulation.hard_spheres import HardSphereRun

    if args.resume is not None:
        settings = settings_from_config(config) if config is not None else None
        run = HardSphereRun.from_checkpoint(args.resume, model, settings)
        if config is None:  # a resumed run keeps its settings; how often it saves may change
            from ..config import SIMULATION_SCHEMA

            for key in SIMULATION_SCHEMA:
                value = getattr(args, f"simulation_{key}", None)
                if value is not None and key != "checkpoint_every":
                    raise ParameterError(
                        f"{simulation_flag(key)} {value}: a resumed run keeps the settings of "
                        "its checkpoint; only --checkpoint-every may change")
            every = getattr(args, "simulation_checkpoint_every", None)
            if every is not None:
                import dataclasses

                run.settings = dataclasses.replace(run.settings, checkpoint_every=float(every))
    else:
        run = HardSphereRun(model, settings_from_config(config))
    with catching_signals(received):
        return _drive_and_write(args, received, run, out, checkpoint, partial)


def _drive_and_write(args, received, run, out, checkpoint, partial) -> int:
    from ..io import one_line, write_netcdf
    from ..simulation.hard_spheres import HardSphereInterrupted

    if not args.quiet:
        s = run.settings
        print(f"granmix simulate: inelastic hard spheres, exact (thinning), N = {s.n_particles}, "
              f"{run.equilibration_length:.6g} + {s.run:.6g} collisions per particle, "
              f"checkpoint {checkpoint or 'none (no --out)'}", file=sys.stderr, flush=True)
    try:
        result = run.drive(progress=not args.quiet, checkpoint=checkpoint, received=received)
    except HardSphereInterrupted as stop:
        name = signal.Signals(stop.signal_number).name
        saved = ""
        if partial is not None and stop.partial is not None:
            try:
                write_netcdf(stop.partial.dataset(), partial, force=True)  # checked before
                saved = f"; measured so far: {partial}"
            except Exception as error:  # the checkpoint holds it all the same
                saved = f"; the partial result was not written ({one_line(error)})"
        elif partial is not None:
            saved = (" (still equilibrating: nothing measured yet)" if run.phase == "equilibrate"
                     else " (fewer than two snapshots: nothing measured yet)")
        where = (f"at {run.progress:.6g} of {run.total:.6g} collisions per particle")
        if stop.checkpoint is None:
            print(f"granmix: {name} {where}: stopped, nothing saved (no --out, no "
                  "--checkpoint)", file=sys.stderr, flush=True)
            return 128 + stop.signal_number
        print(f"granmix: {name} {where}: checkpoint saved to {stop.checkpoint}{saved}",
              file=sys.stderr)
        print(f"granmix: resume with: {resume_command(args, stop.checkpoint)}",
              file=sys.stderr, flush=True)
        return 128 + stop.signal_number
    return report_finished_run(result.dataset(), out, args=args, save=run.save,
                               checkpoint=checkpoint, partial=partial, summary=run_summary,
                               table=run_table)


def is_hard_sphere_checkpoint(path) -> bool:
    """Whether ``path`` is a checkpoint of a hard-sphere run (False for anything else)."""
    from ..simulation.checkpoint import read

    try:
        meta, _ = read(path)
    except GranmixError:
        return False
    return meta.get("kind") == "hard_spheres"
