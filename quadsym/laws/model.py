"""The quadrotor model, eqs. (1)-(6), as CasADi SX Functions.

Vehicle parameters are inputs, not constants, so one set of Functions serves
every vehicle (and the SymPy twin in ``derivations.model`` compares to it
point by point). Build them with :func:`model_functions`.
"""

from functools import lru_cache
from types import SimpleNamespace

from quadsym.laws import equations as eq
from quadsym.laws.backend import casadi_ops

__all__ = ["model_functions"]


@lru_cache(maxsize=None)
def model_functions():
    """CasADi Functions of the model (built once, then cached).

    Returns
    -------
    types.SimpleNamespace
        ``rotation(eta) -> R`` (4); ``euler_rates(eta) -> W`` (1), with
        w_B = W eta_dot; ``euler_rates_inverse(eta) -> W^-1``;
        ``rotational(w, tau, inertia) -> w_dot`` (2);
        ``body_translational(eta, w, U, mu, m, g) -> U_dot`` (3);
        ``earth_translational(eta, mu, m, g) -> xi_ddot`` (5);
        ``force(eta, mu) -> F`` (6). Angles in rad, rates in rad/s, mu in N,
        m in kg, g in m/s^2, inertia diag in kg m^2, tau in N m.
    """
    import casadi as ca

    ops = casadi_ops()
    eta = ca.SX.sym("eta", 3)
    w = ca.SX.sym("w", 3)
    tau = ca.SX.sym("tau", 3)
    inertia = ca.SX.sym("inertia", 3)
    u = ca.SX.sym("U", 3)
    mu = ca.SX.sym("mu")
    m = ca.SX.sym("m")
    g = ca.SX.sym("g")
    phi, theta, psi = eta[0], eta[1], eta[2]

    def fn(name, inputs, names, output, out_name):
        return ca.Function(f"quadsym_{name}", inputs, [output], names, [out_name], {"cse": True})

    return SimpleNamespace(
        rotation=fn("rotation", [eta], ["eta"], eq.rotation_matrix(ops, phi, theta, psi), "R"),
        euler_rates=fn("euler_rates", [eta], ["eta"], eq.euler_rate_matrix(ops, phi, theta), "W"),
        euler_rates_inverse=fn(
            "euler_rates_inverse", [eta], ["eta"], eq.euler_rate_matrix_inverse(ops, phi, theta), "W_inv"
        ),
        rotational=fn(
            "rotational", [w, tau, inertia], ["w", "tau", "inertia"], eq.rotational_dynamics(ops, w, tau, inertia), "w_dot"
        ),
        body_translational=fn(
            "body_translational",
            [eta, w, u, mu, m, g],
            ["eta", "w", "U", "mu", "m", "g"],
            eq.body_translational_dynamics(ops, [phi, theta, psi], w, u, mu, m, g),
            "U_dot",
        ),
        earth_translational=fn(
            "earth_translational",
            [eta, mu, m, g],
            ["eta", "mu", "m", "g"],
            eq.earth_translational_dynamics(ops, [phi, theta, psi], mu, m, g),
            "xi_ddot",
        ),
        force=fn("force", [eta, mu], ["eta", "mu"], eq.thrust_force(ops, [phi, theta, psi], mu), "F"),
    )
