"""Missions flown through a parametric inner model: the outer law on a point mass with an attitude model.

A vehicle that flies its own inner loop is, for the outer law, a point mass
whose attitude and thrust follow their set-points through the identified
channels (``quadsym.design.inner``): roll phi_d -> phi, pitch theta_d ->
theta, thrust mu_d -> mu, each G(s) = rational part x exp(-delay s). The
translation is the model's eq. (5) with those angles (psi = 0):
xi_ddot = R(phi, theta, 0)^T [0, 0, mu] / m - g e_z.

The outer law is quadsym's own (``quadsym.sim.closed_loop.outer_update``: the
PID or backstepping Function, the tilt and thrust limits, conditional
integration, the reference-jump compensation), evaluated at the controller
rate and held; the channels are stepped at the inner rate, their rational
part discretised exactly for the held input (zero-order hold, ``scipy``'s
matrix exponential) and the delay a whole number of inner steps (rounded to
the nearest). Translation is integrated with the trapezoidal rule over each
step. The ground stops the fall: below z = 0 the vehicle rests (z = 0, v = 0).

:func:`simulate_inner` flies the same mission as
:func:`quadsym.missions.mission.simulate` (take-off, hover, track, land, the
flight-mode machine of Fig. 7), reusing its schedule and log; the result's
state has the 6-DOF layout: position, velocity, Euler angles (psi = 0),
their rates (finite differences), and equal rotor speeds sqrt(mu / (4 t))
that give the thrust (so the thrust is what the analysis reads back).
:func:`run_inner_loop` iterates the loop from hover for a reference
sequence, as ``quadsym.sim.run_loop.run_loop`` does for the 6-DOF loop.
"""

import math
import time

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.sim.closed_loop import LOOP_STATE_SIZE, LoopConfig
from quadsym.sim.plant import STATE_SIZE

__all__ = ["InnerVehicle", "run_inner_loop", "simulate_inner"]

_CHANNELS = ("roll", "pitch", "thrust")


class _Channel:
    """One channel discretised at ``dt``: x' = Ad x + Bd u(k - n), y = C x + D u(k - n)."""

    def __init__(self, model, dt):
        from scipy.linalg import expm

        num, den = model.lag_coefficients
        den = np.asarray(den, dtype=float)
        num = np.asarray(num, dtype=float) / den[0]
        den = den / den[0]
        n = den.size - 1
        self.n = n
        self.steps = int(round(model.delay / dt))
        if n == 0:
            self.ad = np.zeros((0, 0))
            self.bd = np.zeros(0)
            self.c = np.zeros(0)
            self.d = float(num[-1])
        else:  # controllable canonical form of num / den (num of lower degree: a lag, no zeros)
            a = np.zeros((n, n))
            a[0, :] = -den[1:]
            a[1:, :-1] = np.eye(n - 1)
            b = np.zeros(n)
            b[0] = 1.0
            c = np.zeros(n)
            c[n - num.size:] = num
            block = np.zeros((n + 1, n + 1))
            block[:n, :n] = a * dt
            block[:n, n] = b * dt
            e = expm(block)
            self.ad, self.bd, self.c, self.d = e[:n, :n], e[:n, n], c, 0.0
            self._a, self._b = a, b
        self.x = np.zeros(n)
        self.buffer = [0.0] * self.steps  # inputs not applied yet (the delay)
        self.applied = 0.0

    def settle(self, u):
        """Put the channel at rest with input ``u`` (its buffer full of ``u``)."""
        if self.n:
            self.x = np.linalg.solve(-self._a, self._b * u)
        self.buffer = [float(u)] * self.steps
        self.applied = float(u)

    def output(self):
        """The channel's output now (strictly proper: C x; without states, D times the applied input)."""
        return float(self.c @ self.x) if self.n else self.d * self.applied

    def step(self, u):
        """Advance one step with input ``u`` held (it reaches the channel after the delay)."""
        self.buffer.append(float(u))
        self.applied = self.buffer.pop(0)
        if self.n:
            self.x = self.ad @ self.x + self.bd * self.applied


