"""Flights of one scenario and design flown together: one compiled call per chunk for the whole batch.

:func:`fly_missions` takes B missions planned by
``quadsym.missions.mission.plan_mission`` (each its own plant, faults, noise,
packet loss, wind and start) and flies them side by side: at every chunk start
the flight-mode machines of the batch (``quadsym.sim.fsm_batch``) take the
mission's commands and update, each flight in its own mode, then one call of
the campaign's compiled K-period loop mapped over the batch
(``quadsym.campaign.loop.batch_run``) flies the chunk of every flight. Each
flight's numbers are those of ``simulate()`` with the same plan
(``tests/test_batch.py``); only what the metrics and the failure
classification read is logged (position, velocity, roll, pitch, rotor speeds,
whether the state is finite, the reference position and velocity, and the mode).
"""

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.sim.fsm import FlightMode

__all__ = ["LOG_BYTES_PER_PERIOD", "fly_missions"]

#: Bytes a batch holds per flight and outer period: its log (19 floats and a mode) and its disturbances
#: (noise 6, dropped 1, force 3): the batch size's memory bound is from it.
LOG_BYTES_PER_PERIOD = 8 * (19 + 10) + 1

_NAMES = np.array([mode.name for mode in FlightMode])

# columns of the log: the plant state's first 8 (position, velocity, roll, pitch), finite, reference position
# and velocity, rotor speeds (the failure catalogue, quadsym.sim.failures, reads the last two)
_STATE, _FINITE, _REFERENCE, _ROTORS = slice(0, 8), 8, slice(9, 15), slice(15, 19)


def _check(missions):
    from quadsym.campaign.loop import CampaignLoop, same_controller

    first = missions[0]
    for m in missions:
        if not isinstance(m.loop, CampaignLoop) or m.c_controller is not None:
            raise ParameterError("missions", "a mission without quadsym.campaign.loop.CampaignLoop",
                                 "missions planned with loop=CampaignLoop(...)")
        same = (m.total, m.periods_per_chunk, m.period, m.track_start, m.land_at, m.end, m.duration,
                m.controller, m.fsm.config, m.fsm.trajectory.__class__, m.fsm.trajectory.duration)
        if same != (first.total, first.periods_per_chunk, first.period, first.track_start, first.land_at,
                    first.end, first.duration, first.controller, first.fsm.config, first.fsm.trajectory.__class__,
                    first.fsm.trajectory.duration) or not same_controller(m.cfg, first.cfg):
            raise ParameterError("missions", "missions of different scenarios, designs or schedules",
                                 "missions of one scenario, design, law and schedule")


