"""TOML configuration files: one schema for theory, simulation, pdf and sweeps.

A config has the sections below; every key is optional except where the
model needs it, and an unknown section or key is refused with the nearest
valid name suggested::

    [mixture]
    masses = [1.0, 0.5]
    fractions = [0.5, 0.5]
    restitution = [[0.5, 0.5], [0.5, 0.5]]   # r_11 r_12 / r_21 r_22; or one number for all
    dimension = 1           # velocity components d >= 1 (default 1, the paper's model)
    [bath]
    friction = 0.005        # Gamma; 0 means pure white noise
    noise = 0.005           # D; or `temperature = 1.0` (T_b) when friction > 0
    [collisions]
    tau_c = 25.0            # the Maxwell kernel (the default): mean time between collisions
    [theory]
    order = 8               # highest moment order

Without a ``[bath]`` section, or with ``friction = 0`` and ``noise = 0``, the
gas has no bath and cools freely (:attr:`granmix.Model.is_cooling`).

Inelastic hard spheres (rods, disks, spheres) take, instead of ``tau_c``::

    [mixture]
    diameters = [1.0, 1.2]  # sigma_a, one per species
    [collisions]
    kernel = "hard_spheres" # default "maxwell"
    density = 0.01          # number density n
    contact_value = 1.0     # chi (Enskog), optional, default 1

(:class:`granmix.model.Collisions`), and the ``[bath]`` may be left out (free cooling).

And ``[simulation]`` (:class:`granmix.simulation.SimulationSettings`), ``[pdf]``
(``granmix pdf``) and ``[sweep]`` (:mod:`granmix.sweep.spec`). :data:`SCHEMA`
lists every key of every section.
"""

from __future__ import annotations

import copy
import difflib
import tomllib
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

from .errors import ConfigError, ParameterError
from .model import KERNELS, Bath, Collisions, Mixture, Model

__all__ = [
    "PAPER_MIXTURE",
    "SCHEMA",
    "SIMULATION_KEYS",
    "SIMULATION_SCHEMA",
    "SWEEP_CONTROL_KEYS",
    "SWEEP_MODEL_KEYS",
    "SWEEP_RULE_AXES",
    "HARD_SPHERE_REFUSED",
    "HARD_SPHERE_SETTINGS",
    "check_keys",
    "hard_sphere_settings_values",
    "did_you_mean",
    "load_config",
    "model_from_config",
    "restitution_matrix",
]

#: The [simulation] keys, each with its kind ("integer", "number", "string" or "vector":
#: a list of numbers) and a line of help: the fields of
#: :class:`granmix.simulation.SimulationSettings`, which validates their values (the
#: simulation reads this table; config imports no simulation). ``granmix simulate``
#: makes one flag of each (``n_particles`` -> ``--n-particles``), sweeps parse axes by
#: the kind.
SIMULATION_SCHEMA: Mapping[str, tuple[str, str]] = MappingProxyType({
    "n_particles": ("integer", "particles per replica, N >= 2 (hard spheres: N >= 4, at "
                    "least 2 per species; default 10000)"),
    "scheme": ("string", "exact (continuous time, no time step) or paper (split step dt)"),
    "dt": ("number", "time step of the paper scheme (default tau_c / 25)"),
    "t_equilibrate": ("number", "time run before measuring (default 5 tau; hard spheres: collisions "
                      "per particle, default 20)"),
    "t_run": ("number", "time measured (default 100 tau, at least 200 tau_c; hard spheres: "
              "collisions per particle, default 200)"),
    "sample_every": ("number", "length of a measurement window (default t_run / 1000; hard "
                     "spheres: collisions per particle between snapshots, default 1)"),
    "seed": ("integer", "seed of the run (replica k uses child k of its SeedSequence)"),
    "replicas": ("integer", "independent systems merged into one estimate (default 1)"),
    "moments_order": ("integer", "highest even moment measured (default 16; hard spheres 8)"),
    "initial_temperatures": ("vector", "initial Gaussian temperatures T_a, one per species"),
    "initial_state": ("string", "a run file of granmix simulate: start from its final state"),
    "histogram_bins": ("integer", "bins of each histogram (default 400)"),
    "histogram_c_max": ("number", "the c histogram covers [-c_max, c_max] (default 8)"),
    "histogram_v_max": ("number", "the v histogram covers [-v_max, v_max]"),
    "batches": ("integer", "batches per replica for the batch-means errors (default 20)"),
    "checkpoint_every": ("number", "wall-clock seconds between checkpoints (default 300)"),
    "threads": ("integer", "threads running replicas (results do not depend on it)"),
})

