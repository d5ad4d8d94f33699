"""The flight-mode machine of ``quadsym.sim.fsm`` over a batch of flights: one array per field.

:class:`BatchMachine` holds, for B flights at once, what a
:class:`~quadsym.sim.fsm.FlightModeMachine` holds for one (its mode, the time
the mode began, the take-off or landing anchor, the hover point, the last
position and the last fresh one, the data-loss flag and the history), and
makes the same transitions with the same numbers: each flight's own mode,
touchdown and failure events. Every method takes a boolean mask of the
flights it acts on. The ramps of the take-off and landing references are
:func:`ramp`, the arithmetic of ``quadsym.sim.fsm``'s ramp on arrays
(``tests/test_batch.py`` flies both).
"""

import math

import numpy as np

from quadsym.common.docs import shared_doc
from quadsym.sim.fsm import FlightMode, FsmConfig

#: The parameters of every command to the machines of a batch, documented once.
_COMMAND = shared_doc(command="""mask : numpy.ndarray of bool, shape (B,)
    The flights the command goes to.
t : float
    Time of the command (s).
position : numpy.ndarray, shape (B, 3)
    Each flight's measured position (m), the new anchor of its reference.""")

__all__ = ["MODES", "BatchMachine", "ramp"]

#: The modes by code: ``MODES[code]``; a batch's modes are codes into this tuple.
MODES = tuple(FlightMode)
_IDLE, _TAKEOFF, _HOVER, _PATH_TRACK, _LAND_SAFE, _LAND_EMERGENCY = (MODES.index(m) for m in (
    FlightMode.IDLE, FlightMode.TAKEOFF, FlightMode.HOVER, FlightMode.PATH_TRACK, FlightMode.LAND_SAFE,
    FlightMode.LAND_EMERGENCY))
_FLYING = (_TAKEOFF, _HOVER, _PATH_TRACK)
_LANDING = (_LAND_SAFE, _LAND_EMERGENCY)


def ramp(elapsed, distance, speed, accel, stop):
    """Distance covered, speed and acceleration of ramps ``elapsed`` s after they began (arrays).

    The ramp of ``quadsym.sim.fsm`` (speed up to ``speed`` at ``accel``; with ``stop`` slow down at
    ``accel`` to stop at ``distance``), written with the same operations in the same order.

    Parameters
    ----------
    elapsed, distance : numpy.ndarray
        Time since each ramp began (s, >= 0) and its length (m), broadcast together.
    speed, accel : float
        Top speed (m/s) and acceleration (m/s^2, or ``math.inf``).
    stop : bool
        Slow down to stop at ``distance``.

    Returns
    -------
    covered, speed, acceleration : numpy.ndarray
        m, m/s, m/s^2.
    """
    e, d = np.broadcast_arrays(np.asarray(elapsed, dtype=float), np.asarray(distance, dtype=float))
    zero = np.zeros(e.shape)
    if accel == math.inf:
        covered = speed * e
        inside = covered < d
        return np.where(inside, covered, d), np.where(inside, speed, 0.0), zero
    with np.errstate(all="ignore"):
        top = np.full(e.shape, float(speed))
        if stop:
            top = np.where(d < speed * speed / accel, np.sqrt(accel * d), top)  # triangle
        t_up = top / accel
        rising = 0.5 * accel * e**2
        up = 0.5 * accel * t_up**2
        down = 0.5 * top * t_up if stop else 0.0
        t_cruise = np.maximum(d - up - down, 0.0) / top
        late = e - t_up - t_cruise
        phase_up, reached = e < t_up, rising < d
        cruising = ~phase_up & (e < t_up + t_cruise)
        slowing = ~phase_up & ~cruising & (late < t_up) if stop else np.zeros(e.shape, bool)
        conditions = [phase_up & reached, cruising, slowing]
        covered = np.select(conditions, [rising, up + top * (e - t_up), d - 0.5 * accel * (t_up - late) ** 2], d)
        velocity = np.select(conditions, [accel * e, top, top - accel * late], 0.0)
        acceleration = np.select(conditions, [np.full(e.shape, accel), zero, np.full(e.shape, -accel)], 0.0)
    return covered, velocity, acceleration


