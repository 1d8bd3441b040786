"""The run loop above the kernels: validation, chunks, checkpoints, the Dataset.

:func:`~granmix.simulation.simulate` is a loop over
:meth:`Run.chunks <granmix.simulation.Run.chunks>`, a generator that runs
every replica up to the next chunk boundary and yields; the progress bar,
checkpoints and signal handling sit in that loop, outside the physics.

Order of operations of a run (both schemes)::

    set up: species blocks, initial Gaussian (or an earlier final state),
            one generator stream per replica (SeedSequence(seed).spawn)
    equilibrate for t_equilibrate (nothing measured; default 5 tau, tau the
            relaxation time the caller passes, granmix.theory.relaxation_time)
    snapshot: bring every particle to t_equilibrate; with Gamma = 0 shift
            all velocities to the centre-of-mass frame (exact, see below);
            the measured sqrt(2 mu_2) per species fixes c = v / sqrt(2 mu_2)
            and the histogram ranges of the whole run
    measure for t_run (default 100 tau, at least 200 tau_c) in windows of
            sample_every
    snapshot: bring every particle to the final time; final velocities

Chunk boundaries never change the numbers: the exact scheme carries its
pending collision time and the ring of pre-drawn pairs in its state, so a
run split into any chunks -- or stopped, checkpointed and resumed -- draws
the same random numbers in the same order.

Gamma = 0: collisions conserve momentum, the white noise makes it
random-walk. Shifting every velocity by one constant commutes with the
collision rule and with additive noise (Galilean invariance), so the shift
to the centre-of-mass frame at the snapshots is exact, even on the lazy
state; between snapshots velocities are measured about the tracked
centre-of-mass velocity (the exact scheme tracks the momentum the noise
adds; the paper scheme measures each snapshot about its mean). With
Gamma > 0 the momentum relaxes by itself and velocities are measured as
they are.

d-vector velocities (``model.dimension`` 2 or 3) and free cooling (no bath,
``model.is_cooling``, any d <= 3) run on ``kernels_nd`` with the same
order of operations; d = 1 with a bath stays on ``kernels``, unchanged.
Free cooling differs in three ways:

* durations are model times as everywhere, but since the temperature decays
  they are best thought of in collision times tau_c (collisions per particle);
  the default initial temperatures are T_a = 1 (the dynamics is scale invariant);
* the state is rescaled from time to time by powers of 2 and kept in the
  centre-of-mass frame (``kernels_nd.rescale``); ``log_global_temperature``
  in the run file keeps the physical ln T_g(t);
* what is measured is the scaled velocity v / sqrt(T_g(t)) (the homogeneous
  cooling state, HCS), from t_equilibrate on. The rule for the transient:
  t_equilibrate (default 5 tau, tau the ``relaxation_time`` the caller passes;
  for a cooling model ``granmix.theory.relaxation_time`` is 2 / Lambda, the
  e-folding time of T_g) must cover the slowest decay of the scaled moments
  one wants, rate ``min eig(M_n) - n Lambda tau_c / 2`` per order n of the
  hierarchy (``granmix.theory.hierarchy_matrix``), which vanishes at the HCS
  tail exponent: high moments approach the HCS ever more slowly.
"""

from __future__ import annotations

import json
import math
import os
import signal
import threading
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from numbers import Real
from types import SimpleNamespace
from typing import Any, Iterator

import numpy as np

from ..errors import CheckpointError, NoStationaryStateError, OutputError, ParameterError
from ..model import Model, model_from_description, species_counts
from ..resources import check_memory
from . import checkpoint as _checkpoint
from . import kernels
from . import kernels_nd
from . import run_file
from .rng import draw_uniforms, seed_states
from .settings import SimulationSettings

__all__ = [
    "Run",
    "SimulationInterrupted",
    "catching_signals",
    "drive",
    "paper_scheme_bias",
    "simulate",
]

#: wall time aimed at per chunk (seconds): keeps signals and the bar responsive
CHUNK_SECONDS = 0.5

#: most collisions of one replica (its counters are int64; at 1e8 a second, 30 years)
MAX_COLLISIONS = 2.0**62


class SimulationInterrupted(Exception):
    """A run stopped by SIGINT/SIGTERM after saving a checkpoint.

    Attributes
    ----------
    partial : xarray.Dataset or None
        What was measured so far (None before measuring began).
    checkpoint : pathlib.Path or None
        The checkpoint to resume from.
    signal_number : int
    """

    def __init__(self, partial, checkpoint, signal_number):
        name = signal.Signals(signal_number).name
        super().__init__(f"simulation interrupted by {name}")
        self.partial = partial
        self.checkpoint = checkpoint
        self.signal_number = signal_number


# --------------------------------------------------------------------------
# quantities computed from the model for the run (no theory imported)
# --------------------------------------------------------------------------
def paper_scheme_bias(model: Model, dt: float) -> dict[str, Any] | None:
    r"""First-order time-step bias of the paper scheme's stationary temperatures.

    One step of the scheme applies the exact bath transition over ``dt``
    and then ``N dt / (2 tau_c)`` random collisions, and the snapshot is
    taken after the collisions. For N -> infinity the second moments
    :math:`\mu_a = \langle v_a^2 \rangle` obey, per step, the linear map

    .. math::  \mu \to E (A \mu + B), \quad A = e^{-G\,dt}, \quad
               B = G^{-1} (1 - A)\, g, \quad E = e^{-K\,dt},

    with :math:`G = \mathrm{diag}(2\Gamma_a)`, :math:`g_a = 2 D_a` and the
    collision matrix :math:`\tau_c K_{ab} = \delta_{ab} \sum_c x_c
    (1 - \tilde\gamma_{ac}^2) - x_b (1 - \tilde\gamma_{ab})^2` (the cross
    terms vanish at zero mean velocity). Its fixed point, expanded in dt, is
    the continuous-time one :math:`\mu^0 = (G + K)^{-1} g` shifted by
    :math:`-(dt/2) K \mu^0` (the terms :math:`(G+K)^2 / 2` of the two
    exponentials cancel against those of B, the commutator leaves
    :math:`-(dt/2) (G + K) K \mu^0`). As :math:`K\mu^0 = g - G\mu^0`,

    .. math::  \frac{\delta T_a}{T_a} = -\frac{dt}{2}
               \frac{(K \mu^0)_a}{\mu^0_a}
               = -dt \left(\frac{D_a}{\mu^0_a} - \Gamma_a\right)
               + O(dt^2, dt / N),

    half the stationary collisional loss rate of species a over one step
    (with a bath temperature, :math:`-\Gamma_a dt (T_b - T_a) / T_a`), and for
    a binary mixture :math:`\delta(T_1/T_2)/(T_1/T_2) = \delta T_1/T_1 -
    \delta T_2/T_2`. For one species it is :math:`-\gamma(1-\gamma) dt/\tau_c`.

    Parameters
    ----------
    model : Model
        The model (d = 1).
    dt : float
        The time step (time).

    Returns
    -------
    dict or None
        ``{"temperature": array (S,), "temperature_ratio": float or None}``,
        the signed relative biases (dimensionless); None where the model has
        no stationary second moments (no drive, or growing without bound).
    """
    m = model.as_float()
    n = m.n_species
    rates = np.zeros((n, n))
    for a in range(n):
        for b in range(n):
            rates[a, a] += m.fractions[b] * (1.0 - m.own_weight[a][b] ** 2)
            rates[a, b] -= m.fractions[b] * m.partner_weight[a][b] ** 2
    rates /= m.tau_c
    injection = 2.0 * np.array(m.species_noise, dtype=float)
    decay = rates + np.diag(2.0 * np.array(m.species_friction, dtype=float))
    try:
        mu = np.linalg.solve(decay, injection)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(mu)) or np.any(mu <= 0):
        return None
    relative = -0.5 * dt * (rates @ mu) / mu
    ratio = float(relative[0] - relative[1]) if n == 2 else None
    return {"temperature": relative, "temperature_ratio": ratio}


