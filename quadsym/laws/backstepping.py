"""The exact nonlinear backstepping tracker, eqs. (7)-(20), as a CasADi Function."""

from functools import lru_cache

from quadsym.laws import equations as eq
from quadsym.laws.backend import casadi_ops

__all__ = ["backstepping_function"]

_INPUTS = ["xi", "xi_dot", "xi_d", "xi_dot_d", "xi_ddot_d", "rho", "psi_d", "m", "g", "lam", "kr", "ki", "fz_min"]
_OUTPUTS = ["phi_d", "theta_d", "mu_d", "w_d_dot", "F_d", "rho_dot", "fz_limited"]


@lru_cache(maxsize=None)
def backstepping_function():
    """CasADi Function of the exact backstepping law.

    Inputs: ``xi, xi_dot`` position (m) and velocity (m/s) in the Earth frame;
    ``xi_d, xi_dot_d, xi_ddot_d`` the desired trajectory; ``rho`` the
    integral state int r dt (m, start at 0); ``psi_d`` desired yaw (rad);
    ``m`` (kg), ``g`` (m/s^2), per-axis ``lam`` (1/s), ``kr`` (kg/s), ``ki``
    (kg/s^2); ``fz_min`` (N), the floor of f_z (see
    :func:`quadsym.laws.equations.inverse_kinematics`).

    Outputs: ``phi_d, theta_d`` (rad), ``mu_d`` (N), ``w_d_dot`` (m/s^2)
    of (17)-(20); ``F_d`` (N) of (11); ``rho_dot = r`` (m/s), the integrator's
    derivative; ``fz_limited`` 1 where f_z was floored.

    Use :func:`quadsym.tracker_parameters` for the numeric parameters.

    Returns
    -------
    casadi.Function
        ``quadsym_backstepping``, with the named inputs and outputs above;
        built once, then cached.
    """
    import casadi as ca

    ops = casadi_ops()
    sym = {name: ca.SX.sym(name, 1 if name in ("psi_d", "m", "g", "fz_min") else 3) for name in _INPUTS}
    e = sym["xi_d"] - sym["xi"]  # (8)
    e_dot = sym["xi_dot_d"] - sym["xi_dot"]
    lam, kr, ki = (ca.vertsplit(sym[k]) for k in ("lam", "kr", "ki"))
    force = eq.desired_force(ops, e, e_dot, sym["rho"], sym["xi_ddot_d"], sym["m"], sym["g"], lam, kr, ki)
    phi_d, theta_d, mu_d, limited = eq.inverse_kinematics(ops, force, sym["psi_d"], sym["fz_min"])
    # (20) w_d_dot = mu_d/m - g cos(phi_d) cos(theta_d), with cos(phi_d) cos(theta_d) = f_z/mu_d by (19):
    # the same value without trigonometric calls (a test compares it with (20) as written)
    fz_eff = ca.fmax(force[2], sym["fz_min"])
    w_d_dot = mu_d / sym["m"] - sym["g"] * fz_eff / mu_d
    r = eq.sliding_variable(ops, e, e_dot, lam)
    return ca.Function(
        "quadsym_backstepping",
        [sym[name] for name in _INPUTS],
        [phi_d, theta_d, mu_d, w_d_dot, force, r, limited],
        _INPUTS,
        _OUTPUTS,
        {"cse": True},
    )
