"""quadsym.Controller and quadsym.CController (issue #12): the law as simulated and exported, stateful;
dt per step; yaw; bumpless, validated retuning; the Python and C twins equal bit for bit."""

import ctypes
import math

import numpy as np
import pytest

import quadsym
from quadsym import CController, Controller, Flags, Setpoint, State
from quadsym.common.errors import ParameterError

LAWS = ("pid", "backstepping")


def _bits(values):
    return np.asarray(values, dtype=float).tobytes()


def _same(a, b):
    """Two commands equal bit for bit (flags included)."""
    return (_bits([a.roll, a.pitch, a.yaw, a.thrust, a.vertical_accel]) ==
            _bits([b.roll, b.pitch, b.yaw, b.thrust, b.vertical_accel]) and a.flags == b.flags)


def _random_inputs(rng, scale=1.0):
    state = State(rng.normal(scale=scale, size=3) + (0, 0, 1), rng.normal(scale=scale, size=3),
                  rng.normal(scale=0.2, size=3), rng.normal(scale=0.5, size=3))
    setpoint = Setpoint(rng.normal(scale=scale, size=3) + (0, 0, 1), rng.normal(scale=scale, size=3),
                        rng.normal(scale=scale, size=3), float(rng.uniform(-math.pi, math.pi)))
    return state, setpoint


@pytest.fixture(scope="module", params=LAWS)
def twins(request):
    design = quadsym.preset("crazyflie")
    return request.param, design


@pytest.mark.parametrize("law", LAWS)
def test_random_steps_bit_equal(law):
    """2000 steps on random states, setpoints (yaw included), dt, armed, retunes and integrator resets."""
    rng = np.random.default_rng(12)
    design = quadsym.preset("crazyflie")
    py, c = Controller(design, law), CController(design, law)
    state, setpoint = _random_inputs(rng)
    py.reset(state, setpoint)
    c.reset(state, setpoint)
    seen = Flags.NONE
    for k in range(2000):
        state, setpoint = _random_inputs(rng, scale=float(rng.choice([0.1, 1.0, 10.0])))
        dt = float(rng.uniform(1e-4, 0.1))
        armed = bool(rng.random() < 0.9)
        a, b = py.step(state, setpoint, dt, armed), c.step(state, setpoint, dt, armed)
        assert _same(a, b), (k, a, b)
        assert _bits(py.integrator) == _bits(c.integrator), k
        seen |= a.flags
        if k % 97 == 0:
            new = design.with_overrides(wn=float(rng.uniform(1.0, 3.0)), zeta=float(rng.uniform(0.5, 1.2)))
            py.retune(new)
            c.retune(new)
            assert _bits(py.integrator) == _bits(c.integrator), k
        if k % 131 == 0:
            axes = str(rng.choice(["x", "yz", "xyz"]))
            py.reset_integrator(axes)
            c.reset_integrator(axes)
    assert seen & Flags.TILT_X_LIMITED and seen & Flags.THRUST_LIMITED  # the limits were reached


def _fly(controller, design, dts, yaw_rate=0.0, radius=1.0):
    """A 1 m circle at 0.5 rad/s flown by a point mass whose attitude follows the command at once."""
    m, g = design.vehicle.mass, design.vehicle.gravity
    p, v = np.array([radius, 0.0, 1.0]), np.zeros(3)
    t, errors, positions = 0.0, [], []

    def setpoint(t):
        w = 0.5
        return Setpoint((radius * math.cos(w * t), radius * math.sin(w * t), 1.0),
                        (-radius * w * math.sin(w * t), radius * w * math.cos(w * t), 0.0),
                        (-radius * w * w * math.cos(w * t), -radius * w * w * math.sin(w * t), 0.0),
                        yaw_rate * t)

    controller.reset(State(p, v), setpoint(0.0))
    for dt in dts:
        t += dt
        sp = setpoint(t)
        cmd = controller.step(State(p, v, (0, 0, yaw_rate * t)), sp, dt)
        phi, theta, psi = cmd.roll, cmd.pitch, cmd.yaw
        axis = np.array([math.cos(psi) * math.sin(theta) * math.cos(phi) + math.sin(psi) * math.sin(phi),
                         math.sin(psi) * math.sin(theta) * math.cos(phi) - math.cos(psi) * math.sin(phi),
                         math.cos(theta) * math.cos(phi)])
        acc = cmd.thrust / m * axis - (0, 0, g)
        v = v + dt * acc
        p = p + dt * v
        errors.append(np.linalg.norm(p - np.array(sp.position)))
        positions.append(p.copy())
    return np.array(positions), np.array(errors)


@pytest.mark.parametrize("law", LAWS)
def test_ten_thousand_step_flight_with_random_dt_bit_equal(law):
    design = quadsym.preset("crazyflie")
    dts = np.random.default_rng(3).uniform(0.002, 0.03, 10_000)
    a, _ = _fly(Controller(design, law), design, dts, yaw_rate=0.2)
    b, _ = _fly(CController(design, law), design, dts, yaw_rate=0.2)
    assert _bits(a) == _bits(b)
    assert np.ptp(a[:, 0]) > 1.5  # it flew the circle


