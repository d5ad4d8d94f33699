"""Load a :class:`~quadsym.design.params.Design` from a TOML file.

Format (every key optional unless said; per-axis values are one number for
all axes or a list of three for x, y, z)::

    name = "my-quad"          # design name
    preset = "ardrone2"       # start from an embedded design; without it,
                              # [vehicle] must give every vehicle key
    [vehicle]
    mass = 0.42               # kg
    g = 9.80665               # m/s^2
    arm_length = 0.18         # m
    thrust_factor = 9.2e-6    # N s^2
    drag_factor = 2.3e-7      # N m s^2
    inertia = [2.2e-3, 2.9e-3, 4.8e-3]   # kg m^2
    max_rotor_speed = 474.0   # rad/s (optional)
    motor_time_constant = 0.02   # s (optional, default 0)
    # or, what an owner knows (quadsym.design.airframe; docs/design-file.md): instead of
    # thrust_factor, drag_factor and inertia, max_thrust = 2.0 (N per motor) or hover_throttle = 0.4,
    # with max_rotor_speed or motor_kv and battery_voltage; the rest derived and labelled

    [design]                  # required without a preset
    wn = [1.26, 1.22, 1.26]   # rad/s
    zeta = [0.60, 0.59, 0.60]
    lam = 0.75                # 1/s; default zeta*wn per axis

    [attitude]                # optional: the builtin attitude loop (41), per roll, pitch, yaw
    wn = [8.0, 8.0, 4.0]      # rad/s
    zeta = 0.8
    lam = [6.4, 6.4, 3.2]     # 1/s; default zeta*wn

    [inner]                   # optional: the inner loop the outer law flies through
    model = "second-order"    # "builtin" (default), "first-order" or "second-order"
    [inner.pitch]             # drives x; [inner.roll] drives y (both required unless builtin)
    wn = 25.0                 # rad/s (second-order)
    zeta = 0.7
    lag_s = 0.072             # s (optional, second-order: a first-order lag in series, e.g. the motors)
    delay_s = 0.01            # s (optional, default 0)
    gain = 1.0                # angle per angle set-point (optional, default 1)
    [inner.pitch.interval]    # optional: the identified interval [lo, hi] of any of the channel's keys
    wn = [23.0, 27.0]         # lo <= value <= hi, finite, in the key's valid range; verify and tune
    delay_s = [0.005, 0.015]  # certify and optimise over its corners and samples
    [inner.roll]
    model = "first-order"     # optional: this channel's own form
    tau_s = 0.05              # s (first-order)
    # [inner.thrust] (drives z; default ideal) and [inner.yaw] (carried, unused) take the same keys

Unknown keys are errors (a mistyped key must not be silently ignored). A
value out of range names its key, e.g. ``inner.pitch.wn``.
:func:`design_to_toml` writes a design as such a file (it loads back equal).
"""

import os
import tomllib
from dataclasses import replace
from pathlib import Path

from quadsym.common.errors import DesignFileError, ParameterError, QuadsymError, UnknownPresetError
from quadsym.common.escape import NAME_RULE, check_name, toml_string
from quadsym.design.airframe import AIRFRAME_KEYS, derive_vehicle
from quadsym.design.inner import AXIS_KEYS, AXIS_KINDS, CHANNELS, INNER_KINDS, InnerAxis, InnerModel
from quadsym.design.params import AXES, DEFAULT_ATTITUDE, AxisDesign, Design, Vehicle
from quadsym.design.presets import preset

__all__ = ["load_design", "design_from_mapping", "design_to_toml", "inner_from_table"]

_MAX_FILE_BYTES = 1 << 20  # a design file is a few hundred bytes; refuse to read a huge one
_TOP_KEYS = {"name", "preset", "vehicle", "design", "attitude", "inner"}
_VEHICLE_KEYS = {
    "mass": "mass",
    "g": "gravity",
    "arm_length": "arm_length",
    "thrust_factor": "thrust_factor",
    "drag_factor": "drag_factor",
    "inertia": "inertia",
    "max_rotor_speed": "max_rotor_speed",
    "motor_time_constant": "motor_time_constant",
}
_OPTIONAL_VEHICLE_KEYS = {"g", "max_rotor_speed", "motor_time_constant"}
_DESIGN_KEYS = {"wn", "zeta", "lam"}
_INNER_KEYS = {"model", *CHANNELS}
_CHANNEL_KEYS = {form: {"model", "interval", *keys} for form, keys in AXIS_KEYS.items()}
_ATTITUDE_AXES = ("roll", "pitch", "yaw")