#: Keys of [simulation] (:data:`SIMULATION_SCHEMA`).
SIMULATION_KEYS = frozenset(SIMULATION_SCHEMA)

#: [sweep] keys that control the sweep rather than name a parameter
#: (:data:`granmix.sweep.spec.CONTROL_KEYS` says what each does).
SWEEP_CONTROL_KEYS = frozenset({"simulate", "seed", "rule", "combine", "order", "chunk_size"})

#: [sweep] keys that set a number of [mixture], [bath] or [collisions] per point
#: (:data:`granmix.sweep.spec.PARAMETERS` says how each edits the point's config).
SWEEP_MODEL_KEYS = frozenset({
    "masses", "m1", "m2", "zeta",
    "fractions", "p",
    "restitution", "r", "r11", "r22", "r12",
    "friction", "noise", "bath_temperature",
    "tau_c", "dimension", "cooling",
    "diameters", "density", "contact_value",
})

#: [simulation] keys the hard-sphere DSMC reads, and the name of each in
#: ``granmix.simulation.hard_spheres.HardSphereSettings``; its durations count
#: collisions per particle (the kernel has no fixed collision time). ``scheme``
#: ("exact" only), ``initial_temperatures`` (all equal) and ``replicas``/``threads``
#: (1 only) are read by :func:`hard_sphere_settings_values` too.
HARD_SPHERE_SETTINGS: Mapping[str, str] = MappingProxyType({
    "n_particles": "n_particles", "seed": "seed", "batches": "batches",
    "moments_order": "moments_order", "checkpoint_every": "checkpoint_every",
    "t_equilibrate": "equilibrate", "t_run": "run", "sample_every": "sample_every",
    "histogram_bins": "histogram_bins", "histogram_c_max": "histogram_c_max"})

#: [simulation] keys the hard-sphere DSMC has no use for, and why (one line each)
HARD_SPHERE_REFUSED: Mapping[str, str] = MappingProxyType({
    "dt": "has no time step (continuous time, thinning)",
    "replicas": "runs one system (no replicas: use more particles or a longer run)",
    "threads": "runs on one thread",
    "initial_state": "starts from Maxwellians (no earlier run's final state)",
    "histogram_v_max": "records histograms of c = (v - u) / sqrt(2 T_a / m_a) only "
                       "(histogram_c_max), none of v",
})


def hard_sphere_settings_values(section: Mapping[str, Any], *, where=None) -> dict[str, Any]:
    """The keyword arguments of ``HardSphereSettings`` for a ``[simulation]`` section.

    Refuses, in one line, the keys the hard-sphere DSMC has no use for
    (:data:`HARD_SPHERE_REFUSED`); ``where(key, value)`` names the key in the
    message (default ``[simulation] key = value``). The values are validated by
    ``HardSphereSettings`` itself.
    """
    if where is None:
        where = lambda key, value: f"[simulation] {key} = {value!r}"  # noqa: E731
    values: dict[str, Any] = {}
    for key, value in dict(section).items():
        if key in ("replicas", "threads") and value == 1 and not isinstance(value, bool):
            continue  # what it does anyway
        if key in HARD_SPHERE_REFUSED:
            raise ParameterError(f"{where(key, value)}: the hard-sphere simulation "
                                 f"{HARD_SPHERE_REFUSED[key]}; leave it out")
        if key == "scheme":
            if value != "exact":
                raise ParameterError(f"{where(key, value)}: the hard-sphere simulation has the "
                                     "scheme 'exact' only (continuous time, no time step)")
            continue
        if key == "initial_temperatures":
            temps = list(value) if isinstance(value, (list, tuple)) else [value]
            if not temps or len(set(temps)) != 1:
                raise ParameterError(f"{where(key, value)}: the hard-sphere simulation starts "
                                     "every species at one temperature; give equal values")
            values["initial_temperature"] = temps[0]
            continue
        if key not in HARD_SPHERE_SETTINGS:
            raise ParameterError(f"{where(key, value)}: not a [simulation] key"
                                 f"{did_you_mean(str(key), HARD_SPHERE_SETTINGS)}")
        values[HARD_SPHERE_SETTINGS[key]] = value
    for key in ("equilibrate", "run", "sample_every", "checkpoint_every", "histogram_c_max"):
        value = values.get(key)
        if isinstance(value, int) and not isinstance(value, bool):
            values[key] = float(value)
    return values


