"""System identification of the closed-loop attitude response (quadsym.identify).

Synthetic logs from known models are the independent truth (simulated event by event with the
matrix exponential, not on the fitter's grid); the two real PX4 flights of the shared folder
check the fit on data, and are skipped when that folder is absent.
"""

import ast
import contextlib
import io
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from quadsym.common.errors import QuadsymError
from quadsym.identify import IdentificationError, OutputExistsError
from quadsym.identify import fit, logs, segments, synthetic
from quadsym.identify.command import identify, summary, write_outputs

ROOM = Path(__file__).resolve().parents[1] / "quadsym" / "identify"
SECOND = {"roll": {"wn": 18.0, "zeta": 0.6, "delay_s": 0.03, "gain": 0.95},
          "pitch": {"wn": 25.0, "zeta": 0.8, "delay_s": 0.02, "gain": 1.02}}
FIRST = {"roll": {"tau_s": 0.06, "delay_s": 0.035, "gain": 0.97},
         "pitch": {"tau_s": 0.09, "delay_s": 0.025, "gain": 1.03}}
SAMPLE = 1 / 92.0  # s, one attitude sample
#: Tolerances of the recovered parameters (relative, but the dead time: one attitude sample, half
#: a sample where the setpoint keeps its own clock; a plain CSV has the setpoint held onto the
#: attitude clock by the logger, which makes the dead time look shorter by half a sample on average).
#: Measured: wn within 1.1 %, zeta 0.4 %, tau 0.6 %, gain 0.15 %, dead time 1.4 ms (7.9 ms plain).
TOLERANCE = {"wn": 0.03, "zeta": 0.05, "tau_s": 0.03, "gain": 0.02}


@pytest.fixture(scope="module")
def flight():
    """A second-order flight with ground stretches and a roll flip, written in the three formats."""
    return synthetic.synthetic_flight(SECOND, flip_at_s=20.0, seed=1)


@pytest.fixture(scope="module")
def files(flight, tmp_path_factory):
    log, _ = flight
    root = tmp_path_factory.mktemp("synthetic")
    (root / "csv").mkdir()
    synthetic.write_ulog2csv(log, root / "csv", prefix="17_20_28")
    return {"ulg": synthetic.write_ulog(log, root / "flight.ulg"), "ulog2csv": root / "csv",
            "plain": synthetic.write_plain_csv(log, root / "plain.csv")}


def _assert_recovered(found, truth, delay_tolerance=SAMPLE):
    for name, value in truth.items():
        if name == "delay_s":
            assert abs(found[name] - value) <= delay_tolerance, (name, found[name], value)
        else:
            assert found[name] == pytest.approx(value, rel=TOLERANCE[name]), name


# --- the model simulation and the frames -------------------------------------------------------

def test_simulation_is_the_exact_step_response_with_a_fractional_dead_time():
    dt, t = 0.01, np.arange(300) * 0.01
    wn, zeta, delay, gain = 20.0, 0.5, 0.034, 0.9
    y = fit.simulate("second-order", (wn, zeta, delay, gain), np.ones(t.size), 0.0, dt)
    s = np.clip(t - delay, 0.0, None)
    wd = wn * np.sqrt(1 - zeta**2)
    exact = gain * (1 - np.exp(-zeta * wn * s) * (np.cos(wd * s) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * s)))
    np.testing.assert_allclose(y, exact, atol=1e-12)
    y1 = fit.simulate("first-order", (0.05, 0.017, 1.1), np.ones(t.size), 0.0, dt)
    np.testing.assert_allclose(y1, 1.1 * (1 - np.exp(-np.clip(t - 0.017, 0, None) / 0.05)), atol=1e-12)


def test_simulation_starts_at_rest_at_the_first_angle():
    y = fit.simulate("second-order", (15.0, 0.7, 0.02, 0.8), np.full(200, 0.25), 0.2, 0.01)
    np.testing.assert_allclose(y, 0.2, atol=1e-12)  # input 0.25 rad x gain 0.8: already at rest


def test_frequency_response_has_the_exact_dead_time():
    params = {"wn": 20.0, "zeta": 0.5, "delay_s": 0.03, "gain": 1.0}
    g = fit.frequency_response("second-order", params, [1e-3, 20.0])
    assert abs(g[0]) == pytest.approx(1.0, abs=1e-6)
    assert abs(g[1]) == pytest.approx(1.0 / (2 * 0.5))  # |G(j wn)| = 1 / (2 zeta)
    assert np.angle(g[1]) == pytest.approx(-np.pi / 2 - 20.0 * 0.03)


