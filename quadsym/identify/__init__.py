"""System identification of the closed-loop attitude response from flight logs.

The room holds the readers of PX4 flight logs (:mod:`.logs`: ULog files, the CSVs of pyulog's
``ulog2csv``, plain CSVs; regular files within size caps), the selection of flight segments
on checked time and their resampling onto uniform grids (:mod:`.segments`), the least-squares
fit of a low-order model with dead time from the attitude setpoint to the attitude angle
(:mod:`.fit`), the interval of the parameters over windows of the flight (:mod:`.interval`),
synthetic logs from known models for the tests (:mod:`.synthetic`), and the core of the
``quadsym identify`` command (:mod:`.command`). Importing the room is cheap: SciPy, Matplotlib and pyulog are imported by the
functions that need them.

May import ``quadsym.common`` … ``quadsym.missions`` (it needs only ``quadsym.common``); the
design file it writes is read by ``quadsym.design.design_file``.
"""

from quadsym.common import errors as _errors
from quadsym.common.errors import QuadsymError

__all__ = ["IdentificationError", "OutputExistsError"]


class IdentificationError(QuadsymError):
    """A flight log or an option of the identification is unusable.

    The message is one line naming the parameter (or the file) and what is allowed.
    """


class OutputExistsError(IdentificationError, _errors.OutputExistsError):
    """The output directory exists already and overwriting it was not asked for."""
