"""Synthetic flight logs from known closed-loop models, for the tests of the identification.

The truth is simulated independently of :mod:`.fit`: the setpoint is held between its own
samples (not a grid), delayed exactly, and the state is propagated in modal coordinates from
event to event (each setpoint change and each attitude sample). A flight has a ground
stretch (thrust 0, disarmed for its first half; the pilot moves the sticks, the vehicle does not
move) at both ends and, optionally, a roll flip through +-pi. The log can be written as a plain
CSV, as the CSVs of pyulog's ``ulog2csv``, and as a ULog file.
"""

import struct
from pathlib import Path

import numpy as np

from .logs import FlightLog

__all__ = ["synthetic_flight", "join_flights", "write_plain_csv", "write_ulog2csv", "write_ulog", "quaternion_from_euler"]

_YAW = 0.7  # rad, a constant heading (so the Euler extraction sees a non-trivial quaternion)


def _excitation(kind, level, t, rng):
    if kind == "none" or level == 0:
        return np.zeros_like(t)
    if kind == "chirp":  # 0.2 -> 4 Hz logarithmic sweep
        f0, f1, span = 0.2, 4.0, t[-1] - t[0]
        k = np.log(f1 / f0) / span
        return level * np.sin(2 * np.pi * f0 * (np.exp(k * (t - t[0])) - 1) / k)
    hold = 0.25 if kind == "prbs" else 0.8
    n = int((t[-1] - t[0]) / hold) + 2
    if kind == "prbs":
        levels = level * np.where(rng.random(n) < 0.5, -1.0, 1.0)
    elif kind == "steps":
        levels = rng.uniform(-level, level, n)
    else:
        raise ValueError(f"excitation kind must be steps, prbs, chirp or none, got {kind!r}")
    return levels[((t - t[0]) / hold).astype(int)]


def _truth_response(model, p, t_sp, u, t_out):
    """Exact response at ``t_out`` to ``u`` held from each ``t_sp`` on, delayed; rest at 0.

    Propagated in modal coordinates, ``z' = lambda z + b u`` per pole (the truths have distinct,
    non-zero poles): an independent route from the fitter's discretisation.
    """
    if model == "second-order":
        a = np.array([[0.0, 1.0], [-p["wn"] ** 2, -2 * p["zeta"] * p["wn"]]])
        b, c = np.array([0.0, p["wn"] ** 2]), np.array([p["gain"], 0.0])
    else:
        a, b, c = np.array([[-1 / p["tau_s"]]]), np.array([1 / p["tau_s"]]), np.array([p["gain"]])
    lam, vectors = np.linalg.eig(a.astype(complex))
    b_modal, c_modal = np.linalg.solve(vectors, b.astype(complex)), c @ vectors
    switch = t_sp + p["delay_s"]
    events = np.unique(np.concatenate([switch[switch < t_out[-1]], t_out]))
    i = np.searchsorted(switch, events, side="right") - 1  # the held level after each event
    level = np.where(i >= 0, u[np.clip(i, 0, None)], 0.0)
    decay = np.exp(np.outer(np.diff(events), lam))  # per interval and pole
    drive = (decay - 1.0) / lam * b_modal * level[:-1, None]
    z, states = np.zeros(lam.size, complex), [np.zeros(lam.size, complex)]
    for k in range(decay.shape[0]):
        z = decay[k] * z + drive[k]
        states.append(z)
    return (np.array(states)[np.searchsorted(events, t_out)] @ c_modal).real


