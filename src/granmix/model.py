"""The driven mixture: validated, immutable parameters and the conventions.

This module is the one place that defines the conventions of granmix:

* the collision rule (paper Eq. ``collision``): a particle of species ``a``
  colliding with one of species ``b`` leaves with

  .. math:: v_a' = \\tilde\\gamma_{ab} v_a + (1 - \\tilde\\gamma_{ab}) v_b,
     \\qquad \\tilde\\gamma_{ab} = 1 - (1 + r_{ab}) \\frac{m_b}{m_a + m_b},

  so that for equal masses :math:`\\tilde\\gamma_{aa} = \\gamma_{aa} = (1 - r_{aa})/2`.
  The partner weight :math:`1 - \\tilde\\gamma_{ab}` exceeds 1 when a light
  particle hits a heavy one;
* the bath (paper Eq. ``driv``): :math:`m_a \\dot v = -\\Gamma v + \\xi`,
  :math:`\\langle \\xi(t) \\xi(t') \\rangle = 2 D \\delta(t - t')`, i.e. per species
  :math:`\\Gamma_a = \\Gamma / m_a` and :math:`D_a = D / m_a^2`;
* the temperature :math:`T_a = m_a \\langle v_a^2 \\rangle` (so that
  :math:`T_a = T_b = D / \\Gamma` in the elastic limit; the paper's text writes
  a factor 1/2 that its own formulas do not use), in ``d`` dimensions
  :math:`T_a = m_a \\langle |\\mathbf v_a|^2 \\rangle / d`;
* in ``d > 1`` dimensions (``Mixture.dimension``; the paper's model is ``d = 1``)
  a collision draws a unit vector :math:`\\hat s` uniformly on the sphere and
  moves the velocities along it only (:func:`collide_vectors`):
  :math:`\\mathbf v_a' = \\mathbf v_a - (1 - \\tilde\\gamma_{ab})
  [(\\mathbf v_a - \\mathbf v_b)\\cdot\\hat s]\\,\\hat s`; in ``d = 1``,
  :math:`\\hat s = \\pm 1` and this is the rule above;
* no bath (friction = 0 and noise = 0) is a freely cooling gas
  (:attr:`granmix.Model.is_cooling`);
* the mass ratio :math:`\\zeta = m_1 / m_2` and the number fraction
  :math:`p = x_1`.

The collision kernel (:class:`Collisions`) says how often pairs collide:

* ``"maxwell"`` (the paper's, the default): each particle collides at rate
  :math:`1/\\tau_c` with a partner chosen uniformly at random, so with a
  partner of species ``b`` at rate :math:`x_b / \\tau_c`, whatever the velocities;
* ``"hard_spheres"`` (rods, disks, spheres in d = 1, 2, 3; any d >= 1): in a
  homogeneous system of N particles at number density n, the pair (i, j) of
  species (a, b) collides with a direction :math:`\\hat s` in the solid angle
  :math:`d\\Omega` at the rate (Boltzmann-Enskog)

  .. math:: \\frac{n \\chi}{N} \\sigma_{ab}^{d-1}\\, (\\mathbf g\\cdot\\hat s)\\,
     \\Theta(\\mathbf g\\cdot\\hat s)\\, d\\Omega, \\qquad \\mathbf g = \\mathbf v_i - \\mathbf v_j,
     \\qquad \\sigma_{ab} = (\\sigma_a + \\sigma_b) / 2,

  (:meth:`granmix.Model.pair_rate_constant` is :math:`n \\chi \\sigma_{ab}^{d-1}`), with
  the collision rule above; :math:`\\chi` is the contact value of the pair
  correlation (Enskog; 1 for a dilute gas). Integrated over directions the pair
  collides at rate :math:`(n\\chi/N)\\sigma_{ab}^{d-1} \\beta_d |\\mathbf g|`,
  :math:`\\beta_d` = :func:`hemisphere_moment` ``(d, 1)`` (:math:`\\pi` in d = 3), so
  one particle of an elastic one-species gas at temperature T collides
  :math:`\\frac{N-1}{N} n\\chi\\sigma^{d-1} \\frac{2\\pi^{(d-1)/2}}{\\Gamma(d/2)}\\sqrt{T/m}`
  times per unit time (d = 3: :math:`4 n \\chi \\sigma^2 \\sqrt{\\pi T / m}`). In d = 1
  the "sphere" is :math:`\\{+1, -1\\}` with the counting measure.

Numbers may be ``float`` or :class:`fractions.Fraction` (ints count as
rationals); a model is exact or float throughout, decided by its inputs: built
from rationals only it is exact (:meth:`granmix.Model.is_exact`) and gives exact
results in the theory; one float among them makes every parameter a float.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from numbers import Integral, Rational, Real
from typing import Any, Sequence

import numpy as np

from .errors import ParameterError

__all__ = [
    "Bath",
    "Collisions",
    "KERNELS",
    "Mixture",
    "Model",
    "collide",
    "collide_vectors",
    "hemisphere_moment",
    "model_from_description",
    "species_counts",
    "temperature_from_second_moment",
    "to_exact",
]

Number = float | Fraction


# --------------------------------------------------------------------------
# small named validators
# --------------------------------------------------------------------------
def _real(name: str, value: Any) -> Number:
    """A finite real number (int, float or Fraction; not bool, not str)."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(
            f"{name} = {value!r}: expected a real number, got {type(value).__name__}"
        )
    if isinstance(value, Rational):
        return Fraction(value) if not isinstance(value, Fraction) else value
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r}: must be a finite number")
    return value


