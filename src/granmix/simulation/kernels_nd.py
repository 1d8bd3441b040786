"""Compiled kernels for d-vector velocities (d = 2, 3) and for free cooling (any d <= 3).

The one-dimensional driven kernels of :mod:`.kernels` are left as they are
(their numbers are fixed); these sit beside them with the same habits:
arrays, numbers and a generator state in, no objects; one compiled loop per
value of the constant flags (:func:`run_exact_nd`).

Particle state
    ``state[i] = (v_i^1, .., v_i^d, t_i)``: the velocity components and the
    time the particle was last brought up to date, ``8 (d + 1)`` bytes.

Bath, per component (the same exact Ornstein-Uhlenbeck transition as in
:mod:`.kernels`, one independent normal per component); no bath (free
cooling): the velocities change at collisions only.

Collision (:func:`granmix.model.collide_vectors`): a unit vector
:math:`\\hat s` uniform on the sphere,

.. math:: \\mathbf v_i' = \\mathbf v_i - w_{ab} (\\mathbf g\\cdot\\hat s)\\hat s, \\qquad
          \\mathbf v_j' = \\mathbf v_j + w_{ba} (\\mathbf g\\cdot\\hat s)\\hat s,
          \\qquad \\mathbf g = \\mathbf v_i - \\mathbf v_j,

with ``w[a, b] = 1 - own_weight[a][b]``. :math:`\\hat s` by Marsaglia's
rejection from the unit disc (:func:`direction`): :math:`(x, y)` uniform in
the disc, :math:`S = x^2 + y^2`; d = 2: :math:`((x^2 - y^2)/S, 2xy/S)` (the
doubled angle); d = 3: :math:`(2x\\sqrt{1-S}, 2y\\sqrt{1-S}, 1 - 2S)`
(G. Marsaglia, Ann. Math. Stat. 43, 645 (1972)); d = 1: :math:`\\hat s = 1`.

Random numbers
    The exact kernel draws the random numbers of :data:`AHEAD` events at a
    time (:func:`_draw_events`: each event's pair, normals, direction and
    waiting time, in the order drawing event by event takes them, so the
    stream is that of one event at a time) and keeps the generator state
    before each event, so a call that stops inside a block leaves ``rng``
    after its last event. The draws' rare-path calls (the ziggurats' tails)
    then sit outside the event loop, which had to spill its registers around
    them: with the samples buffered in place and both particles' OU factors
    in one 2-wide vector (:func:`.ou.ou_factors_pair`) and both cache lines
    of a row prefetched, measuring in d = 3 went from 0.19 to 0.44 of the
    d = 1 kernel's speed at N = 1e5 (benchmarks/results/dimensions.md).

Free cooling
    The kinetic energy ``E`` is carried along (each collision removes
    ``loss[a, b] (g.s)^2``, ``loss = (1 - r^2) mu_ab / 2``); when it falls
    below ``energy_low`` every velocity is shifted to the centre-of-mass frame
    and multiplied by ``2^k`` (:func:`rescale`: exact in binary floating
    point, and the dynamics is invariant under :math:`v \\to \\lambda v`),
    and ``ints[2]`` counts the doublings, so the physical velocities are
    ``v 2^{-ints[2]}``. Samples are scaled velocities
    :math:`\\mathbf v / \\sqrt{T_g}`, :math:`T_g = 2E/(N d)` the instantaneous
    global temperature, and window ``w`` records :math:`\\ln E_{phys}` at its
    first event in ``log_energy[w]``.

Measurement
    Each measured sample (components ``x``, about the tracked centre of mass
    with white noise, scaled by :math:`1/\\sqrt{T_g}` in free cooling) adds
    :math:`c^2, .., c^{2K}`, :math:`c^2 = |\\mathbf x|^2 c_{inv}^2`, to
    ``sums[w, a]``, one count per component to ``hist_v`` (of ``x``) and
    ``hist_c`` (of ``x c_inv``), and one to ``hist_s`` (of :math:`|c|` on
    ``[0, c_max)``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .intrinsics import fused_multiply_add, prefetch_item, prefetch_row, unlikely
from .kernels import (BUFFER, add_even_powers, add_to_sums, count_bins, draw_pair,
                      pair_thresholds, pairs_this_step, species_of)
from .ou import expm1_nonpositive, ou_constants, ou_factors_pair
from .rng import exponential, normal_pair, uniform

__all__ = [
    "collide_vectors_kernel",
    "direction",
    "flush_buffers_nd",
    "initialise_velocities_nd",
    "kinetic_energy",
    "record_snapshot_nd",
    "rescale",
    "run_exact_nd",
    "run_paper_nd",
    "synchronise_nd",
]

_LN2 = math.log(2.0)


@njit(inline="always")
def direction(dim, s0, s1, s2, s3):
    """A unit vector uniform on the sphere of R^dim (dim <= 3), Marsaglia's method.

    Returns ``(e0, e1, e2, s0, s1, s2, s3)``, unused components 0.
    """
    if dim == 1:
        return 1.0, 0.0, 0.0, s0, s1, s2, s3
    while True:
        u, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        w, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        x = 2.0 * u - 1.0
        y = 2.0 * w - 1.0
        size = x * x + y * y
        if size < 1.0 and size > 0.0:
            break
    if dim == 2:
        inverse = 1.0 / size
        return (x * x - y * y) * inverse, 2.0 * x * y * inverse, 0.0, s0, s1, s2, s3
    root = 2.0 * math.sqrt(1.0 - size)
    return x * root, y * root, 1.0 - 2.0 * size, s0, s1, s2, s3


@njit(inline="always")
def _collide(dim, a0, a1, a2, b0, b1, b2, e0, e1, e2, w_ab, w_ba):
    """The collision along ``e``; returns the six new components and g.e."""
    gs = (a0 - b0) * e0
    if dim >= 2:
        gs += (a1 - b1) * e1
    if dim >= 3:
        gs += (a2 - b2) * e2
    fa = w_ab * gs
    fb = w_ba * gs
    return (a0 - fa * e0, a1 - fa * e1, a2 - fa * e2,
            b0 + fb * e0, b1 + fb * e1, b2 + fb * e2, gs)


@njit(cache=True)
def collide_vectors_kernel(v_i, v_j, e, w_ab, w_ba):
    """The kernels' own collision of one pair (arrays of length d <= 3), for tests.

    Returns ``(v_i', v_j', g.e)``.
    """
    dim = v_i.shape[0]
    a = np.zeros(3)
    b = np.zeros(3)
    s = np.zeros(3)
    a[:dim] = v_i
    b[:dim] = v_j
    s[:dim] = e
    out = _collide(dim, a[0], a[1], a[2], b[0], b[1], b[2], s[0], s[1], s[2], w_ab, w_ba)
    new_i = np.array([out[0], out[1], out[2]])[:dim].copy()
    new_j = np.array([out[3], out[4], out[5]])[:dim].copy()
    return new_i, new_j, out[6]


@njit(cache=True)
def _directions(state, dim, count):
    """``count`` unit vectors of :func:`direction` (advances ``state``); for tests."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    out = np.zeros((count, dim))
    for k in range(count):
        e0, e1, e2, s0, s1, s2, s3 = direction(dim, s0, s1, s2, s3)
        out[k, 0] = e0
        if dim >= 2:
            out[k, 1] = e1
        if dim >= 3:
            out[k, 2] = e2
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3
    return out


