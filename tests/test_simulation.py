"""Tests of the Monte Carlo engine against the exact theory and exact identities.

Statistical tests use fixed seeds and compare within K_SIGMA of the run's
own standard errors (delete-one-batch jackknife over 20 batches per replica).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings as hypothesis_settings, strategies as st
from scipy.optimize import curve_fit

from granmix import Bath, Mixture, Model
from granmix.errors import ConfigError, ParameterError
from granmix.model import species_counts
from granmix.simulation import Run, SimulationSettings, simulate
from granmix.simulation import kernels, probes
from granmix.simulation.probes import draw_normals, draw_pairs, draw_raw, expm1_array, ou_pair_array
from granmix.simulation.rng import seed_states
from granmix.theory import relaxation_time, stationary_moments, temperature_ratio, temperatures
from granmix.theory import sonine_coefficients as theory_sonine

from shared import ou_gamma_dt

K_SIGMA = 4.0

MIXTURES = {
    # the paper's mixture: unequal masses
    "paper": Model.binary(m1=1.0, m2=0.5, p=0.5, r=0.5, friction=0.005,
                          bath_temperature=1.0, tau_c=25.0),
    # asymmetric restitution, p != 1/2, heavier second species
    "asymmetric": Model.binary(m1=1.0, m2=2.0, p=0.3, r11=0.9, r22=0.4, r12=0.6,
                               friction=0.02, bath_temperature=1.0, tau_c=1.0),
    # white-noise driving (Gamma = 0), binary
    "white-noise-binary": Model.binary(m1=1.0, m2=0.5, p=0.7, r=0.6, friction=0.0,
                                       noise=0.01, tau_c=1.0),
    # the paper's one-species white-noise run: T = 16/15
    "white-noise-one": Model.one_species(r=0.5, friction=0.0, noise=0.0008, tau_c=250.0),
}


def _run(model, **kw):
    tau = relaxation_time(model)
    options = dict(n_particles=4000, t_run=200 * tau, seed=11)
    options.update(kw)
    return simulate(model, SimulationSettings(**options), relaxation_time=tau)


@pytest.mark.parametrize("name", sorted(MIXTURES))
def test_exact_scheme_matches_theory(name):
    """T_a, mu_4^a and a_2^a of scheme `exact` within 4 sigma of the exact theory."""
    model = MIXTURES[name]
    ds = _run(model)
    theory = stationary_moments(model, 4)
    t_theory = temperatures(model)
    a2_theory = [theory_sonine(list(row), 2)[2] for row in stationary_moments(model, 4)]
    for a in range(model.n_species):
        for what, value, error, expected in (
            ("T", ds.temperature[a], ds.temperature_error[a], t_theory[a]),
            ("mu_4", ds.moment.sel(order=4)[a], ds.moment_error.sel(order=4)[a], theory[a, 4]),
            ("a_2", ds.sonine.sel(sonine_order=2)[a], ds.sonine_error.sel(sonine_order=2)[a],
             a2_theory[a]),
        ):
            value, error = float(value), float(error)
            assert error > 0
            assert abs(value - expected) < K_SIGMA * error, (
                f"{name} species {a + 1} {what}: {value} +- {error} vs theory {expected}"
            )
    if model.n_species == 2:
        ratio, error = float(ds.temperature_ratio), float(ds.temperature_ratio_error)
        assert abs(ratio - temperature_ratio(model)) < K_SIGMA * error


def test_errors_are_honest_not_tiny():
    """The error bar is not so large that the test above could not fail."""
    model = MIXTURES["paper"]
    ds = _run(model)
    relative = ds.temperature_error.values / ds.temperature.values
    assert np.all(relative < 0.01)
    # a 2 % error in T would be seen at more than 4 sigma
    assert np.all(0.02 > K_SIGMA * relative)


def test_one_species_second_moment_formula():
    """mu_2 = D_1 / (Gamma_1 + gamma (1 - gamma) / tau_c), gamma = (1 - r)/2 (no theory import)."""
    model = Model.one_species(r=0.3, friction=0.1, noise=0.2, tau_c=2.0)
    ds = _run(model)
    gamma = (1 - 0.3) / 2
    expected = 0.2 / (0.1 + gamma * (1 - gamma) / 2.0)
    value, error = float(ds.moment.sel(order=2)[0]), float(ds.moment_error.sel(order=2)[0])
    assert abs(value - expected) < K_SIGMA * error


# --------------------------------------------------------------------------
# the paper scheme's time-step bias
# --------------------------------------------------------------------------
def _split_step_mu2(r, friction, bath_temperature, tau_c, n, dt):
    """Exact stationary E[mean v^2] of the paper scheme for one species (snapshot after collisions).

    With a = e^{-2 Gamma dt}, b = T_b (1 - a) the OU step maps the variance
    about the mean s -> a s + b (1 - 1/N) and the squared mean q -> a q + b / N;
    one collision of a uniformly random pair maps s -> lambda s,
    lambda = 1 - 4 g (1 - g) / (N - 1), g = (1 - r)/2, and leaves q alone;
    n = floor(x) + Bernoulli(x - floor(x)) pairs per step, x = N dt / (2 tau_c).
    So s* = Lambda b (1 - 1/N) / (1 - Lambda a), Lambda = E[lambda^n], and
    q* = b / (N (1 - a)). Expanding in dt: relative bias -g (1 - g) dt / tau_c + O(dt^2).
    """
    g = (1 - r) / 2
    a = math.exp(-2 * friction * dt)
    b = bath_temperature * (1 - a)
    lam = 1 - 4 * g * (1 - g) / (n - 1)
    x = n * dt / (2 * tau_c)
    whole = math.floor(x)
    big_lambda = lam**whole * (1 - (x - whole) + (x - whole) * lam)
    return big_lambda * b * (1 - 1 / n) / (1 - big_lambda * a) + b / (n * (1 - a))


def test_paper_scheme_bias_is_first_order_in_dt():
    """The measured mu_2(dt) follows the exact split-step value, whose bias is O(dt)."""
    r, friction, t_b, tau_c, n = 0.0, 0.25, 1.0, 1.0, 2000
    model = Model.one_species(r=r, friction=friction, bath_temperature=t_b, tau_c=tau_c)
    dts = [0.4, 0.2, 0.1, 0.05]
    continuum = _split_step_mu2(r, friction, t_b, tau_c, n, 1e-9)
    values, errors = [], []
    for dt in dts:
        settings = SimulationSettings(n_particles=n, scheme="paper", dt=dt, t_equilibrate=10.0,
                                      t_run=1000.0, sample_every=dt, seed=5)
        if dt > 0.1 * tau_c:
            with pytest.warns(UserWarning, match="biased"):
                ds = simulate(model, settings)
        else:
            ds = simulate(model, settings)
        value, error = float(ds.moment.sel(order=2)[0]), float(ds.moment_error.sel(order=2)[0])
        expected = _split_step_mu2(r, friction, t_b, tau_c, n, dt)
        assert abs(value - expected) < K_SIGMA * error, (dt, value, error, expected)
        values.append(value)
        errors.append(error)
    bias = continuum - np.array(values)
    errors = np.array(errors)
    # claimed rate: bias / mu_2 = g (1 - g) dt / tau_c + O(dt^2); the log-log slope
    # between the two largest steps (where the bias is far above the noise)
    slope = math.log(bias[0] / bias[1]) / math.log(dts[0] / dts[1])
    slope_error = math.hypot(errors[0] / bias[0], errors[1] / bias[1]) / math.log(2)
    predicted = [continuum - _split_step_mu2(r, friction, t_b, tau_c, n, dt) for dt in dts[:2]]
    predicted_slope = math.log(predicted[0] / predicted[1]) / math.log(2)
    assert abs(predicted_slope - 1) < 0.2  # first order, with an O(dt) correction
    assert abs(slope - predicted_slope) < K_SIGMA * slope_error
    # the leading coefficient: bias / dt -> g (1 - g) mu_2 / tau_c
    g = (1 - r) / 2
    leading = g * (1 - g) * continuum / tau_c
    limit = predicted[1] / dts[1]
    assert abs(limit - leading) / leading < 0.25
    assert abs(bias[-1] / dts[-1] - leading) < K_SIGMA * errors[-1] / dts[-1] + 0.15 * leading


def test_paper_scheme_white_noise_runs():
    """Gamma = 0 in the paper scheme: v += sqrt(2 D dt) W, stationary close to theory."""
    model = MIXTURES["white-noise-one"]
    ds = simulate(model, SimulationSettings(n_particles=2000, scheme="paper", dt=2.5,
                                            t_run=100_000.0, seed=2),
                  relaxation_time=relaxation_time(model))
    # dt / tau_c = 0.01: bias ~ g (1 - g) dt / tau_c = 0.2 %
    expected = temperatures(model)[0] * (1 - 0.1875 * 2.5 / 250)
    value, error = float(ds.temperature[0]), float(ds.temperature_error[0])
    assert abs(value - expected) < K_SIGMA * error + 0.001 * expected


# --------------------------------------------------------------------------
# the kernel's collision: exact invariants
# --------------------------------------------------------------------------
@hypothesis_settings(max_examples=300, deadline=None)
@given(
    v_i=st.floats(-1e3, 1e3), v_j=st.floats(-1e3, 1e3),
    m_a=st.floats(1e-3, 1e3), m_b=st.floats(1e-3, 1e3), r=st.floats(0, 1),
)
def test_kernel_collision_conserves_momentum_and_loses_exact_energy(v_i, v_j, m_a, m_b, r):
    model = Model.binary(m1=m_a, m2=m_b, p=0.5, r=r, friction=1.0, noise=1.0, tau_c=1.0)
    w = np.array(model.partner_weight)  # = 1 - own_weight, as the driver passes it
    assert np.allclose(w, 1 - np.array(model.own_weight), atol=1e-15)
    new_i, new_j = kernels.collide_pair(v_i, v_j, w[0, 1], w[1, 0])
    scale_p = m_a * abs(v_i) + m_b * abs(v_j) + 1e-300
    assert abs((m_a * new_i + m_b * new_j) - (m_a * v_i + m_b * v_j)) <= 1e-13 * scale_p * 8
    mu = m_a * m_b / (m_a + m_b)
    g = v_i - v_j
    loss = 0.5 * (m_a * v_i**2 + m_b * v_j**2) - 0.5 * (m_a * new_i**2 + m_b * new_j**2)
    expected = 0.5 * (1 - r**2) * mu * g**2
    scale_e = 0.5 * (m_a * v_i**2 + m_b * v_j**2) + 1e-300
    assert abs(loss - expected) <= 1e-12 * scale_e * 8
    # the same as the model's convention
    ref_i, ref_j = model_collide(v_i, v_j, m_a, m_b, r)
    assert math.isclose(new_i, ref_i, rel_tol=1e-12, abs_tol=1e-9 * (abs(v_i) + abs(v_j) + 1))
    assert math.isclose(new_j, ref_j, rel_tol=1e-12, abs_tol=1e-9 * (abs(v_i) + abs(v_j) + 1))


def model_collide(*args):
    from granmix.model import collide

    return collide(*args)


# --------------------------------------------------------------------------
# reproducibility
# --------------------------------------------------------------------------
def _numbers(ds):
    return {name: ds[name].values for name in ds.data_vars}


def _assert_identical(a, b):
    for name, value in _numbers(a).items():
        np.testing.assert_array_equal(value, b[name].values, err_msg=name)
    for key in ("n_collisions", "settings", "model"):
        if key == "settings":
            continue
        assert a.attrs[key] == b.attrs[key]


@pytest.mark.parametrize("scheme", ["exact", "paper"])
def test_same_seed_bit_identical_with_one_and_two_threads(scheme):
    model = MIXTURES["paper"]
    base = dict(n_particles=1000, scheme=scheme, t_equilibrate=100.0, t_run=2000.0,
                replicas=3, seed=42)
    one = simulate(model, SimulationSettings(**base, threads=1))
    two = simulate(model, SimulationSettings(**base, threads=2))
    _assert_identical(one, two)
    other = simulate(model, SimulationSettings(**{**base, "seed": 43}, threads=2))
    assert not np.array_equal(one.moment.values, other.moment.values)


@pytest.mark.parametrize("scheme", ["exact", "paper"])
def test_chunking_does_not_change_the_numbers(scheme):
    model = MIXTURES["white-noise-binary"]
    settings = SimulationSettings(n_particles=500, scheme=scheme, t_equilibrate=7.0,
                                  t_run=200.0, seed=3, dt=0.05)
    whole = simulate(model, settings)
    run = Run.start(model, settings)
    for _ in run.chunks(chunk_seconds=1e-4):  # many tiny chunks
        pass
    _assert_identical(whole, run.dataset())


def test_generator_matches_reference_xoshiro256plusplus():
    """First outputs for state (1, 2, 3, 4), from the authors' C code."""
    state = np.array([1, 2, 3, 4], dtype=np.uint64)
    expected = [41943041, 58720359, 3588806011781223, 3591011842654386, 9228616714210784205]
    assert draw_raw(state, 5).tolist() == expected


