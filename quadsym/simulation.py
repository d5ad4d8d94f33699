"""Run the closed loop: fixed-mode runs with ``mapaccum``, and FSM-driven missions.

:func:`run_loop` iterates the outer-period Function (``quadsym.closed_loop``)
``K`` times with CasADi's ``mapaccum``, compiled to C when a compiler is
present, with the numeric buffers passed without copies. :func:`simulate`
flies a scenario the way the paper did: IDLE on the ground, take-off, hover
at (0, 0, 0.75), PATH_TRACK from t = 10 s, then hover and land, with the
flight-mode machine (``quadsym.fsm``) deciding between chunks of 0.1 s.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .closed_loop import COMMAND_SIZE, LOOP_STATE_SIZE, REFERENCE_SIZE, LoopConfig, outer_period_function
from .errors import ParameterError
from .plant import STATE_SIZE, hover_state

__all__ = ["TRACK_START", "run_loop", "initial_loop_state", "SimulationResult", "simulate"]

#: Time at which PATH_TRACK starts in a mission (s): "the flight time is exactly 10 s" (Sec. 8.1).
TRACK_START = 10.0

_RUNNERS = {}


def _runner(cfg, periods, compiled):
    """The K-period run Function of ``cfg`` (built once per (cfg, K, compiled))."""
    key = (cfg, periods, compiled)
    if key not in _RUNNERS:
        # the whole K-period loop is generated and compiled (a C loop calling the period function):
        # about 25 % faster than CasADi's mapaccum calling a compiled period function K times
        run = outer_period_function(cfg).mapaccum("quadsym_run", periods, 1)
        if compiled:
            from .compile import CompileError, compile_function, compiler_available

            if compiler_available():
                try:
                    run = compile_function(run)
                except CompileError:
                    pass  # fall back to CasADi's virtual machine: slower, same numbers
        if len(_RUNNERS) > 64:
            _RUNNERS.clear()
        _RUNNERS[key] = run
    return _RUNNERS[key]


def initial_loop_state(cfg, plant_state, integrator):
    """Loop state s from a plant state (16) and the outer integrator (3).

    The last measurement is the truth and the previous reference is the
    vehicle's position (the first reference sample is then not a jump only
    if it starts there: set ``s[28:31]`` to the first reference otherwise).

    Parameters
    ----------
    cfg : LoopConfig
        The loop: design, law, rates, limits.
    plant_state : (16,) array
        Position (m), velocity (m/s), Euler angles (rad), body rates (rad/s), rotor speeds (rad/s).
    integrator : (3,) array
        The outer integrator: rho (m) or sigma (m s).

    Returns
    -------
    numpy.ndarray
        The loop state (31).
    """
    s = np.zeros(LOOP_STATE_SIZE)
    s[:STATE_SIZE] = plant_state
    s[19:22] = integrator
    s[22:28] = plant_state[:6]
    s[28:31] = plant_state[:3]
    return s


def run_loop(cfg, s0, references, noise=None, dropped=None, motors_on=None, compiled=True, force=None):
    """Iterate the closed loop for ``K = len(references)`` outer periods.

    Parameters
    ----------
    cfg : LoopConfig
        The loop: design, law, rates, limits.
    s0 : (31,) array
        Loop state at the start (see :func:`initial_loop_state`).
    references : (K, 9) array
        xi_d, xi_dot_d, xi_ddot_d at the start of each period (m, m/s, m/s^2).
    noise : (K, 6) array, optional
        Measurement noise added to position and velocity (m, m/s). Default 0.
    dropped : (K,) array of 0/1/2, optional
        1 where the period's position packet is lost (the last one is reused),
        2 where the position link is down (altitude and velocity from the
        vehicle's own sensors, x and y dead-reckoned). Default 0.
    motors_on : (K,) array of 0/1, optional
        Default 1.
    compiled : bool
        Compile to C (cached) when a compiler is available.
    force : (K, 3) array, optional
        External force on the body during each period (N, Earth frame). Default 0.

    Returns
    -------
    states : (K, 31) array
        Loop state at the end of each period.
    commands : (K, 5) array
        Commands held during each period (phi_d, theta_d, psi_d, mu_d, w_d_dot).
    """
    references = np.ascontiguousarray(references, dtype=float)
    k = len(references)
    if references.shape != (k, REFERENCE_SIZE) or k < 1:
        raise ParameterError("references", references.shape, f"a (K, {REFERENCE_SIZE}) array with K >= 1")
    noise = np.zeros((k, 6)) if noise is None else np.ascontiguousarray(noise, dtype=float)
    dropped = np.zeros(k) if dropped is None else np.ascontiguousarray(dropped, dtype=float)
    motors_on = np.ones(k) if motors_on is None else np.ascontiguousarray(motors_on, dtype=float)
    force = np.zeros((k, 3)) if force is None else np.ascontiguousarray(force, dtype=float)
    from .buffers import evaluate

    run = _runner(cfg, k, compiled)
    states, commands = evaluate(run, [s0, references, noise, dropped, motors_on, force],
                                [(k, LOOP_STATE_SIZE), (k, COMMAND_SIZE)])
    return states, commands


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
        Time spent simulating (s).
    transitions : list
        The flight-mode machine's history.
    integrator : (n, 3) array
        The outer law's integrator (rho or sigma) at each sample.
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


def simulate(design, scenario="figure8", controller="pid", rate=100.0, duration=None, noise_std=0.0,
             drop_rate=0.0, seed=0, mixer="exact", motor_lag=True, inner_rate=500.0, compiled=True,
             chunk=0.1, track_start=TRACK_START, tilt_limit=math.pi / 6, reference_jumps="compensate",
             backend="python", faults=None):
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

    Returns
    -------
    SimulationResult
        The flight, sampled at the outer rate.
    """
    from .fsm import Command, FlightMode, FlightModeMachine
    from .params import _positive
    from .trajectories import scenario_trajectory

    from numbers import Integral, Real

    cfg = LoopConfig(design, controller, rate, inner_rate, mixer, motor_lag, tilt_limit, reference_jumps, faults)
    for name, value, unit in (("noise_std", noise_std, "m"), ("drop_rate", drop_rate, "-")):
        if isinstance(value, bool) or not isinstance(value, Real):
            raise ParameterError(name, value, f"a number ({unit})")
    if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
        raise ParameterError("seed", seed, "an integer >= 0")
    if backend not in ("python", "c"):
        raise ParameterError("backend", backend, "'python' or 'c'")
    if backend == "c" and (noise_std > 0 or drop_rate > 0 or cfg.faults.any):
        raise ParameterError("backend", backend, "'python' when noise, packet loss or faults are simulated")
    c_controller = None
    if backend == "c":
        from .c_backend import CController

        c_controller = CController(cfg)
    trajectory = scenario_trajectory(scenario)
    path = trajectory.duration if math.isfinite(trajectory.duration) else 10.0
    land_at = track_start + path + 3.0  # hover 3 s after the path, then land (Fig. 7)
    if duration is None:
        duration = land_at + 4.0
    duration = _positive("duration", duration, "s")
    if duration * rate > 1e7:  # ten million samples: beyond that only memory runs out
        raise ParameterError("duration", duration, f"at most {1e7 / rate:g} s at {rate:g} Hz")
    if not (0.0 <= drop_rate < 1.0) or not math.isfinite(drop_rate):
        raise ParameterError("drop_rate", drop_rate, "a probability in [0, 1)")
    if not (noise_std >= 0.0) or not math.isfinite(noise_std):
        raise ParameterError("noise_std", noise_std, "a finite number >= 0 (m)")
    periods_per_chunk = max(1, int(round(_positive("chunk", chunk, "s") * rate)))
    total = int(math.ceil(duration * rate))
    rng = np.random.default_rng(seed)
    noise = np.zeros((total, 6))
    if noise_std > 0:
        noise[:, 0:3] = rng.normal(scale=noise_std, size=(total, 3))
        noise[:, 3:6] = rng.normal(scale=noise_std * rate / 10.0, size=(total, 3))
    dropped = (rng.random(total) < drop_rate).astype(float)
    period_starts = np.arange(total) / rate
    dropped[cfg.faults.outage(period_starts)] = 2.0
    force = cfg.faults.force(period_starts + 0.5 / rate)  # held over each period, sampled mid-period

    fsm = FlightModeMachine(trajectory=trajectory if scenario != "hover" else scenario_trajectory("hover"))
    v = design.vehicle
    x0 = hover_state(v, (0.0, 0.0, 0.0))
    x0[12:16] = 0.0
    lam = np.array([ax.lam for ax in design.axes.values()])
    s = initial_loop_state(cfg, x0, np.zeros(3))
    fsm.command(Command.TAKEOFF, 0.0, x0[0:3])
    period = 1.0 / rate
    rows_t, rows_x, rows_ref, rows_cmd, rows_mode, rows_int = [0.0], [x0.copy()], [], [], [], []
    track_started = False
    wall = 0.0
    k = 0
    while k < total:
        t = k * period
        fresh = dropped[k] == 0.0
        # what the vehicle believes: the fresh sample, or its last estimate (s[22:25]: the held packet,
        # or during an outage x, y dead-reckoned and z from the altimeter, as the outer law saw them)
        position = s[0:3] if fresh else s[22:25].copy()
        if not track_started and t >= track_start - 1e-9 and fsm.mode == FlightMode.HOVER:
            fsm.command(Command.TRACK, t, position)
            track_started = True
        if t >= land_at - 1e-9 and fsm.mode in (FlightMode.HOVER, FlightMode.PATH_TRACK):
            fsm.command(Command.SAFE_LAND, t, position)
        fsm.update(t, position, bool(fresh))
        n = min(periods_per_chunk, total - k)
        times = t + period * np.arange(n)
        setpoints = [fsm.setpoint(tt) for tt in times]
        refs = _reference_rows(setpoints)
        motors = np.array([1.0 if sp.motors_on else 0.0 for sp in setpoints])
        if k == 0:
            # start the integrator where the PID equals the backstepping law (quadsym.pid)
            e0 = refs[0, 0:3] - s[0:3]
            s[19:22] = -e0 / lam if controller == "pid" else 0.0
            s[28:31] = refs[0, 0:3]
            rows_int.append(s[19:22].copy())
            if c_controller is not None:
                c_controller.reset(s[:STATE_SIZE], refs[0, 0:3])
        start = time.perf_counter()
        if c_controller is None:
            states, commands = run_loop(cfg, s, refs, noise[k:k + n], dropped[k:k + n], motors, compiled,
                                        force[k:k + n])
        else:
            plant = c_controller.run(s[:STATE_SIZE], refs, motors)
            states = np.full((n, LOOP_STATE_SIZE), np.nan)
            states[:, :STATE_SIZE] = plant
            commands = np.full((n, COMMAND_SIZE), np.nan)
        wall += time.perf_counter() - start
        s = states[-1].copy()
        rows_t.extend(times + period)
        rows_x.extend(states[:, :STATE_SIZE])
        rows_int.extend(states[:, 19:22])
        # log the reference at the time of the state logged with it (the end of each period)
        rows_ref.extend(_reference_rows([fsm.setpoint(tt + period) for tt in times]))
        rows_cmd.extend(commands)
        rows_mode.extend([fsm.mode.name] * n)
        k += n
    first = _reference_rows([FlightModeMachine().setpoint(0.0)])
    first[0, 0:3] = x0[0:3]
    reference = np.vstack([first, np.asarray(rows_ref)])
    command = np.vstack([np.asarray(rows_cmd), np.asarray(rows_cmd[-1]).reshape(1, -1)])
    modes = [rows_mode[0]] + rows_mode
    end = track_start + path
    return SimulationResult(
        t=np.asarray(rows_t), state=np.asarray(rows_x), reference=reference, command=command, mode=modes,
        track_window=(track_start, min(end, duration)), config=cfg, wall_time_s=wall,
        transitions=list(fsm.history), integrator=np.asarray(rows_int),
    )
