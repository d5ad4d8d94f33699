"""The exported C as a flight stack uses it (issue #12): dt per step, yaw, validated retuning,
per-axis integrator reset, an initialisation garbage cannot pass, the inner step's own limits,
prefixed exports linked together, a firmware build without the vehicle model, the measured footprint."""

import ctypes
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from quadsym import preset
from quadsym.export.c_backend import flight_library
from quadsym.export.c_export import STRICT_FLAGS, build_export, export_c
from quadsym.export.functions import INNER_LAYOUT, OUTER_LAYOUT, inner_vector, outer_index, outer_vector
from quadsym.sim.closed_loop import LoopConfig

NOT_INITIALIZED, BAD_COMMAND, BAD_DT, COMMAND_LIMITED = 0x800, 0x400, 0x2000, 0x4000
N_OUTER = sum(s for _, s, _ in OUTER_LAYOUT)


def _inner_index(name):
    k = 0
    for entry, size, _ in INNER_LAYOUT:
        if entry == name:
            return k
        k += size
    raise KeyError(name)


@pytest.fixture(scope="module", params=["pid", "backstepping"])
def api(request):
    cfg = LoopConfig(preset("ardrone2"), request.param)
    lib = flight_library(cfg)
    return cfg, lib


def _new(lib, params=None):
    memory = ctypes.create_string_buffer(int(lib.quadsym_controller_size()))
    ptr = ctypes.cast(memory, ctypes.c_void_p)
    assert lib.quadsym_init(ptr, params) == 0
    return memory, ptr


def _vector(cfg):
    return np.array(outer_vector(cfg) + inner_vector(cfg))


def _pointer(v):
    v = np.ascontiguousarray(v, dtype=float)
    return v, v.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _hover(lib):
    state, setpoint = lib.State(), lib.Setpoint()
    state.position[2] = setpoint.position[2] = 0.75
    return state, setpoint


def _step(lib, ptr, state, setpoint, dt=0.01):
    cmd = lib.Command()
    status = lib.quadsym_outer_step_dt(ptr, ctypes.byref(state), ctypes.byref(setpoint), dt, 1, ctypes.byref(cmd))
    return status, cmd


@pytest.mark.parametrize("name, value", [("tilt", 100.0), ("tilt", math.pi / 2), ("thrust_max", 0.1),
                                         ("m", -1.0), ("lam", 0.0), ("period", 0.0), ("kr", math.nan)])
def test_set_params_rejects_and_leaves_the_controller_untouched(api, name, value):
    cfg, lib = api
    memory, ptr = _new(lib)
    state, setpoint = _hover(lib)
    setpoint.position[0] = 0.4
    for _ in range(20):
        _step(lib, ptr, state, setpoint)
    before = memory.raw
    bad = _vector(cfg)
    bad[outer_index(name)] = value
    keep, pointer = _pointer(bad)
    assert lib.quadsym_check_params(pointer) == 1 + outer_index(name)
    assert lib.quadsym_set_params(ptr, pointer) == -1
    assert memory.raw == before
    assert lib.quadsym_init(ctypes.cast(ctypes.create_string_buffer(len(before)), ctypes.c_void_p), pointer) == -1


def test_thrust_min_above_thrust_max_and_omega_max_below_hover_rejected(api):
    cfg, lib = api
    v = _vector(cfg)
    v[outer_index("thrust_min")] = v[outer_index("thrust_max")] * 1.01
    assert lib.quadsym_check_params(_pointer(v)[1]) == 1 + outer_index("thrust_max")
    v = _vector(cfg)
    v[N_OUTER + _inner_index("omega_max")] = 0.9 * v[N_OUTER + _inner_index("omega_h")]
    assert lib.quadsym_check_params(_pointer(v)[1]) == 1 + N_OUTER + _inner_index("omega_max")


def test_zero_integral_gain_allowed_and_set_params_is_bumpless(api):
    cfg, lib = api
    memory, ptr = _new(lib)
    state, setpoint = _hover(lib)
    setpoint.position[0], setpoint.position[1] = 0.3, -0.2
    for _ in range(50):
        _step(lib, ptr, state, setpoint)
    cmd = lib.Command()
    lib.quadsym_outer_step_dt(ptr, ctypes.byref(state), ctypes.byref(setpoint), 0.01, 0, ctypes.byref(cmd))
    new = _vector(LoopConfig(preset("ardrone2").with_overrides(wn=2.0, zeta=0.9), cfg.controller))
    keep, pointer = _pointer(new)
    assert lib.quadsym_set_params(ptr, pointer) == 0
    after = lib.Command()
    lib.quadsym_outer_step_dt(ptr, ctypes.byref(state), ctypes.byref(setpoint), 0.01, 0, ctypes.byref(after))
    for field in ("roll", "pitch", "thrust"):
        assert abs(getattr(after, field) - getattr(cmd, field)) <= 1e-12 * max(1.0, abs(getattr(cmd, field)))
    zero = new.copy()
    for name in ("ki", "i"):
        zero[outer_index(name):outer_index(name) + 3] = 0.0
    keep, pointer = _pointer(zero)
    assert lib.quadsym_check_params(pointer) == 0 and lib.quadsym_set_params(ptr, pointer) == 0


