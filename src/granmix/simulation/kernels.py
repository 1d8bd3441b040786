"""Compiled kernels of the Monte Carlo simulation (numba, ``nogil``).

The kernels take arrays, numbers and a generator state array, never objects;
:mod:`granmix.simulation.driver` validates the settings and calls them.

Particle state
    ``state[i] = (v_i, t_i)``: the velocity of particle ``i`` and the time it
    was last brought up to date (16 bytes per particle, one cache line
    fetch per particle touched). Particles are sorted by species: species
    ``a`` holds the indices ``bounds[a] <= i < bounds[a + 1]``.

Bath (paper Eq. ``driv``): the exact Ornstein-Uhlenbeck transition of
:mod:`.ou` (:func:`.ou.ou_step`, and :func:`.ou.ou_pair` for two particles at
once), inlined. The LLVM helpers are in :mod:`.intrinsics` (read its note on
numba's cache), the test-only wrappers of single steps in :mod:`.probes`.

Collision (paper Eq. ``collision``), with the partner weights
``w[a, b] = 1 - model.own_weight[a][b]``:

.. math:: v_i' = v_i - w_{ab} (v_i - v_j), \\qquad v_j' = v_j + w_{ba} (v_i - v_j).

Cost (measured by benchmarks/bench_simulation.py and bench_exact_floor.py)
    About 20 ns (50 cycles) per pair collision without measuring at N = 1e5:
    the event itself -- the two rows' loads and stores, the two exact OU
    updates as one 2-wide vector computation (:func:`.ou.ou_pair`, inlined
    expm1 and sqrt) and the collision -- takes about 11.5 ns with every
    random number read from arrays, and the generator (two ziggurat normals,
    an exponential waiting time, one 64-bit draw for the pair) the rest.
    Measuring adds about 7 ns (two samples). libm's ``expm1`` was a call per
    particle that spilled every register; the ziggurats' rare paths are
    calls, so that the event loop stays small; the loop is compiled once per
    value of ``measure`` and ``has_friction`` (:func:`run_exact`).

Measurement
    Each measured velocity ``x`` (about the tracked centre-of-mass velocity
    when ``mean_frame``) is rescaled to ``c = x * c_inv[a]`` and adds
    ``c^2, c^4, ..., c^{2K}`` to ``sums[w, a, :]`` (window ``w``), 1 to
    ``counts[w, a]``, and one count to the histograms of ``x`` and of ``c``.
    Sums restart in every window, and windows are combined later with
    :func:`math.fsum`, so very long runs do not drift.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .intrinsics import power_sums_x4, prefetch_row, store_row
from .ou import ou_constants, ou_pair, ou_step
from .rng import exponential, next_u64, normal_pair, uniform

__all__ = [
    "RING",
    "collide_pair",
    "initialise_velocities",
    "run_exact",
    "run_paper",
    "synchronise",
    "fill_ring",
    "flush_buffers",
    "record_snapshot",
    "BUFFER",
    "add_even_powers",
    "add_to_sums",
    "count_bins",
    "draw_pair",
    "next_pair",
    "pairs_this_step",
    "pair_thresholds",
    "record_window",
    "species_of",
]

#: collisions drawn ahead of time, so that the rows they touch can be
#: prefetched (random access to a large array is latency bound)
RING = 16

#: samples buffered per species before they are recorded in one tight loop
BUFFER = 256


# --------------------------------------------------------------------------
# the physics of one particle and one pair
# --------------------------------------------------------------------------
@njit(inline="always")
def collide_pair(v_i, v_j, w_ab, w_ba):
    """Post-collision velocities, paper Eq. ``collision``.

    ``w_ab = 1 - own_weight[a][b] = (1 + r_ab) m_b / (m_a + m_b)``; momentum
    :math:`m_a v_i + m_b v_j` is conserved because :math:`m_a w_{ab} = m_b w_{ba}`.
    """
    g = v_i - v_j
    return v_i - w_ab * g, v_j + w_ba * g


@njit(inline="always")
def species_of(i, bounds):
    """Species of particle i (particles are sorted by species); no data-dependent branch."""
    n_species = bounds.shape[0] - 1
    if n_species == 2:
        return 1 if i >= bounds[1] else 0
    a = 0
    for k in range(1, n_species):
        a += i >= bounds[k]
    return a


@njit(inline="always")
def add_even_powers(powers, c2):
    """``powers[o] + c^(2 o + 2)`` for ``o < 8`` (the default moments_order 16, unrolled),
    given ``c2 = c^2``; the products in one fixed order, shared by every kernel."""
    c4 = c2 * c2
    c6 = c4 * c2
    c8 = c4 * c4
    return (powers[0] + c2, powers[1] + c4, powers[2] + c6, powers[3] + c8,
            powers[4] + c8 * c2, powers[5] + c8 * c4, powers[6] + c8 * c6,
            powers[7] + c8 * c8)


@njit(inline="always")
def add_to_sums(total, powers):
    """``total[o] += powers[o]`` for the eight sums of :func:`add_even_powers`."""
    for order in range(8):
        total[order] += powers[order]


@njit(inline="always")
def count_bins(bins, n, row_v, row_c):
    """Count the bins ``bins[0, :n]`` in ``row_v`` and ``bins[1, :n]`` in ``row_c``
    (-1: outside the histogram)."""
    for k in range(n):
        bin_v = bins[0, k]
        if bin_v >= 0:
            row_v[bin_v] += 1
        bin_c = bins[1, k]
        if bin_c >= 0:
            row_c[bin_c] += 1


@njit(inline="always")
def _record_block(block, n, a, w, sums, counts, hist_v, hist_c, v_lo, v_iw, c_lo, c_iw,
                  c_inv, bins):
    """Record the velocities ``block[:n]`` (species a, contiguous) into window w.

    ``bins`` is int64 scratch of shape (2, >= n). Power sums of the default
    moments_order 16 go through :func:`power_sums_x4`; the histogram bins are
    found in one loop (vectorised by LLVM) and counted in a second.
    """
    scale = c_inv[a]
    n_orders = sums.shape[2]
    total = sums[w, a]
    if n_orders == 8:
        quads = n // 4
        power_sums_x4(block, quads, scale, total)
        powers = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        for k in range(4 * quads, n):
            c = block[k] * scale
            powers = add_even_powers(powers, c * c)
        add_to_sums(total, powers)
    else:
        partial = np.zeros(n_orders)
        for k in range(n):
            c = block[k] * scale
            c2 = c * c
            power = c2
            for order in range(n_orders):
                partial[order] += power
                power *= c2
        for order in range(n_orders):
            total[order] += partial[order]
    counts[w, a] += n
    bins_v = float(hist_v.shape[1])
    bins_c = float(hist_c.shape[1])
    for k in range(n):
        x = block[k]
        position_v = (x - v_lo) * v_iw
        position_c = (x * scale - c_lo) * c_iw
        bins[0, k] = int(position_v) if position_v >= 0.0 and position_v < bins_v else -1
        bins[1, k] = int(position_c) if position_c >= 0.0 and position_c < bins_c else -1
    count_bins(bins, n, hist_v[a], hist_c[a])


@njit(inline="always")
def _accumulate(values, n, reference, a, w, sums, counts, hist_v, hist_c,
                v_lo, v_iw, c_lo, c_iw, c_inv, scratch, bins):
    """Record ``values[:n] - reference`` (species a, any layout) into window w,
    in blocks of ``len(scratch)`` copied to the contiguous ``scratch``."""
    size = scratch.shape[0]
    for start in range(0, n, size):
        m = min(size, n - start)
        for k in range(m):
            scratch[k] = values[start + k] - reference
        _record_block(scratch, m, a, w, sums, counts, hist_v, hist_c, v_lo, v_iw, c_lo,
                      c_iw, c_inv, bins)


@njit(inline="always")
def record_window(state, bounds, masses, total_mass, mean_frame, w, sums, counts, hist_v,
                   hist_c, v_lo, v_iw, c_lo, c_iw, c_inv, scratch, bins):
    """Record every particle's velocity into window w (the paper scheme, once a window),
    about the centre-of-mass velocity :math:`\\sum_a m_a \\sum_{i \\in a} v_i / M`
    when ``mean_frame``."""
    n_species = bounds.shape[0] - 1
    reference = 0.0
    if mean_frame:
        momentum = 0.0
        for a in range(n_species):
            block = 0.0
            for i in range(bounds[a], bounds[a + 1]):
                block += state[i, 0]
            momentum += masses[a] * block
        reference = momentum / total_mass
    for a in range(n_species):
        lo, hi = bounds[a], bounds[a + 1]
        if hi > lo:
            _accumulate(state[lo:hi, 0], hi - lo, reference, a, w, sums, counts,
                        hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv, scratch, bins)


@njit(cache=True, nogil=True)
def flush_buffers(buffer, fill, sums, counts, hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv):
    """Record the samples still buffered by :func:`run_exact` (end of a run)."""
    n_species = buffer.shape[0]
    w = fill[n_species]
    bins = np.empty((2, buffer.shape[1]), dtype=np.int64)
    for a in range(n_species):
        if fill[a] > 0:
            _record_block(buffer[a], fill[a], a, w, sums, counts, hist_v, hist_c,
                          v_lo, v_iw, c_lo, c_iw, c_inv, bins)
            fill[a] = 0


_LOW32 = np.uint64(0xFFFFFFFF)
_SHIFT32 = np.uint64(32)
_TWO_32 = 1 << 32


@njit(inline="always")
def pair_thresholds(n):
    """Rejection thresholds ``2^32 mod n`` and ``2^32 mod (n - 1)`` of :func:`draw_pair`."""
    if n >= _TWO_32:
        return np.uint64(0), np.uint64(0)
    return np.uint64(_TWO_32 % n), np.uint64(_TWO_32 % (n - 1))


@njit(inline="always")
def draw_pair(n, threshold_i, threshold_j, s0, s1, s2, s3):
    """A uniformly random ordered pair i != j of particle indices.

    Both indices from one 64-bit output, by Lemire's multiply-shift on its
    32-bit halves with rejection (exactly uniform; a redraw has probability
    below 2 n / 2^32). Thresholds from :func:`pair_thresholds`. Beyond
    2^32 particles, two 53-bit uniforms.
    """
    if n < _TWO_32:
        size_i = np.uint64(n)
        size_j = np.uint64(n - 1)
        while True:
            x, s0, s1, s2, s3 = next_u64(s0, s1, s2, s3)
            product_i = (x >> _SHIFT32) * size_i
            product_j = (x & _LOW32) * size_j
            if (product_i & _LOW32) >= threshold_i and (product_j & _LOW32) >= threshold_j:
                break
        i = np.int64(product_i >> _SHIFT32)
        j = np.int64(product_j >> _SHIFT32)
    else:
        u, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        i = np.int64(min(int((1.0 - u) * n), n - 1))  # 1 - u in [0, 1)
        u, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        j = np.int64(min(int((1.0 - u) * (n - 1)), n - 2))
    if j >= i:
        j += 1
    return i, j, s0, s1, s2, s3


@njit(inline="always")
def pairs_this_step(whole_pairs, fraction, s0, s1, s2, s3):
    """The paper scheme's collisions in one step: ``whole_pairs``, plus one with
    probability ``fraction`` (so that the mean is N dt / (2 tau_c) exactly)."""
    n_pairs = whole_pairs
    if fraction > 0.0:
        u, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        if u <= fraction:  # u in (0, 1]: P(u <= f) = f
            n_pairs += 1
    return n_pairs, s0, s1, s2, s3


@njit(inline="always")
def next_pair(ring, head, n_ring, state, n, threshold_i, threshold_j, s0, s1, s2, s3):
    """The pair at ``head`` of the ring of drawn pairs, replaced by a fresh one
    (:func:`draw_pair`) whose rows are prefetched now, :data:`RING` collisions
    before they are used; returns ``(i, j, next head, generator state)``."""
    i = ring[2 * head]
    j = ring[2 * head + 1]
    ni, nj, s0, s1, s2, s3 = draw_pair(n, threshold_i, threshold_j, s0, s1, s2, s3)
    ring[2 * head] = ni
    ring[2 * head + 1] = nj
    prefetch_row(state, ni)
    prefetch_row(state, nj)
    head += 1
    if head == n_ring:
        head = 0
    return i, j, head, s0, s1, s2, s3


# --------------------------------------------------------------------------
# set-up kernels
# --------------------------------------------------------------------------
@njit(cache=True, nogil=True)
def initialise_velocities(state, bounds, thermal_speed, time, rng):
    """Gaussian velocities of standard deviation ``thermal_speed[a]`` per species."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    n = state.shape[0]
    for a in range(bounds.shape[0] - 1):
        i = bounds[a]
        while i < bounds[a + 1]:
            z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
            state[i, 0] = thermal_speed[a] * z1
            state[i, 1] = time
            if i + 1 < bounds[a + 1]:
                state[i + 1, 0] = thermal_speed[a] * z2
                state[i + 1, 1] = time
            i += 2
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    return n


