"""Desired trajectories (Sec. 7.2, 8) and the cubic segments (52)-(53)."""

import math

import numpy as np
import pytest
import sympy as sp

from quadsym import ParameterError
from quadsym.sim import trajectories as tr
from quadsym.derivations import trajectory as dtraj

H = 1e-5  # central-difference step (s): truncation ~H^2, rounding ~1e-16/H, both far below 1e-6


def _central(f, t):
    return (f(t + H) - f(t - H)) / (2 * H)


def _random_segments(rng, n=6, velocities=True):
    points = rng.uniform(-2, 2, (n, 3))
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.5, 3.0, n - 1))])
    v = rng.uniform(-1, 1, (n, 3)) if velocities else None
    return points, times, v


def _analytic(rng):
    points, times, v = _random_segments(rng)
    return {
        "hover": (tr.Hover((0.3, -0.2, 1.0)), np.linspace(0, 10, 50)),
        "circle": (tr.Circle(radius=1.3, period=7.0, start=(0.5, -1, 0.75)), np.linspace(0, 7, 200)),
        "figure8": (tr.FigureEight(amplitude=0.8, period=5.0), np.linspace(0, 5, 200)),
        # cubic segments: sample inside the segments, away from the knots where the acceleration jumps
        "cubic": (tr.CubicSegments(points, times, v),
                  np.concatenate([np.linspace(a + 1e-3, b - 1e-3, 30) for a, b in zip(times[:-1], times[1:])])),
    }


@pytest.mark.parametrize("name", ["hover", "circle", "figure8", "cubic"])
def test_derivatives_are_consistent(name, rng):
    """Velocity = d(position)/dt and acceleration = d(velocity)/dt, by central differences."""
    trajectory, t = _analytic(rng)[name]
    pos, vel, acc = trajectory.evaluate(t)
    assert pos.shape == vel.shape == acc.shape == (t.size, 3)
    np.testing.assert_allclose(vel, _central(lambda s: trajectory.evaluate(s)[0], t), atol=1e-6)
    np.testing.assert_allclose(acc, _central(lambda s: trajectory.evaluate(s)[1], t), atol=1e-6)


def test_circle_radius_period_and_centripetal_acceleration():
    radius, period, start = 1.3, 7.0, np.array([0.5, -1.0, 0.75])
    circle = tr.Circle(radius=radius, period=period, start=start, laps=2)
    assert circle.duration == pytest.approx(2 * period)
    t = np.linspace(0, 2 * period, 401)
    pos, vel, acc = circle.evaluate(t)
    centre = start + [0, radius, 0]  # turns left from +x heading
    np.testing.assert_allclose(np.linalg.norm(pos - centre, axis=1), radius, rtol=1e-12)
    np.testing.assert_allclose(pos[:, 2], start[2])
    # returns to the start after one period, and not before half of it
    np.testing.assert_allclose(circle.evaluate([0.0, period, 2 * period])[0], np.tile(start, (3, 1)), atol=1e-12)
    assert np.linalg.norm(circle.evaluate(period / 2)[0] - start) == pytest.approx(2 * radius)
    # uniform motion: speed 2 pi R / P, acceleration v^2/R towards the centre
    speed = 2 * math.pi * radius / period
    np.testing.assert_allclose(np.linalg.norm(vel, axis=1), speed, rtol=1e-12)
    inward = (centre - pos) / radius
    np.testing.assert_allclose(acc, inward * speed**2 / radius, atol=1e-12)
    np.testing.assert_allclose(vel[0], [speed, 0, 0], atol=1e-12)


