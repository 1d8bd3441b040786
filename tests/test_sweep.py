"""Parameter sweeps: sweep files, theory grids, failures, resume, fallback, plots.

The Dask cluster tests are in ``test_sweep_dask.py``.
"""

from __future__ import annotations

import sys
import textwrap
import time
import warnings

import numpy as np
import pytest
import xarray as xr

from granmix import Model
from granmix.errors import CheckpointError, ConfigError, GranmixError, OutputError
from granmix.sweep import load_sweep, parse_sweep, parts_directory, point_seed, run_points, run_sweep
from granmix.sweep import evaluate as evaluate_module
from granmix.sweep import execute
from granmix.sweep.store import PartStore
from granmix.theory import sonine_coefficients, stationary_moments, temperature_ratio, temperatures
from shared import PAPER_TOML

BASE = PAPER_TOML


def write(tmp_path, sweep: str, base: str = BASE, name: str = "sweep.toml"):
    path = tmp_path / name
    path.write_text(base + "[sweep]\n" + textwrap.dedent(sweep))
    return path


def spec_of(sweep: str, base: str = BASE, tmp_path=None):
    import tomllib

    text = base + "[sweep]\n" + textwrap.dedent(sweep)
    return parse_sweep(tomllib.loads(text), text=text)


def comparable(dataset: xr.Dataset) -> xr.Dataset:
    """The numbers of a sweep, without what differs between runs (time, host)."""
    return dataset.drop_vars(["wall_time", "cpu_time"]).drop_attrs()


# --------------------------------------------------------------------------
# sweep files
# --------------------------------------------------------------------------
def test_axes_forms_and_cartesian_product():
    spec = spec_of("""
        zeta = {logspace = [-1, 1, 5]}
        r = {linspace = [0.1, 1, 10]}
        p = [0.25, 0.5]
    """)
    assert spec.dims == ("zeta", "r", "p")
    assert spec.shape == (5, 10, 2)
    assert spec.n_points == 100
    np.testing.assert_allclose(spec.axes[0].values, [0.1, 10**-0.5, 1, 10**0.5, 10])
    # C order: the last axis varies fastest
    values = spec.values(1)
    assert values == {"zeta": 0.1, "r": 0.1, "p": 0.5}
    config = spec.config(spec.n_points - 1)
    assert config["mixture"]["masses"] == [1.0, 0.1]  # m2 = m1 / zeta at fixed m1
    assert config["mixture"]["fractions"] == [0.5, 0.5]
    assert config["mixture"]["restitution"] == [[1.0, 1.0], [1.0, 1.0]]


def test_restitution_asymmetry_rule():
    spec = spec_of("""
        r11 = [0.99, 0.9]
        x = {linspace = [0, 0.4, 3]}
        rule = "restitution_asymmetry"
    """)
    config = spec.config(int(np.ravel_multi_index((1, 2), spec.shape)))
    r11, r12, r22 = 0.9, (0.9 + 0.5) / 2, 0.9 - 0.4
    matrix = config["mixture"]["restitution"]
    assert matrix[0][0] == r11
    assert matrix[1][1] == pytest.approx(r22)
    assert matrix[0][1] == matrix[1][0] == pytest.approx(r12)


def test_bath_and_simulation_parameters_edit_their_sections():
    spec = spec_of("""
        bath_temperature = [1.0, 2.0]
        friction = [0.01]
        n_particles = {logspace = [2, 3, 2]}
        simulate = true
    """)
    config = spec.config(3)
    assert config["bath"] == {"friction": 0.01, "temperature": 2.0}
    assert config["simulation"]["n_particles"] == 1000
    assert isinstance(config["simulation"]["n_particles"], int)


def test_constants_zip_and_order():
    spec = spec_of("""
        zeta = [0.5, 1, 2]
        r = [0.3, 0.6, 0.9]
        p = 0.25
        combine = "zip"
        order = 12
    """)
    assert spec.dims == ("point",)
    assert spec.shape == (3,)
    config = spec.config(2)
    assert config["mixture"]["fractions"] == [0.25, 0.75]
    assert config["mixture"]["restitution"][0][0] == 0.9
    assert spec.order == 12


