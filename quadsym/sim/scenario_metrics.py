"""The metrics `quadsym simulate` reports for a flown scenario."""

import numpy as np

from quadsym.sim.metrics import cross_track_error, err_percent, error_norms, overshoot, window_mask

__all__ = ["scenario_metrics"]


def _goal_overshoot(result, trajectory):
    """Largest overshoot past any goal point while it is the active goal (m)."""
    t0 = result.track_window[0]
    worst = 0.0
    previous = trajectory.points[0]
    for k, goal in enumerate(trajectory.points):
        start, end = t0 + k * trajectory.hold, t0 + (k + 1) * trajectory.hold
        mask = window_mask(result.t, (start, end))
        if k > 0 and mask.any():
            worst = max(worst, overshoot(result.position[mask], previous, goal))
        previous = goal
    return worst


def _landing_speed(result):
    """Downward speed (m/s) at which the vehicle met the ground after flying, None if it did not land."""
    from quadsym.sim.failures import touchdowns

    after = [speed for t, speed in touchdowns(result.t, result.state) if t > result.track_window[0] and speed > 0]
    return after[0] if after else None


def scenario_metrics(result, scenario):
    """Metrics of one flight over its PATH_TRACK window.

    Parameters
    ----------
    result : SimulationResult
        The flight.
    scenario : str
        The scenario it flew (``quadsym.sim.trajectories.SCENARIOS``).

    Returns
    -------
    dict
        ``err_percent`` (Table 1's Err%, see :mod:`quadsym.sim.metrics`),
        ``rms_error_m``, ``max_error_m`` (over the window), ``overshoot_m``
        (goal-point scenarios: the largest excursion past the active goal;
        None for continuous paths, where it is not defined),
        ``cross_track_max_m`` (square: the largest distance from the square's
        edges after the first goal is reached, Fig. 13), ``max_tilt_rad``
        (whole flight; the vehicle's attitude), ``touchdown_speed_m_s`` (the
        downward speed at which it met the ground after PATH_TRACK began;
        None if it did not land), ``window_s``.
    """
    from quadsym.sim.trajectories import GoalPoints, scenario_trajectory

    trajectory = scenario_trajectory(scenario)
    window = result.track_window
    if isinstance(trajectory, GoalPoints):
        window = (window[0], window[0] + trajectory.duration)
    mask = window_mask(result.t, window)
    if not mask.any():
        from quadsym.common.errors import ParameterError

        raise ParameterError("result", f"a flight of {result.t[-1]:g} s", f"a flight that reaches PATH_TRACK "
                             f"(at {window[0]:g} s)")
    errors = error_norms(result.position[mask], result.desired_position[mask])
    out = {
        "err_percent": err_percent(result.t, result.position, result.desired_position, window),
        "rms_error_m": float(np.sqrt(np.mean(errors**2))),
        "max_error_m": float(errors.max()),
        "overshoot_m": _goal_overshoot(result, trajectory) if isinstance(trajectory, GoalPoints) else None,
        "max_tilt_rad": float(np.max(np.abs(result.state[:, 6:8]))),
        "touchdown_speed_m_s": _landing_speed(result),
        "window_s": [float(window[0]), float(window[1])],
    }
    if scenario == "square":
        corners = np.vstack([[0.0, 0.0, 0.75], trajectory.points])
        corners = corners[[0, 2, 4, 6, 8]]  # the square's corners (goal points 0.5 m apart, side 1 m)
        out["cross_track_max_m"] = cross_track_error(result.position[mask], corners)
    return out
