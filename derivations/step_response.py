"""The way-point step of Sec. 8.2 (Fig. 12) as a transfer function, derived in the Laplace domain.

Between goal points the reference is piecewise constant: xi_d jumps and
xi_dot_d = xi_ddot_d = 0, so the PID's derivative term D (xi_dot_d - xi_dot)
acts on the measured velocity alone. Per horizontal axis, with the attitude
realised as commanded (the vehicle linearised about hover: x_ddot = g theta,
theta = theta_d) the loop is the double integrator m s^2 X = u with
u = m a, a = g (P E - D s X + I Sigma), E = X_d - X.

The integrator meets the jump in one of two ways (``quadsym.sim.closed_loop``):

- as printed (29)-(30), sigma = int e dt and nothing else: Sigma = E / s;
- as derived, re-initialised by -jump/lambda at the jump, the start-up rule
  that makes the PID equal the backstepping law: Sigma = E / s - X_d / lambda
  (a step of -J/lambda in sigma for a jump J, X_d = J / s).

Solving for X / X_d gives the two closed loops; :func:`waypoint_loops` also
gives the loop with the derivative on the error, D s E (what an impulse of
xi_dot_d at the jump would give), which is *not* how the PID is flown. The
designed forms follow by substituting the gains of (29) with (15):
g P = wn^2 + 2 zeta wn lam, g I = wn^2 lam, g D = lam + 2 zeta wn.

:func:`attitude_loop` gives the inner attitude PID (41) closed on its double
integrator angle_ddot = b Delta_Omega the same way (the commands are held
between outer updates, so (42) gives w_d = 0 and the derivative acts on the
measured rate; the attitude integrator is not re-initialised).
"""

from functools import lru_cache

import sympy as sp

__all__ = ["loop_symbols", "waypoint_loops", "designed_loops", "attitude_loop", "loop_with_attitude",
           "coefficients"]


def loop_symbols():
    """The symbols of the loops: Laplace ``s``, positive ``g``, ``P``, ``I``, ``D``, ``lam``, ``wn``, ``zeta``.

    Returns
    -------
    dict
        Name -> sympy.Symbol.
    """
    pos = {"positive": True}
    return {"s": sp.Symbol("s"), "g": sp.Symbol("g", **pos), "m": sp.Symbol("m", **pos),
            "P": sp.Symbol("P", **pos), "I": sp.Symbol("I", **pos), "D": sp.Symbol("D", **pos),
            "lam": sp.Symbol("lambda", **pos), "wn": sp.Symbol("omega_n", **pos),
            "zeta": sp.Symbol("zeta", **pos)}


def _closed_loop(derivative_on, jump_reset, sym, plant_gain, inner=1):
    """Solve s^2 X = plant_gain * inner * (P E + D-term + I Sigma) for X / X_d."""
    s, P, I, D, lam = sym["s"], sym["P"], sym["I"], sym["D"], sym["lam"]
    x, xd = sp.symbols("X X_d")
    e = xd - x
    d_term = D * s * e if derivative_on == "error" else -D * s * x
    sigma = e / s - (xd / lam if jump_reset else 0)
    command = P * e + d_term + I * sigma  # a / g (outer) or Delta_Omega (inner)
    (solution,) = sp.solve(sp.Eq(s**2 * x, plant_gain * inner * command), x)
    return sp.factor(sp.cancel(solution / xd), s)


@lru_cache(maxsize=None)
def waypoint_loops():
    """X / X_d for a goal-point step, in the PID gains P, I, D (perfect attitude loop).

    Returns
    -------
    dict
        ``printed`` (sigma = int e, D on the measured velocity: as flown with
        reference_jumps="ignore"), ``derived`` (sigma re-initialised by
        -jump/lambda, D on the measured velocity: as flown by default),
        ``derivative_on_error`` (sigma = int e, D on e: not flown), each a
        rational function of ``s``; ``symbols``.
    """
    sym = loop_symbols()
    g = sym["g"]
    # m s^2 X = u with u = m a = m g (a/g): the mass cancels
    loops = {
        "printed": _closed_loop("measurement", False, sym, g),
        "derived": _closed_loop("measurement", True, sym, g),
        "derivative_on_error": _closed_loop("error", False, sym, g),
    }
    return {**loops, "symbols": sym}


