"""The PID controller derived from the backstepping law, eqs. (21)-(38).

Nothing here types the answer: the small-angle inverse kinematics come from
a series expansion of (16), the PID from substituting the backstepping force
(11) into them, and the gains from coefficient extraction. The tests compare
the result with the closed forms in :mod:`quadsym.design.gains`.
"""

from functools import lru_cache

import sympy as sp

from quadsym.laws import equations as eq
from quadsym.laws.backend import sympy_ops
from quadsym.design.params import AXES

__all__ = [
    "small_angle_inverse_kinematics",
    "pid_symbols",
    "derive_pid",
    "outer_loop_polynomial",
]


def _first_order(expr, eps):
    return sp.series(expr, eps, 0, 2).removeO().subs(eps, 1)


@lru_cache(maxsize=None)
def small_angle_inverse_kinematics():
    """Solve the first-order expansion of (16) for (phi_d, theta_d, mu_d).

    F_d = R(eta_d)^T [0, 0, mu_d] is expanded to first order in phi_d and
    theta_d (giving (21)) and solved.

    Returns
    -------
    dict
        ``linearised`` the three components of (21); ``phi``, ``theta``, ``mu``
        the solutions (22)-(24) in terms of the symbols ``fx, fy, fz, psi``.
    """
    phi, theta, psi, mu, eps = sp.symbols("phi_d theta_d psi_d mu_d epsilon", real=True)
    fx, fy, fz = sp.symbols("f_xd f_yd f_zd", real=True)
    force = eq.thrust_force(sympy_ops(), [eps * phi, eps * theta, psi], mu)
    linear = force.applyfunc(lambda f: sp.expand(_first_order(f, eps)))
    (solution,) = sp.solve(list(linear - sp.Matrix([fx, fy, fz])), [phi, theta, mu], dict=True)
    return {
        "linearised": linear,
        "phi": sp.simplify(solution[phi]),
        "theta": sp.simplify(solution[theta]),
        "mu": sp.simplify(solution[mu]),
        "symbols": {"phi": phi, "theta": theta, "psi": psi, "mu": mu, "fx": fx, "fy": fy, "fz": fz},
    }


def pid_symbols():
    """Per-axis symbols: errors, error rates, integrals of e, initial errors and conditions.

    Returns
    -------
    dict
        Real 3-vectors (``sympy.Matrix``) ``e``, ``e_dot``, ``sigma`` (int e dt),
        ``sigma0``, ``e0``, ``acc_d``; lists of three positive symbols ``lam``,
        ``kr``, ``ki``; positive ``m``, ``g``; real ``psi`` (psi_d).
    """

    def vec(prefix, **assumptions):
        return sp.Matrix([sp.Symbol(f"{prefix}_{a}", **assumptions) for a in AXES])

    return {
        "e": vec("e", real=True),
        "e_dot": vec("edot", real=True),
        "sigma": vec("sigma", real=True),  # int e dt, the PID's integrator
        "sigma0": vec("sigma0", real=True),  # its initial value
        "e0": vec("e0", real=True),  # e(0)
        "acc_d": vec("xiddot_d", real=True),
        "lam": [sp.Symbol(f"lambda_{a}", positive=True) for a in AXES],
        "kr": [sp.Symbol(f"K_r{a}", positive=True) for a in AXES],
        "ki": [sp.Symbol(f"K_i{a}", positive=True) for a in AXES],
        "m": sp.Symbol("m", positive=True),
        "g": sp.Symbol("g", positive=True),
        "psi": sp.Symbol("psi_d", real=True),
    }


def _coefficients(expr, variables):
    """Coefficients of an expression affine in ``variables`` (plus its constant term)."""
    poly = sp.Poly(sp.expand(expr), *variables)
    if poly.total_degree() > 1:
        raise ArithmeticError(f"expression is not affine in {variables}: {expr}")
    terms = poly.as_dict()
    out = {}
    for k, var in enumerate(variables):
        monomial = tuple(1 if j == k else 0 for j in range(len(variables)))
        out[var] = sp.simplify(terms.get(monomial, 0))
    out[1] = sp.simplify(terms.get((0,) * len(variables), 0))
    return out


