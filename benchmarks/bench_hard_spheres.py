"""Speed of the exact hard-sphere DSMC against a numpy no-time-counter DSMC (not a test).

Run:  python benchmarks/bench_hard_spheres.py [--n 1e5] [--repeat 3] [--bias] [--dt 0.02]
      [--out FILE [--force] | --no-write]

Work is counted in accepted (pair) collisions per CPU second of the one thread
that runs it (``time.thread_time``, robust to the other jobs on the shared
cores), medians of ``--repeat`` runs, with the load average printed.

* granmix exact: :func:`granmix.simulation.simulate_hard_spheres` as a user
  runs it, measuring (a snapshot of all N every collision per particle), d = 3,
  N = 1e5, timed over the whole call (start, equilibration, run, estimators);
  the acceptance (accepted / candidates) and the violations per collision;
* same-run baseline: the d = 1 Maxwell exact kernel of the paper's mixture
  (``bench_dimensions.pair_rate``), so that numbers from runs under different
  loads can be compared as ratios;
* numpy NTC: Bird's no-time-counter DSMC of the same homogeneous mixture as a
  researcher writes it in numpy (:func:`numpy_ntc`): one cell, a fixed step
  dt, per step the exact OU update of every velocity, then
  ``P c (sigma^{d-1} g)_max dt`` candidate pairs (fraction carried), all of a
  step's pairs distinct and vectorised, accepted with probability
  ``sigma^{d-1}|g| / (sigma^{d-1} g)_max``, the maximum raised to what is seen.

Its time step biases the steady temperature (Lie splitting of bath and
collisions: O(dt)). ``--bias`` measures the bias against the exact DSMC's T
(no time step; its own error bar stated) at N = 1e4 for several dt, so that
the speed comparison is made at a dt whose bias is below 0.3 %.
The tables go to ``--out`` (default benchmarks/results/hard_spheres.md); an existing
file is refused before any timing unless ``--force`` (that file keeps the hand-written
history of earlier versions: write a new one and merge by hand).
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

from granmix.model import Model, hemisphere_moment
from granmix.simulation.hard_spheres import HardSphereSettings, simulate_hard_spheres
from granmix.simulation.rng import exponential, seed_states, uniform

sys.path.insert(0, str(Path(__file__).parent))
from bench_dimensions import pair_rate  # noqa: E402  (the d = 1 Maxwell baseline)
from results_file import add_arguments, check_before_timing, write_results  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "hard_spheres.md"
_clock = time.thread_time
R = 0.8
FRICTION, T_BATH = 1.0, 1.0


def model(species: int, bath: bool) -> Model:
    """d = 3, sigma = n = 1, r = 0.8; one species (m = 1) or m = (1, 4), x = (1/2, 1/2)."""
    drive = dict(friction=FRICTION, bath_temperature=T_BATH) if bath else {}
    if species == 1:
        return Model.hard_spheres(masses=[1.0], restitution=R, diameters=[1.0], density=1.0,
                                  **drive)
    return Model.hard_spheres(masses=[1.0, 4.0], fractions=[0.5, 0.5], restitution=R,
                              diameters=[1.0, 1.0], density=1.0, **drive)


#: collisions per particle between snapshots in the sparse-measuring case
SPARSE = 4
CASES = [  # (label, species, OU bath)
    ("one species, OU bath", 1, True),
    ("one species, free cooling", 1, False),
    ("binary, OU bath", 2, True),
    ("binary, free cooling", 2, False),
]


# --------------------------------------------------------------------------
# granmix's exact DSMC
# --------------------------------------------------------------------------
def exact_speed(m: Model, n: int, collisions: float, seed: int = 1, sample_every: float = 1):
    """(M accepted collisions per CPU second, acceptance, violations per collision, result)."""
    settings = HardSphereSettings(n_particles=n, equilibrate=1, run=collisions,
                                  sample_every=sample_every, batches=2, seed=seed)
    start = _clock()
    result = simulate_hard_spheres(m, settings)
    elapsed = _clock() - start
    # the equilibration's collisions (at least one chunk of sample_every per particle)
    total = result.collisions + result.extra["equilibrate_collisions"] * n / 2
    return total / elapsed / 1e6, result.acceptance, result.violation_rate, result


# --------------------------------------------------------------------------
# the straightforward compiled scheme: one global bound 2 max|v|
# --------------------------------------------------------------------------
@njit(inline="always")
def _sphere_point(s0, s1, s2, s3):
    """A uniform point on the unit sphere (Marsaglia 1972)."""
    while True:
        x, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        y, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        x, y = 2 * x - 1, 2 * y - 1
        q = x * x + y * y
        if q < 1.0:
            h = 2.0 * math.sqrt(1.0 - q)
            return x * h, y * h, 1.0 - 2.0 * q, s0, s1, s2, s3


@njit(cache=False)
def _global_bound_events(v, bound, partner_w, rng, count):
    """``count`` accepted collisions of one species in d = 3 without a bath: candidates i, j
    uniform, accepted with probability |g| / bound (bound >= 2 max|v| >= every |g|), the
    Lambert direction; returns the candidates."""
    s0, s1, s2, s3 = rng[0], rng[1], rng[2], rng[3]
    n = v.shape[0]
    accepted = 0
    candidates = 0
    t = 0.0
    while accepted < count:
        gap, s0, s1, s2, s3 = exponential(s0, s1, s2, s3)
        t += gap  # the clock (in units of the candidates' mean gap)
        candidates += 1
        x, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        i = min(int(x * n), n - 1)  # uniform to 2^-53 (a timing baseline)
        x, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        j = min(int(x * (n - 1)), n - 2)
        if j >= i:
            j += 1
        g0, g1, g2 = v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]
        gnorm = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        u, s0, s1, s2, s3 = uniform(s0, s1, s2, s3)
        if u * bound <= gnorm:
            e0, e1, e2, s0, s1, s2, s3 = _sphere_point(s0, s1, s2, s3)
            h0, h1, h2 = (0.5 * partner_w * (g0 + gnorm * e0), 0.5 * partner_w * (g1 + gnorm * e1),
                          0.5 * partner_w * (g2 + gnorm * e2))
            v[i, 0] -= h0
            v[i, 1] -= h1
            v[i, 2] -= h2
            v[j, 0] += h0
            v[j, 1] += h1
            v[j, 2] += h2
            accepted += 1
    rng[0], rng[1], rng[2], rng[3] = s0, s1, s2, s3
    return candidates


def global_bound_speed(n: int, collisions: float, seed: int = 1):
    """(M accepted collisions per CPU second, acceptance) of the straightforward scheme: one
    species, d = 3, r = R, free cooling, chunks of one collision per particle, each ending
    with the rescaling to T = 1 and the bound 2 max|v| (no snapshot moments)."""
    rng = seed_states(seed, 1)[0]
    v = np.random.default_rng(seed).normal(size=(n, 3))
    partner_w = (1 + R) / 2  # (1 + r) m / (m + m); (g.s) s = (g + |g| e) / 2
    _global_bound_events(v.copy(), 10.0, partner_w, rng.copy(), 10)  # compile
    accepted = candidates = 0
    start = _clock()
    for _ in range(int(collisions)):
        v *= math.sqrt(3 * n / np.sum(v * v))
        bound = 2 * float(np.sqrt(np.max(np.sum(v * v, axis=1))))
        candidates += _global_bound_events(v, bound, partner_w, rng, n // 2)
        accepted += n // 2
    return accepted / (_clock() - start) / 1e6, accepted / candidates


# --------------------------------------------------------------------------
# the numpy baseline: Bird's NTC, one homogeneous cell
# --------------------------------------------------------------------------
def numpy_ntc(m: Model, n: int, dt: float, steps: int, seed: int = 0, sample_every: int = 1,
              equilibrate: int = 0, v=None):
    """Bird's NTC DSMC of a homogeneous hard-sphere mixture in plain numpy.

    Returns (per-snapshot T_a array (snapshots, S), accepted collisions, loop seconds, v).
    """
    f = m.as_float()
    d = f.dimension
    rng = np.random.default_rng(seed)
    masses = np.array(f.masses)
    counts = np.round(np.array(f.fractions) * n).astype(int)
    counts[-1] = n - counts[:-1].sum()
    species = np.repeat(np.arange(len(masses)), counts)
    mass = masses[species][:, None]
    # sigma^{d-1} n chi beta_d / N: the pair rate is c_ab |g|
    c = np.array(f.pair_rate_constant) * hemisphere_moment(d, 1) / n
    r = np.array(f.restitution)
    weight = (1 + r) * masses[None, :] / (masses[:, None] + masses[None, :])
    gamma = np.array(f.species_friction)[species][:, None]
    t_b = f.bath.temperature
    decay = np.exp(-gamma * dt)
    kick = np.sqrt(t_b / mass * (1 - decay ** 2))
    if v is None:
        v = rng.standard_normal((n, d)) / np.sqrt(mass)
    c_max = c.max()
    g_max = 6.0 * math.sqrt(2 * t_b / masses.min())  # raised to what is seen
    pairs_total = n * (n - 1) / 2
    remainder = 0.0
    snapshots = []
    accepted = 0
    start = _clock()
    for step in range(equilibrate + steps):
        if step == equilibrate:
            start = _clock()
            accepted = 0
        v = v * decay + kick * rng.standard_normal((n, d))
        expected = pairs_total * c_max * g_max * dt + remainder
        k = int(expected)
        remainder = expected - k
        k = min(k, n // 2)
        idx = rng.choice(n, 2 * k, replace=False)
        i, j = idx[:k], idx[k:]
        g = v[i] - v[j]
        gnorm = np.sqrt(np.einsum("ij,ij->i", g, g))
        si, sj = species[i], species[j]
        rate = c[si, sj] * gnorm
        g_max = max(g_max, float((rate / c_max).max(initial=0.0)))
        ok = rng.random(k) * (c_max * g_max) < rate
        i, j, g, gnorm, si, sj = i[ok], j[ok], g[ok], gnorm[ok], si[ok], sj[ok]
        # (g.s) s with s of density (g.s) Theta(g.s): (g + |g| e) / 2, e uniform on the sphere
        e = rng.standard_normal((len(i), d))
        e /= np.linalg.norm(e, axis=1)[:, None]
        w = 0.5 * (g + gnorm[:, None] * e)
        v[i] -= weight[si, sj][:, None] * w
        v[j] += weight[sj, si][:, None] * w
        accepted += len(i)
        if step >= equilibrate and (step - equilibrate + 1) % sample_every == 0:
            e2 = mass[:, 0] * np.einsum("ij,ij->i", v, v)
            snapshots.append([e2[species == a].mean() / d for a in range(len(masses))])
    return np.array(snapshots), accepted, _clock() - start, v


def ntc_speed(m: Model, n: int, dt: float, collisions: float, seed: int = 0):
    """M accepted collisions per CPU second of the NTC scheme, from a warm state."""
    nu = collision_frequency(m)
    steps = max(5, int(round(collisions / (n * nu * dt / 2))))
    _, _, _, v = numpy_ntc(m, n, dt, 20, seed=seed)
    _, accepted, elapsed, _ = numpy_ntc(m, n, dt, steps, seed=seed + 1, v=v)
    return accepted / elapsed / 1e6


_NU = {}


def collision_frequency(m: Model) -> float:
    """nu (collisions per particle per unit time) in the driven steady state, from a short
    exact run (cached): the NTC step is given in mean collision times 1/nu."""
    key = repr(m)
    if key not in _NU:
        result = simulate_hard_spheres(m, HardSphereSettings(
            n_particles=5000, equilibrate=20, run=20, sample_every=1, batches=2, seed=5))
        _NU[key] = result.collision_frequency[0]
    return _NU[key]


def batch_mean(x: np.ndarray, batches: int = 20):
    """Mean and batch-means standard error of a series."""
    parts = np.array_split(x, batches)
    means = np.array([p.mean() for p in parts])
    return float(x.mean()), float(means.std(ddof=1) / math.sqrt(batches))


def bias_table(m: Model, n: int, dts, run: float):
    """Steady T (number average of the T_a) of the NTC scheme against the exact DSMC's."""
    ref = simulate_hard_spheres(m, HardSphereSettings(n_particles=n, equilibrate=30, run=run,
                                                      sample_every=1, batches=20, seed=21))
    x = np.array(m.as_float().fractions)
    t_ref = float(np.dot(x, ref.temperatures[0]))
    t_ref_err = float(np.sqrt(np.dot(x ** 2, ref.temperatures[1] ** 2)))  # upper estimate
    nu = ref.collision_frequency[0]
    rows = []
    for dt_c in dts:
        dt = dt_c / nu
        steps = int(round(run / dt_c))
        every = max(1, int(round(1 / dt_c)))
        temps, _, _, _ = numpy_ntc(m, n, dt, steps, seed=31, sample_every=every,
                                   equilibrate=int(round(30 / dt_c)))
        t_mean, t_err = batch_mean(temps @ x)
        rows.append((dt_c, t_mean, t_err, t_mean / t_ref - 1,
                     math.hypot(t_err, t_ref_err * t_mean / t_ref) / t_ref))
        print(f"  NTC dt = {dt_c} / nu: T = {t_mean:.5f} +- {t_err:.5f}, bias "
              f"{100 * (t_mean / t_ref - 1):+.3f} % +- {100 * rows[-1][4]:.3f} %", flush=True)
    return t_ref, t_ref_err, nu, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=float, default=1e5)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--collisions", type=float, default=10,
                        help="collisions per particle per timed exact run")
    parser.add_argument("--bias", action="store_true", help="measure the NTC's dt bias")
    parser.add_argument("--dt", type=float, default=None,
                        help="the NTC step for the speed comparison, in 1/nu")
    add_arguments(parser, RESULTS)
    args = parser.parse_args()
    check_before_timing(parser, args)
    n = int(args.n)
    # compile (or load from the cache) first
    for _, species, bath in CASES:
        exact_speed(model(species, bath), 1000, 2)
    pair_rate(1000, 1, False, True, 1e4)
    loads = [os.getloadavg()[0]]
    exact = {}
    for label, species, bath in CASES:
        runs = []
        for k in range(args.repeat):
            base = pair_rate(n, 1, False, True, 1e7)
            speed, acc, viol, _ = exact_speed(model(species, bath), n, args.collisions,
                                              seed=1 + k)
            runs.append((speed, acc, viol, base))
            loads.append(os.getloadavg()[0])
            print(f"{label}: {speed:.3f} M/s, acceptance {acc:.3f}, violations {viol:.2g} "
                  f"per collision; d = 1 Maxwell baseline {base:.2f} M/s; ratio "
                  f"{speed / base:.4f}", flush=True)
        exact[label] = runs
    straightforward, sparse = [], []
    for k in range(args.repeat):
        base = pair_rate(n, 1, False, True, 1e7)
        speed, acc = global_bound_speed(n, args.collisions, seed=1 + k)
        straightforward.append((speed, acc, base))
        print(f"straightforward global bound, one species, free cooling: {speed:.3f} M/s, "
              f"acceptance {acc:.3f}; baseline {base:.2f} M/s", flush=True)
        speed, acc, _, _ = exact_speed(model(1, False), n, args.collisions, seed=1 + k,
                                       sample_every=SPARSE)
        sparse.append((speed, acc, base))
        print(f"exact, one species, free cooling, a snapshot every {SPARSE} collisions per "
              f"particle: {speed:.3f} M/s; baseline {base:.2f} M/s", flush=True)
    bias = None
    if args.bias:
        m = model(2, True)
        bias = bias_table(m, 10_000, [0.2, 0.1, 0.05, 0.02], run=500)
    ntc = {}
    if args.dt is not None:
        for label, species, bath in CASES:
            if not bath:
                continue
            m = model(species, bath)
            runs = []
            for k in range(args.repeat):
                base = pair_rate(n, 1, False, True, 1e7)
                speed = ntc_speed(m, n, args.dt / collision_frequency(m), 2.0 * n, seed=k)
                runs.append((speed, base))
                print(f"{label}: numpy NTC at dt = {args.dt} / nu: {speed:.4f} M/s; baseline "
                      f"{base:.2f} M/s", flush=True)
            ntc[label] = runs
    text = render(exact, ntc, bias, args, loads, straightforward, sparse)
    print(text)
    write_results(parser, args, text)


