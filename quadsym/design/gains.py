"""Gains from the design: eq. (15) and the PID gains of (29)-(30), (34)-(38).

The closed forms are written as plain arithmetic so that they accept floats
and SymPy symbols alike: ``derivations.pid`` derives the PID by coefficient
extraction and the tests compare the two symbolically.

Units, for the x and y axes (angle per metre of error):
P in rad/m, I in rad/(m s), D in rad s/m. For the z axis the same formulas
give the thrust command normalised by m g, per metre: mu_d = m g (1 + z_dd/g
+ P e_z + D de_z + I int e_z).
"""

import math
from dataclasses import dataclass

from quadsym.common.errors import ParameterError
from quadsym.design.params import AXES, Design
from quadsym.common.checks import positive as _positive
from quadsym.common.docs import shared_doc

__all__ = [
    "sliding_gain",
    "integral_gain",
    "proportional_gain",
    "integral_pid_gain",
    "derivative_gain",
    "error_polynomial",
    "designed_pair",
    "designed_roots",
    "AxisGains",
    "DesignGains",
    "design_gains",
]

#: Parameters of the gain closed forms, documented alike (``quadsym.common.docs``).
GAIN_DOCS = {
    "mass": """mass : float or sympy.Expr
    Mass m (kg).""",
    "gravity": """gravity : float or sympy.Expr
    Gravitational acceleration g (m/s^2).""",
    "ki": """ki : float or sympy.Expr
    K_i (kg/s^2).""",
    "kr": """kr : float or sympy.Expr
    K_r (kg/s).""",
    "lam": """lam : float or sympy.Expr
    lambda (1/s).""",
    "wn": """natural_frequency : float or sympy.Expr
    wn (rad/s).""",
    "zeta": """damping_ratio : float or sympy.Expr
    zeta (dimensionless).""",
}


@shared_doc(**GAIN_DOCS)
def sliding_gain(mass, natural_frequency, damping_ratio):
    """K_r = 2 m zeta wn, eq. (15) (kg/s).

    {{Parameters: mass, wn, zeta}}

    Returns
    -------
    float or sympy.Expr
        K_r (kg/s).
    """
    return 2 * mass * damping_ratio * natural_frequency


@shared_doc(**GAIN_DOCS)
def integral_gain(mass, natural_frequency):
    """K_i = m wn^2, eq. (15) (kg/s^2).

    {{Parameters: mass, wn}}

    Returns
    -------
    float or sympy.Expr
        K_i (kg/s^2).
    """
    return mass * natural_frequency**2


@shared_doc(**GAIN_DOCS)
def proportional_gain(mass, gravity, kr, ki, lam):
    """P = (K_r lambda + K_i) / (m g), eq. (29).

    {{Parameters: mass, gravity, kr, ki, lam}}

    Returns
    -------
    float or sympy.Expr
        P (rad/m on x and y).
    """
    return (kr * lam + ki) / (mass * gravity)


@shared_doc(**GAIN_DOCS)
def integral_pid_gain(mass, gravity, ki, lam):
    """I = K_i lambda / (m g), eq. (29).

    Named so to tell the PID's I from the backstepping K_i (:func:`integral_gain`).

    {{Parameters: mass, gravity, ki, lam}}

    Returns
    -------
    float or sympy.Expr
        I (rad/(m s) on x and y).
    """
    return ki * lam / (mass * gravity)


@shared_doc(**GAIN_DOCS)
def derivative_gain(mass, gravity, kr, lam):
    """D = (m lambda + K_r) / (m g), eq. (29).

    {{Parameters: mass, gravity, kr, lam}}

    Returns
    -------
    float or sympy.Expr
        The derivative gain D, in rad s/m on x and y.
    """
    return (mass * lam + kr) / (mass * gravity)


