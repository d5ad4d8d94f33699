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
