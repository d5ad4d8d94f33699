"""Design overrides (issue #12): with_overrides and the CLI take the same forms; every vehicle field is
overridable from both; an inertia slightly past the triangle inequality is accepted with a warning."""

import json
import subprocess
import warnings

import pytest

import quadsym
from quadsym.design.options import DesignParser
from quadsym.design.params import INERTIA_TOLERANCE, InertiaWarning

BASE = quadsym.preset("crazyflie")


def _design(argv):
    args, design = DesignParser(prog="test").parse_design(argv)
    assert design is not None
    return design


@pytest.mark.parametrize("name", ["wn", "zeta", "lam"])
def test_one_value_means_all_three_axes(name):
    one = BASE.with_overrides(**{name: 1.5})
    three = BASE.with_overrides(**{name: [1.5, 1.5, 1.5]})
    assert one == three
    assert one == _design(["--vehicle", "crazyflie", f"--{name}", "1.5"])
    assert BASE.with_overrides(**{name: [1.5, 1.4, 1.3]}) == _design(["--vehicle", "crazyflie", f"--{name}",
                                                                       "1.5,1.4,1.3"])


def test_two_values_refused_naming_the_parameter():
    with pytest.raises(quadsym.ParameterError, match="wn must be one number or three"):
        BASE.with_overrides(wn=[1.0, 2.0])


@pytest.mark.parametrize("option, keyword, value, field", [
    ("--thrust-factor", "thrust_factor", 3e-8, "thrust_factor"),
    ("--drag-factor", "drag_factor", 8e-10, "drag_factor"),
    ("--max-rotor-speed", "max_rotor_speed", 2600.0, "max_rotor_speed"),
    ("--motor-lag", "motor_time_constant", 0.05, "motor_time_constant"),
    ("--motor-lag", "motor_time_constant", 0.0, "motor_time_constant"),
    ("--arm", "arm_length", 0.05, "arm_length"),
    ("--mass", "mass", 0.03, "mass"),
    ("--g", "gravity", 9.81, "gravity"),
])
def test_every_vehicle_field_from_both(option, keyword, value, field):
    from_python = BASE.with_overrides(**{keyword: value})
    from_cli = _design(["--vehicle", "crazyflie", option, repr(value)])
    assert from_python == from_cli
    assert getattr(from_cli.vehicle, field) == value


def test_inertia_one_or_three_from_both():
    assert BASE.with_overrides(inertia=2e-5).vehicle.inertia == (2e-5, 2e-5, 2e-5)
    three = BASE.with_overrides(inertia=[1.4e-5, 1.5e-5, 2.2e-5])
    assert three == _design(["--vehicle", "crazyflie", "--inertia", "1.4e-5,1.5e-5,2.2e-5"])


def test_rotorpy_crazyflie_inertia_accepted_with_a_warning():
    """RotorPy's Crazyflie: Izz = 2.89e-5 > Ixx + Iyy = 2.86e-5 by 1.05 %."""
    with pytest.warns(InertiaWarning, match=r"Izz exceeds the sum of the other two by 1.05 %"):
        design = BASE.with_overrides(inertia=(1.43e-5, 1.43e-5, 2.89e-5))
    assert design.vehicle.inertia == (1.43e-5, 1.43e-5, 2.89e-5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        BASE.with_overrides(inertia=(1.43e-5, 1.43e-5, 2.86e-5))  # exactly the sum: a flat body, no warning


def test_inertia_beyond_the_tolerance_refused_with_the_reason():
    assert INERTIA_TOLERANCE == 0.02
    with pytest.raises(quadsym.ParameterError, match=r"Izz exceeds the sum of the other two by 2.5 %, more than the "
                                                     r"2 % tolerated"):
        BASE.with_overrides(inertia=(1e-5, 1e-5, 2.05e-5))
    with pytest.raises(quadsym.ParameterError, match="Ixx exceeds"):
        quadsym.Vehicle("v", 1.0, 0.2, 1e-5, 1e-7, (3.0, 1.0, 1.0))


def test_cli_reports_bad_vehicle_options_in_one_line(quadsym_exe, clean_env):
    for argv, name in ((["--motor-lag", "-1"], "--motor-lag"), (["--inertia", "1,1,3"], "inertia"),
                       (["--arm", "0"], "--arm"), (["--inertia", "1,2"], "--inertia")):
        done = subprocess.run([quadsym_exe, "gains", *argv], capture_output=True, text=True, env=clean_env,
                              timeout=60)
        assert done.returncode == 2 and name in done.stderr and len(done.stderr.strip().splitlines()) == 1, argv
    done = subprocess.run([quadsym_exe, "gains", "--vehicle", "crazyflie", "--wn", "4", "--json"],
                          capture_output=True, text=True, env=clean_env, timeout=60)
    assert done.returncode == 0
    assert json.loads(done.stdout)["axes"]["z"]["wn"] == 4.0
