"""The flight-mode state machine (Sec. 7.3, Fig. 7), transition by transition."""

import math

import numpy as np
import pytest

from quadsym.common.errors import ParameterError
from quadsym.sim.fsm import Command, FlightMode, FlightModeMachine, FsmConfig, Setpoint

#: The machine with the ramps as first written (the speed jumps; motors off at 0.1 m): their closed forms are
#: tested here, the default smooth ramps below (test_default_ramps_*).
CFG = FsmConfig(ramp_acceleration=math.inf, landed_altitude=0.1)
START = (0.25, -0.5, 0.0)         # where the vehicle sits before take-off (m)
HOVER_Z = CFG.hover_point[2]
ZERO = (0.0, 0.0, 0.0)


class Line:
    """Straight line from ``a`` (m) at constant velocity ``(b - a) / 4 s``, lasting ``duration`` seconds."""

    def __init__(self, a=(0.0, 0.0, 0.75), b=(1.0, 2.0, 1.25), duration=4.0):
        self.a, self.b, self.duration = a, b, duration
        self.vel = tuple((bi - ai) / 4.0 for ai, bi in zip(a, b))

    def evaluate(self, t):
        return tuple(ai + vi * t for ai, vi in zip(self.a, self.vel)), self.vel, ZERO


def _approx(a, b):
    return a == pytest.approx(b, abs=1e-12)


# ---- drive a machine into each mode ---------------------------------------------------------------
def _takeoff(trajectory=None, t=1.0):
    m = FlightModeMachine(CFG, trajectory)
    m.update(0.0, START, True)
    assert m.command(Command.TAKEOFF, t, START)
    return m


def _hover(trajectory=None):
    """Take off at t=1, reach the hover height at t=3 (fresh data all along). Returns the machine in HOVER."""
    m = _takeoff(trajectory)
    assert m.update(2.0, (0.25, -0.5, 0.5), True) is FlightMode.TAKEOFF
    assert m.update(3.0, (0.25, -0.5, HOVER_Z - 0.01), True) is FlightMode.HOVER
    return m


def _path_track():
    m = _hover(Line())
    m.update(4.0, (0.0, 0.0, HOVER_Z), True)
    assert m.command(Command.TRACK, 4.0, (0.0, 0.0, HOVER_Z))
    return m


def _land_safe():
    m = _hover()
    assert m.command(Command.SAFE_LAND, 4.0, (0.0, 0.0, 0.7))
    return m


def _land_emergency():
    m = _hover()
    assert m.command(Command.EMERGENCY_LAND, 4.0, (0.0, 0.0, 0.7))
    return m


MAKERS = {
    FlightMode.IDLE: lambda: FlightModeMachine(CFG, Line()),
    FlightMode.TAKEOFF: lambda: _takeoff(Line()),
    FlightMode.HOVER: lambda: _hover(Line()),
    FlightMode.PATH_TRACK: _path_track,
    FlightMode.LAND_SAFE: _land_safe,
    FlightMode.LAND_EMERGENCY: _land_emergency,
}

VALID = {
    (FlightMode.IDLE, Command.TAKEOFF): FlightMode.TAKEOFF,
    (FlightMode.HOVER, Command.TRACK): FlightMode.PATH_TRACK,
    (FlightMode.TAKEOFF, Command.SAFE_LAND): FlightMode.LAND_SAFE,
    (FlightMode.HOVER, Command.SAFE_LAND): FlightMode.LAND_SAFE,
    (FlightMode.PATH_TRACK, Command.SAFE_LAND): FlightMode.LAND_SAFE,
    (FlightMode.TAKEOFF, Command.EMERGENCY_LAND): FlightMode.LAND_EMERGENCY,
    (FlightMode.HOVER, Command.EMERGENCY_LAND): FlightMode.LAND_EMERGENCY,
    (FlightMode.PATH_TRACK, Command.EMERGENCY_LAND): FlightMode.LAND_EMERGENCY,
    (FlightMode.LAND_SAFE, Command.EMERGENCY_LAND): FlightMode.LAND_EMERGENCY,
}
ALL_PAIRS = [(mode, cmd) for mode in FlightMode for cmd in Command]
REASONS = {Command.TAKEOFF: "command takeoff", Command.TRACK: "command track",
           Command.SAFE_LAND: "command safe land", Command.EMERGENCY_LAND: "command emergency land"}


