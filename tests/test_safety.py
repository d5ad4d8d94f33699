"""Issue #11: the law as flown never flies the vehicle away or into the ground.

Saturation that keeps the vehicle up, failure detection, ground handling, the jump estimate,
anti-windup and setpoint checks, each shown on the flights the issue measured.
"""

import math

import numpy as np
import pytest

from quadsym import preset
from quadsym.missions.mission import simulate
from quadsym.sim.failures import detect_failures
from quadsym.sim.plant import hover_state


def _crazyflie(wn, zeta=0.75):
    return preset("crazyflie").with_overrides(wn=(wn,) * 3, zeta=(zeta,) * 3)


@pytest.mark.parametrize("wn", [3.0, 4.0, 5.0])
def test_backstepping_goal_step_does_not_climb_away_or_tumble(wn):
    """The crazyflie's waypoints step at wn 3-5: before, |F_d| climbed (z to 0.92 m) or tumbled (tilt 38-2800 rad)."""
    result = simulate(_crazyflie(wn), "waypoints", "backstepping")
    kinds = {f.kind for f in result.failures}
    assert not kinds & {"flip", "fly_away", "rotor_saturation"}, result.failures
    track = (result.t >= result.track_window[0]) & (result.t <= result.track_window[1])
    # altitude priority: the goal points are at 0.75 m; a step may not turn into a climb or a sag
    assert np.all(np.abs(result.position[track, 2] - 0.75) < 0.1)
    assert np.max(np.abs(result.state[:, 6:8])) < math.pi / 2
    # and on the step itself (the paper's Fig. 12 move at once, as the mission flew it before):
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.sim.run_loop import initial_loop_state, run_loop

    cfg = LoopConfig(_crazyflie(wn), "backstepping")
    x0 = hover_state(cfg.design.vehicle, (-1.0, -1.0, 0.75))
    states, commands = run_loop(cfg, initial_loop_state(cfg, x0, np.zeros(3)),
                                np.tile([1.0, 1.0, 0.75, 0, 0, 0, 0, 0, 0], (800, 1)))
    assert np.all(np.abs(states[:, 2] - 0.75) < 0.1)  # before: |F_d| climbed, or the vehicle tumbled
    assert np.max(np.abs(states[:, 6:8])) < math.pi / 2 and np.all(np.cos(states[:, 6]) * np.cos(states[:, 7]) > 0)
    assert np.linalg.norm(states[-1, 0:3] - [1.0, 1.0, 0.75]) < 0.05


def test_tilt_clip_keeps_the_vertical_force():
    """After the tilt clip the thrust is f_z / (cos phi cos theta): the vertical force asked for, not |F_d|."""
    import casadi as ca

    from quadsym.sim.closed_loop import LoopConfig, outer_law, outer_parameters

    design = preset("crazyflie")
    v = design.vehicle
    for controller in ("backstepping", "pid"):
        cfg = LoopConfig(design, controller)
        measured = ca.DM([0, 0, 0.75, 0, 0, 0])
        ref = ca.DM([10.0, -8.0, 0.75, 0, 0, 0, 0, 0, 0])  # a large step: both angles clip
        integ = ca.DM.zeros(3)
        cmd, _, hold = outer_law(cfg, measured, ref, integ)
        cmd = np.array(cmd).ravel()
        limit = outer_parameters(cfg)["tilt"]
        assert abs(cmd[0]) == pytest.approx(limit) and abs(cmd[1]) == pytest.approx(limit)
        vertical = cmd[3] * math.cos(cmd[0]) * math.cos(cmd[1])
        assert vertical == pytest.approx(v.mass * v.gravity, rel=1e-12), controller  # e_z = 0: hover force


def _hover_record(v):
    """3 s at 100 Hz of a vehicle hovering at 1 m on a reference there: arrays to corrupt by hand."""
    t = np.arange(0.0, 3.0, 0.01)
    state = np.tile(hover_state(v, (0.0, 0.0, 1.0)), (len(t), 1))
    reference = np.zeros((len(t), 9))
    reference[:, 2] = 1.0
    return t, state, reference


