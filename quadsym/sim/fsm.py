"""The flight-mode state machine of the paper's experiments (Sec. 7.3, Fig. 7).

The AR.Drone flights are run by a finite-state machine that decides which
reference the outer (position) controller tracks::

    IDLE --TAKEOFF--> TAKEOFF --altitude reached--> HOVER --TRACK--> PATH_TRACK
                                                      ^                  |
                                                      +--path finished---+
    TAKEOFF, HOVER, PATH_TRACK --SAFE_LAND--> LAND_SAFE --landed--> IDLE
    TAKEOFF, HOVER, PATH_TRACK, LAND_SAFE --EMERGENCY_LAND--> LAND_EMERGENCY --landed--> IDLE

On top of the paper's machine, a robustness rule handles lost position data:
while flying (TAKEOFF, HOVER, PATH_TRACK), if no fresh position measurement
has arrived for longer than ``position_timeout`` the machine hovers at the
last position estimate, and if the data is still missing ``land_timeout``
later it lands safely.

The machine is plain, deterministic Python: it never reads a clock; every
method takes the time ``t`` (s) from the caller. It computes no control, only
the reference (:class:`Setpoint`) for the position controller.
"""

import enum
import math
from dataclasses import dataclass
from numbers import Real

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.common.checks import finite as _finite

__all__ = ["FlightMode", "Command", "FsmConfig", "Setpoint", "FlightModeMachine"]


class FlightMode(enum.Enum):
    """Flight modes of Fig. 7.

    Attributes
    ----------
    IDLE
        On the ground, motors off, receiving packets; at power-on and after landing.
    TAKEOFF
        Vertical climb to the hover height.
    HOVER
        Holding a hover point.
    PATH_TRACK
        Following a predetermined trajectory.
    LAND_SAFE
        Slow descent, then motors off.
    LAND_EMERGENCY
        Propellers stopped at once; the vehicle drops.
    """

    IDLE = "idle"
    TAKEOFF = "takeoff"
    HOVER = "hover"
    PATH_TRACK = "path_track"
    LAND_SAFE = "land_safe"
    LAND_EMERGENCY = "land_emergency"


class Command(enum.Enum):
    """External (operator) commands of Fig. 7."""

    TAKEOFF = "takeoff"
    TRACK = "track"
    SAFE_LAND = "safe_land"
    EMERGENCY_LAND = "emergency_land"


#: The modes in which the vehicle flies under position control (and the data-loss rule applies).
_FLYING = (FlightMode.TAKEOFF, FlightMode.HOVER, FlightMode.PATH_TRACK)

#: Which command is accepted in which mode, and the mode it leads to. TRACK additionally needs a
#: trajectory and fresh position data (see :meth:`FlightModeMachine.command`).
_COMMAND_TABLE = {
    (FlightMode.IDLE, Command.TAKEOFF): FlightMode.TAKEOFF,
    (FlightMode.HOVER, Command.TRACK): FlightMode.PATH_TRACK,
    (FlightMode.TAKEOFF, Command.SAFE_LAND): FlightMode.LAND_SAFE,
    (FlightMode.HOVER, Command.SAFE_LAND): FlightMode.LAND_SAFE,
    (FlightMode.PATH_TRACK, Command.SAFE_LAND): FlightMode.LAND_SAFE,
    (FlightMode.TAKEOFF, Command.EMERGENCY_LAND): FlightMode.LAND_EMERGENCY,
    (FlightMode.HOVER, Command.EMERGENCY_LAND): FlightMode.LAND_EMERGENCY,
    (FlightMode.PATH_TRACK, Command.EMERGENCY_LAND): FlightMode.LAND_EMERGENCY,
    (FlightMode.LAND_SAFE, Command.EMERGENCY_LAND): FlightMode.LAND_EMERGENCY,
}

_ZERO = (0.0, 0.0, 0.0)


def _positive(name, value, unit):
    """Return ``value`` as float if it is a finite real number > 0, else raise ParameterError."""
    allowed = f"a finite number > 0 ({unit})"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(name, value, allowed)
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ParameterError(name, value, allowed)
    return value


def _vector3(name, value, unit):
    """Return ``value`` as a tuple of three finite floats, else raise ParameterError."""
    allowed = f"three finite numbers ({unit})"
    try:
        items = tuple(value)
    except TypeError:
        raise ParameterError(name, value, allowed) from None
    if len(items) != 3:
        raise ParameterError(name, value, allowed)
    for item in items:
        if isinstance(item, bool) or not isinstance(item, Real) or not math.isfinite(float(item)):
            raise ParameterError(name, value, allowed)
    return tuple(float(item) for item in items)


