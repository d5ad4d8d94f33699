"""Issue 7.2: fuzz the exported C step under AddressSanitizer/UndefinedBehaviorSanitizer.

``tests/c/fuzz_step.c`` is a seeded random harness (splitmix64) driving the real API,
``quadsym_outer_step`` and, after each, ``QUADSYM_INNER_STEPS`` x ``quadsym_inner_step``, on a
mixture of ordinary flight values and NaN, +-Inf, subnormals, +-0, 1e3..1e300 (FLT_MAX in
float), the largest finite value, exact limits and raw bit patterns, with resets, refused
inits, uninitialised controllers and NULL pointers. The limits it checks against are passed
in from the Python design (``LoopConfig`` and the vehicle), never read from the C under test;
the C defaults are only compared with them (``param_mismatch``). One configuration runs 10^6
outer steps (5 x 10^6 inner steps), the others fewer.

The harness is shown to fail: mutants of an export (a widened clamp, a dropped check) must make
it exit 1 with the matching violation.
"""

import re
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from quadsym import preset
from quadsym.sim.closed_loop import ATTITUDE_INTEGRAL_LIMIT, LoopConfig, outer_parameters
from quadsym.export.functions import INNER_LAYOUT, OUTER_LAYOUT
from quadsym.export.c_export import STRICT_FLAGS, export_c
from quadsym.laws.tracker_params import DEFAULT_FZ_MIN_RATIO

HARNESS = Path(__file__).resolve().parent / "c" / "fuzz_step.c"
LIBRARY = ("quadsym_generated.c", "quadsym_controller.c")
#: the brief's sanitizer flags, plus float-cast-overflow (UB, but not part of GCC's -fsanitize=undefined)
SANITIZE = ("-O1", "-g", "-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all",
            "-fno-omit-frame-pointer")
#: outer steps per configuration: one at 10^6, the rest shorter (the whole file stays well under a minute)
ITERATIONS = {("pid", "double"): 1_000_000, ("backstepping", "double"): 200_000, ("pid", "float"): 200_000,
              ("backstepping", "float"): 200_000}
SEED = 20200218


def design_limits(law):
    """The limits the harness checks, from the design (not from the exported C)."""
    cfg = LoopConfig(preset("ardrone2"), law)
    v = cfg.design.vehicle
    limits = {"tilt": cfg.tilt_limit, "thrust_min": DEFAULT_FZ_MIN_RATIO * v.mass * v.gravity,
              "thrust_max": 4 * v.thrust_factor * v.max_rotor_speed ** 2, "omega_max": v.max_rotor_speed,
              "omega_h": v.hover_rotor_speed, "mass": v.mass, "gravity": v.gravity,
              "att_limit": ATTITUDE_INTEGRAL_LIMIT, "max_speed": cfg.max_setpoint_speed,
              "max_accel": cfg.max_setpoint_accel, "max_distance": cfg.max_setpoint_distance}
    q = outer_parameters(cfg)  # the loop's own limits: same numbers, or this test reads the wrong thing
    assert (q["tilt"], q["thrust_min"], q["thrust_max"]) == (limits["tilt"], limits["thrust_min"], limits["thrust_max"])
    return limits


def _offset(layout, name):
    k = 0
    for entry, size, _ in layout:
        if entry == name:
            return k
        k += size
    raise KeyError(name)


def _index_macros():
    """Where the harness finds the limits in the C parameter vectors (only to compare them)."""
    return [f"-DFUZZ_I_TILT={_offset(OUTER_LAYOUT, 'tilt')}",
            f"-DFUZZ_I_THRUST_MIN={_offset(OUTER_LAYOUT, 'thrust_min')}",
            f"-DFUZZ_I_THRUST_MAX={_offset(OUTER_LAYOUT, 'thrust_max')}",
            f"-DFUZZ_I_OMEGA_MAX={_offset(INNER_LAYOUT, 'omega_max')}",
            f"-DFUZZ_I_ATT_LIMIT={_offset(INNER_LAYOUT, 'att_limit')}",
            f"-DFUZZ_ZERO_OK={{{','.join(str(k) for k in _zero_ok())}}}"]


