"""The exact (thinning) hard-sphere DSMC: exact checks within k of its own standard errors
(fixed seeds), and the APPROXIMATE theory beside it with the measured deviation stated."""

import math

import numpy as np
import pytest

from granmix.errors import ParameterError
from granmix.model import Model, hemisphere_moment
from granmix.simulation.hard_spheres import (HardSphereSettings, draw_directions,
                                               draw_in_proportion,
                                             simulate_hard_spheres)
from granmix.simulation.rng import seed_states
from granmix.theory.hard_spheres import (collision_frequencies, hcs_cooling_rate,
                            maxwellian_temperature_ratio,
                            maxwellian_temperatures, sonine_a2)

from shared import PAPER

K_SIGMA = 4  # exact checks: within 4 standard errors


def within(estimate, exact, k=K_SIGMA):
    value, error = estimate
    value, error = np.atleast_1d(value), np.atleast_1d(error)
    assert np.all(error > 0), error
    assert np.all(np.abs(value - exact) <= k * error), (value, error, exact)


def speeds_rounded_up(v):
    """The kernel's float32 speed bounds of velocities v (about rest), rounded up."""
    return (np.linalg.norm(v, axis=1) * (1 + 2.0 ** -22)).astype(np.float32)


def one(r, d=3, **bath):
    return Model.hard_spheres(masses=[1.0], restitution=r, diameters=[1.3], density=0.4,
                              contact_value=1.5, dimension=d, **bath)


def test_bad_input():
    with pytest.raises(ParameterError, match="hard-sphere kernel"):
        simulate_hard_spheres(PAPER, HardSphereSettings())
    with pytest.raises(ParameterError, match="fewer snapshots"):
        HardSphereSettings(run=5, sample_every=1, batches=10)
    with pytest.raises(ParameterError, match="at least 2 particles"):
        simulate_hard_spheres(Model.hard_spheres(masses=[1, 1], fractions=[0.99, 0.01],
                                                 restitution=1, diameters=[1, 1], density=1),
                              HardSphereSettings(n_particles=100))


def test_the_first_particle_is_drawn_in_proportion_to_its_bound():
    """The candidate's i: P(k) = w_k / sum(w) (weights from 1e-3 to 3, float32 as the
    kernel's bounds, one of them the largest exactly); a chi-square test of 1e6 draws
    over 40 weights, fixed seed (the statistic's 99.9 % point for 39 degrees is 72.1)."""
    w = np.geomspace(1e-3, 3.0, 40).astype(np.float32)[np.random.default_rng(3).permutation(40)]
    draws = draw_in_proportion(w, 1_000_000, seed_states(11, 1)[0])
    observed = np.bincount(draws, minlength=len(w))
    expected = len(draws) * w.astype(float) / w.astype(float).sum()
    chi2 = float(np.sum((observed - expected) ** 2 / expected))
    assert chi2 < 72.1, chi2
    # a wrong law (uniform, or in proportion to w^2) is far outside
    assert np.sum((observed - len(draws) / 40) ** 2 / (len(draws) / 40)) > 1e4


@pytest.mark.parametrize("d", [1, 2, 3])
def test_directions_follow_the_collision_law(d):
    """s has density (g.s) Theta(g.s) dOmega: <(g^.s)^k> = A_{k+1}/A_1 (hemisphere moments)."""
    g = np.array([0.3, -1.2, 0.7][:d])
    s = draw_directions(g, 200_000, seed_states(5, 1)[0])
    assert np.allclose(np.linalg.norm(s, axis=1), 1, atol=1e-14)
    cos = s @ (g / np.linalg.norm(g))
    assert cos.min() > 0
    for k in (1, 2):
        exact = hemisphere_moment(d, k + 1) / hemisphere_moment(d, 1)
        values = cos ** k
        assert abs(values.mean() - exact) <= 5 * values.std() / math.sqrt(len(values)) + 1e-15
    if d > 1:  # isotropic about g: the mean is along g
        mean = s.mean(axis=0)
        perpendicular = mean - (mean @ g) / (g @ g) * g
        assert np.linalg.norm(perpendicular) < 5 / math.sqrt(len(s))


