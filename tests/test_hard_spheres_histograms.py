"""The hard-sphere run's snapshot histograms of c and |c|: exact limits, the run file, resume."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from granmix import Model
from granmix.simulation.hard_spheres import HardSphereRun, HardSphereSettings

#: Poisson errors leave out the correlation of successive snapshots (one collision per
#: particle apart): measured chi^2 per bin 1.2-1.7 here, so every bin within 5 of them
WITHIN = 5.0


def elastic_mixture(d: int) -> Model:
    return Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=1.0,
                              diameters=[1.0, 1.0], density=1.0, dimension=d)


def settings(**extra) -> HardSphereSettings:
    values = dict(n_particles=2000, equilibrate=5.0, run=40.0, batches=10, seed=3,
                  histogram_bins=60, histogram_c_max=3.0)
    return HardSphereSettings(**{**values, **extra})


def maxwellian_bins(edges, rho, d, speed: bool):
    """The exact Maxwellian's probability per bin of c (per component) or |c|, over the bin
    width, at c = s / rho (s the speed in units of sqrt(2 T_a / m_a))."""
    if speed:  # P(|s| < x) = regularised lower gamma(d/2, x^2)
        cumulative = special.gammainc(d / 2, (rho * edges) ** 2)
    else:
        cumulative = 0.5 * (1 + special.erf(rho * edges))
    return np.diff(cumulative) / np.diff(edges)


# d = 1 is left out of the comparison: elastic rods of one species only exchange their
# velocities, so the velocities of a snapshot persist through many snapshots and the
# Poisson errors of the histogram are far too small (its normalisation is tested below)
@pytest.mark.parametrize("d", [2, 3])
def test_an_elastic_mixture_histograms_are_the_maxwellian_at_its_temperatures(d):
    ds = HardSphereRun(elastic_mixture(d), settings()).drive().dataset()
    c_edges = np.linspace(-3.0, 3.0, 61)
    names = ["c"] + (["speed"] if d > 1 else [])
    assert ("histogram_speed" in ds) == (d > 1)
    for a in range(2):
        rho = float(ds.c_scale[a]) / math.sqrt(2 * float(ds.temperature[a]) / float(ds.mass[a]))
        for name in names:
            edges = np.linspace(0.0, 3.0, 61) if name == "speed" else c_edges
            density = ds[f"histogram_{name}"].values[a]
            error = ds[f"histogram_{name}_error"].values[a]
            # normalised over every sample: the range [-3, 3] holds all but ~1e-4 of them
            assert float(np.sum(density * np.diff(edges))) == pytest.approx(1, abs=2e-3)
            exact = maxwellian_bins(edges, rho, d, name == "speed")
            seen = error > 0
            z = (density[seen] - exact[seen]) / error[seen]
            assert np.abs(z).max() < WITHIN, (name, a, z)
        # the scale: sqrt(2 T_a / m_a) of the first measured snapshot, near the run's mean
        assert rho == pytest.approx(1, abs=0.03)


def test_the_histograms_resume_bit_identical_and_change_no_other_number(tmp_path):
    model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.7,
                               diameters=[1.0, 1.0], density=1.0, dimension=3)
    short = settings(run=20.0, batches=4, histogram_c_max=8.0)
    whole = HardSphereRun(model, short)
    whole_result = whole.drive()
    half = HardSphereRun(model, short)
    chunks = half.chunks()
    for _ in range(15):  # equilibration and a few snapshots
        next(chunks)
    half.save(tmp_path / "run.ckpt")
    resumed = HardSphereRun.from_checkpoint(tmp_path / "run.ckpt")
    result = resumed.drive()
    assert resumed.hist_c.tolist() == whole.hist_c.tolist()
    assert resumed.hist_speed.tolist() == whole.hist_speed.tolist()
    assert resumed.c_scale.tolist() == whole.c_scale.tolist()
    assert list(result.temperatures[0]) == list(whole_result.temperatures[0])
    # every particle counted once per snapshot, per component
    assert int(whole.hist_c.sum()) <= whole.st.n * 3 * whole.snapshots_done
    assert int(whole.hist_speed.sum()) == whole.st.n * whole.snapshots_done  # all |c| < 8
    ds = whole_result.dataset()
    assert "c = (v - u) / c_scale" in ds.attrs["c_definition"]
    assert ds.histogram_c_count.dtype.kind == "i"


def test_rods_have_a_histogram_of_c_and_none_of_the_speed():
    ds = HardSphereRun(elastic_mixture(1), settings()).drive().dataset()
    assert "histogram_speed" not in ds and "speed" not in ds.coords
    widths = np.diff(np.linspace(-3.0, 3.0, 61))
    for a in range(2):
        assert float(np.sum(ds.histogram_c.values[a] * widths)) == pytest.approx(1, abs=2e-3)
        assert int(ds.histogram_c_count.values[a].sum()) <= int(ds.attrs["species_counts"][a]) \
            * int(ds.attrs["snapshots"])