@njit(inline="always")
def _ou_component(v, em, sd, z):
    """One component of the exact OU step: ``v + em v + sd z`` (``em = e^{-G dt} - 1``)."""
    return fused_multiply_add(em, v, v) + sd * z


@njit(inline="always")
def _bath_factors(dt, friction, stat_var, noise, has_friction):
    """``(em, sd)`` of the exact OU transition over ``dt`` (white noise: em = 0)."""
    if has_friction:
        em = expm1_nonpositive(-friction * dt)
        return em, math.sqrt(-em * (2.0 + em) * stat_var)
    return 0.0, math.sqrt(2.0 * noise * dt)


@njit(inline="always")
def _neumaier(total, compensation, value):
    """``total + value`` with the Neumaier compensation carried along."""
    new = total + value
    if abs(total) >= abs(value):
        compensation += (total - new) + value
    else:
        compensation += (value - new) + total
    return new, compensation


@njit(inline="always")
def _speed_squared(block, k, dim):
    """``|x_k|^2`` of sample k of ``block`` (``dim`` components each), summed from the
    first component on."""
    x0 = block[k * dim]
    x2 = x0 * x0
    if dim >= 2:
        x1 = block[k * dim + 1]
        x2 += x1 * x1
    if dim >= 3:
        x3 = block[k * dim + 2]
        x2 += x3 * x3
    return x2


