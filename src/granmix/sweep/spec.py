"""Sweep files: a base config plus a ``[sweep]`` section of axes and rules.

A sweep file is a granmix config (``[mixture]``, ``[bath]``, ``[collisions]``,
optional ``[simulation]``) with one more section::

    [sweep]
    zeta = {logspace = [-1, 1, 21]}      # an axis: 21 mass ratios 0.1 .. 10
    r = [0.5, 0.8]                       # an axis: a list of values
    simulate = false                     # theory only (default)
    seed = 2002                          # the sweep's seed (simulation points)

Every key of ``[sweep]`` other than the control keys (:data:`CONTROL_KEYS`) names
a parameter (:data:`PARAMETERS`, or an axis of a :data:`RULES` entry). The keys
themselves are :data:`granmix.config.SCHEMA` ``["sweep"]``, the file format's one
list of them; this module says what each key does. A list,
or a table ``{linspace = [start, stop, num]}``, ``{logspace = [start, stop,
num]}`` (exponents of 10, as :func:`numpy.logspace`), ``{geomspace = [start,
stop, num]}`` or ``{values = [...]}``, is an axis; a single number is a
constant applied to every point. The points are the Cartesian product of the
axes in the order of the file (``combine = "zip"`` pairs equal-length axes
instead, along one dimension ``point``). Each point is the base config with
the point's values applied in the fixed order of :data:`PARAMETERS` (so
``zeta`` is applied after ``m1``, and a rule after ``r11``).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..config import (HARD_SPHERE_REFUSED, SIMULATION_KEYS, SIMULATION_SCHEMA, check_keys,
                      did_you_mean, hard_sphere_settings_values, restitution_matrix)
from ..errors import ConfigError, ParameterError
from ..resources import check_memory

__all__ = [
    "CONTROL_KEYS",
    "KERNEL_PARAMETERS",
    "PARAMETERS",
    "RULES",
    "Axis",
    "SweepSpec",
    "parse_sweep",
    "point_seed",
]

# --------------------------------------------------------------------------
# parameters a sweep can set, in the order they are applied to a point
# --------------------------------------------------------------------------


def _masses(config: dict, name: str) -> list:
    try:
        masses = list(config["mixture"]["masses"])
    except (KeyError, TypeError):
        raise ConfigError(
            f"sweep parameter {name}: the base config has no [mixture] masses to modify"
        ) from None
    return masses


def _require_species(config: dict, name: str, count: int) -> None:
    masses = _masses(config, name)
    if len(masses) != count:
        raise ConfigError(
            f"sweep parameter {name} is for binary mixtures; the base config has "
            f"{len(masses)} species (masses = {masses}): sweep masses, fractions or "
            "restitution (one list per point) instead"
        )


def _set_mass(index: int):
    def apply(config: dict, value, name: str) -> None:
        _require_species(config, name, 2)
        masses = _masses(config, name)
        masses[index] = value
        config["mixture"]["masses"] = masses

    return apply


def _set_zeta(config: dict, value, name: str) -> None:
    # zeta = m1 / m2 at fixed m1, so that tau_b1 = m1 / Gamma (the paper's
    # fixed bath time) does not move along a zeta axis.
    _require_species(config, name, 2)
    masses = _masses(config, name)
    if not value > 0:
        raise ParameterError(f"zeta = {value}: must be > 0 (zeta = m1 / m2)")
    masses[1] = masses[0] / value
    config["mixture"]["masses"] = masses


def _set_p(config: dict, value, name: str) -> None:
    _require_species(config, name, 2)
    config["mixture"]["fractions"] = [value, 1 - value]


def _set_whole(section: str, key: str):
    def apply(config: dict, value, name: str) -> None:
        config.setdefault(section, {})[key] = copy.deepcopy(value)

    return apply


def _set_r(config: dict, value, name: str) -> None:
    config["mixture"]["restitution"] = restitution_matrix(value, len(_masses(config, name)))


def _base_restitution(config: dict, name: str) -> list[list]:
    """The base's restitution as a matrix (a single number means every r_ab)."""
    n = len(_masses(config, name))
    try:
        value = config["mixture"]["restitution"]
    except (KeyError, TypeError):
        raise ConfigError(f"{name}: the base config has no [mixture] restitution") from None
    try:
        return [list(row) for row in restitution_matrix(value, n)]
    except TypeError:
        raise ConfigError(f"{name}: [mixture] restitution = {value!r} is not a matrix") from None


