"""One sweep point: its theory values and, on request, its simulation.

These functions run on Dask workers (or in the calling process): they take
plain data (a config mapping, an order, a seed) and return plain data (a
record of lists and numbers), so that what crosses a process or a network is
small and pickles without surprises. Every exception of a point is caught
and recorded, so one bad point never stops a sweep.
"""

from __future__ import annotations

import math
import sys
import time
import traceback
import warnings
from typing import Any, Mapping

import numpy as np

__all__ = [
    "THEORY_DIMS",
    "SIMULATION_VARIABLES",
    "evaluate_chunk",
    "evaluate_point",
    "theory_values",
]

#: Dimensions of the theory values beyond the sweep's own axes.
THEORY_DIMS: dict[str, tuple[str, ...]] = {
    "temperature": ("species",),
    "temperature_ratio": (),
    "global_temperature": (),
    "moment": ("species", "order"),
    "sonine": ("species", "sonine_order"),
    # simulated points only: the exact T_a of their N particles over their window
    "finite_size_temperature": ("species",),
    # freely cooling points only (no bath): Lambda tau_c and the HCS tail exponents p_a
    "cooling_rate": (),
    "tail_exponent": ("species",),
}

#: Stationary estimates taken from the simulation's Dataset (with ``_error``).
SIMULATION_VARIABLES = ("temperature", "temperature_ratio", "moment", "sonine")