def test_makers_reach_their_mode():
    for mode, make in MAKERS.items():
        assert make().mode is mode


# ---- commands ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("mode, cmd", [p for p in ALL_PAIRS if p in VALID], ids=lambda v: v.name)
def test_valid_command_switches(mode, cmd):
    m = MAKERS[mode]()
    before = len(m.history)
    assert m.command(cmd, 10.0, (0.0, 0.0, 0.5)) is True
    assert m.mode is VALID[mode, cmd]
    assert m.history[before:] == [(10.0, mode, VALID[mode, cmd], REASONS[cmd])]


@pytest.mark.parametrize("mode, cmd", [p for p in ALL_PAIRS if p not in VALID], ids=lambda v: v.name)
def test_invalid_command_is_ignored(mode, cmd):
    m = MAKERS[mode]()
    history, setpoint = list(m.history), m.setpoint(10.0)
    assert m.command(cmd, 10.0, (3.0, 3.0, 3.0)) is False
    assert m.mode is mode
    assert m.history == history
    assert m.setpoint(10.0) == setpoint


def test_every_mode_command_pair_is_covered():
    assert len(ALL_PAIRS) == 24 and len(VALID) == 9


def test_track_without_trajectory_is_ignored():
    m = _hover(trajectory=None)
    assert m.command(Command.TRACK, 4.0, (0.0, 0.0, HOVER_Z)) is False
    assert m.mode is FlightMode.HOVER


def test_bad_command_arguments_raise():
    m = FlightModeMachine()
    with pytest.raises(ParameterError, match="cmd"):
        m.command("takeoff", 0.0, START)
    with pytest.raises(ParameterError, match="position"):
        m.command(Command.TAKEOFF, 0.0, (0.0, 0.0))
    with pytest.raises(ParameterError, match="position"):
        m.update(0.0, (0.0, math.nan, 0.0), True)
    with pytest.raises(ParameterError, match="t must"):
        m.setpoint(math.inf)
    assert m.mode is FlightMode.IDLE and m.history == []


# ---- IDLE -------------------------------------------------------------------------------------------
def test_starts_idle_motors_off():
    m = FlightModeMachine()
    assert m.mode is FlightMode.IDLE and m.history == []
    assert m.update(0.0, START, True) is FlightMode.IDLE
    assert m.setpoint(0.0) == Setpoint(START, ZERO, ZERO, False, FlightMode.IDLE)


def test_idle_ignores_missing_data():
    m = FlightModeMachine()
    m.update(0.0, START, True)
    for t in (1.0, 10.0, 100.0):
        assert m.update(t, START, False) is FlightMode.IDLE
    assert m.history == []


# ---- TAKEOFF ----------------------------------------------------------------------------------------
def test_takeoff_ramp_closed_form():
    t0 = 1.0
    m = _takeoff(t=t0)
    climb_time = (HOVER_Z - START[2]) / CFG.climb_rate
    for t in (t0, t0 + 0.2, t0 + 0.5, t0 + 1.0, t0 + 0.99 * climb_time):
        sp = m.setpoint(t)
        assert sp.mode is FlightMode.TAKEOFF and sp.motors_on
        assert _approx(sp.position, (START[0], START[1], START[2] + CFG.climb_rate * (t - t0)))
        assert _approx(sp.velocity, (0.0, 0.0, CFG.climb_rate))
        assert sp.acceleration == ZERO
    for t in (t0 + climb_time, t0 + climb_time + 0.1, t0 + 10.0):
        sp = m.setpoint(t)
        assert _approx(sp.position, (START[0], START[1], HOVER_Z))
        assert sp.velocity == ZERO


