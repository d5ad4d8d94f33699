"""Failure detection over a flown flight: pure NumPy over its logged arrays.

A flight *fails* when the vehicle does what no law as flown may make it do,
whatever the scenario (issue #11, "never fly away or into the ground"):

``tilt``
    |phi| or |theta| (the vehicle's attitude, not the command) beyond the
    tilt limit by more than :data:`TILT_MARGIN` (rad), while flying. The
    attitude loop may overshoot a clipped command a little; a vehicle that
    leans far beyond the limit is no longer flown by the position law.
``flip``
    cos(phi) cos(theta) <= 0: the rotor axis points at or below the horizon,
    the vehicle has turned over.
``ground_strike``
    The vehicle meets the ground (z crosses 0 going down) faster than
    :data:`GROUND_STRIKE_SPEED` (m/s), except in LAND_EMERGENCY, where the
    drop is what the operator asked for.
``fly_away``
    The position error |xi_d - xi| grows beyond :data:`FLY_AWAY_MARGIN` (m)
    plus the largest reference jump flown so far (a goal-point step makes a
    large error legitimately; the bound follows it), while flying.
``rotor_saturation``
    A rotor at 0 or at its speed limit (within 1 %) while the motors are on,
    without a break, for longer than :data:`SATURATION_TIME` (s).

Each kind is reported once: ``t`` when its bound was first exceeded,
``value`` the worst value over the flight, ``bound`` the bound.
"""

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["TILT_MARGIN", "GROUND_STRIKE_SPEED", "FLY_AWAY_MARGIN", "SATURATION_TIME", "Failure",
           "detect_failures", "touchdowns"]

#: How far beyond the tilt limit the attitude may go before the flight fails (rad, about 8.6 degrees).
TILT_MARGIN = 0.15
#: Tilt bound without a limit (rad): 60 degrees.
UNLIMITED_TILT = math.pi / 3
#: Fastest vertical speed at which the vehicle may meet the ground (m/s), about a drop from 5 cm.
GROUND_STRIKE_SPEED = 1.0
#: Position error allowed above the largest reference jump so far (m).
FLY_AWAY_MARGIN = 1.0
#: Longest time a rotor may sit at a limit while the motors are on (s).
SATURATION_TIME = 1.0

#: Modes in which the motors are off; the vehicle is not flown (no tilt, fly-away or saturation check).
_MOTORS_OFF = ("IDLE", "LAND_EMERGENCY")


@dataclass(frozen=True)
class Failure:
    """One kind of failure found in a flight.

    Parameters
    ----------
    kind : str
        ``tilt``, ``flip``, ``ground_strike``, ``fly_away`` or ``rotor_saturation``.
    t : float
        When its bound was first exceeded (s).
    value : float
        The worst value over the flight (rad, -, m/s, m or s as the kind).
    bound : float
        The bound exceeded, in the same unit.
    """

    kind: str
    t: float
    value: float
    bound: float

    def to_dict(self):
        """Plain-JSON view.

        Returns
        -------
        dict
            ``kind``, ``t``, ``value``, ``bound`` (floats; a non-finite value becomes None).
        """
        def plain(x):
            x = float(x)
            return x if math.isfinite(x) else None

        return {"kind": self.kind, "t": plain(self.t), "value": plain(self.value), "bound": plain(self.bound)}


def _first(t, exceeded, value, bound, kind):
    """A Failure of ``kind`` if ``exceeded`` is true anywhere, else None."""
    if not exceeded.any():
        return None
    k = int(np.argmax(exceeded))
    worst = np.nanmax(np.where(exceeded, value, -np.inf)) if np.isfinite(value[exceeded]).any() else math.inf
    return Failure(kind, float(t[k]), float(worst), float(bound))


def _run_lengths(t, flag):
    """For each sample, how long ``flag`` has been true without a break, ending at it (s)."""
    out = np.zeros(len(t))
    start = None
    for k, on in enumerate(flag):
        if on:
            start = t[k] if start is None else start
            out[k] = t[k] - start
        else:
            start = None
    return out


def _touchdown_mask(state):
    """Samples where z reaches 0 from above, and the downward speed there (m/s; 0 elsewhere)."""
    z, vz = state[:, 2], state[:, 5]
    touch = np.zeros(len(z), dtype=bool)
    touch[1:] = (z[1:] <= 0.0) & (z[:-1] > 0.0)
    speed = np.zeros(len(z))
    # the plant stops a downward speed on the ground: the speed is that of the sample before, or the
    # faster of the two if the vehicle met the ground within a period of this one
    speed[1:] = np.where(touch[1:], np.fmax(-vz[1:], -vz[:-1]), 0.0)
    return touch, speed


