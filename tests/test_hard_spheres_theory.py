"""The APPROXIMATE hard-sphere theory: exact limits, closed forms, and the collision
integrals it rests on against direct Monte Carlo integration (fixed seeds, k standard errors)."""

import math

import numpy as np
import pytest

from granmix.errors import ParameterError
from granmix.model import Model, collide_vectors
from granmix.theory.hard_spheres import (collision_frequencies, cooling_rates, haff_temperature,
                            hcs_cooling_rate, maxwellian_temperature_ratio,
                            maxwellian_temperatures, sonine_a2)
from granmix.theory.hard_spheres import (sonine_collision_integrals, sonine_cooling_rates,
                                          sonine_mixture_a2, sonine_mixture_integrals,
                                          sonine_temperature_ratio, sonine_temperatures)

from shared import PAPER


def spheres(**overrides):
    arguments = dict(masses=[1.0, 3.0], fractions=[0.3, 0.7], restitution=0.8,
                     diameters=[1.0, 1.4], density=0.2, contact_value=1.3)
    arguments.update(overrides)
    return Model.hard_spheres(**arguments)


def one(r, d=3, **bath):
    return Model.hard_spheres(masses=[2.0], restitution=r, diameters=[1.5], density=0.3,
                              dimension=d, **bath)


def test_refuses_maxwell_models():
    with pytest.raises(ParameterError, match="is for the hard-sphere kernel"):
        cooling_rates(PAPER, [1, 1])
    with pytest.raises(ParameterError, match="one-species first Sonine"):
        sonine_a2(spheres())


@pytest.mark.parametrize("d", [1, 2, 3])
def test_one_species_collision_frequency_and_cooling_rate_closed_forms(d):
    model = one(0.7, d)
    T, m, n_chi_sigma = 1.7, 2.0, 0.3 * 1.5 ** (d - 1)
    k = math.pi ** ((d - 1) / 2) / math.gamma(d / 2)
    nu = collision_frequencies(model, [T])[0, 0]
    assert nu == pytest.approx(2 * k * n_chi_sigma * math.sqrt(T / m), rel=1e-13)
    if d == 3:
        assert nu == pytest.approx(4 * n_chi_sigma * math.sqrt(math.pi * T / m), rel=1e-13)
    zeta = cooling_rates(model, [T])[0]
    assert zeta == pytest.approx(2 * k / d * (1 - 0.49) * n_chi_sigma * math.sqrt(T / m),
                                 rel=1e-13)
    assert zeta / nu == pytest.approx((1 - 0.49) / d, rel=1e-13)


def test_elastic_limit_equipartition_and_energy_conservation():
    elastic = spheres(restitution=1.0)
    # elastic collisions conserve energy whatever the temperatures
    for t in ([1.0, 2.0], [3.0, 0.5]):
        assert np.dot(elastic.fractions, cooling_rates(elastic, t) * np.array(t)) \
            == pytest.approx(0, abs=1e-14)
    assert cooling_rates(elastic, [2.0, 2.0]) == pytest.approx([0, 0], abs=1e-14)
    assert maxwellian_temperatures(elastic) == pytest.approx([1, 1], rel=1e-10)  # HCS ratios
    bath = spheres(restitution=1.0, friction=0.4, bath_temperature=2.5)
    assert maxwellian_temperatures(bath) == pytest.approx([2.5, 2.5], rel=1e-10)
    for d in (2, 3):
        assert sonine_a2(one(1.0, d)) == 0 and sonine_a2(one(1.0, d, noise=1.0)) == 0


def test_identical_species_are_one_species():
    same = spheres(masses=[2.0, 2.0], diameters=[1.5, 1.5], density=0.3, contact_value=1.0,
                   restitution=0.6)
    single = one(0.6)
    assert maxwellian_temperatures(same) == pytest.approx([1, 1], rel=1e-10)
    assert cooling_rates(same, [1.3, 1.3]) == pytest.approx(
        [cooling_rates(single, [1.3])[0]] * 2, rel=1e-13)
    assert hcs_cooling_rate(same, 1.3, sonine=False) == pytest.approx(
        hcs_cooling_rate(single, 1.3, sonine=False))
    assert hcs_cooling_rate(same, 1.3) == pytest.approx(hcs_cooling_rate(single, 1.3),
                                                        rel=1e-12)
    driven = dict(friction=0.2, bath_temperature=1.5)
    assert maxwellian_temperatures(spheres(masses=[2.0, 2.0], diameters=[1.5, 1.5],
                                           density=0.3, contact_value=1.0, restitution=0.6,
                                           **driven)) \
        == pytest.approx([maxwellian_temperatures(one(0.6, **driven))[0]] * 2, rel=1e-10)


