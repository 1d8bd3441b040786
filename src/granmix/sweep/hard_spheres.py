"""One sweep point of the hard-sphere kernel: its APPROXIMATE theory and its exact DSMC.

Hard spheres have no exact theory (:mod:`granmix.theory.hard_spheres`): every
theory value of a point carries the name of its approximation in its own name,
``<quantity>_maxwellian`` (the Maxwellian approximation, Garzó & Dufty 1999) or
``<quantity>_first_sonine`` (the first Sonine approximation, linearised in the
:math:`a_2`: van Noije & Ernst 1998, Garzó & Dufty 1999 for mixtures), with the
meanings of ``granmix theory --json`` for the same model
(``granmix.cli.hard_spheres.theory_summary``): in free cooling temperatures
are :math:`T_a/T` and rates those at :math:`T = 1`. An approximation the theory
refuses for a point (its equations have no solution) is NaN there, and the reason
is kept in the point's ``theory_notes``.

The simulation is ``granmix.simulation.hard_spheres.HardSphereRun``, its
settings the point's ``[simulation]`` mapped by
:func:`granmix.config.hard_sphere_settings_values` (durations ``t_equilibrate``,
``t_run`` and ``sample_every`` in collisions per particle), its seed the point's.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

__all__ = [
    "HARD_SPHERE_THEORY",
    "HARD_SPHERE_THEORY_DIMS",
    "HARD_SPHERE_SIMULATION_SCALARS",
    "HARD_SPHERE_SIMULATION_VARIABLES",
    "hard_sphere_estimates",
    "hard_sphere_theory_values",
    "run_hard_sphere_simulation",
]

MAXWELLIAN = "Maxwellian approximation (Garzó & Dufty, Phys. Rev. E 60, 5706 (1999))"
SONINE = ("first Sonine approximation, linearised in a_2 (van Noije & Ernst, Granular Matter "
          "1, 57 (1998); Garzó & Dufty 1999 and Montanero & Garzó 2002 for mixtures)")

#: Every theory value of a hard-sphere point: its dimensions beyond the sweep's axes,
#: its long name and units, and its approximation (the ``approximation`` attribute).
HARD_SPHERE_THEORY: Mapping[str, tuple[tuple[str, ...], str, str, str]] = {
    "temperature_maxwellian": (
        ("species",), "granular temperature T_a (free cooling: T_a / T)",
        "energy (free cooling: 1)", MAXWELLIAN),
    "temperature_first_sonine": (
        ("species",), "granular temperature T_a (free cooling: T_a / T)",
        "energy (free cooling: 1)", SONINE),
    "temperature_ratio_maxwellian": ((), "temperature ratio T_1/T_2", "1", MAXWELLIAN),
    "temperature_ratio_first_sonine": ((), "temperature ratio T_1/T_2", "1", SONINE),
    "sonine_a2_first_sonine": (
        ("species",), "Sonine coefficient a_2 = d/(d+2) <|v|^4>/<|v|^2>^2 - 1", "1", SONINE),
    "partial_cooling_rate_maxwellian": (
        ("species",), "partial cooling rate zeta_a, dT_a/dt|coll = -zeta_a T_a "
        "(free cooling: at T = 1)", "1/time", MAXWELLIAN),
    "collision_frequency_maxwellian": (
        (), "collisions per particle per unit time nu (free cooling: at T = 1)", "1/time",
        MAXWELLIAN),
    "collision_frequency_first_sonine": (
        (), "collisions per particle per unit time nu (free cooling: at T = 1; one species "
        "only: nu (1 - a_2/16))", "1/time", SONINE),
    "cooling_rate_maxwellian": (
        (), "cooling rate Lambda tau_c = zeta / nu of the homogeneous cooling state "
        "(tau_c = 1/nu)", "1", MAXWELLIAN),
    "cooling_rate_first_sonine": (
        (), "cooling rate Lambda tau_c = zeta / nu of the homogeneous cooling state "
        "(tau_c = 1/nu; a mixture's nu Maxwellian)", "1", SONINE),
    "reduced_cooling_rate_maxwellian": (
        (), "zeta / (n chi sqrt(T)) of the homogeneous cooling state", "1", MAXWELLIAN),
    "reduced_cooling_rate_first_sonine": (
        (), "zeta / (n chi sqrt(T)) of the homogeneous cooling state", "1", SONINE),
}

#: The dimensions of each theory value (as :data:`granmix.sweep.evaluate.THEORY_DIMS`).
HARD_SPHERE_THEORY_DIMS: dict[str, tuple[str, ...]] = {
    name: entry[0] for name, entry in HARD_SPHERE_THEORY.items()}

#: Run-file variables of a hard-sphere run kept per point beside the Maxwell
#: kernel's (:data:`granmix.sweep.evaluate.SIMULATION_VARIABLES`), with ``_error``.
HARD_SPHERE_SIMULATION_VARIABLES = ("collision_frequency", "cooling_rate",
                                    "reduced_cooling_rate", "reduced_collision_frequency")
#: Run-file attributes kept per point (``sim_<name>``, no error): the thinning's
#: acceptance (collisions per candidate) and violation rate (violations per collision).
HARD_SPHERE_SIMULATION_SCALARS = {
    "acceptance_rate": "accepted collisions per candidate of the thinning",
    "violation_rate": "bound violations per accepted collision",
    "violations": "bound violations",
    "n_collisions": "accepted collisions while measuring",
}


def _attempt(notes: list[str], name: str, compute: Callable[[], Any]):
    """``compute()``, or None with the reason in ``notes`` where the theory refuses it."""
    from ..errors import GranmixError

    try:
        return compute()
    except (GranmixError, ArithmeticError, ValueError) as error:  # LinAlgError is a ValueError
        text = str(error).strip().splitlines()
        notes.append(f"{name}: {text[0] if text else type(error).__name__}")
        return None


def hard_sphere_theory_values(model) -> dict[str, Any]:
    """The approximate theory of one hard-sphere model, in the layout of a point's record.

    Returns ``{name: value}`` for the names of :data:`HARD_SPHERE_THEORY` that apply
    (the ratios for binary mixtures, the cooling rates in free cooling), NaN where the
    approximation has no solution, and ``notes``: the reasons.
    """
    import numpy as np

    from ..theory import hard_spheres as hs

    m = model.as_float()
    S = m.n_species
    x = np.array(m.fractions)
    notes: list[str] = []
    nan = [math.nan] * S
    out: dict[str, Any] = {}

    t_max = _attempt(notes, "temperature_maxwellian", lambda: hs.maxwellian_temperatures(m))
    t_son = _attempt(notes, "temperature_first_sonine", lambda: hs.sonine_temperatures(m))
    out["temperature_maxwellian"] = nan if t_max is None else [float(t) for t in t_max]
    out["temperature_first_sonine"] = nan if t_son is None else [float(t) for t in t_son]
    if S == 2:
        out["temperature_ratio_maxwellian"] = (
            math.nan if t_max is None else float(t_max[0] / t_max[1]))
        out["temperature_ratio_first_sonine"] = (
            math.nan if t_son is None else float(t_son[0] / t_son[1]))
    # a_2: one species van Noije & Ernst's closed form, a mixture at its own Sonine T_a
    # (a mixture's at the Sonine temperatures, its default: solved once, above)
    a2 = None if S > 1 and t_son is None else _attempt(
        notes, "sonine_a2_first_sonine",
        lambda: [hs.sonine_a2(m)] if S == 1 else list(hs.sonine_mixture_a2(m, t_son)))
    out["sonine_a2_first_sonine"] = nan if a2 is None else [float(a) for a in a2]
    nu_max = None
    if t_max is not None:
        zeta_a = _attempt(notes, "partial_cooling_rate_maxwellian",
                          lambda: hs.cooling_rates(m, t_max))
        out["partial_cooling_rate_maxwellian"] = (
            nan if zeta_a is None else [float(z) for z in zeta_a])
        nu_a = _attempt(notes, "collision_frequency_maxwellian",
                        lambda: hs.collision_frequencies(m, t_max).sum(axis=1))
        nu_max = None if nu_a is None else float(np.dot(x, nu_a))
    else:
        out["partial_cooling_rate_maxwellian"] = nan
    out["collision_frequency_maxwellian"] = math.nan if nu_max is None else nu_max
    # nu (1 - a_2/16) for one species (hs.sonine_collision_integrals); a mixture's nu has
    # no a_2 correction in this version
    nu_son = math.nan
    if S == 1:
        if nu_max is not None and a2 is not None:
            nu_son = nu_max * (1 - a2[0] / 16)
        out["collision_frequency_first_sonine"] = nu_son
    if m.is_cooling:
        n_chi = m.collisions.density * m.collisions.contact_value
        z_max = _attempt(notes, "reduced_cooling_rate_maxwellian",
                         lambda: hs.hcs_cooling_rate(m, 1.0, sonine=False))
        if S == 1:
            z_son = _attempt(notes, "reduced_cooling_rate_first_sonine",
                             lambda: hs.hcs_cooling_rate(m, 1.0))
        else:  # hs.hcs_cooling_rate(m, 1.0), from the Sonine T_a / T and a_2 solved above
            z_son = None if t_son is None or a2 is None else float(
                np.dot(x, hs.sonine_cooling_rates(m, t_son, np.array(a2)) * t_son))
        # zeta / nu as theory --json: a mixture's nu Maxwellian in the Sonine value too
        nu_for_sonine = nu_son if S == 1 else nu_max
        out["reduced_cooling_rate_maxwellian"] = math.nan if z_max is None else z_max / n_chi
        out["reduced_cooling_rate_first_sonine"] = math.nan if z_son is None else z_son / n_chi
        out["cooling_rate_maxwellian"] = (math.nan if z_max is None or nu_max is None
                                          else z_max / nu_max)
        out["cooling_rate_first_sonine"] = (
            math.nan if z_son is None or nu_for_sonine is None or math.isnan(nu_for_sonine)
            else z_son / nu_for_sonine)
    out["notes"] = notes
    return out


def run_hard_sphere_simulation(model, settings_mapping: Mapping[str, Any], seed: int):
    """The run file (:class:`xarray.Dataset`) of one ``HardSphereRun`` with the point's seed."""
    from ..config import hard_sphere_settings_values
    from ..simulation.hard_spheres import HardSphereRun, HardSphereSettings

    values = hard_sphere_settings_values({**dict(settings_mapping), "seed": seed})
    result = HardSphereRun(model, HardSphereSettings(**values)).drive()
    return result.dataset()


def hard_sphere_estimates(dataset) -> dict[str, Any]:
    """The hard-sphere run's own estimates (beside
    :func:`~granmix.sweep.evaluate.simulation_estimates`).

    The rates of :data:`HARD_SPHERE_SIMULATION_VARIABLES` (with ``_error``) and the
    thinning's counts of :data:`HARD_SPHERE_SIMULATION_SCALARS`, in the same
    ``{"dims", "values", "coords"}`` layout.
    """
    out: dict[str, Any] = {}
    for name in HARD_SPHERE_SIMULATION_VARIABLES:
        for full in (name, f"{name}_error"):
            if full in dataset.variables:
                out[full] = {"dims": [], "values": float(dataset[full].values), "coords": {}}
    for name in HARD_SPHERE_SIMULATION_SCALARS:
        if name in dataset.attrs:
            out[name] = {"dims": [], "values": float(dataset.attrs[name]), "coords": {}}
    return out