def test_replica_streams_differ_and_depend_only_on_seed():
    a = seed_states(7, 3)
    b = seed_states(7, 4)
    np.testing.assert_array_equal(a, b[:3])
    assert len({tuple(row) for row in b}) == 4


# --------------------------------------------------------------------------
# the tail of the white-noise one-species gas
# --------------------------------------------------------------------------
def test_white_noise_tail_is_exponential_with_v0():
    """P(v) ~ exp(-|v|/v0), v0 = sqrt(D tau_c), for one species with Gamma = 0.

    With r = 0 the Fourier transform obeys phi(k) = phi(k/2)^2 / (1 + v0^2 k^2):
    a simple pole at k = i/v0 (the exponential tail) and a double pole at
    2i/v0, so P(v) = A e^{-v/v0} + (alpha + beta v) e^{-2v/v0} + O(e^{-4v/v0}).
    Fit that form to the folded histogram for |v| in [3, 14] v0 with Poisson
    weights and compare the fitted v0 with sqrt(D tau_c).
    """
    noise, tau_c = 1.0, 1.0
    model = Model.one_species(r=0.0, friction=0.0, noise=noise, tau_c=tau_c)
    ds = simulate(model, SimulationSettings(n_particles=10_000, t_run=2000.0, seed=3,
                                            histogram_bins=200),
                  relaxation_time=relaxation_time(model))
    v = ds.v.values
    counts = ds.histogram_v_count.values[0]
    half = len(v) // 2
    speed = v[half:]
    folded = counts[half:] + counts[:half][::-1]
    v0 = math.sqrt(noise * tau_c)
    pick = (speed > 3 * v0) & (speed < 14 * v0) & (folded > 0)
    x, y = speed[pick], folded[pick]

    def tail(x, amplitude, decay_length, alpha, beta):
        return (amplitude * np.exp(-x / decay_length)
                + (alpha + beta * x) * np.exp(-2 * x / decay_length))

    start = [y[0] * math.exp(x[0] / v0), v0, 0.0, 0.0]
    parameters, covariance = curve_fit(tail, x, y, p0=start, sigma=np.sqrt(y),
                                       absolute_sigma=True)
    fitted, error = parameters[1], math.sqrt(covariance[1, 1])
    assert error < 0.01 * v0
    assert abs(fitted - v0) < K_SIGMA * error
    # the histogram range reaches P ~ 1e-6 of the peak: exp(-v_max / v0) < 1e-6
    assert float(ds.v.max()) > v0 * math.log(1e6)


