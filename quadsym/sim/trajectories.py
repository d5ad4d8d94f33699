"""Desired trajectories with analytic position, velocity and acceleration (Sec. 7.2, 8).

Every trajectory maps time since its start (s) to ``(xi_d, xi_dot_d, xi_ddot_d)``
(m, m/s, m/s^2), vectorised: ``evaluate(t)`` with ``t`` of shape (n,) returns
three arrays of shape (n, 3).
"""

import math

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.common.docs import shared_doc

__all__ = [
    "PAPER_PERIOD",
    "PAPER_ALTITUDE",
    "WAYPOINT_BLEND",
    "SQUARE_BLEND",
    "Trajectory",
    "Hover",
    "Circle",
    "FigureEight",
    "GoalPoints",
    "CubicSegments",
    "hermite_coefficients",
    "square_goal_points",
    "SCENARIOS",
    "scenario_trajectory",
]

#: Parameters of the periodic paths, documented alike (``quadsym.common.docs``).
LAP_DOCS = {
    "period": """period : float, optional
    Time of one lap (s). Default :data:`PAPER_PERIOD` (4 pi).""",
    "start": """start : sequence of 3 floats, optional
    Start point (m). Default (0, 0, :data:`PAPER_ALTITUDE`).""",
    "laps": """laps : float, optional
    Number of laps; sets ``duration`` = laps * period (s). Default 1.""",
    "refused": """ParameterError
    If the size, period or laps is not a finite number > 0, or ``start``
    is not three finite numbers.""",
}

#: Period of the paper's circle and figure-8 (s): 4 pi (Sec. 8.1).
PAPER_PERIOD = 4 * math.pi
#: Altitude of every path in the paper (m).
PAPER_ALTITUDE = 0.75


def _times(t):
    return np.atleast_1d(np.asarray(t, dtype=float))


def _positive(name, value, unit):
    from quadsym.common.checks import positive as check

    return check(name, value, unit)


def _point(name, value):
    point = np.asarray(value, dtype=float)
    if point.shape != (3,) or not np.all(np.isfinite(point)):
        raise ParameterError(name, value, "three finite coordinates (m)")
    return point


class Trajectory:
    """A reference path: position, velocity and acceleration as functions of time.

    Subclasses define ``duration`` (s) and ``_evaluate(t)`` on a 1-D float array.
    """

    def evaluate(self, t):
        """Desired position, velocity and acceleration at times ``t``.

        Parameters
        ----------
        t : float or array_like, shape (n,)
            Time since the trajectory's start (s).

        Returns
        -------
        xi_d : numpy.ndarray, shape (n, 3)
            Position (m).
        xi_dot_d : numpy.ndarray, shape (n, 3)
            Velocity (m/s).
        xi_ddot_d : numpy.ndarray, shape (n, 3)
            Acceleration (m/s^2).
        """
        return self._evaluate(_times(t))


class _Lap(Trajectory):
    """A periodic horizontal path of one size (m), ``period`` (s) and ``laps``, starting at ``start``."""

    def __init__(self, size_name, size, period, start, laps):
        setattr(self, size_name, _positive(size_name, size, "m"))
        self.period = _positive("period", period, "s")
        self.start = _point("start", start)
        self.duration = _positive("laps", laps, "") * self.period


class Hover(Trajectory):
    """Hold ``point`` (m) for ever.

    Parameters
    ----------
    point : sequence of 3 floats, optional
        The point held (m). Default (0, 0, :data:`PAPER_ALTITUDE`).

    Attributes
    ----------
    duration : float
        ``math.inf`` (s).

    Raises
    ------
    ParameterError
        If ``point`` is not three finite numbers.
    """

    def __init__(self, point=(0.0, 0.0, PAPER_ALTITUDE)):
        self.point = _point("point", point)
        self.duration = math.inf

    def _evaluate(self, t):
        n = t.size
        return np.tile(self.point, (n, 1)), np.zeros((n, 3)), np.zeros((n, 3))


@shared_doc(**LAP_DOCS)
class Circle(_Lap):
    """A horizontal circle of ``radius`` (m) and ``period`` (s) through the start point.

    It starts at ``start`` heading +x and turns left (centre at start + (0, radius)),
    so a vehicle hovering at ``start`` begins on the path.

    Parameters
    ----------
    radius : float, optional
        Radius (m). Default 1.
    {{period, start, laps}}

    {{Raises: refused}}
    """

    def __init__(self, radius=1.0, period=PAPER_PERIOD, start=(0.0, 0.0, PAPER_ALTITUDE), laps=1.0):
        super().__init__("radius", radius, period, start, laps)

    def _evaluate(self, t):
        w, r = 2 * math.pi / self.period, self.radius
        a = w * t
        pos = np.stack([r * np.sin(a), r * (1 - np.cos(a)), np.zeros_like(a)], axis=1) + self.start
        vel = np.stack([r * w * np.cos(a), r * w * np.sin(a), np.zeros_like(a)], axis=1)
        acc = np.stack([-r * w**2 * np.sin(a), r * w**2 * np.cos(a), np.zeros_like(a)], axis=1)
        return pos, vel, acc


