"""An airframe from what an owner knows (quadsym.design.airframe, a design file's [vehicle]).

The expected values are physical laws (T = t Omega^2 at the top speed, the hover throttle's thrust
share), a closed form summed by hand over the rotors' positions (parallel-axis theorem), and two
published inertias (Foerster's Crazyflie identification, PX4 SITL's Iris model)."""

import json
import math

import numpy as np
import pytest

from quadsym.common.errors import DesignFileError
from quadsym.design.airframe import DEFAULT_TORQUE_THRUST_RATIO, derived_notes, point_mass_inertia
from quadsym.design.design_file import design_from_mapping, design_to_toml, load_design
from quadsym.design.params import STANDARD_GRAVITY

DESIGN = {"wn": 2.0, "zeta": 0.7}


def vehicle(**keys):
    return design_from_mapping({"name": "mine", "vehicle": keys, "design": DESIGN}).vehicle


def test_the_thrust_factor_gives_the_stated_maximum_thrust_at_the_top_speed():
    v = vehicle(mass=0.75, arm_length=0.125, max_thrust=4.5, max_rotor_speed=2600.0)
    assert v.thrust_factor * 2600.0 ** 2 == pytest.approx(4.5, rel=1e-12)  # T = t Omega^2, eq. (39)
    assert v.max_rotor_speed == 2600.0
    assert "thrust_factor" in derived_notes(v) and derived_notes(v)["thrust_factor"].startswith("derived")


def test_the_top_speed_from_kv_and_battery():
    v = vehicle(mass=0.75, arm_length=0.125, max_thrust=4.5, motor_kv=2300, battery_voltage=11.1)
    # 2300 rpm/V x 11.1 V = 25530 rpm = 25530 / 9.5493 rad/s per rpm... = 2673.5 rad/s
    assert v.max_rotor_speed == pytest.approx(2673.5, abs=0.1)
    assert "no-load" in derived_notes(v)["max_rotor_speed"]


@pytest.mark.parametrize("factor, speed_share", [(0.0, "sqrt"), (1.0, "linear"), (0.5, "mixed")])
def test_the_hover_throttle_hovers_the_vehicle(factor, speed_share):
    mass, u = 0.75, 0.38
    v = vehicle(mass=mass, arm_length=0.125, hover_throttle=u, thrust_model_factor=factor, max_rotor_speed=2600.0)
    # hover: 4 t Omega_h^2 = m g (the Vehicle's own hover speed)
    assert 4 * v.thrust_factor * v.hover_rotor_speed ** 2 == pytest.approx(mass * STANDARD_GRAVITY)
    # the hover thrust share is PX4's rel_thrust at the throttle: f u^2 + (1 - f) u
    share = (v.hover_rotor_speed / v.max_rotor_speed) ** 2
    expected = {"sqrt": u, "linear": u ** 2, "mixed": 0.5 * u ** 2 + 0.5 * u}[speed_share]
    assert share == pytest.approx(expected, rel=1e-12)


def test_the_drag_factor_is_the_assumed_ratio_and_says_so():
    v = vehicle(mass=0.75, arm_length=0.125, max_thrust=4.5, max_rotor_speed=2600.0)
    # Foerster's Crazyflie: kM / kF = 7.94e-12 / 3.16e-10 N m / N
    assert v.drag_factor / v.thrust_factor == pytest.approx(0.025127, rel=1e-4)
    assert DEFAULT_TORQUE_THRUST_RATIO == pytest.approx(0.025127, rel=1e-4)
    assert "ASSUMPTION" in derived_notes(v)["drag_factor"]
    given = vehicle(mass=0.75, arm_length=0.125, max_thrust=4.5, max_rotor_speed=2600.0, torque_thrust_ratio=0.06)
    assert given.drag_factor == pytest.approx(0.06 * given.thrust_factor)
    assert "ASSUMPTION" not in derived_notes(given)["drag_factor"]


def test_point_mass_inertia_against_the_parallel_axis_sum():
    mass, arm, rotor, radius = 0.75, 0.125, 0.03, 0.05
    sphere = 0.4 * (mass - 4 * rotor) * radius ** 2  # solid sphere: 2/5 M R^2
    for layout in ("x", "+"):
        angles = np.radians([45, 135, 225, 315] if layout == "x" else [0, 90, 180, 270])
        positions = arm * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(4)])
        # I = sum m (|r|^2 - r_k^2) for each principal axis k
        by_hand = [sphere + sum(rotor * (p @ p - p[k] ** 2) for p in positions) for k in range(3)]
        assert point_mass_inertia(mass, arm, rotor, radius) == pytest.approx(by_hand, rel=1e-12)