# --------------------------------------------------------------------------
# settings and the Dataset
# --------------------------------------------------------------------------
@pytest.mark.parametrize("options, match", [
    (dict(n_particles=1), "n_particles"),
    (dict(n_particles=2.5), "n_particles"),
    (dict(scheme="euler"), "scheme"),
    (dict(dt=0.0), "dt"),
    (dict(dt=-1.0), "dt"),
    (dict(t_run=-5.0), "t_run"),
    (dict(t_equilibrate=-1.0), "t_equilibrate"),
    (dict(t_run=float("nan")), "t_run"),
    (dict(moments_order=7), "moments_order"),
    (dict(moments_order=0), "moments_order"),
    (dict(replicas=0), "replicas"),
    (dict(seed=-1), "seed"),
    (dict(seed="x"), "seed"),
    (dict(initial_temperatures=[1.0, -2.0]), "initial_temperatures"),
    (dict(histogram_bins=0), "histogram_bins"),
    (dict(batches=1), "batches"),
    (dict(t_run=10.0, sample_every=1.0, batches=20), "sample_every"),
])
def test_bad_settings_are_refused(options, match):
    with pytest.raises(ParameterError, match=match):
        SimulationSettings(**options)


def test_unknown_config_key_suggests_the_nearest():
    with pytest.raises(ConfigError, match="n_particles"):
        SimulationSettings.from_mapping({"n_particle": 10})
    settings = SimulationSettings.from_mapping({"n_particles": 10, "scheme": "paper", "dt": 0.5})
    assert settings.n_particles == 10 and settings.scheme == "paper"


