"""identify --vehicle FILE|NAME and --mass: identified.toml is the user's vehicle; a fallback to a
preset is said loudly (stderr and the file's first line)."""

import json
import tomllib

import pytest

from quadsym.design.design_file import load_design
from quadsym.design.presets import preset
from quadsym.identify import synthetic

SECOND = {"roll": {"wn": 18.0, "zeta": 0.6, "delay_s": 0.03, "gain": 0.95},
          "pitch": {"wn": 25.0, "zeta": 0.8, "delay_s": 0.02, "gain": 1.02}}
AIRFRAME = ('name = "mine"\n[vehicle]\nmass = 0.75\narm_length = 0.125\nhover_throttle = 0.38\nmotor_kv = 2300\n'
            'battery_voltage = 11.1\nmotor_time_constant = 0.03\n[design]\nwn = 2.0\nzeta = 0.7\n')


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    flight, _ = synthetic.synthetic_flight(SECOND, flight_s=20.0, seed=3)  # short: the vehicle is the point
    return synthetic.write_plain_csv(flight, tmp_path_factory.mktemp("log") / "plain.csv")


def same(a, b):
    """Two vehicles alike but for their name (identified.toml is named "identified")."""
    return {**a.to_dict(), "name": ""} == {**b.to_dict(), "name": ""}


def _cli(argv, capsys):
    from quadsym.cli.main import main

    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_without_a_vehicle_the_preset_is_a_loud_fallback(log, tmp_path, capsys):
    code, out, err = _cli(["identify", str(log), "--out", str(tmp_path / "a")], capsys)
    assert code == 0, err
    assert "WARNING" in err and "ardrone2" in err and "--vehicle FILE" in err
    text = (tmp_path / "a" / "identified.toml").read_text()
    assert text.startswith("# WARNING: no --vehicle given") and 'preset = "ardrone2"' in text
    assert same(load_design(tmp_path / "a" / "identified.toml").vehicle, preset("ardrone2").vehicle)


def test_a_design_file_is_the_vehicle_written(log, tmp_path, capsys):
    mine = tmp_path / "mine.toml"
    mine.write_text(AIRFRAME)
    code, out, err = _cli(["identify", str(log), "--vehicle", str(mine), "--out", str(tmp_path / "b")], capsys)
    assert code == 0, err
    assert "WARNING" not in err
    assert "thrust_factor: derived" in out and "inertia: derived" in out  # printed
    path = tmp_path / "b" / "identified.toml"
    text = path.read_text()
    assert "preset" not in tomllib.loads(text) and "WARNING" not in text
    assert "# derived: T_max / Omega_max^2" in text  # the derived values labelled in the file
    written, given = load_design(path), load_design(mine)
    assert same(written.vehicle, given.vehicle) and written.axes == given.axes
    assert written.inner.pitch.natural_frequency == pytest.approx(25.0, rel=0.03)  # the identified inner loop


def test_mass_over_a_preset_and_the_json(log, tmp_path, capsys):
    code, out, err = _cli(["identify", str(log), "--vehicle", "crazyflie", "--mass", "0.032", "--json",
                           "--out", str(tmp_path / "c")], capsys)
    assert code == 0, err
    data = json.loads(out)
    assert data["vehicle"]["mass"] == 0.032 and data["vehicle"]["preset"] == "crazyflie"
    assert data["vehicle"]["fallback"] is False
    written = load_design(tmp_path / "c" / "identified.toml")
    assert written.vehicle.mass == 0.032 and written.vehicle.inertia == preset("crazyflie").vehicle.inertia


def test_mass_alone_still_warns(log, tmp_path, capsys):
    code, out, err = _cli(["identify", str(log), "--mass", "0.9", "--out", str(tmp_path / "d")], capsys)
    assert code == 0 and "WARNING" in err and "its inertia, rotors" in err
    assert load_design(tmp_path / "d" / "identified.toml").vehicle.mass == 0.9


@pytest.mark.parametrize("argv, word", [
    (["--vehicle", "no-such-preset"], "vehicle"),
    (["--vehicle", "missing.toml"], "missing.toml"),
    (["--mass", "-1"], "--mass"),
    (["--mass", "heavy"], "--mass"),
])
def test_a_bad_vehicle_is_one_line_exit_2_and_nothing_written(log, tmp_path, capsys, argv, word):
    out_dir = tmp_path / "e"
    code, out, err = _cli(["identify", str(log), "--out", str(out_dir), *argv], capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and word in err
    assert not out_dir.exists()