def _describe_bias(bias: dict[str, Any]) -> str:
    """``T_1 -0.57 %, T_2 -0.92 %, T_1/T_2 +0.36 %`` (signed, first order in dt)."""
    parts = [f"T_{a + 1} {100 * b:+.2g} %" for a, b in enumerate(bias["temperature"])]
    if bias["temperature_ratio"] is not None:
        parts.append(f"T_1/T_2 {100 * bias['temperature_ratio']:+.2g} %")
    return ", ".join(parts)


def _largest_bias(bias: dict[str, Any] | None) -> float:
    if bias is None:
        return 0.0
    values = list(np.abs(bias["temperature"]))
    if bias["temperature_ratio"] is not None:
        values.append(abs(bias["temperature_ratio"]))
    return max(values)


def _warn_resolved_bias(run: "Run", ds) -> None:
    """After a paper-scheme run: warn where the predicted first-order bias of a
    temperature (or of T_1/T_2) exceeds 3 of the run's own standard errors."""
    bias = paper_scheme_bias(run.float_model, run.dt)
    if bias is None or ds is None or "temperature" not in ds:
        return
    sigmas = []
    values = np.asarray(ds["temperature"], dtype=float)
    errors = np.asarray(ds["temperature_error"], dtype=float)
    for a, b in enumerate(bias["temperature"]):
        if errors[a] > 0:
            sigmas.append((f"T_{a + 1}", abs(b) * values[a] / errors[a]))
    if bias["temperature_ratio"] is not None and "temperature_ratio" in ds:
        error = float(ds["temperature_ratio_error"])
        if error > 0:
            sigmas.append(("T_1/T_2", abs(bias["temperature_ratio"])
                           * float(ds["temperature_ratio"]) / error))
    resolved = [(name, k) for name, k in sigmas if k > 3.0]
    if resolved:
        worst = max(resolved, key=lambda item: item[1])
        warnings.warn(
            f"the paper scheme's time-step bias at dt = {run.dt:g} ({_describe_bias(bias)}, "
            f"first order in dt) is {worst[1]:.3g} standard errors of this run's "
            f"{worst[0]}: the measured temperatures are biased; use a smaller dt or "
            "scheme 'exact'", stacklevel=3)


# --------------------------------------------------------------------------
# one replica's state
# --------------------------------------------------------------------------
class _Replica:
    """The arrays of one independent system (all owned, all checkpointed)."""

    names = ("state", "rng", "ring", "ints", "clock", "buffer", "fill", "sums", "counts",
             "hist_v", "hist_c", "hist_v_batches", "hist_c_batches")
    #: d-vector velocities or free cooling: also the histogram of |c| and the
    #: log-energies at the window edges
    vector_names = names + ("hist_s", "hist_s_batches", "log_energy")
    #: the histograms counted over the whole run; ``NAME_batches`` (batches, S, bins) holds
    #: each completed batch's counts of histogram NAME
    histogram_names = ("hist_v", "hist_c", "hist_s")

    def __init__(self, **arrays):
        self.names = self.vector_names if "hist_s" in arrays else type(self).names
        for name in self.names:
            setattr(self, name, arrays[name])

    def arrays(self, prefix: str) -> dict[str, np.ndarray]:
        return {f"{prefix}{name}": getattr(self, name) for name in self.names}


# --------------------------------------------------------------------------
# the run
# --------------------------------------------------------------------------
def _remove_species_drift(v: np.ndarray, bounds) -> None:
    """Give every species of a fresh Gaussian state zero mean velocity.

    The mean velocity of a species is a slow collective mode: collisions
    within the species conserve it, so only cross collisions and the bath
    relax it, on a time that can be far longer than the temperatures'
    (a heavy species: ~ tau_c (m_b + m_a) / ((1 + r) m_b x_b)). Drawn at T_b,
    it would hold an energy ~ T_b / N_a per particle for that long, a bias
    of (T_b / T_a) / N_a on a cold species' T_a.
    """
    for a in range(len(bounds) - 1):
        lo, hi = bounds[a], bounds[a + 1]
        if hi > lo:
            v[lo:hi] -= math.fsum(v[lo:hi]) / (hi - lo)


