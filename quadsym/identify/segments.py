"""Selection of the flight segments of a log, resampled onto one uniform grid.

A grid instant is used when the vehicle flies (armed, where the log says so, and the thrust
setpoint above idle), no angle nor setpoint is beyond ``max_angle`` (a flip wraps roll through
+-pi and is no small-angle response), and both signals were logged around it (no dropout, no NaN). Each
excluded stretch is widened by ``pad_s`` on both sides (take-off, landing and flip transients),
and what is left is cut into segments of at least ``min_duration_s``.

Time is checked before anything is resampled: every timestamp must be finite, and within a
record time must increase. A jump back (a clock reset, two logs joined) or a gap longer than
``max_gap_s`` in the attitude record ends a stretch; each stretch gets its own grid, so a stray
timestamp far away (t = 1e8 s in a minute of flight) adds one short stretch, never a grid across
the gap. More jumps back than :data:`MAX_BACK_SHARE` of the steps is reversed or shuffled time
and is refused, as is a grid of more than :data:`MAX_GRID` instants.
"""

from dataclasses import dataclass, field

import numpy as np

from . import IdentificationError

__all__ = ["MAX_BACK_SHARE", "MAX_GRID", "Segment", "Selection", "select_segments", "windows"]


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
        ``{"reason": "ground" | "flip" | "gap" | "time jumps back", "window_s": [t0, t1]}`` per
        stretch left out (before padding; s); for a jump back, the times before and after it.
    warnings : list of str
        Lines about the log's time (jumps back).
    """

    dt: float
    segments: list = field(default_factory=list)
    excluded: list = field(default_factory=list)
    warnings: list = field(default_factory=list)


def _runs(mask):
    """(start, stop) index pairs of the runs of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return list(zip(edges[::2], edges[1::2]))


def _dilate(mask, n):
    if n <= 0 or not mask.any():
        return mask
    kernel = np.ones(2 * n + 1)
    return np.convolve(mask.astype(float), kernel, mode="same") > 0.5


#: Most grid instants of one log (about six hours at 92 Hz): a grid step far below the logging
#: interval is refused before anything is allocated.
MAX_GRID = 2_000_000
#: Largest share of the time steps of a record that may go back: a few jumps back (a clock
#: reset, logs joined) split the segments; more is reversed or shuffled time, refused.
MAX_BACK_SHARE = 0.01


def _epochs(t, record, source, strict=True):
    """Index arrays of the stretches of a record whose time increases, split where it jumps back.

    A repeated timestamp is dropped (the first sample kept). Non-finite timestamps, and (when
    ``strict``: the attitude and setpoint records, not the few samples of the armed state) more
    jumps back than :data:`MAX_BACK_SHARE` of the steps, are refused.
    """
    t = np.asarray(t, dtype=float)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise IdentificationError(f"{source}: {record} timestamps must be finite, got {t[bad[0]]} at sample "
                                  f"{bad[0]} ({bad.size} such)")
    steps = np.diff(t)
    back = np.flatnonzero(steps < 0)
    if strict and back.size > MAX_BACK_SHARE * max(steps.size, 1):
        raise IdentificationError(f"{source}: {record} timestamps must increase; {back.size} of {steps.size} "
                                  "steps go back (reversed or shuffled time)")
    keep = np.concatenate(([True], steps != 0))
    cuts = np.concatenate(([0], back + 1, [t.size]))
    return [np.flatnonzero(keep[i:k]) + i for i, k in zip(cuts[:-1], cuts[1:]) if k > i]


def _count(t, epoch, t0, t1):
    return int(np.searchsorted(t[epoch], t1, side="right") - np.searchsorted(t[epoch], t0))


def _best(epochs, t, t0, t1):
    """The epoch (index array) with the most samples in ``[t0, t1]``, or None when none has one."""
    counts = [_count(t, e, t0, t1) for e in epochs]
    return epochs[int(np.argmax(counts))] if counts and max(counts) > 0 else None