def test_figure_eight_period_bounds_and_shape():
    amplitude, period, start = 0.8, 5.0, np.array([0.2, 0.1, 0.75])
    eight = tr.FigureEight(amplitude=amplitude, period=period, start=start)
    t = np.linspace(0, period, 20001)
    pos, _, _ = eight.evaluate(t)
    x, y = pos[:, 0] - start[0], pos[:, 1] - start[1]
    np.testing.assert_allclose(eight.evaluate(t + period)[0], pos, atol=1e-12)
    assert np.abs(x).max() == pytest.approx(amplitude, rel=1e-6)
    assert np.abs(y).max() == pytest.approx(amplitude / 2, rel=1e-6)
    np.testing.assert_allclose(pos[:, 2], start[2])
    # a lemniscate of Gerono: x^4 = A^2 (x^2 - y^2), crossing itself at the start at half period
    np.testing.assert_allclose(x**4, amplitude**2 * (x**2 - y**2), atol=1e-12)
    np.testing.assert_allclose(eight.evaluate(period / 2)[0][0], start, atol=1e-12)
    # one lobe on each side: x > 0 on the first half, x < 0 on the second
    inner = (t > 1e-3 * period) & (t < period / 2 * (1 - 1e-3))
    assert np.all(x[inner] > 0)
    assert eight.duration == pytest.approx(period)


def test_goal_points_hold_and_jump(rng):
    points = rng.uniform(-1, 1, (4, 3))
    hold = 2.5
    goals = tr.GoalPoints(points, hold)
    assert goals.duration == pytest.approx(4 * hold)
    delta = 1e-6
    for k in range(4):
        t = np.array([k * hold + delta, (k + 0.5) * hold, (k + 1) * hold - delta])
        pos, vel, acc = goals.evaluate(t)
        np.testing.assert_array_equal(pos, np.tile(points[k], (3, 1)))
        np.testing.assert_array_equal(vel, 0)
        np.testing.assert_array_equal(acc, 0)
        np.testing.assert_array_equal(goals.index(t), k)
    # the last point is held for ever
    np.testing.assert_array_equal(goals.evaluate([4 * hold + delta, 100 * hold])[0], np.tile(points[-1], (2, 1)))
    # the jump happens at k * hold, not before
    before, after = goals.evaluate([2 * hold - delta, 2 * hold + delta])[0]
    np.testing.assert_array_equal(before, points[1])
    np.testing.assert_array_equal(after, points[2])


def test_goal_points_without_blend_jump_every_hold():
    z = tr.PAPER_ALTITUDE
    goals = tr.GoalPoints([(0, 0, z), (-1, -1, z), (1, 1, z)], hold=8.0)
    pos = goals.evaluate([0.0, 7.99, 8.01, 15.99, 16.01, 30.0])[0]
    np.testing.assert_allclose(pos, [(0, 0, z), (0, 0, z), (-1, -1, z), (-1, -1, z), (1, 1, z), (1, 1, z)])


def test_waypoints_scenario_moves_along_cubic_segments():
    """Each move is p0 + (p1 - p0)(3 s^2 - 2 s^3), s = tau / T: written out here, not from the code."""
    goals = tr.scenario_trajectory("waypoints")
    z, T = tr.PAPER_ALTITUDE, tr.WAYPOINT_BLEND
    p0, p1 = np.array([-1.0, -1.0, z]), np.array([1.0, 1.0, z])
    for tau in np.linspace(0.0, T, 13)[:-1]:  # at T the goal is held: speed and acceleration 0
        s = tau / T
        pos, vel, acc = (v[0] for v in goals.evaluate([16.0 + tau]))
        np.testing.assert_allclose(pos, p0 + (p1 - p0) * (3 * s**2 - 2 * s**3), atol=1e-12)
        np.testing.assert_allclose(vel, (p1 - p0) * (6 * s - 6 * s**2) / T, atol=1e-12)
        np.testing.assert_allclose(acc, (p1 - p0) * (6 - 12 * s) / T**2, atol=1e-12)
    pos = goals.evaluate([0.0, 7.99, 8.0 + T, 15.99, 16.0 + T, 30.0])[0]
    np.testing.assert_allclose(pos, [(0, 0, z), (0, 0, z), (-1, -1, z), (-1, -1, z), (1, 1, z), (1, 1, z)],
                               atol=1e-12)
    with pytest.raises(ParameterError):
        tr.GoalPoints([(0, 0, z)], hold=1.0, blend=2.0)


def test_goal_points_reject_bad_points():
    with pytest.raises(ParameterError):
        tr.GoalPoints([(0, 0)], 1.0)
    with pytest.raises(ParameterError):
        tr.GoalPoints(np.zeros((0, 3)), 1.0)


