"""A new user's first afternoon with the hard-sphere kernel: what went wrong on the way.

Each test pins one behaviour found by using the command line as a user would (small runs):
its docstring says what happened before it was mended and what is expected instead.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from granmix.cli import main
from shared import (HARD_SPHERE_TOML, SMALL_HARD_SPHERE_RUN, interrupt_while_measuring,
                    one_line_error)

SMALL = SMALL_HARD_SPHERE_RUN

ONE_SPECIES_HCS = ["--kernel", "hard_spheres", "--masses", "1", "--fractions", "1",
                   "--diameters", "1", "--density", "1", "--restitution", "0.9",
                   "--dimension", "3", "--friction", "0", "--noise", "0"]


@pytest.fixture
def mixture(tmp_path):
    path = tmp_path / "spheres.toml"
    path.write_text(HARD_SPHERE_TOML + SMALL)
    return path


@pytest.mark.integration
def test_the_printed_resume_line_of_a_run_with_flags_resumes_it(tmp_path):
    """Ctrl-C on `simulate CONFIG --n-particles N --t-run T --out run.nc` prints
    `granmix simulate CONFIG --out run.nc --resume run.nc.ckpt`: the flags are dropped, and
    that command, run as printed, is refused ("the checkpoint was written with different
    settings"). The printed line must finish the run (the Maxwell kernel does the same)."""
    config = tmp_path / "spheres.toml"
    config.write_text(HARD_SPHERE_TOML + SMALL)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    command = [sys.executable, "-m", "granmix", "simulate", str(config), "--out",
               str(tmp_path / "run.nc"), "--n-particles", "4000", "--t-run", "10000"]
    err = interrupt_while_measuring(command, env=env, cwd=tmp_path)
    resume = next(line for line in err.splitlines() if "resume with:" in line)
    argv = resume.split("resume with: granmix ")[1].split()
    finish = subprocess.run([sys.executable, "-m", "granmix", *argv, "--quiet"], env=env,
                            cwd=tmp_path, timeout=600, stderr=subprocess.PIPE, text=True)
    assert finish.returncode == 0, (resume, finish.stderr)
    assert (tmp_path / "run.nc").is_file()


@pytest.mark.parametrize("axis", ["[[1.0], [1.0, 2.0]]", "[[1.0, 1.0, 1.0], [1.0, 2.0, 3.0]]"])
def test_a_sweep_of_diameters_lists_of_the_wrong_length_is_one_line(tmp_path, capsys, axis):
    """As an axis of a binary mixture, `diameters = [[1.0], [1.0, 2.0]]` ended in a numpy
    traceback (exit 1: "setting an array element with a sequence"), and
    `[[1.0, 1.0, 1.0], [1.0, 2.0, 3.0]]` in an xarray one after every point had been
    computed ("conflicting sizes for dimension 'species'"), leaving OUT.parts/ behind.
    Expected: one line before any work."""
    path = tmp_path / "sweep.toml"
    path.write_text(HARD_SPHERE_TOML + f"[sweep]\ndiameters = {axis}\n")
    one_line_error(capsys, main(["sweep", str(path), "--out", str(tmp_path / "s.nc"),
                                 "--quiet", "--serial"]), "diameters")


def test_plot_sel_with_a_value_that_is_not_a_number_is_one_line(tmp_path, capsys):
    """`granmix plot S.nc ... --sel density=abc` (or `--sel diameters=1,2`, the natural
    way to pick a diameters list) ended in a traceback (exit 1: "could not convert string
    to float")."""
    path = tmp_path / "sweep.toml"
    path.write_text(HARD_SPHERE_TOML + "[sweep]\nr = [0.5, 0.9]\ndensity = [0.5, 1.0]\n")
    assert main(["sweep", str(path), "--out", str(tmp_path / "s.nc"), "--quiet",
                 "--serial"]) == 0
    capsys.readouterr()
    one_line_error(capsys, main(["plot", str(tmp_path / "s.nc"), "--x", "r", "--y",
                                 "temperature_ratio_maxwellian", "--sel", "density=abc",
                                 "--out", str(tmp_path / "p.png")]), "--sel")


def test_one_species_in_free_cooling_shows_no_infinite_deviation(capsys):
    """One species in the HCS: T_a / T is 1 by definition, error 0, and the table printed
    `T_a / T  1  1 +- 0  1  +inf  Maxwellian approximation` (the JSON says null). A z of an
    identity is no deviation: leave it out (or the row)."""
    assert main(["simulate", *ONE_SPECIES_HCS, "--n-particles", "600", "--t-equilibrate", "3",
                 "--t-run", "30", "--batches", "10", "--seed", "5", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "+inf" not in out and "-inf" not in out, out  # (its notes say "N -> infinity")


def test_elastic_hard_spheres_in_white_noise_say_there_is_no_stationary_state(capsys):
    """r = 1, friction 0: the noise heats for ever. The Maxwell kernel says "no stationary
    state ... make some restitution < 1 or friction > 0"; the hard-sphere theory said
    `temperatures = [nan, nan]: expected 2 positive temperatures, one per species` (one
    species: an overflow warning, then `[inf]`), naming nothing the user set."""
    code = main(["theory", "--kernel", "hard_spheres", "--masses", "1,4", "--fractions",
                 "0.5,0.5", "--diameters", "1,1", "--density", "1", "--restitution", "1",
                 "--friction", "0", "--noise", "1", "--dimension", "3"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "stationary" in err and "nan" not in err, err


def test_elastic_hard_spheres_in_white_noise_are_not_simulated_as_stationary(capsys):
    """The same model simulated printed `T_a 1  11.3723 +- 0.97` etc. (the temperature grew
    all run long), exit 0, no warning: a stationary estimate of a state that does not exist.
    The Maxwell kernel refuses it in one line."""
    code = main(["simulate", "--kernel", "hard_spheres", "--masses", "1,4", "--fractions",
                 "0.5,0.5", "--diameters", "1,1", "--density", "1", "--restitution", "1",
                 "--friction", "0", "--noise", "1", "--dimension", "3", "--n-particles", "600",
                 "--t-run", "30", "--batches", "10", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 or "stationary" in err, err


@pytest.mark.parametrize("argv, name", [
    (["--t-run", "0"], "t_run"),
    (["--t-equilibrate=-1"], "t_equilibrate"),
    (["--t-run", "5"], "t_run"),  # fewer snapshots than batches
])
def test_a_bad_duration_is_named_as_the_user_wrote_it(mixture, capsys, argv, name):
    """`--t-run 0` answered `run = 0.0: expected a finite number > 0` (and --t-equilibrate
    `equilibrate = ...`): the Python API's names, not the flag's or the config key's, which
    the Maxwell kernel uses (`t_run = 0.0: must be > 0`)."""
    one_line_error(capsys, main(["simulate", str(mixture), "--quiet", *argv]), name)


def test_one_species_a2_is_that_of_two_identical_species_in_an_ou_bath(capsys):
    """Identical species are one species. In the OU bath (Gamma = T_b = 1, r = 0.9, d = 3)
    `granmix theory` printed a_2 = -0.006110395972 for one species (van Noije & Ernst at the
    Maxwellian temperature) but -0.006110660003 for two identical species (solved with the
    first Sonine temperature, which both print: 0.8303268797)."""
    common = ["--kernel", "hard_spheres", "--density", "1", "--restitution", "0.9",
              "--dimension", "3", "--friction", "1", "--bath-temperature", "1", "--json"]
    assert main(["theory", *common, "--masses", "1", "--fractions", "1",
                 "--diameters", "1"]) == 0
    one = json.loads(capsys.readouterr().out)
    assert main(["theory", *common, "--masses", "1,1", "--fractions", "0.3,0.7",
                 "--diameters", "1,1"]) == 0
    two = json.loads(capsys.readouterr().out)
    assert one["temperatures_first_sonine"]["values"][0] == pytest.approx(
        two["temperatures_first_sonine"]["values"][0], rel=1e-12)
    assert one["sonine_a2"]["values"][0] == pytest.approx(two["sonine_a2"]["values"][0],
                                                          rel=1e-9)


def test_the_collision_frequency_per_species_has_the_approximation_its_label_says(capsys):
    """One species: `collision_frequency` is labelled "first Sonine approximation", its
    `value` is (3.13220 in d = 2, OU bath), but its `per_species` is the Maxwellian
    approximation's (3.13109): one species' per-species value must be the value."""
    assert main(["theory", "--kernel", "hard_spheres", "--masses", "1", "--fractions", "1",
                 "--diameters", "1", "--density", "1", "--restitution", "0.8",
                 "--friction", "1", "--noise", "1", "--dimension", "2", "--json"]) == 0
    nu = json.loads(capsys.readouterr().out)["collision_frequency"]
    assert nu["per_species"][0] == pytest.approx(nu["value"], rel=1e-12), nu


NEARLY_ELASTIC_WHITE_NOISE = ["--kernel", "hard_spheres", "--masses", "1", "--fractions", "1",
                              "--diameters", "1", "--density", "1", "--restitution", "0.99",
                              "--dimension", "3", "--friction", "0", "--noise", "1"]
#: its stationary T, measured equilibrated: N = 5000, seed 4, 3000 + 2000 collisions per
#: particle, 12.1867 +- 0.025 (Maxwellian approximation 12.1836, first Sonine 12.1871)
NEARLY_ELASTIC_T = 12.19


def test_the_default_equilibration_reaches_a_slowly_relaxing_stationary_state(capsys):
    """r = 0.99 in white noise: T relaxes over ~ 1/(1 - r^2) ~ 50-100 collisions per
    particle, but the default t_equilibrate is 20 (from T = 1 to ~12): with the defaults,
    seeds 1-4 measured T = 10.19, 10.12, 10.28, 10.21 (+- 0.47-0.49), 3.9-4.3 of their
    errors below the stationary 12.19, exit 0, no warning. Expected: a default that
    equilibrates (the Maxwellian approximation gives the relaxation rate), or a warning."""
    assert main(["simulate", *NEARLY_ELASTIC_WHITE_NOISE, "--n-particles", "2000", "--seed",
                 "3", "--quiet", "--json"]) == 0
    captured = capsys.readouterr()
    value, error = json.loads(captured.out)["temperatures"][0]
    assert abs(value - NEARLY_ELASTIC_T) < 3 * error or "warning" in captured.err, \
        (value, error, captured.err)


@pytest.mark.slow
def test_batches_shorter_than_a_slow_relaxation_are_warned_of():
    """The same model equilibrated (1000 collisions per particle), then the default
    t_run = 200 in 20 batches of 10 collisions, shorter than T's relaxation (~100): seeds
    1-8 gave T = 12.03 .. 12.39, a spread (sample std) of 0.108, while their error bars
    were 0.011-0.048 (rms 0.030): 3.6 times too small. No run can estimate an error its
    batches are too short to see; as the Maxwell kernel does, each run must say so (its
    batches are shorter than its relaxation time, estimated from the snapshots' lag-1
    correlation) rather than print the error bars silently."""
    import numpy as np

    from granmix import Model
    from granmix.simulation.hard_spheres import HardSphereSettings, simulate_hard_spheres

    model = Model.hard_spheres(masses=[1.0], fractions=[1.0], restitution=0.99,
                               diameters=[1.0], density=1.0, friction=0.0, noise=1.0,
                               dimension=3)
    values, errors, warned = [], [], 0
    for seed in range(1, 9):
        with pytest.warns(UserWarning) as caught:
            result = simulate_hard_spheres(model, HardSphereSettings(
                n_particles=2000, equilibrate=1000, run=200, seed=seed))
        warned += any("the error bars may be too small" in str(w.message) for w in caught)
        values.append(result.temperatures[0][0])
        errors.append(result.temperatures[1][0])
    spread, rms = np.std(values, ddof=1), np.sqrt(np.mean(np.square(errors)))
    assert spread > 2 * rms  # the error bars are too small, as stated
    assert warned >= 6, warned  # and (nearly) every run says so


@pytest.mark.parametrize("x, hue", [("r", "diameters"), ("diameters", "r")])
def test_plot_of_a_diameters_axis_draws_the_approximations(tmp_path, x, hue):
    """`granmix plot S.nc --x r --y temperature_ratio --hue diameters` drew the DSMC points
    and a legend naming both approximations, but no approximation line: the fine grid's
    models got the axis' index (diameters = 0, 1) for their diameters, every one was
    refused, and the all-NaN lines drew nothing (with `--sel diameters=0` the lines are
    there). `--x diameters --hue r` likewise (a fine grid of indices 0.0 .. 1.0)."""
    import numpy as np
    import xarray as xr

    from granmix.sweep import plot_sweep

    sweep = tmp_path / "sweep.toml"
    sweep.write_text(HARD_SPHERE_TOML
                     + "[sweep]\nr = [0.5, 0.9]\ndiameters = [[1.0, 1.0], [1.0, 2.0]]\n")
    nc = tmp_path / "sweep.nc"
    assert main(["sweep", str(sweep), "--out", str(nc), "--serial", "--quiet"]) == 0
    figure = plot_sweep(xr.load_dataset(nc), x=x, y="temperature_ratio", hue=hue)
    lines = figure.axes[0].get_lines()
    assert len(lines) == 4  # two approximations for each of the two hue values
    for line in lines:
        assert np.isfinite(np.asarray(line.get_ydata(), dtype=float)).any(), line.get_label()


def test_a_sweep_point_without_a_stationary_state_gives_a_consistent_reason(tmp_path):
    """A white-noise sweep through r = 1: the point's theory_notes read "temperatures =
    [nan, nan]: expected 2 positive temperatures, one per species" here, and for a d = 2
    mixture of diameters 1, 1.5 (masses 1, 2, x_1 = 0.3, density 0.2) "the approximation's
    equations have no solution found from the initial guesses (The solution converged.)",
    which contradicts itself. The reason is that there is no stationary state."""
    import xarray as xr

    sweep = tmp_path / "sweep.toml"
    sweep.write_text(HARD_SPHERE_TOML + "[bath]\nfriction = 0.0\nnoise = 1.0\n"
                     "[sweep]\nr = [0.5, 1.0]\n")
    nc = tmp_path / "sweep.nc"
    assert main(["sweep", str(sweep), "--out", str(nc), "--serial", "--quiet"]) == 0
    notes = str(xr.load_dataset(nc).theory_notes.sel(r=1.0).item())
    assert "converged" not in notes and "stationary" in notes, notes


def test_a_run_measures_the_collisions_per_particle_it_reports(tmp_path, capsys):
    """The measuring chunks last sample_every / nu in time, nu measured when equilibration
    ends. A gas still cooling then (r = 0.5, weak OU bath Gamma = 0.01, T_b = 1, default
    t_equilibrate = 20, from T = 1 to ~0.04) collided 124439 times while measuring,
    124 per particle, yet the run file and its header say `measured 200 collisions per
    particle` (collisions_run_measured = 200). Expected: the number measured, or a
    warning that the rate changed under the run."""
    import xarray as xr

    out = tmp_path / "run.nc"
    assert main(["simulate", "--kernel", "hard_spheres", "--masses", "1,4", "--fractions",
                 "0.5,0.5", "--diameters", "1,1", "--density", "1", "--restitution", "0.5",
                 "--dimension", "3", "--friction", "0.01", "--bath-temperature", "1",
                 "--n-particles", "2000", "--out", str(out), "--quiet"]) == 0
    err = capsys.readouterr().err
    attrs = xr.load_dataset(out).attrs
    done = 2 * attrs["n_collisions"] / attrs["n_particles"]
    assert abs(done / attrs["collisions_run_measured"] - 1) < 0.1 or "warning" in err, \
        (done, attrs["collisions_run_measured"], err)