def test_steady_states_balance_heating_and_cooling():
    ou = spheres(friction=0.3, bath_temperature=2.0)
    t = maxwellian_temperatures(ou)
    gamma_a = np.array(ou.species_friction)
    assert 2 * gamma_a * (2.0 - t) == pytest.approx(cooling_rates(ou, t) * t, rel=1e-10)
    assert np.all(t < 2.0)
    noise = spheres(noise=0.7)
    t = maxwellian_temperatures(noise)
    assert cooling_rates(noise, t) * t == pytest.approx(2 * 0.7 / np.array(noise.masses),
                                                        rel=1e-10)
    hcs = spheres()
    ratios = maxwellian_temperatures(hcs)
    z = cooling_rates(hcs, ratios)
    assert z[0] == pytest.approx(z[1], rel=1e-10)
    assert np.dot(hcs.fractions, ratios) == pytest.approx(1, rel=1e-13)
    # the heavier species is the hotter one in the HCS (Garzo & Dufty)
    assert maxwellian_temperature_ratio(hcs) < 1


@pytest.mark.parametrize("d", [2, 3])
def test_van_noije_ernst_a2_closed_forms(d):
    for r in (0.3, 0.7, 0.9):
        hcs = 16 * (1 - r) * (1 - 2 * r * r) / (9 + 24 * d - r * (41 - 8 * d)
                                                + 30 * r * r * (1 - r))
        noise = 16 * (1 - r) * (1 - 2 * r * r) / (73 + 56 * d - 3 * r * (35 + 8 * d)
                                                  + 30 * r * r * (1 - r))
        assert sonine_a2(one(r, d)) == pytest.approx(hcs, rel=1e-12)
        assert sonine_a2(one(r, d, noise=1.0)) == pytest.approx(noise, rel=1e-12)
        # the OU bath lies between: weak friction -> white noise
        weak = sonine_a2(one(r, d, friction=1e-9, noise=1.0))
        assert weak == pytest.approx(noise, rel=1e-6)
    # a_2 changes sign at r = 1/sqrt(2)
    assert sonine_a2(one(0.9, d)) < 0 < sonine_a2(one(0.5, d))


def test_haff_law_and_the_sonine_corrected_rate():
    model = one(0.9)
    zeta_m = hcs_cooling_rate(model, 2.0, sonine=False)
    assert zeta_m == pytest.approx(cooling_rates(model, [2.0])[0], rel=1e-13)
    assert hcs_cooling_rate(model, 2.0) == pytest.approx(zeta_m * (1 + 3 / 16 * sonine_a2(model)))
    t = np.array([0.0, 1.0, 10.0])
    T = haff_temperature(model, t, 2.0)
    zeta0 = hcs_cooling_rate(model, 2.0)
    assert T == pytest.approx(2.0 / (1 + zeta0 * t / 2) ** 2)
    # dT/dt = -zeta(T) T with zeta ~ sqrt(T)
    h = 1e-6
    slope = (haff_temperature(model, [1 + h], 2.0)[0] - haff_temperature(model, [1 - h], 2.0)[0]) / (2 * h)
    T1 = haff_temperature(model, [1.0], 2.0)[0]
    assert slope == pytest.approx(-hcs_cooling_rate(model, T1) * T1, rel=1e-7)


def _sonine_weight(c2, d):
    return c2 * c2 / 2 - (d + 2) * c2 / 2 + d * (d + 2) / 8


@pytest.mark.parametrize("d", [2, 3])
def test_collision_moments_against_monte_carlo_integration(d):
    """nu (the collision rate), mu_2 and mu_4 (loss rates of <c^2>, <c^4> in units n chi sigma^{d-1} v0 K_d) and their
    a_2 coefficients: sample c1, c2 from f_M = pi^{-d/2} exp(-c^2) and s uniformly on the
    sphere, so int dOmega q Theta(q) Delta psi = Omega_d E[...]; the a_2 term is the weight
    S_2(c1^2) + S_2(c2^2). Within 5 standard errors."""
    rng = np.random.default_rng(7)
    r, n = 0.6, 1_000_000
    c1 = rng.normal(scale=math.sqrt(0.5), size=(n, d))
    c2 = rng.normal(scale=math.sqrt(0.5), size=(n, d))
    s = rng.normal(size=(n, d))
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    q = np.sum((c1 - c2) * s, axis=1)
    hit = q > 0
    new1, _ = collide_vectors(c1, c2, 1.0, 1.0, r, s)
    k_d = math.pi ** ((d - 1) / 2) / math.gamma(d / 2)
    omega = 2 * math.pi ** (d / 2) / math.gamma(d / 2)
    weight = _sonine_weight(np.sum(c1 ** 2, 1), d) + _sonine_weight(np.sum(c2 ** 2, 1), d)
    expected = sonine_collision_integrals(r, d)
    for power, (zeroth, first) in ((0, expected["nu"]), (1, expected["mu2"]),
                                   (2, expected["mu4"])):
        delta = (np.sum(new1 ** 2, 1) ** power - np.sum(c1 ** 2, 1) ** power if power
                 else -np.ones(n))  # the rate itself: -Delta = 1
        for values, target in ((-q * hit * delta, zeroth), (-q * hit * delta * weight, first)):
            values = values * omega / k_d
            assert abs(values.mean() - target) < 5 * values.std() / math.sqrt(n), (power, target)


