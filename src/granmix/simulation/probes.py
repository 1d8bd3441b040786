"""Single steps of the compiled kernels, wrapped so that tests can call them on arrays.

Not used by the simulation itself: each wraps an inlined building block
(pair drawing, the exact OU step, ``expm1``, the generator) in a cached loop
over an array, so that a test can check it against numpy or scipy; and
:func:`run_paper_stepwise` is the paper scheme as printed (every velocity
through the bath at every step), the reference of the lazy
:func:`granmix.simulation.kernels.run_paper` in the tests and the baseline
of ``benchmarks/bench_simulation.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .kernels import (BUFFER, collide_pair, draw_pair, pair_thresholds, pairs_this_step,
                      record_window, species_of)
from .ou import expm1_nonpositive, ou_constants, ou_factors_pair, ou_pair, ou_step
from .rng import next_u64, normal_pair

__all__ = ["draw_normals", "draw_pairs", "draw_raw", "expm1_array", "ou_factors_pair_array",
           "ou_pair_array",
           "run_paper_stepwise"]


@njit(cache=True)
def draw_pairs(state, n, count):
    """``count`` pairs of :func:`draw_pair` from a state array (advances it); for tests."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    threshold_i, threshold_j = pair_thresholds(n)
    out = np.empty((count, 2), dtype=np.int64)
    for k in range(count):
        out[k, 0], out[k, 1], s0, s1, s2, s3 = draw_pair(n, threshold_i, threshold_j,
                                                          s0, s1, s2, s3)
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3
    return out


@njit(cache=True)
def ou_pair_array(state, t, friction, stat_var, z):
    """:func:`ou_pair` on rows (2 k, 2 k + 1) of ``state`` and, for comparison,
    :func:`ou_step` on each; returns both, shape (n, 2) each, ``(v', kick)``
    per row. ``friction``, ``stat_var`` and ``z`` per row; for tests."""
    n = state.shape[0]
    pair = np.empty((n, 2))
    single = np.empty((n, 2))
    constants = ou_constants()
    for k in range(0, n - 1, 2):
        v_i, v_j, kick_i, kick_j = ou_pair(state, k, k + 1, t, friction[k], friction[k + 1],
                                            stat_var[k], stat_var[k + 1], z[k], z[k + 1],
                                            constants)
        pair[k, 0], pair[k + 1, 0], pair[k, 1], pair[k + 1, 1] = v_i, v_j, kick_i, kick_j
    for k in range(n):
        single[k, 0], single[k, 1] = ou_step(state[k, 0], t - state[k, 1], friction[k],
                                              stat_var[k], 0.0, True, z[k])
    return pair, single


@njit(cache=True)
def ou_factors_pair_array(dt, friction, stat_var):
    """:func:`ou_factors_pair` on entries (2 k, 2 k + 1) and, for comparison, the
    scalar ``em = expm1_nonpositive(-friction dt)``, ``sd = sqrt(-em (2 + em) var)``
    on each; returns both, shape (n, 2) each, ``(em, sd)`` per entry; for tests."""
    n = dt.shape[0]
    pair = np.empty((n, 2))
    single = np.empty((n, 2))
    constants = ou_constants()
    for k in range(0, n - 1, 2):
        em_i, em_j, sd_i, sd_j = ou_factors_pair(dt[k], dt[k + 1], friction[k], friction[k + 1],
                                                 stat_var[k], stat_var[k + 1], constants)
        pair[k, 0], pair[k + 1, 0], pair[k, 1], pair[k + 1, 1] = em_i, em_j, sd_i, sd_j
    for k in range(n):
        em = expm1_nonpositive(-friction[k] * dt[k])
        single[k, 0], single[k, 1] = em, math.sqrt(-em * (2.0 + em) * stat_var[k])
    return pair, single


@njit(cache=True)
def expm1_array(x):
    """:func:`expm1_nonpositive` over an array; for tests."""
    out = np.empty_like(x)
    for k in range(x.size):
        out[k] = expm1_nonpositive(x[k])
    return out


@njit(cache=True)
def draw_normals(state, n_pairs):
    """2 n_pairs normals from a state array (advances it); for tests."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    out = np.empty(2 * n_pairs)
    for k in range(n_pairs):
        out[2 * k], out[2 * k + 1], s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3
    return out


@njit(cache=True)
def draw_raw(state, n):
    """n raw 64-bit outputs; for the reference-vector test."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    out = np.empty(n, dtype=np.uint64)
    for k in range(n):
        out[k], s0, s1, s2, s3 = next_u64(s0, s1, s2, s3)
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3
    return out


@njit(cache=True, nogil=True)
def run_paper_stepwise(state, bounds, partner_w, decay, kick_sd, masses, total_mass,
                       pairs_per_step, n_steps, rng, ints, measure, mean_frame,
                       steps_per_window, first_step, sums, counts, hist_v, hist_c,
                       v_lo, v_iw, c_lo, c_iw, c_inv):
    """The paper scheme as printed, every velocity updated at every step.

    The reference implementation of :func:`run_paper` (same law, different
    random stream), used by the tests and the benchmark.

    Pseudocode of one step (``decay[a] = e^{-Gamma_a dt}``,
    ``kick_sd[a] = sqrt((T_b / m_a)(1 - e^{-2 Gamma_a dt}))``, or with
    :math:`\\Gamma = 0` ``decay = 1``, ``kick_sd = sqrt(2 D_a dt)``)::

        for every particle i of species a: v_i = decay[a] v_i + kick_sd[a] W
        n = floor(N dt / 2 tau_c) + (1 with probability of the fraction)
        repeat n times: collide a uniformly random pair i != j
        if measure and the step ends a window: record all N velocities
        (about their mean when mean_frame) in that window

    ``first_step`` is the index of the first step counted from the start of
    measurement, so that window ``w`` ends after step
    ``(w + 1) steps_per_window - 1``. ``ints = (unused, collisions so far)``.
    """
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    n = state.shape[0]
    n_species = bounds.shape[0] - 1
    whole_pairs = int(math.floor(pairs_per_step))
    fraction = pairs_per_step - whole_pairs
    threshold_i, threshold_j = pair_thresholds(n)
    scratch = np.empty(BUFFER)
    bins = np.empty((2, BUFFER), dtype=np.int64)
    done = 0
    for step in range(n_steps):
        spare = 0.0
        have_spare = False
        for a in range(n_species):
            for i in range(bounds[a], bounds[a + 1]):
                if have_spare:
                    z = spare
                    have_spare = False
                else:
                    z, spare, s0, s1, s2, s3 = normal_pair(s0, s1, s2, s3)
                    have_spare = True
                state[i, 0] = decay[a] * state[i, 0] + kick_sd[a] * z
        n_pairs, s0, s1, s2, s3 = pairs_this_step(whole_pairs, fraction, s0, s1, s2, s3)
        for k in range(n_pairs):
            i, j, s0, s1, s2, s3 = draw_pair(n, threshold_i, threshold_j, s0, s1, s2, s3)
            a = species_of(i, bounds)
            b = species_of(j, bounds)
            state[i, 0], state[j, 0] = collide_pair(state[i, 0], state[j, 0],
                                                    partner_w[a, b], partner_w[b, a])
        done += n_pairs
        absolute = first_step + step + 1
        if measure and absolute % steps_per_window == 0:
            w = absolute // steps_per_window - 1
            record_window(state, bounds, masses, total_mass, mean_frame, w, sums, counts,
                           hist_v, hist_c, v_lo, v_iw, c_lo, c_iw, c_inv, scratch, bins)
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    ints[1] += done
    return done