@pytest.mark.parametrize(
    "sweep, message",
    [
        ("zetta = [1, 2]", "did you mean 'zeta'"),
        ("zeta = {linsapce = [0, 1, 3]}", "did you mean 'linspace'"),
        ("zeta = {linspace = [0, 1]}", "expected [start, stop, num]"),
        ('x = [0.1]\nrule = "restitution_asymetry"', "did you mean 'restitution_asymmetry'"),
        ('rule = "restitution_asymmetry"\nr = [0.5]', "needs 'x'"),
        ("x = [0.1, 0.2]", "add rule = 'restitution_asymmetry'"),
        ('zeta = [1, 2]\nr = [0.5]\ncombine = "zip"', "equal length"),
        ("n_particles = [100, 200]", "simulate = true"),
        ("simulate = false", "no axis"),
        ("fractions = [0.2, 0.5]", "one list per point"),
        ("fractions = [[1.0], [0.5, 0.5]]", "[sweep] fractions: the list [1.0] has 1 value"),
        ("restitution = [[[0.5, 0.5], [0.5, 0.5]], [[0.5]]]", "is not 2 x 2"),
        ("zeta = []", "at least one value"),
        ("seed = -1\nzeta = [1]", "seed = -1"),
        ("order = 7\nzeta = [1]", "even integer"),
        ("zeta = [1, 2]\nm2 = [0.5]", "sweep one of them"),
        ('x = [0.1]\nr22 = [0.5]\nrule = "restitution_asymmetry"', "sweep r11"),
    ],
)
def test_bad_sweep_files_are_refused_with_a_useful_message(sweep, message):
    with pytest.raises(ConfigError, match=None) as error:
        spec_of(sweep)
    assert message in str(error.value)


def test_parameter_that_does_not_fit_the_mixture_is_refused():
    three = BASE.replace("masses = [1.0, 0.5]", "masses = [1.0, 0.5, 2.0]").replace(
        "fractions = [0.5, 0.5]", "fractions = [0.2, 0.3, 0.5]"
    ).replace("restitution = [[0.5, 0.5], [0.5, 0.5]]", "restitution = 0.5")
    with pytest.raises(ConfigError, match="binary"):
        spec_of("p = [0.1, 0.2]", base=three)
    spec = spec_of("r = [0.2, 0.4]", base=three)  # r applies to any number of species
    assert spec.config(1)["mixture"]["restitution"] == [[0.4] * 3] * 3


def test_load_sweep_checks_keys_through_granmix_config(tmp_path):
    path = write(tmp_path, "zeta = [1, 2]\nsimulat = true\n")
    with pytest.raises(ConfigError, match="did you mean 'simulate'"):
        load_sweep(path)


def test_point_seeds_come_from_seed_sequence_spawn():
    for index in (0, 1, 17):
        child = np.random.SeedSequence(2002).spawn(index + 1)[index]
        expected = int(child.generate_state(1, dtype=np.uint64)[0]) >> 1
        assert point_seed(2002, index) == expected
    spec = spec_of("zeta = [1, 2, 3]\nsimulate = true\nseed = 7\n")
    seeds = [spec.point_seed(i) for i in range(3)]
    assert len(set(seeds)) == 3 and all(0 <= s < 2**63 for s in seeds)
    assert seeds[0] != 7 and seeds[1] != 8  # never seed + i


@pytest.mark.parametrize("sweep_seed, index, seed", [
    (2002, 0, 5188628019538091687),
    (2002, 1, 2894858269124055473),
    (2002, 17, 764812729530458578),
    (0, 0, 4334430513956379144),
    (7, 2, 8779501138110131270),
])
def test_point_seeds_are_the_ones_earlier_sweeps_used(sweep_seed, index, seed):
    # stored sweeps resume and compare only if a point's seed never changes
    assert point_seed(sweep_seed, index) == seed
    assert isinstance(point_seed(sweep_seed, index), int)


def test_digest_ignores_layout_but_not_meaning():
    a = spec_of("zeta = [1, 2]  # comment\n")
    b = spec_of("zeta   =   [1, 2]\n")
    c = spec_of("zeta = [1, 3]\n")
    assert a.digest() == b.digest() != c.digest()


