"""Output directories and input files: one meaning of ``--force`` for every command, bounded reads.

An output directory (``--out``) may hold the user's files beside quadsym's. quadsym records the files
it wrote in a manifest in that directory (:data:`MANIFEST`: name -> size, SHA-256, command), and:

- without ``force`` a file that would be written must not exist;
- with ``force`` it may replace only files the manifest lists, unchanged since they were written
  (a file quadsym did not write, or one edited since, is refused: it is never deleted or replaced);
  files of the same command's previous run that this run does not write are removed, so the
  directory holds one run's set;
- a regular file is never replaced by a directory, a dangling symbolic link is refused;
- the set is replaced as a set: the files are staged in a folder inside the output directory, the
  staged folder is renamed to :data:`COMMIT` (the one atomic step that decides), then its files are
  renamed into place and the manifest last. A run killed before the commit rename leaves the old set
  (and a staging folder, removed by the next run); killed after it, the next run (or :func:`settle`)
  finishes the renames: the directory then holds the complete old or the complete new set, never a
  mix, and the user's files are untouched either way. A new output directory is staged beside it
  and renamed into place in one step.

Input files are read by :func:`read_capped`: opened without blocking, checked to be a regular file on
the open descriptor (a FIFO or device swapped in after a check cannot hang or flood it), read up to
a size cap.
"""

import hashlib
import json
import os
import stat
from pathlib import Path

from quadsym.common.errors import OutputExistsError, ParameterError

__all__ = ["MANIFEST", "COMMIT", "STAGE_PREFIX", "existing_ancestor", "check_out", "write_staged",
           "staging_directory", "settle", "read_manifest", "read_capped"]

#: The manifest of an output directory: the files quadsym wrote there (JSON).
MANIFEST = ".quadsym-manifest.json"
#: The staged set being renamed into place (present only while, or if killed while, committing).
COMMIT = ".quadsym-commit"
#: Start of a staging folder's name: ``.quadsym-stage.<pid>.<random>``; one of a process that is gone
#: is litter, removed by the next run writing there.
STAGE_PREFIX = ".quadsym-stage."
_FORMAT = 1


def existing_ancestor(path):
    """``path`` itself or its nearest ancestor that exists.

    Parameters
    ----------
    path : str or os.PathLike
        A path that may not exist yet.

    Returns
    -------
    pathlib.Path
        The absolute path of the nearest existing one.
    """
    path = Path(os.path.abspath(path))
    while not os.path.lexists(path) and path != path.parent:
        path = path.parent
    return path


def staging_directory(parent, prefix=None):
    """An empty directory to stage output in, with the mode the user's umask gives a new folder.

    :func:`tempfile.mkdtemp` makes it owner-only (0700); renamed into place as the output, it
    would stay so. Here it gets ``0o777 & ~umask``, as ``mkdir`` would. Its name carries the
    process id, so that a later run can tell litter (its process is gone) from a run in progress.

    Parameters
    ----------
    parent : str or os.PathLike
        Where to create it (the output's file system, so the final rename is atomic).
    prefix : str, optional
        Start of its name (default :data:`STAGE_PREFIX` and the process id).

    Returns
    -------
    pathlib.Path
        The new directory.
    """
    import tempfile

    path = Path(tempfile.mkdtemp(prefix=prefix or f"{STAGE_PREFIX}{os.getpid()}.", dir=parent))
    umask = os.umask(0)
    os.umask(umask)
    path.chmod(0o777 & ~umask)
    return path


def _digest(path):
    """(size, SHA-256 hex) of the regular file ``path``."""
    sha = hashlib.sha256()
    size = 0
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            sha.update(block)
            size += len(block)
    return size, sha.hexdigest()


def read_manifest(out):
    """The manifest of output directory ``out``: ``{name: {"size", "sha256", "command"}}`` ({} if none).

    Parameters
    ----------
    out : str or os.PathLike
        The output directory.

    Returns
    -------
    dict
        The files quadsym wrote there; an unreadable or malformed manifest counts as none (nothing
        is then quadsym's, so nothing is replaced).
    """
    try:
        data = json.loads(read_capped(Path(out) / MANIFEST, 1 << 24, "manifest"))
        files = data["files"]
        if data.get("format") != _FORMAT or not isinstance(files, dict):
            return {}
        return {str(k): v for k, v in files.items() if isinstance(v, dict) and _relative_name(str(k))}
    except (OSError, ValueError, KeyError, TypeError):  # QuadsymError is a ValueError
        return {}


