"""Missions: a scenario flown from the ground as in the paper, driven by the flight-mode machine.

IDLE on the ground, take-off, hover at (0, 0, 0.75), PATH_TRACK from
t = 10 s, then hover and land, with the flight-mode machine
(``quadsym.sim.fsm``) consulted between chunks of 0.1 s. The steps of
:func:`simulate` are named functions: :func:`_set_up` (options checked,
disturbances drawn), :func:`_fsm_tick` (the machine's commands and update),
:func:`_fly_chunk` (the compiled loop, or the exported C), :func:`_horizon`
and :func:`_fly_ahead` (the look-ahead), :class:`_FlightLog` (logging) and
:meth:`_FlightLog.result`.

Look-ahead: between the events the mission knows in advance the machine
mostly keeps its mode, so the flight is flown ahead in long compiled runs with
the setpoints of the current mode, and the machine is then consulted at every
chunk start flown through, on the states flown; the flight is kept up to the
first consultation that switches modes and flown on from there. Each kept
period had the inputs it would have had with the machine consulted first, so
the numbers are the same (``tests/test_mission_speed.py``).
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.common.progress import bar
from quadsym.sim.closed_loop import COMMAND_SIZE, LOOP_STATE_SIZE, LoopConfig
from quadsym.sim.plant import STATE_SIZE, hover_state
from quadsym.sim.run_loop import initial_loop_state, prepare_loop, previous_reference, run_loop

__all__ = ["TRACK_START", "Mission", "SimulationResult", "plan_mission", "simulate"]

#: Time at which PATH_TRACK starts in a mission (s): "the flight time is exactly 10 s" (Sec. 8.1).
TRACK_START = 10.0


@dataclass
class SimulationResult:
    """Time series of a simulated flight and where its phases are.

    Parameters
    ----------
    t : (n,) array
        Sample times (s), at the outer rate, from 0.
    state : (n, 16) array
        Plant state at each sample (see ``quadsym.plant``).
    reference : (n, 9) array
        xi_d, xi_dot_d, xi_ddot_d at each sample.
    command : (n, 5) array
        Outer commands held from each sample to the next.
    mode : list of str
        Flight mode at each sample.
    track_window : (float, float)
        Start and end of PATH_TRACK (s).
    config : LoopConfig
        The loop flown.
    wall_time_s : float
        Time spent flying (s): the flight-mode machine, the setpoints, the
        compiled loop and the logging; not the set-up before (options,
        disturbances, loading or building the compiled loop).
    transitions : list
        The flight-mode machine's history.
    integrator : (n, 3) array
        The outer law's integrator (rho or sigma) at each sample.
    failures : list of Failure
        What :func:`quadsym.sim.failures.detect_failures` found in the flight
        (tilt, flip, ground strike, fly-away, rotor saturation); empty if none.
    """

    t: np.ndarray
    state: np.ndarray
    reference: np.ndarray
    command: np.ndarray
    mode: list
    track_window: tuple
    config: object
    wall_time_s: float
    transitions: list = field(default_factory=list)
    integrator: np.ndarray = None
    failures: list = field(default_factory=list)

    @property
    def failed(self):
        """True when the flight failed (:attr:`failures` is not empty)."""
        return bool(self.failures)

    @property
    def position(self):
        """Flown position at each sample, (n, 3) (m)."""
        return self.state[:, 0:3]

    @property
    def desired_position(self):
        """Reference position at each sample, (n, 3) (m)."""
        return self.reference[:, 0:3]


def _reference_rows(setpoints):
    return np.array([[*sp.position, *sp.velocity, *sp.acceleration] for sp in setpoints], dtype=float)


@dataclass
class Mission:
    """What the set-up decides: the loop, the machine, the schedule and the disturbances.

    Parameters
    ----------
    cfg : LoopConfig
        The loop flown.
    fsm : FlightModeMachine
        The flight-mode machine, after the Take-off command.
    controller : str
        ``"pid"`` or ``"backstepping"``.
    total : int
        Outer periods of the flight.
    period : float
        Outer period (s).
    periods_per_chunk : int
        Outer periods per compiled call.
    track_start, land_at, end, duration : float
        When the path starts, the landing is commanded, the path ends and the flight ends (s).
    noise : numpy.ndarray, shape (total, 6)
        Measurement noise per period (position m, velocity m/s).
    dropped : numpy.ndarray, shape (total,)
        1 where the period's measurement is lost.
    force : numpy.ndarray, shape (total, 3)
        External force per period (N): gusts and faults.
    x0 : numpy.ndarray, shape (16,)
        The plant's start state.
    c_controller : CController, optional
        The exported C controller (``backend="c"``).
    track_started : bool
        Whether the Track command was given.
    loop : callable
        The runner of the compiled chunks (``quadsym.sim.run_loop.run_loop`` or a campaign's).
    """

    cfg: LoopConfig
    fsm: object
    controller: str
    total: int
    period: float
    periods_per_chunk: int
    track_start: float
    land_at: float
    end: float
    duration: float
    noise: np.ndarray
    dropped: np.ndarray
    force: np.ndarray
    x0: np.ndarray
    c_controller: object = None
    track_started: bool = False
    loop: object = run_loop


def _check_options(noise_std, drop_rate, seed, backend):
    from numbers import Integral, Real

    for name, value, unit in (("noise_std", noise_std, "m"), ("drop_rate", drop_rate, "-")):
        if isinstance(value, bool) or not isinstance(value, Real):
            raise ParameterError(name, value, f"a number ({unit})")
    if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
        raise ParameterError("seed", seed, "an integer >= 0")
    if backend not in ("python", "c"):
        raise ParameterError("backend", backend, "'python' or 'c'")
    if not (0.0 <= drop_rate < 1.0) or not math.isfinite(drop_rate):
        raise ParameterError("drop_rate", drop_rate, "a probability in [0, 1)")
    if not (noise_std >= 0.0) or not math.isfinite(noise_std):
        raise ParameterError("noise_std", noise_std, "a finite number >= 0 (m)")


def _disturbances(cfg, total, rate, noise_std, drop_rate, seed):
    """Measurement noise, lost packets and outages, and the external force, per outer period."""
    rng = np.random.default_rng(seed)
    noise = np.zeros((total, 6))
    if noise_std > 0:
        noise[:, 0:3] = rng.normal(scale=noise_std, size=(total, 3))
        noise[:, 3:6] = rng.normal(scale=noise_std * rate / 10.0, size=(total, 3))
    dropped = (rng.random(total) < drop_rate).astype(float)
    period_starts = np.arange(total) / rate
    dropped[cfg.faults.outage(period_starts)] = 2.0
    force = cfg.faults.force(period_starts + 0.5 / rate)  # held over each period, sampled mid-period
    return noise, dropped, force


def _set_up(design, scenario, controller, rate, duration, noise_std, drop_rate, seed, loop_options, chunk,
            track_start, backend):
    """Check the options, schedule the mission and draw its disturbances."""
    from quadsym.design.params import _positive
    from quadsym.sim.fsm import Command, FlightModeMachine
    from quadsym.sim.trajectories import scenario_trajectory

    cfg = LoopConfig(design, controller, rate, **loop_options)
    _check_options(noise_std, drop_rate, seed, backend)
    if backend == "c" and (noise_std > 0 or drop_rate > 0 or cfg.faults.any):
        raise ParameterError("backend", backend, "'python' when noise, packet loss or faults are simulated")
    c_controller = None
    if backend == "c":
        from quadsym.export.c_backend import CController

        c_controller = CController(cfg)
    trajectory = scenario_trajectory(scenario)
    path = trajectory.duration if math.isfinite(trajectory.duration) else 10.0
    land_at = track_start + path + 3.0  # hover 3 s after the path, then land (Fig. 7)
    if duration is None:
        duration = land_at + 4.0
    duration = _positive("duration", duration, "s")
    if duration * rate > 1e7:  # ten million samples: beyond that only memory runs out
        raise ParameterError("duration", duration, f"at most {1e7 / rate:g} s at {rate:g} Hz")
    periods_per_chunk = max(1, int(round(_positive("chunk", chunk, "s") * rate)))
    total = int(math.ceil(duration * rate))
    noise, dropped, force = _disturbances(cfg, total, rate, noise_std, drop_rate, seed)
    fsm = FlightModeMachine(trajectory=trajectory if scenario != "hover" else scenario_trajectory("hover"))
    x0 = hover_state(design.vehicle, (0.0, 0.0, 0.0))
    x0[12:16] = 0.0
    fsm.command(Command.TAKEOFF, 0.0, x0[0:3])
    return Mission(cfg=cfg, fsm=fsm, controller=controller, total=total, period=1.0 / rate,
                    periods_per_chunk=periods_per_chunk, track_start=track_start, land_at=land_at,
                    end=track_start + path, duration=duration, noise=noise, dropped=dropped, force=force, x0=x0,
                    c_controller=c_controller)


def _place(mission, loop, start):
    """The campaign's hooks: another loop runner, and a start off the origin (x, y in m, yaw in rad)."""
    if loop is not None:
        if not callable(loop) or mission.c_controller is not None:
            raise ParameterError("loop", loop, "a callable like quadsym.sim.run_loop.run_loop (backend 'python')")
        mission.loop = loop
    if start is not None:
        from quadsym.common.checks import finite

        try:
            x, y, yaw = (finite("start", v, "m, m, rad") for v in start)
        except (TypeError, ValueError):
            raise ParameterError("start", start, "(x, y, yaw) in m, m, rad") from None
        from quadsym.sim.fsm import Command, FlightModeMachine

        mission.x0[[0, 1, 8]] = x, y, yaw
        mission.fsm = FlightModeMachine(mission.fsm.config, mission.fsm.trajectory)  # take off from there
        mission.fsm.command(Command.TAKEOFF, 0.0, mission.x0[0:3])


def _belief(s, dropped):
    """What the vehicle believes its position is, and whether the sample is fresh.

    The fresh sample, or its last estimate (s[22:25]: the held packet, or during an
    outage x, y dead-reckoned and z from the altimeter, as the outer law saw them).
    """
    fresh = dropped == 0.0
    return (s[0:3] if fresh else s[22:25].copy()), bool(fresh)


def _fsm_tick(mission, t, position, fresh):
    """The mission's commands to the flight-mode machine at ``t``, then its update."""
    from quadsym.sim.fsm import Command, FlightMode

    fsm = mission.fsm
    if not mission.track_started and t >= mission.track_start - 1e-9 and fsm.mode == FlightMode.HOVER:
        fsm.command(Command.TRACK, t, position)
        mission.track_started = True
    if t >= mission.land_at - 1e-9 and fsm.mode in (FlightMode.HOVER, FlightMode.PATH_TRACK):
        fsm.command(Command.SAFE_LAND, t, position)
    fsm.update(t, position, fresh)


def _start_integrator(mission, s, refs):
    """Start the integrator where the PID equals the backstepping law (``quadsym.laws.pid``)."""
    lam = np.array([ax.lam for ax in mission.cfg.design.axes.values()])
    e0 = refs[0, 0:3] - s[0:3]
    s[19:22] = -e0 / lam if mission.controller == "pid" else 0.0
    s[28:31] = previous_reference(refs[0], mission.period)  # no spurious jump on a moving reference
    if mission.c_controller is not None:
        mission.c_controller.reset(s[:STATE_SIZE], refs[0])


def _fly_chunk(mission, s, refs, motors, k, compiled):
    """Fly ``len(refs)`` periods from loop state ``s``: (states, commands, wall time in s)."""
    n = len(refs)
    start = time.perf_counter()
    if mission.c_controller is None:
        states, commands = mission.loop(mission.cfg, s, refs, mission.noise[k:k + n], mission.dropped[k:k + n], motors,
                                    compiled, mission.force[k:k + n])
    else:
        plant = mission.c_controller.run(s[:STATE_SIZE], refs, motors)
        states = np.full((n, LOOP_STATE_SIZE), np.nan)
        states[:, :STATE_SIZE] = plant
        commands = np.full((n, COMMAND_SIZE), np.nan)
    return states, commands, time.perf_counter() - start


class _FlightLog:
    """The rows of a flight as it is flown, and the :class:`SimulationResult` they make."""

    def __init__(self, x0):
        self.t, self.x = [np.zeros(1)], [x0[None, :].copy()]
        self.ref, self.cmd, self.mode, self.integrator = [], [], [], []
        self.wall = 0.0

    def append(self, mode, times, period, states, commands, references):
        """Log periods flown in ``mode``; ``references`` are the machine's at the end of each period."""
        self.t.append(times + period)
        self.x.append(states[:, :STATE_SIZE])
        self.integrator.append(states[:, 19:22])
        self.ref.append(references)
        self.cmd.append(commands)
        self.mode.extend([mode] * len(times))

    def result(self, mission):
        from quadsym.sim.fsm import FlightModeMachine

        first = _reference_rows([FlightModeMachine().setpoint(0.0)])
        first[0, 0:3] = mission.x0[0:3]
        reference = np.vstack([first, *self.ref])
        commands = np.vstack(self.cmd)
        command = np.vstack([commands, commands[-1:]])
        from quadsym.sim.failures import detect_failures

        t, state, mode = np.concatenate(self.t), np.vstack(self.x), [self.mode[0]] + self.mode
        cfg = mission.cfg
        failures = detect_failures(t, state, reference, mode, cfg.tilt_limit, cfg.plant_vehicle.max_rotor_speed,
                                   mission.period)
        return SimulationResult(
            t=t, state=state, reference=reference, command=command,
            mode=mode, track_window=(mission.track_start, min(mission.end, mission.duration)),
            config=cfg, wall_time_s=self.wall, transitions=list(mission.fsm.history),
            integrator=np.vstack(self.integrator), failures=failures,
        )


#: Sizes of the compiled runs a look-ahead is flown in (periods): a few libraries, each compiled once.
_PIECES = (1000, 100, 10)


def _horizon(mission, k):
    """Where a look-ahead from period ``k`` stops: the first chunk start at or after the next event the
    mission knows in advance (the Track and Safe-land commands, the end of the path), or the end."""
    from quadsym.sim.fsm import FlightMode

    fsm, period, step = mission.fsm, mission.period, mission.periods_per_chunk
    events = [mission.land_at]
    if not mission.track_started:
        events.append(mission.track_start)
    if fsm.mode is FlightMode.PATH_TRACK and math.isfinite(fsm.trajectory.duration):
        events.append(fsm.history[-1][0] + fsm.trajectory.duration)
    end = mission.total
    if fsm.mode in (FlightMode.TAKEOFF, FlightMode.LAND_SAFE):
        # these end when the vehicle reaches a height, at a time the mission does not know: look a second
        # ahead at a time, so that little is flown past the switch and flown again
        end = min(end, k + step * int(math.ceil(1.0 / (period * step))))
    for event in events:
        index = int(math.ceil((event - 1e-9) / period))
        if index > k:
            end = min(end, k + step * int(math.ceil((index - k) / step)))
    return max(end, min(k + step, mission.total))


def _prepare(mission, compiled):
    """Load (or build) now the compiled runs the flight will use, so that its wall time is the flight's."""
    prepare = prepare_loop if mission.loop is run_loop else getattr(mission.loop, "prepare", None)
    if prepare is None or mission.c_controller is not None:
        return
    step, total = mission.periods_per_chunk, mission.total
    for size in sorted({p for p in (*_PIECES, step) if p <= total} | ({total % step} - {0})):
        prepare(mission.cfg, size, compiled)


def _fly_ahead(mission, s, refs, motors, k, compiled):
    """Fly ``len(refs)`` periods in pieces of :data:`_PIECES` (and what is left): (states, commands, wall)."""
    n, done, parts, wall = len(refs), 0, [], 0.0
    while done < n:
        size = next((p for p in _PIECES if p <= n - done), n - done)
        states, commands, spent = _fly_chunk(mission, s, refs[done:done + size], motors[done:done + size], k + done,
                                             compiled)
        parts.append((states, commands))
        wall += spent
        s = states[-1]
        done += size
    return np.vstack([p[0] for p in parts]), np.vstack([p[1] for p in parts]), wall


def _setpoints(fsm, times, period):
    """The machine's references and motors at ``times``, and its references one period later (those logged
    with each state): ``fsm.setpoints``, the take-off and landing ramps on arrays (``quadsym.sim.fsm_batch``)."""
    from quadsym.sim.fsm import FlightMode

    n = len(times)
    both = np.concatenate([times, times + period])
    if fsm.mode in (FlightMode.TAKEOFF, FlightMode.LAND_SAFE):  # fsm.setpoints evaluates these one time at a time
        from quadsym.sim.fsm_batch import BatchMachine

        refs, motors = BatchMachine.of(fsm).setpoints(both)
        refs, motors = refs[0], motors[0]
    else:
        refs, motors = fsm.setpoints(both)
    return refs[:n], motors[:n], refs[n:]


def _next_stretch(mission, log, s, k, ticked, compiled, lookahead):
    """The mission's next stretch from period ``k``: tick the machine, take its setpoints, fly, log.

    With ``lookahead`` the compiled loop flies ahead to the next known event as if the machine held its
    mode; the machine is then consulted at every chunk start flown through, and the flight is kept up to
    the first that switches (the same numbers as ticking it chunk by chunk). Returns the loop state after
    the stretch, the periods kept, and whether the machine was already ticked at the next start.
    """
    fsm, period = mission.fsm, mission.period
    if not ticked:
        position, fresh = _belief(s, mission.dropped[k])
        _fsm_tick(mission, k * period, position, fresh)
    starts = [k]
    if lookahead and mission.c_controller is None and fsm.mode.name not in ("IDLE", "LAND_EMERGENCY"):
        starts = list(range(k, _horizon(mission, k), mission.periods_per_chunk))
    times = np.concatenate([j * period + period * np.arange(min(mission.periods_per_chunk, mission.total - j))
                            for j in starts])
    refs, motors, logged = _setpoints(fsm, times, period)
    if k == 0:
        _start_integrator(mission, s, refs)
        log.integrator.append(s[None, 19:22].copy())
    mode = fsm.mode.name
    fly = _fly_chunk if len(starts) == 1 else _fly_ahead
    states, commands, _ = fly(mission, s, refs, motors, k, compiled)
    kept, ticked = len(times), False
    for j in starts[1:]:
        position, fresh = _belief(states[j - k - 1], mission.dropped[j])
        switches = len(fsm.history)
        _fsm_tick(mission, j * period, position, fresh)
        if len(fsm.history) != switches:
            kept, ticked = j - k, True
            break
    log.append(mode, times[:kept], period, states[:kept], commands[:kept], logged[:kept])
    return states[kept - 1].copy(), kept, ticked


def plan_mission(design, scenario="figure8", controller="pid", rate=100.0, duration=None, noise_std=0.0,
                 drop_rate=0.0, seed=0, mixer="exact", motor_lag=True, inner_rate=500.0, chunk=0.1,
                 track_start=TRACK_START, tilt_limit=math.pi / 6, reference_jumps="compensate", backend="python",
                 faults=None, loop=None, start=None):
    """What :func:`simulate` decides before it flies: the options checked, the schedule, the disturbances drawn.

    The parameters are :func:`simulate`'s (``compiled`` and ``lookahead`` aside). A batch of flights
    (``quadsym.campaign.batch``) flies the missions this plans, with the same disturbances.

    Returns
    -------
    Mission
        ``cfg`` (the loop), ``fsm`` (the flight-mode machine, after the Take-off command), ``total``
        (outer periods), ``period`` (s), ``periods_per_chunk``, ``track_start``, ``land_at``, ``end``
        and ``duration`` (s), ``noise`` (total, 6), ``dropped`` (total,), ``force`` (total, 3), ``x0``
        (16,) and ``loop`` (the runner of the compiled chunks).
    """
    loop_options = dict(inner_rate=inner_rate, mixer=mixer, motor_lag=motor_lag, tilt_limit=tilt_limit,
                        reference_jumps=reference_jumps, faults=faults)
    mission = _set_up(design, scenario, controller, rate, duration, noise_std, drop_rate, seed, loop_options, chunk,
                      track_start, backend)
    _place(mission, loop, start)
    return mission


def simulate(design, scenario="figure8", controller="pid", rate=100.0, duration=None, noise_std=0.0,
             drop_rate=0.0, seed=0, mixer="exact", motor_lag=True, inner_rate=500.0, compiled=True,
             chunk=0.1, track_start=TRACK_START, tilt_limit=math.pi / 6, reference_jumps="compensate",
             backend="python", faults=None, loop=None, start=None, lookahead=True):
    """Fly a scenario as in the paper, from the ground, driven by the flight-mode machine.

    Parameters
    ----------
    design : Design
        The vehicle and the per-axis design flown.
    scenario : str
        One of :data:`quadsym.trajectories.SCENARIOS`.
    controller : {"pid", "backstepping"}
    rate : float
        Outer controller rate (Hz).
    duration : float, optional
        Simulated time (s). Default: the track start + the path + 7 s (the
        vehicle hovers 3 s after the path, then lands).
    noise_std : float
        Standard deviation of the position measurement noise (m); the
        velocity noise is that divided by the outer period times sqrt(2)
        would be for a finite difference, here ``noise_std * rate / 10`` (m/s).
    drop_rate : float
        Probability that a position packet is lost (0 <= p < 1).
    seed : int
        Seed of the noise and packet-loss draws.
    mixer : {"exact", "linear"}
        Rotor mixer (see :class:`quadsym.closed_loop.LoopConfig`).
    motor_lag : bool
        Simulate the motors' first-order lag.
    inner_rate : float
        Plant and attitude-loop rate (Hz).
    tilt_limit : float or None
        Largest commanded roll and pitch (rad).
    reference_jumps : {"compensate", "ignore"}
        How the PID's integrator meets a reference jump.
    compiled : bool
        Run compiled C when a compiler is available.
    chunk : float
        Interval at which the flight-mode machine is consulted (s).
    track_start : float
        When the Track command is sent (s).
    backend : {"python", "c"}
        "python": the CasADi loop (compiled when possible). "c": the exported C
        controller and vehicle model (``quadsym.c_backend``), as firmware would run
        it; it has no noise, packet-loss or fault model and logs no integrator.
    faults : Faults, optional
        Mass error, weak rotor, gust, position outage (``quadsym.faults``).
        During an outage the flight-mode machine gets no fresh position: it
        hovers where it believes it is after its ``position_timeout``, then
        lands (``quadsym.fsm``). Default none.
    loop : callable, optional
        Flies the compiled chunks in place of :func:`quadsym.sim.run_loop.run_loop`,
        with its signature (``quadsym.campaign.loop.CampaignLoop``: the plant's
        constants as run-time inputs); its method ``prepare(cfg, periods,
        compiled)``, if it has one, is called before the flight, as
        :func:`quadsym.sim.run_loop.prepare_loop` is for ``run_loop``. Default ``run_loop``.
    start : tuple of 3 float, optional
        Where the vehicle stands at t = 0: x, y (m) on the ground, and its
        yaw (rad). Default (0, 0, 0).
    lookahead : bool
        Fly ahead in long compiled runs to the next event the mission knows
        in advance (Track, Safe land, end of the path), as if the flight-mode
        machine held its mode, then consult it at every chunk start flown
        through and keep the flight up to the first that switches: the same
        numbers as consulting it before every chunk (False), several times
        faster (python backend; the C backend always consults it first).

    Returns
    -------
    SimulationResult
        The flight, sampled at the outer rate.
    """
    loop_options = dict(inner_rate=inner_rate, mixer=mixer, motor_lag=motor_lag, tilt_limit=tilt_limit,
                        reference_jumps=reference_jumps, faults=faults)
    mission = _set_up(design, scenario, controller, rate, duration, noise_std, drop_rate, seed, loop_options, chunk,
                      track_start, backend)
    _place(mission, loop, start)  # plan_mission's two steps
    _prepare(mission, compiled)
    start = time.perf_counter()
    log = _FlightLog(mission.x0)
    s = initial_loop_state(mission.cfg, mission.x0, np.zeros(3))
    k, ticked = 0, False
    with bar(round(mission.duration, 2), f"simulating {scenario}", unit="s") as progress:
        while k < mission.total:
            s, kept, ticked = _next_stretch(mission, log, s, k, ticked, compiled, lookahead)
            k += kept
            progress.update(round(kept * mission.period, 2))
    log.wall = time.perf_counter() - start
    return log.result(mission)


def _parameters_without(doc, names):
    """The numpydoc ``Parameters`` section of ``doc`` without the entries named in ``names``."""
    head, _, rest = doc.partition("    Parameters\n    ----------\n")
    section, sep, tail = rest.partition("\n    Returns\n")
    entries, kept = [], []
    for line in section.splitlines():
        if line.startswith("    ") and not line.startswith("     ") and line.strip():
            entries.append([line])
        elif entries:
            entries[-1].append(line)
    for entry in entries:
        if entry[0].split(":")[0].strip() not in names:
            kept.extend(entry)
    return "    Parameters\n    ----------\n" + "\n".join(kept) + "\n"


# plan_mission takes simulate's parameters (compiled and lookahead aside): documented once, in simulate
plan_mission.__doc__ = plan_mission.__doc__.replace(
    "    Returns\n", _parameters_without(simulate.__doc__, ("compiled", "lookahead")) + "\n    Returns\n", 1)