@pytest.mark.parametrize("d", [1, 2, 3])
def test_elastic_gas_collision_frequency_and_maxwellian(d):
    """Elastic, no bath: energy conserved, Maxwellian, and one particle collides
    (N-1)/N n chi sigma^{d-1} 2 pi^{(d-1)/2}/Gamma(d/2) sqrt(T'/m) times per unit time
    (d = 3: 4 n chi sigma^2 sqrt(pi T'/m)), T' = N T/(N - 1) the temperature of the
    relative velocities (T = 2E/(N d) about the fixed centre of mass counts N d degrees
    of freedom where there are (N - 1) d); the result reports nu / (n chi sqrt T)."""
    n = 2000
    result = simulate_hard_spheres(one(1.0, d), HardSphereSettings(
        n_particles=n, equilibrate=5, run=100, sample_every=1, batches=20, seed=11))
    exact = (math.sqrt((n - 1) / n) * 1.3 ** (d - 1) * 2 * math.pi ** ((d - 1) / 2)
             / math.gamma(d / 2))
    within(result.collision_frequency, exact)
    if d > 1:  # in d = 1 equal-mass elastic collisions only exchange velocities
        within(result.sonine_a2, 0.0)
    assert result.violations == 0 and result.violation_rate == 0
    assert result.cooling_rate[0] == 0  # no loss at all when elastic
    assert 0.1 < result.acceptance < 1


def test_elastic_mixture_with_ou_bath_is_maxwellian_at_the_bath_temperature():
    """Exact: elastic hard spheres in an OU bath relax to Maxwellians at T_b, every species."""
    model = Model.hard_spheres(masses=[1.0, 3.0], fractions=[0.4, 0.6], restitution=1.0,
                               diameters=[1.0, 1.5], density=0.5, friction=0.3,
                               bath_temperature=2.0, dimension=2)
    # started at T_b: from T = 1 the bath needs ~3 of the 10 collisions per particle of
    # equilibration per e-fold (rate 2 sum_a x_a Gamma_a = 0.36), and the leftover transient
    # (about 1.7 % of T over the run) is not what this test measures
    result = simulate_hard_spheres(model, HardSphereSettings(
        n_particles=2000, equilibrate=10, run=150, sample_every=1, batches=20, seed=3,
        initial_temperature=2.0))
    within(result.temperatures, [2.0, 2.0])
    within(result.temperature_ratio, 1.0)
    within(result.sonine_a2, [0.0, 0.0])
    assert result.violation_rate < 1e-3  # counted; the bath's noise can exceed the bound


def test_violations_are_counted_and_the_bound_grows():
    """Bounds capped below the speeds (bound_factor < 1: at half the species' largest speed
    at every snapshot) are violated; a particle's bound is restored when it is brought up
    to date. The bounds are per particle, so about a tenth of the collisions of a chunk
    meet a fast particle not yet restored (0.096 measured)."""
    result = simulate_hard_spheres(one(0.9), HardSphereSettings(
        n_particles=1000, equilibrate=2, run=20, sample_every=1, batches=10, seed=4,
        bound_factor=0.5))
    assert result.violations > 0 and 0 < result.violation_rate < 0.2
    assert result.extra["bound_speed"][0] > 0


def test_free_cooling_is_scaled_and_keeps_the_physical_time():
    result = simulate_hard_spheres(one(0.8), HardSphereSettings(
        n_particles=1000, equilibrate=5, run=40, sample_every=1, batches=10, seed=6))
    assert result.temperatures[0][0] == 1.0  # T_a / T
    assert result.log_scale > 1  # v_sim = e^{log_scale} v_physical: the gas has cooled a lot
    # Haff: the physical time to the accumulated cooling, t ~ (2 / zeta0) (e^{log_scale} - 1)
    zeta0 = hcs_cooling_rate(one(0.8), 1.0)
    haff = 2 / zeta0 * (math.exp(result.log_scale) - 1)
    assert result.physical_time == pytest.approx(haff, rel=0.1)
    assert result.log_physical_time == pytest.approx(math.log(result.physical_time), rel=1e-12)