# --------------------------------------------------------------------------
# theory sweeps
# --------------------------------------------------------------------------
def test_theory_grid_50_by_20_matches_direct_theory_calls(tmp_path):
    path = write(tmp_path, """
        zeta = {logspace = [-1, 1, 50]}
        r = {linspace = [0.1, 1, 20]}
    """)
    spec = load_sweep(path)
    start = time.perf_counter()
    dataset = run_sweep(spec, output=tmp_path / "sweep.nc", progress=False, echo=None)
    elapsed = time.perf_counter() - start
    assert elapsed < 60, f"a 1000-point theory sweep took {elapsed:.1f} s"
    assert dict(dataset.sizes) == {"zeta": 50, "r": 20, "species": 2, "order": 4, "sonine_order": 3}
    assert (dataset.status == "ok").all()
    assert not parts_directory(tmp_path / "sweep.nc").exists()
    saved = xr.load_dataset(tmp_path / "sweep.nc")
    assert saved.attrs["sweep_file"] == path.read_text()
    assert saved.attrs["granmix_version"]
    xr.testing.assert_identical(saved, dataset)
    for i, j in [(0, 0), (7, 3), (25, 10), (49, 19), (31, 0)]:
        zeta = float(dataset.zeta[i])
        r = float(dataset.r[j])
        model = Model.binary(m1=1.0, m2=1.0 / zeta, p=0.5, r=r, friction=0.005,
                             bath_temperature=1.0, tau_c=25.0)
        point = dataset.isel(zeta=i, r=j)
        np.testing.assert_allclose(point.theory_temperature, temperatures(model), rtol=1e-12)
        assert float(point.theory_temperature_ratio) == pytest.approx(temperature_ratio(model), rel=1e-12)
        moments = stationary_moments(model, 8)
        np.testing.assert_allclose(point.theory_moment, moments[:, 2::2], rtol=1e-12)
        np.testing.assert_allclose(point.theory_sonine, sonine_coefficients(moments, 4)[:, 2:], rtol=1e-12,
                                   atol=1e-15)


def test_rule_sweep_reproduces_the_papers_asymmetry_family(tmp_path):
    spec = spec_of("""
        r11 = [0.9]
        x = {linspace = [0, 0.5, 6]}
        zeta = [1]
        rule = "restitution_asymmetry"
    """)
    dataset = run_sweep(spec, progress=False, echo=None)
    for k, x in enumerate(dataset.x.values):
        model = Model.binary(m1=1.0, m2=1.0, p=0.5, r11=0.9, r22=0.9 - x, r12=0.9 - x / 2,
                             friction=0.005, bath_temperature=1.0, tau_c=25.0)
        got = float(dataset.theory_temperature_ratio.isel(r11=0, zeta=0, x=k))
        assert got == pytest.approx(temperature_ratio(model), rel=1e-12)
    # the less elastic species 2 is the colder one
    assert np.all(np.diff(dataset.theory_temperature_ratio.squeeze().values) > 0)


def test_failing_points_are_recorded_and_leave_the_others_intact(tmp_path):
    # r = 1.5 is not a restitution; r = 1 with friction 0 has no stationary state
    assert "noise = 0.005" in BASE  # the bath by its noise, so that friction = 0 is allowed
    path = write(tmp_path, """
        r = [0.5, 1.5, 0.8, 1.0]
        friction = [0.0, 0.005]
    """)
    dataset = run_sweep(load_sweep(path), output=tmp_path / "out.nc", progress=False, echo=None)
    status = dataset.status
    assert status.sel(r=1.5).values.tolist() == ["failed", "failed"]
    assert "restitution" in str(dataset.error.sel(r=1.5, friction=0.0).values)
    assert status.sel(r=1.0, friction=0.0).item() == "failed"
    assert "NoStationaryStateError" in str(dataset.error.sel(r=1.0, friction=0.0).values)
    assert np.isnan(dataset.theory_temperature.sel(r=1.5)).all()
    assert dataset.attrs["n_failed"] == 3 and dataset.attrs["n_ok"] == 5
    for r in (0.5, 0.8):
        for friction in (0.0, 0.005):
            model = Model.binary(m1=1.0, m2=0.5, p=0.5, r=r, friction=friction, noise=0.005, tau_c=25.0)
            point = dataset.sel(r=r, friction=friction)
            assert point.status.item() == "ok" and point.error.item() == ""
            np.testing.assert_allclose(point.theory_temperature, temperatures(model), rtol=1e-12)
    saved = xr.load_dataset(tmp_path / "out.nc")
    assert saved.status.sel(r=1.5, friction=0.0).item() == "failed"


