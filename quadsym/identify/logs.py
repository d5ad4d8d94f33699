"""Readers of flight logs: PX4 ULog files, the CSVs of pyulog's ``ulog2csv``, plain CSVs.

Frames are kept as PX4 logs them: the attitude quaternion ``q = (w, x, y, z)`` (Hamilton)
rotates the body frame (FRD) into the world frame (NED), and roll and pitch are its ZYX Euler
angles. The setpoint angles (``roll_body``, ``pitch_body``, or the Euler angles of ``q_d``) are
in the same frames. Going to a z-up world with an FLU body keeps the sign of roll and changes the
sign of pitch, of the setpoint and of the attitude alike, so the fit setpoint -> angle (a gain,
a dead time and the dynamics) does not depend on the convention.

Every file is checked before it is read: it must be a regular file (a FIFO, a socket or a device
named ``*.csv`` is refused, never opened for a blocking read) no larger than the cap of its kind,
:data:`MAX_CSV_BYTES` (128 MiB, about five hours of a 92 Hz attitude topic) for a CSV and
:data:`MAX_ULOG_BYTES` (1 GiB) for a ULog; a CSV line may be at most :data:`MAX_LINE_BYTES`
(64 KiB: a ulog2csv header of a few hundred columns is a few KiB). A larger file is refused with
one line saying so, before any parsing, so the memory a read takes is bounded by the cap.
"""

import contextlib
import io
import os
import re
import stat
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import IdentificationError

__all__ = ["FlightLog", "MAX_CSV_BYTES", "MAX_LINE_BYTES", "MAX_ULOG_BYTES", "euler_from_quaternion", "read_logs"]

#: Largest CSV read (bytes).
MAX_CSV_BYTES = 128 << 20
#: Largest ULog file read (bytes).
MAX_ULOG_BYTES = 1 << 30
#: Longest line of a CSV (bytes, newline included).
MAX_LINE_BYTES = 64 << 10

_Q = [f"q[{i}]" for i in range(4)]
_QD = [f"q_d[{i}]" for i in range(4)]
_THRUST_BODY = [f"thrust_body[{i}]" for i in range(3)]
_SETPOINT_COLUMNS = ["timestamp", "roll_body", "pitch_body", "thrust", *_QD, *_THRUST_BODY]
_PLAIN = ["t", "roll_sp", "roll", "pitch_sp", "pitch", "thrust", "armed"]
_TOPIC = re.compile(r"^(.*?)_?(vehicle_attitude_setpoint|vehicle_attitude|actuator_armed|vehicle_status)_\d+\.csv$")
_KNOWN = ("plain CSV with t, roll_sp, roll, pitch_sp, pitch (s, rad), or ulog2csv vehicle_attitude "
          "(timestamp, q[0..3]) and vehicle_attitude_setpoint (timestamp, roll_body, pitch_body or q_d[0..3])")


@dataclass
class FlightLog:
    """The signals of one flight, each on its own clock.

    Parameters
    ----------
    source : str
        The file (or files) the log was read from, as given.
    t_att : numpy.ndarray
        Times of the attitude samples (s).
    angles : dict
        ``{"roll": array, "pitch": array}`` attitude angles (rad) at ``t_att``; an axis the log
        does not hold is missing.
    t_sp : numpy.ndarray
        Times of the setpoint samples (s).
    setpoints : dict
        ``{"roll": array, "pitch": array}`` setpoint angles (rad) at ``t_sp``.
    thrust_sp : numpy.ndarray or None
        Normalised collective thrust setpoint (0..1) at ``t_sp``; None when not logged.
    t_armed : numpy.ndarray or None
        Times of the armed-state samples (s); None when not logged.
    armed : numpy.ndarray or None
        Armed state (bool) at ``t_armed``.
    """

    source: str
    t_att: np.ndarray
    angles: dict
    t_sp: np.ndarray
    setpoints: dict
    thrust_sp: np.ndarray = None
    t_armed: np.ndarray = None
    armed: np.ndarray = None


