"""The atlas's hard-sphere entries: granmix's APPROXIMATE theory beside its exact DSMC.

For hard spheres the moment hierarchy does not close, so granmix's theory
(:mod:`granmix.theory.hard_spheres`) is an approximation throughout: the
Maxwellian approximation (Garzó & Dufty 1999) for temperatures and cooling
rates, the linearised first Sonine approximation (van Noije & Ernst 1998) for
one species' :math:`a_2`. Every check here is therefore labelled approximate
(``Check.exact = False``): its *theory* part compares granmix's formulas with
the printed closed forms and with the exact limits (elastic collisions,
identical species); its *simulation* part measures the approximation's error
with the exact (thinning) DSMC of :func:`granmix.simulation.hard_spheres.simulate_hard_spheres`.

Units: masses, diameters and the density n are 1 where not said otherwise, so
that a cooling rate :math:`\\zeta/(n\\sigma^{d-1}\\sqrt{T/m})` is the reduced
:math:`\\zeta^*`; :math:`T_a = m_a\\langle|\\mathbf v_a|^2\\rangle/d` as in
:mod:`granmix.model`.

Verdicts of a simulation check (:func:`approximation_verdict`): ``confirmed``
when every DSMC value is within :data:`TOLERANCE_SE` standard errors of the
approximation (the approximation is as good as the DSMC can tell), otherwise
``approximate``, with the largest significant deviation stated.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .. import theory
from ..model import Model
from ..theory import hard_spheres as approx
from .checks import Check
from .simulations import TOLERANCE_SE, atlas_seed

__all__ = [
    "approximation_verdict",
    "haff_rate_closed_form",
    "hs_model",
    "maxwell_cooling_ratios",
    "run_dsmc",
    "van_noije_ernst_a2",
]

#: DSMC sizes: particles, collisions per particle before measuring and while measuring.
SIZES = {True: {"n_particles": 3000, "equilibrate": 10.0, "run": 60.0, "batches": 20},
         False: {"n_particles": 20000, "equilibrate": 20.0, "run": 400.0, "batches": 40}}


def hs_model(masses=(1.0,), r=0.9, d=3, *, fractions=None, diameters=None, friction=0.0,
             noise=None, bath_temperature=None) -> Model:
    """A hard-sphere model in the atlas's units (n = 1, diameters 1 unless given)."""
    masses = tuple(float(m) for m in masses)
    return Model.hard_spheres(
        masses=masses, fractions=fractions, restitution=float(r),
        diameters=diameters if diameters is not None else (1.0,) * len(masses), density=1.0,
        friction=friction, noise=noise, bath_temperature=bath_temperature, dimension=d)


def run_dsmc(model: Model, options, label: str, **overrides):
    """The exact DSMC of ``model`` at the atlas's size (:data:`SIZES`), seeded from ``label``.

    Returns ``(result, seed)``: a :class:`granmix.simulation.hard_spheres.HardSphereResult`.
    """
    from ..simulation.hard_spheres import HardSphereSettings, simulate_hard_spheres

    key = json.dumps({"atlas": label, "model": model.describe()}, sort_keys=True, default=str)
    seed = atlas_seed(options.seed, key)
    settings = HardSphereSettings(**{**SIZES[bool(options.quick)], **overrides, "seed": seed})
    return simulate_hard_spheres(model, settings), seed


def _compare(quantity: str, value: float, error: float, approximation: float, **context) -> dict:
    difference = value - approximation
    return {**context, "quantity": quantity, "DSMC": value, "standard error": error,
            "approximation": approximation, "DSMC - approximation": difference,
            "relative difference": difference / abs(approximation) if approximation else math.nan,
            "deviation (SE)": difference / error if error > 0 else math.inf}


def approximation_verdict(rows: list[dict], *, measure: str = "relative difference") -> tuple[str, float, str]:
    """``(verdict, deviation, words)`` of DSMC values against an approximation.

    ``confirmed`` when every ``deviation (SE)`` is within :data:`TOLERANCE_SE`;
    otherwise ``approximate`` with ``deviation`` the largest ``measure``
    (relative, or for a_2, which crosses zero, absolute) among the rows that
    deviate significantly.
    """
    worst_se = max(abs(row["deviation (SE)"]) for row in rows)
    if worst_se <= TOLERANCE_SE:
        largest = max(abs(row[measure]) for row in rows)
        return "confirmed", largest, (f"every DSMC value within {worst_se:.1f} standard errors of the "
                                      f"approximation (agreement: <= {TOLERANCE_SE:g}); largest "
                                      f"{measure} {largest:.2g}")
    significant = [row for row in rows if abs(row["deviation (SE)"]) > TOLERANCE_SE]
    worst = max(significant, key=lambda row: abs(row[measure]))
    where = ", ".join(f"{k} = {worst[k]}" for k in ("d", "r", "m1/m2", "bath") if k in worst)
    return "approximate", abs(worst[measure]), (
        f"{len(significant)} of {len(rows)} DSMC values deviate by more than {TOLERANCE_SE:g} standard "
        f"errors; the largest {measure} is {worst[measure]:+.3g} ({worst['quantity']} at {where}: "
        f"DSMC {worst['DSMC']:.5g} +- {worst['standard error']:.2g}, approximation "
        f"{worst['approximation']:.5g}, {worst['deviation (SE)']:+.1f} SE)")


