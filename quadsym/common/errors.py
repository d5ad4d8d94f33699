"""Exceptions raised on bad input.

Every error a user can cause subclasses :class:`ValueError`, so callers that
already catch ``ValueError`` keep working, and the CLI turns each into one line
on stderr and exit code 2.
"""

__all__ = ["QuadsymError", "ParameterError", "DesignFileError", "UnknownPresetError", "OutputExistsError", "CompileError"]


class QuadsymError(ValueError):
    """Base class of every input error quadsym raises."""


class ParameterError(QuadsymError):
    """A parameter has a value outside what is allowed.

    The message reads ``"{parameter} must be {allowed}, got {value!r}"``, the repr
    cut to 80 characters. The three parameters are kept as attributes of the same names.

    Parameters
    ----------
    parameter : str
        Name of the offending parameter, as the user spelled it.
    value : object
        The rejected value.
    allowed : str
        Description of what is allowed, with the unit where there is one.
    """

    def __init__(self, parameter, value, allowed):
        self.parameter = parameter
        self.value = value
        self.allowed = allowed
        super().__init__(f"{parameter} must be {allowed}, got {_short_repr(value)}")


def _short_repr(value, limit=80):
    """``repr(value)``, cut to ``limit`` characters (a hostile value must not make a page-long message)."""
    try:
        text = repr(value)
    except ValueError:  # an int beyond Python's digit limit for str()
        return f"<int of {value.bit_length()} bits>" if isinstance(value, int) else f"<{type(value).__name__}>"
    return text if len(text) <= limit else f"{text[:limit - 3]}..."


class DesignFileError(QuadsymError):
    """A design file is missing, unreadable, malformed or has unknown keys."""


class UnknownPresetError(QuadsymError):
    """A vehicle preset name that quadsym does not embed."""


class OutputExistsError(QuadsymError):
    """An output file exists already and overwriting was not allowed."""


class CompileError(RuntimeError):
    """The C compiler failed or is missing (an environment problem, not bad input)."""
