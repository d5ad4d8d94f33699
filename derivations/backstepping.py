"""Error dynamics of the exact backstepping tracker, eqs. (7)-(14), derived with SymPy."""

import sympy as sp

from quadsym.laws import equations as eq
from quadsym.laws.backend import sympy_ops
from quadsym.design.params import AXES

__all__ = ["tracker_symbols", "error_dynamics", "sliding_polynomial"]


def _vector(prefix):
    return sp.Matrix([sp.Symbol(f"{prefix}_{a}", real=True) for a in AXES])


def tracker_symbols():
    """Symbols of the tracker: per-axis vectors and the positive gains.

    Returns
    -------
    dict
        Real 3-vectors (``sympy.Matrix``) ``xi``, ``xi_dot``, ``xi_d``,
        ``xi_dot_d``, ``xi_ddot_d``, ``rho``, ``force_error``; lists of three
        positive symbols ``lam``, ``kr``, ``ki``; positive symbols ``m``, ``g``.
    """
    return {
        "xi": _vector("xi"),
        "xi_dot": _vector("xidot"),
        "xi_d": _vector("xi_d"),
        "xi_dot_d": _vector("xidot_d"),
        "xi_ddot_d": _vector("xiddot_d"),
        "rho": _vector("rho"),
        "force_error": _vector("Ftilde"),
        "lam": [sp.Symbol(f"lambda_{a}", positive=True) for a in AXES],
        "kr": [sp.Symbol(f"K_r{a}", positive=True) for a in AXES],
        "ki": [sp.Symbol(f"K_i{a}", positive=True) for a in AXES],
        "m": sp.Symbol("m", positive=True),
        "g": sp.Symbol("g", positive=True),
    }


def error_dynamics(s=None):
    """Derive m r_dot from (5), (7), (9), (11) with the force error F~_d = F - F_d.

    Parameters
    ----------
    s : dict, optional
        Symbols as made by :func:`tracker_symbols` (the default).

    Returns
    -------
    dict
        ``r`` (9), ``rho`` (its integral), ``force_error``, ``force`` F_d (11),
        ``m_r_dot`` the derived m dr/dt, simplified, and ``closed_form`` =
        -K_r r - K_i rho - F~_d, the corrected (12); ``symbols`` is ``s``.
    """
    s = s or tracker_symbols()
    ops = sympy_ops()
    m, g = s["m"], s["g"]
    e = s["xi_d"] - s["xi"]  # (8)
    e_dot = s["xi_dot_d"] - s["xi_dot"]
    force = eq.desired_force(ops, e, e_dot, s["rho"], s["xi_ddot_d"], m, g, s["lam"], s["kr"], s["ki"])
    xi_ddot = (force + s["force_error"] - sp.Matrix([0, 0, m * g])) / m  # (7)
    e_ddot = s["xi_ddot_d"] - xi_ddot
    r = eq.sliding_variable(ops, e, e_dot, s["lam"])
    m_r_dot = sp.Matrix([sp.expand(m * (e_ddot[k] + s["lam"][k] * e_dot[k])) for k in range(3)])
    closed_form = sp.Matrix(
        [sp.expand(-s["kr"][k] * r[k] - s["ki"][k] * s["rho"][k] - s["force_error"][k]) for k in range(3)]
    )
    return {"r": r, "rho": s["rho"], "force_error": s["force_error"], "force": force,
            "m_r_dot": m_r_dot, "closed_form": closed_form, "symbols": s}


def sliding_polynomial(mass, kr, ki, s_var=None):
    """Characteristic polynomial of (14), m r_ddot + K_r r_dot + K_i r = 0, normalised.

    Obtained by differentiating the corrected (12) with F~_d = 0 and
    rho_dot = r: s^2 + (K_r/m) s + K_i/m.

    Parameters
    ----------
    mass : sympy.Expr or float
        Mass m (kg).
    kr : sympy.Expr or float
        K_r of one axis (kg/s).
    ki : sympy.Expr or float
        K_i of one axis (kg/s^2).
    s_var : sympy.Symbol, optional
        The Laplace variable; default ``Symbol("s")``.

    Returns
    -------
    sympy.Poly
        Monic polynomial in ``s_var``.
    """
    s_var = s_var or sp.Symbol("s")
    r_hat = sp.Symbol("R")  # Laplace transform of r, zero initial conditions
    rho_hat = r_hat / s_var
    m_r_dot = -kr * r_hat - ki * rho_hat  # (12) in the Laplace domain
    # s (m s R - m_r_dot) = 0  ->  m s^2 + K_r s + K_i
    poly = sp.expand(s_var * (mass * s_var * r_hat - m_r_dot) / (mass * r_hat))
    return sp.Poly(poly, s_var)
