"""The closed loop with the *plant's* constants as run-time inputs, compiled once for a whole campaign.

:func:`quadsym.sim.closed_loop.outer_period_function` bakes the plant
(the design's vehicle with its :class:`~quadsym.sim.faults.Faults`) into the
generated code, so every drawn vehicle would be a new compilation. Here the
controller is built from the design exactly as there (``outer_update`` and
``inner_update`` of ``quadsym.sim.closed_loop``, numbers baked in: the
controller never changes), and the plant of ``quadsym.sim.plant`` is built
with symbols for its mass, inertia, arm, thrust and drag factors, motor time
constant, largest rotor speed and per-rotor efficiency. One compiled library
then flies every vehicle of a campaign.

:class:`CampaignLoop` has the signature of :func:`quadsym.sim.run_loop.run_loop`
and is given to :func:`quadsym.missions.mission.simulate` as ``loop``: it
reads the plant from the loop config (``cfg.plant_vehicle``,
``cfg.faults.rotor_efficiency``) and adds a steady wind force. It flies what
the baked loop flies, to rounding (``tests/test_campaign.py``).
"""

import math
from types import SimpleNamespace

import numpy as np

from quadsym.sim.closed_loop import COMMAND_SIZE, LOOP_STATE_SIZE, REFERENCE_SIZE
from quadsym.sim.plant import STATE_SIZE, rk4_with_ground
from quadsym.sim.run_loop import cached_run

__all__ = ["PLANT_PARAMETERS", "plant_parameter_vector", "CampaignLoop", "batch_run", "same_controller"]

#: The plant constants that are run-time inputs, in the order of the parameter vector.
PLANT_PARAMETERS = ("mass", "inertia_x", "inertia_y", "inertia_z", "arm_length", "thrust_factor", "drag_factor",
                    "motor_time_constant", "max_rotor_speed", "lift_1", "lift_2", "lift_3", "lift_4")

_FUNCTIONS = {}
_RUNNERS = {}
_LAST = {}
_MAPS = {}


def plant_parameter_vector(cfg):
    """The plant constants of ``cfg`` (its design's vehicle with its faults) as the parameter vector.

    Parameters
    ----------
    cfg : LoopConfig
        The loop; its ``plant_vehicle`` and ``faults.rotor_efficiency`` are read.

    Returns
    -------
    numpy.ndarray
        :data:`PLANT_PARAMETERS`: mass (kg), inertia (kg m^2, 3), arm (m), thrust
        factor (N s^2), drag factor (N m s^2), motor time constant (s), largest
        rotor speed (rad/s), and the square roots of the rotor efficiencies (-, 4).
    """
    v = cfg.plant_vehicle
    lift = [math.sqrt(e) for e in cfg.faults.rotor_efficiency]
    return np.array([v.mass, *v.inertia, v.arm_length, v.thrust_factor, v.drag_factor, v.motor_time_constant,
                     v.max_rotor_speed, *lift], dtype=float)


def _controller_key(cfg):
    """What the generated code depends on: everything of the config but the plant."""
    lagged = cfg.motor_lag and cfg.design.vehicle.motor_time_constant > 0
    return (cfg.design, cfg.controller, cfg.rate, cfg.inner_rate, cfg.mixer, lagged, cfg.tilt_limit,
            cfg.reference_jumps)


def _parametric_plant_step(dt, gravity, lagged):
    """RK4 step ``(x, omega_cmd, force, p) -> x_next`` of ``quadsym.sim.plant`` with the plant's constants ``p``."""
    import casadi as ca

    from quadsym.laws.backend import casadi_ops
    from quadsym.sim.plant import plant_rhs

    ops = casadi_ops()
    x = ca.SX.sym("x", STATE_SIZE)
    cmd = ca.SX.sym("omega_cmd", 4)
    force = ca.SX.sym("force", 3)
    p = ca.SX.sym("p", len(PLANT_PARAMETERS))
    vehicle = SimpleNamespace(mass=p[0], inertia=(p[1], p[2], p[3]), arm_length=p[4], thrust_factor=p[5],
                              drag_factor=p[6], gravity=gravity)
    tau_m, max_speed, lift = p[7], p[8], p[9:13]
    target = ca.fmin(ca.fmax(cmd, 0), max_speed)

    def f(state):
        rigid = plant_rhs(ops, state[0:12], state[12:16] * lift, vehicle, force)
        omega_dot = (target - state[12:16]) / tau_m if lagged else ca.SX.zeros(4)
        return ca.vertcat(rigid, omega_dot)

    x0 = x if lagged else ca.vertcat(x[0:12], target)
    x1 = rk4_with_ground(f, x0, dt)
    return ca.Function("quadsym_campaign_plant_step", [x, cmd, force, p], [x1], {"cse": True})