def _set_restitution_entry(a: int, b: int):
    def apply(config: dict, value, name: str) -> None:
        _require_species(config, name, 2)
        matrix = _base_restitution(config, f"sweep parameter {name}")
        matrix[a][b] = value
        matrix[b][a] = value
        config["mixture"]["restitution"] = matrix

    return apply


def _set_bath(key: str, drop: str | None):
    def apply(config: dict, value, name: str) -> None:
        bath = config.setdefault("bath", {})
        bath[key] = value
        if drop is not None:
            bath.pop(drop, None)

    return apply


def _set_cooling(config: dict, value, name: str) -> None:
    # true: no bath (the gas cools freely); false: the base's bath, which must exist
    if value:
        config.pop("bath", None)
    elif "bath" not in config:
        raise ConfigError(
            f"[sweep] {name} = false: the base config has no [bath] to drive the gas; "
            "add one (friction and noise or temperature)"
        )


@dataclass(frozen=True)
class Parameter:
    """A sweepable parameter: how it edits a point's config."""

    name: str
    apply: Callable[[dict, Any, str], None]
    doc: str
    kind: str = "number"  # number | integer | boolean | string | vector | matrix


_MODEL_PARAMETERS = [
    Parameter("masses", _set_whole("mixture", "masses"), "all masses m_a (one list per point)", "vector"),
    Parameter("m1", _set_mass(0), "m_1 (binary)"),
    Parameter("m2", _set_mass(1), "m_2 (binary)"),
    Parameter("zeta", _set_zeta, "zeta = m1/m2 at fixed m1: m2 = m1 / zeta (binary)"),
    Parameter("fractions", _set_whole("mixture", "fractions"), "all fractions x_a (one list per point)", "vector"),
    Parameter("p", _set_p, "p = x_1, x_2 = 1 - p (binary)"),
    Parameter("restitution", _set_whole("mixture", "restitution"), "the matrix r_ab (one matrix per point)", "matrix"),
    Parameter("r", _set_r, "every r_ab = r"),
    Parameter("r11", _set_restitution_entry(0, 0), "r_11 (binary)"),
    Parameter("r22", _set_restitution_entry(1, 1), "r_22 (binary)"),
    Parameter("r12", _set_restitution_entry(0, 1), "r_12 = r_21 (binary)"),
    # rules act here (see RULES), after the restitution entries they read
    Parameter("friction", _set_bath("friction", None), "Gamma; keeps the base's noise D or temperature T_b"),
    Parameter("noise", _set_bath("noise", "temperature"), "D (replaces a base temperature)"),
    Parameter("bath_temperature", _set_bath("temperature", "noise"), "T_b = D / Gamma at the point's Gamma (replaces a base noise)"),
    Parameter("tau_c", _set_whole("collisions", "tau_c"), "tau_c, mean time between collisions of one particle"),
    Parameter("dimension", _set_whole("mixture", "dimension"), "d, the number of velocity components", "integer"),
    # the hard-sphere kernel's (refused for the Maxwell kernel: see KERNEL_PARAMETERS)
    Parameter("diameters", _set_whole("mixture", "diameters"), "all diameters sigma_a "
              "(hard spheres; one list per point)", "vector"),
    Parameter("density", _set_whole("collisions", "density"), "number density n (hard spheres)"),
    Parameter("contact_value", _set_whole("collisions", "contact_value"),
              "contact value chi of the pair correlation (hard spheres, Enskog)"),
    # after the bath's own parameters: cooling = true removes the bath they set
    Parameter("cooling", _set_cooling, "true: no bath, the gas cools freely (its scaled HCS); "
              "false: the base's bath", "boolean"),
]

def _simulation_parameter(key: str) -> Parameter:
    # the kind is the schema's (granmix.config), so that parsing a sweep needs no
    # import of the simulation's compiled kernels
    return Parameter(key, _set_whole("simulation", key), f"[simulation] {key}",
                     SIMULATION_SCHEMA[key][0])


#: Every sweepable parameter: the model's (in the order a point applies them), then
#: every [simulation] key but ``seed``, which the sweep sets per point (:func:`~granmix.sweep.point_seed`).
PARAMETERS: Mapping[str, Parameter] = MappingProxyType({
    **{p.name: p for p in _MODEL_PARAMETERS},
    **{key: _simulation_parameter(key) for key in sorted(SIMULATION_KEYS - {"seed"})},
})

