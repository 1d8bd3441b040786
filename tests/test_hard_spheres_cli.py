"""Hard spheres on the command line: theory, simulate, show; the run file; resume; refusals."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from granmix import Model
from granmix.cli import main
from granmix.simulation.hard_spheres import (BOUND_SCHEME, HardSphereInterrupted, HardSphereRun,
                                             HardSphereSettings, simulate_hard_spheres)
from granmix.theory import hard_spheres as hs
from shared import (HARD_SPHERE_TOML, SMALL_HARD_SPHERE_RUN, interrupt_while_measuring,
                    one_line_error)

MIXTURE = HARD_SPHERE_TOML

SMALL = SMALL_HARD_SPHERE_RUN

ONE_SPECIES = """\
[mixture]
masses = [1.0]
restitution = 0.9
diameters = [1.0]
[collisions]
kernel = "hard_spheres"
density = 0.5
[bath]
friction = 0.0
noise = 1.0
"""


@pytest.fixture
def mixture(tmp_path):
    path = tmp_path / "spheres.toml"
    path.write_text(MIXTURE + SMALL)
    return path


# --------------------------------------------------------------------------
# granmix theory: the approximations, labelled
# --------------------------------------------------------------------------
def test_theory_prints_the_approximations_each_labelled(mixture, capsys):
    assert main(["theory", str(mixture)]) == 0
    text = capsys.readouterr().out
    model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.8,
                               diameters=[1.0, 1.0], density=1.0)
    ratio = hs.maxwellian_temperature_ratio(model)
    assert "APPROXIMATE: hard spheres have no exact kinetic theory" in text
    assert f"temperature ratio T1/T2 = {ratio:.10g} (Maxwellian approximation)" in text
    zeta = hs.hcs_cooling_rate(model, 1.0)
    assert f"t_0 = 2 / zeta(T(0)) = {2 / zeta:.10g} at T(0) = 1" in text
    # every line with a computed number names its approximation (or is a parameter)
    for line in text.splitlines()[2:]:
        if line.startswith(("mass", "fraction", "diameter", "  ", "a_2: ")):
            continue
        assert "approximation" in line, line


def test_theory_of_a_mixture_sets_both_approximations_side_by_side(mixture, capsys):
    """A binary mixture: the Maxwellian and the first Sonine temperatures and ratio, and
    every species' a_2 (first Sonine), each labelled; show's deviations for both."""
    assert main(["theory", str(mixture), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.8,
                               diameters=[1.0, 1.0], density=1.0)
    assert summary["temperature_ratio"] == {
        "value": pytest.approx(hs.maxwellian_temperature_ratio(model), rel=1e-12),
        "approximation": "Maxwellian approximation"}
    assert summary["temperature_ratio_first_sonine"] == {
        "value": pytest.approx(hs.sonine_temperature_ratio(model), rel=1e-12),
        "approximation": "first Sonine approximation"}
    assert summary["temperatures_first_sonine"]["values"] == pytest.approx(
        list(hs.sonine_temperatures(model)), rel=1e-12)
    assert summary["sonine_a2"]["values"] == pytest.approx(
        list(hs.sonine_mixture_a2(model)), rel=1e-12)
    assert summary["sonine_a2"]["approximation"] == "first Sonine approximation"


def test_theory_json_one_species_has_a2_and_the_sonine_cooling_rate(tmp_path, capsys):
    path = tmp_path / "one.toml"
    path.write_text(ONE_SPECIES.replace("[bath]\nfriction = 0.0\nnoise = 1.0\n", "")
                    .replace("restitution = 0.9\n", "restitution = 0.9\ndimension = 3\n"))
    assert main(["theory", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    model = Model.hard_spheres(masses=[1.0], restitution=0.9, diameters=[1.0], density=0.5)
    assert out["approximate"] is True and "no exact kinetic theory" in out["note"]
    assert out["sonine_a2"] == {"values": [hs.sonine_a2(model)],
                                "approximation": "first Sonine approximation"}
    assert out["temperatures"]["approximation"] == "Maxwellian approximation"
    a2 = hs.sonine_a2(model)
    zeta = hs.hcs_cooling_rate(model, 1.0)
    assert zeta == pytest.approx(hs.hcs_cooling_rate(model, 1.0, sonine=False)
                                 * (1 + 3 * a2 / 16), rel=1e-14)
    nu = hs.collision_frequencies(model, [1.0])[0, 0] * (1 - a2 / 16)
    assert out["cooling_rate"]["value"] == pytest.approx(zeta / nu, rel=1e-14)
    assert out["cooling_rate"]["approximation"] == "first Sonine approximation"
    assert out["reduced_cooling_rate"]["value"] == pytest.approx(zeta / 0.5, rel=1e-14)
    assert out["haff"]["t_0_at_unit_temperature"] == pytest.approx(2 / zeta, rel=1e-14)
    # one species: its own nu, first Sonine as the value; the Maxwellian one is, in d = 3,
    # the elastic gas's 4 n sigma^2 sqrt(pi T / m)
    assert out["collision_frequency"]["per_species"] == [out["collision_frequency"]["value"]]
    assert out["collision_frequency"]["per_species_approximation"] == "first Sonine approximation"
    assert hs.collision_frequencies(model, [1.0])[0, 0] == pytest.approx(
        4 * 0.5 * math.sqrt(math.pi), rel=1e-12)


def test_theory_driven_and_flags(tmp_path, capsys):
    path = tmp_path / "wn.toml"
    path.write_text(ONE_SPECIES)
    assert main(["theory", str(path), "--json", "--density", "0.25", "--contact-value", "2",
                 "--diameters", "1.5"]) == 0
    out = json.loads(capsys.readouterr().out)
    model = Model.hard_spheres(masses=[1.0], restitution=0.9, diameters=[1.5], density=0.25,
                               contact_value=2, noise=1.0, dimension=1)
    assert out["parameters"]["collisions"] == {"kernel": "hard_spheres", "diameters": [1.5],
                                               "density": 0.25, "contact_value": 2.0}
    assert out["temperatures"]["values"] == pytest.approx(
        list(hs.maxwellian_temperatures(model)), rel=1e-14)
    assert out["state"] == "stationary, white noise" and "cooling_rate" not in out
    # the Maxwell kernel's default mixture, turned into hard spheres by flags alone
    assert main(["theory", "--kernel", "hard_spheres", "--diameters", "1,1", "--density", "1",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["state"] == "stationary, Ornstein-Uhlenbeck bath"


@pytest.mark.parametrize("argv, expected", [
    (["--kernel", "hard_sphere"], "--kernel hard_sphere: expected one of maxwell, hard_spheres; "
                                  "did you mean 'hard_spheres'?"),
    (["--density", "-1"], "density = -1.0: must be > 0"),
    (["--diameters", "1,2,3"], "diameters = [1.0, 2.0, 3.0]: expected 2 entries (one per "
                               "species), got 3"),
    (["--diameters", "1,x"], "--diameters = '1,x': expected comma-separated numbers"),
    (["--contact-value", "0"], "contact_value = 0.0: must be > 0"),
    (["--tau-c", "2"], "--tau-c 2: not a parameter of the 'hard_spheres' kernel"),
    (["--exact"], "--exact: the hard-sphere theory has no moment hierarchy"),
    (["--particles", "100"], "--particles: the hard-sphere theory has no moment hierarchy"),
    # flags that lack what the config has, named as given (not as a missing [section] key)
    (["--noise", "1"], "--noise 1: the config has no [bath] (free cooling); give --friction"),
    (["--masses", "1,2,3"], "--masses 1,2,3: 3 species, but the config's fractions are for 2"),
])
def test_bad_input_is_one_line_exit_2(mixture, capsys, argv, expected):
    one_line_error(capsys, main(["theory", str(mixture), *argv]), expected)


def test_a_run_file_plot_refuses_the_sweep_flags(tmp_path, mixture, capsys):
    run = tmp_path / "run.nc"
    assert main(["simulate", str(mixture), "--out", str(run), "--quiet"]) == 0
    capsys.readouterr()
    one_line_error(capsys, main(["plot", str(run), "--x", "r", "--out", str(tmp_path / "p.png")]),
                   "--x: a run file")


def test_a_theory_section_in_a_hard_sphere_config_is_refused(tmp_path, capsys):
    """As --order and --exact are (it was ignored)."""
    path = tmp_path / "spheres.toml"
    path.write_text(MIXTURE + "[theory]\norder = 4\n")
    one_line_error(capsys, main(["theory", str(path)]),
                   "[theory] order: the hard-sphere theory has no moment hierarchy")


@pytest.mark.parametrize("flag", ["--density", "--diameters", "--contact-value"])
def test_a_hard_sphere_flag_on_the_maxwell_kernel_is_named_as_given(capsys, flag):
    one_line_error(capsys, main(["theory", flag, "1"]),
                   f"{flag}: not a parameter of the 'maxwell' kernel; give --kernel hard_spheres")


def test_a_wrong_kernel_in_the_file_is_one_line(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(MIXTURE.replace('"hard_spheres"', '"hardspheres"'))
    one_line_error(capsys, main(["theory", str(path)]),
                   "kernel = 'hardspheres': expected one of 'maxwell', 'hard_spheres'; did you "
                   "mean 'hard_spheres'?")


# --------------------------------------------------------------------------
# granmix simulate: refusals
# --------------------------------------------------------------------------
@pytest.mark.parametrize("argv, expected", [
    (["--replicas", "2"], "[simulation] replicas = 2 (--replicas): the hard-sphere simulation "
                          "runs one system"),
    (["--threads", "2"], "(--threads): the hard-sphere simulation runs on one thread"),
    (["--scheme", "paper"], "the hard-sphere simulation has the scheme 'exact' only"),
    (["--dt", "0.1"], "(--dt): the hard-sphere simulation has no time step"),
    (["--histogram-v-max", "10"], "records histograms of c = (v - u) / sqrt(2 T_a / m_a) "
                                  "only (histogram_c_max), none of v"),
    (["--histogram-bins", "0"], "histogram_bins = 0: expected an integer in [1, 100000]"),
    (["--initial-temperatures", "1,2"], "starts every species at one temperature"),
    (["--moments-order", "2"], "moments_order = 2: expected an even integer in [4, 64]"),
    (["--n-particles", "3"], "n_particles = 3: expected an integer in [4, 2^31)"),
])
def test_simulate_refuses_what_the_scheme_has_no_use_for(mixture, tmp_path, capsys, argv,
                                                         expected):
    code = main(["simulate", str(mixture), "--out", str(tmp_path / "run.nc"), "--quiet", *argv])
    one_line_error(capsys, code, expected)
    assert not (tmp_path / "run.nc").exists()


# --------------------------------------------------------------------------
# granmix simulate and show, end to end (in this process: seconds)
# --------------------------------------------------------------------------
def test_simulate_writes_a_self_describing_run_file_and_show_sets_the_theory_beside(
        mixture, tmp_path, capsys):
    import xarray as xr

    run = tmp_path / "run.nc"
    assert main(["simulate", str(mixture), "--out", str(run), "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    assert not (tmp_path / "run.nc.ckpt").exists()
    ds = xr.load_dataset(run)
    for name in ds.variables:
        assert {"long_name", "units"} <= set(ds[name].attrs), name
    assert ds.attrs["kernel"] == "hard_spheres" and ds.attrs["scheme"] == "exact"
    assert ds.diameter.values.tolist() == [1.0, 1.0]
    assert ds.attrs["density"] == 1.0 and ds.attrs["contact_value"] == 1.0
    assert ds.attrs["seed"] == 5 and ds.attrs["n_particles"] == 600
    assert ds.attrs["bound_scheme"] == BOUND_SCHEME and "per-particle speed bounds" in BOUND_SCHEME
    assert 0 < ds.attrs["acceptance_rate"] < 1
    assert ds.attrs["acceptance_rate"] == ds.attrs["n_collisions"] / ds.attrs["candidates"]
    assert ds.attrs["violation_rate"] == ds.attrs["violations"] / ds.attrs["n_collisions"]
    assert json.loads(ds.attrs["provenance"])["granmix_version"]
    # the collisions per particle counted while measuring: a driven run's snapshots are
    # sample_every / nu apart in time, so about the 30 asked for
    assert ds.attrs["collisions_run_measured"] == 2 * ds.attrs["n_collisions"] / 600
    assert abs(ds.attrs["collisions_run_measured"] / 30 - 1) < 0.1
    assert ds.attrs["durations_unit"] == "collisions per particle"
    assert "time as length / velocity (no tau_c)" in ds.attrs["units_convention"]
    for name in ("temperature", "temperature_ratio", "moment", "sonine", "cooling_rate",
                 "reduced_cooling_rate", "reduced_collision_frequency"):
        assert np.all(ds[f"{name}_error"].values > 0), name
    assert ds.order.values.tolist() == [2, 4, 6, 8]
    # the same numbers as the Python API with the same settings
    model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.8,
                               diameters=[1.0, 1.0], density=1.0)
    result = simulate_hard_spheres(model, HardSphereSettings(
        n_particles=600, equilibrate=3.0, run=30.0, batches=10, seed=5))
    assert ds.temperature.values.tolist() == list(result.temperatures[0])
    assert float(ds.reduced_cooling_rate) == result.cooling_rate[0]
    # T_a / T from <|v|^2> at T = 1, and a_2 from <|v|^4> / <|v|^2>^2
    assert ds.temperature.values == pytest.approx(ds.mass.values * ds.moment.values[:, 0] / 3,
                                                  rel=1e-12)
    assert ds.sonine.values[:, 0] == pytest.approx(result.sonine_a2[0], rel=1e-10)

    assert main(["show", str(run)]) == 0
    text = capsys.readouterr().out
    assert "scheme exact (thinning), N = 600, seed 5" in text
    assert "the measured deviation of the APPROXIMATE theory" in text
    ratio = hs.maxwellian_temperature_ratio(model)
    line = next(line for line in text.splitlines() if line.startswith("T1/T2"))
    assert f"{ratio:.6g}" in line and line.endswith("Maxwellian approximation")
    assert main(["show", str(run), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    value, error = info["temperature_ratio"]
    assert info["deviation"]["temperature_ratio"] == pytest.approx((value - ratio) / error)
    assert info["theory"]["approximate"] is True
    assert info["run"]["violations"] == 0


def test_simulate_without_out_prints_the_summary(tmp_path, capsys):
    path = tmp_path / "wn.toml"
    path.write_text(ONE_SPECIES + SMALL)
    assert main(["simulate", str(path), "--json", "--quiet", "--seed", "6",
                 "--replicas", "1"]) == 0
    info = json.loads(capsys.readouterr().out)
    model = Model.hard_spheres(masses=[1.0], restitution=0.9, diameters=[1.0], density=0.5,
                               noise=1.0, dimension=1)
    assert info["kernel"] == "hard_spheres" and "collision_frequency" in info
    assert info["theory"]["sonine_a2"]["values"] == [hs.sonine_a2(model)]
    assert info["deviation"]["sonine_a2"][0] == pytest.approx(
        (info["sonine"]["values"][0][0][0] - hs.sonine_a2(model))
        / info["sonine"]["values"][0][0][1])
    assert list(tmp_path.iterdir()) == [path]


def test_an_elastic_mixture_in_free_cooling_has_no_deviation_in_its_cooling_rate(capsys):
    """zeta / nu = 0 +- 0 against the theory's 0: an identity, no z (blank, JSON null);
    the elastic a_2 = -0.0 of the theory is printed 0."""
    argv = ["simulate", "--kernel", "hard_spheres", "--masses", "1,2", "--fractions",
            "0.5,0.5", "--diameters", "1,1", "--density", "1", "--restitution", "1",
            "--dimension", "3", "--friction", "0", "--noise", "0", "--n-particles", "600",
            "--t-equilibrate", "3", "--t-run", "30", "--batches", "10", "--seed", "5",
            "--quiet"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.startswith("zeta / nu"))
    assert row.split()[3:6] == ["0", "+-", "0"] and row.split()[6:8] == ["0", "first"], row
    assert "+inf" not in out and " -0 " not in out, out
    assert main([*argv, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["deviation"]["cooling_rate"] is None


# --------------------------------------------------------------------------
# interruption and resume
# --------------------------------------------------------------------------
SETTINGS = HardSphereSettings(n_particles=400, equilibrate=4.0, run=24.0, batches=6, seed=9)
MODEL = Model.hard_spheres(masses=[1.0, 2.0], fractions=[0.5, 0.5], restitution=0.7,
                           diameters=[1.0, 1.5], density=1.0, friction=1.0,
                           bath_temperature=1.0, dimension=2)


def _numbers(result):
    return (list(result.temperatures[0]), list(result.temperatures[1]),
            result.temperature_ratio, result.moments[0].tolist(), result.sonine[1].tolist(),
            result.collision_frequency, result.candidates, result.collisions,
            result.violations, result.physical_time)


def test_a_resumed_run_is_bit_identical(tmp_path):
    whole = HardSphereRun(MODEL, SETTINGS).drive()
    for stop in (2, 9):  # while equilibrating, and while measuring
        run = HardSphereRun(MODEL, SETTINGS)
        for k, _ in enumerate(run.chunks()):
            if k + 1 == stop:
                break
        run.save(tmp_path / "ckpt")
        resumed = HardSphereRun.from_checkpoint(tmp_path / "ckpt", MODEL, SETTINGS).drive()
        assert _numbers(resumed) == _numbers(whole)


def test_a_signal_saves_the_checkpoint_and_what_was_measured(tmp_path):
    run = HardSphereRun(MODEL, SETTINGS)
    chunks = run.chunks()
    for _ in range(8):
        next(chunks)
    with pytest.raises(HardSphereInterrupted) as stop:
        run.drive(checkpoint=tmp_path / "ckpt", received=[signal.SIGTERM])
    assert stop.value.checkpoint == tmp_path / "ckpt"
    partial = stop.value.partial
    assert not partial.complete and partial.snapshots == run.snapshots_done >= 2
    assert partial.dataset().attrs["complete"] == 0
    # a checkpoint for another model, or a damaged one, is refused
    from granmix.errors import CheckpointError

    other = Model.hard_spheres(masses=[1.0, 2.0], fractions=[0.5, 0.5], restitution=0.8,
                               diameters=[1.0, 1.5], density=1.0, friction=1.0,
                               bath_temperature=1.0, dimension=2)
    with pytest.raises(CheckpointError, match="written for a different model"):
        HardSphereRun.from_checkpoint(tmp_path / "ckpt", other)
    data = (tmp_path / "ckpt").read_bytes()
    (tmp_path / "bad").write_bytes(data[:-10])
    with pytest.raises(CheckpointError, match="truncated"):
        HardSphereRun.from_checkpoint(tmp_path / "bad")
    # a checkpoint of the version with one random stream and no stored bounds
    from granmix.simulation import checkpoint

    meta, arrays = checkpoint.read(tmp_path / "ckpt")
    arrays = {name: value for name, value in arrays.items() if name != "w"}
    arrays["rng"] = arrays["rng"][0]
    checkpoint.write(tmp_path / "old", meta, arrays)
    with pytest.raises(CheckpointError, match="of an earlier granmix"):
        HardSphereRun.from_checkpoint(tmp_path / "old")
    # a checkpoint of the version whose histograms had no batches
    meta, arrays = checkpoint.read(tmp_path / "ckpt")
    arrays["hist_c"], arrays["hist_speed"] = (arrays[k].sum(axis=0) for k in ("hist_c",
                                                                             "hist_speed"))
    checkpoint.write(tmp_path / "unbatched", meta, arrays)
    with pytest.raises(CheckpointError, match="of an earlier granmix"):
        HardSphereRun.from_checkpoint(tmp_path / "unbatched")
    assert _numbers(HardSphereRun.from_checkpoint(tmp_path / "ckpt").drive()) == \
        _numbers(HardSphereRun(MODEL, SETTINGS).drive())


@pytest.mark.integration
def test_sigint_keeps_the_measurement_and_the_resume_line_finishes_it(tmp_path):
    """The command line as a user runs it: Ctrl-C, then the printed resume command."""
    config = tmp_path / "spheres.toml"
    # long enough (some 7 s here) that the signal always arrives while it measures
    config.write_text(MIXTURE + SMALL.replace("t_run = 30", "t_run = 10000")
                      .replace("n_particles = 600", "n_particles = 4000"))
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    command = [sys.executable, "-m", "granmix", "simulate", str(config), "--out",
               str(tmp_path / "run.nc")]
    err = interrupt_while_measuring(command, env=env, cwd=tmp_path)
    assert "checkpoint saved to" in err and "measured so far" in err, err
    resume = next(line for line in err.splitlines() if "resume with:" in line)
    assert resume.endswith(f"--out {tmp_path / 'run.nc'} --resume {tmp_path / 'run.nc.ckpt'}")
    assert main(["show", str(tmp_path / "run.partial.nc")]) == 0
    argv = resume.split("resume with: granmix ")[1].split()
    assert subprocess.run([sys.executable, "-m", "granmix", *argv, "--quiet"], env=env,
                          cwd=tmp_path, timeout=600).returncode == 0
    assert (tmp_path / "run.nc").is_file() and not (tmp_path / "run.nc.ckpt").exists()
    assert not (tmp_path / "run.partial.nc").exists()


def test_simulate_resumes_a_hard_sphere_checkpoint_without_its_config(tmp_path, capsys):
    import xarray as xr

    run = HardSphereRun(MODEL, SETTINGS)
    for k, _ in enumerate(run.chunks()):
        if k == 6:
            break
    run.save(tmp_path / "run.ckpt")
    one_line_error(capsys, main(["simulate", "--resume", str(tmp_path / "run.ckpt"), "--out",
                                 str(tmp_path / "run.nc"), "--t-run", "50"]),
                   "--t-run 50.0: a resumed run keeps the settings of its checkpoint")
    assert main(["simulate", "--resume", str(tmp_path / "run.ckpt"), "--out",
                 str(tmp_path / "run.nc"), "--quiet", "--checkpoint-every", "10"]) == 0
    ds = xr.load_dataset(tmp_path / "run.nc")
    whole = HardSphereRun(MODEL, SETTINGS).drive()
    assert ds.temperature.values.tolist() == list(whole.temperatures[0])
    assert float(ds.collision_frequency) == whole.collision_frequency[0]
    assert ds.attrs["n_collisions"] == whole.collisions