def test_takeoff_ramp_starts_at_takeoff_height():
    m = FlightModeMachine(CFG)
    lifted = (0.0, 1.0, 0.05)
    m.command(Command.TAKEOFF, 2.0, lifted)
    assert _approx(m.setpoint(2.0).position, lifted)
    assert _approx(m.setpoint(2.5).position, (0.0, 1.0, 0.05 + 0.5 * CFG.climb_rate))


def test_altitude_reached_switches_to_hover_point():
    m = _takeoff()
    assert m.update(2.0, (0.25, -0.5, HOVER_Z - 1.2 * CFG.altitude_tolerance), True) is FlightMode.TAKEOFF
    assert m.update(2.5, (0.25, -0.5, HOVER_Z - 0.8 * CFG.altitude_tolerance), True) is FlightMode.HOVER
    assert m.history[-1] == (2.5, FlightMode.TAKEOFF, FlightMode.HOVER, "altitude reached")
    assert m.setpoint(2.6) == Setpoint(CFG.hover_point, ZERO, ZERO, True, FlightMode.HOVER)


def test_altitude_reached_from_overshoot():
    m = _takeoff()
    above = (0.25, -0.5, HOVER_Z + 0.8 * CFG.altitude_tolerance)
    assert m.update(2.0, above, True) is FlightMode.TAKEOFF  # the ramp is still climbing: no reference jump
    assert m.update(2.6, above, True) is FlightMode.HOVER


def test_hover_point_is_configurable():
    cfg = FsmConfig(hover_point=(1.0, -1.0, 1.5))
    m = FlightModeMachine(cfg)
    m.command(Command.TAKEOFF, 0.0, START)
    assert m.update(1.0, (0.0, 0.0, 1.0), True) is FlightMode.TAKEOFF
    # the default ramp: 0.5 s up to 0.5 m/s, 2.5 s at it, 0.5 s down to the hover height (1.5 m in all)
    assert m.update(3.4, (0.0, 0.0, 1.49), True) is FlightMode.TAKEOFF
    assert m.update(3.5, (0.0, 0.0, 1.49), True) is FlightMode.HOVER
    assert m.setpoint(3.5).position == (1.0, -1.0, 1.5)


# ---- PATH_TRACK -------------------------------------------------------------------------------------
def test_track_starts_trajectory_clock():
    line = Line()
    m = _hover(line)
    t0 = 7.0
    m.update(t0, (0.0, 0.0, HOVER_Z), True)
    assert m.command(Command.TRACK, t0, (0.0, 0.0, HOVER_Z))
    sp = m.setpoint(t0)
    pos, vel, acc = line.evaluate(0.0)
    assert (sp.position, sp.velocity, sp.acceleration, sp.motors_on, sp.mode) == (pos, vel, acc, True,
                                                                                   FlightMode.PATH_TRACK)
    for dt in (0.5, 1.5, 3.0):
        sp = m.setpoint(t0 + dt)
        pos, vel, acc = line.evaluate(dt)
        assert _approx(sp.position, pos) and _approx(sp.velocity, vel) and _approx(sp.acceleration, acc)


def test_path_finished_hovers_at_end_point():
    line = Line()
    m = _path_track()                      # TRACK at t = 4
    t_end = 4.0 + line.duration
    for t in (5.0, 6.0, t_end - 0.25):
        assert m.update(t, (0.0, 0.0, HOVER_Z), True) is FlightMode.PATH_TRACK
    assert m.update(t_end, line.b, True) is FlightMode.HOVER
    assert m.history[-1] == (t_end, FlightMode.PATH_TRACK, FlightMode.HOVER, "path finished")
    assert m.setpoint(t_end + 1.0) == Setpoint(line.b, ZERO, ZERO, True, FlightMode.HOVER)


def test_endless_path_never_finishes():
    m = _hover(Line(duration=math.inf))
    m.command(Command.TRACK, 4.0, (0.0, 0.0, HOVER_Z))
    for t in (5.0, 100.0, 1e6):
        assert m.update(t, (0.0, 0.0, HOVER_Z), True) is FlightMode.PATH_TRACK


