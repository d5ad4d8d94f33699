"""The model, eqs. (1)-(6), as SymPy expressions, and the identities it must satisfy.

Built from the same :mod:`quadsym.laws.equations` as the CasADi Functions, with
the SymPy backend.
"""

import sympy as sp

from quadsym.laws import equations as eq
from quadsym.laws.backend import sympy_ops

__all__ = [
    "symbols",
    "model_expressions",
    "vee",
    "body_rates_from_rotation",
    "vertical_acceleration_from_earth_frame",
]


def symbols():
    """The model's SymPy symbols, keyed by name (all real; m, g, inertia positive).

    Returns
    -------
    dict
        Scalars ``phi``, ``theta``, ``psi``, ``mu``, ``m``, ``g``; 3-vectors
        (``sympy.Matrix``) ``w`` (p, q, r), ``tau``, ``U``; the tuple
        ``inertia`` (I_x, I_y, I_z).
    """
    phi, theta, psi = sp.symbols("phi theta psi", real=True)
    return {
        "phi": phi,
        "theta": theta,
        "psi": psi,
        "w": sp.Matrix(sp.symbols("p q r", real=True)),
        "tau": sp.Matrix(sp.symbols("tau_phi tau_theta tau_psi", real=True)),
        "U": sp.Matrix(sp.symbols("u v w_z", real=True)),
        "inertia": sp.symbols("I_x I_y I_z", positive=True),
        "mu": sp.Symbol("mu", real=True),
        "m": sp.Symbol("m", positive=True),
        "g": sp.Symbol("g", positive=True),
    }


def model_expressions(s=None):
    """SymPy twins of :func:`quadsym.laws.model.model_functions`, in the symbols ``s``.

    Parameters
    ----------
    s : dict, optional
        Symbols as made by :func:`symbols` (the default).

    Returns
    -------
    dict
        ``rotation`` R (4), ``euler_rates`` W (1), ``euler_rates_inverse``,
        ``rotational`` w_dot (2), ``body_translational`` U_dot (3),
        ``earth_translational`` xi_ddot (5), ``force`` F (6).
    """
    s = s or symbols()
    ops = sympy_ops()
    eta = [s["phi"], s["theta"], s["psi"]]
    return {
        "rotation": eq.rotation_matrix(ops, *eta),
        "euler_rates": eq.euler_rate_matrix(ops, s["phi"], s["theta"]),
        "euler_rates_inverse": eq.euler_rate_matrix_inverse(ops, s["phi"], s["theta"]),
        "rotational": eq.rotational_dynamics(ops, s["w"], s["tau"], s["inertia"]),
        "body_translational": eq.body_translational_dynamics(ops, eta, s["w"], s["U"], s["mu"], s["m"], s["g"]),
        "earth_translational": eq.earth_translational_dynamics(ops, eta, s["mu"], s["m"], s["g"]),
        "force": eq.thrust_force(ops, eta, s["mu"]),
    }


def vee(skew_matrix):
    """The vector w of a skew-symmetric matrix S(w) (S(w) x = w x x).

    Parameters
    ----------
    skew_matrix : sympy.Matrix
        A 3x3 skew-symmetric matrix (only entries (2,1), (0,2), (1,0) are read).

    Returns
    -------
    sympy.Matrix
        The 3-vector w.
    """
    return sp.Matrix([skew_matrix[2, 1], skew_matrix[0, 2], skew_matrix[1, 0]])


def body_rates_from_rotation(euler_rate_matrix=None):
    """Compare two expressions of the body rates along any attitude history.

    From R alone: S(w) = -R_dot R^T, so w = vee(-R_dot R^T) (for R mapping
    Earth to body). From eq. (1): w = W(eta) eta_dot.

    Parameters
    ----------
    euler_rate_matrix : callable, optional
        ``f(phi, theta) -> 3x3 Matrix``; default the corrected (1).

    Returns
    -------
    dict
        ``skew`` = -R_dot R^T, ``from_rotation`` = vee of it, ``from_euler_rates``
        = W eta_dot, ``difference`` simplified (zero iff W is right).
    """
    t = sp.Symbol("t", real=True)
    phi, theta, psi = (sp.Function(n, real=True)(t) for n in ("phi", "theta", "psi"))
    rot = eq.rotation_matrix(sympy_ops(), phi, theta, psi)
    skew_matrix = sp.simplify(-rot.diff(t) * rot.T)
    from_rotation = vee(skew_matrix)
    if euler_rate_matrix is None:
        euler_rate_matrix = lambda a, b: eq.euler_rate_matrix(sympy_ops(), a, b)  # noqa: E731
    from_w = euler_rate_matrix(phi, theta) * sp.Matrix([phi.diff(t), theta.diff(t), psi.diff(t)])
    return {
        "skew": skew_matrix,
        "from_rotation": from_rotation,
        "from_euler_rates": from_w,
        "difference": sp.simplify(from_rotation - from_w),
    }


def vertical_acceleration_from_earth_frame():
    """w_dot, the body-frame vertical acceleration, derived from the Earth-frame model (5)-(6).

    U = R xi_dot (R Earth to body), so U_dot = R_dot xi_dot + R xi_ddot with
    xi_ddot from (5) and R_dot from differentiating (4) along eta(t). The
    result is expressed in U = R xi_dot and the body rates w = W eta_dot of
    the corrected (1), by substituting xi_dot = R^T U and eta_dot = W^-1 w.

    Returns
    -------
    dict
        ``w_dot`` (simplified), ``symbols`` (:func:`symbols`: U = (u, v, w_z),
        w = (p, q, r), the angles, mu, m, g).
    """
    s = symbols()
    t = sp.Symbol("t", real=True)
    angles = [sp.Function(n, real=True)(t) for n in ("phi", "theta", "psi")]
    vel = sp.Matrix([sp.Function(f"xidot_{a}", real=True)(t) for a in "xyz"])
    ops = sympy_ops()
    rot = eq.rotation_matrix(ops, *angles)
    w_body = (rot * vel)[2]
    acc = eq.earth_translational_dynamics(ops, angles, s["mu"], s["m"], s["g"])  # (5)
    w_dot = w_body.diff(t)
    w_dot = w_dot.subs({vel[k].diff(t): acc[k] for k in range(3)})
    # back to U and w: xi_dot = R^T U, eta_dot = W^-1 w (at the current angles)
    plain = dict(zip(angles, (s["phi"], s["theta"], s["psi"])))
    rot_plain = eq.rotation_matrix(ops, s["phi"], s["theta"], s["psi"])
    eta_dot = eq.euler_rate_matrix_inverse(ops, s["phi"], s["theta"]) * s["w"]
    rates = {angles[k].diff(t): eta_dot[k] for k in range(3)}
    xi_dot = rot_plain.T * s["U"]
    w_dot = w_dot.subs(rates).subs({vel[k]: xi_dot[k] for k in range(3)}).subs(plain)
    return {"w_dot": sp.simplify(w_dot), "symbols": s}