@pytest.mark.parametrize("d", [2, 3])
def test_partial_cooling_rates_against_monte_carlo_for_two_maxwellians(d):
    """The Maxwellian approximation is exact for Maxwellian states: the energy change of an
    a-particle, sum_b x_b n chi sigma_ab^{d-1} int dOmega (g.s) Theta(g.s) Delta E_a averaged
    over Maxwellians at unequal T_a, T_b, equals -(d/2) zeta_a T_a. Monte Carlo (s uniform,
    Omega_d E[...]), within 5 standard errors."""
    model = spheres(dimension=d)
    t = np.array([0.7, 1.9])
    masses = np.array(model.masses)
    rng = np.random.default_rng(11 + d)
    n = 1_000_000
    omega = 2 * math.pi ** (d / 2) / math.gamma(d / 2)
    zeta = cooling_rates(model, t)
    for a in range(2):
        total, variance = 0.0, 0.0
        for b in range(2):
            va = rng.normal(scale=math.sqrt(t[a] / masses[a]), size=(n, d))
            vb = rng.normal(scale=math.sqrt(t[b] / masses[b]), size=(n, d))
            s = rng.normal(size=(n, d))
            s /= np.linalg.norm(s, axis=1, keepdims=True)
            q = np.sum((va - vb) * s, axis=1)
            new_a, _ = collide_vectors(va, vb, masses[a], masses[b], model.restitution[a][b], s)
            delta = masses[a] / 2 * (np.sum(new_a ** 2, 1) - np.sum(va ** 2, 1))
            values = (model.fractions[b] * model.pair_rate_constant[a][b] * omega
                      * q * (q > 0) * delta)
            total += values.mean()
            variance += values.var() / n
        assert abs(total + d / 2 * zeta[a] * t[a]) < 5 * math.sqrt(variance), (a, total)


# --------------------------------------------------------------------------
# first Sonine approximation for mixtures
# --------------------------------------------------------------------------
BATHS = {"hcs": {}, "white noise": dict(noise=0.7), "OU": dict(friction=0.4, bath_temperature=1.5)}


@pytest.mark.parametrize("d", [1, 2, 3])
def test_mixture_sonine_integrals_against_monte_carlo_integration(d):
    """J_ab[v^2], J_ab[v^4] and their a_2 coefficients for two Maxwellians at unequal
    temperatures, unequal masses, diameters and restitution: sample v_a, v_b and s uniformly
    on the sphere (d = 1: s = +-1), J = x_b n chi sigma_ab^{d-1} Omega_d E[(g.s) Theta
    Delta psi (1, S_2(c_a^2), S_2(c_b^2))]. Within 5 standard errors."""
    model = spheres(dimension=d, restitution=[[0.9, 0.6], [0.6, 0.4]])
    t = np.array([0.7, 1.9])
    masses = np.array(model.masses)
    rng = np.random.default_rng(23 + d)
    n = 400_000
    omega = 2 * math.pi ** (d / 2) / math.gamma(d / 2)
    expected = sonine_mixture_integrals(model, t)
    for a in range(2):
        for b in range(2):
            va = rng.normal(scale=math.sqrt(t[a] / masses[a]), size=(n, d))
            vb = rng.normal(scale=math.sqrt(t[b] / masses[b]), size=(n, d))
            s = rng.normal(size=(n, d))
            s /= np.linalg.norm(s, axis=1, keepdims=True)
            q = np.sum((va - vb) * s, axis=1)
            new_a, _ = collide_vectors(va, vb, masses[a], masses[b], model.restitution[a][b], s)
            weights = (np.ones(n), _sonine_weight(np.sum(va ** 2, 1) * masses[a] / (2 * t[a]), d),
                       _sonine_weight(np.sum(vb ** 2, 1) * masses[b] / (2 * t[b]), d))
            for power, key in ((1, "v2"), (2, "v4")):
                delta = np.sum(new_a ** 2, 1) ** power - np.sum(va ** 2, 1) ** power
                for weight, target in zip(weights, expected[key]):
                    values = (model.fractions[b] * model.pair_rate_constant[a][b] * omega
                              * q * (q > 0) * delta * weight)
                    error = values.std() / math.sqrt(n)
                    assert abs(values.mean() - target[a, b]) < 5 * error, (a, b, key, target)