def _period_function(cfg):
    """One outer period ``(s, ref, noise, dropped, motors_on, force, p) -> (s_next, command)``.

    As ``quadsym.sim.closed_loop.outer_period_function``, with the position-outage
    branch always present (it acts only where ``dropped`` is 2) and the force always applied.
    """
    key = _controller_key(cfg)
    if key in _FUNCTIONS:
        return _FUNCTIONS[key]
    import casadi as ca

    from quadsym.sim.closed_loop import inner_update, outer_update, period_measurement, period_symbols

    s, ref, noise, dropped, motors_on, force = period_symbols()
    p = ca.SX.sym("p", len(PLANT_PARAMETERS))
    x, att, integ, previous_ref, measured = period_measurement(s, noise, dropped, 1.0 / cfg.rate, True)
    cmd, integ_next, _, flown = outer_update(cfg, measured, ref, integ, previous_ref, active=motors_on)
    step = _parametric_plant_step(1.0 / cfg.inner_rate, cfg.design.vehicle.gravity, key[5])
    for _ in range(cfg.inner_steps):
        omega_cmd, att = inner_update(cfg, x, att, cmd, active=motors_on)
        x = step(x, motors_on * omega_cmd, force, p)
    s_next = ca.vertcat(x, att, integ_next, measured, flown["reference"])
    fn = ca.Function("quadsym_campaign_period", [s, ref, noise, dropped, motors_on, force, p], [s_next, cmd],
                     ["s", "ref", "noise", "dropped", "motors_on", "force", "p"], ["s_next", "command"],
                     {"cse": True})
    _FUNCTIONS[key] = fn
    return fn


def _runner(cfg, periods, compiled):
    """The K-period run ``(s0, refs, noise, dropped, motors, force, p)`` of ``cfg``'s controller, built once."""
    def build():
        import casadi as ca

        period = _period_function(cfg)
        s = ca.MX.sym("s", LOOP_STATE_SIZE)
        refs = ca.MX.sym("refs", REFERENCE_SIZE, periods)
        noise = ca.MX.sym("noise", 6, periods)
        dropped = ca.MX.sym("dropped", 1, periods)
        motors = ca.MX.sym("motors", 1, periods)
        force = ca.MX.sym("force", 3, periods)
        p = ca.MX.sym("p", len(PLANT_PARAMETERS))
        acc = period.mapaccum("quadsym_campaign_acc", periods, 1)
        states, commands = acc(s, refs, noise, dropped, motors, force, ca.repmat(p, 1, periods))
        return ca.Function(f"quadsym_campaign_run{periods}", [s, refs, noise, dropped, motors, force, p],
                           [states, commands])

    return cached_run(_RUNNERS, _LAST, cfg, periods, compiled, lambda: _controller_key(cfg), "campaign", build)


def same_controller(a, b):
    """Whether the loop configs ``a`` and ``b`` fly the same compiled controller (their plants may differ).

    Parameters
    ----------
    a, b : LoopConfig
        Two loops.

    Returns
    -------
    bool
        True when one compiled run of :class:`CampaignLoop` flies both.
    """
    return a is b or _controller_key(a) == _controller_key(b)


