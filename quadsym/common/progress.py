"""Progress of long work (over about 2 s) on a terminal: silent unless a front end turns it on.

The library reports through :func:`status` and :func:`bar`; nothing is shown until
:func:`enable` is called, which the ``quadsym`` command does only when stderr is a
terminal and neither ``--json`` nor ``--quiet`` is given. So pipes, JSON output and
programs that use the API stay quiet. Bars are tqdm's, on stderr.
"""

import sys
from contextlib import contextmanager

__all__ = ["enable", "enabled", "status", "bar", "wanted"]

_STATE = {"on": False}


def wanted(json_output=False, quiet=False, stream=None):
    """Whether progress should be shown: a terminal, and neither JSON output nor quiet.

    Parameters
    ----------
    json_output : bool, optional
        The command prints JSON.
    quiet : bool, optional
        ``--quiet`` was given.
    stream : file, optional
        Where progress goes (default ``sys.stderr``).

    Returns
    -------
    bool
        True to show progress.
    """
    stream = sys.stderr if stream is None else stream
    return bool(getattr(stream, "isatty", lambda: False)()) and not json_output and not quiet


def enable(on=True):
    """Turn progress output on or off (off when the program starts).

    Parameters
    ----------
    on : bool, optional
        Show progress from now on.
    """
    _STATE["on"] = bool(on)


def enabled():
    """Whether progress is shown.

    Returns
    -------
    bool
        True after ``enable(True)``.
    """
    return _STATE["on"]


def status(message):
    """One line on stderr saying what is being done (when progress is on).

    Parameters
    ----------
    message : str
        E.g. "compiling the closed loop to C (first run only, then cached)".
    """
    if _STATE["on"]:
        print(f"quadsym: {message}", file=sys.stderr, flush=True)


class _Silent:
    def update(self, n=1):
        pass


@contextmanager
def bar(total, label, unit="it"):
    """A progress bar (tqdm) on stderr when progress is on, else an object whose ``update`` does nothing.

    Parameters
    ----------
    total : float
        Amount of work (in ``unit``).
    label : str
        What is done.
    unit : str, optional
        Unit of ``total``.

    Yields
    ------
    object
        With ``update(n)``.
    """
    if not _STATE["on"]:
        yield _Silent()
        return
    from tqdm import tqdm

    with tqdm(total=total, desc=label, unit=unit, file=sys.stderr, leave=False, ncols=_size()[0],
              nrows=_size()[1]) as progress:
        yield progress


def _size():
    """The terminal's columns and rows (80 x 24 where it reports none, as a fresh pseudo-terminal does)."""
    import os

    try:
        size = os.get_terminal_size(sys.stderr.fileno())
    except (OSError, ValueError):
        return 80, 24
    return size.columns or 80, size.lines or 24