def _k(d: int) -> float:
    return math.pi ** ((d - 1) / 2) / math.gamma(d / 2)


# --------------------------------------------------------------------------
# Haff's law

def haff_rate_closed_form(r: float, d: int, a2: float = 0.0) -> float:
    """:math:`\\zeta^* = \\frac{2\\pi^{(d-1)/2}}{d\\,\\Gamma(d/2)}(1 - r^2)(1 + \\tfrac{3}{16}a_2)`.

    The one-species cooling rate in units of :math:`n\\sigma^{d-1}\\sqrt{T/m}` (d = 3:
    :math:`\\frac{4\\sqrt\\pi}{3}(1 - r^2)`, i.e. :math:`\\frac{5}{12}(1 - r^2)` of the
    elastic collision frequency :math:`\\frac{16}{5}\\sqrt\\pi\\, n\\sigma^2\\sqrt{T/m}`
    used in the literature; d = 2: :math:`\\sqrt\\pi(1 - r^2)`), written here
    independently of :func:`granmix.theory.hcs_cooling_rate`.
    """
    return 2 * _k(d) / d * (1 - r * r) * (1 + 3 * a2 / 16)


def van_noije_ernst_a2(r: float, d: int, *, white_noise: bool = False) -> float:
    """The printed first Sonine :math:`a_2` (van Noije & Ernst 1998), HCS or white noise."""
    top = 16 * (1 - r) * (1 - 2 * r * r)
    if white_noise:
        return top / (73 + 56 * d - 3 * r * (35 + 8 * d) + 30 * r * r * (1 - r))
    return top / (9 + 24 * d - r * (41 - 8 * d) + 30 * r * r * (1 - r))


def haff_theory(options) -> Check:
    """The cooling rate against its closed form; Haff's T(t) against the rate equation's solution."""
    from scipy.integrate import solve_ivp

    rows = []
    for d in (2, 3):
        for r in (0.9, 0.8, 0.5):
            model = hs_model(r=r, d=d)
            a2 = van_noije_ernst_a2(r, d)
            maxwellian = approx.hcs_cooling_rate(model, 1.0, sonine=False)
            sonine = approx.hcs_cooling_rate(model, 1.0)
            # Haff: dT/dt = -zeta(T) T; granmix's zeta(T) ~ sqrt(T) (checked at T = 1/100 and 4),
            # so the ODE's solution at t = 100 t0 is compared with haff_temperature's
            t0 = 2 / sonine
            scaling = max(abs(approx.hcs_cooling_rate(model, t) / (sonine * math.sqrt(t)) - 1) for t in (0.01, 4.0))
            ode = solve_ivp(lambda t, y: [-sonine * y[0] ** 1.5], (0, 100 * t0), [1.0], rtol=1e-12, atol=1e-16)
            haff = float(approx.haff_temperature(model, [100 * t0], 1.0)[0])
            rows.append({"d": d, "r": r, "zeta* Maxwellian (granmix)": maxwellian,
                         "zeta* Maxwellian (closed form)": haff_rate_closed_form(r, d),
                         "a_2 (van Noije & Ernst)": a2,
                         "zeta* with a_2 (granmix)": sonine,
                         "zeta* with a_2 (closed form)": haff_rate_closed_form(r, d, a2),
                         "T(100 t0)/T0 Haff": haff, "T(100 t0)/T0 ODE": float(ode.y[0, -1]),
                         "largest relative difference": max(
                             abs(maxwellian / haff_rate_closed_form(r, d) - 1),
                             abs(sonine / haff_rate_closed_form(r, d, a2) - 1),
                             abs(haff / float(ode.y[0, -1]) - 1), abs(haff * 101 ** 2 - 1), scaling)})
    worst = max(row["largest relative difference"] for row in rows)
    verdict = "confirmed" if worst < 1e-8 else "refuted"
    return Check(verdict, f"granmix's hard-sphere cooling rate (Maxwellian approximation, and with the first "
                          f"Sonine factor 1 + 3 a_2/16) equals the closed form zeta* = 2 pi^((d-1)/2)/(d "
                          f"Gamma(d/2)) (1 - r^2) (1 + 3 a_2/16) in d = 2, 3 for r = 0.9, 0.8, 0.5, and "
                          f"T(t) = T0/(1 + t/t0)^2 with t0 = 2/zeta(T0) solves dT/dt = -zeta(T) T "
                          f"(largest relative difference {worst:.1e}); the form is exact for any rate "
                          f"~ sqrt(T), the rate itself is an approximation (the DSMC measures it)",
                 exact=False, deviation=worst, rows=rows)


