"""Run the closed loop for K outer periods: CasADi ``mapaccum``, compiled whole to C when possible.

:func:`run_loop` iterates the outer-period Function (``quadsym.sim.closed_loop``)
``K`` times, with the numeric buffers passed without copies
(``quadsym.sim.buffers``). Missions driven by the flight-mode machine are in
``quadsym.missions.mission``.
"""

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.sim.closed_loop import COMMAND_SIZE, LOOP_STATE_SIZE, REFERENCE_SIZE, outer_period_function
from quadsym.sim.plant import STATE_SIZE
from quadsym.common.docs import shared_doc
from quadsym.sim.closed_loop import LOOP_DOCS

__all__ = ["run_loop", "initial_loop_state", "previous_reference", "prepare_loop", "cached_run"]

_RUNNERS = {}


_LAST = {}


def cached_run(runners, last, cfg, periods, compiled, key, label, build):
    """A K-period run Function, built (and compiled, when a compiler is there) once per key.

    ``runners`` maps (``key()``, K, compiled) to the Function; ``last`` remembers the last config object per
    (K, compiled), so a caller flying one config over and over does not hash its design again.

    Parameters
    ----------
    runners, last : dict
        The caches (a room's own; emptied past 64 entries).
    cfg : LoopConfig
        The loop.
    periods : int
        K, the number of outer periods.
    compiled : bool
        Compile to C (cached on disk) when a compiler is available.
    key : callable
        ``key()`` is what the generated code depends on.
    label : str
        Names the compiled library on disk (with ``key()``).
    build : callable
        ``build()`` makes the CasADi Function.

    Returns
    -------
    casadi.Function
        The run.
    """
    hit = last.get((id(cfg), periods, compiled))
    if hit is not None and hit[0] is cfg:  # the same config object as last time: no hashing of the design
        return hit[1]
    k = key()
    entry = (k, periods, compiled)
    if entry not in runners:
        run = None
        if compiled:
            from quadsym.sim.compile import CompileError, compile_by_key, compiler_available

            if compiler_available():
                try:  # a library compiled before for this key is loaded without building the graph
                    run = compile_by_key(f"{label} {k!r} {periods}", build)
                except CompileError:
                    pass  # fall back to CasADi's virtual machine: slower, same numbers
        run = build() if run is None else run
        if len(runners) > 64:
            runners.clear()
        runners[entry] = run
    if len(last) > 64:
        last.clear()
    last[(id(cfg), periods, compiled)] = (cfg, runners[entry])
    return runners[entry]


def _runner(cfg, periods, compiled):
    """The K-period run Function of ``cfg`` (built once per (cfg, K, compiled))."""
    # the whole K-period loop is generated and compiled (a C loop calling the period function):
    # about 25 % faster than CasADi's mapaccum calling a compiled period function K times
    return cached_run(_RUNNERS, _LAST, cfg, periods, compiled, lambda: cfg._key(), "run_loop",
                      lambda: outer_period_function(cfg).mapaccum("quadsym_run", periods, 1))


def prepare_loop(cfg, periods, compiled=True):
    """Load (or build and compile) the ``periods``-period run of ``cfg`` now, so that flying it later
    spends no time on it.

    Parameters
    ----------
    cfg : LoopConfig
        The loop: design, law, rates, limits.
    periods : int
        The number of outer periods of the run (>= 1).
    compiled : bool
        Compile to C (cached) when a compiler is available.
    """
    _runner(cfg, int(periods), compiled)


@shared_doc(**LOOP_DOCS)
def initial_loop_state(cfg, plant_state, integrator):
    """Loop state s from a plant state (16) and the outer integrator (3).

    The last measurement is the truth and the previous reference is the
    vehicle's position (the first reference sample is then not a jump only
    if it starts there: set ``s[28:31]`` to :func:`previous_reference` of the
    first reference otherwise).

    {{Parameters: cfg}}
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


def previous_reference(reference, period):
    """Where a smooth reference was one period before its first sample: the loop state's ``s[28:31]``.

    xi_d(-T) = xi_d(0) - T xi_dot_d(0) + T^2/2 xi_ddot_d(0) to O(T^3): with it the first period sees no
    reference jump (taking xi_d(0) itself would make a moving reference jump by -T xi_dot_d(0)).

    Parameters
    ----------
    reference : (9,) array
        xi_d (m), xi_dot_d (m/s), xi_ddot_d (m/s^2) of the first sample.
    period : float
        Outer period T (s).

    Returns
    -------
    numpy.ndarray
        The previous reference position (3, m).
    """
    reference = np.asarray(reference, dtype=float)
    return reference[0:3] - period * reference[3:6] + period**2 / 2 * reference[6:9]


@shared_doc(**LOOP_DOCS)
def run_loop(cfg, s0, references, noise=None, dropped=None, motors_on=None, compiled=True, force=None):
    """Iterate the closed loop for ``K = len(references)`` outer periods.

    {{Parameters: cfg}}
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
    from quadsym.sim.buffers import evaluate

    run = _runner(cfg, k, compiled)
    states, commands = evaluate(run, [s0, references, noise, dropped, motors_on, force],
                                [(k, LOOP_STATE_SIZE), (k, COMMAND_SIZE)])
    return states, commands