def _design_substitution(sym):
    """P, I, D of (29) with K_r, K_i of (15), as functions of wn, zeta, lam (and g)."""
    m, g, lam, wn, zeta = sym["m"], sym["g"], sym["lam"], sym["wn"], sym["zeta"]
    kr, ki = 2 * m * zeta * wn, m * wn**2  # (15)
    return {sym["P"]: (kr * lam + ki) / (m * g), sym["I"]: ki * lam / (m * g), sym["D"]: (m * lam + kr) / (m * g)}


@lru_cache(maxsize=None)
def designed_loops():
    """The loops of :func:`waypoint_loops` with the designed gains (15), (29) substituted.

    Returns
    -------
    dict
        ``printed``, ``derived``, ``derivative_on_error``: X / X_d in ``s``,
        ``wn``, ``zeta``, ``lam`` (factored); ``symbols``.
    """
    loops = waypoint_loops()
    sym = loops["symbols"]
    sub = _design_substitution(sym)
    out = {k: sp.factor(sp.cancel(loops[k].subs(sub)), sym["s"]) for k in ("printed", "derived", "derivative_on_error")}
    return {**out, "symbols": sym}


def attitude_loop(natural_frequency, damping_ratio, lam=None):
    """Theta / Theta_d of the inner PID (41) with gains placed like (29) (b in place of g, m = 1).

    The input gain b cancels: the loop is
    ((wa^2 + 2 zeta_a wa lam_a) s + wa^2 lam_a) / ((s + lam_a)(s^2 + 2 zeta_a wa s + wa^2)).

    Parameters
    ----------
    natural_frequency, damping_ratio : float or sympy.Expr
        The attitude axis design wa (rad/s), zeta_a.
    lam : float or sympy.Expr, optional
        lambda_a (1/s); default zeta_a wa (as ``quadsym.design.params.default_lam``).

    Returns
    -------
    sympy.Expr
        Rational function of ``loop_symbols()["s"]``.
    """
    sym = loop_symbols()
    b = sp.Symbol("b", positive=True)
    loop = _closed_loop("measurement", False, sym, b)
    lam_a = damping_ratio * natural_frequency if lam is None else lam
    design = {sym["lam"]: lam_a, sym["wn"]: natural_frequency, sym["zeta"]: damping_ratio}
    # the same placement as (29) with g -> b and m = 1
    sub = {k: v.subs({sym["g"]: b, sym["m"]: 1}) for k, v in _design_substitution(sym).items()}
    return sp.factor(sp.cancel(loop.subs(sub).subs(design)), sym["s"])


def loop_with_attitude(kind, natural_frequency, damping_ratio, lam, attitude):
    """X / X_d of a goal-point step with the attitude realised through ``attitude`` (Theta / Theta_d).

    Parameters
    ----------
    kind : {"printed", "derived"}
        The integrator as printed (sigma = int e) or re-initialised at the jump.
    natural_frequency, damping_ratio, lam : float
        The outer axis design wn (rad/s), zeta, lambda (1/s).
    attitude : sympy.Expr
        The inner loop, e.g. :func:`attitude_loop`, in ``loop_symbols()["s"]``.

    Returns
    -------
    sympy.Expr
        Rational function of ``s`` with numeric coefficients.
    """
    if kind not in ("printed", "derived"):
        raise ValueError(f"kind must be 'printed' or 'derived', got {kind!r}")
    sym = loop_symbols()
    design = {sym["wn"]: natural_frequency, sym["zeta"]: damping_ratio, sym["lam"]: lam}
    gains = {k: v.subs(design) for k, v in _design_substitution(sym).items()}
    g = sym["g"]
    x, xd = sp.symbols("X X_d")
    s = sym["s"]
    e = xd - x
    sigma = e / s - (xd / lam if kind == "derived" else 0)
    command = gains[sym["P"]] * e - gains[sym["D"]] * s * x + gains[sym["I"]] * sigma
    (solution,) = sp.solve(sp.Eq(s**2 * x, g * attitude * command), x)
    return sp.cancel(solution / xd)


def coefficients(expr, s=None):
    """Numerator and denominator coefficients (highest power first, floats) of a rational function of s.

    Parameters
    ----------
    expr : sympy.Expr
        Rational in ``s`` with numeric coefficients.
    s : sympy.Symbol, optional
        Default ``loop_symbols()["s"]``.

    Returns
    -------
    (list of float, list of float)
        For ``control.tf(num, den)``.
    """
    s = s or loop_symbols()["s"]
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    num, den = sp.Poly(num, s).all_coeffs(), sp.Poly(den, s).all_coeffs()
    lead = den[0]
    return [float(c / lead) for c in num], [float(c / lead) for c in den]