def test_detector_on_a_synthetic_flip_and_strike():
    """Independent arrays: a vehicle that rolls over and drops is reported with the kinds and times."""
    v = preset("crazyflie").vehicle
    t, state, reference = _hover_record(v)
    roll = t >= 1.0
    state[roll, 6] = 2.0 * (t[roll] - 1.0)          # rolls at 2 rad/s from t = 1 s
    fall = t >= 2.0
    state[fall, 2] = 1.0 - 3.0 * (t[fall] - 2.0)     # falls at 3 m/s from t = 2 s
    state[fall, 5] = -3.0
    failures = {f.kind: f for f in detect_failures(t, state, reference, None, math.pi / 6, v.max_rotor_speed)}
    assert failures["tilt"].t == pytest.approx(1.0 + (math.pi / 6 + 0.15) / 2, abs=0.011)
    assert failures["flip"].t == pytest.approx(1.0 + (math.pi / 2) / 2, abs=0.011)
    assert failures["ground_strike"].t == pytest.approx(2.34, abs=0.011)
    assert failures["ground_strike"].value == pytest.approx(3.0)
    assert failures["fly_away"].t == pytest.approx(2.34, abs=0.011)  # |e| > 1 m once z < 0
    assert "rotor_saturation" not in failures


def test_detector_rotor_saturation_needs_the_stated_time():
    v = preset("crazyflie").vehicle
    t, state, reference = _hover_record(v)
    state[(t >= 0.5) & (t < 1.4), 12] = v.max_rotor_speed  # 0.9 s at the limit: allowed
    assert detect_failures(t, state, reference, None, math.pi / 6, v.max_rotor_speed) == []
    state[(t >= 1.5) & (t < 2.7), 13] = 0.0  # 1.2 s at zero: not
    (found,) = detect_failures(t, state, reference, None, math.pi / 6, v.max_rotor_speed)
    assert found.kind == "rotor_saturation" and found.t == pytest.approx(2.51, abs=0.011)


@pytest.mark.parametrize("vehicle", ["ardrone2", "crazyflie"])
@pytest.mark.parametrize("controller", ["pid", "backstepping"])
def test_take_off_and_landing(vehicle, controller):
    """Take-off peak <= 1.05 x the hover height (was 0.946 m, +26 %), never below the ground (was -0.021 m),
    landing at the commanded 0.3 m/s within 10 % (was 0.38 m/s, then a 1.1-1.4 m/s drop from 0.1 m)."""
    from quadsym.sim.failures import touchdowns
    from quadsym.sim.fsm import FsmConfig
    from quadsym.sim.scenario_metrics import scenario_metrics

    fsm = FsmConfig()
    result = simulate(preset(vehicle), "circle", controller)
    z = result.state[:, 2]
    before_track = result.t < result.track_window[0]
    assert z[before_track].max() <= 1.05 * fsm.hover_point[2]
    assert z.min() >= -0.001
    landing = np.array(result.mode) == "LAND_SAFE"
    cruise = landing & (result.reference[:, 5] == -fsm.descent_rate) & (z > 0.05)
    assert np.mean(-result.state[cruise, 5]) == pytest.approx(fsm.descent_rate, rel=0.1)
    (first, *_) = [speed for t, speed in touchdowns(result.t, result.state) if t > result.track_window[0]]
    assert first == pytest.approx(fsm.descent_rate, rel=0.1)
    assert scenario_metrics(result, "circle")["touchdown_speed_m_s"] == first
    assert not result.failed, result.failures
    assert result.mode[-1] == "IDLE"