#: Haff's law is measured at these t / t0 (t0 = 2 / zeta(T0), zeta with the a_2 correction),
#: full and quick
HAFF_TIMES = {False: (0.3, 1.0, 3.0, 10.0, 30.0, 100.0), True: (1.0, 10.0, 100.0)}


def _haff_trajectory(model: Model, options, label: str, seeds: int, n_particles: int):
    """T(t)/T(t_ref) of freely cooling DSMC runs at :data:`HAFF_TIMES`, one row of times per seed.

    The scaled DSMC reports the physical time and temperature at its end only, and a
    run of the same seed and equilibration with more chunks continues the same
    trajectory (free cooling draws no random numbers between chunks), so each time
    is one run; the reference is 5.5 collisions per particle after the Maxwellian
    start (the cooling state's a_2 has relaxed), so the start's transient is left out.
    """
    zeta = approx.hcs_cooling_rate(model, 1.0)
    nu_over_zeta = 2 * _k(model.dimension) / zeta  # collisions per particle per unit time / zeta at T = 1
    points = HAFF_TIMES[bool(options.quick)]
    times = np.zeros((seeds, len(points)))
    temps = np.zeros((seeds, len(points)))
    step = 0.25
    for k in range(seeds):
        ref_t = ref_temperature = None
        for j, x in enumerate((0.0,) + points):
            # collisions per particle until t = x t0 in the cooling state: 2 (nu/zeta) ln(1 + x)
            collisions = max(2 * step, step * round(2 * nu_over_zeta * math.log1p(x) / step))
            result, _ = run_dsmc(model, options, f"{label} seed {k}", n_particles=n_particles,
                                 equilibrate=5.0, run=collisions, sample_every=step, batches=2)
            temperature = math.exp(-2 * result.log_scale)  # T_sim = 1 after each rescaling
            if j == 0:
                ref_t, ref_temperature = result.physical_time, temperature
                continue
            times[k, j - 1] = (result.physical_time - ref_t) * zeta * math.sqrt(ref_temperature) / 2
            temps[k, j - 1] = temperature / ref_temperature
    return times, temps


