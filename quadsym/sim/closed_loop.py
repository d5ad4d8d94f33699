"""The closed loop as CasADi Functions: inner attitude loop + mixer at the plant rate,
outer position law at the controller rate with zero-order hold.

One *outer period* is a single SX Function: read the (possibly noisy or
dropped) position packet, run the outer law, hold its commands, then step
the inner loop and the plant ``inner_steps`` times. A whole run is that
Function iterated with ``mapaccum``; no Python loop touches the state.

Loop state s (31): plant state (16), attitude integrators (3, rad s), outer
integrator (3: rho = int r dt for backstepping, sigma = int e dt for the PID),
last received measurement (6: position m, velocity m/s), previous reference
position flown (3, m; held while a setpoint is outside the envelope).

Reference jumps and the PID. The PID equals the backstepping law only while
int r = e - e(0) + lambda (sigma - sigma(0)) holds (``quadsym.laws.pid``). A jump
of the reference (a new goal point) changes e but not int r, so after it the
two laws differ by K_i times the jump, which is what makes a PID overshoot
goal-point steps. With ``reference_jumps="compensate"`` (the default) the PID
removes jump/lambda from sigma, the same re-initialisation as at start-up,
and stays equal to the backstepping law to O(T^3) per period (the jump is what
xi_d(k) - xi_d(k-1) has beyond T xi_dot_d(k) - T^2/2 xi_ddot_d(k)); ``"ignore"`` is the PID
as printed, integrating e and nothing else.
Per-period inputs: reference (9: xi_d, xi_dot_d, xi_ddot_d), measurement
noise (6), packet dropped (1: 0 arrived, 1 lost, 2 position link down),
motors on (1), external force (3, N). Per-period output: the held
commands (5: phi_d, theta_d, psi_d, mu_d, w_d_dot). The plant is the
design's vehicle with the config's faults (``quadsym.sim.faults``); the laws
only ever see the design.
"""

import math
from functools import lru_cache

from quadsym.laws.attitude import attitude_pid, desired_body_rates
from quadsym.laws.mixer import exact_mixer, linear_mixer, torque_gains
from quadsym.laws.rotors import net_speed_increment
from quadsym.laws import equations as eq
from quadsym.laws.backend import casadi_ops
from quadsym.laws.backstepping import backstepping_function
from quadsym.common.errors import ParameterError
from quadsym.laws.attitude import attitude_gains
from quadsym.laws.pid import pid_function
from quadsym.sim.plant import STATE_SIZE, plant_step
from quadsym.laws.tracker_params import DEFAULT_FZ_MIN_RATIO, tracker_parameters
from quadsym.common.docs import shared_doc

__all__ = ["LOOP_STATE_SIZE", "REFERENCE_SIZE", "COMMAND_SIZE", "LoopConfig", "inner_law", "outer_law",
           "inner_parameters", "outer_parameters", "outer_update", "inner_update", "outer_period_function",
           "ATTITUDE_INTEGRAL_LIMIT", "GROUND_HEIGHT", "period_symbols", "period_measurement", "pid_vertical"]

#: Parameters of the loop's functions, documented alike (``quadsym.common.docs``).
LOOP_DOCS = {
    "cfg": """cfg : LoopConfig
    The loop: design, law, rates, limits.""",
    "cfg2": """cfg : LoopConfig
    The closed loop (design, law, rates, mixer, limits).""",
    "x": """x : casadi.SX (16)
    Plant state (``quadsym.sim.plant``).""",
    "point": """point : sequence of 3 floats, optional
    Hover position (m). Default (0, 0, 0.75).""",
}

LOOP_STATE_SIZE = STATE_SIZE + 3 + 3 + 6 + 3
REFERENCE_SIZE = 9
COMMAND_SIZE = 5

#: Height (m) up to which the vehicle counts as on the ground for the outer integrator: it holds while
#: the vehicle is this low and the thrust is not above its weight.
GROUND_HEIGHT = 0.01

#: Attitude integrators are clamped to this magnitude (rad s): anti-windup while on the ground
#: or saturated.
ATTITUDE_INTEGRAL_LIMIT = 0.5


