"""The closed loop: hover, PID vs backstepping, the linear prediction, compiled == interpreted, limits."""

import math

import numpy as np
import pytest

from quadsym import preset
from quadsym.sim.closed_loop import LoopConfig
from quadsym.linear.linearize import hover_equilibrium, linearized_loop, steady_error_amplitude
from quadsym.sim.metrics import err_percent
from quadsym.sim.plant import hover_state
from quadsym.sim.run_loop import initial_loop_state, run_loop
from quadsym.sim.trajectories import Circle, FigureEight


def _path_run(cfg, trajectory, periods, compiled=True):
    t = np.arange(periods) / cfg.rate
    pos, vel, acc = trajectory.evaluate(t)
    refs = np.hstack([pos, vel, acc])
    x0 = hover_state(cfg.design.vehicle, tuple(pos[0]))
    lam = np.array([a.lam for a in cfg.design.axes.values()])
    s0 = initial_loop_state(cfg, x0, np.zeros(3) if cfg.controller == "backstepping" else -(pos[0] - x0[:3]) / lam)
    states, commands = run_loop(cfg, s0, refs, compiled=compiled)
    t_end = t + 1.0 / cfg.rate  # states are at the end of each period
    desired = trajectory.evaluate(t_end)[0]
    return t_end, states, desired, commands


@pytest.mark.parametrize("controller", ["pid", "backstepping"])
@pytest.mark.parametrize("mixer", ["exact", "linear"])
def test_hover_is_held_with_rotors_at_hover_speed(controller, mixer):
    """At the hover equilibrium every rotor turns at Omega_h = sqrt(m g / 4 t) and nothing moves."""
    cfg = LoopConfig(preset("ardrone2"), controller, mixer=mixer)
    s, ref = hover_equilibrium(cfg)
    states, commands = run_loop(cfg, s, np.tile(ref, (500, 1)))
    v = cfg.design.vehicle
    omega_h = math.sqrt(v.mass * v.gravity / (4 * v.thrust_factor))
    np.testing.assert_allclose(states[-1, 12:16], omega_h, rtol=1e-9)
    np.testing.assert_allclose(states[:, 0:3], np.tile(ref[0:3], (500, 1)), atol=1e-9)
    np.testing.assert_allclose(commands[:, 3], v.mass * v.gravity, rtol=1e-9)


@pytest.mark.parametrize("path", ["circle", "figure8"])
def test_pid_and_backstepping_within_a_few_percent(path):
    """The paper's claim (Table 1): on densely sampled paths the PID tracks as well as backstepping."""
    design = preset("ardrone2")
    trajectory = Circle() if path == "circle" else FigureEight()
    errs = {}
    for controller in ("pid", "backstepping"):
        t, states, desired, _ = _path_run(LoopConfig(design, controller), trajectory, 1257)
        errs[controller] = err_percent(t, states[:, 0:3], desired, (0.0, 4 * math.pi))
    assert abs(errs["pid"] - errs["backstepping"]) / errs["backstepping"] < 0.05, errs


@pytest.mark.parametrize("radius", [0.3, 1.0])
def test_circle_error_matches_linear_frequency_response(radius):
    """Steady error on the second lap of a circle vs the linearised loop's response at omega = 0.5 rad/s."""
    cfg = LoopConfig(preset("ardrone2"), "pid")
    trajectory = Circle(radius=radius, laps=2)
    t, states, desired, _ = _path_run(cfg, trajectory, 2 * 1257)
    second_lap = t > 4 * math.pi
    simulated = np.linalg.norm(states[second_lap, 0:3] - desired[second_lap], axis=1).max()
    _, predicted = steady_error_amplitude(cfg, [-1j * radius, -radius, 0.0], 2 * math.pi / trajectory.period)
    assert simulated == pytest.approx(predicted, rel=0.15, abs=5e-4)


def test_linearised_loop_is_stable():
    for name in ("ardrone2", "crazyflie"):
        for controller in ("pid", "backstepping"):
            a, _, _, _ = linearized_loop(LoopConfig(preset(name), controller))
            assert np.abs(np.linalg.eigvals(a)).max() < 1.0


def test_compiled_equals_interpreted():
    cfg = LoopConfig(preset("crazyflie"), "backstepping")
    _, compiled, _, _ = _path_run(cfg, FigureEight(), 300, compiled=True)
    _, interpreted, _, _ = _path_run(cfg, FigureEight(), 300, compiled=False)
    np.testing.assert_allclose(compiled, interpreted, rtol=1e-12, atol=1e-12)