def _check_keys(where, table, allowed, source):
    if not isinstance(table, dict):
        raise DesignFileError(f"{source}: {where} must be a table, got {type(table).__name__}")
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise DesignFileError(
            f"{source}: unknown key {where + '.' if where != 'top level' else ''}{unknown[0]!r} "
            f"(allowed in {where}: {', '.join(sorted(allowed))})"
        )


def _per_axis(key, value, source):
    if isinstance(value, list):
        if len(value) != 3:
            raise DesignFileError(f"{source}: design.{key} must be one number or a list of 3 (x, y, z), got {len(value)}")
        return list(value)
    return [value] * 3


def _attitude(table, base, source):
    """The attitude designs of an ``[attitude]`` table (roll, pitch, yaw), over ``base``."""
    base = DEFAULT_ATTITUDE if base is None else base
    per_axis = {}
    for key, value in table.items():
        if isinstance(value, list) and len(value) != 3:
            raise DesignFileError(f"{source}: attitude.{key} must be one number or a list of 3 (roll, pitch, yaw), "
                                  f"got {len(value)}")
        per_axis[key] = list(value) if isinstance(value, list) else [value] * 3
    out = []
    for k, (axis, old) in enumerate(zip(_ATTITUDE_AXES, base)):
        wn = per_axis["wn"][k] if "wn" in per_axis else old.natural_frequency
        zeta = per_axis["zeta"][k] if "zeta" in per_axis else old.damping_ratio
        if "lam" in per_axis:
            lam = per_axis["lam"][k]
        else:
            lam = old.lam if "wn" not in per_axis and "zeta" not in per_axis else None
        out.append(AxisDesign(wn, zeta, lam, axis=f"attitude {axis}"))
    return tuple(out)


def _inner(table, source):
    """The :class:`InnerModel` of an ``[inner]`` table; a bad key or value names ``inner.<channel>.<key>``."""
    _check_keys("inner", table, _INNER_KEYS, source)
    kind = table.get("model")
    if kind is None:
        raise DesignFileError(f"{source}: missing key inner.model (one of {', '.join(INNER_KINDS)})")
    if kind not in INNER_KINDS:
        raise DesignFileError(f"{source}: inner.model must be one of {', '.join(INNER_KINDS)}, got {kind!r}")
    channels = {}
    for channel in CHANNELS:
        if channel not in table:
            continue
        sub = table[channel]
        if kind == "builtin":
            raise DesignFileError(f"{source}: inner.{channel} must be absent with inner.model = 'builtin'")
        if not isinstance(sub, dict):
            raise DesignFileError(f"{source}: inner.{channel} must be a table, got {type(sub).__name__}")
        form = sub.get("model", kind)
        if form not in AXIS_KINDS:
            raise DesignFileError(f"{source}: inner.{channel}.model must be one of {', '.join(AXIS_KINDS)}, "
                                  f"got {form!r}")
        _check_keys(f"inner.{channel}", sub, _CHANNEL_KEYS[form], source)
        for key, value in sub.items():
            if key not in ("model", "interval") and (isinstance(value, bool) or not isinstance(value, (int, float))):
                raise DesignFileError(f"{source}: inner.{channel}.{key} must be a number, got {value!r}")
        interval = sub.get("interval", {})
        _check_keys(f"inner.{channel}.interval", interval, AXIS_KEYS[form], source)
        for key, pair in interval.items():
            if not isinstance(pair, list) or len(pair) != 2 or any(
                    isinstance(v, bool) or not isinstance(v, (int, float)) for v in pair):
                raise DesignFileError(f"{source}: inner.{channel}.interval.{key} must be a pair [lo, hi] of numbers, "
                                      f"got {pair!r}")
        try:
            channels[channel] = InnerAxis(form, tau=sub.get("tau_s"), natural_frequency=sub.get("wn"),
                                          damping_ratio=sub.get("zeta"), delay=sub.get("delay_s", 0.0),
                                          gain=sub.get("gain", 1.0), lag=sub.get("lag_s", 0.0),
                                          interval={k: tuple(v) for k, v in interval.items()},
                                          name=f"inner.{channel}")
        except ParameterError as exc:
            raise DesignFileError(f"{source}: {exc}") from exc
    if kind != "builtin":
        for channel in ("roll", "pitch"):
            if channel not in channels:
                raise DesignFileError(f"{source}: missing table inner.{channel} (required with inner.model = "
                                      f"{kind!r})")
    return InnerModel(kind, **channels)