def test_a_long_free_cooling_run_keeps_its_time_and_scale_past_the_float64_range():
    """At r = 0.2 the gas cools by e^{-2 log_scale} with log_scale past ln(1.8e308) = 709.8
    in 5000 collisions per particle (0.17 each): the scale and the physical time are kept
    as logarithms (no overflow, no warning), and Haff's t ~ (2 / zeta0) e^{log_scale} holds
    in logarithms."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = simulate_hard_spheres(one(0.2), HardSphereSettings(
            n_particles=60, equilibrate=5, run=5000, sample_every=20, batches=10, seed=6))
    assert result.log_scale > 750
    assert result.physical_time == math.inf  # beyond float64; its logarithm is finite
    zeta0 = hcs_cooling_rate(one(0.2), 1.0)
    haff = math.log(2 / zeta0) + result.log_scale
    assert result.log_physical_time == pytest.approx(haff, abs=0.2)
    assert math.isfinite(result.temperatures[0][0]) and math.isfinite(result.sonine_a2[0][0])


# --------------------------------------------------------------------------
# the APPROXIMATE theory beside the simulation (measured deviations stated)
# --------------------------------------------------------------------------
def unit(r, d=3, **bath):
    """One species with m = sigma = n = chi = 1 (the reduced units of the measurements below)."""
    return Model.hard_spheres(masses=[1.0], restitution=r, diameters=[1.0], density=1.0,
                              dimension=d, **bath)


LONG = dict(n_particles=20_000, equilibrate=20, run=400, sample_every=1, batches=40)


@pytest.mark.slow
def test_one_species_hcs_against_the_first_sonine_approximation():
    """d = 3, r = 0.9, N = 20000, 400 collisions per particle, seed 1. Measured:
    a_2 = -0.01590 +- 0.00044 against van Noije & Ernst's -0.01456 (seeds 1-4: -0.01578
    +- 0.00026 from their scatter, so the linearised first Sonine approximation is
    0.0012 +- 0.0003, 8 %, too high; a single run's a_2 scatters by 0.0001-0.0007 between
    seeds); the cooling rate zeta / (n sigma^2 sqrt(T/m)) = 0.44729 +- 0.00031 against
    0.44780 with the a_2 correction (-1.6 standard errors; 0.44902 without it, -5.6); the
    collision frequency nu / (n sigma^2 sqrt(T/m)) = 7.1002 +- 0.0042 against
    4 sqrt(pi) (1 - a_2/16) sqrt((N-1)/N) = 7.0961 with the theory's a_2 (+1.0 standard
    errors). The kernel before the second random stream gave a_2 = -0.01610 +- 0.00045
    (seeds 1-4: -0.01595 +- 0.00011), zeta 0.44735 +- 0.00024 and nu 7.0954 +- 0.0031.
    No violations (without a bath a particle's speed changes only in collisions, which the
    bound sees)."""
    model = unit(0.9)
    result = simulate_hard_spheres(model, HardSphereSettings(**LONG, seed=1))
    theory_a2 = sonine_a2(model)
    a2, error = result.sonine_a2[0][0], result.sonine_a2[1][0]
    assert 0 < theory_a2 - a2 < 0.003, (a2, error, theory_a2)  # the approximation's error
    within(result.cooling_rate, hcs_cooling_rate(model, 1.0))
    n = LONG["n_particles"]
    nu = 4 * math.sqrt(math.pi) * (1 - theory_a2 / 16) * math.sqrt((n - 1) / n)  # as above
    within(result.collision_frequency, nu)
    assert result.violations == 0


@pytest.mark.slow
@pytest.mark.parametrize("r, mass_ratio, measured", [
    (0.9, 4.0, (0.86798, 0.00081)), (0.8, 4.0, (0.75460, 0.00093)),
    (0.8, 10.0, (0.48992, 0.00054)), (0.5, 4.0, (0.48718, 0.00056))])
def test_binary_hcs_temperature_ratio_against_garzo_dufty(r, mass_ratio, measured):
    """d = 3, equal diameters, x_1 = 1/2, N = 20000, 400 collisions per particle, seed 2.
    Measured T1/T2 (``measured``) against the Maxwellian approximation: r = 0.9, m2/m1 = 4:
    0.86798 +- 0.00081 vs 0.86457 (+0.39 %); r = 0.8: 0.75460 +- 0.00093 vs 0.74562
    (+1.20 %); r = 0.8, m2/m1 = 10: 0.48992 +- 0.00054 vs 0.48575 (+0.86 %); r = 0.5:
    0.48718 +- 0.00056 vs 0.48330 (+0.80 %) (the kernel before the second random stream
    gave 0.87056, 0.75351, 0.49030, 0.48682, all within 2.2 combined errors; 96 seeds of
    N = 5000, 200 collisions per particle, at r = 0.8, m2/m1 = 4 give 0.7522 +- 0.0003 from
    their scatter, a deviation of 0.88 +- 0.04 %). The approximation is low by 0.4-1.2 % in
    all four (Montanero & Garzo 2002 found a few per cent), within 3 of the run's errors of
    1 % or less, and by 4-10 standard errors: it is an approximation, not the truth."""
    model = Model.hard_spheres(masses=[1.0, mass_ratio], fractions=[0.5, 0.5], restitution=r,
                               diameters=[1.0, 1.0], density=1.0)
    result = simulate_hard_spheres(model, HardSphereSettings(**LONG, seed=2))
    theory = maxwellian_temperature_ratio(model)
    ratio, error = result.temperature_ratio
    assert ratio == pytest.approx(measured[0], abs=1e-5) and error == pytest.approx(
        measured[1], rel=0.02)  # the numbers above are this run's
    assert 3 * error < ratio - theory < 0.01 * theory + 3 * error, (ratio, error, theory)


@pytest.mark.slow
def test_white_noise_one_species_against_the_first_sonine_approximation():
    """d = 2, r = 0.7, white noise: a_2 against van Noije & Ernst's white-noise form and
    T against the Maxwellian approximation's (deviations stated in the asserts)."""
    model = unit(0.7, 2, noise=1.0)
    result = simulate_hard_spheres(model, HardSphereSettings(**{**LONG, "run": 300,
                                                               "batches": 30}, seed=3))
    theory_a2 = sonine_a2(model)
    a2, error = result.sonine_a2[0][0], result.sonine_a2[1][0]
    assert abs(a2 - theory_a2) < 0.005 + 2 * error, (a2, error, theory_a2)
    t_theory = maxwellian_temperatures(model)[0]
    t, t_error = result.temperatures[0][0], result.temperatures[1][0]
    assert abs(t / t_theory - 1) < 0.02 + 2 * t_error / t_theory, (t, t_error, t_theory)


