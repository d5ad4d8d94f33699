"""The attitude loop, (41)-(42): desired body rates and the attitude PID, for any symbolic backend."""

from quadsym.common.errors import ParameterError
from quadsym.design.gains import derivative_gain, integral_gain, integral_pid_gain, proportional_gain, sliding_gain

__all__ = ["attitude_gains", "desired_body_rates", "attitude_pid"]


def desired_body_rates(ops, phi_d, theta_d, eta_dot_d):
    """Eq. (42), with the corrected matrix of (1): (p_d, q_d, r_d) = W(phi_d, theta_d) eta_dot_d.

    Parameters
    ----------
    ops : SimpleNamespace
        Backend operations, :func:`quadsym.backend.casadi_ops` or
        :func:`quadsym.backend.sympy_ops`.
    phi_d : scalar
        Desired roll angle (rad).
    theta_d : scalar
        Desired pitch angle (rad).
    eta_dot_d : column of 3 scalars
        Desired Euler-angle rates (phi, theta, psi) (rad/s).

    Returns
    -------
    column of 3 scalars
        Desired body rates (p_d, q_d, r_d) (rad/s).
    """
    from .equations import euler_rate_matrix

    return euler_rate_matrix(ops, phi_d, theta_d) @ eta_dot_d


def attitude_pid(ops, eta_d, eta, rates_d, rates, integral, p, i, d):
    """Eq. (41): Delta Omega = P (eta_d - eta) + D (w_d - w) + I int (eta_d - eta) (rad/s).

    Returns the three increments and the integrator's derivative eta_d - eta.
    The yaw error is wrapped to (-pi, pi] so that a command across +-pi
    turns the short way.

    Parameters
    ----------
    ops : SimpleNamespace
        Backend operations, :func:`quadsym.backend.casadi_ops` or
        :func:`quadsym.backend.sympy_ops`.
    eta_d : sequence of 3 scalars
        Desired Euler angles (phi, theta, psi) (rad).
    eta : sequence of 3 scalars
        Measured Euler angles (rad).
    rates_d : sequence of 3 scalars
        Desired body rates (p, q, r) (rad/s).
    rates : sequence of 3 scalars
        Measured body rates (rad/s).
    integral : sequence of 3 scalars
        Integrator state, the integral of eta_d - eta (rad s).
    p : sequence of 3
        Proportional gains, roll, pitch, yaw (rad/s per rad, i.e. 1/s).
    i : sequence of 3
        Integral gains (rad/s per rad s, i.e. 1/s^2).
    d : sequence of 3
        Derivative gains (rad/s per rad/s, dimensionless).

    Returns
    -------
    increments : column of 3 scalars
        Speed increments (Delta Omega_phi, Delta Omega_theta, Delta Omega_psi) (rad/s).
    error : column of 3 scalars
        The attitude error eta_d - eta, yaw wrapped (rad): the integrator's derivative.

    Raises
    ------
    ParameterError
        If p, i or d does not have three values.
    """
    if len(p) != 3 or len(i) != 3 or len(d) != 3:
        raise ParameterError("attitude gains", (p, i, d), "three values each (roll, pitch, yaw)")
    error = [eta_d[k] - eta[k] for k in range(3)]
    error[2] = ops.atan2(ops.sin(error[2]), ops.cos(error[2]))
    increments = ops.column([p[k] * error[k] + d[k] * (rates_d[k] - rates[k]) + i[k] * integral[k] for k in range(3)])
    return increments, ops.column(error)


def attitude_gains(design):
    """Gains of the inner attitude PID (41): the outer loop's pole placement on the rotor input.

    Each angle is a double integrator driven by its speed increment,
    angle_ddot = b Delta Omega with b = (torque per rad/s of increment) / inertia
    (:func:`quadsym.laws.mixer.torque_gains`). The PID of (41) then
    gives s^3 + b D s^2 + b P s + b I, and the same closed forms as (29) with
    b in place of g and m = 1 place its roots at -lam and the designed pair.

    Parameters
    ----------
    design : Design
        The vehicle (arm, rotor factors, inertia) and the attitude designs.

    Returns
    -------
    dict
        ``p``, ``i``, ``d``: lists (roll, pitch, yaw) in rad/s per rad,
        rad/s per (rad s), rad/s per (rad/s); ``b``: the input gains (1/s).
    """
    from quadsym.laws.mixer import torque_gains

    v = design.vehicle
    omega_h = v.hover_rotor_speed
    b = [k / j for k, j in zip(torque_gains(v.arm_length, v.thrust_factor, v.drag_factor, omega_h), v.inertia)]
    out = {"p": [], "i": [], "d": [], "b": b}
    for ax, bk in zip(design.attitude, b):
        kr = sliding_gain(1.0, ax.natural_frequency, ax.damping_ratio)
        ki = integral_gain(1.0, ax.natural_frequency)
        out["p"].append(proportional_gain(1.0, bk, kr, ki, ax.lam))
        out["i"].append(integral_pid_gain(1.0, bk, ki, ax.lam))
        out["d"].append(derivative_gain(1.0, bk, kr, ax.lam))
    return out
