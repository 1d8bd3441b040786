"""The mixture first Sonine approximation (APPROXIMATE) beside the exact hard-sphere DSMC, with
the measured deviation stated and the DSMC's own error bars checked against its seeds' scatter."""

import numpy as np
import pytest

from granmix import Model
from granmix.simulation.hard_spheres import HardSphereSettings, simulate_hard_spheres
from granmix.theory.hard_spheres import (maxwellian_temperature_ratio, maxwellian_temperatures,
                                         sonine_mixture_a2, sonine_temperature_ratio,
                                         sonine_temperatures)


@pytest.mark.slow
def test_binary_hcs_against_the_first_sonine_approximation():
    """d = 3, HCS, m_2/m_1 = 4, x_1 = 1/2, equal diameters, r = 0.8; 8 seeds (40-47), each
    N = 10000, 20 + 200 collisions per particle, 20 batches. Measured (mean of the seeds +-
    its standard error from their scatter):

    * T1/T2 = 0.75362 +- 0.00052 against the first Sonine approximation's 0.75099 (+0.35 %,
      5 standard errors) and the Maxwellian approximation's 0.74562 (+1.07 %);
    * a_2^(1) (light) = -0.01838 +- 0.00042 against -0.01542 (0.0030 = 19 % off, 7 standard
      errors: the approximation's error, as for one species, where van Noije & Ernst's a_2
      is 8 % off at r = 0.9); a_2^(2) = 0.00328 +- 0.00038 against 0.00354 (0.7 errors).

    The same seeds with the kernel before the second random stream gave 0.75320 +- 0.00032,
    -0.01876 +- 0.00045, 0.00338 +- 0.00044: within 0.7 combined errors. The tolerances are
    this run's deviations (``measured``) plus 3 standard errors. The seeds scatter 0.86,
    1.12, 0.83 times the runs' own batch-means errors (T1/T2, a_2^(1), a_2^(2); the earlier
    stream: 0.61, 1.23, 0.82): the errors are honest to the precision 8 seeds give (a ratio
    of 1 +- 0.27)."""
    model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.8,
                               diameters=[1.0, 1.0], density=1.0)
    values, errors = [], []
    for seed in range(40, 48):
        result = simulate_hard_spheres(model, HardSphereSettings(
            n_particles=10_000, equilibrate=20, run=200, sample_every=1, batches=20, seed=seed))
        assert result.violations == 0
        values.append([result.temperature_ratio[0], *result.sonine_a2[0]])
        errors.append([result.temperature_ratio[1], *result.sonine_a2[1]])
    values, errors = np.array(values), np.array(errors)
    mean = values.mean(axis=0)
    sem = values.std(axis=0, ddof=1) / np.sqrt(len(values))
    theory = np.array([sonine_temperature_ratio(model), *sonine_mixture_a2(model)])
    measured = np.array([0.00263, 0.00295, 0.00026])  # |DSMC - theory| of this stream
    assert np.all(np.abs(mean - theory) <= measured + 3 * sem), (mean, sem, theory)
    # the a_2 corrections bring the ratio closer than the Maxwellian approximation
    assert abs(mean[0] - theory[0]) < abs(mean[0] - maxwellian_temperature_ratio(model)) / 3
    # honest error bars: the seeds' scatter against the runs' own errors
    scatter = values.std(axis=0, ddof=1) / np.sqrt((errors ** 2).mean(axis=0))
    assert np.all((0.6 < scatter) & (scatter < 1.8)), scatter


@pytest.mark.slow
@pytest.mark.parametrize("bath, measured", [
    (dict(noise=1.0), [0.00038, 0.00078, 0.00148, 0.00044]),
    (dict(friction=1.0, bath_temperature=1.0), [0.00027, 0.00021, 0.00001, 0.00064])])
def test_driven_binary_against_the_first_sonine_approximation(bath, measured):
    """d = 3, m_2/m_1 = 4, x_1 = 1/2, equal diameters, r = 0.5, white noise (D = 1, the
    model's noise on the momentum) or the OU bath (Gamma = T_b = 1); 8 seeds (60-67), each
    N = 10000, 20 + 200 collisions per particle; errors: the runs' batch-means errors
    combined. Measured (T_1, T_2, a_2^(1), a_2^(2);
    ``benchmarks/quoted_hard_sphere_numbers.py --only driven_mixture_seeds``):

    * white noise: 0.96680, 0.85395, 0.04268, 0.01593 (+- 0.00045, 0.00053, 0.00036,
      0.00048) against the first Sonine approximation's 0.96642, 0.85472, 0.04416, 0.01549;
      the Maxwellian approximation's T_1 = 0.97512 is 0.9 % (18.7 errors) off;
    * OU bath: 0.56277, 0.51369, 0.02423, 0.01005 (+- 0.00022, 0.00029, 0.00032, 0.00041)
      against 0.56250, 0.51348, 0.02424, 0.01069; the Maxwellian T_1 = 0.56409 is 0.2 %
      (6.1 errors) off.

    ``measured`` are these deviations. The snapshots' spacing from the rate of the whole
    equilibration, not its last quarter (4 seeds, 60-63), gave white noise 0.96703,
    0.85284, 0.04472, 0.01457 and OU bath 0.56232, 0.51306, 0.02432, 0.01074 (+- 0.00031,
    0.00047, 0.00047, 0.00053): the same 4 seeds now give an OU T_1 of 0.56305 +- 0.00025,
    which left the Maxwellian approximation farther off than the first Sonine by 1.99
    errors where the test asks for 2, so the test takes 8 seeds.
    The tolerances are the measured deviations (``measured``) plus 3 errors."""
    model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.5,
                               diameters=[1.0, 1.0], density=1.0, **bath)
    values, errors = [], []
    for seed in range(60, 68):
        result = simulate_hard_spheres(model, HardSphereSettings(
            n_particles=10_000, equilibrate=20, run=200, sample_every=1, batches=20, seed=seed))
        assert result.violations == 0
        values.append([*result.temperatures[0], *result.sonine_a2[0]])
        errors.append([*result.temperatures[1], *result.sonine_a2[1]])
    mean = np.mean(values, axis=0)
    error = np.sqrt(np.mean(np.square(errors), axis=0) / len(values))
    theory = np.concatenate([sonine_temperatures(model), sonine_mixture_a2(model)])
    assert np.all(np.abs(mean - theory) <= np.array(measured) + 3 * error), (mean, error, theory)
    # the a_2 corrections matter: the Maxwellian T_1 is farther off, by more than 2 errors
    # (measured: 18.7 errors with white noise, 6.1 with the OU bath)
    maxwellian = maxwellian_temperatures(model)
    assert abs(mean[0] - maxwellian[0]) > abs(mean[0] - theory[0]) + 2 * error[0]