def test_exception_inside_a_point_is_recorded(monkeypatch):
    real = evaluate_module.theory_values

    def sometimes(model, order):
        if model.masses[1] == 0.25:
            raise RuntimeError("boom\nsecond line")
        return real(model, order)

    monkeypatch.setattr(evaluate_module, "theory_values", sometimes)
    dataset = run_sweep(spec_of("zeta = [1, 4, 2]\n"), progress=False, echo=None)
    assert dataset.status.values.tolist() == ["ok", "failed", "ok"]
    assert dataset.error.values[1] == "theory: RuntimeError: boom"


# --------------------------------------------------------------------------
# resume
# --------------------------------------------------------------------------
class Interrupt(KeyboardInterrupt):
    pass


def test_interrupted_sweep_resumes_computing_only_the_missing_points(tmp_path, monkeypatch):
    path = write(tmp_path, """
        zeta = {logspace = [-1, 1, 10]}
        r = {linspace = [0.2, 1, 10]}
        chunk_size = 10
    """)
    spec = load_sweep(path)
    reference = run_sweep(spec, progress=False, echo=None)
    out = tmp_path / "sweep.nc"

    real_write = PartStore.write
    calls = {"n": 0}

    def interrupted_write(self, records):
        if calls["n"] == 3:
            raise Interrupt
        calls["n"] += 1
        return real_write(self, records)

    monkeypatch.setattr(PartStore, "write", interrupted_write)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, output=out, progress=False, echo=None)
    monkeypatch.setattr(PartStore, "write", real_write)
    assert not out.exists()
    stored = PartStore(parts_directory(out), spec.digest()).open().load()
    assert 10 <= len(stored) < 100

    computed = []
    real_point = evaluate_module.evaluate_point

    def counting(payload):
        computed.append(payload["index"])
        return real_point(payload)

    monkeypatch.setattr(evaluate_module, "evaluate_point", counting)
    resumed = run_sweep(spec, output=out, progress=False, echo=None)
    assert sorted(computed) == sorted(set(range(100)) - set(stored))
    xr.testing.assert_identical(comparable(resumed), comparable(reference))
    xr.testing.assert_identical(comparable(xr.load_dataset(out)), comparable(reference))


def test_parts_of_another_sweep_are_refused(tmp_path):
    out = tmp_path / "sweep.nc"
    first = spec_of("zeta = [1, 2]\n")
    parts = PartStore(parts_directory(out), first.digest()).open()
    parts.write([{"index": 0, "status": "ok", "error": "", "wall_time": 0.0}])
    changed = spec_of("zeta = [1, 3]\n")
    with pytest.raises(CheckpointError, match="different sweep"):
        run_sweep(changed, output=out, progress=False, echo=None)
    dataset = run_sweep(changed, output=out, progress=False, echo=None, restart=True)
    assert (dataset.status == "ok").all()


def test_existing_output_is_refused_before_any_work(tmp_path):
    out = tmp_path / "sweep.nc"
    out.write_text("precious")
    with pytest.raises(OutputError, match="exists"):
        run_sweep(spec_of("zeta = [1]\n"), output=out, progress=False, echo=None)
    assert out.read_text() == "precious"
    assert not parts_directory(out).exists()


def test_retry_failed_recomputes_only_failed_points(tmp_path, monkeypatch):
    out = tmp_path / "sweep.nc"
    spec = spec_of("r = [0.5, 1.5]\n")
    run_sweep(spec, output=out, progress=False, echo=None, keep_parts=True)
    computed = []
    real_point = evaluate_module.evaluate_point
    monkeypatch.setattr(evaluate_module, "evaluate_point",
                        lambda payload: computed.append(payload["index"]) or real_point(payload))
    run_sweep(spec, output=out, progress=False, echo=None, force=True, keep_parts=True)
    assert computed == []
    dataset = run_sweep(spec, output=out, progress=False, echo=None, force=True, retry_failed=True)
    assert computed == [1]  # only the failed point
    assert dataset.status.values.tolist() == ["ok", "failed"]