@njit(inline="always")
def _scaled_speeds(block, n, dim, scale, s_iw, fbins, c2s, bins):
    """``c2s[k] = |x_k|^2 scale^2`` and the speed bin ``bins[2, k]`` of ``|c_k|`` (-1:
    outside) for the ``n`` samples of ``block``, in one loop without a store to a
    histogram (so that LLVM can vectorise it; ``dim`` is a constant where inlined)."""
    for k in range(n):
        c2 = _speed_squared(block, k, dim) * scale * scale
        c2s[k] = c2
        position_s = math.sqrt(c2) * s_iw
        bins[2, k] = int(position_s) if position_s < fbins else -1


@njit(cache=True, nogil=True)
def _record_block_nd(block, n, dim, a, w, sums, counts, hist_v, hist_c, hist_s, v_lo, v_iw,
                     c_lo, c_iw, s_iw, c_inv, partial):
    """Record ``n`` samples ``block[k dim + c]`` of species a into window w.

    A call, not inlined: it runs once per :data:`BUFFER` samples, and keeping
    it out of the event loops keeps them small (and quick to compile). The
    bins and the scaled speeds are found in loops without histogram stores
    (vectorised by LLVM), counted and summed after; the power sums add the
    samples in their order. ``partial`` is scratch of length K.
    """
    scale = c_inv[a]
    n_orders = sums.shape[2]
    fbins = float(hist_v.shape[1])
    row_v = hist_v[a]
    row_c = hist_c[a]
    row_s = hist_s[a]
    m = n * dim
    bins = np.empty((3, m), dtype=np.int64)
    c2s = np.empty(n)
    for k in range(m):
        x = block[k]
        position_v = (x - v_lo) * v_iw
        position_c = (x * scale - c_lo) * c_iw
        bins[0, k] = int(position_v) if position_v >= 0.0 and position_v < fbins else -1
        bins[1, k] = int(position_c) if position_c >= 0.0 and position_c < fbins else -1
    if dim == 3:  # dim a constant in each branch
        _scaled_speeds(block, n, 3, scale, s_iw, fbins, c2s, bins)
    elif dim == 2:
        _scaled_speeds(block, n, 2, scale, s_iw, fbins, c2s, bins)
    else:
        _scaled_speeds(block, n, 1, scale, s_iw, fbins, c2s, bins)
    count_bins(bins, m, row_v, row_c)
    for k in range(n):
        bin_s = bins[2, k]
        if bin_s >= 0:
            row_s[bin_s] += 1
    total = sums[w, a]
    if n_orders == 8:  # the default moments_order 16, unrolled
        powers = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        for k in range(n):
            powers = add_even_powers(powers, c2s[k])
        add_to_sums(total, powers)
    else:
        for order in range(n_orders):
            partial[order] = 0.0
        for k in range(n):
            c2 = c2s[k]
            power = c2
            for order in range(n_orders):
                partial[order] += power
                power *= c2
        for order in range(n_orders):
            total[order] += partial[order]
    counts[w, a] += n


@njit(cache=True, nogil=True)
def _record_row(buffer, species, capacity, dim, w, sums, counts, hist_v, hist_c, hist_s,
                v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, partial):
    """Record the full buffer row of ``species`` (a call, once per :data:`BUFFER` samples)."""
    _record_block_nd(buffer[species], capacity, dim, species, w, sums, counts, hist_v, hist_c,
                     hist_s, v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, partial)


@njit(cache=True, nogil=True)
def kinetic_energy(state, bounds, masses, dim):
    """:math:`\\sum_i m_i |\\mathbf v_i|^2 / 2` of the state (energy)."""
    energy = 0.0
    for a in range(bounds.shape[0] - 1):
        block = 0.0
        for i in range(bounds[a], bounds[a + 1]):
            for c in range(dim):
                block += state[i, c] * state[i, c]
        energy += 0.5 * masses[a] * block
    return energy


@njit(cache=True, nogil=True)
def rescale(state, bounds, masses, total_mass, dim, energy_low):
    """Shift to the centre-of-mass frame, then double every velocity until the
    kinetic energy is at least ``4 energy_low``; returns ``(energy, doublings)``.

    Both steps commute with the collisions of a freely cooling gas (Galilean
    and scale invariance); doubling is exact in binary floating point, and
    the shift keeps the centre-of-mass velocity (conserved, so not cooling)
    from growing against the thermal velocities with every doubling.
    """
    for c in range(dim):
        momentum = 0.0
        for a in range(bounds.shape[0] - 1):
            block = 0.0
            for i in range(bounds[a], bounds[a + 1]):
                block += state[i, c]
            momentum += masses[a] * block
        shift = momentum / total_mass
        for i in range(state.shape[0]):
            state[i, c] -= shift
    energy = kinetic_energy(state, bounds, masses, dim)
    doublings = 0
    factor = 1.0
    if energy <= 0.0:
        return energy, 0
    while energy < 4.0 * energy_low:
        energy *= 4.0
        factor *= 2.0
        doublings += 1
    if doublings > 0:
        for i in range(state.shape[0]):
            for c in range(dim):
                state[i, c] *= factor
    return energy, doublings