def test_schema_lists_every_setting():
    from granmix.config import SCHEMA
    from granmix.simulation import SIMULATION_KEYS

    assert SCHEMA["simulation"] == set(SIMULATION_KEYS)


def test_species_counts_rule():
    assert species_counts([0.5, 0.5], 11).tolist() == [6, 5]
    assert species_counts([1 / 3, 1 / 3, 1 / 3], 10).tolist() == [4, 3, 3]
    assert species_counts([0.25, 0.75], 2).tolist() == [1, 1]
    assert sum(species_counts([0.123, 0.456, 0.421], 1001)) == 1001
    with pytest.raises(ParameterError, match="no particle"):
        species_counts([0.01, 0.99], 10)
    three = Model(mixture=Mixture(masses=[1, 2, 3], fractions=[0.5, 0.25, 0.25],
                                  restitution=[[0.5] * 3] * 3),
                  bath=Bath(friction=1.0, noise=1.0), tau_c=1.0)
    with pytest.raises(ParameterError, match="species 3"):
        simulate(three, SimulationSettings(n_particles=2, t_run=1.0))


def test_dataset_layout_and_restart_from_final_state(tmp_path):
    from granmix.io import write_netcdf
    from granmix.simulation import run_file

    model = MIXTURES["paper"]
    settings = SimulationSettings(n_particles=600, t_run=2000.0, seed=1,
                                  moments_order=8)
    tau = relaxation_time(model)
    ds = simulate(model, settings, relaxation_time=tau)
    assert ds.species.values.tolist() == [1, 2]
    assert ds.order.values.tolist() == [2, 4, 6, 8]
    assert ds.sonine_order.values.tolist() == [2, 3, 4]
    assert ds.moment_series.dims == ("time", "species", "order")
    assert ds.histogram_c.dims == ("species", "c")
    assert ds.final_velocity.shape == (1, 600)
    for key in ("model", "settings", "seed", "scheme", "wall_time", "n_collisions", "provenance"):
        assert key in ds.attrs
    # normalised densities
    for a in range(2):
        width = float(ds.c[1] - ds.c[0])
        assert abs(float(ds.histogram_c[a].sum()) * width - 1) < 1e-3
    path = tmp_path / "run.nc"
    write_netcdf(ds, path)
    # the run file's readers give back what made it
    saved = run_file.load_run(path)
    assert run_file.model_of(saved).describe() == model.describe()
    assert run_file.settings_of(saved) == settings
    assert saved.attrs["relaxation_time"] == tau
    assert run_file.finite_size_inputs(saved)["window"] == (
        ds.attrs["t_equilibrate"], ds.attrs["t_equilibrate"] + ds.attrs["t_run_measured"])
    again = simulate(model, settings.replace(initial_state=str(path), t_equilibrate=0.0))
    assert again.attrs["complete"] == 1
    # starting from a stationary state: the first windows are already stationary
    first = float(again.moment_series.isel(time=slice(0, 50)).sel(order=2)[:, 0].mean())
    assert abs(first - float(ds.moment.sel(order=2)[0])) < 0.1 * first
    with pytest.raises(ParameterError, match="initial_state"):
        simulate(model, settings.replace(initial_state=str(path), n_particles=700),
                 relaxation_time=tau)


