"""The PID tracker derived from the backstepping law, eqs. (26)-(38), as a CasADi Function."""

from functools import lru_cache

from quadsym.laws import equations as eq
from quadsym.laws.backend import casadi_ops

__all__ = ["pid_function", "integrator_initial_condition"]

_INPUTS = ["xi", "xi_dot", "xi_d", "xi_dot_d", "xi_ddot_d", "sigma", "psi", "m", "g", "p", "i", "d"]
_OUTPUTS = ["phi_d", "theta_d", "mu_d", "w_d_dot", "acc_cmd", "sigma_dot"]


def integrator_initial_condition(e0, lam):
    """sigma(0) = -e(0)/lambda per axis: the PID's integrator start (m s).

    The backstepping law integrates r from rho(0) = 0; the PID integrates e.
    Since rho(t) = e(t) - e(0) + lambda (sigma(t) - sigma(0)), the PID's
    K_i (e + lambda sigma) equals K_i rho for all t exactly when
    sigma(0) = -e(0)/lambda. Starting sigma at 0 instead adds the constant
    K_i e(0) to the force, a term the paper's (29)-(30) drop.

    Parameters
    ----------
    e0 : sequence of 3 floats
        Position error xi_d - xi at the start (m).
    lam : sequence of 3 floats
        lambda per axis (1/s).

    Returns
    -------
    list of 3 floats
        sigma(0) per axis (m s).

    Raises
    ------
    quadsym.ParameterError
        If ``e0`` or ``lam`` is not three finite numbers, or a lambda is not > 0.

    Examples
    --------
    >>> integrator_initial_condition([1.0, 0.0, -0.5], [0.5, 0.5, 1.0])
    [-2.0, -0.0, 0.5]
    """
    from quadsym.common.errors import ParameterError
    from quadsym.common.checks import positive as _positive

    def three(name, values):
        if isinstance(values, (str, bytes)) or not hasattr(values, "__len__") or len(values) != 3:
            raise ParameterError(name, values, "three numbers (x, y, z)")
        return values

    lam = [_positive(f"lam[{k}]", v, "1/s") for k, v in enumerate(three("lam", lam))]
    e0 = three("e0", e0)
    out = []
    for k, (a, b) in enumerate(zip(e0, lam)):
        try:
            a = float(a)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(f"e0[{k}]", a, "a finite number (m)") from None
        if a != a or abs(a) == float("inf"):
            raise ParameterError(f"e0[{k}]", a, "a finite number (m)")
        out.append(-a / b)
    return out


@lru_cache(maxsize=None)
def pid_function(altitude="pid"):
    """CasADi Function of the small-angle PID tracker.

    The attitude here is (22)-(23), as derived; the law as flown (``quadsym.sim.closed_loop``) realises
    ``acc_cmd`` at :func:`quadsym.laws.equations.pid_flown_attitude` with a tilt-compensated thrust.

    Parameters
    ----------
    altitude : {"pid", "paper"}
        How mu_d is formed: "pid" closes z with the same PID (eq. 24 with
        f_z,d of (11)); "paper" uses mu_d = m g (28) as the paper flew.

    Returns
    -------
    casadi.Function
        Inputs ``xi, xi_dot, xi_d, xi_dot_d, xi_ddot_d`` (m, m/s, m/s^2),
        ``sigma`` = int e dt (m s; start it at
        :func:`integrator_initial_condition`), ``psi`` the yaw the attitude
        is realised at (rad), ``m, g``, per-axis ``p, i, d``. Outputs
        ``phi_d, theta_d`` (rad), ``mu_d`` (N), ``w_d_dot`` (m/s^2),
        ``acc_cmd`` the Earth-frame acceleration command (m/s^2) and
        ``sigma_dot = e`` (m).
    """
    import casadi as ca

    ops = casadi_ops()
    sym = {name: ca.SX.sym(name, 1 if name in ("psi", "m", "g") else 3) for name in _INPUTS}
    e = sym["xi_d"] - sym["xi"]
    e_dot = sym["xi_dot_d"] - sym["xi_dot"]
    p, i, d = (ca.vertsplit(sym[k]) for k in ("p", "i", "d"))
    acc = eq.pid_acceleration(ops, e, e_dot, sym["sigma"], sym["xi_ddot_d"], sym["g"], p, i, d)
    phi_d, theta_d, mu_d, w_d_dot = eq.pid_attitude(ops, acc, sym["psi"], sym["m"], sym["g"], altitude)
    return ca.Function(
        f"quadsym_pid_{altitude}",
        [sym[name] for name in _INPUTS],
        [phi_d, theta_d, mu_d, w_d_dot, acc, e],
        _INPUTS,
        _OUTPUTS,
        {"cse": True},
    )