def inner_from_table(table, source="inner"):
    """The :class:`~quadsym.design.inner.InnerModel` of an ``[inner]`` table (parsed TOML or a plain dict).

    The same keys as the design file (``model``; per channel ``model``,
    ``tau_s`` or ``wn``, ``zeta``, ``lag_s``, ``delay_s``, ``gain``), so that a
    fit (``quadsym.identify``) can be turned into a model, or written into a
    design file, in one form.

    Parameters
    ----------
    table : dict
        The table, e.g. ``{"model": "second-order", "pitch": {"wn": 25.0, "zeta": 0.7}, "roll": {...}}``.
    source : str, optional
        Name used in error messages.

    Returns
    -------
    InnerModel
        The validated model.

    Raises
    ------
    DesignFileError
        Unknown or missing keys, wrong types, or values out of range (the key named).
    """
    return _inner(table, source)


def _toml_value(value):
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value))


def design_to_toml(design):
    """A design file (TOML text) that :func:`load_design` reads back as an equal design.

    Written without a preset: every vehicle value, the outer design, the
    attitude design when it is not the default, and the ``[inner]`` table
    when the inner model is not builtin. Floats are written with ``repr``, so
    they come back bit for bit.

    Parameters
    ----------
    design : Design
        The design to write.

    Returns
    -------
    str
        The file's text.
    """
    v = design.vehicle.to_dict()
    lines = [f"name = {_toml_value(design.name)}", "", "[vehicle]"]
    lines += [f"{key} = {_toml_value(v[key])}" for key in _VEHICLE_KEYS]
    axes = design.axes
    lines += ["", "[design]"]
    lines += [f"{key} = {_toml_value([getattr(axes[a], attr) for a in AXES])}"
              for key, attr in (("wn", "natural_frequency"), ("zeta", "damping_ratio"), ("lam", "lam"))]
    if design.attitude != DEFAULT_ATTITUDE:
        lines += ["", "[attitude]"]
        lines += [f"{key} = {_toml_value([getattr(a, attr) for a in design.attitude])}"
                  for key, attr in (("wn", "natural_frequency"), ("zeta", "damping_ratio"), ("lam", "lam"))]
    if not design.inner.builtin:
        table = design.inner.to_table()
        lines += ["", "[inner]", f"model = {_toml_value(table['model'])}"]
        for channel in CHANNELS:
            if channel in table:
                sub = dict(table[channel])
                interval = sub.pop("interval", {})
                lines += ["", f"[inner.{channel}]"]
                lines += [f"{key} = {_toml_value(value)}" for key, value in sub.items()]
                if interval:
                    lines += ["", f"[inner.{channel}.interval]"]
                    lines += [f"{key} = {_toml_value(pair)}" for key, pair in interval.items()]
    return "\n".join(lines) + "\n"


