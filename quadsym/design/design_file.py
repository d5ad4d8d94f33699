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

    [design]                  # required without a preset
    wn = [1.26, 1.22, 1.26]   # rad/s
    zeta = [0.60, 0.59, 0.60]
    lam = 0.75                # 1/s; default zeta*wn per axis

Unknown keys are errors (a mistyped key must not be silently ignored).
"""

import os
import tomllib
from dataclasses import replace
from pathlib import Path

from quadsym.common.errors import DesignFileError, QuadsymError, UnknownPresetError
from quadsym.design.params import AXES, AxisDesign, Design, Vehicle
from quadsym.design.presets import preset

__all__ = ["load_design", "design_from_mapping"]

_MAX_FILE_BYTES = 1 << 20  # a design file is a few hundred bytes; refuse to read a huge one
_TOP_KEYS = {"name", "preset", "vehicle", "design"}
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
    _check_keys("vehicle", vehicle_table, _VEHICLE_KEYS, source)
    _check_keys("design", design_table, _DESIGN_KEYS, source)
    name = data.get("name", "")
    if not isinstance(name, str) or ("name" in data and not name):
        raise DesignFileError(f"{source}: name must be a non-empty string, got {name!r}")

    try:
        if "preset" in data:
            try:
                base = preset(data["preset"])
            except UnknownPresetError as exc:  # name the key: the message speaks of the vehicle
                raise DesignFileError(f"{source}: preset: {exc}") from None
            fields = {_VEHICLE_KEYS[k]: v for k, v in vehicle_table.items()}
            vehicle = replace(base.vehicle, name=name or base.vehicle.name, **fields)
            axes = base.axes
            attitude = base.attitude
        else:
            missing = sorted(set(_VEHICLE_KEYS) - set(vehicle_table) - _OPTIONAL_VEHICLE_KEYS)
            if missing:
                raise DesignFileError(f"{source}: missing key vehicle.{missing[0]} (required without a preset)")
            for key in ("wn", "zeta"):
                if key not in design_table:
                    raise DesignFileError(f"{source}: missing key design.{key} (required without a preset)")
            fields = {_VEHICLE_KEYS[k]: v for k, v in vehicle_table.items()}
            vehicle = Vehicle(name=name or "custom", **fields)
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
        return Design(vehicle, name=name or vehicle.name, attitude=attitude, **result)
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
    try:
        if path.is_dir():
            raise IsADirectoryError
        if path.exists() and not path.is_file():  # a device or FIFO: could block or never end
            raise DesignFileError(f"design file {str(path)!r} is not a regular file")
        with path.open("rb") as stream:
            raw = stream.read(_MAX_FILE_BYTES + 1)
        if len(raw) > _MAX_FILE_BYTES:
            raise DesignFileError(f"design file {str(path)!r} is larger than {_MAX_FILE_BYTES} bytes")
        text = raw.decode("utf-8")
    except FileNotFoundError:
        raise DesignFileError(f"design file {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise DesignFileError(f"design file {str(path)!r} is a directory") from None
    except (OSError, ValueError) as exc:  # ValueError: not UTF-8, or a NUL byte in the name
        if isinstance(exc, DesignFileError):
            raise
        raise DesignFileError(f"design file {str(path)!r} cannot be read: {exc}") from None
    try:
        data = tomllib.loads(text)
    except (ValueError, RecursionError) as exc:  # TOMLDecodeError, an int beyond 4300 digits, deep nesting
        raise DesignFileError(f"design file {str(path)!r} is not valid TOML: {exc or type(exc).__name__}") from None
    return design_from_mapping(data, source=f"design file {str(path)!r}")
