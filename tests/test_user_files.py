"""What a user meets first: files that describe themselves, one command-line habit, logs."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from granmix.cli import main
from granmix.io import StageLog, progress
from shared import PAPER_TOML

SMALL_RUN = PAPER_TOML + """\
[simulation]
n_particles = 400
t_equilibrate = 100.0
t_run = 500.0
seed = 3
moments_order = 8
"""


@pytest.fixture
def small_run(tmp_path):
    path = tmp_path / "run.toml"
    path.write_text(SMALL_RUN)
    return path


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    """One small run file, for the tests that read one."""
    directory = tmp_path_factory.mktemp("run")
    (directory / "run.toml").write_text(SMALL_RUN)
    out = directory / "run.nc"
    assert main(["simulate", str(directory / "run.toml"), "--out", str(out), "--quiet"]) == 0
    return out


# --------------------------------------------------------------------------
# progress: a bar on a terminal only, one line per stage in a log
# --------------------------------------------------------------------------
def test_progress_on_a_log_is_one_line_per_stage():
    log = io.StringIO()
    bar = progress(10.0, desc="task", unit="time", stream=log,
                   stages=[(3.0, "equilibrating"), (10.0, "measuring")])
    assert isinstance(bar, StageLog)
    for _ in range(10):
        bar.update(1.0)
    bar.close()
    lines = log.getvalue().splitlines()
    assert [line.split(" (")[0] for line in lines] == [
        "task: equilibrating", "task: measuring", "task: done"]
    assert "\r" not in log.getvalue()


def test_progress_quiet_shows_nothing():
    log = io.StringIO()
    bar = progress(5, desc="sweep", unit="point", stream=log, enabled=False)
    bar.update(5)
    bar.close()
    assert log.getvalue() == ""


def test_simulate_into_a_log_has_no_bar(tmp_path, small_run, capsys):
    """stderr captured (not a terminal): stage lines, no carriage returns of a bar."""
    assert main(["simulate", str(small_run), "--out", str(tmp_path / "run.nc")]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err
    assert "equilibrating" in err and "measuring" in err and "done" in err


# --------------------------------------------------------------------------
# CSV files read as they come, metadata in a JSON sidecar
# --------------------------------------------------------------------------
def _read_both_ways(path):
    """The CSV through numpy.genfromtxt, and through pandas where it is installed."""
    table = np.genfromtxt(path, names=True, delimiter=",")
    assert not np.isnan(table[table.dtype.names[0]]).any()
    try:
        import pandas as pd
    except ImportError:
        return table, None
    frame = pd.read_csv(path)
    assert list(frame.columns) == list(table.dtype.names)
    assert len(frame) == len(table)
    return table, frame


def test_pdf_csv_reads_with_pandas_and_numpy(tmp_path, capsys):
    out = tmp_path / "pdf.csv"
    assert main(["pdf", "--out", str(out), "--points", "21", "--sonine-orders", "2,4",
                 "--convergence", str(tmp_path / "conv.csv"), "--convergence-orders", "2,4"]) == 0
    table, frame = _read_both_ways(out)
    assert table.dtype.names[:4] == ("v", "c1", "P1", "f1")
    assert len(table) == 21
    if frame is not None:
        assert frame["P1"].dtype == float and np.allclose(frame["v"], table["v"])
    meta = json.loads((tmp_path / "pdf.csv.json").read_text())
    assert meta["parameters"]["masses"] == [1.0, 0.5]  # numbers, not strings
    assert meta["sonine_orders"] == [2, 4]
    assert "P{a}" in meta["columns"]
    conv, _ = _read_both_ways(tmp_path / "conv.csv")
    assert set(conv["species"]) == {1.0, 2.0}  # 1-based
    assert (tmp_path / "conv.csv.json").is_file()


def test_pdf_without_out_prints_the_csv(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["pdf", "--points", "11", "--sonine-orders", "2"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0].split(",")[:2] == ["v", "c1"] and len(lines) == 12
    assert list(tmp_path.iterdir()) == []  # nothing written


# --------------------------------------------------------------------------
# one species needs no fractions
# --------------------------------------------------------------------------
def test_one_species_from_masses_alone(capsys):
    assert main(["theory", "--masses", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["parameters"]["fractions"] == [1.0]
    assert result["parameters"]["restitution"] == [[0.5]]  # the default's one value


def test_three_species_from_masses_alone_ask_for_fractions(capsys):
    assert main(["theory", "--masses", "1,2,3"]) == 2
    assert ("--masses 1,2,3: 3 species, but the config's fractions are for 2; give --fractions"
            in capsys.readouterr().err)


# --------------------------------------------------------------------------
# every [simulation] key a flag; results on stdout without --out
# --------------------------------------------------------------------------
def test_every_simulation_key_has_a_flag(capsys):
    from granmix.config import SIMULATION_KEYS

    assert main(["simulate", "--help"]) == 0
    text = capsys.readouterr().out
    for key in SIMULATION_KEYS:
        assert "--" + key.replace("_", "-") + " " in text, key


def test_simulate_flags_override_the_file_and_print_without_out(tmp_path, small_run, capsys,
                                                                 monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(small_run), "--json", "--quiet", "--seed", "11",
                 "--n-particles", "300", "--t-run", "400", "--scheme", "paper",
                 "--replicas", "2", "--moments-order", "4"]) == 0
    result = json.loads(capsys.readouterr().out)
    run = result["run"]
    assert (run["seed"], run["n_particles"], run["replicas"], run["scheme"]) == (11, 300, 2, "paper")
    assert result["moments"]["orders"] == [2, 4]  # moments_order 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.toml"]  # nothing written


def test_resume_without_config_keeps_the_checkpoints_settings(tmp_path, capsys):
    assert main(["simulate", "--resume", str(tmp_path / "x.ckpt"), "--seed", "4"]) == 2
    assert "--seed 4: a resumed run keeps the settings" in capsys.readouterr().err


def test_sweep_model_flags_change_the_base_not_the_axes(tmp_path, capsys):
    import xarray as xr

    from granmix import Model
    from granmix.theory import temperature_ratio

    path = tmp_path / "sweep.toml"
    path.write_text(SMALL_RUN.split("[simulation]")[0] + "[sweep]\nr = [0.5, 0.8]\n")
    out = tmp_path / "sweep.nc"
    assert main(["sweep", str(path), "--out", str(out), "--quiet", "--serial",
                 "--tau-c", "5", "--masses", "1,0.25"]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as sweep:
        name = "temperature_ratio" if "temperature_ratio" in sweep else "theory_temperature_ratio"
        values = sweep[name].values
    for k, r in enumerate((0.5, 0.8)):
        model = Model.binary(m1=1.0, m2=0.25, p=0.5, r=r, friction=0.005, bath_temperature=1.0,
                             tau_c=5.0)
        assert values[k] == pytest.approx(float(temperature_ratio(model)), rel=1e-12)


# --------------------------------------------------------------------------
# a model is exact or float throughout
# --------------------------------------------------------------------------
def test_one_float_makes_the_whole_model_float():
    from fractions import Fraction

    from granmix import Model

    model = Model.binary(m1=1, m2=0.5, p=Fraction(1, 2), r=Fraction(1, 2),
                         friction=Fraction(1, 200), bath_temperature=1, tau_c=25)
    assert not model.is_exact()
    numbers = [*model.masses, *model.fractions, *model.restitution[0], model.bath.friction,
               model.bath.noise, model.tau_c]
    assert all(type(x) is float for x in numbers)
    assert model.describe()["masses"] == [1.0, 0.5]
    exact = Model.binary(m1=1, m2=Fraction(1, 2), p=Fraction(1, 2), r=Fraction(1, 2),
                         friction=Fraction(1, 200), bath_temperature=1, tau_c=25)
    assert exact.is_exact() and exact.masses == (Fraction(1), Fraction(1, 2))


# --------------------------------------------------------------------------
# the run file describes itself
# --------------------------------------------------------------------------
def test_run_file_is_self_describing(run_file):
    import xarray as xr

    with xr.open_dataset(run_file, engine="h5netcdf") as run:
        for name in [*run.data_vars, *run.coords]:
            assert run[name].attrs.get("long_name"), name
            assert "units" in run[name].attrs, name
        assert run["temperature"].attrs["units"] == "energy"
        assert run["v"].attrs["units"] == "velocity"
        assert run.species.values.tolist() == [1, 2]  # 1-based labels
        assert run.order.values.tolist() == [2, 4, 6, 8]
        assert run.sonine_order.values.tolist() == [2, 3, 4]
        assert run["mass"].values.tolist() == [1.0, 0.5]  # numbers, per species
        assert run["restitution"].dims == ("species", "partner")
        assert run.attrs["tau_c"] == 25.0 and run.attrs["friction"] == 0.005
        assert "energy" in run.attrs["units_convention"]
        assert json.loads(run.attrs["model"])["masses"] == [1.0, 0.5]
        assert not [key for key in run.attrs if key.startswith("model_")]


def test_run_file_and_sweep_share_one_vocabulary():
    from granmix.names import attrs
    from granmix.sweep.results import THEORY_ATTRS

    for name in ("temperature", "moment", "sonine", "temperature_ratio"):
        assert THEORY_ATTRS[name] == attrs(name)


def test_show_reads_without_xarray_the_same_summary(run_file):
    from granmix.cli.simulate import summary, table
    from granmix.simulation.run_file import RunSummary, load_run

    light, full = RunSummary(run_file), load_run(run_file)
    assert json.dumps(summary(light)) == json.dumps(summary(full))
    assert table(light) == table(full)
