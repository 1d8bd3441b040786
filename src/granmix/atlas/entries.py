"""The field's published results as data: one :class:`Entry` per result.

Each entry holds its citation, the statement or number as published, a
function that computes granmix's value and compares (``theory``), and
optionally a second function that checks it against the simulation
(``simulation``). Both return a :class:`Check`. Adding a result to the atlas
is adding one record to :data:`ENTRIES` and its functions, nothing else.

Verdicts: ``confirmed`` (granmix agrees to the precision of the method),
``approximate`` (agrees to a measured deviation, which the check states),
``refuted`` (granmix's exact value disagrees), ``undecided`` (with the reason).

Conventions are those of :mod:`granmix.model`: collision rate :math:`1/\\tau_c`
per particle, :math:`T_a = m_a\\langle|\\mathbf v_a|^2\\rangle/d`; the scaled
velocity of the cooling state is :math:`\\mathbf c = \\mathbf v/\\sqrt{T_g/m}`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction as F
from typing import Callable

import numpy as np

from .. import paper, theory
from ..errors import NoStationaryStateError
from ..model import Model
from . import hard_spheres as hs
from .checks import NO_SIMULATION_CHECK, VERDICTS, AtlasOptions, Check

__all__ = [
    "ENTRIES",
    "NO_SIMULATION_CHECK",
    "POWER_LAW_UNDECIDED",
    "VERDICTS",
    "AtlasOptions",
    "Check",
    "Entry",
    "critical_tracer_mass",
    "entry",
    "one_species_tail_equation",
    "santos_a2",
]

@dataclass(frozen=True)
class Entry:
    """One published result: where it is, what it says, and how granmix checks it."""

    key: str
    title: str
    citation: str
    published: str
    theory: Callable[[AtlasOptions], Check]
    simulation: Callable[[AtlasOptions], Check] | None = None
    note: str = ""


def _undecided_simulation(options: AtlasOptions) -> Check:
    """The simulation of a freely cooling or d > 1 gas: the one function to fill in."""
    return Check("undecided", NO_SIMULATION_CHECK)


#: why the simulation decides nothing on a power-law tail (the cooling state itself is
#: simulated: Santos's a_2, the tracer and the 1D mixture entries check it)
POWER_LAW_UNDECIDED = (
    "undecided: the simulation runs this cooling state, but a power-law tail shows in the moments "
    "only as their divergence (in d = 1, f ~ c^-4 leaves <c^2> the only finite even moment, and "
    "finite runs always give finite estimates), and no exponent is fitted to the simulation's "
    "histograms here (the 1D cooling state's entry fits its tail, from independent replicas)")


def _power_law_undecided(options: AtlasOptions) -> Check:
    return Check("undecided", POWER_LAW_UNDECIDED)


def _cooling(r, d: int = 1) -> Model:
    return Model.one_species(r=r, friction=0, noise=0, tau_c=1, dimension=d)


#: |c| intervals of the 1D shape check, and the c^-4 tail's log-spaced range (units of the bulk)
SHAPE_INTERVALS = ((0.0, 0.5), (1.0, 8.0), (2.0, 8.0))
TAIL_GROUPS = np.geomspace(4.0, 16.0, 9)


def hcs_1d_cdf(x):
    """P(|c| < x) under f(c) = 2/(pi (1 + c^2)^2): (2/pi)(arctan x + x/(1 + x^2))."""
    x = np.asarray(x, dtype=float)
    return 2.0 / np.pi * (np.arctan(x) + x / (1.0 + x * x))


def _tail_slope(counts) -> tuple[float, float]:
    """Poisson-weighted least-squares slope of ln(density) on ln|c| over TAIL_GROUPS."""
    counts = np.asarray(counts, dtype=float)
    x = np.log(np.sqrt(TAIL_GROUPS[1:] * TAIL_GROUPS[:-1]))
    y = np.log(counts / np.diff(TAIL_GROUPS))
    xm = np.sum(counts * x) / np.sum(counts)
    spread = np.sum(counts * (x - xm) ** 2)
    return float(np.sum(counts * (x - xm) * y) / spread), float(1.0 / math.sqrt(spread))


def _bmp_simulation(options: AtlasOptions) -> Check:
    """The simulated 1D cooling state's shape against f(c), in units of its bulk.

    Independent replicas (final states after 60 collision times), each scaled by its
    median |v| (a finite system's own temperature is the wrong unit: f's c^-4 tail holds
    4/(pi C) of the energy beyond |c| = C, which N particles cannot carry, so in units of
    sqrt(T) the bulk is wider by a factor s - 1 ~ N^-0.3); the fractions of |c| in three
    intervals against f's, errors from the replicas' scatter, and the tail's slope over
    |c| in (4, 16) against f's own (Poisson errors of independent particles).
    """
    from scipy.optimize import brentq

    from ..simulation import SimulationSettings, simulate
    from .simulations import TOLERANCE_SE, atlas_seed

    median = brentq(lambda x: hcs_1d_cdf(x) - 0.5, 0.1, 2.0)
    model = _cooling(0.5)
    seed = atlas_seed(options.seed, "bmp2002_hcs_1d shape")
    replicas = 8 if options.quick else 32
    ds = simulate(model, SimulationSettings(n_particles=10_000, replicas=replicas,
                                            t_equilibrate=60.0, t_run=5.0, seed=seed, threads=1))
    states = ds.final_velocity.values[..., 0]
    fractions, tail = [], np.zeros(len(TAIL_GROUPS) - 1)
    for v in states:
        a = np.sort(np.abs(v - v.mean()))
        scale = np.median(a) / median
        fractions.append([(np.searchsorted(a, hi * scale) - np.searchsorted(a, lo * scale)) / a.size
                          for lo, hi in SHAPE_INTERVALS])
        tail += np.diff(np.searchsorted(a, TAIL_GROUPS * scale))
    fractions = np.array(fractions)
    mean = fractions.mean(axis=0)
    error = fractions.std(axis=0, ddof=1) / math.sqrt(len(fractions))
    rows = [{"quantity": f"P({lo} < |c| < {hi}), c in units of the median |v|",
             "simulated": float(m), "standard error": float(e),
             "exact": float(hcs_1d_cdf(hi) - hcs_1d_cdf(lo)),
             "deviation (SE)": float((m - (hcs_1d_cdf(hi) - hcs_1d_cdf(lo))) / e),
             "seed": seed, "particles": 10_000, "replicas": replicas}
            for (lo, hi), m, e in zip(SHAPE_INTERVALS, mean, error)]
    slope, slope_error = _tail_slope(tail)
    exact_slope = _tail_slope(np.diff(hcs_1d_cdf(TAIL_GROUPS)))[0]
    rows.append({"quantity": "slope of ln f over ln|c|, |c| in (4, 16) (f: -3.90, tending to -4)",
                 "simulated": slope, "standard error": slope_error, "exact": exact_slope,
                 "deviation (SE)": (slope - exact_slope) / slope_error, "seed": seed,
                 "particles": 10_000, "replicas": replicas})
    worst = max(abs(row["deviation (SE)"]) for row in rows)
    verdict = "confirmed" if worst <= TOLERANCE_SE else "refuted"
    return Check(verdict, f"{replicas} simulated cooling states (N = 10000, r = 0.5, 60 collision times), each "
                          f"in units of its median |v|: the fractions of |c| in (0, 0.5), (1, 8), (2, 8) and "
                          f"the c^-4 tail's slope against f(c) = 2/(pi (1+c^2)^2), largest deviation "
                          f"{worst:.2f} standard errors (agreement: <= {TOLERANCE_SE:g}); in units of the "
                          f"run's own sqrt(T) a finite system's bulk is wider (f's tail holds energy that "
                          f"N particles cannot carry), a finite-N effect of the scale, not of the shape",
                 deviation=worst, rows=rows)


def _worst(rows: list[dict], key: str) -> float:
    return max(abs(float(row[key])) for row in rows)


# --------------------------------------------------------------------------
# 1. one species, d = 1, free cooling: f(c) = 2 / (pi (1 + c^2)^2)

def _bmp_theory(options: AtlasOptions) -> Check:
    """granmix's exact HCS distribution (from its characteristic function) against the closed form.

    granmix inverts the characteristic function numerically: its absolute
    error is ~1e-12 of the peak, so the relative error grows where f is small
    (1e-7 at c = 20, 6e-6 at c = 50); both are reported.
    """
    c = np.concatenate([np.linspace(0.0, 5.0, 51), [10.0, 20.0, 30.0, 50.0]])
    published = 2.0 / (np.pi * (1.0 + c**2) ** 2)
    near = c <= 20.0
    rows = []
    for r in (0.0, 0.5, 0.9):
        exact = theory.cooling_distribution(_cooling(r), c)[0]
        relative = np.abs(exact / published - 1.0)
        rows.append({"r": r, "largest |f - f_printed| / f(0), c <= 50":
                     float(np.max(np.abs(exact - published)) / published[0]),
                     "largest relative deviation, c <= 20": float(np.max(relative[near])),
                     "relative deviation at c = 50": float(relative[-1]),
                     "tail exponent p (f ~ c^-(1+p))": float(theory.tail_exponents(_cooling(r))[0])})
    absolute = _worst(rows, "largest |f - f_printed| / f(0), c <= 50")
    relative = _worst(rows, "largest relative deviation, c <= 20")
    tails_ok = all(abs(row["tail exponent p (f ~ c^-(1+p))"] - 3.0) < 1e-9 for row in rows)
    verdict = "confirmed" if absolute < 1e-10 and relative < 1e-6 and tails_ok else "refuted"
    return Check(verdict, f"exact scaled HCS distribution against 2/(pi (1+c^2)^2) for r = 0, 0.5, 0.9: "
                          f"largest deviation {absolute:.1e} of the peak (c <= 50), relative {relative:.1e} "
                          f"for c <= 20 (the precision of granmix's numerical Fourier inversion); tail "
                          f"exponent 3 (f ~ c^-4) for every r", deviation=relative, rows=rows)


# --------------------------------------------------------------------------
# 2. d-dimensional power-law tails

def one_species_tail_equation(p: float, r: float, d: int) -> float:
    """Linear coefficient :math:`\\lambda(p)` of the scaled order-p moment equation, one species.

    In the cooling state scaled to :math:`T_g = 1`, the order-p moment
    :math:`\\langle|\\mathbf c|^p\\rangle` obeys
    :math:`0 = -\\lambda(p)\\langle|\\mathbf c|^p\\rangle + (\\text{lower orders})` with

    .. math:: \\lambda(p) = 1 - \\tfrac p2\\Lambda\\tau_c - \\langle(1 - \\beta x)^{p/2}\\rangle
              - \\alpha^p\\langle x^{p/2}\\rangle,

    :math:`\\alpha = (1 + r)/2`, :math:`\\beta = \\alpha(2 - \\alpha)`,
    :math:`\\Lambda\\tau_c = (1 - r^2)/(2d)`, and :math:`x = (\\hat c\\cdot\\hat s)^2`
    of a uniform unit vector (Beta(1/2, (d-1)/2); x = 1 in d = 1): a fast
    particle keeps :math:`|\\mathbf v|^2(1 - \\beta x)` after hitting a slow one and
    gives it :math:`\\alpha^2 x|\\mathbf v|^2`. The moment exists while
    :math:`\\lambda > 0`; the root :math:`s > 2` is the tail exponent,
    :math:`f(c) \\sim c^{-(d + s)}`. Derived here from the collision rule,
    independently of :func:`granmix.theory.tail_exponents`.
    """
    from scipy.special import gammaln, hyp2f1

    alpha = (1 + r) / 2
    beta = alpha * (2 - alpha)
    rate = (1 - r * r) / (2 * d)
    q = p / 2
    if d == 1:
        own, partner = (1 - beta) ** q, 1.0
    else:
        own = float(hyp2f1(-q, 0.5, d / 2, beta))
        partner = math.exp(gammaln(q + 0.5) + gammaln(d / 2) - gammaln(0.5) - gammaln(q + d / 2))
    return 1 - q * rate - own - alpha**p * partner


def _tail_root(r: float, d: int) -> float:
    from scipy.optimize import brentq

    grid = np.arange(2.0625, 200.0, 0.0625)
    values = [one_species_tail_equation(p, r, d) for p in grid]
    for i in range(1, len(grid)):
        if values[i - 1] > 0 >= values[i]:
            return brentq(one_species_tail_equation, grid[i - 1], grid[i], args=(r, d), xtol=1e-14)
    return math.inf


def _tails_theory(options: AtlasOptions) -> Check:
    rows = []
    for d in (1, 2, 3):
        for r in (0.0, 0.5, 0.9):
            own = _tail_root(r, d)
            model = _cooling(r, d)
            granmix = float(theory.tail_exponents(model)[0])
            _, missing, _ = theory.existing_cooling_moments(model, 24)
            first_even = 2 * math.ceil(own / 2)  # the first even order with p >= s
            rows.append({"d": d, "r": r, "s (transcendental equation)": own, "s (granmix tail_exponents)": granmix,
                         "sigma = d + s": d + own, "difference": granmix - own,
                         "first missing even moment": missing,
                         "hierarchy consistent": (missing == first_even) if first_even <= 24 else missing is None})
    worst = _worst(rows, "difference")
    consistent = all(row["hierarchy consistent"] for row in rows)
    d1 = all(abs(row["s (granmix tail_exponents)"] - 3) < 1e-9 for row in rows if row["d"] == 1)
    verdict = "confirmed" if worst < 1e-8 and consistent and d1 else "refuted"
    return Check(verdict, f"root s of the transcendental equation (derived here from the moment equations) "
                          f"against granmix's tail_exponents, d = 1, 2, 3, r = 0, 0.5, 0.9: largest "
                          f"difference {worst:.1e}; the exact moment hierarchy loses its stationary "
                          f"solution at the first even order >= s in every case; s = 3 for every r in d = 1",
                 deviation=worst, rows=rows)


# --------------------------------------------------------------------------
# 3. a_2 in closed form

def santos_a2(r, d: int):
    """:math:`a_2 = 6(1 - r)^2 / (4d - 7 + 3r(2 - r))` (dimensionless), the printed closed form."""
    return 6 * (1 - r) ** 2 / (4 * d - 7 + 3 * r * (2 - r))


def _a2_theory(options: AtlasOptions) -> Check:
    rows = []
    for d in (2, 3, 4):
        for r in (F(0), F(1, 4), F(1, 2), F(3, 4), F(9, 10)):
            c = theory.cooling_moments(_cooling(r, d), 4, arithmetic="exact")[0]
            a2 = F(d, d + 2) * c[4] / c[2] ** 2 - 1  # <c^4> = d(d+2)/d^2 <c^2>^2 (1 + a_2)
            rows.append({"d": d, "r": str(r), "a_2 (granmix, exact)": str(a2),
                         "a_2 (printed)": str(santos_a2(r, d)), "equal": a2 == santos_a2(r, d)})
    d1 = santos_a2(F(1, 2), 1)
    verdict = "confirmed" if all(row["equal"] for row in rows) else "refuted"
    return Check(verdict, "a_2 = d/(d+2) <c^4>/<c^2>^2 - 1 from granmix's exact moment hierarchy (rational "
                          "arithmetic) equals 6(1-r)^2/(4d-7+3r(2-r)) exactly for d = 2, 3, 4 and five r; in "
                          f"d = 1 the formula gives {d1} for every r < 1, meaningless there: <c^4> diverges "
                          "(s = 3 < 4)", deviation=0.0 if verdict == "confirmed" else None, rows=rows)


def _a2_simulation(options: AtlasOptions) -> Check:
    """d = 3, r = 4/5: the simulated cooling state's a_2 against the published closed form.

    The standard error of a_2 needs a finite <|c|^8>: the tail exponent must exceed 8
    (r = 4/5 in d = 3: 25.1; r = 3/10 would give 7.1, and an error bar that means nothing).
    """
    from .simulations import cooling_check

    r, d = F(4, 5), 3
    return cooling_check(_cooling(r, d), options, "santos a2 d=3 r=0.8", float(santos_a2(r, d)))


# --------------------------------------------------------------------------
# 4. heavy tracer: the ordering transition and its d-independence

def critical_tracer_mass(r, r0) -> float:
    """Critical tracer-to-gas mass ratio :math:`\\mu_c` (dimensionless) of the cooling IMM.

    A tracer of mass :math:`\\mu m` hit by gas particles keeps
    :math:`\\tilde\\gamma = 1 - (1 + r_0)/(1 + \\mu)` of its velocity along
    :math:`\\hat s`; its :math:`\\langle|\\mathbf v|^2\\rangle` decays at the rate
    :math:`(1 - \\tilde\\gamma^2)/(d\\tau_c)` and the gas's at
    :math:`(1 - r^2)/(2d\\tau_c)`. The scaled tracer temperature stays finite while
    the first exceeds the second: :math:`\\tilde\\gamma^2 < (1 + r^2)/2`, so
    :math:`\\mu_c = (1 + r_0)/(1 - \\sqrt{(1 + r^2)/2}) - 1`, free of d;
    infinite for an elastic gas (r = 1), which does not cool.
    """
    if r == 1:
        return math.inf
    return (1 + r0) / (1 - math.sqrt((1 + r * r) / 2)) - 1


def _tracer(mu: float, r: float, r0: float, d: int) -> Model:
    return Model.binary(m1=mu, m2=1.0, p=0.0, r11=r0, r12=r0, r22=r, friction=0, noise=0,
                        tau_c=1, dimension=d)


def _has_hcs(mu, r, r0, d) -> bool:
    try:
        theory.cooling_temperature_ratios(_tracer(mu, r, r0, d))
    except NoStationaryStateError:
        return False
    return True


def _tracer_theory(options: AtlasOptions) -> Check:
    rows = []
    for r, r0 in ((0.0, 0.0), (0.5, 0.5), (0.9, 0.9), (0.5, 0.9)):
        closed = critical_tracer_mass(r, r0)
        found = {}
        for d in (1, 2, 3):
            lo, hi = 0.5 * closed, 2.0 * closed
            assert _has_hcs(lo, r, r0, d) and not _has_hcs(hi, r, r0, d)
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if _has_hcs(mid, r, r0, d) else (lo, mid)
            found[d] = 0.5 * (lo + hi)
        ratios = {d: float(theory.cooling_temperature_ratios(_tracer(0.5 * closed, r, r0, d))[0])
                  for d in (1, 2, 3)}
        rows.append({"r (gas)": r, "r0 (tracer-gas)": r0, "mu_c closed form": closed,
                     **{f"mu_c granmix d={d}": found[d] for d in found},
                     "relative difference": max(abs(found[d] / closed - 1) for d in found),
                     "T_tracer/T_g at mu_c/2, d=1": ratios[1],
                     "spread over d = 1, 2, 3": max(ratios.values()) / min(ratios.values()) - 1})
    worst = _worst(rows, "relative difference")
    spread = _worst(rows, "spread over d = 1, 2, 3")
    verdict = "confirmed" if worst < 1e-10 and spread < 1e-12 else "refuted"
    return Check(verdict, f"the mass ratio where granmix's exact T_tracer/T_g stops existing (bisection) "
                          f"against mu_c = (1+r0)/(1 - sqrt((1+r^2)/2)) - 1: largest relative difference "
                          f"{worst:.1e}; mu_c and T_tracer/T_g are the same in d = 1, 2, 3 (spread "
                          f"{spread:.1e}); mu_c = 1 + sqrt(2) for r = r0 = 0", deviation=worst, rows=rows)


def _tracer_simulation(options: AtlasOptions) -> Check:
    """A 5 % minority of mass mu_c/2 (r = r0 = 1/2) in d = 1 and 3: T_1/T_2 and the cooling rate
    of the simulated cooling state against granmix's exact values, the same in both dimensions."""
    from .simulations import maxwell_cooling_check

    r = r0 = 0.5
    mu = 0.5 * critical_tracer_mass(r, r0)
    rows, verdicts = [], []
    for d in (1, 3):
        model = Model.binary(m1=mu, m2=1.0, p=0.05, r11=r0, r12=r0, r22=r, friction=0, noise=0,
                             tau_c=1, dimension=d)
        check = maxwell_cooling_check(model, options, f"tracer transition d={d}")
        verdicts.append(check.verdict)
        rows += [{"d": d, "m1/m2": mu, "p": 0.05, **row} for row in check.rows]
    worst = _worst(rows, "deviation (SE)")
    verdict = "confirmed" if all(v == "confirmed" for v in verdicts) else "refuted"
    return Check(verdict, f"simulated cooling state (scheme exact) of a 5 % minority of mass mu_c/2 = {mu:.4f} "
                          f"(r = r0 = 1/2) in d = 1 and d = 3 against granmix's exact T_1/T_2 and cooling rate "
                          f"(equal in both dimensions): largest deviation {worst:.2f} standard errors "
                          f"(agreement: <= 4)", deviation=worst, rows=rows)