def _relative_name(name):
    """Whether ``name`` is a relative file name inside a folder: ``a`` or ``src/a``, never ``..``, ``.`` or absolute."""
    parts = name.split("/")
    return bool(name) and not name.startswith("/") and "\\" not in name and all(p not in ("", ".", "..") for p in parts)


def _parents_are_folders(out, name):
    """Refuse a sub-folder of ``name`` (``src/`` of ``src/a``) that is a file or a link: never replaced, never
    followed out of ``out``."""
    parent = Path(out)
    for part in name.split("/")[:-1]:
        parent = parent / part
        if parent.is_symlink() or (os.path.lexists(parent) and not parent.is_dir()):
            raise OutputExistsError(f"--out: {parent} is not a directory (a file or a link); quadsym writes a "
                                    "folder there")


def _write_manifest(path, files):
    path.write_text(json.dumps({"format": _FORMAT, "written_by": "quadsym", "files": files}, indent=1,
                               sort_keys=True) + "\n")


def _ours(out, name, manifest):
    """Whether ``out/name`` is a regular file quadsym wrote and nobody changed since."""
    entry = manifest.get(name)
    path = Path(out) / name
    if entry is None or path.is_symlink() or not path.is_file():
        return False
    try:
        return list(_digest(path)) == [entry.get("size"), entry.get("sha256")]
    except OSError:
        return False


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _clean_litter(directory):
    """Remove staging folders of processes that are gone (a killed run's)."""
    import shutil

    try:
        entries = list(os.scandir(directory))
    except OSError:
        return
    for entry in entries:
        if not entry.name.startswith(STAGE_PREFIX) or not entry.is_dir(follow_symlinks=False):
            continue
        pid = entry.name[len(STAGE_PREFIX):].split(".", 1)[0]
        if pid.isdigit() and (int(pid) == os.getpid() or _alive(int(pid))):
            continue
        shutil.rmtree(entry.path, ignore_errors=True)


def settle(out):
    """Finish an interrupted commit in ``out`` and remove staging litter; nothing else is touched.

    A commit folder (:data:`COMMIT`) holds the new set that was decided: its remaining files are
    renamed into place, the previous run's files that the new manifest no longer lists are removed
    (if unchanged), and the manifest is renamed last.

    Parameters
    ----------
    out : str or os.PathLike
        The output directory (if it does not exist, only the litter beside it is removed).
    """
    out = Path(out)
    _clean_litter(Path(os.path.abspath(out)).parent)  # a new folder is staged beside it
    if not out.is_dir():
        return
    _clean_litter(out)
    commit = out / COMMIT
    if not commit.is_dir() or commit.is_symlink():
        return
    import shutil

    old = read_manifest(out)
    new_manifest = commit / MANIFEST
    if new_manifest.is_file():
        new = read_manifest(commit)
        for name in sorted(new):
            staged = commit / name
            if staged.is_file() and not staged.is_symlink():  # not yet renamed into place
                _parents_are_folders(out, name)
                (out / name).parent.mkdir(parents=True, exist_ok=True)
                os.replace(staged, out / name)
        for name in old:
            if name not in new and _ours(out, name, old):
                os.unlink(out / name)
        os.replace(new_manifest, out / MANIFEST)
    shutil.rmtree(commit)  # the manifest was renamed: the commit is done, only litter is left


def _check_path(out):
    """Refuse an empty name, a regular file and a dangling symbolic link as output directory."""
    if not str(out):  # "" would silently mean the current directory
        raise ParameterError("--out", str(out), "a directory name")
    path = Path(out)
    if path.is_symlink() and not path.exists():
        raise OutputExistsError(f"--out: {str(out)!r} is a dangling symbolic link (its target does not exist)")
    if path.exists() and not path.is_dir():
        raise OutputExistsError(f"--out: {str(out)!r} exists and is not a directory")