def test_default_times_come_from_the_relaxation_time():
    """t_equilibrate = 5 tau, t_run = 100 tau, tau of Eq. ctime: 1 / tau = g (1 - g) / tau_c
    + Gamma / m (10 and 200 e-folding times tau / 2 of mu_2); without tau, no defaults."""
    model = Model.one_species(r=0.5, friction=0.1, noise=0.1, tau_c=1.0)
    gamma = 0.25
    tau = relaxation_time(model)
    assert math.isclose(tau, 1 / (gamma * (1 - gamma) + 0.1))
    run = Run(model, SimulationSettings(n_particles=10), relaxation_time=tau)
    assert math.isclose(run.t_equilibrate, 5 * tau)
    assert math.isclose(run.t_run, 100 * tau)
    with pytest.raises(ParameterError, match="relaxation_time"):
        Run(model, SimulationSettings(n_particles=10))
    with pytest.raises(ParameterError, match="relaxation_time = -1"):
        Run(model, SimulationSettings(n_particles=10), relaxation_time=-1)
    given = Run(model, SimulationSettings(n_particles=10, t_equilibrate=1.0, t_run=50.0))
    assert (given.t_equilibrate, given.t_run) == (1.0, 50.0)


def test_ziggurat_normals_are_standard_normal():
    """Kolmogorov-Smirnov, moments and the tail beyond the ziggurat's base (r = 3.44)."""
    from scipy import stats


    z = draw_normals(seed_states(1, 1)[0].copy(), 1_000_000)
    n = z.size
    assert stats.kstest(z, "norm").pvalue > 1e-3
    assert abs(z.mean()) < K_SIGMA / math.sqrt(n)
    assert abs(z.var() - 1) < K_SIGMA * math.sqrt(2 / n)
    assert abs(np.mean(z**4) - 3) < K_SIGMA * math.sqrt(96 / n)
    for cut in (2.0, 3.442619855899, 4.0):
        p = 2 * stats.norm.sf(cut)
        observed = np.mean(np.abs(z) > cut)
        assert abs(observed - p) < K_SIGMA * math.sqrt(p * (1 - p) / n)