def test_track_again_after_path_restarts_clock():
    line = Line()
    m = _path_track()
    m.update(8.0, line.b, True)
    assert m.mode is FlightMode.HOVER
    assert m.command(Command.TRACK, 9.0, line.b)
    assert m.setpoint(9.0).position == line.evaluate(0.0)[0]


class ArrayLine(Line):
    """The same line, returning (1, 3) numpy arrays as vectorised trajectories do."""

    def evaluate(self, t):
        return tuple(np.array([v]) for v in super().evaluate(t))


def test_trajectory_may_return_row_arrays():
    m = _hover(ArrayLine())
    m.update(4.0, (0.0, 0.0, HOVER_Z), True)
    m.command(Command.TRACK, 4.0, (0.0, 0.0, HOVER_Z))
    sp = m.setpoint(5.0)
    assert _approx(sp.position, Line().evaluate(1.0)[0]) and isinstance(sp.position, tuple)
    assert m.update(8.0, (1.0, 2.0, 1.25), True) is FlightMode.HOVER
    assert m.setpoint(8.0).position == (1.0, 2.0, 1.25)


def test_trajectory_is_validated():
    with pytest.raises(ParameterError, match="trajectory"):
        FlightModeMachine(trajectory=object())
    with pytest.raises(ParameterError, match="duration"):
        FlightModeMachine(trajectory=Line(duration=0.0))


# ---- LAND_SAFE --------------------------------------------------------------------------------------
@pytest.mark.parametrize("make", [lambda: _takeoff(Line()), lambda: _hover(Line()), _path_track],
                         ids=["takeoff", "hover", "path_track"])
def test_safe_land_ramp_and_landing(make):
    m = make()
    t0, where = 5.0, (0.5, -0.25, 0.6)
    assert m.command(Command.SAFE_LAND, t0, where)
    descent_time = where[2] / CFG.descent_rate
    for t in (t0, t0 + 0.5, t0 + 1.0, t0 + 0.99 * descent_time):
        sp = m.setpoint(t)
        assert sp.mode is FlightMode.LAND_SAFE and sp.motors_on
        assert _approx(sp.position, (where[0], where[1], where[2] - CFG.descent_rate * (t - t0)))
        assert _approx(sp.velocity, (0.0, 0.0, -CFG.descent_rate))
    sp = m.setpoint(t0 + descent_time + 1.0)
    assert sp.position == (where[0], where[1], 0.0) and sp.velocity == ZERO and sp.motors_on
    assert m.update(6.0, (0.5, -0.25, CFG.landed_altitude + 0.01), True) is FlightMode.LAND_SAFE
    assert m.setpoint(6.0).motors_on
    assert m.update(6.5, (0.5, -0.25, CFG.landed_altitude), True) is FlightMode.IDLE
    assert m.history[-1] == (6.5, FlightMode.LAND_SAFE, FlightMode.IDLE, "landed")
    assert m.setpoint(6.5) == Setpoint((0.5, -0.25, CFG.landed_altitude), ZERO, ZERO, False, FlightMode.IDLE)


def test_safe_land_ignores_missing_data():
    m = _land_safe()                       # at t = 4
    for t in (5.0, 10.0, 20.0):
        assert m.update(t, (0.0, 0.0, 0.5), False) is FlightMode.LAND_SAFE


def test_takeoff_after_landing():
    m = _land_safe()
    m.update(7.0, (0.0, 0.0, 0.02), True)
    assert m.mode is FlightMode.IDLE
    assert m.command(Command.TAKEOFF, 8.0, (0.0, 0.0, 0.02))
    assert m.mode is FlightMode.TAKEOFF


# ---- LAND_EMERGENCY ---------------------------------------------------------------------------------
@pytest.mark.parametrize("make", [lambda: _takeoff(Line()), lambda: _hover(Line()), _path_track, _land_safe],
                         ids=["takeoff", "hover", "path_track", "land_safe"])