def _trajectory_vector(name, value, unit):
    """A trajectory output as three floats: any array-like of exactly 3 numbers, e.g. shape (3,) or (1, 3)."""
    try:
        flat = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"three finite numbers ({unit})") from None
    return _vector3(name, flat.tolist(), unit)


def _ramp(elapsed, distance, speed, accel, stop):
    """Distance covered, speed and acceleration (m, m/s, m/s^2) of a ramp ``elapsed`` s after it began.

    The speed rises to ``speed`` at ``accel`` (at once if ``accel`` is inf); with ``stop`` it falls at
    ``accel`` to reach 0 at ``distance`` (a triangle if the distance is too short to reach ``speed``),
    without it the ramp arrives at ``distance`` at full speed. After ``distance``: held, speed 0.
    """
    if accel == math.inf:
        covered = speed * elapsed
        return (covered, speed, 0.0) if covered < distance else (distance, 0.0, 0.0)
    top = speed
    if stop and distance < speed * speed / accel:
        top = math.sqrt(accel * distance)  # triangle
    t_up = top / accel
    if elapsed < t_up:
        covered = 0.5 * accel * elapsed**2
        if covered < distance:
            return covered, accel * elapsed, accel
        return distance, 0.0, 0.0
    up = 0.5 * accel * t_up**2
    down = 0.5 * top * t_up if stop else 0.0
    t_cruise = max(distance - up - down, 0.0) / top
    if elapsed < t_up + t_cruise:
        return up + top * (elapsed - t_up), top, 0.0
    if stop:
        late = elapsed - t_up - t_cruise
        if late < t_up:
            return distance - 0.5 * accel * (t_up - late) ** 2, top - accel * late, -accel
    return distance, 0.0, 0.0


def _time(t):
    """Return the time ``t`` (s) as a float if finite, else raise ParameterError."""
    return _finite("t", t, "s")


@dataclass(frozen=True)
class FsmConfig:
    """Tuning of :class:`FlightModeMachine`.

    Parameters
    ----------
    hover_point : tuple of 3 float
        Hover point commanded after take-off (m, Earth frame x, y, z). The paper
        uses (0, 0, 0.75). Its z must exceed ``landed_altitude``.
    altitude_tolerance : float
        TAKEOFF switches to HOVER when ``|z - z_hover| < altitude_tolerance`` (m).
    climb_rate : float
        Speed of the take-off reference ramp (m/s).
    descent_rate : float
        Speed of the safe-landing reference ramp (m/s).
    landed_altitude : float
        The vehicle counts as on the ground when ``z <= landed_altitude`` (m).
        1 cm: the motors stop once the vehicle has touched down (cutting them
        higher drops it: from 0.1 m it meets the ground at 1.4 m/s).
    ramp_acceleration : float
        Acceleration of the take-off and landing ramps (m/s^2, or ``math.inf``
        for the ramps as first written: the speed jumps to the climb or descent
        rate). The take-off reference speeds up to ``climb_rate`` at this
        acceleration and slows down at it to stop at the hover height; the
        landing reference speeds up to ``descent_rate`` and keeps it down to
        the ground, so that the vehicle touches down at the descent rate. A
        speed step asks a loop with an integrator for a ramp it can only
        follow with a lag, which its integrator then overshoots.
    position_timeout : float
        Longest gap between fresh position measurements tolerated while flying
        before hovering at the last estimate (s).
    land_timeout : float
        Further time without fresh data, after the position-timeout hover began,
        before landing safely (s).

    Raises
    ------
    ParameterError
        A number is not finite, a rate, tolerance, altitude or timeout is not
        > 0, or the hover height is not above ``landed_altitude``.
    """

    hover_point: tuple = (0.0, 0.0, 0.75)
    altitude_tolerance: float = 0.05
    climb_rate: float = 0.5
    descent_rate: float = 0.3
    landed_altitude: float = 0.01
    position_timeout: float = 0.5
    land_timeout: float = 2.0
    ramp_acceleration: float = 1.0

    def __post_init__(self):
        units = dict(altitude_tolerance="m", climb_rate="m/s", descent_rate="m/s", landed_altitude="m",
                     position_timeout="s", land_timeout="s")
        for name, unit in units.items():
            object.__setattr__(self, name, _positive(name, getattr(self, name), unit))
        accel = self.ramp_acceleration
        if accel != math.inf:
            accel = _positive("ramp_acceleration", accel, "m/s^2, or math.inf")
        object.__setattr__(self, "ramp_acceleration", accel)
        hover = _vector3("hover_point", self.hover_point, "m")
        if hover[2] <= self.landed_altitude:
            raise ParameterError("hover_point", self.hover_point,
                                 f"a point with z > landed_altitude = {self.landed_altitude} m")
        object.__setattr__(self, "hover_point", hover)