def _covering(epochs, t, t0, t1):
    """Indices, in time order, of the samples of a record that cover ``[t0, t1]`` (one before ``t0`` kept
    for the hold): from each epoch the part inside, the largest first, leaving out a part that overlaps
    one taken in time (after a jump back the same times come twice: one of them is used). A stray
    timestamp far away is in no part; the samples on both sides of it are. None when no sample is inside."""
    parts = []
    for e in epochs:
        a = max(int(np.searchsorted(t[e], t0)) - 1, 0)
        b = int(np.searchsorted(t[e], t1, side="right"))
        if b > a and t[e[a]] <= t1:
            parts.append(e[a:b])
    taken = []
    for part in sorted(parts, key=len, reverse=True):
        lo, hi = t[part[0]], t[part[-1]]
        if all(hi < t[q[0]] or lo > t[q[-1]] for q in taken):
            taken.append(part)
    if not taken:
        return None
    idx = np.concatenate(taken)
    return idx[np.argsort(t[idx], kind="stable")]


def _held(epochs, t, t0, t1):
    """The epoch of a sparsely logged state (armed) over ``[t0, t1]``: the one with most samples
    inside, else the latest one started before ``t0`` (its last value holds); None if none."""
    inside = _best(epochs, t, t0, t1)
    if inside is not None:
        return inside
    before = [e for e in epochs if t[e[0]] <= t0]
    return max(before, key=lambda e: t[e[-1]]) if before else None


def _stretches(t, epochs, max_gap_s):
    """(index array, reason it ended) of the attitude stretches: epochs split at gaps > max_gap_s."""
    out = []
    for epoch in epochs:
        cuts = np.concatenate(([0], np.flatnonzero(np.diff(t[epoch]) > max_gap_s) + 1, [epoch.size]))
        out += [(epoch[i:k], "gap") for i, k in zip(cuts[:-1], cuts[1:])]
        out[-1] = (out[-1][0], "time jumps back")
    return out


def select_segments(log, dt=None, idle_thrust=0.1, max_angle=1.0, pad_s=0.5, min_duration_s=3.0, max_gap_s=0.1):
    """Resample a flight log onto a uniform grid per stretch of increasing time and select its flight segments.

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
        Non-finite, reversed or shuffled timestamps, a grid over :data:`MAX_GRID` instants, or
        attitude and setpoint records that do not overlap in time.
    """
    axes = list(log.angles)
    t_att, t_sp = np.asarray(log.t_att, dtype=float), np.asarray(log.t_sp, dtype=float)
    att_epochs = _epochs(t_att, "attitude", log.source)
    sp_epochs = _epochs(t_sp, "setpoint", log.source)
    has_armed = log.armed is not None and len(log.armed)
    t_arm = np.asarray(log.t_armed, dtype=float) if has_armed else None
    arm_epochs = _epochs(t_arm, "armed-state", log.source, strict=False) if has_armed else []
    if dt is None:
        steps = np.concatenate([np.diff(t_att[e]) for e in att_epochs])
        dt = float(np.median(steps)) if steps.size else 0.0
    if not np.isfinite(dt) or dt <= 0:
        raise IdentificationError(f"dt must be a positive grid step in seconds, got {dt!r}")
    selection = Selection(dt=dt)
    grids, total = [], 0
    stretches = _stretches(t_att, att_epochs, max_gap_s)
    for k, (idx, ended) in enumerate(stretches):
        if k + 1 < len(stretches):
            t_next = float(t_att[stretches[k + 1][0][0]])
            selection.excluded.append({"reason": ended, "window_s": [float(t_att[idx[-1]]), t_next]})
        sp_idx = _covering(sp_epochs, t_sp, t_att[idx[0]], t_att[idx[-1]]) if idx.size > 1 else None
        if sp_idx is None:
            continue
        ta, ts = t_att[idx], t_sp[sp_idx]
        start = ta[np.searchsorted(ta, max(ta[0], ts[0]))] if ts[0] <= ta[-1] else np.inf
        stop = min(ta[-1], ts[-1])
        if not stop - start >= dt:
            continue
        n = int(np.floor((stop - start) / dt + 1e-9)) + 1
        total += n
        if total > MAX_GRID:
            raise IdentificationError(f"dt: a grid step of {dt:.6g} s gives more than {MAX_GRID} grid instants in "
                                      f"{log.source}; allowed: a step near the logging interval")
        grids.append((idx, sp_idx, start, n))
    jumps = [e for e in selection.excluded if e["reason"] == "time jumps back"]
    if jumps:
        selection.warnings.append(f"{log.source}: time jumps back {len(jumps)} time(s) (first at "
                                  f"{jumps[0]['window_s'][0]:.3f} s to {jumps[0]['window_s'][1]:.3f} s); "
                                  "each jump ends a segment")
    if not grids:
        raise IdentificationError(f"{log.source}: attitude and setpoint must overlap in time, they do not")
    for idx, sp_idx, start, n in grids:
        t = start + dt * np.arange(n)
        arm_idx = _held(arm_epochs, t_arm, t[0], t[-1]) if has_armed else None
        _select(selection, log, axes, t, idx, sp_idx, arm_idx, idle_thrust, max_angle, pad_s, min_duration_s,
                max_gap_s)
    selection.excluded.sort(key=lambda e: e["window_s"][0])
    return selection