class LoopConfig:
    """What the closed loop is made of (hashable, so Functions are built once per config).

    Parameters
    ----------
    design : Design
        Vehicle and per-axis design the laws are built from.
    controller : {"pid", "backstepping"}
        Outer law: the PID (26)-(38) with the z channel closed by the same PID,
        or the exact backstepping law (11), (17)-(20).
    rate : float
        Outer controller rate (Hz); the paper's motion capture runs at 100.
    inner_rate : float
        Plant and inner-loop rate (Hz), >= 500 and a whole multiple of ``rate``.
    mixer : {"exact", "linear"}
        "exact" inverts (39)-(40) for the commanded thrust and torques;
        "linear" is the paper's (43) (corrected) with (44)-(45).
    motor_lag : bool
        Simulate the vehicle's first-order motor lag.
    reference_jumps : {"compensate", "ignore"}
        PID only: how the integrator meets a reference jump (see above).
    tilt_limit : float or None
        Largest commanded roll and pitch (rad); default pi/6, the paper's
        Assumption 3 for the PID (Sec. 6). After the clip the thrust keeps
        the vertical force the law asked for (altitude before horizontal
        demand). While a command is clipped the outer integrator of that
        axis integrates only what moves the command off the limit (one-sided
        conditional integration: no wind-up, and it unwinds). None: no limit.
    faults : Faults, optional
        What the simulated vehicle has that the design does not know
        (``quadsym.sim.faults``): the plant is built with them, the controller
        never. Default none.
    max_setpoint_speed, max_setpoint_accel, max_setpoint_distance : float
        The setpoint envelope: a reference faster than this (m/s, default 10),
        accelerating harder (m/s^2, default 20, about 2 g) or farther from the
        measured position (m, default 5) is BAD_SETPOINT and not flown: the
        last valid reference position is held, at rest. A corrupted sample
        (a sign or unit error, -1000 m/s) then costs nothing; every scenario
        is well inside (the way-point step is 2.8 m, the paths <= 1 m/s).
    """

    def __init__(self, design, controller="pid", rate=100.0, inner_rate=500.0, mixer="exact", motor_lag=True,
                 tilt_limit=math.pi / 6, reference_jumps="compensate", faults=None, max_setpoint_speed=10.0,
                 max_setpoint_accel=20.0, max_setpoint_distance=5.0):
        from quadsym.sim.faults import NO_FAULTS, Faults
        from quadsym.design.params import Design
        from quadsym.common.checks import positive as _positive

        if not isinstance(design, Design):
            raise ParameterError("design", design, "a quadsym.Design (e.g. quadsym.preset('ardrone2'))")

        if controller not in ("pid", "backstepping"):
            raise ParameterError("controller", controller, "'pid' or 'backstepping'")
        if mixer not in ("exact", "linear"):
            raise ParameterError("mixer", mixer, "'exact' or 'linear'")
        rate = _positive("rate", rate, "Hz")
        inner_rate = _positive("inner_rate", inner_rate, "Hz")
        if inner_rate < 500.0:
            raise ParameterError("inner_rate", inner_rate, "at least 500 Hz")
        steps = inner_rate / rate
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ParameterError("rate", rate, f"a divisor of the inner rate {inner_rate:g} Hz")
        if steps > 500:  # each outer period is unrolled into the SX graph
            raise ParameterError("rate", rate, f"at least {inner_rate / 500:g} Hz (500 inner steps per period)")
        v = design.vehicle
        if v.max_rotor_speed <= v.hover_rotor_speed:
            raise ParameterError("max_rotor_speed", v.max_rotor_speed,
                                 f"above the hover speed {v.hover_rotor_speed:.6g} rad/s (the vehicle cannot hover)")
        self.design = design
        self.controller = controller
        self.rate = rate
        self.inner_rate = inner_rate
        self.inner_steps = int(round(steps))
        self.mixer = mixer
        self.motor_lag = bool(motor_lag)
        if tilt_limit is not None:
            tilt_limit = _positive("tilt_limit", tilt_limit, "rad")
            if tilt_limit >= math.pi / 2:
                raise ParameterError("tilt_limit", tilt_limit, "below pi/2 rad")
        self.tilt_limit = tilt_limit
        if reference_jumps not in ("compensate", "ignore"):
            raise ParameterError("reference_jumps", reference_jumps, "'compensate' or 'ignore'")
        self.reference_jumps = reference_jumps
        faults = NO_FAULTS if faults is None else faults
        if not isinstance(faults, Faults):
            raise ParameterError("faults", faults, "a quadsym.sim.faults.Faults or None")
        self.faults = faults
        self.max_setpoint_speed = _positive("max_setpoint_speed", max_setpoint_speed, "m/s")
        self.max_setpoint_accel = _positive("max_setpoint_accel", max_setpoint_accel, "m/s^2")
        self.max_setpoint_distance = _positive("max_setpoint_distance", max_setpoint_distance, "m")

    @property
    def plant_vehicle(self):
        """The simulated vehicle: the design's, with the mass fault if any."""
        return self.faults.plant_vehicle(self.design.vehicle)

    def _key(self):
        return (self.design, self.controller, self.rate, self.inner_rate, self.mixer, self.motor_lag, self.tilt_limit,
                self.reference_jumps, self.faults, self.max_setpoint_speed, self.max_setpoint_accel,
                self.max_setpoint_distance)

    def __hash__(self):
        return hash(self._key())

    def __eq__(self, other):
        return isinstance(other, LoopConfig) and self._key() == other._key()

    def __repr__(self):
        return (f"LoopConfig({self.design.name}, {self.controller}, rate={self.rate:g} Hz, "
                f"inner={self.inner_rate:g} Hz, mixer={self.mixer}, motor_lag={self.motor_lag}, "
                f"tilt_limit={self.tilt_limit}, reference_jumps={self.reference_jumps}"
                + (f", faults={self.faults}" if self.faults.any else "") + ")")


