"""The records of a sweep as one labelled :class:`xarray.Dataset`.

Dimensions: the sweep's axes (in the order of the file; ``point`` for a
zipped sweep), then ``species`` (1 .. S, the paper's numbering), ``order``
(moment orders n = 2, 4, ..) and ``sonine_order`` (n = 2 .. K of a_n) where
they apply; the simulation's estimates keep the dimension names of the
simulation's own Dataset.

Variables: ``theory_<name>`` for the exact theory, ``sim_<name>`` and
``sim_<name>_error`` for the simulation's stationary estimates and their
standard errors, and per point ``status`` ("ok", "failed", or "missing" for
a point not computed), ``error`` (the message of a failed point), ``warnings`` (what the point
warned about, e.g. simulation batches shorter than the relaxation time),
``wall_time`` and ``cpu_time`` (seconds) and ``point_index`` (the index that seeds it).

A hard-sphere sweep (attribute ``kernel = "hard_spheres"``) has no exact theory:
its ``theory_<name>`` are the approximations of
:data:`granmix.sweep.hard_spheres.HARD_SPHERE_THEORY`, each named for its
approximation (``_maxwellian``, ``_first_sonine``) and with an ``approximation``
attribute, the per-point ``theory_notes`` (why one is NaN), and beside the
simulated estimates ``sim_acceptance_rate``, ``sim_violation_rate``,
``sim_violations`` and ``sim_n_collisions``; its attributes ``theory`` (that the
theory is approximate), ``bound_scheme`` and ``durations_unit`` (collisions per
particle).
"""

from __future__ import annotations

import json
from typing import Any, Mapping

import numpy as np

from .. import names
from .evaluate import THEORY_DIMS
from .hard_spheres import (HARD_SPHERE_SIMULATION_SCALARS, HARD_SPHERE_THEORY,
                           HARD_SPHERE_THEORY_DIMS)
from .spec import SweepSpec

__all__ = ["build_dataset", "THEORY_ATTRS"]

#: long_name and units of the variables (for plots and readers): the run file's
#: vocabulary (:mod:`granmix.names`), so ``sim_temperature`` here is ``temperature`` there.
THEORY_ATTRS: dict[str, dict[str, str]] = {
    name: names.attrs(name) for name in (
        "temperature", "temperature_ratio", "global_temperature", "moment", "sonine",
        "finite_size_temperature", "cooling_rate", "tail_exponent")
}

#: long_name, units and approximation of the hard-sphere kernel's theory variables
HARD_SPHERE_ATTRS: dict[str, dict[str, str]] = {
    name: {"long_name": f"{long_name}, {approximation.split(' (')[0]}", "units": units,
           "approximation": approximation}
    for name, (_, long_name, units, approximation) in HARD_SPHERE_THEORY.items()
}
#: the file's ``theory`` attribute for the hard-sphere kernel
HARD_SPHERE_THEORY_NOTE = ("APPROXIMATE: hard spheres have no exact kinetic theory; every "
                           "theory_ variable is the approximation its name and its "
                           "approximation attribute say (_maxwellian: Maxwellian "
                           "approximation; _first_sonine: first Sonine approximation)")

_PARAMETER_ATTRS = {
    "zeta": ("mass ratio zeta = m_1/m_2", "1"),
    "p": ("number fraction p = x_1", "1"),
    "r": ("restitution coefficient r", "1"),
    "r11": ("restitution coefficient r_11", "1"),
    "r22": ("restitution coefficient r_22", "1"),
    "r12": ("restitution coefficient r_12", "1"),
    "x": ("restitution asymmetry x = r_11 - r_22", "1"),
    "y": ("restitution ratio y = r_22/r_11", "1"),
    "m1": ("mass m_1", "mass"),
    "m2": ("mass m_2", "mass"),
    "friction": ("bath friction Gamma", "mass/time"),
    "noise": ("bath noise D", "mass^2 velocity^2/time"),
    "bath_temperature": ("bath temperature T_b = D/Gamma", "energy"),
    "tau_c": ("mean collision time tau_c", "time"),
    "dimension": ("number of velocity components d", "1"),
    "cooling": ("free cooling (no bath)", "1"),
    "n_particles": ("number of particles N", "1"),
    "density": ("number density n", "1/length^d"),
    "diameters": ("diameters sigma_a", "length"),
    "contact_value": ("contact value chi", "1"),
}


def _axis_coords(spec: SweepSpec) -> dict[str, Any]:
    coords: dict[str, Any] = {}
    along = "point" if spec.combine == "zip" else None
    if along:
        coords["point"] = ("point", np.arange(spec.n_points))
    for axis in spec.axes:
        dim = along or axis.name
        attrs = {}
        if axis.name in _PARAMETER_ATTRS:
            attrs = dict(zip(("long_name", "units"), _PARAMETER_ATTRS[axis.name]))
        if axis.is_vector:
            values = np.asarray(axis.values, dtype=float)
            extra = ("species",) if values.ndim == 2 else ("species", "partner")
            if not along:
                coords[axis.name] = (dim, np.arange(axis.size), {"long_name": f"{axis.name} (index)"})
            coords[f"{axis.name}_values"] = ((dim, *extra), values, attrs)
        else:
            coords[axis.name] = (dim, np.asarray(axis.values), attrs)
    return coords


