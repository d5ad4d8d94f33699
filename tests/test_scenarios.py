"""Missions flown as in the paper: each scenario's metrics against an independent prediction.

The prediction is the linearised complete loop (``quadsym.linear.linearize``) driven
by the same reference: the nonlinear, FSM-driven simulation must agree with it
where the vehicle stays near hover, and the flight must go through the modes.
"""

import json
import math
import subprocess

import numpy as np
import pytest

from quadsym import preset
from quadsym.linear.linearize import linear_prediction
from quadsym.sim.metrics import err_percent, error_norms, window_mask
from quadsym.sim.scenario_metrics import scenario_metrics
from quadsym.missions.mission import simulate


def _window_prediction(result):
    """Linear prediction over the PATH_TRACK window, started from hover at the window start."""
    window = result.track_window
    rows = np.nonzero(window_mask(result.t, window))[0]
    refs = result.reference[rows[0] - 1:rows[-1]]  # reference held in each period ending at a window sample
    predicted = linear_prediction(result.config, refs, point=tuple(result.reference[rows[0] - 1, 0:3]))
    return rows, predicted


@pytest.mark.parametrize("scenario", ["circle", "figure8"])
@pytest.mark.parametrize("controller", ["pid", "backstepping"])
def test_dense_path_metrics_bounded_by_linear_prediction(scenario, controller):
    result = simulate(preset("ardrone2"), scenario, controller)
    metrics = scenario_metrics(result, scenario)
    rows, predicted = _window_prediction(result)
    desired = result.desired_position[rows]
    predicted_err = err_percent(result.t[rows], predicted, desired, result.track_window)
    predicted_max = error_norms(predicted, desired).max()
    assert metrics["err_percent"] == pytest.approx(predicted_err, rel=0.2)
    assert metrics["max_error_m"] == pytest.approx(predicted_max, rel=0.2)
    assert metrics["max_tilt_rad"] < math.pi / 6  # Assumption 3 holds on these paths


def test_square_cross_track_bounded_by_linear_prediction():
    result = simulate(preset("ardrone2"), "square", "pid")
    metrics = scenario_metrics(result, "square")
    rows, predicted = _window_prediction(result)
    from quadsym.sim.metrics import cross_track_error
    from quadsym.sim.trajectories import square_goal_points

    corners = np.vstack([[0.0, 0.0, 0.75], square_goal_points()])[[0, 2, 4, 6, 8]]
    window = window_mask(result.t[rows], metrics["window_s"])
    predicted_ct = cross_track_error(predicted[window], corners)
    assert metrics["cross_track_max_m"] == pytest.approx(predicted_ct, rel=0.25, abs=0.005)
    assert metrics["cross_track_max_m"] < 0.10  # the paper's flown maximum error, Fig. 13


def test_mission_goes_through_the_modes():
    result = simulate(preset("crazyflie"), "circle", "pid")
    modes = [(a.name, b.name) for _, a, b, _ in result.transitions]
    assert modes == [("IDLE", "TAKEOFF"), ("TAKEOFF", "HOVER"), ("HOVER", "PATH_TRACK"), ("PATH_TRACK", "HOVER"),
                     ("HOVER", "LAND_SAFE"), ("LAND_SAFE", "IDLE")]
    assert result.position[-1, 2] < 0.1  # landed
    assert np.all(result.state[-1, 12:16] < 1e-6 * cfg_hover_speed(result))  # motors off (lag decays)


def test_printed_pid_overshoots_goal_points_and_compensated_does_not():
    """Fig. 12: a 2.8 m step, as the paper flew it (the mission now moves along a segment instead). The PID as
    printed overshoots; with the jump compensation it behaves like backstepping."""
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.sim.metrics import overshoot
    from quadsym.sim.plant import hover_state
    from quadsym.sim.run_loop import initial_loop_state, run_loop

    design = preset("ardrone2")
    start, goal = (-1.0, -1.0, 0.75), (1.0, 1.0, 0.75)
    refs = np.tile([*goal, 0, 0, 0, 0, 0, 0], (800, 1))
    runs = {}
    for controller, jumps in [("pid", "ignore"), ("pid", "compensate"), ("backstepping", "compensate")]:
        cfg = LoopConfig(design, controller, reference_jumps=jumps)
        s = initial_loop_state(cfg, hover_state(design.vehicle, start), np.zeros(3))
        states, _ = run_loop(cfg, s, refs)
        runs[(controller, jumps)] = overshoot(states[:, 0:3], start, goal)
    printed, derived, exact = runs[("pid", "ignore")], runs[("pid", "compensate")], runs[("backstepping", "compensate")]
    assert printed > 0.2 * 2.8
    assert derived < 0.1 and exact < 0.1
    assert abs(derived - exact) < 0.02


def test_goal_point_missions_move_along_segments():
    """The way-point missions flown from the ground: the goals are reached along cubic segments, without
    overshoot, the vehicle within pi/6 (the crazyflie's went to 1.04 rad on the steps)."""
    for name in ("ardrone2", "crazyflie"):
        for scenario in ("waypoints", "square"):
            result = simulate(preset(name), scenario, "pid")
            metrics = scenario_metrics(result, scenario)
            assert metrics["max_tilt_rad"] < math.pi / 6 and not result.failed, (name, scenario)
            assert metrics["overshoot_m"] < 0.05, (name, scenario)


def test_noise_and_packet_loss_keep_flying():
    design = preset("ardrone2")
    clean = scenario_metrics(simulate(design, "circle", "pid"), "circle")
    rough = scenario_metrics(simulate(design, "circle", "pid", noise_std=0.002, drop_rate=0.1, seed=3), "circle")
    assert rough["max_error_m"] < clean["max_error_m"] + 0.05
    assert rough["err_percent"] < 2 * clean["err_percent"]


def test_simulate_cli_json_and_files(quadsym_exe, tmp_path):
    out = subprocess.run([quadsym_exe, "simulate", "--scenario", "circle", "--controller", "backstepping",
                          "--vehicle", "crazyflie", "--out", str(tmp_path), "--json"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("err_percent", "rms_error_m", "max_error_m", "overshoot_m", "sim_time_s", "wall_time_s", "paths"):
        assert key in data
    assert data["sim_time_s"] > 10 + 4 * math.pi
    csv = (tmp_path / "circle_backstepping.csv").read_text().splitlines()
    assert csv[0].startswith("t,x,y,z") and len(csv) > 2000
    for name in ("circle_backstepping_path3d.png", "circle_backstepping_xyz.png"):
        assert (tmp_path / name).read_bytes().startswith(b"\x89PNG")
    again = subprocess.run([quadsym_exe, "simulate", "--scenario", "circle", "--controller", "backstepping",
                            "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert again.returncode == 2 and "exists" in again.stderr and len(again.stderr.splitlines()) == 1


@pytest.mark.parametrize("argv, names", [
    (["--scenario", "spiral"], "invalid choice"),
    (["--controller", "lqr"], "invalid choice"),
    (["--rate", "7"], "rate"),
    (["--rate", "abc"], "--rate"),
    (["--duration", "-1"], "duration"),
    (["--drop-rate", "1.5"], "drop_rate"),
    (["--noise", "nan"], "--noise"),
    (["--wn", "0"], "wn"),
])
def test_simulate_bad_input(quadsym_exe, argv, names):
    out = subprocess.run([quadsym_exe, "simulate", *argv], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and len(out.stderr.splitlines()) == 1 and names in out.stderr
    assert "Traceback" not in out.stderr


def cfg_hover_speed(result):
    return result.config.design.vehicle.hover_rotor_speed