@shared_doc(**LOOP_DOCS)
def inner_parameters(cfg):
    """Numeric parameters of :func:`inner_law` for ``cfg``'s design.

    {{Parameters: cfg}}

    Returns
    -------
    dict
        Attitude gains ``att_p``, ``att_i``, ``att_d`` (lists of 3), ``arm`` (m),
        ``thrust_factor`` (N s^2), ``drag_factor`` (N m s^2), ``mass`` (kg),
        ``omega_h`` (rad/s).
    """
    v = cfg.design.vehicle
    gains = attitude_gains(cfg.design)
    return {"att_p": gains["p"], "att_i": gains["i"], "att_d": gains["d"], "arm": v.arm_length,
            "thrust_factor": v.thrust_factor, "drag_factor": v.drag_factor, "mass": v.mass,
            "omega_h": v.hover_rotor_speed}


@shared_doc(**LOOP_DOCS)
def outer_parameters(cfg):
    """Numeric parameters of :func:`outer_law` for ``cfg``'s design and limits.

    {{Parameters: cfg}}

    Returns
    -------
    dict
        The law's gains (``quadsym.laws.tracker_params``; ``ki`` (kg/s^2) for both laws,
        it bounds the integrator), ``lam`` (1/s, per axis), ``tilt`` (rad; inf without a
        limit), ``thrust_min`` and ``thrust_max`` (N), the setpoint envelope ``max_speed``
        (m/s), ``max_accel`` (m/s^2), ``max_distance`` (m).
    """
    from quadsym.design.gains import design_gains

    law = tracker_parameters(cfg.design, cfg.controller)
    lam = [ax.lam for ax in cfg.design.axes.values()]
    tilt = cfg.tilt_limit if cfg.tilt_limit is not None else math.inf
    v = cfg.design.vehicle
    return {"ki": design_gains(cfg.design).vector("ki"), **law, "lam": lam, "tilt": tilt,
            "thrust_min": DEFAULT_FZ_MIN_RATIO * v.mass * v.gravity,
            "thrust_max": 4 * v.thrust_factor * v.max_rotor_speed**2, "max_speed": cfg.max_setpoint_speed,
            "max_accel": cfg.max_setpoint_accel, "max_distance": cfg.max_setpoint_distance}


@shared_doc(**LOOP_DOCS)
def inner_law(cfg, x, att_int, cmd, params=None):
    """Inner attitude PID (41)-(42) and the mixer: rotor-speed commands and the integrators' derivative.

    {{Parameters: cfg, x}}
    att_int : casadi.SX (3)
        Attitude integrators (rad s).
    cmd : casadi.SX (5)
        phi_d, theta_d, psi_d (rad), mu_d (N), w_d_dot (m/s^2).
    params : dict, optional
        :func:`inner_parameters`, as numbers (default, baked in) or CasADi symbols (run-time gains).

    Returns
    -------
    (omega_cmd, att_rate)
        Rotor-speed commands (rad/s, before saturation) and d/dt of the integrators (rad).
    """
    import casadi as ca

    ops = casadi_ops()
    q = inner_parameters(cfg) if params is None else params
    phi_d, theta_d, psi_d, mu_d, w_d_dot = (cmd[k] for k in range(5))
    eta = x[6:9]
    w = x[9:12]
    # the commands are held between outer updates, so their rates are zero: (42) gives w_d = 0
    rates_d = desired_body_rates(ops, phi_d, theta_d, ca.SX.zeros(3))
    increments, error = attitude_pid(ops, [phi_d, theta_d, psi_d], eta, rates_d, w, att_int,
                                     _items(q["att_p"]), _items(q["att_i"]), _items(q["att_d"]))
    omega_h = q["omega_h"]
    if cfg.mixer == "exact":
        gains = torque_gains(q["arm"], q["thrust_factor"], q["drag_factor"], omega_h)
        tau = ca.vertcat(*[gains[j] * increments[j] for j in range(3)])
        squares = exact_mixer(ops, mu_d, tau, q["arm"], q["thrust_factor"], q["drag_factor"])
        omega_cmd = ca.sqrt(ca.fmax(squares, 0))
    else:
        d_net = net_speed_increment(q["mass"], q["thrust_factor"], omega_h, w_d_dot)  # (45)
        omega_cmd = linear_mixer(ops, omega_h, d_net, increments[0], increments[1], increments[2])  # (43)
    return omega_cmd, error