def test_emergency_land_motors_off_at_once(make):
    m = make()
    where = (0.1, 0.2, 0.7)
    assert m.command(Command.EMERGENCY_LAND, 5.0, where)
    assert m.setpoint(5.0) == Setpoint(where, ZERO, ZERO, False, FlightMode.LAND_EMERGENCY)
    assert m.update(5.1, (0.1, 0.2, 0.5), True) is FlightMode.LAND_EMERGENCY
    assert not m.setpoint(5.1).motors_on
    assert m.update(5.2, (0.1, 0.2, 0.2), False) is FlightMode.LAND_EMERGENCY
    assert m.update(5.3, (0.1, 0.2, CFG.landed_altitude), True) is FlightMode.IDLE
    assert m.history[-2:] == [(5.0, make().mode, FlightMode.LAND_EMERGENCY, "command emergency land"),
                              (5.3, FlightMode.LAND_EMERGENCY, FlightMode.IDLE, "landed")]
    assert not m.setpoint(5.3).motors_on


# ---- lost position data -----------------------------------------------------------------------------
@pytest.mark.parametrize("mode", [FlightMode.TAKEOFF, FlightMode.HOVER, FlightMode.PATH_TRACK], ids=lambda v: v.name)
def test_position_timeout_hovers_at_current_position(mode):
    m = MAKERS[mode]()
    m.update(5.0, (0.0, 0.0, 0.5), True)                         # last fresh packet at t = 5
    assert m.update(5.25, (0.0, 0.0, 0.5), False) is mode
    assert m.update(5.0 + CFG.position_timeout, (0.0, 0.0, 0.5), False) is mode   # not yet *longer* than
    here = (0.125, -0.25, 0.5)
    assert m.update(5.625, here, False) is FlightMode.HOVER
    assert m.history[-1] == (5.625, mode, FlightMode.HOVER, "position timeout")
    assert m.setpoint(5.7) == Setpoint(here, ZERO, ZERO, True, FlightMode.HOVER)


def test_takeoff_command_starts_the_data_clock():
    m = FlightModeMachine()
    m.command(Command.TAKEOFF, 1.0, START)                       # no update before: the command's position counts
    assert m.update(1.5, START, False) is FlightMode.TAKEOFF
    assert m.update(1.625, START, False) is FlightMode.HOVER


@pytest.mark.parametrize("mode", [FlightMode.TAKEOFF, FlightMode.HOVER, FlightMode.PATH_TRACK], ids=lambda v: v.name)
def test_continued_loss_lands_safely(mode):
    m = MAKERS[mode]()
    m.update(5.0, (0.0, 0.0, 0.5), True)
    m.update(5.625, (0.125, -0.25, 0.5), False)                  # timeout hover from t = 5.625
    assert m.mode is FlightMode.HOVER
    for t in (6.0, 7.0, 5.625 + CFG.land_timeout):
        assert m.update(t, (0.125, -0.25, 0.5), False) is FlightMode.HOVER
    drifted = (0.25, -0.25, 0.625)
    t_land = 5.625 + CFG.land_timeout + 0.125
    assert m.update(t_land, drifted, False) is FlightMode.LAND_SAFE
    assert m.history[-1] == (t_land, FlightMode.HOVER, FlightMode.LAND_SAFE, "position lost")
    sp = m.setpoint(t_land + 1.0)
    assert _approx(sp.position, (0.25, -0.25, 0.625 - CFG.descent_rate)) and sp.motors_on


def test_fresh_data_before_timeout_keeps_mode():
    m = _path_track()                                            # TRACK at t = 4, Line lasts 4 s
    for i in range(28):                                          # t = 4 ... 7.375 s, every 0.125 s
        fresh = i % 3 == 0                                       # a packet every 0.375 s < position_timeout
        assert m.update(4.0 + 0.125 * i, (0.0, 0.0, HOVER_Z), fresh) is FlightMode.PATH_TRACK
    assert [h[3] for h in m.history] == ["command takeoff", "altitude reached", "command track"]