def haff_simulation(options) -> Check:
    """d = 3 and 2, r = 0.8: the DSMC's cooling rate and T(t) against Haff's law."""
    rows, figure_lines, figure_points = [], [], []
    # many small runs: the error bar of a mean of few runs is itself uncertain
    seeds, n = (8, 400) if options.quick else (32, 1250)
    x = np.geomspace(0.01, 150, 60)
    figure_lines.append({"x": x.tolist(), "y": (1 / (1 + x) ** 2).tolist(),
                         "label": "Haff: $(1 + t/t_0)^{-2}$", "key": "haff", "color": "0.3"})
    for i, d in enumerate((3, 2)):
        r = 0.8
        model = hs_model(r=r, d=d)
        result, seed = run_dsmc(model, options, f"haff hcs d={d}")
        value, error = result.cooling_rate
        context = {"d": d, "r": r, "seed": seed, "particles": result.settings.n_particles}
        rows.append(_compare("zeta* (first Sonine, with a_2)", value, error,
                             approx.hcs_cooling_rate(model, 1.0), **context))
        rows.append(_compare("zeta* (Maxwellian, a_2 = 0)", value, error,
                             approx.hcs_cooling_rate(model, 1.0, sonine=False), **context))
        times, temps = _haff_trajectory(model, options, f"haff trajectory d={d}", seeds, n)
        # Haff in the measured time: sqrt(T_ref/T) - 1 = t/t0, the effective t/t0 over the nominal one
        ratio = (temps ** -0.5 - 1) / times
        mean, sem = ratio.mean(axis=0), ratio.std(axis=0, ddof=1) / math.sqrt(seeds)
        last = ratio.shape[1] - 1
        label = (f"(sqrt(T_ref/T) - 1)/(t/t0) at t = {HAFF_TIMES[bool(options.quick)][last]:g} t0 "
                 f"({seeds} runs of {n})")
        # N particles about their fixed centre of mass: T = 2E/(N d) is (N - 1)/N of the
        # temperature T' of the relative velocities, and each particle has N - 1 partners, so
        # dT'/dt = -zeta(T') T' exactly as N -> infinity, i.e. dT/dt = -zeta(T) sqrt(N/(N-1)) T
        # (freely cooling runs of 10 and 40 particles: zeta*/theory = 1.03 and 1.004-1.010)
        rows.append(_compare(label, float(mean[last]), float(sem[last]), math.sqrt(n / (n - 1)),
                             **{**context, "seed": "per run", "particles": n}))
        tmean = temps.mean(axis=0)
        terr = temps.std(axis=0, ddof=1) / math.sqrt(seeds)
        figure_points.append({"x": times.mean(axis=0).tolist(), "y": tmean.tolist(), "error": terr.tolist(),
                              "label": f"DSMC, d = {d} ({seeds} runs of {n})", "key": f"d{d}",
                              "marker": "os"[i], "color": ("#1f5fa8", "#c0392b")[i]})
    verdict, deviation, words = approximation_verdict([row for row in rows if "Sonine" in row["quantity"]
                                                       or "sqrt" in row["quantity"]])
    maxwellian = [row for row in rows if "Maxwellian" in row["quantity"]]
    figure = {"file": "haff_law.png",
              "caption": "Haff's law for hard spheres (r = 0.8): T(t)/T(t_ref) of freely cooling DSMC runs "
                         "(points, mean of independent runs, one standard error) against (1 + t/t0)^-2, "
                         "t0 = 2/zeta(T_ref) with the first Sonine cooling rate (line)",
              "spec": {"title": "Haff's law, inelastic hard spheres", "x_label": "$t/t_0$",
                       "y_label": "$T(t)/T(t_{ref})$", "lines": figure_lines, "points": figure_points,
                       "x_log": True, "y_log": True}}
    return Check(verdict, f"DSMC of one species in free cooling, d = 3 and 2, r = 0.8: the cooling state's "
                          f"zeta* against the first Sonine rate, and T(t) of {seeds} independent runs of {n} "
                          f"particles up to t = 100 t0 against Haff's law: {words}. Without the a_2 "
                          f"correction the Maxwellian rate deviates by "
                          + ", ".join(f"{row['relative difference']:+.2%} ({row['deviation (SE)']:+.1f} SE, "
                                      f"d = {row['d']})" for row in maxwellian),
                 exact=False, deviation=deviation, rows=rows, figures=[figure])


# --------------------------------------------------------------------------
# van Noije & Ernst: a_2, free cooling and white noise

#: the states of the a_2 check: (d, r, white noise)
A2_STATES = tuple((d, r, False) for d in (3, 2) for r in (0.9, 0.7, 0.5, 0.3)) + tuple(
    (d, r, True) for d in (3, 2) for r in (0.9, 0.5))


def _a2_model(d, r, white_noise):
    return hs_model(r=r, d=d, noise=1.0 if white_noise else None)


def vne_theory(options) -> Check:
    rows = []
    for white_noise in (False, True):
        for d in (2, 3):
            for r in (1.0, 0.9, 0.7, 1 / math.sqrt(2), 0.5, 0.3, 0.1):
                granmix = approx.sonine_a2(_a2_model(d, r, white_noise))
                printed = van_noije_ernst_a2(r, d, white_noise=white_noise)
                rows.append({"state": "white noise" if white_noise else "free cooling", "d": d, "r": r,
                             "a_2 (granmix)": granmix, "a_2 (printed)": printed,
                             "difference": granmix - printed})
    worst = max(abs(row["difference"]) for row in rows)
    zero = all(abs(row["a_2 (granmix)"]) < 1e-14 for row in rows if row["r"] in (1.0, 1 / math.sqrt(2)))
    verdict = "confirmed" if worst < 1e-13 and zero else "refuted"
    return Check(verdict, f"granmix's first Sonine a_2 (derived from the collision integrals, linearised) equals "
                          f"the printed forms 16(1-r)(1-2r^2)/[9 + 24d - r(41 - 8d) + 30 r^2 (1-r)] (free "
                          f"cooling) and 16(1-r)(1-2r^2)/[73 + 56d - 3r(35 + 8d) + 30 r^2 (1-r)] (white "
                          f"noise) in d = 2, 3 (largest difference {worst:.1e}); a_2 = 0 at r = 1 and at "
                          f"r = 1/sqrt(2), where it changes sign", exact=False, deviation=worst, rows=rows)