@shared_doc(**GAIN_DOCS)
def error_polynomial(gravity, p, i, d):
    """Coefficients of s^3 + g D s^2 + g P s + g I, highest power first.

    This is the characteristic polynomial of the outer loop's position error
    with a perfect attitude loop (``derivations.pid.outer_loop_polynomial``).

    {{Parameters: gravity}}
    p, i, d : float or sympy.Expr
        PID gains of eq. (29): P (rad/m), I (rad/(m s)), D (rad s/m).

    Returns
    -------
    list of 4
        ``[1, g D, g P, g I]`` (units 1, 1/s, 1/s^2, 1/s^3).
    """
    return [1.0, gravity * d, gravity * p, gravity * i]


@shared_doc(**GAIN_DOCS)
def designed_pair(natural_frequency, damping_ratio):
    """Return the roots of s^2 + 2 zeta wn s + wn^2, the designed sliding dynamics (14)-(15) (1/s).

    {{Parameters: wn, zeta}}

    Returns
    -------
    list of 2 complex
        The pair (1/s): complex conjugates, negative imaginary part first,
        for zeta < 1; two real roots, the faster first, for zeta >= 1.
    """
    wn, zeta = _positive("wn", natural_frequency, "rad/s"), _positive("zeta", damping_ratio, "")
    if zeta < 1.0:
        wd = wn * math.sqrt(1.0 - zeta**2)
        return [complex(-zeta * wn, -wd), complex(-zeta * wn, wd)]
    # -wn (zeta -+ sqrt(zeta^2 - 1)), the slow root as wn^2 / fast: no cancellation, no overflow of zeta^2
    fast = wn * (zeta + math.sqrt(zeta - 1.0) * math.sqrt(zeta + 1.0))
    return [complex(-fast, 0.0), complex(-wn / (fast / wn), 0.0)]


@shared_doc(**GAIN_DOCS)
def designed_roots(natural_frequency, damping_ratio, lam):
    """Where the design puts the outer loop's roots: -lambda and :func:`designed_pair`.

    {{Parameters: wn, zeta, lam}}

    Returns
    -------
    list of complex
        Three roots (1/s), sorted by real part then imaginary part.
    """
    roots = [complex(-_positive("lam", lam, "1/s"), 0.0)] + designed_pair(natural_frequency, damping_ratio)
    return sorted(roots, key=lambda z: (z.real, z.imag))


@dataclass(frozen=True)
class AxisGains:
    """Gains of one axis and the closed-loop roots they give.

    Parameters
    ----------
    axis : str
        Axis name, ``"x"``, ``"y"`` or ``"z"``.
    natural_frequency : float
        Designed wn (rad/s).
    damping_ratio : float
        Designed zeta (dimensionless).
    lam : float
        Designed lambda (1/s).
    kr, ki : float
        Backstepping gains K_r (kg/s) and K_i (kg/s^2), eq. (15).
    p, i, d : float
        PID gains, eq. (29): P (rad/m), I (rad/(m s)), D (rad s/m) on x, y.
    roots : tuple of complex
        Roots of the outer-loop error polynomial, computed from P, I, D
        (numerically, not from the design formulas) (1/s).
    """

    axis: str
    natural_frequency: float
    damping_ratio: float
    lam: float
    kr: float
    ki: float
    p: float
    i: float
    d: float
    roots: tuple

    def __repr__(self):
        roots = ", ".join(f"{z.real:.4g}{z.imag:+.4g}j" for z in self.roots)
        return (
            f"AxisGains({self.axis}: Kr={self.kr:.4g} kg/s, Ki={self.ki:.4g} kg/s^2, "
            f"P={self.p:.4g}, I={self.i:.4g}, D={self.d:.4g}, roots=[{roots}])"
        )

    def to_dict(self):
        """Plain-JSON view, with roots as ``[[re, im], ...]``.

        Returns
        -------
        dict
            Keys ``wn``, ``zeta``, ``lam``, ``Kr``, ``Ki``, ``P``, ``I``,
            ``D`` (floats, units as the attributes) and ``roots``.
        """
        return {
            "wn": self.natural_frequency,
            "zeta": self.damping_ratio,
            "lam": self.lam,
            "Kr": self.kr,
            "Ki": self.ki,
            "P": self.p,
            "I": self.i,
            "D": self.d,
            "roots": [[z.real, z.imag] for z in self.roots],
        }