def design_from_mapping(data, source="design"):
    """Build a :class:`Design` from the parsed TOML mapping ``data``.

    Parameters
    ----------
    data : dict
        Parsed TOML document.
    source : str
        Name used in error messages (the file name).

    Returns
    -------
    Design
        The validated design: a preset's values overridden by the mapping's,
        or, without ``preset``, the mapping's own (lam defaults to
        :func:`quadsym.design.params.default_lam` when wn or zeta is given).

    Raises
    ------
    DesignFileError
        Unknown keys, wrong shapes or missing required keys.
    ParameterError
        Values out of range (from :mod:`quadsym.design.params`).
    """
    _check_keys("top level", data, _TOP_KEYS, source)
    vehicle_table = data.get("vehicle", {})
    design_table = data.get("design", {})
    _check_keys("vehicle", vehicle_table, {**_VEHICLE_KEYS, **AIRFRAME_KEYS}, source)
    _check_keys("design", design_table, _DESIGN_KEYS, source)
    attitude_table = data.get("attitude", {})
    _check_keys("attitude", attitude_table, _DESIGN_KEYS, source)
    inner = _inner(data["inner"], source) if "inner" in data else None
    name = data.get("name", "")
    if not isinstance(name, str) or ("name" in data and not name):
        raise DesignFileError(f"{source}: name must be a non-empty string, got {name!r}")
    if name:
        try:
            check_name("name", name)
        except ParameterError:  # the key named, the value shown escaped (it may hold a line break)
            raise DesignFileError(f"{source}: name must be {NAME_RULE}, got {ascii(name[:40])}") from None

    try:
        if "preset" in data:
            try:
                base = preset(data["preset"])
            except UnknownPresetError as exc:  # name the key: the message speaks of the vehicle
                raise DesignFileError(f"{source}: preset: {exc}") from None
            vehicle_table, notes = derive_vehicle(vehicle_table, base.vehicle, source)
            fields = {_VEHICLE_KEYS[k]: v for k, v in vehicle_table.items()}
            vehicle = replace(base.vehicle, name=name or base.vehicle.name, notes={**base.vehicle.notes, **notes},
                              **fields)
            axes = base.axes
            attitude = base.attitude
        else:
            vehicle_table, notes = derive_vehicle(vehicle_table, None, source, complete=True)
            missing = sorted(set(_VEHICLE_KEYS) - set(vehicle_table) - _OPTIONAL_VEHICLE_KEYS)
            if missing:
                alternative = " or max_thrust / hover_throttle" if missing[0] == "thrust_factor" else ""
                raise DesignFileError(f"{source}: missing key vehicle.{missing[0]}{alternative} (required without a "
                                      "preset)")
            for key in ("wn", "zeta"):
                if key not in design_table:
                    raise DesignFileError(f"{source}: missing key design.{key} (required without a preset)")
            fields = {_VEHICLE_KEYS[k]: v for k, v in vehicle_table.items()}
            vehicle = Vehicle(name=name or "custom", notes=notes, **fields)
            axes = None
            attitude = None
        per_axis = {k: _per_axis(k, v, source) for k, v in design_table.items()}
        result = {}
        for i, axis in enumerate(AXES):
            wn = per_axis["wn"][i] if "wn" in per_axis else axes[axis].natural_frequency
            zeta = per_axis["zeta"][i] if "zeta" in per_axis else axes[axis].damping_ratio
            if "lam" in per_axis:
                lam = per_axis["lam"][i]
            elif axes is not None and "wn" not in per_axis and "zeta" not in per_axis:
                lam = axes[axis].lam
            else:
                lam = None
            result[axis] = AxisDesign(wn, zeta, lam, axis=axis)
        if attitude_table:
            attitude = _attitude(attitude_table, attitude, source)
        if inner is None:
            inner = base.inner if "preset" in data else None
        return Design(vehicle, name=name or vehicle.name, attitude=attitude, inner=inner, **result)
    except DesignFileError:
        raise
    except QuadsymError as exc:
        raise DesignFileError(f"{source}: {exc}") from exc


def load_design(path):
    """Read a design from the TOML file at ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        File to read.

    Returns
    -------
    Design
        The design it describes (see :func:`design_from_mapping`).

    Raises
    ------
    DesignFileError
        Missing or unreadable file, malformed TOML, unknown or missing keys,
        or values out of range.
    """
    try:
        name = os.fsdecode(path)
    except TypeError:
        raise DesignFileError(f"design file must be a path (str or os.PathLike), got {type(path).__name__}") from None
    if not name:
        raise DesignFileError("design file name is empty")
    path = Path(name)
    from quadsym.common.files import read_capped

    # a regular file checked on the open descriptor (a FIFO or /dev/zero never blocks or floods), 1 MiB at most
    raw = read_capped(path, _MAX_FILE_BYTES, "design file", error=DesignFileError)
    try:
        text = raw.decode("utf-8")
    except ValueError as exc:
        raise DesignFileError(f"design file {str(path)!r} cannot be read: {exc}") from None
    try:
        data = tomllib.loads(text)
    except (ValueError, RecursionError) as exc:  # TOMLDecodeError, an int beyond 4300 digits, deep nesting
        raise DesignFileError(f"design file {str(path)!r} is not valid TOML: {exc or type(exc).__name__}") from None
    return design_from_mapping(data, source=f"design file {str(path)!r}")