def vne_simulation(options) -> Check:
    rows = []
    for d, r, white_noise in A2_STATES:
        model = _a2_model(d, r, white_noise)
        result, seed = run_dsmc(model, options, f"vne a2 d={d} r={r} wn={white_noise}")
        rows.append(_compare("a_2", float(result.sonine_a2[0][0]), float(result.sonine_a2[1][0]),
                             approx.sonine_a2(model), state="white noise" if white_noise else "free cooling",
                             d=d, r=r, seed=seed, particles=result.settings.n_particles))
    verdict, deviation, words = approximation_verdict(rows, measure="DSMC - approximation")
    lines, points = [], []
    grid = np.linspace(0.05, 1.0, 60)
    for i, d in enumerate((3, 2)):
        lines.append({"x": grid.tolist(), "y": [van_noije_ernst_a2(r, d) for r in grid],
                      "label": f"first Sonine, HCS, d = {d}", "key": f"hcs{d}"})
        lines.append({"x": grid.tolist(), "y": [van_noije_ernst_a2(r, d, white_noise=True) for r in grid],
                      "label": f"first Sonine, white noise, d = {d}", "key": f"wn{d}"})
    for key, state in (("hcs", "free cooling"), ("wn", "white noise")):
        for d in (3, 2):
            sel = [row for row in rows if row["d"] == d and row["state"] == state]
            points.append({"x": [row["r"] for row in sel], "y": [row["DSMC"] for row in sel],
                           "error": [row["standard error"] for row in sel], "key": f"{key}{d}",
                           "label": f"DSMC, {'HCS' if key == 'hcs' else 'white noise'}, d = {d}"})
    figure = {"file": "a2_one_species.png",
              "caption": "a_2 of one species of inelastic hard spheres/disks: van Noije & Ernst's first "
                         "Sonine approximation (lines) against the exact DSMC (points, one standard error)",
              "spec": {"title": "a2 of hard spheres", "x_label": "$r$", "y_label": "$a_2$",
                       "lines": lines, "points": points, "reference": 0.0}}
    strong = [row for row in rows if row["r"] == 0.3 and row["state"] == "free cooling"]
    return Check(verdict, f"DSMC a_2 of one species, d = 3 and 2, free cooling at r = 0.9, 0.7, 0.5, 0.3 and "
                          f"white noise at r = 0.9, 0.5, against the first Sonine approximation: {words}. At "
                          f"r = 0.3 (free cooling) the DSMC finds "
                          + ", ".join(f"{row['DSMC']:.4f} +- {row['standard error']:.4f} against "
                                      f"{row['approximation']:.4f} (d = {row['d']})" for row in strong),
                 exact=False, deviation=deviation, rows=rows, figures=[figure])


# --------------------------------------------------------------------------
# binary mixtures: HCS (Garzó & Dufty), white noise, OU bath

#: the HCS temperature-ratio scan: heavy species 1 (m1/m2 = 4), equal sizes, x1 = 1/2, d = 3
GD_RESTITUTIONS = (0.95, 0.9, 0.8, 0.7, 0.6, 0.5)
GD_MASS_RATIO = 4.0


def _binary(mass_ratio, r, d=3, **bath):
    return hs_model(masses=(mass_ratio, 1.0), fractions=(0.5, 0.5), r=r, d=d, **bath)


def _limits(make) -> list[dict]:
    """Exact limits of the Maxwellian approximation: identical species; elastic collisions where a
    steady state exists."""
    rows = []
    for r in (0.9, 0.5):
        rows.append({"limit": "identical species (m1 = m2)", "r": r,
                     "T1/T2 (granmix)": approx.maxwellian_temperature_ratio(make(1.0, r)), "exact": 1.0})
    return rows


def gd_theory(options) -> Check:
    rows = _limits(_binary)
    rows.append({"limit": "elastic (r = 1), m1/m2 = 4", "r": 1.0,
                 "T1/T2 (granmix)": approx.maxwellian_temperature_ratio(_binary(4.0, 1.0)), "exact": 1.0})
    for row in rows:
        row["difference"] = row["T1/T2 (granmix)"] - row["exact"]
    worst = max(abs(row["difference"]) for row in rows)
    ratios = [approx.maxwellian_temperature_ratio(_binary(GD_MASS_RATIO, r)) for r in GD_RESTITUTIONS]
    heavier_hotter = all(x > 1 for x in ratios) and all(np.diff(ratios) > 0)
    for r, ratio in zip(GD_RESTITUTIONS, ratios):
        rows.append({"limit": "m1/m2 = 4 (no limit: the approximation's value)", "r": r,
                     "T1/T2 (granmix)": ratio, "exact": "", "difference": ""})
    verdict = "confirmed" if worst < 1e-9 and heavier_hotter else "refuted"
    return Check(verdict, f"granmix's Maxwellian approximation of the HCS (equal partial cooling rates "
                          f"zeta_1 = zeta_2) has the exact limits (identical species, elastic collisions: "
                          f"T1/T2 = 1 within {worst:.1e}) and, as Garzó & Dufty state, unequal "
                          f"temperatures otherwise: for m1/m2 = 4 (equal sizes, x1 = 1/2, d = 3) the "
                          f"heavier species is the hotter, T1/T2 = {ratios[0]:.4f} at r = 0.95 growing to "
                          f"{ratios[-1]:.4f} at r = 0.5", exact=False, deviation=worst, rows=rows)