def synthetic_flight(truth, model="second-order", excitation=None, flight_s=60.0, ground_s=4.0, flip_at_s=None,
                     attitude_hz=92.0, setpoint_hz=47.0, noise_rad=0.002, seed=0):
    """A flight log of a vehicle whose closed-loop attitude response is a known model.

    Parameters
    ----------
    truth : dict
        ``{axis: {parameter: value}}`` per axis ("roll", "pitch") in the names of
        :data:`quadsym.identify.fit.MODELS` (wn rad/s, tau_s s, delay_s s).
    model : {"second-order", "first-order"}
        The model structure of the truth.
    excitation : dict, optional
        ``{axis: (kind, level_rad)}`` with kind "steps", "prbs", "chirp" or "none" and the
        setpoint level (rad); default PRBS of 0.2 rad on roll, steps of 0.15 rad on pitch.
    flight_s : float
        Flying time (s) between the two ground stretches.
    ground_s : float
        Length (s) of each ground stretch (thrust 0, sticks moving, vehicle still).
    flip_at_s : float, optional
        Start (s after take-off) of a 0.6 s roll flip through +-pi; none by default.
    attitude_hz : float
        Attitude logging rate (Hz).
    setpoint_hz : float
        Setpoint logging rate (Hz), on the same clock.
    noise_rad : float
        Standard deviation (rad) of the white noise on the logged attitude.
    seed : int
        Seed of the random generator.

    Returns
    -------
    log : FlightLog
        The log (times from 1 s after boot, in s, rounded to whole microseconds as PX4 logs them).
    info : dict
        ``{"ground_s": [[t0, t1], [t0, t1]], "flip_s": [t0, t1] or None, "flight_s": [t0, t1]}``.
    """
    rng = np.random.default_rng(seed)
    excitation = excitation or {"roll": ("prbs", 0.2), "pitch": ("steps", 0.15)}
    t_end = 1.0 + 2 * ground_s + flight_s
    t_att = np.round(np.arange(1.0, t_end, 1.0 / attitude_hz) * 1e6) * 1e-6
    t_sp = np.round(np.arange(1.0 + 0.37 / setpoint_hz, t_end, 1.0 / setpoint_hz) * 1e6) * 1e-6
    take_off, landing = 1.0 + ground_s, 1.0 + ground_s + flight_s
    flying_sp, flying_att = (t_sp >= take_off) & (t_sp < landing), (t_att >= take_off) & (t_att < landing)
    angles, setpoints = {}, {}
    for axis, params in truth.items():
        kind, level = excitation.get(axis, ("none", 0.0))
        sp = _excitation(kind, level, t_sp, rng)
        turn = np.zeros_like(sp)
        if flip_at_s is not None and axis == "roll":  # one turn, the excitation going on around it
            turn = 2 * np.pi * np.clip((t_sp - take_off - flip_at_s) / 0.6, 0.0, 1.0)
        # the turn through a unity-gain path: a vehicle ends a flip level whatever the gain
        u = sp + turn / params["gain"]
        sp = sp + turn
        flying = _truth_response(model, params, t_sp[flying_sp], u[flying_sp], t_att[flying_att])
        y = np.full(t_att.size, 0.03)  # the vehicle standing slightly tilted on the ground
        y[flying_att] = flying
        y += noise_rad * rng.standard_normal(t_att.size)
        angles[axis], setpoints[axis] = np.angle(np.exp(1j * y)), np.angle(np.exp(1j * sp))
    thrust = np.where(flying_sp, 0.38 + 0.03 * np.sin(t_sp), 0.0)
    t_arm = np.arange(1.0, t_end, 0.5)
    armed = (t_arm >= 1.0 + ground_s / 2) & (t_arm < landing + ground_s / 2)
    log = FlightLog("synthetic", t_att, angles, t_sp, setpoints, thrust, t_arm, armed)
    flip = None if flip_at_s is None else [take_off + flip_at_s, take_off + flip_at_s + 0.6]
    return log, {"ground_s": [[1.0, take_off], [landing, t_end]], "flip_s": flip, "flight_s": [take_off, landing]}


def join_flights(logs, pause_s=1.0):
    """One log of several flights flown one after the other (a vehicle that changes between them).

    Parameters
    ----------
    logs : sequence of FlightLog
        Logs as :func:`synthetic_flight` gives them (each with its armed state and thrust).
    pause_s : float
        Time (s) between the end of one log and the start of the next.

    Returns
    -------
    log : FlightLog
        The flights on one clock, each shifted to start ``pause_s`` after the previous one ends.
    offsets : list of float
        The shift (s) of each flight's times.
    """
    offsets, shift = [], 0.0
    for log in logs:
        offsets.append(shift)
        shift += float(max(log.t_att[-1], log.t_sp[-1], log.t_armed[-1])) - 1.0 + pause_s

    def cat(get, shifted=False):
        return np.concatenate([get(log) + (o if shifted else 0.0) for log, o in zip(logs, offsets)])

    axes = list(logs[0].angles)
    joined = FlightLog("synthetic", cat(lambda g: g.t_att, True), {a: cat(lambda g: g.angles[a]) for a in axes},
                       cat(lambda g: g.t_sp, True), {a: cat(lambda g: g.setpoints[a]) for a in axes},
                       cat(lambda g: g.thrust_sp), cat(lambda g: g.t_armed, True), cat(lambda g: g.armed))
    return joined, offsets