@shared_doc(**LAP_DOCS)
class FigureEight(_Lap):
    """A horizontal figure-8 (lemniscate of Gerono): x = A sin(w t), y = (A/2) sin(2 w t), w = 2 pi/period.

    The offsets are added to ``start``, so the path begins there.

    Parameters
    ----------
    amplitude : float, optional
        A, the half-width along x (m). Default 1.
    {{period}}
    start : sequence of 3 floats, optional
        Start point, the crossing of the 8 (m). Default (0, 0, :data:`PAPER_ALTITUDE`).
    {{laps}}

    {{Raises: refused}}
    """

    def __init__(self, amplitude=1.0, period=PAPER_PERIOD, start=(0.0, 0.0, PAPER_ALTITUDE), laps=1.0):
        super().__init__("amplitude", amplitude, period, start, laps)

    def _evaluate(self, t):
        w, a = 2 * math.pi / self.period, self.amplitude
        z = np.zeros_like(t)
        pos = np.stack([a * np.sin(w * t), a / 2 * np.sin(2 * w * t), z], axis=1) + self.start
        vel = np.stack([a * w * np.cos(w * t), a * w * np.cos(2 * w * t), z], axis=1)
        acc = np.stack([-a * w**2 * np.sin(w * t), -2 * a * w**2 * np.sin(2 * w * t), z], axis=1)
        return pos, vel, acc


class GoalPoints(Trajectory):
    """Sparse goal points: the reference jumps to each point at its time and holds it (Figs. 12, 13).

    Parameters
    ----------
    points : sequence of 3-vectors
        Goal points (m), in order; at least one.
    hold : float
        Time each point is held (s); the last one is held for ever.
    blend : float, optional
        0 (the default): the reference steps from goal to goal, as in the
        paper's Figs. 12-13. > 0: at the start of each goal's hold the
        reference moves to it from the previous goal along the cubic segment
        of (52) with zero velocity at both ends, taking ``blend`` seconds
        (at most ``hold``): peak speed 1.5 D / blend and acceleration
        6 D / blend^2 for a distance D, so that the attitude a step would
        demand at once is spread over the segment.
    start : 3-vector, optional
        Where the reference is before the first goal (m); with ``blend`` > 0
        the first goal is reached from it along a segment too. Default: the
        first goal is where the path starts.

    Raises
    ------
    ParameterError
        If ``points`` is not a list of finite 3-D points, ``hold`` is not > 0
        or ``blend`` is not in [0, hold].
    """

    def __init__(self, points, hold, blend=0.0, start=None):
        self.points = np.asarray(points, dtype=float)
        if self.points.ndim != 2 or self.points.shape[1] != 3 or len(self.points) < 1 or not np.all(
                np.isfinite(self.points)):
            raise ParameterError("points", points, "a list of finite 3-D points")
        self.hold = _positive("hold", hold, "s")
        try:
            blend = float(blend)
        except (TypeError, ValueError):
            raise ParameterError("blend", blend, f"a number in [0, {self.hold:g}] (s)") from None
        if not 0.0 <= blend <= self.hold:
            raise ParameterError("blend", blend, f"a number in [0, {self.hold:g}] (s)")
        self.blend = blend
        self.start = self.points[0].copy() if start is None else np.asarray(_point("start", start), dtype=float)
        self.duration = self.hold * len(self.points)

    def index(self, t):
        """Index of the goal point active at time t.

        Parameters
        ----------
        t : float or array_like
            Time since the start (s).

        Returns
        -------
        numpy.ndarray of int
            floor(t / hold), clipped to the valid indices.
        """
        # a sample taken at k * hold in floating point belongs to goal k, even if it rounds just below
        return np.clip(np.floor(_times(t) / self.hold + 1e-9).astype(int), 0, len(self.points) - 1)

    def _evaluate(self, t):
        k = self.index(t)
        pos, vel, acc = self.points[k].copy(), np.zeros((t.size, 3)), np.zeros((t.size, 3))
        if self.blend > 0:
            tau = t - k * self.hold
            moving = tau < self.blend
            if moving.any():
                j, tau = k[moving], tau[moving][:, None]
                before = np.vstack([self.start, self.points])[j]  # the previous goal, or the start
                a, b, c, d = hermite_coefficients(before, self.points[j], 0.0, 0.0, self.blend)
                pos[moving] = a + b * tau + c * tau**2 + d * tau**3
                vel[moving] = b + 2 * c * tau + 3 * d * tau**2
                acc[moving] = 2 * c + 6 * d * tau
        return pos, vel, acc


