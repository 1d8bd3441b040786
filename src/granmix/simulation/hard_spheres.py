"""DSMC of inelastic hard spheres without time-step error (continuous time, thinning).

The model (:mod:`granmix.model`): a pair (i, j) of species (a, b) collides with a
direction :math:`\\hat s` in :math:`d\\Omega` at rate
:math:`(n\\chi/N)\\sigma_{ab}^{d-1}(\\mathbf g\\cdot\\hat s)\\Theta(\\mathbf g\\cdot\\hat s)d\\Omega`,
so at total rate :math:`\\lambda_{ij} = (n\\chi/N)\\sigma_{ab}^{d-1}\\beta_d|\\mathbf g|`
with :math:`\\hat s` then distributed as :math:`(\\hat g\\cdot\\hat s)\\Theta d\\Omega`; the
collision rule :func:`granmix.model.collide_vectors`; the OU bath per component.

Scheme (exact: no time step). Every particle carries a bound :math:`W_i` on
:math:`|\\mathbf v_i - \\mathbf u|` (``u`` the centre of mass at the last snapshot),
its own speed when it was last brought up to date (stored as float32, rounded up),
plus with a bath a margin :math:`\\delta_a` for the noise until its next
update (:func:`_bath_margins`). Since :math:`|\\mathbf g| \\le W_i + W_j`, the pair's
majorant is :math:`c_{ab}(W_i + W_j)`, :math:`c_{ab} = (n\\chi/N)\\beta_d\\sigma_{ab}^{d-1}`,
and its sum splits into one term per end of the pair,
:math:`R = \\sum_{a, b} c_{ab} S_a (N_b - \\delta_{ab})` with :math:`S_a = \\sum_{i\\in a} W_i`,
so a candidate costs O(1) (the per-particle form of the speed classes of
efficient DSMC, without classes)::

    (the candidate's gap, species pair, i and j from the choice stream, the rest
    from the events' stream)
    t += Exp(1) / R
    (a, b) with probability c_ab S_a (N_b - delta_ab) / R
    i in a with probability W_i / S_a (uniform i, kept with probability W_i / max W;
        one 64-bit draw a try: the index from its high word, the uniform from the low)
    j uniform in b, j != i
    bring i and j from t_i, t_j to t (exact OU per component, lazily)
    if |g| > W_i + W_j: count a violation (the pair's rate exceeded its bound)
    accept with probability min(1, |g| / (W_i + W_j)):
        s with density (g.s) Theta(g.s) (d = 1: s = sign g; d = 2: sin theta uniform
        in (-1, 1); d = 3: s = normalize(g_hat + e), e uniform on the sphere, the
        Lambert law, so that (g.s) s = (g + |g| e) / 2 needs no normalisation)
        collide (momentum exact, energy loss (1 - r^2) mu (g.s)^2 / 2)
    W_i, W_j to the new speeds (without a bath only after a collision); R follows

The acceptance is about :math:`\\langle|\\mathbf g|\\rangle / \\langle W_i + W_j\\rangle`,
0.71 for a Maxwellian without a bath (:math:`\\sqrt 2/2`), against 0.2 for the bound
:math:`w_a + w_b` of the species' largest speeds at N = 1e5.

Thinning with a bound that depends only on the past is exact (the accepted
events have the intensity :math:`\\lambda_{ij}(t)`) as long as the bound holds.
Without a bath a particle's speed changes only in its collisions, so the bound
always holds; with a bath a violation (possible only through the noise between
a particle's updates, which the margin makes rare) under-weights that one
candidate, and is counted and reported per collision
(:attr:`HardSphereResult.violation_rate`). The bounds are recomputed from the
velocities at every chunk's end, in the same pass as the snapshot and the
rescaling (:func:`_end_of_chunk`).

Choosing a candidate draws from its own random stream, so that the next one can
be chosen, and its particles' rows fetched from memory, while the current one is
done; a choice that the current candidate's new bounds would have changed is
made again (:func:`run_events`, Notes): the numbers are those of choosing one
candidate after the other.

Free cooling runs in scaled form: every chunk the velocities are multiplied by
:math:`\\lambda = \\sqrt{T_{ref}/T}` (the hard-sphere dynamics is invariant
under :math:`\\mathbf v \\to \\lambda\\mathbf v`, :math:`t \\to t/\\lambda`), so the HCS
is stationary in collision-counted time; the physical time and the
accumulated scale are kept.

Observables come from snapshots of all particles at the chunk ends, never
from the colliding pairs (fast particles collide more often, so the pairs are
a biased sample with velocity-dependent rates).
"""

from __future__ import annotations

import dataclasses
import json
import math
import signal
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import int64, njit, uint64

from ..errors import CheckpointError, NoStationaryStateError, OutputError, ParameterError
from ..model import Model, hemisphere_moment, model_from_description, species_counts
from .estimators import check_batches, jackknife, lag_one_correlation, stationary_estimates
from .intrinsics import prefetch_row
from .rng import exponential, next_u64, normal_pair, seed_states, uniform

#: the bath's margin of the particles' speed bounds, in standard deviations of the speed's
#: growth between two updates of a particle (see :func:`_bath_margins`); 7 keeps the
#: violations below 1e-9 per collision in the strong bath of
#: benchmarks/study_violation_rate.py (about 1e-10 extrapolated, where 6 gave 3e-9 for a
#: binary mixture)
BATH_MARGIN = 7.0
_LOG_FLOAT_MAX = math.log(np.finfo(float).max)
_INV_2_52 = 2.0 ** -52

__all__ = ["BOUND_SCHEME", "HardSphereInterrupted", "HardSphereResult", "HardSphereRun",
           "HardSphereSettings", "draw_directions", "draw_in_proportion", "packed_state",
           "run_events", "simulate_hard_spheres"]


# --------------------------------------------------------------------------
# compiled kernels
# --------------------------------------------------------------------------
@njit(inline="always")
def _below(n, s0, s1, s2, s3):
    """A uniform integer in [0, n), n < 2^32, exact (Lemire's multiply and reject).

    The remainder (2^32 - n) mod n (a slow division) is needed only when the low
    word of the product is below n, one draw in 2^32 / n.
    """
    while True:
        x, s0, s1, s2, s3 = next_u64(s0, s1, s2, s3)
        m = (x >> uint64(32)) * uint64(n)
        low = m & uint64(4294967295)
        if low >= uint64(n) or low >= (uint64(4294967296) - uint64(n)) % uint64(n):
            return int64(m >> uint64(32)), s0, s1, s2, s3  # int64: no uint64 mixing


@njit(inline="always")
def _sphere_point(s0, s1, s2, s3):
    """A uniform point on the unit sphere of R^3 (Marsaglia 1972: (x, y) uniform in the
    unit disk, q = x^2 + y^2, then (2x sqrt(1-q), 2y sqrt(1-q), 1 - 2q))."""
    while True:
        r1, s0, s1, s2, s3 = next_u64(s0, s1, s2, s3)
        r2, s0, s1, s2, s3 = next_u64(s0, s1, s2, s3)
        # the top 53 bits as signed integers: uniform on the grid 2^-52 Z of [-1, 1)
        x = float(int64(r1) >> int64(11)) * _INV_2_52
        y = float(int64(r2) >> int64(11)) * _INV_2_52
        q = x * x + y * y
        if q < 1.0:
            h = 2.0 * math.sqrt(1.0 - q)
            return x * h, y * h, 1.0 - 2.0 * q, s0, s1, s2, s3


@njit(inline="always")
def _direction(g, gnorm, d, s, s0, s1, s2, s3):
    """Fill s with a unit vector of density (g.s) Theta(g.s) dOmega (normalised)."""
    if d == 1:
        s[0] = 1.0 if g[0] > 0.0 else -1.0
    elif d == 2:
        u, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        sin_t = 2.0 * u - 1.0
        cos_t = math.sqrt(max(0.0, 1.0 - sin_t * sin_t))
        gx, gy = g[0] / gnorm, g[1] / gnorm
        s[0] = cos_t * gx - sin_t * gy
        s[1] = cos_t * gy + sin_t * gx
    else:
        while True:  # s = normalise(g_hat + e), e uniform on S^2: the Lambert law
            e0, e1, e2, s0, s1, s2, s3 = _sphere_point(s0, s1, s2, s3)
            a0 = g[0] / gnorm + e0
            a1 = g[1] / gnorm + e1
            a2 = g[2] / gnorm + e2
            an = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
            if an > 0.0:
                s[0], s[1], s[2] = a0 / an, a1 / an, a2 / an
                break
    return s0, s1, s2, s3