def render(exact, ntc, bias, args, loads, straightforward=(), sparse=()) -> str:
    import numba

    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    med = statistics.median
    lines = [
        "# Hard-sphere DSMC speed", "",
        f"`python benchmarks/bench_hard_spheres.py` on {now}, {platform.machine()}, "
        f"{os.cpu_count()} cores shared with other jobs (load average {min(loads):.1f} to "
        f"{max(loads):.1f} during the run), numpy {np.__version__}, numba {numba.__version__}; "
        f"one thread, medians of {args.repeat}; N = {int(args.n):.0e}, d = 3, r = {R}, "
        f"sigma = n = 1, OU bath Gamma = {FRICTION}, T_b = {T_BATH}; binary: m = (1, 4), "
        "x = (1/2, 1/2).", "",
        "Millions of accepted collisions per CPU second (`time.thread_time`) of the whole "
        f"`simulate_hard_spheres` call ({args.collisions:g} collisions per particle "
        "measuring, a snapshot every one, plus one chunk of equilibration); the ratio is to the "
        "d = 1 Maxwell exact kernel timed beside each run.", "",
        "| case | M collisions/s | / d = 1 Maxwell | acceptance | violations per collision |",
        "|---|---:|---:|---:|---:|",
    ]
    for label, runs in exact.items():
        lines.append(f"| {label} | {med(r[0] for r in runs):.2f} | "
                     f"{med(r[0] / r[3] for r in runs):.4f} | {med(r[1] for r in runs):.3f} | "
                     f"{max(r[2] for r in runs):.2g} |")
    if straightforward:
        lines += ["", "The straightforward compiled scheme (`global_bound_speed`: one species, free "
                  "cooling, candidates i, j uniform against the one bound 2 max|v|, no snapshot "
                  f"moments) and the exact scheme with a snapshot every {SPARSE} collisions per "
                  "particle, beside the d = 1 baseline:", "",
                  "| case | M collisions/s | / d = 1 Maxwell | acceptance |", "|---|---:|---:|---:|",
                  f"| one species, free cooling, global bound | "
                  f"{med(r[0] for r in straightforward):.2f} | "
                  f"{med(r[0] / r[2] for r in straightforward):.4f} | "
                  f"{med(r[1] for r in straightforward):.3f} |"]
    if sparse:
        lines += [f"| one species, free cooling, exact, a snapshot every {SPARSE} collisions per "
                  f"particle | {med(r[0] for r in sparse):.2f} | "
                  f"{med(r[0] / r[2] for r in sparse):.4f} | {med(r[1] for r in sparse):.3f} |"]
    if bias is not None:
        t_ref, t_err, nu, rows = bias
        lines += ["", f"NTC time-step bias of the steady T (binary, OU bath, N = 1e4, 500 "
                  f"collisions per particle): exact DSMC T = {t_ref:.5f} +- {t_err:.5f}, "
                  f"nu = {nu:.4f}.", "", "| dt (1/nu) | NTC T | bias |", "|---:|---:|---:|"]
        for dt_c, t, e, b, be in rows:
            lines.append(f"| {dt_c} | {t:.5f} +- {e:.5f} | {100 * b:+.3f} % +- "
                         f"{100 * be:.3f} % |")
    if ntc:
        lines += ["", f"numpy NTC at dt = {args.dt} / nu (M accepted collisions per CPU "
                  "second) and the exact DSMC's speed over it:", "",
                  "| case | NTC M/s | NTC / d = 1 Maxwell | exact / NTC |", "|---|---:|---:|---:|"]
        for label, runs in ntc.items():
            ratio_exact = med(r[0] / r[3] for r in exact[label])
            ratio_ntc = med(r[0] / r[1] for r in runs)
            lines.append(f"| {label} | {med(r[0] for r in runs):.4f} | {ratio_ntc:.5f} | "
                         f"{ratio_exact / ratio_ntc:.1f}x |")
    lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