#: events whose random numbers :func:`_draw_events` draws at once
AHEAD = 64


@njit(cache=True, nogil=True)
def _draw_events(count, dim, cooling, n, threshold_i, threshold_j, states, pairs, draws):
    """The random numbers of the next ``count`` events of :func:`run_exact_nd`, in the
    order the event loop would draw them one event at a time (so the stream is the same).

    Event e takes, from the generator state ``states[e]``: a pair i != j
    (``pairs[e]``, used :data:`.kernels.RING` events later), with a bath the
    normals ``z0 .. z5`` (``draws[e, :6]``, 2 per component), the direction
    (``draws[e, 6:9]``) and the exponential waiting time (``draws[e, 9]``);
    ``states[e + 1]`` is the state after it. Drawing apart from the event
    loop keeps the ziggurats' rare-path calls out of it (their register
    spills cost more than the draws when both shared one loop).
    """
    s0, s1, s2, s3 = states[0, 0], states[0, 1], states[0, 2], states[0, 3]
    for e in range(count):
        i, j, s0, s1, s2, s3 = draw_pair(n, threshold_i, threshold_j, s0, s1, s2, s3)
        pairs[e, 0] = i
        pairs[e, 1] = j
        if not cooling:
            draws[e, 0], draws[e, 1], s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
            if dim >= 2:
                draws[e, 2], draws[e, 3], s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
            if dim >= 3:
                draws[e, 4], draws[e, 5], s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
        draws[e, 6], draws[e, 7], draws[e, 8], s0, s1, s2, s3 = direction(dim, s0, s1, s2, s3)
        draws[e, 9], s0, s1, s2, s3 = exponential(s0, s1, s2, s3)
        states[e + 1, 0], states[e + 1, 1], states[e + 1, 2], states[e + 1, 3] = s0, s1, s2, s3