def test_integrator_holds_on_the_ground():
    """Motors on, the reference at the ground, the vehicle on it: the thrust is at most the weight and the
    ground holds the vehicle; the outer integrator must not wind up against it."""
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.sim.run_loop import initial_loop_state, run_loop

    design = preset("ardrone2")
    for controller in ("pid", "backstepping"):
        cfg = LoopConfig(design, controller)
        x0 = hover_state(design.vehicle, (0.0, 0.0, 0.0))
        s = initial_loop_state(cfg, x0, np.zeros(3))
        refs = np.zeros((300, 9))
        refs[:, 2] = -0.05  # slightly below the ground: the law asks to go down, the ground says no
        s[28:31] = refs[0, 0:3]  # the previous reference: no jump at the start
        states, _ = run_loop(cfg, s, refs, compiled=False)
        assert np.all(states[:, 19:22] == 0.0), controller
        assert states[:, 2].min() >= 0.0


def test_a_tumbling_flight_is_reported_failed_with_exit_3(quadsym_exe, clean_env, tmp_path):
    """wn 6 rad/s with zeta 0.2 on the AR.Drone: the outer loop outruns its attitude loop and the vehicle turns over."""
    import json
    import subprocess

    argv = [quadsym_exe, "simulate", "--scenario", "circle", "--wn", "6", "--zeta", "0.2", "--json"]
    done = subprocess.run(argv, capture_output=True, text=True, env=clean_env, cwd=tmp_path, timeout=300)
    assert done.returncode == 3, done.stderr
    report = json.loads(done.stdout)
    assert report["failed"] is True
    kinds = [f["kind"] for f in report["failures"]]
    assert "flip" in kinds and "tilt" in kinds
    for failure in report["failures"]:
        assert set(failure) == {"kind", "t", "value", "bound"}
        assert failure["t"] >= 0
    flip = next(f for f in report["failures"] if f["kind"] == "flip")
    assert flip["bound"] == 0.0 and flip["value"] > 0  # -cos(phi) cos(theta) went above 0
    # a flight that does not fail: exit 0 and "failed": false
    done = subprocess.run([quadsym_exe, "simulate", "--scenario", "hover", "--json"], capture_output=True, text=True,
                          env=clean_env, cwd=tmp_path, timeout=300)
    assert done.returncode == 0 and json.loads(done.stdout)["failed"] is False
    assert json.loads(done.stdout)["failures"] == []


def _circle_flight(cfg, corrupt=None, backend="python"):
    """Hover at the start of a circle and follow it for 12 s; ``corrupt`` = (column, value) of sample 300."""
    from quadsym.sim.run_loop import initial_loop_state, previous_reference, run_loop
    from quadsym.sim.trajectories import Circle

    t = np.arange(1200) / cfg.rate
    refs = np.hstack(Circle().evaluate(t))
    path = refs[:, 0:3].copy()
    if corrupt is not None:
        refs[300, corrupt[0]] = corrupt[1]
    x0 = hover_state(cfg.design.vehicle, tuple(refs[0, 0:3]))
    if backend == "c":
        from quadsym.export.c_backend import CController

        controller = CController(cfg)
        controller.reset(x0, refs[0])
        return controller.run(x0, refs, np.ones(len(refs))), path, controller
    s0 = initial_loop_state(cfg, x0, np.zeros(3))
    s0[28:31] = previous_reference(refs[0], 1.0 / cfg.rate)
    states, _ = run_loop(cfg, s0, refs)
    return states[:, 0:16], path, None


CORRUPTIONS = {"v_z = -1000 m/s": (5, -1000.0), "z = -1000 m": (2, -1000.0), "v_x = 1000 m/s": (3, 1000.0)}


@pytest.mark.parametrize("vehicle", ["ardrone2", "crazyflie"])
@pytest.mark.parametrize("controller", ["pid", "backstepping"])
@pytest.mark.parametrize("backend", ["python", "c"])
def test_one_corrupted_setpoint_sample(vehicle, controller, backend):
    """Before: v_z = -1000 m/s latched the PID on the ground for 53 s; z = -1000 m put the exact law at -0.04 m
    with 12 s to recover. Now: airborne throughout, back within 0.1 m of the path within 5 s (here at once:
    the sample is outside the setpoint envelope and not flown), Python and the exported C alike."""
    from quadsym.sim.closed_loop import LoopConfig

    cfg = LoopConfig(preset(vehicle), controller)
    for name, corruption in CORRUPTIONS.items():
        x, path, c = _circle_flight(cfg, corruption, backend)
        assert x[:, 2].min() > 0.5, name
        error = np.linalg.norm(x[:, 0:3] - path, axis=1)
        assert error[300 + 500:].max() <= 0.1, name
        if c is not None:
            assert c.status & 0x200, name  # QUADSYM_STATUS_BAD_SETPOINT
    if backend == "c":  # the same flight, bit for bit, as the CasADi loop
        for corruption in CORRUPTIONS.values():
            python, _, _ = _circle_flight(cfg, corruption, "python")
            c_flight, _, _ = _circle_flight(cfg, corruption, "c")
            np.testing.assert_array_equal(python, c_flight)


