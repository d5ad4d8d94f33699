"""The rotor mixer, eqs. (39)-(45): allocation matrix, exact inverse, linearisation, units.

Nothing here types the answer: the allocation matrix is the Jacobian of the
rotor wrench (39)-(40) with respect to the squared rotor speeds, its inverse
comes from an LU solve, the torque of a linear mixer from the Jacobian of the
wrench at hover, and the units of (44) from :mod:`sympy.physics.units`. The
tests compare the results with :mod:`quadsym.laws.rotors` and :mod:`quadsym.laws.mixer`.
"""

from functools import lru_cache

import sympy as sp

from quadsym.laws import mixer as mixers
from quadsym.laws import rotors
from quadsym.laws.backend import sympy_ops

__all__ = [
    "mixer_symbols",
    "linear_mixer_printed",
    "allocation_matrix",
    "exact_mixer_check",
    "linearised_wrench",
    "printed_mixer_torque",
    "corrected_mixer_torque",
    "hover_speed_units",
]


def mixer_symbols():
    """The symbols every function here uses.

    ``l`` arm (m), ``t`` thrust factor (N s^2), ``d`` drag factor (N m s^2),
    ``m`` mass (kg), ``g`` gravity (m/s^2), ``omega_h`` hover speed (rad/s),
    ``squares`` the four Omega_i^2 ((rad/s)^2), ``mu`` thrust (N), ``tau`` the
    three torques (N m), ``increments`` (dO_net, dO_phi, dO_theta, dO_psi) (rad/s).

    Returns
    -------
    dict
        Positive symbols ``l``, ``t``, ``d``, ``m``, ``g``, ``omega_h``; the
        4-vector ``squares``; real ``mu``; the 3-vector ``tau``; the 4-vector
        ``increments``.
    """
    return {
        "l": sp.Symbol("l", positive=True),
        "t": sp.Symbol("t", positive=True),
        "d": sp.Symbol("d", positive=True),
        "m": sp.Symbol("m", positive=True),
        "g": sp.Symbol("g", positive=True),
        "omega_h": sp.Symbol("Omega_h", positive=True),
        "squares": sp.Matrix(sp.symbols("S_1:5", positive=True)),
        "mu": sp.Symbol("mu", real=True),
        "tau": sp.Matrix(sp.symbols("tau_phi tau_theta tau_psi", real=True)),
        "increments": sp.Matrix(sp.symbols("DeltaOmega_net DeltaOmega_phi DeltaOmega_theta DeltaOmega_psi", real=True)),
    }


def linear_mixer_printed(ops, omega_h, d_net, d_phi, d_theta, d_psi):
    """Eq. (43) as printed: rotor speeds from the hover speed and the increments (rad/s).

    Omega_1 = Oh + dnet - dtheta + dpsi, Omega_2 = Oh + dnet + dphi - dpsi,
    Omega_3 = Oh + dnet + dtheta + dpsi, Omega_4 = Oh + dnet - dphi - dpsi.
    The roll column (0, +1, 0, -1) has the wrong sign for the torques (39):
    see :func:`printed_mixer_torque`. Kept here (not in ``paper.py``) with the
    other mixer derivations; nothing in quadsym uses it.

    Parameters
    ----------
    ops : SimpleNamespace
        Backend operations (:func:`quadsym.laws.backend.sympy_ops` here).
    omega_h : scalar
        Hover rotor speed Omega_h (rad/s).
    d_net, d_phi, d_theta, d_psi : scalar
        Collective, roll, pitch and yaw increments (rad/s).

    Returns
    -------
    column of 4 scalars
        Rotor speeds Omega_1..Omega_4 (rad/s).
    """
    base = omega_h + d_net
    return ops.column([base - d_theta + d_psi, base + d_phi - d_psi, base + d_theta + d_psi, base - d_phi - d_psi])


def _wrench(omega, s):
    mu, tau = rotors.rotor_wrench(sympy_ops(), omega, s["l"], s["t"], s["d"])
    return sp.Matrix([mu, *tau])


@lru_cache(maxsize=None)
def allocation_matrix():
    """The 4x4 matrix A of [mu, tau_phi, tau_theta, tau_psi]^T = A [Omega_1^2 .. Omega_4^2]^T.

    The Jacobian of :func:`quadsym.laws.rotors.rotor_wrench` (39)-(40)
    with respect to the squared speeds S_i, with Omega_i = sqrt(S_i).

    Returns
    -------
    sympy.Matrix
        A (4x4), in the symbols ``l``, ``t``, ``d`` of :func:`mixer_symbols`
        (cached).

    Raises
    ------
    ArithmeticError
        If the wrench is not linear in the S_i (it would not be a matrix).
    """
    s = mixer_symbols()
    squares = s["squares"]
    wrench = _wrench([sp.sqrt(q) for q in squares], s)
    matrix = wrench.jacobian(squares)
    if sp.simplify(wrench - matrix * squares) != sp.zeros(4, 1) or any(e.has(*squares) for e in matrix):
        raise ArithmeticError("the rotor wrench is not linear in the squared rotor speeds")
    return matrix