def _select(selection, log, axes, t, idx, sp_idx, arm_idx, idle_thrust, max_angle, pad_s, min_duration_s, max_gap_s):
    """Resample one stretch onto its grid ``t`` and append its segments and excluded stretches."""
    dt = selection.dt
    t_att, t_sp = np.asarray(log.t_att, dtype=float)[idx], np.asarray(log.t_sp, dtype=float)[sp_idx]
    # Zero-order hold with rounding: a setpoint change lands on the nearest grid instant, so the
    # grid adds no mean dead time to the one identified.
    i_sp = np.searchsorted(t_sp, t + dt / 2, side="right") - 1
    i_sp = np.clip(i_sp, 0, t_sp.size - 1)
    setpoints = {a: np.asarray(log.setpoints[a])[sp_idx][i_sp] for a in axes}
    angles = {a: np.interp(t, t_att, np.asarray(log.angles[a])[idx]) for a in axes}
    j = np.clip(np.searchsorted(t_att, t, side="right"), 1, t_att.size - 1)
    gap = (t_att[j] - t_att[j - 1] > max_gap_s) | (t - t_sp[i_sp] > max_gap_s)
    gap |= ~np.isfinite(np.vstack([*setpoints.values(), *angles.values()])).all(axis=0)  # NaN: not logged
    ground = np.zeros(t.size, bool)
    if log.thrust_sp is not None:
        ground |= np.asarray(log.thrust_sp)[sp_idx][i_sp] <= idle_thrust
    if arm_idx is not None:
        t_arm, armed = np.asarray(log.t_armed, dtype=float)[arm_idx], np.asarray(log.armed)[arm_idx]
        ground |= ~armed[np.clip(np.searchsorted(t_arm, t, side="right") - 1, 0, t_arm.size - 1)].astype(bool)
    flip = np.zeros(t.size, bool)
    for a in axes:
        flip |= (np.abs(angles[a]) > max_angle) | (np.abs(setpoints[a]) > max_angle)
    flip &= ~ground  # a tilted vehicle on the ground is not flipping
    for reason, mask in (("ground", ground), ("flip", flip), ("gap", gap)):
        selection.excluded += [{"reason": reason, "window_s": [float(t[i]), float(t[k - 1])]} for i, k in _runs(mask)]
    pad = int(round(pad_s / dt))
    used = ~(_dilate(ground, pad) | _dilate(flip, pad) | _dilate(gap, pad))
    for i, k in _runs(used):
        if (k - i - 1) * dt >= min_duration_s:
            selection.segments.append(Segment(log.source, t[i:k], {a: s[i:k] for a, s in setpoints.items()},
                                              {a: y[i:k] for a, y in angles.items()}))


def windows(segment, length_s=30.0, overlap=0.5):
    """Index ranges of the windows of a segment: fixed length, overlapping, the last one ending at its end.

    Parameters
    ----------
    segment : Segment
        The segment.
    length_s : float
        Window length (s); a segment shorter than 1.5 windows is one window.
    overlap : float
        Share of a window (0 <= overlap < 1) that the next one repeats.

    Returns
    -------
    list of tuple
        ``(i0, i1)`` slices of the segment's grid, in time order.
    """
    if not length_s > 0 or not 0 <= overlap < 1:
        raise IdentificationError(f"window must be a positive length in s with an overlap in [0, 1), got "
                                  f"{length_s!r}, {overlap!r}")
    n_all = segment.t.size
    dt = float(segment.t[1] - segment.t[0]) if n_all > 1 else 1.0
    n = max(int(round(length_s / dt)), 2)
    if n_all < 1.5 * n:
        return [(0, n_all)]
    step = max(int(round(n * (1 - overlap))), 1)
    starts = list(range(0, n_all - n + 1, step))
    if starts[-1] + n < n_all:
        starts.append(n_all - n)
    return [(i, i + n) for i in starts]
