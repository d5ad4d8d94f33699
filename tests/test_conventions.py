"""docs/conventions.md: each mapping (scipy/RotorPy quaternions, PX4 NED/FRD, Crazyflie) tested."""

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quadsym
from quadsym.controller.conventions import (body_to_earth, euler_from_quaternion_xyzw, quaternion_xyzw, to_crazyflie,
                                            to_px4)
from quadsym.laws.backend import casadi_ops
from quadsym.laws.equations import rotation_matrix

REPO = Path(__file__).resolve().parents[1]
ANGLES = np.random.default_rng(4).uniform([-1.2, -1.2, -3.1], [1.2, 1.2, 3.1], (50, 3))


def _command(roll, pitch, yaw, thrust=0.3):
    return quadsym.Command(roll, pitch, yaw, thrust, 0.0, quadsym.Flags.NONE)


@pytest.mark.parametrize("angles", ANGLES[:10].tolist())
def test_body_to_earth_is_the_transpose_of_eq4_and_scipys_zyx(angles):
    m = np.array(body_to_earth(*angles))
    eq4 = np.array(ca.DM(rotation_matrix(casadi_ops(), *angles)))
    np.testing.assert_allclose(m, eq4.T, atol=1e-15)
    np.testing.assert_allclose(m, Rotation.from_euler("ZYX", angles[::-1]).as_matrix(), atol=1e-15)


def test_quaternion_order_and_inverse():
    for angles in ANGLES:
        q = quaternion_xyzw(*angles)
        want = Rotation.from_euler("ZYX", angles[::-1]).as_quat()
        want = want if want[3] >= 0 else -want
        np.testing.assert_allclose(q, want, atol=1e-15)
        np.testing.assert_allclose(euler_from_quaternion_xyzw(q), angles, atol=1e-12)
    assert quaternion_xyzw(0, 0, 0) == (0.0, 0.0, 0.0, 1.0)  # w last


def test_signs_of_phi_and_theta_and_the_thrust_axis():
    """theta > 0 tilts the thrust toward +x, phi > 0 toward -y; yaw rotates them; the law agrees."""
    assert body_to_earth(0, 0.2, 0)[0][2] > 0
    assert body_to_earth(0.2, 0, 0)[1][2] < 0
    axis = np.array(body_to_earth(0, 0.2, math.pi / 2))[:, 2]
    assert axis[1] > 0 and abs(axis[0]) < 1e-12  # at yaw 90 deg a positive pitch goes toward +y
    ctrl = quadsym.Controller(quadsym.preset("crazyflie"))
    here = quadsym.State((0, 0, 1), (0, 0, 0))
    ctrl.reset(here, quadsym.Setpoint((0, 0, 1)))
    cmd = ctrl.step(here, quadsym.Setpoint((0, 0.2, 1), yaw=math.pi / 2), 0.01)  # a goal toward +y at yaw 90 deg
    axis = np.array(body_to_earth(cmd.roll, cmd.pitch, cmd.yaw))[:, 2]
    assert axis[1] > 0 and abs(axis[0]) < 1e-9 and cmd.pitch > 0 and abs(cmd.roll) < 1e-9


def test_px4_mapping_is_the_ned_frd_conjugation():
    flip = np.diag([1.0, -1.0, -1.0])
    for roll, pitch, yaw in ANGLES:
        px4 = to_px4(_command(roll, pitch, yaw, 0.2), max_thrust=0.6)
        want = flip @ np.array(body_to_earth(roll, pitch, yaw)) @ flip  # FRD -> NED
        got = np.array(body_to_earth(px4["roll_body"], px4["pitch_body"], px4["yaw_body"]))
        np.testing.assert_allclose(got, want, atol=1e-14)
        w, x, y, z = px4["q_d"]
        np.testing.assert_allclose(Rotation.from_quat([x, y, z, w]).as_matrix(), want, atol=1e-12)
        assert px4["thrust_body"] == (0.0, 0.0, -0.2 / 0.6)
    with pytest.raises(quadsym.ParameterError, match="max_thrust"):
        to_px4(_command(0, 0, 0), 0.0)


def test_crazyflie_degrees_yaw_rate_and_pwm():
    roll, pitch, yawrate, pwm = to_crazyflie(_command(0.1, -0.2, 0.5, 0.15), max_thrust=0.6, yaw=0.3, yaw_gain=2.0)
    assert (roll, pitch) == (math.degrees(0.1), math.degrees(-0.2))
    assert yawrate == pytest.approx(-math.degrees(2.0 * 0.2))  # legacy yaw rate: clockwise positive
    assert pwm == round(65535 * 0.25)
    assert to_crazyflie(_command(0, 0, 0, 5.0), 0.6)[3] == 65535 and to_crazyflie(_command(0, 0, 0, 0.0), 0.6)[3] == 0
    assert to_crazyflie(_command(0, 0, -3.0), 0.6, yaw=3.0)[2] == pytest.approx(
        -math.degrees(2 * math.pi - 6.0))  # the short way round


def test_conventions_page_is_linked():
    assert "docs/conventions.md" in (REPO / "README.md").read_text()
    from quadsym.export.template_files import template

    assert "conventions.md" in template("README.md").template
    page = (REPO / "docs" / "conventions.md").read_text()
    for name in ("body_to_earth", "quaternion_xyzw", "euler_from_quaternion_xyzw", "to_px4", "to_crazyflie"):
        assert f"`{name}(" in page or f"`{name}`" in page, name