def test_chunked_run_equals_one_run():
    """mapaccum over K periods equals K/2 + K/2: no state is lost between chunks."""
    cfg = LoopConfig(preset("ardrone2"), "pid")
    t = np.arange(200) / cfg.rate
    refs = np.hstack(Circle().evaluate(t))
    s0 = initial_loop_state(cfg, hover_state(cfg.design.vehicle), np.zeros(3))
    whole, _ = run_loop(cfg, s0, refs)
    first, _ = run_loop(cfg, s0, refs[:100])
    second, _ = run_loop(cfg, first[-1], refs[100:])
    np.testing.assert_allclose(np.vstack([first, second]), whole, rtol=1e-13, atol=1e-13)


def test_tilt_limit_clips_commands_and_holds_integrator():
    # 7.1 m away: beyond the default setpoint envelope (5 m), so the envelope is widened for this step
    cfg = LoopConfig(preset("ardrone2"), "pid", tilt_limit=0.2, max_setpoint_distance=10.0)
    s, ref = hover_equilibrium(cfg)
    far = ref.copy()
    far[0:2] = [5.0, -5.0]  # a huge step: both tilt commands saturate
    states, commands = run_loop(cfg, s, np.tile(far, (50, 1)))
    assert np.abs(commands[:, 0:2]).max() == pytest.approx(0.2)
    # while saturated the x, y integrators hold rho = e + lam sigma, the backstepping law's integrator (10)
    # (sigma_dot = -e_dot / lam), up to the Euler step: per period e moves by T e_dot + T^2 e_ddot / 2, and
    # |e_ddot| = |x_ddot| <= g tan(0.2) (the vertical force kept at the clipped tilt), 10 % for the z motion
    from quadsym import design_gains

    lam = np.array(design_gains(cfg.design).vector("lam"))[0:2]
    rho = (far[0:2] - states[:, 0:2]) + lam * states[:, 19:21]
    period, g = 1.0 / cfg.rate, cfg.design.vehicle.gravity
    bound = 49 * period**2 / 2 * g * math.tan(0.2) * 1.1
    assert np.all(np.ptp(rho[1:], axis=0) <= bound), (np.ptp(rho[1:], axis=0), bound)
    # holding sigma instead (rho following e) would move rho by the distance flown
    assert np.all(np.abs(states[-1, 0:2] - states[1, 0:2]) > 20 * bound)


def test_dropped_packets_hold_the_last_measurement():
    cfg = LoopConfig(preset("ardrone2"), "pid")
    s, ref = hover_equilibrium(cfg)
    noise = np.zeros((20, 6))
    noise[:, 0] = 0.01
    dropped = np.ones(20)
    dropped[0] = 0
    states, _ = run_loop(cfg, s, np.tile(ref, (20, 1)), noise=noise, dropped=dropped)
    np.testing.assert_allclose(states[:, 22], states[0, 22])  # last measurement frozen after the first
    assert states[0, 22] == pytest.approx(s[0] + 0.01)


def test_pid_reference_jump_compensation_matches_backstepping():
    """After a goal-point jump the compensated PID stays with the backstepping law; the printed one does not."""
    design = preset("ardrone2")
    runs = {}
    for controller, jumps in [("backstepping", "compensate"), ("pid", "compensate"), ("pid", "ignore")]:
        cfg = LoopConfig(design, controller, reference_jumps=jumps)
        s, ref = hover_equilibrium(cfg)
        goal = ref.copy()
        goal[0] += 0.5
        states, _ = run_loop(cfg, s, np.tile(goal, (800, 1)))
        runs[(controller, jumps)] = states[:, 0]
    base = runs[("backstepping", "compensate")]
    assert np.abs(runs[("pid", "compensate")] - base).max() < 0.01
    assert np.abs(runs[("pid", "ignore")] - base).max() > 0.05
    assert runs[("pid", "ignore")].max() - 0.5 > 0.1  # the printed PID overshoots a 0.5 m step by > 20 %


def test_bad_config_is_rejected():
    from quadsym import ParameterError

    design = preset("ardrone2")
    for kwargs in [dict(controller="lqr"), dict(mixer="magic"), dict(rate=7.0), dict(rate=-1), dict(inner_rate=100),
                   dict(tilt_limit=2.0), dict(reference_jumps="sometimes")]:
        with pytest.raises(ParameterError):
            LoopConfig(design, **kwargs)