def _zero_ok():
    """Slots of the joined parameter vector where 0 is valid (the rules of quadsym.export.functions)."""
    from quadsym.export.functions import INNER_RULES, OUTER_RULES

    slots, base = [], 0
    for layout, rules in ((OUTER_LAYOUT, OUTER_RULES), (INNER_LAYOUT, INNER_RULES)):
        for name, size, _ in layout:
            if rules[name] == "nonnegative":
                slots.extend(range(base, base + size))
            base += size
    return slots


def _run(cmd, cwd, check=True):
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=600)
    if check:
        assert proc.returncode == 0, f"{cmd}: {proc.stdout[-3000:]}{proc.stderr[-3000:]}"
    return proc


def build_harness(directory, exe, extra=(), reuse=None, link=True):
    """Compile the harness and the export's library with sanitizers into ``exe``.

    Objects go next to ``exe``; ``reuse`` maps a source name ("fuzz_step.c", "quadsym_generated.c") to an
    object already built from an identical file, so a mutant recompiles only what it changed.
    """
    flags = [*STRICT_FLAGS, *SANITIZE, *_index_macros(), *extra, "-I", str(directory)]
    objects = {}
    for source in (HARNESS, *(directory / s for s in LIBRARY)):
        if reuse and source.name in reuse:
            objects[source.name] = reuse[source.name]
            continue
        obj = exe.with_name(f"{exe.name}.{source.stem}.o")
        _run(["cc", *flags, "-c", str(source), "-o", str(obj)], directory.parent)
        objects[source.name] = obj
    if link:
        _run(["cc", *SANITIZE, *(str(o) for o in objects.values()), "-lm", "-o", str(exe)], directory.parent)
    return exe, objects


def run_harness(exe, law, iterations, seed=SEED, limits=None):
    limits = design_limits(law) if limits is None else limits
    args = [f"iterations={iterations}", f"seed={seed}"] + [f"{k}={v!r}" for k, v in limits.items()]
    proc = _run([str(exe), *args], exe.parent, check=False)
    summary = {}
    for line in proc.stdout.splitlines():
        key, _, value = line.rpartition(" ")
        if key and value.isdigit():
            summary[key] = int(value)
    return proc, summary


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz_exports")
    out = {}
    for law, precision in ITERATIONS:
        directory = root / f"{law}_{precision}"
        export_c(preset("ardrone2"), directory, law=law, precision=precision, check=False)
        out[(law, precision)] = directory
    return out


@pytest.fixture(scope="module")
def fuzzed(exports):
    """Each configuration built with sanitizers and fuzzed once, two at a time: (process, summary, objects)."""
    def one(key):
        directory = exports[key]
        exe, objects = build_harness(directory, directory.parent / f"fuzz_{key[0]}_{key[1]}")
        return (*run_harness(exe, key[0], ITERATIONS[key]), objects)

    with ThreadPoolExecutor(max_workers=2) as pool:  # the work is in subprocesses
        return dict(zip(ITERATIONS, pool.map(one, ITERATIONS)))


CONFIGS = pytest.mark.parametrize("key", list(ITERATIONS), ids=lambda k: f"{k[0]}-{k[1]}")


def test_one_configuration_gets_a_million_inputs():
    assert max(ITERATIONS.values()) >= 1_000_000


@CONFIGS
def test_no_crash_no_ub_no_violation(fuzzed, key):
    proc, summary, _ = fuzzed[key]
    assert "runtime error" not in proc.stderr and "Sanitizer" not in proc.stderr, proc.stderr[-4000:]
    assert proc.returncode == 0, proc.stdout + proc.stderr[-4000:]
    assert summary["violations"] == 0 and summary["param_mismatch"] == 0
    assert summary["outer_steps"] >= ITERATIONS[key]
    assert summary["inner_steps"] >= 5 * ITERATIONS[key]  # 500 Hz inner loop, 100 Hz outer


