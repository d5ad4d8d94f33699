"""The identified interval (issue 20, points 3, 5 and 6): windows, the hull, disagreement, binary ULog.

The truths are the synthetic vehicles' own parameters (simulated event by event, independently of
the fitter) and, on the real S250 log, the spread the issue measured over two windows (pitch wn
13.8 and 15.7 rad/s). Real logs are skipped with the reason when the shared folder is absent.
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from quadsym.identify import IdentificationError, synthetic
from quadsym.identify.command import identify, write_outputs
from quadsym.identify.interval import DISAGREE_SIGMA, disagreement, hull
from quadsym.identify.segments import Segment, windows

#: A vehicle whose attitude loop is second order with a dead time, not the builtin loop.
TRUE_LOOP = {"roll": {"wn": 16.0, "zeta": 0.55, "delay_s": 0.04, "gain": 1.0},
             "pitch": {"wn": 21.0, "zeta": 0.7, "delay_s": 0.025, "gain": 0.97}}


def _inside(interval, value):
    return interval[0] <= value <= interval[1]


# --- the pieces ------------------------------------------------------------------------------------

def test_windows_overlap_and_cover_the_segment():
    t = np.arange(0.0, 100.0, 0.01)
    seg = Segment("s", t, {}, {})
    found = windows(seg, 30.0, 0.5)
    assert found[0] == (0, 3000) and found[-1][1] == t.size  # the last ends at the end
    assert all(b - a == 3000 for a, b in found)
    assert all(found[k + 1][0] - found[k][0] == 1500 for k in range(len(found) - 2))
    assert windows(Segment("s", t[:4000], {}, {}), 30.0, 0.5) == [(0, 4000)]  # shorter than 1.5 windows: one


def test_hull_widens_each_informing_window_and_keeps_the_rest_unwidened():
    est, std = {"wn": 10.0}, {"wn": 0.5}
    wins = [({"wn": 8.0}, {"wn": 1.0}, []),  # informs: 8 - hypot(1, 0.015 * 8)
            ({"wn": 14.0}, {"wn": 0.2}, []),  # informs: 14 + hypot(0.2, 0.015 * 14)
            ({"wn": 30.0}, {"wn": 40.0}, [])]  # does not inform (40 > 0.5 * 30): 30 itself
    lo, hi = hull(est, std, wins, {"wn": (0.5, 300.0)}, 0.01)["wn"]
    assert lo == pytest.approx(8.0 - np.hypot(1.0, 0.12)) and hi == 30.0
    lo, hi = hull(est, std, wins[:2], {"wn": (7.5, 300.0)}, 0.01)["wn"]
    assert lo == 7.5 and hi == pytest.approx(14.0 + np.hypot(0.2, 0.21))  # clipped to the search bounds


def test_windows_sharing_data_are_not_compared():
    wins = [({"wn": 10.0}, {"wn": 0.1}, []), ({"wn": 12.0}, {"wn": 0.1}, [])]
    apart = disagreement(wins, [("a", 0.0, 30.0), ("a", 15.0, 45.0)], 0.01)
    assert apart == {"wn": 0.0}
    apart = disagreement(wins, [("a", 0.0, 30.0), ("a", 30.5, 60.0)], 0.01)
    assert apart["wn"] == pytest.approx(2.0 / np.hypot(np.hypot(0.1, 0.15), np.hypot(0.1, 0.18)))


# --- a vehicle that changes between two flights ----------------------------------------------------

@pytest.fixture(scope="module")
def drifting(tmp_path_factory):
    """Pitch wn 14 rad/s in the first flight, 17 rad/s in the second; written as ulog2csv CSVs."""
    first = {"roll": TRUE_LOOP["roll"], "pitch": {**TRUE_LOOP["pitch"], "wn": 14.0}}
    second = {"roll": TRUE_LOOP["roll"], "pitch": {**TRUE_LOOP["pitch"], "wn": 17.0}}
    logs = [synthetic.synthetic_flight(truth, flight_s=40.0, seed=seed)[0] for truth, seed in ((first, 4), (second, 5))]
    log, _ = synthetic.join_flights(logs)
    folder = tmp_path_factory.mktemp("drift")
    synthetic.write_ulog2csv(log, folder, prefix="drift")
    return identify([folder], axes="pitch").to_json()["axes"]["pitch"]


def test_the_interval_covers_a_vehicle_that_changes_between_segments(drifting):
    assert len(drifting["segments"]) == 2 and len(drifting["windows"]) >= 2
    assert _inside(drifting["interval"]["wn"], 14.0) and _inside(drifting["interval"]["wn"], 17.0)
    for w in drifting["windows"]:
        for name, value in w["params"].items():
            assert _inside(drifting["interval"][name], value), (name, w)
    # the standard error of the one fit over both flights does not cover them: that was the defect
    est, std = drifting["wn"], drifting["std"]["wn"]
    assert not (est - 2 * std <= 14.0 and 17.0 <= est + 2 * std)


def test_windows_that_disagree_are_reported(drifting):
    assert "wn" in drifting["disagree"] and drifting["disagreement"]["wn"] > DISAGREE_SIGMA
    assert any("disagree" in w and "wn" in w for w in drifting["warnings"])


# --- the round trip: a known vehicle, identified ---------------------------------------------------

@pytest.fixture(scope="module")
def round_trip(tmp_path_factory):
    log, _ = synthetic.synthetic_flight(TRUE_LOOP, excitation={"roll": ("prbs", 0.15), "pitch": ("steps", 0.15)},
                                        flight_s=70.0, seed=11)
    root = tmp_path_factory.mktemp("roundtrip")
    (root / "csv").mkdir()
    synthetic.write_ulog2csv(log, root / "csv", prefix="log7")
    result = identify([root / "csv"])
    return result, write_outputs(result, root / "out")


def test_identify_recovers_the_true_loop_inside_its_interval(round_trip):
    result, _ = round_trip
    for axis, truth in TRUE_LOOP.items():
        found = result.to_json()["axes"][axis]
        for name in ("wn", "zeta", "delay_s"):
            assert _inside(found["interval"][name], truth[name]), (axis, name, found["interval"][name], truth[name])
        assert found["interval"]["wn"][1] - found["interval"]["wn"][0] < 0.2 * truth["wn"]  # and it is informative


def test_the_written_design_carries_the_interval(round_trip):
    from quadsym.design.design_file import load_design

    result, out = round_trip
    design = load_design(out / "identified.toml")
    data = result.to_json()["axes"]
    for axis in TRUE_LOOP:
        channel = getattr(design.inner, axis)
        assert {k: list(v) for k, v in channel.interval.items()} == data[axis]["interval"]
        assert _inside(channel.interval["wn"], TRUE_LOOP[axis]["wn"])
    written = json.loads((out / "identify.json").read_text())["axes"]["pitch"]
    assert {"estimate", "interval", "windows", "disagree", "disagreement"} <= set(written)
    assert all({"window_s", "fit_percent", "params", "std"} <= set(w) for w in written["windows"])


# --- real logs -------------------------------------------------------------------------------------

def _flightlogs():
    env = os.environ.get("QUADSYM_FLIGHTLOGS")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "flightlogs"


def _real(*parts):
    path = _flightlogs().joinpath(*parts)
    if not path.exists():
        pytest.skip(f"real flight log {'/'.join(parts)} not found (set QUADSYM_FLIGHTLOGS); looked in {path}")
    return path


@pytest.fixture(scope="module")
def s250():
    return identify([_real("s250-2016-12-13")]).to_json()["axes"]


def test_the_s250_interval_contains_every_window_estimate(s250):
    for axis, found in s250.items():
        assert len(found["windows"]) >= 6
        for w in found["windows"]:
            for name, value in w["params"].items():
                assert _inside(found["interval"][name], value), (axis, name, w)
    # the issue measured pitch wn 13.8 and 15.7 rad/s on two windows, both fitting as well
    assert _inside(s250["pitch"]["interval"]["wn"], 13.8) and _inside(s250["pitch"]["interval"]["wn"], 15.7)


def test_the_s250_windows_disagree_beyond_the_standard_error(s250):
    pitch = s250["pitch"]
    assert "wn" in pitch["disagree"]
    assert any("disagree" in w for w in pitch["warnings"])
    assert pitch["interval"]["wn"][1] - pitch["interval"]["wn"][0] > 6 * pitch["std"]["wn"]


def test_the_sitl_ulog_gives_an_honest_low_fit_and_a_warning():
    pytest.importorskip("pyulog")
    data = identify([_real("ulog", "sample_px4_events.ulg")]).to_json()["axes"]
    for axis, found in data.items():
        assert found["fit_percent"] < 50, (axis, found["fit_percent"])
        assert any("not excited" in w or "fit" in w for w in found["warnings"]), found["warnings"]


def test_the_sitl_ulog_is_read_from_thrust_body(capsys):
    pytest.importorskip("pyulog")
    from quadsym.identify.logs import read_logs

    log = read_logs([_real("ulog", "sample_px4_events.ulg")])[0]
    assert log.thrust_sp is not None and 0.1 < float(np.median(log.thrust_sp[log.thrust_sp > 0.05])) < 1.0


def test_a_ulog_that_never_left_the_ground_is_exit_2_one_line(capsys):
    pytest.importorskip("pyulog")
    from quadsym.cli.main import main

    code = main(["identify", str(_real("ulog", "sample_ground.ulg"))])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "no flight segment" in err, err
    with pytest.raises(IdentificationError, match="no flight segment"):
        identify([_real("ulog", "sample_ground.ulg")])