def hermite_coefficients(p0, p1, v0, v1, duration):
    """Coefficients (a, b, c, d) of xi(tau) = a + b tau + c tau^2 + d tau^3 meeting (52).

    Solves the system that (52) defines for one segment of length T:
    [[1, 0, 0, 0], [1, T, T^2, T^3], [0, 1, 0, 0], [0, 1, 2T, 3T^2]] [a, b, c, d] = [xi_i, xi_i+1, v_i, v_i+1]
    (``derivations.trajectory`` derives this matrix; the one printed as (53) is not it).
    Works per component: p0, p1, v0, v1 may be arrays.

    Parameters
    ----------
    p0, p1 : float or array_like
        Position at the start and the end of the segment (m).
    v0, v1 : float or array_like
        Velocity at the start and the end (m/s).
    duration : float
        Segment length T (s), finite and > 0.

    Returns
    -------
    a, b, c, d : numpy.ndarray
        Coefficients, shaped like the inputs (m, m/s, m/s^2, m/s^3).

    Raises
    ------
    ParameterError
        If ``duration`` is not a finite number > 0.

    Examples
    --------
    >>> [float(k) for k in hermite_coefficients(0.0, 1.0, 0.0, 0.0, 1.0)]
    [0.0, 0.0, 3.0, -2.0]
    """
    T = float(duration)
    if not (T > 0 and math.isfinite(T)):
        raise ParameterError("segment duration", duration, "a finite number > 0 (s)")
    p0, p1, v0, v1 = (np.asarray(v, dtype=float) for v in (p0, p1, v0, v1))
    a, b = p0, v0
    c = (3 * (p1 - p0) - (2 * v0 + v1) * T) / T**2
    d = (2 * (p0 - p1) + (v0 + v1) * T) / T**3
    return a, b, c, d


class CubicSegments(Trajectory):
    """Third-order segments through way-points (52)-(53), continuous in position and velocity.

    Parameters
    ----------
    points : (n, 3) array
        Way-points (m), n >= 2.
    times : (n,) array
        Strictly increasing times of the way-points (s); ``evaluate`` takes
        the same clock and holds the end values outside them.
    velocities : (n, 3) array, optional
        Velocities at the way-points (m/s). Default: zero at the ends, and at inner
        points the central difference (Catmull-Rom), which keeps the path smooth.

    Raises
    ------
    ParameterError
        If the shapes do not match, a value is not finite or the times do
        not increase.
    """

    def __init__(self, points, times, velocities=None):
        self.points = np.asarray(points, dtype=float)
        self.times = np.asarray(times, dtype=float)
        n = len(self.points)
        if self.points.shape != (n, 3) or self.times.shape != (n,) or n < 2:
            raise ParameterError("points/times", (points, times), "n >= 2 way-points with n times")
        if not (np.all(np.isfinite(self.points)) and np.all(np.isfinite(self.times))):
            raise ParameterError("points/times", (points, times), "finite numbers")
        if not np.all(np.diff(self.times) > 0):
            raise ParameterError("times", times, "strictly increasing")
        if velocities is None:
            v = np.zeros_like(self.points)
            if n > 2:
                v[1:-1] = (self.points[2:] - self.points[:-2]) / (self.times[2:] - self.times[:-2])[:, None]
            velocities = v
        self.velocities = np.asarray(velocities, dtype=float)
        if self.velocities.shape != (n, 3) or not np.all(np.isfinite(self.velocities)):
            raise ParameterError("velocities", velocities, f"a finite ({n}, 3) array (m/s)")
        self.coefficients = [
            hermite_coefficients(self.points[k], self.points[k + 1], self.velocities[k], self.velocities[k + 1],
                                 self.times[k + 1] - self.times[k])
            for k in range(n - 1)
        ]
        self.duration = float(self.times[-1] - self.times[0])

    def _evaluate(self, t):
        t = np.clip(t, self.times[0], self.times[-1])
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.coefficients) - 1)
        tau = (t - self.times[k])[:, None]
        a, b, c, d = (np.array([self.coefficients[j][i] for j in k]) for i in range(4))
        pos = a + b * tau + c * tau**2 + d * tau**3
        vel = b + 2 * c * tau + 3 * d * tau**2
        acc = 2 * c + 6 * d * tau
        return pos, vel, acc