def _exact_nd_variant(dim, measure, has_friction, cooling):
    """The event loop of :func:`run_exact_nd` with its flags as constants."""
    white = not has_friction and not cooling

    def variant(state, bounds, partner_w, loss, friction, stat_var, noise, masses,
                total_mass, mean_gap, rng, ring, ints, clock, t_end, window_t0, window_dt,
                buffer, fill, sums, counts, log_energy, hist_v, hist_c, hist_s, v_lo, v_iw,
                c_lo, c_iw, s_iw, c_inv, energy_low):
        n = state.shape[0]
        n_ring = ring.shape[0] // 2
        head = ints[0]
        doublings = ints[2]
        # the random numbers of AHEAD events at a time; event e of the block starts from
        # the generator state states[e] (so a run that stops inside a block leaves rng
        # where drawing event by event would have)
        states = np.empty((AHEAD + 1, 4), dtype=np.uint64)
        pairs = np.empty((AHEAD, 2), dtype=np.int64)
        draws = np.zeros((AHEAD, 10))
        for word in range(4):
            states[0, word] = rng[word]
        e = AHEAD
        drawn = False
        t = clock[0]
        energy = clock[1]
        p0, p1, p2 = clock[2], clock[3], clock[4]
        q0, q1, q2 = clock[5], clock[6], clock[7]
        temperature_factor = 2.0 / (n * dim)
        n_windows = sums.shape[0]
        n_species = buffer.shape[0]
        capacity = buffer.shape[1] // dim
        w = fill[n_species]
        window_end = window_t0 + (w + 1) * window_dt
        partial = np.empty(sums.shape[2])
        threshold_i, threshold_j = pair_thresholds(n)
        constants = ou_constants()
        z0 = z1 = z2 = z3 = z4 = z5 = 0.0
        done = 0
        while t < t_end:
            if unlikely(e == AHEAD):
                if drawn:
                    for word in range(4):
                        states[0, word] = states[AHEAD, word]
                _draw_events(AHEAD, dim, cooling, n, threshold_i, threshold_j, states, pairs,
                             draws)
                drawn = True
                e = 0
            # the pair drawn RING events ago; this event's is stored and prefetched
            i = ring[2 * head]
            j = ring[2 * head + 1]
            ni = pairs[e, 0]
            nj = pairs[e, 1]
            ring[2 * head] = ni
            ring[2 * head + 1] = nj
            prefetch_row(state, ni)
            prefetch_row(state, nj)
            if dim >= 2:  # a row of 24 or 32 bytes can straddle two cache lines
                prefetch_item(state, ni, dim)
                prefetch_item(state, nj, dim)
            head += 1
            if head == n_ring:
                head = 0
            a = species_of(i, bounds)
            b = species_of(j, bounds)

            a0 = state[i, 0]
            b0 = state[j, 0]
            a1 = a2 = b1 = b2 = 0.0
            if dim >= 2:
                a1 = state[i, 1]
                b1 = state[j, 1]
            if dim >= 3:
                a2 = state[i, 2]
                b2 = state[j, 2]
            if not cooling:
                z0 = draws[e, 0]
                z1 = draws[e, 1]
                if dim >= 2:
                    z2 = draws[e, 2]
                    z3 = draws[e, 3]
                if dim >= 3:
                    z4 = draws[e, 4]
                    z5 = draws[e, 5]
                if has_friction:  # both particles' factors in one 2-wide computation
                    em_i, em_j, sd_i, sd_j = ou_factors_pair(
                        t - state[i, dim], t - state[j, dim], friction[a], friction[b],
                        stat_var[a], stat_var[b], constants)
                else:
                    em_i, sd_i = _bath_factors(t - state[i, dim], friction[a], stat_var[a],
                                               noise[a], has_friction)
                    em_j, sd_j = _bath_factors(t - state[j, dim], friction[b], stat_var[b],
                                               noise[b], has_friction)
                # particle i takes z0, z2, z4, particle j z1, z3, z5
                a0 = _ou_component(a0, em_i, sd_i, z0)
                b0 = _ou_component(b0, em_j, sd_j, z1)
                if dim >= 2:
                    a1 = _ou_component(a1, em_i, sd_i, z2)
                    b1 = _ou_component(b1, em_j, sd_j, z3)
                if dim >= 3:
                    a2 = _ou_component(a2, em_i, sd_i, z4)
                    b2 = _ou_component(b2, em_j, sd_j, z5)
                if white:
                    p0, q0 = _neumaier(p0, q0, masses[a] * sd_i * z0)
                    p0, q0 = _neumaier(p0, q0, masses[b] * sd_j * z1)
                    if dim >= 2:
                        p1, q1 = _neumaier(p1, q1, masses[a] * sd_i * z2)
                        p1, q1 = _neumaier(p1, q1, masses[b] * sd_j * z3)
                    if dim >= 3:
                        p2, q2 = _neumaier(p2, q2, masses[a] * sd_i * z4)
                        p2, q2 = _neumaier(p2, q2, masses[b] * sd_j * z5)
            if measure:
                if unlikely(t >= window_end) and w < n_windows - 1:
                    for species in range(n_species):  # the old window is complete
                        if fill[species] > 0:
                            _record_block_nd(buffer[species], fill[species], dim, species, w,
                                             sums, counts, hist_v, hist_c, hist_s, v_lo,
                                             v_iw, c_lo, c_iw, s_iw, c_inv, partial)
                            fill[species] = 0
                    while t >= window_end and w < n_windows - 1:
                        w += 1
                        window_end = window_t0 + (w + 1) * window_dt
                        if cooling:
                            log_energy[w] = math.log(energy) - 2.0 * _LN2 * doublings
                    fill[n_species] = w
                r0 = r1 = r2 = 0.0
                factor = 1.0
                if white:
                    r0 = (p0 + q0) / total_mass
                    r1 = (p1 + q1) / total_mass
                    r2 = (p2 + q2) / total_mass
                if cooling:
                    factor = 1.0 / math.sqrt(energy * temperature_factor)
                # the two samples written in place (buffer[a, k], no row view: an inlined
                # helper taking the arrays cost a reference count per array per event)
                k = fill[a] * dim
                buffer[a, k] = (a0 - r0) * factor
                if dim >= 2:
                    buffer[a, k + 1] = (a1 - r1) * factor
                if dim >= 3:
                    buffer[a, k + 2] = (a2 - r2) * factor
                fill[a] += 1
                if unlikely(fill[a] == capacity):
                    _record_row(buffer, a, capacity, dim, w, sums, counts, hist_v, hist_c,
                                hist_s, v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, partial)
                    fill[a] = 0
                k = fill[b] * dim
                buffer[b, k] = (b0 - r0) * factor
                if dim >= 2:
                    buffer[b, k + 1] = (b1 - r1) * factor
                if dim >= 3:
                    buffer[b, k + 2] = (b2 - r2) * factor
                fill[b] += 1
                if unlikely(fill[b] == capacity):
                    _record_row(buffer, b, capacity, dim, w, sums, counts, hist_v, hist_c,
                                hist_s, v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, partial)
                    fill[b] = 0
            e0, e1, e2 = draws[e, 6], draws[e, 7], draws[e, 8]
            a0, a1, a2, b0, b1, b2, gs = _collide(dim, a0, a1, a2, b0, b1, b2, e0, e1, e2,
                                                  partner_w[a, b], partner_w[b, a])
            state[i, 0] = a0
            state[j, 0] = b0
            if dim >= 2:
                state[i, 1] = a1
                state[j, 1] = b1
            if dim >= 3:
                state[i, 2] = a2
                state[j, 2] = b2
            state[i, dim] = t
            state[j, dim] = t
            done += 1
            if cooling:
                energy -= loss[a, b] * gs * gs
                if unlikely(energy < energy_low):
                    energy, more = rescale(state, bounds, masses, total_mass, dim, energy_low)
                    doublings += more
            t = t + draws[e, 9] * mean_gap
            e += 1
        if drawn:
            for word in range(4):
                rng[word] = states[e, word]
        ints[0] = head
        ints[1] += done
        ints[2] = doublings
        clock[0] = t
        clock[1] = energy
        clock[2], clock[3], clock[4] = p0, p1, p2
        clock[5], clock[6], clock[7] = q0, q1, q2
        return done

    variant.__name__ = variant.__qualname__ = (
        f"_run_exact_d{dim}_{'measuring' if measure else 'bare'}_"
        f"{'cooling' if cooling else 'friction' if has_friction else 'white_noise'}")
    return njit(cache=True, nogil=True)(variant)


