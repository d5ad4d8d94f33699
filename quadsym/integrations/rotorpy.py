"""quadsym's law as a RotorPy controller for the ``cmd_ctatt`` control abstraction (collective thrust
and attitude quaternion).

RotorPy (``pip install quadsym[rotorpy]``) calls ``update(t, state, flat_output)`` at its simulation
rate; :class:`RotorPyController` turns that into one :class:`quadsym.Controller` (or
:class:`quadsym.CController`) step with dt the time since the previous call, and returns RotorPy's
command dict: ``cmd_thrust`` (N) and ``cmd_q``, the desired body-to-world attitude as a scipy
quaternion (x, y, z, w). Frames agree (world z up, body x forward, z along the thrust); the yaw of
the flat output is the setpoint's. Conventions: docs/conventions.md.
"""

import math

import numpy as np

from quadsym.common.errors import ParameterError

__all__ = ["RotorPyController", "design_from_rotorpy"]


def design_from_rotorpy(quad_params, base=None, name="rotorpy"):
    """A quadsym design of a RotorPy vehicle: its mass, g (RotorPy's 9.81), arm, rotor factors, inertia,
    motor lag and rotor-speed limit; the axis designs of ``base``.

    Parameters
    ----------
    quad_params : dict
        RotorPy's vehicle parameters (e.g. ``rotorpy.vehicles.crazyflie_params.quad_params``): ``mass``
        (kg), ``Ixx``, ``Iyy``, ``Izz`` (kg m^2), ``rotor_pos`` (m), ``k_eta`` (N s^2), ``k_m``
        (N m s^2), ``tau_m`` (s), ``rotor_speed_max`` (rad/s).
    base : Design, optional
        Where the per-axis designs (wn, zeta, lam) come from; default ``quadsym.preset("crazyflie")``.
    name : str, optional
        The design's name.

    Returns
    -------
    Design
        The vehicle as RotorPy simulates it, but for an inertia that breaks the rigid-body triangle
        inequality by less than quadsym's tolerance (RotorPy's stock Crazyflie: Izz = 2.89e-5 kg m^2,
        1.05 % above Ixx + Iyy = 2.86e-5): that moment is brought to the sum of the other two (the
        flat-body bound), the change recorded in ``vehicle.notes["inertia"]``. Nothing flown changes:
        under ``cmd_ctatt`` RotorPy's own attitude loop acts on RotorPy's own inertia, and quadsym's
        outer law's commands do not depend on the inertia (tests/test_rotorpy.py checks it).
    """
    from quadsym.design.params import INERTIA_TOLERANCE, Design, Vehicle
    from quadsym.design.presets import preset

    base = preset("crazyflie") if base is None else base
    try:
        arm = float(np.linalg.norm(np.asarray(quad_params["rotor_pos"]["r1"], dtype=float)))
        given = (quad_params["Ixx"], quad_params["Iyy"], quad_params["Izz"])
        inertia, notes = _rigid_body_inertia(given, INERTIA_TOLERANCE)
        vehicle = Vehicle(name, mass=quad_params["mass"], arm_length=arm, thrust_factor=quad_params["k_eta"],
                          drag_factor=quad_params["k_m"], inertia=inertia, gravity=9.81,
                          max_rotor_speed=quad_params["rotor_speed_max"],
                          motor_time_constant=quad_params.get("tau_m", 0.0), notes=notes)
    except KeyError as exc:
        raise ParameterError("quad_params", sorted(quad_params), f"RotorPy vehicle parameters with {exc}") from None
    return Design(vehicle, base.x, base.y, base.z, name=name, attitude=base.attitude)


def _rigid_body_inertia(inertia, tolerance):
    """``inertia`` with a moment that exceeds the sum of the other two by at most ``tolerance`` (a fraction)
    brought down to that sum, and the note that says so; a larger excess is left for Vehicle to refuse."""
    try:
        moments = [float(v) for v in inertia]
    except (TypeError, ValueError):
        return inertia, {}
    for k, axis in enumerate(("Ixx", "Iyy", "Izz")):
        rest = sum(moments) - moments[k]
        if rest > 0 and 0 < moments[k] / rest - 1.0 <= tolerance:
            note = (f"RotorPy's (Ixx, Iyy, Izz) = {tuple(inertia)} kg m^2 with {axis} brought to the sum of the "
                    f"other two, {rest:.6g} (a rigid body has at most the sum; RotorPy's exceeds it by "
                    f"{100 * (moments[k] / rest - 1):.3g} %); unused by the commands of cmd_ctatt")
            moments[k] = rest
            return tuple(moments), {"inertia": note}
    return inertia, {}


