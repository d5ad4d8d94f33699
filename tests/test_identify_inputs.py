"""Bounded and checked inputs of ``quadsym identify``: time, file kinds and sizes (issue 23, points 4, 7, 8).

Each case is a regression test of a defect measured before the fix: a stray timestamp in a 400 KB
log took 848 MB (t = 1e5 s) or tried to allocate 68.5 GiB (t = 1e8 s); a FIFO named ``*.csv`` in
a log folder hung the command; reversed time was fitted (exit 0) and an inf timestamp gave a
traceback. The memory cases run in a child process under ``RLIMIT_AS``; the FIFO cases under a
timeout.
"""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from quadsym.identify import IdentificationError, synthetic
from quadsym.identify.command import identify
from quadsym.identify.logs import MAX_CSV_BYTES, MAX_LINE_BYTES

SECOND = {"roll": {"wn": 18.0, "zeta": 0.6, "delay_s": 0.03, "gain": 0.95},
          "pitch": {"wn": 25.0, "zeta": 0.8, "delay_s": 0.02, "gain": 1.02}}
#: Address space of a child process that identifies a 400 KB log (measured: 331 MB peak with
#: one BLAS thread); the stray timestamp took 848 MB of resident memory before the fix.
ADDRESS_SPACE = 600 << 20


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    """The lines of a plain CSV of a 60 s flight (about 400 KB), header first."""
    log, _ = synthetic.synthetic_flight(SECOND, seed=1)
    path = synthetic.write_plain_csv(log, tmp_path_factory.mktemp("plain") / "plain.csv")
    return path.read_text().splitlines()


def _write(path, rows):
    path.write_text("\n".join(rows) + "\n")
    return path


def _with_times(rows, times):
    out = [rows[0]]
    for row, t in zip(rows[1:], times):
        out.append(",".join([repr(float(t))] + row.split(",")[1:]))
    return out


def _times(rows):
    return np.array([float(r.split(",")[0]) for r in rows[1:]])


def _child(argv, limit=None, timeout=60):
    """``quadsym`` in a child process, optionally under an address-space limit; (code, stdout, stderr)."""
    code = textwrap.dedent(f"""
        import resource, sys
        if {limit or 0!r}:
            resource.setrlimit(resource.RLIMIT_AS, ({limit!r}, {limit!r}))
        from quadsym.cli.main import main
        sys.exit(main({argv!r}))
    """)
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, env=env)
    return done.returncode, done.stdout, done.stderr


def _one_line(err):
    return len(err.strip().splitlines()) == 1 and "Traceback" not in err