# --------------------------------------------------------------------------
# Dask missing: the serial fallback
# --------------------------------------------------------------------------
def test_without_dask_the_sweep_runs_serially_with_a_clear_message(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    assert execute.import_distributed() is None
    spec = spec_of("zeta = [0.5, 2]\nr = [0.5, 0.9]\n")
    with pytest.warns(UserWarning, match=r"pip install 'granmix\[distributed\]'"):
        dataset = run_sweep(spec, progress=False, echo=None)
    assert (dataset.status == "ok").all()
    with pytest.raises(GranmixError, match="Dask is not installed"):
        run_sweep(spec, progress=False, echo=None, scheduler="tcp://127.0.0.1:1")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run_sweep(spec, progress=False, echo=None, serial=True)  # asked for: no warning


# --------------------------------------------------------------------------
# simulations (serial here; through a cluster in test_sweep_dask.py)
# --------------------------------------------------------------------------
SIMULATION = """\
[simulation]
n_particles = 400
t_equilibrate = 500.0
t_run = 4000.0
replicas = 2
moments_order = 8
"""


def test_simulation_sweep_holds_estimates_beside_the_theory(tmp_path):
    spec = spec_of("zeta = [0.5, 2]\nsimulate = true\nseed = 11\n", base=BASE + SIMULATION)
    dataset = run_sweep(spec, serial=True, progress=False, echo=None)
    assert (dataset.status == "ok").all()
    for name in ("temperature", "temperature_ratio", "moment", "sonine"):
        assert f"sim_{name}" in dataset and f"sim_{name}_error" in dataset
    assert dataset.sim_moment.dims == ("zeta", "species", "order")
    assert dataset.order.values.tolist() == [2, 4, 6, 8]  # theory order follows moments_order
    # a loose sanity check (the statistical validation is the simulation's own):
    # the estimate lies within 6 of its own standard errors of the exact theory
    deviation = (dataset.sim_temperature - dataset.theory_temperature) / dataset.sim_temperature_error
    assert float(np.abs(deviation).max()) < 6, deviation.values
    assert (dataset.sim_temperature_error > 0).all()


def test_simulated_points_carry_the_exact_temperatures_of_their_n_particles():
    """A sweep over N: each simulated point also holds T_a of its N particles over its own
    window (granmix.theory.finite_size_temperatures); theory-only sweeps do not."""
    from granmix.simulation import Run, SimulationSettings
    from granmix.theory import finite_size_temperatures

    spec = spec_of("n_particles = [40, 400]\nsimulate = true\nseed = 3\n",
                   base=BASE + SIMULATION)
    dataset = run_sweep(spec, serial=True, progress=False, echo=None)
    assert dataset.theory_finite_size_temperature.dims == ("n_particles", "species")
    model = Model.binary(m1=1, m2=0.5, p=0.5, r=0.5, friction=0.005, bath_temperature=1,
                         tau_c=25)
    for k, n in enumerate([40, 400]):
        settings = SimulationSettings(n_particles=n, t_equilibrate=500.0, t_run=4000.0)
        run = Run(model, settings)
        expected = finite_size_temperatures(model, run.counts_per_species,
                                            window=(run.t_equilibrate, run.t_end),
                                            initial_temperatures=[1.0, 1.0])
        np.testing.assert_allclose(dataset.theory_finite_size_temperature.isel(n_particles=k),
                                   expected, rtol=1e-12)
    excess = dataset.theory_finite_size_temperature / dataset.theory_temperature - 1
    assert float(excess.isel(n_particles=0, species=0)) > 0.015  # +2.4 % at N = 40
    theory_only = run_sweep(spec_of("zeta = [0.5, 2]\n"), serial=True, progress=False,
                            echo=None)
    assert "theory_finite_size_temperature" not in theory_only


def test_a_simulation_that_fails_keeps_its_theory_values():
    spec = spec_of("n_particles = [1, 400]\nsimulate = true\n", base=BASE + SIMULATION)
    dataset = run_sweep(spec, serial=True, progress=False, echo=None)
    assert dataset.status.values.tolist() == ["failed", "ok"]
    assert dataset.error.values[0].startswith("simulation: ParameterError: n_particles")
    assert np.isfinite(dataset.theory_temperature.isel(n_particles=0)).all()
    assert np.isnan(dataset.sim_temperature.isel(n_particles=0)).all()


def test_run_points_serial_store_and_resume(tmp_path, monkeypatch):
    config = {
        "mixture": {"masses": [1.0, 0.5], "fractions": [0.5, 0.5], "restitution": 0.5},
        "bath": {"friction": 0.005, "temperature": 1.0},
        "collisions": {"tau_c": 25.0},
        "simulation": {"n_particles": 300, "t_equilibrate": 300.0, "t_run": 6000.0, "moments_order": 8},
    }
    model = Model.binary(m1=1.0, m2=2.0, p=0.5, r=0.8, friction=0.005, bath_temperature=1.0, tau_c=25.0)
    points = [
        {"config": config, "seed": 5, "label": "a", "order": 8},
        {"model": model, "simulation": config["simulation"], "seed": 6, "label": "b", "order": 8},
        {"config": {**config, "mixture": {**config["mixture"], "restitution": 2.0}}, "label": "bad"},
    ]
    store = tmp_path / "store"
    results = run_points(points, serial=True, store=store, progress=False)
    assert [r["label"] for r in results] == ["a", "b", "bad"]
    assert [r["status"] for r in results] == ["ok", "ok", "failed"]
    assert "restitution" in results[2]["error"]
    first = results[0]
    assert isinstance(first["dataset"], xr.Dataset) and "histogram_c" in first["dataset"]
    assert first["theory"]["temperature_ratio"] == pytest.approx(
        temperature_ratio(Model.binary(m1=1.0, m2=0.5, p=0.5, r=0.5, friction=0.005,
                                       bath_temperature=1.0, tau_c=25.0)))
    assert first["simulation"]["temperature"]["dims"] == ["species"]

    computed = []
    real_point = evaluate_module.evaluate_point
    monkeypatch.setattr(evaluate_module, "evaluate_point",
                        lambda payload: computed.append(payload["index"]) or real_point(payload))
    again = run_points(list(reversed(points[:2])), serial=True, store=store, progress=False)
    assert computed == []  # found in the store, by content, whatever the order
    assert again[1]["label"] == "a"
    xr.testing.assert_identical(again[1]["dataset"], first["dataset"])
    np.testing.assert_array_equal(again[0]["simulation"]["moment"]["values"],
                                  results[1]["simulation"]["moment"]["values"])


# --------------------------------------------------------------------------
# command line and plots
# --------------------------------------------------------------------------
def test_cli_sweep_and_plot(tmp_path, capsys):
    from granmix.cli import main

    path = write(tmp_path, "zeta = {logspace = [-1, 1, 9]}\nr = [0.5, 0.8]\n")
    out = tmp_path / "sweep.nc"
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 0
    assert "18 points" in capsys.readouterr().out
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    assert "exists already" in capsys.readouterr().err
    png = tmp_path / "plot.png"
    assert main(["plot", str(out), "--x", "zeta", "--y", "temperature_ratio", "--hue", "r",
                 "--out", str(png)]) == 0
    assert png.stat().st_size > 1000 and png.read_bytes()[:4] == b"\x89PNG"
    assert main(["plot", str(out), "--x", "zeta", "--y", "temprature", "--out",
                 str(tmp_path / "p2.png")]) == 2
    assert "choose one of" in capsys.readouterr().err
    bad = write(tmp_path, "zeta = [1]\nsimulat = true\n", name="bad.toml")
    assert main(["sweep", str(bad), "--out", str(tmp_path / "b.nc")]) == 2
    assert "did you mean 'simulate'" in capsys.readouterr().err


def test_the_sweep_help_names_every_sweep_key():
    import re

    from granmix.cli.sweep import SWEEP_EPILOG
    from granmix.config import SWEEP_CONTROL_KEYS, SWEEP_MODEL_KEYS
    from granmix.sweep import RULES

    words = set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", SWEEP_EPILOG))
    assert SWEEP_MODEL_KEYS | SWEEP_CONTROL_KEYS | set(RULES) <= words


def test_plot_labels_legend_and_error_bars():
    from granmix.sweep import plot_sweep

    spec = spec_of("zeta = [0.5, 1, 2]\nr = [0.5, 0.9]\nsimulate = true\n", base=BASE + SIMULATION)
    dataset = run_sweep(spec, serial=True, progress=False, echo=None)
    figure = plot_sweep(dataset, x="zeta", y="temperature_ratio", hue="r")
    ax = figure.axes[0]
    # symbols in mathtext, as in a paper
    assert ax.get_xlabel() == r"mass ratio $\zeta = m_1/m_2$"
    assert ax.get_ylabel() == r"temperature ratio $T_1/T_2$"
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "$r$ = 0.5" in legend and "$r$ = 0.9" in legend and "exact theory" in legend
    assert len(ax.containers) == 2  # one errorbar container per r
    assert len(ax.lines) >= 2
    # one extra dimension (species) becomes the hue by itself
    figure = plot_sweep(dataset, x="zeta", y="temperature", sel={"r": 0.5})
    legend = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert "species = 1" in legend and "species = 2" in legend
    with pytest.raises(GranmixError, match="--sel"):
        plot_sweep(dataset, x="zeta", y="moment", hue="r")


def test_plot_sel_values_that_cannot_apply_are_one_line():
    from granmix.sweep import plot_sweep

    dataset = run_sweep(spec_of("zeta = [0.5, 1, 2]\nr = [0.5, 0.9]\n"), serial=True,
                        progress=False, echo=None)
    for sel, message in [({"r": "abc"}, "--sel r=abc: expected a number (the sweep's r runs "
                                        "from 0.5 to 0.9"),
                         ({"zeta": 1.0}, "--sel zeta=1.0: zeta is the --x axis")]:
        with pytest.raises(GranmixError) as error:
            plot_sweep(dataset, x="zeta", y="temperature_ratio", sel=sel)
        assert message in str(error.value) and "\n" not in str(error.value)


def test_warnings_of_a_point_are_kept_with_it():
    short = SIMULATION.replace("t_run = 4000.0", "t_run = 400.0")
    spec = spec_of("zeta = [2]\nsimulate = true\n", base=BASE + short)
    dataset = run_sweep(spec, serial=True, progress=False, echo=None)
    assert dataset.status.item() == "ok"
    assert "relaxation times" in dataset.warnings.item()
    assert dataset.attrs["n_warned"] == 1


def test_rules_and_entries_accept_a_scalar_base_restitution():
    base = BASE.replace("restitution = [[0.5, 0.5], [0.5, 0.5]]", "restitution = 0.8")
    spec = spec_of('x = [0.2]\nrule = "restitution_asymmetry"\n', base=base)
    assert spec.config(0)["mixture"]["restitution"] == [[0.8, pytest.approx(0.7)], [pytest.approx(0.7), pytest.approx(0.6)]]
    spec = spec_of("r22 = [0.4]\n", base=base)
    assert spec.config(0)["mixture"]["restitution"] == [[0.8, 0.8], [0.8, 0.4]]


def test_theory_order_beyond_the_simulated_moments_is_joined_with_nan():
    from granmix.sweep import plot_sweep

    spec = spec_of("zeta = [0.5, 2]\nsimulate = true\norder = 12\n", base=BASE + SIMULATION)
    dataset = run_sweep(spec, serial=True, progress=False, echo=None)
    assert dataset.order.values.tolist() == [2, 4, 6, 8, 10, 12]
    assert dataset.sim_moment.dims == dataset.theory_moment.dims == ("zeta", "species", "order")
    assert np.isfinite(dataset.sim_moment.sel(order=[2, 4, 6, 8])).all()
    assert np.isnan(dataset.sim_moment.sel(order=[10, 12])).all()
    assert np.isfinite(dataset.theory_moment).all()
    figure = plot_sweep(dataset, x="zeta", y="moment", sel={"order": 4, "species": 1})
    assert len(figure.axes[0].containers) == 1


def test_a_retried_point_replaces_its_failed_record(tmp_path):
    spec = spec_of("zeta = [1, 2, 3]\n")
    store = PartStore(tmp_path / "parts", spec.digest()).open()
    failed = {"index": 0, "status": "failed", "error": "x", "wall_time": 0.0}
    store.write([failed, {"index": 1, "status": "ok", "error": "", "wall_time": 0.0}])
    store.write([{"index": 0, "status": "ok", "error": "", "wall_time": 0.0}])  # sorts first by name
    assert store.load()[0]["status"] == "ok"
    store.write([failed])  # a later failure never hides a success
    assert store.load()[0]["status"] == "ok"


def test_a_message_during_the_progress_bar_gets_a_line_of_its_own(capsys, monkeypatch):
    from granmix.sweep.progress import beside_bar, progress_bar

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # a bar is drawn on terminals only
    bar = progress_bar(3, 0, True)
    bar.update(1)
    beside_bar(lambda line: print(f"granmix: {line}", file=sys.stderr), bar)("dashboard: http://x")
    bar.update(2)
    bar.close()
    err = capsys.readouterr().err
    line = next(part for part in err.split("\n") if "dashboard" in part)
    assert line.split("\r")[-1] == "granmix: dashboard: http://x"  # no bar text before it
    assert "3/3" in err


def _fake_cluster(monkeypatch):
    """Replace the Dask client by a record of the calls (the tasks then run here)."""
    import contextlib

    calls = []

    @contextlib.contextmanager
    def fake(scheduler=None, *, workers=None, echo=None):
        calls.append({"scheduler": scheduler, "workers": workers})
        yield None

    monkeypatch.setattr(execute, "dask_client", fake)
    return calls


def test_cheap_simulation_points_run_here_rather_than_on_a_new_cluster(monkeypatch):
    from granmix.sweep import runner

    calls = _fake_cluster(monkeypatch)
    spec = spec_of("zeta = [0.5, 1, 2]\nsimulate = true\nseed = 5\n", base=BASE + SIMULATION)
    lines = []
    dataset = run_sweep(spec, progress=False, echo=lines.append)
    assert calls == []  # seconds of cluster start-up would outweigh three cheap points
    assert any("running them in this process" in line for line in lines)
    serial = run_sweep(spec, serial=True, progress=False, echo=None)
    xr.testing.assert_identical(dataset.drop_vars(["wall_time", "cpu_time"]).drop_attrs(),
                                serial.drop_vars(["wall_time", "cpu_time"]).drop_attrs())
    # costly points, or workers asked for: the cluster
    monkeypatch.setattr(runner, "SERIAL_BELOW_S", 0.0)
    run_sweep(spec, progress=False, echo=None)
    monkeypatch.setattr(runner, "SERIAL_BELOW_S", 1e9)
    run_sweep(spec, workers=2, progress=False, echo=None)
    assert calls == [{"scheduler": None, "workers": None}, {"scheduler": None, "workers": 2}]


def test_plot_draws_the_theory_on_a_fine_grid_between_the_sweep_points():
    """Theory is cheap: the line is evaluated between the points, not joined from them."""
    from granmix.config import model_from_config
    from granmix.sweep import plot_sweep
    from granmix.sweep.plot import FINE_POINTS
    from granmix.theory import temperature_ratio

    spec = spec_of("zeta = {logspace = [-1, 1, 5]}\nr = [0.5, 0.9]\n")
    dataset = run_sweep(spec, serial=True, progress=False, echo=None)
    figure = plot_sweep(dataset, x="zeta", y="temperature_ratio", hue="r")
    ax = figure.axes[0]
    curves = [line for line in ax.lines if len(line.get_xdata()) > 5]
    assert len(curves) == 2
    for line, r in zip(curves, (0.5, 0.9)):
        x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        assert len(x) >= FINE_POINTS
        # through the sweep's own theory values
        at = dataset.theory_temperature_ratio.sel(r=r)
        assert np.allclose(np.interp(dataset.zeta.values, x, y), at.values, rtol=1e-12)
        # and between them the theory of that model
        k = len(x) // 3
        config = spec_of(f"zeta = [{float(x[k])!r}]\nr = [{r}]\n").config(0)
        model = model_from_config({s: config[s] for s in ("mixture", "bath", "collisions") if s in config})
        assert y[k] == pytest.approx(float(temperature_ratio(model)), rel=1e-12)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "$r$ = 0.5" in legend


def test_plot_says_when_the_theory_is_drawn_at_the_sweep_points_only():
    from granmix.sweep import plot_sweep

    spec = spec_of("tau_c = [1.0, 2.0, 4.0]\n")
    dataset = run_sweep(spec, serial=True, progress=False, echo=None)
    dataset.attrs.pop("base_config")  # a file without the sweep's config
    figure = plot_sweep(dataset, x="tau_c", y="temperature_ratio")
    legend = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert any("at the sweep's points" in text for text in legend)


def test_the_fine_theory_line_follows_a_selected_axis():
    """--sel r=0.9 draws the theory at r = 0.9 (not at the base config's r)."""
    from granmix.sweep import plot_sweep

    spec = spec_of("zeta = [0.5, 1.0, 2.0]\nr = [0.5, 0.9]\n")
    ds = run_sweep(spec, serial=True, progress=False, echo=None)
    for r in (0.5, 0.9):
        line = plot_sweep(ds, x="zeta", y="temperature_ratio", sel={"r": r}).axes[0].get_lines()[0]
        x, y = line.get_xdata(), line.get_ydata()
        at_points = [float(y[np.argmin(np.abs(x - z))]) for z in ds.zeta.values]
        assert at_points == pytest.approx(ds.theory_temperature_ratio.sel(r=r).values.tolist(),
                                          rel=1e-12)