#: masses a model may hold (unit of mass: any); beyond, m^2 or D / m^2 leave float64
MASS_RANGE = (1e-100, 1e100)
#: the largest ratio of two masses: beyond, 1 - m_b / (m_a + m_b) keeps fewer than 4 digits
MAX_MASS_RATIO = 1e12


def _positive(name: str, value: Any) -> Number:
    value = _real(name, value)
    if not value > 0:
        raise ParameterError(f"{name} = {value}: must be > 0")
    return value


def _non_negative(name: str, value: Any) -> Number:
    value = _real(name, value)
    if not value >= 0:
        raise ParameterError(f"{name} = {value}: must be >= 0")
    return value


def _unit_interval(name: str, value: Any) -> Number:
    value = _real(name, value)
    if not 0 <= value <= 1:
        raise ParameterError(f"{name} = {value}: must lie in [0, 1]")
    return value


def _dimension(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral) or value < 1:
        raise ParameterError(
            f"dimension = {value!r}: expected an integer >= 1 (the number of velocity components)"
        )
    return int(value)


def _sequence(name: str, value: Any, length: int | None = None) -> tuple:
    if isinstance(value, (str, bytes)):
        raise ParameterError(f"{name} = {value!r}: expected a list, got {type(value).__name__}")
    if not isinstance(value, Sequence):
        try:
            value = list(value)  # numpy arrays and other iterables
        except TypeError:
            raise ParameterError(
                f"{name} = {value!r}: expected a list, got {type(value).__name__}"
            ) from None
    if length is not None and len(value) != length:
        raise ParameterError(
            f"{name} = {list(value)!r}: expected {length} "
            f"{'entry' if length == 1 else 'entries'} (one per species), "
            f"got {len(value)}"
        )
    return tuple(value)


def to_exact(value: Number) -> Fraction:
    """The rational a decimal input stands for: ``0.005 -> 1/200``.

    Floats are read through their shortest decimal representation, which is
    what the user typed in a config file, not the nearest binary fraction.
    """
    if isinstance(value, Fraction):
        return value
    if isinstance(value, Rational):
        return Fraction(value)
    return Fraction(repr(float(value)))


# --------------------------------------------------------------------------
# the parameters
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Mixture:
    """The species of the gas.

    Parameters
    ----------
    masses : sequence of float, length S
        Masses :math:`m_a > 0` (units of mass).
    fractions : sequence of float, length S
        Number fractions :math:`x_a \\ge 0`, summing to 1 (``p = fractions[0]``).
    restitution : S x S nested sequence of float
        Symmetric restitution coefficients :math:`r_{ab} \\in [0, 1]`.
    dimension : int
        Number of velocity components :math:`d \\ge 1` (1: the paper's scalar model).
    """

    masses: tuple[Number, ...]
    fractions: tuple[Number, ...]
    restitution: tuple[tuple[Number, ...], ...]
    dimension: int = 1

    def __post_init__(self) -> None:
        masses = _sequence("masses", self.masses)
        if len(masses) < 1:
            raise ParameterError("masses = []: need at least one species")
        n = len(masses)
        masses = tuple(_positive(f"masses[{a}]", m) for a, m in enumerate(masses))
        for a, m in enumerate(masses):
            # D / m_a^2 and m_a v^2 must stay finite, non-zero float64 numbers
            if not MASS_RANGE[0] <= m <= MASS_RANGE[1]:
                raise ParameterError(
                    f"masses[{a}] = {float(m):g}: must lie in [{MASS_RANGE[0]:g}, "
                    f"{MASS_RANGE[1]:g}] (choose the unit of mass near the masses)")
        if max(masses) > MAX_MASS_RATIO * min(masses):
            raise ParameterError(
                f"masses = {[float(m) for m in masses]}: the largest is "
                f"{float(max(masses) / min(masses)):.3g} times the smallest, more than "
                f"{MAX_MASS_RATIO:g}: the collision rule's weights m_b / (m_a + m_b) would "
                "not be resolved in float64")
        fractions = _sequence("fractions", self.fractions, n)
        fractions = tuple(
            _unit_interval(f"fractions[{a}]", x) for a, x in enumerate(fractions)
        )
        total = sum(fractions)
        exact_total = all(isinstance(x, Fraction) for x in fractions)
        if (exact_total and total != 1) or (not exact_total and abs(total - 1) > 1e-12):
            raise ParameterError(
                f"fractions = {[_show(x) for x in fractions]}: must sum to 1, "
                f"they sum to {_show(total)}"
            )
        rows = _sequence("restitution", self.restitution, n)
        matrix = []
        for a, row in enumerate(rows):
            row = _sequence(f"restitution[{a}]", row, n)
            matrix.append(
                tuple(
                    _unit_interval(f"restitution[{a}][{b}]", r) for b, r in enumerate(row)
                )
            )
        for a in range(n):
            for b in range(a + 1, n):
                if matrix[a][b] != matrix[b][a]:
                    raise ParameterError(
                        f"restitution[{a}][{b}] = {_show(matrix[a][b])} but "
                        f"restitution[{b}][{a}] = {_show(matrix[b][a])}: the "
                        "restitution matrix must be symmetric"
                    )
        matrix = tuple(matrix)
        if not _all_exact((*masses, *fractions, *(r for row in matrix for r in row))):
            masses, fractions = _floats(masses), _floats(fractions)
            matrix = tuple(_floats(row) for row in matrix)
        object.__setattr__(self, "masses", masses)
        object.__setattr__(self, "fractions", fractions)
        object.__setattr__(self, "restitution", matrix)
        object.__setattr__(self, "dimension", _dimension(self.dimension))

    @property
    def n_species(self) -> int:
        return len(self.masses)