def theory_values(model, order: int) -> dict[str, Any]:
    """Theory values of one model as lists: T_a, T1/T2, T_g, mu_2..mu_order, a_2..a_{order/2}.

    Moments from :func:`granmix.theory.stationary_moments` (paper Eqs. ``t``
    and the appendix, to any order, in ``d`` dimensions the even
    :math:`\\langle|\\mathbf v|^n\\rangle`), Sonine coefficients from Eq. ``an``.
    ``temperature_ratio`` is NaN unless the mixture is binary. A freely cooling
    model gives its homogeneous cooling state (:func:`cooling_values`).
    """
    if model.is_cooling:
        return cooling_values(model, order)
    from ..theory import (
        global_temperature,
        sonine_coefficients,
        stationary_moments,
        temperature_ratio,
        temperatures,
    )

    moments = stationary_moments(model, order)
    sonine = sonine_coefficients(moments, order // 2, dimension=model.dimension)
    ratio = float(temperature_ratio(model)) if model.n_species == 2 else math.nan
    return {
        "temperature": [float(t) for t in temperatures(model)],
        "temperature_ratio": ratio,
        "global_temperature": float(global_temperature(model)),
        "moment": moments[:, 2::2].tolist(),
        "sonine": sonine[:, 2:].tolist(),
        "order": list(range(2, order + 1, 2)),
        "sonine_order": list(range(2, order // 2 + 1)),
    }


def cooling_values(model, order: int) -> dict[str, Any]:
    """The homogeneous cooling state of a model without a bath, in the layout of :func:`theory_values`.

    ``temperature`` is :math:`T_a/T_g`, ``global_temperature`` 1, ``moment`` the
    moments at :math:`T_g = 1`, NaN from the first order that does not exist (the
    HCS's power-law tail; a warning names it), ``cooling_rate`` :math:`\\Lambda\\tau_c`
    (:math:`\\dot T_g = -\\Lambda T_g`) and ``tail_exponent`` the :math:`p_a`
    (inf without a power-law tail).
    """
    import warnings

    from ..theory import cooling_rate, existing_cooling_moments, sonine_coefficients, tail_exponents

    moments, first_missing, reason = existing_cooling_moments(model, order)
    highest = moments.shape[1] - 1
    d = model.dimension
    ratios = [float(m) * moments[a, 2] / d for a, m in enumerate(model.masses)]
    sonine = sonine_coefficients(moments, highest // 2, dimension=d)
    moment = np.full((model.n_species, order // 2), np.nan)
    moment[:, : highest // 2] = moments[:, 2::2]
    coefficients = np.full((model.n_species, order // 2 - 1), np.nan)
    coefficients[:, : highest // 2 - 1] = sonine[:, 2:]
    if first_missing is not None:
        warnings.warn(f"moments of order >= {first_missing} (NaN): {reason}", stacklevel=2)
    return {
        "temperature": ratios,
        "temperature_ratio": ratios[0] / ratios[1] if model.n_species == 2 else math.nan,
        "global_temperature": 1.0,
        "moment": moment.tolist(),
        "sonine": coefficients.tolist(),
        "order": list(range(2, order + 1, 2)),
        "sonine_order": list(range(2, order // 2 + 1)),
        "cooling_rate": float(cooling_rate(model) * float(model.tau_c)),
        "tail_exponent": [float(p) for p in tail_exponents(model)],
    }


def _variable(dataset, name: str) -> dict[str, Any] | None:
    if name not in dataset.variables:
        return None
    variable = dataset[name]
    coords = {}
    for dim in variable.dims:
        if dim in dataset.coords:
            coords[dim] = np.asarray(dataset.coords[dim].values).tolist()
    return {
        "dims": list(variable.dims),
        "values": np.asarray(variable.values, dtype=float).tolist(),
        "coords": coords,
    }


def simulation_estimates(dataset) -> dict[str, Any]:
    """The stationary estimates and their errors of a simulation's Dataset.

    Each entry is ``{"dims": [...], "values": nested lists, "coords": {dim:
    values}}`` so that the sweep keeps the simulation's own dimension names.
    """
    out = {}
    for name in SIMULATION_VARIABLES:
        for full in (name, f"{name}_error"):
            entry = _variable(dataset, full)
            if entry is not None:
                out[full] = entry
    return out


def run_simulation(model, settings_mapping: Mapping[str, Any], seed: int):
    """Run :func:`granmix.simulation.simulate` quietly with the point's seed."""
    from ..simulation import SimulationSettings, simulate
    from ..theory import relaxation_time

    mapping = {**dict(settings_mapping), "seed": seed}
    if "threads" not in mapping and _in_dask_worker():
        # Dask runs one task per worker thread already; replicas in threads
        # on top would oversubscribe the cores (results do not depend on it)
        mapping["threads"] = 1
    settings = SimulationSettings.from_mapping(mapping)
    return simulate(model, settings, relaxation_time=relaxation_time(model), progress=False)


def _dask_worker_address() -> str:
    """The address of the Dask worker running this, or "" outside Dask."""
    if "distributed" not in sys.modules:  # a worker has it imported; a serial run need not (0.5 s)
        return ""
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return ""


def _in_dask_worker() -> bool:
    return bool(_dask_worker_address())


def _error_message(error: BaseException) -> str:
    text = str(error).strip().splitlines()
    first = text[0] if text else ""
    name = type(error).__name__
    return f"{name}: {first}" if first else name


def evaluate_point(payload: Mapping[str, Any]) -> dict[str, Any]:
    """Evaluate one point; never raises (except for an interrupt).

    Parameters
    ----------
    payload : mapping
        ``index`` (int), ``config`` (a full config mapping), ``order`` (even
        int), ``simulate`` (bool), ``seed`` (int, the point's simulation seed).

    Returns
    -------
    dict
        ``index``, ``status`` ("ok" or "failed"), ``error`` ("" when ok: the
        exception's type and first line), ``wall_time`` and ``cpu_time``
        (s, of this process: a wall time well above the CPU time means the
        core was shared), ``theory``
        (see :func:`theory_values`, or None), ``simulation`` (see
        :func:`simulation_estimates`, or None), ``worker`` (the Dask worker's
        address, "" when run in the calling process); with ``keep_dataset`` in the
        payload also ``dataset``, the simulation's full Dataset; ``warnings``
        (the distinct messages of the warnings the point raised).
    """
    start = time.perf_counter()
    cpu_start = time.process_time()
    record: dict[str, Any] = {
        "index": int(payload["index"]),
        "status": "ok",
        "error": "",
        "theory": None,
        "simulation": None,
        "worker": _dask_worker_address(),
    }
    stages = ["model"]
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            # kept with the point: on a worker they would be lost, and here
            # they would break the progress bar
            warnings.simplefilter("always")
            _evaluate(payload, record, lambda name: stages.append(name))
    except Exception as error:  # a failing point is data, not a crash
        record["status"] = "failed"
        record["error"] = f"{stages[-1]}: {_error_message(error)}"
        record["traceback"] = traceback.format_exc(limit=8)
    record["warnings"] = _unique(str(w.message) for w in caught)
    record["wall_time"] = time.perf_counter() - start
    record["cpu_time"] = time.process_time() - cpu_start
    return record


def _unique(messages) -> list[str]:
    seen: list[str] = []
    for message in messages:
        if message not in seen:
            seen.append(message)
    return seen


def _evaluate(payload: Mapping[str, Any], record: dict[str, Any], stage) -> None:
    """Fill ``record`` in place; ``stage(name)`` names the step that may fail next."""
    from ..config import model_from_config
    from ..errors import GranmixError
    from ..simulation.run_file import finite_size_inputs
    from ..theory import finite_size_temperatures

    model = payload.get("model")
    if model is None:
        model = model_from_config(_model_sections(payload["config"]))
    if model.is_hard_spheres:
        _evaluate_hard_spheres(model, payload, record, stage)
        return
    if payload.get("theory", True):
        stage("theory")
        record["theory"] = theory_values(model, int(payload["order"]))
    if payload.get("simulate"):
        stage("simulation")
        settings = payload.get("settings")
        if settings is None:
            settings = (payload.get("config") or {}).get("simulation", {})
        dataset = run_simulation(model, settings, int(payload["seed"]))
        record["simulation"] = simulation_estimates(dataset)
        inputs = finite_size_inputs(dataset)
        if inputs is not None and record.get("theory") is not None:
            try:
                record["theory"]["finite_size_temperature"] = [
                    float(t) for t in finite_size_temperatures(model, **inputs)]
            except GranmixError:  # the point's simulation stands without it
                pass
        if payload.get("keep_dataset"):
            record["dataset"] = dataset


def _evaluate_hard_spheres(model, payload: Mapping[str, Any], record: dict[str, Any],
                           stage) -> None:
    """:func:`_evaluate` for the hard-sphere kernel (:mod:`granmix.sweep.hard_spheres`)."""
    from .hard_spheres import (hard_sphere_estimates, hard_sphere_theory_values,
                               run_hard_sphere_simulation)

    if payload.get("theory", True):
        stage("theory")
        values = hard_sphere_theory_values(model)
        record["theory_notes"] = values.pop("notes")
        record["theory"] = values
    if payload.get("simulate"):
        stage("simulation")
        settings = payload.get("settings")
        if settings is None:
            settings = (payload.get("config") or {}).get("simulation", {})
        dataset = run_hard_sphere_simulation(model, settings, int(payload["seed"]))
        record["simulation"] = {**simulation_estimates(dataset), **hard_sphere_estimates(dataset)}
        record["bound_scheme"] = str(dataset.attrs.get("bound_scheme", ""))
        if payload.get("keep_dataset"):
            record["dataset"] = dataset


def _model_sections(config: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in config.items() if k in ("mixture", "bath", "collisions")}


def evaluate_chunk(payloads: list[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Evaluate several points in one task (cheap theory points share the overhead)."""
    return [evaluate_point(payload) for payload in payloads]
