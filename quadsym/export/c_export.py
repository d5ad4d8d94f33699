"""``quadsym export-c``: generate, render, check and write a self-contained C controller.

Stages, as acados names them: **generate** (CasADi C code of the three
Functions of ``quadsym.export.functions``, made warning-free and, for
``float``, real single precision), **render** (the hand-written API,
SIL runner and build files from the template files ``quadsym/export/templates/*.in``), **build** (compile
everything with ``-std=c99 -Wall -Wextra -Wpedantic -Werror`` in a staging
directory) and only then **write**: the staging directory is renamed into
place, so a failed export leaves nothing behind and an existing export is
replaced only with ``force``.
"""

import math
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from quadsym.common.errors import QuadsymError

__all__ = ["ExportError", "STRICT_FLAGS", "TARGETS", "placeholders", "generate_sources", "export_c", "build_export", "single_precision",
           "check_prefix", "with_prefix", "measure_footprint"]

#: What ``export_c`` writes: the C library with its SIL, or an out-of-tree Crazyflie firmware app.
TARGETS = ("library", "crazyflie")

#: The flags every export must compile cleanly with.
STRICT_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror")

_FLOAT_FUNCTIONS = ("sin", "cos", "tan", "atan2", "atan", "asin", "acos", "sqrt", "fabs", "fmax", "fmin", "exp",
                    "log", "pow", "floor", "ceil", "tanh", "sinh", "cosh", "fmod", "copysign", "erf")


class ExportError(QuadsymError):
    """The export could not be written (output exists, or it does not compile)."""


def _mark_unused_parameters(source):
    """Insert ``(void)name;`` for each parameter a generated function does not use.

    CasADi's output trips -Wunused-parameter (``iw``, ``w``, ``mem``, ...). The
    warning stays on: the parameters are marked used where they are not.
    """
    pattern = re.compile(r"^(?P<head>[^\n;#]*?\b\w+\((?P<params>[^()]*)\)\s*\{)\n", re.MULTILINE)
    out, last = [], 0
    for match in pattern.finditer(source):
        body_end = source.find("\n}\n", match.end())
        body = source[match.end():body_end if body_end >= 0 else len(source)]
        names = []
        for decl in match.group("params").split(","):
            decl = decl.strip()
            if not decl or decl == "void":
                continue
            name = re.findall(r"\w+", decl)[-1]
            if not re.search(rf"\b{re.escape(name)}\b", body):
                names.append(name)
        out.append(source[last:match.end()])
        if names:
            out.append("".join(f"  (void){n};\n" for n in names))
        last = match.end()
    out.append(source[last:])
    return "".join(out)


_MINMAX_HELPER = re.compile(
    r"^casadi_real casadi_(?P<name>fmax|fmin)\(casadi_real x, casadi_real y\) \{\n.*?^\}\n",
    re.MULTILINE | re.DOTALL)


def _inline_min_max(source):
    """Replace CasADi's ``casadi_fmax``/``casadi_fmin`` helpers by inlinable comparisons.

    CasADi's C99 branch calls libm ``fmax``/``fmin``, which GCC does not inline
    without ``-ffinite-math-only``: a real function call for every saturation
    (about 7 per backstepping step; ``benchmarks/bench_c_step.py``). The
    replacement keeps the C99 semantics of ``fmax``/``fmin``, a NaN argument
    yields the other argument, so results are bit-identical (the sign of a zero
    result, which C99 leaves unspecified, may differ). The helpers also become
    ``static``: no extra symbols leave the object file.
    """
    def helper(match):
        op = ">" if match.group("name") == "fmax" else "<"
        return (f"static casadi_real casadi_{match.group('name')}(casadi_real x, casadi_real y) {{\n"
                f"  /* C99 {match.group('name')} semantics: a NaN argument yields the other one */\n"
                f"  return (x {op} y || y != y) ? x : y;\n"
                "}\n")
    return _MINMAX_HELPER.sub(helper, source)


