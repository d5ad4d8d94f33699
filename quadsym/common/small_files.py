"""Small input files (TOML option files): a regular file, checked before reading, read with a size cap.

The file is opened without blocking (a FIFO opens at once instead of waiting for
a writer) and checked on the open descriptor (``fstat``, so it cannot be swapped
between the check and the read); then at most ``cap + 1`` bytes are read. TOML
that the parser cannot take (an int beyond Python's 4300 digits, arrays nested
beyond the recursion limit) is refused like malformed TOML.
"""

import os
import stat

from quadsym.common.errors import ParameterError

__all__ = ["MAX_SMALL_FILE_BYTES", "read_small_file", "load_small_toml"]

#: Largest option file read (bytes): 1 MiB; such a file holds a few hundred bytes.
MAX_SMALL_FILE_BYTES = 1 << 20


def read_small_file(path, parameter, cap=MAX_SMALL_FILE_BYTES):
    """The bytes of a small regular file.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    parameter : str
        What the errors name (the option, e.g. ``"--uncertainty u.toml"``).
    cap : int
        Largest size read (bytes).

    Returns
    -------
    bytes
        The whole file (at most ``cap`` bytes).

    Raises
    ------
    ParameterError
        Not a regular file (a folder, device, FIFO or socket), or larger than ``cap``.
    OSError
        Missing or unreadable.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    fd = os.open(path, flags)
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = {stat.S_IFDIR: "a folder", stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
                    stat.S_IFIFO: "a FIFO", stat.S_IFSOCK: "a socket"}.get(stat.S_IFMT(mode), "not a regular file")
            raise ParameterError(parameter, kind, "a regular file")
        chunks, size = [], 0
        while size <= cap:
            chunk = os.read(fd, min(1 << 16, cap + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    finally:
        os.close(fd)
    if size > cap:
        raise ParameterError(parameter, f"a file over {cap} bytes", f"a file of at most {cap} bytes")
    return b"".join(chunks)


def load_small_toml(path, parameter, cap=MAX_SMALL_FILE_BYTES):
    """A small TOML file parsed (:func:`read_small_file`, then ``tomllib``).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    parameter : str
        What the errors name.
    cap : int
        Largest size read (bytes).

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ParameterError
        As :func:`read_small_file`, or not UTF-8, or not TOML Python can parse.
    OSError
        Missing or unreadable.
    """
    import tomllib

    raw = read_small_file(path, parameter, cap)
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ParameterError(parameter, "bytes that are not UTF-8", "a UTF-8 TOML file") from None
    except RecursionError:
        raise ParameterError(parameter, "arrays or tables nested too deep", "a TOML file Python can parse") from None
    except ValueError as exc:  # TOMLDecodeError, or an int beyond Python's digit limit
        raise ParameterError(parameter, " ".join(str(exc).split())[:120], "valid TOML") from None
