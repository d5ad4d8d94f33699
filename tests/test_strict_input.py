"""Strict parsing and bounded values (issue #23, points 7, 9 and the design-file part of 4): ASCII numbers,
an option given once, dt a real number, set_params limits within physical ranges (Python and C alike),
extreme design values refused before any numeric work, design files read as bounded regular files."""

import ctypes
import math
import os
import subprocess
import sys
import types

import numpy as np
import pytest

from quadsym import preset
from quadsym.cli.main import main
from quadsym.common.errors import ParameterError, QuadsymError
from quadsym.common.parsing import UsageError, number
import quadsym.design.params as params


def check_physical(design):
    return params.check_physical(design)


def _one_line(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


# --- point 9: ASCII numbers, an option once, dt a real number ---------------------------------

@pytest.mark.parametrize("text", ["１", "０.5", "1_000", " 1", "٣", "1e5\n", "0x10", "inf", "nan"])
def test_option_numbers_are_ascii(text):
    with pytest.raises(UsageError):
        number("--wn", text)


def test_full_width_digits_are_what_float_accepts_and_the_cli_refuses(capsys):
    import unicodedata

    assert unicodedata.name("１") == "FULLWIDTH DIGIT ONE" and float("１.5") == 1.5  # why float() alone is not enough
    assert "--wn" in _one_line(["gains", "--wn", "１.5"], capsys)
    from quadsym.tune.constraints import parse_constraints

    with pytest.raises(ParameterError, match="ASCII"):
        parse_constraints(["tilt=０.4"])
    assert parse_constraints(["tilt=0.4"]) == {"tilt": 0.4}


def test_a_repeated_option_is_refused(capsys):
    assert "--wn" in _one_line(["gains", "--wn", "1", "--wn", "2"], capsys)
    assert "--out" in _one_line(["verify", "--out", "a", "--out", "b"], capsys)
    from quadsym.tune.constraints import parse_constraints

    with pytest.raises(ParameterError, match="once"):
        parse_constraints(["tilt=0.4", "tilt=0.5"])
    from quadsym.design.options import DesignParser

    parser = DesignParser(prog="m")
    with pytest.raises(SystemExit) as exit_:
        parser.parse_args(["--mass", "1", "--mass", "2"])
    assert exit_.value.code == 2
    assert parser.parse_args(["--mass", "1"]).mass == "1"  # once is fine, and the parser is reusable
    assert parser.parse_args(["--mass", "2"]).mass == "2"


@pytest.mark.parametrize("dt", ["0.01", True, False, b"0.01", None, [0.01], np.array([0.01])])
def test_dt_is_a_real_number(dt):
    from quadsym.controller.controller import check_dt

    with pytest.raises(ParameterError, match="dt"):
        check_dt(dt)


def test_step_refuses_dt_text_and_bool():
    from quadsym import Controller, Setpoint, State

    ctrl = Controller(preset("ardrone2"))
    here = State(position=(0, 0, 1), velocity=(0, 0, 0))
    for dt in ("0.01", True):
        with pytest.raises(ParameterError, match="dt"):
            ctrl.step(here, Setpoint(position=(0, 0, 1)), dt=dt)
    assert ctrl.step(here, Setpoint(position=(0, 0, 1)), dt=np.float32(0.01)) is not None
    assert ctrl.step(here, Setpoint(position=(0, 0, 1)), dt=1) is not None  # an int is a real number of seconds


# --- point 9: set_params limits within physical ranges, Python and C bit for bit --------------

@pytest.fixture(scope="module")
def cctrl():
    from quadsym import CController

    return CController(preset("ardrone2"))


def _c_check(ctrl, outer, inner):
    """quadsym_check_params of the CController's library, and whether quadsym_set_params took the vectors."""
    v = np.ascontiguousarray(np.concatenate([outer, inner]), dtype=float)
    pointer = v.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    before = ctrl._memory.raw
    code = int(ctrl._lib.quadsym_check_params(pointer))
    taken = ctrl._lib.quadsym_set_params(ctrl._ptr, pointer) == 0
    if not taken:
        assert ctrl._memory.raw == before  # refused: the controller is untouched
    return code, taken


def _hostile_vectors(outer, inner):
    """The default vectors with one entry set to 1e308, a denormal, or one ulp either side of its range."""
    from quadsym.export.functions import INNER_LAYOUT, OUTER_LAYOUT, RANGES

    for which, base, layout in (("outer", outer, OUTER_LAYOUT), ("inner", inner, INNER_LAYOUT)):
        k = 0
        for name, size, _ in layout:
            low, high = RANGES[name]
            for value in (1e308, 5e-324, 1e-310, low, high, np.nextafter(low, -1.0), np.nextafter(high, math.inf)):
                vector = base.copy()
                vector[k:k + size] = value
                if name == "thrust_min":  # keep thrust_max above it, so the entry tested is thrust_min's
                    vector[k + 1] = max(vector[k + 1], np.nextafter(value, math.inf))
                yield (name, value), (vector, inner) if which == "outer" else (outer, vector)
            k += size


def test_set_params_limits_are_physical_and_python_and_c_agree(cctrl):
    """Every entry at 1e308, a denormal, its range's ends and one ulp beyond: the Python check and the C
    check of a CController return the same index (the bounds are exact hexadecimal literals in C)."""
    from quadsym.export.functions import check_parameters, outer_index

    outer, inner = cctrl._outer.copy(), cctrl._inner.copy()
    assert check_parameters(outer, inner) == 0 and _c_check(cctrl, outer, inner) == (0, True)
    refused = 0
    for (name, value), (o, i) in _hostile_vectors(outer, inner):
        python = check_parameters(o, i)
        assert _c_check(cctrl, o, i) == (python, python == 0), (name, value)
        refused += python != 0
    assert refused >= 3 * 45  # 1e308, 5e-324 and one ulp out are refused for every entry
    for name in ("thrust_max", "max_speed", "max_distance", "m"):  # 1e308 is no limit
        o = outer.copy()
        o[outer_index(name)] = 1e308
        assert check_parameters(o, inner) == 1 + outer_index(name) == _c_check(cctrl, o, inner)[0], name
    for name in ("thrust_min", "fz_min", "lam", "period", "i"):  # a denormal is no limit and no gain
        o = outer.copy()
        o[outer_index(name)] = 5e-324
        assert check_parameters(o, inner) == 1 + outer_index(name) == _c_check(cctrl, o, inner)[0], name
    _c_check(cctrl, outer, inner)  # back to the design's own


def test_every_preset_and_the_law_vectors_are_within_the_ranges():
    from quadsym.controller.controller import law_vectors
    from quadsym.design.presets import preset_names

    for name in preset_names():
        for law in ("pid", "backstepping"):
            law_vectors(preset(name), law)  # raises if a value of a real vehicle is out of its range
        check_physical(preset(name))


# --- point 7: extreme design values: exit 2 before any numeric work ---------------------------

@pytest.mark.parametrize("command", ["verify", "tune"])
@pytest.mark.parametrize("option, value, name", [("--mass", "1e-308", "mass"), ("--wn", "1e-300", "wn"),
                                                 ("--zeta", "1e6", "zeta"), ("--mass", "1e308", "mass"),
                                                 ("--g", "1e-300", "g"), ("--inertia", "1e-300", "inertia")])
def test_extreme_design_values_are_one_line(command, option, value, name, capsys, tmp_path):
    err = _one_line([command, option, value, "--out", str(tmp_path / "o")], capsys)
    assert name in err and "within [" in err, err
    assert not (tmp_path / "o").exists()


def test_ranges_are_inclusive_and_an_ulp_outside_is_refused():
    base = preset("ardrone2")
    low, high, _ = params.VEHICLE_RANGES["mass"]
    for mass in (low, high):
        check_physical(base.with_overrides(mass=mass, max_rotor_speed=1e4))
    for mass in (np.nextafter(low, 0.0), np.nextafter(high, math.inf)):
        with pytest.raises(ParameterError, match="mass"):
            check_physical(base.with_overrides(mass=float(mass), max_rotor_speed=1e4))
    low, high, _ = params.AXIS_RANGES["zeta"]
    check_physical(base.with_overrides(zeta=high))
    with pytest.raises(ParameterError, match="zeta"):
        check_physical(base.with_overrides(zeta=float(np.nextafter(high, math.inf))))


def test_a_slow_loop_is_refused_by_its_settling_time():
    """zeta = 0.011, wn = 0.2: each within its range, but the slowest pole (zeta wn = 2.2e-3 1/s) needs
    8 / 2.2e-3 = 3636 s to settle, more than the hour a flight may last."""
    with pytest.raises(ParameterError, match="settles within 3600 s"):
        check_physical(preset("ardrone2").with_overrides(zeta=0.011, wn=0.2))
    check_physical(preset("ardrone2").with_overrides(zeta=0.012, wn=0.2))  # 8 / 2.4e-3 = 3333 s


def test_write_certificate_estimates_the_step_samples_before_allocating(tmp_path):
    """From the API (no command-line check), zeta = 1e6 asked for 1.3e9 periods (87.9 GiB)."""
    from quadsym.verify.certificate import write_certificate

    design = preset("ardrone2").with_overrides(zeta=1e6)
    cert = types.SimpleNamespace(figures={"gains": types.SimpleNamespace(design=design)}, rate=100.0)
    with pytest.raises(ParameterError, match="periods"):
        write_certificate(cert, tmp_path / "o")
    assert not (tmp_path / "o").exists()


# --- point 4, design files: a regular file, checked on the open descriptor, 1 MiB at most ------

def _quadsym(*argv, cwd):
    exe = os.path.join(os.path.dirname(sys.executable), "quadsym")
    return subprocess.run([exe, *argv], capture_output=True, text=True, timeout=60, cwd=cwd,
                          stdin=subprocess.DEVNULL)


def test_a_fifo_and_dev_zero_as_design_are_one_line_and_fast(tmp_path):
    fifo = tmp_path / "d.toml"
    os.mkfifo(fifo)
    for path in (str(fifo), "/dev/zero"):
        done = _quadsym("gains", "--design", path, cwd=tmp_path)  # a hang would hit the timeout
        assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
        assert "not a regular file" in done.stderr and path in done.stderr


def test_read_capped_never_blocks_on_a_fifo_swapped_in(tmp_path):
    from quadsym.common.files import read_capped

    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    with pytest.raises(QuadsymError, match="not a regular file"):
        read_capped(fifo, 1 << 20, "design file")  # opened O_NONBLOCK, refused on fstat: no writer needed
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * ((1 << 20) + 1))
    from quadsym.design.design_file import load_design

    with pytest.raises(QuadsymError, match="larger than 1048576 bytes"):
        load_design(big)
    (tmp_path / "ok.toml").write_bytes(b'preset = "ardrone2"\n' + b"#" * 1000 + b"\n")
    assert load_design(tmp_path / "ok.toml").name == "ardrone2"


def test_outer_poles_within_the_nyquist_limit_of_the_rate(capsys, tmp_path):
    """wn = 400 rad/s (zeta 0.6: the pair's modulus is wn) is beyond pi * 100 Hz = 314.16 rad/s, within
    pi * 250 Hz = 785.4 rad/s; zeta = 10 at wn = 20 puts the fast real root at 20 (10 + sqrt(99)) = 399 rad/s."""
    design = preset("ardrone2").with_overrides(wn=400.0)
    with pytest.raises(ParameterError, match="Nyquist"):
        params.check_sampled(design, 100.0)
    params.check_sampled(design, 250.0)
    assert params.fastest_pole(preset("ardrone2").with_overrides(wn=20.0, zeta=10.0).x) == pytest.approx(
        20.0 * (10.0 + math.sqrt(99.0)), rel=1e-15)
    err = _one_line(["verify", "--wn", "20", "--zeta", "10", "--out", str(tmp_path / "o")], capsys)
    assert "Nyquist" in err and "314.2" in err
    err = _one_line(["simulate", "--wn", "400", "--rate", "100"], capsys)
    assert "Nyquist" in err