def test_goal_points_reject_non_positive_hold():
    for hold in (0.0, -1.0, math.nan):
        with pytest.raises(ParameterError):
            tr.GoalPoints([(0, 0, 1)], hold)


def test_square_goal_points_on_perimeter_half_metre_apart():
    side, spacing = 1.0, 0.5
    points = tr.square_goal_points(side, spacing)
    assert points.shape == (round(4 * side / spacing), 3)
    np.testing.assert_allclose(points[:, 2], tr.PAPER_ALTITUDE)
    x, y = points[:, 0], points[:, 1]
    # on the perimeter: inside the square and on one of its four sides
    assert np.all((x >= -1e-12) & (x <= side + 1e-12) & (y >= -1e-12) & (y <= side + 1e-12))
    to_side = np.min(np.abs(np.stack([x, x - side, y, y - side])), axis=0)
    np.testing.assert_allclose(to_side, 0, atol=1e-12)
    # 0.5 m apart, starting from the corner the vehicle hovers at and closing the loop there
    path = np.vstack([[0, 0, tr.PAPER_ALTITUDE], points])
    np.testing.assert_allclose(np.linalg.norm(np.diff(path, axis=0), axis=1), spacing, rtol=1e-12)
    np.testing.assert_allclose(points[-1], [0, 0, tr.PAPER_ALTITUDE])
    # every corner is visited, and no point twice
    for corner in [(side, 0), (side, side), (0, side), (0, 0)]:
        assert np.any(np.all(np.isclose(points[:, :2], corner), axis=1))
    assert len({tuple(np.round(p, 9)) for p in points}) == len(points)


def _segment(coefficients, tau):
    a, b, c, d = coefficients
    return a + b * tau + c * tau**2 + d * tau**3, b + 2 * c * tau + 3 * d * tau**2


@pytest.mark.parametrize("given_velocities", [True, False])
def test_cubic_segments_meet_end_conditions(given_velocities, rng):
    """(52): positions and velocities at every way-point; position and velocity continuous at the knots."""
    points, times, v = _random_segments(rng, velocities=given_velocities)
    path = tr.CubicSegments(points, times, v)
    if not given_velocities:  # zero at the ends, central differences inside (Catmull-Rom)
        expected = np.zeros_like(points)
        for k in range(1, len(points) - 1):
            expected[k] = (points[k + 1] - points[k - 1]) / (times[k + 1] - times[k - 1])
        v = expected
    pos, vel, _ = path.evaluate(times)
    np.testing.assert_allclose(pos, points, atol=1e-12)
    np.testing.assert_allclose(vel, v, atol=1e-12)
    assert path.duration == pytest.approx(times[-1] - times[0])
    # each segment's own polynomial at both of its ends
    for k, coefficients in enumerate(path.coefficients):
        T = times[k + 1] - times[k]
        for tau, j in ((0.0, k), (T, k + 1)):
            p, q = _segment(coefficients, tau)
            np.testing.assert_allclose(p, points[j], atol=1e-12)
            np.testing.assert_allclose(q, v[j], atol=1e-12)
    # continuity seen through evaluate: just before and at each inner knot
    eps = 1e-9
    inner = times[1:-1]
    left, right = path.evaluate(inner - eps), path.evaluate(inner)
    np.testing.assert_allclose(left[0], right[0], atol=1e-7)
    np.testing.assert_allclose(left[1], right[1], atol=1e-6)
    # held at the ends outside [t_0, t_n]
    np.testing.assert_allclose(path.evaluate([times[0] - 1, times[-1] + 1])[0], points[[0, -1]], atol=1e-12)


def _numeric_system(T, xi0, xi1, v0, v1):
    system = dtraj.segment_system()
    s = system["symbols"]
    values = {s["T"]: T, s["xi_i"]: xi0, s["xi_next"]: xi1, s["v_i"]: v0, s["v_next"]: v1}
    matrix = np.array(system["matrix"].subs(values), dtype=float)
    rhs = np.array(system["rhs"].subs(values), dtype=float).ravel()
    return matrix, rhs


