"""The simulated vehicle: full nonlinear 6-DOF rigid body driven by four rotor speeds.

State (16): position xi (m, Earth), velocity xi_dot (m/s, Earth), Euler angles
eta (rad), body rates w (rad/s), rotor speeds Omega (rad/s). Input: the four
rotor-speed commands. Thrust t Omega^2 and drag torque d Omega^2 per rotor
(39)-(40), Euler's equation (2, corrected), the kinematics (1, corrected)
and (5). Rotor commands are saturated to [0, Omega_max]; with a motor time
constant the speeds follow with a first-order lag, without one they jump.

A ground (z = 0) holds the vehicle when it is down, so that IDLE, take-off
and landing can be simulated: on z <= 0 a spring-damper with friction on the
horizontal velocity and rates acts inside the step, and after each step the
contact is made inelastic and impenetrable: z below 0 is set to 0 and a
downward velocity to 0 (the vehicle never sinks into the ground, and a
touchdown at speed v is the last sample with v before it). It never acts
above the ground.

Integration is fixed-step RK4, built symbolically so it can be code-generated.
"""

import math
from functools import lru_cache

from quadsym.laws import equations as eq
from quadsym.laws.rotors import rotor_wrench
from quadsym.laws.backend import casadi_ops

__all__ = ["rk4_with_ground", "STATE_SIZE", "state_slices", "plant_rhs", "plant_step", "hover_state"]

STATE_SIZE = 16
_SLICES = {"xi": slice(0, 3), "xi_dot": slice(3, 6), "eta": slice(6, 9), "w": slice(9, 12), "omega": slice(12, 16)}

# Ground contact: 5 Hz, damping 0.9 of critical, relative to the vehicle's own mass (and inertia).
_GROUND_HZ = 5.0
_GROUND_DAMPING = 0.9


def state_slices():
    """Where each part of the state vector sits.

    Returns
    -------
    dict
        Name (``xi``, ``xi_dot``, ``eta``, ``w``, ``omega``) -> slice of the 16-vector.
    """
    return dict(_SLICES)


def hover_state(vehicle, position=(0.0, 0.0, 0.75)):
    """The state of ``vehicle`` hovering at ``position``: level, still, rotors at Omega_h.

    Parameters
    ----------
    vehicle : Vehicle
        Its hover rotor speed Omega_h is used.
    position : tuple of 3 float, optional
        Where (m). Default (0, 0, 0.75), the paper's hover point.

    Returns
    -------
    numpy.ndarray
        The 16-state.
    """
    import numpy as np

    x = np.zeros(STATE_SIZE)
    x[_SLICES["xi"]] = position
    x[_SLICES["omega"]] = vehicle.hover_rotor_speed
    return x


def plant_rhs(ops, x, omega, vehicle, force=None):
    """Time derivative of the rigid-body state for actual rotor speeds (backend expressions).

    Parameters
    ----------
    ops : Ops
        The expression backend (``quadsym.laws.backend``).
    x : vector (12)
        Position (m), velocity (m/s), Euler angles (rad), body rates (rad/s).
    omega : vector (4)
        Rotor speeds (rad/s).
    vehicle : Vehicle
        Mass, arm, rotor factors, inertia.
    force : vector (3), optional
        External force on the body (N, Earth frame), e.g. a gust. Default none.

    Returns
    -------
    vector (12)
        The time derivative of ``x``; the rotor-speed derivative is not
        included (see :func:`plant_step`).
    """
    import math

    v = vehicle
    xi_dot = x[3:6]
    eta = [x[6], x[7], x[8]]
    w = x[9:12]
    mu, tau = rotor_wrench(ops, omega, v.arm_length, v.thrust_factor, v.drag_factor)
    acc = eq.earth_translational_dynamics(ops, eta, mu, v.mass, v.gravity)  # (5), (6)
    if force is not None:
        acc = acc + ops.column([force[0] / v.mass, force[1] / v.mass, force[2] / v.mass])
    eta_dot = eq.euler_rate_matrix_inverse(ops, eta[0], eta[1]) @ w  # (1)
    w_dot = eq.rotational_dynamics(ops, w, tau, v.inertia)  # (2)
    # ground: acts only below z = 0
    k = (2 * math.pi * _GROUND_HZ) ** 2
    c = 2 * _GROUND_DAMPING * 2 * math.pi * _GROUND_HZ
    below = ops.if_else(x[2] <= 0, 1, 0)
    normal = below * ops.fmax(-k * x[2] - c * xi_dot[2], 0)  # per unit mass (m/s^2)
    acc = acc + ops.column([-c * below * xi_dot[0], -c * below * xi_dot[1], normal])
    w_dot = w_dot - ops.column([c * below * w[k_] for k_ in range(3)])
    eta_dot = eta_dot - ops.column([c * below * eta[0], c * below * eta[1], 0])
    return ops.column([xi_dot[0], xi_dot[1], xi_dot[2], acc[0], acc[1], acc[2],
                       eta_dot[0], eta_dot[1], eta_dot[2], w_dot[0], w_dot[1], w_dot[2]])


