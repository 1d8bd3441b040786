"""The run file: the Dataset a simulation returns and ``granmix simulate`` saves.

This module owns its schema: :func:`run_dataset` builds it from a finished
(or interrupted) run, and the readers take back what other parts need from
a saved one: :func:`model_of`, :func:`settings_of`,
:func:`finite_size_inputs` (for the exact finite-N theory), :func:`initial_state`
(a later run's start) and :func:`load_run` (open and check a file). A run of the
hard-sphere kernel (attribute ``kernel = "hard_spheres"``, :func:`is_hard_sphere_run`)
has the schema of :func:`hard_sphere_dataset`.

Schema (S species, K = moments_order / 2, W windows, B histogram bins,
R replicas, N particles)

Every variable and coordinate has ``long_name`` and ``units`` (the model's
units, ``granmix.names.UNITS_CONVENTION``); the names are those of a
sweep file (``granmix.names``).

coordinates
    ``species`` and ``partner`` (1..S), ``order`` (2, 4, .., 2K), ``sonine_order`` (2..K),
    ``time`` (window centres, time), ``v`` and ``c`` (bin centres; velocity,
    dimensionless), ``replica`` (0..R-1). There is no ``particle`` coordinate
    (8 bytes per particle; xarray gives 0..N-1 on access).
stationary estimates, each with ``_error`` (one standard error)
    ``temperature`` (S; energy), ``temperature_ratio`` (binary only),
    ``moment`` (S, order; velocity^n), ``sonine`` (S, sonine_order).
reliability of the errors
    ``moment_effective_samples`` (S, order), ``moment_error_reliable``,
    ``sonine_error_reliable`` (booleans).
time series
    ``moment_series`` (time, S, order; per window), ``sample_count`` (time, S).
histograms
    ``histogram_v`` (S, v; P(v), 1/velocity) and ``histogram_c`` (S, c;
    f(c)), with ``_error`` (batch means: the delete-one-batch jackknife over
    the histograms counted per batch of windows, all replicas' batches pooled)
    and ``_count`` (raw counts); ``histogram_v_batch_count`` and
    ``histogram_c_batch_count`` (histogram_batch, S, bins) the counts of each
    batch, ``histogram_batch_samples`` (histogram_batch, S) its samples;
    ``c_scale`` (S; velocity): c = v / c_scale.
final state
    ``final_velocity`` (replica, particle), ``particle_species`` (particle; int16).
d-vector velocities or free cooling (attributes ``dimension`` d and ``cooling``)
    ``final_velocity`` is (replica, particle, component); ``moment`` holds
    :math:`\\langle|\\mathbf v|^{2k}\\rangle`, ``temperature`` :math:`m_a\\langle|\\mathbf v|^2\\rangle/d`,
    ``sonine`` the coefficients of order d/2 - 1, ``histogram_v``/``histogram_c``
    are per component and ``histogram_speed`` (S, speed) the density of :math:`|c|`.
    Free cooling: every velocity measured is the scaled :math:`\\mathbf v/\\sqrt{T_g(t)}`,
    so ``temperature`` is :math:`T_a/T_g` and ``moment`` the scaled moments of the
    homogeneous cooling state; ``cooling_rate`` (with ``_error``) is
    :math:`\\Lambda\\tau_c`, :math:`\\Lambda = -d\\ln T_g/dt`, from ``log_global_temperature``
    (replica, time_edge): :math:`\\ln T_g` of the physical velocities at the window
    edges; the state's velocities are the physical ones times
    ``2^velocity_doublings`` (replica).
parameters
    ``mass``, ``fraction`` (S) and ``restitution`` (S, partner), floats.
attributes
    ``model`` and ``settings`` (JSON), ``seed``, ``scheme``, ``n_particles``,
    ``replicas``, ``species_counts``, ``initial_temperatures``,
    ``t_equilibrate``, ``t_run_measured``, ``sample_every``, ``dt`` (0 for
    ``exact``), ``complete`` (0 for a partial result), ``wall_time``,
    ``n_collisions``, ``n_batches``, ``error_method``, ``batch_duration``,
    ``batch_lag1_correlation``, ``relaxation_time`` (tau, where the caller
    gave it), ``frame``, ``c_definition``, ``provenance`` (JSON), the scalar
    parameters ``friction``, ``noise``, ``tau_c``, ``dimension`` and
    ``bath_temperature`` (with friction > 0) as numbers, ``Conventions``,
    ``units_convention`` and ``species_numbering``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import names
from ..errors import GranmixError, ParameterError
from ..model import Model, model_from_description
from .estimators import (
    RELIABLE_EFFECTIVE_SAMPLES,
    REPLICA_ERROR_MIN,
    batch_totals,
    check_batches,
    error_effective_samples,
    jackknife,
    stationary_estimates,
    with_replica_errors,
)
from .settings import SimulationSettings

__all__ = [
    "RunSummary",
    "finite_size_inputs",
    "hard_sphere_dataset",
    "initial_state",
    "is_hard_sphere_run",
    "load_run",
    "model_of",
    "run_dataset",
    "settings_of",
]


# --------------------------------------------------------------------------
# the writer
# --------------------------------------------------------------------------
def run_dataset(run, replicas):
    """The run file of ``run`` (a :class:`~granmix.simulation.Run`, read only).

    ``replicas`` are its replicas' arrays with every buffered sample recorded
    (the run's own, or flushed copies of them for an unfinished run); the
    estimates are batch means over ``run.windows_done`` windows, jackknifed
    (``granmix.simulation.estimators``). Warns through ``estimators.check_batches``.
    """
    import xarray as xr

    from ..io import provenance

    s, m = run.settings, run.float_model
    S, K = run.n_species, run.K
    W = run.windows_done
    c_inv = run.c_inv
    n_batches = min(s.batches, W)
    batch_sums, batch_counts, per_replica_mu2 = [], [], []
    for rep in replicas:
        bs, bc = batch_totals(rep.sums[:W], rep.counts[:W], n_batches)
        batch_sums.append(bs)
        batch_counts.append(bc)
        with np.errstate(invalid="ignore", divide="ignore"):
            per_replica_mu2.append(bs[..., 0] / bc / c_inv ** 2)
    if getattr(run, "cooling", False):
        # the cooling rate per batch: -d ln T_g / dt from the log-energies at the edges
        rates = []
        for rep in replicas:
            edges = np.linspace(0, W, n_batches + 1).round().astype(int)
            log_e = rep.log_energy[edges]
            rates.append(-np.diff(log_e) / (np.diff(edges) * run.window_dt))
        rates = np.concatenate(rates)
        # in units of 1/tau_c, as granmix theory and the sweeps give it
        tau_c = float(run.model.tau_c)
        cooling_rate = (float(np.mean(rates)) * tau_c,
                        float(np.std(rates, ddof=1) / math.sqrt(rates.size)) * tau_c)
    replica_sums = np.array([[[math.fsum(bs[:, a, k]) for k in range(K)]
                              for a in range(S)] for bs in batch_sums])
    replica_counts = np.array([bc.sum(axis=0) for bc in batch_counts])
    batch_sums = np.concatenate(batch_sums)
    batch_counts = np.concatenate(batch_counts)
    vector = getattr(run, "vector", False)
    d = run.dimension if vector else 1
    estimates = stationary_estimates(batch_sums, batch_counts, c_inv, m.masses, K,
                                     dimension=d)
    estimates = with_replica_errors(estimates, replica_sums, replica_counts, c_inv,
                                    m.masses, K, dimension=d)
    batch_duration = W * run.window_dt / n_batches
    # the warning points at the caller of Run.dataset
    rho = check_batches(np.array(per_replica_mu2), batch_duration, run.relaxation_time,
                        stacklevel=4)

    # time series, merged over replicas in replica order
    series_sums = sum(rep.sums[:W] for rep in replicas)
    series_counts = sum(rep.counts[:W] for rep in replicas)
    k = np.arange(1, K + 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        series = series_sums / series_counts[..., None] * c_inv[:, None] ** (-2.0 * k)

    bins = s.histogram_bins
    v_edges = np.linspace(-run.v_max, run.v_max, bins + 1)
    c_edges = np.linspace(-s.histogram_c_max, s.histogram_c_max, bins + 1)
    hist_v = sum(rep.hist_v for rep in replicas)
    hist_c = sum(rep.hist_c for rep in replicas)
    # all samples, in and out of range (an unfinished run's histograms also hold those of
    # the window it stopped in)
    samples = sum(rep.counts.sum(axis=0) for rep in replicas).astype(float)
    batch_samples, batch_hist = _histogram_batches(run, replicas)
    with np.errstate(invalid="ignore", divide="ignore"):
        # in d > 1 every sample adds d components to the histograms of v and c
        norm_v = 1.0 / (d * samples[:, None] * np.diff(v_edges)[None])
        norm_c = 1.0 / (d * samples[:, None] * np.diff(c_edges)[None])
        # a species with fraction 0 has no samples: NaN densities, without warnings
        density_v, density_c = hist_v * norm_v, hist_c * norm_c
    density_v_error = _histogram_density(batch_hist["hist_v"], d * batch_samples,
                                         np.diff(v_edges))[1]
    density_c_error = _histogram_density(batch_hist["hist_c"], d * batch_samples,
                                         np.diff(c_edges))[1]

    c_centres = 0.5 * (c_edges[1:] + c_edges[:-1])
    if vector:
        # the moments are of |c|: their effective samples from the histogram of |c|
        s_edges = np.linspace(0.0, s.histogram_c_max, bins + 1)
        s_centres = 0.5 * (s_edges[1:] + s_edges[:-1])
        hist_s = sum(rep.hist_s for rep in replicas)
        effective = error_effective_samples(hist_s, s_centres, K, samples)
        with np.errstate(invalid="ignore", divide="ignore"):
            norm_s = 1.0 / (samples[:, None] * np.diff(s_edges)[None])
            density_s = hist_s * norm_s
        density_s_error = _histogram_density(batch_hist["hist_s"], batch_samples,
                                             np.diff(s_edges))[1]
    else:
        effective = error_effective_samples(hist_c, c_centres, K, samples)
    reliable = effective >= RELIABLE_EFFECTIVE_SAMPLES
    # a_n is a combination of mu_2 .. mu_2n
    sonine_reliable = np.logical_and.accumulate(reliable, axis=1)[:, 1:]

    species = np.arange(1, S + 1)
    order = 2 * k
    times = run.window_t0 + (np.arange(W) + 0.5) * run.window_dt
    if vector:
        final = np.stack([rep.state[:, :d] for rep in replicas])
    else:
        final = np.stack([rep.state[:, 0] for rep in replicas])
    collisions = int(sum(int(rep.ints[1]) for rep in replicas))
    data = {
        "temperature": (("species",), estimates["temperature"][0]),
        "temperature_error": (("species",), estimates["temperature"][1]),
        "moment": (("species", "order"), estimates["moment"][0]),
        "moment_error": (("species", "order"), estimates["moment"][1]),
        "sonine": (("species", "sonine_order"), estimates["sonine"][0]),
        "sonine_error": (("species", "sonine_order"), estimates["sonine"][1]),
        "moment_effective_samples": (("species", "order"), effective),
        "moment_error_reliable": (("species", "order"), reliable),
        "sonine_error_reliable": (("species", "sonine_order"), sonine_reliable),
        "moment_series": (("time", "species", "order"), series),
        "sample_count": (("time", "species"), series_counts),
        "histogram_v": (("species", "v"), density_v),
        "histogram_v_error": (("species", "v"), density_v_error),
        "histogram_v_count": (("species", "v"), hist_v),
        "histogram_c": (("species", "c"), density_c),
        "histogram_c_error": (("species", "c"), density_c_error),
        "histogram_c_count": (("species", "c"), hist_c),
        "histogram_v_batch_count": (("histogram_batch", "species", "v"), batch_hist["hist_v"]),
        "histogram_c_batch_count": (("histogram_batch", "species", "c"), batch_hist["hist_c"]),
        "histogram_batch_samples": (("histogram_batch", "species"), batch_samples),
        "c_scale": (("species",), 1.0 / c_inv),
        "final_velocity": ((("replica", "particle", "component") if vector
                            else ("replica", "particle")), final),
        # int16 from the start: an int64 temporary would cost 8 bytes per particle
        "particle_species": (("particle",),
                             np.repeat(species.astype(np.int16), run.counts_per_species)),
    }
    if S == 2:
        data["temperature_ratio"] = ((), estimates["temperature_ratio"][0])
        data["temperature_ratio_error"] = ((), estimates["temperature_ratio"][1])
    if vector:
        data["histogram_speed"] = (("species", "speed"), density_s)
        data["histogram_speed_error"] = (("species", "speed"), density_s_error)
        data["histogram_speed_count"] = (("species", "speed"), hist_s)
        data["histogram_speed_batch_count"] = (("histogram_batch", "species", "speed"),
                                               batch_hist["hist_s"])
    if getattr(run, "cooling", False):
        data["cooling_rate"] = ((), cooling_rate[0])
        data["cooling_rate_error"] = ((), cooling_rate[1])
        # ln T_g(t) of the physical velocities at the window edges, per replica
        log_tg = np.stack([rep.log_energy[:W + 1] for rep in replicas]) + math.log(
            2.0 / (s.n_particles * d))
        data["log_global_temperature"] = (("replica", "time_edge"), log_tg)
        data["velocity_doublings"] = (("replica",),
                                      np.array([int(rep.ints[2]) for rep in replicas]))
    # the model's per-species parameters as numbers (the "model" attribute keeps the
    # exact description for round-tripping)
    data["mass"] = (("species",), np.array([float(x) for x in m.masses]))
    data["fraction"] = (("species",), np.array([float(x) for x in m.fractions]))
    data["restitution"] = (("species", "partner"),
                           np.array([[float(r) for r in row] for row in m.restitution]))
    data = {name: (*value, names.attrs(name)) for name, value in data.items()}
    coords = {
        "species": species, "partner": species, "order": order,
        "sonine_order": np.arange(2, K + 1),
        "time": times, "v": 0.5 * (v_edges[1:] + v_edges[:-1]),
        "c": 0.5 * (c_edges[1:] + c_edges[:-1]),
        # no "particle" coordinate: 8 bytes per particle for 0..N-1 (xarray gives the
        # same range on access); a run of N = 1e8 must fit in memory
        "replica": np.arange(len(replicas)),
        "histogram_batch": np.arange(1, batch_samples.shape[0] + 1),
    }
    if vector:
        coords["speed"] = s_centres
        coords["component"] = np.arange(d)
    if getattr(run, "cooling", False):
        coords["time_edge"] = run.window_t0 + np.arange(W + 1) * run.window_dt
    coords = {name: (name, values, names.attrs(name)) for name, values in coords.items()}
    attrs = {
        "title": "granmix Monte Carlo simulation",
        "Conventions": "CF-1.8",
        "units_convention": names.UNITS_CONVENTION,
        "species_numbering": names.SPECIES_NUMBERING,
        "model": json.dumps(run.model.describe()),
        "settings": json.dumps(s.to_mapping()),
        "seed": s.seed,
        "scheme": s.scheme,
        "n_particles": s.n_particles,
        "replicas": s.replicas,
        "species_counts": run.counts_per_species,
        # the Gaussian start (each species' mean velocity removed), for the exact
        # finite-N theory of a run (granmix.theory.finite_size_temperatures)
        "initial_temperatures": run.initial_temperatures(),
        "t_equilibrate": run.t_equilibrate,
        "t_run_measured": W * run.window_dt,
        "sample_every": run.window_dt,
        "dt": run.dt if run.dt is not None else 0.0,
        "complete": int(run.done),
        "wall_time": run.wall_time,
        "n_collisions": collisions,
        "n_batches": int(batch_counts.shape[0]),
        "error_method": "jackknife over batches" + (
            ", or over replicas where larger" if len(replicas) >= REPLICA_ERROR_MIN else ""),
        "batch_duration": batch_duration,
        "batch_lag1_correlation": rho,
        "frame": "centre of mass (exact Galilean shift; friction = 0)"
        if run.mean_frame or getattr(run, "cooling", False) else "laboratory",
        "c_definition": (
            "c = v / c_scale, c_scale = sqrt(2 mu_2) of the snapshot at "
            "the end of equilibration" if not vector else
            "c = v / c_scale, c_scale = sqrt(2 <|v|^2> / d) of the snapshot at the end "
            "of equilibration (|c|^2 = m |v|^2 / (2 T_a))"
            + ("; v are the scaled velocities v / sqrt(T_g(t)), T_g(t) the instantaneous "
               "global temperature" if getattr(run, "cooling", False) else "")),
        "dimension": d,
        "cooling": int(getattr(run, "cooling", False)),
        "provenance": json.dumps(provenance()),
    }
    if run.relaxation_time is not None:
        attrs["relaxation_time"] = run.relaxation_time
    # the scalar parameters as numbers (per species ones are the variables mass, fraction
    # and restitution)
    attrs.update(friction=float(m.bath.friction), noise=float(m.bath.noise),
                 tau_c=float(m.tau_c), dimension=int(m.dimension))
    if m.bath.friction > 0:
        attrs["bath_temperature"] = float(m.bath_temperature)
    return xr.Dataset(data, coords=coords, attrs=attrs)


# --------------------------------------------------------------------------
# the readers
# --------------------------------------------------------------------------
def load_run(path: str | Path):
    """Read a saved run into memory, refusing a file that is not one.

    Raises
    ------
    GranmixError
        No such file, not a NetCDF file, or a NetCDF file that
        ``granmix simulate`` did not write.
    """
    from ..io import load_netcdf

    dataset = load_netcdf(path)
    if "temperature" not in dataset or "model" not in dataset.attrs:
        raise GranmixError(f"{path}: not a run written by granmix simulate")
    return dataset


class RunSummary:
    """A saved run read without xarray, for summaries (``granmix show``).

    The variables a summary reads, as arrays (``run["temperature"].values``,
    ``run.temperature[a]``), the attributes (``run.attrs``) and the sizes of the
    dimensions of coordinates (``run.sizes``). Reading through h5py directly keeps
    xarray, pandas and dask (which xarray imports where it is installed) out of a
    command that prints a table: seconds at every start.
    """

    def __init__(self, path: str | Path):
        import h5py

        from ..io import one_line, readable_netcdf_path

        path = readable_netcdf_path(path)
        try:
            with h5py.File(path, "r") as f:
                self.attrs = {key: _plain_attribute(value) for key, value in f.attrs.items()
                              if not key.startswith("_")}
                self._arrays = {name: _decoded(f[name]) for name in f
                                if name in _SUMMARY_VARIABLES and isinstance(f[name], h5py.Dataset)}
        except Exception as error:  # h5py reports a damaged file as KeyError, OSError, ...
            raise GranmixError(
                f"{path}: not a NetCDF file, or a damaged one ({one_line(error)})") from None
        if "temperature" not in self._arrays or "model" not in self.attrs:
            raise GranmixError(f"{path}: not a run written by granmix simulate")
        self.sizes = {dim: len(self._arrays[dim]) for dim in ("species", "order", "sonine_order")
                      if dim in self._arrays}

    def __contains__(self, name: str) -> bool:
        return name in self._arrays

    def __getitem__(self, name: str) -> np.ndarray:
        return _Values(self._arrays[name])

    def __getattr__(self, name: str):
        arrays = self.__dict__.get("_arrays", {})
        if name in arrays:
            return _Values(arrays[name])
        raise AttributeError(name)


class _Values(np.ndarray):
    """An array that also answers ``.values`` (as an xarray variable does)."""

    def __new__(cls, array):
        return np.asarray(array).view(cls)

    @property
    def values(self) -> np.ndarray:
        return np.asarray(self)


#: what :func:`granmix.cli.simulate.summary` reads (not the large arrays of a run)
_SUMMARY_VARIABLES = frozenset({
    "species", "order", "sonine_order", "temperature", "temperature_error",
    "temperature_ratio", "temperature_ratio_error", "moment", "moment_error", "sonine",
    "sonine_error", "moment_error_reliable", "sonine_error_reliable",
    # free cooling (Maxwell and hard spheres)
    "cooling_rate", "cooling_rate_error",
    # hard spheres
    "collision_frequency", "collision_frequency_error",
    "reduced_cooling_rate", "reduced_cooling_rate_error", "reduced_collision_frequency",
    "reduced_collision_frequency_error", "bound_speed",
})


def _decoded(variable) -> np.ndarray:
    values = variable[()]
    if variable.attrs.get("dtype") == "bool":  # xarray stores booleans as int8
        values = values.astype(bool)
    return np.asarray(values)


def _plain_attribute(value):
    """A NetCDF attribute as xarray gives it: one-element arrays as scalars, text as str."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.size == 1:
        return value.reshape(()).item() if value.dtype.kind in "OSU" else value.reshape(())[()]
    return value


def model_of(dataset) -> Model:
    """The model a saved run simulated (its ``model`` attribute)."""
    return model_from_description(json.loads(dataset.attrs["model"]))


def settings_of(dataset) -> SimulationSettings:
    """The settings a saved run was started with (its ``settings`` attribute)."""
    return SimulationSettings.from_mapping(json.loads(dataset.attrs["settings"]))


def finite_size_inputs(dataset) -> dict[str, Any] | None:
    """What the exact finite-N theory needs of a saved run, from its attributes.

    ``{"counts", "window", "initial_temperatures"}`` for
    :func:`granmix.theory.finite_size_temperatures`, or None for a run that
    started from an earlier run's final state (its modes have their own
    history) or a file written before these attributes.
    """
    attrs = dataset.attrs
    settings = json.loads(attrs.get("settings", "{}"))
    if "initial_temperatures" not in attrs or settings.get("initial_state"):
        return None
    start = float(attrs["t_equilibrate"])
    return {
        "counts": np.atleast_1d(attrs["species_counts"]).astype(np.int64),
        "window": (start, start + float(attrs["t_run_measured"])),
        "initial_temperatures": np.atleast_1d(attrs["initial_temperatures"]).astype(float),
    }


def initial_state(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """The final state of a saved run, for ``settings.initial_state``.

    Returns
    -------
    velocities : ndarray, shape (R, N), or (R, N, d) for d-vector velocities
        ``final_velocity`` of each replica (velocity; free cooling: the state's
        velocities, physical ones times ``2^velocity_doublings``).
    species : ndarray, shape (N,)
        ``particle_species`` (1..S, sorted).

    Raises
    ------
    ParameterError
        No such file, or not a run written by granmix simulate.
    """
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="h5netcdf") as earlier:
            velocities = np.asarray(earlier["final_velocity"].values, dtype=float)
            species = np.asarray(earlier["particle_species"].values)
    except FileNotFoundError:
        raise ParameterError(f"initial_state = {path!r}: no such file") from None
    except (OSError, KeyError, ValueError) as error:
        raise ParameterError(
            f"initial_state = {path!r}: not a run written by granmix simulate ({error})"
        ) from None
    if velocities.ndim == 3:  # (replica, particle, component): d-vector velocities
        return velocities, species
    return velocities.reshape(-1, velocities.shape[-1]), species


# --------------------------------------------------------------------------
# the run file of the hard-sphere kernel
# --------------------------------------------------------------------------
def hard_sphere_dataset(result):
    """The run file of a hard-sphere run (a ``granmix.simulation.hard_spheres.HardSphereResult``).

    The same names as a Maxwell run where the quantity is the same (``temperature``,
    ``temperature_ratio``, ``moment``, ``sonine``, each with ``_error``; ``mass``,
    ``fraction``, ``restitution``), and what the kernel adds:

    variables
        ``diameter`` (S; length), ``bound_speed`` (S; velocity, the thinning's bounds at
        the end); the snapshots' histograms as a Maxwell run's, ``histogram_c`` (S, c: every
        component of c) and, for d > 1, ``histogram_speed`` (S, speed: ``|c|``), with ``_error``
        (batch means: jackknife over the batches of snapshots), ``_count`` and
        ``_batch_count`` (histogram_batch, S, bins: the counts of each batch, with
        ``histogram_batch_snapshots``), and ``c_scale`` (S; velocity; attribute
        ``c_definition``); driven: ``collision_frequency`` (1/time); free cooling:
        ``cooling_rate`` (:math:`\\zeta/\\nu`: :math:`\\Lambda\\tau_c` with :math:`\\tau_c = 1/\\nu`
        the measured mean time between collisions of a particle),
        ``reduced_cooling_rate`` :math:`\\zeta/(n\\chi\\sqrt{T_g})` and
        ``reduced_collision_frequency`` :math:`\\nu/(n\\chi\\sqrt{T_g})`, all with ``_error``.
    attributes
        ``kernel`` ("hard_spheres"), ``density``, ``contact_value``, ``bound_scheme``,
        ``bound_factor``, ``candidates``, ``n_collisions``, ``violations``,
        ``acceptance_rate`` (collisions per candidate), ``violation_rate`` (violations per
        collision), durations in collisions per particle (``collisions_equilibrate``,
        ``collisions_run_measured`` as counted while measuring: with a bath the snapshots
        are ``sample_every`` / nu apart in time, nu from the equilibration's last quarter,
        so about the ``t_run`` asked for; ``sample_every``), ``physical_time`` (inf past the
        float64 range), ``log_physical_time`` (its natural logarithm, finite) and
        ``log_velocity_scale`` (free cooling: simulated velocities are
        e^log_velocity_scale times the physical ones), ``snapshots``, and as in a Maxwell
        run ``model``, ``settings`` (JSON), ``seed``, ``scheme``, ``n_particles``,
        ``species_counts``, ``complete``, ``wall_time``, ``n_batches``, ``error_method``,
        ``frame``, ``provenance``, ``dimension``, ``cooling``, ``friction``, ``noise``
        (and ``bath_temperature`` with friction > 0).

    Moments are of the snapshots of all particles (never of the colliding pairs, which
    fast particles join more often), :math:`\\langle|\\mathbf v|^{2k}\\rangle`; in free cooling
    of :math:`\\mathbf v/\\sqrt{T_g}`.
    """
    import xarray as xr

    from ..io import provenance

    m = result.model.as_float()
    s = result.settings
    S = m.n_species
    K = s.moments_order // 2
    species = np.arange(1, S + 1)
    data = {
        "temperature": (("species",), np.asarray(result.temperatures[0], dtype=float)),
        "temperature_error": (("species",), np.asarray(result.temperatures[1], dtype=float)),
        "moment": (("species", "order"), np.asarray(result.moments[0], dtype=float)),
        "moment_error": (("species", "order"), np.asarray(result.moments[1], dtype=float)),
        "sonine": (("species", "sonine_order"), np.asarray(result.sonine[0], dtype=float)),
        "sonine_error": (("species", "sonine_order"), np.asarray(result.sonine[1], dtype=float)),
        "bound_speed": (("species",), np.asarray(result.extra["bound_speed"], dtype=float)),
        "mass": (("species",), np.array([float(x) for x in m.masses])),
        "fraction": (("species",), np.array([float(x) for x in m.fractions])),
        "restitution": (("species", "partner"),
                        np.array([[float(r) for r in row] for row in m.restitution])),
        "diameter": (("species",), np.array([float(x) for x in m.collisions.diameters])),
    }
    coords_extra = {}
    if result.histograms is not None and result.snapshots:
        # the snapshots' histograms: densities over all samples (in and out of range), with
        # batch-means errors (successive snapshots are correlated: Poisson errors would be
        # too small, by 1.3-1.5 for an elastic mixture of masses 1 and 4)
        hist = result.histograms
        filled = np.asarray(hist["batch_snapshots"]) > 0
        samples = (np.asarray(hist["batch_snapshots"], dtype=float)[filled, None]
                   * np.asarray(result.extra["counts"], dtype=float)[None])  # (batch, S)
        bins = s.histogram_bins
        c_edges = np.linspace(-s.histogram_c_max, s.histogram_c_max, bins + 1)
        density, error = _histogram_density(np.asarray(hist["c_batches"])[filled],
                                             m.dimension * samples, np.diff(c_edges))
        data["histogram_c"] = (("species", "c"), density)
        data["histogram_c_error"] = (("species", "c"), error)
        data["histogram_c_count"] = (("species", "c"), np.asarray(hist["c"]))
        data["histogram_c_batch_count"] = (("histogram_batch", "species", "c"),
                                           np.asarray(hist["c_batches"])[filled])
        data["c_scale"] = (("species",), np.asarray(hist["c_scale"], dtype=float))
        data["histogram_batch_snapshots"] = (("histogram_batch",),
                                             np.asarray(hist["batch_snapshots"])[filled])
        coords_extra["histogram_batch"] = np.nonzero(filled)[0] + 1
        coords_extra["c"] = 0.5 * (c_edges[1:] + c_edges[:-1])
        if m.dimension > 1:
            s_edges = np.linspace(0.0, s.histogram_c_max, bins + 1)
            density, error = _histogram_density(np.asarray(hist["speed_batches"])[filled],
                                                samples, np.diff(s_edges))
            data["histogram_speed"] = (("species", "speed"), density)
            data["histogram_speed_error"] = (("species", "speed"), error)
            data["histogram_speed_count"] = (("species", "speed"), np.asarray(hist["speed"]))
            data["histogram_speed_batch_count"] = (("histogram_batch", "species", "speed"),
                                                   np.asarray(hist["speed_batches"])[filled])
            coords_extra["speed"] = 0.5 * (s_edges[1:] + s_edges[:-1])
    if result.temperature_ratio is not None:
        data["temperature_ratio"] = ((), float(result.temperature_ratio[0]))
        data["temperature_ratio_error"] = ((), float(result.temperature_ratio[1]))
    if m.is_cooling:
        for name, value in (("cooling_rate", result.cooling_per_collision),
                            ("reduced_cooling_rate", result.cooling_rate),
                            ("reduced_collision_frequency", result.collision_frequency)):
            data[name] = ((), float(value[0]))
            data[f"{name}_error"] = ((), float(value[1]))
    else:
        data["collision_frequency"] = ((), float(result.collision_frequency[0]))
        data["collision_frequency_error"] = ((), float(result.collision_frequency[1]))
    data = {name: (*value, names.attrs(name)) for name, value in data.items()}
    for name in ("cooling_rate", "cooling_rate_error"):
        if name in data:  # tau_c of the Maxwell kernel is its mean collision time; here 1/nu
            attrs = dict(data[name][2])
            attrs["long_name"] += " (hard spheres: zeta / nu, tau_c = 1/nu the measured mean " \
                                  "time between collisions of a particle)"
            data[name] = (*data[name][:2], attrs)
    coords = {"species": species, "partner": species, "order": 2 * np.arange(1, K + 1),
              "sonine_order": np.arange(2, K + 1), **coords_extra}
    coords = {name: (name, values, names.attrs(name)) for name, values in coords.items()}
    extra = result.extra
    attrs = {
        "title": "granmix Monte Carlo simulation (inelastic hard spheres, exact DSMC)",
        "Conventions": "CF-1.8",
        "units_convention": names.HARD_SPHERE_UNITS_CONVENTION,
        "species_numbering": names.SPECIES_NUMBERING,
        "model": json.dumps(result.model.describe()),
        "settings": json.dumps(s.to_mapping()),
        "kernel": "hard_spheres",
        "density": float(m.collisions.density),
        "contact_value": float(m.collisions.contact_value),
        "seed": s.seed,
        "scheme": "exact",  # continuous time, thinning: no time step
        "n_particles": s.n_particles,
        "replicas": 1,
        "species_counts": np.asarray(extra["counts"], dtype=np.int64),
        "initial_temperature": float(s.initial_temperature),
        "collisions_equilibrate": float(extra["equilibrate_collisions"]),
        "collisions_run_measured": float(extra["run_collisions"]),
        "sample_every": float(s.sample_every),
        "durations_unit": "collisions per particle",
        "snapshots": int(result.snapshots),
        "physical_time": float(result.physical_time),
        "log_physical_time": float(result.log_physical_time),
        "log_velocity_scale": float(result.log_scale),
        "bound_scheme": extra["bound_scheme"],
        "bound_factor": float(s.bound_factor),
        "candidates": int(result.candidates),
        "n_collisions": int(result.collisions),
        "violations": int(result.violations),
        "acceptance_rate": float(result.acceptance),
        "violation_rate": float(result.violation_rate),
        "complete": int(result.complete),
        "wall_time": float(result.wall_time),
        "n_batches": int(result.n_batches),
        "error_method": "jackknife over batches (snapshots of all particles)",
        "frame": result.frame,
        "c_definition": ("c = (v - u) / c_scale, c_scale = sqrt(2 <|v - u|^2> / d) = "
                         "sqrt(2 T_a / m_a) of the first measured snapshot, u the frame"
                         + ("; v are the scaled velocities v / sqrt(T(t)), T(t) the snapshot's "
                            "global temperature" if m.is_cooling else "")),
        "dimension": int(m.dimension),
        "cooling": int(m.is_cooling),
        "friction": float(m.bath.friction),
        "noise": float(m.bath.noise),
        "provenance": json.dumps(provenance()),
    }
    if m.bath.friction > 0:
        attrs["bath_temperature"] = float(m.bath_temperature)
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _histogram_batches(run, replicas):
    """The histograms' batches of a Maxwell run, all replicas' pooled in replica order:
    ``(samples, counts)``, samples (batch, S) and counts ``{name: (batch, S, bins)}``.

    The batches are the run's windows cut at ``run.histogram_edges`` (the moments' batches of
    a finished run); an unfinished run's last batch is the part of its batch measured so
    far, and a batch without samples is left out.
    """
    edges, done = run.histogram_edges, run.histogram_batches_done
    names = [name for name in ("hist_v", "hist_c", "hist_s") if hasattr(replicas[0], name)]
    samples, counts = [], {name: [] for name in names}
    for rep in replicas:
        for b in range(done):
            samples.append(rep.counts[edges[b]:edges[b + 1]].sum(axis=0))
            for name in names:
                counts[name].append(getattr(rep, f"{name}_batches")[b])
        if done < len(edges) - 1:  # the batch in progress: what the totals hold beyond
            samples.append(rep.counts[edges[done]:].sum(axis=0))
            for name in names:
                counts[name].append(getattr(rep, name)
                                    - getattr(rep, f"{name}_batches")[:done].sum(axis=0))
    samples = np.array(samples, dtype=np.int64)
    filled = samples.sum(axis=1) > 0
    return samples[filled], {name: np.array(value)[filled] for name, value in counts.items()}


def merged_histogram(counts, per_count, starts, stop, batch_counts=None, batch_snapshots=None):
    """The density of a histogram over merged bins ``[starts[k], starts[k + 1])`` (the last
    up to ``stop``), with batch-means errors (the jackknife over the batches of snapshots of
    a hard-sphere run) or, without ``batch_counts``, Poisson errors.

    ``counts`` (bins,) the counts, ``per_count`` the density of one count in one bin
    (1 / (samples x bin width)); ``batch_counts`` (B, bins) the counts of each batch and
    ``batch_snapshots`` (B,) its snapshots. Returns (density, error) per merged bin.
    """
    starts = np.asarray(starts)
    scale = per_count / np.diff(np.append(starts, stop))
    merged = np.add.reduceat(np.asarray(counts, dtype=float)[:stop], starts)
    if batch_counts is None:
        return merged * scale, np.sqrt(merged) * scale
    # each batch's samples as its share of the run's, so that the pooled density is the same
    share = np.asarray(batch_snapshots, dtype=float)[:, None] / np.sum(batch_snapshots)
    merged_batches = np.add.reduceat(np.asarray(batch_counts, dtype=float)[:, :stop], starts,
                                     axis=1)[:, None, :]
    density, error = _histogram_density(merged_batches, share, 1.0 / scale)
    return density[0], error[0]


def _histogram_density(batch_counts, batch_samples, widths):
    """Densities ``sum_b h_b / (sum_b n_b * width)`` of histograms counted per batch, and
    their delete-one-batch jackknife errors (NaN with fewer than two batches).

    ``batch_counts`` (B, S, bins), ``batch_samples`` (B, S) the samples of each batch
    (each counted once per bin it falls in), ``widths`` (bins,).
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        density, error = jackknife(lambda h, n: h / n[..., None] / widths,
                                   batch_counts.astype(float), batch_samples)
    if batch_counts.shape[0] < 2:
        error = np.full_like(density, np.nan)
    return density, error


def is_hard_sphere_run(dataset) -> bool:
    """Whether a run file (a Dataset or a :class:`RunSummary`) holds a hard-sphere run."""
    return dataset.attrs.get("kernel") == "hard_spheres"
