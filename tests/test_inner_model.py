"""Inner-loop models in the design (issue 13): [inner] tables validated, carried, round-tripped."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

from quadsym import DesignFileError, ParameterError, design_from_mapping, load_design, preset
from quadsym.design.design_file import design_to_toml
from quadsym.design.inner import BUILTIN, InnerAxis, InnerModel, first_order_inner

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "identified_crazyflie.toml"

SECOND = {"wn": 25.0, "zeta": 0.7, "delay_s": 0.02, "gain": 0.95}


def _mapping(**channels):
    inner = {"model": "second-order", "pitch": dict(SECOND), "roll": dict(SECOND)}
    inner.update(channels)
    return {"preset": "ardrone2", "inner": inner}


def test_default_inner_is_builtin():
    for name in ("ardrone2", "crazyflie"):
        assert preset(name).inner == BUILTIN and preset(name).inner.builtin
    assert design_from_mapping({"preset": "ardrone2"}).inner == BUILTIN


def test_inner_table_is_carried_with_pitch_on_x_and_roll_on_y():
    data = _mapping(roll={"model": "first-order", "tau_s": 0.05})
    design = design_from_mapping(data)
    assert design.inner.kind == "second-order"
    assert design.inner.channel("x").natural_frequency == 25.0  # pitch
    assert design.inner.channel("y").kind == "first-order" and design.inner.channel("y").tau == 0.05  # roll
    z = design.inner.channel("z")  # no thrust table: ideal
    assert z.kind == "first-order" and z.tau == 0 and z.delay == 0 and z.gain == 1
    # the outer design is untouched by [inner]
    assert design.axes == preset("ardrone2").axes


@pytest.mark.parametrize("design", [
    preset("ardrone2"),
    preset("crazyflie"),
    design_from_mapping(_mapping(roll={"model": "first-order", "tau_s": 0.05, "delay_s": 0.01},
                                 thrust={"model": "first-order", "tau_s": 0.03},
                                 yaw={"wn": 5.0, "zeta": 1.2, "lag_s": 0.01})),
    load_design(EXAMPLE),
])
def test_design_files_round_trip(design, tmp_path):
    path = tmp_path / "d.toml"
    path.write_text(design_to_toml(design))
    back = load_design(path)
    assert back == design
    assert back.inner == design.inner and back.attitude == design.attitude


@pytest.mark.parametrize("channels, key", [
    ({"pitch": {**SECOND, "wn": -1.0}}, "inner.pitch.wn"),
    ({"pitch": {**SECOND, "zeta": 0.0}}, "inner.pitch.zeta"),
    ({"roll": {**SECOND, "delay_s": -0.1}}, "inner.roll.delay_s"),
    ({"roll": {**SECOND, "gain": 0.0}}, "inner.roll.gain"),
    ({"roll": {**SECOND, "lag_s": float("nan")}}, "inner.roll.lag_s"),
    ({"roll": {"model": "first-order", "tau_s": -0.01}}, "inner.roll.tau_s"),
    ({"roll": {"model": "first-order"}}, "inner.roll.tau_s"),
    ({"roll": {"model": "first-order", "tau_s": 0.1, "wn": 3.0}}, "inner.roll.'wn'"),
    ({"roll": {"model": "third-order", "tau_s": 0.1}}, "inner.roll.model"),
    ({"pitch": {**SECOND, "wn": "fast"}}, "inner.pitch.wn"),
    ({"pitch": {**SECOND, "omega": 3.0}}, "inner.pitch.'omega'"),
    ({"thrust": 0.1}, "inner.thrust"),
    ({"model": "fourth-order"}, "inner.model"),
    ({"model": "builtin"}, "inner.roll must be absent"),
    ({"rotor": {}}, "inner.'rotor'"),
])
def test_bad_inner_values_name_the_key(channels, key):
    with pytest.raises(DesignFileError, match=key.replace(".", r"\.")):
        design_from_mapping(_mapping(**channels))


def test_missing_inner_channel_and_model_are_refused():
    with pytest.raises(DesignFileError, match=r"inner\.roll"):
        design_from_mapping({"preset": "ardrone2", "inner": {"model": "first-order",
                                                             "pitch": {"tau_s": 0.1}}})
    with pytest.raises(DesignFileError, match=r"inner\.model"):
        design_from_mapping({"preset": "ardrone2", "inner": {"pitch": {"tau_s": 0.1}}})


def test_api_refuses_bad_values_with_parameter_error():
    with pytest.raises(ParameterError, match=r"inner\.pitch\.wn"):
        InnerAxis("second-order", natural_frequency=0.0, damping_ratio=0.7, name="inner.pitch")
    with pytest.raises(ParameterError, match=r"inner\.roll"):
        InnerModel("second-order", pitch=InnerAxis("first-order", tau=0.1))
    with pytest.raises(ParameterError, match="inner"):
        preset().with_inner("fast")


def test_frequency_response_is_the_closed_form():
    axis = InnerAxis("second-order", natural_frequency=20.0, damping_ratio=0.5, delay=0.03, gain=2.0, lag=0.05)
    w = np.array([0.1, 3.0, 20.0, 90.0])
    s = 1j * w
    expected = 2.0 * 400.0 / ((s**2 + 20.0 * s + 400.0) * (0.05 * s + 1)) * np.exp(-0.03 * s)
    assert np.allclose(axis.response(w), expected, rtol=1e-13)
    lag = first_order_inner(0.1).channel("z")
    assert lag.response(10.0) == pytest.approx(1 / (1 + 1j))


def test_outer_from_inner_is_the_papers_substitution():
    design = design_from_mapping(_mapping(roll={"wn": 1.22, "zeta": 0.59}, pitch={"wn": 1.26, "zeta": 0.60}))
    outer = design.with_outer_from_inner()
    assert (outer.x.natural_frequency, outer.x.damping_ratio) == (1.26, 0.60)  # pitch -> x
    assert (outer.y.natural_frequency, outer.y.damping_ratio) == (1.22, 0.59)  # roll -> y
    assert outer.z == design.z and outer.inner == design.inner
    assert outer.x.lam == pytest.approx(0.6 * 1.26)
    with pytest.raises(ParameterError, match="inner.model"):
        preset().with_outer_from_inner()
    first = design_from_mapping(_mapping(roll={"model": "first-order", "tau_s": 0.1}))
    with pytest.raises(ParameterError, match=r"inner\.roll\.model"):
        first.with_outer_from_inner()


def test_example_file_loads():
    design = load_design(EXAMPLE)
    assert design.inner.kind == "second-order"
    assert design.inner.pitch.lag == 0.072 and design.inner.thrust.tau == 0.072
    assert tomllib.loads(EXAMPLE.read_text())["preset"] == "crazyflie"


def test_readme_inner_example_is_the_example_file():
    import re

    blocks = re.findall(r"```toml\n(.*?)```", (REPO / "README.md").read_text(), flags=re.S)
    assert blocks
    shown = design_from_mapping(tomllib.loads(blocks[0]), source="README")
    example = load_design(EXAMPLE)
    assert shown.inner == example.inner and shown.axes == example.axes and shown.vehicle == preset("crazyflie").vehicle


def test_inner_from_table_is_the_file_form():
    from quadsym.design.design_file import inner_from_table

    table = {"model": "second-order", "pitch": dict(SECOND), "roll": {"model": "first-order", "tau_s": 0.04}}
    model = inner_from_table(table)
    assert model == design_from_mapping({"preset": "ardrone2", "inner": table}).inner
    assert inner_from_table(model.to_table()) == model
    with pytest.raises(DesignFileError, match=r"fit: inner\.pitch\.gain"):
        inner_from_table({**table, "pitch": {**SECOND, "gain": -1}}, source="fit")


# --- the identified interval (issue 20): [inner.<channel>.interval] -----------------------------------------------

INTERVAL = {"wn": [23.0, 27.5], "zeta": [0.6, 0.8], "delay_s": [0.0, 0.03]}


def test_interval_is_read_validated_and_round_trips(tmp_path):
    data = _mapping(pitch={**SECOND, "interval": dict(INTERVAL)},
                    roll={"model": "first-order", "tau_s": 0.05, "interval": {"tau_s": [0.04, 0.07]}})
    design = design_from_mapping(data)
    assert design.inner.pitch.interval == {"wn": (23.0, 27.5), "zeta": (0.6, 0.8), "delay_s": (0.0, 0.03)}
    assert design.inner.roll.interval == {"tau_s": (0.04, 0.07)}
    assert design.inner.thrust is None and design_from_mapping(_mapping()).inner.pitch.interval == {}
    text = design_to_toml(design)
    assert "[inner.pitch.interval]\nwn = [23.0, 27.5]\n" in text
    assert tomllib.loads(text)["inner"]["pitch"]["interval"] == INTERVAL
    path = tmp_path / "d.toml"
    path.write_text(text)
    back = load_design(path)
    assert back == design and back.inner.pitch.interval == design.inner.pitch.interval
    # an interval is part of equality: a design without it is another design
    assert back != design_from_mapping(_mapping(roll={"model": "first-order", "tau_s": 0.05}))
    # a model of the interval: the parameters replaced, no interval
    corner = design.inner.pitch.at({"wn": 23.0, "delay_s": 0.03})
    assert (corner.natural_frequency, corner.damping_ratio, corner.delay, corner.interval) == (23.0, 0.7, 0.03, {})


@pytest.mark.parametrize("interval, key", [
    ({"wn": [27.0, 23.0]}, "inner.pitch.interval.wn"),  # inverted
    ({"wn": [26.0, 27.0]}, "inner.pitch.interval.wn"),  # does not hold the value 25
    ({"wn": [25.0, 25.0 - 1e-9]}, "inner.pitch.interval.wn"),  # empty
    ({"wn": [0.0, 30.0]}, "inner.pitch.interval.wn"),  # wn > 0
    ({"zeta": [-0.1, 0.8]}, "inner.pitch.interval.zeta"),
    ({"delay_s": [-0.01, 0.03]}, "inner.pitch.interval.delay_s"),  # delay >= 0
    ({"gain": [0.9, float("inf")]}, "inner.pitch.interval.gain"),
    ({"gain": [float("nan"), 1.0]}, "inner.pitch.interval.gain"),
    ({"wn": [23.0]}, "inner.pitch.interval.wn"),
    ({"wn": 24.0}, "inner.pitch.interval.wn"),
    ({"wn": [23.0, "fast"]}, "inner.pitch.interval.wn"),
    ({"tau_s": [0.1, 0.2]}, "inner.pitch.interval.'tau_s'"),  # not a key of the second-order form
])
def test_bad_interval_names_the_field(interval, key):
    with pytest.raises(DesignFileError, match=key.replace(".", r"\.")):
        design_from_mapping(_mapping(pitch={**SECOND, "interval": interval}))


def test_api_interval_is_checked_with_parameter_error():
    with pytest.raises(ParameterError, match=r"inner\.roll\.interval\.delay_s"):
        InnerAxis("second-order", natural_frequency=20.0, damping_ratio=0.5, delay=0.02,
                  interval={"delay_s": (0.03, 0.04)}, name="inner.roll")
    with pytest.raises(ParameterError, match=r"inner\.roll\.interval\.wn"):
        InnerAxis("first-order", tau=0.1, interval={"wn": (1.0, 2.0)}, name="inner.roll")
    axis = InnerAxis("second-order", natural_frequency=20.0, damping_ratio=0.5, interval={"zeta": [0.4, 0.6]})
    assert axis.interval == {"zeta": (0.4, 0.6)} and hash(axis) == hash(axis.at({}))


def test_cli_refuses_a_bad_interval_in_one_line(quadsym_exe, tmp_path):
    import subprocess

    good = design_from_mapping(_mapping(pitch={**SECOND, "interval": {"wn": [23.0, 27.5]}}))
    text = design_to_toml(good)
    path = tmp_path / "bad.toml"
    path.write_text(text.replace("wn = [23.0, 27.5]", "wn = [27.5, 23.0]"))
    done = subprocess.run([quadsym_exe, "gains", "--design", str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stdout == ""
    assert len(done.stderr.splitlines()) == 1 and "inner.pitch.interval.wn" in done.stderr
    assert "Traceback" not in done.stderr
