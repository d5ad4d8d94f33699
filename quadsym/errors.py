"""Exceptions raised on bad input.

Every error a user can cause subclasses :class:`ValueError`, so callers that
already catch ``ValueError`` keep working, and the CLI turns each into one line
on stderr and exit code 2.
"""

__all__ = ["QuadsymError", "ParameterError", "DesignFileError", "UnknownPresetError"]


class QuadsymError(ValueError):
    """Base class of every input error quadsym raises."""


class ParameterError(QuadsymError):
    """A parameter has a value outside what is allowed.

    Attributes
    ----------
    parameter : str
        Name of the offending parameter, as the user spelled it.
    value : object
        The rejected value.
    allowed : str
        Description of what is allowed.
    """

    def __init__(self, parameter, value, allowed):
        self.parameter = parameter
        self.value = value
        self.allowed = allowed
        super().__init__(f"{parameter} must be {allowed}, got {value!r}")


class DesignFileError(QuadsymError):
    """A design file is missing, unreadable, malformed or has unknown keys."""


class UnknownPresetError(QuadsymError):
    """A vehicle preset name that quadsym does not embed."""