def test_garbage_memory_and_stray_writes_are_not_initialised(api):
    cfg, lib = api
    size = int(lib.quadsym_controller_size())
    garbage = ctypes.create_string_buffer(b"\xff" * size, size)
    ptr = ctypes.cast(garbage, ctypes.c_void_p)
    assert lib.quadsym_initialized(ptr) == 0
    state, setpoint = _hover(lib)
    status, cmd = _step(lib, ptr, state, setpoint)
    assert status == NOT_INITIALIZED and cmd.thrust == 0
    memory, ptr = _new(lib)
    assert lib.quadsym_initialized(ptr) == 1
    # a write to ctrl.params that skips quadsym_set_params (the 9th byte on: past magic and checksum)
    raw = bytearray(memory.raw)
    raw[8 + 8 * outer_index("tilt") + 7] ^= 0x01
    ctypes.memmove(memory, bytes(raw), size)
    assert lib.quadsym_initialized(ptr) == 0
    assert _step(lib, ptr, state, setpoint)[0] == NOT_INITIALIZED


def test_bad_dt_is_refused_with_memory_unchanged(api):
    _, lib = api
    memory, ptr = _new(lib)
    state, setpoint = _hover(lib)
    _step(lib, ptr, state, setpoint)
    for dt in (0.0, -0.01, math.nan, math.inf, 1.5):
        before = memory.raw
        status, cmd = _step(lib, ptr, state, setpoint, dt)
        assert status == BAD_DT and cmd.roll == 0
        assert memory.raw[:-48] == before[:-48]  # only the held command (the last field) is rewritten


def test_inner_step_reapplies_limits_and_refuses_null(api):
    cfg, lib = api
    memory, ptr = _new(lib)
    state, _ = _hover(lib)
    omega = (ctypes.c_double * 4)()
    bad = lib.Command(0.0, 0.0, 0.0, -5.0, 0.0, 0)
    status = lib.quadsym_inner_step(ptr, ctypes.byref(state), ctypes.byref(bad), 1, omega)
    assert status == COMMAND_LIMITED
    low = list(omega)
    q = outer_vector(cfg)
    floor = lib.Command(0.0, 0.0, 0.0, q[outer_index("thrust_min")], (q[outer_index("thrust_min")] + 5.0) / q[0], 0)
    memory2, ptr2 = _new(lib)
    assert lib.quadsym_inner_step(ptr2, ctypes.byref(state), ctypes.byref(floor), 1, omega) == 0
    assert low == list(omega) and max(low) - min(low) < 1e-9  # level, the minimum thrust, not 220/0/0/0
    tilted = lib.Command(1.2, -1.2, 0.0, 4.0, 0.0, 0)
    assert lib.quadsym_inner_step(ptr, ctypes.byref(state), ctypes.byref(tilted), 1, omega) == COMMAND_LIMITED
    assert lib.quadsym_inner_step(ptr, ctypes.byref(state), None, 1, omega) == BAD_COMMAND


def test_integrator_reset_per_axis(api):
    cfg, lib = api
    memory, ptr = _new(lib)
    state, setpoint = _hover(lib)
    setpoint.position[0], setpoint.position[2] = 0.3, 0.9
    for _ in range(100):
        _step(lib, ptr, state, setpoint)
    out = (ctypes.c_double * 3)()
    lib.quadsym_get_integrator(ptr, out)
    before = list(out)
    lib.quadsym_reset_integrator(ptr, 0b100)
    lib.quadsym_get_integrator(ptr, out)
    assert list(out)[0:2] == before[0:2] and out[2] != before[2]


@pytest.fixture(scope="module")
def two_exports(tmp_path_factory):
    root = tmp_path_factory.mktemp("prefixed")
    export_c(preset("ardrone2"), root / "a", law="pid", prefix="qa")
    export_c(preset("crazyflie"), root / "b", law="backstepping", prefix="qb")
    return root


TWO = r"""
#include <stdio.h>
#include "qa_controller.h"
#include "qb_controller.h"
int main(void) {
    static qa_controller_t a;
    static qb_controller_t b;
    qa_state_t sa = {{0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    qb_state_t sb = {{0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    qa_setpoint_t pa = {{0.5, 0, 1}, {0, 0, 0}, {0, 0, 0}, 0.3};
    qb_setpoint_t pb = {{0.5, 0, 1}, {0, 0, 0}, {0, 0, 0}, 0.3};
    qa_attitude_command_t ca;
    qb_attitude_command_t cb;
    if (qa_init(&a, NULL) || qb_init(&b, NULL)) return 1;
    qa_reset(&a, &sa, &pa);
    qb_reset(&b, &sb, &pb);
    qa_outer_step_dt(&a, &sa, &pa, 0.004, 1, &ca);
    qb_outer_step_dt(&b, &sb, &pb, 0.004, 1, &cb);
    printf("%.17g %.17g %.17g %.17g\n", ca.pitch, ca.thrust, cb.pitch, cb.thrust);
    return 0;
}
"""