@pytest.mark.slow
def test_bound_violations_leave_no_measurable_bias(monkeypatch):
    """OU bath, d = 3, r = 0.8: bounds with a bath margin of 1 standard deviation instead
    of 6 are violated (about 1e-2 per collision, each counted; a violated particle's bound
    is restored when it is brought up to date), yet T and a_2 agree with the default run
    within 4 combined standard errors; the default bound is never violated here (the rate
    is reported)."""
    import granmix.simulation.hard_spheres as hs

    model = unit(0.8, friction=1.0, bath_temperature=1.0)
    settings = dict(n_particles=10_000, equilibrate=10, run=200, sample_every=1, batches=20)
    exact = simulate_hard_spheres(model, HardSphereSettings(**settings, seed=7))
    kernel = hs.run_events
    # the margin (the kernel's 20th argument) at 1 standard deviation
    monkeypatch.setattr(hs, "run_events", lambda *args: kernel(*args[:19], 1.0, *args[20:]))
    forced = simulate_hard_spheres(model, HardSphereSettings(**settings, seed=8))
    assert exact.violations == 0 and forced.violation_rate > 1e-3
    for name in ("temperatures", "sonine_a2"):
        (v1, e1), (v2, e2) = getattr(exact, name), getattr(forced, name)
        assert np.all(np.abs(v1 - v2) <= 4 * np.hypot(e1, e2)), (name, v1, e1, v2, e2,
                                                                  forced.violation_rate)


def test_elastic_mixture_collision_frequency_per_species_pair_class():
    """Elastic binary mixture, unequal masses and diameters, no bath: equilibrium at T = 1,
    so the mean collision frequency per particle is exactly
    sum_a (N_a/N) sum_b (N_b - delta_ab)/N_b nu_ab(T') (a system of N counts N_b - 1 like
    partners), T' = N/(N - 1) (about the fixed centre of mass the relative velocities have
    the variances T'(1/m_a + 1/m_b) of the ensemble whose 2E/(N d) is T = 1); reported as
    nu / (n chi sqrt T)."""
    model = Model.hard_spheres(masses=[1.0, 3.0], fractions=[0.3, 0.7], restitution=1.0,
                               diameters=[1.0, 1.5], density=0.5, contact_value=1.2)
    n = 2000
    result = simulate_hard_spheres(model, HardSphereSettings(
        n_particles=n, equilibrate=5, run=100, sample_every=1, batches=20, seed=12))
    counts = np.array([600, 1400])
    nu = collision_frequencies(model, [1.0, 1.0]) * (counts[None, :] - np.eye(2)) / counts[None, :]
    exact = float(np.dot(counts / n, nu.sum(axis=1))) / (0.5 * 1.2) * math.sqrt(n / (n - 1))
    within(result.collision_frequency, exact)


