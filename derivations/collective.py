"""The collective rotor speed (45) about hover, and the vertical acceleration (20) it is fed.

Reconstructed from the garbled text of Sec. 5: (45) reads Delta Omega_net = m w_d_dot / (8 t Omega_h),
"the outcome of desired vertical speed", added to every rotor by the first column of (43); (20) reads
w_d_dot = mu_d / m - g cos(phi_d) cos(theta_d), "required by the inner loop" of the backstepping law
(Sec. 3.3), and Theorem 1 lets the attitude controller track it; Sec. 6 then claims that the mu_d of
(19) "is the same as mu_d in (40)".

(45) is the first-order expansion of the thrust (40) at hover, mu = 4 t (Omega_h + dO_net)^2 =
m g + 8 t Omega_h dO_net + O(dO_net^2) with m g = 4 t Omega_h^2 (the corrected (44)): it makes the
thrust m g + m w_d_dot. That is the thrust asked for, mu_d, only when w_d_dot = mu_d/m - g, the
small-angle (25). With the w_d_dot of (20) the rotors give mu_d + m g (1 - cos phi_d cos theta_d):
(45) linearises the thrust about m g while (20) already counts gravity's projection at the tilt.
The linearisation consistent with (20) is dO_net = (mu_d - m g) / (8 t Omega_h)
= m (w_d_dot - g (1 - cos phi_d cos theta_d)) / (8 t Omega_h).
"""

from functools import lru_cache

import sympy as sp

from quadsym.laws import rotors
from quadsym.laws.backend import sympy_ops
from quadsym.laws.equations import desired_vertical_acceleration
from quadsym.laws.mixer import linear_mixer

__all__ = ["collective_symbols", "collective_thrust"]


def collective_symbols():
    """The symbols: positive ``m``, ``g``, ``t``, ``l``, ``d``, ``omega_h``, ``mu_d``; real ``phi``, ``theta``, ``eps``.

    Returns
    -------
    dict
        Name -> sympy.Symbol (``eps`` scales the rotor-speed increment for the first-order expansion).
    """
    pos = {"positive": True}
    names = {"m": "m", "g": "g", "t": "t", "l": "l", "d": "d", "omega_h": "Omega_h", "mu_d": "mu_d"}
    out = {key: sp.Symbol(name, **pos) for key, name in names.items()}
    out.update(phi=sp.Symbol("phi_d", real=True), theta=sp.Symbol("theta_d", real=True), eps=sp.Symbol("epsilon"))
    return out


def _thrust_of_increment(d_net, s):
    """Thrust (40) of the rotor speeds (43) with the collective increment d_net alone."""
    omega = linear_mixer(sympy_ops(), s["omega_h"], d_net, 0, 0, 0)
    mu, _ = rotors.rotor_wrench(sympy_ops(), omega, s["l"], s["t"], s["d"])
    return mu


@lru_cache(maxsize=None)
def collective_thrust():
    """Thrust the rotors give for (45) fed with (20), to first order in the rotor-speed increment.

    Returns
    -------
    dict
        ``jacobian``: d mu / d dO_net at hover (8 t Omega_h); ``w_d_dot``: (20) from
        :func:`quadsym.laws.equations.desired_vertical_acceleration`; ``increment``: (45) of it
        (:func:`quadsym.laws.rotors.net_speed_increment`); ``thrust``: the first-order thrust
        m g + jacobian * increment, with m g = 4 t Omega_h^2; ``excess``: thrust - mu_d, simplified
        (m g (1 - cos phi_d cos theta_d)); ``corrected_increment``: the dO_net whose first-order thrust
        is mu_d, in terms of ``w``, the w_d_dot of (20), with t eliminated by (44):
        Omega_h (w - g (1 - cos phi_d cos theta_d)) / (2 g); ``w``; ``symbols`` (cached: do not modify).
    """
    s = collective_symbols()
    eps = s["eps"]
    mu_eps = _thrust_of_increment(eps, s)
    jacobian = sp.expand(sp.diff(mu_eps, eps).subs(eps, 0))
    hover = sp.expand(mu_eps.subs(eps, 0))  # 4 t Omega_h^2
    at_hover = {s["t"]: s["m"] * s["g"] / (4 * s["omega_h"] ** 2)}  # (44), corrected
    w_d_dot = desired_vertical_acceleration(sympy_ops(), s["mu_d"], s["phi"], s["theta"], s["m"], s["g"])
    increment = rotors.net_speed_increment(s["m"], s["t"], s["omega_h"], w_d_dot)
    thrust = sp.simplify((hover + jacobian * increment).subs(at_hover))
    excess = sp.simplify(thrust - s["mu_d"])
    dnet = sp.Symbol("DeltaOmega_net")
    (corrected,) = sp.solve(sp.Eq((hover + jacobian * dnet).subs(at_hover), s["mu_d"]), dnet)
    corrected = corrected.subs(s["mu_d"], sp.solve(sp.Eq(sp.Symbol("w"), w_d_dot), s["mu_d"])[0])
    return {
        "jacobian": jacobian,
        "w_d_dot": w_d_dot,
        "increment": increment,
        "thrust": thrust,
        "excess": excess,
        "corrected_increment": sp.simplify(corrected),
        "w": sp.Symbol("w"),
        "symbols": s,
    }