# --------------------------------------------------------------------------
# rules: derived parameters
# --------------------------------------------------------------------------


def _restitution_of(config: dict, name: str) -> list[list]:
    matrix = _base_restitution(config, f"rule {name}")
    if len(matrix) != 2:
        raise ConfigError(f"rule {name} is for binary mixtures; the base config has {len(matrix)} species")
    return matrix


def _restitution_asymmetry(config: dict, values: Mapping[str, Any]) -> None:
    # The paper's Fig. ratio_r22_r11: r22 = r11 - x, r12 = (r11 + r22) / 2.
    matrix = _restitution_of(config, "restitution_asymmetry")
    r11 = matrix[0][0]
    r22 = r11 - values["x"]
    r12 = (r11 + r22) / 2
    config["mixture"]["restitution"] = [[r11, r12], [r12, r22]]


def _restitution_ratio(config: dict, values: Mapping[str, Any]) -> None:
    # The same family by its abscissa in the paper's figure: r22 = y r11.
    matrix = _restitution_of(config, "restitution_ratio")
    r11 = matrix[0][0]
    r22 = values["y"] * r11
    r12 = (r11 + r22) / 2
    config["mixture"]["restitution"] = [[r11, r12], [r12, r22]]


@dataclass(frozen=True)
class Rule:
    name: str
    axes: tuple[str, ...]
    apply: Callable[[dict, Mapping[str, Any]], None]
    doc: str


#: Derived-parameter rules, by name: the axes each adds to ``[sweep]`` and how it edits a point.
RULES: dict[str, Rule] = {
    rule.name: rule
    for rule in (
        Rule(
            "restitution_asymmetry",
            ("x",),
            _restitution_asymmetry,
            "r22 = r11 - x, r12 = (r11 + r22) / 2 (paper, Fig. ratio_r22_r11); r11 from "
            "the base or an r11/r axis",
        ),
        Rule(
            "restitution_ratio",
            ("y",),
            _restitution_ratio,
            "r22 = y r11, r12 = (r11 + r22) / 2 (y = r22 / r11, the paper's abscissa)",
        ),
    )
}

#: The parameters of one collision kernel only, and why the other has no use for them.
KERNEL_PARAMETERS: Mapping[str, Mapping[str, str]] = MappingProxyType({
    "maxwell": MappingProxyType({
        name: 'a parameter of the hard-sphere kernel; set [collisions] kernel = "hard_spheres"'
        for name in ("diameters", "density", "contact_value")}),
    "hard_spheres": MappingProxyType({
        "tau_c": "the hard-sphere collision rate follows from density and diameters: sweep "
                 "density (or diameters) instead",
        "order": "its approximate theory has no moment hierarchy to truncate (the simulated "
                 "moments go to [simulation] moments_order)",
        **{key: f"the hard-sphere simulation {why}" for key, why in HARD_SPHERE_REFUSED.items()},
    }),
})

#: [sweep] keys that control the sweep rather than name a parameter
CONTROL_KEYS: dict[str, str] = {
    "simulate": "true: every point also runs a simulation (with its replicas); false: theory only",
    "seed": "the sweep's seed; point i simulates with point_seed(seed, i), drawn from "
            "SeedSequence(seed, spawn_key=(i,))",
    "rule": "a derived-parameter rule (or a list of them), see RULES",
    "combine": '"product" (Cartesian product, default) or "zip" (equal-length axes, one dimension point)',
    "order": "highest theory moment order (even; default 8, or the simulation's moments_order)",
    "chunk_size": "theory points per Dask task (default: chosen from a timed probe)",
}

_RULE_AXES = {axis for rule in RULES.values() for axis in rule.axes}

_APPLY_ORDER = [p.name for p in _MODEL_PARAMETERS]
_RULES_AFTER = "r12"  # rules read r11 after every restitution entry is set

# --------------------------------------------------------------------------
# axes
# --------------------------------------------------------------------------

_GENERATORS = {
    "linspace": np.linspace,
    "logspace": np.logspace,
    "geomspace": np.geomspace,
}


def _unknown_key_error(section: str, key: str, allowed) -> ConfigError:
    """The error for an unknown key inside a [sweep] entry (e.g. ``{linsapce = ...}``)."""
    return ConfigError(f"unknown key {key!r} in [{section}]{did_you_mean(key, allowed)}")