class BatchMachine:
    """B flight-mode machines (Fig. 7, with the position-data-loss rule) as arrays.

    Parameters
    ----------
    flights : int
        B.
    config : FsmConfig
        The tuning, shared by every flight.
    trajectory : Trajectory
        The path of PATH_TRACK (``quadsym.sim.trajectories``; its ``evaluate`` takes arrays).

    Attributes
    ----------
    mode : (B,) int array
        Each flight's mode as a code into :data:`MODES`; IDLE at construction.
    history : list of list
        Each flight's transitions ``(t, from_mode, to_mode, reason)``, as ``FlightModeMachine.history``.
    """

    def __init__(self, flights, config, trajectory):
        if not isinstance(config, FsmConfig):
            from quadsym.common.errors import ParameterError

            raise ParameterError("config", config, "an FsmConfig")
        n = int(flights)
        self.config, self.trajectory = config, trajectory
        self.mode = np.full(n, _IDLE)
        self.history = [[] for _ in range(n)]
        self._position = np.zeros((n, 3))
        self._last_fresh_t = np.full(n, np.nan)
        self._mode_t = np.zeros(n)
        self._anchor = np.zeros((n, 3))
        self._hover_point = np.tile(np.asarray(config.hover_point, dtype=float), (n, 1))
        self._data_lost = np.zeros(n, bool)

    @classmethod
    def of(cls, machine):
        """A batch of one holding a ``FlightModeMachine``'s fields now: its references on arrays.

        Parameters
        ----------
        machine : FlightModeMachine
            The machine (not changed).

        Returns
        -------
        BatchMachine
            B = 1, the same mode, anchor, hover point, positions and data-loss state.
        """
        batch = cls(1, machine.config, machine.trajectory)
        batch.mode[0] = MODES.index(machine.mode)
        batch._position[0] = machine._position
        batch._last_fresh_t[0] = np.nan if machine._last_fresh_t is None else machine._last_fresh_t
        batch._mode_t[0] = 0.0 if machine._mode_t is None else machine._mode_t
        batch._anchor[0] = machine._anchor
        batch._hover_point[0] = machine._hover_point
        batch._data_lost[0] = machine._data_lost
        return batch

    def _switch(self, mask, t, target, reason, anchor=None, hover_point=None):
        for k in np.flatnonzero(mask):
            self.history[k].append((t, MODES[self.mode[k]], MODES[target], reason))
        self.mode[mask] = target
        self._mode_t[mask] = t
        self._data_lost[mask] = False
        if anchor is not None:
            self._anchor[mask] = anchor[mask]
        if hover_point is not None:
            self._hover_point[mask] = hover_point[mask] if np.ndim(hover_point) == 2 else hover_point

    def _is(self, *modes):
        table = np.zeros(len(MODES), bool)
        table[list(modes)] = True
        return table[self.mode]

    @_COMMAND
    def takeoff(self, mask, t, position):
        """The Take-off command to the flights of ``mask`` (accepted in IDLE) at ``t`` from ``position`` (B, 3).

        {{Parameters: command}}
        """
        mask = mask & self._is(_IDLE)
        self._position[mask] = position[mask]
        self._last_fresh_t[mask] = t
        self._switch(mask, t, _TAKEOFF, "command takeoff", anchor=position)

    @_COMMAND
    def track(self, mask, t, position):
        """The Track command (accepted in HOVER with fresh data); returns the flights that switched.

        {{Parameters: command}}

        Returns
        -------
        numpy.ndarray of bool, shape (B,)
            The flights that switched to PATH_TRACK.
        """
        mask = mask & self._is(_HOVER) & ~self._data_lost if self.trajectory is not None else mask & False
        self._position[mask] = position[mask]
        self._switch(mask, t, _PATH_TRACK, "command track", anchor=position)
        return mask

    @_COMMAND
    def safe_land(self, mask, t, position):
        """The Safe-land command (accepted in TAKEOFF, HOVER, PATH_TRACK).

        {{Parameters: command}}
        """
        mask = mask & self._is(*_FLYING)
        self._position[mask] = position[mask]
        self._switch(mask, t, _LAND_SAFE, "command safe land", anchor=position)

    def update(self, mask, t, position, fresh):
        """The automatic transitions of ``FlightModeMachine.update`` for the flights of ``mask``.

        Parameters
        ----------
        mask : (B,) bool array
            The flights updated.
        t : float
            Time (s).
        position : (B, 3) array
            The latest position estimates (m), finite where ``mask``.
        fresh : (B,) bool array
            Whether a fresh position measurement arrived.
        """
        cfg = self.config
        self._position[mask] = position[mask]
        renewed = mask & fresh
        self._last_fresh_t[renewed] = t
        self._data_lost[renewed] = False
        stale = mask & self._is(*_FLYING) & ~fresh
        lost = stale & self._data_lost
        self._switch(lost & (t - self._mode_t > cfg.land_timeout), t, _LAND_SAFE, "position lost", anchor=position)
        timeout = stale & ~self._data_lost & ~lost & (t - self._last_fresh_t > cfg.position_timeout)
        self._switch(timeout, t, _HOVER, "position timeout", hover_point=position)
        self._data_lost[timeout] = True
        rest = mask & ~lost & ~timeout
        z = position[:, 2]
        hover_z = cfg.hover_point[2]
        taking_off = rest & (self.mode == _TAKEOFF)
        reached = np.zeros_like(taking_off)
        if taking_off.any():
            ramp_z = self._references(np.array([t]), taking_off)[0][:, 0, 2]
            reached[taking_off] = (np.abs(z[taking_off] - hover_z) < cfg.altitude_tolerance) & (ramp_z == hover_z)
        tracking = rest & (self.mode == _PATH_TRACK)
        duration = self.trajectory.duration if self.trajectory is not None else math.inf
        finished = tracking & (t - self._mode_t >= duration) if math.isfinite(duration) else tracking & False
        landed = rest & self._is(*_LANDING) & (z <= cfg.landed_altitude)
        self._switch(reached, t, _HOVER, "altitude reached", hover_point=np.asarray(cfg.hover_point, dtype=float))
        if finished.any():
            end = np.asarray(self.trajectory.evaluate(duration)[0], dtype=float).reshape(3)
            self._switch(finished, t, _HOVER, "path finished", hover_point=end)
        self._switch(landed, t, _IDLE, "landed")

    def _references(self, times, mask):
        """References (m, m/s, m/s^2) and motors of the flights of ``mask`` at ``times``: (b, n, 9), (b, n)."""
        cfg = self.config
        modes = self.mode[mask]
        b, n = len(modes), len(times)
        out = np.zeros((b, n, 9))
        motors = np.ones((b, n))
        position, hover, anchor = self._position[mask], self._hover_point[mask], self._anchor[mask]
        elapsed = np.maximum(times[None, :] - self._mode_t[mask][:, None], 0.0)
        off = (modes == _IDLE) | (modes == _LAND_EMERGENCY)
        out[off, :, 0:3] = position[off, None, :]
        motors[off] = 0.0
        out[modes == _HOVER, :, 0:3] = hover[modes == _HOVER, None, :]
        up = modes == _TAKEOFF
        if up.any():
            x, y, z0 = anchor[up, 0:1], anchor[up, 1:2], anchor[up, 2:3]
            gap = cfg.hover_point[2] - z0
            climbed, speed, accel = ramp(elapsed[up], np.abs(gap), cfg.climb_rate, cfg.ramp_acceleration, True)
            inside = climbed < np.abs(gap)
            direction = np.copysign(1.0, gap)
            rows = np.zeros((int(up.sum()), n, 9))
            rows[..., 0], rows[..., 1] = x, y
            rows[..., 2] = np.where(inside, z0 + direction * climbed, cfg.hover_point[2])
            rows[..., 5] = np.where(inside, direction * speed, 0.0)
            rows[..., 8] = np.where(inside, direction * accel, 0.0)
            out[up] = rows
        down = modes == _LAND_SAFE
        if down.any():
            x, y, z0 = anchor[down, 0:1], anchor[down, 1:2], anchor[down, 2:3]
            descended, speed, accel = ramp(elapsed[down], np.maximum(z0, 0.0), cfg.descent_rate,
                                           cfg.ramp_acceleration, False)
            z = z0 - descended
            inside = z > 0.0
            rows = np.zeros((int(down.sum()), n, 9))
            rows[..., 0], rows[..., 1] = x, y
            rows[..., 2] = np.where(inside, z, 0.0)
            rows[..., 5] = np.where(inside, -speed, 0.0)
            rows[..., 8] = np.where(inside, -accel, 0.0)
            out[down] = rows
        tracking = modes == _PATH_TRACK
        if tracking.any():
            duration = self.trajectory.duration
            pos, vel, acc = self.trajectory.evaluate(np.minimum(elapsed[tracking], duration).reshape(-1))
            out[tracking] = np.hstack([pos, vel, acc]).reshape(-1, n, 9)
        return out, motors

    def setpoints(self, times):
        """Every flight's references at ``times`` in its current mode (``FlightModeMachine.setpoints``).

        Parameters
        ----------
        times : array_like, shape (n,)
            Times (s), the same for every flight.

        Returns
        -------
        references : (B, n, 9) array
            Position (m), velocity (m/s) and acceleration (m/s^2).
        motors_on : (B, n) array
            1.0 where the motors are on, else 0.0.
        """
        return self._references(np.asarray(times, dtype=float).reshape(-1), np.ones(len(self.mode), bool))