def _by_chunk(arrays, step):
    """Per-flight arrays (total, ...) as one (chunks, B, step, ...) array: each chunk's inputs contiguous."""
    total = len(arrays[0])
    chunks = -(-total // step)
    out = np.zeros((chunks, len(arrays), step, *arrays[0].shape[1:]))
    for b, a in enumerate(arrays):
        flat = out[:, b].reshape(chunks * step, *a.shape[1:])
        flat[:total] = a
        out[:, b] = flat.reshape(chunks, step, *a.shape[1:])
    return out


def _start_integrators(first, s, refs):
    """Every flight's integrator where the PID equals the backstepping law (``simulate()``'s start)."""
    from quadsym.sim.run_loop import previous_reference

    lam = np.array([ax.lam for ax in first.cfg.design.axes.values()])
    for b in range(len(s)):
        e0 = refs[b, 0, 0:3] - s[b, 0:3]
        s[b, 19:22] = -e0 / lam if first.controller == "pid" else 0.0
        s[b, 28:31] = previous_reference(refs[b, 0], first.period)


def _result(mission, t, log, modes, history):
    """The SimulationResult of one flight from its log: the columns the metrics read, the rest 0 (or NaN
    on the rows whose state was not finite)."""
    from quadsym.missions.mission import SimulationResult

    rows = len(log)
    state = np.zeros((rows, 16))
    state[~(log[:, _FINITE] > 0)] = np.nan
    state[:, 0:8] = log[:, _STATE]
    state[:, 12:16] = log[:, _ROTORS]
    reference = np.zeros((rows, 9))
    reference[:, 0:6] = log[:, _REFERENCE]
    return SimulationResult(t=t, state=state, reference=reference, command=None, mode=_NAMES[modes],
                            track_window=(mission.track_start, min(mission.end, mission.duration)),
                            config=mission.cfg, wall_time_s=0.0, transitions=list(history))


def _sample_times(mission):
    """The times of a flight's samples, as ``simulate()`` logs them (chunk by chunk)."""
    step = mission.periods_per_chunk
    return np.concatenate([np.zeros(1)] + [_times(mission, k, min(step, mission.total - k)) + mission.period
                                           for k in range(0, mission.total, step)])


def _times(mission, k, n):
    """The chunk's period starts, as ``simulate()`` computes them."""
    return k * mission.period + mission.period * np.arange(n)


def fly_missions(missions, compiled=True):
    """Fly planned missions together, each as ``simulate()`` flies it alone.

    Parameters
    ----------
    missions : sequence of Mission
        From ``quadsym.missions.mission.plan_mission`` with ``loop=CampaignLoop(...)``: one scenario,
        design, law and schedule; each its own plant, faults, disturbances and start.
    compiled : bool
        Compile to C (cached on disk) when a compiler is available.

    Returns
    -------
    list
        Per mission, in order: a ``SimulationResult`` holding what the metrics read (``state`` columns
        0-7 and whether each row was finite; ``reference`` columns 0-2; ``mode`` as a NumPy array of
        names, ``t``, ``transitions``), or None where the flight-mode machine met a position that is not finite (the
        flight ended there: ``simulate()`` refuses it).
    """
    from quadsym.campaign.loop import batch_run, plant_parameter_vector
    from quadsym.sim.buffers import evaluate
    from quadsym.sim.closed_loop import COMMAND_SIZE, LOOP_STATE_SIZE
    from quadsym.sim.fsm_batch import MODES, BatchMachine
    from quadsym.sim.run_loop import initial_loop_state

    missions = list(missions)
    if not missions:
        return []
    _check(missions)
    first, b = missions[0], len(missions)
    total, step, period = first.total, first.periods_per_chunk, first.period
    dropped = _by_chunk([m.dropped for m in missions], step)
    noise = _by_chunk([m.noise for m in missions], step)
    force = _by_chunk([m.force + m.loop.wind for m in missions], step)
    p = np.stack([plant_parameter_vector(m.cfg) for m in missions])
    x0 = np.stack([m.x0 for m in missions])
    s = np.stack([initial_loop_state(m.cfg, m.x0, np.zeros(3)) for m in missions])
    machine = BatchMachine(b, first.fsm.config, first.fsm.trajectory)
    everyone = np.ones(b, bool)
    machine.takeoff(everyone, 0.0, x0[:, 0:3])
    log = np.empty((b, total + 1, 19))
    modes = np.empty((b, total + 1), np.int8)
    log[:, 0, _STATE] = x0[:, _STATE]
    log[:, 0, _FINITE] = np.isfinite(x0).all(axis=1)
    log[:, 0, _REFERENCE] = np.hstack([x0[:, 0:3], np.zeros((b, 3))])  # the IDLE reference: where it stands, at rest
    log[:, 0, _ROTORS] = x0[:, 12:16]
    hover, tracking = MODES.index(FlightMode.HOVER), MODES.index(FlightMode.PATH_TRACK)
    alive, track_started = everyone.copy(), np.zeros(b, bool)
    with np.errstate(all="ignore"):
        for k in range(0, total, step):
            n, t = min(step, total - k), k * period
            c = k // step
            fresh = dropped[c, :, 0] == 0.0
            position = np.where(fresh[:, None], s[:, 0:3], s[:, 22:25])
            alive &= np.isfinite(position).all(axis=1)  # simulate() refuses the position: the flight ends
            if t >= first.track_start - 1e-9:
                asked = alive & ~track_started & (machine.mode == hover)
                machine.track(asked, t, position)
                track_started |= asked
            if t >= first.land_at - 1e-9:
                machine.safe_land(alive & ((machine.mode == hover) | (machine.mode == tracking)), t, position)
            machine.update(alive, t, position, fresh)
            times = _times(first, k, n)
            both, motors = machine.setpoints(np.concatenate([times, times + period]))
            refs, motors = np.ascontiguousarray(both[:, :n]), np.ascontiguousarray(motors[:, :n])
            if k == 0:
                _start_integrators(first, s, refs)
            run = batch_run(first.cfg, n, b, compiled)
            chunk = [a[c] if n == step else a[c, :, :n] for a in (noise, dropped, force)]
            states, _ = evaluate(run, [s, refs, chunk[0], chunk[1], motors, chunk[2], p],
                                 [(b, n, LOOP_STATE_SIZE), (b, n, COMMAND_SIZE)])
            rows = slice(k + 1, k + 1 + n)
            log[:, rows, _STATE] = states[:, :, _STATE]
            log[:, rows, _FINITE] = np.isfinite(states[:, :, 0:16]).all(axis=2)
            log[:, rows, _REFERENCE] = both[:, n:, 0:6]
            log[:, rows, _ROTORS] = states[:, :, 12:16]
            modes[:, rows] = machine.mode[:, None]
            if k == 0:
                modes[:, 0] = machine.mode
            s = states[:, -1].copy()
    t = _sample_times(first)
    return [_result(m, t, log[i], modes[i], machine.history[i]) if alive[i] else None
            for i, m in enumerate(missions)]
