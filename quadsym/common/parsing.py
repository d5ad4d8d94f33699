"""Argument parsing shared by the ``quadsym`` command and the ``python -m quadsym.*`` entry points.

A usage error is one line on stderr and exit code 2, never a traceback or a
usage block. The helpers turn option text into checked numbers whose errors
name the option.
"""

import argparse
import math
import sys

from quadsym.common.checks import positive
from quadsym.common.errors import ParameterError, QuadsymError, _short_repr

__all__ = ["UsageError", "ModuleParser", "CommandParser", "number", "positive_number", "per_axis", "outer_rate",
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


class ModuleParser(argparse.ArgumentParser):
    """The parser of the ``python -m quadsym.*`` entry points: a usage error is one line on stderr, exit 2.

    Parameters
    ----------
    *args, **kwargs
        As for :class:`argparse.ArgumentParser`.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)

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
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"{option} expects a number, got {_short_repr(text)}") from None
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