@pytest.mark.parametrize("d", [1, 2, 3])
@pytest.mark.parametrize("bath", list(BATHS))
def test_identical_species_give_the_one_species_a2(d, bath):
    """Two species with equal masses, diameters and restitution are one species: the a_2 of
    each is van Noije & Ernst's (sonine_a2), at the same temperature with the OU bath."""
    for r in (0.3, 0.8):
        same = Model.hard_spheres(masses=[2.0, 2.0], fractions=[0.4, 0.6], restitution=r,
                                  diameters=[1.5, 1.5], density=0.3, dimension=d,
                                  **BATHS[bath])
        single = one(r, d, **BATHS[bath])
        t = sonine_temperatures(same)
        assert t[0] == pytest.approx(t[1], rel=1e-10)
        assert t == pytest.approx(sonine_temperatures(single)[0], rel=1e-10)
        a2 = sonine_mixture_a2(same)
        assert a2 == pytest.approx([sonine_a2(single, temperature=t[0])] * 2, rel=1e-10)
        assert sonine_mixture_a2(single, t[:1]) == pytest.approx(a2[:1], rel=1e-10)
        zeta = sonine_cooling_rates(same, t, a2)
        assert zeta == pytest.approx([cooling_rates(single, t[:1])[0] * (1 + 3 / 16 * a2[0])] * 2,
                                     rel=1e-12)


@pytest.mark.parametrize("bath", list(BATHS))
def test_splitting_a_species_in_two_changes_nothing(bath):
    """Mechanical equivalence: species 2 of a binary mixture split into two identical species
    (fractions 0.7 = 0.3 + 0.4) gives the same temperatures, a_2 and cooling rates."""
    binary = spheres(**BATHS[bath], restitution=[[0.9, 0.7], [0.7, 0.5]])
    ternary = Model.hard_spheres(masses=[1.0, 3.0, 3.0], fractions=[0.3, 0.3, 0.4],
                                 restitution=[[0.9, 0.7, 0.7], [0.7, 0.5, 0.5],
                                              [0.7, 0.5, 0.5]],
                                 diameters=[1.0, 1.4, 1.4], density=0.2, contact_value=1.3,
                                 **BATHS[bath])
    t2, t3 = sonine_temperatures(binary), sonine_temperatures(ternary)
    assert t3 == pytest.approx([t2[0], t2[1], t2[1]], rel=1e-9)
    a2, a3 = sonine_mixture_a2(binary), sonine_mixture_a2(ternary)
    assert a3 == pytest.approx([a2[0], a2[1], a2[1]], rel=1e-8)
    # the integrals themselves at any temperatures and a_2: the split partner sums back
    t = np.array([0.8, 1.7, 1.7])
    j3, j2 = sonine_mixture_integrals(ternary, t), sonine_mixture_integrals(binary, t[:2])
    for key in ("v2", "v4"):
        for c3, c2 in zip(j3[key], j2[key]):
            assert c3[:, 1] + c3[:, 2] == pytest.approx(c2[[0, 1, 1], 1], rel=1e-13)
    assert sonine_cooling_rates(ternary, t, [0.05, -0.02, -0.02]) == pytest.approx(
        sonine_cooling_rates(binary, t[:2], [0.05, -0.02])[[0, 1, 1]], rel=1e-13)


def test_mixture_sonine_elastic_limit():
    """r = 1: a_2 = 0 and equipartition in the HCS and with the OU bath (white noise has no
    elastic steady state); the collisions conserve energy whatever the temperatures and the
    a_2's, sum_a x_a m_a sum_b J_ab[v^2] = 0."""
    for bath in (BATHS["hcs"], BATHS["OU"]):
        elastic = spheres(restitution=1.0, **bath)
        assert sonine_mixture_a2(elastic) == pytest.approx([0, 0], abs=1e-12)
        t = sonine_temperatures(elastic)
        assert t[0] == pytest.approx(t[1], rel=1e-10)
        assert t == pytest.approx(maxwellian_temperatures(elastic), rel=1e-10)
    elastic = spheres(restitution=1.0)
    for t, a2 in (([1.0, 2.0], [0.1, -0.3]), ([3.0, 0.5], [-0.2, 0.05])):
        zeta = sonine_cooling_rates(elastic, t, a2)
        assert np.dot(elastic.fractions, zeta * np.array(t)) == pytest.approx(0, abs=1e-13)


