"""Rotor forces and speeds, (39)-(40), (44), (45), written once for any symbolic backend.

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


__all__ = ["rotor_wrench", "hover_rotor_speed", "net_speed_increment"]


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


