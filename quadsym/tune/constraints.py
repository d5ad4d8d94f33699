"""The constraints of ``quadsym tune``: names, relations, defaults, and ``NAME=VALUE`` parsing."""

import math
from dataclasses import dataclass

from quadsym.common.errors import ParameterError

__all__ = ["Constraint", "CONSTRAINTS", "constraint_limits", "parse_constraints", "check_values"]


@dataclass(frozen=True)
class Constraint:
    """One constraint on a tuned design.

    Parameters
    ----------
    name : str
        As typed after ``--constraint``.
    relation : {"<=", ">="}
        value relation bound.
    default : float
        Default bound (unit ``unit``).
    unit : str
        Unit of the value and the bound ("" dimensionless).
    meaning : str
        What is measured.
    group : str
        ``"loop"`` (linear, per axis), ``"flight"`` (on the missions).
    """

    name: str
    relation: str
    default: float
    unit: str
    meaning: str
    group: str = "loop"


#: Every constraint, in the order they are reported.
CONSTRAINTS = {c.name: c for c in (
    Constraint("decay_margin", ">=", 0.1, "1/s",
               "decay rate of the slowest pole of the complete loop, continuous and sampled"),
    *(Constraint(name, "<=", bound, "", f"largest relative distance of the designed poles in {where}")
      for name, bound, where in (("loop_tolerance", 0.10, "the complete loop (continuous; certificate 10 %)"),
                                 ("sampled_loop_tolerance", 0.10, "the complete loop sampled at the rate"),
                                 ("sampled_tolerance", 0.05, "the sampled outer loop (certificate 5 %)"))),
    Constraint("lag_ratio", ">=", 2.0, "",
               "attitude-lag margin over the inner loop's lag (k in margin >= k x lag)"),
    Constraint("phase_margin", ">=", 30.0, "deg",
               "phase margin of (D s^2 + P s + I)/s H(s), H the inner model's position response"),
    Constraint("overshoot", "<=", 0.20, "",
               "overshoot of the guaranteed response (offset e(0), integrator at -e(0)/lambda) with the inner model"),
    Constraint("tilt", "<=", math.pi / 6, "rad", "largest |phi|, |theta| on the missions (Assumption 3)", "flight"),
    Constraint("thrust", "<=", 0.95, "",
               "largest commanded thrust on the missions over the rotors' maximum 4 t Omega_max^2", "flight"),
)}


def constraint_limits(overrides=None):
    """The bound of every constraint: the defaults with ``overrides`` applied.

    Parameters
    ----------
    overrides : dict, optional
        Name -> bound (units of :data:`CONSTRAINTS`).

    Returns
    -------
    dict
        Name -> bound, every name of :data:`CONSTRAINTS`.

    Raises
    ------
    ParameterError
        An unknown name, or a bound that is not a finite number in range
        (tolerances, ratios and the thrust fraction > 0; the tilt in (0, pi/2) rad;
        the phase margin in [0, 90) deg; the decay margin and overshoot >= 0).
    """
    limits = {name: c.default for name, c in CONSTRAINTS.items()}
    for name, value in (overrides or {}).items():
        if name not in CONSTRAINTS:
            raise ParameterError("--constraint", name, f"one of {', '.join(CONSTRAINTS)}")
        limits[name] = _checked(name, value)
    return limits


def _checked(name, value):
    from quadsym.common.parsing import NUMBER_PATTERN

    if isinstance(value, str) and NUMBER_PATTERN.fullmatch(value) is None:  # float() takes full-width digits too
        raise ParameterError(f"--constraint {name}", value, "a number in ASCII digits (e.g. 0.4, 1e-3)")
    if isinstance(value, bool):
        raise ParameterError(f"--constraint {name}", value, "a number")
    try:
        value = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"--constraint {name}", value, "a number") from None
    ranges = {"tilt": (0.0, math.pi / 2, False), "phase_margin": (0.0, 90.0, True),
              "decay_margin": (0.0, math.inf, True), "overshoot": (0.0, math.inf, True)}
    low, high, closed = ranges.get(name, (0.0, math.inf, False))
    if not (math.isfinite(value) and (value >= low if closed else value > low) and value < high):
        bracket = "[" if closed else "("
        unit = CONSTRAINTS[name].unit
        raise ParameterError(f"--constraint {name}", value,
                             f"a finite number in {bracket}{low:g}, {high:g}){' ' + unit if unit else ''}")
    return value


def parse_constraints(texts):
    """``["tilt=0.4", ...]`` -> ``{"tilt": 0.4, ...}``; names checked against :data:`CONSTRAINTS`.

    Parameters
    ----------
    texts : sequence of str
        Each ``NAME=VALUE`` as typed after ``--constraint``.

    Returns
    -------
    dict
        Name -> bound (units of :data:`CONSTRAINTS`).

    Raises
    ------
    ParameterError
        Not ``NAME=VALUE``, an unknown name (the message lists the allowed
        names), or a bad value.
    """
    out = {}
    for text in texts or ():
        name, sep, value = str(text).partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError("--constraint", text, f"NAME=VALUE with NAME one of {', '.join(CONSTRAINTS)}")
        if name not in CONSTRAINTS:
            raise ParameterError("--constraint", name, f"one of {', '.join(CONSTRAINTS)}")
        if name in out:  # the last one silently winning would hide a typo
            raise ParameterError("--constraint", text, f"each NAME once ({name} is given more than once)")
        out[name] = _checked(name, value.strip())
    return out


def check_values(values, limits):
    """Each constraint's value against its bound.

    Parameters
    ----------
    values : dict
        Name -> measured value (units of :data:`CONSTRAINTS`); a name missing
        (e.g. flights not flown) is skipped.
    limits : dict
        Name -> bound.

    Returns
    -------
    list of dict
        ``name``, ``value``, ``bound``, ``relation``, ``passed`` and ``slack``
        (relative: (bound - value)/|bound| for <=, (value - bound)/|bound| for >=;
        negative when violated).
    """
    rows = []
    for name, c in CONSTRAINTS.items():
        if name not in values or name not in limits:
            continue
        value, bound = float(values[name]), float(limits[name])
        scale = abs(bound) if bound != 0 else 1.0
        slack = (bound - value) / scale if c.relation == "<=" else (value - bound) / scale
        if not math.isfinite(value):
            slack = -math.inf
        rows.append({"name": name, "value": value, "bound": bound, "relation": c.relation,
                     "passed": bool(slack >= 0), "slack": float(slack)})
    return rows
