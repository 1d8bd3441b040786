"""APPROXIMATE kinetic theory of inelastic hard spheres (rods, disks, spheres; any d).

For hard spheres the moment hierarchy does not close, so nothing here is exact:
every function is an approximation, and says which:

* **Maxwellian approximation**: each species' distribution is taken to be a
  Maxwellian at its own temperature :math:`T_a` (Garzó & Dufty, Phys. Rev. E
  60, 5706 (1999) for mixtures; exact for the collision frequency and the
  energy exchange *of a Maxwellian state*, not for the stationary state);
* **first Sonine approximation**: :math:`f_a = f_{M,a} [1 + a_2^{(a)} S_2(c_a^2)]`,
  linearised in the :math:`a_2^{(a)}`: one species (T. P. C. van Noije & M. H. Ernst,
  Granular Matter 1, 57 (1998)), and an S-species mixture (Garzó & Dufty 1999;
  J. M. Montanero & V. Garzó, Granular Matter 4, 17 (2002)), derived here for
  any d (below).

Conventions from :mod:`granmix.model`: the pair rate
:math:`(n\\chi/N)\\sigma_{ab}^{d-1}(\\mathbf g\\cdot\\hat s)\\Theta(\\mathbf g\\cdot\\hat s)d\\Omega`,
the collision rule, :math:`T_a = m_a\\langle|\\mathbf v_a|^2\\rangle/d`, the bath
:math:`m\\dot{\\mathbf v} = -\\Gamma\\mathbf v + \\boldsymbol\\xi` (per species
:math:`dT_a/dt = 2\\Gamma_a (T_b - T_a)`, :math:`\\Gamma_a = \\Gamma/m_a`; white noise
:math:`dT_a/dt = 2 D / m_a`: the noise acts on the momentum, so the forcing per
unit mass is mass dependent). :math:`K_d = \\pi^{(d-1)/2}/\\Gamma(d/2)`.

Derivations (checked in ``tests/test_hard_spheres_theory.py`` against exact
limits and against direct Monte Carlo integration of the collision integrals):

* Collision frequency of one a-particle with b-particles (N -> infinity):
  :math:`\\nu_{ab} = x_b n\\chi\\sigma_{ab}^{d-1}\\beta_d\\langle|\\mathbf g|\\rangle`,
  :math:`\\beta_d` = ``hemisphere_moment(d, 1)``, for Maxwellians
  :math:`\\langle|\\mathbf g|\\rangle = \\sqrt2\\,\\Gamma(\\frac{d+1}2)/\\Gamma(\\frac d2)\\, s_{ab}`,
  :math:`s_{ab}^2 = T_a/m_a + T_b/m_b`. One species: :math:`\\nu = 2 K_d n\\chi\\sigma^{d-1}\\sqrt{T/m}`
  (d = 3: :math:`4 n\\chi\\sigma^2\\sqrt{\\pi T/m}`).
* Energy change of an a-particle in one collision, with the centre-of-mass
  velocity :math:`\\mathbf V`, :math:`M = m_a + m_b`:
  :math:`\\Delta E_a = -(1+r) \\frac{m_a m_b}{M}(\\mathbf g\\cdot\\hat s)(\\mathbf V\\cdot\\hat s)
  - \\frac{m_a m_b^2}{M^2}\\frac{1 - r^2}{2}(\\mathbf g\\cdot\\hat s)^2`. For two Maxwellians
  :math:`\\langle\\mathbf V | \\mathbf g\\rangle = \\mathbf g (T_a - T_b)/(M s_{ab}^2)`; the angular
  integral :math:`\\int(\\mathbf g\\cdot\\hat s)^3\\Theta d\\Omega = |\\mathbf g|^3\\pi^{(d-1)/2}/\\Gamma(\\frac{d+3}2)`
  and :math:`\\langle|\\mathbf g|^3\\rangle = 2^{3/2}\\Gamma(\\frac{d+3}2)/\\Gamma(\\frac d2) s_{ab}^3` give
  (:func:`cooling_rates`)

  .. math:: \\zeta_a T_a = \\frac{2^{5/2} K_d}{d} \\sum_b x_b n\\chi\\sigma_{ab}^{d-1}
     \\frac{m_a m_b}{M^2}(1 + r_{ab})\\, s_{ab}
     \\Big[T_a - T_b + \\frac{m_b (1 - r_{ab})}{2} s_{ab}^2\\Big],

  one species :math:`\\zeta = \\frac{2K_d}{d}(1 - r^2) n\\chi\\sigma^{d-1}\\sqrt{T/m}`.
* First Sonine approximation, one species, scaled :math:`\\mathbf c = \\mathbf v/v_0`,
  :math:`v_0 = \\sqrt{2T/m}`: the collisional loss rates of :math:`\\langle c^2\\rangle`
  and :math:`\\langle c^4\\rangle`, in units of :math:`n\\chi\\sigma^{d-1} v_0 K_d`, are
  (Isserlis over the centre of mass, linear in :math:`a_2`)
  :math:`\\mu_2 = \\frac{1 - r^2}{\\sqrt2}(1 + \\frac{3}{16}a_2)` and
  :math:`\\mu_4 = \\frac{1 - r^2}{2\\sqrt2}(2r^2 + 2d + 3) + a_2 \\frac{1 + r}{32\\sqrt2}
  (85 + 62d - 117r - 30rd + 30r^2 - 30r^3)`. Stationarity of the scaled
  distribution, in the HCS :math:`\\mu_4 = (d+2)(1 + a_2)\\mu_2` (both moments
  decay as powers of T), with a bath :math:`\\mu_4 = (d+2)(\\mu_2 - \\varepsilon d\\, a_2)`
  (the noise's :math:`4(d+2)D_a\\langle v^2\\rangle` eliminated with the energy balance;
  :math:`\\varepsilon = \\Gamma_a / (n\\chi\\sigma^{d-1} v_0 K_d)`, 0 for white noise), linearised, gives
  :math:`a_2 = 16(1-r)(1-2r^2)/[9 + 24d - r(41 - 8d) + 30 r^2 (1 - r)]` in the HCS and
  :math:`16(1-r)(1-2r^2)/[73 + 56d - 3r(35 + 8d) + 30 r^2(1 - r)]` with white noise
  (both as van Noije & Ernst print them for d = 2, 3; the derivation holds in any d),
  and the cooling rate :math:`\\zeta(1 + 3a_2/16)`; the collision frequency is
  :math:`\\nu(1 - a_2/16)` (:func:`sonine_collision_integrals`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from ..errors import NoStationaryStateError, ParameterError
from ..model import Model, hemisphere_moment

__all__ = [
    "APPROXIMATIONS",
    "collision_frequencies",
    "cooling_rates",
    "haff_temperature",
    "hcs_cooling_rate",
    "maxwellian_temperature_ratio",
    "maxwellian_temperatures",
    "sonine_a2",
    "sonine_collision_integrals",
    "sonine_cooling_rates",
    "sonine_mixture_a2",
    "sonine_mixture_integrals",
    "sonine_temperature_ratio",
    "sonine_temperatures",
]

#: the labels every result of this module carries (the CLI prints them beside the numbers)
APPROXIMATIONS = {
    "maxwellian": "Maxwellian approximation (Garzó & Dufty 1999)",
    "sonine": "first Sonine approximation, linearised in a_2 (van Noije & Ernst 1998; "
              "Garzó & Dufty 1999 for mixtures)",
}


def _require(model: Model, what: str) -> Model:
    if not isinstance(model, Model):
        raise ParameterError(f"model = {model!r}: expected a granmix.Model")
    if not model.is_hard_spheres:
        raise ParameterError(f"{what} is for the hard-sphere kernel; this model's kernel is "
                             f"{model.kernel!r} (granmix.theory has its exact theory)")
    return model.as_float()


def _k(d: int) -> float:
    return math.pi ** ((d - 1) / 2) / math.gamma(d / 2)


def _temperatures_argument(model: Model, temperatures) -> np.ndarray:
    t = np.asarray(temperatures, dtype=float)
    if t.shape != (model.n_species,) or not np.all(t > 0) or not np.all(np.isfinite(t)):
        raise ParameterError(f"temperatures = {t.tolist()}: expected {model.n_species} "
                             "positive temperatures, one per species")
    return t


def collision_frequencies(model: Model, temperatures) -> np.ndarray:
    """Collisions per unit time of one a-particle with b-particles, :math:`\\nu_{ab}` (1 / time).

    Maxwellian approximation (exact when each species is Maxwellian at
    ``temperatures[a]``), N -> infinity (a system of N has (N - 1)/N of it
    for like pairs, and for unlike pairs the exact count :math:`N_b/N`):

    .. math:: \\nu_{ab} = x_b n\\chi\\sigma_{ab}^{d-1}\\beta_d\\sqrt2
       \\frac{\\Gamma((d+1)/2)}{\\Gamma(d/2)}\\sqrt{T_a/m_a + T_b/m_b}.

    Returns
    -------
    ndarray, shape (S, S)
    """
    m = _require(model, "collision_frequencies")
    t = _temperatures_argument(m, temperatures)
    d = m.dimension
    masses = np.array(m.masses)
    x = np.array(m.fractions)
    rate = np.array(m.pair_rate_constant)
    s = np.sqrt(t[:, None] / masses[:, None] + t[None, :] / masses[None, :])
    mean_g = math.sqrt(2) * math.gamma((d + 1) / 2) / math.gamma(d / 2) * s
    return x[None, :] * rate * hemisphere_moment(d, 1) * mean_g


def cooling_rates(model: Model, temperatures) -> np.ndarray:
    """Partial cooling rates :math:`\\zeta_a` (1 / time), :math:`dT_a/dt|_{coll} = -\\zeta_a T_a`.

    Maxwellian approximation (Garzó & Dufty 1999; derived in the module
    docstring). Exact for the energy exchange of Maxwellian states: for
    elastic collisions :math:`\\sum_a x_a \\zeta_a T_a = 0` whatever the :math:`T_a`.

    Returns
    -------
    ndarray, shape (S,)
    """
    m = _require(model, "cooling_rates")
    t = _temperatures_argument(m, temperatures)
    d = m.dimension
    masses = np.array(m.masses)
    x = np.array(m.fractions)
    r = np.array(m.restitution)
    rate = np.array(m.pair_rate_constant)
    ma, mb = masses[:, None], masses[None, :]
    ta, tb = t[:, None], t[None, :]
    s2 = ta / ma + tb / mb
    terms = (x[None, :] * rate * ma * mb / (ma + mb) ** 2 * (1 + r) * np.sqrt(s2)
             * (ta - tb + mb * (1 - r) / 2 * s2))
    return 2 ** 2.5 * _k(d) / d * terms.sum(axis=1) / t


def _solve_log(equations, guesses, what: str) -> np.ndarray:
    """Solve in log T from the first of ``guesses`` (arrays) that converges."""
    message = ""
    for guess in guesses:
        solution = optimize.root(equations, np.log(guess), method="hybr", tol=1e-13)
        # "no further improvement" at a residual of rounding size is a solution
        residual = np.abs(equations(solution.x))
        if np.all(residual < 1e-11):
            return np.exp(solution.x)
        # a "converged" run that ends off the solution (e.g. a temperature running off to
        # infinity) says where it stopped, not that it converged
        message = (f"the solver stopped at a residual of {residual.max():.2g}"
                   if solution.success else solution.message)
    raise ParameterError(f"{what}: the approximation's equations have no solution found "
                         f"from the initial guesses ({message})")


def _require_stationary(m: Model) -> None:
    """White noise with every collision elastic: the noise heats for ever (no stationary
    state: the equations would have none to find)."""
    if (not m.is_cooling and m.bath.friction == 0
            and all(r == 1 for row in m.restitution for r in row)):
        raise NoStationaryStateError(
            "no stationary state: friction = 0 with every restitution = 1 (the noise pumps "
            "energy in and nothing removes it); make some restitution < 1 or friction > 0")


def _hcs_guesses(m: Model) -> list[np.ndarray]:
    """Equipartition, then T_a ~ m_a^p (far from equipartition, as for large mass ratios
    at strong inelasticity, the solver needs a start on the right side), all with
    sum_a x_a T_a = 1."""
    masses = np.array(m.masses)
    x = np.array(m.fractions)
    out = []
    for p in (0.0, 0.5, 1.0, 0.25, 0.75):
        t = masses ** p
        out.append(t / np.dot(x, t))
    return out


def maxwellian_temperatures(model: Model) -> np.ndarray:
    """The stationary :math:`T_a` in the Maxwellian approximation (APPROXIMATE).

    * OU bath (:math:`\\Gamma > 0`): :math:`2\\Gamma_a (T_b - T_a) = \\zeta_a T_a`
      (Khalil & Garzó 2014 treat this bath);
    * white noise (:math:`\\Gamma = 0`, D > 0): :math:`\\zeta_a T_a = 2D/m_a`, the
      model's mass-dependent forcing (the noise acts on the momentum);
    * free cooling: the homogeneous cooling state, all :math:`\\zeta_a` equal
      (Garzó & Dufty 1999); returns :math:`T_a / T` with
      :math:`T = \\sum_a x_a T_a` (only ratios are stationary).

    Returns
    -------
    ndarray, shape (S,)
        Temperatures (energy), or their ratios to T in free cooling.
    """
    m = _require(model, "maxwellian_temperatures")
    _require_stationary(m)
    n = m.n_species
    masses = np.array(m.masses)
    x = np.array(m.fractions)
    if m.is_cooling:
        if n == 1:
            return np.ones(1)

        def equations(log_t):
            t = np.exp(log_t)
            z = cooling_rates(m, t)
            scale = collision_frequencies(m, t).sum(axis=1).mean()  # > 0 also when elastic
            return np.concatenate([(z[1:] - z[0]) / scale, [np.dot(x, t) - 1]])

        return _solve_log(equations, _hcs_guesses(m), "maxwellian_temperatures (free cooling)")
    friction = np.array(m.species_friction)
    heating = 2 * m.bath.noise / masses
    if m.bath.friction == 0:
        def equations(log_t):
            t = np.exp(log_t)
            return cooling_rates(m, t) * t / heating - 1

        # a one-species guess: zeta T ~ T^{3/2}
        zeta1 = cooling_rates(m, np.ones(n))
        guess = np.maximum((heating / np.maximum(zeta1, 1e-300)) ** (2 / 3), 1e-12)
        return _solve_log(equations, [guess], "maxwellian_temperatures (white noise)")
    t_bath = m.bath_temperature

    def equations(log_t):
        t = np.exp(log_t)
        return (2 * friction * (t_bath - t) - cooling_rates(m, t) * t) / (2 * friction * t_bath)

    return _solve_log(equations, [np.full(n, t_bath)], "maxwellian_temperatures (OU bath)")


def maxwellian_temperature_ratio(model: Model) -> float:
    """:math:`T_1 / T_2` of a binary mixture, Maxwellian approximation (APPROXIMATE).

    Montanero & Garzó (Granular Matter 4, 17 (2002)) found it within a few
    per cent of DSMC in the HCS for moderate inelasticity.
    """
    model.require_binary("maxwellian_temperature_ratio")
    t = maxwellian_temperatures(model)
    return float(t[0] / t[1])


def _one_species(model: Model, what: str) -> Model:
    m = _require(model, what)
    if m.n_species != 1:
        raise ParameterError(f"{what} is the one-species first Sonine approximation; this model "
                             f"has {m.n_species} species")
    return m


def sonine_collision_integrals(r: float, d: int) -> dict[str, tuple[float, float]]:
    """The one-species collision integrals of the first Sonine approximation (APPROXIMATE).

    For :math:`f = f_M[1 + a_2 S_2(c^2)]`, linearised in :math:`a_2`, in units of
    :math:`n\\chi\\sigma^{d-1} v_0 K_d` (:math:`v_0 = \\sqrt{2T/m}`), each as
    (coefficient of 1, coefficient of :math:`a_2`): ``"nu"`` the collision
    frequency (:math:`\\sqrt2(1 - a_2/16)`), ``"mu2"`` and ``"mu4"`` the loss rates of
    :math:`\\langle c^2\\rangle` and :math:`\\langle c^4\\rangle` (module docstring).
    """
    s2 = math.sqrt(2)
    mu2_0 = (1 - r * r) / s2
    return {
        "nu": (s2, -s2 / 16),
        "mu2": (mu2_0, 3 / 16 * mu2_0),
        "mu4": ((1 - r * r) / (2 * s2) * (2 * r * r + 2 * d + 3),
                (1 + r) / (32 * s2) * (85 + 62 * d - 117 * r - 30 * r * d + 30 * r * r
                                       - 30 * r ** 3)),
    }


def sonine_a2(model: Model, *, temperature: float | None = None) -> float:
    """One species' :math:`a_2 = \\frac{d}{d+2}\\langle c^4\\rangle/\\langle c^2\\rangle^2 - 1`,
    first Sonine approximation, linearised (APPROXIMATE; van Noije & Ernst 1998).

    Free cooling: :math:`16(1-r)(1-2r^2)/[9 + 24d - r(41 - 8d) + 30r^2(1-r)]`;
    white noise: :math:`16(1-r)(1-2r^2)/[73 + 56d - 3r(35 + 8d) + 30r^2(1-r)]`;
    OU bath: between the two, depending on :math:`\\Gamma_a` against the collision
    rate at the stationary temperature (``temperature``, default the first Sonine
    approximation's own, :func:`sonine_temperatures`, as :func:`sonine_mixture_a2` uses:
    identical species give the one species' value).
    """
    m = _one_species(model, "sonine_a2")
    d = m.dimension
    r = m.restitution[0][0]
    integrals = sonine_collision_integrals(r, d)
    (mu2_0, mu2_1), (mu4_0, mu4_1) = integrals["mu2"], integrals["mu4"]
    top = mu4_0 - (d + 2) * mu2_0
    if m.is_cooling:
        return top / ((d + 2) * (mu2_0 + mu2_1) - mu4_1)
    epsilon = 0.0
    if m.bath.friction > 0:
        t = float(sonine_temperatures(m)[0]) if temperature is None else temperature
        v0 = math.sqrt(2 * t / m.masses[0])
        epsilon = m.species_friction[0] / (m.pair_rate_constant[0][0] * v0 * _k(d))
    return top / ((d + 2) * mu2_1 - (d + 2) * d * epsilon - mu4_1)


def hcs_cooling_rate(model: Model, temperature: float = 1.0, *, sonine: bool = True) -> float:
    """The cooling rate :math:`\\zeta` of the HCS at global temperature T (1 / time), APPROXIMATE.

    One species: :math:`\\zeta = \\frac{2K_d}{d}(1-r^2)n\\chi\\sigma^{d-1}\\sqrt{T/m}\\,
    (1 + \\frac{3}{16}a_2)` (first Sonine approximation; ``sonine=False``: the
    Maxwellian approximation, without the factor). Mixtures: the common
    :math:`\\zeta_a` at :math:`T_a = (T_a/T)\\, T`, with the :math:`a_2` corrections
    (:func:`sonine_cooling_rates` at :func:`sonine_temperatures`) or without them
    (``sonine=False``: :func:`cooling_rates` at :func:`maxwellian_temperatures`).
    """
    m = _require(model, "hcs_cooling_rate")
    if not m.is_cooling:
        raise ParameterError("hcs_cooling_rate is for a freely cooling model (no bath)")
    if not temperature > 0:
        raise ParameterError(f"temperature = {temperature}: must be > 0")
    if m.n_species == 1 or not sonine:
        ratios = maxwellian_temperatures(m)
        zeta = float(np.dot(m.fractions, cooling_rates(m, ratios * temperature) * ratios))
        if m.n_species == 1 and sonine:
            zeta *= 1 + 3 / 16 * sonine_a2(m)
        return zeta
    ratios = sonine_temperatures(m)
    t = ratios * temperature
    return float(np.dot(m.fractions, sonine_cooling_rates(m, t, _a2_at(m, t)) * ratios))


def haff_temperature(model: Model, times, initial_temperature: float, *,
                     sonine: bool = True) -> np.ndarray:
    """Haff's law, :math:`T(t) = T(0) / (1 + \\zeta(T(0))\\, t / 2)^2` (APPROXIMATE through zeta).

    Exact in form for the HCS (:math:`\\zeta \\propto \\sqrt T`); the rate is
    :func:`hcs_cooling_rate`'s.
    """
    zeta0 = hcs_cooling_rate(model, initial_temperature, sonine=sonine)
    times = np.asarray(times, dtype=float)
    return initial_temperature / (1 + zeta0 * times / 2) ** 2


def sonine_mixture_integrals(model: Model, temperatures) -> dict[str, tuple[np.ndarray, ...]]:
    """The collision integrals :math:`J_{ab}[v^2]`, :math:`J_{ab}[v^4]` of the first Sonine
    approximation (APPROXIMATE), linear in the :math:`a_2` of both species.

    .. math:: J_{ab}[\\psi] = J^{(0)}_{ab} + a_2^{(a)} J^{(a)}_{ab} + a_2^{(b)} J^{(b)}_{ab},

    the rate of change of :math:`\\langle\\psi(\\mathbf v)\\rangle_a` (per a-particle; units
    velocity^2 / time and velocity^4 / time) by collisions with b, for
    :math:`f_a = f_{M,a}[1 + a_2^{(a)} S_2(c_a^2)]` at ``temperatures``; the polynomials
    :math:`P`, :math:`Q` of the module docstring (derived there; Garzó & Dufty, Phys. Rev.
    E 60, 5706 (1999) and Montanero & Garzó, Granular Matter 4, 17 (2002) treat d = 3).

    Returns
    -------
    dict
        ``"v2"`` and ``"v4"``, each ``(zeroth, own, partner)``: arrays of shape (S, S),
        the coefficients of 1, :math:`a_2^{(a)}` and :math:`a_2^{(b)}` of :math:`J_{ab}`.
    """
    m = _require(model, "sonine_mixture_integrals")
    t = _temperatures_argument(m, temperatures)
    d = m.dimension
    masses = np.array(m.masses)
    theta = t / masses
    th_a, th_b = theta[:, None], theta[None, :]
    th_ab = th_a + th_b
    al = th_a / th_ab
    be = 1 - al
    rho = (1 + np.array(m.restitution)) * masses[None, :] / (masses[:, None] + masses[None, :])
    c = (np.array(m.fractions)[None, :] * np.array(m.pair_rate_constant) * _k(d)
         * np.sqrt(2 * th_ab) * th_ab)
    p0 = 2 * rho * (rho - 2 * al)
    pa = al ** 2 * rho * (2 * al + 3 * rho - 8) / 4
    pb = be ** 2 * rho * (2 * al + 3 * rho) / 4
    q0 = 4 * rho * (rho - 2 * al) * (al ** 2 + (d + 2) * al - 4 * al * rho + 2 * rho ** 2)
    qa = al ** 2 * rho / 2 * (-6 * al ** 3 + 2 * d * al ** 2 - 9 * al ** 2 * rho + 28 * al ** 2
                              + 3 * d * al * rho - 16 * d * al - 24 * al * rho ** 2
                              + 78 * al * rho - 80 * al + 12 * d * rho - 16 * d
                              + 30 * rho ** 3 - 96 * rho ** 2 + 96 * rho - 32)
    qb = be ** 2 * rho / 2 * (-6 * al ** 3 + 2 * d * al ** 2 - 9 * al ** 2 * rho + 4 * al ** 2
                              + 3 * d * al * rho - 24 * al * rho ** 2 + 6 * al * rho
                              + 30 * rho ** 3)
    c4 = c * th_ab
    return {"v2": (c * p0, c * pa, c * pb), "v4": (c4 * q0, c4 * qa, c4 * qb)}


def _a2_argument(model: Model, a2) -> np.ndarray:
    a = np.asarray(a2, dtype=float)
    if a.shape != (model.n_species,) or not np.all(np.isfinite(a)):
        raise ParameterError(f"a2 = {a.tolist()}: expected {model.n_species} finite "
                             "numbers, one per species")
    return a


def _rates(zeroth, own, partner, a):
    """sum_b J_ab with the a_2's: the per-species totals."""
    return zeroth.sum(axis=1) + a * own.sum(axis=1) + partner @ a


def sonine_cooling_rates(model: Model, temperatures, a2) -> np.ndarray:
    """Partial cooling rates with the :math:`a_2` corrections, first Sonine approximation
    (APPROXIMATE; 1 / time).

    .. math:: \\zeta_a = -\\frac{m_a}{d\\,T_a}\\sum_b J_{ab}[v^2]
       = \\zeta_a^{(0)} - \\frac{m_a}{d\\,T_a}\\sum_b\\big(a_2^{(a)} J^{(a)}_{ab}
       + a_2^{(b)} J^{(b)}_{ab}\\big)

    (:func:`sonine_mixture_integrals`; :math:`\\zeta_a^{(0)}` is :func:`cooling_rates`').
    One species: :math:`\\zeta^{(0)}(1 + \\frac{3}{16}a_2)`.

    Parameters
    ----------
    model : Model
        Hard spheres.
    temperatures, a2 : sequence of float, length S
        :math:`T_a` (energy) and :math:`a_2^{(a)}`.

    Returns
    -------
    ndarray, shape (S,)
    """
    m = _require(model, "sonine_cooling_rates")
    t = _temperatures_argument(m, temperatures)
    a = _a2_argument(m, a2)
    j2 = sonine_mixture_integrals(m, t)["v2"]
    return -np.array(m.masses) * _rates(*j2, a) / (m.dimension * t)


def _a2_at(m: Model, t: np.ndarray) -> np.ndarray:
    """The linearised fourth-moment equations (module docstring) solved for the a_2's."""
    d = m.dimension
    n = m.n_species
    theta = t / np.array(m.masses)
    integrals = sonine_mixture_integrals(m, t)
    (p0, pa, pb), (q0, qa, qb) = integrals["v2"], integrals["v4"]
    c2 = np.diag(pa.sum(axis=1)) + pb
    c4 = np.diag(qa.sum(axis=1)) + qb
    if m.is_cooling:
        lam = p0.sum(axis=1)
    elif m.bath.friction > 0:
        lam = 2 * d * np.array(m.species_friction) * theta
    else:
        lam = np.zeros(n)
    factor = (2 * (d + 2) * theta)[:, None]
    matrix = c4 - factor * (c2 + np.diag(lam))
    rhs = factor[:, 0] * p0.sum(axis=1) - q0.sum(axis=1)
    return np.linalg.solve(matrix, rhs)


def sonine_mixture_a2(model: Model, temperatures=None) -> np.ndarray:
    """Every species' :math:`a_2^{(a)} = \\frac{d}{d+2}\\langle v^4\\rangle_a/\\langle v^2
    \\rangle_a^2 - 1`, first Sonine approximation, linearised (APPROXIMATE).

    The S linear equations

    .. math:: \\sum_b J_{ab}[v^4] = 2(d+2)\\frac{T_a}{m_a}\\Big[\\sum_b J_{ab}[v^2]
       + \\lambda_a a_2^{(a)}\\Big]

    linearised in the :math:`a_2` (module docstring; :math:`\\lambda_a` is
    :math:`\\sum_b J^{(0)}_{ab}[v^2]` in the HCS, :math:`2d\\Gamma_a T_a/m_a` with the OU
    bath, 0 with white noise; products of :math:`a_2`'s dropped, as van Noije & Ernst do for
    one species; the d = 3 mixture theory: Garzó & Dufty, Phys. Rev. E 60, 5706 (1999),
    Montanero & Garzó, Granular Matter 4, 17 (2002)). ``temperatures``:
    the :math:`T_a` (in the HCS only their ratios matter); default those of
    :func:`sonine_temperatures`, the first Sonine approximation's own. One species at
    the same temperature: :func:`sonine_a2`.

    Parameters
    ----------
    model : Model
        Hard spheres, any bath.
    temperatures : sequence of float, length S, optional
        The :math:`T_a` (energy) at which to solve.

    Returns
    -------
    ndarray, shape (S,)
    """
    m = _require(model, "sonine_mixture_a2")
    t = sonine_temperatures(m) if temperatures is None else _temperatures_argument(m, temperatures)
    return _a2_at(m, t)


def sonine_temperatures(model: Model) -> np.ndarray:
    """The stationary :math:`T_a`, first Sonine approximation (APPROXIMATE).

    The equations of :func:`maxwellian_temperatures` with the :math:`a_2`-corrected
    cooling rates (:func:`sonine_cooling_rates`), the :math:`a_2^{(a)}` solved at every
    step from :func:`sonine_mixture_a2`'s equations (Garzó & Dufty 1999): the HCS's
    equal :math:`\\zeta_a` (returns :math:`T_a/T`, :math:`T = \\sum_a x_a T_a`), white noise's
    :math:`\\zeta_a T_a = 2D/m_a` (noise on the momentum, mass-dependent forcing per unit
    mass), the OU bath's :math:`2\\Gamma_a(T_b - T_a) = \\zeta_a T_a`.

    Returns
    -------
    ndarray, shape (S,)
    """
    m = _require(model, "sonine_temperatures")
    _require_stationary(m)
    n = m.n_species
    masses = np.array(m.masses)
    x = np.array(m.fractions)
    guess = maxwellian_temperatures(m)

    def zeta(t):
        return sonine_cooling_rates(m, t, _a2_at(m, t))

    if m.is_cooling:
        if n == 1:
            return np.ones(1)

        def equations(log_t):
            t = np.exp(log_t)
            z = zeta(t)
            scale = collision_frequencies(m, t).sum(axis=1).mean()
            return np.concatenate([(z[1:] - z[0]) / scale, [np.dot(x, t) - 1]])

        return _solve_log(equations, [guess, *_hcs_guesses(m)],
                          "sonine_temperatures (free cooling)")
    if m.bath.friction == 0:
        heating = 2 * m.bath.noise / masses

        def equations(log_t):
            t = np.exp(log_t)
            return zeta(t) * t / heating - 1

        return _solve_log(equations, [guess], "sonine_temperatures (white noise)")
    friction = np.array(m.species_friction)
    t_bath = m.bath_temperature

    def equations(log_t):
        t = np.exp(log_t)
        return (2 * friction * (t_bath - t) - zeta(t) * t) / (2 * friction * t_bath)

    return _solve_log(equations, [guess], "sonine_temperatures (OU bath)")


def sonine_temperature_ratio(model: Model) -> float:
    """:math:`T_1 / T_2` of a binary mixture, first Sonine approximation (APPROXIMATE):
    :func:`sonine_temperatures`."""
    model.require_binary("sonine_temperature_ratio")
    t = sonine_temperatures(model)
    return float(t[0] / t[1])