def test_fresh_data_after_timeout_cancels_landing():
    m = _hover(Line())
    m.update(5.0, (0.0, 0.0, 0.5), True)
    here = (0.125, 0.0, 0.5)
    m.update(5.625, here, False)
    assert m.mode is FlightMode.HOVER
    assert m.update(6.0, (0.0, 0.0, 0.5), True) is FlightMode.HOVER     # data is back
    for t in (6.25, 8.0, 9.0):
        assert m.update(t, (0.0, 0.0, 0.5), t != 6.25) is FlightMode.HOVER
    assert m.setpoint(9.0).position == here                      # still holding where it stopped
    assert m.history[-1][3] == "position timeout"


def test_track_refused_while_data_missing():
    m = _hover(Line())
    m.update(5.0, (0.0, 0.0, 0.5), True)
    m.update(5.625, (0.0, 0.0, 0.5), False)
    assert m.command(Command.TRACK, 5.75, (0.0, 0.0, 0.5)) is False
    m = _hover(Line())
    m.update(5.0, (0.0, 0.0, 0.5), True)
    m.update(5.625, (0.0, 0.0, 0.5), False)
    m.update(5.75, (0.0, 0.0, 0.5), True)
    assert m.command(Command.TRACK, 5.75, (0.0, 0.0, 0.5)) is True


def test_landing_commands_allowed_while_data_missing():
    for cmd, target in ((Command.SAFE_LAND, FlightMode.LAND_SAFE), (Command.EMERGENCY_LAND, FlightMode.LAND_EMERGENCY)):
        m = _hover(Line())
        m.update(5.0, (0.0, 0.0, 0.5), True)
        m.update(5.625, (0.0, 0.0, 0.5), False)
        assert m.command(cmd, 5.75, (0.0, 0.0, 0.5)) is True and m.mode is target
        assert m.update(20.0, (0.0, 0.0, 0.5), False) is target      # no "position lost" after landing began


# ---- history ----------------------------------------------------------------------------------------
def test_history_of_a_whole_flight():
    line = Line()
    m = FlightModeMachine(CFG, line)
    m.update(0.0, START, True)
    m.command(Command.TRACK, 0.5, START)                         # ignored: not recorded
    m.command(Command.TAKEOFF, 1.0, START)
    m.update(2.5, (0.25, -0.5, HOVER_Z), True)
    m.command(Command.TRACK, 3.0, CFG.hover_point)
    m.update(7.0, line.b, True)
    m.command(Command.SAFE_LAND, 8.0, line.b)
    m.update(12.0, (1.0, 2.0, 0.05), True)
    F = FlightMode
    assert m.history == [
        (1.0, F.IDLE, F.TAKEOFF, "command takeoff"),
        (2.5, F.TAKEOFF, F.HOVER, "altitude reached"),
        (3.0, F.HOVER, F.PATH_TRACK, "command track"),
        (7.0, F.PATH_TRACK, F.HOVER, "path finished"),
        (8.0, F.HOVER, F.LAND_SAFE, "command safe land"),
        (12.0, F.LAND_SAFE, F.IDLE, "landed"),
    ]
    assert m.mode is F.IDLE


# ---- the default ramps ----------------------------------------------------------------------------
def _closed_form_trapezoid(t, distance, speed, accel):
    """Distance of a trapezoidal speed profile (rest to rest) by its three phases, written out."""
    t1 = speed / accel
    t2 = distance / speed  # end of the cruise (the ramps add t1/2 before and after it)
    if t < t1:
        return accel * t**2 / 2
    if t < t2:
        return speed * t1 / 2 + speed * (t - t1)
    if t < t2 + t1:
        return distance - accel * (t2 + t1 - t) ** 2 / 2
    return distance