class InnerVehicle:
    """The point-mass vehicle with the design's inner channels (see the module docstring).

    Parameters
    ----------
    design : Design
        A design whose inner model is first- or second-order.
    dt : float
        Inner step (s).

    Raises
    ------
    ParameterError
        If the design's inner model is builtin.
    """

    def __init__(self, design, dt):
        if design.inner.builtin:
            raise ParameterError("design.inner", design.inner.kind,
                                 "a first- or second-order model (the builtin one flies the 6-DOF plant)")
        self.design = design
        self.dt = float(dt)
        v = design.vehicle
        self.mass, self.gravity = v.mass, v.gravity
        inner = design.inner
        self.channels = {"roll": _Channel(inner.channel("y"), dt), "pitch": _Channel(inner.channel("x"), dt),
                         "thrust": _Channel(inner.channel("z"), dt)}
        self.position = np.zeros(3)
        self.velocity = np.zeros(3)
        self.angles = np.zeros(2)
        self.thrust = 0.0

    def hover(self, position):
        """Put the vehicle at rest at ``position`` (m), thrust m g, level.

        Parameters
        ----------
        position : sequence of 3 floats
            Where it hovers (m).
        """
        self.position = np.asarray(position, dtype=float).copy()
        self.velocity = np.zeros(3)
        for name, u in (("roll", 0.0), ("pitch", 0.0), ("thrust", self.mass * self.gravity)):
            self.channels[name].settle(u)
        self._read()

    def _read(self):
        self.angles = np.array([self.channels["roll"].output(), self.channels["pitch"].output()])
        self.thrust = max(self.channels["thrust"].output(), 0.0)  # rotors push, never pull

    def acceleration(self):
        """Eq. (5) with psi = 0: R(phi, theta, 0)^T [0, 0, mu] / m - g e_z.

        Returns
        -------
        numpy.ndarray, shape (3,)
            Earth-frame acceleration (m/s^2).
        """
        phi, theta = self.angles
        direction = np.array([math.cos(phi) * math.sin(theta), -math.sin(phi), math.cos(phi) * math.cos(theta)])
        return direction * self.thrust / self.mass - np.array([0.0, 0.0, self.gravity])

    def step(self, phi_d, theta_d, mu_d):
        """One inner step with the set-points held.

        Parameters
        ----------
        phi_d, theta_d : float
            Roll and pitch set-points (rad).
        mu_d : float
            Thrust set-point (N).
        """
        before = self.acceleration()
        self.channels["roll"].step(phi_d)
        self.channels["pitch"].step(theta_d)
        self.channels["thrust"].step(mu_d)
        self._read()
        after = self.acceleration()
        dt = self.dt
        self.position = self.position + dt * self.velocity + dt * dt / 6.0 * (2.0 * before + after)
        self.velocity = self.velocity + 0.5 * dt * (before + after)
        if self.position[2] < 0.0:  # on the ground: it rests
            self.position[2] = 0.0
            self.velocity[:] = 0.0

    def plant_state(self, previous_angles, period):
        """The 16-state layout of ``quadsym.sim.plant`` for logging.

        Parameters
        ----------
        previous_angles : numpy.ndarray, shape (2,)
            Roll and pitch one period ago (rad), for the rates.
        period : float
            That period (s).

        Returns
        -------
        numpy.ndarray, shape (16,)
            Position (m), velocity (m/s), Euler angles (rad), their rates (rad/s)
            and four equal rotor speeds (rad/s) that give the thrust.
        """
        x = np.zeros(STATE_SIZE)
        x[0:3] = self.position
        x[3:6] = self.velocity
        x[6:8] = self.angles
        x[9:11] = (self.angles - previous_angles) / period
        x[12:16] = math.sqrt(self.thrust / (4.0 * self.design.vehicle.thrust_factor))
        return x