_EXACT_ND = {}


def _exact_nd(dim, measure, has_friction, cooling):
    key = (dim, bool(measure), bool(has_friction), bool(cooling))
    if key not in _EXACT_ND:
        _EXACT_ND[key] = _exact_nd_variant(*key)
    return _EXACT_ND[key]


#: length of the ``clock`` array of the d-dimensional kernels:
#: ``(t, E, momentum (3), its compensation (3))``
CLOCK_WORDS = 8
#: length of ``ints``: ``(ring head, collisions so far, doublings)``
INT_WORDS = 3


def run_exact_nd(state, bounds, partner_w, loss, friction, stat_var, noise, masses,
                 total_mass, mean_gap, rng, ring, ints, clock, t_end, measure, has_friction,
                 cooling, window_t0, window_dt, buffer, fill, sums, counts, log_energy,
                 hist_v, hist_c, hist_s, v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, energy_low):
    """Event-driven run of d-vector velocities up to the collision time ``t_end``.

    Pseudocode of one event, at time ``t = clock[0]`` (as :func:`.kernels.run_exact`)::

        every AHEAD events: draw the next AHEAD events' random numbers
        (i, j) = ring[head]; ring[head] = this event's new pair; prefetch its rows
        with a bath: advance i and j to t (exact OU, each component, own species)
        if measure: record the pre-collision v_i and v_j in window(t)
        draw s uniformly on the sphere; collide i, j along s
        free cooling: E -= loss[a, b] ((v_i - v_j).s)^2;
                      if E < energy_low: rescale (centre of mass, doublings)
        clock[0] = t + Exp(mean_gap)

    The state has ``d + 1`` columns (d = ``state.shape[1] - 1``); ``clock``
    is :data:`CLOCK_WORDS` and ``ints`` :data:`INT_WORDS` long (see the module
    docstring); the white-noise case measures about the tracked centre of mass.

    Returns
    -------
    int
        Number of collisions done in this call.
    """
    dim = state.shape[1] - 1
    if not 1 <= dim <= 3:
        raise ValueError(f"run_exact_nd: d = {dim}, expected 1, 2 or 3")
    kernel = _exact_nd(dim, measure, has_friction and not cooling, cooling)
    return kernel(state, bounds, partner_w, loss, friction, stat_var, noise, masses,
                  total_mass, mean_gap, rng, ring, ints, clock, t_end, window_t0, window_dt,
                  buffer, fill, sums, counts, log_energy, hist_v, hist_c, hist_s, v_lo, v_iw,
                  c_lo, c_iw, s_iw, c_inv, energy_low)