def test_default_ramps_take_off_smoothly_and_land_at_the_descent_rate():
    cfg = FsmConfig()
    m = FlightModeMachine(cfg)
    m.command(Command.TAKEOFF, 0.0, START)
    for t in np.linspace(0.0, 3.0, 61):
        sp = m.setpoint(t)
        want = _closed_form_trapezoid(t, HOVER_Z, cfg.climb_rate, cfg.ramp_acceleration)
        assert sp.position[2] == pytest.approx(want, abs=1e-12)
        assert abs(sp.velocity[2]) <= cfg.climb_rate + 1e-12 and abs(sp.acceleration[2]) <= cfg.ramp_acceleration
    assert m.update(1.0, (0.0, 0.0, HOVER_Z), True) is FlightMode.TAKEOFF  # ramp not over (it is at 2 s)
    assert m.update(2.0, (0.0, 0.0, HOVER_Z), True) is FlightMode.HOVER
    m.command(Command.SAFE_LAND, 3.0, (0.0, 0.0, 0.6))
    t_up = cfg.descent_rate / cfg.ramp_acceleration
    assert m.setpoint(3.0 + t_up / 2).position[2] == pytest.approx(0.6 - cfg.ramp_acceleration * t_up**2 / 8)
    late = 3.0 + t_up + 1.0
    sp = m.setpoint(late)
    assert sp.velocity[2] == -cfg.descent_rate and sp.acceleration[2] == 0.0
    assert sp.position[2] == pytest.approx(0.6 - cfg.descent_rate * (late - 3.0 - t_up / 2))
    ground = 3.0 + t_up / 2 + 0.6 / cfg.descent_rate  # arrives at full speed: no slowing down above the ground
    assert m.setpoint(ground - 1e-6).velocity[2] == -cfg.descent_rate
    assert m.setpoint(ground + 1e-6) == Setpoint((0.0, 0.0, 0.0), ZERO, ZERO, True, FlightMode.LAND_SAFE)
    assert m.update(ground, (0.0, 0.0, 0.02), True) is FlightMode.LAND_SAFE  # motors stay on until touchdown
    assert m.update(ground + 0.1, (0.0, 0.0, 0.0), True) is FlightMode.IDLE


def test_ramp_acceleration_is_checked():
    with pytest.raises(ValueError, match="ramp_acceleration"):
        FsmConfig(ramp_acceleration=0.0)
    assert FsmConfig(ramp_acceleration=math.inf).ramp_acceleration == math.inf


# ---- FsmConfig --------------------------------------------------------------------------------------
def test_config_defaults_follow_the_paper():
    assert FsmConfig() == FsmConfig(hover_point=(0.0, 0.0, 0.75), altitude_tolerance=0.05, climb_rate=0.5,
                                    descent_rate=0.3, landed_altitude=0.01, position_timeout=0.5, land_timeout=2.0,
                                    ramp_acceleration=1.0)
    assert isinstance(CFG.hover_point, tuple)


@pytest.mark.parametrize("field", ["altitude_tolerance", "climb_rate", "descent_rate", "landed_altitude",
                                   "position_timeout", "land_timeout"])
@pytest.mark.parametrize("value", [0, 0.0, -1.0, math.nan, math.inf, -math.inf, "1.0", None, True])
def test_config_rejects_bad_numbers(field, value):
    with pytest.raises(ParameterError) as info:
        FsmConfig(**{field: value})
    assert isinstance(info.value, ValueError)
    assert info.value.parameter == field
    assert field in str(info.value)


@pytest.mark.parametrize("hover_point", [(0.0, 0.0), (0.0, 0.0, 0.75, 1.0), (math.nan, 0.0, 0.75),
                                         (0.0, math.inf, 0.75), ("0", 0.0, 0.75), 0.75, None, (0.0, 0.0, 0.01),
                                         (0.0, 0.0, -1.0)])
def test_config_rejects_bad_hover_point(hover_point):
    with pytest.raises(ValueError, match="hover_point") as info:
        FsmConfig(hover_point=hover_point)
    assert isinstance(info.value, ParameterError)


def test_config_accepts_negative_horizontal_hover_point():
    assert FsmConfig(hover_point=[-1, -2, 3]).hover_point == (-1.0, -2.0, 3.0)


def test_config_rejected_by_machine():
    with pytest.raises(ParameterError, match="config"):
        FlightModeMachine(config={"climb_rate": 1.0})