@pytest.mark.parametrize("mass, arm, published, source", [
    (0.027, 0.046, (1.4e-5, 1.4e-5, 2.17e-5), "Foerster 2015, the Crazyflie 2.0"),
    # PX4 SITL Iris (iris.sdf): 1.5 kg, rotors at (0.13, +-0.22) and (-0.13, +-0.20) m
    (1.5, 0.5 * (math.hypot(0.13, 0.22) + math.hypot(0.13, 0.20)), (0.029125, 0.029125, 0.055225), "Iris"),
])
def test_the_estimated_inertia_is_within_a_factor_of_published_ones(mass, arm, published, source):
    """The defaults (ASSUMPTION) are a first estimate: within a factor 1.5 of two published inertias."""
    v = vehicle(mass=mass, arm_length=arm, thrust_factor=1e-8)
    ratios = np.array(v.inertia) / np.array(published)
    assert np.all((ratios > 1 / 1.5) & (ratios < 1.5)), (source, ratios)
    assert "ASSUMPTION" in derived_notes(v)["inertia"]


def test_given_values_are_kept_and_not_labelled():
    v = vehicle(mass=0.5, arm_length=0.2, thrust_factor=1e-5, drag_factor=2e-7, inertia=[3e-3, 3e-3, 5e-3])
    assert derived_notes(v) == {}
    assert (v.thrust_factor, v.drag_factor, v.inertia) == (1e-5, 2e-7, (3e-3, 3e-3, 5e-3))


def test_a_derived_design_writes_back_equal(tmp_path):
    design = design_from_mapping({"name": "mine", "design": DESIGN, "vehicle": {
        "mass": 0.75, "arm_length": 0.125, "hover_throttle": 0.38, "motor_kv": 2300, "battery_voltage": 11.1}})
    path = tmp_path / "back.toml"
    path.write_text(design_to_toml(design))
    assert load_design(path) == design


def test_over_a_preset_the_owner_keys_replace_the_preset_values():
    design = design_from_mapping({"preset": "crazyflie", "vehicle": {"max_thrust": 0.16}})
    assert design.vehicle.thrust_factor * design.vehicle.max_rotor_speed ** 2 == pytest.approx(0.16)
    assert design.vehicle.inertia == (1.395e-5, 1.436e-5, 2.173e-5)  # the preset's, not estimated


@pytest.mark.parametrize("keys, message", [
    ({"thrust_factor": 1e-8, "max_thrust": 4.5, "max_rotor_speed": 2600.0}, "both given"),
    ({"max_thrust": 4.5}, "needs the top rotor speed"),
    ({"max_thrust": 1.0, "max_rotor_speed": 2600.0}, "must exceed m g / 4"),
    ({"hover_throttle": 1.2, "max_rotor_speed": 2600.0}, "hover_throttle must be in"),
    ({"hover_throttle": 0.4, "thrust_model_factor": 2, "max_rotor_speed": 2600.0}, "thrust_model_factor"),
    ({"max_thrust": 4.5, "max_rotor_speed": 2600.0, "motor_kv": 2300, "battery_voltage": 11.1}, "both given"),
    ({"max_thrust": 4.5, "max_rotor_speed": 2600.0, "rotor_mass": 0.3}, "rotor_mass"),
    ({"max_thrust": -4.5, "max_rotor_speed": 2600.0}, "vehicle.max_thrust"),
    ({"thrust_factor": 1e-8, "motor_kv": 2300}, "motor_kv"),
])
def test_bad_airframe_keys_name_the_key(keys, message):
    with pytest.raises(DesignFileError, match=message):
        vehicle(mass=0.75, arm_length=0.125, **keys)


def test_gains_prints_the_derived_values(tmp_path, capsys):
    from quadsym.cli.main import main

    path = tmp_path / "mine.toml"
    path.write_text('name = "mine"\n[vehicle]\nmass = 0.75\narm_length = 0.125\nmax_thrust = 4.5\n'
                    'max_rotor_speed = 2600.0\n[design]\nwn = 2.0\nzeta = 0.7\n')
    assert main(["gains", "--design", str(path)]) == 0
    out = capsys.readouterr().out
    for key in ("thrust_factor", "drag_factor", "inertia"):
        assert f"  {key}: derived" in out
    assert main(["gains", "--design", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["vehicle_derived"]) == {"thrust_factor", "drag_factor", "inertia"}
    assert data["vehicle"]["thrust_factor"] * 2600.0 ** 2 == pytest.approx(4.5)


def test_gains_refuses_a_bad_airframe_in_one_line(tmp_path, capsys):
    from quadsym.cli.main import main

    path = tmp_path / "bad.toml"
    path.write_text('[vehicle]\nmass = 0.75\narm_length = 0.125\nmax_thrust = 4.5\n[design]\nwn = 2.0\nzeta = 0.7\n')
    assert main(["gains", "--design", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "vehicle.max_thrust needs the top rotor speed" in err