@njit(cache=True)
def draw_directions(g, count, rng):
    """``count`` collision directions for the relative velocity g (the scheme's law); for tests."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    d = g.shape[0]
    gnorm = math.sqrt(np.sum(g * g))
    out = np.empty((count, d))
    s = np.empty(d)
    for k in range(count):
        s0, s1, s2, s3 = _direction(g, gnorm, d, s, s0, s1, s2, s3)
        out[k] = s
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    return out


@njit(cache=True, nogil=True)
def _total_rate(rate_const, bound_sum, bounds, n_species, cumulative):
    """R and the cumulative weights of the ordered species pairs (a, b), row-major.

    Over the pairs of the bound :math:`c_{ab}(W_i + W_j)`, split into the term of
    each end: :math:`R = \\sum_{a, b} c_{ab} S_a (N_b - \\delta_{ab})`,
    :math:`S_a = \\sum_{i \\in a} W_i`.
    """
    total = 0.0
    k = 0
    for a in range(n_species):
        for b in range(n_species):
            others = bounds[b + 1] - bounds[b] - (1 if a == b else 0)
            total += rate_const[a, b] * bound_sum[a] * others
            cumulative[k] = total
            k += 1
    return total


@njit(inline="always")
def _bath_step(dt, friction, stat_var, noise, has_friction):
    """``(e^{-Gamma dt} - 1, width)`` of one component's exact bath transition over dt."""
    if dt > 0.0 and noise > 0.0:
        if has_friction:
            em = math.expm1(-friction * dt)  # exact for tiny Gamma dt
            return em, math.sqrt(-em * (2.0 + em) * stat_var)
        return 0.0, math.sqrt(2.0 * noise * dt)
    return 0.0, 0.0


@njit(cache=True, nogil=True)
def _bath_margins(speed_sum, bounds, rate_const, friction, stat_var, noise, has_friction,
                  margin, out):
    """The bath's margin per species, :math:`\\delta_a`: ``margin`` standard deviations of
    one component's bath increment over the mean time between two updates of a
    particle, :math:`\\bar\\tau = N / (2R)` (R with these margins: a fixed point, three
    iterations from no margin).

    A bound :math:`W_i = |\\mathbf v_i - \\mathbf u| + \\delta_a` set when particle i was
    brought up to date holds until its next update unless the bath's noise carried it
    further; the noise is unbounded, so the margin makes a violation rare, not
    impossible (the violations are counted).
    """
    n_species = bounds.shape[0] - 1
    n = bounds[n_species]
    scratch = np.empty(n_species * n_species)
    sums = np.empty(n_species)
    for a in range(n_species):
        out[a] = 0.0
    for _ in range(3):
        for a in range(n_species):
            sums[a] = speed_sum[a] + (bounds[a + 1] - bounds[a]) * out[a]
        total = _total_rate(rate_const, sums, bounds, n_species, scratch)
        for a in range(n_species):
            out[a] = 0.0
            if total > 0.0 and noise[a] > 0.0:
                em, width = _bath_step(n / (2.0 * total), friction[a], stat_var[a], noise[a],
                                       has_friction)
                out[a] = margin * width


@njit(inline="always")
def _bound32(speed):
    """A float32 bound on ``speed``: rounded up, so that it never falls below it.

    Round to nearest errs by at most 2^-24 relatively; the factor 1 + 2^-22 covers
    that and the float64 rounding of the speed (and makes |g| = W_i + W_j, exact for
    antiparallel velocities, never a violation).
    """
    return np.float32(speed * (1.0 + 2.0 ** -22))


@njit(inline="always")
def _three(vector):
    """The components of a d-vector (d <= 3) as three, zeros past d.

    The kernels write three components out whatever d (a loop over a run-time d costs
    its overhead on every candidate); the packed state's columns past d hold zeros, so
    sums over three components are the sums over d, in the same order.
    """
    d = vector.shape[0]
    return vector[0], vector[1] if d > 1 else 0.0, vector[2] if d > 2 else 0.0


@njit(inline="always")
def _speed_squared(state, i, u0, u1, u2):
    """:math:`|\\mathbf v_i - \\mathbf u|^2` of row i of the packed state, with
    ``(u0, u1, u2)`` from :func:`_three`."""
    x0 = state[i, 0] - u0
    x1 = state[i, 1] - u1
    x2 = state[i, 2] - u2
    return x0 * x0 + x1 * x1 + x2 * x2


@njit(inline="always")
def _pick_in_proportion(w, lo, n, lift, largest, watch_1, watch_2, s0, s1, s2, s3):
    """An index k in [0, n) with probability ``(w[lo + k] + lift) / sum(w[lo:lo + n] + lift)``,
    by rejection: k uniform, kept with probability ``(w[lo + k] + lift) / largest``
    (``largest`` at least every weight). One 64-bit output a try: k from its high word
    (Lemire's multiply and reject, n < 2^32), the uniform from its low word, so the
    probabilities are exact to 2^-32. Also returns whether a try proposed ``watch_1`` or
    ``watch_2`` (whose weights may be about to change).
    """
    low_word = uint64(4294967295)
    top = largest * 2.0 ** -32
    touched = False
    while True:
        x, s0, s1, s2, s3 = next_u64(s0, s1, s2, s3)
        m = (x >> uint64(32)) * uint64(n)
        low = m & low_word
        if low < uint64(n) and low < (uint64(4294967296) - uint64(n)) % uint64(n):
            continue  # Lemire's rejection (one draw in 2^32 / n)
        k = int64(m >> uint64(32))
        touched = touched or k == watch_1 or k == watch_2
        if float(x & low_word) * top < w[lo + k] + lift:
            return k, touched, s0, s1, s2, s3


