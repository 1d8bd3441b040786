"""The hard-sphere run's snapshot histograms of c and |c|: exact limits, the run file, resume."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from granmix import Model
from granmix.simulation.hard_spheres import HardSphereRun, HardSphereSettings

#: the errors are batch means over 20 batches, so a bin's z is about Student's t with 19
#: degrees of freedom: |z| > 6 has probability 9e-6 (0.002 over a run's 200 or so bins)
WITHIN = 6.0
#: the mean z^2 over all of a run's bins (about 19/17 = 1.12 for t with 19 degrees; one
#: histogram's bins are correlated, so only the pool is tested): 0.90-1.28 measured over
#: seeds 3-12 in d = 2 and 3, against 1.60-2.33 with Poisson errors, which leave out the
#: correlation of successive snapshots
MEAN_Z2 = 1.45
#: the batch-means errors over the Poisson errors (rms over the bins with 100 counts or
#: more): 1.26-1.35 for the light species, 1.45-1.52 for the heavy one (seeds 3-5, d = 2, 3)
POISSON_TOO_SMALL = (1.15, 1.7)
#: bins the exact law fills with fewer samples are left out of the z's: there an error
#: estimated from the counts is not Gaussian (1 sample seen where 7.6 are expected: z = -6.6)
MIN_EXPECTED = 100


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
# velocities, so the velocities of a snapshot persist through the whole run and no batch
# of snapshots is independent of another (its normalisation is tested below)
@pytest.mark.parametrize("d", [2, 3])
def test_an_elastic_mixture_histograms_are_the_maxwellian_at_its_temperatures(d):
    """Every bin within 6 of its batch-means error and the mean z^2 below 1.45 (400
    snapshots in 20 batches: a batch spans many times the snapshots' correlation, which the
    heavy species' persistent velocities make several collisions per particle long)."""
    ds = HardSphereRun(elastic_mixture(d), settings(run=400.0, batches=20)).drive().dataset()
    c_edges = np.linspace(-3.0, 3.0, 61)
    names = ["c"] + (["speed"] if d > 1 else [])
    z_all = []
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
            count = ds[f"histogram_{name}_count"].values[a]
            samples = count.sum() / np.sum(density * np.diff(edges))
            seen = exact * np.diff(edges) * samples >= MIN_EXPECTED
            z = (density[seen] - exact[seen]) / error[seen]
            assert np.abs(z).max() < WITHIN, (name, a, z)
            z_all.extend(z)
            busy = count >= 100
            poisson = np.sqrt(count[busy]) * density[busy] / count[busy]
            ratio = math.sqrt(np.mean((error[busy] / poisson) ** 2))
            assert POISSON_TOO_SMALL[0] < ratio < POISSON_TOO_SMALL[1], (name, a, ratio)
        # the scale: sqrt(2 T_a / m_a) of the first measured snapshot, near the run's mean
        assert rho == pytest.approx(1, abs=0.03)
    assert np.mean(np.square(z_all)) < MEAN_Z2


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


def test_merged_bins_keep_batch_means_errors():
    """The plot's merged bins (granmix.simulation.run_file.merged_histogram): unmerged, the
    run file's densities and errors; merged in pairs, the density is the pair's mean and the
    error the jackknife of the pair's batch counts, between half and three times the Poisson
    error where the pair holds over 1000 counts."""
    from granmix.simulation.run_file import merged_histogram

    ds = HardSphereRun(elastic_mixture(3), settings(run=60.0, batches=6)).drive().dataset()
    for a in range(2):
        counts = ds.histogram_speed_count.values[a]
        per_count = float(ds.histogram_speed.values[a][counts > 0][0]
                          / counts[counts > 0][0])
        batches = ds.histogram_speed_batch_count.values[:, a]
        snapshots = ds.histogram_batch_snapshots.values
        bins = len(counts)
        density, error = merged_histogram(counts, per_count, np.arange(bins), bins, batches,
                                          snapshots)
        assert density == pytest.approx(ds.histogram_speed.values[a], rel=1e-12)
        assert error == pytest.approx(ds.histogram_speed_error.values[a], rel=1e-9, abs=1e-15)
        pairs, pair_error = merged_histogram(counts, per_count, np.arange(0, bins, 2), bins,
                                             batches, snapshots)
        assert pairs == pytest.approx(0.5 * (density[0::2] + density[1::2]), rel=1e-12)
        poisson = merged_histogram(counts, per_count, np.arange(0, bins, 2), bins)[1]
        busy = counts[0::2] + counts[1::2] > 1000
        assert np.all(pair_error[busy] > 0.5 * poisson[busy])
        assert np.all(pair_error[busy] < 3 * poisson[busy])
        assert np.sum(ds.histogram_batch_snapshots.values) == 60