@dataclass(frozen=True)
class Bath:
    """The Ornstein-Uhlenbeck bath, :math:`m \\dot v = -\\Gamma v + \\xi`.

    Parameters
    ----------
    friction : float
        :math:`\\Gamma \\ge 0` (mass / time); 0 means pure white-noise driving.
    noise : float
        :math:`D > 0`, with :math:`\\langle\\xi(t)\\xi(t')\\rangle = 2D\\delta(t-t')`
        (mass^2 velocity^2 / time), per velocity component. ``friction = 0`` with
        ``noise = 0`` is no bath at all: a freely cooling gas.
    """

    friction: Number
    noise: Number

    def __post_init__(self) -> None:
        friction = _non_negative("friction", self.friction)
        noise = _real("noise", self.noise)
        if not (noise > 0 or (noise == 0 and friction == 0)):
            raise ParameterError(
                f"noise = {_show(noise)}: must be > 0 "
                "(or 0 together with friction = 0: no bath, free cooling)"
            )
        if not _all_exact((friction, noise)):
            friction, noise = float(friction), float(noise)
        object.__setattr__(self, "friction", friction)
        object.__setattr__(self, "noise", noise)

    @classmethod
    def from_temperature(cls, friction: Number, temperature: Number) -> "Bath":
        """A bath of temperature :math:`T_b = D / \\Gamma` (needs :math:`\\Gamma > 0`)."""
        friction = _real("friction", friction)
        if not friction > 0:
            raise ParameterError(
                f"friction = {friction}: a bath temperature needs friction > 0; "
                "with friction = 0 give the noise D instead"
            )
        temperature = _positive("temperature", temperature)
        return cls(friction=friction, noise=friction * temperature)

    @property
    def temperature(self) -> Number:
        """:math:`T_b = D / \\Gamma`; ``inf`` when :math:`\\Gamma = 0` (also without a bath)."""
        if self.friction == 0:
            return math.inf
        return self.noise / self.friction


#: The collision kernels: how the rate of a pair's collisions depends on its velocities.
KERNELS = ("maxwell", "hard_spheres")


