"""The compiled-code cache: a private folder whose libraries are loaded only if this user compiled them.

quadsym compiles C (the simulation loop, the C backend's export) and loads it into its own
process, so a library in the cache is code that will run. The cache therefore trusts nothing
it did not write:

- the folder (``$QUADSYM_CACHE``, else ``~/.cache/quadsym``) is created mode 0700; an existing
  one must be a real folder (not a link) owned by this user; one that is group- or
  world-writable is made 0700 when it is ours. One that is not ours, not a folder, or not
  writable (a read-only file system) is not used: a private temporary folder is, with one
  warning line on stderr.
- a library is loaded only if it is a regular file (not a link) inside that folder, owned by
  this user, not group- or world-writable, and its SHA-256 equals the one recorded beside it
  when it was built (``NAME.so.sha256``, checked the same way). Anything else (a planted file,
  a truncated or zero-byte library, a changed hash) is rebuilt, with one warning line, and
  never loaded.
- names are derived from content hashes; an index (:func:`read_index`) holds a file *name*,
  never a path, and a name that is not of the cache's own form is ignored.
- a library that fails to load anyway is removed and built once more (:func:`load_trusted`).
- the folder is bounded: ``QUADSYM_CACHE_MAX_MB`` (default 512 MB); after each build the least
  recently used libraries (with their hash, source and index files) are evicted until it fits.

Every write is a file created privately (``mkstemp``, mode 0600) and renamed into place
(atomic), so processes compiling at once never load a half-written library.
"""

import hashlib
import os
import re
import stat
import sys
import tempfile
from pathlib import Path

__all__ = ["DEFAULT_MAX_MB", "cache_directory", "trusted_library", "store_library", "load_trusted",
           "read_index", "write_index", "evict", "warn"]

#: Default bound of the cache folder (MB), overridden by ``QUADSYM_CACHE_MAX_MB``.
DEFAULT_MAX_MB = 512

#: The form of every library name the cache writes: a stem, ``_``, a hex content digest, ``.so``.
_LIBRARY_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,200}_[0-9a-f]{16,64}\.so")

_STATE = {"directory": None, "warned": set()}


def warn(message):
    """One warning line on stderr, once per message per process.

    Parameters
    ----------
    message : str
        What is wrong and what quadsym does instead.
    """
    if message not in _STATE["warned"]:
        _STATE["warned"].add(message)
        print(f"quadsym: warning: {message}", file=sys.stderr, flush=True)


def _why_untrusted(path, kind="file"):
    """``None`` if ``path`` is a ``kind`` (file or folder) owned by this user and writable by no one else;
    else the reason."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return "missing"
    except OSError as exc:
        return f"cannot be inspected ({exc.strerror})"
    if kind == "file" and not stat.S_ISREG(st.st_mode):
        return "not a regular file"
    if kind == "folder" and not stat.S_ISDIR(st.st_mode):
        return "not a folder"
    if st.st_uid != os.geteuid():
        return f"owned by uid {st.st_uid}, not by this user"
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"writable by others (mode {stat.S_IMODE(st.st_mode):04o})"
    return None


def _writable(folder):
    """Whether a file can really be created in ``folder`` (``os.access`` is wrong for root on a read-only mount)."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".probe.", dir=folder)
    except OSError:
        return False
    os.close(fd)
    os.unlink(probe)
    return True


def _private_temporary(reason):
    folder = Path(tempfile.mkdtemp(prefix="quadsym-cache-"))  # mode 0700, ours
    warn(f"compiled-code cache {reason}; using the private temporary folder {folder} for this run")
    return folder