@pytest.mark.slow
def test_elastic_mixture_equipartition_over_seeds():
    """The elastic mixture above (N = 2000, 400 collisions per particle) in 8 seeds:
    T_1 / T = 1.0010 +- 0.0010 (error from the seeds' scatter), equipartition. These 8
    seeds scatter 0.99 times as much as the runs' own batch-means errors (the worst, seed
    102, at +1.4 errors); 16 more (108-123) scatter 0.97 times as much, T_1 / T = 1.0001 +-
    0.0007 (worst seed 120 at -2.2 errors): the batch errors hold, and the batch length
    (5, 20, 80 batches) does not change them (the kernel before the second random stream
    gave 1.0004 +- 0.0015, scatter 1.8 times, seed 105 at -3.3 errors)."""
    model = Model.hard_spheres(masses=[1.0, 3.0], fractions=[0.3, 0.7], restitution=1.0,
                               diameters=[1.0, 1.5], density=0.5, contact_value=1.2)
    values = np.array([simulate_hard_spheres(model, HardSphereSettings(
        n_particles=2000, equilibrate=20, run=400, sample_every=1, batches=20,
        seed=seed)).temperatures[0][0] for seed in range(100, 108)])
    within((values.mean(), values.std(ddof=1) / math.sqrt(len(values))), 1.0)


def test_the_kernel_conserves_momentum_and_books_the_exact_energy_loss():
    """Free cooling, unequal masses: total momentum stays (to rounding) and the energy the
    kernel keeps by subtracting (1 - r^2) mu (g.s)^2 / 2 per collision equals the energy
    recomputed from the velocities."""
    from granmix.simulation.hard_spheres import BATH_MARGIN, packed_state, run_events

    masses = np.array([1.0, 2.5])
    counts = np.array([30, 20])
    bounds = np.array([0, 30, 50], dtype=np.int64)
    r = np.array([[0.7, 0.5], [0.5, 0.9]])
    ma, mb = masses[:, None], masses[None, :]
    partner_w = (1 + r) * mb / (ma + mb)
    loss = (1 - r * r) * ma * mb / (ma + mb) / 2
    rng = np.random.default_rng(1)
    v = rng.normal(size=(50, 3))
    particle_mass = np.repeat(masses, counts)
    energy = lambda: 0.5 * float(np.sum(particle_mass * np.sum(v ** 2, axis=1)))
    momentum = particle_mass @ v
    pairs = np.outer(counts, counts).astype(float)
    np.fill_diagonal(pairs, counts * (counts - 1) / 2.0)
    bound_speed = np.array([np.linalg.norm(v[:30], axis=1).max(),
                            np.linalg.norm(v[30:], axis=1).max()])
    cooling = np.array([energy(), 0.0, 0.0, 0.0])
    counters = np.zeros(3, dtype=np.int64)
    zeros = np.zeros(2)
    state = packed_state(v, np.zeros(50))
    w = speeds_rounded_up(v)
    done = run_events(state, w, bounds, partner_w, loss, np.full((2, 2), 0.01),
                      zeros, zeros, zeros, False, np.zeros(3), bound_speed,
                      seed_states(9, 2), np.zeros(1), counters, cooling, np.inf, 300, 1.0,
                      BATH_MARGIN, True)
    v = state[:, :3]
    assert done == 300 == counters[1] and counters[2] == 0  # 12 per particle: no refresh needed
    assert np.allclose(particle_mass @ v, momentum, atol=1e-12)
    assert cooling[0] == pytest.approx(energy(), rel=1e-11)
    assert energy() < 0.5 * float(np.sum(particle_mass * 3))  # it has cooled