def test_ziggurat_exponentials_are_standard_exponential():
    from scipy import stats

    from granmix.simulation.rng import _draw_exponentials

    e = _draw_exponentials(seed_states(2, 1)[0].copy(), 1_000_000)
    n = e.size
    assert stats.kstest(e, "expon").pvalue > 1e-3
    assert abs(e.mean() - 1) < K_SIGMA / math.sqrt(n)
    assert abs(e.var() - 1) < K_SIGMA * math.sqrt(8 / n)
    for cut in (1.0, 7.69711747013104972, 9.0):  # 7.697: the ziggurat's tail start
        p = math.exp(-cut)
        assert abs(np.mean(e > cut) - p) < K_SIGMA * math.sqrt(p * (1 - p) / n)


def test_inlined_expm1_matches_libm_to_full_precision():
    """The kernels' own e^x - 1 (x = -Gamma dt <= 0) is within 2.3e-16 of libm's."""
    rng = np.random.default_rng(5)
    x = -np.concatenate([10.0 ** rng.uniform(-300, 0, 100_000), rng.uniform(0, 1, 100_000),
                         rng.uniform(0, 60, 50_000),
                         [0.0, 5e-324, math.log(2) / 2, 0.3466, 1.0, 39.0, 40.0, 41.0, 800.0]])
    exact = np.expm1(x)
    relative = np.abs(expm1_array(x) - exact) / np.maximum(np.abs(exact), 1e-300)
    assert relative.max() < 2.5e-16


def test_vector_ou_pair_is_bit_identical_to_the_scalar_step():
    """The 2-wide OU transition of a colliding pair gives the scalar one's bits,
    from Gamma dt = 0 and tiny (expm1's precision) to beyond the -40 cut-off."""
    rng = np.random.default_rng(8)
    n = 200_000
    gamma_dt = ou_gamma_dt(rng, n)
    friction = rng.uniform(0.001, 2.0, n)
    t = 123.456
    state = np.empty((n, 2))
    state[:, 0] = rng.normal(0, 3, n)
    state[:, 1] = t - gamma_dt / friction
    stat_var = rng.uniform(0.1, 10.0, n)
    z = rng.normal(size=n)
    pair, single = ou_pair_array(state, t, friction, stat_var, z)
    assert np.array_equal(pair.view(np.uint64), single.view(np.uint64))


def test_normal_pairs_are_independent_also_when_one_is_rejected():
    """normal_pair finishes a missed first try after both: the two deviates stay
    uncorrelated, also in their squares and tails (the rejected ones), and
    successive pairs do too."""

    z = draw_normals(seed_states(3, 1)[0].copy(), 1_000_000).reshape(-1, 2)
    n = z.shape[0]
    z1, z2 = z[:, 0], z[:, 1]
    for x, y in [(z1, z2), (z1**2 - 1, z2**2 - 1), (z2[:-1], z1[1:])]:
        assert abs(np.mean(x * y)) < K_SIGMA * np.std(x * y) / math.sqrt(n)
    tail = np.abs(z) > 3.442619855899  # drawn by the rare path
    p = tail.mean(axis=0)
    joint = np.mean(tail[:, 0] & tail[:, 1])
    assert abs(joint - p[0] * p[1]) < K_SIGMA * math.sqrt(p[0] * p[1] / n)
    # the other member of a pair with a tail deviate is still standard normal
    other = np.concatenate([z2[tail[:, 0]], z1[tail[:, 1]]])
    assert abs(other.mean()) < K_SIGMA / math.sqrt(other.size)
    assert abs(other.var() - 1) < K_SIGMA * math.sqrt(2 / other.size)


@pytest.mark.parametrize("n", [2, 3, 7])
def test_random_pairs_are_uniform_over_ordered_pairs(n):
    """All n (n - 1) ordered pairs i != j equally likely (chi^2), from one 64-bit draw."""
    from scipy import stats

    pairs = draw_pairs(seed_states(4, 1)[0].copy(), n, 200_000)
    assert np.all(pairs[:, 0] != pairs[:, 1])
    assert pairs.min() >= 0 and pairs.max() < n
    counts = np.bincount(pairs[:, 0] * n + pairs[:, 1], minlength=n * n)
    counts = counts[counts > 0]
    assert counts.size == n * (n - 1)
    assert stats.chisquare(counts).pvalue > 1e-4


