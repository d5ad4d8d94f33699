"""A command in other stacks' conventions (docs/conventions.md): scipy/RotorPy quaternions, PX4 NED/FRD,
Crazyflie degrees and PWM.

quadsym: Earth frame z up, body frame x forward, y left, z up along the thrust (FLU); Euler angles
(phi, theta, psi) in the 3-2-1 sequence: body-to-Earth is
Rz(psi) Ry(theta) Rx(phi); phi > 0 tilts the thrust toward -y, theta > 0 toward +x; thrust a
magnitude (N) along body z.
"""

import math

from quadsym.common.errors import ParameterError

__all__ = ["body_to_earth", "quaternion_xyzw", "euler_from_quaternion_xyzw", "to_px4", "to_crazyflie"]


def body_to_earth(roll, pitch, yaw):
    """The rotation body -> Earth of quadsym's Euler angles: Rz(yaw) Ry(pitch) Rx(roll).

    Parameters
    ----------
    roll, pitch, yaw : float
        phi, theta, psi (rad).

    Returns
    -------
    list of 3 lists of 3 floats
        The matrix (dimensionless): v_earth = M v_body; its last column is the thrust direction.
    """
    sf, cf, st, ct, sp, cp = (math.sin(roll), math.cos(roll), math.sin(pitch), math.cos(pitch), math.sin(yaw),
                              math.cos(yaw))
    return [[ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
            [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
            [-st, sf * ct, cf * ct]]


def quaternion_xyzw(roll, pitch, yaw):
    """The body -> Earth attitude as a unit quaternion in scipy's (and RotorPy's) order x, y, z, w.

    Equals ``scipy.spatial.transform.Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_quat()``
    (w >= 0).

    Parameters
    ----------
    roll, pitch, yaw : float
        quadsym's Euler angles phi, theta, psi (rad), as :func:`body_to_earth` takes them.

    Returns
    -------
    tuple of 4 floats
        (x, y, z, w), dimensionless, w >= 0.
    """
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    q = (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
         cr * cp * cy + sr * sp * sy)
    return q if q[3] >= 0 else tuple(-v for v in q)


def euler_from_quaternion_xyzw(q):
    """quadsym's Euler angles of a body -> Earth quaternion (x, y, z, w), e.g. RotorPy's state ``q``.

    Parameters
    ----------
    q : sequence of 4 floats
        (x, y, z, w), any norm > 0 (dimensionless).

    Returns
    -------
    tuple of 3 floats
        roll, pitch, yaw (rad); pitch in [-pi/2, pi/2].
    """
    if len(q) != 4:
        raise ParameterError("q", q, "four numbers (x, y, z, w)")
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not n > 0 or not math.isfinite(n):
        raise ParameterError("q", q, "a finite quaternion of norm > 0")
    x, y, z, w = x / n, y / n, z / n, w / n
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def to_px4(command, max_thrust):
    """A command in PX4's vehicle_attitude_setpoint conventions (NED Earth, FRD body).

    With quadsym's Earth x along PX4's north and y along west (z up), NED = diag(1, -1, -1) of it and
    FRD = diag(1, -1, -1) of FLU: roll keeps its sign, pitch and yaw change theirs, the thrust is
    normalised and points along body -z.

    Parameters
    ----------
    command : Command
        A quadsym command (rad, N).
    max_thrust : float
        Thrust at full throttle (N), e.g. 4 t Omega_max^2 of the design.

    Returns
    -------
    dict
        ``roll_body``, ``pitch_body``, ``yaw_body`` (rad), ``q_d`` (w, x, y, z: PX4's order),
        ``thrust_body`` (3, normalised to [-1, 0] on z).
    """
    if not max_thrust > 0:
        raise ParameterError("max_thrust", max_thrust, "a thrust > 0 (N)")
    roll, pitch, yaw = command.roll, -command.pitch, -command.yaw
    x, y, z, w = quaternion_xyzw(roll, pitch, yaw)
    return {"roll_body": roll, "pitch_body": pitch, "yaw_body": yaw, "q_d": (w, x, y, z),
            "thrust_body": (0.0, 0.0, -min(command.thrust / max_thrust, 1.0))}


def to_crazyflie(command, max_thrust, yaw=0.0, yaw_gain=1.0):
    """A command as cflib's ``commander.send_setpoint(roll, pitch, yawrate, thrust)`` takes it.

    Degrees. At cflib's interface a positive pitch flies forward (+x, quadsym's theta > 0; cflib
    negates it for the firmware, whose pitch is inverted) and a positive roll flies right (-y, as
    quadsym's phi > 0). The yaw goes as a rate (deg/s) closing the yaw error with ``yaw_gain``;
    the legacy yaw-rate input turns clockwise seen from above for a positive value, so its sign
    is flipped. ASSUMPTIONS to check on the vehicle (docs/conventions.md names the sources), and
    the thrust as a 16-bit PWM value proportional to thrust at full scale ``max_thrust`` (the real
    motor curve is not linear; identify it).

    Parameters
    ----------
    command : Command
        A quadsym command (rad, N).
    max_thrust : float
        Thrust at PWM 65535 (N).
    yaw : float, optional
        The vehicle's yaw now (rad), for the yaw rate. Default 0.
    yaw_gain : float, optional
        Yaw-rate gain (1/s). Default 1.

    Returns
    -------
    tuple
        roll (deg), pitch (deg), yawrate (deg/s), thrust (int, 0..65535).
    """
    if not max_thrust > 0:
        raise ParameterError("max_thrust", max_thrust, "a thrust > 0 (N)")
    error = math.atan2(math.sin(command.yaw - yaw), math.cos(command.yaw - yaw))
    pwm = int(round(65535 * min(max(command.thrust / max_thrust, 0.0), 1.0)))
    return math.degrees(command.roll), math.degrees(command.pitch), -math.degrees(yaw_gain * error), pwm