def test_the_bath_margin_violations_are_counted_and_leave_no_measurable_bias(monkeypatch):
    """OU bath, d = 3, r = 0.8: the particles' bounds carry a margin for the bath's noise
    between updates (7 standard deviations by default: no violation in these 1e5
    collisions). A margin of 1 standard deviation is violated (about 1e-2 per collision,
    each counted), yet T and a_2 agree with the default run within 4 combined errors."""
    import granmix.simulation.hard_spheres as hs

    model = unit(0.8, friction=1.0, bath_temperature=1.0)
    settings = dict(n_particles=2000, equilibrate=10, run=100, sample_every=1, batches=20)
    exact = simulate_hard_spheres(model, HardSphereSettings(**settings, seed=7))
    kernel = hs.run_events
    # the margin (the kernel's 20th argument) at 1 standard deviation
    monkeypatch.setattr(hs, "run_events", lambda *args: kernel(*args[:19], 1.0, *args[20:]))
    forced = simulate_hard_spheres(model, HardSphereSettings(**settings, seed=8))
    assert exact.violations == 0 and 1e-3 < forced.violation_rate < 0.05
    assert forced.acceptance > exact.acceptance  # the tighter (wrong) bound
    for name in ("temperatures", "sonine_a2"):
        (v1, e1), (v2, e2) = getattr(exact, name), getattr(forced, name)
        assert np.all(np.abs(v1 - v2) <= 4 * np.hypot(e1, e2)), (name, v1, e1, v2, e2)


def test_same_seed_same_numbers():
    model = Model.hard_spheres(masses=[1.0, 2.0], fractions=[0.5, 0.5], restitution=0.8,
                               diameters=[1.0, 1.2], density=1.0, friction=0.5,
                               bath_temperature=1.0)
    settings = HardSphereSettings(n_particles=500, equilibrate=2, run=10, batches=5, seed=9)
    first, second = (simulate_hard_spheres(model, settings) for _ in range(2))
    assert np.array_equal(first.temperatures, second.temperatures)
    assert (first.candidates, first.collisions) == (second.candidates, second.collisions)


@pytest.mark.parametrize("d, species, bath", [(3, 2, "ou"), (2, 2, "none"), (1, 1, "white"),
                                              (3, 1, "none")])
def test_choosing_the_next_candidate_ahead_changes_no_number(d, species, bath):
    """The kernel chooses each candidate while the one before is done and, when that
    one's new bounds would have changed the choice, chooses it again: the numbers are
    bit for bit those of choosing after. In a few particles the choices meet the
    changed bounds often, so every way of choosing again is exercised; the runs end
    both at a collision count and at a time."""
    from granmix.simulation.hard_spheres import packed_state, run_events

    n = 12 if species == 2 else 7
    bounds = np.array([0, 5, 12] if species == 2 else [0, n], dtype=np.int64)
    masses = np.array([1.0, 3.0][:species])
    r = np.array([[0.7, 0.5], [0.5, 0.9]])[:species, :species]
    ma, mb = masses[:, None], masses[None, :]
    partner_w = (1 + r) * mb / (ma + mb)
    loss = (1 - r * r) * ma * mb / (ma + mb) / 2
    friction = np.full(species, 0.7 if bath == "ou" else 0.0)
    noise = np.full(species, 0.0 if bath == "none" else 0.4) / masses
    stat_var = noise / friction if bath == "ou" else np.zeros(species)
    particle_mass = np.repeat(masses, np.diff(bounds))
    v = np.random.default_rng(d).normal(size=(n, d))
    v -= particle_mass @ v / particle_mass.sum()  # the frame (rest) is the centre of mass
    outcomes = []
    for lookahead in (True, False):
        state = packed_state(v, np.zeros(n))
        w = speeds_rounded_up(v)
        rng = seed_states(3, 2)
        clock, counters = np.zeros(1), np.zeros(3, dtype=np.int64)
        cooling = np.array([0.5 * float(particle_mass @ np.sum(v * v, axis=1)), 0, 0, 0])
        bound_speed = np.zeros(species)
        for t_end, count in ((np.inf, 400), (clock[0] + 5.0, 10 ** 9), (np.inf, 333)):
            run_events(state, w, bounds, partner_w, loss, np.full((species, species), 0.2),
                       friction, stat_var, noise, bath == "ou", np.zeros(d), bound_speed, rng,
                       clock, counters, cooling, t_end if np.isinf(t_end) else clock[0] + 5.0,
                       count, 1.0, 6.0, lookahead)
        outcomes.append((state.copy(), w.copy(), rng.copy(), clock.copy(), counters.copy(),
                         cooling.copy(), bound_speed.copy()))
    assert outcomes[0][4][1] > 700  # collisions done
    for ahead, after in zip(*outcomes):
        np.testing.assert_array_equal(ahead, after)


