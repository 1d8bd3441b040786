"""The simulation with d-vector velocities (d = 2, 3) and in free cooling, against the exact theory.

Every comparison is with the exact theory within 4 of the run's own standard
errors (batch means, jackknifed), fixed seeds. In free cooling the simulation
measures the scaled velocities v / sqrt(T_g(t)), so its temperatures are
T_a / T_g and its moments those of the homogeneous cooling state (HCS) at
T_g = 1 (granmix.theory.cooling_moments); its HCS estimate starts after
t_equilibrate, which the tests set from the theory's slowest relaxation of
the scaled moments they check (:func:`_hcs_equilibration`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings as hsettings, strategies as st

from granmix import theory
from granmix.model import Bath, Mixture, Model, collide_vectors
from granmix.simulation import Run, SimulationSettings, simulate
from granmix.simulation import kernels_nd, run_file
from granmix.simulation.probes import ou_factors_pair_array
from granmix.simulation.rng import seed_states
from granmix.sonine import sonine_coefficients

from shared import ou_gamma_dt

K_SIGMA = 4.0


def mixture_model(d, masses, fractions, restitution, friction, noise, tau_c=1.0):
    mixture = Mixture(masses=masses, fractions=fractions, restitution=restitution,
                      dimension=d)
    return Model(mixture=mixture, bath=Bath(friction=friction, noise=noise), tau_c=tau_c)


#: unequal masses, asymmetric restitution, x_1 != 1/2
MIXTURES = {
    "heavy-minority": dict(masses=(3.0, 1.0), fractions=(0.3, 0.7),
                           restitution=((0.5, 0.8), (0.8, 0.9))),
    "light-minority": dict(masses=(1.0, 2.5), fractions=(0.25, 0.75),
                           restitution=((0.6, 0.8), (0.8, 0.7))),
}
BATHS = {"ou": (1.0, 1.0), "white": (0.0, 1.0), "cooling": (0.0, 0.0)}


def exact_values(model):
    """T_a (or T_a / T_g), T1/T2, <|v|^4> (scaled in cooling), a_2 and, cooling, Lambda."""
    d = model.dimension
    if model.is_cooling:
        temperatures = theory.cooling_temperature_ratios(model)
        moments = theory.cooling_moments(model, 4)
        rate = theory.cooling_rate(model) * float(model.tau_c)  # the run file's Lambda tau_c
    else:
        temperatures = theory.temperatures(model)
        moments = theory.stationary_moments(model, 4)
        rate = None
    a2 = sonine_coefficients(moments, 2, dimension=d)[:, 2]
    return temperatures, temperatures[0] / temperatures[1], moments[:, 4], a2, rate


def _hcs_equilibration(model, order=4, residual=1e-3):
    """Time after which every scaled moment up to ``order`` (and T_a / T_g) is within
    ``residual`` of the HCS relative to its initial offset: the slowest decay rate
    of the scaled order-n hierarchy is ``min eig(M_n) - n Lambda tau_c / 2``."""
    rate = theory.cooling_rate(model) * float(model.tau_c)
    slowest = math.inf
    for n in range(2, order + 1, 2):
        eigenvalues = np.sort(np.linalg.eigvals(theory.hierarchy_matrix(model, n)).real)
        decays = eigenvalues - n / 2 * rate
        modes = decays[1:] if n == 2 else decays  # n = 2: decays[0] = 0 is T_g itself
        if modes.size:
            slowest = min(slowest, modes.min())
    return math.log(1.0 / residual) / slowest * float(model.tau_c)


def assert_agrees(ds, model, *, moments=True):
    temperatures, ratio, mu4, a2, rate = exact_values(model)
    report = []

    def check(name, value, error, exact):
        value, error = np.atleast_1d(value), np.atleast_1d(error)
        deviation = np.abs(value - exact) / error
        report.append(f"{name}: {value} +- {error} vs {np.atleast_1d(exact)}")
        assert np.all(error > 0), report[-1]
        assert np.all(deviation < K_SIGMA), "\n".join(report)

    check("T", ds.temperature.values, ds.temperature_error.values, temperatures)
    check("T1/T2", float(ds.temperature_ratio), float(ds.temperature_ratio_error), ratio)
    if moments:
        check("mu4", ds.moment.sel(order=4).values, ds.moment_error.sel(order=4).values, mu4)
        check("a2", ds.sonine.sel(sonine_order=2).values,
              ds.sonine_error.sel(sonine_order=2).values, a2)
    if rate is not None:
        check("cooling rate", float(ds.cooling_rate), float(ds.cooling_rate_error), rate)


def run_settings(model, *, n_particles, t_run, scheme="exact", **extra):
    if model.is_cooling:
        t_equilibrate = _hcs_equilibration(model)
    else:
        t_equilibrate = 10 * theory.relaxation_time(model)
    # the paper scheme with a bath has an O(dt) bias of T (relative ~ 0.1 % at
    # dt = 0.02 tau_c, 4 error bars of a slow run): dt = 0.002 tau_c makes it 10x
    # smaller than the errors; without a bath its splitting changes nothing
    dt = 0.002 * float(model.tau_c) if not model.is_cooling else 0.02 * float(model.tau_c)
    return SimulationSettings(n_particles=n_particles, scheme=scheme, t_run=t_run,
                              t_equilibrate=t_equilibrate, dt=dt, **extra)


# --------------------------------------------------------------------------
# the kernels' collision and directions
# --------------------------------------------------------------------------
finite = st.floats(-10, 10, allow_nan=False)


@hsettings(max_examples=200, deadline=None)
@given(d=st.sampled_from([2, 3]), v=st.lists(finite, min_size=6, max_size=6),
       n=st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
           lambda x: sum(y * y for y in x) > 1e-3),
       m_a=st.floats(0.1, 10), m_b=st.floats(0.1, 10), r=st.floats(0, 1))
def test_kernel_collision_conserves_momentum_and_loses_the_normal_energy(d, v, n, m_a, m_b, r):
    v_i, v_j = np.array(v[:d]), np.array(v[3:3 + d])
    s = np.array(n[:d]) if np.linalg.norm(n[:d]) > 0.03 else np.eye(d)[0]
    s = s / np.linalg.norm(s)
    w_ab, w_ba = (1 + r) * m_b / (m_a + m_b), (1 + r) * m_a / (m_a + m_b)
    new_i, new_j, gs = kernels_nd.collide_vectors_kernel(v_i, v_j, s, w_ab, w_ba)
    scale = 1.0 + np.abs(v).max()
    assert gs == pytest.approx(float(np.dot(v_i - v_j, s)), abs=1e-12 * scale)
    np.testing.assert_allclose(m_a * new_i + m_b * new_j, m_a * v_i + m_b * v_j,
                               atol=1e-12 * scale * (m_a + m_b))
    energy = lambda x, y: 0.5 * (m_a * x @ x + m_b * y @ y)  # noqa: E731
    loss = (1 - r * r) * m_a * m_b / (m_a + m_b) * gs ** 2 / 2
    assert energy(v_i, v_j) - energy(new_i, new_j) == pytest.approx(
        loss, abs=1e-10 * scale ** 2 * (m_a + m_b))
    # the model's rule, the one place the collision is defined
    ref_i, ref_j = collide_vectors(v_i, v_j, m_a, m_b, r, s)
    np.testing.assert_allclose(new_i, ref_i, atol=1e-12 * scale)
    np.testing.assert_allclose(new_j, ref_j, atol=1e-12 * scale)


@pytest.mark.parametrize("d", [2, 3])
def test_directions_are_unit_vectors_uniform_on_the_sphere(d):
    state = seed_states(5, 1)[0].copy()
    s = kernels_nd._directions(state, d, 200_000)
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), 1.0, rtol=1e-14)
    n = s.shape[0]
    # <s> = 0, <s s^T> = I/d, and every component's fourth moment 3/(d(d+2))
    np.testing.assert_allclose(s.mean(axis=0), 0.0, atol=5 / math.sqrt(n))
    second = s.T @ s / n
    np.testing.assert_allclose(second, np.eye(d) / d, atol=5 / math.sqrt(n))
    np.testing.assert_allclose((s ** 4).mean(axis=0), 3 / (d * (d + 2)), atol=5 / math.sqrt(n))


def test_vector_ou_factors_are_bit_identical_to_the_scalar_ones():
    """The d-vector kernel's 2-wide OU factors (em, sd) of a colliding pair give the scalar
    expm1/sqrt bits, from Gamma dt = 0 and tiny (expm1's precision) to beyond the -40 cut."""
    rng = np.random.default_rng(9)
    n = 100_000
    gamma_dt = ou_gamma_dt(rng, n)
    friction = rng.uniform(0.001, 2.0, n)
    pair, single = ou_factors_pair_array(gamma_dt / friction, friction, rng.uniform(0.1, 10.0, n))
    assert np.array_equal(pair.view(np.uint64), single.view(np.uint64))


@pytest.mark.parametrize("cooling", [False, True])
def test_exact_kernel_stopping_inside_a_block_of_draws_leaves_the_event_by_event_stream(cooling):
    """The exact d-vector kernel draws the random numbers of several events ahead; a run
    that stops inside such a block (any t_end) leaves the generator after its last event's
    draws, as drawing event by event would, and runs in pieces equal one run."""
    d = 3
    model = mixture_model(d, **MIXTURES["light-minority"], friction=0.0 if cooling else 0.5,
                          noise=0.0 if cooling else 0.5)
    settings = SimulationSettings(n_particles=200, t_equilibrate=0.0, t_run=10.0,
                                  sample_every=1.0, batches=2, seed=4, threads=1)
    whole, pieces = Run.start(model, settings), Run.start(model, settings)
    start_rng = whole.replicas[0].rng.copy()
    start_ring = whole.replicas[0].ring.copy()
    whole._exact_kernel(whole.replicas[0], 7.3, False)
    for target in np.linspace(0.01, 7.3, 37):  # 37 calls, most ending inside a block
        pieces._exact_kernel(pieces.replicas[0], float(target), False)
    rep, other = whole.replicas[0], pieces.replicas[0]
    done = int(rep.ints[1])
    assert 100 < done == int(other.ints[1])
    for name in ("state", "rng", "ring", "clock"):
        np.testing.assert_array_equal(getattr(rep, name), getattr(other, name), err_msg=name)
    # the stream, event by event: done events' pairs, normals, direction and waiting time
    states = np.zeros((done + 1, 4), dtype=np.uint64)
    states[0] = start_rng
    pairs = np.zeros((done, 2), dtype=np.int64)
    draws = np.zeros((done, 10))
    threshold_i, threshold_j = (np.uint64(2**32 % 200), np.uint64(2**32 % 199))
    kernels_nd._draw_events(done, d, cooling, 200, threshold_i, threshold_j, states, pairs,
                            draws)
    np.testing.assert_array_equal(rep.rng, states[done])
    ring = np.concatenate([start_ring.reshape(-1, 2), pairs]).reshape(-1)
    n_ring = start_ring.size // 2
    expected = ring[2 * done: 2 * (done + n_ring)].reshape(n_ring, 2)
    head = int(rep.ints[0])  # the ring holds the last n_ring pairs drawn, oldest at head
    np.testing.assert_array_equal(np.roll(rep.ring.reshape(-1, 2), -head, axis=0), expected)


# --------------------------------------------------------------------------
# reproducibility in d > 1 and in free cooling
# --------------------------------------------------------------------------
def _same_numbers(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs["n_collisions"] == b.attrs["n_collisions"]


# one case in the default suite; the others (each a kernel variant to compile) with -m integration
REPRO = [(3, "ou", "exact")] + [pytest.param(*case, marks=pytest.mark.integration) for case in
                                ((2, "cooling", "exact"), (3, "white", "paper"), (3, "cooling", "paper"))]


@pytest.mark.filterwarnings("ignore::UserWarning")  # short runs: dt and batch warnings
@pytest.mark.parametrize("d, bath, scheme", REPRO)
def test_same_seed_same_numbers_whatever_the_threads_and_resumed(tmp_path, d, bath, scheme):
    model = mixture_model(d, **MIXTURES["light-minority"], friction=BATHS[bath][0],
                          noise=BATHS[bath][1])
    settings = SimulationSettings(n_particles=600, scheme=scheme, t_equilibrate=5.0,
                                  t_run=60.0, seed=11, replicas=2, dt=0.05, threads=1)
    whole = simulate(model, settings)
    _same_numbers(whole, simulate(model, settings.replace(threads=2)))
    run = Run.start(model, settings)
    path = tmp_path / "run.ckpt"
    for k, _ in enumerate(run.chunks(chunk_seconds=0.0)):
        if k == 3:
            run.save(path)
            break
    assert not run.done
    _same_numbers(whole, simulate(model, settings, resume=path))
    assert whole.attrs["dimension"] == d
    assert whole.final_velocity.shape == (2, 600, d)


def test_free_cooling_rescales_exactly_and_keeps_the_physical_temperature(tmp_path):
    """A long cooling run doubles its velocities many times; ln T_g(t) of the physical
    velocities decays at the cooling rate, and the file reads back."""
    model = mixture_model(3, **MIXTURES["heavy-minority"], friction=0.0, noise=0.0)
    ds = simulate(model, SimulationSettings(n_particles=2000, t_equilibrate=20.0,
                                            t_run=400.0, seed=2, batches=10))
    rate = theory.cooling_rate(model)
    log_tg = ds.log_global_temperature.values[0]
    times = ds.time_edge.values
    assert int(ds.velocity_doublings[0]) > 10  # T_g fell by > 4^10: many rescalings
    assert log_tg[-1] - log_tg[0] == pytest.approx(-rate * (times[-1] - times[0]), rel=0.02)
    # the state's energy is O(1) while the physical one is tiny
    state = ds.final_velocity.values[0]
    assert 0.1 < np.mean(np.sum(state ** 2, axis=1)) < 100
    rate_tau_c = rate * float(model.tau_c)  # the run file's cooling_rate is Lambda tau_c
    assert abs(float(ds.cooling_rate) - rate_tau_c) < K_SIGMA * float(ds.cooling_rate_error)
    path = tmp_path / "cooling.nc"
    from granmix.io import write_netcdf
    write_netcdf(ds, path)
    back = run_file.load_run(path)
    assert run_file.model_of(back).is_cooling and back.attrs["dimension"] == 3
    assert back.attrs["cooling"] == 1
    # a later run starts from its final state
    later = simulate(model, SimulationSettings(n_particles=2000, t_equilibrate=1.0,
                                               t_run=20.0, seed=3, initial_state=str(path)))
    assert later.attrs["dimension"] == 3


# --------------------------------------------------------------------------
# against the exact theory: one fast case per capability, the rest slow
# --------------------------------------------------------------------------
def test_d3_ou_bath_exact_scheme_matches_theory():
    model = mixture_model(3, **MIXTURES["light-minority"], friction=1.0, noise=1.0)
    ds = simulate(model, run_settings(model, n_particles=4000, t_run=300.0, seed=21))
    assert ds.attrs["dimension"] == 3 and ds.attrs["cooling"] == 0
    assert_agrees(ds, model)


def test_d2_free_cooling_exact_scheme_matches_the_hcs():
    model = mixture_model(2, **MIXTURES["heavy-minority"], friction=0.0, noise=0.0)
    ds = simulate(model, run_settings(model, n_particles=4000, t_run=300.0, seed=22))
    assert_agrees(ds, model)


CASES = [(d, mixture, bath, scheme) for d in (2, 3) for mixture in MIXTURES
         for bath in BATHS for scheme in ("exact", "paper")]


@pytest.mark.slow
@pytest.mark.parametrize("d, mixture, bath, scheme", CASES)
def test_simulation_matches_exact_theory_in_d_dimensions(d, mixture, bath, scheme):
    model = mixture_model(d, **MIXTURES[mixture], friction=BATHS[bath][0],
                          noise=BATHS[bath][1])
    ds = simulate(model, run_settings(model, n_particles=10_000, t_run=1000.0, scheme=scheme,
                                      seed=100 + len(mixture) + d, replicas=2))
    assert_agrees(ds, model)


@pytest.mark.slow
# a_2's standard error needs a finite <|c|^8>: tail exponents 11.5 and 12.2 here (at (2, 0.5)
# and (3, 0.3) they are 7.04 and 7.10, and the error bar would mean nothing)
@pytest.mark.parametrize("d, r", [(2, 0.7), (3, 0.6)])
def test_one_species_hcs_a2_and_cooling_rate_closed_forms(d, r):
    """a_2 = 6 (1 - r)^2 / (4d - 7 + 3r(2 - r)) and Lambda tau_c = (1 - r^2)/(2d)."""
    model = Model.one_species(r=r, friction=0.0, noise=0.0, tau_c=1.0, dimension=d)
    ds = simulate(model, run_settings(model, n_particles=20_000, t_run=1000.0, seed=5))
    a2 = 6 * (1 - r) ** 2 / (4 * d - 7 + 3 * r * (2 - r))
    value, error = float(ds.sonine.sel(sonine_order=2)[0]), float(
        ds.sonine_error.sel(sonine_order=2)[0])
    assert abs(value - a2) < K_SIGMA * error
    rate = (1 - r * r) / (2 * d)
    assert abs(float(ds.cooling_rate) - rate) < K_SIGMA * float(ds.cooling_rate_error)