@njit(cache=True, nogil=True)
def fill_ring(ring, n, rng):
    """Draw the first ``RING`` pairs of the exact scheme (stored in ``ring``)."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    threshold_i, threshold_j = pair_thresholds(n)
    for h in range(ring.shape[0] // 2):
        i, j, s0, s1, s2, s3 = draw_pair(n, threshold_i, threshold_j, s0, s1, s2, s3)
        ring[2 * h] = i
        ring[2 * h + 1] = j
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3


@njit(inline="always")
def _bring_all_to(state, bounds, friction, stat_var, noise, has_friction, time, s0, s1, s2, s3):
    """Bring every particle still behind ``time`` to it (exact bath); one normal pair
    per two particles of a species, drawn whether or not they move (the stream's
    position depends on N only)."""
    for a in range(bounds.shape[0] - 1):
        i = bounds[a]
        while i < bounds[a + 1]:
            z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
            if state[i, 1] < time:
                v, kick = ou_step(state[i, 0], time - state[i, 1], friction[a],
                                  stat_var[a], noise[a], has_friction, z1)
                state[i, 0] = v
                state[i, 1] = time
            if i + 1 < bounds[a + 1] and state[i + 1, 1] < time:
                v, kick = ou_step(state[i + 1, 0], time - state[i + 1, 1], friction[a],
                                  stat_var[a], noise[a], has_friction, z2)
                state[i + 1, 0] = v
                state[i + 1, 1] = time
            i += 2
    return s0, s1, s2, s3


@njit(cache=True, nogil=True)
def synchronise(state, bounds, friction, stat_var, noise, has_friction, time, rng):
    """Bring every particle to ``time`` with its exact bath transition.

    Particles already at ``time`` (or, by rounding, a hair later) are left alone.
    """
    s0, s1, s2, s3 = _bring_all_to(state, bounds, friction, stat_var, noise, has_friction, time,
                                   rng[0], rng[1], rng[2], rng[3])
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3


@njit(cache=True, nogil=True)
def record_snapshot(state, bounds, reference, w, sums, counts, hist_v, hist_c,
                    v_lo, v_iw, c_lo, c_iw, c_inv):
    """Measure every particle (velocities ``state[:, 0] - reference``) into window w."""
    scratch = np.empty(BUFFER)
    bins = np.empty((2, BUFFER), dtype=np.int64)
    for a in range(bounds.shape[0] - 1):
        lo, hi = bounds[a], bounds[a + 1]
        if hi > lo:
            _accumulate(state[lo:hi, 0], hi - lo, reference, a, w, sums, counts, hist_v,
                        hist_c, v_lo, v_iw, c_lo, c_iw, c_inv, scratch, bins)


# --------------------------------------------------------------------------
# scheme `exact`
# --------------------------------------------------------------------------
def run_exact(state, bounds, partner_w, friction, stat_var, noise, has_friction,
              masses, total_mass, mean_gap, rng, ring, ints, clock, t_end,
              measure, mean_frame, window_t0, window_dt, buffer, fill, sums, counts,
              hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv):
    """Event-driven run up to (not including) the collision time ``t_end``.

    Calls the compiled loop specialised for ``measure`` and ``has_friction``
    (:func:`_exact_events`; the flags are constants in each of the four, so
    the loop carries no test of them: 11 % faster without measuring and 4 %
    with than one loop for all, when introduced). ``mean_frame`` must be
    ``not has_friction``, as the driver sets it.

    Pseudocode of one event, at time ``t = clock[0]``::

        (i, j) = ring[head]              # drawn RING events ago, prefetched
        ring[head] = new random pair i != j; prefetch its rows
        advance i and j from t_i, t_j to t (exact OU, own species)
        if measure: record the pre-collision v_i and v_j in window(t)
                    (through a per-species buffer, flushed when full or
                    when a new window begins)
        collide i, j (paper Eq. collision)
        clock[0] = t + Exp(mean_gap)     # mean_gap = 2 tau_c / N (ziggurat)

    Parameters
    ----------
    ints : int64[2]
        ``(ring head, collisions so far)``, updated.
    clock : float64[3]
        ``(time of the next collision, tracked momentum, its Neumaier
        compensation)``, updated. The tracked momentum is the sum of
        ``m_i v_i`` over the lazy state; it changes only through the noise.
    mean_frame : bool
        Measure about the tracked centre-of-mass velocity (used when
        :math:`\\Gamma = 0`, where the momentum random-walks).
    window_t0, window_dt : float
        Window ``w`` of ``sums``/``counts`` covers
        ``[window_t0 + w window_dt, window_t0 + (w + 1) window_dt)``.
    buffer, fill : float64 (S, B), int64 (S + 1)
        Samples not yet recorded, ``fill[a]`` of species a, all of window
        ``fill[S]``; kept between calls so that chunking changes no sum.

    Returns
    -------
    int
        Number of collisions done in this call.
    """
    if mean_frame != (not has_friction):
        raise ValueError("run_exact: mean_frame must be not has_friction")
    variant = _EXACT_VARIANTS[bool(measure), bool(has_friction)]
    return variant(state, bounds, partner_w, friction, stat_var, noise, masses, total_mass,
                   mean_gap, rng, ring, ints, clock, t_end, window_t0, window_dt, buffer,
                   fill, sums, counts, hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv)


@njit(inline="always")
def _exact_events(state, bounds, partner_w, friction, stat_var, noise, has_friction,
                  masses, total_mass, mean_gap, rng, ring, ints, clock, t_end,
                  measure, mean_frame, window_t0, window_dt, buffer, fill, sums, counts,
                  hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv):
    """The loop of :func:`run_exact`, inlined into each specialisation."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    n = state.shape[0]
    n_ring = ring.shape[0] // 2
    head = ints[0]
    t = clock[0]
    momentum = clock[1]
    compensation = clock[2]
    n_windows = sums.shape[0]
    n_species = buffer.shape[0]
    capacity = buffer.shape[1]
    w = fill[n_species]
    window_end = window_t0 + (w + 1) * window_dt
    bins = np.empty((2, capacity), dtype=np.int64)
    threshold_i, threshold_j = pair_thresholds(n)
    constants = ou_constants()
    done = 0
    while t < t_end:
        i, j, head, s0, s1, s2, s3 = next_pair(ring, head, n_ring, state, n,
                                               threshold_i, threshold_j, s0, s1, s2, s3)

        a = species_of(i, bounds)
        b = species_of(j, bounds)
        z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
        if has_friction:
            v_i, v_j, kick_i, kick_j = ou_pair(state, i, j, t, friction[a], friction[b],
                                                stat_var[a], stat_var[b], z1, z2,
                                                constants)
        else:
            v_i, kick_i = ou_step(state[i, 0], t - state[i, 1], friction[a], stat_var[a],
                                   noise[a], has_friction, z1)
            v_j, kick_j = ou_step(state[j, 0], t - state[j, 1], friction[b], stat_var[b],
                                   noise[b], has_friction, z2)
        if mean_frame:
            # Neumaier summation of the momentum the noise adds
            for dp in (masses[a] * kick_i, masses[b] * kick_j):
                total = momentum + dp
                if abs(momentum) >= abs(dp):
                    compensation += (momentum - total) + dp
                else:
                    compensation += (dp - total) + momentum
                momentum = total
        if measure:
            if t >= window_end and w < n_windows - 1:
                for species in range(n_species):  # the old window is complete
                    if fill[species] > 0:
                        _record_block(buffer[species], fill[species], species, w, sums,
                                      counts, hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv,
                                      bins)
                        fill[species] = 0
                while t >= window_end and w < n_windows - 1:
                    w += 1
                    window_end = window_t0 + (w + 1) * window_dt
                fill[n_species] = w
            reference = 0.0
            if mean_frame:
                reference = (momentum + compensation) / total_mass
            buffer[a, fill[a]] = v_i - reference
            fill[a] += 1
            if fill[a] == capacity:
                _record_block(buffer[a], capacity, a, w, sums, counts, hist_v, hist_c,
                              v_lo, v_iw, c_lo, c_iw, c_inv, bins)
                fill[a] = 0
            buffer[b, fill[b]] = v_j - reference
            fill[b] += 1
            if fill[b] == capacity:
                _record_block(buffer[b], capacity, b, w, sums, counts, hist_v, hist_c,
                              v_lo, v_iw, c_lo, c_iw, c_inv, bins)
                fill[b] = 0
        v_i, v_j = collide_pair(v_i, v_j, partner_w[a, b], partner_w[b, a])
        store_row(state, i, v_i, t)
        store_row(state, j, v_j, t)
        done += 1
        gap, s0, s1, s2, s3 = exponential(s0, s1, s2, s3)
        t = t + gap * mean_gap
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    ints[0] = head
    ints[1] += done
    clock[0] = t
    clock[1] = momentum
    clock[2] = compensation
    return done


