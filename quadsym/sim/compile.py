"""Compile a CasADi Function to a shared library and load it back (generate -> build -> load).

Used to run closed loops at C speed. Libraries are cached by a hash of the
generated source, in ``$QUADSYM_CACHE`` or ``~/.cache/quadsym``; a compile
failure raises :class:`CompileError` with the compiler's message.
"""

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

__all__ = ["CompileError", "cache_directory", "compile_function", "compiler_available"]

_FLAGS = ("-O3", "-fPIC", "-shared", "-std=c99")


class CompileError(RuntimeError):
    """The C compiler failed or is missing."""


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
    return ca.external(name, str(lib))