def quaternion_from_euler(roll, pitch, yaw):
    """Quaternion of ZYX Euler angles.

    Parameters
    ----------
    roll, pitch, yaw : array_like
        Euler angles (rad).

    Returns
    -------
    numpy.ndarray
        ``(w, x, y, z)``, shape ``(4, n)``.
    """
    cr, sr = np.cos(np.asarray(roll) / 2), np.sin(np.asarray(roll) / 2)
    cp, sp = np.cos(np.asarray(pitch) / 2), np.sin(np.asarray(pitch) / 2)
    cy, sy = np.cos(np.asarray(yaw) / 2), np.sin(np.asarray(yaw) / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def _on_attitude_clock(log, values):
    i = np.clip(np.searchsorted(log.t_sp, log.t_att, side="right") - 1, 0, log.t_sp.size - 1)
    return np.asarray(values)[i]


def write_plain_csv(log, path, with_thrust=True):
    """Write the plain CSV ``t, roll_sp, roll, pitch_sp, pitch[, thrust]`` on the attitude clock.

    Parameters
    ----------
    log : FlightLog
        The log (both axes).
    path : str or path
        File to write.
    with_thrust : bool
        Add the thrust setpoint column (0..1), zero-order held.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    columns = {"t": log.t_att}
    for axis in ("roll", "pitch"):
        columns[f"{axis}_sp"] = _on_attitude_clock(log, log.setpoints[axis])
        columns[axis] = log.angles[axis]
    if with_thrust:
        columns["thrust"] = _on_attitude_clock(log, log.thrust_sp)
    path = Path(path)
    np.savetxt(path, np.column_stack(list(columns.values())), delimiter=",", header=",".join(columns),
               comments="", fmt="%.9g")
    return path


def _topics(log):
    """(name, msg_id, ULog format, {column: int or float array}) of the three topics."""
    us = lambda t: np.round(np.asarray(t) * 1e6).astype(np.int64)  # noqa: E731
    q = quaternion_from_euler(log.angles["roll"], log.angles["pitch"], _YAW)
    q_d = quaternion_from_euler(log.setpoints["roll"], log.setpoints["pitch"], _YAW)
    att = {"timestamp": us(log.t_att), **{f"q[{i}]": q[i] for i in range(4)}}
    sp = {"timestamp": us(log.t_sp), "roll_body": log.setpoints["roll"], "pitch_body": log.setpoints["pitch"],
          "thrust_body[0]": 0 * log.thrust_sp, "thrust_body[1]": 0 * log.thrust_sp, "thrust_body[2]": -log.thrust_sp,
          **{f"q_d[{i}]": q_d[i] for i in range(4)}}
    arm = {"timestamp": us(log.t_armed), "armed": log.armed.astype(np.int64)}
    return [("vehicle_attitude", 0, "uint64_t timestamp;float[4] q;", att),
            ("vehicle_attitude_setpoint", 1,
             "uint64_t timestamp;float roll_body;float pitch_body;float[3] thrust_body;float[4] q_d;", sp),
            ("actuator_armed", 2, "uint64_t timestamp;bool armed;", arm)]


def write_ulog2csv(log, directory, prefix="synthetic"):
    """Write the CSVs pyulog's ``ulog2csv`` would write, one per topic.

    Parameters
    ----------
    log : FlightLog
        The log (both axes).
    directory : str or path
        Existing directory to write into.
    prefix : str
        File name prefix (``ulog2csv`` uses the ULog's name).

    Returns
    -------
    list of pathlib.Path
        The files written: ``{prefix}_{topic}_0.csv``.
    """
    written = []
    for name, _, _, columns in _topics(log):
        path = Path(directory) / f"{prefix}_{name}_0.csv"
        np.savetxt(path, np.column_stack(list(columns.values())), delimiter=",", header=",".join(columns),
                   comments="", fmt=["%d"] + ["%.9g"] * (len(columns) - 1))
        written.append(path)
    return written


def write_ulog(log, path):
    """Write a minimal valid ULog file (format version 1) of the log.

    Header (magic, version, start time), flag bits, one format and one subscription per topic,
    then the data messages in time order; little endian throughout, as the ULog specification
    says. pyulog reads it back.

    Parameters
    ----------
    log : FlightLog
        The log (both axes).
    path : str or path
        The ``.ulg`` file to write.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    def message(kind, payload):
        return struct.pack("<HB", len(payload), ord(kind)) + payload

    topics = _topics(log)
    start = int(min(columns["timestamp"][0] for *_, columns in topics))
    out = bytearray(b"ULog\x01\x12\x35\x01" + struct.pack("<Q", start))
    out += message("B", bytes(16) + struct.pack("<3Q", 0, 0, 0))
    out += message("I", bytes([len(b"char[9] sys_name")]) + b"char[9] sys_namesynthetic")
    for name, _, fields, _ in topics:
        out += message("F", f"{name}:{fields}".encode())
    for name, msg_id, _, _ in topics:
        out += message("A", struct.pack("<BH", 0, msg_id) + name.encode())
    records = []
    for name, msg_id, _, columns in topics:
        packer = struct.Struct("<HQ" + {"vehicle_attitude": "4f", "vehicle_attitude_setpoint": "9f",
                                        "actuator_armed": "?"}[name])
        values = list(columns.values())
        for row in range(len(values[0])):
            fields = [v[row] for v in values[1:]]
            fields = [bool(f) for f in fields] if name == "actuator_armed" else [float(f) for f in fields]
            records.append((int(values[0][row]), msg_id, message("D", packer.pack(msg_id, int(values[0][row]), *fields))))
    records.sort(key=lambda r: (r[0], r[1]))
    out += b"".join(r[2] for r in records)
    path = Path(path)
    path.write_bytes(bytes(out))
    return path