def _ratio_rows(cases, options, label):
    """DSMC T1/T2 for (model, context) cases against the Maxwellian approximation (the
    verdict's), with the first Sonine approximation beside it (a_2-corrected rates)."""
    rows = []
    for model, context in cases:
        result, seed = run_dsmc(model, options, label)
        value, error = result.temperature_ratio
        sonine = approx.sonine_temperature_ratio(model)
        rows.append(_compare("T1/T2", value, error, approx.maxwellian_temperature_ratio(model),
                             **context, seed=seed, particles=result.settings.n_particles,
                             **{"violations per collision": result.violation_rate,
                                "first Sonine approximation": sonine,
                                "deviation from first Sonine (SE)": (value - sonine) / error}))
    return rows


def _sonine_words(rows) -> str:
    """The first Sonine approximation's agreement, in words, for a summary."""
    worst = max(rows, key=lambda row: abs(row["deviation from first Sonine (SE)"]))
    relative = max(abs(row["DSMC"] / row["first Sonine approximation"] - 1.0) for row in rows)
    return (f"; beside it the first Sonine approximation (a_2-corrected rates, Garzó & Dufty): "
            f"largest deviation {worst['deviation from first Sonine (SE)']:+.1f} SE, largest "
            f"relative difference {relative:.2g}")


def gd_simulation(options) -> Check:
    cases = [(_binary(GD_MASS_RATIO, r), {"d": 3, "m1/m2": GD_MASS_RATIO, "r": r}) for r in GD_RESTITUTIONS]
    cases += [(_binary(10.0, r), {"d": 3, "m1/m2": 10.0, "r": r}) for r in (0.95, 0.8)]
    rows = _ratio_rows(cases, options, "gd hcs ratio")
    verdict, deviation, words = approximation_verdict(rows)
    grid = np.linspace(0.4, 1.0, 31)
    lines = [{"x": grid.tolist(), "y": [approx.maxwellian_temperature_ratio(_binary(mr, r)) for r in grid],
              "label": f"Maxwellian approximation, $m_1/m_2 = {mr:g}$", "key": f"m{mr:g}"}
             for mr in (GD_MASS_RATIO, 10.0)]
    lines += [{"x": grid.tolist(), "y": [approx.sonine_temperature_ratio(_binary(mr, r)) for r in grid],
               "label": f"first Sonine approximation, $m_1/m_2 = {mr:g}$", "key": f"m{mr:g}",
               "linestyle": "--"} for mr in (GD_MASS_RATIO, 10.0)]
    points = [{"x": [row["r"] for row in rows if row["m1/m2"] == mr],
               "y": [row["DSMC"] for row in rows if row["m1/m2"] == mr],
               "error": [row["standard error"] for row in rows if row["m1/m2"] == mr],
               "key": f"m{mr:g}", "label": f"DSMC, $m_1/m_2 = {mr:g}$"} for mr in (GD_MASS_RATIO, 10.0)]
    figure = {"file": "hcs_temperature_ratio.png",
              "caption": "HCS temperature ratio of a binary mixture of inelastic hard spheres (d = 3, equal "
                         "sizes, x1 = 1/2) against r: Garzó & Dufty's Maxwellian approximation (solid), "
                         "the first Sonine approximation (dashed) and granmix's exact DSMC (points, one "
                         "standard error)",
              "spec": {"title": "HCS temperature ratio, hard spheres", "x_label": "$r$",
                       "y_label": "$T_1/T_2$", "lines": lines, "points": points, "reference": 1.0}}
    return Check(verdict, f"DSMC T1/T2 of the HCS (d = 3, equal sizes, x1 = 1/2; m1/m2 = 4 at r = 0.95 ... 0.5, "
                          f"m1/m2 = 10 at r = 0.95, 0.8) against the Maxwellian approximation: {words}"
                          f"{_sonine_words(rows)}",
                 exact=False, deviation=deviation, rows=rows, figures=[figure])


#: white-noise and OU-bath mixtures: heavy species 1, equal sizes, x1 = 1/2
DRIVEN_CASES = ((2, 4.0, 0.9), (2, 4.0, 0.7), (2, 4.0, 0.5), (3, 4.0, 0.8))