def _items(vector):
    """A per-axis parameter as a list of 3 (numbers stay numbers, a CasADi vector is split)."""
    if hasattr(vector, "nnz"):
        import casadi as ca

        return ca.vertsplit(vector)
    return list(vector)


@shared_doc(**LOOP_DOCS)
def outer_law(cfg, measured, ref, integ, params=None, psi_d=0):
    """The outer position law with the tilt limit: commands, the integrator's rate and the hold mask.

    {{Parameters: cfg}}
    measured : casadi.SX (6)
        Position (m) and velocity (m/s) the law sees.
    ref : casadi.SX (9)
        xi_d, xi_dot_d, xi_ddot_d.
    integ : casadi.SX (3)
        rho (backstepping) or sigma (PID).
    params : dict, optional
        :func:`outer_parameters`, as numbers (default) or CasADi symbols.
    psi_d : casadi.SX or float, optional
        Desired yaw (rad), default 0: both laws rotate by it, (17)-(18) and (22)-(23) (ERRATA 5, 6);
        it is the command's yaw.

    Returns
    -------
    (cmd, integ_rate, hold)
        The 5 commands, d/dt of the integrator, and 1/0 per axis: 0 while its command (tilt, thrust) is
        clipped.
    """
    law = _outer_law(cfg, measured, ref, integ, params, psi_d=psi_d)
    return law["cmd"], law["rate"], law["unclipped"]