def _exact_variant(measure, has_friction):
    """:func:`_exact_events` compiled with ``measure`` and ``has_friction`` as constants."""

    def variant(state, bounds, partner_w, friction, stat_var, noise, masses, total_mass,
                mean_gap, rng, ring, ints, clock, t_end, window_t0, window_dt, buffer, fill,
                sums, counts, hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv):
        return _exact_events(state, bounds, partner_w, friction, stat_var, noise,
                             has_friction, masses, total_mass, mean_gap, rng, ring, ints,
                             clock, t_end, measure, not has_friction, window_t0, window_dt,
                             buffer, fill, sums, counts, hist_v, hist_c, v_lo, v_iw, c_lo,
                             c_iw, c_inv)

    variant.__name__ = variant.__qualname__ = (
        f"_run_exact_{'measuring' if measure else 'bare'}_"
        f"{'friction' if has_friction else 'white_noise'}")
    return njit(cache=True, nogil=True)(variant)


_EXACT_VARIANTS = {(measure, has_friction): _exact_variant(measure, has_friction)
                   for measure in (True, False) for has_friction in (True, False)}


# --------------------------------------------------------------------------
# scheme `paper`
# --------------------------------------------------------------------------
@njit(cache=True, nogil=True)
def run_paper(state, bounds, partner_w, friction, stat_var, noise, has_friction,
              masses, total_mass, dt, pairs_per_step, step_start, n_steps, rng, ring, ints,
              measure, mean_frame, steps_per_window, measure_start, sums, counts,
              hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv):
    """``n_steps`` steps of the paper's split-step scheme (section "Numerical Simulations").

    Pseudocode of one step, from time ``(s - 1) dt`` to ``s dt``::

        for every particle i of species a: the exact OU transition over dt
            (paper Eq. discre with the mass: T_b / m_a; Gamma = 0:
             v += sqrt(2 D_a dt) W)
        n = floor(N dt / 2 tau_c) + (1 with probability of the fraction)
        repeat n times: collide a uniformly random pair i != j
        if measure and the step ends a window: record all N velocities
            (about their mean when mean_frame) in that window

    The bath is applied lazily, as in :func:`run_exact`: k successive exact
    OU steps of length dt compose to one exact OU transition over k dt
    (a linear Gaussian map), so advancing a particle only when it collides
    or is measured gives the same joint law of all velocities at every
    collision and every snapshot as updating all N at every step
    (:func:`run_paper_stepwise`) -- the scheme and its O(dt) bias are
    unchanged, the cost per step drops from N updates to the colliding pairs.

    ``step_start`` is the absolute index of the first step (time
    ``step_start dt`` before it); window ``w`` ends after absolute step
    ``measure_start + (w + 1) steps_per_window``. ``ints = (ring head,
    collisions so far)``.
    """
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    n = state.shape[0]
    n_ring = ring.shape[0] // 2
    head = ints[0]
    whole_pairs = int(math.floor(pairs_per_step))
    fraction = pairs_per_step - whole_pairs
    threshold_i, threshold_j = pair_thresholds(n)
    scratch = np.empty(BUFFER)
    bins = np.empty((2, BUFFER), dtype=np.int64)
    done = 0
    for step in range(step_start + 1, step_start + n_steps + 1):
        t = step * dt
        n_pairs, s0, s1, s2, s3 = pairs_this_step(whole_pairs, fraction, s0, s1, s2, s3)
        for k in range(n_pairs):
            i, j, head, s0, s1, s2, s3 = next_pair(ring, head, n_ring, state, n,
                                                   threshold_i, threshold_j, s0, s1, s2, s3)
            a = species_of(i, bounds)
            b = species_of(j, bounds)
            z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
            # a particle already advanced in this step has t - t_i = 0: no kick
            v_i = state[i, 0]
            if state[i, 1] < t:
                v_i, kick = ou_step(v_i, t - state[i, 1], friction[a], stat_var[a],
                                     noise[a], has_friction, z1)
            v_j = state[j, 0]
            if state[j, 1] < t:
                v_j, kick = ou_step(v_j, t - state[j, 1], friction[b], stat_var[b],
                                     noise[b], has_friction, z2)
            v_i, v_j = collide_pair(v_i, v_j, partner_w[a, b], partner_w[b, a])
            state[i, 0] = v_i
            state[i, 1] = t
            state[j, 0] = v_j
            state[j, 1] = t
        done += n_pairs
        measured = step - measure_start
        if measure and measured > 0 and measured % steps_per_window == 0:
            w = measured // steps_per_window - 1
            s0, s1, s2, s3 = _bring_all_to(state, bounds, friction, stat_var, noise,
                                           has_friction, t, s0, s1, s2, s3)
            record_window(state, bounds, masses, total_mass, mean_frame, w, sums, counts,
                           hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv, scratch, bins)
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    ints[0] = head
    ints[1] += done
    return done