def wn_theory(options) -> Check:
    rows = _limits(lambda mr, r: _binary(mr, r, 2, noise=1.0))
    for d, mr, r in DRIVEN_CASES:
        one = approx.maxwellian_temperature_ratio(_binary(mr, r, d, noise=1.0))
        ten = approx.maxwellian_temperature_ratio(_binary(mr, r, d, noise=10.0))
        rows.append({"limit": f"D = 1 against D = 10 (d = {d}, m1/m2 = {mr:g})", "r": r,
                     "T1/T2 (granmix)": one, "exact": ten})
    for row in rows:
        row["difference"] = row["T1/T2 (granmix)"] - row["exact"]
    worst = max(abs(row["difference"]) for row in rows)
    verdict = "confirmed" if worst < 1e-9 else "refuted"
    ratios = ", ".join(f"{row['T1/T2 (granmix)']:.4f} (d = {d}, r = {r})"
                       for row, (d, _, r) in zip(rows[2:], DRIVEN_CASES))
    return Check(verdict, f"granmix's Maxwellian approximation with white noise (zeta_a T_a = 2D/m_a: equal "
                          f"noise on every particle's momentum) has the exact limits: identical species "
                          f"T1/T2 = 1, and the ratio does not depend on the noise strength D (largest "
                          f"difference {worst:.1e}), as Barrat & Trizac and Pagnani et al. state; for "
                          f"m1/m2 = 4, T1/T2 = {ratios}", exact=False, deviation=worst, rows=rows)


def wn_simulation(options) -> Check:
    cases = [(_binary(mr, r, d, noise=1.0), {"d": d, "m1/m2": mr, "r": r, "bath": "white noise"})
             for d, mr, r in DRIVEN_CASES]
    rows = _ratio_rows(cases, options, "white noise mixture")
    verdict, deviation, words = approximation_verdict(rows)
    return Check(verdict, f"DSMC T1/T2 of the white-noise-driven mixture (equal momentum noise D = 1, "
                          f"m1/m2 = 4, equal sizes, x1 = 1/2) against the Maxwellian approximation: {words}"
                          f"{_sonine_words(rows)}",
                 exact=False, deviation=deviation, rows=rows)


#: the OU bath: friction on the momentum (Gamma_a = Gamma / m_a), bath temperature 1
OU_FRICTION = 1.0


def ou_theory(options) -> Check:
    rows = _limits(lambda mr, r: _binary(mr, r, 3, friction=OU_FRICTION, bath_temperature=1.0))
    t = approx.maxwellian_temperatures(_binary(4.0, 1.0, 3, friction=OU_FRICTION, bath_temperature=1.0))
    rows.append({"limit": "elastic (r = 1), m1/m2 = 4: T_a = T_bath", "r": 1.0,
                 "T1/T2 (granmix)": float(t[0]), "exact": 1.0})
    rows.append({"limit": "elastic (r = 1), m1/m2 = 4: T_a = T_bath", "r": 1.0,
                 "T1/T2 (granmix)": float(t[1]), "exact": 1.0})
    for row in rows:
        row["difference"] = row["T1/T2 (granmix)"] - row["exact"]
    worst = max(abs(row["difference"]) for row in rows)
    verdict = "confirmed" if worst < 1e-9 else "refuted"
    return Check(verdict, f"granmix's Maxwellian approximation with the drag + noise (OU) bath "
                          f"(2 Gamma_a (T_bath - T_a) = zeta_a T_a) has the exact limits: identical species "
                          f"T1/T2 = 1, and elastic collisions give T_1 = T_2 = T_bath (the rows marked so "
                          f"list T_1 and T_2); largest difference {worst:.1e}", exact=False, deviation=worst,
                 rows=rows)


def ou_simulation(options) -> Check:
    cases = [(_binary(4.0, r, 3, friction=OU_FRICTION, bath_temperature=1.0),
              {"d": 3, "m1/m2": 4.0, "r": r, "bath": f"OU, Gamma = {OU_FRICTION:g}, T_bath = 1"})
             for r in (0.9, 0.8)]
    rows = _ratio_rows(cases, options, "ou bath mixture")
    verdict, deviation, words = approximation_verdict(rows)
    worst_violations = max(row["violations per collision"] for row in rows)
    return Check(verdict, f"DSMC T1/T2 of the OU-bath mixture (d = 3, m1/m2 = 4, equal sizes, x1 = 1/2, "
                          f"r = 0.9 and 0.8, Khalil & Garzó's restitution values) against the Maxwellian "
                          f"approximation: {words}{_sonine_words(rows)}; bound violations per "
                          f"collision at most "
                          f"{worst_violations:.1e} (the OU noise is unbounded)",
                 exact=False, deviation=deviation, rows=rows)