def _outer_law(cfg, measured, ref, integ, params=None, psi_d=0):
    """:func:`outer_law` with what the anti-windup needs: a dict of ``cmd``, ``rate``, ``unclipped`` and
    ``allowed`` (1 per axis where integrating moves the command away from the limit it is on, or where it is on
    none: one-sided conditional integration)."""
    import casadi as ca

    q = outer_parameters(cfg) if params is None else params
    xi_d, xi_dot_d, xi_ddot_d = ref[0:3], ref[3:6], ref[6:9]
    if cfg.controller == "backstepping":
        law = {k: q[k] for k in ("m", "g", "lam", "kr", "ki", "fz_min")}
        out = backstepping_function()(xi=measured[0:3], xi_dot=measured[3:6], xi_d=xi_d, xi_dot_d=xi_dot_d,
                                      xi_ddot_d=xi_ddot_d, rho=integ, psi_d=psi_d, **law)
        rate_of_integral = out["rho_dot"]
    else:
        law = {k: q[k] for k in ("m", "g", "p", "i", "d")}
        out = pid_function("pid")(xi=measured[0:3], xi_dot=measured[3:6], xi_d=xi_d, xi_dot_d=xi_dot_d,
                                  xi_ddot_d=xi_ddot_d, sigma=integ, psi=psi_d, **law)
        rate_of_integral = out["sigma_dot"]
        # DEPARTURE from (22)-(23): the attitude that realises the PID's a_x, a_y (pid_flown_attitude)
        out = dict(out)
        out["phi_d"], out["theta_d"] = eq.pid_flown_attitude(casadi_ops(), ca.vertsplit(out["acc_cmd"]), psi_d,
                                                             pid_vertical(q, xi_ddot_d[2]))
    phi_d, theta_d = out["phi_d"], out["theta_d"]
    hold = ca.SX.ones(3)
    if cfg.tilt_limit is not None:
        limit = q["tilt"]
        # psi_d = 0: theta_d drives x, phi_d drives y; hold an axis' integrator while its command is clipped
        hold = ca.vertcat(ca.fabs(theta_d) <= limit, ca.fabs(phi_d) <= limit, 1)
        if not (isinstance(psi_d, (int, float)) and psi_d == 0):  # issue #12: yaw (additive)
            hold = _yawed_tilt_hold(ca, ca.fabs(theta_d) <= limit, ca.fabs(phi_d) <= limit, psi_d)
        phi_d = ca.fmin(ca.fmax(phi_d, -limit), limit)
        theta_d = ca.fmin(ca.fmax(theta_d, -limit), limit)
    # altitude before horizontal demand: the thrust that keeps the vertical force the law asked for at the
    # (clipped) attitude, mu = f_z / (cos phi_d cos theta_d); then the thrust limits
    mu_d = out["mu_d"]
    tilted = ca.cos(phi_d) * ca.cos(theta_d)
    if cfg.controller == "backstepping":
        # where no angle is clipped this is |F_d| of (19) itself; a clipped angle would otherwise turn the
        # horizontal demand the tilt cannot realise into a climb (|F_d| > f_z / (cos phi cos theta))
        fz = ca.fmax(out["F_d"][2], q["fz_min"])
        unclipped = ca.logic_and(out["phi_d"] == phi_d, out["theta_d"] == theta_d)
        mu = ca.if_else(unclipped, mu_d, fz / tilted)
    else:
        # DEPARTURE from (24): the PID's thrust is tilt-compensated, mu_d = m (g + a_z) / (cos phi_d cos theta_d).
        # (24) sets mu_d = m (g + a_z) from the small-angle (22)-(23), where cos phi cos theta = 1; at a tilt
        # the vertical component of the thrust is mu cos phi cos theta (the (3,3) entry of R^T in (6)), so the
        # vertical acceleration the PID asks for, a_z = mu cos phi cos theta / m - g, needs
        # mu = m (g + a_z) / (cos phi cos theta). Without it z sags by m g (1 - cos phi cos theta) at every tilt.
        # The symbolic PID = backstepping derivation keeps (24) (quadsym.laws.pid, derivations/pid.py).
        mu = mu_d / tilted
    # thrust limits: at least a tenth of hover thrust (f_z <= 0 never reaches the mixer), at most
    # what the rotors give; the altitude integrator holds while the thrust is clipped
    clipped = ca.fmin(ca.fmax(mu, q["thrust_min"]), q["thrust_max"])
    hold = ca.vertcat(hold[0], hold[1], hold[2] * (clipped == mu))
    w_d_dot = out["w_d_dot"] + (clipped - mu_d) / q["m"]
    cmd = ca.vertcat(phi_d, theta_d, psi_d, clipped, w_d_dot)
    # one-sided conditional integration: on a limit, integrate only what moves the command off it. theta_d
    # grows with the x integrator, phi_d falls with the y one (psi_d = 0: phi_d = atan2(-f_y cos theta, f_z),
    # for the PID atan2(-a_y cos theta, v) of pid_flown_attitude), the thrust grows with the z one; the exact
    # law's f_z floor is a lower limit too. The integrator is rho = int r dt of (10), the backstepping law's own
    # and the PID's rho = e + lam sigma (quadsym.laws.pid), so the rule is on the sign of r = e_dot + lam e
    # for both laws: the PID stays the backstepping law through the limits
    r = rate_of_integral
    if cfg.controller != "backstepping":
        e_dot = xi_dot_d - measured[3:6]
        lam = q["lam"] if hasattr(q["lam"], "nnz") else ca.DM(q["lam"])
        r = e_dot + lam * (xi_d - measured[0:3])
    allowed = [1, 1, 1]
    if cfg.tilt_limit is not None:
        theta_raw, phi_raw = out["theta_d"], out["phi_d"]
        allowed[0] = 1 - ca.logic_or(ca.logic_and(theta_raw > q["tilt"], r[0] > 0),
                                     ca.logic_and(theta_raw < -q["tilt"], r[0] < 0))
        allowed[1] = 1 - ca.logic_or(ca.logic_and(phi_raw > q["tilt"], r[1] < 0),
                                     ca.logic_and(phi_raw < -q["tilt"], r[1] > 0))
    low = mu < q["thrust_min"]
    if cfg.controller == "backstepping":
        low = ca.logic_or(low, out["F_d"][2] < q["fz_min"])
    if not (isinstance(psi_d, (int, float)) and psi_d == 0):
        # yawed (issue #12): theta_d and phi_d each take both Earth axes; the one-sided rule above is written
        # in the unyawed frame, so here an axis feeding a clipped angle holds (two-sided, as before)
        allowed[0], allowed[1] = hold[0], hold[1]
    allowed[2] = 1 - ca.logic_or(ca.logic_and(mu > q["thrust_max"], r[2] > 0), ca.logic_and(low, r[2] < 0))
    # held: the rate that keeps rho where it is, 0 for the backstepping law; for the PID sigma_dot = -e_dot / lam
    # (rho_dot = e_dot + lam sigma_dot = 0). Holding sigma instead would let rho = e + lam sigma follow the error
    # while the command is clipped, and the PID, no longer the backstepping law there, fell into a growing
    # limit cycle on a trajectory that asks for more than the tilt limit (tests/test_rotorpy.py)
    held = ca.SX.zeros(3) if cfg.controller == "backstepping" else -e_dot / lam
    fz_floor = out["fz_limited"] if cfg.controller == "backstepping" else 0
    return {"cmd": cmd, "rate": rate_of_integral, "unclipped": hold, "allowed": ca.vertcat(*allowed), "held": held,
            "fz_floor": fz_floor}