# --------------------------------------------------------------------------
# the paper's split-step scheme in d dimensions
# --------------------------------------------------------------------------
@njit(cache=True, nogil=True)
def run_paper_nd(state, bounds, partner_w, loss, friction, stat_var, noise, has_friction,
                 cooling, masses, total_mass, dt, pairs_per_step, step_start, n_steps, rng,
                 ints, clock, measure, steps_per_window, measure_start, sums, counts,
                 log_energy, hist_v, hist_c, hist_s, v_lo, v_iw, c_lo, c_iw, s_iw, c_inv,
                 energy_low):
    """``n_steps`` steps of the paper's split-step scheme with d-vector velocities.

    One step, from ``(s - 1) dt`` to ``s dt``, as :func:`.kernels.run_paper`
    (the bath applied lazily and exactly, per component)::

        n = floor(N dt / 2 tau_c) + (1 with probability of the fraction)
        repeat n times: a uniformly random pair i != j, brought to s dt by
            the bath, collides along a uniformly random s
            (free cooling: E -= loss ((v_i - v_j).s)^2, rescale when E < energy_low)
        if measure and the step ends a window: bring all N to s dt and record
            them (white noise: about their mean; free cooling: scaled by the
            snapshot's 1/sqrt(T_g)); log_energy[w + 1] = ln E_phys at its end

    ``ints = (unused, collisions so far, doublings)``, ``clock[1]`` the energy.
    """
    dim = state.shape[1] - 1
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    n = state.shape[0]
    n_species = bounds.shape[0] - 1
    whole_pairs = int(math.floor(pairs_per_step))
    fraction = pairs_per_step - whole_pairs
    threshold_i, threshold_j = pair_thresholds(n)
    partial = np.empty(sums.shape[2])
    scratch = np.empty(BUFFER * dim)
    velocity = np.empty(3)
    other = np.empty(3)
    energy = clock[1]
    doublings = ints[2]
    done = 0
    for step in range(step_start + 1, step_start + n_steps + 1):
        t = step * dt
        n_pairs, s0, s1, s2, s3 = pairs_this_step(whole_pairs, fraction, s0, s1, s2, s3)
        for k in range(n_pairs):
            i, j, s0, s1, s2, s3 = draw_pair(n, threshold_i, threshold_j, s0, s1, s2, s3)
            a = species_of(i, bounds)
            b = species_of(j, bounds)
            for c in range(3):
                velocity[c] = state[i, c] if c < dim else 0.0
                other[c] = state[j, c] if c < dim else 0.0
            if not cooling:
                # a particle already advanced in this step has t - t_i = 0: no kick
                if state[i, dim] < t:
                    em, sd = _bath_factors(t - state[i, dim], friction[a], stat_var[a],
                                           noise[a], has_friction)
                    for c in range(0, dim, 2):
                        z, y, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
                        velocity[c] = _ou_component(velocity[c], em, sd, z)
                        if c + 1 < dim:
                            velocity[c + 1] = _ou_component(velocity[c + 1], em, sd, y)
                if state[j, dim] < t:
                    em, sd = _bath_factors(t - state[j, dim], friction[b], stat_var[b],
                                           noise[b], has_friction)
                    for c in range(0, dim, 2):
                        z, y, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
                        other[c] = _ou_component(other[c], em, sd, z)
                        if c + 1 < dim:
                            other[c + 1] = _ou_component(other[c + 1], em, sd, y)
            e0, e1, e2, s0, s1, s2, s3 = direction(dim, s0, s1, s2, s3)
            out = _collide(dim, velocity[0], velocity[1], velocity[2], other[0], other[1],
                           other[2], e0, e1, e2, partner_w[a, b], partner_w[b, a])
            for c in range(dim):
                state[i, c] = out[c]
                state[j, c] = out[3 + c]
            state[i, dim] = t
            state[j, dim] = t
            if cooling:
                energy -= loss[a, b] * out[6] * out[6]
                if energy < energy_low:
                    energy, more = rescale(state, bounds, masses, total_mass, dim, energy_low)
                    doublings += more
        done += n_pairs
        measured = step - measure_start
        if measure and measured > 0 and measured % steps_per_window == 0:
            w = measured // steps_per_window - 1
            if not cooling:
                s0, s1, s2, s3 = _synchronise_stream(state, bounds, friction, stat_var,
                                                     noise, has_friction, t, s0, s1, s2, s3)
            reference = np.zeros(3)
            factor = 1.0
            if not cooling and not has_friction:
                for c in range(dim):
                    momentum = 0.0
                    for a in range(n_species):
                        block = 0.0
                        for i in range(bounds[a], bounds[a + 1]):
                            block += state[i, c]
                        momentum += masses[a] * block
                    reference[c] = momentum / total_mass
            if cooling:
                energy = kinetic_energy(state, bounds, masses, dim)
                factor = 1.0 / math.sqrt(energy * 2.0 / (n * dim))
            _snapshot(state, bounds, dim, reference, factor, w, sums, counts, hist_v, hist_c,
                      hist_s, v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, scratch, partial)
            if cooling:
                log_energy[w + 1] = math.log(energy) - 2.0 * _LN2 * doublings
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    ints[1] += done
    ints[2] = doublings
    clock[1] = energy
    return done


