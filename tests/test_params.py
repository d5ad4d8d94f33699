"""Parameters: validation, presets and design files."""

import math

import pytest

from quadsym import (
    AxisDesign, Design, DesignFileError, ParameterError, QuadsymError, UnknownPresetError, Vehicle,
    design_gains, load_design, preset, preset_names,
)

GOOD_VEHICLE = dict(name="t", mass=0.5, arm_length=0.2, thrust_factor=1e-5, drag_factor=2e-7, inertia=(3e-3, 3e-3, 5e-3))
BAD_NUMBERS = [0, 0.0, -1.0, math.nan, math.inf, -math.inf, float("1e400"), "1.0", None, True, [1.0]]


@pytest.mark.parametrize("field", ["mass", "arm_length", "thrust_factor", "drag_factor", "gravity"])
@pytest.mark.parametrize("value", BAD_NUMBERS)
def test_vehicle_rejects_bad_numbers(field, value):
    with pytest.raises(ParameterError) as info:
        Vehicle(**{**GOOD_VEHICLE, field: value})
    assert isinstance(info.value, ValueError)
    assert ("g" if field == "gravity" else field) in str(info.value)
    assert "finite number > 0" in str(info.value)


@pytest.mark.parametrize("inertia", [(1e-3, 1e-3), (1e-3, 1e-3, 1e-3, 1e-3), (1e-3, -1e-3, 1e-3), "abc", 3.0,
                                     (1e-3, 1e-3, 5e-3)])
def test_vehicle_rejects_bad_inertia(inertia):
    """Wrong count, non-positive, or not a rigid body's (Izz > Ixx + Iyy violates the triangle law)."""
    with pytest.raises(ParameterError, match="inertia"):
        Vehicle(**{**GOOD_VEHICLE, "inertia": inertia})


@pytest.mark.parametrize("field", ["natural_frequency", "damping_ratio", "lam"])
@pytest.mark.parametrize("value", [0, -0.5, math.nan, math.inf, "x"])
def test_axis_design_rejects_bad_numbers(field, value):
    kwargs = dict(natural_frequency=1.0, damping_ratio=0.7, lam=1.0, axis="y")
    kwargs[field] = value
    with pytest.raises(ParameterError) as info:
        AxisDesign(**kwargs)
    assert "(y axis)" in str(info.value)


def test_unknown_keyword_is_type_error():
    with pytest.raises(TypeError):
        AxisDesign(1.0, 0.7, omega=2.0)


def test_unknown_preset():
    with pytest.raises(UnknownPresetError, match="ardrone2, crazyflie"):
        preset("ardrone3")
    assert issubclass(UnknownPresetError, ValueError)


def test_presets_are_physical():
    """Each preset hovers with its rotors at Omega_h: 4 t Omega_h^2 = m g, and sources are recorded."""
    for name in preset_names():
        v = preset(name).vehicle
        assert 4 * v.thrust_factor * v.hover_rotor_speed**2 == pytest.approx(v.mass * v.gravity, rel=1e-14)
        assert set(v.notes) == {"mass", "arm_length", "thrust_factor", "drag_factor", "inertia", "max_rotor_speed",
                                "motor_time_constant"}
        assert v.max_rotor_speed > v.hover_rotor_speed
    ar = preset("ardrone2")
    assert ar.vehicle.mass == 0.42  # manufacturer's figure with the indoor hull
    assert (ar.x.natural_frequency, ar.x.damping_ratio) == (1.26, 0.60)  # paper, Sec. 8, pitch
    assert (ar.y.natural_frequency, ar.y.damping_ratio) == (1.22, 0.59)  # paper, Sec. 8, roll
    cf = preset("crazyflie").vehicle
    assert 0.027 <= cf.mass <= 0.030
    # Crazyflie motors reach about 2500 rad/s (Bitcraze thrust stand); hover must be well below
    assert 1000 < cf.hover_rotor_speed < 2500


def test_with_overrides_recomputes_default_lambda():
    base = preset("ardrone2")
    new = base.with_overrides(wn=[2.0, 2.0, 2.0])
    assert new.x.lam == pytest.approx(0.6 * 2.0)
    kept = base.with_overrides(mass=1.0)
    assert kept.x.lam == base.x.lam and kept.vehicle.mass == 1.0


def _write(tmp_path, text, name="design.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_design_file_with_preset(tmp_path):
    path = _write(tmp_path, 'name = "heavy"\npreset = "ardrone2"\n[vehicle]\nmass = 0.5\n[design]\nwn = [1.0, 1.1, 1.2]\nlam = 0.9\n')
    design = load_design(path)
    assert design.name == "heavy" and design.vehicle.mass == 0.5
    assert [design.x.natural_frequency, design.y.natural_frequency, design.z.natural_frequency] == [1.0, 1.1, 1.2]
    assert design.y.damping_ratio == 0.59 and design.z.lam == 0.9
    assert design_gains(design).x.kr == pytest.approx(2 * 0.5 * 0.60 * 1.0)


def test_design_file_without_preset(tmp_path):
    path = _write(tmp_path, """
[vehicle]
mass = 1.2
arm_length = 0.25
thrust_factor = 1.2e-5
drag_factor = 2.5e-7
inertia = [0.011, 0.012, 0.02]
[design]
wn = 1.5
zeta = 0.8
""")
    design = load_design(path)
    assert design.vehicle.name == "custom" and design.z.damping_ratio == 0.8


@pytest.mark.parametrize(
    "text, match",
    [
        ('preset = "ardrone2"\n[vehicle]\nmas = 0.5\n', "unknown key vehicle.'mas'"),
        ('preset = "ardrone2"\nwn = 1.0\n', "unknown key 'wn'"),
        ('preset = "ardrone2"\n[design]\nomega = 1.0\n', "unknown key design.'omega'"),
        ('preset = "ardrone2"\n[design]\nwn = [1.0, 2.0]\n', "list of 3"),
        ('preset = "ardrone2"\n[design]\nzeta = -1\n', "zeta"),
        ('preset = "ardrone2"\n[vehicle]\nmass = "heavy"\n', "mass"),
        ('preset = "nope"\n', "vehicle must be one of"),
        ('[design]\nwn = 1.0\nzeta = 0.5\n', "missing key vehicle"),
        ('preset = "ardrone2"\n[vehicle\nmass = 1\n', "not valid TOML"),
        ('preset = "ardrone2"\nvehicle = 3\n', "vehicle must be a table"),
    ],
)
def test_design_file_errors(tmp_path, text, match):
    with pytest.raises(DesignFileError, match=match) as info:
        load_design(_write(tmp_path, text))
    assert "\n" not in str(info.value).strip()


def test_missing_design_file(tmp_path):
    with pytest.raises(DesignFileError, match="does not exist"):
        load_design(tmp_path / "nope.toml")
    with pytest.raises(DesignFileError, match="is a directory"):
        load_design(tmp_path)


def test_every_error_is_a_value_error():
    for cls in (QuadsymError, ParameterError, DesignFileError, UnknownPresetError):
        assert issubclass(cls, ValueError)


def test_design_rejects_wrong_types():
    with pytest.raises(ParameterError):
        Design("not a vehicle", AxisDesign(1, 1), AxisDesign(1, 1), AxisDesign(1, 1))