def _clashes(out, names, force, manifest):
    """Refuse names that exist (without force) or that are not quadsym's unchanged files (with force)."""
    out = Path(out)
    for name in names:
        path = out / name
        _parents_are_folders(out, name)
        if not os.path.lexists(path):
            continue
        if not force:
            raise OutputExistsError(f"--out: {path} exists (use --force to replace quadsym's own files)")
        if path.is_dir() and not path.is_symlink():
            raise OutputExistsError(f"--out: {path} is a directory; quadsym writes a file there")
        if not _ours(out, name, manifest):
            why = "changed since quadsym wrote it" if name in manifest else "not written by quadsym"
            raise OutputExistsError(f"--out: {path} is {why}; --force replaces only quadsym's own files "
                                    "(move it away)")


def check_out(out, names=(), force=False, where=None):
    """Fail before any work if directory ``out`` cannot take the files ``names``.

    Parameters
    ----------
    out : str
        The output directory (``--out``).
    names : sequence of str, optional
        The file names that will be written there.
    force : bool, optional
        Whether quadsym's own files of those names may be replaced (see the module's rules).
    where : str, optional
        The directory the files are staged in before they are renamed into
        place (default: ``out`` itself, or its nearest existing ancestor).

    Raises
    ------
    OutputExistsError
        A file exists (without force) or is not quadsym's (with force), ``out`` is a file or a
        dangling link, or the directory cannot be written.
    """
    if out is None or not str(out):
        raise ParameterError("--out", out, "a directory name")
    _check_path(out)
    path = Path(out)
    if path.is_dir():
        _clashes(path, names, force, read_manifest(path))
    # an existing folder stages inside itself (write_staged), a new one beside it (or in ``where``)
    anchor = path if path.is_dir() else existing_ancestor(path if where is None else where)
    if not anchor.is_dir():
        raise OutputExistsError(f"--out: cannot create {str(out)!r}: {str(anchor)!r} is not a directory")
    if not os.access(anchor, os.W_OK | os.X_OK):
        raise OutputExistsError(f"--out: cannot write in {str(anchor)!r}: permission denied")