@njit(inline="always")
def _snapshot(state, bounds, dim, reference, factor, w, sums, counts, hist_v, hist_c, hist_s,
              v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, scratch, partial):
    """Record every particle, ``(v - reference) factor``, into window w."""
    size = scratch.shape[0] // dim
    for a in range(bounds.shape[0] - 1):
        lo, hi = bounds[a], bounds[a + 1]
        for start in range(lo, hi, size):
            m = min(size, hi - start)
            for k in range(m):
                for c in range(dim):
                    scratch[k * dim + c] = (state[start + k, c] - reference[c]) * factor
            _record_block_nd(scratch, m, dim, a, w, sums, counts, hist_v, hist_c, hist_s,
                             v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, partial)


@njit(cache=True, nogil=True)
def record_snapshot_nd(state, bounds, reference, factor, w, sums, counts, hist_v, hist_c,
                       hist_s, v_lo, v_iw, c_lo, c_iw, s_iw, c_inv):
    """Measure every particle, ``(v - reference) factor``, into window w."""
    dim = state.shape[1] - 1
    scratch = np.empty(BUFFER * dim)
    partial = np.empty(sums.shape[2])
    _snapshot(state, bounds, dim, reference, factor, w, sums, counts, hist_v, hist_c, hist_s,
              v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, scratch, partial)


@njit(cache=True, nogil=True)
def flush_buffers_nd(buffer, fill, sums, counts, hist_v, hist_c, hist_s, v_lo, v_iw, c_lo,
                     c_iw, s_iw, c_inv, dim):
    """Record the samples still buffered by :func:`run_exact_nd` (end of a run)."""
    n_species = buffer.shape[0]
    w = fill[n_species]
    partial = np.empty(sums.shape[2])
    for a in range(n_species):
        if fill[a] > 0:
            _record_block_nd(buffer[a], fill[a], dim, a, w, sums, counts, hist_v, hist_c,
                             hist_s, v_lo, v_iw, c_lo, c_iw, s_iw, c_inv, partial)
            fill[a] = 0


@njit(inline="always")
def _synchronise_stream(state, bounds, friction, stat_var, noise, has_friction, time,
                        s0, s1, s2, s3):
    dim = state.shape[1] - 1
    for a in range(bounds.shape[0] - 1):
        for i in range(bounds[a], bounds[a + 1]):
            if state[i, dim] < time:
                em, sd = _bath_factors(time - state[i, dim], friction[a], stat_var[a],
                                       noise[a], has_friction)
                for c in range(0, dim, 2):
                    z, y, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
                    state[i, c] = _ou_component(state[i, c], em, sd, z)
                    if c + 1 < dim:
                        state[i, c + 1] = _ou_component(state[i, c + 1], em, sd, y)
                state[i, dim] = time
    return s0, s1, s2, s3


@njit(cache=True, nogil=True)
def synchronise_nd(state, bounds, friction, stat_var, noise, has_friction, cooling, time, rng):
    """Bring every particle to ``time`` (exact bath per component; free cooling: the
    velocities do not change between collisions, only the time column is set)."""
    dim = state.shape[1] - 1
    if cooling:
        for i in range(state.shape[0]):
            state[i, dim] = max(state[i, dim], time)
        return
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    s0, s1, s2, s3 = _synchronise_stream(state, bounds, friction, stat_var, noise,
                                         has_friction, time, s0, s1, s2, s3)
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3


@njit(cache=True, nogil=True)
def initialise_velocities_nd(state, bounds, thermal_speed, time, rng):
    """Gaussian components of standard deviation ``thermal_speed[a]`` per species."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    dim = state.shape[1] - 1
    for a in range(bounds.shape[0] - 1):
        lo, hi = bounds[a], bounds[a + 1]
        total = (hi - lo) * dim
        for k in range(0, total, 2):
            z1, z2, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
            state[lo + k // dim, k % dim] = thermal_speed[a] * z1
            if k + 1 < total:
                state[lo + (k + 1) // dim, (k + 1) % dim] = thermal_speed[a] * z2
        for i in range(lo, hi):
            state[i, dim] = time
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