def test_a_long_free_cooling_run_keeps_its_centre_of_mass_at_rest():
    """Every chunk rescales the velocities about the frame, so a frame off the centre of
    mass (which the collisions keep only to rounding) would see the offset multiplied
    at every chunk: some 1e10 times in these 800 chunks of 10 particles at r = 0.8. The frame follows the centre of mass, which stays at rest, and the
    cooling rate stays that of a cooling state (10 particles cool about 3 % faster
    than the N -> infinity theory: N = 10 has its own state)."""
    from granmix.simulation.hard_spheres import HardSphereRun

    model = unit(0.8)
    run = HardSphereRun(model, HardSphereSettings(n_particles=10, equilibrate=800, run=40,
                                                  sample_every=1, batches=4, seed=4))
    result = run.drive()
    centre = run.st.particle_mass @ run.v / run.st.particle_mass.sum()
    assert np.linalg.norm(centre) < 1e-12, centre
    assert 0.8 < result.cooling_rate[0] / hcs_cooling_rate(model, 1.0) < 1.25


def test_a_run_warns_where_it_did_not_measure_a_stationary_state():
    """What the run itself can tell: a stationary driven gas warns of nothing and counts the
    collisions it measured (close to those asked for: its snapshots are spaced by the rate
    of the equilibration's last quarter); a nearly elastic gas in white noise, which relaxes
    over ~ 100 collisions per particle, measured with the default 20 of equilibration warns
    that its collision rate moved and its batches are shorter than its relaxation (from the
    snapshots' lag-1 correlation); in a weak bath the
    centre of mass's share of a cold heavy species' T_a (a finite-N effect) warns; and an
    elastic gas in white noise, which has no stationary state, is refused."""
    import warnings

    from granmix.errors import NoStationaryStateError

    settings = HardSphereSettings(n_particles=2000, seed=3)
    steady = (Model.hard_spheres(masses=[1, 4], fractions=[0.5, 0.5], restitution=0.8,
                                 diameters=[1, 1], density=1, friction=1, bath_temperature=1),
              # from T = 1 up to its stationary T within the equilibration: the rate
              # over all of it spaced the snapshots for 228 collisions per particle
              Model.hard_spheres(masses=[1], fractions=[1], restitution=0.9, diameters=[1],
                                 density=1, friction=0, noise=1, dimension=2))
    for model, quiet in zip(steady, (True, False)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = simulate_hard_spheres(model, settings)
        messages = [str(w.message) for w in caught]
        # the second's T relaxes over 5 collisions per particle (a lag-1 correlation of
        # 0.82 between snapshots), and its batches of 10 are only twice that: said, rightly
        assert messages == [] if quiet else all("batch length 10 is shorter" in m
                                                for m in messages), messages
        assert abs(result.extra["run_collisions"] / 200 - 1) < 0.05
        assert result.extra["run_collisions"] == 2 * result.collisions / 2000

    nearly_elastic = Model.hard_spheres(masses=[1], fractions=[1], restitution=0.99,
                                        diameters=[1], density=1, friction=0, noise=1)
    with pytest.warns(UserWarning) as caught:
        simulate_hard_spheres(nearly_elastic, settings)
    messages = " | ".join(str(w.message) for w in caught)
    assert "the collision rate changed" in messages and "t_equilibrate longer" in messages
    assert "is shorter than the relaxation time" in messages

    weak_bath = Model.hard_spheres(masses=[1, 4], fractions=[0.5, 0.5], restitution=0.5,
                                   diameters=[1, 1], density=1, friction=0.01,
                                   bath_temperature=1)
    with pytest.warns(UserWarning, match="the centre of mass carries about 2 % of species 2"):
        simulate_hard_spheres(weak_bath, settings)

    heating = Model.hard_spheres(masses=[1], fractions=[1], restitution=1, diameters=[1],
                                 density=1, friction=0, noise=1)
    with pytest.raises(NoStationaryStateError, match="no stationary state"):
        simulate_hard_spheres(heating, settings)