def pid_vertical(q, xi_ddot_dz):
    """The vertical specific force v the PID's attitude is realised at (:func:`quadsym.laws.equations.pid_flown_attitude`).

    v = g + xi_ddot_d,z, the reference's: what a tracking vehicle's vertical force per mass is whatever its
    mass; at least thrust_min / m, the least the thrust limits let the vehicle have (the vehicle cannot pull
    down).

    Parameters
    ----------
    q : dict
        Outer parameters (:func:`outer_parameters`, or the exported vector split): ``g``, ``m``,
        ``thrust_min``.
    xi_ddot_dz : casadi.SX
        The reference's vertical acceleration (m/s^2).

    Returns
    -------
    casadi.SX
        v (m/s^2), > 0.
    """
    import casadi as ca

    return ca.fmax(q["g"] + xi_ddot_dz, q["thrust_min"] / q["m"])


def _yawed_tilt_hold(ca, theta_ok, phi_ok, psi_d):
    """Hold mask (x, y, 1) at yaw psi_d: 0 for an Earth axis that feeds a clipped tilt command (it holds).

    theta_d takes x with cos psi_d and y with sin psi_d, phi_d x with sin and y with -cos (22)-(23);
    a weight below 1e-9 (cos(pi/2) in floating point) counts as none, so at psi_d = 0 this is the
    unyawed mask (theta_d holds x, phi_d holds y) and at pi/2 the exchanged one.
    """
    c, s = ca.fabs(ca.cos(psi_d)) < 1e-9, ca.fabs(ca.sin(psi_d)) < 1e-9
    hold_x = ca.logic_and(ca.logic_or(theta_ok, c), ca.logic_or(phi_ok, s))
    hold_y = ca.logic_and(ca.logic_or(theta_ok, s), ca.logic_or(phi_ok, c))
    return ca.vertcat(hold_x, hold_y, 1)