@pytest.mark.parametrize("law", LAWS)
def test_yawing_circle_tracks_as_well_as_the_unyawed_one(law):
    """The setpoint's yaw rotates the tilt: a circle flown while yawing at 0.3 rad/s tracks like the
    circle at yaw 0; a law that ignored the yaw (tilt for psi = 0, vehicle at psi) would not."""
    design = quadsym.preset("crazyflie")
    dts = np.full(3000, 0.01)
    _, still = _fly(Controller(design, law), design, dts)
    _, yawing = _fly(Controller(design, law), design, dts, yaw_rate=0.3)
    late = slice(1000, None)
    assert np.sqrt(np.mean(yawing[late] ** 2)) <= 1.05 * np.sqrt(np.mean(still[late] ** 2)) + 1e-3
    assert np.sqrt(np.mean(still[late] ** 2)) < 0.05


@pytest.mark.parametrize("law", LAWS)
def test_constant_dt_is_the_simulated_law(law):
    """At dt = 1/rate the controller gives the simulated loop's commands (run_loop, uncompiled)."""
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.sim.plant import hover_state
    from quadsym.sim.run_loop import initial_loop_state, run_loop
    from quadsym.sim.trajectories import FigureEight

    design = quadsym.preset("ardrone2")
    cfg = LoopConfig(design, law)
    refs = np.hstack(FigureEight().evaluate(np.arange(300) / cfg.rate))
    x0 = hover_state(design.vehicle, tuple(refs[0, 0:3]))
    ctrl = Controller(design, law)
    integ0 = [0.0, 0.0, 0.0]
    s0 = initial_loop_state(cfg, x0, np.array(integ0))
    states, commands = run_loop(cfg, s0, refs, compiled=False)
    ctrl.reset(State(x0[0:3], x0[3:6]), Setpoint(x0[0:3]))
    before = np.vstack([s0, states[:-1]])
    worst = 0.0
    for k in range(len(refs)):
        state = State(before[k, 0:3], before[k, 3:6])
        cmd = ctrl.step(state, Setpoint(refs[k, 0:3], refs[k, 3:6], refs[k, 6:9]), 1.0 / cfg.rate)
        got = np.array([cmd.roll, cmd.pitch, cmd.yaw, cmd.thrust, cmd.vertical_accel])
        worst = max(worst, float(np.max(np.abs(got - commands[k]))))
        np.testing.assert_array_equal(ctrl.integrator, states[k, 19:22])
    assert worst == 0.0


def test_any_rate_and_constructor_checks():
    design = quadsym.preset("crazyflie")
    ctrl = Controller(design, rate=333.0)  # LoopConfig would refuse 333 Hz for a simulation
    assert ctrl.parameters["period"] == 1.0 / 333.0
    here = State((0, 0, 1), (0, 0, 0))
    ctrl.reset(here, Setpoint((0, 0, 1)))
    for bad, name in ((0.0, "dt"), (-0.01, "dt"), (math.nan, "dt"), (2.0, "dt"), ("x", "dt")):
        with pytest.raises(ParameterError, match=name):
            ctrl.step(here, Setpoint((0, 0, 1)), bad)
    with pytest.raises(ParameterError, match=r"state.position\[1\]"):
        State((0, math.inf, 0), (0, 0, 0))
    with pytest.raises(ParameterError, match="setpoint.yaw"):
        Setpoint((0, 0, 0), yaw=math.nan)
    with pytest.raises(ParameterError, match="law"):
        Controller(design, law="lqr")
    with pytest.raises(ParameterError, match="tilt_limit"):
        Controller(design, tilt_limit=100.0)
    with pytest.raises(ParameterError, match="axes"):
        ctrl.reset_integrator("w")


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("twin", [Controller, CController])
@pytest.mark.parametrize("change", ["gains", "gravity and mass"])
def test_retune_is_bumpless(law, twin, change):
    """At a retune the command is the one the old controller would have given, with an acceleration
    feed-forward (the PID's attitude depends on g + the reference's vertical acceleration) and when g
    and the mass change too."""
    design = quadsym.preset("crazyflie")
    ctrl, kept = twin(design, law), twin(design, law)  # the same history; one is retuned
    state = State((0.3, -0.2, 0.9), (0.1, 0.2, -0.1))
    setpoint = Setpoint((0.5, 0.1, 1.0), acceleration=(0.4, -0.3, -2.0), yaw=0.4)
    for c in (ctrl, kept):
        c.reset(state, setpoint)
        for _ in range(50):
            c.step(state, setpoint, 0.01)
    new = design.with_overrides(wn=2.5, zeta=0.9) if change == "gains" else \
        design.with_overrides(wn=2.5, zeta=0.9, gravity=9.0, mass=0.03)
    ctrl.retune(new)
    after, before = (c.step(state, setpoint, 0.01, armed=False) for c in (ctrl, kept))
    got = np.array([after.roll, after.pitch, after.thrust])
    want = np.array([before.roll, before.pitch, before.thrust])
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))
    assert max(abs(want[0]), abs(want[1])) < math.pi / 6  # not at the tilt limit, where a mismatch would hide
    bumped = twin(new, law)  # the new gains with a fresh integrator: a jump
    bumped.reset(state, setpoint)
    other = bumped.step(state, setpoint, 0.01, armed=False)
    assert abs(other.pitch - before.pitch) + abs(other.roll - before.roll) > 1e-3


