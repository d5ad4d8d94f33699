"""The altitude loop of the PID: what (26)-(28) drop and what quadsym's (24) keeps.

Reconstructed from Sec. 4: (26) theta_d = f_x,d / (m g), (27) phi_d = -f_y,d / (m g), (28) mu_d = m g,
"by equating f_z,d to m g" so that, by (25), w_d_dot "becomes zero"; Sec. 7.3 repeats that the "time
rate of vertical speed command is set to zero". The z row of the force (11), the altitude PID with
the gains of (29), is thrown away: nothing in (26)-(28) depends on the altitude error. The paper's
flights closed z with the AR.Drone's own altitude hold (Sec. 7.1); the printed law alone does not.

Both thrust laws are taken from the code, :func:`quadsym.laws.equations.pid_attitude` with
``altitude="paper"`` ((28)) and ``"pid"`` ((24) with f_z,d of (11)), of the acceleration
:func:`quadsym.laws.equations.pid_acceleration`, and closed on the vertical dynamics at hover,
m z_ddot = mu - m g + F (F a constant force: a mass error, a gust), for a constant altitude
set-point: the state (int e_z, e_z, e_z_dot) obeys x_dot = A x + b F.
"""

from functools import lru_cache

import sympy as sp

from quadsym.laws.backend import sympy_ops
from quadsym.laws.equations import pid_acceleration, pid_attitude

__all__ = ["altitude_symbols", "altitude_thrust", "altitude_loop"]


def altitude_symbols():
    """The symbols: positive ``m``, ``g``, ``P``, ``I``, ``D`` (the z gains), real ``e``, ``e_dot``,
    ``sigma`` (z error, its rate, its integral), ``F`` (disturbance force), ``s`` and ``t`` (time).

    Returns
    -------
    dict
        Name -> sympy.Symbol.
    """
    pos = {"positive": True}
    out = {k: sp.Symbol(k, **pos) for k in ("m", "g", "P", "I", "D")}
    out.update({k: sp.Symbol(name, real=True) for k, name in
                (("e", "e_z"), ("e_dot", "edot_z"), ("sigma", "sigma_z"), ("F", "F"))})
    out.update(s=sp.Symbol("s"), t=sp.Symbol("t", nonnegative=True))
    return out


def altitude_thrust(altitude):
    """mu_d of the PID law for a hover set-point (xi_dd = 0, psi = 0, no horizontal error).

    Parameters
    ----------
    altitude : {"paper", "pid"}
        (28) as printed, or quadsym's (24) with f_z,d of (11).

    Returns
    -------
    sympy.Expr
        mu_d (N) in the symbols of :func:`altitude_symbols`.
    """
    s = altitude_symbols()
    ops = sympy_ops()
    zero = [0, 0]
    acc = pid_acceleration(ops, zero + [s["e"]], zero + [s["e_dot"]], zero + [s["sigma"]], [0, 0, 0], s["g"],
                           [0, 0, s["P"]], [0, 0, s["I"]], [0, 0, s["D"]])
    _, _, mu_d, _ = pid_attitude(ops, acc, 0, s["m"], s["g"], altitude=altitude)
    return sp.expand(mu_d)


@lru_cache(maxsize=None)
def altitude_loop(altitude):
    """The closed altitude loop at hover for a thrust law, its poles and its answer to a constant force.

    Parameters
    ----------
    altitude : {"paper", "pid"}
        As in :func:`altitude_thrust`.

    Returns
    -------
    dict
        ``A``, ``b``: x_dot = A x + b F for x = (sigma_z, e_z, e_z_dot) (e_z = z_d - z, z_d constant, so
        e_z_ddot = -(mu - m g + F)/m); ``gradient``: d mu_d / d (sigma, e, e_dot); ``charpoly``: det(s I - A);
        ``error``: e_z(t) from rest under the constant force F (from exp(A t)); ``steady_state``: the
        equilibrium x under F (None when A is singular: no equilibrium, the altitude is not held); ``symbols``
        (cached per law: do not modify).
    """
    s = altitude_symbols()
    mu = altitude_thrust(altitude)
    state = [s["sigma"], s["e"], s["e_dot"]]
    gradient = sp.Matrix([[sp.diff(mu, v) for v in state]])
    e_ddot = -(gradient * sp.Matrix(state))[0] / s["m"] - s["F"] / s["m"]
    A = sp.Matrix([[0, 1, 0], [0, 0, 1], [sp.diff(e_ddot, v) for v in state]])
    b = sp.Matrix([0, 0, sp.diff(e_ddot, s["F"])])
    if sp.simplify(mu.subs({v: 0 for v in state}) - s["m"] * s["g"]) != 0:
        raise ArithmeticError("the law does not hover at zero error")
    charpoly = (s["s"] * sp.eye(3) - A).det().expand()
    tau = sp.Symbol("tau", nonnegative=True)
    error = None
    steady = None
    if A.det() == 0:
        # x(t) = int_0^t exp(A (t - tau)) b F d tau (A is nilpotent for (28): exp(A t) is a finite sum)
        phi = sp.exp(A * (s["t"] - tau))
        error = sp.simplify(sp.integrate((phi * b * s["F"])[1], (tau, 0, s["t"])))
    else:
        steady = sp.simplify(-A.inv() * b * s["F"])
    return {"A": A, "b": b, "gradient": gradient, "charpoly": charpoly, "error": error, "steady_state": steady,
            "symbols": s}
