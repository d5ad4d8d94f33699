"""`quadsym export-c`: the exported C compiles cleanly, is what the symbols say, flies like Python, is safe."""

import json
import shutil
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from quadsym import preset
from quadsym.sim.closed_loop import LoopConfig
from quadsym.export.functions import export_functions, inner_vector, outer_vector
from quadsym.export.c_export import STRICT_FLAGS, ExportError, build_export, export_c
from quadsym.sim.plant import hover_state
from quadsym.sim.run_loop import initial_loop_state, previous_reference, run_loop

SAFETY_TEST = Path(__file__).resolve().parent / "c" / "test_safety.c"
SOURCES = ("quadsym_generated.c", "quadsym_controller.c", "quadsym_plant.c", "quadsym_sil.c")


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
    root = tmp_path_factory.mktemp("exports")
    out = {}
    for law in ("pid", "backstepping"):
        for precision in ("double", "float"):
            directory = root / f"{law}_{precision}"
            export_c(preset("ardrone2"), directory, law=law, precision=precision)
            build_export(directory)
            out[(law, precision)] = directory
    return out


def _run(cmd, cwd, **kwargs):
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=600, **kwargs)
    assert proc.returncode == 0, f"{cmd}: {proc.stdout}{proc.stderr}"
    return proc


def test_compiles_with_strict_flags_and_cmake(exports, tmp_path):
    for directory in exports.values():
        for source in SOURCES + ("sil_main.c",):
            _run(["cc", *STRICT_FLAGS, "-O2", "-c", source, "-o", str(tmp_path / "x.o")], directory)
    build = tmp_path / "cmake"
    _run(["cmake", "-S", str(exports[("pid", "double")]), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release"], tmp_path)
    _run(["cmake", "--build", str(build)], tmp_path)
    assert (build / "quadsym_sil").exists()


def test_unused_parameter_warning_is_fixed_not_silenced(exports):
    text = (exports[("pid", "double")] / "quadsym_generated.c").read_text()
    assert "(void)mem;" in text
    for directory in exports.values():
        assert "-Wno" not in (directory / "Makefile").read_text() + (directory / "CMakeLists.txt").read_text()


def test_symbols_are_prefixed_and_no_heap(exports):
    for directory in exports.values():
        defined = _run(["nm", "-g", "--defined-only", "libquadsym.a"], directory).stdout
        names = [line.split()[-1] for line in defined.splitlines() if len(line.split()) == 3]
        assert names and all(n.startswith("quadsym_") for n in names), [n for n in names if not n.startswith("quadsym_")]
        undefined = {line.split()[-1] for line in _run(["nm", "-u", "libquadsym.a"], directory).stdout.splitlines()
                     if line.strip() and not line.endswith(":")}
        assert not undefined & {"malloc", "calloc", "realloc", "free", "alloca"}, undefined


def test_float_build_uses_single_precision_math(exports):
    for law in ("pid", "backstepping"):
        directory = exports[(law, "float")]
        undefined = {line.split()[-1] for line in _run(["nm", "-u", "libquadsym.a"], directory).stdout.splitlines()
                     if line.strip() and not line.endswith(":")}
        libm = {n for n in undefined if not n.startswith("quadsym_")}
        assert libm and all(n.endswith("f") for n in libm), libm  # sinf, atan2f, sqrtf, fmaxf ... never sin
        text = (directory / "quadsym_generated.c").read_text() + (directory / "quadsym_plant.c").read_text()
        assert "typedef float quadsym_real;" in (directory / "quadsym_config.h").read_text()
        assert "e-01F" in text or "e+00F" in text  # float literals


MINMAX_CHECK = r"""
#include <math.h>
#include <stdio.h>
#include "quadsym_generated.c"
int main(void) {
  const casadi_real v[] = {-INFINITY, -1.5, -0.0, 0.0, 1e-30, 2.0, INFINITY, NAN, -NAN};
  const int n = (int)(sizeof v / sizeof v[0]);
  int bad = 0, i, j;
  for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) {
    casadi_real got[2], want[2];
    int k;
    got[0] = casadi_fmax(v[i], v[j]); want[0] = FMAX(v[i], v[j]);
    got[1] = casadi_fmin(v[i], v[j]); want[1] = FMIN(v[i], v[j]);
    for (k = 0; k < 2; ++k)  /* equal, or both NaN (== also accepts +0 for -0: C99 leaves that sign open) */
      if (!(got[k] == want[k] || (isnan(got[k]) && isnan(want[k])))) { printf("%d %d %d\\n", i, j, k); ++bad; }
  }
  return bad != 0;
}
"""


@pytest.mark.parametrize("precision", ["double", "float"])
def test_inlined_min_max_keep_c99_semantics(exports, tmp_path, precision):
    """The generated helpers replace libm fmax/fmin (a call each) and must agree with them, NaN included."""
    directory = exports[("backstepping", precision)]
    text = (directory / "quadsym_generated.c").read_text()
    assert "static casadi_real casadi_fmax" in text and "fmax(x, y)" not in text and "fmaxf(x, y)" not in text
    source = tmp_path / "minmax.c"
    suffix = "f" if precision == "float" else ""
    source.write_text(MINMAX_CHECK.replace("FMAX", "fmax" + suffix).replace("FMIN", "fmin" + suffix))
    _run(["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Wno-unused-function", "-I", str(directory), str(source),
          "-lm", "-o", str(tmp_path / "minmax")], tmp_path)
    _run([str(tmp_path / "minmax")], tmp_path)


@pytest.mark.parametrize("law", ["pid", "backstepping"])
def test_compiled_functions_match_symbolic(exports, tmp_path, law):
    """The generated C, compiled and loaded back with casadi.external, equals the SX Functions to 1e-12."""
    directory = exports[(law, "double")]
    lib = tmp_path / "gen.so"
    _run(["cc", "-O2", "-fPIC", "-shared", *STRICT_FLAGS, "quadsym_generated.c", "quadsym_plant.c", "-o", str(lib),
          "-lm"], directory)
    functions = export_functions(LoopConfig(preset("ardrone2"), law))
    cfg = LoopConfig(preset("ardrone2"), law)
    rng = np.random.default_rng(5)
    for name, fn in functions.items():
        compiled = ca.external(fn.name(), str(lib))
        worst = 0.0
        for _ in range(300):
            args = []
            for k in range(fn.n_in()):
                size = fn.nnz_in(k)
                if fn.name_in(k) in ("prm", "prm_new"):
                    base = np.array(outer_vector(cfg) if name in ("outer", "bumpless") else inner_vector(cfg))
                    args.append(base * rng.uniform(0.5, 1.5, size))
                elif fn.name_in(k) == "armed":
                    args.append(float(rng.integers(0, 2)))
                elif fn.name_in(k) == "x":
                    x = hover_state(cfg.design.vehicle) + rng.normal(scale=0.3, size=16)
                    args.append(x)
                else:
                    args.append(rng.normal(scale=1.0, size=size))
            for a, b in zip(fn.call(args), compiled.call(args)):
                a, b = np.array(a, dtype=float), np.array(b, dtype=float)
                worst = max(worst, float(np.max(np.abs(a - b) / (np.abs(a) + 1e-300)))) if a.size else worst
        assert worst <= 1e-12, (name, worst)


@pytest.mark.parametrize("law", ["pid", "backstepping"])
def test_sil_matches_python(exports, tmp_path, law):
    directory = exports[(law, "double")]
    out = tmp_path / "flight.csv"
    _run(["./quadsym_sil", "reference_figure8.csv", str(out)], directory)
    flown = np.loadtxt(out, delimiter=",", skiprows=1)
    refs = np.loadtxt(directory / "reference_figure8.csv", delimiter=",", skiprows=1)
    cfg = LoopConfig(preset("ardrone2"), law)
    x0 = hover_state(cfg.design.vehicle, tuple(refs[0, 0:3]))
    s0 = initial_loop_state(cfg, x0, np.zeros(3))
    s0[28:31] = previous_reference(refs[0], 1.0 / cfg.rate)  # the SIL resets with the whole first sample
    states, _ = run_loop(cfg, s0, refs)
    assert np.max(np.abs(flown[:, 1:] - states[:, :16])) <= 1e-9
    assert np.ptp(flown[:, 1]) > 1.5  # it flew the figure-8


def test_float_error_against_double_is_small(exports, tmp_path):
    """Measured: the float build's figure-8 stays within 1e-4 m of the double build (README states the figure)."""
    paths = {}
    for precision in ("double", "float"):
        paths[precision] = tmp_path / f"{precision}.csv"
        _run(["./quadsym_sil", "reference_figure8.csv", str(paths[precision])], exports[("pid", precision)])
    a, b = (np.loadtxt(paths[p], delimiter=",", skiprows=1) for p in ("double", "float"))
    error = np.max(np.abs(a[:, 1:4] - b[:, 1:4]))
    assert 0 < error < 1e-4  # not zero: the float build really computes in float


@pytest.mark.parametrize("key", [("pid", "double"), ("backstepping", "double"), ("pid", "float")])
def test_sanitizers(exports, tmp_path, key):
    directory = exports[key]
    flags = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-g", "-fsanitize=address,undefined",
             "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-I", str(directory)]
    sources = [str(directory / s) for s in SOURCES]
    _run(["cc", *flags, str(SAFETY_TEST), *sources, "-lm", "-o", str(tmp_path / "safety")], tmp_path)
    proc = _run([str(tmp_path / "safety")], tmp_path)
    assert "all safety checks passed" in proc.stdout
    _run(["cc", *flags, str(directory / "sil_main.c"), *sources, "-lm", "-o", str(tmp_path / "sil")], tmp_path)
    _run([str(tmp_path / "sil"), str(directory / "reference_figure8.csv"), str(tmp_path / "f.csv")], tmp_path)


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind not installed")
def test_valgrind_clean(exports, tmp_path):
    directory = exports[("pid", "double")]
    short = tmp_path / "ref.csv"
    lines = (directory / "reference_figure8.csv").read_text().splitlines()[:120]
    short.write_text("\n".join(lines) + "\n")
    _run(["valgrind", "--error-exitcode=3", "--leak-check=full", "--errors-for-leak-kinds=all", "-q",
          "./quadsym_sil", str(short), str(tmp_path / "f.csv")], directory)
    sources = [str(directory / s) for s in SOURCES]
    _run(["cc", "-std=c99", "-O0", "-g", "-I", str(directory), str(SAFETY_TEST), *sources, "-lm", "-o",
          str(tmp_path / "safety")], tmp_path)
    _run(["valgrind", "--error-exitcode=3", "--leak-check=full", "-q", str(tmp_path / "safety")], tmp_path)


def test_second_export_without_force_changes_nothing(tmp_path, quadsym_exe):
    out = tmp_path / "ctrl"
    first = subprocess.run([quadsym_exe, "export-c", "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    again = subprocess.run([quadsym_exe, "export-c", "--out", str(out), "--law", "backstepping"], capture_output=True,
                           text=True, timeout=600)
    assert again.returncode == 2 and len(again.stderr.splitlines()) == 1 and "--force" in again.stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    forced = subprocess.run([quadsym_exe, "export-c", "--out", str(out), "--law", "backstepping", "--force"],
                            capture_output=True, text=True, timeout=600)
    assert forced.returncode == 0 and "QUADSYM_LAW_BACKSTEPPING" in (out / "quadsym_config.h").read_text()


def test_failed_export_leaves_nothing(tmp_path, monkeypatch):
    import quadsym.export.c_export as ex

    def broken(directory, **kwargs):
        raise ExportError("simulated compiler failure")

    monkeypatch.setattr(ex, "build_export", broken)
    with pytest.raises(ExportError):
        ex.export_c(preset("ardrone2"), tmp_path / "ctrl")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv, names", [
    (["--law", "lqr"], "invalid choice"), (["--precision", "half"], "invalid choice"), ([], "--out"),
    (["--rate", "7"], "rate"), (["--mass", "-1"], "mass"),
])
def test_export_bad_input(quadsym_exe, tmp_path, argv, names):
    full = [quadsym_exe, "export-c", *argv] + ([] if "--out" == names else ["--out", str(tmp_path / "o")])
    out = subprocess.run(full, capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and len(out.stderr.splitlines()) == 1 and names in out.stderr
    assert not (tmp_path / "o").exists()


def test_simulate_backend_c(quadsym_exe):
    out = subprocess.run([quadsym_exe, "simulate", "--scenario", "waypoints", "--controller", "backstepping",
                          "--backend", "c", "--json"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["max_abs_diff_vs_python"] <= 1e-9
    noisy = subprocess.run([quadsym_exe, "simulate", "--backend", "c", "--noise", "0.01"], capture_output=True,
                           text=True, timeout=120)
    assert noisy.returncode == 2 and "backend" in noisy.stderr


@pytest.mark.parametrize("out", ["", ".", "..", "work/..", "/"])
def test_export_never_replaces_the_current_directory(tmp_path, monkeypatch, out):
    work = tmp_path / "work"
    work.mkdir()
    (work / "keep.txt").write_text("mine\n")
    monkeypatch.chdir(work)
    with pytest.raises(ExportError, match="--out"):
        export_c(preset("ardrone2"), out if out != "work/.." else str(tmp_path / "work" / ".."), force=True,
                 check=False)
    assert (work / "keep.txt").read_text() == "mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["work"]
