"""Output directories: checked before any work, written all at once (staged, then renamed), never
over a user's files without force."""

import os
from pathlib import Path

from quadsym.common.errors import OutputExistsError, ParameterError

__all__ = ["existing_ancestor", "check_out", "write_staged", "staging_directory"]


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
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def staging_directory(parent, prefix=".quadsym-"):
    """An empty directory to stage output in, with the mode the user's umask gives a new folder.

    :func:`tempfile.mkdtemp` makes it owner-only (0700); renamed into place as the output, it
    would stay so. Here it gets ``0o777 & ~umask``, as ``mkdir`` would.

    Parameters
    ----------
    parent : str or os.PathLike
        Where to create it (the output's file system, so the final rename is atomic).
    prefix : str, optional
        Start of its name.

    Returns
    -------
    pathlib.Path
        The new directory.
    """
    import tempfile

    path = Path(tempfile.mkdtemp(prefix=prefix, dir=parent))
    umask = os.umask(0)
    os.umask(umask)
    path.chmod(0o777 & ~umask)
    return path


def check_out(out, names=(), force=False, where=None):
    """Fail before any work if directory ``out`` cannot take the files ``names``.

    Parameters
    ----------
    out : str
        The output directory (``--out``).
    names : sequence of str, optional
        The file names that will be written there.
    force : bool, optional
        Whether existing files may be replaced.
    where : str, optional
        The directory the files are staged in before they are renamed into
        place (default: ``out`` itself, or its nearest existing ancestor).

    Raises
    ------
    OutputExistsError
        A file exists (without force), or the directory cannot be written.
    """
    if not out:  # "" would silently mean the current directory
        raise ParameterError("--out", out, "a directory name")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise OutputExistsError(f"--out: {out!r} exists and is not a directory")
    existing = [path / name for name in names if (path / name).exists()]
    if existing and not force:
        raise OutputExistsError(f"--out: {existing[0]} exists (use --force to overwrite)")
    anchor = existing_ancestor(path if where is None else where)
    if not anchor.is_dir():
        raise OutputExistsError(f"--out: cannot create {out!r}: {str(anchor)!r} is not a directory")
    if not os.access(anchor, os.W_OK | os.X_OK):
        raise OutputExistsError(f"--out: cannot write in {str(anchor)!r}: permission denied")


def write_staged(out, force, write):
    """Write the files of ``write(directory)`` into ``out`` all at once, or nothing on failure.

    Parameters
    ----------
    out : str or os.PathLike
        The output directory.
    force : bool
        Whether existing files may be replaced.
    write : callable
        ``write(directory)`` writes into an empty staging directory (beside or
        inside ``out``, on the same file system) and returns ``{key: path}``;
        only when it is done are the files renamed into place.

    Returns
    -------
    dict
        ``{key: path in out}``.
    """
    import shutil

    out = Path(out)
    staging = staging_directory(out if out.is_dir() else existing_ancestor(out))
    try:
        payload = staging / "out"
        written = {key: Path(path).name for key, path in write(payload).items()}
        if out.is_dir():
            clash = [out / name for name in written.values() if (out / name).exists()]
            if clash and not force:
                raise OutputExistsError(f"--out: {clash[0]} exists (use --force to overwrite)")
            for name in written.values():
                os.replace(payload / name, out / name)
        else:
            out.parent.mkdir(parents=True, exist_ok=True)
            os.replace(payload, out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return {key: str(out / name) for key, name in written.items()}