@njit(cache=True)
def draw_in_proportion(w, count, rng):
    """``count`` indices drawn in proportion to the weights w (the scheme's choice of i);
    for tests."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    largest = w.max()
    out = np.empty(count, dtype=np.int64)
    for k in range(count):
        out[k], _, s0, s1, s2, s3 = _pick_in_proportion(w, 0, w.shape[0], 0.0, largest, -1, -1,
                                                        s0, s1, s2, s3)
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    return out


@njit(inline="always")
def _species_pair(target, cumulative, n_species):
    """The ordered species pair (a, b) whose cumulative weight first reaches ``target``."""
    k = 0
    while k < n_species * n_species - 1 and cumulative[k] < target:
        k += 1
    return k // n_species, k % n_species


@njit(inline="always")
def _choose_candidate(w, lift, bounds, cumulative, n_species, total, bound_max, watch_1,
                      watch_2, s0, s1, s2, s3):
    """One candidate from the choice stream: its exponential gap (in units of 1 / R), the
    uniform that chose its species pair, the pair (a, b), particles i and j, and whether
    choosing i proposed ``watch_1`` or ``watch_2``."""
    gap, s0, s1, s2, s3 = exponential(s0, s1, s2, s3)
    a = 0
    b = 0
    u = 0.0
    if n_species > 1:
        u, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        a, b = _species_pair(u * total, cumulative, n_species)
    # i in a with probability W_i / S_a: i uniform (Lemire, the high word) kept with
    # probability W_i / max W (the low word)
    lo = bounds[a]
    na = bounds[a + 1] - lo
    ia, touched, s0, s1, s2, s3 = _pick_in_proportion(w, lo, na, lift[a],
                                                      bound_max[a] + lift[a], watch_1 - lo,
                                                      watch_2 - lo, s0, s1, s2, s3)
    # j uniform among the others of b
    if a == b:
        jb, s0, s1, s2, s3 = _below(na - 1, s0, s1, s2, s3)
        if jb >= ia:
            jb += 1
        j = lo + jb
    else:
        jb, s0, s1, s2, s3 = _below(bounds[b + 1] - bounds[b], s0, s1, s2, s3)
        j = bounds[b] + jb
    return gap, u, a, b, lo + ia, j, touched, s0, s1, s2, s3


@njit(cache=True, nogil=True)
def run_events(state, w, bounds, partner_w, loss_coefficient, rate_const, friction,
               stat_var, noise, has_friction, frame, bound_speed, rng, clock, counters, cooling,
               t_end, max_collisions, bound_factor, margin, lookahead):
    """Candidate events until the clock passes ``t_end`` or ``max_collisions`` are accepted.

    The majorant (see the module docstring): particle i carries a bound
    :math:`W_i = w_i + \\delta_a` on :math:`|\\mathbf v_i - \\mathbf u|`, ``w_i`` its speed
    about the frame when it was last brought up to date and :math:`\\delta_a` the bath's
    margin (:func:`_bath_margins`, zero without a bath); the pair's candidate rate is
    :math:`c_{ab}(W_i + W_j) \\ge c_{ab}|\\mathbf g|`.

    Every argument is passed, with the types below (numba compiles the kernel once for
    each pattern of argument types, and each takes some 15 s).

    Parameters
    ----------
    state : float64 (N, 4)
        One row per particle, sorted by species: the velocity in columns 0 .. d - 1
        and in column 3 the time it refers to (lazy bath); one 32-byte row, so that a
        candidate reads one cache line per particle.
    w : float32 (N,)
        The speeds :math:`|\\mathbf v_i - \\mathbf u|`, rounded up (:func:`_bound32`; set
        by the chunk-end pass, :func:`_end_of_chunk`, and kept up to date here).
    partner_w, loss_coefficient : float64 (S, S)
        :math:`(1 + r_{ab}) m_b / (m_a + m_b)` (:attr:`Model.partner_weight`) and
        :math:`(1 - r_{ab}^2)\\mu_{ab}/2`.
    rate_const : float64 (S, S)
        :math:`c_{ab} = (n\\chi/N)\\beta_d\\sigma_{ab}^{d-1}`.
    frame : float64 (d,)
        The frame velocity u (any fixed vector; the centre of mass keeps the bounds tight).
    bound_speed : float64 (S,)
        Set to the largest :math:`W_i` of each species (an output).
    rng : uint64 (2, 4)
        Two xoshiro256++ states: row 0 for the events (the bath's normals, the
        acceptance, the direction), row 1 for the choice of the candidates (their
        gaps, species pairs and particles), updated.
    clock : float64[1]
        The time (updated: the time of the first candidate not done).
    counters : int64[3]
        candidates, accepted collisions, violations (updated).
    cooling : float64[4]
        Free cooling only (``noise == 0``): kinetic energy E (kept exactly
        with each collision's loss), then accumulated
        :math:`\\sum_k \\Delta E_k / (E_k \\sqrt{T_k})`, :math:`\\int \\sqrt{T}\\,dt`
        and :math:`\\int dt`, :math:`T = 2E/(N d)` (updated).
    bound_factor : float
        1 is the exact scheme; less than 1 caps the bounds at entry at this
        fraction of each species' largest speed, forcing violations (for tests).
    margin : float
        The bath's margin in standard deviations of the growth between updates.
    lookahead : bool
        Choose each candidate while the one before is done (True), or after it
        (False); the same numbers either way (see Notes).

    Notes
    -----
    The bounds are float32 (rounded up, :func:`_bound32`): the rejection that picks i
    in proportion to :math:`W_i` reads them at random, and 4 bytes a particle stay in
    the core's cache where the rows do not. One 64-bit output gives a try both its
    index (Lemire's method on the high word) and its uniform (the low word, so the
    selection probabilities are exact to :math:`2^{-32}`).

    The rows of a candidate are far apart in memory, and waiting for them costs
    more than the arithmetic. So the next candidate is chosen (from its own
    stream) before the current one is done, and its rows are fetched meanwhile.
    The choice must be the one made after the current candidate's bounds change;
    it is, unless choosing i proposed one of the two particles whose bounds
    changed, the species' largest bound grew, or (mixtures) the species pair
    moved across the changed weights. Then the choice stream is set back and the
    candidate chosen again, so that ``lookahead`` changes the speed and never a
    number (a test compares both ways bit for bit).
    """
    s0, s1, s2, s3 = rng[0, 0], rng[0, 1], rng[0, 2], rng[0, 3]
    q0, q1, q2, q3 = rng[1, 0], rng[1, 1], rng[1, 2], rng[1, 3]
    n = state.shape[0]
    d = frame.shape[0]
    n_species = bounds.shape[0] - 1
    is_cooling = noise.max() == 0.0
    # bound_factor: the bounds capped at that fraction of the species' largest (tests)
    if bound_factor != 1.0:
        for a in range(n_species):
            cap = 0.0
            for i in range(bounds[a], bounds[a + 1]):
                cap = max(cap, float(w[i]))
            cap *= bound_factor
            for i in range(bounds[a], bounds[a + 1]):
                w[i] = np.float32(min(max(bound_factor, 1.0) * float(w[i]), cap))
    # the bounds' sums S_a (with the margins) and maxima per species
    bound_sum = np.zeros(n_species)
    bound_max = np.zeros(n_species)
    delta = np.zeros(n_species)
    for a in range(n_species):
        for i in range(bounds[a], bounds[a + 1]):
            bound_sum[a] += w[i]
            bound_max[a] = max(bound_max[a], float(w[i]))
    if not is_cooling:
        _bath_margins(bound_sum, bounds, rate_const, friction, stat_var, noise, has_friction,
                      margin, delta)
    for a in range(n_species):
        bound_sum[a] += (bounds[a + 1] - bounds[a]) * delta[a]
    cumulative = np.empty(n_species * n_species)
    total = _total_rate(rate_const, bound_sum, bounds, n_species, cumulative)
    g = np.zeros(3)  # g[d:] stays 0
    s = np.empty(d)
    f0, f1, f2 = _three(frame)
    t = clock[0]
    candidates = 0
    accepted = 0
    violations = 0
    energy = cooling[0]
    temperature_per_energy = 2.0 / (n * d)
    sqrt_t = math.sqrt(temperature_per_energy * energy) if is_cooling and energy > 0.0 else 0.0
    loss_sum, root_time, plain_time = 0.0, 0.0, 0.0
    gap, _, a, b, i, j, touched, q0, q1, q2, q3 = _choose_candidate(
        w, delta, bounds, cumulative, n_species, total, bound_max, -1, -1, q0, q1, q2, q3)
    p0, p1, p2, p3 = q0, q1, q2, q3  # the choice stream before the next candidate's choice
    while accepted < max_collisions:
        dt = gap / total
        if t + dt >= t_end:
            if is_cooling:
                root_time += sqrt_t * (t_end - t)
                plain_time += t_end - t
            t = t_end
            break
        if is_cooling:
            root_time += sqrt_t * dt
            plain_time += dt
        t += dt
        candidates += 1
        if lookahead:  # the next candidate now, from the bounds before this one (Notes)
            p0, p1, p2, p3 = q0, q1, q2, q3
            gap_n, u_n, a_n, b_n, i_n, j_n, touched, q0, q1, q2, q3 = _choose_candidate(
                w, delta, bounds, cumulative, n_species, total, bound_max, i, j,
                q0, q1, q2, q3)
            largest_n = bound_max[a_n]
            prefetch_row(state, i_n)
            prefetch_row(state, j_n)
        wi_old = float(w[i])
        wj_old = float(w[j])
        bound = wi_old + wj_old + delta[a] + delta[b]
        if not is_cooling:  # both through the bath: pair c of normals for component c
            em_i, width_i = _bath_step(t - state[i, 3], friction[a], stat_var[a], noise[a],
                                       has_friction)
            em_j, width_j = _bath_step(t - state[j, 3], friction[b], stat_var[b], noise[b],
                                       has_friction)
            # written out, as everything over the components here (a loop over a run-time
            # d costs its overhead on every candidate); the same operations in order
            z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
            state[i, 0] += em_i * state[i, 0] + width_i * z1
            state[j, 0] += em_j * state[j, 0] + width_j * z2
            if d > 1:
                z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
                state[i, 1] += em_i * state[i, 1] + width_i * z1
                state[j, 1] += em_j * state[j, 1] + width_j * z2
            if d > 2:
                z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
                state[i, 2] += em_i * state[i, 2] + width_i * z1
                state[j, 2] += em_j * state[j, 2] + width_j * z2
            state[i, 3] = t
            state[j, 3] = t
        # three components whatever d (_three)
        g[0] = state[i, 0] - state[j, 0]
        g[1] = state[i, 1] - state[j, 1]
        g[2] = state[i, 2] - state[j, 2]
        g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
        gnorm = math.sqrt(g2)
        violated = gnorm > bound
        if violated:
            violations += 1
        u, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        hit = u * bound <= gnorm  # probability min(1, |g| / bound); u in (0, 1]
        if hit:
            wa = partner_w[a, b]
            wb = partner_w[b, a]
            if d == 3:
                # s = (g^ + e)/|g^ + e| with e uniform on the sphere has the law (g^.s) Theta,
                # and then (g.s) s = (g + |g| e) / 2, (g.s)^2 = (|g|^2 + |g| g.e) / 2
                e0, e1, e2, s0, s1, s2, s3 = _sphere_point(s0, s1, s2, s3)
                h0 = 0.5 * (g[0] + gnorm * e0)
                h1 = 0.5 * (g[1] + gnorm * e1)
                h2 = 0.5 * (g[2] + gnorm * e2)
                normal2 = 0.5 * (g2 + gnorm * (g[0] * e0 + g[1] * e1 + g[2] * e2))
                state[i, 0] -= wa * h0
                state[i, 1] -= wa * h1
                state[i, 2] -= wa * h2
                state[j, 0] += wb * h0
                state[j, 1] += wb * h1
                state[j, 2] += wb * h2
            else:
                s0, s1, s2, s3 = _direction(g, gnorm, d, s, s0, s1, s2, s3)
                normal = 0.0
                for c in range(d):
                    normal += g[c] * s[c]
                for c in range(d):
                    state[i, c] -= wa * normal * s[c]
                    state[j, c] += wb * normal * s[c]
                normal2 = normal * normal
            accepted += 1
            if is_cooling:
                # the exact loss (1 - r^2) mu (g.s)^2 / 2, so E needs no recomputation
                loss = loss_coefficient[a, b] * normal2
                loss_sum += loss / (energy * sqrt_t)
                energy -= loss
                sqrt_t = math.sqrt(temperature_per_energy * energy)
        changed = hit or violated or not is_cooling  # i, j changed (or were under-bounded)
        if changed:
            wi = _bound32(math.sqrt(_speed_squared(state, i, f0, f1, f2)))
            wj = _bound32(math.sqrt(_speed_squared(state, j, f0, f1, f2)))
            bound_sum[a] += float(wi) - wi_old
            bound_sum[b] += float(wj) - wj_old
            w[i] = wi
            w[j] = wj
            bound_max[a] = max(bound_max[a], float(wi))
            bound_max[b] = max(bound_max[b], float(wj))
            if n_species == 1:
                total = rate_const[0, 0] * bound_sum[0] * (n - 1)
            else:
                total = _total_rate(rate_const, bound_sum, bounds, n_species, cumulative)
        if lookahead:
            if changed and (touched or bound_max[a_n] != largest_n or (
                    n_species > 1
                    and _species_pair(u_n * total, cumulative, n_species) != (a_n, b_n))):
                q0, q1, q2, q3 = p0, p1, p2, p3  # chosen again, after this candidate
                gap_n, u_n, a_n, b_n, i_n, j_n, touched, q0, q1, q2, q3 = _choose_candidate(
                    w, delta, bounds, cumulative, n_species, total, bound_max, -1, -1,
                    q0, q1, q2, q3)
            gap, a, b, i, j = gap_n, a_n, b_n, i_n, j_n
        elif accepted < max_collisions:
            gap, _, a, b, i, j, touched, q0, q1, q2, q3 = _choose_candidate(
                w, delta, bounds, cumulative, n_species, total, bound_max, -1, -1,
                q0, q1, q2, q3)
    if lookahead and accepted >= max_collisions:
        q0, q1, q2, q3 = p0, p1, p2, p3  # the next candidate was chosen but is not done
    rng[0, 0], rng[0, 1], rng[0, 2], rng[0, 3] = s0, s1, s2, s3
    rng[1, 0], rng[1, 1], rng[1, 2], rng[1, 3] = q0, q1, q2, q3
    clock[0] = t
    counters[0] += candidates
    counters[1] += accepted
    counters[2] += violations
    cooling[0] = energy
    cooling[1] += loss_sum
    cooling[2] += root_time
    cooling[3] += plain_time
    for a in range(n_species):
        bound_speed[a] = bound_max[a] + delta[a]
    return accepted


# --------------------------------------------------------------------------
# settings, result and the run loop
# --------------------------------------------------------------------------
#: how the candidates are bounded (recorded in the run file; the module docstring has the scheme)
BOUND_SCHEME = ("per-particle speed bounds: |g| <= W_i + W_j, W_i the particle's |v_i - u| "
                "when last brought up to date (times bound_factor; float32, rounded up), "
                f"plus with a bath a margin of {BATH_MARGIN:g} standard deviations of "
                "the noise until its next update; candidates i in proportion to W_i, j "
                "uniform, chosen from their own random stream (one candidate ahead); the "
                "bounds recomputed from the velocities at every chunk")


@dataclass(frozen=True)
class HardSphereSettings:
    """Settings of :func:`simulate_hard_spheres` (durations in collisions per particle).

    Parameters
    ----------
    n_particles : int
        N (each species at least 2 particles).
    equilibrate, run : float
        Collisions per particle before measuring, and while measuring.
    sample_every : float
        Collisions per particle between two snapshots (the chunk; the bounds
        are refreshed, and a cooling gas rescaled, at every snapshot). A driven gas's
        snapshots are ``sample_every / nu`` apart in time, nu its collision rate over the
        equilibration's last quarter, so that they sample it at equal times.
    batches : int
        Batch means (errors by the delete-one-batch jackknife).
    seed : int
    initial_temperature : float
        Every species starts Maxwellian at this temperature (energy); in free
        cooling it is also the reference temperature of the scaled dynamics.
    bound_factor : float
        Multiplies the particles' speed bounds :math:`W_i` at every refresh; 1
        (default) is the exact scheme, less than 1 caps each bound at that fraction
        of its species' largest speed and so forces violations (for tests).
    histogram_bins, histogram_c_max : int, float
        The snapshots' histograms of every component of :math:`\\mathbf c` on
        [-c_max, c_max] and of :math:`|\\mathbf c|` on [0, c_max] (d > 1), in this many bins,
        :math:`\\mathbf c = (\\mathbf v - \\mathbf u)/c_a`, :math:`c_a = \\sqrt{2T_a/m_a}` of the
        first measured snapshot (:func:`_end_of_chunk`).
    moments_order : int
        Highest even moment 2K measured from the snapshots,
        :math:`\\langle|\\mathbf v|^2\\rangle .. \\langle|\\mathbf v|^{2K}\\rangle`
        (default 8; at least 4, for :math:`a_2`).
    checkpoint_every : float
        Wall-clock seconds between checkpoints of :meth:`HardSphereRun.drive`
        (when it is given a checkpoint path).
    """

    n_particles: int = 10_000
    equilibrate: float = 20.0
    run: float = 200.0
    sample_every: float = 1.0
    batches: int = 20
    seed: int = 2002
    initial_temperature: float = 1.0
    bound_factor: float = 1.0
    moments_order: int = 8
    checkpoint_every: float = 300.0
    histogram_bins: int = 400
    histogram_c_max: float = 8.0

    def __post_init__(self) -> None:
        if isinstance(self.n_particles, bool) or not isinstance(self.n_particles, int) \
                or not 4 <= self.n_particles < 2 ** 31:
            raise ParameterError(f"n_particles = {self.n_particles!r}: expected an integer "
                                 "in [4, 2^31)")
        if isinstance(self.histogram_bins, bool) or not isinstance(self.histogram_bins, int) \
                or not 1 <= self.histogram_bins <= 100_000:
            raise ParameterError(f"histogram_bins = {self.histogram_bins!r}: expected an integer "
                                 "in [1, 100000]")
        for name in ("equilibrate", "run", "sample_every", "initial_temperature",
                     "bound_factor", "checkpoint_every", "histogram_c_max"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and not isinstance(value, bool)
                    and math.isfinite(value)
                    and (value >= 0 if name == "equilibrate" else value > 0)):
                raise ParameterError(f"{name} = {value!r}: expected a finite number "
                                     + (">= 0" if name == "equilibrate" else "> 0"))
        if isinstance(self.batches, bool) or not isinstance(self.batches, int) \
                or self.batches < 2:
            raise ParameterError(f"batches = {self.batches!r}: expected an integer >= 2")
        if self.run / self.sample_every < self.batches:
            raise ParameterError(f"run = {self.run}: fewer snapshots (run / sample_every = "
                                 f"{self.run / self.sample_every:g}) than batches "
                                 f"({self.batches})")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) \
                or not 0 <= self.seed < 2 ** 63:
            raise ParameterError(f"seed = {self.seed!r}: expected an integer in [0, 2^63)")
        order = self.moments_order
        if isinstance(order, bool) or not isinstance(order, int) or order % 2 \
                or not 4 <= order <= 64:
            raise ParameterError(f"moments_order = {order!r}: expected an even integer in "
                                 "[4, 64]")

    def to_mapping(self) -> dict:
        """The settings as a JSON-ready dict (inverse: ``HardSphereSettings(**mapping)``)."""
        return dataclasses.asdict(self)

    def identity(self) -> dict:
        """The settings that determine the numbers (not ``checkpoint_every``)."""
        out = self.to_mapping()
        out.pop("checkpoint_every")
        return out


@dataclass
class HardSphereResult:
    """Estimates of a hard-sphere run, each ``(value, standard error)`` (batch means).

    In free cooling ``temperatures`` are :math:`T_a / T` (T = :math:`\\sum_a x_a T_a`),
    ``cooling_rate`` is :math:`\\zeta / (n\\chi\\sqrt T)` (:math:`dT/dt = -\\zeta T`; stationary,
    since :math:`\\zeta \\propto \\sqrt T`; times :math:`\\sqrt m / \\sigma^{d-1}` it is the
    usual reduced :math:`\\zeta^*`) and ``collision_frequency`` likewise
    :math:`\\nu / (n\\chi\\sqrt T)`; when driven, ``collision_frequency`` is :math:`\\nu`
    (1 / time). :math:`\\nu` counts the collisions per particle per unit time (two per
    collision); ``cooling_per_collision`` is :math:`\\zeta/\\nu` (the cooling rate in
    units of the mean collision time, as ``Lambda tau_c`` of the Maxwell model).
    ``sonine_a2[a]`` is
    :math:`\\frac{d}{d+2}\\langle|\\mathbf v|^4\\rangle/\\langle|\\mathbf v|^2\\rangle^2 - 1`
    (about the centre of mass, or about rest with an OU bath) from snapshots;
    ``moments`` the :math:`\\langle|\\mathbf v|^{2k}\\rangle`, k = 1..K (free cooling: of
    :math:`\\mathbf v/\\sqrt T`), and ``sonine`` :math:`a_2 .. a_K` (basis of order
    d/2 - 1), shapes (S, K) and (S, K - 1).
    ``physical_time`` (inf past the float64 range), its logarithm ``log_physical_time``
    and ``log_scale`` (free cooling: simulated velocities are :math:`e^{\\rm log\\_scale}`
    times the physical ones) give the physical cooling history. ``snapshots`` were measured
    (``complete`` False: an interrupted run's estimates so far).
    """

    model: Model
    settings: HardSphereSettings
    temperatures: tuple
    temperature_ratio: tuple | None
    sonine_a2: tuple
    collision_frequency: tuple
    cooling_rate: tuple | None
    candidates: int
    collisions: int
    violations: int
    physical_time: float
    log_physical_time: float
    log_scale: float
    extra: dict = field(default_factory=dict)
    moments: tuple | None = None
    sonine: tuple | None = None
    cooling_per_collision: tuple | None = None
    snapshots: int = 0
    n_batches: int = 0
    complete: bool = True
    wall_time: float = 0.0
    frame: str = ""
    histograms: dict | None = None

    @property
    def acceptance(self) -> float:
        """Accepted collisions per candidate."""
        return self.collisions / self.candidates if self.candidates else float("nan")

    @property
    def violation_rate(self) -> float:
        """Bound violations per accepted collision."""
        return self.violations / self.collisions if self.collisions else float("nan")

    def dataset(self):
        """The run file, an :class:`xarray.Dataset`
        (:func:`granmix.simulation.run_file.hard_sphere_dataset`)."""
        from .run_file import hard_sphere_dataset

        return hard_sphere_dataset(self)


class _State:
    """Arrays of one run, converted once from the model."""

    def __init__(self, model: Model, settings: HardSphereSettings):
        m = model.as_float()
        self.d = d = m.dimension
        if d > 3:
            raise ParameterError(f"dimension = {d}: the hard-sphere simulation runs in "
                                 "d = 1, 2, 3")
        counts = species_counts(m.fractions, settings.n_particles)
        if np.any(counts < 2):
            raise ParameterError(f"n_particles = {settings.n_particles}: every species needs "
                                 f"at least 2 particles, got {counts.tolist()}")
        self.counts = counts
        self.n = n = int(counts.sum())
        self.bounds = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.masses = np.array(m.masses)
        self.particle_mass = np.repeat(self.masses, counts)
        self.partner_w = np.array(m.partner_weight, dtype=float)
        r = np.array(m.restitution, dtype=float)
        ma, mb = self.masses[:, None], self.masses[None, :]
        self.loss_coefficient = (1 - r * r) * ma * mb / (ma + mb) / 2
        self.rate_const = (np.array(m.pair_rate_constant, dtype=float) / n
                           * hemisphere_moment(d, 1))
        self.pairs = np.outer(counts, counts).astype(float)
        np.fill_diagonal(self.pairs, counts * (counts - 1) / 2.0)
        self.friction = np.array(m.species_friction, dtype=float)
        self.noise = np.array(m.species_noise, dtype=float)
        self.has_friction = bool(m.bath.friction > 0)
        self.stat_var = (self.noise / self.friction if self.has_friction
                         else np.zeros_like(self.noise))
        self.cooling = m.is_cooling


class HardSphereRun:
    """One hard-sphere run, advanced chunk by chunk (:meth:`chunks`), resumable.

    Order of operations: Maxwellian start at ``initial_temperature`` (centre
    of mass removed); equilibrate for ``equilibrate`` collisions per particle
    (chunks of ``sample_every``); measure the collision rate, then run
    ``run / sample_every`` chunks of equal time ``sample_every / nu``; at
    every chunk end bring all particles to the time, take the snapshot,
    refresh the frame and the bounds, and in free cooling rescale to the
    reference temperature. See the module docstring for one event.

    Every number of the state is in arrays and exact floats, so a run saved
    (:meth:`save`) and resumed (:meth:`from_checkpoint`) gives the same result,
    bit for bit, as one that was never stopped.
    """

    #: the arrays of a checkpoint
    ARRAYS = ("v", "tlast", "w", "clock", "counters", "cooling", "frame", "bound_speed", "rng",
              "sums", "rates", "hist_c", "hist_speed", "c_scale")
    #: the scalars of a checkpoint (its ``meta``, with the model and the settings)
    SCALARS = ("phase", "done_eq", "snapshots_done", "t_eq0", "done_eq0", "nu", "dt_chunk",
               "log_scale", "scaled_physical_time", "wall_time")

    def __init__(self, model: Model, settings: HardSphereSettings, *, fresh: bool = True):
        if not isinstance(model, Model) or not model.is_hard_spheres:
            raise ParameterError(f"model = {model!r}: expected a granmix.Model with the "
                                 "hard-sphere kernel")
        if not isinstance(settings, HardSphereSettings):
            raise ParameterError(f"settings = {settings!r}: expected a HardSphereSettings")
        if (model.bath.friction == 0 and model.bath.noise > 0
                and all(r == 1 for row in model.restitution for r in row)):
            raise NoStationaryStateError(
                "no stationary state: friction = 0 with every restitution = 1 (the noise pumps "
                "energy in and nothing removes it), so there is nothing stationary to measure; "
                "make some restitution < 1 or friction > 0")
        self.model, self.settings = model, settings
        self.st = st = _State(model, settings)
        n, d = st.n, st.d
        self.per_chunk = max(1, int(round(settings.sample_every * n / 2)))
        self.target_eq = max(int(round(settings.equilibrate * n / 2)), self.per_chunk)
        self.n_snapshots = int(round(settings.run / settings.sample_every))
        self.K = settings.moments_order // 2
        self.phase = "equilibrate"
        self.done_eq = 0
        self.snapshots_done = 0
        # the collision rate nu that spaces a driven run's snapshots is measured from
        # (t_eq0, done_eq0) to the equilibration's end
        self.t_eq0 = 0.0
        self.done_eq0 = 0
        self.nu = math.nan
        self.dt_chunk = math.nan
        # v_sim = e^log_scale v_physical; the physical time is kept in units of the current
        # scale, t_physical = scaled_physical_time e^log_scale, so that neither overflows
        # (in free cooling both grow as e^log_scale, past float64 in long runs)
        self.log_scale = 0.0
        self.scaled_physical_time = 0.0
        self.wall_time = 0.0
        self.sums = np.zeros((self.n_snapshots, len(st.masses), self.K))
        # collisions, int sqrt(T) dt (driven: the time), and in free cooling the sum of
        # loss / (E sqrt T) and the time
        self.rates = np.zeros((self.n_snapshots, 1, 4))
        # the snapshots' histograms of c and |c| (counted by _end_of_chunk), one per batch of
        # snapshots (the batches of the whole run's moments), for batch-means errors
        self.hist_c = np.zeros((settings.batches, len(st.masses), settings.histogram_bins),
                               dtype=np.int64)
        self.hist_speed = np.zeros_like(self.hist_c)
        self.c_scale = np.zeros(len(st.masses))
        if not fresh:
            return
        # two streams: the events' (the SeedSequence's child 0) and the candidates' choice
        # (child 2); child 1 draws the start
        self.rng = seed_states(settings.seed, 3)[[0, 2]]
        # the start: Maxwellians (numpy's generator from the same seed, then xoshiro for events)
        start = np.random.default_rng(np.random.SeedSequence(settings.seed).spawn(2)[1])
        v = start.normal(size=(n, d)) * np.sqrt(settings.initial_temperature
                                                / st.particle_mass)[:, None]
        v -= st.particle_mass @ v / st.particle_mass.sum()
        self.state = packed_state(v, np.zeros(n))
        self.clock = np.zeros(1)
        self.counters = np.zeros(3, dtype=np.int64)
        self.cooling = np.zeros(4)
        self.frame = np.zeros(d)
        self.bound_speed = np.zeros(len(st.masses))
        self.w = np.empty(n, dtype=np.float32)
        if st.cooling:  # the frame and the energy the first rescaling needs (with a bath
            # the chunk's end finds the centre of mass itself)
            _synchronise(self.state, d, st.bounds, st.friction, st.stat_var, st.noise,
                         st.has_friction, self.clock[0], self.rng[0], st.particle_mass,
                         self.frame)
            self.cooling[0] = _energy(self.state, st.particle_mass, self.frame)
        self._end_chunk(measure=False)
        self.t_eq0 = float(self.clock[0])

    # ---- the steps -----------------------------------------------------------
    # ---- the particles' state ------------------------------------------------
    @property
    def v(self) -> np.ndarray:
        """The velocities, (N, d), sorted by species (a view of the packed state)."""
        return self.state[:, :self.st.d]

    @property
    def tlast(self) -> np.ndarray:
        """The times the velocities refer to (lazy bath), (N,) (a view of the packed state)."""
        return self.state[:, 3]

    # ---- the steps -----------------------------------------------------------
    def _end_chunk(self, measure: bool) -> None:
        """A chunk's end: with a bath every particle to the clock and the frame to the
        centre of mass; then one pass (:func:`_end_of_chunk`) takes the snapshot
        (``measure``), rescales a cooling gas to the reference temperature and sets
        the bounds.

        In free cooling the kernel keeps the kinetic energy exactly, so the snapshot's
        temperature is known before the pass, and the collisions conserve the centre of
        mass, so the frame is the one the pass before measured.
        """
        st, k = self.st, self.snapshots_done
        if not st.cooling:
            _synchronise(self.state, st.d, st.bounds, st.friction, st.stat_var, st.noise,
                         st.has_friction, self.clock[0], self.rng[0], st.particle_mass,
                         self.frame)
        factor = inverse_temperature = temperature = 1.0
        if st.cooling:
            temperature = 2 * self.cooling[0] / (st.n * st.d)
            factor = math.sqrt(self.settings.initial_temperature / temperature)
            inverse_temperature = 1.0 / temperature
            self.log_scale += math.log(factor)
            self.scaled_physical_time /= factor
        # about the centre of mass where it moves freely (white noise random-walks it; free
        # cooling conserves it), about rest where the friction holds it (as the Maxwell driver)
        u = np.zeros(st.d) if st.has_friction else self.frame
        c_inv = self.c_scale
        batch = self.histogram_batch(k)
        centre = np.empty(st.d)
        if measure:
            if k == 0:  # the first measured snapshot sets the histograms' scale
                self.c_scale[:] = _histogram_scale(self.v, u, temperature, st.bounds)
            c_inv = 1.0 / (math.sqrt(temperature) * self.c_scale)
        energy = _end_of_chunk(self.state, st.bounds, st.particle_mass, self.frame, u, factor,
                               inverse_temperature, measure, self.sums[k if measure else 0],
                               c_inv, float(self.settings.histogram_c_max),
                               self.hist_c[batch], self.hist_speed[batch], self.w, centre)
        if st.cooling:
            self.cooling[0] = energy
            # the frame follows the centre of mass: kept only to rounding by the collisions,
            # and each rescaling about a frame off it would multiply the offset
            self.frame[:] = centre

    def histogram_batch(self, snapshot: int) -> int:
        """The batch whose histograms count ``snapshot``: its batch in
        ``np.array_split(np.arange(n_snapshots), batches)``, the batches of a complete
        run's moments."""
        size, larger = divmod(self.n_snapshots, self.settings.batches)
        if snapshot < larger * (size + 1):
            return snapshot // (size + 1)
        return larger + (snapshot - larger * (size + 1)) // size

    def _events(self, t_end, max_collisions) -> int:
        st = self.st
        t0 = self.clock[0]
        done = run_events(self.state, self.w, st.bounds, st.partner_w, st.loss_coefficient,
                          st.rate_const, st.friction, st.stat_var, st.noise,
                          st.has_friction, self.frame, self.bound_speed, self.rng, self.clock,
                          self.counters, self.cooling, float(t_end), int(max_collisions),
                          float(self.settings.bound_factor), BATH_MARGIN, True)
        # v_sim = e^log_scale v_physical: the simulated gas runs e^log_scale times faster
        self.scaled_physical_time += self.clock[0] - t0
        return done

    def _equilibrate_chunk(self) -> None:
        if not self.st.cooling and self.done_eq <= 0.75 * self.target_eq:
            # a driven gas relaxes from its initial temperature: its rate over the last
            # quarter of the equilibration, not over the transient (free cooling runs at the
            # reference temperature throughout: its whole equilibration)
            self.t_eq0, self.done_eq0 = float(self.clock[0]), self.done_eq
        self.done_eq += self._events(np.inf, min(self.per_chunk, self.target_eq - self.done_eq))
        self._end_chunk(measure=False)
        if self.done_eq >= self.target_eq:
            n = self.st.n
            # in free cooling: at the reference temperature, rescaled
            self.nu = 2 * (self.done_eq - self.done_eq0) / (n * (self.clock[0] - self.t_eq0))
            self.dt_chunk = self.settings.sample_every / self.nu
            self.counters[:] = 0
            self.phase = "measure"

    def _measure_chunk(self) -> None:
        st, k = self.st, self.snapshots_done
        counters, cooling = self.counters, self.cooling
        before = counters[1]
        c1, c2, c3 = cooling[1], cooling[2], cooling[3]
        self._events(self.clock[0] + self.dt_chunk, np.iinfo(np.int64).max)
        self.rates[k, 0] = (counters[1] - before,
                            (cooling[2] - c2) if st.cooling else self.dt_chunk,
                            cooling[1] - c1, cooling[3] - c3)
        self._end_chunk(measure=True)
        self.snapshots_done = k + 1
        if self.snapshots_done == self.n_snapshots:
            self.phase = "done"

    def chunks(self):
        """Advance chunk by chunk (one equilibration chunk or one snapshot), yielding after each."""
        while self.phase != "done":
            start = time.perf_counter()
            if self.phase == "equilibrate":
                self._equilibrate_chunk()
            else:
                self._measure_chunk()
            self.wall_time += time.perf_counter() - start
            yield self

    @property
    def done(self) -> bool:
        return self.phase == "done"

    @property
    def total(self) -> float:
        """The run's length in collisions per particle (for a progress bar)."""
        return 2 * self.target_eq / self.st.n + self.n_snapshots * self.settings.sample_every

    @property
    def progress(self) -> float:
        """Collisions per particle done (equilibration counted in collisions, then snapshots)."""
        return (2 * self.done_eq / self.st.n
                + self.snapshots_done * self.settings.sample_every)

    @property
    def equilibration_length(self) -> float:
        """Collisions per particle before measuring."""
        return 2 * self.target_eq / self.st.n

    @property
    def log_physical_time(self) -> float:
        """:math:`\\ln t` of the physical time since the start (-inf at the start)."""
        if self.scaled_physical_time <= 0.0:
            return -math.inf
        return math.log(self.scaled_physical_time) + self.log_scale

    @property
    def physical_time(self) -> float:
        """The physical time since the start (inf past the float64 range, where only
        :attr:`log_physical_time` holds it)."""
        if self.log_scale == 0.0:  # driven: no rescaling, the simulated time itself
            return self.scaled_physical_time
        log_time = self.log_physical_time
        return math.exp(log_time) if log_time < _LOG_FLOAT_MAX else math.inf

    # ---- checkpoints ---------------------------------------------------------
    def save(self, path) -> Path:
        """Write a checkpoint of the whole run (atomically, checksummed)."""
        from . import checkpoint

        meta = {"kind": "hard_spheres", "model": self.model.describe(),
                "settings": self.settings.to_mapping(),
                **{name: _plain(getattr(self, name)) for name in self.SCALARS}}
        return checkpoint.write(path, meta, {name: np.ascontiguousarray(getattr(self, name))
                                             for name in self.ARRAYS})

    @classmethod
    def from_checkpoint(cls, path, model: Model | None = None,
                        settings: HardSphereSettings | None = None) -> "HardSphereRun":
        """Resume a run; ``model`` and ``settings``, when given, must match it
        (``settings.checkpoint_every`` may differ)."""
        from . import checkpoint

        meta, arrays = checkpoint.read(path)
        if meta.get("kind") != "hard_spheres":
            raise CheckpointError(f"{path}: a checkpoint of a Maxwell-kernel run, not of a "
                                  "hard-sphere run")
        try:
            saved_model = model_from_description(meta["model"])
            saved_settings = HardSphereSettings(**meta["settings"])
        except (KeyError, TypeError, ValueError) as error:
            raise CheckpointError(f"{path}: checkpoint metadata unreadable ({error})") from None
        if model is not None and model.describe() != saved_model.describe():
            raise CheckpointError(f"{path}: the checkpoint was written for a different model "
                                  f"({json.dumps(saved_model.describe())})")
        if settings is not None:
            if settings.identity() != saved_settings.identity():
                diff = [k for k, v in settings.identity().items()
                        if saved_settings.identity().get(k) != v]
                raise CheckpointError(
                    f"{path}: the checkpoint was written with different settings ("
                    + ", ".join(f"{k} = {saved_settings.identity()[k]!r}" for k in diff) + ")")
            saved_settings = dataclasses.replace(saved_settings,
                                                 checkpoint_every=settings.checkpoint_every)
        # earlier versions drew from one random stream (no bounds "w" stored) or kept the
        # histograms without batches
        if ("w" not in arrays or arrays.get("hist_c", np.empty((0, 0, 0))).ndim == 2
                or "done_eq0" not in meta):
            raise CheckpointError(f"{path}: a hard-sphere checkpoint of an earlier granmix (one "
                                  "random stream, histograms not kept per batch, or the "
                                  "snapshots' spacing from the whole equilibration); this "
                                  "version cannot continue it (start the run again)")
        run = cls(model if model is not None else saved_model, saved_settings, fresh=False)
        n, d = run.st.n, run.st.d
        shapes = {"v": (n, d), "tlast": (n,), "w": (n,), "rng": (2, 4)}
        try:
            for name in cls.ARRAYS:
                expected = shapes.get(name, getattr(getattr(run, name, None), "shape", None))
                value = arrays[name]
                if expected is not None and value.shape != expected:
                    raise CheckpointError(f"{path}: the array {name} has shape {value.shape}, "
                                          f"expected {expected}")
                if name not in ("v", "tlast"):
                    setattr(run, name, np.array(value))
            run.state = packed_state(arrays["v"], arrays["tlast"])
            for name in cls.SCALARS:
                setattr(run, name, meta[name])
        except KeyError as error:
            raise CheckpointError(f"{path}: checkpoint lacks {error}") from None
        return run

    # ---- the estimates -------------------------------------------------------
    def _check_stationary(self, batch_mu2, batch_rates, temperatures, errors,
                          snapshot_mu2) -> None:
        """Warn where the measurement was not of a stationary state, or its batches were
        too short for independent batch means.

        ``snapshot_mu2`` (snapshots, S) each snapshot's mean :math:`|\\mathbf v|^2` per
        species: its lag-1 correlation :math:`\\phi` gives the fluctuations' e-folding time,
        :math:`-1/\\ln\\phi` snapshots, and a batch shorter than two of them (the Maxwell
        kernel's relaxation time) warns (:func:`check_batches`; otherwise the lag-1
        correlation of ``batch_mu2``, (B, S) the batches' means, above 3 / sqrt(B) warns;
        the fast sampling noise of a snapshot lowers :math:`\\phi`, so the time is not
        overestimated). ``batch_rates`` (B, 2)
        each batch's collisions and time (free cooling: its integral of sqrt T): a
        collision rate whose mean over the second half of the batches differs from the
        first half's by more than 4 standard errors (from the batches' scatter) warns
        that the gas was still relaxing. With friction, the total momentum comes to
        equipartition with the bath, :math:`(\\sum_a N_a m_a)\\langle V^2\\rangle = d\\,T_b`,
        slowly (at the rate :math:`N\\Gamma/\\sum_a N_a m_a`), adding about
        :math:`m_a T_b / \\sum_b N_b m_b` to a species' measured :math:`T_a`
        (``temperatures``, with their ``errors``): a finite-N effect larger than two
        standard errors warns.
        """
        st = self.st
        if st.has_friction:
            t_bath = float(self.model.as_float().bath_temperature)
            excess = st.masses * t_bath / float(st.counts @ st.masses)
            a = int(np.argmax(excess / np.asarray(errors)))
            if excess[a] > 2 * errors[a]:
                warnings.warn(
                    f"the centre of mass carries about {100 * excess[a] / temperatures[a]:.2g} % "
                    f"of species {a + 1}'s T_a ({excess[a] / errors[a]:.2g} standard errors): "
                    "the total momentum comes to equipartition with the bath "
                    "(at T_b), slowly, a finite-N effect that the N -> infinity theory has not "
                    "and that batch means may not resolve; use more particles (it falls as "
                    "1/N)", stacklevel=3)
        n_batches = batch_mu2.shape[0]
        if n_batches >= 4:
            rate = batch_rates[:, 0] / batch_rates[:, 1]
            first, second = rate[:n_batches // 2], rate[n_batches // 2:]
            error = math.sqrt(first.var(ddof=1) / first.size + second.var(ddof=1) / second.size)
            change = second.mean() - first.mean()
            if error > 0 and abs(change) > 4 * error:
                warnings.warn(
                    f"the collision rate changed by {100 * change / first.mean():+.2g} % "
                    f"({change / error:+.1f} standard errors) from the first to the second "
                    "half of the measurement: the gas was still relaxing, so the estimates "
                    "are not of its stationary state; make t_equilibrate longer",
                    stacklevel=3)
        e_folding = 0.0
        for series in snapshot_mu2.T:
            phi = lag_one_correlation(series)
            if np.isfinite(phi) and phi > 0:
                e_folding = max(e_folding, math.inf if phi >= 1 else -1 / math.log(phi))
        every = self.settings.sample_every
        check_batches(batch_mu2[None], snapshot_mu2.shape[0] / n_batches * every,
                      2 * e_folding * every, stacklevel=3)

    def result(self) -> HardSphereResult | None:
        """The estimates over the snapshots so far (None before two snapshots)."""
        snapshots = self.snapshots_done
        if snapshots < 2:
            return None
        st, settings, model = self.st, self.settings, self.model
        n, d = st.n, st.d
        n_batches = min(settings.batches, snapshots)
        batch = np.array_split(np.arange(snapshots), n_batches)
        sums, rates = self.sums[:snapshots], self.rates[:snapshots]
        batch_sums = np.array([sums[idx].sum(axis=0) for idx in batch])
        batch_counts = np.array([np.full(len(st.masses), float(len(idx))) for idx in batch]) \
            * st.counts[None, :]
        masses = st.masses

        def temperatures(s, c):
            t = masses * (s[..., 0] / c) / d
            if st.cooling:  # T_a / T
                t = t / (t @ (st.counts / n))[..., None]
            return t

        def a2(s, c):
            return d / (d + 2) * (s[..., 1] / c) / (s[..., 0] / c) ** 2 - 1

        t_est, t_err = jackknife(temperatures, batch_sums, batch_counts)
        a2_est, a2_err = jackknife(a2, batch_sums, batch_counts)
        ratio = None
        if len(masses) == 2:
            ratio = jackknife(lambda s, c: temperatures(s, c)[..., 0]
                              / temperatures(s, c)[..., 1], batch_sums, batch_counts)
        moments = stationary_estimates(batch_sums, batch_counts, np.ones(len(masses)), masses,
                                       self.K, dimension=d)
        rate_sums = np.array([rates[idx].sum(axis=0) for idx in batch])
        self._check_stationary(batch_sums[..., 0] / batch_counts, rate_sums[:, 0, :2],
                               t_est, t_err, sums[..., 0] / st.counts)
        ones = np.ones((n_batches, 1))
        nu_est = jackknife(lambda s, c: 2 * s[..., 0, 0] / (n * s[..., 0, 1]), rate_sums, ones)
        zeta_est = per_collision = None
        if st.cooling:
            density = (model.as_float().collisions.density
                       * model.as_float().collisions.contact_value)
            # zeta / sqrt(T) is constant in a cooling gas: sum_k loss_k / (E_k sqrt T_k) over time
            zeta_est = jackknife(lambda s, c: s[..., 0, 2] / s[..., 0, 3] / density,
                                 rate_sums, ones)
            nu_est = (nu_est[0] / density, nu_est[1] / density)
            per_collision = jackknife(
                lambda s, c: (s[..., 0, 2] / s[..., 0, 3])
                / (2 * s[..., 0, 0] / (n * s[..., 0, 1])),
                rate_sums, ones)
        u_frame = ("laboratory (the friction holds the centre of mass at rest)" if st.has_friction
                   else "centre of mass")
        return HardSphereResult(
            model=model, settings=settings,
            temperatures=(t_est, t_err),
            temperature_ratio=(float(ratio[0]), float(ratio[1])) if ratio else None,
            sonine_a2=(a2_est, a2_err),
            collision_frequency=(float(nu_est[0]), float(nu_est[1])),
            cooling_rate=(float(zeta_est[0]), float(zeta_est[1])) if zeta_est else None,
            candidates=int(self.counters[0]), collisions=int(self.counters[1]),
            violations=int(self.counters[2]), physical_time=self.physical_time,
            log_physical_time=self.log_physical_time, log_scale=self.log_scale,
            extra={"bound_speed": self.bound_speed.copy(), "counts": st.counts.copy(),
                   "bound_scheme": BOUND_SCHEME,
                   "equilibrate_collisions": self.equilibration_length,
                   # collisions per particle while measuring, as counted (a driven run's
                   # snapshots are sample_every / nu apart in time, nu from equilibrating)
                   "run_collisions": 2 * float(rates[:, 0, 0].sum()) / n,
                   "measured_time": snapshots * self.dt_chunk,
                   "nu_equilibration": self.nu},
            moments=moments["moment"], sonine=moments["sonine"],
            cooling_per_collision=((float(per_collision[0]), float(per_collision[1]))
                                   if per_collision else None),
            snapshots=snapshots, n_batches=n_batches, complete=self.done,
            wall_time=self.wall_time, frame=u_frame,
            histograms={"c": self.hist_c.sum(axis=0), "speed": self.hist_speed.sum(axis=0),
                        "c_batches": self.hist_c.copy(), "speed_batches": self.hist_speed.copy(),
                        "batch_snapshots": np.bincount(
                            [self.histogram_batch(j) for j in range(snapshots)],
                            minlength=settings.batches),
                        "c_scale": self.c_scale.copy()},
        )

    def drive(self, *, progress: bool = False, checkpoint=None, received: list | None = None):
        """The run loop: chunks, progress bar, checkpoints; returns the result.

        When ``received`` (filled by a signal handler, e.g.
        :class:`granmix.simulation.driver.catching_signals`) is non-empty at a
        chunk boundary, the run is checkpointed (when ``checkpoint`` is given) and
        :class:`HardSphereInterrupted` raised with the estimates so far.
        """
        received = received if received is not None else []
        bar = None
        try:
            if progress:
                from ..io import progress as progress_bar

                bar = progress_bar(
                    self.total, desc="granmix simulate (hard spheres)", initial=self.progress,
                    unit="collision", leave=False,
                    stages=[(self.equilibration_length, "equilibrating"),
                            (self.total, "measuring")],
                    bar_format="{l_bar}{bar}| {n:.5g}/{total:.5g} collisions per particle "
                               "[{elapsed}<{remaining}]")
            last_checkpoint = time.monotonic()
            for _ in self.chunks():
                if bar is not None:
                    bar.update(self.progress - bar.n)
                if self.done:
                    break
                if received:
                    if checkpoint is not None:
                        self.save(checkpoint)
                    raise HardSphereInterrupted(
                        self.result(), Path(checkpoint) if checkpoint is not None else None,
                        received[0])
                if (checkpoint is not None and time.monotonic() - last_checkpoint
                        >= self.settings.checkpoint_every):
                    try:
                        self.save(checkpoint)
                    except OutputError as error:
                        # a full disk must not end a run that can still finish in memory
                        warnings.warn(f"checkpoint not written, the run goes on: {error}",
                                      stacklevel=2)
                    last_checkpoint = time.monotonic()
        finally:
            if bar is not None:
                bar.close()
        return self.result()


class HardSphereInterrupted(Exception):
    """A hard-sphere run stopped by SIGINT/SIGTERM (after saving its checkpoint, if any).

    Attributes
    ----------
    partial : HardSphereResult or None
        The estimates so far (None before two snapshots).
    checkpoint : pathlib.Path or None
    signal_number : int
    """

    def __init__(self, partial, checkpoint, signal_number):
        super().__init__(f"simulation interrupted by {signal.Signals(signal_number).name}")
        self.partial = partial
        self.checkpoint = checkpoint
        self.signal_number = signal_number


def _plain(value):
    """A JSON-ready scalar (numpy floats and ints as Python ones; exact on the round trip)."""
    if isinstance(value, np.generic):
        return value.item()
    return value


def simulate_hard_spheres(model: Model, settings: HardSphereSettings) -> HardSphereResult:
    """Run the exact (thinning) DSMC of a homogeneous hard-sphere mixture.

    The whole run of :class:`HardSphereRun` (its docstring gives the order of
    operations; the module docstring one event). For progress, checkpoints and
    resuming use :class:`HardSphereRun` and its :meth:`~HardSphereRun.drive`.
    """
    return HardSphereRun(model, settings).drive()


def packed_state(v, tlast) -> np.ndarray:
    """The kernel's (N, 4) state, velocities in columns 0 .. d - 1, the times in column 3,
    each 32-byte row inside one cache line (the buffer is aligned to 64 bytes)."""
    n, d = v.shape
    buffer = np.zeros(4 * n + 8)
    offset = (-buffer.ctypes.data % 64) // 8
    state = buffer[offset:offset + 4 * n].reshape(n, 4)
    state[:, :d] = v
    state[:, 3] = tlast
    return state


@njit(cache=True, nogil=True)
def _synchronise(state, d, bounds, friction, stat_var, noise, has_friction, t, rng,
                 particle_mass, centre):
    """Bring every particle to t with its exact bath transition; ``centre`` = the
    centre-of-mass velocity after, :math:`\\sum_i m_i \\mathbf v_i / \\sum_i m_i`."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    total = 0.0
    for c in range(d):
        centre[c] = 0.0
    for a in range(bounds.shape[0] - 1):
        for i in range(bounds[a], bounds[a + 1]):
            em, width = _bath_step(t - state[i, 3], friction[a], stat_var[a], noise[a],
                                   has_friction)
            if width > 0.0:
                k = 0
                while k < d:
                    z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
                    state[i, k] += em * state[i, k] + width * z1
                    if k + 1 < d:
                        state[i, k + 1] += em * state[i, k + 1] + width * z2
                    k += 2
            state[i, 3] = t
            total += particle_mass[i]
            for c in range(d):
                centre[c] += particle_mass[i] * state[i, c]
    for c in range(d):
        centre[c] /= total
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3


@njit(cache=True, nogil=True)
def _energy(state, particle_mass, frame):
    """:math:`\\frac12 \\sum_i m_i |\\mathbf v_i - \\mathbf u|^2`."""
    f0, f1, f2 = _three(frame)
    energy = 0.0
    for i in range(state.shape[0]):
        energy += particle_mass[i] * _speed_squared(state, i, f0, f1, f2)
    return 0.5 * energy


@njit(cache=True, nogil=True)
def _end_of_chunk(state, bounds, particle_mass, frame, u, factor, inverse_temperature,
                  measure, sums, c_inv, c_max, hist_c, hist_speed, w, centre):
    """One pass over the particles at a chunk's end (all at the same time).

    When ``measure``: ``sums[a, k - 1]`` = :math:`\\sum_{i \\in a} (x_i/T)^k`,
    :math:`x_i = |\\mathbf v_i - \\mathbf u|^2`, ``1/T = inverse_temperature``, and the
    histograms of every component of :math:`\\mathbf c = (\\mathbf v - \\mathbf u)\\,c^{-1}_a`
    on [-c_max, c_max] and of :math:`|\\mathbf c|` on [0, c_max] are counted. Then the
    velocities are scaled about the frame by ``factor`` (1: left), and ``w[i]`` set to
    :math:`|\\mathbf v_i - \\mathbf{frame}|` rounded up (:func:`_bound32`), and ``centre`` to
    the centre-of-mass velocity after. Returns the kinetic energy about the frame after,
    :math:`\\frac12\\sum_i m_i|\\mathbf v_i - \\mathbf{frame}|^2`. ``state`` as
    :func:`packed_state` makes it (its velocity columns d .. 2 zero).
    """
    d = frame.shape[0]
    order = sums.shape[1]
    bins = hist_c.shape[1]
    per_c = bins / (2.0 * c_max)  # bins per unit of c
    per_c2 = (bins / c_max) ** 2  # (bins per unit of |c|)^2
    half = 0.5 * bins  # the bin of c = 0, counted from -c_max
    # three components whatever d (:func:`_three`; loops over d cost half the pass)
    f0, f1, f2 = _three(frame)
    u0, u1, u2 = _three(u)
    energy = 0.0
    mass = 0.0
    m0, m1, m2 = 0.0, 0.0, 0.0
    higher = np.zeros(order)  # the power sums of x^5 and up
    for a in range(bounds.shape[0] - 1):
        scale = c_inv[a] * per_c
        speed_scale = c_inv[a] * c_inv[a] * per_c2
        row_c = hist_c[a]
        row_speed = hist_speed[a]
        higher[:] = 0.0
        p1, p2, p3, p4 = 0.0, 0.0, 0.0, 0.0
        for i in range(bounds[a], bounds[a + 1]):
            v0, v1, v2 = state[i, 0], state[i, 1], state[i, 2]
            if measure:
                y0, y1, y2 = v0 - u0, v1 - u1, v2 - u2
                x = y0 * y0 + y1 * y1 + y2 * y2
                bin_c = y0 * scale + half
                if bin_c >= 0.0 and bin_c < bins:  # non-negative: int() is the floor
                    row_c[int(bin_c)] += 1
                if d > 1:
                    bin_c = y1 * scale + half
                    if bin_c >= 0.0 and bin_c < bins:
                        row_c[int(bin_c)] += 1
                if d > 2:
                    bin_c = y2 * scale + half
                    if bin_c >= 0.0 and bin_c < bins:
                        row_c[int(bin_c)] += 1
                bin_speed = math.sqrt(x * speed_scale)
                if bin_speed < bins:
                    row_speed[int(bin_speed)] += 1
                # x, x^2, x^3, x^4 summed in registers (order >= 2)
                p1 += x
                power = x * x
                p2 += power
                if order > 2:
                    power *= x
                    p3 += power
                    if order > 3:
                        power *= x
                        p4 += power
                        for k in range(4, order):
                            power *= x
                            higher[k] += power
            if factor != 1.0:
                v0 = f0 + (v0 - f0) * factor
                v1 = f1 + (v1 - f1) * factor
                v2 = f2 + (v2 - f2) * factor
                state[i, 0], state[i, 1], state[i, 2] = v0, v1, v2
            x2 = _speed_squared(state, i, f0, f1, f2)
            particle = particle_mass[i]
            energy += particle * x2
            w[i] = _bound32(math.sqrt(x2))
            mass += particle
            m0 += particle * v0
            m1 += particle * v1
            m2 += particle * v2
        if measure:
            higher[0], higher[1] = p1, p2
            if order > 2:
                higher[2] = p3
            if order > 3:
                higher[3] = p4
            for k in range(order):
                sums[a, k] = higher[k]
    centre[0] = m0 / mass
    if d > 1:
        centre[1] = m1 / mass
    if d > 2:
        centre[2] = m2 / mass
    if measure and inverse_temperature != 1.0:  # sum (x / T)^k = (sum x^k) / T^k
        for a in range(bounds.shape[0] - 1):
            power = inverse_temperature
            for k in range(order):
                sums[a, k] *= power
                power *= inverse_temperature
    return 0.5 * energy


def _histogram_scale(v, u, norm, bounds) -> np.ndarray:
    """The histograms' speed scale per species,
    :math:`c_a = \\sqrt{2\\langle|\\mathbf w|^2\\rangle_a/(d\\,norm)}` (:math:`\\sqrt{2T_a/m_a}`),
    :math:`\\mathbf w = \\mathbf v - \\mathbf u`, of the first measured snapshot; ``norm`` the
    temperature the velocities are scaled by (free cooling: the snapshot's global
    temperature; driven: 1)."""
    d = v.shape[1]
    w2 = np.sum((v - u) ** 2, axis=1) / norm
    return np.array([math.sqrt(2 * float(w2[lo:hi].mean()) / d)
                     for lo, hi in zip(bounds[:-1], bounds[1:])])