# --------------------------------------------------------------------------
# 5. white noise, d = 1: exponential tail

def _white_noise_model(r, noise=F(1, 1000)) -> Model:
    return Model.one_species(r=r, friction=0, noise=noise, tau_c=1)


def _white_noise_theory(options: AtlasOptions) -> Check:
    rows = []
    for r in (0.0, 0.5, 0.9):
        model = _white_noise_model(r, 0.001)
        v0, amplitude = theory.white_noise_tail(model)
        rms = math.sqrt(float(theory.temperatures(model)[0]))  # m = 1: <v^2> = T
        rows.append({"r": r, "D": 0.001, "v0 (granmix)": v0, "sqrt(D tau_c) (Antal et al.)": math.sqrt(0.001),
                     "a = sqrt(<v^2>)/v0 (granmix)": rms / v0,
                     "a = 2/sqrt(1-r^2) (Santos & Ernst)": 2 / math.sqrt(1 - r * r),
                     "A v0 (granmix)": amplitude * v0})
    deviation = max(max(abs(row["v0 (granmix)"] / row["sqrt(D tau_c) (Antal et al.)"] - 1),
                        abs(row["a = sqrt(<v^2>)/v0 (granmix)"] / row["a = 2/sqrt(1-r^2) (Santos & Ernst)"] - 1))
                    for row in rows)
    verdict = "confirmed" if deviation < 1e-12 else "refuted"
    return Check(verdict, f"granmix's exact tail A exp(-|v|/v0): v0 = sqrt(D tau_c) (Antal et al. with their "
                          f"unit collision rate) and, in the velocity scaled by the rms velocity "
                          f"c = v/sqrt(<v^2>), decay rate a = 2/sqrt(1-r^2) (Santos & Ernst) for r = 0, 0.5, "
                          f"0.9: largest relative deviation {deviation:.1e}", deviation=deviation, rows=rows)