def _lock(directory):
    """An exclusive lock on ``directory`` (a descriptor to close), or None where there is no flock."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        return None
    fd = os.open(directory, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)
    return fd


def write_staged(out, force, write, command=None):
    """Write the files of ``write(directory)`` into ``out`` as one set, or nothing on failure.

    Parameters
    ----------
    out : str or os.PathLike
        The output directory.
    force : bool
        Whether quadsym's own files may be replaced (see the module's rules).
    write : callable
        ``write(directory)`` writes regular files into ``directory`` (on the file system of ``out``;
        it does not exist yet: the writer creates it, or it is created for it) and returns
        ``{key: path}``; only when it is done are they renamed into place.
    command : str, optional
        The command whose set this is, recorded in the manifest: a later run with the same
        ``command`` replaces the whole set, removing the files of it that it does not write again
        (e.g. ``fit_pitch.png`` of an identification that now fits roll only). None (default): the
        files are added to or replace those of the same names only.

    Returns
    -------
    dict
        ``{key: path in out}``.

    Raises
    ------
    OutputExistsError
        As :func:`check_out`, checked again when the files are known.
    """
    import shutil

    out = Path(out)
    _check_path(out)
    if not out.is_dir():
        anchor = existing_ancestor(out)
        if not anchor.is_dir():
            raise OutputExistsError(f"--out: cannot create {str(out)!r}: {str(anchor)!r} is not a directory")
        _clean_litter(anchor)
        staging = staging_directory(anchor)  # the nearest existing ancestor: nothing is created before it is done
        try:
            payload, written = _written(staging, write)
            _write_manifest(payload / MANIFEST, _entries(payload, written.values(), command))
            out.parent.mkdir(parents=True, exist_ok=True)
            try:
                os.rename(payload, out)  # one step: no directory, or the complete set
            except OSError:
                if not out.is_dir():
                    raise
                # created meanwhile: commit into it as into any existing directory
                return write_staged(out, force, write, command)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
        return {key: str(out / name) for key, name in written.items()}
    lock = _lock(out)
    try:
        settle(out)
        old = read_manifest(out)
        staging = staging_directory(out)
        try:
            payload, written = _written(staging, write)
            _clashes(out, written.values(), force, old)
            stale = [name for name, entry in old.items()
                     if command is not None and entry.get("command") == command and name not in written.values()]
            keep = {name: entry for name, entry in old.items() if name not in stale and _ours(out, name, old)}
            _write_manifest(payload / MANIFEST, {**keep, **_entries(payload, written.values(), command)})
            os.rename(payload, out / COMMIT)  # the commit: from here on the new set is decided
        finally:
            shutil.rmtree(staging, ignore_errors=True)
        settle(out)
    finally:
        if lock is not None:
            os.close(lock)
    return {key: str(out / name) for key, name in written.items()}


def _written(staging, write):
    """Run ``write`` into ``staging/out`` (it may create the folder itself); (that folder, {key: file name})."""
    payload = staging / "out"
    paths = write(payload)
    payload.mkdir(exist_ok=True)
    return payload, _staged_names(paths, payload)


def _staged_names(paths, directory):
    """``{key: relative name}`` of what a writer wrote: regular files in ``directory`` or its sub-folders."""
    root = Path(directory).resolve()
    names = {}
    for key, path in paths.items():
        try:
            name = Path(path).resolve().relative_to(root).as_posix()
        except ValueError:
            raise ValueError(f"a writer wrote {path} outside its staging folder") from None  # a bug, not bad input
        if name in (MANIFEST, COMMIT) or not _relative_name(name):
            raise ValueError(f"a writer wrote {path} outside its staging folder")
        names[key] = name
    for here, folders, files in os.walk(directory):
        if Path(here).resolve() == root:
            folders[:] = [f for f in folders if f != COMMIT and not f.startswith(STAGE_PREFIX)]
        for entry in files:
            name = (Path(here) / entry).resolve().relative_to(root).as_posix()
            if name in (MANIFEST, COMMIT) or entry.startswith(STAGE_PREFIX):
                continue  # a writer that itself wrote through write_staged: its bookkeeping is not output
            if name not in names.values():
                names[name] = name  # written but not returned: still part of the set
    return names


def _entries(directory, names, command):
    out = {}
    for name in names:
        size, sha = _digest(Path(directory) / name)
        out[name] = {"size": size, "sha256": sha, "command": command}
    return out


def read_capped(path, cap, what, error=None):
    """The bytes of regular file ``path``, at most ``cap`` of them; an error naming ``what`` and the file otherwise.

    The file is opened without blocking (``O_NONBLOCK``: a FIFO cannot hang the open) and checked to
    be a regular file on the open descriptor, so nothing swapped in after a check is read; then at
    most ``cap + 1`` bytes are read (``/dev/zero`` is not a regular file; a huge file is refused
    without reading it all).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    cap : int
        Largest size accepted (bytes).
    what : str
        What the file is, for the messages (e.g. "design file").
    error : type, optional
        The exception raised, called with the one-line message (default
        :class:`~quadsym.common.errors.QuadsymError`, a ValueError).

    Returns
    -------
    bytes
        Its content.

    Raises
    ------
    QuadsymError
        (or ``error``) Missing, a directory, not a regular file, larger than ``cap``, or unreadable:
        "{what} '{path}' does not exist", "... is a directory", "... is not a regular file (...)",
        "... is larger than {cap} bytes", "... cannot be read: {reason}".
    """
    from quadsym.common.errors import QuadsymError

    name = os.fsdecode(path)
    error = error or QuadsymError

    def fail(reason):
        return error(f"{what} {name!r} {reason}")

    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(name, flags)
    except FileNotFoundError:
        raise fail("does not exist") from None
    except IsADirectoryError:
        raise fail("is a directory") from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the name
        raise fail(f"cannot be read: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise fail("is a directory")
        if not stat.S_ISREG(info.st_mode):
            raise fail("is not a regular file (a FIFO, device or socket is not read)")
        if info.st_size > cap:
            raise fail(f"is larger than {cap} bytes ({info.st_size})")
        chunks, size = [], 0
        while size <= cap:
            try:
                chunk = os.read(fd, min(1 << 20, cap + 1 - size))
            except OSError as exc:
                raise fail(f"cannot be read: {exc.strerror}") from None
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > cap:  # it grew while it was read
            raise fail(f"is larger than {cap} bytes")
        return b"".join(chunks)
    finally:
        os.close(fd)
