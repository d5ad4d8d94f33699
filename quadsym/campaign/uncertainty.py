"""What a campaign does not know: the distributions each flight's vehicle and disturbances are drawn from.

Each uncertain quantity has a distribution, given as a table (the same keys
in Python and in a TOML file, ``quadsym campaign --uncertainty FILE``)::

    [mass]                      # plant mass over the design's (-)
    dist = "normal"
    rel_std = 0.05              # std = rel_std * mean; mean defaults to 1 for a ratio
    [gust]                      # peak of a 1 - cosine gust, fraction of m g (-)
    dist = "uniform"
    low = 0.0
    high = 0.15
    [motor_time_constant]       # real over design motor lag (-)
    dist = "lognormal"
    rel_std = 0.3               # the standard deviation of its logarithm; median = mean
    [noise]
    dist = "fixed"
    value = 0.0

``dist`` is one of ``fixed`` (``value``), ``normal`` (``mean``, and ``std`` or
``rel_std``; drawn values are clipped to mean +- 4 std), ``uniform`` (``low``,
``high``) or ``lognormal`` (``mean``: the median, ``rel_std``: the std of the
logarithm). A quantity the file does not name keeps its default
(:data:`QUANTITIES`); ``default = false`` at the top of the file turns every
unnamed quantity to its nominal value (no uncertainty) instead. Unknown
tables or keys, and a distribution that can reach values the quantity cannot
have (a mass ratio <= 0, a probability >= 1), are errors naming the key.

The draws of flight ``k`` of a campaign of seed ``S`` come from
``numpy.random.default_rng(SeedSequence(S, spawn_key=(k,)))`` (the k-th child
of ``SeedSequence(S).spawn``), in the order of :data:`QUANTITIES`, then the
seed of the flight's noise and packet-loss draws: a flight is re-flown from ``(S, k)``
alone, whatever ran the other flights.
"""

import math

import numpy as np

from quadsym.common.errors import ParameterError

__all__ = ["QUANTITIES", "DEFAULT_UNCERTAINTY", "uncertainty_from_mapping", "load_uncertainty", "draw_flight"]

#: name -> (count, what it is, unit, lowest allowed, highest allowed, nominal, default distribution).
#: The bounds are open (None: unbounded) except where said: ``"[0"`` allows 0. The defaults are
#: ASSUMPTIONS of an identified indoor vehicle: a few percent on what a scale and a thrust stand
#: measure, more on inertia and drag, a 30 % spread of the motor lag, light air, a mocap-grade link.
QUANTITIES = {
    "mass": (1, "plant mass over the design's (-)", "-", 0.0, None, 1.0, {"dist": "normal", "rel_std": 0.05}),
    "inertia": (3, "each principal moment over the design's, drawn per axis (-); each moment is then capped "
                   "at the sum of the other two (a rigid body)", "-", 0.0, None, 1.0,
                {"dist": "normal", "rel_std": 0.10}),
    "thrust_factor": (1, "rotor thrust factor over the design's (-)", "-", 0.0, None, 1.0,
                      {"dist": "normal", "rel_std": 0.05}),
    "drag_factor": (1, "rotor drag factor over the design's (-)", "-", 0.0, None, 1.0,
                    {"dist": "normal", "rel_std": 0.10}),
    "arm_length": (1, "arm length over the design's (-)", "-", 0.0, None, 1.0, {"dist": "normal", "rel_std": 0.02}),
    "motor_time_constant": (1, "motor time constant over the design's (-)", "-", 0.0, None, 1.0,
                            {"dist": "lognormal", "rel_std": 0.3}),
    "rotor_efficiency": (4, "thrust fraction of each rotor (-), at most 1.5", "-", 0.0, 1.5, 1.0,
                         {"dist": "normal", "rel_std": 0.02}),
    "wind": (1, "steady horizontal wind force, fraction of the design's m g (-)", "-", "[0", None, 0.0,
             {"dist": "uniform", "low": 0.0, "high": 0.02}),
    "wind_direction": (1, "where the wind blows to, from the x axis (rad)", "rad", None, None, 0.0,
                       {"dist": "uniform", "low": 0.0, "high": 2 * math.pi}),
    "gust": (1, "peak of a horizontal 1 - cosine gust, fraction of the design's m g (-)", "-", "[0", None, 0.0,
             {"dist": "uniform", "low": 0.0, "high": 0.1}),
    "gust_direction": (1, "where the gust pushes to, from the x axis (rad)", "rad", None, None, 0.0,
                       {"dist": "uniform", "low": 0.0, "high": 2 * math.pi}),
    "gust_start": (1, "when the gust begins (s)", "s", "[0", None, 14.0,
                   {"dist": "uniform", "low": 10.0, "high": 20.0}),
    "gust_duration": (1, "how long the gust lasts (s)", "s", 0.0, None, 2.0,
                      {"dist": "uniform", "low": 1.0, "high": 3.0}),
    "noise": (1, "standard deviation of the position noise (m)", "m", "[0", None, 0.0,
              {"dist": "uniform", "low": 0.0, "high": 0.005}),
    "drop_rate": (1, "probability that a position packet is lost (-), below 1", "-", "[0", 1.0, 0.0,
                  {"dist": "uniform", "low": 0.0, "high": 0.1}),
    "offset": (2, "x and y of the take-off point off the origin (m)", "m", None, None, 0.0,
               {"dist": "normal", "std": 0.05}),
    "yaw": (1, "yaw at take-off (rad)", "rad", None, None, 0.0, {"dist": "normal", "std": 0.1}),
}

