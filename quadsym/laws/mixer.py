"""The mixers of (43): rotor speeds from the thrust and torque commands, linearised and exact.

The rotor layout is that of :mod:`quadsym.laws.rotors`.
"""


__all__ = ["linear_mixer", "torque_gains", "exact_mixer"]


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


