"""The bounds (13) of the position error by the sliding variable r = e_dot + lambda e (9), derived.

Per axis (lambda diagonal, entries lam > 0) e is r through the filter
1/(s + lam) and e_dot through s/(s + lam) = 1 - lam/(s + lam). Their impulse
responses are exp(-lam t) and delta(t) - lam exp(-lam t), whose L1 norms, the
gains from sup |r| to sup |e| and sup |e_dot| (zero initial error), are 1/lam
and 2. So sup |e| <= sup |r| / lam, as (13) says, but sup |e_dot| can reach
twice sup |r|, not once: :func:`switching_response` reaches 2 - exp(-lam T)
with r = +R for a time T, then -R. (And neither bound holds pointwise in t:
after r drops to 0, e decays but is not 0.)
"""

from functools import lru_cache

import sympy as sp

__all__ = ["filter_gains", "switching_response"]


@lru_cache(maxsize=None)
def filter_gains():
    """The L1 norms of the impulse responses r -> e and r -> e_dot of e_dot + lam e = r.

    The impulse response of r -> e_dot is written as its regular part plus
    the unit impulse (weight 1), whose contribution to the L1 norm is 1.

    Returns
    -------
    dict
        ``e`` (1/lam), ``e_dot`` (2), the regular parts ``h_e``, ``h_e_dot``
        (in ``t``), and the symbols ``t``, ``lam``.
    """
    t = sp.Symbol("t", nonnegative=True)
    lam = sp.Symbol("lambda", positive=True)
    e = sp.Function("e")
    # impulse response of 1/(s + lam): solve e' + lam e = 0, e(0+) = 1
    h_e = sp.dsolve(sp.Eq(e(t).diff(t) + lam * e(t), 0), e(t), ics={e(0): 1}).rhs
    # e_dot = r - lam e: impulse response delta(t) - lam h_e
    h_e_dot_regular = sp.simplify(-lam * h_e)
    gain_e = sp.integrate(sp.Abs(h_e), (t, 0, sp.oo))
    gain_e_dot = 1 + sp.integrate(sp.Abs(h_e_dot_regular), (t, 0, sp.oo))
    return {"e": sp.simplify(gain_e), "e_dot": sp.simplify(gain_e_dot), "h_e": h_e, "h_e_dot": h_e_dot_regular,
            "t": t, "lam": lam}


@lru_cache(maxsize=None)
def switching_response():
    """e and e_dot for r = R on [0, T), r = -R after, from e(0) = 0 (one axis).

    Returns
    -------
    dict
        ``e_T`` e(T); ``e_dot_after`` e_dot at T+ (just after the switch);
        ``e_dot_later`` e_dot(t) for t > T; ``e_after_zero`` e(t) for t > T
        when r drops to 0 at T instead (for the pointwise reading);
        symbols ``t``, ``T``, ``R``, ``lam``.
    """
    t = sp.Symbol("t", nonnegative=True)
    T, R, lam = sp.symbols("T R lambda", positive=True)
    e = sp.Function("e")
    first = sp.dsolve(sp.Eq(e(t).diff(t) + lam * e(t), R), e(t), ics={e(0): 0}).rhs
    e_T = sp.simplify(first.subs(t, T))
    after = sp.dsolve(sp.Eq(e(t).diff(t) + lam * e(t), -R), e(t), ics={e(T): e_T}).rhs
    e_dot_later = sp.simplify(after.diff(t))
    after_zero = sp.dsolve(sp.Eq(e(t).diff(t) + lam * e(t), 0), e(t), ics={e(T): e_T}).rhs
    return {
        "e_T": e_T,
        "e_dot_after": sp.simplify(-R - lam * e_T),
        "e_dot_later": e_dot_later,
        "e_after_zero": sp.simplify(after_zero),
        "t": t, "T": T, "R": R, "lam": lam,
    }