@pytest.mark.parametrize("bath", list(BATHS))
def test_mixture_sonine_state_solves_its_equations(bath):
    """The returned temperatures and a_2 satisfy the balances they are defined by, and the
    a_2 = 0 parts are the Maxwellian approximation's."""
    model = spheres(**BATHS[bath], dimension=2)
    t = sonine_temperatures(model)
    a2 = sonine_mixture_a2(model)
    assert sonine_mixture_a2(model, t) == pytest.approx(a2, rel=1e-13)
    zeta = sonine_cooling_rates(model, t, a2)
    assert sonine_cooling_rates(model, t, [0, 0]) == pytest.approx(cooling_rates(model, t),
                                                                    rel=1e-13)
    d, masses = 2, np.array(model.masses)
    j = sonine_mixture_integrals(model, t)
    j2 = j["v2"][0].sum(1) + a2 * j["v2"][1].sum(1) + j["v2"][2] @ a2
    j4 = j["v4"][0].sum(1) + a2 * j["v4"][1].sum(1) + j["v4"][2] @ a2
    theta = t / masses
    if bath == "hcs":
        assert zeta[0] == pytest.approx(zeta[1], rel=1e-10)
        assert np.dot(model.fractions, t) == pytest.approx(1, rel=1e-13)
        assert hcs_cooling_rate(model, 1.0) == pytest.approx(zeta[0], rel=1e-10)
        lam = j["v2"][0].sum(1)
    elif bath == "white noise":
        assert zeta * t == pytest.approx(2 * 0.7 / masses, rel=1e-10)
        lam = 0
    else:
        gamma = np.array(model.species_friction)
        assert 2 * gamma * (1.5 - t) == pytest.approx(zeta * t, rel=1e-10)
        lam = 2 * d * gamma * theta
    # the linearised fourth-moment balance (in the HCS lambda a_2 stands for the a_2
    # sum_b J_ab[v^2] of the unlinearised balance, products of a_2's dropped)
    residual = j4 - 2 * (d + 2) * theta * (j2 + lam * a2)
    assert residual == pytest.approx([0, 0], abs=1e-12 * np.abs(j4).max())


def test_sonine_moves_the_hcs_temperature_ratio_little():
    """d = 3, equal diameters, x_1 = 1/2, m_2/m_1 = 4: the first Sonine ratio lies above the
    Maxwellian approximation's by 0.5 - 0.8 % (the DSMC's T1/T2 is 0.4 - 1.2 % above the
    Maxwellian's: tests/test_hard_spheres_simulation.py)."""
    for r, maxwellian, sonine in ((0.9, 0.8645727, 0.8690864), (0.8, 0.7456183, 0.7509879),
                                  (0.5, 0.4833017, 0.4873938)):
        model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=r,
                                   diameters=[1.0, 1.0], density=1.0)
        assert maxwellian_temperature_ratio(model) == pytest.approx(maxwellian, abs=1e-7)
        assert sonine_temperature_ratio(model) == pytest.approx(sonine, abs=1e-7)
    with pytest.raises(ParameterError, match="a2 = "):
        sonine_cooling_rates(spheres(), [1.0, 1.0], [0.1])


@pytest.mark.parametrize("d", [1, 3])
def test_hcs_far_from_equipartition_is_found(d):
    """m_2/m_1 = 100, r = 0.5: T_1/T_2 ~ 0.03, out of reach of a solver started at
    equipartition; the root of zeta_1 - zeta_2 bracketed in T_1/T_2 (brentq) is the same."""
    from scipy.optimize import brentq

    model = Model.hard_spheres(masses=[1.0, 100.0], fractions=[0.5, 0.5], restitution=0.5,
                               diameters=[1.0, 1.0], density=1.0, dimension=d)

    def gap(ratio):
        t = np.array([ratio, 1.0]) / (0.5 * (ratio + 1))
        z = cooling_rates(model, t)
        return z[0] - z[1]

    assert maxwellian_temperature_ratio(model) == pytest.approx(
        brentq(gap, 1e-4, 1.0, xtol=1e-15), rel=1e-9)
    t = sonine_temperatures(model)
    zeta = sonine_cooling_rates(model, t, sonine_mixture_a2(model))
    assert zeta[0] == pytest.approx(zeta[1], rel=1e-10) and t[0] / t[1] < 0.1