def _checked_relaxation_time(value) -> float | None:
    """``relaxation_time`` as a float (or None), refused unless positive (``inf`` allowed)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, Real) or not float(value) > 0:
        raise ParameterError(
            f"relaxation_time = {value!r}: expected a positive time, "
            "granmix.theory.relaxation_time(model), or None"
        )
    return float(value)


class Run:
    """A simulation in progress; see the module docstring for the order of operations.

    Build it with :meth:`start` or :meth:`from_checkpoint`, iterate
    :meth:`chunks`, then call :meth:`dataset`.

    ``relaxation_time`` is the model's temperature relaxation time tau
    (:func:`granmix.theory.relaxation_time`, paper Eq. ``ctime``), which the
    caller computes (the simulation does not import the theory). It sets the
    default durations, ``t_equilibrate = 5 tau`` and ``t_run = 100 tau`` (at
    least 200 tau_c), and the shortest batch that passes the batch check
    (one tau); it is needed only where a duration is not given.
    """

    def __init__(self, model: Model, settings: SimulationSettings, *,
                 relaxation_time: float | None = None):
        # hard spheres: granmix.simulation.hard_spheres
        model.require_maxwell("this simulation (kernel-independent rate 1/tau_c)")
        self.model = model
        self.settings = settings
        m = model.as_float()
        #: the model in floats, as the kernels and estimators use it
        self.float_model = m
        s = settings
        self.n_species = m.n_species
        self.counts_per_species = species_counts(m.fractions, s.n_particles)
        self.bounds = np.concatenate([[0], np.cumsum(self.counts_per_species)]).astype(np.int64)
        self.masses = np.array(m.masses, dtype=float)
        self.total_mass = float(np.dot(self.masses, self.counts_per_species))
        self.friction = np.array(m.species_friction, dtype=float)
        self.noise = np.array(m.species_noise, dtype=float)
        self.has_friction = bool(m.bath.friction > 0)
        self.stat_var = (self.noise / self.friction if self.has_friction
                         else np.zeros(self.n_species))
        # partner_weight = 1 - own_weight, computed directly: 1 - g loses digits when g ~ 1
        self.partner_w = np.array(m.partner_weight, dtype=float)
        self.mean_frame = not self.has_friction
        self.K = s.moments_order // 2
        #: d of the velocities; d > 1 or free cooling run on ``kernels_nd``
        self.dimension = int(m.dimension)
        self.cooling = bool(m.is_cooling)
        self.vector = self.dimension > 1 or self.cooling
        if self.cooling:
            # momentum is conserved exactly: the state is kept in the centre-of-mass
            # frame by the rescalings (kernels_nd.rescale), so measured as it is
            self.mean_frame = False
        restitution = np.array(m.restitution, dtype=float)
        reduced = np.outer(self.masses, self.masses) / np.add.outer(self.masses, self.masses)
        #: energy removed by a collision per (g.s)^2: (1 - r_ab^2) mu_ab / 2
        self.loss = 0.5 * (1.0 - restitution ** 2) * reduced
        #: free cooling: rescale when the kinetic energy falls below this (set at start)
        self.energy_low = 0.0

        self.relaxation_time = tau = _checked_relaxation_time(relaxation_time)
        needs = [name for name in ("t_equilibrate", "t_run") if getattr(s, name) is None]
        if needs and tau is None:
            raise ParameterError(
                f"{needs[0]} is not given and neither is relaxation_time: give "
                "t_equilibrate and t_run, or relaxation_time = "
                "granmix.theory.relaxation_time(model) for the defaults"
            )
        if needs and not math.isfinite(tau):
            raise NoStationaryStateError(
                f"{needs[0]} is not given and the model has no stationary temperature "
                "(it grows without bound: friction = 0 with elastic collisions?); "
                "give t_equilibrate and t_run explicitly"
            )
        # 5 tau and 100 tau are 10 and 200 e-folding times tau / 2 of mu_2; written
        # so, they round to the same doubles as 10 (tau / 2) and 200 (tau / 2)
        self.t_equilibrate = (s.t_equilibrate if s.t_equilibrate is not None
                              else 5.0 * tau)
        # at least 200 tau_c: the exact scheme measures at collisions, and a bath much
        # faster than them (Gamma tau_c / m >> 1) would leave a default run of a few samples
        t_run = s.t_run if s.t_run is not None else max(100.0 * tau, 200.0 * m.tau_c)
        sample_every = s.sample_every if s.sample_every is not None else t_run / 1000.0

        if s.scheme == "paper":
            self.dt = s.dt if s.dt is not None else m.tau_c / 25.0
            self._check_dt()
            self.steps_per_window = max(1, int(round(sample_every / self.dt)))
            self.n_windows = max(1, int(round(t_run / (self.steps_per_window * self.dt))))
            self.window_dt = self.steps_per_window * self.dt
            self.equilibration_steps = int(math.ceil(self.t_equilibrate / self.dt - 1e-9))
            self.t_equilibrate = self.equilibration_steps * self.dt
            self.pairs_per_step = s.n_particles * self.dt / (2.0 * m.tau_c)
            self.decay = np.exp(-self.friction * self.dt)
            if self.has_friction:
                self.kick_sd = np.sqrt(-self.stat_var * np.expm1(-2 * self.friction * self.dt))
            else:
                self.kick_sd = np.sqrt(2 * self.noise * self.dt)
        else:
            self.dt = None
            self.n_windows = max(1, int(round(t_run / sample_every)))
            self.window_dt = t_run / self.n_windows
        if self.n_windows < s.batches and s.scheme == "paper" and t_run < s.batches * self.dt:
            # the cause is the run's length against dt, not sample_every (often not given)
            source = ("given" if s.t_run is not None else
                      f"the default, max(100 tau, 200 tau_c) with the relaxation time "
                      f"tau = {tau:.3g}")
            raise ParameterError(
                f"t_run = {t_run:g} ({source}): fewer than batches = {s.batches} steps of "
                f"dt = {self.dt:g}; make t_run >= {s.batches * self.dt:g} or dt smaller"
            )
        if self.n_windows < s.batches:
            raise ParameterError(
                f"sample_every = {sample_every:g}: only {self.n_windows} measurement windows "
                f"for batches = {s.batches}; make sample_every smaller"
            )
        self.t_run = self.n_windows * self.window_dt
        # the histograms are counted per batch of windows, for their batch-means errors
        # (collision samples of a particle are correlated: Poisson errors would be too small)
        self.histogram_edges = np.linspace(0, self.n_windows, s.batches + 1).round().astype(int)
        check_memory(self.memory_estimate(),
                     f"n_particles = {s.n_particles} x replicas = {s.replicas} "
                     f"({self.n_windows} measurement windows)")
        self.window_t0 = self.t_equilibrate
        self.t_end = self.window_t0 + self.n_windows * self.window_dt
        self.mean_gap = 2.0 * m.tau_c / s.n_particles
        collisions = self.t_end / self.mean_gap
        if collisions > MAX_COLLISIONS:
            raise ParameterError(
                f"t_equilibrate + t_run = {self.t_end:g}: about {collisions:.3g} collisions "
                f"per replica, more than the run's 64-bit counters hold "
                f"({MAX_COLLISIONS:.3g}); make the run shorter")

        # progress
        self.phase = "equilibrate"
        self.time = 0.0            # exact: chunk boundary time reached
        self.steps = 0             # paper: steps done in the current phase
        self.windows_done = 0
        self.histogram_batches_done = 0
        self.c_inv = np.ones(self.n_species)
        self.v_max = 1.0
        self.wall_time = 0.0
        self.replicas: list[_Replica] = []

    def memory_estimate(self) -> float:
        """Bytes the run will hold at its peak (a float: sizes may exceed any integer type).

        Per replica: velocities and last-update times (16 bytes a particle), the
        window sums and counts, the histograms (at most three) and their batches' counts;
        then the result beside them (final velocities 8 + species labels 2 bytes a
        particle, the series, the batches' counts), and its NetCDF image, made in memory
        before it is written.
        """
        s = self.settings
        N, R, S, K = float(s.n_particles), float(s.replicas), self.n_species, self.K
        windows = float(self.n_windows)
        per_replica = (16 * N + windows * S * (K + 1) * 8
                       + 3 * (1 + s.batches) * S * s.histogram_bins * 8)
        result = (8 * N * R + 2 * N + windows * S * (K + 1) * 8
                  + 3 * R * s.batches * S * s.histogram_bins * 8)
        return R * per_replica + 2 * result

    # ---- set-up ------------------------------------------------------------
    def _check_dt(self) -> None:
        m = self.float_model
        times = [m.tau_c] + [1.0 / g for g in m.species_friction if g > 0]
        shortest = min(times)
        bias = paper_scheme_bias(m, self.dt)
        if self.dt > 0.1 * shortest or _largest_bias(bias) > 0.01:
            estimate = ("" if bias is None else
                        f", estimated relative bias {_describe_bias(bias)} (first order in dt)")
            warnings.warn(
                f"dt = {self.dt:g} is not small against tau_c = {m.tau_c:g} and the bath "
                f"times m_a/Gamma = {[round(t, 6) for t in times[1:]]}: the paper scheme's "
                f"stationary moments are biased{estimate}", stacklevel=4,
            )

    def initial_thermal_speeds(self) -> np.ndarray:
        """Standard deviation of each species' initial Gaussian velocities (velocity):
        sqrt(T_a / m_a), T_a from ``initial_temperatures``, else T_b, else (Gamma = 0)
        the noise over one collision time, m_a D_a tau_c."""
        s, m = self.settings, self.float_model
        if s.initial_temperatures is not None:
            if len(s.initial_temperatures) != self.n_species:
                raise ParameterError(
                    f"initial_temperatures = {list(s.initial_temperatures)}: expected "
                    f"{self.n_species} entries (one per species)"
                )
            temperatures = np.array(s.initial_temperatures)
        elif self.has_friction:
            temperatures = np.full(self.n_species, float(m.bath_temperature))
        elif self.cooling:
            # no temperature scale at all (the dynamics is scale invariant): T_a = 1
            temperatures = np.ones(self.n_species)
        else:
            # no bath temperature: the noise over one collision time, m_a D_a tau_c
            temperatures = self.masses * self.noise * m.tau_c
        return np.sqrt(temperatures / self.masses)

    def initial_temperatures(self) -> np.ndarray:
        """The temperatures ``m_a sigma_a^2`` of the initial Gaussians (energy)."""
        return self.initial_thermal_speeds() ** 2 * self.masses

    def _initial_velocities(self) -> np.ndarray | None:
        path = self.settings.initial_state
        if path is None:
            return None
        velocities, species = run_file.initial_state(path)
        expected = np.repeat(np.arange(1, self.n_species + 1), self.counts_per_species)
        shape = velocities.shape[1:]
        wanted = ((self.settings.n_particles,) if not self.vector
                  else (self.settings.n_particles, self.dimension))
        if len(shape) == 1 and self.vector and self.dimension == 1:
            velocities = velocities[..., None]
            shape = velocities.shape[1:]
        if shape[:1] == wanted[:1] and shape != wanted:
            raise ParameterError(
                f"initial_state = {path!r}: holds velocities of "
                f"{shape[1] if len(shape) > 1 else 1} components, this run has "
                f"dimension = {self.dimension}"
            )
        if shape != wanted or not np.array_equal(species, expected):
            raise ParameterError(
                f"initial_state = {path!r}: holds {velocities.shape[-1]} particles with "
                f"species counts {np.bincount(species)[1:].tolist()}, this run needs "
                f"n_particles = {self.settings.n_particles} with {self.counts_per_species.tolist()}"
            )
        return velocities

    @classmethod
    def start(cls, model: Model, settings: SimulationSettings, *,
              relaxation_time: float | None = None) -> "Run":
        """A fresh run at time 0 (``relaxation_time``: see :class:`Run`)."""
        run = cls(model, settings, relaxation_time=relaxation_time)
        if run.vector:
            return run._start_vector()
        s = settings
        states = seed_states(s.seed, s.replicas)
        speeds = run.initial_thermal_speeds()
        earlier = run._initial_velocities()
        S, K, B = run.n_species, run.K, s.histogram_bins
        for r in range(s.replicas):
            rng = states[r].copy()
            state = np.zeros((s.n_particles, 2))
            kernels.initialise_velocities(state, run.bounds, speeds, 0.0, rng)
            if earlier is not None:
                state[:, 0] = earlier[r % earlier.shape[0]]
            else:
                _remove_species_drift(state[:, 0], run.bounds)
            ring = np.zeros(2 * kernels.RING, dtype=np.int64)
            kernels.fill_ring(ring, s.n_particles, rng)
            clock = np.zeros(3)
            u = draw_uniforms(rng, 1)[0]
            clock[0] = -math.log(u) * run.mean_gap  # first collision time
            run.replicas.append(_Replica(
                state=state, rng=rng, ring=ring, ints=np.zeros(2, dtype=np.int64),
                clock=clock, buffer=np.zeros((S, kernels.BUFFER)),
                fill=np.zeros(S + 1, dtype=np.int64), sums=np.zeros((run.n_windows, S, K)),
                counts=np.zeros((run.n_windows, S), dtype=np.int64),
                hist_v=np.zeros((S, B), dtype=np.int64), hist_c=np.zeros((S, B), dtype=np.int64),
                hist_v_batches=np.zeros((s.batches, S, B), dtype=np.int64),
                hist_c_batches=np.zeros((s.batches, S, B), dtype=np.int64),
            ))
        if run.mean_frame:
            for rep in run.replicas:
                run._to_centre_of_mass(rep)
        return run

    def _start_vector(self) -> "Run":
        """:meth:`start` for d-vector velocities or free cooling (``kernels_nd``)."""
        s, d = self.settings, self.dimension
        states = seed_states(s.seed, s.replicas)
        speeds = self.initial_thermal_speeds()
        earlier = self._initial_velocities()
        S, K, B = self.n_species, self.K, s.histogram_bins
        for r in range(s.replicas):
            rng = states[r].copy()
            state = np.zeros((s.n_particles, d + 1))
            kernels_nd.initialise_velocities_nd(state, self.bounds, speeds, 0.0, rng)
            if earlier is not None:
                state[:, :d] = earlier[r % earlier.shape[0]]
            else:
                for c in range(d):
                    column = state[:, c].copy()
                    _remove_species_drift(column, self.bounds)
                    state[:, c] = column
            ring = np.zeros(2 * kernels.RING, dtype=np.int64)
            kernels.fill_ring(ring, s.n_particles, rng)
            clock = np.zeros(kernels_nd.CLOCK_WORDS)
            u = draw_uniforms(rng, 1)[0]
            clock[0] = -math.log(u) * self.mean_gap  # first collision time
            self.replicas.append(_Replica(
                state=state, rng=rng, ring=ring,
                ints=np.zeros(kernels_nd.INT_WORDS, dtype=np.int64), clock=clock,
                buffer=np.zeros((S, kernels.BUFFER * d)),
                fill=np.zeros(S + 1, dtype=np.int64), sums=np.zeros((self.n_windows, S, K)),
                counts=np.zeros((self.n_windows, S), dtype=np.int64),
                hist_v=np.zeros((S, B), dtype=np.int64), hist_c=np.zeros((S, B), dtype=np.int64),
                hist_s=np.zeros((S, B), dtype=np.int64),
                hist_v_batches=np.zeros((s.batches, S, B), dtype=np.int64),
                hist_c_batches=np.zeros((s.batches, S, B), dtype=np.int64),
                hist_s_batches=np.zeros((s.batches, S, B), dtype=np.int64),
                log_energy=np.full(self.n_windows + 1, np.nan),
            ))
        if self.mean_frame:
            for rep in self.replicas:
                self._to_centre_of_mass(rep)
        if self.cooling:
            energies = []
            for rep in self.replicas:
                # the centre-of-mass shift, no doubling (energy_low = 0)
                energy, _ = kernels_nd.rescale(rep.state, self.bounds, self.masses,
                                               self.total_mass, d, 0.0)
                rep.clock[1] = energy
                energies.append(energy)
            self.energy_low = 0.25 * math.fsum(energies) / len(energies)
            if not self.energy_low > 0:
                raise ParameterError(
                    "initial_state: every velocity is zero in the centre-of-mass frame; a "
                    "freely cooling gas needs a nonzero temperature to start from")
        return self

    # ---- checkpoints -------------------------------------------------------
    def _meta(self) -> dict[str, Any]:
        return {
            "model": self.model.describe(),
            "settings": self.settings.to_mapping(),
            "phase": self.phase,
            "time": self.time,
            "steps": self.steps,
            "windows_done": self.windows_done,
            "histogram_batches_done": self.histogram_batches_done,
            "v_max": self.v_max,
            "wall_time": self.wall_time,
            "relaxation_time": self.relaxation_time,
            "energy_low": self.energy_low,
        }

    def save(self, path: str | Path) -> Path:
        """Write a checkpoint of the whole run (atomically)."""
        arrays = {"c_inv": self.c_inv}
        for r, rep in enumerate(self.replicas):
            arrays.update(rep.arrays(f"r{r}_"))
        return _checkpoint.write(path, self._meta(), arrays)

    @classmethod
    def from_checkpoint(cls, path: str | Path, model: Model | None = None,
                        settings: SimulationSettings | None = None, *,
                        relaxation_time: float | None = None) -> "Run":
        """Resume a run; ``model`` and ``settings``, when given, must match it.

        The checkpoint holds the relaxation time its run started with, which
        is used; ``relaxation_time`` serves a checkpoint written without one
        (by granmix before it was saved) whose run has default durations.
        """
        meta, arrays = _checkpoint.read(path)
        try:
            saved_model = model_from_description(meta["model"])
            saved_settings = SimulationSettings.from_mapping(meta["settings"])
        except (KeyError, ValueError) as error:
            raise CheckpointError(f"{path}: checkpoint metadata unreadable ({error})") from None
        if model is not None and model.describe() != saved_model.describe():
            raise CheckpointError(
                f"{path}: the checkpoint was written for a different model "
                f"({json.dumps(saved_model.describe())})"
            )
        if settings is not None:
            if settings.identity() != saved_settings.identity():
                diff = [k for k, v in settings.identity().items()
                        if saved_settings.identity().get(k) != v]
                raise CheckpointError(
                    f"{path}: the checkpoint was written with different settings "
                    f"({', '.join(f'{k} = {saved_settings.identity()[k]!r}' for k in diff)})"
                )
            saved_settings = saved_settings.replace(
                threads=settings.threads, checkpoint_every=settings.checkpoint_every)
        if "relaxation_time" in meta:
            relaxation_time = meta["relaxation_time"]
        elif relaxation_time is None and None in (saved_settings.t_equilibrate,
                                                  saved_settings.t_run):
            raise CheckpointError(
                f"{path}: the checkpoint holds no relaxation time (an earlier granmix wrote "
                "it) and its run has default durations: resume it with the run's config "
                "(granmix simulate CONFIG --resume), or pass relaxation_time = "
                "granmix.theory.relaxation_time(model)"
            )
        if "histogram_batches_done" not in meta:
            raise CheckpointError(
                f"{path}: a checkpoint of an earlier granmix (its histograms are not counted "
                "per batch of windows): it cannot be continued; run the simulation again")
        run = cls(model if model is not None else saved_model, saved_settings,
                  relaxation_time=relaxation_time)
        run.phase = meta["phase"]
        run.time = float(meta["time"])
        run.steps = int(meta["steps"])
        run.windows_done = int(meta["windows_done"])
        run.histogram_batches_done = int(meta["histogram_batches_done"])
        run.v_max = float(meta["v_max"])
        run.wall_time = float(meta["wall_time"])
        run.c_inv = arrays["c_inv"]
        run.energy_low = float(meta.get("energy_low", 0.0))
        names = _Replica.vector_names if run.vector else _Replica.names
        try:
            for r in range(saved_settings.replicas):
                run.replicas.append(_Replica(**{
                    name: arrays[f"r{r}_{name}"] for name in names}))
        except KeyError as error:
            raise CheckpointError(f"{path}: checkpoint lacks the array {error}") from None
        return run

    # ---- the loop ----------------------------------------------------------
    @property
    def total_time(self) -> float:
        return self.t_end

    @property
    def simulated_time(self) -> float:
        """Time reached (for the progress bar)."""
        if self.phase == "done":
            return self.t_end
        if self.settings.scheme == "paper":
            start = 0.0 if self.phase == "equilibrate" else self.t_equilibrate
            return start + self.steps * self.dt
        return self.time

    @property
    def done(self) -> bool:
        return self.phase == "done"

    def _threads(self) -> int:
        wanted = self.settings.threads or os.cpu_count() or 1
        return max(1, min(wanted, len(self.replicas)))

    def _map(self, function) -> None:
        threads = self._threads()
        if threads == 1:
            for rep in self.replicas:
                function(rep)
        else:
            with ThreadPoolExecutor(max_workers=threads) as pool:
                list(pool.map(function, self.replicas))  # propagates errors

    def chunks(self, chunk_seconds: float = CHUNK_SECONDS) -> Iterator["Run"]:
        """Advance every replica chunk by chunk, yielding after each chunk."""
        # first chunk: about 1e5 collisions per replica; then learn the speed
        span = min(1e5 * self.mean_gap, self.t_end / 100.0)
        while not self.done:
            start = time.perf_counter()
            before = self.simulated_time
            self._advance(span)
            elapsed = time.perf_counter() - start
            self.wall_time += elapsed
            progressed = self.simulated_time - before
            if progressed > 0:
                # aim at chunk_seconds, growing at most 4x per chunk
                wanted = progressed * chunk_seconds / max(elapsed, 1e-6)
                span = min(max(wanted, self.mean_gap), 4.0 * span)
            yield self

    def _advance(self, span: float) -> None:
        if self.settings.scheme == "paper":
            self._advance_paper(span)
        else:
            self._advance_exact(span)

    def _advance_exact(self, span: float) -> None:
        if self.phase == "equilibrate":
            target = min(self.time + span, self.t_equilibrate)
            self._map(lambda rep: self._exact_kernel(rep, target, False))
            self.time = target
            if target >= self.t_equilibrate:
                self._begin_measuring(self.t_equilibrate)
            return
        windows = int(span / self.window_dt)
        edge = self._next_histogram_edge()
        if windows < 1 and self.time + span < self.window_t0 + edge * self.window_dt:
            # a window longer than a chunk's work: stop inside it, so that signals and
            # checkpoints wait for a chunk, not for a window (the kernel carries the
            # window's samples over, so the numbers do not change)
            target = self.time + span
            self._map(lambda rep: self._exact_kernel(rep, target, True))
            self.time = target
            inside = int((target - self.window_t0) / self.window_dt)
            self.windows_done = max(self.windows_done, min(inside, edge - 1))
            return
        # a chunk ends at the next batch edge at the latest (the histograms' batches)
        last = min(self.windows_done + max(1, windows), edge)
        target = self.window_t0 + last * self.window_dt
        self._map(lambda rep: self._exact_kernel(rep, target, True))
        self.windows_done = last
        self.time = target
        if last == edge:
            self._count_histogram_batch()
        if last == self.n_windows:
            self._finish(self.t_end)

    def _exact_kernel(self, rep: _Replica, target: float, measure: bool) -> None:
        if self.vector:
            kernels_nd.run_exact_nd(
                rep.state, self.bounds, self.partner_w, self.loss, self.friction,
                self.stat_var, self.noise, self.masses, self.total_mass, self.mean_gap,
                rep.rng, rep.ring, rep.ints, rep.clock, target, measure, self.has_friction,
                self.cooling, self.window_t0, self.window_dt, rep.buffer, rep.fill, rep.sums,
                rep.counts, rep.log_energy, rep.hist_v, rep.hist_c, rep.hist_s,
                *self._histogram_arguments_nd(), self.energy_low)
            return
        kernels.run_exact(
            rep.state, self.bounds, self.partner_w, self.friction, self.stat_var, self.noise,
            self.has_friction, self.masses, self.total_mass, self.mean_gap, rep.rng, rep.ring,
            rep.ints, rep.clock, target, measure, self.mean_frame, self.window_t0,
            self.window_dt, rep.buffer, rep.fill, rep.sums, rep.counts, rep.hist_v, rep.hist_c,
            *self._histogram_arguments(),
        )

    def _advance_paper(self, span: float) -> None:
        steps = max(1, int(span / self.dt))
        if self.phase == "equilibrate":
            steps = min(steps, self.equilibration_steps - self.steps)
            if steps > 0:
                first = self.steps
                self._map(lambda rep: self._paper_kernel(rep, steps, False, first))
                self.steps += steps
            if self.steps >= self.equilibration_steps:
                self.steps = 0
                self._begin_measuring(self.t_equilibrate)
            return
        total = self.n_windows * self.steps_per_window
        # a chunk ends at the next batch edge at the latest (the histograms' batches)
        edge_steps = self._next_histogram_edge() * self.steps_per_window
        steps = min(steps, edge_steps - self.steps)
        first = self.steps
        self._map(lambda rep: self._paper_kernel(rep, steps, True, first))
        self.steps += steps
        self.windows_done = self.steps // self.steps_per_window
        if self.steps == edge_steps:
            self._count_histogram_batch()
        if self.steps >= total:
            self._finish(self.t_end)

    def _next_histogram_edge(self) -> int:
        """The window index that ends the histograms' current batch."""
        return int(self.histogram_edges[self.histogram_batches_done + 1])

    def _count_histogram_batch(self) -> None:
        """Store the histograms' counts of the batch just completed (its samples still in
        the buffers included: they belong to its windows)."""
        b = self.histogram_batches_done
        for rep in self.replicas:
            histograms = [name for name in _Replica.histogram_names if hasattr(rep, name)]
            source = self._recorded(rep, ("buffer", "fill", "sums", "counts", *histograms))
            for name in histograms:
                batches = getattr(rep, f"{name}_batches")
                batches[b] = getattr(source, name) - batches[:b].sum(axis=0)
        self.histogram_batches_done = b + 1

    def _recorded(self, rep: _Replica, names=None):
        """``rep`` itself, or, where samples wait in its buffers, a copy of its arrays
        ``names`` (default all) with them recorded: what its sums and histograms hold once
        the buffers are flushed, the run itself unchanged."""
        if not rep.fill[:self.n_species].any():
            return rep
        copy = SimpleNamespace(**{name: getattr(rep, name).copy()
                                  for name in (names or rep.names)})
        self._flush(copy)
        return copy

    def _paper_kernel(self, rep: _Replica, steps: int, measure: bool, first: int) -> None:
        """``steps`` steps, the first being step ``first + 1`` of the current phase."""
        offset = 0 if self.phase == "equilibrate" else self.equilibration_steps
        if self.vector:
            kernels_nd.run_paper_nd(
                rep.state, self.bounds, self.partner_w, self.loss, self.friction,
                self.stat_var, self.noise, self.has_friction, self.cooling, self.masses,
                self.total_mass, self.dt, self.pairs_per_step, offset + first, steps,
                rep.rng, rep.ints, rep.clock, measure, self.steps_per_window,
                self.equilibration_steps, rep.sums, rep.counts, rep.log_energy, rep.hist_v,
                rep.hist_c, rep.hist_s, *self._histogram_arguments_nd(), self.energy_low)
            return
        kernels.run_paper(
            rep.state, self.bounds, self.partner_w, self.friction, self.stat_var, self.noise,
            self.has_friction, self.masses, self.total_mass, self.dt, self.pairs_per_step,
            offset + first, steps, rep.rng, rep.ring, rep.ints, measure, self.mean_frame,
            self.steps_per_window, self.equilibration_steps, rep.sums, rep.counts,
            rep.hist_v, rep.hist_c, *self._histogram_arguments(),
        )

    def _histogram_arguments(self):
        s = self.settings
        bins = s.histogram_bins
        return (-self.v_max, bins / (2 * self.v_max), -s.histogram_c_max,
                bins / (2 * s.histogram_c_max), self.c_inv)

    def _histogram_arguments_nd(self):
        """:meth:`_histogram_arguments` with the |c| histogram's ``bins / c_max``."""
        v_lo, v_iw, c_lo, c_iw, c_inv = self._histogram_arguments()
        return (v_lo, v_iw, c_lo, c_iw,
                self.settings.histogram_bins / self.settings.histogram_c_max, c_inv)

    def _synchronise(self, rep: _Replica, at: float) -> None:
        if self.vector:
            kernels_nd.synchronise_nd(rep.state, self.bounds, self.friction, self.stat_var,
                                      self.noise, self.has_friction, self.cooling, at, rep.rng)
            if self.mean_frame:
                self._to_centre_of_mass(rep)
            return
        kernels.synchronise(rep.state, self.bounds, self.friction, self.stat_var,
                            self.noise, self.has_friction, at, rep.rng)
        if self.mean_frame:
            self._to_centre_of_mass(rep)

    def _to_centre_of_mass(self, rep: _Replica) -> None:
        """Exact Galilean shift (Gamma = 0): zero total momentum."""
        if self.vector:
            for c in range(self.dimension):
                v = rep.state[:, c]
                momentum = math.fsum(
                    self.masses[a] * math.fsum(v[self.bounds[a]:self.bounds[a + 1]])
                    for a in range(self.n_species))
                v -= momentum / self.total_mass
            rep.clock[2:] = 0.0
            return
        v = rep.state[:, 0]
        momentum = math.fsum(
            self.masses[a] * math.fsum(v[self.bounds[a]:self.bounds[a + 1]])
            for a in range(self.n_species)
        )
        v -= momentum / self.total_mass
        rep.clock[1] = 0.0
        rep.clock[2] = 0.0

    def _log_energy(self, rep: _Replica) -> float:
        """ln of the physical kinetic energy of a cooling replica (exact sum; also
        refreshes the kernel's running energy)."""
        energy = kernels_nd.kinetic_energy(rep.state, self.bounds, self.masses,
                                           self.dimension)
        rep.clock[1] = energy
        return math.log(energy) - 2.0 * math.log(2.0) * int(rep.ints[2])

    def _begin_measuring_vector(self, at: float) -> None:
        self._map(lambda rep: self._synchronise(rep, at))
        d = self.dimension
        # the scale of c from the run itself: c^2 = d |v|^2 / (2 <|v|^2>) per species
        # (free cooling: of v / sqrt(T_g), each replica's own T_g = 2 E / (N d))
        mu2 = np.zeros(self.n_species)
        factors = []
        for rep in self.replicas:
            factor = 1.0
            if self.cooling:
                log_energy = self._log_energy(rep)
                rep.log_energy[0] = log_energy
                factor = 1.0 / (2.0 * float(rep.clock[1]) / (self.settings.n_particles * d))
            factors.append(factor)
        for a in range(self.n_species):
            lo, hi = self.bounds[a], self.bounds[a + 1]
            if hi > lo:
                mu2[a] = math.fsum(
                    factor * math.fsum((rep.state[lo:hi, :d] ** 2).ravel())
                    for rep, factor in zip(self.replicas, factors)
                ) / ((hi - lo) * len(self.replicas))
        scale = np.sqrt(2.0 * np.where(mu2 > 0, mu2, 1.0) / d)
        self.c_inv = 1.0 / scale
        s = self.settings
        self.v_max = s.histogram_v_max if s.histogram_v_max is not None else float(
            s.histogram_c_max * scale.max())
        self.phase = "measure"
        self.time = at

    def _begin_measuring(self, at: float) -> None:
        if self.vector:
            self._begin_measuring_vector(at)
            return
        self._map(lambda rep: self._synchronise(rep, at))
        # the scale of c from the run itself: the pooled snapshot mu_2 per species
        mu2 = np.zeros(self.n_species)
        for a in range(self.n_species):
            lo, hi = self.bounds[a], self.bounds[a + 1]
            if hi > lo:
                mu2[a] = math.fsum(
                    math.fsum(rep.state[lo:hi, 0] ** 2) for rep in self.replicas
                ) / ((hi - lo) * len(self.replicas))
        scale = np.sqrt(2.0 * np.where(mu2 > 0, mu2, 1.0))
        self.c_inv = 1.0 / scale
        s = self.settings
        self.v_max = s.histogram_v_max if s.histogram_v_max is not None else float(
            s.histogram_c_max * scale.max())
        self.phase = "measure"
        self.time = at

    def _flush(self, rep: _Replica) -> None:
        if self.vector:
            kernels_nd.flush_buffers_nd(rep.buffer, rep.fill, rep.sums, rep.counts,
                                        rep.hist_v, rep.hist_c, rep.hist_s,
                                        *self._histogram_arguments_nd(), self.dimension)
            return
        kernels.flush_buffers(rep.buffer, rep.fill, rep.sums, rep.counts, rep.hist_v,
                              rep.hist_c, *self._histogram_arguments())

    def _finish(self, at: float) -> None:
        for rep in self.replicas:
            self._flush(rep)
        self._map(lambda rep: self._synchronise(rep, at))
        if self.cooling:
            for rep in self.replicas:
                rep.log_energy[self.n_windows] = self._log_energy(rep)
        self.phase = "done"
        self.time = at

    # ---- results -----------------------------------------------------------
    def dataset(self):
        """The results as an :class:`xarray.Dataset` (the run file, :mod:`.run_file`);
        None before the first measurement window is complete."""
        if self.windows_done < 1:
            return None
        # an unfinished run: the buffered samples recorded in copies
        return run_file.run_dataset(self, [self._recorded(rep) for rep in self.replicas])


# --------------------------------------------------------------------------
# the public entry point
# --------------------------------------------------------------------------
def simulate(model: Model, settings: SimulationSettings, *,
             relaxation_time: float | None = None, progress: bool = False,
             checkpoint: str | Path | None = None, resume: str | Path | None = None):
    """Run the Monte Carlo simulation of a driven mixture.

    Parameters
    ----------
    model : Model
        The mixture, bath and tau_c (:mod:`granmix.model` conventions).
    settings : SimulationSettings
        Scheme, sizes, times, seed, replicas (see its docstring).
    relaxation_time : float, optional
        The model's temperature relaxation time tau (time), paper Eq.
        ``ctime``: pass :func:`granmix.theory.relaxation_time` of the model.
        Needed where ``settings`` leaves ``t_equilibrate`` (default 5 tau) or
        ``t_run`` (default 100 tau, at least 200 tau_c) to their defaults;
        with it the batches are also checked against tau.

    Other Parameters
    ----------------
    progress : bool
        A tqdm bar with the time left, on stderr.
    checkpoint : path, optional
        Write a checkpoint here every ``settings.checkpoint_every`` wall
        seconds and on SIGINT/SIGTERM; after a signal the run stops with
        :class:`SimulationInterrupted` (holding what was measured so far).
    resume : path, optional
        Continue the run saved in this checkpoint (``model`` and
        ``settings`` must match it, except threads and checkpoint_every).
        The result is bit-identical to an uninterrupted run.

    A model with ``dimension`` 2 or 3 simulates d-vector velocities; a model
    without a bath (``model.is_cooling``) cools freely and the run measures its
    homogeneous cooling state (see the module docstring and :mod:`.run_file`).

    Returns
    -------
    xarray.Dataset
        coords ``species`` (1..S), ``order`` (2..2K), ``sonine_order``
        (2..K), ``time`` (window centres), ``v``, ``c`` (bin centres),
        ``replica``, ``particle``; data ``temperature``, ``temperature_error``,
        ``temperature_ratio``, ``temperature_ratio_error`` (binary),
        ``moment``, ``moment_error`` (velocity^n), ``sonine``,
        ``sonine_error``, ``moment_series``, ``histogram_v`` (P(v), 1 /
        velocity), ``histogram_c`` (f(c)), their ``_error`` (batch means),
        ``final_velocity`` and ``particle_species``; attributes: the model,
        the settings, seed, scheme, wall time, collisions, provenance.

    Raises
    ------
    ParameterError
        Bad settings, or a default duration without ``relaxation_time``.
    NoStationaryStateError
        A default duration for a model whose temperature grows without bound.
    CheckpointError

    Examples
    --------
    >>> from granmix import Model
    >>> from granmix.theory import relaxation_time, temperatures
    >>> model = Model.one_species(r=0.5, friction=0.0, noise=0.0008, tau_c=250)
    >>> ds = simulate(model, SimulationSettings(n_particles=1000, t_run=25_000, batches=5, seed=1),
    ...               relaxation_time=relaxation_time(model))
    >>> round(float(ds.temperature[0] / temperatures(model)[0]), 1)  # T_1 against the exact theory
    1.0
    """
    if not isinstance(model, Model):
        raise ParameterError(f"model = {model!r}: expected a granmix.Model")
    if not isinstance(settings, SimulationSettings):
        raise ParameterError(f"settings = {settings!r}: expected a SimulationSettings")
    run = (Run.from_checkpoint(resume, model, settings, relaxation_time=relaxation_time)
           if resume is not None
           else Run.start(model, settings, relaxation_time=relaxation_time))
    received: list[int] = []
    with catching_signals(received, enabled=checkpoint is not None):
        return drive(run, progress=progress, checkpoint=checkpoint, received=received)


class catching_signals:
    """Within the block, SIGINT and SIGTERM only append their number to ``received``.

    Does nothing outside the main thread (signals cannot be caught there).
    """

    def __init__(self, received: list[int], *, enabled: bool = True):
        self.received = received
        self.enabled = enabled and threading.current_thread() is threading.main_thread()
        self.previous = {}

    def __enter__(self):
        if self.enabled:
            for number in (signal.SIGINT, signal.SIGTERM):
                self.previous[number] = signal.signal(
                    number, lambda n, _frame: self.received.append(n))
        return self.received

    def __exit__(self, *exc):
        for number, handler in self.previous.items():
            signal.signal(number, handler)
        return False


def drive(run: Run, *, progress: bool = False, checkpoint: str | Path | None = None,
          received: list[int] | None = None):
    """The run loop: chunks, progress bar, checkpoints; returns the Dataset.

    When ``received`` (filled by a signal handler, see :class:`catching_signals`)
    is non-empty at a chunk boundary, the run is checkpointed and
    :class:`SimulationInterrupted` raised.
    """
    received = received if received is not None else []
    settings = run.settings
    bar = None
    try:
        if progress:
            from ..io import progress as progress_bar

            # a bar on a terminal; a log gets a line as equilibration and measurement begin
            bar = progress_bar(
                run.total_time, desc=f"granmix simulate ({settings.scheme})",
                initial=run.simulated_time, unit="time",
                stages=[(run.t_equilibrate, "equilibrating"), (run.total_time, "measuring")],
                leave=False,
                bar_format="{l_bar}{bar}| t = {n:.5g}/{total:.5g} [{elapsed}<{remaining}]")
        last_checkpoint = time.monotonic()
        for _ in run.chunks():
            if bar is not None:
                bar.update(run.simulated_time - bar.n)
            if run.done:
                break
            if received:
                if checkpoint is not None:
                    run.save(checkpoint)
                raise SimulationInterrupted(
                    run.dataset(), Path(checkpoint) if checkpoint is not None else None,
                    received[0])
            if (checkpoint is not None
                    and time.monotonic() - last_checkpoint >= settings.checkpoint_every):
                try:
                    run.save(checkpoint)
                except OutputError as error:
                    # a full disk must not end a run that can still finish in memory;
                    # the previous checkpoint, if any, is intact (atomic writes)
                    warnings.warn(f"checkpoint not written, the run goes on: {error}",
                                  stacklevel=2)
                last_checkpoint = time.monotonic()
    finally:
        if bar is not None:
            bar.close()
    ds = run.dataset()
    if settings.scheme == "paper":
        _warn_resolved_bias(run, ds)
    return ds
