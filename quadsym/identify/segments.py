"""Selection of the flight segments of a log, resampled onto one uniform grid.

A grid instant is used when the vehicle flies (armed, where the log says so, and the thrust
setpoint above idle), no angle nor setpoint is beyond ``max_angle`` (a flip wraps roll through
+-pi and is no small-angle response), and both signals were logged around it (no dropout, no NaN). Each
excluded stretch is widened by ``pad_s`` on both sides (take-off, landing and flip transients),
and what is left is cut into segments of at least ``min_duration_s``.
"""

from dataclasses import dataclass, field

import numpy as np

from . import IdentificationError

__all__ = ["Segment", "Selection", "select_segments"]


@dataclass
class Segment:
    """One contiguous stretch of flight on a uniform grid.

    Parameters
    ----------
    source : str
        The log the segment comes from.
    t : numpy.ndarray
        Grid instants (s, log clock), uniformly spaced.
    setpoints : dict
        ``{axis: array}`` setpoint angles (rad), zero-order hold of the logged setpoint.
    angles : dict
        ``{axis: array}`` attitude angles (rad), linear interpolation of the logged attitude.
    """

    source: str
    t: np.ndarray
    setpoints: dict
    angles: dict

    @property
    def window(self):
        """First and last grid instant (s), as a list ``[t0, t1]``."""
        return [float(self.t[0]), float(self.t[-1])]


@dataclass
class Selection:
    """The segments of one log and the stretches left out.

    Parameters
    ----------
    dt : float
        Grid step (s).
    segments : list of Segment
        The flight segments, in time order.
    excluded : list of dict
        ``{"reason": "ground" | "flip" | "gap", "window_s": [t0, t1]}`` per stretch left out
        (before padding; s).
    """

    dt: float
    segments: list = field(default_factory=list)
    excluded: list = field(default_factory=list)


def _runs(mask):
    """(start, stop) index pairs of the runs of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return list(zip(edges[::2], edges[1::2]))


def _dilate(mask, n):
    if n <= 0 or not mask.any():
        return mask
    kernel = np.ones(2 * n + 1)
    return np.convolve(mask.astype(float), kernel, mode="same") > 0.5


def _increasing(t, *values):
    t, keep = np.unique(np.asarray(t, dtype=float), return_index=True)
    return (t, *[None if v is None else np.asarray(v)[keep] for v in values])


def select_segments(log, dt=None, idle_thrust=0.1, max_angle=1.0, pad_s=0.5, min_duration_s=3.0, max_gap_s=0.1):
    """Resample a flight log onto a uniform grid and select its flight segments.

    Parameters
    ----------
    log : FlightLog
        The log, as :func:`quadsym.identify.logs.read_logs` gives it.
    dt : float, optional
        Grid step (s); default the median attitude sample interval, which puts the grid on the
        attitude samples of a regularly logged flight.
    idle_thrust : float
        Normalised thrust setpoint (0..1) at or below which the vehicle counts as on the ground.
    max_angle : float
        Largest roll or pitch, measured or set (rad), of a used instant; larger is a flip.
    pad_s : float
        Margin (s) by which each excluded stretch is widened on both sides.
    min_duration_s : float
        Shortest segment kept (s).
    max_gap_s : float
        Longest interval between two logged samples (s) that is bridged; longer is a dropout.

    Returns
    -------
    Selection
        The grid step, the segments and the excluded stretches.

    Raises
    ------
    IdentificationError
        The attitude and setpoint records do not overlap in time.
    """
    t_att, *att = _increasing(log.t_att, *log.angles.values())
    t_sp, thrust, *sp = _increasing(log.t_sp, log.thrust_sp, *log.setpoints.values())
    axes = list(log.angles)
    if dt is None:
        dt = float(np.median(np.diff(t_att))) if t_att.size > 1 else 0.0
    if not np.isfinite(dt) or dt <= 0:
        raise IdentificationError(f"dt must be a positive grid step in seconds, got {dt!r}")
    start = t_att[np.searchsorted(t_att, max(t_att[0], t_sp[0]))] if t_sp[0] <= t_att[-1] else np.inf
    stop = min(t_att[-1], t_sp[-1])
    if not stop - start >= dt:
        raise IdentificationError(f"{log.source}: attitude and setpoint must overlap in time, they do not")
    t = start + dt * np.arange(int(np.floor((stop - start) / dt + 1e-9)) + 1)
    # Zero-order hold with rounding: a setpoint change lands on the nearest grid instant, so the
    # grid adds no mean dead time to the one identified.
    i_sp = np.searchsorted(t_sp, t + dt / 2, side="right") - 1
    i_sp = np.clip(i_sp, 0, t_sp.size - 1)
    setpoints = {a: s[i_sp] for a, s in zip(axes, sp)}
    angles = {a: np.interp(t, t_att, y) for a, y in zip(axes, att)}
    j = np.clip(np.searchsorted(t_att, t, side="right"), 1, t_att.size - 1)
    gap = (t_att[j] - t_att[j - 1] > max_gap_s) | (t - t_sp[i_sp] > max_gap_s)
    gap |= ~np.isfinite(np.vstack([*setpoints.values(), *angles.values()])).all(axis=0)  # NaN: not logged
    ground = np.zeros(t.size, bool)
    if thrust is not None:
        ground |= thrust[i_sp] <= idle_thrust
    if log.armed is not None and len(log.armed):
        t_arm, armed = _increasing(log.t_armed, log.armed)
        ground |= ~armed[np.clip(np.searchsorted(t_arm, t, side="right") - 1, 0, t_arm.size - 1)].astype(bool)
    flip = np.zeros(t.size, bool)
    for a in axes:
        flip |= (np.abs(angles[a]) > max_angle) | (np.abs(setpoints[a]) > max_angle)
    flip &= ~ground  # a tilted vehicle on the ground is not flipping
    selection = Selection(dt=dt)
    for reason, mask in (("ground", ground), ("flip", flip), ("gap", gap)):
        selection.excluded += [{"reason": reason, "window_s": [float(t[i]), float(t[k - 1])]} for i, k in _runs(mask)]
    selection.excluded.sort(key=lambda e: e["window_s"][0])
    pad = int(round(pad_s / dt))
    used = ~(_dilate(ground, pad) | _dilate(flip, pad) | _dilate(gap, pad))
    for i, k in _runs(used):
        if (k - i - 1) * dt >= min_duration_s:
            selection.segments.append(Segment(log.source, t[i:k], {a: s[i:k] for a, s in setpoints.items()},
                                              {a: y[i:k] for a, y in angles.items()}))
    return selection