@dataclass(frozen=True)
class Setpoint:
    """Reference for the outer position controller.

    Parameters
    ----------
    position : tuple of 3 float
        Desired position xi_d (m, Earth frame).
    velocity : tuple of 3 float
        Desired velocity (m/s).
    acceleration : tuple of 3 float
        Desired acceleration (m/s^2).
    motors_on : bool
        False when the motors must be off (IDLE, LAND_EMERGENCY); the other
        fields are then only informative.
    mode : FlightMode
        The mode that produced this setpoint.
    """

    position: tuple
    velocity: tuple
    acceleration: tuple
    motors_on: bool
    mode: FlightMode


class FlightModeMachine:
    """The flight-mode state machine (Fig. 7) with the position-data-loss rule.

    Parameters
    ----------
    config : FsmConfig, optional
        Tuning; the defaults follow the paper's experiment.
    trajectory : object, optional
        The predetermined path for PATH_TRACK: has a method
        ``evaluate(t) -> (pos, vel, acc)``, each a length-3 sequence (m, m/s,
        m/s^2; any array-like of exactly 3 numbers, e.g. shape (1, 3)), with
        ``t`` in seconds since PATH_TRACK was entered, and an
        attribute ``duration`` (s, > 0, or ``math.inf`` for an endless path).
        Without one, TRACK commands are ignored.

    Attributes
    ----------
    mode : FlightMode
        The current mode; IDLE at construction (power-on).
    history : list of tuple
        Every transition as ``(t, from_mode, to_mode, reason)``, with ``t`` in
        seconds and ``reason`` a short string such as ``"command takeoff"``,
        ``"altitude reached"``, ``"position timeout"``, ``"position lost"``,
        ``"path finished"`` or ``"landed"``.
    config : FsmConfig
        The tuning given.
    trajectory : object or None
        The path given.

    Notes
    -----
    Times must be given by the caller; they are expected not to decrease.
    The reference ramps clamp elapsed times below zero to zero.
    """

    def __init__(self, config=FsmConfig(), trajectory=None):
        if not isinstance(config, FsmConfig):
            raise ParameterError("config", config, "an FsmConfig")
        if trajectory is not None:
            if not callable(getattr(trajectory, "evaluate", None)):
                raise ParameterError("trajectory", trajectory, "an object with a method evaluate(t)")
            duration = getattr(trajectory, "duration", None)
            if duration != math.inf:
                _positive("trajectory.duration", duration, "s, or math.inf")
        self.config = config
        self.trajectory = trajectory
        self.mode = FlightMode.IDLE
        self.history = []
        self._position = _ZERO          # last known position (m)
        self._last_fresh_t = None       # time of the last fresh position measurement (s)
        self._mode_t = None             # time the current mode was entered (s)
        self._anchor = _ZERO            # take-off or landing start position (m)
        self._hover_point = config.hover_point
        self._data_lost = False         # True while in the HOVER entered by a position timeout

    # ----------------------------------------------------------------------------------------------
    def command(self, cmd, t, position):
        """Apply an external command.

        Parameters
        ----------
        cmd : Command
            The command.
        t : float
            Time (s).
        position : sequence of 3 float
            The current measured position (m).

        Returns
        -------
        bool
            True if the command was valid in the current mode and the machine
            switched; False if it was ignored (then nothing changes).

        Notes
        -----
        Valid commands: TAKEOFF in IDLE; TRACK in HOVER, only with a
        trajectory and not while fresh position data is missing (the HOVER
        entered by a position timeout); SAFE_LAND in TAKEOFF, HOVER,
        PATH_TRACK; EMERGENCY_LAND in TAKEOFF, HOVER, PATH_TRACK, LAND_SAFE.
        The position given with an accepted TAKEOFF counts as a fresh
        measurement: it starts the data-loss clock.
        """
        if not isinstance(cmd, Command):
            raise ParameterError("cmd", cmd, "a Command")
        t = _time(t)
        position = _vector3("position", position, "m")
        target = _COMMAND_TABLE.get((self.mode, cmd))
        if target is None:
            return False
        if cmd is Command.TRACK and (self.trajectory is None or self._data_lost):
            return False
        self._position = position
        if cmd is Command.TAKEOFF:
            self._last_fresh_t = t
        self._switch(t, target, "command " + cmd.name.lower().replace("_", " "), anchor=position)
        return True

    def update(self, t, position, fresh):
        """Make the automatic transitions.

        Parameters
        ----------
        t : float
            Time (s).
        position : sequence of 3 float
            The latest position estimate (m).
        fresh : bool
            Whether a fresh position measurement arrived at this step.

        Returns
        -------
        FlightMode
            The mode after the update.

        Notes
        -----
        In order: while flying without fresh data, the HOVER entered by a
        position timeout switches to LAND_SAFE ("position lost") once more
        than ``land_timeout`` has passed since it began; otherwise any flying
        mode switches to HOVER at ``position`` ("position timeout") once more
        than ``position_timeout`` has passed since the last fresh measurement.
        Fresh data ends the data-loss state (the machine keeps hovering where
        it is). Then: TAKEOFF -> HOVER at ``hover_point`` when
        ``|z - z_hover| < altitude_tolerance`` and the take-off ramp has
        reached the hover height ("altitude reached");
        PATH_TRACK -> HOVER at the trajectory's end point once its finite
        duration is over ("path finished"); LAND_SAFE and LAND_EMERGENCY ->
        IDLE when ``z <= landed_altitude`` ("landed").
        """
        t = _time(t)
        position = _vector3("position", position, "m")
        cfg = self.config
        self._position = position
        if fresh:
            self._last_fresh_t = t
            self._data_lost = False

        if self.mode in _FLYING and not fresh:
            if self._data_lost:
                if t - self._mode_t > cfg.land_timeout:
                    self._switch(t, FlightMode.LAND_SAFE, "position lost", anchor=position)
                return self.mode
            if self._last_fresh_t is not None and t - self._last_fresh_t > cfg.position_timeout:
                self._switch(t, FlightMode.HOVER, "position timeout", hover_point=position)
                self._data_lost = True
                return self.mode

        z = position[2]
        if self.mode is FlightMode.TAKEOFF:
            # and the ramp is over: switching while it still moves would make the reference jump
            ramp_over = self.setpoint(t).position[2] == cfg.hover_point[2]
            if abs(z - cfg.hover_point[2]) < cfg.altitude_tolerance and ramp_over:
                self._switch(t, FlightMode.HOVER, "altitude reached", hover_point=cfg.hover_point)
        elif self.mode is FlightMode.PATH_TRACK:
            duration = self.trajectory.duration
            if math.isfinite(duration) and t - self._mode_t >= duration:
                end = _trajectory_vector("trajectory position", self.trajectory.evaluate(duration)[0], "m")
                self._switch(t, FlightMode.HOVER, "path finished", hover_point=end)
        elif self.mode in (FlightMode.LAND_SAFE, FlightMode.LAND_EMERGENCY):
            if z <= cfg.landed_altitude:
                self._switch(t, FlightMode.IDLE, "landed")
        return self.mode

    def setpoint(self, t):
        """The reference for the outer position controller in the current mode.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        Setpoint
            IDLE, LAND_EMERGENCY: motors off at the last known position.
            TAKEOFF: x, y of the take-off position, z ramping from the
            take-off z, speeding up to ``climb_rate`` and slowing down at
            ``ramp_acceleration`` to stop at the hover height, then held there.
            HOVER: the hover point, zero velocity. PATH_TRACK:
            ``trajectory.evaluate(t - t_track_start)``, the elapsed time
            clamped to ``[0, duration]``. LAND_SAFE: x, y where landing began,
            z ramping down from the z where landing began, speeding up to
            ``descent_rate`` at ``ramp_acceleration`` and keeping it to 0,
            then held at 0, motors on. Accelerations are those of the ramps
            and of the trajectory in PATH_TRACK, zero otherwise.
        """
        t = _time(t)
        mode, cfg = self.mode, self.config
        if mode in (FlightMode.IDLE, FlightMode.LAND_EMERGENCY):
            return Setpoint(self._position, _ZERO, _ZERO, False, mode)
        if mode is FlightMode.HOVER:
            return Setpoint(self._hover_point, _ZERO, _ZERO, True, mode)
        elapsed = max(t - self._mode_t, 0.0)
        x, y, z0 = self._anchor
        if mode is FlightMode.TAKEOFF:
            gap = cfg.hover_point[2] - z0
            climbed, speed, accel = _ramp(elapsed, abs(gap), cfg.climb_rate, cfg.ramp_acceleration, stop=True)
            if climbed < abs(gap):
                direction = math.copysign(1.0, gap)
                return Setpoint((x, y, z0 + direction * climbed), (0.0, 0.0, direction * speed),
                                (0.0, 0.0, direction * accel), True, mode)
            return Setpoint((x, y, cfg.hover_point[2]), _ZERO, _ZERO, True, mode)
        if mode is FlightMode.LAND_SAFE:
            descended, speed, accel = _ramp(elapsed, max(z0, 0.0), cfg.descent_rate, cfg.ramp_acceleration,
                                            stop=False)
            z = z0 - descended
            if z > 0.0:
                return Setpoint((x, y, z), (0.0, 0.0, -speed), (0.0, 0.0, -accel), True, mode)
            return Setpoint((x, y, 0.0), _ZERO, _ZERO, True, mode)
        # PATH_TRACK
        pos, vel, acc = self.trajectory.evaluate(min(elapsed, self.trajectory.duration))
        return Setpoint(_trajectory_vector("trajectory position", pos, "m"),
                        _trajectory_vector("trajectory velocity", vel, "m/s"),
                        _trajectory_vector("trajectory acceleration", acc, "m/s^2"), True, mode)

    def setpoints(self, times):
        """:meth:`setpoint` at many times in the current mode, as arrays (the same numbers).

        Parameters
        ----------
        times : array_like, shape (n,)
            Times (s), not decreasing.

        Returns
        -------
        references : numpy.ndarray, shape (n, 9)
            Position (m), velocity (m/s) and acceleration (m/s^2) of each setpoint.
        motors_on : numpy.ndarray, shape (n,)
            1.0 where the motors are on, else 0.0.
        """
        t = np.asarray(times, dtype=float).reshape(-1)
        n = t.size
        mode = self.mode
        out = np.zeros((n, 9))
        motors = np.ones(n)
        if mode in (FlightMode.IDLE, FlightMode.LAND_EMERGENCY):
            out[:, 0:3] = self._position
            motors[:] = 0.0
            return out, motors
        if mode is FlightMode.HOVER:
            out[:, 0:3] = self._hover_point
            return out, motors
        elapsed = np.maximum(t - self._mode_t, 0.0)
        x, y, z0 = self._anchor
        out[:, 0], out[:, 1] = x, y
        if mode in (FlightMode.TAKEOFF, FlightMode.LAND_SAFE):
            # the ramps (bounded acceleration) one time at a time: the numbers of setpoint() by construction
            for i, tt in enumerate(t):
                sp = self.setpoint(float(tt))
                out[i] = [*sp.position, *sp.velocity, *sp.acceleration]
                motors[i] = 1.0 if sp.motors_on else 0.0
            return out, motors
        # PATH_TRACK: quadsym's trajectories evaluate arrays (elementwise, the numbers of one-at-a-time
        # calls: tests/test_mission_speed.py); any other object one time at a time, as setpoint() does
        from quadsym.sim.trajectories import Trajectory

        duration = self.trajectory.duration
        if isinstance(self.trajectory, Trajectory):
            pos, vel, acc = self.trajectory.evaluate(np.minimum(elapsed, duration))
            out[:] = np.hstack([pos, vel, acc])
        else:
            for i, e in enumerate(elapsed):
                pos, vel, acc = self.trajectory.evaluate(min(float(e), duration))
                out[i] = np.concatenate([np.ravel(pos), np.ravel(vel), np.ravel(acc)])
        if not np.all(np.isfinite(out)):
            raise ParameterError("trajectory", self.trajectory, "finite positions, velocities and accelerations")
        return out, motors

    # ----------------------------------------------------------------------------------------------
    def _switch(self, t, target, reason, anchor=None, hover_point=None):
        """Enter ``target`` at time ``t`` (s), recording the transition in ``history``."""
        self.history.append((t, self.mode, target, reason))
        self.mode = target
        self._mode_t = t
        self._data_lost = False
        if anchor is not None:
            self._anchor = anchor
        if hover_point is not None:
            self._hover_point = hover_point