def _white_noise_simulation(options: AtlasOptions) -> Check:
    from .simulations import moments_check

    return moments_check(_white_noise_model(0.5), options, "white noise r=0.5")


# --------------------------------------------------------------------------
# 6. the seed paper: the driven mixture (granmix reproduce checks it in full)

def _mp_theory(options: AtlasOptions) -> Check:
    ratio = theory.temperature_ratio(paper.FIGDISTRIB_MODEL, arithmetic="exact")
    rows = [{"quantity": "T1/T2 of figdistrib's mixture (exact)", "granmix": str(ratio), "expected": "9/10"}]
    rows += [{"quantity": f"statement '{s.key}'", "granmix": "checked by granmix reproduce", "expected": s.claim}
             for s in paper.STATEMENTS]
    verdict = "confirmed" if ratio == F(9, 10) else "refuted"
    return Check(verdict, f"exact T1/T2 = {ratio} for figdistrib's mixture (m = 1, 1/2; r = 1/2; p = 1/2); "
                          f"the paper's {len(paper.STATEMENTS)} statements, its figures and misprints are "
                          f"checked one by one by 'granmix reproduce'", deviation=0.0, rows=rows)


def _mp_simulation(options: AtlasOptions) -> Check:
    from .simulations import moments_check

    return moments_check(paper.FIGDISTRIB_MODEL, options, "figdistrib")