def single_precision(source):
    """Make generated C real single precision: float math functions and float literals.

    ``casadi_real=float`` alone only renames the type: ``sin`` would still be the
    double function and ``0.5`` a double constant. Here every libm call gets its
    ``f`` form (``sinf``, ``atan2f``, ``sqrtf``, ...) and every floating literal a
    ``F`` suffix.

    Parameters
    ----------
    source : str
        Generated C text.

    Returns
    -------
    str
        The same text with ``f``-suffixed libm calls and ``F``-suffixed literals.
    """
    functions = "|".join(_FLOAT_FUNCTIONS)
    source = re.sub(rf"(?<![\w.])({functions})\(", r"\1f(", source)
    literal = r"(?<![\w.])(\d+\.\d*(?:[eE][+-]?\d+)?|\d*\.\d+(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)(?![\w.])"
    return re.sub(literal, r"\1F", source)


def _work_macros(name, fn):
    """Work-array sizes of one generated Function, as C macros (at least 1: C has no empty arrays)."""
    upper = name.upper()
    return "".join(f"#define QUADSYM_{upper}_SZ_{what.upper()} {max(1, int(getattr(fn, 'sz_' + what)()))}\n"
                   for what in ("arg", "res", "iw", "w"))


#: The generated translation units: file stem -> the Functions in it. The vehicle model has its own,
#: so a firmware build links the controller alone.
GENERATED_UNITS = {"quadsym_generated": ("outer", "inner", "bumpless"), "quadsym_plant": ("plant",)}


def generate_sources(cfg, precision="double"):
    """The generated code: ``quadsym_generated.c/.h`` (the laws) and ``quadsym_plant.c/.h`` (SIL), and work sizes.

    Parameters
    ----------
    cfg : LoopConfig
        The loop whose Functions are generated
        (:func:`quadsym.export.functions.export_functions`).
    precision : {"double", "float"}
        "float" rewrites the code with :func:`single_precision`.

    Returns
    -------
    files : dict
        File name -> C text of the generated ``.c`` and ``.h`` files; each header is private (it
        defines ``casadi_real`` and the per-Function work sizes ``QUADSYM_<NAME>_SZ_*``).
    sizes : dict
        ``sz_arg``, ``sz_res``, ``sz_iw``, ``sz_w``: the largest work sizes of the laws' Functions
        (not the plant's).

    Raises
    ------
    ExportError
        If a Function has free variables.
    """
    import casadi as ca

    from quadsym.export.functions import export_functions

    functions = export_functions(cfg)
    files = {}
    for stem, names in GENERATED_UNITS.items():
        with tempfile.TemporaryDirectory() as tmp:
            prefix = "quadsym_" if stem == "quadsym_generated" else "quadsym_sil_"  # helpers: one copy per unit
            gen = ca.CodeGenerator(f"{stem}.c", {"with_header": True, "prefix": prefix})
            for name in names:
                fn = functions[name]
                if fn.has_free():
                    raise ExportError(f"{fn.name()} has free variables")
                gen.add(fn)
            gen.generate(tmp + os.sep)
            c_text = Path(tmp, f"{stem}.c").read_text()
            h_text = Path(tmp, f"{stem}.h").read_text()
        include = ('#include "quadsym_config.h"\n#define casadi_real quadsym_real\n'
                   '#define casadi_int long long int\n')
        c_text = include + _inline_min_max(_mark_unused_parameters(c_text))
        h_text = (include + "".join(_work_macros(name, functions[name]) for name in names) + h_text)
        if stem == "quadsym_generated":  # the largest sizes, for code that calls the laws directly
            h_text += "".join(f"#define QUADSYM_SZ_{what.upper()} "
                              f"{max(int(getattr(functions[n], 'sz_' + what)()) for n in names)}\n"
                              for what in ("arg", "res", "iw", "w"))
        if precision == "float":
            c_text = single_precision(c_text)
        files[f"{stem}.c"], files[f"{stem}.h"] = c_text, h_text
    laws = [functions[n] for n in GENERATED_UNITS["quadsym_generated"]]
    sizes = {f"sz_{what}": max(int(getattr(f, "sz_" + what)()) for f in laws) for what in ("arg", "res", "iw", "w")}
    return files, sizes