def test_hermite_coefficients_solve_the_derived_system(rng):
    """hermite_coefficients = numpy.linalg.solve of the matrix derived from (52), per component."""
    for _ in range(10):
        T = rng.uniform(0.2, 5.0)
        p0, p1, v0, v1 = rng.uniform(-3, 3, (4, 3))
        got = np.array(tr.hermite_coefficients(p0, p1, v0, v1, T))  # (4, 3): a, b, c, d per component
        for j in range(3):
            matrix, rhs = _numeric_system(T, p0[j], p1[j], v0[j], v1[j])
            np.testing.assert_allclose(got[:, j], np.linalg.solve(matrix, rhs), rtol=1e-10, atol=1e-12)
    # and symbolically: the derived solution meets the constraints identically
    system = dtraj.segment_system()
    solved = system["constraints"].subs(system["solution"]).applyfunc(sp.simplify)
    assert solved == sp.zeros(4, 1)


def test_printed_segment_matrix_is_not_the_system(rng):
    """(53) as printed is the Taylor data at one time t, not the two-point system (52)."""
    system = dtraj.segment_system()
    T = system["symbols"]["T"]
    derived = system["matrix"]
    printed = dtraj.printed_system(T)
    assert sp.simplify(derived - printed) != sp.zeros(4, 4)
    assert sp.simplify(derived.det() - printed.det()) != 0  # -T^4 against the constant 12
    assert printed.det() == 12 and sp.degree(derived.det(), T) == 4
    # at t = T they share exactly the position and velocity rows; the printed one has no row at tau = 0
    derived_rows = {tuple(derived.row(k)) for k in range(4)}
    printed_rows = {tuple(printed.row(k)) for k in range(4)}
    assert len(derived_rows & printed_rows) == 2
    assert (1, 0, 0, 0) in derived_rows and (1, 0, 0, 0) not in printed_rows
    # solving the printed matrix with the right side of (52) misses the end conditions
    misses = 0
    for _ in range(20):
        Tn = rng.uniform(0.5, 3.0)
        p0, p1, v0, v1 = rng.uniform(-2, 2, 4)
        _, rhs = _numeric_system(Tn, p0, p1, v0, v1)
        coefficients = np.linalg.solve(np.array(dtraj.printed_system(Tn), dtype=float), rhs)
        ends = np.array([*_segment(coefficients, 0.0), *_segment(coefficients, Tn)])
        error = np.abs(ends - [p0, v0, p1, v1]).max()
        misses += error > 1e-3
    assert misses == 20


@pytest.mark.parametrize("duration", [0.0, -1.0, math.nan, math.inf])
def test_hermite_rejects_bad_duration(duration):
    with pytest.raises(ParameterError) as info:
        tr.hermite_coefficients(0, 1, 0, 0, duration)
    assert isinstance(info.value, ValueError)
    assert info.value.parameter == "segment duration"


@pytest.mark.parametrize("times", [[0.0, 1.0, 1.0], [0.0, 2.0, 1.0], [0.0, math.nan, 2.0]])
def test_cubic_segments_reject_non_increasing_times(times):
    with pytest.raises(ParameterError) as info:
        tr.CubicSegments(np.zeros((3, 3)), times)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("points, times", [
    (np.zeros((1, 3)), [0.0]),  # one way-point is no segment
    (np.zeros((3, 2)), [0.0, 1.0, 2.0]),  # 2-D points
    (np.zeros((3, 3)), [0.0, 1.0]),  # times do not match
])
def test_cubic_segments_reject_bad_shapes(points, times):
    with pytest.raises(ParameterError):
        tr.CubicSegments(points, times)


def test_unknown_scenario_is_a_parameter_error():
    with pytest.raises(ParameterError):
        tr.scenario_trajectory("spiral")
    for name in tr.SCENARIOS:
        pos, vel, acc = tr.scenario_trajectory(name).evaluate([0.0, 1.0])
        assert pos.shape == vel.shape == acc.shape == (2, 3)
        np.testing.assert_allclose(pos[0], [0, 0, tr.PAPER_ALTITUDE])  # every scenario starts at the hover point
