"""quadsym's law flown in RotorPy 3 (issue #12), against RotorPy's SE3Control in the same run.

The vehicle is RotorPy's Crazyflie; the quadsym design is that vehicle (``design_from_rotorpy``, its
inertia accepted within the triangle tolerance) with the default crazyflie design's axes (the
preset's, from ``quadsym tune``). ``pytest -s`` prints the RMS position errors of each flight; the
circle's are in the report of issue #12. The earlier preset (wn = 2 rad/s, zeta = 0.7 on every axis)
flew the circle at 1.14 x SE3Control's RMS; ``test_earlier_preset_missed_the_bound`` keeps that
measurement.
"""

import math
import warnings

import numpy as np
import pytest

rotorpy = pytest.importorskip("rotorpy")

from rotorpy.controllers.quadrotor_control import SE3Control  # noqa: E402
from rotorpy.environments import Environment  # noqa: E402
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj  # noqa: E402
from rotorpy.trajectories.hover_traj import HoverTraj  # noqa: E402
from rotorpy.trajectories.minsnap import MinSnap  # noqa: E402
from rotorpy.vehicles.crazyflie_params import quad_params  # noqa: E402
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402

from quadsym.common.errors import ParameterError  # noqa: E402
from quadsym.design.params import InertiaWarning  # noqa: E402
from quadsym.integrations.rotorpy import RotorPyController, design_from_rotorpy  # noqa: E402


@pytest.fixture(scope="module")
def design():
    with warnings.catch_warnings():
        warnings.simplefilter("error", InertiaWarning)  # RotorPy's stock Crazyflie is taken without a warning
        return design_from_rotorpy(quad_params)


def test_the_stock_crazyflie_inertia_is_made_a_rigid_bodys_and_says_so(design):
    """Cause of the InertiaWarning every run printed: RotorPy's Izz 2.89e-5 exceeds Ixx + Iyy = 2.86e-5
    (no rigid body: Izz = sum m (x^2 + y^2) <= Ixx + Iyy). Izz is brought to the sum and noted."""
    ixx, iyy, izz = quad_params["Ixx"], quad_params["Iyy"], quad_params["Izz"]
    assert izz > ixx + iyy  # RotorPy's numbers (the cause), not quadsym's
    assert design.vehicle.inertia == (ixx, iyy, ixx + iyy)
    assert "Izz brought to the sum" in design.vehicle.notes["inertia"] and "1.05 %" in design.vehicle.notes["inertia"]
    far = {**quad_params, "Izz": 1.2 * (ixx + iyy)}  # beyond the tolerance: still refused
    with pytest.raises(ParameterError, match="inertia"):
        design_from_rotorpy(far)