def test_random_pairs_in_range_for_large_n():
    """Rejection thresholds near 2^32 and the 53-bit fallback beyond it."""
    for n in (2**31 + 11, 2**32 - 1, 2**32, 2**32 + 3):
        pairs = draw_pairs(seed_states(9, 1)[0].copy(), n, 20_000)
        assert pairs.min() >= 0 and pairs.max() < n
        assert np.all(pairs[:, 0] != pairs[:, 1])
        assert pairs[:, 0].max() > 0.99 * n  # the whole range is reached


@pytest.mark.slow
def test_lazy_paper_scheme_has_the_law_of_the_stepwise_one():
    """run_paper (lazy bath) and run_paper_stepwise (every velocity every step) agree."""
    model = Model.binary(m1=1.0, m2=0.25, p=0.4, r11=0.3, r22=0.8, r12=0.5, friction=0.1,
                         bath_temperature=1.0, tau_c=1.0)
    dt = 0.25  # large, so that the scheme's own bias is big and shared
    settings = SimulationSettings(n_particles=2000, scheme="paper", dt=dt, t_equilibrate=20.0,
                                  t_run=800.0, sample_every=1.0, seed=8)
    with pytest.warns(UserWarning, match="biased"):
        lazy = simulate(model, settings)
    run = Run.start(model, settings)
    rep = run.replicas[0]
    arguments = lambda measure, first, steps: (  # noqa: E731
        rep.state, run.bounds, run.partner_w, run.decay, run.kick_sd, run.masses,
        run.total_mass, run.pairs_per_step, steps, rep.rng, rep.ints, measure, run.mean_frame,
        run.steps_per_window, first, rep.sums, rep.counts, rep.hist_v, rep.hist_c,
        *run._histogram_arguments())
    probes.run_paper_stepwise(*arguments(False, 0, run.equilibration_steps))
    run.phase, run.steps = "equilibrate", run.equilibration_steps
    rep.state[:, 1] = run.t_equilibrate  # the stepwise kernel keeps every particle current
    run._begin_measuring(run.t_equilibrate)
    total = run.n_windows * run.steps_per_window
    probes.run_paper_stepwise(*arguments(True, 0, total))
    run.steps, run.windows_done = total, run.n_windows
    rep.state[:, 1] = run.t_end
    run._finish(run.t_end)
    stepwise = run.dataset()
    for name in ("temperature", "moment"):
        a, b = lazy[name].values, stepwise[name].values
        error = np.hypot(lazy[name + "_error"].values, stepwise[name + "_error"].values)
        np.testing.assert_array_less(np.abs(a - b)[..., :2] if a.ndim > 1 else np.abs(a - b),
                                     (K_SIGMA * error)[..., :2] if a.ndim > 1 else K_SIGMA * error)


def test_no_stationary_state_needs_explicit_times():
    from granmix.errors import NoStationaryStateError

    elastic = Model.one_species(r=1.0, friction=0.0, noise=1.0, tau_c=1.0)
    assert relaxation_time(elastic) == math.inf
    with pytest.raises(NoStationaryStateError, match="t_equilibrate"):
        simulate(elastic, SimulationSettings(n_particles=100),
                 relaxation_time=relaxation_time(elastic))
    ds = simulate(elastic, SimulationSettings(n_particles=100, t_equilibrate=0.0, t_run=10.0))
    assert np.isfinite(float(ds.temperature[0]))


# --------------------------------------------------------------------------
# the paper scheme's first-order bias for mixtures
# --------------------------------------------------------------------------
def _split_step_fixed_point(model, dt):
    """Exact N -> infinity fixed point of the paper scheme's second-moment map per step.

    mu -> E (A mu + B): the bath for dt (A = e^{-G dt}, B = the integrated
    injection 2 D_a), then the collisions for dt (E = e^{-K dt}), with K from
    the theory's hierarchy matrix M_2 = tau_c (G + K).
    """
    from scipy.linalg import expm

    from granmix.theory import hierarchy_matrix

    m = model.as_float()
    friction = 2 * np.array(m.species_friction, dtype=float)
    rates = (hierarchy_matrix(m, 2) - np.diag(friction * m.tau_c)) / m.tau_c
    injection = 2 * np.array(m.species_noise, dtype=float)
    x = friction * dt
    phi = np.where(x > 0, -np.expm1(-x) / np.where(x > 0, x, 1.0), 1.0)
    a, b = np.diag(np.exp(-x)), dt * phi * injection
    e = expm(-rates * dt)
    return np.linalg.solve(np.eye(len(b)) - e @ a, e @ b)


