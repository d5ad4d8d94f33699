"""Argument parsing shared by the ``quadsym`` command and the ``python -m quadsym.*`` entry points.

A usage error is one line on stderr and exit code 2, never a traceback or a
usage block. The helpers turn option text into checked numbers whose errors
name the option.
"""

import argparse
import math
import re
import sys
import weakref

from quadsym.common.checks import positive
from quadsym.common.errors import ParameterError, QuadsymError, _short_repr

__all__ = ["UsageError", "ModuleParser", "CommandParser", "StoreOnce", "NUMBER_PATTERN", "number", "positive_number", "per_axis", "outer_rate",
           "INNER_RATE", "MAX_DURATION"]

#: Inner (plant) rate of every command (Hz); --rate must divide it.
INNER_RATE = 500.0
#: Longest --duration (s): an hour, beyond any micro-UAV battery; longer runs only exhaust memory.
MAX_DURATION = 3600.0


class UsageError(QuadsymError):
    """Bad command-line usage (unknown option, missing value, ...).

    Parameters
    ----------
    message : str
        What is wrong, on one line.
    prog : str, optional
        The program whose usage it is (default: the command's).
    """

    def __init__(self, message, prog=None):
        super().__init__(message)
        self.prog = prog


#: A number as the options spell it: ASCII digits, an optional sign, point and exponent. ``float()`` alone
#: also takes full-width or other Unicode digits, underscores and surrounding blanks: a value that looks
#: different from what is computed with is refused instead.
NUMBER_PATTERN = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)


class StoreOnce(argparse.Action):
    """argparse's ``store``, but an option given twice is a usage error instead of the last one winning.

    Parameters
    ----------
    *args, **kwargs
        As for :class:`argparse.Action`.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._seen = None  # a weak reference to the namespace this option was last stored in

    def __call__(self, parser, namespace, values, option_string=None):
        if self._seen is not None and self._seen() is namespace:
            parser.error(f"argument {'/'.join(self.option_strings)}: given more than once (give it once)")
        self._seen = weakref.ref(namespace)
        setattr(namespace, self.dest, values)


def _register_store_once(parser):
    """Make :class:`StoreOnce` the ``store`` action of ``parser`` (its argument groups share the registry)."""
    parser.register("action", None, StoreOnce)
    parser.register("action", "store", StoreOnce)


class ModuleParser(argparse.ArgumentParser):
    """The parser of the ``python -m quadsym.*`` entry points: a usage error is one line on stderr, exit 2.

    Parameters
    ----------
    *args, **kwargs
        As for :class:`argparse.ArgumentParser`.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        _register_store_once(self)  # an option given twice is an error, not the last one winning

    def fail(self, exc):
        """Report ``exc`` as one line on stderr; the exit code to return (2).

        Parameters
        ----------
        exc : Exception
            The error (a :class:`quadsym.QuadsymError`), its message on one line.

        Returns
        -------
        int
            2.
        """
        print(f"{self.prog}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2

    def error(self, message):
        """Print ``message`` as one line and exit 2.

        Parameters
        ----------
        message : str
            argparse's error text.
        """
        self.exit(2, f"{self.prog}: error: {' '.join(str(message).split())}\n")


class CommandParser(argparse.ArgumentParser):
    """The parser of the ``quadsym`` command: a usage error raises :class:`UsageError` (one line, no usage block).

    Parameters
    ----------
    *args, **kwargs
        As for :class:`argparse.ArgumentParser`.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        _register_store_once(self)  # an option given twice is an error, not the last one winning

    def error(self, message):
        """Raise :class:`UsageError` with argparse's ``message``.

        Parameters
        ----------
        message : str
            argparse's error text.
        """
        raise UsageError(message, prog=self.prog)


def number(option, text):
    """The finite number that ``text`` spells; a :class:`UsageError` naming ``option`` otherwise.

    Parameters
    ----------
    option : str
        The option, e.g. "--rate".
    text : str
        What was typed.

    Returns
    -------
    float
        The number.
    """
    if isinstance(text, str) and text.strip().lstrip("+-").lower() in ("inf", "infinity", "nan"):
        raise UsageError(f"{option} must be a finite number, got {_short_repr(text)}")
    if not isinstance(text, str) or NUMBER_PATTERN.fullmatch(text) is None:
        raise UsageError(f"{option} expects a number in ASCII digits (e.g. 0.25, 1e-3), got {_short_repr(text)}")
    value = float(text)
    if not math.isfinite(value):
        raise UsageError(f"{option} must be a finite number, got {_short_repr(text)}")
    return value


def positive_number(option, text, unit):
    """A finite number > 0 from ``text`` (None stays None); errors name ``option``.

    Parameters
    ----------
    option : str
        The option, e.g. "--mass".
    text : str or None
        What was typed.
    unit : str
        The unit, for the message.

    Returns
    -------
    float or None
        The number.
    """
    return None if text is None else positive(option, number(option, text), unit)


def per_axis(option, text, unit=""):
    """'1.26' -> [1.26]*3; '1.26,1.22,1.0' -> x, y, z, each > 0; anything else is an error.

    Parameters
    ----------
    option : str
        The option, e.g. "--wn".
    text : str or None
        What was typed.
    unit : str, optional
        The unit, for the message.

    Returns
    -------
    list of float or None
        x, y, z.
    """
    if text is None:
        return None
    parts = [part.strip() for part in text.split(",")]
    if len(parts) not in (1, 3):
        raise UsageError(f"{option} takes 1 value or 3 comma-separated values (x,y,z), got {len(parts)}")
    values = [positive_number(option, part, unit) for part in parts]
    return values * 3 if len(values) == 1 else values


def outer_rate(text):
    """--rate: a divisor of the inner rate, at least 1 Hz (at most 500 inner steps per outer step).

    Parameters
    ----------
    text : str
        What was typed.

    Returns
    -------
    float
        The rate (Hz).
    """
    rate = number("--rate", text)
    steps = INNER_RATE / rate if rate > 0 else 0.0
    if not 1.0 <= rate <= INNER_RATE or abs(steps - round(steps)) > 1e-9:
        raise ParameterError("--rate", rate, f"a divisor of the inner rate {INNER_RATE:g} Hz, from 1 to "
                                             f"{INNER_RATE:g} Hz")
    return rate