def square_goal_points(side=1.0, spacing=0.5, altitude=PAPER_ALTITUDE):
    """Goal points ``spacing`` apart around a square of ``side`` (m) with a corner at the origin (Fig. 13).

    ``spacing`` must divide ``side`` into a whole number of steps.

    Parameters
    ----------
    side : float, optional
        Side of the square (m). Default 1 (ASSUMPTION: the paper gives only the 0.5 m spacing).
    spacing : float, optional
        Distance between goal points (m). Default 0.5.
    altitude : float, optional
        Height of every point (m). Default :data:`PAPER_ALTITUDE`.

    Returns
    -------
    numpy.ndarray, shape (4 side / spacing, 3)
        The goal points counter-clockwise (+x first), ending back at the
        origin corner, which is not repeated at the start.

    Raises
    ------
    ParameterError
        If side or spacing is not > 0, or spacing does not divide side.
    """
    side, spacing = _positive("side", side, "m"), _positive("spacing", spacing, "m")
    n = int(round(side / spacing))
    if n < 1 or abs(n * spacing - side) > 1e-9 * side:
        raise ParameterError("spacing", spacing, f"a divisor of the side {side:g} m")
    corners = [(0, 0), (side, 0), (side, side), (0, side), (0, 0)]
    points = []
    for (x0, y0), (x1, y1) in zip(corners[:-1], corners[1:]):
        for k in range(n):
            points.append((x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n, altitude))
    points.append((0.0, 0.0, altitude))
    return np.array(points[1:])  # the vehicle starts at the first corner


#: Scenario names of ``quadsym simulate``.
SCENARIOS = ("hover", "circle", "figure8", "waypoints", "square", "waypoints_step")

#: Time (s) the way-point missions take to move to a goal, along the cubic segment of (52) (zero speed at
#: both ends). The paper flew steps (Figs. 12-13); a step asks the attitude loop for the whole tilt at once,
#: and the crazyflie's went to 1.04 rad against a 0.52 rad command (its step response overshoots). Over 3 s
#: the 2.8 m way-point move needs at most 6 D / T^2 = 1.9 m/s^2 (0.19 rad), over 2 s the 0.5 m square
#: steps 0.75 m/s^2, leaving each goal held 5 s and 0.5 s.
WAYPOINT_BLEND = 3.0
SQUARE_BLEND = 2.0


def scenario_trajectory(name):
    """The trajectory flown in PATH_TRACK for a scenario (starting where the vehicle hovers, (0, 0, 0.75)).

    - ``hover``: hold (0, 0, 0.75).
    - ``circle``, ``figure8``: one lap of period 4 pi s, radius / amplitude 1 m.
    - ``waypoints``: (0, 0, 0.75) -> (-1, -1, 0.75) -> (1, 1, 0.75), 8 s each (Fig. 12; the 8 s hold is
      an ASSUMPTION: the paper gives no timing), each move along a cubic segment of
      :data:`WAYPOINT_BLEND` s.
    - ``waypoints_step``: the same goal points as steps, as the paper flew Fig. 12 (the reference
      jumps; Sec. 8.2 and its erratum are about this mission).
    - ``square``: goal points 0.5 m apart around a 1 m square, 2.5 s each (Fig. 13; the 1 m side and
      the 2.5 s hold are ASSUMPTIONS: the paper gives only the 0.5 m spacing), each move along a cubic
      segment of :data:`SQUARE_BLEND` s.

    Parameters
    ----------
    name : str
        One of :data:`SCENARIOS`.

    Returns
    -------
    Hover, Circle, FigureEight or GoalPoints
        The trajectory; its ``evaluate`` takes the time since PATH_TRACK began (s).

    Raises
    ------
    ParameterError
        If ``name`` is not a scenario.
    """
    if name == "hover":
        return Hover()
    if name == "circle":
        return Circle()
    if name == "figure8":
        return FigureEight()
    if name == "waypoints":
        # ASSUMPTION: hold 8 s (the paper gives the points, not the timing)
        return GoalPoints([(0, 0, PAPER_ALTITUDE), (-1, -1, PAPER_ALTITUDE), (1, 1, PAPER_ALTITUDE)], hold=8.0,
                          blend=WAYPOINT_BLEND)
    if name == "waypoints_step":
        return GoalPoints([(0, 0, PAPER_ALTITUDE), (-1, -1, PAPER_ALTITUDE), (1, 1, PAPER_ALTITUDE)], hold=8.0)
    if name == "square":
        # ASSUMPTION: hold 2.5 s and (square_goal_points) side 1 m; the paper gives only the 0.5 m spacing
        return GoalPoints(square_goal_points(), hold=2.5, blend=SQUARE_BLEND, start=(0, 0, PAPER_ALTITUDE))
    raise ParameterError("scenario", name, "one of " + ", ".join(SCENARIOS))