def _outer_function(cfg):
    """The outer law's update (``outer_update``) as one CasADi Function of numbers."""
    import casadi as ca

    from quadsym.sim.closed_loop import outer_update

    measured = ca.SX.sym("measured", 6)
    ref = ca.SX.sym("ref", 9)
    integ = ca.SX.sym("integ", 3)
    previous = ca.SX.sym("previous_ref", 3)
    active = ca.SX.sym("active")
    cmd, integ_next, _, flown = outer_update(cfg, measured, ref, integ, previous, active=active)
    return ca.Function("quadsym_inner_mission_outer", [measured, ref, integ, previous, active],
                       [cmd, integ_next, flown["reference"]])


class _InnerLoop:
    """The outer law and the inner vehicle, one outer period at a time, with the loop state of ``run_loop``."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.period = 1.0 / cfg.rate
        self.vehicle = InnerVehicle(cfg.design, 1.0 / cfg.inner_rate)
        self.outer = _outer_function(cfg)

    def periods(self, s, refs, noise, dropped, motors):
        """Fly ``len(refs)`` periods from loop state ``s``: (states (n, 31), commands (n, 5))."""
        n = len(refs)
        states = np.zeros((n, LOOP_STATE_SIZE))
        commands = np.zeros((n, 5))
        integ, last, previous = s[19:22].copy(), s[22:28].copy(), s[28:31].copy()
        vehicle = self.vehicle
        for k in range(n):
            fresh = np.concatenate([vehicle.position, vehicle.velocity]) + noise[k]
            measured = last if dropped[k] > 0.5 else fresh
            cmd, integ_next, flown = self.outer(measured, refs[k], integ, previous, motors[k])
            cmd = np.asarray(cmd).ravel()
            integ = np.asarray(integ_next).ravel()
            angles_before = vehicle.angles.copy()
            for _ in range(self.cfg.inner_steps):
                vehicle.step(motors[k] * cmd[0], motors[k] * cmd[1], motors[k] * cmd[3])
            last, previous = measured, np.asarray(flown).ravel()  # the reference flown (the envelope may hold one)
            states[k, :STATE_SIZE] = vehicle.plant_state(angles_before, self.period)
            states[k, 19:22] = integ
            states[k, 22:28] = measured
            states[k, 28:31] = previous
            commands[k] = cmd
        return states, commands


def run_inner_loop(design, references, rate=100.0, controller="pid", start=(0.0, 0.0, 0.75), inner_rate=500.0,
                   tilt_limit=math.pi / 6, reference_jumps="compensate"):
    """Fly the outer law through the design's inner model from hover, for a reference sequence.

    Parameters
    ----------
    design : Design
        A design with a first- or second-order inner model.
    references : (K, 9) array
        Reference per period: xi_d (m), xi_dot_d (m/s), xi_ddot_d (m/s^2).
    rate : float, optional
        Controller rate (Hz). Default 100.
    controller : {"pid", "backstepping"}, optional
        The outer law. Default "pid".
    start : sequence of 3 floats, optional
        Hover position at the start (m). Default (0, 0, 0.75).
    inner_rate : float, optional
        Rate at which the channels are stepped (Hz), a whole multiple of ``rate``. Default 500.
    tilt_limit : float or None, optional
        Largest commanded roll and pitch (rad). Default pi/6.
    reference_jumps : {"compensate", "ignore"}, optional
        How the PID's integrator meets a reference jump (``quadsym.sim.closed_loop``).

    Returns
    -------
    (K, 3) array
        Position at the end of each period (m), as ``run_loop`` reports it.
    """
    cfg = LoopConfig(design, controller, rate, inner_rate=inner_rate, tilt_limit=tilt_limit,
                     reference_jumps=reference_jumps)
    loop = _InnerLoop(cfg)
    loop.vehicle.hover(start)
    references = np.asarray(references, dtype=float)
    n = len(references)
    s = np.zeros(LOOP_STATE_SIZE)
    s[0:3] = start
    s[22:25] = start
    s[28:31] = start
    lam = np.array([ax.lam for ax in design.axes.values()])
    if controller == "pid":  # the PID equals the backstepping law from this start (quadsym.laws.pid)
        s[19:22] = -(references[0, 0:3] - np.asarray(start)) / lam
    s[28:31] = references[0, 0:3]
    states, _ = loop.periods(s, references, np.zeros((n, 6)), np.zeros(n), np.ones(n))
    return states[:, 0:3]


def simulate_inner(design, scenario="figure8", controller="pid", rate=100.0, duration=None, noise_std=0.0,
                   drop_rate=0.0, seed=0, inner_rate=500.0, chunk=0.1, track_start=None, tilt_limit=math.pi / 6,
                   reference_jumps="compensate"):
    """Fly a scenario as :func:`quadsym.missions.mission.simulate` does, through the design's inner model.

    Parameters
    ----------
    design : Design
        A design with a first- or second-order inner model.
    scenario : str
        One of :data:`quadsym.sim.trajectories.SCENARIOS`.
    controller : {"pid", "backstepping"}
        The outer law.
    rate : float
        Outer controller rate (Hz).
    duration : float, optional
        Simulated time (s). Default: the whole mission.
    noise_std : float
        Standard deviation of the position noise (m), as in ``simulate``.
    drop_rate : float
        Probability that a position packet is lost (0 <= p < 1).
    seed : int
        Seed of the noise and packet-loss draws.
    inner_rate : float
        Rate at which the channels are stepped (Hz).
    chunk : float
        Interval at which the flight-mode machine is consulted (s).
    track_start : float, optional
        When the Track command is sent (s). Default
        :data:`quadsym.missions.mission.TRACK_START`.
    tilt_limit : float or None
        Largest commanded roll and pitch (rad).
    reference_jumps : {"compensate", "ignore"}
        How the PID's integrator meets a reference jump.

    Returns
    -------
    SimulationResult
        The flight, sampled at the outer rate; ``config`` is the outer law's
        :class:`~quadsym.sim.closed_loop.LoopConfig` (its plant fields do not apply).

    Raises
    ------
    ParameterError
        A builtin inner model, or a bad option (as ``simulate``).
    """
    from quadsym.missions import mission as base

    if design.inner.builtin:
        raise ParameterError("design.inner", design.inner.kind,
                             "a first- or second-order model (the builtin one flies quadsym.missions.mission.simulate)")
    track_start = base.TRACK_START if track_start is None else track_start
    loop_options = dict(inner_rate=inner_rate, tilt_limit=tilt_limit, reference_jumps=reference_jumps)
    mission = base._set_up(design, scenario, controller, rate, duration, noise_std, drop_rate, seed, loop_options,
                           chunk, track_start, "python")
    loop = _InnerLoop(mission.cfg)
    loop.vehicle.position = mission.x0[0:3].copy()
    log = base._FlightLog(mission.x0)
    s = np.zeros(LOOP_STATE_SIZE)
    s[:STATE_SIZE] = mission.x0
    s[22:28] = mission.x0[0:6]
    s[28:31] = mission.x0[0:3]
    k = 0
    while k < mission.total:
        t = k * mission.period
        position, fresh = base._belief(s, mission.dropped[k])
        base._fsm_tick(mission, t, position, fresh)
        times = t + mission.period * np.arange(min(mission.periods_per_chunk, mission.total - k))
        refs, motors = mission.fsm.setpoints(times)
        if k == 0:
            base._start_integrator(mission, s, refs)
            log.integrator.append(s[None, 19:22].copy())
        logged, _ = mission.fsm.setpoints(times + mission.period)  # the reference at each state's time
        mode = mission.fsm.mode.name
        start = time.perf_counter()
        n = len(times)
        states, commands = loop.periods(s, refs, mission.noise[k:k + n], mission.dropped[k:k + n], motors)
        log.wall += time.perf_counter() - start
        log.append(mode, times, mission.period, states, commands, logged)
        s = states[-1].copy()
        k += n
    return log.result(mission)
