"""The mission's look-ahead (issue 15, point 1) flies the same numbers as consulting the flight-mode
machine before every 0.1 s chunk, the way missions were flown before it, reimplemented here: one
``FlightModeMachine.setpoint`` per sample, one compiled chunk per consultation."""

import math

import numpy as np
import pytest

from quadsym import preset
from quadsym.missions import mission as m
from quadsym.sim.faults import Faults, Gust
from quadsym.sim.run_loop import initial_loop_state

DESIGN = preset("ardrone2")


def _consult_every_chunk(design, scenario, controller="pid", **options):
    """The mission loop before the look-ahead: tick, per-sample setpoints, one chunk, log."""
    loop_options = dict(inner_rate=500.0, mixer="exact", motor_lag=True, tilt_limit=math.pi / 6,
                        reference_jumps="compensate", faults=options.pop("faults", None))
    mission = m._set_up(design, scenario, controller, 100.0, options.pop("duration", None),
                        options.pop("noise_std", 0.0), options.pop("drop_rate", 0.0), options.pop("seed", 0),
                        loop_options, 0.1, m.TRACK_START, "python")
    s = initial_loop_state(mission.cfg, mission.x0, np.zeros(3))
    t_log, x_log, ref_log, modes = [0.0], [mission.x0.copy()], [], []
    k = 0
    while k < mission.total:
        t = k * mission.period
        position, fresh = m._belief(s, mission.dropped[k])
        m._fsm_tick(mission, t, position, fresh)
        times = t + mission.period * np.arange(min(mission.periods_per_chunk, mission.total - k))
        setpoints = [mission.fsm.setpoint(tt) for tt in times]
        refs = m._reference_rows(setpoints)
        motors = np.array([1.0 if sp.motors_on else 0.0 for sp in setpoints])
        if k == 0:
            m._start_integrator(mission, s, refs)
        states, _, _ = m._fly_chunk(mission, s, refs, motors, k, True)
        t_log.extend(times + mission.period)
        x_log.extend(states[:, :16])
        ref_log.extend(m._reference_rows([mission.fsm.setpoint(tt + mission.period) for tt in times]))
        modes.extend([mission.fsm.mode.name] * len(times))
        s = states[-1].copy()
        k += len(times)
    return np.asarray(t_log), np.asarray(x_log), np.asarray(ref_log), modes, list(mission.fsm.history)


CASES = [
    ("figure8", "pid", {}),
    ("figure8", "backstepping", {}),
    ("circle", "pid", {"noise_std": 0.004, "drop_rate": 0.1, "seed": 4}),
    ("waypoints", "pid", {}),
    ("square", "backstepping", {}),
    ("hover", "pid", {"duration": 15.0, "faults": Faults(gust=Gust(11.0, 2.0, (0.4, 0.0, 0.0)))}),
    # the position link lost at 15 s: the machine hovers, then lands on a timeout, between known events
    ("figure8", "pid", {"faults": Faults(position_outage=(15.0, math.inf))}),
    # packets lost so often that the machine times out and lands in the middle of the path
    ("figure8", "pid", {"drop_rate": 0.6, "seed": 1}),
]


@pytest.mark.parametrize("scenario, controller, options", CASES,
                         ids=[f"{c[0]}-{c[1]}-{i}" for i, c in enumerate(CASES)])
def test_lookahead_flies_the_same_numbers(scenario, controller, options):
    t, x, ref, modes, history = _consult_every_chunk(DESIGN, scenario, controller, **dict(options))
    for lookahead in (True, False):
        r = m.simulate(DESIGN, scenario, controller, lookahead=lookahead, **options)
        assert np.array_equal(r.t, t)
        assert np.array_equal(r.state, x), np.max(np.abs(r.state - x))
        assert np.array_equal(r.reference[1:], ref)
        assert r.mode[1:] == modes and r.transitions == history


def test_lookahead_cases_switch_between_known_events():
    """The last two cases do exercise a switch the mission could not know in advance."""
    outage = m.simulate(DESIGN, "figure8", faults=Faults(position_outage=(15.0, math.inf)))
    lossy = m.simulate(DESIGN, "figure8", drop_rate=0.6, seed=1)
    for r in (outage, lossy):
        reasons = [h[3] for h in r.transitions]
        assert "position timeout" in reasons, reasons


def test_compiled_loop_is_found_by_key_without_building(tmp_path, monkeypatch):
    import casadi as ca

    from quadsym.sim.compile import compile_by_key, compiler_available

    if not compiler_available():
        pytest.skip("no C compiler")
    monkeypatch.setenv("QUADSYM_CACHE", str(tmp_path))
    built = []

    def build():
        x = ca.SX.sym("x")
        built.append(1)
        return ca.Function("quadsym_test_square", [x], [x * x])

    first = compile_by_key("a key", build)
    again = compile_by_key("a key", build)
    other = compile_by_key("another key", build)
    assert len(built) == 2  # the second call loaded the library its key names
    assert float(first(3.0)) == float(again(3.0)) == float(other(3.0)) == 9.0


def test_wall_time_is_the_flight():
    r = m.simulate(DESIGN, "hover", duration=12.0)
    assert 0 < r.wall_time_s < 5.0


@pytest.mark.parametrize("options", [dict(chunk=0.05), dict(rate=50.0), dict(rate=250.0, chunk=0.2)],
                         ids=["chunk-0.05", "rate-50", "rate-250-chunk-0.2"])
def test_lookahead_with_other_chunks_and_rates(options):
    ahead = m.simulate(DESIGN, "waypoints", **options)
    first = m.simulate(DESIGN, "waypoints", lookahead=False, **options)
    assert np.array_equal(ahead.state, first.state) and np.array_equal(ahead.reference, first.reference)
    assert ahead.mode == first.mode and ahead.transitions == first.transitions