def test_euler_angles_of_quaternions_including_past_pi():
    roll = np.array([0.3, -1.2, 3.1, -3.1, 0.0])
    pitch = np.array([0.2, -0.5, 0.1, 1.2, -1.4])
    r, p = logs.euler_from_quaternion(synthetic.quaternion_from_euler(roll, pitch, 0.7))
    np.testing.assert_allclose(r, roll, atol=1e-12)
    np.testing.assert_allclose(p, pitch, atol=1e-12)


# --- the readers -------------------------------------------------------------------------------

def test_written_ulog_is_valid_for_pyulog(flight, files):
    pyulog = pytest.importorskip("pyulog")
    log, _ = flight
    with contextlib.redirect_stdout(io.StringIO()) as printed:
        ulog = pyulog.ULog(str(files["ulg"]))
    assert not ulog.file_corruption and printed.getvalue() == ""
    counts = {d.name: len(d.data["timestamp"]) for d in ulog.data_list}
    assert counts == {"vehicle_attitude": log.t_att.size, "vehicle_attitude_setpoint": log.t_sp.size,
                      "actuator_armed": log.t_armed.size}
    again = files["ulg"].with_name("rewritten.ulg")  # pyulog's own writer takes what it parsed
    ulog.write_ulog(str(again))
    assert logs.read_logs([again])[0].angles["roll"].tolist() == logs.read_logs([files["ulg"]])[0].angles["roll"].tolist()


@pytest.mark.parametrize("kind", ["ulg", "ulog2csv", "plain"])
def test_readers_give_the_logged_signals(flight, files, kind):
    log, _ = flight
    (read,) = logs.read_logs([files[kind]])
    np.testing.assert_allclose(read.t_att, log.t_att, atol=1e-6)
    np.testing.assert_allclose(np.angle(np.exp(1j * (read.angles["roll"] - log.angles["roll"]))), 0, atol=1e-6)
    np.testing.assert_allclose(read.angles["pitch"], log.angles["pitch"], atol=1e-6)
    assert read.thrust_sp is not None
    if kind != "plain":
        np.testing.assert_allclose(read.setpoints["pitch"], log.setpoints["pitch"], atol=1e-6)
        assert read.armed.tolist() == log.armed.tolist()


def test_ulog2csv_files_are_recognised_by_header_not_name(flight, tmp_path):
    log, _ = flight
    for path in synthetic.write_ulog2csv(log, tmp_path):
        path.rename(tmp_path / f"renamed_{len(path.name)}.csv")
    (read,) = logs.read_logs([tmp_path])
    assert read.t_sp.size == log.t_sp.size and read.armed is not None


def test_setpoint_from_q_d_when_newer_px4_drops_the_euler_angles(flight, tmp_path):
    log, _ = flight
    _, sp, _ = synthetic.write_ulog2csv(log, tmp_path)
    header, *rows = sp.read_text().splitlines()
    keep = [i for i, name in enumerate(header.split(",")) if name not in ("roll_body", "pitch_body")]
    sp.write_text("\n".join(",".join(r.split(",")[i] for i in keep) for r in [header, *rows]) + "\n")
    (read,) = logs.read_logs([tmp_path])
    np.testing.assert_allclose(read.setpoints["pitch"], log.setpoints["pitch"], atol=1e-6)
    np.testing.assert_allclose(read.thrust_sp, log.thrust_sp, atol=1e-6)  # |thrust_body|


def test_a_full_ulog2csv_export_takes_the_named_topics(flight, tmp_path):
    log, _ = flight
    att, sp, _ = synthetic.write_ulog2csv(log, tmp_path, prefix="log1")
    (tmp_path / "log1_vehicle_attitude_groundtruth_0.csv").write_text(att.read_text())  # alike, not ours
    (tmp_path / "log1_mc_virtual_attitude_setpoint_0.csv").write_text(sp.read_text())
    (tmp_path / "log1_vehicle_attitude_1.csv").write_text(att.read_text())  # a second instance
    (tmp_path / "log1_sensor_combined_0.csv").write_text("timestamp,gyro_rad[0]\n1,0\n2,0\n")
    (read,) = logs.read_logs([tmp_path])
    assert "log1_vehicle_attitude_0.csv" in read.source and read.t_att.size == log.t_att.size


