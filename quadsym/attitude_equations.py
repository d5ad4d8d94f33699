"""The inner loop's equations, (39)-(45), written once for any symbolic backend.

Rotor layout implied by the torques (39), with the Earth/body z axis up and
body x forward: a "+" frame with rotor 1 on +x (front), rotor 2 on -y
(right), rotor 3 on -x (back), rotor 4 on +y (left), each at distance l.
Roll torque tau_phi = sum y_i f_i = l t (Omega_4^2 - Omega_2^2), pitch torque
tau_theta = -sum x_i f_i = l t (Omega_3^2 - Omega_1^2). The yaw torque
d (Omega_1^2 + Omega_3^2 - Omega_2^2 - Omega_4^2) is the rotors' reaction, so
rotors 1 and 3 spin clockwise seen from above and 2 and 4 counter-clockwise.
(The paper's text says rotors 1 and 4 turn the same way, which no numbering
consistent with (39) allows: see ERRATA.md.)
"""

from .errors import ParameterError

__all__ = [
    "rotor_wrench",
    "hover_rotor_speed",
    "net_speed_increment",
    "linear_mixer",
    "torque_gains",
    "exact_mixer",
    "desired_body_rates",
    "attitude_pid",
]


def rotor_wrench(ops, omega, arm, thrust_factor, drag_factor):
    """Eqs. (39)-(40): total thrust mu (N) and body torques tau (N m) of rotor speeds omega (rad/s).

    Parameters
    ----------
    ops : SimpleNamespace
        Backend operations, :func:`quadsym.backend.casadi_ops` or
        :func:`quadsym.backend.sympy_ops`.
    omega : sequence of 4 scalars
        Rotor speeds Omega_1..Omega_4 (rad/s), numbered as in the module docstring.
    arm : float or scalar
        Arm length l, centre of mass to rotor axis (m).
    thrust_factor : float or scalar
        Thrust factor t: rotor thrust t Omega^2 (N s^2).
    drag_factor : float or scalar
        Drag factor d: rotor reaction torque d Omega^2 (N m s^2).

    Returns
    -------
    mu : scalar
        Total thrust along body z (N), eq. (40).
    tau : column of 3 scalars
        Body torques (tau_phi, tau_theta, tau_psi) (N m), eq. (39).
    """
    sq = [omega[k] ** 2 for k in range(4)]
    mu = thrust_factor * (sq[0] + sq[1] + sq[2] + sq[3])  # (40)
    tau = ops.column(
        [
            arm * thrust_factor * (sq[3] - sq[1]),
            arm * thrust_factor * (sq[2] - sq[0]),
            drag_factor * (sq[0] + sq[2] - sq[1] - sq[3]),
        ]
    )  # (39)
    return mu, tau


def hover_rotor_speed(ops, mass, gravity, thrust_factor):
    """Eq. (44), corrected: Omega_h = sqrt(m g / (4 t)) (rad/s).

    ERRATUM (44): the paper prints Omega_h = m g / (4 t), which has units of
    (rad/s)^2: four rotors of thrust t Omega_h^2 carry m g.

    Parameters
    ----------
    ops : SimpleNamespace
        Backend operations, :func:`quadsym.backend.casadi_ops` or
        :func:`quadsym.backend.sympy_ops`.
    mass : float or scalar
        Vehicle mass m (kg).
    gravity : float or scalar
        Gravitational acceleration g (m/s^2).
    thrust_factor : float or scalar
        Thrust factor t (N s^2).

    Returns
    -------
    scalar
        Hover rotor speed Omega_h (rad/s).
    """
    return ops.sqrt(mass * gravity / (4 * thrust_factor))


def net_speed_increment(mass, thrust_factor, omega_h, w_d_dot):
    """Eq. (45): Delta Omega_net = m w_d_dot / (8 t Omega_h) (rad/s), first order about hover.

    Parameters
    ----------
    mass : float or scalar
        Vehicle mass m (kg).
    thrust_factor : float or scalar
        Thrust factor t (N s^2).
    omega_h : float or scalar
        Hover rotor speed Omega_h (rad/s).
    w_d_dot : float or scalar
        Desired vertical acceleration w_d_dot (m/s^2), eq. (20) or (25).

    Returns
    -------
    float or scalar
        Collective rotor-speed increment Delta Omega_net (rad/s).
    """
    return mass * w_d_dot / (8 * thrust_factor * omega_h)