def test_two_prefixed_exports_link_into_one_binary(two_exports, tmp_path):
    a, b = two_exports / "a", two_exports / "b"
    for d, p in ((a, "qa"), (b, "qb")):
        build_export(d)
        names = sorted(x.name for x in d.iterdir())
        assert f"{p}_controller.h" in names and f"lib{p}.a" in names and not any("quadsym_" in n for n in names)
    main = tmp_path / "two.c"
    main.write_text(TWO)
    proc = subprocess.run(["cc", *STRICT_FLAGS, "-O2", "-I", str(a), "-I", str(b), str(main), str(a / "libqa.a"),
                           str(b / "libqb.a"), "-lm", "-o", str(tmp_path / "two")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    values = [float(v) for v in subprocess.run([str(tmp_path / "two")], capture_output=True, text=True,
                                               check=True).stdout.split()]
    assert values[0] > 0 and values[2] > 0 and abs(values[1] - values[3]) > 1  # two different vehicles


def test_public_header_has_no_casadi_names_and_the_struct_no_work_memory(two_exports):
    a = two_exports / "a"
    public = (a / "qa_controller.h").read_text() + (a / "qa_config.h").read_text()
    assert "casadi" not in public.lower()
    struct = public.split("typedef struct {\n    uint32_t magic;", 1)[1].split("} qa_controller_t;")[0]
    assert " w[" not in struct and "iw[" not in struct and "arg[" not in struct


def test_firmware_links_the_controller_alone_and_readme_states_the_footprint(two_exports, tmp_path):
    a = two_exports / "a"
    build_export(a)
    main = tmp_path / "fw.c"
    main.write_text('#include "qa_controller.h"\nint main(void) { static qa_controller_t c; '
                    'qa_attitude_command_t cmd; qa_state_t s = {{0,0,1},{0,0,0},{0,0,0},{0,0,0}}; '
                    'qa_setpoint_t p = {{0,0,1},{0,0,0},{0,0,0},0}; if (qa_init(&c, 0)) return 1; '
                    'return (int)qa_outer_step_dt(&c, &s, &p, 0.01, 1, &cmd); }\n')
    exe = tmp_path / "fw"
    subprocess.run(["cc", *STRICT_FLAGS, "-O2", "-I", str(a), str(main), str(a / "libqa.a"), "-lm", "-o", str(exe)],
                   check=True)
    assert subprocess.run([str(exe)]).returncode == 0
    symbols = subprocess.run(["nm", str(exe)], capture_output=True, text=True, check=True).stdout
    assert "qa_outer" in symbols and "qa_plant" not in symbols and "qa_sil_run" not in symbols
    readme = (a / "README.md").read_text()
    measured = re.search(r"Stack of the outer path: at most (\d+) bytes", readme)
    assert measured and 0 < int(measured.group(1)) < 4096
    assert re.search(r"\| `qa_generated\.c` \| \d+ \|", readme)


FLIGHT_API = Path(__file__).resolve().parent / "c" / "test_flight_api.c"


@pytest.mark.parametrize("law, precision", [("pid", "double"), ("backstepping", "double"), ("pid", "float")])
def test_flight_api_clean_under_sanitizers(tmp_path, law, precision):
    directory = tmp_path / "export"
    export_c(preset("ardrone2"), directory, law=law, precision=precision, check=False)
    flags = [*STRICT_FLAGS, "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
             "-fno-omit-frame-pointer", "-I", str(directory)]
    macros = [f"-DI_TILT={outer_index('tilt')}", f"-DI_THRUST_MIN={outer_index('thrust_min')}",
              f"-DI_THRUST_MAX={outer_index('thrust_max')}", f"-DI_KI={outer_index('ki')}", f"-DI_I={outer_index('i')}"]
    exe = tmp_path / "flight_api"
    proc = subprocess.run(["cc", *flags, *macros, str(FLIGHT_API), str(directory / "quadsym_generated.c"),
                           str(directory / "quadsym_controller.c"), "-lm", "-o", str(exe)], capture_output=True,
                          text=True)
    assert proc.returncode == 0, proc.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0 and "all flight API checks passed" in run.stdout, run.stdout + run.stderr


@pytest.mark.parametrize("prefix", ["9lives", "Upper", "a-b", "x_", ""])
def test_export_c_refuses_a_bad_prefix(quadsym_exe, clean_env, tmp_path, prefix):
    done = subprocess.run([quadsym_exe, "export-c", "--prefix", prefix, "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, env=clean_env, timeout=120)
    assert done.returncode == 2 and "--prefix" in done.stderr and not (tmp_path / "out").exists()