# --- time ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("stray", [1e5, 1e8])
def test_a_stray_timestamp_splits_the_segment_within_bounded_memory(rows, tmp_path, stray):
    t = _times(rows)
    t[len(t) // 2] = stray
    path = _write(tmp_path / "stray.csv", _with_times(rows, t))
    assert 350e3 < path.stat().st_size < 450e3
    code, out, err = _child(["identify", str(path), "--axis", "roll", "--json"], limit=ADDRESS_SPACE)
    assert code == 0, err[-600:]
    found = json.loads(out)["axes"]["roll"]
    assert found["wn"] == pytest.approx(SECOND["roll"]["wn"], rel=0.03)
    # the flight is cut at the stray sample: no segment spans it
    middle = t[len(t) // 2 - 1]
    assert all(not (w[0] < middle < w[1]) for w in (s["window_s"] for s in found["segments"]))


def test_a_stray_setpoint_timestamp_loses_no_flight(tmp_path):
    log, _ = synthetic.synthetic_flight(SECOND, seed=1)
    clean = synthetic.write_ulog2csv(log, (tmp_path / "clean").mkdir() or tmp_path / "clean", prefix="a")
    stray = tmp_path / "stray"
    stray.mkdir()
    for path in clean:
        lines = path.read_text().splitlines()
        if path.name.endswith("vehicle_attitude_setpoint_0.csv"):
            fields = lines[len(lines) // 2].split(",")
            lines[len(lines) // 2] = ",".join(["100000000000000"] + fields[1:])  # t = 1e8 s in us
        _write(stray / path.name, lines)
    before = identify([tmp_path / "clean"], axes="roll", window_s=1000.0).to_json()["axes"]["roll"]
    after = identify([stray], axes="roll", window_s=1000.0).to_json()["axes"]["roll"]
    assert after["samples"] >= before["samples"] - 5  # both sides of the stray setpoint are flown
    assert after["wn"] == pytest.approx(SECOND["roll"]["wn"], rel=0.03)


@pytest.mark.parametrize("value", ["inf", "-inf", "nan"])
def test_a_non_finite_timestamp_is_exit_2_one_line(rows, tmp_path, capsys, value):
    from quadsym.cli.main import main

    lines = list(rows)
    fields = lines[100].split(",")
    lines[100] = ",".join([value] + fields[1:])
    code = main(["identify", str(_write(tmp_path / "bad.csv", lines))])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and _one_line(err) and "finite" in err, err


@pytest.mark.parametrize("order", ["reversed", "shuffled"])
def test_reversed_or_shuffled_time_is_refused(rows, tmp_path, capsys, order):
    from quadsym.cli.main import main

    t = _times(rows)
    t = t[::-1] if order == "reversed" else np.random.default_rng(3).permutation(t)
    code = main(["identify", str(_write(tmp_path / f"{order}.csv", _with_times(rows, t))), "--out", str(tmp_path / "o")])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and _one_line(err) and "increase" in err, err
    assert not (tmp_path / "o").exists()


def test_time_jumping_back_ends_the_segment_with_a_warning(rows, tmp_path):
    t = _times(rows)
    k = len(t) // 2
    t[k:] -= 30.0  # the clock jumps back 30 s in the middle of the flight
    result = identify(_write(tmp_path / "jump.csv", _with_times(rows, t)), axes="roll").to_json()
    found = result["axes"]["roll"]
    jumps = [e for e in result["excluded"] if e["reason"] == "time jumps back"]
    assert len(jumps) == 1 and jumps[0]["window_s"] == pytest.approx([t[k - 1], t[k]], abs=1e-6)
    assert any("jumps back" in w for w in found["warnings"])
    assert len(found["segments"]) == 2  # one before the jump, one after; neither bridges it
    assert found["wn"] == pytest.approx(SECOND["roll"]["wn"], rel=0.03)


def test_a_too_fine_grid_step_is_refused_before_allocating(rows, tmp_path):
    from quadsym.identify.logs import read_logs
    from quadsym.identify.segments import MAX_GRID, select_segments

    log = read_logs([_write(tmp_path / "plain.csv", rows)])[0]
    with pytest.raises(IdentificationError, match=f"dt: .*{MAX_GRID}"):
        select_segments(log, dt=1e-9)


# --- files -----------------------------------------------------------------------------------------

@pytest.fixture
def fifo_folder(rows, tmp_path):
    folder = tmp_path / "logs"
    folder.mkdir()
    _write(folder / "plain.csv", rows)
    os.mkfifo(folder / "x_vehicle_attitude_0.csv")
    return folder


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")
def test_a_fifo_named_csv_in_a_log_folder_is_refused_not_waited_on(fifo_folder):
    code, out, err = _child(["identify", str(fifo_folder)], timeout=30)
    assert code == 2 and out == "" and _one_line(err) and "FIFO" in err, err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")
def test_a_fifo_given_as_a_path_is_refused(fifo_folder):
    code, out, err = _child(["identify", str(fifo_folder / "x_vehicle_attitude_0.csv")], timeout=30)
    assert code == 2 and _one_line(err) and "FIFO" in err, err


def test_a_csv_over_the_size_cap_is_refused_unread(tmp_path):
    path = tmp_path / "huge.csv"
    with open(path, "wb") as handle:  # 200 MB, sparse: the cap refuses it from its size
        handle.write(b"t,roll_sp,roll\n")
        handle.truncate(200 << 20)
    assert MAX_CSV_BYTES < path.stat().st_size
    code, out, err = _child(["identify", str(path)], limit=ADDRESS_SPACE)
    assert code == 2 and _one_line(err) and "MiB" in err, err


def test_a_single_line_csv_is_refused_within_bounded_memory(tmp_path):
    path = tmp_path / "line.csv"
    path.write_bytes(b"1," * (20 << 20))  # one 40 MB line: below the size cap, over the line cap
    code, out, err = _child(["identify", str(path)], limit=ADDRESS_SPACE)
    assert code == 2 and _one_line(err) and f"{MAX_LINE_BYTES >> 10} KiB" in err, err


def test_a_long_data_line_is_refused(rows, tmp_path):
    lines = list(rows)
    lines[50] = lines[50] + ",0" * MAX_LINE_BYTES
    with pytest.raises(IdentificationError, match="KiB"):
        identify(_write(tmp_path / "long.csv", lines))


def test_a_log_path_with_a_newline_is_data_in_the_written_files(rows, tmp_path):
    import tomllib

    from quadsym.identify.command import write_outputs

    folder = tmp_path / 'x\n[inner.evil]\nwn = 1\n# `'
    folder.mkdir()
    path = _write(folder / "plain.csv", rows)
    out = write_outputs(identify([path], axes="roll,pitch"), tmp_path / "out")
    design = tomllib.loads((out / "identified.toml").read_text())
    assert set(design["inner"]) == {"model", "roll", "pitch"}
    report = (out / "report.md").read_text()
    assert "\n[inner.evil]" not in report and not any(line.startswith("wn = 1") for line in report.splitlines())