def batch_run(cfg, periods, flights, compiled=True):
    """The ``periods``-period run of ``cfg``'s controller mapped over ``flights`` flights: one call flies them all.

    The K-period run of :class:`CampaignLoop` (compiled once, cached on disk) is called once per flight
    inside CasADi's ``map``, so each flight has the numbers it has when flown alone.

    Parameters
    ----------
    cfg : LoopConfig
        The loop (its controller; the plants are inputs).
    periods : int
        K, outer periods of the run (>= 1).
    flights : int
        B, flights flown together (>= 1).
    compiled : bool
        Compile to C (cached on disk) when a compiler is available.

    Returns
    -------
    casadi.Function
        ``(s0, refs, noise, dropped, motors, force, p) -> (states, commands)``, each input and output of
        the run with its B flights side by side: (31, B), (9, K B), (6, K B), (1, K B), (1, K B),
        (3, K B), (13, B) -> (31, K B), (5, K B); as C-ordered NumPy arrays (B, 31), (B, K, 9) and so on.
    """
    run = _runner(cfg, int(periods), compiled)
    key = (id(run), int(flights))
    hit = _MAPS.get(key)
    if hit is None or hit[0] is not run:
        if len(_MAPS) > 64:
            _MAPS.clear()
        hit = _MAPS[key] = (run, run.map(int(flights)))
    return hit[1]


class CampaignLoop:
    """:func:`quadsym.sim.run_loop.run_loop` with the plant's constants as inputs, plus a steady wind.

    Parameters
    ----------
    wind : tuple of 3 float, optional
        A steady force on the body added to every period's force (N, Earth frame). Default none.
    """

    def __init__(self, wind=(0.0, 0.0, 0.0)):
        self.wind = np.asarray(wind, dtype=float).reshape(3)
        self._plant = (None, None)  # (config, its parameter vector): a flight calls with one config

    def prepare(self, cfg, periods, compiled=True):
        """Load (or build and compile) the ``periods``-period run of ``cfg``'s controller now.

        Parameters
        ----------
        cfg : LoopConfig
            The loop.
        periods : int
            Outer periods of the run (>= 1).
        compiled : bool
            Compile to C (cached on disk) when a compiler is available.
        """
        _runner(cfg, int(periods), compiled)

    def __call__(self, cfg, s0, references, noise=None, dropped=None, motors_on=None, compiled=True, force=None):
        """Iterate the closed loop of ``cfg`` for ``len(references)`` outer periods.

        Parameters
        ----------
        cfg : LoopConfig
            The loop; the controller from its design, the plant from its faults.
        s0 : (31,) array
            Loop state at the start.
        references : (K, 9) array
            References at the start of each period (m, m/s, m/s^2).
        noise : (K, 6) array, optional
            Measurement noise (m, m/s). Default 0.
        dropped : (K,) array, optional
            0 arrived, 1 lost, 2 position link down. Default 0.
        motors_on : (K,) array, optional
            Default 1.
        compiled : bool
            Compile to C (cached on disk) when a compiler is available.
        force : (K, 3) array, optional
            External force during each period (N, Earth frame), the wind added. Default 0.

        Returns
        -------
        states : (K, 31) array
            Loop state at the end of each period.
        commands : (K, 5) array
            Commands held during each period.
        """
        from quadsym.sim.buffers import evaluate

        references = np.ascontiguousarray(references, dtype=float)
        k = len(references)
        noise = np.zeros((k, 6)) if noise is None else np.ascontiguousarray(noise, dtype=float)
        dropped = np.zeros(k) if dropped is None else np.ascontiguousarray(dropped, dtype=float)
        motors_on = np.ones(k) if motors_on is None else np.ascontiguousarray(motors_on, dtype=float)
        force = np.zeros((k, 3)) if force is None else np.asarray(force, dtype=float)
        force = np.ascontiguousarray(force + self.wind)
        run = _runner(cfg, k, compiled)
        if self._plant[0] is not cfg:
            self._plant = (cfg, plant_parameter_vector(cfg))
        return evaluate(run, [s0, references, noise, dropped, motors_on, force, self._plant[1]],
                        [(k, LOOP_STATE_SIZE), (k, COMMAND_SIZE)])