# --------------------------------------------------------------------------

ENTRIES: tuple[Entry, ...] = (
    Entry(
        key="bmp2002_hcs_1d",
        title="One species in d = 1, free cooling: the exact scaled distribution",
        citation="A. Baldassarri, U. Marini Bettolo Marconi and A. Puglisi, Influence of correlations on the "
                 "velocity statistics of scalar granular gases, Europhys. Lett. 58, 14 (2002)",
        published="The homogeneous cooling state of the 1D inelastic Maxwell model has the scaled "
                  "velocity distribution f(c) = 2/(pi (1 + c^2)^2), for every restitution coefficient (the "
                  "form as quoted where the atlas was specified; the paper's text was not at hand).",
        theory=_bmp_theory, simulation=_bmp_simulation,
    ),
    Entry(
        key="imm_power_law_tails",
        title="d-dimensional free cooling: power-law tails f ~ c^-(d+s)",
        citation="P. L. Krapivsky and E. Ben-Naim, J. Phys. A 35, L147 (2002); "
                 "M. H. Ernst and R. Brito, J. Stat. Phys. 109, 407 (2002)",
        published="'In the unforced case, we find that the velocity distribution decays algebraically, "
                  "P(v,t) ~ v^-sigma, for sufficiently large velocities. The exponent sigma(d, epsilon) "
                  "exhibits nontrivial dependence on the spatial dimension and the dissipation "
                  "coefficient' (Krapivsky & Ben-Naim, abstract); sigma = d + s with s the root of a "
                  "transcendental equation (Ernst & Brito).",
        theory=_tails_theory, simulation=_power_law_undecided,
    ),
    Entry(
        key="santos2003_a2",
        title="d-dimensional free cooling: a_2 in closed form",
        citation="A. Santos, Transport coefficients of d-dimensional inelastic Maxwell models, "
                 "Physica A 321, 442 (2003)",
        published="a_2 = 6 (1 - alpha)^2 / (4d - 7 + 3 alpha (2 - alpha)) for the homogeneous cooling "
                  "state of the d-dimensional inelastic Maxwell model (the form quoted where the atlas "
                  "was specified; the paper's own text was not at hand: the check decides it by "
                  "granmix's exact hierarchy).",
        theory=_a2_theory, simulation=_a2_simulation,
    ),
    Entry(
        key="bk2002_tracer_transition",
        title="Heavy tracer in a cooling gas: the ordering transition and its d-independence",
        citation="E. Ben-Naim and P. L. Krapivsky, Impurity in a Maxwellian unforced granular fluid, "
                 "Eur. Phys. J. E 8, 507 (2002)",
        published="'Asymptotically, the temperature ratio increases with the impurity mass, and it "
                  "diverges at some critical mass' (abstract); heavier impurities scatter off an "
                  "essentially static fluid background. Identical fluid-fluid and fluid-impurity "
                  "collision rates, as in granmix's model.",
        theory=_tracer_theory, simulation=_tracer_simulation,
    ),
    Entry(
        key="white_noise_exponential_tail",
        title="White-noise driving in d = 1: the exact exponential tail",
        citation="A. Santos and M. H. Ernst, Phys. Rev. E 68, 011305 (2003); "
                 "T. Antal, M. Droz and A. Lipowski, Phys. Rev. E 66, 062301 (2002)",
        published="'The dominant high energy tail is exponential, f(c) ~ A0 exp(-a|c|), where "
                  "a = 2/sqrt(1 - alpha^2)' (Santos & Ernst, abstract); 'the model has bilateral "
                  "exponential velocity tails [P(v) ~ exp(-|v|/sqrt(D))], where D is the amplitude of "
                  "the noise' (Antal, Droz & Lipowski, abstract).",
        theory=_white_noise_theory, simulation=_white_noise_simulation,
        note="The abstracts do not say how c is scaled: a = 2/sqrt(1-alpha^2) holds for c = v/sqrt(<v^2>) "
             "(with c = v/sqrt(2<v^2>) it would be 2 sqrt(2)/sqrt(1-alpha^2)); the ratio v0^2/<v^2> = "
             "(1-r^2)/4 does not depend on the collision-rate or noise convention.",
    ),
    Entry(
        key="mp2002_driven_mixture",
        title="The seed paper: a driven binary mixture in d = 1",
        citation=paper.CITATION,
        published="The driven mixture reaches a steady state with unequal temperatures; for "
                  "figdistrib's mixture T1/T2 = 9/10 (granmix's exact theory; the paper's statements "
                  "and misprints: 'granmix reproduce').",
        theory=_mp_theory, simulation=_mp_simulation,
    ),
    Entry(
        key="mp2002_cooling_mixture_1d",
        title="The seed paper's free-cooling companion: the 1D Maxwell mixture's cooling state",
        citation="U. Marini Bettolo Marconi and A. Puglisi, Mean-field model of free-cooling inelastic "
                 "mixtures, Phys. Rev. E 65, 051305 (2002)",
        published="In the free-cooling (undriven) binary mixture of inelastic Maxwell molecules 'the "
                  "homogeneous cooling state was characterized by two different exponentially decreasing "
                  "temperatures, but whose ratio was constant' (the seed paper, PRE 66, 011301 (2002), "
                  "summarising its companion); the ratio follows from the linear equations of the two "
                  "temperatures (their slowest mode), derived here from the collision rule.",
        theory=hs.mp_cooling_theory, simulation=hs.mp_cooling_simulation,
        note="The companion's own text was not at hand; its statement is checked in the form the seed paper "
             "gives it, for the seed paper's masses and restitution in free cooling.",
    ),
    Entry(
        key="haff_hard_spheres",
        title="Hard spheres in free cooling: Haff's law and its cooling rate with the a_2 correction",
        citation="P. K. Haff, J. Fluid Mech. 134, 401 (1983); the cooling rate with its first Sonine "
                 "correction: T. P. C. van Noije and M. H. Ernst, Granular Matter 1, 57 (1998)",
        published="T(t) = T0/(1 + t/t0)^2, t0 = 2/zeta(T0), with zeta = (2 pi^((d-1)/2)/(d Gamma(d/2))) "
                  "(1 - r^2) n sigma^(d-1) sqrt(T/m) (1 + 3 a_2/16) (d = 3: 4 sqrt(pi)/3 (1 - r^2), i.e. "
                  "zeta* = (5/12)(1 - r^2)(1 + 3 a_2/16) of the elastic collision frequency).",
        theory=hs.haff_theory, simulation=hs.haff_simulation,
        note="APPROXIMATE theory: the form of Haff's law is exact for the homogeneous cooling state (zeta ~ "
             "sqrt(T) by dimensional analysis), its rate is the first Sonine approximation.",
    ),
    Entry(
        key="vne1998_a2",
        title="Hard spheres: a_2 in free cooling and with white noise, and where it fails",
        citation="T. P. C. van Noije and M. H. Ernst, Velocity distributions in homogeneous granular "
                 "fluids: the free and the heated case, Granular Matter 1, 57 (1998); A. Santos and J. M. "
                 "Montanero, The second and third Sonine coefficients of a freely cooling granular gas "
                 "revisited, Granular Matter 11, 157 (2009)",
        published="First Sonine approximation, linearised: a_2 = 16(1-r)(1-2r^2)/[9 + 24d - r(41 - 8d) + "
                  "30 r^2 (1-r)] in the homogeneous cooling state and 16(1-r)(1-2r^2)/[73 + 56d - "
                  "3r(35 + 8d) + 30 r^2 (1-r)] with white noise (d = 2, 3); Santos & Montanero review how "
                  "simulations measure a_2 and find the linear estimate worse at strong inelasticity.",
        theory=hs.vne_theory, simulation=hs.vne_simulation,
        note="APPROXIMATE theory (first Sonine, linearised in a_2); the DSMC measures "
             "a_2 = d/(d+2) <c^4>/<c^2>^2 - 1 from snapshots.",
    ),
    Entry(
        key="gd1999_hcs_temperature_ratio",
        title="Binary hard-sphere mixture in free cooling: the temperature ratio",
        citation="V. Garzó and J. W. Dufty, Homogeneous cooling state for a granular mixture, Phys. Rev. E "
                 "60, 5706 (1999); against DSMC: J. M. Montanero and V. Garzó, Granular Matter 4, 17 "
                 "(2002); against MD: S. R. Dahl, C. M. Hrenya, V. Garzó and J. W. Dufty, Kinetic "
                 "temperatures for a granular mixture, Phys. Rev. E 66, 041301 (2002)",
        published="The homogeneous cooling state of a mixture has unequal partial temperatures, their ratio "
                  "fixed by equal partial cooling rates zeta_1 = zeta_2 (Maxwellian approximation). Dahl "
                  "et al. (MD, r = 0.95 and 0.80, varying mass ratio, size ratio, composition and "
                  "density): 'Good agreement between theory and simulation is found for the lower "
                  "densities and higher restitution coefficient; significant disagreement is observed "
                  "otherwise' (abstract).",
        theory=hs.gd_theory, simulation=hs.gd_simulation,
        note="APPROXIMATE theory. The published comparisons' parameter tables were not at hand: the reference "
             "numbers here are granmix's own exact DSMC (the dilute limit of those papers), at m1/m2 = 4 and "
             "10, equal sizes, x1 = 1/2, including Dahl et al.'s r = 0.95 and 0.80.",
    ),
    Entry(
        key="white_noise_mixture",
        title="Binary hard-sphere mixture with white-noise driving: the temperature ratio",
        citation="A. Barrat and E. Trizac, Lack of energy equipartition in homogeneous heated binary "
                 "granular mixtures, Granular Matter 4, 57 (2002); A. Pagnani, U. Marini Bettolo Marconi "
                 "and A. Puglisi, Driven low density granular mixtures, Phys. Rev. E 66, 051304 (2002)",
        published="A stochastically heated mixture reaches a homogeneous steady state without energy "
                  "equipartition; the temperature ratio does not depend on the heating strength and "
                  "follows from the balance of heating and collisional cooling per species (Maxwellian "
                  "approximation).",
        theory=hs.wn_theory, simulation=hs.wn_simulation,
        note="APPROXIMATE theory. granmix's white noise acts equally on every particle's momentum (dT_a/dt = "
             "2D/m_a, the seed paper's bath without friction); the papers also treat other forcings, "
             "whose ratios differ. Reference numbers: granmix's own DSMC.",
    ),
    Entry(
        key="kg2014_ou_bath_mixture",
        title="Binary hard-sphere mixture in a drag + noise (OU) bath: the temperature ratio",
        citation="N. Khalil and V. Garzó, Homogeneous states in driven granular mixtures: Enskog kinetic "
                 "theory versus molecular dynamics simulations, J. Chem. Phys. 140, 164901 (2014)",
        published="Driven by a stochastic force plus a drag force proportional to the velocity, the "
                  "mixture's 'comparison between kinetic theory and computer simulations for the "
                  "temperature ratio shows excellent agreement, even for moderate densities and strong "
                  "dissipation' (abstract; MD at r = 0.9 and 0.8).",
        theory=hs.ou_theory, simulation=hs.ou_simulation,
        note="APPROXIMATE theory (the Maxwellian approximation; Khalil & Garzó add Sonine corrections). "
             "granmix's bath: friction Gamma on the momentum, so Gamma_a = Gamma/m_a, and noise holding each "
             "species alone at T_bath. Reference numbers: granmix's own DSMC in the dilute limit.",
    ),
)


def entry(key: str) -> Entry:
    """The entry of :data:`ENTRIES` with this key."""
    for e in ENTRIES:
        if e.key == key:
            return e
    raise KeyError(f"no atlas entry {key!r}; known: {', '.join(e.key for e in ENTRIES)}")