def test_the_commands_do_not_depend_on_the_inertia(design):
    """Why the change is harmless: the same states give bit-identical commands with RotorPy's inertia."""
    from dataclasses import replace

    with pytest.warns(InertiaWarning):
        raw = replace(design, vehicle=replace(design.vehicle, inertia=(quad_params["Ixx"], quad_params["Iyy"],
                                                                        quad_params["Izz"])))
    rng = np.random.default_rng(4)
    for law in ("pid", "backstepping"):
        ours, theirs = RotorPyController(design, law=law), RotorPyController(raw, law=law)
        for k in range(20):
            t = 0.01 * k
            state = {"x": rng.normal(size=3), "v": rng.normal(size=3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
                     "w": rng.normal(size=3)}
            flat = {"x": np.zeros(3), "x_dot": np.zeros(3), "x_ddot": np.zeros(3), "x_dddot": np.zeros(3),
                    "x_ddddot": np.zeros(3), "yaw": 0.0, "yaw_dot": 0.0, "yaw_ddot": 0.0}
            a, b = ours.update(t, state, flat), theirs.update(t, state, flat)
            assert a["cmd_thrust"] == b["cmd_thrust"] and np.array_equal(a["cmd_q"], b["cmd_q"])


def fly(controller, trajectory, t_final, start=None):
    """One RotorPy flight (cmd_ctatt, 100 Hz): the state and flat-output histories."""
    flat = trajectory.update(0.0)
    x0 = {"x": np.array(flat["x"] if start is None else start, dtype=float), "v": np.array(flat["x_dot"], dtype=float),
          "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3), "wind": np.zeros(3),
          "rotor_speeds": np.full(4, 1788.53)}
    vehicle = Multirotor(quad_params, initial_state=x0, control_abstraction="cmd_ctatt")
    env = Environment(vehicle=vehicle, controller=controller, trajectory=trajectory, sim_rate=100)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return env.run(t_final=t_final, plot=False, animate_bool=False, verbose=False)


def rms(result):
    error = np.linalg.norm(result["state"]["x"] - result["flat"]["x"], axis=1)
    return float(np.sqrt(np.mean(error ** 2)))


@pytest.fixture(scope="module")
def circle(design):
    out = {"se3": fly(SE3Control(quad_params), ThreeDCircularTraj(), 10.0)}
    for law in ("pid", "backstepping"):
        out[law] = fly(RotorPyController(design, law=law), ThreeDCircularTraj(), 10.0)
    out["pid-c"] = fly(RotorPyController(design, law="pid", backend="c"), ThreeDCircularTraj(), 10.0)
    return out


@pytest.mark.parametrize("law", ["pid", "backstepping"])
def test_circle_tracks_within_1_1_of_se3control(circle, law):
    print(f"circle RMS: SE3Control {rms(circle['se3']):.4f} m, quadsym {law} {rms(circle[law]):.4f} m")
    assert rms(circle[law]) <= 1.1 * rms(circle["se3"])


def test_earlier_preset_missed_the_bound(design, circle):
    """Why the crazyflie preset changed: its earlier axes (wn 2, zeta 0.7) fly the circle above 1.1 x."""
    earlier = design.with_overrides(wn=2.0, zeta=0.7)
    flown = rms(fly(RotorPyController(earlier, law="backstepping"), ThreeDCircularTraj(), 10.0))
    print(f"circle RMS, earlier preset: SE3Control {rms(circle['se3']):.4f} m, quadsym {flown:.4f} m")
    assert flown > 1.1 * rms(circle["se3"])


def test_c_backend_flies_the_same_flight_bit_for_bit(circle):
    assert np.array_equal(circle["pid"]["state"]["x"], circle["pid-c"]["state"]["x"])
    assert np.array_equal(circle["pid"]["control"]["cmd_q"], circle["pid-c"]["control"]["cmd_q"])


def test_hover_with_offset(design):
    target = HoverTraj(x0=np.array([0.0, 0.0, 1.0]))
    start = [0.5, -0.4, 0.7]
    se3 = fly(SE3Control(quad_params), target, 6.0, start)
    ours = fly(RotorPyController(design), target, 6.0, start)
    final = np.linalg.norm(ours["state"]["x"][-1] - [0.0, 0.0, 1.0])
    print(f"hover-with-offset RMS: SE3Control {rms(se3):.4f} m, quadsym {rms(ours):.4f} m, final {final:.4f} m")
    assert final < 0.03
    assert rms(ours) <= 1.1 * rms(se3)


@pytest.fixture(scope="module")
def minsnap():
    points = np.array([[0.0, 0.0, 1.0], [1.0, 0.5, 1.2], [0.0, 1.0, 1.0], [-1.0, 0.0, 0.8], [0.0, 0.0, 1.0]])

    def trajectory():
        return MinSnap(points, yaw_angles=np.zeros(len(points)), v_avg=1.0, verbose=False)

    duration = float(trajectory().t_keyframes[-1]) + 1.0
    return trajectory, duration, fly(SE3Control(quad_params), trajectory(), duration)


def test_minsnap_asks_more_tilt_than_pi_6(design, minsnap):
    """The MinSnap's own acceleration needs atan(|a_h| / (g + a_z)) > pi/6 of tilt: at quadsym's default
    tilt limit the flight is limit-bound (TILT flags), a limit SE3Control does not have. There the PID,
    whose anti-windup holds rho = e + lam sigma as the backstepping law holds its rho, flies as the
    backstepping law does; holding sigma instead, it fell into a growing oscillation (0.63 m RMS against
    0.36 m, x errors to 0.9 m)."""
    from quadsym import Flags

    trajectory, duration, se3 = minsnap
    acc = np.asarray(se3["flat"]["x_ddot"], dtype=float)
    needed = np.arctan2(np.linalg.norm(acc[:, 0:2], axis=1), 9.81 + acc[:, 2]).max()
    assert needed > math.pi / 6
    flown = {law: fly(RotorPyController(design, law=law), trajectory(), duration) for law in ("pid", "backstepping")}
    for result in flown.values():
        flags = [Flags(int(f)) for f in result["control"]["flags"]]
        assert any(f & (Flags.TILT_X_LIMITED | Flags.TILT_Y_LIMITED) for f in flags)
    pid, backstepping = rms(flown["pid"]), rms(flown["backstepping"])
    print(f"MinSnap: tilt needed {needed:.3f} rad; RMS at pi/6: PID {pid:.4f} m, backstepping {backstepping:.4f} m, "
          f"SE3Control {rms(se3):.4f} m")
    assert pid <= 1.1 * backstepping


@pytest.mark.parametrize("law", ["pid", "backstepping"])
def test_minsnap(design, minsnap, law):
    """With a pi/4 tilt limit (room for the 0.57 rad the trajectory asks), within 1.1 x SE3Control's RMS."""
    trajectory, duration, se3 = minsnap
    ours = fly(RotorPyController(design, law=law, tilt_limit=math.pi / 4), trajectory(), duration)
    print(f"MinSnap RMS: SE3Control {rms(se3):.4f} m, quadsym {law} {rms(ours):.4f} m over {duration:.1f} s")
    assert rms(ours) <= 1.1 * rms(se3)


def _yaw_error(result):
    from quadsym.controller.conventions import euler_from_quaternion_xyzw

    yaw = np.array([euler_from_quaternion_xyzw(q)[2] for q in result["state"]["q"]])
    wanted = np.asarray(result["flat"]["yaw"], dtype=float)
    return np.abs(np.angle(np.exp(1j * (yaw - wanted)))), wanted


def test_yawing_trajectory(design):
    """RotorPy's circle with its sinusoidal yaw (+-1.26 rad at 2.5 rad/s): the position tracks as well as
    SE3Control's, and the yaw as well: its lag is RotorPy's cmd_ctatt attitude loop's (rate damping
    without a rate feed-forward), the same for both controllers."""
    se3 = fly(SE3Control(quad_params), ThreeDCircularTraj(yaw_bool=True), 10.0)
    ours = fly(RotorPyController(design), ThreeDCircularTraj(yaw_bool=True), 10.0)
    (ours_yaw, wanted), (se3_yaw, _) = _yaw_error(ours), _yaw_error(se3)
    print(f"yawing circle RMS: SE3Control {rms(se3):.4f} m, quadsym {rms(ours):.4f} m; yaw error RMS "
          f"SE3Control {np.sqrt(np.mean(se3_yaw ** 2)):.4f} rad, quadsym {np.sqrt(np.mean(ours_yaw ** 2)):.4f} rad")
    assert np.ptp(wanted) > 2.0  # it really yawed
    assert np.sqrt(np.mean(ours_yaw ** 2)) <= 1.05 * np.sqrt(np.mean(se3_yaw ** 2))
    assert rms(ours) <= 1.1 * rms(se3)


def test_adapter_checks_its_arguments():
    with pytest.raises(ParameterError, match="backend"):
        RotorPyController(backend="fortran")
    with pytest.raises(ParameterError, match="quad_params"):
        design_from_rotorpy({"mass": 0.03})
