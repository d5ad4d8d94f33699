"""Third-order trajectory segments, eqs. (52)-(53).

One segment xi(tau) = a + b tau + c tau^2 + d tau^3, 0 <= tau <= T, must meet
(52): xi(0) = xi_i, xi(T) = xi_i+1, xi_dot(0) = v_i, xi_dot(T) = v_i+1. The
linear system in (a, b, c, d) is derived here by a Jacobian of those four
constraints, not typed; :func:`printed_system` keeps the matrix printed as
(53) so the tests can show that it is a different system.
"""

from functools import lru_cache

import sympy as sp

__all__ = ["segment_symbols", "segment_system", "printed_system"]


def segment_symbols():
    """Symbols of one segment: coefficients, local time, duration and end values.

    ``coefficients`` (a, b, c, d); ``tau`` time since the segment's start (s);
    ``T`` its duration (s); ``xi_i``, ``xi_next`` end positions (m); ``v_i``,
    ``v_next`` end velocities (m/s).

    Returns
    -------
    dict
        The symbols above: ``coefficients`` (a 4-vector ``sympy.Matrix``),
        ``tau``, ``T``, ``xi_i``, ``xi_next``, ``v_i``, ``v_next``.
    """
    return {
        "coefficients": sp.Matrix(sp.symbols("a b c d", real=True)),
        "tau": sp.Symbol("tau", real=True),
        "T": sp.Symbol("T", positive=True),
        "xi_i": sp.Symbol("xi_i", real=True),
        "xi_next": sp.Symbol("xi_i+1", real=True),
        "v_i": sp.Symbol("v_i", real=True),
        "v_next": sp.Symbol("v_i+1", real=True),
    }


@lru_cache(maxsize=None)
def segment_system():
    """The linear system M [a, b, c, d]^T = rhs that the constraints (52) define, and its solution.

    The constraints are written as residuals, in the order xi(0) - xi_i,
    xi(T) - xi_i+1, xi_dot(0) - v_i, xi_dot(T) - v_i+1. They are affine in
    the coefficients, so M is their Jacobian with respect to (a, b, c, d) and
    rhs is minus their value at zero coefficients.

    Returns
    -------
    dict
        ``matrix`` M (4x4, in T); ``rhs`` (4x1); ``constraints`` the residuals;
        ``solution`` dict coefficient symbol -> expression in the end values
        and T; ``polynomial`` xi(tau); ``symbols`` (see :func:`segment_symbols`).
    """
    s = segment_symbols()
    coefficients, tau, T = s["coefficients"], s["tau"], s["T"]
    a, b, c, d = coefficients
    xi = a + b * tau + c * tau**2 + d * tau**3  # (52)
    xi_dot = sp.diff(xi, tau)
    constraints = sp.Matrix([
        xi.subs(tau, 0) - s["xi_i"],
        xi.subs(tau, T) - s["xi_next"],
        xi_dot.subs(tau, 0) - s["v_i"],
        xi_dot.subs(tau, T) - s["v_next"],
    ])
    matrix = constraints.jacobian(coefficients)
    rhs = -constraints.subs({k: 0 for k in coefficients})
    if (constraints - (matrix * coefficients - rhs)).applyfunc(sp.expand) != sp.zeros(4, 1):
        raise ArithmeticError("the constraints (52) are not affine in the coefficients")
    values = matrix.LUsolve(rhs).applyfunc(sp.simplify)
    return {
        "matrix": matrix,
        "rhs": rhs,
        "constraints": constraints,
        "solution": dict(zip(coefficients, values)),
        "polynomial": xi,
        "symbols": s,
    }


def printed_system(t=None):
    """The matrix printed as (53), at time ``t`` (a SymPy symbol or number; default the symbol t).

    Rows [1, t, t^2, t^3], [0, 1, 2t, 3t^2], [0, 0, 2, 6t], [0, 0, 0, 6]. (The
    PDF extraction shows the second row as "1 2t 3t^2": the derivative row
    with its leading 0 dropped.)

    These are the position, velocity, acceleration and jerk of the cubic at
    ONE time t: the Taylor data of xi at t. That is not the system (52)
    defines, which fixes position and velocity at TWO instants, tau = 0 and
    tau = T (:func:`segment_system`): its rows at t = T share only the
    position and velocity rows [1, T, T^2, T^3] and [0, 1, 2T, 3T^2], it has
    no row for tau = 0, and a right-hand side of (xi_i, xi_i+1, ...) would
    equate an acceleration and a jerk with positions and velocities. The
    matrix is kept for the tests; quadsym solves the derived system
    (:func:`quadsym.sim.trajectories.hermite_coefficients`).

    Parameters
    ----------
    t : sympy.Expr or float, optional
        Time t (s) at which the rows are taken; default the real symbol ``t``.

    Returns
    -------
    sympy.Matrix
        The 4x4 printed matrix at ``t``.
    """
    t = sp.Symbol("t", real=True) if t is None else sp.sympify(t)
    return sp.Matrix([
        [1, t, t**2, t**3],
        [0, 1, 2 * t, 3 * t**2],
        [0, 0, 2, 6 * t],
        [0, 0, 0, 6],
    ])