def _c_number(value, precision):
    text = repr(float(value))
    if "e" not in text and "." not in text:
        text += ".0"
    return text + ("F" if precision == "float" else "")


def _layout_doc(layout):
    out, k = [], 0
    for name, size, unit in layout:
        out.append(f"[{k}{'..' + str(k + size - 1) if size > 1 else ''}] {name} ({unit})")
        k += size
    return ", ".join(out)


def attitude_loop_statement(design):
    """Which attitude loop the exported C carries, and what that means for a design with its own inner model.

    The C always holds quadsym's builtin attitude PID (41) and mixer (``quadsym_inner_step``);
    a design certified through an identified ``[inner]`` model was certified with the vehicle's
    own attitude loop, so its outer law is what to fly (``quadsym_outer_step_dt`` alone, its attitude
    and thrust setpoint to the firmware's loop).

    Parameters
    ----------
    design : Design
        The exported design.

    Returns
    -------
    str
        One line (no newline).
    """
    if design.inner.builtin:
        return ("attitude loop: quadsym's own attitude PID (41) and mixer (quadsym_inner_step), the loop the design "
                "was certified with")
    return ("attitude loop: the C carries quadsym's builtin attitude PID (41) and mixer (quadsym_inner_step), NOT the "
            f"identified {design.inner.kind} inner model the design was certified through; fly the outer law only "
            "(quadsym_outer_step_dt, its attitude and thrust setpoint to the vehicle's own attitude loop)")


#: The hand-written files of every export, each rendered from its template (``templates/NAME.in``).
_RENDERED = ("quadsym_config.h", "quadsym_controller.h", "quadsym_controller.c", "quadsym_sil.c", "quadsym_sil.h",
             "sil_main.c", "Makefile", "CMakeLists.txt", "README.md")


_NOT_MEASURED = "Not measured (the export was written without its build check)."