@lru_cache(maxsize=None)
def derive_pid(s=None):
    """Derive the PID (26)-(30) from the backstepping law (11) and (22)-(24).

    The backstepping integral rho = int_0^t r dt is rewritten in the PID's
    states: rho = e - e(0) + lambda (sigma - sigma(0)), sigma = int e dt. As in
    the paper, f_z,d is replaced by m g in (22)-(23) (eqs. 26-28).

    Parameters
    ----------
    s : dict, optional
        Symbols as made by :func:`pid_symbols` (the default). The result is
        cached by argument, so a value given must be hashable (a plain dict
        is not).

    Returns
    -------
    dict
        ``theta``, ``phi``, ``mu``: the derived commands (psi_d general);
        ``axes``: per axis a dict of ``P``, ``I``, ``D``, ``feedforward``
        (coefficient of the desired acceleration) and ``constant`` (the term
        that depends only on e(0), sigma(0): the paper drops it) at psi_d = 0,
        read off theta_d (x), -phi_d (y) and mu_d/(m g) - 1 (z);
        ``yaw``: coefficients of e_x, e_y in theta_d and phi_d for general
        psi_d; ``fz_term``: theta_d with the true f_z,d minus theta_d with m g,
        the term (26) neglects; ``symbols``: ``s``.
    """
    s = s or pid_symbols()
    ops = sympy_ops()
    m, g = s["m"], s["g"]
    e, e_dot, sigma = s["e"], s["e_dot"], s["sigma"]
    rho = sp.Matrix([e[k] - s["e0"][k] + s["lam"][k] * (sigma[k] - s["sigma0"][k]) for k in range(3)])
    force = eq.desired_force(ops, e, e_dot, rho, s["acc_d"], m, g, s["lam"], s["kr"], s["ki"])  # (11)

    ik = small_angle_inverse_kinematics()
    k = ik["symbols"]
    hover = {k["fx"]: force[0], k["fy"]: force[1], k["fz"]: m * g, k["psi"]: s["psi"]}  # (26)-(28)
    theta = sp.expand(ik["theta"].subs(hover))
    phi = sp.expand(ik["phi"].subs(hover))
    mu = sp.expand(ik["mu"].subs({k["fz"]: force[2]}))  # (24)
    # theta_d = N / f_z,d by (22); (26) uses N / (m g). What that drops, exactly:
    numerator = sp.expand(theta * m * g)
    fz_term = numerator * (1 / force[2] - 1 / (m * g))

    axes = {}
    read_off = {
        "x": theta.subs(s["psi"], 0),
        "y": -phi.subs(s["psi"], 0),
        "z": sp.expand(mu / (m * g) - 1),
    }
    for j, axis in enumerate(AXES):
        variables = [e[j], sigma[j], e_dot[j], s["acc_d"][j]]
        coefficients = _coefficients(read_off[axis], variables)
        axes[axis] = {
            "P": coefficients[e[j]],
            "I": coefficients[sigma[j]],
            "D": coefficients[e_dot[j]],
            "feedforward": coefficients[s["acc_d"][j]],
            "constant": coefficients[1],
        }
    yaw = {
        "theta": _coefficients(theta, [e[0], e[1]]),
        "phi": _coefficients(phi, [e[0], e[1]]),
    }
    return {
        "theta": theta,
        "phi": phi,
        "mu": mu,
        "axes": axes,
        "yaw": yaw,
        "fz_term": fz_term,
        "symbols": s,
    }


@lru_cache(maxsize=None)
def outer_loop_polynomial(s_var=None):
    """Characteristic polynomial of the position error under the PID, per axis.

    The vehicle is the model (5)-(6) linearised about hover (first order in
    phi, theta and in the thrust deviation), the attitude loop is perfect
    (phi = phi_d, theta = theta_d, mu = mu_d) and the PID is that of
    :func:`quadsym.laws.equations.pid_attitude` with symbolic gains P, I, D. The
    error's Laplace transform (zero initial state) gives one polynomial per
    axis.

    Parameters
    ----------
    s_var : sympy.Symbol, optional
        The Laplace variable; default ``Symbol("s")``.

    Returns
    -------
    dict
        ``polynomials``: axis -> Poly in s; ``symbols``: the gain symbols
        ``P``, ``I``, ``D`` (per-axis lists), ``g``, ``psi``.
    """
    s_var = s_var or sp.Symbol("s")
    ops = sympy_ops()
    g, m = sp.Symbol("g", positive=True), sp.Symbol("m", positive=True)
    psi = sp.Symbol("psi", real=True)
    gains = {name: [sp.Symbol(f"{name}_{a}", positive=True) for a in AXES] for name in ("P", "I", "D")}
    e_hat = sp.Matrix(sp.symbols("E_x E_y E_z"))  # Laplace transforms of sigma = int e
    acc_d = sp.Matrix(sp.symbols("A_x A_y A_z"))
    # sigma -> E, e -> s E, e_dot -> s^2 E  (zero initial conditions)
    acc = eq.pid_acceleration(ops, s_var * e_hat, s_var**2 * e_hat, e_hat, acc_d, g, gains["P"], gains["I"], gains["D"])
    phi_d, theta_d, mu_d, _ = eq.pid_attitude(ops, acc, psi, m, g, altitude="pid")

    eps = sp.Symbol("epsilon")
    phi, theta, dmu = sp.symbols("phi theta delta_mu", real=True)
    xi_ddot = eq.earth_translational_dynamics(ops, [eps * phi, eps * theta, psi], m * g + eps * dmu, m, g)
    xi_ddot = xi_ddot.applyfunc(lambda f: sp.expand(_first_order(f, eps)))  # linearised about hover
    xi_ddot = xi_ddot.subs({phi: phi_d, theta: theta_d, dmu: mu_d - m * g}, simultaneous=True)
    polynomials = {}
    for j, axis in enumerate(AXES):
        # e_ddot = xi_ddot_d - xi_ddot  ->  s^3 E = A - xi_ddot
        residual = sp.expand(sp.simplify(s_var**3 * e_hat[j] - (acc_d[j] - xi_ddot[j])))
        polynomials[axis] = sp.Poly(sp.expand(residual / e_hat[j]), s_var)
    return {"polynomials": polynomials, "symbols": {**gains, "g": g, "psi": psi}}
