"""The Maxwell kernels' histograms: counted per batch of windows, with batch-means errors.

A particle's successive collision samples are correlated (a heavy particle's velocity
changes little in one collision), so Poisson errors of the collision-sampled histograms are
too small: for the elastic mixture below the heavy species' were 1.2 times too small
(mean z^2 1.45 against the exact Gaussian over 10 seeds, 304 bins; the light species' 1.03).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import erf

from granmix import Model
from granmix.errors import CheckpointError
from granmix.simulation import Run, SimulationSettings, simulate
from granmix.simulation import checkpoint as ckpt

#: elastic, with the same bath temperature for both species: the stationary law is exactly
#: the product of Gaussians at T_b (the bath and every collision preserve it)
ELASTIC = Model.binary(m1=1, m2=4, r=1, friction=1, bath_temperature=1, tau_c=1)


def _jackknife_error(batch_counts, batch_samples, width):
    """The delete-one-batch jackknife error of the density sum_b h_b / (sum_b n_b width),
    written out (the run file's comes from granmix.simulation.estimators)."""
    total_h, total_n = batch_counts.sum(axis=0), batch_samples.sum(axis=0)
    left_out = (total_h[None] - batch_counts) / ((total_n[None] - batch_samples)[..., None] * width)
    n = batch_counts.shape[0]
    return np.sqrt((n - 1) / n * ((left_out - left_out.mean(axis=0)) ** 2).sum(axis=0))


@pytest.mark.parametrize("scheme, dimension", [("exact", 1), ("paper", 1), ("exact", 2),
                                               ("paper", 2)])
def test_the_batches_add_up_to_the_histograms_and_give_their_errors(scheme, dimension):
    model = Model.binary(m1=1, m2=3, r=0.8, friction=1, bath_temperature=1, tau_c=1,
                         dimension=dimension)
    settings = SimulationSettings(n_particles=300, scheme=scheme, dt=0.02, t_equilibrate=5,
                                  t_run=60, seed=4, replicas=2, batches=6, histogram_bins=40)
    ds = simulate(model, settings)
    names = ["v", "c"] + (["speed"] if dimension > 1 else [])
    samples = ds["histogram_batch_samples"].values
    assert samples.shape == (12, 2)  # the replicas' batches pooled
    np.testing.assert_array_equal(samples.sum(axis=0), ds["sample_count"].values.sum(axis=0))
    # every sample in its own batch: no |c| beyond histogram_c_max = 8 here, so each batch's
    # histogram of c holds each of its samples' d components once
    np.testing.assert_array_equal(ds["histogram_c_batch_count"].values.sum(axis=2),
                                  dimension * samples)
    for name in names:
        batches = ds[f"histogram_{name}_batch_count"].values
        np.testing.assert_array_equal(batches.sum(axis=0), ds[f"histogram_{name}_count"].values)
        width = float(np.diff(ds[name].values)[0])
        per_sample = dimension if name in ("v", "c") else 1  # components per sample
        expected = _jackknife_error(batches.astype(float), per_sample * samples.astype(float),
                                    width)
        np.testing.assert_allclose(ds[f"histogram_{name}_error"].values, expected, rtol=1e-9)


def test_an_elastic_mixture_histograms_are_the_gaussians_within_their_batch_errors():
    """Against the exact Gaussians: no bin filled with at least 100 expected samples beyond
    6 errors (P(|t_19| > 6) = 9e-6 per bin), a mean z^2 near 19/17 = 1.12 (the errors' own
    scatter, 20 batches); and the heavy species' errors larger than Poisson's (1.08-1.16 times
    over seeds 0-5, the light species' 0.94-1.03), as its correlated samples make them."""
    settings = SimulationSettings(n_particles=2000, t_equilibrate=20, t_run=400, seed=0,
                                  histogram_bins=200)
    ds = simulate(ELASTIC, settings)
    v = ds["v"].values
    width = float(v[1] - v[0])
    z, ratio = [], []
    for a, mass in enumerate((1.0, 4.0)):
        density = ds["histogram_v"].values[a]
        error = ds["histogram_v_error"].values[a]
        counts = ds["histogram_v_count"].values[a]
        samples = float(ds["sample_count"].values[:, a].sum())
        sd = math.sqrt(1.0 / mass)
        p = 0.5 * (erf((v + width / 2) / (sd * math.sqrt(2))) - erf((v - width / 2) / (sd * math.sqrt(2))))
        filled = p * samples >= 100
        z.append((density[filled] - p[filled] / width) / error[filled])
        poisson = np.sqrt(counts[filled]) / (samples * width)
        ratio.append(float(np.mean(error[filled] / poisson)))
    z = np.concatenate(z)
    assert np.abs(z).max() < 6
    assert np.mean(z * z) < 1.6
    assert 0.85 < ratio[0] < 1.15
    assert ratio[1] > 1.04


def test_an_interrupted_run_keeps_its_batches_and_an_earlier_checkpoint_is_refused(tmp_path):
    settings = SimulationSettings(n_particles=400, t_equilibrate=5, t_run=100, seed=2,
                                  batches=5, histogram_bins=40)
    run = Run.start(ELASTIC, settings)
    for _ in run.chunks(chunk_seconds=0.0):  # one collision a chunk after the first
        if run.histogram_batches_done == 2 and run.windows_done > run.histogram_edges[2]:
            break
    ds = run.dataset()
    batches = ds["histogram_v_batch_count"].values
    assert batches.shape[0] == 3  # two complete, the third in progress
    np.testing.assert_array_equal(batches.sum(axis=0), ds["histogram_v_count"].values)
    filled = ds["histogram_v_count"].values > 0
    assert np.all(np.isfinite(ds["histogram_v_error"].values[filled]))

    path = tmp_path / "run.ckpt"
    run.save(path)
    np.testing.assert_array_equal(simulate(ELASTIC, settings, resume=path)["histogram_v_error"],
                                  simulate(ELASTIC, settings)["histogram_v_error"])
    meta, arrays = ckpt.read(path)
    del meta["histogram_batches_done"]
    path.write_bytes(ckpt.dumps(meta, arrays))
    with pytest.raises(CheckpointError, match="earlier granmix .* cannot be continued"):
        simulate(ELASTIC, settings, resume=path)