#: [sweep] keys that are the axes of a derived-parameter rule (:data:`granmix.sweep.spec.RULES`).
SWEEP_RULE_AXES = frozenset({"x", "y"})

#: The keys allowed in each section, the one definition of the file format: a section
#: or key not listed here is refused. Read-only: no module adds keys at import time.
SCHEMA: Mapping[str, frozenset[str]] = MappingProxyType({
    "mixture": frozenset({"masses", "fractions", "restitution", "dimension", "diameters"}),
    "bath": frozenset({"friction", "noise", "temperature"}),
    "collisions": frozenset({"tau_c", "kernel", "density", "contact_value"}),
    "theory": frozenset({"order", "arithmetic"}),
    "simulation": SIMULATION_KEYS,
    "pdf": frozenset({"c_max", "v_max", "points", "sonine_orders"}),
    # every [simulation] key but seed (a control key) can be swept as well
    "sweep": SWEEP_CONTROL_KEYS | SWEEP_MODEL_KEYS | SWEEP_RULE_AXES | SIMULATION_KEYS,
})

#: The mixture of the paper's Fig. ``figdistrib`` (m1 = 1, m2 = 0.5, p = 1/2, r = 0.5,
#: tau_b1 = m1 / Gamma = 200, tau_c = 25, T_b = 1): the default of ``granmix theory``.
PAPER_MIXTURE: dict[str, dict[str, Any]] = {
    "mixture": {
        "masses": [1.0, 0.5],
        "fractions": [0.5, 0.5],
        "restitution": [[0.5, 0.5], [0.5, 0.5]],
    },
    "bath": {"friction": 0.005, "temperature": 1.0},
    "collisions": {"tau_c": 25.0},
}


def did_you_mean(name: str, valid) -> str:
    """``"; did you mean 'x'?"`` for the valid name nearest ``name``, else the list of them all."""
    close = difflib.get_close_matches(name, sorted(valid), n=1, cutoff=0.5)
    return f"; did you mean {close[0]!r}?" if close else f"; valid keys: {', '.join(sorted(valid))}"


def check_keys(config: Mapping[str, Any], *, source: str | None = "config") -> None:
    """Refuse unknown sections and keys, naming the nearest valid one.

    ``source`` (a file name) starts the message; None leaves it out.
    """
    where = f"{source}: " if source else ""
    for section, body in config.items():
        if section not in SCHEMA:
            raise ConfigError(f"{where}unknown section [{section}]{did_you_mean(section, SCHEMA)}")
        if not isinstance(body, Mapping):
            raise ConfigError(f"{where}[{section}] must be a table of keys, got {body!r}")
        for key in body:
            if key not in SCHEMA[section]:
                raise ConfigError(
                    f"{where}unknown key {key!r} in [{section}]{did_you_mean(key, SCHEMA[section])}"
                )