@CONFIGS
def test_fuzz_reached_the_hostile_paths_and_the_clamps(fuzzed, key):
    """Non-finite inputs occurred and were flagged (the harness checks each one), the clamps were hit."""
    _, s, _ = fuzzed[key]
    n = ITERATIONS[key]
    for name in ("nonfinite_state_inputs", "nonfinite_attitude_inputs", "nonfinite_setpoint_inputs",
                 "nonfinite_command_inputs", "subnormal_inputs", "large_inputs", "zero_inputs"):
        assert s[name] > n // 100, name
    assert s["outer.BAD_STATE"] >= s["nonfinite_state_inputs"] > 0
    assert s["inner.BAD_STATE"] >= s["nonfinite_attitude_inputs"] > 0
    assert s["outer.BAD_SETPOINT"] > 0 and s["inner.BAD_COMMAND"] == s["nonfinite_command_inputs"]
    assert s["outer.BAD_OUTPUT"] > 0  # the law itself overflowed: the safe command came out
    for clamp in ("outer.TILT_X_LIMITED", "outer.TILT_Y_LIMITED", "outer.THRUST_LIMITED"):
        assert s[clamp] > n // 20, clamp
    if key[0] == "backstepping":
        assert s["outer.FZ_FLOOR"] > 0
    assert s["outer_ok"] > n // 20 and s["inner_ok"] > n  # the unclamped, unflagged paths too
    for event in ("resets", "refused_inits", "uninitialised_calls", "null_pointer_calls", "disarmed_steps",
                  "fuzzed_commands", "held_commands"):
        assert s[event] > 0, event


@CONFIGS
def test_reset_from_hostile_inputs_keeps_memory_finite(fuzzed, key):
    # found by this fuzz: quadsym_reset() stored a non-finite reference when neither position was finite,
    # and -e0/lambda overflowed for far-apart finite ones; every later step was then a BAD_OUTPUT
    _, s, _ = fuzzed[key]
    assert s["reset_nonfinite_reference"] == 0 and s["reset_nonfinite_integrator"] == 0


def test_harness_needs_the_limits(fuzzed, exports):
    exe = exports[("pid", "double")].parent / "fuzz_pid_double"
    proc = _run([str(exe), "iterations=10"], exe.parent, check=False)
    assert proc.returncode == 2 and "usage" in proc.stderr


def _widen_default(source, vector, name, factor):
    """``source`` (quadsym_controller.c) with the baked-in default ``name`` of ``vector`` times ``factor``."""
    layout = OUTER_LAYOUT if vector == "outer" else INNER_LAYOUT
    match = re.search(rf"quadsym_default_{vector}\[[^]]*\] = \{{([^}}]*)\}};", source)
    values = match.group(1).split(", ")
    k = _offset(layout, name)
    values[k] = repr(float(values[k].rstrip("F")) * factor)
    return source[:match.start(1)] + ", ".join(values) + source[match.end(1):]


#: (name, change to quadsym_controller.c, what must then be reported)
MUTANTS = [
    # a clamp widened: the controller's baked-in limit, 15 % above the design's
    ("tilt clamp widened", ("outer", "tilt", 1.15), "violation[outer: |pitch| beyond the tilt limit]"),
    ("thrust clamp widened", ("outer", "thrust_max", 1.15), "violation[outer: thrust above thrust_max]"),
    ("thrust floor lowered", ("outer", "thrust_min", 0.85), "violation[outer: thrust below thrust_min]"),
    ("rotor clamp widened", ("inner", "omega_max", 1.15), "violation[inner: rotor speed outside [0, omega_max]]"),
    # a check dropped or a safe output broken
    ("non-finite law output passed through", ("if (!all_finite(cmd, 5) || !all_finite(integ_next, 3)) {",
                                              "if (0) {"), "violation[outer: command not finite]"),
    ("velocity not checked", ("|| !all_finite(state->velocity, 3)) {", ") {"),
     "violation[outer: BAD_STATE flag wrong]"),
    ("inner flagged output not hover", ("return QUADSYM_STATUS_BAD_COMMAND;",
                                        "rotor_speed[0] = 0; return QUADSYM_STATUS_BAD_COMMAND;"),
     "violation[inner: flagged but not at hover speed]"),
    # the sanitizers are live: undefined behaviour and a buffer overrun must abort the run
    ("float-to-int overflow (UB)", ("flags |= (uint32_t)(status + (quadsym_real)0.5);",
                                    "flags |= (uint32_t)(status + (quadsym_real)0.5) + "
                                    "0u * (uint32_t)(cmd[4] * (quadsym_real)1e30);"), "runtime error: "),
    ("rotor buffer overrun", ("for (k = 0; k < 4; ++k) rotor_speed[k] = armed ? ctrl->params.inner[I_OMEGA_H] : 0; "
                              "/* hover speed */",
                              "for (k = 0; k <= 4; ++k) rotor_speed[k] = armed ? ctrl->params.inner[I_OMEGA_H] : 0;"),
     "ERROR: AddressSanitizer: stack-buffer-overflow"),
]


