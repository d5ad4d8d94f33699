"""The Lyapunov function (46) of the error dynamics and its derivative, (47)-(51).

Assumptions the result needs (each is checked by a test):

1. P1 is diagonal and positive (more generally: symmetric positive definite
   and commuting with K_i), so that P2 = P1 K_i / m of (49) is symmetric
   positive definite. For a general symmetric P1, P2 is not symmetric and
   the cross terms of (48) do not cancel.
2. K_r, K_i diagonal and positive; m > 0.
3. The error dynamics are the corrected (12): m r_dot = -K_r r - K_i rho - F~_d,
   with rho = int r dt.
4. F~_d = 0 (a perfect inner loop) for the negative (semi-)definite result (51).

Even then L_dot = -r^T (P1 K_r / m) r is only negative *semi*-definite in
(r, rho): it vanishes for r = 0, rho != 0. Asymptotic stability follows from
LaSalle's invariance principle (r = 0 for all t forces rho = 0), not from
(51) being "negative definite" as printed.
"""

import sympy as sp

from quadsym.design.params import AXES

from .backstepping import error_dynamics, tracker_symbols

__all__ = ["lyapunov_derivative", "lyapunov_derivative_before_49", "ASSUMPTIONS"]

ASSUMPTIONS = (
    "P1 diagonal positive definite (commutes with K_i), so P2 = P1 K_i/m (49) is symmetric positive definite",
    "K_r, K_i diagonal positive definite, m > 0",
    "error dynamics are the corrected (12): m r_dot = -K_r r - K_i int r - F~_d",
    "F~_d = 0, i.e. a perfect inner attitude loop, for (51)",
)


def lyapunov_derivative(general_p1=False):
    """Derive L (46) with P2 of (49) and its time derivative along the corrected (12).

    Parameters
    ----------
    general_p1 : bool, optional
        If True, P1 is a general symmetric matrix instead of diagonal, to show
        where assumption 1 is needed.

    Returns
    -------
    dict
        ``L``, ``L_dot`` (along the dynamics, F~_d kept), ``expected`` =
        -r^T (P1 K_r/m) r - r^T P1 F~_d / m, ``difference`` = expand(L_dot -
        expected), ``P1``, ``P2``, the state vectors ``r``, ``rho``,
        ``force_error``, and ``r_dot``: the corrected (12) in those symbols.
    """
    s = tracker_symbols()
    dyn = error_dynamics(s)
    m = s["m"]
    r = sp.Matrix([sp.Symbol(f"r_{a}", real=True) for a in AXES])
    rho, force_error = s["rho"], s["force_error"]
    kr, ki = sp.diag(*s["kr"]), sp.diag(*s["ki"])
    if general_p1:
        entries = sp.symbols("p11 p12 p13 p22 p23 p33", real=True)
        p1 = sp.Matrix([[entries[0], entries[1], entries[2]], [entries[1], entries[3], entries[4]],
                        [entries[2], entries[4], entries[5]]])
    else:
        p1 = sp.diag(*[sp.Symbol(f"p1_{a}", positive=True) for a in AXES])
    p2 = p1 * ki / m  # (49)
    lyap = (r.T * p1 * r)[0] / 2 + (rho.T * p2 * rho)[0] / 2  # (46)
    # dynamics in the state (r, rho): r_dot from the derived (12), rho_dot = r
    r_dot = sp.Matrix([(-kr[k, k] * r[k] - ki[k, k] * rho[k] - force_error[k]) / m for k in range(3)])
    derived = (dyn["m_r_dot"] - dyn["closed_form"]).applyfunc(sp.simplify)
    if derived != sp.zeros(3, 1):  # the dynamics used here must be the derived ones
        raise ArithmeticError("error dynamics (12) do not match their derivation")
    grad_r = sp.Matrix([lyap.diff(v) for v in r])
    grad_rho = sp.Matrix([lyap.diff(v) for v in rho])
    l_dot = sp.expand((grad_r.T * r_dot)[0] + (grad_rho.T * r)[0])  # (47)
    expected = sp.expand(-(r.T * p1 * kr * r)[0] / m - (r.T * p1 * force_error)[0] / m)
    return {
        "L": lyap,
        "L_dot": l_dot,
        "expected": expected,
        "difference": sp.expand(l_dot - expected),
        "P1": p1,
        "P2": p2,
        "r": r,
        "rho": rho,
        "r_dot": r_dot,
        "force_error": force_error,
    }


def lyapunov_derivative_before_49(dynamics="printed"):
    """L_dot of (46)-(47) with P2 still free (diagonal, positive), the step from (47) to (48).

    Parameters
    ----------
    dynamics : {"printed", "corrected"}
        Substitute (12) as printed (+F~_d, as the paper does on its way to
        (48)) or corrected (-F~_d). The term in P2 does not depend on it.

    Returns
    -------
    dict
        ``L_dot`` expanded; ``P1``, ``P2`` (diagonal positive symbols),
        ``Kr``, ``Ki``, ``m``, ``r``, ``rho``, ``force_error``.
    """
    if dynamics not in ("printed", "corrected"):
        raise ValueError(f"dynamics must be 'printed' or 'corrected', got {dynamics!r}")
    s = tracker_symbols()
    m = s["m"]
    r = sp.Matrix([sp.Symbol(f"r_{a}", real=True) for a in AXES])
    rho, force_error = s["rho"], s["force_error"]
    kr, ki = sp.diag(*s["kr"]), sp.diag(*s["ki"])
    p1 = sp.diag(*[sp.Symbol(f"p1_{a}", positive=True) for a in AXES])
    p2 = sp.diag(*[sp.Symbol(f"p2_{a}", positive=True) for a in AXES])
    lyap = (r.T * p1 * r)[0] / 2 + (rho.T * p2 * rho)[0] / 2  # (46)
    sign = 1 if dynamics == "printed" else -1
    r_dot = (-kr * r - ki * rho + sign * force_error) / m  # (12)
    grad_r = sp.Matrix([lyap.diff(v) for v in r])
    grad_rho = sp.Matrix([lyap.diff(v) for v in rho])
    l_dot = sp.expand((grad_r.T * r_dot)[0] + (grad_rho.T * r)[0])  # (47): rho_dot = r (Leibniz)
    return {"L_dot": l_dot, "P1": p1, "P2": p2, "Kr": kr, "Ki": ki, "m": m, "r": r, "rho": rho,
            "force_error": force_error}