def load_config(path: str | Path) -> dict[str, Any]:
    """Read and check a TOML config file.

    Raises
    ------
    ConfigError
        For a missing or unreadable file, malformed TOML (with its line
        number), or an unknown section or key.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark (Windows editors) is not TOML
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, expected a TOML config file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigError(f"{path}: cannot read the config file ({error})") from None
    try:
        config = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: malformed TOML: {error}") from None
    check_keys(config, source=str(path))
    return config


def merged(base: Mapping[str, Any], overrides: Mapping[str, Mapping[str, Any]]) -> dict:
    """A deep copy of ``base`` with the keys of ``overrides`` replaced section by section."""
    out = copy.deepcopy(dict(base))
    for section, body in overrides.items():
        out.setdefault(section, {}).update(body)
    return out


def restitution_matrix(value: Any, n_species: int):
    """``[mixture] restitution`` as given: a number r means r_ab = r for every pair.

    Anything but a number is returned as it is (the model checks the matrix).
    """
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return [[value] * n_species for _ in range(n_species)]
    return value


def model_from_config(config: Mapping[str, Any]) -> Model:
    """Build the :class:`~granmix.Model` of a checked config (see the module docstring)."""
    check_keys(config)
    mixture = config.get("mixture", {})
    bath = config.get("bath", {})
    collisions = config.get("collisions", {})
    kernel = collisions.get("kernel", "maxwell")
    if kernel not in KERNELS:
        raise ConfigError(f"[collisions] kernel = {kernel!r}: expected one of "
                          f"{', '.join(map(repr, KERNELS))}{did_you_mean(str(kernel), KERNELS)}")
    hard_spheres = kernel == "hard_spheres"
    for section, key in (("mixture", "diameters"), ("collisions", "density"),
                         ("collisions", "contact_value"), ("collisions", "tau_c")):
        if (key == "tau_c") == hard_spheres and key in config.get(section, {}):
            raise ConfigError(
                f"[{section}] {key}: not a parameter of the {kernel!r} kernel; "
                + ("the hard-sphere rate follows from density and diameters, leave tau_c out"
                   if hard_spheres else 'set [collisions] kernel = "hard_spheres" or leave it out'))
    required = [("mixture", "masses")] + (
        [("mixture", "diameters"), ("collisions", "density")] if hard_spheres
        else [("collisions", "tau_c")])
    for section, key in required:
        if key not in config.get(section, {}):
            raise ConfigError(f"[{section}] {key} is missing")
    masses = mixture["masses"]
    if not isinstance(masses, list):
        raise ParameterError(f"masses = {masses!r}: expected a list of numbers, one per species")
    n = len(masses)
    fractions = mixture.get("fractions", [1.0] if n == 1 else None)
    if fractions is None:
        raise ConfigError("[mixture] fractions is missing (number fractions, summing to 1)")
    if "restitution" not in mixture:
        raise ConfigError("[mixture] restitution is missing (a number or an S x S matrix)")
    restitution = restitution_matrix(mixture["restitution"], n)
    if "bath" not in config or (hard_spheres and not bath):
        bath_model = Bath(friction=0, noise=0)  # no bath: free cooling
    elif "friction" not in bath:
        raise ConfigError(
            "[bath] friction is missing (Gamma >= 0; leave out the whole [bath] section "
            "for a freely cooling gas)"
        )
    elif ("noise" in bath) == ("temperature" in bath):
        raise ConfigError(
            "[bath]: give exactly one of noise (D) and temperature (T_b = D / friction)"
        )
    elif "noise" in bath:
        bath_model = Bath(friction=bath["friction"], noise=bath["noise"])
    else:
        bath_model = Bath.from_temperature(bath["friction"], bath["temperature"])
    if hard_spheres:
        diameters = mixture["diameters"]
        if not isinstance(diameters, list):
            raise ParameterError(
                f"diameters = {diameters!r}: expected a list of numbers, one per species")
        return Model(
            mixture=Mixture(masses=masses, fractions=fractions, restitution=restitution,
                            dimension=mixture.get("dimension", 1)),
            bath=bath_model,
            collisions=Collisions(kernel=kernel, diameters=diameters,
                                  density=collisions["density"],
                                  contact_value=collisions.get("contact_value", 1)),
        )
    return Model(
        mixture=Mixture(masses=masses, fractions=fractions, restitution=restitution,
                        dimension=mixture.get("dimension", 1)),
        bath=bath_model,
        tau_c=collisions["tau_c"],
    )