@dataclass(frozen=True)
class Collisions:
    """The collision kernel: which pairs collide how often (see the module docstring).

    Parameters
    ----------
    kernel : {"maxwell", "hard_spheres"}
        ``"maxwell"`` (default): every particle collides at rate :math:`1/\\tau_c`
        (``Model.tau_c``) whatever the velocities. ``"hard_spheres"``: the pair
        rate :math:`(n\\chi/N)\\sigma_{ab}^{d-1}(\\mathbf g\\cdot\\hat s)\\Theta(\\mathbf g\\cdot\\hat s)\\,d\\Omega`.
    diameters : sequence of float, length S, or None
        Hard spheres only: :math:`\\sigma_a > 0` (length), one per species.
    density : float or None
        Hard spheres only: the number density :math:`n > 0` (1 / length^d).
    contact_value : float
        Hard spheres only: :math:`\\chi > 0`, the pair correlation at contact
        (Enskog); 1 (the default) is the dilute Boltzmann gas.
    """

    kernel: str = "maxwell"
    diameters: tuple[Number, ...] | None = None
    density: Number | None = None
    contact_value: Number = 1

    def __post_init__(self) -> None:
        if self.kernel not in KERNELS:
            raise ParameterError(
                f"kernel = {self.kernel!r}: expected one of {', '.join(map(repr, KERNELS))}"
            )
        if self.kernel == "maxwell":
            for name, value, default in (("diameters", self.diameters, None),
                                         ("density", self.density, None),
                                         ("contact_value", self.contact_value, 1)):
                if value != default:
                    raise ParameterError(
                        f"{name} = {value!r}: only the hard-sphere kernel has it; "
                        "set kernel = 'hard_spheres' or leave it out"
                    )
            return
        if self.diameters is None:
            raise ParameterError("diameters is missing: the hard-sphere kernel needs one "
                                 "diameter per species")
        if self.density is None:
            raise ParameterError("density is missing: the hard-sphere kernel needs the "
                                 "number density n > 0")
        diameters = _sequence("diameters", self.diameters)
        diameters = tuple(_positive(f"diameters[{a}]", x) for a, x in enumerate(diameters))
        object.__setattr__(self, "diameters", diameters)
        object.__setattr__(self, "density", _positive("density", self.density))
        object.__setattr__(self, "contact_value",
                           _positive("contact_value", self.contact_value))

    @property
    def is_hard_spheres(self) -> bool:
        return self.kernel == "hard_spheres"

    def _mapped(self, convert) -> "Collisions":
        if not self.is_hard_spheres:
            return self
        return Collisions(kernel=self.kernel,
                          diameters=tuple(convert(x) for x in self.diameters),
                          density=convert(self.density),
                          contact_value=convert(self.contact_value))

    def _numbers(self):
        if self.is_hard_spheres:
            yield from self.diameters
            yield self.density
            yield self.contact_value


#: the Maxwell kernel, every model's default
MAXWELL = Collisions()


def hemisphere_moment(dimension: int, k: int):
    """:math:`\\int_{\\hat s\\cdot\\hat g > 0} (\\hat s\\cdot\\hat g)^k\\, d\\Omega
    = \\pi^{(d-1)/2}\\, \\Gamma((k+1)/2) / \\Gamma((k+d)/2)`.

    Over the half of the unit sphere of :math:`\\mathbb R^d` that faces
    :math:`\\hat g` (d = 1: the one point :math:`\\hat s = \\hat g`, value 1). With
    :math:`\\hat s\\cdot\\hat g = \\cos\\theta` and
    :math:`d\\Omega = \\Omega_{d-1} \\sin^{d-2}\\theta\\, d\\theta`, a Beta integral.
    ``k = 1`` gives :math:`\\beta_d` of the total pair rate (d = 1, 2, 3: 1, 2, pi).
    """
    d = _dimension(dimension)
    return math.pi ** ((d - 1) / 2) * math.gamma((k + 1) / 2) / math.gamma((k + d) / 2)