@dataclass(frozen=True)
class Axis:
    """One sweep axis: a parameter name and its values (plain Python values)."""

    name: str
    values: tuple

    @property
    def size(self) -> int:
        return len(self.values)

    @property
    def is_vector(self) -> bool:
        return bool(self.values) and isinstance(self.values[0], (list, tuple))


def _number(name: str, value) -> float | int:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"[sweep] {name} = {value!r}: expected numbers")
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"[sweep] {name} = {value!r}: expected finite numbers")
    return value


def _axis_values(name: str, spec, kind: str) -> tuple | None:
    """The values of an axis, or None when ``spec`` is a constant."""
    if isinstance(spec, Mapping):
        if kind == "boolean":
            raise ConfigError(f"[sweep] {name} = {dict(spec)!r}: expected true, false or [false, true]")
        if len(spec) != 1:
            raise ConfigError(
                f"[sweep] {name} = {dict(spec)!r}: give exactly one of "
                f"{', '.join(sorted(_GENERATORS) + ['values'])}"
            )
        (form, args), = spec.items()
        if form == "values":
            return _axis_values(name, list(args), kind)
        if form not in _GENERATORS:
            raise _unknown_key_error(f"sweep.{name}", form, set(_GENERATORS) | {"values"})
        if not isinstance(args, Sequence) or len(args) != 3:
            raise ConfigError(
                f"[sweep] {name} = {{{form} = {args!r}}}: expected [start, stop, num]"
            )
        start, stop, num = (_number(name, a) for a in args)
        if not (isinstance(num, int) or float(num).is_integer()) or num < 1:
            raise ConfigError(f"[sweep] {name}: {form} num = {num!r}: expected an integer >= 1")
        if num > MAX_POINTS:
            raise ConfigError(f"[sweep] {name}: {form} num = {num!r}: more than "
                              f"{MAX_POINTS} points; split the sweep into several")
        if form == "geomspace" and (start <= 0 or stop <= 0):
            raise ConfigError(f"[sweep] {name}: geomspace needs start and stop > 0, got {start}, {stop}")
        values = [float(v) for v in _GENERATORS[form](start, stop, int(num))]
        return _typed(name, values, kind)
    if isinstance(spec, (list, tuple)):
        if not spec:
            raise ConfigError(f"[sweep] {name} = []: an axis needs at least one value")
        if kind in ("vector", "matrix"):
            if not all(isinstance(v, (list, tuple)) for v in spec):
                what = "list" if kind == "vector" else "matrix"
                raise ConfigError(
                    f"[sweep] {name} = {spec!r}: give one {what} per point, e.g. "
                    + ("[[0.2, 0.8], [0.5, 0.5]]" if kind == "vector" else "[[[1, 0.5], [0.5, 1]], ...]")
                    + ("; for a binary mixture sweep p or m1/m2/zeta instead" if kind == "vector" else "")
                )
            return tuple(copy.deepcopy(list(v)) for v in spec)
        if kind == "string":
            if not all(isinstance(v, str) for v in spec):
                raise ConfigError(f"[sweep] {name} = {spec!r}: expected strings")
            return tuple(spec)
        if kind == "boolean":
            if not all(isinstance(v, bool) for v in spec):
                raise ConfigError(f"[sweep] {name} = {spec!r}: expected true or false")
            return tuple(spec)
        return _typed(name, [_number(name, v) for v in spec], kind)
    # a single value: a constant, not an axis
    if kind in ("vector", "matrix"):
        raise ConfigError(f"[sweep] {name} = {spec!r}: expected a list of {kind}s (one per point)")
    if kind == "string":
        if not isinstance(spec, str):
            raise ConfigError(f"[sweep] {name} = {spec!r}: expected a string")
        return None
    if kind == "boolean":
        if not isinstance(spec, bool):
            raise ConfigError(f"[sweep] {name} = {spec!r}: expected true or false")
        return None
    _number(name, spec)
    return None


def _typed(name: str, values: list, kind: str) -> tuple:
    if kind == "integer":
        out = []
        for v in values:
            if not float(v).is_integer():
                raise ConfigError(f"[sweep] {name}: {v!r} is not an integer")
            out.append(int(round(v)))
        return tuple(out)
    return tuple(values)


# --------------------------------------------------------------------------
# the parsed sweep
# --------------------------------------------------------------------------