@pytest.mark.parametrize("name", ["figdistrib", "three", "white-noise"])
def test_paper_scheme_bias_formula_is_the_first_order_of_the_discrete_map(name):
    """paper_scheme_bias = the dt-derivative of the scheme's exact second-moment fixed point."""
    from granmix.paper import FIGDISTRIB_MODEL
    from granmix.simulation import paper_scheme_bias

    model = {
        "figdistrib": FIGDISTRIB_MODEL,
        "three": Model(Mixture(masses=(1.0, 0.5, 2.0), fractions=(0.2, 0.5, 0.3),
                               restitution=((0.3, 0.6, 0.9), (0.6, 0.8, 0.5), (0.9, 0.5, 0.2))),
                       Bath(friction=0.05, noise=0.05), tau_c=2.0),
        "white-noise": Model.binary(m1=1.0, m2=0.25, p=0.4, r11=0.3, r22=0.8, r12=0.5,
                                    friction=0.0, noise=0.01, tau_c=1.0),
    }[name]
    continuum = temperatures(model) / np.array(model.as_float().masses, dtype=float)
    h = 1e-3
    limit = 2 * _split_step_fixed_point(model, h) - _split_step_fixed_point(model, 2 * h)
    assert np.allclose(limit, continuum, rtol=1e-6)  # dt -> 0: the theory's T_a / m_a
    slope = [(_split_step_fixed_point(model, k * h) / continuum - 1) / (k * h) for k in (1, 2)]
    derivative = 2 * slope[0] - slope[1]  # Richardson: O(h^2)
    predicted = paper_scheme_bias(model, 1.0)["temperature"]
    assert np.allclose(predicted, derivative, rtol=1e-5, atol=1e-9)
    assert np.all(predicted < 0)  # the snapshot after the collisions is too cold
    if len(continuum) == 2:
        assert paper_scheme_bias(model, 1.0)["temperature_ratio"] == pytest.approx(
            predicted[0] - predicted[1])


def test_paper_scheme_bias_of_the_paper_mixture_at_its_own_dt():
    """At dt = 1 (tau_c / 25) T_2 is biased by -0.925 %, T_1 by -0.569 %, T_1/T_2 by +0.356 %:
    first order and the exact discrete fixed point agree to 2e-5."""
    from granmix.paper import FIGDISTRIB_MODEL
    from granmix.simulation import paper_scheme_bias

    bias = paper_scheme_bias(FIGDISTRIB_MODEL, 1.0)
    t = temperatures(FIGDISTRIB_MODEL)
    gamma = np.array(FIGDISTRIB_MODEL.as_float().species_friction, dtype=float)
    # with a bath temperature: -Gamma_a dt (T_b - T_a) / T_a
    assert np.allclose(bias["temperature"], -gamma * (1.0 - t) / t, rtol=1e-12)
    assert bias["temperature"] == pytest.approx([-0.0056944, -0.00925], rel=1e-4)
    exact = _split_step_fixed_point(FIGDISTRIB_MODEL, 1.0) * np.array([1.0, 0.5]) / t - 1
    assert np.allclose(exact, bias["temperature"], atol=2e-5)
    assert bias["temperature_ratio"] == pytest.approx(0.0035556, rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("dt", [1.0, 0.25])
def test_paper_scheme_run_of_the_paper_mixture_has_the_predicted_bias(dt):
    """A paper-scheme run of the paper's mixture: T_a = T_a^theory (1 + bias_a) within its error."""
    from granmix.paper import FIGDISTRIB_MODEL
    from granmix.simulation import paper_scheme_bias

    model = FIGDISTRIB_MODEL
    settings = SimulationSettings(n_particles=100_000, scheme="paper", dt=dt,
                                  t_equilibrate=1000.0, t_run=20_000.0, sample_every=10.0,
                                  seed=11)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = simulate(model, settings)
    bias = paper_scheme_bias(model, dt)
    expected = temperatures(model) * (1 + bias["temperature"])
    values = np.asarray(ds.temperature, dtype=float)
    errors = np.asarray(ds.temperature_error, dtype=float)
    assert np.all(np.abs(values - expected) < K_SIGMA * errors), (values, errors, expected)
    ratio = temperature_ratio(model) * (1 + bias["temperature_ratio"])
    assert abs(float(ds.temperature_ratio) - ratio) < K_SIGMA * float(ds.temperature_ratio_error)
    if dt == 1.0:  # the bias is resolved: the unbiased theory is excluded
        assert abs(values[1] - temperatures(model)[1]) > 3 * K_SIGMA * errors[1]