@dataclass(frozen=True)
class Model:
    """A driven (or, without a bath, freely cooling) mixture of inelastic Maxwell molecules.

    Parameters
    ----------
    mixture : Mixture
    bath : Bath
    tau_c : float
        Mean time between two collisions of one particle, :math:`\\tau_c > 0`
        (the Maxwell kernel; a hard-sphere model leaves it at its default, 1,
        and does not use it: its collision rate depends on the velocities).
    collisions : Collisions
        The collision kernel (default: Maxwell).

    Examples
    --------
    >>> model = Model.binary(m1=1, m2=2, p=Fraction(1, 2), r=Fraction(1, 2),
    ...                      friction=Fraction(1, 200), bath_temperature=1, tau_c=25)
    >>> model.zeta
    Fraction(1, 2)
    """

    mixture: Mixture
    bath: Bath
    tau_c: Number = field(default=1)
    collisions: Collisions = field(default=MAXWELL)

    def __post_init__(self) -> None:
        if not isinstance(self.mixture, Mixture):
            raise ParameterError(f"mixture = {self.mixture!r}: expected a granmix.Mixture")
        if not isinstance(self.bath, Bath):
            raise ParameterError(f"bath = {self.bath!r}: expected a granmix.Bath")
        if not isinstance(self.collisions, Collisions):
            raise ParameterError(
                f"collisions = {self.collisions!r}: expected a granmix.model.Collisions")
        object.__setattr__(self, "tau_c", _positive("tau_c", self.tau_c))
        # exact or float throughout: one float input makes every parameter a float
        if not self.is_exact() and any(isinstance(x, Fraction) for x in self._numbers()):
            floats = self.as_float()
            # the kernel's numbers too: a default contact_value = 1 is a Fraction until then
            for name in ("mixture", "bath", "tau_c", "collisions"):
                object.__setattr__(self, name, getattr(floats, name))
        if self.collisions.is_hard_spheres:
            if self.tau_c != 1:
                raise ParameterError(
                    f"tau_c = {_show(self.tau_c)}: the hard-sphere kernel has no fixed "
                    "collision time (its rate follows from density, diameters and the "
                    "velocities); leave tau_c out")
            if len(self.collisions.diameters) != self.n_species:
                raise ParameterError(
                    f"diameters = {[_show(x) for x in self.collisions.diameters]}: expected "
                    f"{self.n_species} entries (one per species), "
                    f"got {len(self.collisions.diameters)}")

    # ---- constructors -----------------------------------------------------
    @classmethod
    def binary(
        cls,
        *,
        m1: Number = 1,
        m2: Number = 1,
        p: Number = Fraction(1, 2),
        r: Number | None = None,
        r11: Number | None = None,
        r22: Number | None = None,
        r12: Number | None = None,
        friction: Number,
        noise: Number | None = None,
        bath_temperature: Number | None = None,
        tau_c: Number,
        dimension: int = 1,
    ) -> "Model":
        """A binary mixture in the paper's notation (``r`` sets all three r_ab).

        The defaults are exact (``m1 = m2 = 1``, ``p = 1/2``), so that they never
        decide the arithmetic: the given parameters do.
        """
        r11, r22, r12 = (x if x is not None else r for x in (r11, r22, r12))
        for name, value in (("r11", r11), ("r22", r22), ("r12", r12)):
            if value is None:
                raise ParameterError(f"{name} is missing: give it or r")
        p = _unit_interval("p", p)
        mixture = Mixture(
            masses=(m1, m2), fractions=(p, 1 - p), restitution=((r11, r12), (r12, r22)),
            dimension=dimension,
        )
        return cls(mixture=mixture, bath=_bath(friction, noise, bath_temperature), tau_c=tau_c)

    @classmethod
    def one_species(
        cls,
        *,
        mass: Number = 1,
        r: Number,
        friction: Number,
        noise: Number | None = None,
        bath_temperature: Number | None = None,
        tau_c: Number,
        dimension: int = 1,
    ) -> "Model":
        """A one-component gas (p = 1)."""
        mixture = Mixture(masses=(mass,), fractions=(1,), restitution=((r,),), dimension=dimension)
        return cls(mixture=mixture, bath=_bath(friction, noise, bath_temperature), tau_c=tau_c)

    @classmethod
    def hard_spheres(
        cls,
        *,
        masses: Sequence[Number],
        fractions: Sequence[Number] | None = None,
        restitution: Number | Sequence[Sequence[Number]],
        diameters: Sequence[Number],
        density: Number,
        contact_value: Number = 1,
        friction: Number = 0,
        noise: Number | None = None,
        bath_temperature: Number | None = None,
        dimension: int = 3,
    ) -> "Model":
        """Inelastic hard spheres (d = 3; disks d = 2, rods d = 1).

        ``restitution`` may be one number for every pair; ``fractions`` may be
        left out for one species; no ``noise`` and no ``bath_temperature`` (with
        ``friction = 0``) is free cooling.
        """
        masses = _sequence("masses", masses)
        n = len(masses)
        if fractions is None:
            if n != 1:
                raise ParameterError("fractions is missing: give one per species")
            fractions = (1,)
        if isinstance(restitution, Real) and not isinstance(restitution, bool):
            restitution = tuple((restitution,) * n for _ in range(n))
        if noise is None and bath_temperature is None:
            noise = 0
        return cls(
            mixture=Mixture(masses=masses, fractions=fractions, restitution=restitution,
                            dimension=dimension),
            bath=_bath(friction, noise, bath_temperature),
            collisions=Collisions(kernel="hard_spheres", diameters=diameters, density=density,
                                  contact_value=contact_value),
        )

    # ---- arithmetic ---------------------------------------------------------
    def is_exact(self) -> bool:
        """True when every parameter is a rational number (Fraction or int)."""
        return all(isinstance(x, Fraction) for x in self._numbers())

    def exact(self) -> "Model":
        """The same model with every parameter as a Fraction (decimal reading).

        Float fractions that summed to 1 only to rounding (``p`` and ``1 - p``)
        are divided by their exact sum so that they sum to exactly 1.
        """
        fractions = [to_exact(x) for x in self.fractions]
        total = sum(fractions)
        return self._mapped(to_exact, fractions=tuple(x / total for x in fractions))

    def as_float(self) -> "Model":
        """The same model with every parameter as a float (itself when it has only floats:
        the approximate theories call this inside their root finding)."""
        if all(type(x) is float for x in (*self._numbers(), self.tau_c)):
            return self  # frozen: nothing can tell the copy from the original
        return self._mapped(float)

    def _numbers(self):
        mix = self.mixture
        yield from mix.masses
        yield from mix.fractions
        for row in mix.restitution:
            yield from row
        yield self.bath.friction
        yield self.bath.noise
        if not self.is_hard_spheres:  # a hard-sphere model has no tau_c
            yield self.tau_c
        yield from self.collisions._numbers()

    def _mapped(self, convert, fractions=None) -> "Model":
        mix = self.mixture
        return Model(
            mixture=Mixture(
                masses=tuple(convert(m) for m in mix.masses),
                fractions=fractions or tuple(convert(x) for x in mix.fractions),
                restitution=tuple(tuple(convert(r) for r in row) for row in mix.restitution),
                dimension=mix.dimension,
            ),
            bath=Bath(friction=convert(self.bath.friction), noise=convert(self.bath.noise)),
            tau_c=convert(self.tau_c),
            collisions=self.collisions._mapped(convert),
        )

    # ---- derived quantities (the one place that defines them) --------------
    @property
    def n_species(self) -> int:
        return self.mixture.n_species

    @property
    def dimension(self) -> int:
        """Number of velocity components :math:`d` (1: the paper's model)."""
        return self.mixture.dimension

    @property
    def is_cooling(self) -> bool:
        """True without a bath (friction = noise = 0): the gas cools freely, :math:`T_a \\to 0`."""
        return self.bath.noise == 0

    @property
    def masses(self) -> tuple[Number, ...]:
        return self.mixture.masses

    @property
    def fractions(self) -> tuple[Number, ...]:
        return self.mixture.fractions

    @property
    def restitution(self) -> tuple[tuple[Number, ...], ...]:
        return self.mixture.restitution

    @property
    def zeta(self) -> Number:
        """Mass ratio :math:`\\zeta = m_1 / m_2` (binary mixtures)."""
        self.require_binary("zeta")
        return self.masses[0] / self.masses[1]

    @property
    def p(self) -> Number:
        """Number fraction of species 1, :math:`p = x_1`."""
        return self.fractions[0]

    @property
    def gamma(self) -> tuple[tuple[Number, ...], ...]:
        """:math:`\\gamma_{ab} = (1 - r_{ab}) / 2` (paper, after Eq. ``fou``)."""
        return tuple(tuple((1 - r) / 2 for r in row) for row in self.restitution)

    @property
    def own_weight(self) -> tuple[tuple[Number, ...], ...]:
        """:math:`\\tilde\\gamma_{ab} = 1 - (1 + r_{ab}) m_b / (m_a + m_b)`.

        The weight of a particle's own velocity in its post-collision velocity;
        equal to :math:`\\gamma_{aa}` for like particles. May be negative.
        """
        m, r = self.masses, self.restitution
        n = self.n_species
        return tuple(
            tuple(1 - (1 + r[a][b]) * m[b] / (m[a] + m[b]) for b in range(n)) for a in range(n)
        )

    @property
    def partner_weight(self) -> tuple[tuple[Number, ...], ...]:
        """:math:`1 - \\tilde\\gamma_{ab} = (1 + r_{ab}) m_b / (m_a + m_b)`, in [0, 2]."""
        m, r = self.masses, self.restitution
        n = self.n_species
        return tuple(
            tuple((1 + r[a][b]) * m[b] / (m[a] + m[b]) for b in range(n)) for a in range(n)
        )

    @property
    def species_friction(self) -> tuple[Number, ...]:
        """:math:`\\Gamma_a = \\Gamma / m_a` (1 / time), the inverse of :math:`\\tau_{ba}`."""
        return tuple(self.bath.friction / m for m in self.masses)

    @property
    def species_noise(self) -> tuple[Number, ...]:
        """:math:`D_a = D / m_a^2` (velocity^2 / time)."""
        return tuple(self.bath.noise / (m * m) for m in self.masses)

    @property
    def bath_temperature(self) -> Number:
        """:math:`T_b = D / \\Gamma`; ``inf`` without friction."""
        return self.bath.temperature

    @property
    def kernel(self) -> str:
        """The collision kernel's name, one of ``KERNELS``."""
        return self.collisions.kernel

    @property
    def is_hard_spheres(self) -> bool:
        return self.collisions.is_hard_spheres

    @property
    def pair_diameters(self) -> tuple[tuple[Number, ...], ...]:
        """:math:`\\sigma_{ab} = (\\sigma_a + \\sigma_b) / 2` (hard spheres)."""
        self._require_hard_spheres("pair_diameters")
        sigma = self.collisions.diameters
        return tuple(tuple((sa + sb) / 2 for sb in sigma) for sa in sigma)

    @property
    def pair_rate_constant(self) -> tuple[tuple[Number, ...], ...]:
        """:math:`n \\chi \\sigma_{ab}^{d-1}` (hard spheres).

        A pair (i, j) of species (a, b) in a system of N collides with direction
        in :math:`d\\Omega` at rate ``pair_rate_constant[a][b] / N`` times
        :math:`(\\mathbf g\\cdot\\hat s)\\Theta(\\mathbf g\\cdot\\hat s)\\, d\\Omega`
        (units 1 / length: multiplied by a speed it is a rate).
        """
        c = self.collisions
        d = self.dimension
        return tuple(tuple(c.density * c.contact_value * s ** (d - 1) for s in row)
                     for row in self.pair_diameters)

    def require_maxwell(self, what: str) -> None:
        """Raise :class:`ParameterError` naming ``what`` unless the kernel is Maxwell's."""
        if self.is_hard_spheres:
            raise ParameterError(
                f"{what} is exact for the Maxwell kernel only; this model's kernel is "
                f"{self.kernel!r} (see granmix.theory.hard_spheres for its approximations)")

    def _require_hard_spheres(self, what: str) -> None:
        if not self.is_hard_spheres:
            raise ParameterError(
                f"{what} is defined for the hard-sphere kernel; this model's kernel is "
                f"{self.kernel!r}")

    def require_binary(self, what: str) -> None:
        """Raise :class:`ParameterError` naming ``what`` unless the model has two species."""
        if self.n_species != 2:
            raise ParameterError(
                f"{what} is defined for binary mixtures; this model has "
                f"{self.n_species} species"
            )

    def require_scalar_driven(self, what: str) -> None:
        """Raise :class:`ParameterError` naming ``what`` unless the model is the paper's kind:
        ``d = 1`` and driven by a bath (theory that has not been carried to ``d > 1`` or to
        free cooling refuses such models rather than answer for another one)."""
        if self.dimension != 1:
            raise ParameterError(
                f"{what}: defined in d = 1 only (the paper's scalar model); this model has "
                f"dimension = {self.dimension} (its moments: stationary_moments)"
            )
        if self.is_cooling:
            raise ParameterError(
                f"{what}: needs a bath; this model cools freely (friction = 0, noise = 0): "
                "its scaled state is cooling_moments (in d = 1 also cooling_distribution)"
            )

    def describe(self) -> dict[str, Any]:
        """The parameters as plain JSON-ready values (floats; exact ones as strings).

        ``"dimension"`` appears only when it is not 1, so that the description of
        a model of the paper (and every key, seed and file made from it) is what
        it was before models had a dimension; a reader takes a missing
        ``"dimension"`` as 1. Likewise ``"collisions"`` (kernel, diameters,
        density, contact value) appears only for a kernel other than Maxwell's,
        and then replaces ``"tau_c"``.
        """
        show = _show
        description = {
            "masses": [show(m) for m in self.masses],
            "fractions": [show(x) for x in self.fractions],
            "restitution": [[show(r) for r in row] for row in self.restitution],
            "friction": show(self.bath.friction),
            "noise": show(self.bath.noise),
            "tau_c": show(self.tau_c),
        }
        if self.dimension != 1:
            description["dimension"] = self.dimension
        if self.is_hard_spheres:
            del description["tau_c"]
            c = self.collisions
            description["collisions"] = {
                "kernel": c.kernel,
                "diameters": [show(x) for x in c.diameters],
                "density": show(c.density),
                "contact_value": show(c.contact_value),
            }
        return description