def _choose_directory():
    root = Path(os.environ.get("QUADSYM_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "quadsym"))
    try:
        root.parent.mkdir(parents=True, exist_ok=True)
        root.mkdir(mode=0o700, exist_ok=True)
    except OSError as exc:
        return _private_temporary(f"{root} cannot be created ({exc.strerror})")
    why = _why_untrusted(root, "folder")
    if why is not None and why.startswith("writable by others"):
        try:
            os.chmod(root, 0o700)  # ours: make it private rather than give it up
            why = _why_untrusted(root, "folder")
        except OSError:
            pass
    if why is not None:
        return _private_temporary(f"{root} is {why}")
    if not _writable(root):
        return _private_temporary(f"{root} is not writable")
    return root


def cache_directory():
    """The cache folder, checked (and created 0700) once per process.

    Returns
    -------
    pathlib.Path
        ``$QUADSYM_CACHE`` if set, else ``~/.cache/quadsym``; a private temporary folder when that
        one cannot be used safely (one warning line says why).
    """
    env = os.environ.get("QUADSYM_CACHE")
    current = _STATE["directory"]
    if current is None or current[0] != env or not current[1].is_dir():
        _STATE["directory"] = (env, _choose_directory())
    return _STATE["directory"][1]


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _inside(folder, name):
    """``folder / name`` if ``name`` is a library name of the cache's own form, else None."""
    return folder / name if isinstance(name, str) and _LIBRARY_NAME.fullmatch(name) else None


def trusted_library(name):
    """The path of the cached library ``name`` if it may be loaded, else None (with a warning if it exists).

    Parameters
    ----------
    name : str
        The library's file name (``stem_<hex digest>.so``), never a path.

    Returns
    -------
    pathlib.Path or None
        The library, when it is a regular file in the cache folder, owned by this user, not
        group/world-writable, and its SHA-256 is the one recorded when it was built.
    """
    folder = cache_directory()
    lib = _inside(folder, name)
    if lib is None:
        return None
    why = _why_untrusted(lib)
    if why == "missing":
        return None
    record = lib.with_name(lib.name + ".sha256")
    if why is None:
        why_record = _why_untrusted(record)
        if why_record == "missing":
            return None  # built by a quadsym before hash records (or planted): rebuilt quietly, never loaded
        if why_record is not None:
            why = f"without a trusted hash record ({why_record})"
    if why is None:
        try:
            recorded = record.read_text(encoding="ascii").strip()
            if recorded != _sha256(lib):
                why = "not what was built (its SHA-256 differs from the record)"
        except (OSError, ValueError) as exc:
            why = f"unreadable ({exc})"
    if why is not None:
        warn(f"cached library {lib} is {why}: rebuilding it, not loading it")
        return None
    try:
        os.utime(lib)  # least recently used is judged by this time
    except OSError:
        pass
    return lib


def _write_private(folder, final, data):
    """Write ``data`` (bytes) to ``folder/final`` through a private temporary file and an atomic rename."""
    fd, partial = tempfile.mkstemp(prefix=f".{final}.", suffix=".part", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(partial, folder / final)
    except BaseException:
        Path(partial).unlink(missing_ok=True)
        raise


def store_library(name, build):
    """Build the library ``name`` into the cache (privately, atomically) with its hash record.

    Parameters
    ----------
    name : str
        The library's file name (``stem_<hex digest>.so``).
    build : callable
        ``build(path)`` writes the library to ``path`` (a private file in the cache folder).

    Returns
    -------
    pathlib.Path
        The library.
    """
    folder = cache_directory()
    lib = _inside(folder, name)
    if lib is None:
        raise ValueError(f"not a cache library name: {name!r}")
    fd, partial = tempfile.mkstemp(prefix=f".{name}.", suffix=".part", dir=folder)
    os.close(fd)
    partial = Path(partial)
    try:
        build(partial)
        os.chmod(partial, 0o600)
        digest = _sha256(partial)
        _write_private(folder, name + ".sha256", digest.encode("ascii") + b"\n")
        os.replace(partial, lib)
    finally:
        partial.unlink(missing_ok=True)
    evict(keep=lib)
    return lib


def load_trusted(name, build, load):
    """Load the cached library ``name``, building it first when it is missing or untrusted.

    A library that is trusted but fails to load (``load`` raises) is removed and built once more.

    Parameters
    ----------
    name : str
        The library's file name.
    build : callable
        ``build(path)`` writes the library to ``path``.
    load : callable
        ``load(path)`` loads it (``casadi.external``, ``ctypes.CDLL``) and returns the handle.

    Returns
    -------
    object
        What ``load`` returned.
    """
    lib = trusted_library(name)
    built = lib is None
    if built:
        lib = store_library(name, build)
    try:
        return load(lib)
    except Exception as exc:  # noqa: BLE001 - any loader's failure: rebuild once, then let it raise
        if built:
            raise
        warn(f"cached library {lib} failed to load ({str(exc).strip().splitlines()[0][:200] if str(exc) else exc!r}): "
             "rebuilding it")
        lib.unlink(missing_ok=True)
        return load(store_library(name, build))


def read_index(key_digest):
    """The library name an index file records for ``key_digest``, or None (missing, untrusted, malformed).

    Parameters
    ----------
    key_digest : str
        Hex digest of what the library was built from.

    Returns
    -------
    tuple of (str, str) or None
        The Function's name and the library's file name.
    """
    index = cache_directory() / f"key_{key_digest}.txt"
    why = _why_untrusted(index)
    if why == "missing":
        return None
    if why is not None:
        warn(f"cache index {index} is {why}: ignoring it")
        return None
    try:
        fn_name, lib_name = index.read_text(encoding="ascii").split()
    except (OSError, ValueError):
        return None
    if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", fn_name) is None or _LIBRARY_NAME.fullmatch(lib_name) is None:
        warn(f"cache index {index} does not name a library of the cache: ignoring it")
        return None
    return fn_name, lib_name


def write_index(key_digest, fn_name, lib_name):
    """Record that ``key_digest`` is the library ``lib_name`` (a file name, never a path) holding ``fn_name``.

    Parameters
    ----------
    key_digest : str
        Hex digest of what the library was built from.
    fn_name : str
        The Function's name inside the library.
    lib_name : str
        The library's file name.
    """
    _write_private(cache_directory(), f"key_{key_digest}.txt", f"{fn_name}\n{lib_name}\n".encode("ascii"))


def _max_bytes():
    raw = os.environ.get("QUADSYM_CACHE_MAX_MB", "")
    try:
        value = float(raw) if raw.strip() else DEFAULT_MAX_MB
    except ValueError:
        value = float("nan")
    if not value >= 0 or value == float("inf"):
        warn(f"QUADSYM_CACHE_MAX_MB={raw!r} is not a number >= 0: using {DEFAULT_MAX_MB}")
        value = DEFAULT_MAX_MB
    return value * 1e6


def evict(keep=None):
    """Remove the least recently used libraries until the cache folder holds at most ``QUADSYM_CACHE_MAX_MB``.

    A library goes with its hash record, its C source and the index files that name it.

    Parameters
    ----------
    keep : pathlib.Path, optional
        A library never evicted (the one just built).

    Returns
    -------
    list of str
        The names of the libraries removed.
    """
    folder = cache_directory()
    bound = _max_bytes()
    entries = []
    total = 0
    for path in folder.iterdir():
        try:
            st = path.lstat()
        except OSError:
            continue
        if stat.S_ISREG(st.st_mode):
            total += st.st_size
            if _LIBRARY_NAME.fullmatch(path.name):
                entries.append((st.st_mtime, path))
    removed = []
    if total <= bound:
        return removed
    indexes = {}
    for index in folder.glob("key_*.txt"):
        try:
            indexes[index] = index.read_text(encoding="ascii").split()[-1]
        except (OSError, ValueError, IndexError):
            continue
    for _, lib in sorted(entries):
        if total <= bound:
            break
        if keep is not None and lib == keep:
            continue
        companions = [lib, lib.with_name(lib.name + ".sha256"), lib.with_suffix(".c")]
        companions += [index for index, name in indexes.items() if name == lib.name]
        for path in companions:
            try:
                size = path.lstat().st_size
                path.unlink()
                total -= size
            except OSError:
                pass
        removed.append(lib.name)
    return removed