def euler_from_quaternion(q):
    """Roll and pitch, ZYX Euler angles, of unit quaternions.

    Parameters
    ----------
    q : array_like
        Quaternions ``(w, x, y, z)`` (Hamilton, body -> world), shape ``(4, n)``.

    Returns
    -------
    roll, pitch : numpy.ndarray
        ``atan2(2 (w x + y z), 1 - 2 (x^2 + y^2))`` in (-pi, pi] and
        ``asin(2 (w y - z x))`` in [-pi/2, pi/2] (rad).
    """
    w, x, y, z = np.asarray(q, dtype=float)
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    return roll, pitch


def read_logs(paths):
    """Read flight logs: ``.ulg`` files, ulog2csv CSVs, plain CSVs, or directories of them.

    CSVs are recognised by their header, not by their name; the ulog2csv CSVs of one flight are
    paired by the prefix ``ulog2csv`` gives them (or by their directory).

    Parameters
    ----------
    paths : sequence of str or path
        Files or directories.

    Returns
    -------
    list of FlightLog
        One log per flight, in the order found.

    Raises
    ------
    IdentificationError
        A path is missing, a file is unreadable, has columns of no known format, or holds no data.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    if not paths:
        raise IdentificationError("paths must name at least one log file or directory, got none")
    files = []
    for path in map(Path, paths):
        if path.is_dir():
            found = sorted(p for p in path.iterdir() if p.suffix.lower() in (".ulg", ".csv"))
            for p in found:
                _check_regular(p)
            # in a full ulog2csv export, other topics can look alike (vehicle_attitude_groundtruth,
            # mc_virtual_attitude_setpoint): where the topics are named, the names decide
            named = any(_TOPIC.match(p.name) for p in found)
            files += [(p, "named" if named else "scanned") for p in found]
            if not found:
                raise IdentificationError(f"paths: directory {path} holds no .ulg or .csv file")
        elif path.exists():
            _check_regular(path)
            files.append((path, ""))
        else:
            raise IdentificationError(f"paths must be existing files or directories, got {str(path)!r} (no such file or directory)")
    logs, groups = [], {}
    for path, scanned in files:
        if path.suffix.lower() == ".ulg":
            logs.append(_read_ulog(path))
            continue
        kind = _classify(_header(path))
        match = _TOPIC.match(path.name)
        if kind == "plain":
            logs.append(_read_plain(path))
        elif kind and (match or scanned != "named"):
            groups.setdefault((path.parent, match.group(1) if match else ""), []).append((kind, path))
        elif not kind and not scanned:
            raise IdentificationError(f"{path}: columns must be a {_KNOWN}; got {_header(path)[:8]}")
    logs += [_read_ulog2csv(members) for members in groups.values()]
    if not logs:
        raise IdentificationError(f"paths: no flight log found in {[str(p) for p in paths]}; expected a .ulg or a {_KNOWN}")
    return logs


def _check_regular(path):
    """Refuse a path that is not a regular file (``stat`` follows a symbolic link; nothing is opened)."""
    try:
        mode = os.stat(path).st_mode
    except OSError as exc:
        raise IdentificationError(f"{path}: unreadable ({exc.__class__.__name__})") from None
    if not stat.S_ISREG(mode):
        kind = "a FIFO" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode) else \
            "a directory" if stat.S_ISDIR(mode) else "a device or special file"
        raise IdentificationError(f"paths: {path} is {kind}; allowed: regular .ulg and .csv files "
                                  "(or a directory of them)")


def _open_checked(path, cap):
    """An open binary handle of a regular file of at most ``cap`` bytes.

    Opened non-blocking and checked with ``fstat`` on the open descriptor, so a file swapped for
    a FIFO after :func:`_check_regular` is still refused and the open never waits for a writer.
    """
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise IdentificationError(f"{path}: unreadable ({exc.__class__.__name__})") from None
    handle = os.fdopen(fd, "rb")
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        handle.close()
        raise IdentificationError(f"paths: {path} is not a regular file; allowed: regular .ulg and .csv files")
    if info.st_size > cap:
        handle.close()
        raise IdentificationError(f"{path}: a log file may be at most {cap >> 20} MiB, this one is "
                                  f"{info.st_size / 2 ** 20:.1f} MiB; split it or keep only the attitude topics")
    return handle


def _read_bytes(path, cap, limit=None):
    """The bytes of a regular file of at most ``cap`` bytes, or of its first ``limit`` bytes."""
    with _open_checked(path, cap) as handle:
        try:
            data = handle.read(cap + 1 if limit is None else min(limit, cap + 1))
        except OSError as exc:
            raise IdentificationError(f"{path}: unreadable ({exc.__class__.__name__})") from None
    if len(data) > cap:  # grew while read
        raise IdentificationError(f"{path}: a log file may be at most {cap >> 20} MiB")
    return data


def _header(path):
    head = _read_bytes(path, MAX_CSV_BYTES, limit=MAX_LINE_BYTES)
    end = head.find(b"\n")
    if end < 0 and len(head) >= MAX_LINE_BYTES:
        raise IdentificationError(f"{path}: a CSV line may be at most {MAX_LINE_BYTES >> 10} KiB; the first "
                                  "line is longer (not a flight log's header)")
    try:
        line = (head if end < 0 else head[:end]).decode()
    except UnicodeDecodeError as exc:
        raise IdentificationError(f"{path}: unreadable ({exc.__class__.__name__})") from None
    return [name.strip() for name in line.strip().split(",")]


def _text(path):
    """The text of a CSV within the caps: every line at most MAX_LINE_BYTES."""
    data = _read_bytes(path, MAX_CSV_BYTES)
    ends = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == 10)
    longest = int(np.diff(np.concatenate(([-1], ends, [len(data)]))).max())
    if longest > MAX_LINE_BYTES:
        raise IdentificationError(f"{path}: a CSV line may be at most {MAX_LINE_BYTES >> 10} KiB, one is "
                                  f"{longest / 2 ** 10:.0f} KiB")
    try:
        return data.decode()
    except UnicodeDecodeError as exc:
        raise IdentificationError(f"{path}: unreadable ({exc.__class__.__name__})") from None


def _classify(columns):
    names = set(columns)
    if "t" in names and ({"roll_sp", "roll"} <= names or {"pitch_sp", "pitch"} <= names):
        return "plain"
    if "timestamp" not in names:
        return None
    if {"roll_body", "pitch_body"} <= names or set(_QD) <= names:
        return "setpoint"
    if set(_Q) <= names:
        return "attitude"
    if names & {"armed", "arming_state"}:
        return "armed"
    return None


def _load(path, wanted):
    """Columns of ``wanted`` that the CSV has, as float arrays (at least two rows)."""
    columns = _header(path)
    present = [name for name in wanted if name in columns]
    text = _text(path)
    try:
        with warnings.catch_warnings():  # numpy warns on an empty file; reported below
            warnings.simplefilter("ignore")
            table = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2,
                               usecols=[columns.index(name) for name in present])
    except ValueError as exc:
        raise IdentificationError(f"{path}: values must be numbers ({str(exc).splitlines()[0][:80]})") from None
    if table.shape[0] < 2:
        raise IdentificationError(f"{path}: log must hold at least 2 samples, got {table.shape[0]}")
    return {name: table[:, i] for i, name in enumerate(present)}


def _read_plain(path):
    data = _load(path, _PLAIN)
    angles = {a: data[a] for a in ("roll", "pitch") if a in data and f"{a}_sp" in data}
    setpoints = {a: data[f"{a}_sp"] for a in angles}
    t = data["t"]
    armed = data.get("armed")
    return FlightLog(str(path), t, angles, t, setpoints, data.get("thrust"),
                     None if armed is None else t, None if armed is None else armed > 0.5)


def _read_ulog2csv(members):
    by_kind = {}
    for kind, path in members:
        by_kind.setdefault(kind, []).append(path)
    for kind in ("attitude", "setpoint"):
        paths = by_kind.get(kind, [])
        if len(paths) > 1:  # prefer the instance-0 topic PX4 itself names so
            paths = [p for p in paths if p.name.endswith(f"vehicle_{kind.replace('setpoint', 'attitude_setpoint')}_0.csv")] or paths
        if len(paths) != 1:
            names = sorted(str(p) for _, p in members)
            raise IdentificationError(f"paths: a ulog2csv export needs exactly one vehicle_{kind.replace('setpoint', 'attitude_setpoint')} CSV, got {len(paths)} among {names}")
        by_kind[kind] = paths
    att = _load(by_kind["attitude"][0], ["timestamp", *_Q])
    sp = _load(by_kind["setpoint"][0], _SETPOINT_COLUMNS)
    arm = _load(by_kind["armed"][0], ["timestamp", "armed", "arming_state"]) if "armed" in by_kind else None
    source = f"{by_kind['attitude'][0]} + {by_kind['setpoint'][0].name}"
    return _from_topics(source, att, sp, arm)


def _read_ulog(path):
    try:
        from pyulog import ULog
    except ImportError:  # pragma: no cover - pyulog is optional
        raise IdentificationError(f"{path}: reading .ulg needs pyulog (pip install pyulog)") from None
    topics = ["vehicle_attitude", "vehicle_attitude_setpoint", "actuator_armed", "vehicle_status"]
    try:
        with _open_checked(path, MAX_ULOG_BYTES) as handle, contextlib.redirect_stdout(io.StringIO()):
            ulog = ULog(handle, topics)  # pyulog prints its warnings
    except IdentificationError:
        raise
    except Exception as exc:  # pyulog raises several kinds on a bad file
        raise IdentificationError(f"{path}: not a readable ULog file ({exc.__class__.__name__}: {exc})"[:200]) from None
    data = {d.name: {k: np.asarray(v, dtype=float) for k, v in d.data.items()} for d in ulog.data_list if d.multi_id == 0}
    missing = [name for name in topics[:2] if name not in data]
    if missing:
        raise IdentificationError(f"{path}: ULog must log vehicle_attitude and vehicle_attitude_setpoint, missing {missing}")
    arm = data.get("actuator_armed") or data.get("vehicle_status")
    return _from_topics(str(path), data["vehicle_attitude"], data["vehicle_attitude_setpoint"], arm)


def _from_topics(source, att, sp, arm):
    """A FlightLog from the columns of the attitude, setpoint and (optional) armed topics."""
    if not set(_Q) <= set(att):
        raise IdentificationError(f"{source}: vehicle_attitude must have columns q[0..3], got {sorted(att)[:8]}")
    roll, pitch = euler_from_quaternion([att[name] for name in _Q])
    if "roll_body" in sp and "pitch_body" in sp:
        roll_sp, pitch_sp = sp["roll_body"], sp["pitch_body"]
    elif set(_QD) <= set(sp):
        roll_sp, pitch_sp = euler_from_quaternion([sp[name] for name in _QD])
    else:
        raise IdentificationError(f"{source}: vehicle_attitude_setpoint must have roll_body, pitch_body or q_d[0..3]")
    if "thrust" in sp:
        thrust = sp["thrust"]
    elif set(_THRUST_BODY) <= set(sp):
        thrust = np.sqrt(sum(sp[name] ** 2 for name in _THRUST_BODY))
    else:
        thrust = None
    t_armed = armed = None
    if arm is not None and ("armed" in arm or "arming_state" in arm):
        t_armed = arm["timestamp"] * 1e-6
        armed = arm["armed"] > 0.5 if "armed" in arm else arm["arming_state"] == 2
    return FlightLog(source, att["timestamp"] * 1e-6, {"roll": roll, "pitch": pitch},
                     sp["timestamp"] * 1e-6, {"roll": roll_sp, "pitch": pitch_sp}, thrust, t_armed, armed)