class RotorPyController:
    """A RotorPy controller (``cmd_ctatt``) running quadsym's law.

    Parameters
    ----------
    design : Design, optional
        The design the law is built from; default ``quadsym.preset("crazyflie")``.
    law : {"pid", "backstepping"}, optional
        The outer law. Default "pid".
    backend : {"python", "c"}, optional
        :class:`quadsym.Controller` or :class:`quadsym.CController` (the compiled export); the same
        numbers. Default "python".
    tilt_limit : float, optional
        Largest roll and pitch command (rad). Default pi/6.
    rate : float, optional
        The step rate assumed at the first call (Hz); later calls use the time since the previous one.
        Default 100, RotorPy's default simulation rate.

    Attributes
    ----------
    controller : Controller or CController
        The quadsym controller underneath (its integrator, parameters, retune).
    """

    def __init__(self, design=None, law="pid", backend="python", tilt_limit=math.pi / 6, rate=100.0):
        from quadsym.controller.c_controller import CController
        from quadsym.controller.controller import Controller
        from quadsym.design.presets import preset

        if backend not in ("python", "c"):
            raise ParameterError("backend", backend, "'python' or 'c'")
        design = preset("crazyflie") if design is None else design
        kind = Controller if backend == "python" else CController
        self.controller = kind(design, law, tilt_limit=tilt_limit, rate=rate)
        self.period = 1.0 / float(rate)
        self._t = None

    def update(self, t, state, flat_output):
        """RotorPy's controller call: the command for ``state`` toward ``flat_output`` at time ``t``.

        Parameters
        ----------
        t : float
            Simulation time (s).
        state : dict
            RotorPy's state: ``x`` position (m), ``v`` velocity (m/s), ``q`` attitude (x, y, z, w),
            ``w`` body rates (rad/s).
        flat_output : dict
            RotorPy's flat output: ``x`` (m), ``x_dot`` (m/s), ``x_ddot`` (m/s^2), ``yaw`` (rad).

        Returns
        -------
        dict
            ``cmd_thrust`` (N), ``cmd_q`` (x, y, z, w), ``cmd_moment`` (zeros, N m), ``cmd_w`` (zeros,
            rad/s), ``cmd_motor_speeds`` and ``cmd_motor_thrusts`` (zeros), ``cmd_v`` (m/s, the flat
            output's), ``cmd_acc`` (m/s^2, the thrust vector per mass), ``flags`` (quadsym.Flags).
        """
        from quadsym.controller.conventions import euler_from_quaternion_xyzw, quaternion_xyzw
        from quadsym.controller.types import Setpoint, State

        euler = euler_from_quaternion_xyzw(state["q"])
        here = State(state["x"], state["v"], euler, state["w"])
        yaw = float(flat_output.get("yaw", 0.0))
        target = Setpoint(flat_output["x"], flat_output.get("x_dot", (0.0, 0.0, 0.0)),
                          flat_output.get("x_ddot", (0.0, 0.0, 0.0)), yaw)
        if self._t is None or t <= self._t:
            self.controller.reset(here, target)
            dt = self.period
        else:
            dt = min(float(t) - self._t, 1.0)
        self._t = float(t)
        cmd = self.controller.step(here, target, dt)
        from quadsym.controller.conventions import body_to_earth

        axis = np.array(body_to_earth(cmd.roll, cmd.pitch, cmd.yaw))[:, 2]
        mass = self.controller.parameters["m"]
        return {"cmd_thrust": float(cmd.thrust), "cmd_q": np.array(quaternion_xyzw(cmd.roll, cmd.pitch, cmd.yaw)),
                "cmd_moment": np.zeros(3), "cmd_w": np.zeros(3), "cmd_motor_speeds": np.zeros(4),
                "cmd_motor_thrusts": np.zeros(4), "cmd_v": np.asarray(target.velocity, dtype=float),
                "cmd_acc": cmd.thrust / mass * axis, "flags": cmd.flags}
