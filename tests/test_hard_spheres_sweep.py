"""Sweeps and plots of the hard-sphere kernel: the approximations per point, the DSMC per
point (bit-identical to a direct run), the files, the refusals."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from granmix import Model
from granmix.cli import main
from granmix.cli.hard_spheres import theory_summary
from granmix.config import model_from_config
from granmix.errors import ConfigError
from granmix.simulation.hard_spheres import BOUND_SCHEME, HardSphereRun, HardSphereSettings
from granmix.sweep import parse_sweep, run_sweep
from granmix.theory import hard_spheres as hs
from shared import HARD_SPHERE_TOML, one_line_error

BASE = HARD_SPHERE_TOML

#: a tiny DSMC: seconds per point (60 particles, 1 + 4 collisions per particle)
TINY = """\
[simulation]
n_particles = 60
t_equilibrate = 1
t_run = 4
batches = 2
"""


def spec_of(text: str):
    return parse_sweep(tomllib.loads(text), text=text)


def model_of_point(spec, index):
    config = spec.config(index)
    return model_from_config({k: v for k, v in config.items()
                              if k in ("mixture", "bath", "collisions")})


# --------------------------------------------------------------------------
# the sweep file
# --------------------------------------------------------------------------
def test_a_hard_sphere_sweep_file_parses_with_its_own_axes():
    spec = spec_of(BASE + '[sweep]\nr = [0.7, 0.9]\ndiameters = [[1.0, 1.0], [1.0, 2.0]]\n'
                   'density = 0.5\n')
    assert spec.kernel == "hard_spheres"
    assert spec.shape == (2, 2) and spec.dims == ("r", "diameters")
    config = spec.config(3)
    assert config["mixture"]["diameters"] == [1.0, 2.0]
    assert config["collisions"]["density"] == 0.5
    assert config["mixture"]["restitution"] == [[0.9, 0.9], [0.9, 0.9]]
    model = model_of_point(spec, 3)
    assert model.is_hard_spheres and float(model.collisions.density) == 0.5


@pytest.mark.parametrize("sweep, expected", [
    ("tau_c = [1, 2]", "[sweep] tau_c: not for the 'hard_spheres' kernel: the hard-sphere "
                       "collision rate follows from density and diameters"),
    ("replicas = [1, 2]\nsimulate = true", "[sweep] replicas: not for the 'hard_spheres' "
                                            "kernel: the hard-sphere simulation runs one system"),
    ("dt = 0.1\nsimulate = true", "[sweep] dt: not for the 'hard_spheres' kernel"),
    ("diameter = [[1.0, 1.0]]", "unknown key 'diameter' in [sweep]; did you mean 'diameters'?"),
    ("order = 6", "[sweep] order: not for the 'hard_spheres' kernel: its approximate theory has "
                  "no moment hierarchy"),
])
def test_what_makes_no_sense_for_hard_spheres_is_one_line(sweep, expected, tmp_path, capsys):
    path = tmp_path / "sweep.toml"
    path.write_text(BASE + f"[sweep]\nr = [0.7, 0.9]\n{sweep}\n")
    with pytest.raises(ConfigError, match=None):
        spec_of(path.read_text())
    one_line_error(capsys, main(["sweep", str(path), "--out", str(tmp_path / "s.nc")]),
                   expected)
    assert not (tmp_path / "s.nc").exists()


def test_the_maxwell_kernel_refuses_the_hard_sphere_axes_and_the_dsmc_its_settings(
        tmp_path, capsys):
    maxwell = BASE.replace('kernel = "hard_spheres"\ndensity = 1.0', "tau_c = 1.0").replace(
        "diameters = [1.0, 1.0]\n", "")
    with pytest.raises(ConfigError, match=r"\[sweep\] density: not for the 'maxwell' kernel: "
                                          "a parameter of the hard-sphere kernel"):
        spec_of(maxwell + "[sweep]\nr = [0.7, 0.9]\ndensity = [0.5, 1.0]\n")
    path = tmp_path / "sweep.toml"
    path.write_text(BASE + "[simulation]\ndt = 0.1\n[sweep]\nr = [0.7, 0.9]\nsimulate = true\n")
    one_line_error(capsys, main(["sweep", str(path), "--out", str(tmp_path / "s.nc")]),
                   "[simulation] dt = 0.1: the hard-sphere simulation has no time step")


# --------------------------------------------------------------------------
# the theory per point: approximations, named as such, equal to the functions
# --------------------------------------------------------------------------
def test_a_theory_only_sweep_holds_the_approximations_of_each_point():
    spec = spec_of(BASE + "[sweep]\nr = [0.6, 0.8, 1.0]\n")
    ds = run_sweep(spec, serial=True, progress=False, echo=None)
    assert ds.attrs["kernel"] == "hard_spheres" and "APPROXIMATE" in ds.attrs["theory"]
    assert "time as length / velocity (no tau_c)" in ds.attrs["units_convention"]
    assert (ds.status.values == "ok").all()
    for name in ("temperature_ratio_maxwellian", "temperature_ratio_first_sonine",
                 "sonine_a2_first_sonine", "temperature_maxwellian"):
        attrs = ds[f"theory_{name}"].attrs
        label = "Maxwellian" if name.endswith("maxwellian") else "first Sonine"
        assert attrs["approximation"].startswith(label), attrs
        assert label in attrs["long_name"]
    for k in range(3):
        model = model_of_point(spec, k)
        assert ds.theory_temperature_ratio_maxwellian.values[k] == pytest.approx(
            hs.maxwellian_temperature_ratio(model), rel=1e-13)
        assert ds.theory_temperature_ratio_first_sonine.values[k] == pytest.approx(
            hs.sonine_temperature_ratio(model), rel=1e-13)
        assert ds.theory_sonine_a2_first_sonine.values[k].tolist() == pytest.approx(
            hs.sonine_mixture_a2(model).tolist(), rel=1e-13, abs=1e-15)
        assert ds.theory_temperature_first_sonine.values[k].tolist() == \
            hs.sonine_temperatures(model).tolist()
        assert ds.theory_reduced_cooling_rate_first_sonine.values[k] == pytest.approx(
            hs.hcs_cooling_rate(model, 1.0), rel=1e-13)
        # one name, one meaning: the values of granmix theory --json for the same model
        summary = theory_summary(model)
        assert ds.theory_temperature_maxwellian.values[k].tolist() == \
            summary["temperatures"]["values"]
        assert ds.theory_cooling_rate_first_sonine.values[k] == pytest.approx(
            summary["cooling_rate"]["value"], rel=1e-13)
        assert ds.theory_cooling_rate_maxwellian.values[k] == pytest.approx(
            summary["cooling_rate"]["maxwellian"], rel=1e-13)
        assert ds.theory_collision_frequency_maxwellian.values[k] == pytest.approx(
            summary["collision_frequency"]["value"], rel=1e-13)
    # the exact limit: elastic spheres have equipartition and a Maxwellian (a_2 = 0)
    assert ds.theory_temperature_ratio_first_sonine.values[2] == pytest.approx(1, abs=1e-12)
    assert ds.theory_sonine_a2_first_sonine.values[2].tolist() == pytest.approx([0, 0],
                                                                                abs=1e-12)


def test_an_approximation_without_a_solution_is_nan_with_its_reason(monkeypatch):
    from granmix.errors import ParameterError

    def refuse(model):
        raise ParameterError("sonine_temperatures (free cooling): no solution found")

    monkeypatch.setattr(hs, "sonine_temperatures", refuse)
    ds = run_sweep(spec_of(BASE + "[sweep]\nr = [0.7, 0.9]\n"), serial=True, progress=False,
                   echo=None)
    assert (ds.status.values == "ok").all()
    assert np.isnan(ds.theory_temperature_ratio_first_sonine.values).all()
    assert np.isnan(ds.theory_sonine_a2_first_sonine.values).all()
    assert np.isfinite(ds.theory_temperature_ratio_maxwellian.values).all()
    assert all("temperature_first_sonine: sonine_temperatures (free cooling): no solution"
               in note for note in ds.theory_notes.values)


# --------------------------------------------------------------------------
# the DSMC per point
# --------------------------------------------------------------------------
def test_a_simulated_sweep_equals_direct_runs_with_the_points_seeds(tmp_path):
    spec = spec_of(BASE + TINY + "[sweep]\nr = [0.7, 0.9]\nsimulate = true\nseed = 11\n")
    out = tmp_path / "sweep.nc"
    ds = run_sweep(spec, output=out, serial=True, progress=False, echo=None, keep_parts=True)
    assert ds.attrs["kernel"] == "hard_spheres" and ds.attrs["bound_scheme"] == BOUND_SCHEME
    assert "collisions per particle" in ds.attrs["durations_unit"]
    for k in range(2):
        settings = HardSphereSettings(n_particles=60, equilibrate=1.0, run=4.0, batches=2,
                                      seed=spec.point_seed(k))
        result = HardSphereRun(model_of_point(spec, k), settings).drive()
        # bit-identical: the same seed gives the same numbers in the sweep as alone
        assert ds.sim_temperature.values[k].tolist() == list(result.temperatures[0])
        assert ds.sim_temperature_error.values[k].tolist() == list(result.temperatures[1])
        assert ds.sim_temperature_ratio.values[k] == result.temperature_ratio[0]
        assert ds.sim_sonine.values[k].tolist() == np.asarray(result.sonine[0]).tolist()
        assert ds.sim_moment_error.values[k].tolist() == np.asarray(result.moments[1]).tolist()
        assert ds.sim_cooling_rate.values[k] == result.cooling_per_collision[0]
        assert ds.sim_acceptance_rate.values[k] == result.acceptance
        assert ds.sim_violation_rate.values[k] == result.violation_rate
    # the names of the Maxwell sweep where the meaning is the same
    for name in ("temperature", "temperature_ratio", "moment", "sonine"):
        assert f"sim_{name}" in ds and f"sim_{name}_error" in ds
    # stored: a rerun (--force) loads the points instead of simulating them again
    import xarray as xr

    again = run_sweep(spec, output=out, serial=True, progress=False, echo=None, force=True)
    assert (again.wall_time.values == ds.wall_time.values).all()
    assert xr.load_dataset(out).attrs["kernel"] == "hard_spheres"


# --------------------------------------------------------------------------
# granmix plot
# --------------------------------------------------------------------------
def test_plot_draws_a_hard_sphere_sweep_and_a_hard_sphere_run(tmp_path, capsys):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(BASE + TINY + "[sweep]\nr = [0.7, 0.9]\nsimulate = true\nseed = 3\n")
    nc = tmp_path / "sweep.nc"
    assert main(["sweep", str(sweep), "--out", str(nc), "--serial", "--quiet"]) == 0
    png = tmp_path / "ratio.png"
    assert main(["plot", str(nc), "--x", "r", "--y", "temperature_ratio", "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    from granmix.sweep import plot_sweep
    import xarray as xr

    # a_2: the simulated sim_sonine at n = 2 beside its first Sonine approximation only
    figure = plot_sweep(xr.load_dataset(nc), x="r", y="sonine_a2", sel={"species": 2})
    legend = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert legend == ["first Sonine approximation", "DSMC (exact, ± 1 s.e.)"], legend
    figure = plot_sweep(xr.load_dataset(nc), x="r", y="temperature_ratio")
    labels = figure.axes[0].get_legend_handles_labels()[1]
    legend = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert {"Maxwellian approximation", "first Sonine approximation",
            "DSMC (exact, ± 1 s.e.)"} <= set(legend), (labels, legend)
    styles = {line.get_linestyle() for line in figure.axes[0].get_lines()}
    assert {"-", "--"} <= styles
    assert figure.axes[0].get_ylabel() == r"temperature ratio $T_1/T_2$"

    run_config = tmp_path / "run.toml"
    run_config.write_text(BASE + TINY)
    run = tmp_path / "run.nc"
    assert main(["simulate", str(run_config), "--out", str(run), "--quiet"]) == 0
    png = tmp_path / "run.png"
    assert main(["plot", str(run), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    # the drawn bins hold 5 counts or more: bins of one count, whose error bars reach down to
    # zero, stretched the log axis over some 20 decades
    import xarray as xr

    from granmix.cli.plot_run import hard_sphere_distribution_data

    ds = xr.load_dataset(run, engine="h5netcdf")
    counts = ds.histogram_speed_count.values
    assert np.any((counts > 0) & (counts < 5))  # there are such bins to leave out
    for points in hard_sphere_distribution_data(ds)["points"]:
        assert len(points["y"]) > 5 and points["counts"].min() >= 5
    capsys.readouterr()
    one_line_error(capsys, main(["plot", str(run), "--sonine-orders", "2",
                                 "--out", str(tmp_path / "r2.png")]),
                   "--sonine-orders 2: a hard-sphere run has no exact P_a(v)")


def test_the_run_plot_compares_the_moments_with_the_first_sonine_distributions_moments():
    from granmix.cli.plot_run import hard_sphere_moment_data
    from granmix.simulation.hard_spheres import simulate_hard_spheres

    model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.8,
                               diameters=[1.0, 1.0], density=1.0, dimension=3)
    result = simulate_hard_spheres(model, HardSphereSettings(n_particles=60, equilibrate=1.0,
                                                             run=4.0, batches=2, seed=1))
    data = hard_sphere_moment_data(result.dataset())
    a2 = hs.sonine_mixture_a2(model)
    k = data["lines"][1]["x"]
    assert data["lines"][1]["y"].tolist() == pytest.approx((1 + a2[0] * k * (k - 1) / 2).tolist())
    # k = 2: <c^4>/<c^4>_M = 1 + a_2, the run's own a_2
    for a in range(2):
        assert data["points"][a]["x"][0] == 2
        assert data["points"][a]["y"][0] == pytest.approx(1 + result.sonine_a2[0][a], rel=1e-12)


def test_plot_names_a_diameters_axis_by_its_lists(tmp_path, capsys):
    """--sel diameters=1,2 is the list [1, 2] (the axis' index, --sel diameters=1, too);
    the legend, the title and the abscissa's ticks show the lists, not the index."""
    import xarray as xr

    from granmix.sweep import plot_sweep

    sweep = tmp_path / "sweep.toml"
    sweep.write_text(BASE + "[sweep]\nr = [0.5, 0.9]\ndiameters = [[1.0, 1.0], [1.0, 2.0]]\n")
    nc = tmp_path / "sweep.nc"
    assert main(["sweep", str(sweep), "--out", str(nc), "--serial", "--quiet"]) == 0
    dataset = xr.load_dataset(nc)
    ratio = dataset.theory_temperature_ratio_maxwellian.isel(diameters=1).values
    for pick in ("1,2", "1"):
        figure = plot_sweep(dataset, x="r", y="temperature_ratio_maxwellian",
                            sel={"diameters": pick})
        line = figure.axes[0].get_lines()[0]
        drawn = dict(zip(line.get_xdata(), line.get_ydata()))
        assert [drawn[0.5], drawn[0.9]] == pytest.approx(ratio.tolist(), rel=1e-12)
        assert figure.axes[0].get_title() == "diameters = [1, 2]"
    figure = plot_sweep(dataset, x="r", y="temperature_ratio", hue="diameters")
    legend = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert legend[:2] == ["diameters = [1, 1]", "diameters = [1, 2]"], legend
    figure = plot_sweep(dataset, x="diameters", y="temperature_ratio", hue="r")
    assert [t.get_text() for t in figure.axes[0].get_xticklabels()] == ["[1, 1]", "[1, 2]"]
    capsys.readouterr()
    one_line_error(capsys, main(["plot", str(nc), "--x", "r", "--y", "temperature_ratio",
                                 "--sel", "diameters=1,3", "--out", str(tmp_path / "p.png")]),
                   "--sel diameters=1,3: expected one of the sweep's diameters lists, "
                   "comma-separated (1,1 or 1,2), or its index 0..1")


# --------------------------------------------------------------------------
# the command line end to end, in fresh processes
# --------------------------------------------------------------------------
@pytest.mark.integration
def test_granmix_sweep_then_plot_of_a_hard_sphere_mixture(tmp_path):
    import os

    sweep = tmp_path / "sweep.toml"
    sweep.write_text(BASE + TINY + "[sweep]\nr = [0.7, 0.8, 0.9]\nsimulate = true\nseed = 4\n")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    nc = tmp_path / "sweep.nc"
    done = subprocess.run([sys.executable, "-m", "granmix", "sweep", str(sweep), "--out",
                           str(nc), "--serial", "--quiet"], capture_output=True, text=True,
                          env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "3 points (r 3), 3 ok, 0 failed" in done.stdout
    png = tmp_path / "ratio.png"
    done = subprocess.run([sys.executable, "-m", "granmix", "plot", str(nc), "--x", "r", "--y",
                           "temperature_ratio", "--out", str(png)], capture_output=True,
                          text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    assert png.stat().st_size > 10_000
    import xarray as xr

    ds = xr.load_dataset(nc)
    assert ds.attrs["kernel"] == "hard_spheres" and ds.attrs["bound_scheme"] == BOUND_SCHEME
    assert np.isfinite(ds.sim_temperature_ratio.values).all()
    assert json.loads(ds.attrs["base_config"])["collisions"]["kernel"] == "hard_spheres"
    assert math.isfinite(float(ds.theory_temperature_ratio_first_sonine.values[0]))


@pytest.mark.integration
def test_the_example_sweep_measures_what_the_readme_quotes(tmp_path):
    """examples/sweep_hard_spheres_tempratio.toml as the README runs it: its quoted T1/T2
    at r = 0.2 and 0.8, each with its error and both approximations."""
    root = Path(__file__).resolve().parents[1]
    out = tmp_path / "hs_tempratio.nc"
    assert main(["sweep", str(root / "examples" / "sweep_hard_spheres_tempratio.toml"),
                 "--out", str(out), "--quiet"]) == 0
    import xarray as xr

    dataset = xr.load_dataset(out)
    readme = " ".join((root / "README.md").read_text(encoding="utf-8").split())
    for r in (0.2, 0.8):
        point = dataset.sel(r=r)
        quoted = (f"{float(point.sim_temperature_ratio):.5f} +- "
                  f"{float(point.sim_temperature_ratio_error):.5f} at r = {r:g} (first Sonine "
                  f"{float(point.theory_temperature_ratio_first_sonine):.5f}, Maxwellian "
                  f"{float(point.theory_temperature_ratio_maxwellian):.5f}")
        assert quoted in readme, quoted
    assert np.all(dataset.sim_violations == 0)
    assert np.all((0.70 < dataset.sim_acceptance_rate) & (dataset.sim_acceptance_rate < 0.73))
