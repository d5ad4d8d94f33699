"""Compile a CasADi Function to a shared library and load it back (generate -> build -> load).

Used to run closed loops at C speed. Libraries are cached by a hash of the
generated source, in ``$QUADSYM_CACHE`` or ``~/.cache/quadsym``, and loaded only
when the cache trusts them (:mod:`quadsym.sim.cache`: this user's, private,
hash-checked); a compile failure raises :class:`CompileError` with the
compiler's message.

:func:`compile_by_key` skips even building the Function when a library was
compiled for the same key before: it is found by a digest of the key, of
quadsym's own source files and of CasADi's version, so a new process loads
the loop in milliseconds instead of building it symbolically again; any
change to the code or the configuration gives another digest.
"""

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from quadsym.common.errors import CompileError
from quadsym.sim.cache import cache_directory, load_trusted, read_index, trusted_library, warn, write_index

__all__ = ["CompileError", "cache_directory", "compile_function", "compiler_available", "compile_by_key"]

_FLAGS = ("-O3", "-fPIC", "-shared", "-std=c99")


def compiler_available(cc="cc"):
    """Whether a C compiler ``cc`` is on PATH.

    Parameters
    ----------
    cc : str, optional
        Compiler command. Default ``"cc"``.

    Returns
    -------
    bool
        True if ``cc`` is found on PATH.
    """
    return shutil.which(cc) is not None


def compile_function(fn, cc="cc", flags=_FLAGS):
    """Generate C for ``fn``, compile it (or reuse the cached build) and load it with ``casadi.external``.

    Parameters
    ----------
    fn : casadi.Function
        The Function to compile.
    cc : str
        C compiler command.
    flags : sequence of str
        Compiler flags.

    Returns
    -------
    casadi.Function
        The compiled function, same name and signature.

    Raises
    ------
    CompileError
        If ``cc`` is not on PATH or the compilation fails.
    """
    name, lib_name, build = _library(fn, cc, flags)
    return _load(name, lib_name, build)


def _load(name, lib_name, build):
    """``casadi.external`` of the cached library ``lib_name`` (built by ``build`` when missing or untrusted)."""
    import casadi as ca

    return load_trusted(lib_name, build, lambda lib: ca.external(name, str(lib)))


def _library(fn, cc, flags):
    """Generate C for ``fn``: its name, the cache's library name (a digest of the source) and its build."""
    import casadi as ca

    if not compiler_available(cc):
        raise CompileError(f"no C compiler {cc!r} on PATH")
    name = fn.name()
    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        gen.add(fn)
        gen.generate(tmp + os.sep)
        source = Path(tmp, f"{name}.c").read_text()
    digest = hashlib.sha256((source + " ".join(flags) + cc).encode()).hexdigest()[:16]

    def build(partial):
        from quadsym.common.progress import status

        status(f"compiling {name} to C with {cc} (first run only; cached in {cache_directory()})")
        with tempfile.TemporaryDirectory() as tmp:
            src = Path(tmp, f"{name}_{digest}.c")
            src.write_text(source)
            proc = subprocess.run([cc, *flags, "-o", str(partial), str(src), "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            raise CompileError(f"{cc} failed on {src.name}: {proc.stderr.strip()[:2000]}")

    return name, f"{name}_{digest}.so", build


_SOURCE_DIGEST = []


def _source_digest():
    """Digest of every .py file of the installed quadsym package (once per process)."""
    if not _SOURCE_DIGEST:
        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256()
        for path in sorted(root.rglob("*.py")):
            h.update(str(path.relative_to(root)).encode())
            h.update(path.read_bytes())
        _SOURCE_DIGEST.append(h.hexdigest())
    return _SOURCE_DIGEST[0]


def compile_by_key(key, build, cc="cc", flags=_FLAGS):
    """The compiled library of ``build()``, found by ``key`` without building when compiled before.

    Parameters
    ----------
    key : str
        What the Function is made of (e.g. the repr of a loop configuration and a period count);
        with quadsym's source files and CasADi's version it names the library.
    build : callable
        ``build()`` returns the casadi.Function, called only when no library has that key yet.
    cc, flags : str, sequence of str
        C compiler command and its flags (as :func:`compile_function`).

    Returns
    -------
    casadi.Function
        The compiled function.

    Raises
    ------
    CompileError
        If the compiler is missing or fails.
    """
    import casadi as ca

    digest = hashlib.sha256("\n".join([key, _source_digest(), ca.__version__, cc, *flags]).encode()).hexdigest()[:20]
    found = read_index(digest)
    if found is not None and trusted_library(found[1]) is not None:
        try:
            return ca.external(found[0], str(cache_directory() / found[1]))
        except Exception as exc:  # noqa: BLE001 - casadi raises RuntimeError; rebuild below
            warn(f"cached library {found[1]} failed to load ({str(exc).strip()[:200]}): rebuilding it")
            (cache_directory() / found[1]).unlink(missing_ok=True)
    name, lib_name, build_lib = _library(build(), cc, flags)
    fn = _load(name, lib_name, build_lib)
    write_index(digest, name, lib_name)
    return fn