@pytest.mark.parametrize("name", list(CORRUPTIONS))
def test_corrupted_sample_without_the_envelope_exact_law(name):
    """With the envelope opened (1e9), the exact law rides the sample out on its anti-windup alone: the z
    integrator does not run while f_z is floored and unwinds once off the limit."""
    from quadsym.sim.closed_loop import LoopConfig

    cfg = LoopConfig(preset("crazyflie"), "backstepping", max_setpoint_speed=1e9, max_setpoint_accel=1e9,
                     max_setpoint_distance=1e9)
    x, path, _ = _circle_flight(cfg, CORRUPTIONS[name])
    assert x[:, 2].min() > 0.5
    error = np.linalg.norm(x[:, 0:3] - path, axis=1)
    assert error[300 + 500:].max() <= 0.1


def test_crazyflie_preset_passes_its_certificate():
    """The crazyflie's certificate failed on the way-points (attitude 1.04 rad against a 0.52 rad command); with the
    goals reached along segments every claim holds, the tilt ones on the vehicle's attitude and no flight fails."""
    from quadsym.verify.certificate import certify

    cert = certify(preset("crazyflie"))
    failed = [c.name for c in cert.claims if not c.passed]
    assert failed == []
    assert any("the vehicle's |phi|, |theta|" in c.name for c in cert.claims)
    assert sum("does not fail" in c.name for c in cert.claims) == 5


def test_jump_estimate_is_third_order_on_a_smooth_path():
    """The PID's jump estimate on a circle written out here (not quadsym's trajectory): xi_d(k) - xi_d(k-1) -
    T xi_dot_d(k) + T^2/2 xi_ddot_d(k) = T^3/6 jerk + O(T^4); without the T^2 term it was T^2/2 |xi_ddot_d|
    every period. Disarmed, the outer Function moves sigma by -jump/lambda and nothing else."""
    from quadsym.export.functions import export_functions, outer_vector
    from quadsym.sim.closed_loop import LoopConfig

    design = preset("ardrone2")
    cfg = LoopConfig(design, "pid")
    outer = export_functions(cfg)["outer"]
    prm = outer_vector(cfg)
    lam = np.array([a.lam for a in design.axes.values()])
    T, radius, omega = 1.0 / cfg.rate, 1.0, 2 * math.pi / (4 * math.pi)

    def circle(t):
        c, s = math.cos(omega * t), math.sin(omega * t)
        return np.array([radius * s, radius * (1 - c), 0.75, radius * omega * c, radius * omega * s, 0.0,
                         -radius * omega**2 * s, radius * omega**2 * c, 0.0])

    sigma = np.zeros(3)
    jerk = radius * omega**3
    for k in range(1, 200):
        ref, before = circle(k * T), circle((k - 1) * T)
        meas = np.concatenate([ref[0:3], ref[3:6]])
        _, sigma_next, _, _ = outer(meas, ref, sigma, before[0:3], 0.0, prm, T, 0.0)  # dt = T, psi_d = 0
        jump = -(np.array(sigma_next).ravel() - sigma) * lam
        assert np.linalg.norm(jump) <= 1.01 * T**3 * jerk / 6 + 1e-15
        assert np.linalg.norm(jump) < 0.01 * T**2 * radius * omega**2 / 2  # what the old estimate was off by
        sigma = np.array(sigma_next).ravel()