@pytest.mark.parametrize("mutant", MUTANTS, ids=[m[0] for m in MUTANTS])
def test_harness_catches_a_mutant(exports, fuzzed, tmp_path, mutant):
    """The fuzz is not vacuous: a wrong export (copied, then altered) fails it with the matching violation."""
    name, change, expected = mutant
    directory = tmp_path / "mutant"
    shutil.copytree(exports[("pid", "double")], directory)
    path = directory / "quadsym_controller.c"
    source = path.read_text()
    if len(change) == 3:
        mutated = _widen_default(source, *change)
    else:
        assert source.count(change[0]) == 1, change[0]
        mutated = source.replace(*change)
    assert mutated != source
    path.write_text(mutated)
    objects = fuzzed[("pid", "double")][2]
    exe, _ = build_harness(directory, tmp_path / "fuzz_mutant",
                           reuse={n: objects[n] for n in ("fuzz_step.c", "quadsym_generated.c")})
    proc, summary = run_harness(exe, "pid", 20_000)
    if expected.startswith(("runtime error", "ERROR: AddressSanitizer")):
        assert proc.returncode != 0 and expected in proc.stderr, proc.stderr[-3000:]
    else:
        assert proc.returncode == 1, proc.stdout
        assert summary.get(expected, 0) > 0, proc.stdout


LIBFUZZER_DRIVER = r"""
#include <stdint.h>
#include <stddef.h>
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int main(void) {  /* stands in for libFuzzer: random byte strings, splitmix64 */
    static uint8_t buf[4096];
    uint64_t s = 7;
    int run;
    for (run = 0; run < 400; ++run) {
        size_t n = 0, size;
        s += 0x9E3779B97F4A7C15ULL;
        size = (size_t)(s % sizeof buf);
        for (n = 0; n < size; ++n) {
            uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
            z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
            z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
            buf[n] = (uint8_t)(z ^ (z >> 31));
        }
        LLVMFuzzerTestOneInput(buf, size);
    }
    return 0;
}
"""


def _limit_macros(law):
    return [f"-DFUZZ_{k.upper()}={v!r}" for k, v in design_limits(law).items()]


@pytest.mark.parametrize("precision", ["double", "float"])
def test_libfuzzer_entry_point(exports, tmp_path, precision):
    """The -DQUADSYM_LIBFUZZER build (no main) runs under gcc's sanitizers from a stand-in driver."""
    directory = exports[("backstepping", precision)]
    driver = tmp_path / "driver.c"
    driver.write_text(LIBFUZZER_DRIVER)
    exe, objects = build_harness(directory, tmp_path / "libfuzzer_standin",
                                 extra=("-DQUADSYM_LIBFUZZER", *_limit_macros("backstepping")), link=False)
    _run(["cc", *STRICT_FLAGS, *SANITIZE, str(driver), *(str(o) for o in objects.values()), "-lm", "-o",
          str(exe)], tmp_path)
    _run([str(exe)], tmp_path)


@pytest.mark.skipif(shutil.which("clang") is None
                    or subprocess.run(["clang", "-fsanitize=fuzzer", "-x", "c", "-", "-o", "/dev/null"],
                                      input="int LLVMFuzzerTestOneInput(const char*d,long n){(void)d;(void)n;"
                                            "return 0;}", capture_output=True, text=True).returncode != 0,
                    reason="clang with -fsanitize=fuzzer not installed (gcc's seeded harness is the required path)")
def test_libfuzzer(exports, tmp_path):
    directory = exports[("pid", "double")]
    exe = tmp_path / "libfuzzer"
    _run(["clang", "-std=c99", "-O1", "-g", "-fsanitize=fuzzer,address,undefined", "-fno-sanitize-recover=all",
          "-DQUADSYM_LIBFUZZER", *_index_macros(), *_limit_macros("pid"), "-I", str(directory), str(HARNESS),
          *(str(directory / s) for s in LIBRARY), "-lm", "-o", str(exe)], tmp_path)
    proc = _run([str(exe), "-runs=200000", "-max_len=4096", f"-seed={SEED}"], tmp_path)
    assert re.search(r"Done \d+ runs", proc.stderr)