def _all_exact(numbers) -> bool:
    return all(isinstance(x, Fraction) for x in numbers)


def _floats(numbers) -> tuple[float, ...]:
    return tuple(float(x) for x in numbers)


def _bath(friction, noise, bath_temperature) -> Bath:
    if (noise is None) == (bath_temperature is None):
        raise ParameterError(
            "give exactly one of noise (D) and bath_temperature (T_b = D / friction)"
        )
    if noise is not None:
        return Bath(friction=friction, noise=noise)
    return Bath.from_temperature(friction, bath_temperature)


def _show(x: Number):
    """A float for floats, a string such as '9/10' for Fractions."""
    if isinstance(x, Fraction):
        return str(x)
    return x


# --------------------------------------------------------------------------
# conventions used by both the theory and the simulation
# --------------------------------------------------------------------------
def temperature_from_second_moment(mass: Number, second_moment: Number, dimension: int = 1) -> Number:
    """The granular temperature :math:`T_a = m_a \\langle |\\mathbf v_a|^2 \\rangle / d` (energy)."""
    if dimension == 1:
        return mass * second_moment
    return mass * second_moment / dimension


def collide(v_a, v_b, m_a, m_b, r_ab):
    """Post-collision velocities of one pair (paper Eq. ``collision``).

    Parameters
    ----------
    v_a, v_b : float or ndarray
        Pre-collision velocities.
    m_a, m_b : float
        Masses.
    r_ab : float
        Restitution coefficient in [0, 1].

    Returns
    -------
    (v_a', v_b') : tuple
        Momentum :math:`m_a v_a + m_b v_b` is conserved and the kinetic energy
        drops by :math:`(1 - r^2) \\mu g^2 / 2`, with :math:`\\mu` the reduced
        mass and :math:`g = v_a - v_b`.
    """
    g = v_a - v_b
    total = m_a + m_b
    return v_a - (1 + r_ab) * m_b / total * g, v_b + (1 + r_ab) * m_a / total * g