def test_pid_and_backstepping_err_percent_agree():
    """Before: 1.16 % (circle) and 0.90 % (figure-8) apart on the default design; now within 0.3 % on both.
    The jump estimate's T^2 xi_dd / 2 took the circle to 0.39 %; what was left there was the PID's small-angle
    attitude (22)-(23), which over-tilts (g tan(a / g) > a), and the flown attitude of pid_flown_attitude
    removes it. The backstepping law is the reference: it is a different law, derived without the small-angle
    step, so agreement is not the PID agreeing with itself."""
    from quadsym.sim.scenario_metrics import scenario_metrics

    design = preset("ardrone2")
    for scenario, bound in (("circle", 0.003), ("figure8", 0.003)):
        err = {c: scenario_metrics(simulate(design, scenario, c), scenario)["err_percent"]
               for c in ("pid", "backstepping")}
        assert abs(err["pid"] - err["backstepping"]) <= bound * err["backstepping"], (scenario, err)


@pytest.mark.parametrize("controller", ["pid", "backstepping"])
def test_integrator_unwinds_off_a_limit_and_holds_into_it(controller):
    """One-sided conditional integration on the thrust limits (and the exact law's f_z floor): at the upper
    limit (a 15 m/s^2 climb demanded) the z integrator may fall but not rise; at the lower one (-15 m/s^2)
    it may rise but not fall. "Hold while clipped" held both, so a wound-up integrator never unwound."""
    from quadsym.export.functions import STATUS_BITS, export_functions, outer_vector
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.sim.run_loop import previous_reference

    cfg = LoopConfig(preset("ardrone2"), controller)
    outer, prm = export_functions(cfg)["outer"], outer_vector(cfg)
    integ = np.zeros(3)
    for accel, limit in ((15.0, "upper"), (-15.0, "lower")):
        for offset in (-0.1, 0.1):  # the vehicle above (e_z < 0) or below (e_z > 0) the reference
            ref = np.array([0, 0, 0.75, 0, 0, 0, 0, 0, accel])
            meas = np.array([0, 0, 0.75 - offset, 0, 0, 0])
            before = previous_reference(ref, 1.0 / cfg.rate)  # no jump: only the integration moves sigma
            cmd, integ_next, status, _ = outer(meas, ref, integ, before, 1.0, prm, 1.0 / cfg.rate, 0.0)  # dt = T, psi_d = 0
            status, dz = int(float(status)), float(np.array(integ_next).ravel()[2] - integ[2])
            flagged = status & (STATUS_BITS["thrust"] | STATUS_BITS["fz_floor"])
            assert flagged, (accel, offset)
            off_the_limit = (limit == "upper" and offset < 0) or (limit == "lower" and offset > 0)
            if off_the_limit:  # one period of integration: T |r| or T |e|, of the order of 1e-3
                assert abs(dz) > 1e-4 and np.sign(dz) == np.sign(offset), (accel, offset, dz)
            else:  # held (up to the rounding of the zero jump estimate)
                assert abs(dz) < 1e-12, (accel, offset, dz)


def test_failed_flight_is_marked_in_its_figures(tmp_path):
    """The flight figures of a failed flight say FAILED and mark where each failure began."""
    from matplotlib.figure import Figure

    from quadsym.outputs import plots

    result = simulate(preset("ardrone2").with_overrides(wn=(6.0,) * 3, zeta=(0.2,) * 3), "circle", "pid")
    assert result.failed
    titles, lines = [], []
    original = Figure.savefig

    def spy(fig, path, **kwargs):
        for ax in fig.axes:
            titles.append(ax.get_title())
            lines.extend(line.get_xdata()[0] for line in ax.get_lines() if line.get_linestyle() == ":")
        return original(fig, path, **kwargs)

    Figure.savefig = spy
    try:
        plots.flight_plots(result, "circle", tmp_path / "a.png", tmp_path / "b.png")
    finally:
        Figure.savefig = original
    assert any("FAILED" in title for title in titles)
    for failure in result.failures:
        assert failure.t in lines