# --------------------------------------------------------------------------
# Marconi & Puglisi's free-cooling companion: the 1D Maxwell mixture's HCS

def maxwell_cooling_ratios(model: Model) -> tuple[np.ndarray, float]:
    """``(T_a / T_g, Lambda tau_c)`` of the cooling Maxwell mixture, derived here from the collision rule.

    Each particle collides at rate :math:`1/\\tau_c` with a uniformly random
    partner, of species b with probability :math:`x_b`; a collision with b
    changes :math:`\\mathbf v_a` by :math:`-\\gamma_{ab}[(\\mathbf v_a - \\mathbf v_b)\\cdot\\hat s]\\hat s`,
    :math:`\\gamma_{ab} = (1 + r_{ab}) m_b/(m_a + m_b)`. With uncorrelated,
    isotropic, zero-mean velocities, :math:`u_a = \\langle|\\mathbf v_a|^2\\rangle` obeys

    .. math:: \\tau_c \\dot u_a = \\frac1d \\sum_b x_b [\\gamma_{ab}(\\gamma_{ab} - 2) u_a + \\gamma_{ab}^2 u_b],

    a linear system whose slowest mode is the homogeneous cooling state: the
    temperatures decay together, :math:`T_a \\propto e^{-\\Lambda t}`, with constant
    ratios (the eigenvector, :math:`T_a = m_a u_a / d`) and
    :math:`\\Lambda\\tau_c` = minus the eigenvalue (the rate of :math:`T_g`).
    """
    m = model.as_float()
    masses, x = np.array(m.masses), np.array(m.fractions)
    r = np.array(m.restitution)
    gamma = (1 + r) * masses[None, :] / (masses[:, None] + masses[None, :])
    a = (x[None, :] * gamma ** 2) / m.dimension
    a[np.diag_indices_from(a)] += (x[None, :] * gamma * (gamma - 2)).sum(axis=1) / m.dimension
    values, vectors = np.linalg.eig(a / float(m.tau_c))
    k = int(np.argmax(values.real))
    t = masses * np.abs(vectors[:, k].real)
    return t / np.dot(x, t), float(-values[k].real)


def _mp_cooling_model(mass_ratio=2.0, r=0.5, p=0.5, d=1) -> Model:
    return Model.binary(m1=1.0, m2=1.0 / mass_ratio, p=p, r=r, friction=0, noise=0, tau_c=1, dimension=d)


def mp_cooling_theory(options) -> Check:
    rows = []
    for mass_ratio, r, p in ((2.0, 0.5, 0.5), (0.5, 0.5, 0.5), (0.1, 0.8, 0.3), (5.0, 0.2, 0.7), (1.0, 0.5, 0.5)):
        model = _mp_cooling_model(mass_ratio, r, p)
        derived, rate = maxwell_cooling_ratios(model)
        granmix = np.asarray(theory.cooling_temperature_ratios(model), dtype=float)
        granmix_rate = float(theory.cooling_rate(model))
        rows.append({"m1/m2": mass_ratio, "r": r, "p": p, "T1/T2 (derived here)": float(derived[0] / derived[1]),
                     "T1/T2 (granmix exact)": float(granmix[0] / granmix[1]), "Lambda tau_c (derived here)": rate,
                     "Lambda tau_c (granmix)": granmix_rate,
                     "largest relative difference": float(max(
                         abs(derived[0] / derived[1] * granmix[1] / granmix[0] - 1), abs(rate / granmix_rate - 1)))})
    worst = max(row["largest relative difference"] for row in rows)
    equal = abs(rows[-1]["T1/T2 (granmix exact)"] - 1) < 1e-12
    verdict = "confirmed" if worst < 1e-10 and equal else "refuted"
    return Check(verdict, f"the HCS of the 1D inelastic Maxwell mixture from the slowest mode of the linear "
                          f"energy equations (derived here from the collision rule) against granmix's exact "
                          f"cooling_temperature_ratios and cooling_rate: both temperatures decay as "
                          f"exp(-Lambda t) with a constant ratio different from 1 (1 for identical species), "
                          f"largest relative difference {worst:.1e}; for the seed paper's masses and "
                          f"restitution (m1/m2 = 2, i.e. m = 1, 1/2; r = 1/2; p = 1/2) T1/T2 = "
                          f"{rows[0]['T1/T2 (granmix exact)']:.6f}", deviation=worst, rows=rows)


def mp_cooling_simulation(options) -> Check:
    from .simulations import maxwell_cooling_check

    return maxwell_cooling_check(_mp_cooling_model(), options, "mp2002 cooling 1d")