@shared_doc(**LOOP_DOCS)
def outer_update(cfg, measured, ref, integ, previous_ref, params=None, active=1, psi_d=0):
    """One outer-law update: held commands and the integrator after one period.

    The setpoint envelope (speed, acceleration and distance from the vehicle
    within ``max_speed``, ``max_accel``, ``max_distance``; else the previous
    reference position is held, at rest); one-sided conditional integration
    (not while ``active`` is 0, nor on the ground with the thrust not above
    the weight, nor where integrating would push a clipped command further
    into its limit); for the PID with ``reference_jumps="compensate"`` the
    re-initialisation by -jump/lambda; the integrator's force bounded by the
    limits.

    {{Parameters: cfg}}
    measured : casadi.SX (6)
        Position (m) and velocity (m/s) the law sees.
    ref : casadi.SX (9)
        xi_d (m), xi_dot_d (m/s), xi_ddot_d (m/s^2).
    integ : casadi.SX (3)
        The outer integrator: rho (m, backstepping) or sigma (m s, PID).
    previous_ref : casadi.SX (3)
        The previous period's reference position (m), to detect jumps.
    params : dict, optional
        :func:`outer_parameters` as numbers (default) or CasADi symbols, plus ``period`` (s).
    active : casadi.SX or int
        1 while flying; 0 holds the integrator.
    psi_d : casadi.SX or float, optional
        Desired yaw (rad), default 0 (see :func:`outer_law`).

    Returns
    -------
    (cmd, integ_next, hold, flown)
        The 5 held commands, the integrator after one period, the per-axis mask (0 where the command is
        clipped), and ``flown``: ``reference`` the reference position flown (m; the previous one if the
        setpoint was outside the envelope), ``bad_setpoint`` 1 if it was, ``fz_floor`` 1 where the
        backstepping law raised f_z to its floor (0 for the PID).
    """
    import casadi as ca

    q = outer_parameters(cfg) if params is None else params
    period = 1.0 / cfg.rate if params is None else q["period"]
    lam = q["lam"] if hasattr(q["lam"], "nnz") else ca.DM(q["lam"])
    # the setpoint envelope: a reference too fast, accelerating too hard or too far from the vehicle (or not a
    # number) is not flown; the last valid position is held, at rest
    valid = ca.logic_and(ca.logic_and(ca.norm_2(ref[3:6]) <= q["max_speed"], ca.norm_2(ref[6:9]) <= q["max_accel"]),
                         ca.norm_2(ref[0:3] - measured[0:3]) <= q["max_distance"])
    ref = ca.if_else(valid, ref, ca.vertcat(previous_ref, ca.SX.zeros(6)))
    law = _outer_law(cfg, measured, ref, integ, q, psi_d=psi_d)
    cmd, rate_of_integral, hold = law["cmd"], law["rate"], law["unclipped"]
    # on the ground (at most GROUND_HEIGHT up, thrust not above the weight) the ground, not the law, holds
    # the vehicle: the integrators would only wind up against it. The ground is a lower limit of z: the z
    # integrator may still integrate up (towards lift-off; frozen it could hold a vehicle down for good)
    grounded = ca.logic_and(measured[2] <= GROUND_HEIGHT, cmd[3] <= q["m"] * q["g"])
    up = rate_of_integral[2] > 0
    airborne = ca.vertcat(1 - grounded, 1 - grounded, 1 - grounded * (1 - up))
    # on a limit the integrator holds rho (law["held"]); on the ground it is frozen
    rate = law["allowed"] * rate_of_integral + (1 - law["allowed"]) * law["held"]
    integ_next = integ + active * period * airborne * rate
    if cfg.controller == "pid" and cfg.reference_jumps == "compensate":
        # the part of the reference's step that its velocity and acceleration do not explain: on a smooth
        # path xi_d(k-1) = xi_d(k) - T xi_dot_d(k) + T^2/2 xi_ddot_d(k) - O(T^3), so this is zero to O(T^3)
        # (without the T^2 term it is off by T^2 xi_ddot_d / 2 every period and sigma drifts)
        jump = ref[0:3] - previous_ref - period * ref[3:6] + period**2 / 2 * ref[6:9]
        integ_next = integ_next - jump / lam
    integ_next = _bounded_integrator(cfg, integ_next, ref[0:3] - measured[0:3], q, lam, active * (1 - grounded))
    return cmd, integ_next, hold, {"reference": ref[0:3], "bad_setpoint": 1 - valid, "fz_floor": law["fz_floor"]}


def _bounded_integrator(cfg, integ, e, q, lam, active):
    """The integrator with its force kept within what the limits let the vehicle use (while ``active``).

    The integral's share of F_d (11) is K_i rho; for the PID, rho = e + lambda sigma (``quadsym.laws.pid``),
    so sigma is bounded by (bound/K_i - e)/lambda. Horizontally at most m g tan(tilt) (the horizontal force
    of hover thrust at the tilt limit), vertically from thrust_min - m g to thrust_max - m g: beyond those
    the integral only stores what the vehicle cannot do, which it later has to unwind. Not active (disarmed,
    on the ground) the integrator is left as it is, bit for bit.
    """
    import casadi as ca

    m, g = q["m"], q["g"]
    ki = q["ki"] if hasattr(q["ki"], "nnz") else ca.DM(q["ki"])
    horizontal = m * g * ca.tan(q["tilt"]) if cfg.tilt_limit is not None else ca.inf
    upper = ca.vertcat(horizontal, horizontal, q["thrust_max"] - m * g) / ki
    lower = ca.vertcat(-horizontal, -horizontal, q["thrust_min"] - m * g) / ki
    if cfg.controller == "pid":
        upper, lower = (upper - e) / lam, (lower - e) / lam
    on = active > 0
    upper = ca.vertcat(*[ca.if_else(on, upper[k], ca.inf) for k in range(3)])
    lower = ca.vertcat(*[ca.if_else(on, lower[k], -ca.inf) for k in range(3)])
    return ca.fmin(ca.fmax(integ, lower), upper)


@shared_doc(**LOOP_DOCS)
def inner_update(cfg, x, att, cmd, params=None, active=1):
    """One inner-loop step: rotor-speed commands (unsaturated) and the attitude integrators after it.

    {{Parameters: cfg, x}}
    att : casadi.SX (3)
        Attitude integrators (rad s).
    cmd : casadi.SX (5)
        Held outer commands: phi_d, theta_d, psi_d (rad), mu_d (N), w_d_dot (m/s^2).
    params : dict, optional
        :func:`inner_parameters` as numbers (default) or CasADi symbols, plus ``dt`` (s).
    active : casadi.SX or int
        1 while flying; 0 holds the integrators (disarmed, on the ground).

    Returns
    -------
    (omega_cmd, att_next)
        Rotor-speed commands (rad/s, unsaturated) and the clamped integrators after ``dt`` (rad s).
    """
    import casadi as ca

    dt = 1.0 / cfg.inner_rate if params is None else params["dt"]
    limit = ATTITUDE_INTEGRAL_LIMIT if params is None else params["att_limit"]
    omega_cmd, att_rate = inner_law(cfg, x, att, cmd, params)
    # conditional integration: only while flying; clamped (anti-windup)
    att_next = ca.fmin(ca.fmax(att + active * dt * att_rate, -limit), limit)
    return omega_cmd, att_next