def _grid_position(spec: SweepSpec, index: int) -> tuple[int, ...]:
    if spec.combine == "zip":
        return (index,)
    return tuple(int(k) for k in np.unravel_index(index, spec.shape))


class _Collector:
    """Fills one variable's array, growing its trailing dims to the largest record."""

    def __init__(self, grid_shape, dims, coords):
        self.grid_shape = tuple(grid_shape)
        self.dims = tuple(dims)
        self.coords = {k: list(v) for k, v in coords.items()}
        self.items: list[tuple[tuple[int, ...], np.ndarray]] = []

    def add(self, position, values, coords) -> None:
        values = np.asarray(values, dtype=float)
        self.items.append((position, values))
        for dim, c in coords.items():
            if len(c) > len(self.coords.get(dim, [])):
                self.coords[dim] = list(c)

    def array(self) -> np.ndarray:
        trailing = [0] * (len(self.dims))
        for _, v in self.items:
            for k, n in enumerate(v.shape):
                trailing[k] = max(trailing[k], n)
        out = np.full(self.grid_shape + tuple(trailing), np.nan)
        for position, v in self.items:
            out[position + tuple(slice(0, n) for n in v.shape)] = v
        return out


def build_dataset(
    spec: SweepSpec,
    records: Mapping[int, Mapping[str, Any]],
    *,
    attrs: Mapping[str, Any] | None = None,
):
    """One Dataset of every record of ``spec`` (see the module docstring)."""
    import xarray as xr

    grid_dims = spec.dims
    grid_shape = spec.shape
    n_species = spec.n_species
    order = spec.order
    theory_coords = {
        "species": list(range(1, n_species + 1)),
        "order": list(range(2, order + 1, 2)),
        "sonine_order": list(range(2, order // 2 + 1)),
    }

    status = np.full(grid_shape, "missing", dtype=object)
    error = np.full(grid_shape, "", dtype=object)
    warned = np.full(grid_shape, "", dtype=object)
    wall_time = np.full(grid_shape, np.nan)
    cpu_time = np.full(grid_shape, np.nan)
    point_index = np.arange(spec.n_points, dtype=np.int64).reshape(grid_shape)

    hard_spheres = spec.kernel == "hard_spheres"
    theory_dims = HARD_SPHERE_THEORY_DIMS if hard_spheres else THEORY_DIMS
    theory = {
        name: _Collector(grid_shape, dims, {d: theory_coords[d] for d in dims})
        for name, dims in theory_dims.items()
    }
    notes = np.full(grid_shape, "", dtype=object)
    bound_schemes: list[str] = []
    simulation: dict[str, _Collector] = {}

    for index, record in records.items():
        if not 0 <= index < spec.n_points:
            continue
        position = _grid_position(spec, index)
        status[position] = record.get("status", "failed")
        error[position] = record.get("error", "")
        warned[position] = " | ".join(record.get("warnings") or ())
        wall_time[position] = float(record.get("wall_time", np.nan))
        cpu_time[position] = float(record.get("cpu_time", np.nan))
        notes[position] = " | ".join(record.get("theory_notes") or ())
        if record.get("bound_scheme") and record["bound_scheme"] not in bound_schemes:
            bound_schemes.append(record["bound_scheme"])
        values = record.get("theory") or {}
        for name, collector in theory.items():
            if name in values:
                collector.add(position, values[name], {})
        for name, entry in (record.get("simulation") or {}).items():
            collector = simulation.get(name)
            if collector is None:
                collector = simulation[name] = _Collector(grid_shape, entry["dims"], entry.get("coords", {}))
            collector.add(position, entry["values"], entry.get("coords", {}))

    data_vars: dict[str, Any] = {
        "status": (grid_dims, status.astype(str), {"long_name": "point status: ok, failed or missing"}),
        "error": (grid_dims, error.astype(str), {"long_name": "error message of a failed point"}),
        "warnings": (grid_dims, warned.astype(str),
                     {"long_name": "warnings raised by the point (e.g. short simulation batches), ' | '-separated"}),
        "wall_time": (grid_dims, wall_time, {"long_name": "wall time of the point", "units": "s"}),
        "cpu_time": (grid_dims, cpu_time,
                     {"long_name": "CPU time of the process running the point", "units": "s"}),
        "point_index": (
            grid_dims,
            point_index,
            {"long_name": "flat index of the point; its simulation seed is granmix.sweep.point_seed(seed, index)"},
        ),
    }
    if hard_spheres:
        data_vars["theory_notes"] = (grid_dims, notes.astype(str), {
            "long_name": "why an approximation is NaN at the point (its equations have no "
                         "solution there), ' | '-separated"})
    coords: dict[str, Any] = _axis_coords(spec)
    used_theory_dims: set[str] = set()
    for name, collector in theory.items():
        dims = theory_dims[name]
        if not collector.items and (name == "temperature_ratio" and n_species != 2
                                    or name in ("finite_size_temperature", "cooling_rate",
                                                "tail_exponent")):
            continue  # not binary; no point simulated; no point cooling
        if hard_spheres and not collector.items and (
                name.startswith("temperature_ratio") and n_species != 2
                or name == "collision_frequency_first_sonine" and n_species != 1
                or "cooling_rate_" in name and name != "partial_cooling_rate_maxwellian"):
            continue  # not binary; a mixture (no a_2-corrected nu); no point cooling
        array = collector.array()
        # pad trailing dims that no record filled (every point failed)
        for k, dim in enumerate(dims):
            want = len(theory_coords[dim])
            have = array.shape[len(grid_shape) + k]
            if have < want:
                pad = [(0, 0)] * array.ndim
                pad[len(grid_shape) + k] = (0, want - have)
                array = np.pad(array, pad, constant_values=np.nan)
        used_theory_dims.update(dims)
        data_vars[f"theory_{name}"] = (grid_dims + dims, array, dict(
            HARD_SPHERE_ATTRS[name] if hard_spheres else THEORY_ATTRS.get(name, {})))
    for dim in used_theory_dims:
        coords[dim] = (dim, np.asarray(theory_coords[dim]), names.attrs(dim))

    dataset = xr.Dataset(data_vars, coords=coords)
    simulated = {}
    for name, collector in simulation.items():
        array = collector.array()
        extra = array.shape[len(grid_shape):]
        var_coords = {}
        for dim, size in zip(collector.dims, extra):
            values = collector.coords.get(dim)
            if values is not None and len(values) == size:
                var_coords[dim] = np.asarray(values)
        base = name[: -len("_error")] if name.endswith("_error") else name
        var_attrs = dict(THEORY_ATTRS.get(base, {}) or names.attrs(base))
        if base in HARD_SPHERE_SIMULATION_SCALARS:
            var_attrs = {"long_name": HARD_SPHERE_SIMULATION_SCALARS[base], "units": "1"}
        if name.endswith("_error"):
            var_attrs["long_name"] = f"standard error of the simulated {var_attrs.get('long_name', base)}"
        elif var_attrs:
            var_attrs["long_name"] = f"simulated {var_attrs['long_name']}"
        simulated[f"sim_{name}"] = xr.DataArray(
            array, dims=grid_dims + tuple(collector.dims), coords=var_coords, attrs=var_attrs
        )
    if simulated:
        # an outer join: a theory order beyond the simulation's moments_order
        # (or the reverse) leaves NaN where one of them has no value
        dataset = xr.merge([dataset, xr.Dataset(simulated)], join="outer",
                           combine_attrs="override", compat="no_conflicts")
    info = {
        "title": "granmix parameter sweep",
        "Conventions": "CF-1.8",
        "units_convention": (names.HARD_SPHERE_UNITS_CONVENTION if spec.kernel == "hard_spheres"
                             else names.UNITS_CONVENTION),
        "species_numbering": names.SPECIES_NUMBERING,
        "sweep_hash": spec.digest(),
        "sweep_file": spec.text,
        "seed": spec.seed,
        "seed_rule": ("point i simulates with seed granmix.sweep.point_seed(seed, i) = "
                      "SeedSequence(seed, spawn_key=(i,)).generate_state(1, uint64)[0] >> 1"),
        "simulate": "true" if spec.simulate else "false",
        "combine": spec.combine,
        "rules": json.dumps(spec.rules),
        "constants": json.dumps(spec.constants),
        "base_config": json.dumps(spec.base, sort_keys=True),
        "theory_order": spec.order,
        "kernel": spec.kernel,
        "theory": (HARD_SPHERE_THEORY_NOTE if hard_spheres
                   else "exact (the closed moment hierarchy of the Maxwell kernel)"),
        "bound_scheme": " ; ".join(bound_schemes),
        "durations_unit": ("collisions per particle (t_equilibrate, t_run, sample_every)"
                           if hard_spheres else "time"),
        "n_points": spec.n_points,
        "n_ok": int(np.sum(status == "ok")),
        "n_failed": int(np.sum(status == "failed")),
        "n_missing": int(np.sum(status == "missing")),
        "n_warned": int(np.sum(warned != "")),
    }
    for key, value in (attrs or {}).items():
        info[key] = value
    dataset.attrs.update(_netcdf_attrs(info))
    return dataset


def _netcdf_attrs(info: Mapping[str, Any]) -> dict[str, Any]:
    out = {}
    for key, value in info.items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif value is None:
            value = ""
        elif not isinstance(value, (str, int, float, np.integer, np.floating)):
            value = json.dumps(value, default=str)
        out[key] = value
    return out
