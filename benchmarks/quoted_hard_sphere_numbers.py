"""Print, in the form the repository quotes them, the hard-sphere DSMC numbers that no other
script prints (not a test): the README's table, driven-mixture sentence and Python example,
and the measured values in the docstrings and pins of the slow tests
(tests/test_hard_spheres_simulation.py, tests/test_hard_spheres_mixture_sonine.py).

Run:  python benchmarks/quoted_hard_sphere_numbers.py [--only BLOCK ...] [--smoke]
      (about 2 minutes on a shared core; --smoke runs every block at a tiny size, seconds,
      to check that the script runs: its numbers mean nothing)

The models, settings and seeds are those of the tests that pin or quote the numbers; the
theory values are printed beside them (they do not depend on the simulation's random
stream), so that a line can be pasted as it stands. The README's command-line and sweep
examples, the mixture figure and the atlas have their own commands (the README's).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings

import numpy as np

from granmix import Model
from granmix.simulation.hard_spheres import HardSphereSettings, simulate_hard_spheres
from granmix.theory.hard_spheres import (collision_frequencies, hcs_cooling_rate,
                                         maxwellian_temperature_ratio,
                                         maxwellian_temperatures, sonine_a2, sonine_mixture_a2,
                                         sonine_temperature_ratio, sonine_temperatures)

SMOKE = False


def settings(**values) -> HardSphereSettings:
    if SMOKE:  # tiny runs: the script's paths only
        values.update(n_particles=min(values.get("n_particles", 10_000), 300),
                      equilibrate=2, run=10, batches=5)
    return HardSphereSettings(**values)


LONG = dict(n_particles=20_000, equilibrate=20, run=400, sample_every=1, batches=40)


def unit(r, d=3, **bath):
    return Model.hard_spheres(masses=[1.0], restitution=r, diameters=[1.0], density=1.0,
                              dimension=d, **bath)


def binary(r, mass_ratio, **bath):
    return Model.hard_spheres(masses=[1.0, mass_ratio], fractions=[0.5, 0.5], restitution=r,
                              diameters=[1.0, 1.0], density=1.0, **bath)


def header(text):
    print(f"\n== {text}", flush=True)


def readme_python_example():
    header("README.md '## Inelastic hard spheres' Python block (pinned by "
           "tests/test_readme.py::test_the_hard_sphere_python_example_gives_what_the_readme_says)")
    model = Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=0.8,
                               diameters=[1.0, 1.0], density=1.0)
    result = simulate_hard_spheres(model, settings(n_particles=20_000, run=400))
    (ratio, error), theory = result.temperature_ratio, maxwellian_temperature_ratio(model)
    print(f"comment: # ({ratio:.4f}, {error:.4f}), {theory:.4f}")
    print(f"acceptance {result.acceptance:.4f} (README 'acceptance 0.71 in free cooling'), "
          f"violations {result.violations}")


def one_species_hcs():
    header("one species, d = 3, r = 0.9, HCS, LONG, seed 1 (README table rows 1-2; docstring of "
           "test_one_species_hcs_against_the_first_sonine_approximation)")
    model = unit(0.9)
    theory_a2 = sonine_a2(model)
    zeta_sonine, zeta_max = hcs_cooling_rate(model, 1.0), hcs_cooling_rate(model, 1.0, sonine=False)
    a2s = []
    for seed in (1, 2, 3, 4):
        result = simulate_hard_spheres(model, settings(**LONG, seed=seed))
        a2, a2e = float(result.sonine_a2[0][0]), float(result.sonine_a2[1][0])
        a2s.append(a2)
        if seed == 1:
            z, ze = result.cooling_rate
            nu, nue = result.collision_frequency
            n = LONG["n_particles"]
            # N particles: (N-1)/N partners at the relative velocities' N/(N-1) T
            nu_theory = 4 * math.sqrt(math.pi) * (1 - theory_a2 / 16) * math.sqrt((n - 1) / n)
            print(f"seed 1: a_2 = {a2:.5f} +- {a2e:.5f} against {theory_a2:.5f} "
                  f"(theory - DSMC = {theory_a2 - a2:.5f}; the test needs 0 < it < 0.003)")
            print(f"seed 1: zeta/(n sigma^2 sqrt(T/m)) = {z:.5f} +- {ze:.5f} against "
                  f"{zeta_sonine:.5f} ({(z - zeta_sonine) / ze:+.1f} SE; the test needs within 4); "
                  f"without a_2 {zeta_max:.5f} ({(z - zeta_max) / ze:+.1f} SE)")
            print(f"seed 1: nu/(n sigma^2 sqrt(T/m)) = {nu:.4f} +- {nue:.4f} against "
                  f"{nu_theory:.4f} ({(nu - nu_theory) / nue:+.1f} SE; within 4)")
            print(f"seed 1: violations {result.violations}")
        else:
            print(f"seed {seed}: a_2 = {a2:.5f} +- {a2e:.5f}")
    a2s = np.array(a2s)
    mean, sem = a2s.mean(), a2s.std(ddof=1) / 2
    print(f"seeds 1-4: a_2 = {mean:.5f} +- {sem:.5f} (from their scatter); theory - DSMC = "
          f"{theory_a2 - mean:.4f} +- {sem:.4f} = {100 * (theory_a2 - mean) / abs(mean):.0f} % "
          f"of |DSMC| ({100 * (theory_a2 - mean) / abs(theory_a2):.0f} % of |theory|); "
          f"spread between seeds {a2s.max() - a2s.min():.4f}")


def binary_hcs_pins():
    header("binary HCS T1/T2, LONG, seed 2 (pinned: the parametrize 'measured' of "
           "test_binary_hcs_temperature_ratio_against_garzo_dufty, pinned to abs 1e-5 and rel 2 %; "
           "README table rows 3-4)")
    for r, mass_ratio in ((0.9, 4.0), (0.8, 4.0), (0.8, 10.0), (0.5, 4.0)):
        model = binary(r, mass_ratio)
        result = simulate_hard_spheres(model, settings(**LONG, seed=2))
        ratio, error = result.temperature_ratio
        theory = maxwellian_temperature_ratio(model)
        ok = 3 * error < ratio - theory < 0.01 * theory + 3 * error
        print(f"({r}, {mass_ratio}, ({ratio:.5f}, {error:.5f})),   # {ratio:.5f} +- {error:.5f} vs "
              f"{theory:.5f} ({100 * (ratio / theory - 1):+.2f} %); second assert holds: {ok}")


def white_noise_one_species():
    header("one species, d = 2, r = 0.7, white noise, run 300, seed 3 (a statistical test: "
           "test_white_noise_one_species_against_the_first_sonine_approximation; nothing quoted)")
    model = unit(0.7, 2, noise=1.0)
    result = simulate_hard_spheres(model, settings(**{**LONG, "run": 300, "batches": 30}, seed=3))
    a2, a2e = float(result.sonine_a2[0][0]), float(result.sonine_a2[1][0])
    t, te = float(result.temperatures[0][0]), float(result.temperatures[1][0])
    t_theory = maxwellian_temperatures(model)[0]
    print(f"a_2 = {a2:.5f} +- {a2e:.5f} against {sonine_a2(model):.5f}; T = {t:.5f} +- {te:.5f} "
          f"against {t_theory:.5f} ({100 * (t / t_theory - 1):+.2f} %)")


def mixture_hcs_seeds():
    header("binary HCS m2/m1 = 4, r = 0.8, seeds 40-47, N = 1e4, 20 + 200 (docstring of "
           "tests/test_hard_spheres_mixture_sonine.py::test_binary_hcs_against_the_first_sonine_approximation)")
    model = binary(0.8, 4.0)
    values, errors = [], []
    for seed in range(40, 48):
        result = simulate_hard_spheres(model, settings(n_particles=10_000, equilibrate=20, run=200,
                                                       sample_every=1, batches=20, seed=seed))
        values.append([result.temperature_ratio[0], *result.sonine_a2[0]])
        errors.append([result.temperature_ratio[1], *result.sonine_a2[1]])
        if result.violations:
            print(f"seed {seed}: {result.violations} VIOLATIONS (the test asserts none)")
    values, errors = np.array(values), np.array(errors)
    mean = values.mean(axis=0)
    sem = values.std(axis=0, ddof=1) / np.sqrt(len(values))
    theory = np.array([sonine_temperature_ratio(model), *sonine_mixture_a2(model)])
    maxwellian = maxwellian_temperature_ratio(model)
    names = ("T1/T2", "a_2^(1)", "a_2^(2)")
    for k, name in enumerate(names):
        print(f"{name} = {mean[k]:.5f} +- {sem[k]:.5f} against {theory[k]:.5f} "
              f"(|DSMC - theory| = {abs(mean[k] - theory[k]):.5f} = {abs(mean[k] - theory[k]) / sem[k]:.1f} SE, "
              f"{100 * abs(mean[k] / theory[k] - 1):.1f} %)")
    print(f"T1/T2 against the Maxwellian {maxwellian:.5f}: {100 * (mean[0] / maxwellian - 1):+.2f} %")
    scatter = values.std(axis=0, ddof=1) / np.sqrt((errors ** 2).mean(axis=0))
    print("seeds' scatter / own errors: " + ", ".join(f"{s:.2f}" for s in scatter)
          + "  (the test asserts 0.6 < each < 1.8)")
    print("new 'measured' (|DSMC - theory| of this stream): ["
          + ", ".join(f"{abs(mean[k] - theory[k]):.5f}" for k in range(3)) + "]")


def driven_mixture_seeds():
    header("binary m2/m1 = 4, r = 0.5, driven, seeds 60-67 (README 'Driven, ...' sentence; docstring "
           "of test_driven_binary_against_the_first_sonine_approximation)")
    for label, bath in (("white noise", dict(noise=1.0)),
                        ("OU bath", dict(friction=1.0, bath_temperature=1.0))):
        model = binary(0.5, 4.0, **bath)
        values, errors = [], []
        for seed in range(60, 68):
            result = simulate_hard_spheres(model, settings(n_particles=10_000, equilibrate=20,
                                                           run=200, sample_every=1, batches=20,
                                                           seed=seed))
            values.append([*result.temperatures[0], *result.sonine_a2[0]])
            errors.append([*result.temperatures[1], *result.sonine_a2[1]])
            if result.violations:
                print(f"seed {seed}: {result.violations} VIOLATIONS (the test asserts none)")
        mean = np.mean(values, axis=0)
        error = np.sqrt(np.mean(np.square(errors), axis=0) / len(values))
        theory = np.concatenate([sonine_temperatures(model), sonine_mixture_a2(model)])
        maxwellian = maxwellian_temperatures(model)
        print(f"{label}: " + ", ".join(f"{x:.5f}" for x in mean) + " (+- "
              + ", ".join(f"{x:.5f}" for x in error) + ") against "
              + ", ".join(f"{x:.5f}" for x in theory))
        print(f"{label}: README: T_1 = {mean[0]:.5f} +- {error[0]:.5f} against the first Sonine "
              f"{theory[0]:.5f} (Maxwellian {maxwellian[0]:.5f}); Maxwellian T_1 off by "
              f"{100 * abs(mean[0] / maxwellian[0] - 1):.1f} % = {abs(mean[0] - maxwellian[0]) / error[0]:.1f} errors")
        print(f"{label}: |DSMC - theory| = [" + ", ".join(f"{abs(m - t):.5f}" for m, t in zip(mean, theory))
              + "]; in errors: " + ", ".join(f"{abs(m - t) / e:.1f}" for m, t, e in zip(mean, theory, error)))


def elastic_mixture_seeds():
    header("elastic binary mixture, N = 2000, 20 + 400 (docstring of "
           "test_elastic_mixture_equipartition_over_seeds)")
    model = Model.hard_spheres(masses=[1.0, 3.0], fractions=[0.3, 0.7], restitution=1.0,
                               diameters=[1.0, 1.5], density=0.5, contact_value=1.2)
    for seeds in (range(100, 108), range(108, 124)):
        values, errors = [], []
        for seed in seeds:
            result = simulate_hard_spheres(model, settings(n_particles=2000, equilibrate=20, run=400,
                                                           sample_every=1, batches=20, seed=seed))
            values.append(result.temperatures[0][0])
            errors.append(result.temperatures[1][0])
        values, errors = np.array(values), np.array(errors)
        z = (values - 1) / errors
        worst = int(np.argmax(np.abs(z)))
        print(f"seeds {seeds.start}-{seeds.stop - 1}: T_1/T = {values.mean():.4f} +- "
              f"{values.std(ddof=1) / math.sqrt(len(values)):.4f}; scatter / own errors "
              f"{values.std(ddof=1) / math.sqrt(np.mean(errors ** 2)):.2f}; worst seed "
              f"{seeds[worst]} at {z[worst]:+.1f} errors")


def forced_violations():
    header("one species r = 0.9, bound_factor 0.5, seed 4 (docstring of "
           "test_violations_are_counted_and_the_bound_grows, which quotes it)")
    model = Model.hard_spheres(masses=[1.0], restitution=0.9, diameters=[1.3], density=0.4,
                               contact_value=1.5, dimension=3)
    result = simulate_hard_spheres(model, settings(n_particles=1000, equilibrate=2, run=20,
                                                   sample_every=1, batches=10, seed=4,
                                                   bound_factor=0.5))
    print(f"violation rate {result.violation_rate:.3f} (the test needs 0 < it < 0.2)")


def lower_dimensions():
    header("one species, r = 0.9, d = 1 and 2, LONG in 20 batches (of 20 collisions per "
           "particle: d = 2 in white noise relaxes over 12), seed 1 (README table, rows d = 1, 2)")
    for d in (1, 2):
        for label, bath in (("HCS", {}), ("white noise", dict(noise=1.0))):
            model = unit(0.9, d, **bath)
            result = simulate_hard_spheres(model, settings(**{**LONG, "batches": 20}, seed=1))
            a2, a2e = float(result.sonine_a2[0][0]), float(result.sonine_a2[1][0])
            line = (f"d = {d}, {label}: a_2 = {a2:.4f} +- {a2e:.4f} against the first Sonine "
                    f"{sonine_a2(model):.4f}")
            if not bath:
                z, ze = result.cooling_per_collision
                theory = (hcs_cooling_rate(model, 1.0)
                          / (float(collision_frequencies(model, [1.0])[0, 0])
                             * (1 - sonine_a2(model) / 16)))
                line += f"; zeta / nu = {z:.5f} +- {ze:.5f} against {theory:.5f}"
            else:
                t, te = result.temperatures[0][0], result.temperatures[1][0]
                line += (f"; T = {t:.5f} +- {te:.5f} against {sonine_temperatures(model)[0]:.5f}"
                         f" (Maxwellian {maxwellian_temperatures(model)[0]:.5f})")
            print(line)


def relaxing_and_finite_n():
    header("what the run warns of (README 'A run warns where ...'; "
           "test_a_run_warns_where_it_did_not_measure_a_stationary_state)")
    # r = 0.99, white noise: its stationary T measured equilibrated, then the defaults
    model = Model.hard_spheres(masses=[1.0], restitution=0.99, diameters=[1.0], density=1.0,
                               noise=1.0)
    long = simulate_hard_spheres(model, settings(n_particles=5000, equilibrate=3000, run=2000,
                                                 seed=4))
    stationary = long.temperatures[0][0]
    print(f"r = 0.99, white noise, N = 5000, 3000 + 2000 collisions per particle, seed 4: "
          f"T = {stationary:.4f} +- {long.temperatures[1][0]:.4f}")
    for seed in range(1, 5):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = simulate_hard_spheres(model, settings(n_particles=2000, seed=seed))
        t, e = result.temperatures[0][0], result.temperatures[1][0]
        print(f"r = 0.99, white noise, defaults, seed {seed}: T = {t:.3f} +- {e:.3f}, "
              f"{(t - stationary) / e:+.1f} errors from {stationary:.4f}; "
              f"{result.extra['run_collisions']:.0f} collisions per particle measured")
    model = binary(0.5, 4.0, friction=0.01, bath_temperature=1.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        simulate_hard_spheres(model, settings(n_particles=2000, seed=3))
    print("m2/m1 = 4, r = 0.5, Gamma = 0.01, N = 2000, seed 3: "
          + " | ".join(str(w.message) for w in caught))


BLOCKS = (readme_python_example, one_species_hcs, binary_hcs_pins, white_noise_one_species,
          mixture_hcs_seeds, driven_mixture_seeds, elastic_mixture_seeds, forced_violations,
          relaxing_and_finite_n, lower_dimensions)


def main() -> None:
    global SMOKE
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="tiny runs: check the script runs")
    parser.add_argument("--only", nargs="*", default=None, help="run only these blocks")
    args = parser.parse_args()
    SMOKE = args.smoke
    import granmix
    print(f"granmix from {granmix.__file__}; smoke = {SMOKE}")
    for block in BLOCKS:
        if args.only and block.__name__ not in args.only:
            continue
        start = time.perf_counter()
        block()
        print(f"[{block.__name__}: {time.perf_counter() - start:.1f} s]", flush=True)


if __name__ == "__main__":
    sys.exit(main())