def collide_vectors(v_a, v_b, m_a, m_b, r_ab, direction):
    """Post-collision velocities of one pair in ``d`` dimensions.

    .. math:: \\mathbf v_a' = \\mathbf v_a - (1 + r_{ab}) \\frac{m_b}{m_a + m_b}
       (\\mathbf g\\cdot\\hat s)\\,\\hat s, \\qquad
       \\mathbf v_b' = \\mathbf v_b + (1 + r_{ab}) \\frac{m_a}{m_a + m_b}
       (\\mathbf g\\cdot\\hat s)\\,\\hat s, \\qquad \\mathbf g = \\mathbf v_a - \\mathbf v_b.

    Parameters
    ----------
    v_a, v_b : array_like, shape (..., d)
        Pre-collision velocities (floats, or Fractions in object arrays).
    m_a, m_b : float
        Masses.
    r_ab : float
        Restitution coefficient in [0, 1].
    direction : array_like, shape (..., d)
        The unit vector :math:`\\hat s` (drawn uniformly on the sphere by the
        model); in ``d = 1``, :math:`\\pm 1` gives :func:`collide`.

    Returns
    -------
    (v_a', v_b') : tuple of ndarray
        Momentum is conserved and the kinetic energy drops by
        :math:`(1 - r^2) \\mu (\\mathbf g\\cdot\\hat s)^2 / 2`, :math:`\\mu` the reduced mass.
    """
    v_a, v_b, direction = np.asarray(v_a), np.asarray(v_b), np.asarray(direction)
    normal = np.sum((v_a - v_b) * direction, axis=-1, keepdims=True) * direction
    total = m_a + m_b
    return v_a - (1 + r_ab) * m_b / total * normal, v_b + (1 + r_ab) * m_a / total * normal