def period_symbols():
    """The inputs of one outer period as CasADi symbols: s, ref, noise, dropped, motors_on, force.

    Returns
    -------
    tuple of casadi.SX
        Loop state (31), reference (9), noise (6), dropped, motors_on, force (3).
    """
    import casadi as ca

    return (ca.SX.sym("s", LOOP_STATE_SIZE), ca.SX.sym("ref", REFERENCE_SIZE), ca.SX.sym("noise", 6),
            ca.SX.sym("dropped"), ca.SX.sym("motors_on"), ca.SX.sym("force", 3))


def period_measurement(s, noise, dropped, period, outage):
    """What the outer law sees in a period: the fresh sample, the held one, or (link down) dead reckoning.

    Parameters
    ----------
    s : casadi.SX (31)
        The loop state.
    noise : casadi.SX (6)
        Measurement noise (m, m/s).
    dropped : casadi.SX
        0 fresh, 1 the packet lost (the last one held), 2 the link down.
    period : float
        Outer period T (s).
    outage : bool
        Build the link-down branch: x, y dead-reckoned from the last estimate with the onboard
        velocity (trapezoidal rule), z and the velocity from the vehicle's own sensors.

    Returns
    -------
    tuple of casadi.SX
        The plant state (16), attitude integrators (3), outer integrator (3), previous reference (3)
        and the measurement (6) of the loop state ``s``.
    """
    import casadi as ca

    x, att, integ, last, previous_ref = s[0:16], s[16:19], s[19:22], s[22:28], s[28:31]
    fresh = x[0:6] + noise
    measured = ca.if_else(dropped > 0.5, last, fresh)
    if outage:
        onboard = ca.vertcat(last[0:2] + period / 2 * (last[3:5] + fresh[3:5]), fresh[2:6])
        measured = ca.if_else(dropped > 1.5, onboard, measured)
    return x, att, integ, previous_ref, measured


@lru_cache(maxsize=None)
@shared_doc(**LOOP_DOCS)
def outer_period_function(cfg):
    """CasADi Function ``(s, ref, noise, dropped, motors_on, force) -> (s_next, command)`` for one outer period.

    {{Parameters: cfg}}

    Returns
    -------
    casadi.Function
        Inputs: loop state (31), reference (9), measurement noise (6: m, m/s),
        ``dropped`` (0: the packet arrived; 1: it was lost, the last position
        and velocity are reused; 2: the position link is down, altitude and
        velocity come from the vehicle's own sensors and x, y are dead-reckoned
        from the last estimate, see ``quadsym.sim.faults``; only with an outage among
        the faults), motors on (0/1) and an external force on the body held over
        the period (3, N, Earth frame; used only with a gust among the faults).
    """
    import casadi as ca

    s, ref, noise, dropped, motors_on, force = period_symbols()
    x, att, integ, previous_ref, measured = period_measurement(s, noise, dropped, 1.0 / cfg.rate,
                                                               cfg.faults.position_outage is not None)
    cmd, integ_next, _, flown = outer_update(cfg, measured, ref, integ, previous_ref, active=motors_on)
    # the force input is always there; the plant only uses it when the faults have a gust (else it is 0)
    pushed = cfg.faults.gust is not None
    step = plant_step(cfg.plant_vehicle, 1.0 / cfg.inner_rate, cfg.motor_lag, cfg.faults.rotor_efficiency,
                      external_force=pushed)
    for _ in range(cfg.inner_steps):
        omega_cmd, att = inner_update(cfg, x, att, cmd, active=motors_on)
        x = step(x, motors_on * omega_cmd, force) if pushed else step(x, motors_on * omega_cmd)
    s_next = ca.vertcat(x, att, integ_next, measured, flown["reference"])
    return ca.Function("quadsym_outer_period", [s, ref, noise, dropped, motors_on, force], [s_next, cmd],
                       ["s", "ref", "noise", "dropped", "motors_on", "force"], ["s_next", "command"], {"cse": True})