def rk4_with_ground(f, x0, dt):
    """One RK4 step of ``x_dot = f(x)`` from ``x0``, then the inelastic, impenetrable ground.

    No z below 0 and no downward speed on it: the vehicle never sinks into the ground, and a
    touchdown stops it (``quadsym.sim.failures`` reports the speed it had).

    Parameters
    ----------
    f : callable
        The right-hand side, on CasADi SX (16-state layout).
    x0 : casadi.SX (16)
        The state at the start of the step.
    dt : float
        Step (s).

    Returns
    -------
    casadi.SX (16)
        The state after the step.
    """
    import casadi as ca

    k1 = f(x0)
    k2 = f(x0 + dt / 2 * k1)
    k3 = f(x0 + dt / 2 * k2)
    k4 = f(x0 + dt * k3)
    x1 = x0 + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    down = x1[2] <= 0
    return ca.vertcat(x1[0:2], ca.fmax(x1[2], 0), x1[3:5], ca.if_else(down, ca.fmax(x1[5], 0), x1[5]), x1[6:])


@lru_cache(maxsize=None)
def _plant_step(vehicle, dt, motor_lag, rotor_efficiency, external_force):
    import casadi as ca

    ops = casadi_ops()
    x = ca.SX.sym("x", STATE_SIZE)
    cmd = ca.SX.sym("omega_cmd", 4)
    force = ca.SX.sym("force", 3) if external_force else None
    v = vehicle
    target = ca.fmin(ca.fmax(cmd, 0), v.max_rotor_speed)
    tau_m = v.motor_time_constant if motor_lag else 0.0
    # a rotor at efficiency e makes e t Omega^2 and e d Omega^2: the wrench of speed sqrt(e) Omega
    lift = ca.DM([math.sqrt(e) for e in rotor_efficiency])

    def f(state):
        body = state[0:12]
        omega = state[12:16]
        rigid = plant_rhs(ops, body, omega * lift if rotor_efficiency != (1.0,) * 4 else omega, v, force)
        omega_dot = (target - omega) / tau_m if tau_m > 0 else ca.SX.zeros(4)
        return ca.vertcat(rigid, omega_dot)

    x1 = rk4_with_ground(f, x if tau_m > 0 else ca.vertcat(x[0:12], target), dt)
    if external_force:
        return ca.Function("quadsym_plant_step", [x, cmd, force], [x1], ["x", "omega_cmd", "force"], ["x_next"],
                           {"cse": True})
    return ca.Function("quadsym_plant_step", [x, cmd], [x1], ["x", "omega_cmd"], ["x_next"], {"cse": True})


def plant_step(vehicle, dt, motor_lag=True, rotor_efficiency=(1.0, 1.0, 1.0, 1.0), external_force=False):
    """CasADi Function ``(x, omega_cmd) -> x_next``: one RK4 step of length ``dt`` (s).

    Parameters
    ----------
    vehicle : Vehicle
        The simulated vehicle (mass, inertia, rotor factors, speed limit, motor lag).
    dt : float
        Step (s).
    motor_lag : bool, optional
        Use the vehicle's motor time constant (if it has one). Default True.
    rotor_efficiency : tuple of 4 float, optional
        Thrust (and drag-torque) fraction of each rotor (-); see ``quadsym.sim.faults``.
        Default all 1.
    external_force : bool, optional
        Add a third input ``force`` (3, N, Earth frame) held over the step:
        ``(x, omega_cmd, force) -> x_next``. Default False.

    Returns
    -------
    casadi.Function
        ``(x, omega_cmd) -> x_next`` (16, 4 rad/s -> 16), or with ``force`` as a third input.
    """
    eff = tuple(float(e) for e in rotor_efficiency)
    return _plant_step(vehicle, float(dt), bool(motor_lag), eff, bool(external_force))
