"""Tracking metrics of a simulated (or flown) path, each with its aggregation stated.

Table 1 of the paper gives Err% = ||xi_d - xi|| / ||xi_d|| * 100 without
saying how it is aggregated over time. Here it is the *time average of the
instantaneous ratio* over the samples in the window [t0, t0 + 4 pi] (the
paper's window: from entering PATH_TRACK at 10 s for one period), at the
outer rate, with no time shift. :func:`err_percent_shifted` gives the variant
with the tracked path shifted in time to overlap the desired one (the paper
says its data "are shifted to overlap on the desired path").
"""

import numpy as np

__all__ = ["window_mask", "err_percent", "err_percent_shifted", "error_norms", "overshoot", "cross_track_error",
           "polyline_distance"]


def window_mask(t, window):
    """Boolean mask of the samples with window[0] <= t <= window[1].

    Parameters
    ----------
    t : array_like
        Sample times (s).
    window : (float, float)
        Start and end time (s), both included (to 1e-9 s).

    Returns
    -------
    numpy.ndarray of bool
        True for the samples in the window.
    """
    t = np.asarray(t)
    return (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)


def error_norms(position, desired):
    """||xi_d - xi|| per sample (m).

    Parameters
    ----------
    position : array_like, shape (N, 3)
        Flown positions xi (m).
    desired : array_like, shape (N, 3)
        Desired positions xi_d (m).

    Returns
    -------
    numpy.ndarray, shape (N,)
        Euclidean error of each sample (m).
    """
    return np.linalg.norm(np.asarray(desired) - np.asarray(position), axis=1)


def err_percent(t, position, desired, window):
    """Err% of Table 1: 100 * mean over the window of ||xi_d - xi|| / ||xi_d||.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s).
    position : numpy.ndarray, shape (N, 3)
        Flown positions (m).
    desired : numpy.ndarray, shape (N, 3)
        Desired positions (m); nonzero in the window.
    window : (float, float)
        Start and end time of the average (s).

    Returns
    -------
    float
        Err% (percent).
    """
    m = window_mask(t, window)
    return float(100.0 * np.mean(error_norms(position[m], desired[m]) / np.linalg.norm(desired[m], axis=1)))


def err_percent_shifted(t, position, desired, window, max_shift=1.0):
    """Err% after shifting the tracked path in time (0 <= shift <= max_shift s) to overlap the desired one.

    The shift is a whole number of sample intervals (the median of diff(t)).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s), evenly spaced.
    position : numpy.ndarray, shape (N, 3)
        Flown positions (m).
    desired : numpy.ndarray, shape (N, 3)
        Desired positions (m).
    window : (float, float)
        Start and end time of the average (s), in the desired path's time.
    max_shift : float, optional
        Largest shift tried (s). Default 1.

    Returns
    -------
    (float, float)
        The smallest Err% and the shift (s) that gives it.
    """
    t = np.asarray(t)
    dt = float(np.median(np.diff(t)))
    best = (err_percent(t, position, desired, window), 0.0)
    m = window_mask(t, window)
    idx = np.nonzero(m)[0]
    for lag in range(1, int(max_shift / dt) + 1):
        shifted = idx + lag
        shifted = shifted[shifted < len(t)]
        base = idx[: len(shifted)]
        ratio = np.linalg.norm(desired[base] - position[shifted], axis=1) / np.linalg.norm(desired[base], axis=1)
        value = float(100.0 * np.mean(ratio))
        if value < best[0]:
            best = (value, lag * dt)
    return best


def overshoot(position, start, goal):
    """Largest excursion beyond ``goal`` along the direction start -> goal (m); 0 if none.

    Parameters
    ----------
    position : array_like, shape (N, 3)
        Flown positions (m).
    start : sequence of 3 floats
        Where the step started (m).
    goal : sequence of 3 floats
        The step's goal (m).

    Returns
    -------
    float
        Overshoot (m); 0 if ``start`` equals ``goal``.
    """
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    direction = goal - start
    length = np.linalg.norm(direction)
    if length == 0:
        return 0.0
    along = (np.asarray(position) - goal) @ (direction / length)
    return float(max(along.max(), 0.0))


def polyline_distance(points, vertices):
    """Distance (m) of each point to the polyline through ``vertices``.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Points (m).
    vertices : array_like, shape (V, 3)
        Polyline vertices in order (m), V >= 2.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Distance of each point to the nearest segment (m).
    """
    points = np.asarray(points, dtype=float)
    vertices = np.asarray(vertices, dtype=float)
    best = np.full(len(points), np.inf)
    for a, b in zip(vertices[:-1], vertices[1:]):
        ab = b - a
        denom = float(ab @ ab)
        s = np.clip(((points - a) @ ab) / denom, 0.0, 1.0) if denom > 0 else np.zeros(len(points))
        best = np.minimum(best, np.linalg.norm(points - (a + s[:, None] * ab), axis=1))
    return best


def cross_track_error(position, vertices):
    """Largest distance (m) of the flown path from the polyline ``vertices`` (Fig. 13's maximum error).

    Parameters
    ----------
    position : array_like, shape (N, 3)
        Flown positions (m).
    vertices : array_like, shape (V, 3)
        Polyline vertices in order (m), V >= 2.

    Returns
    -------
    float
        The largest :func:`polyline_distance` (m).
    """
    return float(polyline_distance(position, vertices).max())
