"""Compile a CasADi Function to a shared library and load it back (generate -> build -> load).

Used to run closed loops at C speed. Libraries are cached by a hash of the
generated source, in ``$QUADSYM_CACHE`` or ``~/.cache/quadsym``; a compile
failure raises :class:`CompileError` with the compiler's message.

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

__all__ = ["CompileError", "cache_directory", "compile_function", "compiler_available", "compile_by_key"]

_FLAGS = ("-O3", "-fPIC", "-shared", "-std=c99")


def cache_directory():
    """Directory of compiled libraries (created if missing).

    Returns
    -------
    pathlib.Path
        ``$QUADSYM_CACHE`` if set, else ``~/.cache/quadsym``.
    """
    root = os.environ.get("QUADSYM_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "quadsym")
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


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
    import casadi as ca

    name, lib = _library(fn, cc, flags)
    return ca.external(name, str(lib))


def _library(fn, cc, flags):
    """Generate and compile ``fn`` (or find the cached build): its name and the library's path."""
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
    cache = cache_directory()
    lib = cache / f"{name}_{digest}.so"
    if not lib.exists():
        from quadsym.common.progress import status

        status(f"compiling {name} to C with {cc} (first run only; cached in {cache})")
        src = cache / f"{name}_{digest}.c"
        src.write_text(source)
        partial = cache / f"{name}_{digest}.so.part{os.getpid()}"
        proc = subprocess.run([cc, *flags, "-o", str(partial), str(src), "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            partial.unlink(missing_ok=True)
            raise CompileError(f"{cc} failed on {src.name}: {proc.stderr.strip()[:2000]}")
        os.replace(partial, lib)  # atomic: concurrent builds never load a half-written library
    return name, lib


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
    index = cache_directory() / f"key_{digest}.txt"
    if index.exists():
        name, _, lib = index.read_text().strip().partition("\n")
        if name and Path(lib).exists():
            return ca.external(name, lib)
    name, lib = _library(build(), cc, flags)
    partial = index.with_suffix(f".part{os.getpid()}")
    partial.write_text(f"{name}\n{lib}\n")
    os.replace(partial, index)  # atomic, as the library
    return ca.external(name, str(lib))