@lru_cache(maxsize=None)
def exact_mixer_check():
    """Invert the allocation matrix symbolically and compare with ``exact_mixer``.

    Returns
    -------
    dict
        ``matrix`` A; ``inverse`` A^-1 [mu, tau]^T, the squared speeds that give
        the thrust mu and torques tau exactly (by LU solve); ``mixer`` what
        :func:`quadsym.laws.mixer.exact_mixer` returns for the same
        symbols; ``difference`` their simplified difference (zero if the
        code is right); ``symbols``.
    """
    s = mixer_symbols()
    matrix = allocation_matrix()
    demand = sp.Matrix([s["mu"], *s["tau"]])
    inverse = matrix.LUsolve(demand).applyfunc(sp.simplify)
    mixer = mixers.exact_mixer(sympy_ops(), s["mu"], s["tau"], s["l"], s["t"], s["d"])
    return {
        "matrix": matrix,
        "inverse": inverse,
        "mixer": mixer,
        "difference": (inverse - mixer).applyfunc(sp.simplify),
        "symbols": s,
    }


def linearised_wrench(printed=False):
    """First-order wrench of a linear mixer (43) about hover.

    Parameters
    ----------
    printed : bool
        Use (43) as printed (:func:`linear_mixer_printed`) instead of the
        corrected :func:`quadsym.laws.mixer.linear_mixer`.

    Returns
    -------
    dict
        ``hover`` the wrench [mu, tau] at zero increments; ``jacobian`` the
        4x4 d[mu, tau]/d[dO_net, dO_phi, dO_theta, dO_psi] at zero increments;
        ``symbols``.
    """
    s = mixer_symbols()
    mixer = linear_mixer_printed if printed else mixers.linear_mixer
    inc = s["increments"]
    wrench = _wrench(mixer(sympy_ops(), s["omega_h"], *inc), s)
    at_hover = {v: 0 for v in inc}
    return {
        "hover": wrench.subs(at_hover).applyfunc(sp.expand),
        "jacobian": wrench.jacobian(inc).subs(at_hover).applyfunc(sp.expand),
        "symbols": s,
    }


def printed_mixer_torque():
    """d tau_phi / d dO_phi at hover for (43) as printed: -4 l t Omega_h (a negative roll gain).

    Returns
    -------
    sympy.Expr
        The roll torque per roll increment (N m s/rad), in the symbols of
        :func:`mixer_symbols`.
    """
    return linearised_wrench(printed=True)["jacobian"][1, 1]


def corrected_mixer_torque():
    """d tau_phi / d dO_phi at hover for the corrected (43): +4 l t Omega_h.

    Returns
    -------
    sympy.Expr
        The roll torque per roll increment (N m s/rad), in the symbols of
        :func:`mixer_symbols`.
    """
    return linearised_wrench(printed=False)["jacobian"][1, 1]


def _dimension(expr):
    """The SI dimension of a quantity expression, reduced to base dimensions."""
    from sympy.physics.units import Dimension
    from sympy.physics.units.systems.si import SI, dimsys_SI

    dependencies = dimsys_SI.get_dimensional_dependencies(SI.get_dimensional_expr(expr))
    return Dimension(sp.Mul(*[base.name**power for base, power in dependencies.items()]))


def hover_speed_units():
    """Dimensions of the printed (44) m g / (4 t) and of the corrected sqrt(m g / (4 t)).

    With m in kg, g in m/s^2 and t in N s^2 (thrust t Omega^2 in N with Omega
    in rad/s, the radian being dimensionless), the printed hover "speed" has
    dimension 1/time^2, a squared speed; its square root has 1/time.

    Returns
    -------
    dict
        ``printed``, ``corrected``: :class:`sympy.physics.units.Dimension` in SI
        base dimensions; ``printed_expr``, ``corrected_expr``: the quantity
        expressions they come from.
    """
    from sympy.physics import units as u

    mass, gravity = u.kilogram, u.meter / u.second**2
    thrust_factor = u.newton * u.second**2
    printed = mass * gravity / (4 * thrust_factor)
    corrected = sp.sqrt(printed)
    return {
        "printed": _dimension(printed),
        "corrected": _dimension(corrected),
        "printed_expr": printed,
        "corrected_expr": corrected,
    }