def linear_mixer(ops, omega_h, d_net, d_phi, d_theta, d_psi):
    """Eq. (43), corrected: rotor speeds from the hover speed and the four increments (rad/s).

    ERRATUM (43): the printed matrix gives rotor 2 +Delta Omega_phi and rotor 4
    -Delta Omega_phi, which by (39) makes a *negative* roll torque for a
    positive roll command. The corrected column is (0, -1, 0, +1).

    Parameters
    ----------
    ops : SimpleNamespace
        Backend operations, :func:`quadsym.backend.casadi_ops` or
        :func:`quadsym.backend.sympy_ops`.
    omega_h : float or scalar
        Hover rotor speed Omega_h (rad/s).
    d_net : scalar
        Collective increment Delta Omega_net (rad/s), eq. (45).
    d_phi : scalar
        Roll increment Delta Omega_phi (rad/s).
    d_theta : scalar
        Pitch increment Delta Omega_theta (rad/s).
    d_psi : scalar
        Yaw increment Delta Omega_psi (rad/s).

    Returns
    -------
    column of 4 scalars
        Rotor speed commands Omega_1..Omega_4 (rad/s).
    """
    base = omega_h + d_net
    return ops.column([base - d_theta + d_psi, base - d_phi - d_psi, base + d_theta + d_psi, base + d_phi - d_psi])


def torque_gains(arm, thrust_factor, drag_factor, omega_h):
    """Torque per unit speed increment of the linear mixer at hover, (39) with (43).

    tau_phi = 4 l t Omega_h dO_phi, tau_theta = 4 l t Omega_h dO_theta,
    tau_psi = 8 d Omega_h dO_psi (N m per rad/s).

    Parameters
    ----------
    arm : float
        Arm length l (m).
    thrust_factor : float
        Thrust factor t (N s^2).
    drag_factor : float
        Drag factor d (N m s^2).
    omega_h : float
        Hover rotor speed Omega_h (rad/s).

    Returns
    -------
    list of 3 floats
        Roll, pitch and yaw torque per unit speed increment (N m s/rad).
    """
    return [4 * arm * thrust_factor * omega_h, 4 * arm * thrust_factor * omega_h, 8 * drag_factor * omega_h]


def exact_mixer(ops, mu, tau, arm, thrust_factor, drag_factor):
    """Squared rotor speeds that produce exactly the thrust mu (N) and torques tau (N m).

    The inverse of the 4x4 map (39)-(40) from Omega_i^2 to (mu, tau). The
    squares can come out negative for a demand the rotors cannot meet; the
    caller saturates them.

    Parameters
    ----------
    ops : SimpleNamespace
        Backend operations, :func:`quadsym.backend.casadi_ops` or
        :func:`quadsym.backend.sympy_ops`.
    mu : scalar
        Demanded total thrust (N).
    tau : sequence of 3 scalars
        Demanded body torques (roll, pitch, yaw) (N m).
    arm : float or scalar
        Arm length l (m).
    thrust_factor : float or scalar
        Thrust factor t (N s^2).
    drag_factor : float or scalar
        Drag factor d (N m s^2).

    Returns
    -------
    column of 4 scalars
        Squared rotor speeds Omega_1^2..Omega_4^2 ((rad/s)^2), not clipped.
    """
    total = mu / thrust_factor
    roll = tau[0] / (arm * thrust_factor)
    pitch = tau[1] / (arm * thrust_factor)
    yaw = tau[2] / drag_factor
    front_back = (total + yaw) / 2  # Omega_1^2 + Omega_3^2
    left_right = (total - yaw) / 2  # Omega_2^2 + Omega_4^2
    return ops.column([(front_back - pitch) / 2, (left_right - roll) / 2, (front_back + pitch) / 2, (left_right + roll) / 2])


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