def model_from_description(description: dict[str, Any]) -> Model:
    """The model that :meth:`granmix.Model.describe` described (its inverse).

    Strings such as ``'1/2'`` become :class:`~fractions.Fraction`, numbers stay
    as they are, so ``model_from_description(m.describe()).describe() ==
    m.describe()``. Used to read the model back from a saved run or checkpoint.
    """

    def number(x):
        return Fraction(x) if isinstance(x, str) else x

    collisions = MAXWELL
    if "collisions" in description:
        c = description["collisions"]
        collisions = Collisions(kernel=c["kernel"],
                                diameters=[number(x) for x in c["diameters"]],
                                density=number(c["density"]),
                                contact_value=number(c["contact_value"]))
    return Model(
        mixture=Mixture(
            masses=[number(x) for x in description["masses"]],
            fractions=[number(x) for x in description["fractions"]],
            restitution=[[number(x) for x in row] for row in description["restitution"]],
            dimension=description.get("dimension", 1),
        ),
        bath=Bath(friction=number(description["friction"]), noise=number(description["noise"])),
        tau_c=number(description.get("tau_c", 1.0)),
        collisions=collisions,
    )


def species_counts(fractions: Sequence, n_particles: int):
    """Particles per species of a system of N: :math:`N_a = \\mathrm{round}(x_a N)`, sum N.

    Rule (largest remainder): every species gets ``floor(x_a N)``; the
    particles left over go one each to the species with the largest
    fractional parts ``x_a N - floor(x_a N)`` (ties: the lower index).

    Parameters
    ----------
    fractions : sequence of float or Fraction
        Number fractions :math:`x_a` (``Model.fractions``), summing to 1.
    n_particles : int
        N.

    Returns
    -------
    ndarray of int64, shape (S,)
        :math:`N_a`, one per species, summing to exactly N.

    Raises
    ------
    ParameterError
        When a species with a positive fraction would get no particle.

    Examples
    --------
    >>> species_counts([1 / 3, 1 / 3, 1 / 3], 10).tolist()
    [4, 3, 3]
    """
    import numpy as np

    fractions = [float(x) for x in fractions]
    exact = [x * n_particles for x in fractions]
    counts = [int(math.floor(e)) for e in exact]
    left = n_particles - sum(counts)
    order = sorted(range(len(fractions)), key=lambda a: (-(exact[a] - counts[a]), a))
    for a in order[:max(left, 0)]:
        counts[a] += 1
    for a, (x, n) in enumerate(zip(fractions, counts)):
        if x > 0 and n == 0:
            present = sum(1 for x in fractions if x > 0)
            raise ParameterError(
                f"n_particles = {n_particles}: species {a + 1} (fraction {x:g}) gets no "
                f"particle; need at least one per species with a positive fraction "
                f"({present} species), i.e. n_particles >= {math.ceil(1 / x)}"
            )
    return np.array(counts, dtype=np.int64)
