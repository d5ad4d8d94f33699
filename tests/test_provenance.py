"""A flight can be traced to its inputs: simulate's JSON and the .meta.json beside its CSV carry the
version, the design and its gains, the loop, and every input; the figures include attitude and rotors."""

import json

from quadsym.cli.main import main
from quadsym.common.version import __version__


def _run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


def test_json_and_metadata_name_every_input(tmp_path, capsys):
    argv = ["simulate", "--scenario", "hover", "--duration", "12", "--noise", "0.002", "--seed", "7",
            "--vehicle", "crazyflie", "--wn", "2.5", "--rate", "250", "--out", str(tmp_path / "f"), "--json"]
    report = json.loads(_run(argv, capsys))
    gains = json.loads(_run(["gains", "--vehicle", "crazyflie", "--wn", "2.5", "--json"], capsys))
    p = report["provenance"]
    assert p["quadsym_version"] == __version__
    assert p["design"]["name"] == "crazyflie"
    assert p["design"]["axes"] == gains["axes"] and p["design"]["vehicle"] == gains["vehicle"]
    assert p["loop"]["rate_hz"] == 250 and p["loop"]["inner_rate_hz"] == 500
    assert p["inputs"] == {"scenario": "hover", "controller": "pid", "backend": "python", "duration_s": 12.0,
                           "noise_std_m": 0.002, "drop_rate": 0.0, "seed": 7, "fault": None}
    meta = json.loads((tmp_path / "f" / "hover_pid.meta.json").read_text())
    assert meta["provenance"] == json.loads(json.dumps(p))
    header = (tmp_path / "f" / "hover_pid.csv").read_text().splitlines()[0].split(",")
    assert meta["columns"] == header and set(meta["units"]) == set(header)


def test_fault_is_recorded(capsys):
    report = json.loads(_run(["simulate", "--fault", "heavy", "--duration", "12", "--json"], capsys))
    assert report["provenance"]["inputs"]["fault"] == "heavy"
    assert "mass_scale=1.3" in report["provenance"]["loop"]["faults"]


def test_attitude_and_rotor_figures_are_written(tmp_path, capsys):
    report = json.loads(_run(["simulate", "--scenario", "hover", "--duration", "10", "--out", str(tmp_path), "--json"],
                             capsys))
    for key in ("attitude", "rotors", "xyz", "path_3d"):
        data = open(report["paths"][key], "rb").read(8)
        assert data.startswith(b"\x89PNG"), key