def placeholders(cfg, precision, sizes, footprint=_NOT_MEASURED):
    """The values of the templates' ``$``-placeholders for an export of ``cfg``.

    Parameters
    ----------
    cfg : LoopConfig
        The loop exported (design, law, rates).
    precision : {"double", "float"}
        The C real type.
    sizes : dict
        The generated code's work sizes (:func:`generate_sources`).
    footprint : str, optional
        The README's code-size section (Markdown), as :func:`measure_footprint` writes it.

    Returns
    -------
    dict
        Placeholder name -> value (``design_c``, ``design_md``: the design's name through
        ``quadsym.common.escape``; the law, the parameter vectors and their named indices, ...).
    """
    from quadsym.common.escape import c_comment, markdown_code
    from quadsym.common.version import __version__
    from quadsym.export.functions import INNER_LAYOUT, OUTER_LAYOUT, inner_vector, outer_vector

    from quadsym.export.functions import outer_index as _outer_at, rules_c, rules_text

    outer, inner = outer_vector(cfg), inner_vector(cfg)
    n = lambda v: _c_number(v, precision)  # noqa: E731
    index = {name: sum(s for _, s, _ in INNER_LAYOUT[:k]) for k, (name, _, _) in enumerate(INNER_LAYOUT)}
    outer_index = {name: sum(s for _, s, _ in OUTER_LAYOUT[:k]) for k, (name, _, _) in enumerate(OUTER_LAYOUT)}
    common = {
        # text from a design reaches C and Markdown only through that language's escape (quadsym.common.escape)
        "design_c": c_comment(cfg.design.name), "design_md": markdown_code(cfg.design.name), "law": cfg.controller, "LAW": cfg.controller.upper(), "precision": precision,
        "PRECISION": precision.upper(), "real": "float" if precision == "float" else "double",
        "rate": f"{cfg.rate:g}", "inner_rate": f"{cfg.inner_rate:g}", "rate_int": f"{int(cfg.rate)}",
        "inner_rate_int": f"{int(cfg.inner_rate)}", "n_outer": len(outer), "n_inner": len(inner),
        "inner_steps": cfg.inner_steps, "outer_layout": _layout_doc(OUTER_LAYOUT),
        "inner_layout": _layout_doc(INNER_LAYOUT),
        "integ_doc": "rho = int r dt (m s)" if cfg.controller == "backstepping" else "sigma = int e dt (m s)",
        "outer_values": ", ".join(n(v) for v in outer), "inner_values": ", ".join(n(v) for v in inner),
        "omega_h_index": index["omega_h"], "omega_h": n(cfg.design.vehicle.hover_rotor_speed),
        "tilt_index": _outer_at("tilt"), "thrust_min_index": _outer_at("thrust_min"),
        "thrust_max_index": _outer_at("thrust_max"), "period_index": _outer_at("period"),
        "att_i_index": index["att_i"], "att_limit_index": index["att_limit"],
        "rules_c": rules_c(precision).replace("1.5707963267948966", "1.5707963267948966" + ("F" if precision == "float" else "")),
        "rules_doc": rules_text(), "footprint": footprint,
        "period": n(1.0 / cfg.rate), "version": __version__, "attitude_loop": attitude_loop_statement(cfg.design),
        "tilt": f"{outer[outer_index['tilt']]:.4g}", "thrust_min": f"{outer[outer_index['thrust_min']]:.4g}",
        "thrust_max": f"{outer[outer_index['thrust_max']]:.4g}", "att_limit": f"{inner[index['att_limit']]:g}",
        "precision_note": ("Single precision: `float` storage and single-precision libm calls (`sinf`, `atan2f`, "
                           "`sqrtf`) with float literals. quadsym's tests measure it against the double build "
                           "on the figure-8 (see the export's test report in quadsym's README).")
        if precision == "float" else "Double precision (IEEE binary64) throughout.",
        "param_indices": _index_macros(OUTER_LAYOUT, "OUTER") + "\n" + _index_macros(INNER_LAYOUT, "INNER"),
        **sizes,
    }
    return common


def _index_macros(layout, vector):
    """``#define QUADSYM_<VECTOR>_<NAME> k`` for each entry of a parameter layout, its size and unit in a comment."""
    lines, k = [], 0
    for name, size, unit in layout:
        what = f"[{size}], {unit}" if size > 1 else unit
        lines.append(f"#define QUADSYM_{vector}_{name.upper()} {k} /* {what} */")
        k += size
    return "\n".join(lines)


def render_sources(cfg, precision, sizes, footprint=_NOT_MEASURED):
    """The hand-written files, filled in for ``cfg`` (``footprint``: the README's code-size section)."""
    from quadsym.export.template_files import template
    from quadsym.sim.trajectories import FigureEight

    common = placeholders(cfg, precision, sizes, footprint)
    files = {name: template(name).substitute(common) for name in _RENDERED}
    if precision == "float":
        for name in ("quadsym_controller.c", "quadsym_sil.c", "sil_main.c"):
            files[name] = files[name].replace("(quadsym_real)0.5", "(quadsym_real)0.5F")
    t_ref = np.arange(int(round(4 * math.pi * cfg.rate))) / cfg.rate
    rows = np.hstack(FigureEight().evaluate(t_ref))
    files["reference_figure8.csv"] = "x,y,z,vx,vy,vz,ax,ay,az\n" + "\n".join(
        ",".join(f"{v:.17g}" for v in row) for row in rows) + "\n"
    return files