# --- recovery of known models --------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["ulg", "ulog2csv", "plain"])
def test_second_order_parameters_are_recovered(files, kind):
    result = identify([files[kind]]).to_json()
    assert result["model"] == "second-order" and set(result["axes"]) == {"roll", "pitch"}
    for axis, truth in SECOND.items():
        found = result["axes"][axis]
        _assert_recovered(found, truth, SAMPLE if kind == "plain" else SAMPLE / 2)
        assert found["fit_percent"] > 95 and found["warnings"] == []


@pytest.mark.parametrize("excitation", [{"roll": ("steps", 0.2), "pitch": ("chirp", 0.15)},
                                        {"roll": ("chirp", 0.2), "pitch": ("prbs", 0.1)}])
def test_first_order_parameters_are_recovered(excitation, tmp_path):
    log, _ = synthetic.synthetic_flight(FIRST, model="first-order", excitation=excitation, seed=2)
    result = identify([synthetic.write_ulog(log, tmp_path / "f.ulg")], model="first-order").to_json()
    for axis, truth in FIRST.items():
        found = result["axes"][axis]
        assert "wn" not in found and set(found["std"]) == {"tau_s", "delay_s", "gain"}
        _assert_recovered(found, truth, SAMPLE / 2)


def test_several_segments_are_fitted_at_once(files):
    result = identify([files["ulg"]])
    assert len(result.details["roll"]["segments"]) == 2  # before and after the flip
    assert result.details["roll"]["samples"] == sum(s["samples"] for s in result.details["roll"]["segments"])


def test_ground_and_flip_are_excluded(flight, files):
    _, info = flight
    result = identify([files["ulg"]], axes="roll").to_json()
    reasons = [e["reason"] for e in result["excluded"]]
    assert reasons.count("ground") == 2 and reasons.count("flip") == 1
    flip = [e["window_s"] for e in result["excluded"] if e["reason"] == "flip"][0]
    assert info["flip_s"][0] <= flip[0] and flip[1] <= info["flip_s"][1] + 0.3  # the lag of the response
    take_off, landing = info["flight_s"]
    for segment in result["axes"]["roll"]["segments"]:
        t0, t1 = segment["window_s"]
        assert take_off < t0 and t1 < landing
        assert t1 < info["flip_s"][0] or t0 > info["flip_s"][1]


def test_grid_holds_the_setpoint_and_interpolates_the_attitude(flight):
    log, _ = flight
    selection = segments.select_segments(log, dt=0.005)
    segment = selection.segments[0]
    assert np.allclose(np.diff(segment.t), 0.005)
    assert set(np.round(segment.setpoints["roll"], 9)) <= set(np.round(log.setpoints["roll"], 9))
    np.testing.assert_allclose(segment.angles["pitch"], np.interp(segment.t, log.t_att, log.angles["pitch"]))


def test_no_excitation_gives_a_warning(tmp_path):
    log, _ = synthetic.synthetic_flight(SECOND, excitation={"roll": ("prbs", 0.2), "pitch": ("none", 0.0)}, seed=3)
    result = identify([synthetic.write_plain_csv(log, tmp_path / "flat.csv")]).to_json()
    assert result["axes"]["roll"]["warnings"] == []
    warning = result["axes"]["pitch"]["warnings"][0]  # then, maybe, parameters on their bounds
    assert "pitch not excited" in warning and "\n" not in warning


def test_not_logged_samples_are_left_out(flight, tmp_path):
    log, info = flight
    path = synthetic.write_plain_csv(log, tmp_path / "nan.csv")
    lines = path.read_text().splitlines()
    hole = [i for i, line in enumerate(lines[1:], 1) if 12.0 < float(line.split(",")[0]) < 12.5]
    for i in hole:
        lines[i] = lines[i].split(",")[0] + ",nan,nan,nan,nan,0.4"
    path.write_text("\n".join(lines) + "\n")
    result = identify([path]).to_json()
    assert any(e["reason"] == "gap" and 11.9 < e["window_s"][0] < 12.1 for e in result["excluded"])
    _assert_recovered(result["axes"]["pitch"], SECOND["pitch"])


def test_summary_is_a_line_per_axis(files):
    text = summary(identify([files["ulg"]]))
    assert text.splitlines()[0].startswith("roll: wn 1") and "rad/s" in text and "fit 9" in text


# --- bad inputs ----------------------------------------------------------------------------------

