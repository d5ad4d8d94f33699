"""Checks of single numbers shared by every room: finite, positive; each error names the parameter."""

import math
from numbers import Real

from quadsym.common.errors import ParameterError

#: positive and finite are the two short forms every room uses; real_number documents them.
__all__ = ["real_number"]


def real_number(name, value, unit, positive=False):
    """``value`` as a float if it is a finite real number (and > 0 when ``positive``).

    Parameters
    ----------
    name : str
        The parameter's name, as the user spelled it.
    value : object
        The value to check.
    unit : str
        Its unit, for the message ("" for none).
    positive : bool, optional
        Also require ``value > 0``. Default False.

    Returns
    -------
    float
        The value.

    Raises
    ------
    ParameterError
        Not a real number, not finite, too large for a float, or not > 0 when required.
    """
    allowed = "a finite number" + (" > 0" if positive else "") + (f" ({unit})" if unit else "")
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(name, value, allowed)
    try:
        value = float(value)
    except OverflowError:  # an int (or Fraction) too large for a float
        raise ParameterError(name, value, allowed) from None
    if not math.isfinite(value) or (positive and value <= 0.0):
        raise ParameterError(name, value, allowed)
    return value


def positive(name, value, unit):
    """:func:`real_number` with ``positive=True``: a finite number > 0 (see there)."""
    return real_number(name, value, unit, positive=True)


def finite(name, value, unit):
    """:func:`real_number`: a finite number of any sign (see there)."""
    return real_number(name, value, unit)