def build_export(directory, cc="cc", extra_flags=(), target="all"):
    """Run the export's own Makefile in ``directory`` (with ``extra_flags`` added to CFLAGS); raise on failure.

    Parameters
    ----------
    directory : str or os.PathLike
        A directory holding an export (its Makefile).
    cc : str, optional
        C compiler command, passed as ``CC``.
    extra_flags : sequence of str, optional
        Flags appended to ``-O2`` and the strict flags in ``CFLAGS``.
    target : str, optional
        Make target. Default ``"all"``.

    Returns
    -------
    subprocess.CompletedProcess
        The finished ``make`` run (output captured).

    Raises
    ------
    ExportError
        If ``make`` fails; the message holds its output.
    """
    flags = " ".join(("-O2",) + STRICT_FLAGS + tuple(extra_flags))
    from quadsym.common.progress import status

    status(f"building the export with {cc} (strict flags)")
    proc = subprocess.run(["make", "-s", "-C", str(directory), f"CC={cc}", f"CFLAGS={flags}", target],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise ExportError(f"the export does not compile: {(proc.stderr or proc.stdout).strip()[:4000]}")
    return proc


def export_c(design, out, law="pid", precision=None, force=False, rate=100.0, check=True, prefix="quadsym",
             target="library"):
    """Export the C controller of ``design`` into directory ``out``.

    Parameters
    ----------
    design : Design
        The design whose controller is exported.
    out : str or os.PathLike
        Target directory. It must not exist or be empty, unless ``force``.
    law : {"pid", "backstepping"}
        The outer-loop law.
    precision : {"double", "float"}, optional
        The C real type. Default: ``"float"`` for ``target="crazyflie"`` (a single-precision FPU), else
        ``"double"``.
    force : bool
        Replace an existing, non-empty directory.
    rate : float
        Outer controller rate (Hz), a divisor of the 500 Hz inner rate.
    check : bool
        Compile the export with the strict flags before writing it (recommended); the build also
        measures the outer path's code size and stack use for the README.
    prefix : str, optional
        Name of every symbol, macro and file (``NAME_outer_step``, ``NAME_controller.h``, ...), so that
        several exports link into one binary: a C identifier of lower-case letters, digits and ``_``.
        Default ``"quadsym"``.
    target : {"library", "crazyflie"}, optional
        ``"library"``: the C library with its SIL and build files (the default). ``"crazyflie"``: an
        out-of-tree Crazyflie firmware app (:mod:`quadsym.export.crazyflie`), checked against the stock
        vehicle's limits before anything is written.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ParameterError
        If ``law``, ``precision`` or ``target`` is not one of the choices, or (``"crazyflie"``) the rate, the
        prefix or the design's thrust limit is not one the app can fly.
    ExportError
        If ``out`` is a file, is not empty (without ``force``), cannot be
        written, or the export does not compile (with ``check``).
    """
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.common.errors import ParameterError

    if law not in ("pid", "backstepping"):
        raise ParameterError("--law", law, "'pid' or 'backstepping'")
    if target not in TARGETS:
        raise ParameterError("--target", target, " or ".join(f"'{t}'" for t in TARGETS))
    if precision is None:
        precision = "float" if target == "crazyflie" else "double"
    if precision not in ("double", "float"):
        raise ParameterError("--precision", precision, "'double' or 'float'")
    prefix = check_prefix(prefix)
    if not str(out):
        raise ExportError("--out: '' is not a directory name")
    out = Path(out)
    here = Path.cwd().resolve()
    if out.resolve() == here or out.resolve() in here.parents:
        # with force the directory is replaced: never the one we stand in, or one containing it
        raise ExportError(f"--out: {str(out)!r} is the current directory or contains it; choose a new directory")
    _check_export_out(out, (), force)
    cfg = LoopConfig(design, law, rate=rate)
    if target == "crazyflie":  # issue #22: an out-of-tree firmware app, refused before anything is written
        from quadsym.export.crazyflie import check_crazyflie

        check_crazyflie(cfg, prefix)
        files = _crazyflie_app(cfg, precision, check)
    else:
        generated, sizes = generate_sources(cfg, precision)
        files = {**generated, **render_sources(cfg, precision, sizes)}
        if check:  # issue #12: the README states the size and stack the build measures
            files = {**generated, **render_sources(cfg, precision, sizes, footprint=measure_footprint(files))}
        files = with_prefix(files, prefix)
    _check_export_out(out, files, force)  # the names are known now

    def write(staging):
        staging.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            (staging / name).parent.mkdir(parents=True, exist_ok=True)  # the Crazyflie app's src/
            (staging / name).write_text(text)
        if check and target == "library":  # the app builds in the firmware: crazyflie_files compiled its units
            build_export(staging)
            build_export(staging, target="clean")
        return {name: staging / name for name in files}

    from quadsym.common.errors import OutputExistsError
    from quadsym.common.files import write_staged

    try:  # one set, renamed into place; quadsym's own files replaced, nothing else removed (issue #23)
        write_staged(out, force, write, command=f"export-c:{prefix}")
    except OutputExistsError as exc:
        raise ExportError(str(exc)) from None
    except OSError as exc:
        raise ExportError(f"--out: cannot write in {str(out)!r}: {exc.strerror or exc}") from None
    return sorted(out / name for name in files)


def _check_export_out(out, names, force):
    """:func:`quadsym.common.files.check_out` for ``out``, its errors as ExportError."""
    from quadsym.common.errors import OutputExistsError
    from quadsym.common.files import check_out

    try:
        check_out(out, names, force, where=Path(os.path.abspath(out)).parent)
    except OutputExistsError as exc:
        raise ExportError(str(exc)) from None


def _crazyflie_app(cfg, precision, check):
    """The Crazyflie app's files (``quadsym.export.crazyflie``); with ``check``, quadsym's units compiled first with
    the strict flags (and ``-Wdouble-promotion`` in float, as the firmware builds) and their footprint measured."""
    from quadsym.export.crazyflie import LIBRARY_UNITS, app_files

    generated, sizes = generate_sources(cfg, precision)
    every = {**generated, **render_sources(cfg, precision, sizes)}
    units = {name: every[name] for name in LIBRARY_UNITS}
    footprint = _NOT_MEASURED
    if check:
        extra = ("-Wdouble-promotion",) if precision == "float" else ()
        with tempfile.TemporaryDirectory() as tmp:
            for name, text in units.items():
                Path(tmp, name).write_text(text)
            for unit in (n for n in LIBRARY_UNITS if n.endswith(".c")):
                proc = subprocess.run(["cc", "-O2", *STRICT_FLAGS, *extra, "-c", unit, "-o", os.devnull], cwd=tmp,
                                      capture_output=True, text=True)
                if proc.returncode != 0:
                    raise ExportError(f"the export does not compile: {(proc.stderr or proc.stdout).strip()[:4000]}")
        footprint = measure_footprint(units)
    return app_files(placeholders(cfg, precision, sizes, footprint), units)


# ---- issue #12 (additive): prefixed exports, measured footprint ----

def check_prefix(prefix):
    """The export prefix, checked: a lower-case C identifier of at most 24 characters.

    Parameters
    ----------
    prefix : str
        The name to put in front of every symbol (``NAME_outer_step``).

    Returns
    -------
    str
        ``prefix`` unchanged.

    Raises
    ------
    ParameterError
        If it is not such an identifier (the message names ``--prefix``).
    """
    from quadsym.common.errors import ParameterError

    if not isinstance(prefix, str) or not re.fullmatch(r"[a-z][a-z0-9_]{0,23}", prefix) or prefix.endswith("_"):
        raise ParameterError("--prefix", prefix, "a C identifier: a lower-case letter, then letters, digits or _ "
                                                 "(at most 24, not ending in _)")
    return prefix


def with_prefix(files, prefix):
    """The export's files with ``quadsym`` replaced by ``prefix`` in every symbol, macro and file name.

    Parameters
    ----------
    files : dict
        File name -> text, as rendered.
    prefix : str
        The new name (:func:`check_prefix`); ``"quadsym"`` returns ``files`` unchanged.

    Returns
    -------
    dict
        File name -> text, renamed.
    """
    if prefix == "quadsym":
        return dict(files)
    upper = prefix.upper()
    out = {}
    for name, text in files.items():
        if name.endswith((".c", ".h", ".md")):
            text = re.sub(r"\bquadsym_", prefix + "_", text)
            text = re.sub(r"\bQUADSYM_", upper + "_", text)
        if name in ("Makefile", "CMakeLists.txt"):
            text = re.sub(r"\bquadsym(?=[_.\s)]|$)", prefix, text)
            text = text.replace("libquadsym", "lib" + prefix)
        out[re.sub(r"^quadsym_", prefix + "_", name)] = text
    return out


def measure_footprint(files, cc="cc"):
    """Code size and stack use of the firmware objects, measured by compiling them (Markdown).

    ``size`` on each object (text, data, bss bytes) and ``-fstack-usage`` for the frames of the outer
    path (``quadsym_outer_step_dt`` and the generated ``quadsym_outer`` it calls, with the helpers they
    call; the sum is an upper bound of its stack).

    Parameters
    ----------
    files : dict
        File name -> text of an export (as rendered, unprefixed).
    cc : str, optional
        The C compiler (GCC or Clang; ``-fstack-usage`` is needed for the stack figures).

    Returns
    -------
    str
        A Markdown paragraph and table; says so when a tool is missing.
    """
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in files.items():
            Path(tmp, name).write_text(text)
        objects = ("quadsym_generated", "quadsym_controller")
        for stem in objects:
            proc = subprocess.run([cc, "-O2", *STRICT_FLAGS, "-fstack-usage", "-c", f"{stem}.c", "-o", f"{stem}.o"],
                                  cwd=tmp, capture_output=True, text=True)
            if proc.returncode != 0:
                return "Not measured: the objects did not compile here."
        if shutil.which("size") is None:
            return "Not measured: no `size` tool."
        sized = subprocess.run(["size", *(f"{s}.o" for s in objects)], cwd=tmp, capture_output=True, text=True)
        rows = []
        for line in sized.stdout.splitlines()[1:]:
            text, data, bss, *_ , obj = line.split()
            rows.append(f"| `{obj.replace('.o', '.c')}` | {text} | {data} | {bss} |")
        symbols = {}
        if shutil.which("nm"):
            listed = subprocess.run(["nm", "-S", *(f"{s}.o" for s in objects)], cwd=tmp, capture_output=True, text=True)
            for line in listed.stdout.splitlines():
                parts = line.split()
                if len(parts) == 4 and parts[2] in "tT":
                    symbols[parts[3]] = int(parts[1], 16)
        frames = {}
        for stem in objects:
            su = Path(tmp, f"{stem}.su")
            if su.exists():
                for line in su.read_text().splitlines():
                    where, nbytes, _kind = line.rsplit("\t", 2) if "\t" in line else (line, "0", "")
                    frames[where.rsplit(":", 1)[-1]] = int(nbytes)
    if not frames:
        return "\n".join(["| object | text (bytes) | data | bss |", "|---|---:|---:|---:|", *rows])
    path = [name for name in frames if name in ("quadsym_outer_step_dt", "quadsym_outer", "all_finite", "safe_command",
                                                 "quadsym_initialized", "params_checksum")
            or name.startswith("quadsym_f") or name.startswith("casadi_f")]
    stack = sum(frames[name] for name in path)
    lines = [f"Compiled with `{cc} -O2 {' '.join(STRICT_FLAGS)}` when this export was written (the "
             "vehicle model is not in these objects):", "",
             "| object | text (bytes) | data | bss |", "|---|---:|---:|---:|", *rows, "",
             "Code of the outer path (`nm -S`): " + ", ".join(
                 f"`{name}` {symbols[name]} bytes" for name in sorted(symbols)
                 if name in ("quadsym_outer", "quadsym_outer_step_dt", "params_checksum", "quadsym_initialized")
                 or name.startswith(("casadi_f", "quadsym_f"))) + " (static helpers are inlined into them).", "",
             f"Stack of the outer path: at most {stack} bytes, the sum of the frames (`-fstack-usage`) of "
             + ", ".join(f"`{name}` ({frames[name]})" for name in sorted(path)) + ". The controller memory "
             "(`quadsym_controller_t`) is the caller's: `quadsym_controller_size()` bytes, no work arrays."]
    return "\n".join(lines)