@pytest.mark.parametrize("twin", [Controller, CController])
def test_retune_validates_first_and_keeps_the_controller(twin):
    design = quadsym.preset("crazyflie")
    ctrl = twin(design)
    state, setpoint = State((0.3, 0, 1), (0, 0, 0)), Setpoint((0, 0, 1))
    ctrl.reset(state, setpoint)
    ctrl.step(state, setpoint, 0.01)
    integ, params = ctrl.integrator, ctrl.parameters
    with pytest.raises(ParameterError, match="tilt_limit"):
        ctrl.retune(design, tilt_limit=100.0)
    heavy = design.with_overrides(max_rotor_speed=design.vehicle.hover_rotor_speed * 0.9)
    with pytest.raises(ParameterError, match="max_rotor_speed"):
        ctrl.retune(heavy)
    assert ctrl.integrator == integ and ctrl.parameters == params


def test_integrator_reset_per_axis():
    design = quadsym.preset("crazyflie")
    py, c = Controller(design), CController(design)
    state, setpoint = State((0.3, -0.2, 0.9), (0, 0, 0)), Setpoint((0, 0, 1))
    for ctrl in (py, c):
        ctrl.reset(state, setpoint)
        for _ in range(100):
            ctrl.step(state, setpoint, 0.01)
        before = ctrl.integrator
        ctrl.reset_integrator("z")
        after = ctrl.integrator
        assert after[0:2] == before[0:2] and after[2] != before[2]
        lam = ctrl.parameters["lam"][2]
        assert after[2] == -(1 - 0.9) / lam  # integral action 0 for the last error
    assert py.integrator == c.integrator


@pytest.mark.parametrize("law", LAWS)
def test_at_yaw_90_degrees_a_clipped_roll_holds_the_x_integrator(law):
    """At psi_d = pi/2 the x error is flown by roll: its clipping holds the x integrator, not the y one."""
    design = quadsym.preset("crazyflie")
    ctrl = Controller(design, law)
    state, far = State((0, 0, 1), (0, 0, 0)), Setpoint((5.0, 0, 1), yaw=math.pi / 2)
    ctrl.reset(state, far)
    before = ctrl.integrator
    cmd = ctrl.step(state, far, 0.01)
    assert cmd.flags & Flags.TILT_X_LIMITED and not cmd.flags & Flags.TILT_Y_LIMITED
    assert abs(cmd.roll) == pytest.approx(math.pi / 6) and abs(cmd.pitch) < 1e-9
    cmd = ctrl.step(state, far, 0.01)
    assert ctrl.integrator[0] == before[0]  # held while its command is clipped (no jump: the goal stands still)
    assert ctrl.integrator[1] == before[1]  # no y error: nothing to integrate


@pytest.mark.parametrize("law", LAWS)
def test_overflowing_inputs_give_the_same_safe_command(law):
    """Finite inputs the law would overflow on (1e308 m): both twins return the level hover command, flagged
    (BAD_SETPOINT: the setpoint envelope refuses it before the law sees it) and keep their integrators,
    identically."""
    design = quadsym.preset("crazyflie")
    py, c = Controller(design, law), CController(design, law)
    state, setpoint = State((0, 0, 1), (0, 0, 0)), Setpoint((0, 0, 1), yaw=0.3)
    for ctrl in (py, c):
        ctrl.reset(state, setpoint)
        ctrl.step(state, setpoint, 0.01)
    far = Setpoint((1e308, -1e308, 1e308), (-1e308, 1e308, -1e308), yaw=0.3)  # P e + D e_dot: inf - inf
    before = py.integrator
    a, b = py.step(state, far, 0.01), c.step(state, far, 0.01)
    assert _same(a, b) and a.flags & (Flags.BAD_OUTPUT | Flags.BAD_SETPOINT)
    assert a.roll == 0 and a.pitch == 0 and a.yaw == 0.3 and a.thrust == pytest.approx(0.027 * 9.80665)
    assert py.integrator == before == c.integrator
    a, b = py.step(state, setpoint, 0.01), c.step(state, setpoint, 0.01)
    assert _same(a, b) and not a.flags & Flags.BAD_OUTPUT