_KEYS = {"fixed": {"value"}, "normal": {"mean", "std", "rel_std"}, "uniform": {"low", "high"},
         "lognormal": {"mean", "rel_std"}}

#: The default distributions, normalised (every quantity, every key).
DEFAULT_UNCERTAINTY = None  # filled below


def _number(where, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(where, value, "a finite number")
    try:
        number = float(value)
    except OverflowError:  # an int beyond a double's range
        raise ParameterError(where, value, "a finite number within a double's range") from None
    if not math.isfinite(number):
        raise ParameterError(where, value, "a finite number")
    return number


def _support(dist):
    """Smallest and largest value the normalised ``dist`` can draw."""
    kind = dist["dist"]
    if kind == "fixed":
        return dist["value"], dist["value"]
    if kind == "uniform":
        return dist["low"], dist["high"]
    if kind == "normal":
        return dist["mean"] - 4 * dist["std"], dist["mean"] + 4 * dist["std"]
    return math.nextafter(0.0, 1.0), math.inf  # lognormal: (0, inf)


def _normalise(name, table, where):
    """One quantity's distribution checked and with every key filled in."""
    count, _, unit, low, high, nominal, _ = QUANTITIES[name]
    if not isinstance(table, dict):
        raise ParameterError(f"{where}[{name}]", table, "a table with dist = fixed, normal, uniform or lognormal")
    kind = table.get("dist")
    if kind not in _KEYS:
        raise ParameterError(f"{where}[{name}] dist", kind, "one of 'fixed', 'normal', 'uniform', 'lognormal'")
    unknown = sorted(set(table) - _KEYS[kind] - {"dist"})
    if unknown:
        raise ParameterError(f"{where}[{name}] {unknown[0]}", table[unknown[0]],
                             f"not a key of dist = {kind} (its keys: {', '.join(sorted(_KEYS[kind]))})")
    values = {key: _number(f"{where}[{name}] {key}", value) for key, value in table.items() if key != "dist"}
    out = {"dist": kind}
    if kind == "fixed":
        if "value" not in values:
            raise ParameterError(f"{where}[{name}] value", None, f"given for dist = fixed ({unit})")
        out["value"] = values["value"]
    elif kind == "uniform":
        for key in ("low", "high"):
            if key not in values:
                raise ParameterError(f"{where}[{name}] {key}", None, f"given for dist = uniform ({unit})")
        if not values["low"] <= values["high"]:
            raise ParameterError(f"{where}[{name}] high", values["high"], f"at least low = {values['low']:g}")
        out.update(low=values["low"], high=values["high"])
    else:
        mean = values.get("mean", nominal)
        if kind == "normal":
            if ("std" in values) == ("rel_std" in values):
                raise ParameterError(f"{where}[{name}] std", values.get("std"), "given, or rel_std, not both")
            std = values["std"] if "std" in values else values["rel_std"] * abs(mean)
            key = "std" if "std" in values else "rel_std"
            if std < 0:
                raise ParameterError(f"{where}[{name}] {key}", values[key], "a number >= 0")
            out.update(mean=mean, std=std)
        else:
            if "rel_std" not in values or values["rel_std"] < 0:
                raise ParameterError(f"{where}[{name}] rel_std", values.get("rel_std"),
                                     "a number >= 0 (the std of the logarithm) for dist = lognormal")
            if mean <= 0:
                raise ParameterError(f"{where}[{name}] mean", mean, "a median > 0 for dist = lognormal")
            out.update(mean=mean, rel_std=values["rel_std"])
    lowest, highest = _support(out)
    closed = low == "[0"
    bottom = 0.0 if closed else low
    if bottom is not None and (lowest < bottom or (not closed and lowest <= bottom)):
        what = "values >= 0" if closed else f"values > {bottom:g}"
        raise ParameterError(f"{where}[{name}]", table, f"a distribution of {what} ({unit}); this one reaches "
                                                         f"{lowest:g} (normal: mean - 4 std)")
    if high is not None and (highest > high if name == "rotor_efficiency" else highest >= high):
        raise ParameterError(f"{where}[{name}]", table, f"a distribution of values below {high:g} ({unit}); this "
                                                         f"one reaches {highest:g}")
    return out


def uncertainty_from_mapping(data, where="uncertainty"):
    """The campaign's distributions from a mapping (a parsed TOML file), the defaults filling the rest.

    Parameters
    ----------
    data : dict
        ``{quantity: {"dist": ..., ...}}`` for some of :data:`QUANTITIES`, and
        optionally ``default = false`` (unnamed quantities at their nominal
        value instead of their default distribution).
    where : str
        Prefix of the error messages (the file name).

    Returns
    -------
    dict
        Every quantity of :data:`QUANTITIES` with its normalised distribution.

    Raises
    ------
    ParameterError
        An unknown quantity or key, a missing key, a value that is not a
        number, or a distribution reaching values the quantity cannot have;
        the message names the table and key.
    """
    if not isinstance(data, dict):
        raise ParameterError(where, data, "a mapping of quantity tables")
    use_default = data.get("default", True)
    if not isinstance(use_default, bool):
        raise ParameterError(f"{where} default", use_default, "true or false")
    unknown = sorted(set(data) - set(QUANTITIES) - {"default"})
    if unknown:
        raise ParameterError(f"{where}[{unknown[0]}]", data[unknown[0]],
                             "one of the quantities " + ", ".join(QUANTITIES))
    out = {}
    for name, spec in QUANTITIES.items():
        nominal, default = spec[5], spec[6]
        table = data.get(name, default if use_default else {"dist": "fixed", "value": nominal})
        out[name] = _normalise(name, table, where)
    return out


def load_uncertainty(path):
    """Read an uncertainty TOML file (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    dict
        As :func:`uncertainty_from_mapping`.

    Raises
    ------
    ParameterError
        Not a regular file (a FIFO, a device), over 1 MiB, not valid TOML (or TOML Python
        cannot parse: ints beyond 4300 digits, arrays nested too deep), or its content is
        refused (the key named); ``quadsym.common.small_files``.
    OSError
        The file cannot be read.
    """
    from pathlib import Path

    from quadsym.common.small_files import load_small_toml

    where = f"--uncertainty {Path(path).name}"
    return uncertainty_from_mapping(load_small_toml(path, where), where=f"{where}: ")


DEFAULT_UNCERTAINTY = uncertainty_from_mapping({})


def _draw(rng, dist, count):
    kind = dist["dist"]
    if kind == "fixed":
        return np.full(count, dist["value"])
    if kind == "uniform":
        return rng.uniform(dist["low"], dist["high"], count)
    if kind == "normal":
        z = np.clip(rng.standard_normal(count), -4.0, 4.0)
        return dist["mean"] + dist["std"] * z
    return dist["mean"] * np.exp(dist["rel_std"] * rng.standard_normal(count))


def draw_flight(uncertainty, seed, flight):
    """The drawn quantities of flight ``flight`` of a campaign of seed ``seed``.

    Parameters
    ----------
    uncertainty : dict
        From :func:`uncertainty_from_mapping`.
    seed : int
        The campaign's seed (>= 0).
    flight : int
        The flight's index (>= 0).

    Returns
    -------
    dict
        Plain floats: ``mass``, ``inertia_x/y/z``, ``thrust_factor``,
        ``drag_factor``, ``arm_length``, ``motor_time_constant`` (ratios, -),
        ``rotor_efficiency_1..4`` (-), ``wind``, ``gust`` (fractions of m g, -),
        ``wind_direction``, ``gust_direction`` (rad), ``gust_start``,
        ``gust_duration`` (s), ``noise`` (m), ``drop_rate`` (-), ``offset_x``,
        ``offset_y`` (m), ``yaw`` (rad) and ``seed`` (the flight's noise seed).
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(flight,)))
    drawn = {}
    for name, (count, *_rest) in QUANTITIES.items():
        values = _draw(rng, uncertainty[name], count)
        if count == 1:
            drawn[name] = float(values[0])
        else:
            suffixes = {3: ("x", "y", "z"), 4: ("1", "2", "3", "4"), 2: ("x", "y")}[count]
            drawn.update({f"{name}_{s}": float(v) for s, v in zip(suffixes, values)})
    drawn["seed"] = int(rng.integers(0, 2**31 - 1))
    return drawn