def touchdowns(t, state):
    """Every time the vehicle meets the ground (z reaches 0 from above), with its downward speed.

    Parameters
    ----------
    t : (n,) array
        Sample times (s).
    state : (n, 16) array
        Plant state; z is column 2, its rate column 5.

    Returns
    -------
    list of (float, float)
        ``(t, speed)``: when (s) and how fast, downward (m/s).
    """
    touch, speed = _touchdown_mask(np.asarray(state, dtype=float))
    return [(float(t[k]), float(speed[k])) for k in np.nonzero(touch)[0]]


def detect_failures(t, state, reference, mode, tilt_limit, max_rotor_speed, period=None, tilt_margin=TILT_MARGIN,
                    fly_away_margin=FLY_AWAY_MARGIN):
    """The failures of one flight.

    Parameters
    ----------
    t : (n,) array
        Sample times (s).
    state : (n, 16) array
        Plant state (``quadsym.sim.plant``): position (m), velocity (m/s),
        Euler angles (rad), body rates, rotor speeds (rad/s). NaN rows (a
        diverged flight) count as failed tilt and fly-away.
    reference : (n, 9) array
        xi_d, xi_dot_d, xi_ddot_d at each sample.
    mode : sequence of str, or None
        Flight mode at each sample (``FlightMode`` names); None: flying throughout.
    tilt_limit : float or None
        The commanded tilt limit (rad); None: :data:`UNLIMITED_TILT` is the bound.
    max_rotor_speed : float
        The rotors' speed limit (rad/s); inf: no saturation check.
    period : float, optional
        Sample period (s), for the smooth part of the reference's motion;
        default the first time step.
    tilt_margin : float, optional
        Margin over the tilt limit (rad). Default :data:`TILT_MARGIN`.
    fly_away_margin : float, optional
        Position error allowed above the largest reference jump (m). Default :data:`FLY_AWAY_MARGIN`.

    Returns
    -------
    list of Failure
        In the order tilt, flip, ground_strike, fly_away, rotor_saturation;
        empty for a flight that did not fail.
    """
    t = np.asarray(t, dtype=float)
    state = np.asarray(state, dtype=float)
    reference = np.asarray(reference, dtype=float)
    n = len(t)
    if n == 0:
        return []
    flying = np.ones(n, dtype=bool) if mode is None else ~np.isin(np.asarray(mode), _MOTORS_OFF)
    emergency = np.zeros(n, dtype=bool) if mode is None else np.asarray(mode) == "LAND_EMERGENCY"
    period = (t[1] - t[0] if n > 1 else 0.0) if period is None else period
    found = []

    phi, theta = state[:, 6], state[:, 7]
    tilt = np.fmax(np.abs(phi), np.abs(theta))
    tilt = np.where(np.isfinite(tilt), tilt, math.inf)
    bound = (UNLIMITED_TILT if tilt_limit is None else tilt_limit + tilt_margin)
    found.append(_first(t, flying & (tilt > bound), tilt, bound, "tilt"))

    upright = np.cos(phi) * np.cos(theta)
    upright = np.where(np.isfinite(upright), upright, -1.0)
    found.append(_first(t, upright <= 0.0, -upright, 0.0, "flip"))

    touch, speed = _touchdown_mask(state)
    strike = touch & ~emergency & (speed > GROUND_STRIKE_SPEED)
    found.append(_first(t, strike, speed, GROUND_STRIKE_SPEED, "ground_strike"))

    error = np.linalg.norm(reference[:, 0:3] - state[:, 0:3], axis=1)
    error = np.where(np.isfinite(error), error, math.inf)
    jumps = np.zeros(n)
    if n > 1:
        step = reference[1:, 0:3] - reference[:-1, 0:3] - period * reference[1:, 3:6]
        jumps[1:] = np.linalg.norm(np.nan_to_num(step), axis=1)
    allowed = fly_away_margin + np.maximum.accumulate(jumps)
    away = flying & (error > allowed)
    if away.any():
        k = int(np.argmax(away))
        found.append(Failure("fly_away", float(t[k]), float(np.max(error[away])), float(allowed[k])))

    if math.isfinite(max_rotor_speed):  # without a limit (or without rotors) there is no saturation
        omega = state[:, 12:16]
        at_limit = ((omega >= 0.99 * max_rotor_speed) | (omega <= 0.01 * max_rotor_speed)).any(axis=1)
        stuck = _run_lengths(t, flying & at_limit)
        found.append(_first(t, stuck > SATURATION_TIME, stuck, SATURATION_TIME, "rotor_saturation"))
    return [f for f in found if f is not None]