@dataclass(frozen=True)
class DesignGains:
    """Gains of a whole design, per axis.

    Parameters
    ----------
    design : Design
        The design the gains were computed from.
    x, y, z : AxisGains
        Gains of each axis.
    """

    design: object
    x: AxisGains
    y: AxisGains
    z: AxisGains

    @property
    def axes(self):
        """The three :class:`AxisGains` keyed ``"x"``, ``"y"``, ``"z"``."""
        return {axis: getattr(self, axis) for axis in AXES}

    def vector(self, name):
        """One gain on all three axes, e.g. ``vector("p")`` -> ``[Px, Py, Pz]``.

        Parameters
        ----------
        name : str
            Attribute of :class:`AxisGains`: ``"kr"``, ``"ki"``, ``"p"``,
            ``"i"``, ``"d"``, ``"lam"``, ...

        Returns
        -------
        list of 3
            The attribute on x, y and z.
        """
        return [getattr(getattr(self, axis), name) for axis in AXES]

    def to_dict(self):
        """The JSON object ``quadsym gains --json`` prints.

        Returns
        -------
        dict
            ``vehicle``: :meth:`Vehicle.to_dict`; ``axes``: per axis,
            :meth:`AxisGains.to_dict`.
        """
        return {
            "vehicle": self.design.vehicle.to_dict(),
            "axes": {axis: g.to_dict() for axis, g in self.axes.items()},
        }


def _polynomial_roots(coefficients):
    import numpy as np

    roots = np.roots(coefficients)
    return tuple(sorted((complex(z) for z in roots), key=lambda z: (round(z.real, 9), z.imag)))


def design_gains(design):
    """Compute K_r, K_i, P, I, D and the closed-loop roots of every axis.

    Parameters
    ----------
    design : Design
        The vehicle and the per-axis design.

    Returns
    -------
    DesignGains
        K_r, K_i, P, I, D and the roots of each axis.

    Examples
    --------
    >>> from quadsym import preset, design_gains
    >>> round(design_gains(preset("ardrone2")).x.kr, 4)  # 2 m zeta wn
    0.635
    """
    if not isinstance(design, Design):
        raise ParameterError("design", design, "a quadsym.Design")
    m, g = design.vehicle.mass, design.vehicle.gravity
    per_axis = {}
    for axis, ax in design.axes.items():
        try:
            kr = sliding_gain(m, ax.natural_frequency, ax.damping_ratio)
            ki = integral_gain(m, ax.natural_frequency)
            p = proportional_gain(m, g, kr, ki, ax.lam)
            i = integral_pid_gain(m, g, ki, ax.lam)
            d = derivative_gain(m, g, kr, ax.lam)
            coefficients = error_polynomial(g, p, i, d)
        except (OverflowError, ZeroDivisionError):
            coefficients = [math.inf]
        if not all(math.isfinite(c) for c in coefficients):
            _extreme_design(axis, m, g, ax)
        roots = _polynomial_roots(coefficients)
        per_axis[axis] = AxisGains(axis, ax.natural_frequency, ax.damping_ratio, ax.lam, kr, ki, p, i, d, roots)
    return DesignGains(design, **per_axis)


def _extreme_design(axis, mass, gravity, ax):
    """Raise: valid numbers whose gains (or the polynomial g D, g P, g I) overflow double precision."""
    values = (f"m={mass:.4g}, g={gravity:.4g}, wn={ax.natural_frequency:.4g}, zeta={ax.damping_ratio:.4g}, "
              f"lam={ax.lam:.4g}")
    raise ParameterError(f"design ({axis} axis)", values,
                         "values whose gains Kr, Ki, P, I, D (eqs. 15, 29) are finite in double precision")