def _csv(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize("case, word", [
    ("missing", "no such file"), ("columns", "columns must be"), ("empty", "at least 2 samples"),
    ("text", "values must be numbers"), ("garbage_ulog", "not a readable ULog"), ("no_paths", "paths"),
    ("axis", "axis must be"), ("axis_empty", "axis must be"), ("model", "model must be one of"),
])
def test_bad_input_is_one_line_naming_the_parameter(files, tmp_path, case, word):
    header = "t,roll_sp,roll,pitch_sp,pitch\n"
    args = {
        "missing": ([tmp_path / "nope.ulg"], {}),
        "columns": ([_csv(tmp_path / "x.csv", "time,a,b\n1,2,3\n")], {}),
        "empty": ([_csv(tmp_path / "e.csv", header)], {}),
        "text": ([_csv(tmp_path / "t.csv", header + "0,a,b,c,d\n1,2,3,4,5\n")], {}),
        "garbage_ulog": ([_csv(tmp_path / "g.ulg", "not a ulog")], {}),
        "no_paths": ([], {}),
        "axis": ([files["plain"]], {"axes": "roll,yaw"}),
        "axis_empty": ([files["plain"]], {"axes": ""}),
        "model": ([files["plain"]], {"model": "third-order"}),
    }[case]
    with pytest.raises(IdentificationError) as caught:
        identify(args[0], **args[1])
    assert isinstance(caught.value, QuadsymError) and isinstance(caught.value, ValueError)
    message = str(caught.value)
    assert word in message and "\n" not in message


def test_a_plain_csv_without_an_axis_says_so(tmp_path):
    path = _csv(tmp_path / "roll.csv", "t,roll_sp,roll\n" + "".join(f"{i * 0.01},0,0\n" for i in range(500)))
    with pytest.raises(IdentificationError, match="axis 'pitch' has no setpoint"):
        identify([path])


def test_a_log_without_flight_says_so(tmp_path):
    path = _csv(tmp_path / "ground.csv", "t,roll_sp,roll,pitch_sp,pitch,thrust\n"
                + "".join(f"{i * 0.01},0.1,0,0.1,0,0\n" for i in range(500)))
    with pytest.raises(IdentificationError, match="no flight segment"):
        identify([path])


# --- outputs -------------------------------------------------------------------------------------

def test_outputs_are_written_and_not_overwritten_without_force(files, tmp_path):
    result = identify([files["ulg"]])
    out = write_outputs(result, tmp_path / "ident")
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["identified.toml", "identify.json", "fit_roll.png", "fit_pitch.png", "bode.png", "report.md",
         ".quadsym-manifest.json"])
    design = tomllib.loads((out / "identified.toml").read_text())
    assert design["inner"]["model"] == "second-order"
    assert set(design["inner"]["roll"]) == {"wn", "zeta", "delay_s", "gain", "interval"}
    assert design["inner"]["pitch"]["wn"] == pytest.approx(result.axes["pitch"].params["wn"], rel=1e-5)
    assert design["inner"]["pitch"]["interval"] == result.to_json()["axes"]["pitch"]["interval"]
    assert "fit (NRMSE" in "".join(line for line in (out / "identified.toml").read_text().splitlines()[:4])
    assert json.loads((out / "identify.json").read_text()) == json.loads(json.dumps(result.to_json()))
    assert all((out / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for f in ("fit_roll.png", "bode.png"))
    assert "| roll |" in (out / "report.md").read_text()
    with pytest.raises(OutputExistsError, match="exists .*--force"):
        write_outputs(result, out)
    (out / "notes.txt").write_text("mine")
    write_outputs(result, out, force=True)
    assert (out / "notes.txt").read_text() == "mine"  # issue #23: --force never deletes the user's files
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ident"]  # no temporary directory left
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == [".quadsym-manifest.json"]


def test_json_of_the_result(files):
    data = json.loads(json.dumps(identify([files["plain"]], axes=["pitch"]).to_json()))
    axis = data["axes"]["pitch"]
    assert set(data["axes"]) == {"pitch"} and data["source"] == [str(files["plain"])]
    assert {"wn", "zeta", "delay_s", "gain", "fit_percent", "window_s", "samples", "std", "warnings"} <= set(axis)
    assert axis["window_s"][0] < axis["window_s"][1] and axis["samples"] > 1000


# --- layering ------------------------------------------------------------------------------------

@pytest.mark.parametrize("path", sorted(ROOM.glob("*.py")), ids=lambda p: p.name)
def test_heavy_modules_are_imported_lazily(path):
    heavy = {"scipy", "matplotlib", "sympy", "control", "casadi", "pyulog", "pandas"}
    for node in ast.parse(path.read_text()).body:
        names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
            [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
        assert not {n.split(".")[0] for n in names} & heavy, f"{path.name} imports {names} at module level"


def test_importing_the_room_is_cheap():
    code = ("import sys, quadsym.identify.command; "
            "print(sorted(m for m in ('scipy', 'matplotlib', 'pyulog', 'sympy') if m in sys.modules))")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          check=True).stdout.strip() == "[]"


# --- real PX4 flights ----------------------------------------------------------------------------

def _flightlogs():
    env = os.environ.get("QUADSYM_FLIGHTLOGS")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "flightlogs"


@pytest.fixture(scope="module")
def flightlogs():
    folder = _flightlogs()
    if not folder.is_dir():
        pytest.skip(f"real flight logs not found (set QUADSYM_FLIGHTLOGS); looked in {folder}")
    return folder


#: Fit % measured with the second-order model (aquaquad roll 94.3, pitch 87.6; s250 roll 95.1,
#: pitch 84.5), rounded down to what the tests ask. The AquaQuad's response is overdamped: zeta
#: ends on its bound 2 (with a warning) and the first-order model fits as well (94.3, 87.6).
REAL_FIT = {"aquaquad-2016-09-17": {"roll": 90, "pitch": 85}, "s250-2016-12-13": {"roll": 90, "pitch": 80}}


@pytest.mark.parametrize("name", sorted(REAL_FIT))
def test_real_flight_is_fitted(flightlogs, name):
    if not (flightlogs / name).is_dir():
        pytest.skip(f"{name} not in {flightlogs}")
    result = identify([flightlogs / name], window_s=1000.0).to_json()  # one window a segment: the fit, not the interval
    for axis, level in REAL_FIT[name].items():
        found = result["axes"][axis]
        assert found["fit_percent"] > level, (axis, found)
        assert 2 <= found["wn"] <= 60 and 0.1 <= found["zeta"] <= 2 and 0 <= found["delay_s"] <= 0.3
        assert 0.8 <= found["gain"] <= 1.2


def test_real_flips_are_excluded(flightlogs):
    folder = flightlogs / "aquaquad-2016-09-17"
    if not folder.is_dir():
        pytest.skip(f"aquaquad-2016-09-17 not in {flightlogs}")
    result = identify([folder], axes="roll", model="first-order", window_s=1000.0).to_json()
    flips = [e["window_s"] for e in result["excluded"] if e["reason"] == "flip"]
    assert len(flips) == 2  # the two flips, roll through +-pi
    for t0, t1 in (s["window_s"] for s in result["axes"]["roll"]["segments"]):
        assert all(t1 < f0 or t0 > f1 for f0, f1 in flips)
    assert result["axes"]["roll"]["fit_percent"] > 90


# ---------------------------------------------------------------------------------------------
# The command line
# ---------------------------------------------------------------------------------------------


def _cli(argv, capsys):
    from quadsym.cli.main import main

    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_json_reports_each_axis(files, capsys):
    code, out, err = _cli(["identify", str(files["plain"]), "--json"], capsys)
    assert code == 0, err
    data = json.loads(out)
    for axis in ("roll", "pitch"):
        for key in ("wn", "zeta", "delay_s", "gain", "fit_percent", "window_s", "samples"):
            assert key in data["axes"][axis]
    assert abs(data["axes"]["roll"]["wn"] / SECOND["roll"]["wn"] - 1) < 0.03


def test_cli_writes_outputs_and_refuses_to_overwrite(files, tmp_path, capsys):
    out = tmp_path / "ident"
    code, _, err = _cli(["identify", str(files["plain"]), "--out", str(out)], capsys)
    assert code == 0, err
    assert {"identified.toml", "identify.json", "fit_roll.png", "bode.png", "report.md"} <= {p.name for p in out.iterdir()}
    before = sorted((p.name, p.stat().st_mtime_ns) for p in out.iterdir())
    code, _, err = _cli(["identify", str(files["plain"]), "--out", str(out)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--force" in err
    assert sorted((p.name, p.stat().st_mtime_ns) for p in out.iterdir()) == before


@pytest.mark.parametrize("argv, word", [
    (["identify", "no-such-file.ulg"], "no-such-file"),
    (["identify", "{plain}", "--axis", "yaw"], "axis"),
    (["identify", "{plain}", "--model", "third-order"], "--model"),
    (["identify", "{plain}", "--window", "0.5"], "--window"),
    (["identify", "{plain}", "--window", "nan"], "--window"),
])
def test_cli_bad_input_is_one_line_exit_2(files, capsys, argv, word):
    argv = [a.format(plain=files["plain"]) for a in argv]
    code, out, err = _cli(argv, capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and word in err
    assert "Traceback" not in err