def point_seed(sweep_seed: int, index: int) -> int:
    """The simulation seed of point ``index``: 63 bits of ``SeedSequence(sweep_seed, spawn_key=(index,))``.

    ``SeedSequence(sweep_seed, spawn_key=(index,))`` is
    ``SeedSequence(sweep_seed).spawn(index + 1)[index]``, so a point's random
    numbers depend only on the sweep's seed and its index in the grid, never on
    the order or the worker it ran on. The simulation takes an integer seed (and
    spawns its replicas' streams from ``SeedSequence(that integer)``): the first
    64-bit word of the child's state, shifted right by one so that it fits every
    integer attribute of a NetCDF file.
    """
    child = np.random.SeedSequence(sweep_seed, spawn_key=(index,))
    return int(child.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


@dataclass
class SweepSpec:
    """A parsed sweep: base config, axes, constants, rules and options."""

    base: dict
    axes: list[Axis]
    constants: dict[str, Any] = field(default_factory=dict)
    rules: list[str] = field(default_factory=list)
    simulate: bool = False
    seed: int = 0
    combine: str = "product"
    order: int = 8
    chunk_size: int | None = None
    text: str = ""

    @property
    def kernel(self) -> str:
        """The collision kernel of every point ("maxwell" or "hard_spheres")."""
        return (self.base.get("collisions") or {}).get("kernel", "maxwell")

    # ---- geometry ---------------------------------------------------------
    @property
    def dims(self) -> tuple[str, ...]:
        if self.combine == "zip":
            return ("point",)
        return tuple(axis.name for axis in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        if self.combine == "zip":
            return (self.axes[0].size if self.axes else 1,)
        return tuple(axis.size for axis in self.axes)

    @property
    def n_points(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    @property
    def n_species(self) -> int:
        # from the first point that can take its values: a point refused for a bad
        # value (zeta < 0) must not lose the points computed beside it
        first_error = None
        for index in range(self.n_points):
            try:
                return len(self.config(index)["mixture"]["masses"])
            except (ConfigError, ParameterError) as error:
                first_error = first_error or error
        raise first_error

    def values(self, index: int) -> dict[str, Any]:
        """The axis values of point ``index`` (flat, C order over the grid)."""
        if self.combine == "zip":
            return {axis.name: axis.values[index] for axis in self.axes}
        position = np.unravel_index(index, self.shape) if self.axes else ()
        return {axis.name: axis.values[k] for axis, k in zip(self.axes, position)}

    def config(self, index: int) -> dict:
        """The full config of point ``index``: the base with its values applied."""
        values = {**self.constants, **self.values(index)}
        config = copy.deepcopy(self.base)
        for name in _APPLY_ORDER:
            if name in values:
                PARAMETERS[name].apply(config, values[name], name)
            if name == _RULES_AFTER:
                for rule in self.rules:
                    RULES[rule].apply(config, values)
        for name, value in values.items():
            if name not in _APPLY_ORDER and name in PARAMETERS:
                PARAMETERS[name].apply(config, value, name)
        return config

    def point_seed(self, index: int) -> int:
        """The simulation seed of point ``index`` (:func:`point_seed` of the sweep's seed)."""
        return point_seed(self.seed, index)

    def digest(self) -> str:
        """A hash of the sweep's meaning (not its comments or layout)."""
        canonical = {
            "format": "granmix-sweep-1",
            "base": self.base,
            "axes": [[a.name, list(a.values)] for a in self.axes],
            "constants": self.constants,
            "rules": self.rules,
            "simulate": self.simulate,
            "seed": self.seed,
            "combine": self.combine,
            "order": self.order,
        }
        text = json.dumps(canonical, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()


def parse_sweep(config: Mapping[str, Any], *, text: str = "", source: str = "sweep file") -> SweepSpec:
    """A :class:`SweepSpec` from a loaded sweep file (a dict of sections).

    Raises
    ------
    ConfigError
        No or an empty ``[sweep]`` section, an unknown key (with the nearest
        valid one), a malformed axis, a rule without its axis, or parameters
        that do not fit the base config (``p`` for three species, ...).
    """
    config = copy.deepcopy(dict(config))
    sweep = config.pop("sweep", None)
    if sweep is None:
        raise ConfigError("the sweep file has no [sweep] section: add one with at least one axis")
    if not isinstance(sweep, Mapping):
        raise ConfigError(f"[sweep] must be a table, got {type(sweep).__name__}")
    check_keys({**config, "sweep": sweep}, source=source)
    kernel = (config.get("collisions") or {}).get("kernel", "maxwell")
    if kernel not in KERNEL_PARAMETERS:
        raise ConfigError(f"{source}: [collisions] kernel = {kernel!r}: expected one of "
                          f"{', '.join(map(repr, KERNEL_PARAMETERS))}"
                          f"{did_you_mean(str(kernel), KERNEL_PARAMETERS)}")
    for name in sweep:
        if name in KERNEL_PARAMETERS[kernel] and not (
                name in ("replicas", "threads") and sweep[name] == 1):
            raise ConfigError(f"[sweep] {name}: not for the {kernel!r} kernel: "
                              f"{KERNEL_PARAMETERS[kernel][name]}")
    if kernel == "hard_spheres":
        try:  # the base's [simulation] keys, before any point runs
            hard_sphere_settings_values(config.get("simulation") or {})
        except ParameterError as error:
            raise ConfigError(f"{source}: {error}") from None

    simulate = sweep.get("simulate", False)
    if not isinstance(simulate, bool):
        raise ConfigError(f"[sweep] simulate = {simulate!r}: expected true or false")
    seed = sweep.get("seed", (config.get("simulation") or {}).get("seed", 0))
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"[sweep] seed = {seed!r}: expected an integer >= 0")
    combine = sweep.get("combine", "product")
    if combine not in ("product", "zip"):
        raise ConfigError(f'[sweep] combine = {combine!r}: expected "product" or "zip"')
    rules = sweep.get("rule", [])
    rules = [rules] if isinstance(rules, str) else list(rules)
    for rule in rules:
        if rule not in RULES:
            raise ConfigError(f"[sweep] rule = {rule!r}: unknown rule{did_you_mean(str(rule), RULES)}")
    chunk_size = sweep.get("chunk_size")
    if chunk_size is not None and (isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1):
        raise ConfigError(f"[sweep] chunk_size = {chunk_size!r}: expected an integer >= 1")

    axes: list[Axis] = []
    constants: dict[str, Any] = {}
    for name, spec in sweep.items():
        if name in CONTROL_KEYS:
            continue
        kind = PARAMETERS[name].kind if name in PARAMETERS else "number"
        values = _axis_values(name, spec, kind)
        if values is None:
            constants[name] = spec
        else:
            axes.append(Axis(name, values))
    if not axes:
        raise ConfigError(
            "[sweep] has no axis: give at least one parameter with a list of values, "
            "e.g. zeta = {logspace = [-1, 1, 21]}"
        )
    for rule in rules:
        for axis in RULES[rule].axes:
            if axis not in constants and axis not in {a.name for a in axes}:
                raise ConfigError(f"[sweep] rule {rule!r} needs {axis!r} (an axis or a number)")
    for name in _RULE_AXES:
        used = any(name in RULES[rule].axes for rule in rules)
        if not used and (name in constants or name in {a.name for a in axes}):
            owners = [r.name for r in RULES.values() if name in r.axes]
            raise ConfigError(
                f"[sweep] {name} is the axis of rule {owners[0]!r}: add rule = {owners[0]!r}"
            )
    simulation_axes = [a.name for a in axes if a.name in SIMULATION_KEYS]
    if simulation_axes and not simulate:
        raise ConfigError(
            f"[sweep] {simulation_axes[0]} is a simulation setting but simulate = false: "
            "set simulate = true or remove the axis"
        )
    _check_conflicts([a.name for a in axes] + list(constants), rules)
    if combine == "zip":
        sizes = {a.name: a.size for a in axes}
        if len(set(sizes.values())) != 1:
            raise ConfigError(f'[sweep] combine = "zip" needs axes of equal length, got {sizes}')

    order = sweep.get("order")
    if order is None:
        # with simulations, the theory's orders match the measured mu_2 .. mu_2K
        highest = (config.get("simulation") or {}).get(
            "moments_order", 8 if kernel == "hard_spheres" else 16)
        order = highest if simulate and isinstance(highest, int) else 8
    if isinstance(order, bool) or not isinstance(order, int) or order < 4 or order % 2:
        raise ConfigError(f"[sweep] order = {order!r}: expected an even integer >= 4")

    spec = SweepSpec(
        base=config,
        axes=axes,
        constants=constants,
        rules=rules,
        simulate=simulate,
        seed=seed,
        combine=combine,
        order=order,
        chunk_size=chunk_size,
        text=text,
    )
    _check_structure(spec)
    return spec


#: Parameters that set the same number: sweeping two of them is ambiguous.
_CONFLICTS = [
    ({"zeta", "m2"}, "both set m2 (zeta = m1 / m2 at fixed m1)"),
    ({"masses", "m1"}, "both set m1"),
    ({"masses", "m2"}, "both set m2"),
    ({"masses", "zeta"}, "both set the masses"),
    ({"p", "fractions"}, "both set the fractions"),
    ({"noise", "bath_temperature"}, "both set the noise D (T_b = D / Gamma)"),
    ({"restitution", "r"}, "both set the restitution matrix"),
    ({"restitution", "r11"}, "both set r11"),
    ({"restitution", "r22"}, "both set r22"),
    ({"restitution", "r12"}, "both set r12"),
]


def _check_conflicts(names: list[str], rules: list[str]) -> None:
    present = set(names)
    for pair, why in _CONFLICTS:
        if pair <= present:
            a, b = sorted(pair)
            raise ConfigError(f"[sweep] {a} and {b} {why}: sweep one of them")
    for rule in rules:
        for entry in ("r22", "r12", "restitution"):
            if entry in present:
                raise ConfigError(
                    f"[sweep] {entry} and rule {rule!r}: the rule sets r22 and r12 from r11; "
                    "sweep r11 (or r) instead"
                )


#: most points of one sweep (each holds a few kB of records and results while it runs)
MAX_POINTS = 100_000
#: bytes a point holds while the sweep runs (its payload, record and result: measured ~1.2 kB)
BYTES_PER_POINT = 2048


def _check_structure(spec: SweepSpec) -> None:
    """Apply every axis value once so that structural mistakes fail now.

    Value errors (a restitution of 1.5) surface per point later, as failed
    points; a parameter that cannot apply to the base config (``p`` for a
    three-species mixture) is a mistake in the sweep file and fails here.
    The number of points is checked first: before any is made.
    """
    n_points = math.prod(spec.shape)
    shape = " x ".join(map(str, spec.shape))
    if n_points > MAX_POINTS:
        raise ConfigError(f"[sweep] {shape} = {n_points} points: more than {MAX_POINTS}; "
                          "split the sweep into several")
    check_memory(n_points * BYTES_PER_POINT, f"[sweep] {shape} = {n_points} points")
    species = None
    probes = []
    if spec.combine == "product":
        # the first point and, per axis, every value with the others at index 0
        for k, axis in enumerate(spec.axes):
            for j in range(axis.size):
                position = [0] * len(spec.axes)
                position[k] = j
                probes.append(int(np.ravel_multi_index(position, spec.shape)))
    else:
        probes = list(range(spec.n_points))
    for index in sorted(set(probes)):
        try:
            config = spec.config(index)
        except ParameterError:
            continue
        masses = (config.get("mixture") or {}).get("masses")
        if masses is None:
            raise ConfigError("the sweep file has no [mixture] masses")
        if species is None:
            species = len(masses)
        elif len(masses) != species:
            raise ConfigError(
                f"every point of a sweep must have the same number of species; the "
                f"points have {species} and {len(masses)} (masses = {masses})"
            )
    if species is not None:
        _check_species_lengths(spec, species)


def _check_species_lengths(spec: SweepSpec, species: int) -> None:
    """Every list of a per-species axis (diameters, fractions, ...) has one value per
    species, every matrix one row and column per species.

    Points share one ``species`` dimension in the results: a list of another length
    cannot be laid out beside the others, so it is refused before any point runs (it is
    a mistake in the sweep file, not a value one point may fail on).
    """
    for axis in spec.axes:
        kind = PARAMETERS[axis.name].kind if axis.name in PARAMETERS else "number"
        if kind not in ("vector", "matrix"):
            continue
        for value in axis.values:
            if kind == "vector" and len(value) != species:
                raise ConfigError(
                    f"[sweep] {axis.name}: the list {value!r} has {len(value)} "
                    f"value{'s' if len(value) != 1 else ''}; every point's list needs "
                    f"{species}, one per species")
            if kind == "matrix" and (len(value) != species or not all(
                    isinstance(row, (list, tuple)) and len(row) == species for row in value)):
                raise ConfigError(
                    f"[sweep] {axis.name}: the matrix {value!r} is not {species} x {species}; "
                    f"every point's matrix needs one row and one column per species")
