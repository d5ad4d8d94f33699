"""The outer law exactly as simulated and exported, as a stateful object: :class:`Controller`.

One step is the exported ``quadsym_outer`` Function (``quadsym.export.functions``): the law with its
tilt and thrust limits, conditional integration, reference-jump compensation and integrator update.
``dt``, the time since the previous step, is an input of each step: it is the integrator's step (the
rate at this step over the interval just flown) and the jump detector's interval, so any rate and a
varying dt are handled. :class:`quadsym.controller.c_controller.CController` drives the compiled C
export the same way; the two agree bit for bit (tests/test_controller.py).
"""

import math
from numbers import Real

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.controller.types import DT_MAX, Command, Flags, Setpoint, State
from quadsym.common.docs import shared_doc

__all__ = ["Controller", "law_vectors"]

#: Parameters both twins (Python and C) document alike (``quadsym.common.docs``).
TWIN_DOCS = {
    "first": """state : State
    The vehicle now (m, m/s).
setpoint : Setpoint
    The first setpoint (m, rad).""",
    "step": """state : State
    The vehicle now (m, m/s).
setpoint : Setpoint
    The setpoint now (m, m/s, m/s^2, rad).
dt : float
    Time since the previous step (s), in (0, 1]; at the first step after :meth:`reset`, the
    period the loop runs at.
armed : bool, optional
    False holds the integrators (on the ground, motors off). Default True.""",
    "axes": """axes : str
    The axes, e.g. ``"z"`` or ``"xy"``.""",
    "retune": """design : Design
    The new design (same law).
tilt_limit : float, optional
    New tilt limit (rad); default: keep the current one.""",
    "invalid": """ParameterError
    If ``state``, ``setpoint`` or ``dt`` is not valid.""",
    "command": """Command
    Roll, pitch, yaw (rad), thrust (N), vertical acceleration (m/s^2) and the step's flags.""",
}

AXIS_BITS = {"x": 1, "y": 2, "z": 4}


def law_vectors(design, law="pid", tilt_limit=math.pi / 6, reference_jumps="compensate", rate=100.0):
    """The loop configuration and the outer and inner parameter vectors of a design.

    Parameters
    ----------
    design : Design
        The vehicle and the per-axis design.
    law : {"pid", "backstepping"}
        The outer law.
    tilt_limit : float
        Largest roll and pitch command (rad), in (0, pi/2).
    reference_jumps : {"compensate", "ignore"}
        PID only: how the integrator meets a reference jump (``quadsym.sim.closed_loop``).
    rate : float
        Nominal outer rate (Hz), any positive value: only the parameter vector's ``period`` (the C
        export's ``quadsym_outer_step``) comes from it.

    Returns
    -------
    cfg : LoopConfig
        The loop the law is built from (its own rate is irrelevant: dt is a step input).
    outer, inner : numpy.ndarray
        The parameter vectors (``OUTER_LAYOUT``, ``INNER_LAYOUT``, their units).

    Raises
    ------
    ParameterError
        If an argument or a resulting parameter is out of range (the message names it).
    """
    from quadsym.common.checks import positive
    from quadsym.export.functions import (check_parameters, inner_vector, outer_index, outer_vector,
                                          parameter_name)
    from quadsym.sim.closed_loop import LoopConfig

    rate = positive("rate", rate, "Hz")
    if law not in ("pid", "backstepping"):
        raise ParameterError("law", law, "'pid' or 'backstepping'")
    if tilt_limit is None:
        raise ParameterError("tilt_limit", None, "a limit in (0, pi/2) rad (the law as flown has one)")
    cfg = LoopConfig(design, law, tilt_limit=tilt_limit, reference_jumps=reference_jumps)
    outer, inner = np.array(outer_vector(cfg)), np.array(inner_vector(cfg))
    outer[outer_index("period")] = 1.0 / rate
    bad = check_parameters(outer, inner)
    if bad:
        value = np.concatenate([outer, inner])[bad - 1]
        raise ParameterError(parameter_name(bad - 1), float(value), "a valid parameter (see OUTER_RULES)")
    return cfg, outer, inner


def check_dt(dt):
    """dt as a float in (0, DT_MAX] s, else a ParameterError naming ``dt``.

    A real number only: ``float()`` alone would take ``"0.01"`` (a str) and ``True`` (a bool, 1 s).
    """
    if isinstance(dt, (bool, np.bool_)) or not isinstance(dt, (Real, np.floating, np.integer)):
        raise ParameterError("dt", dt, f"a real number of seconds in (0, {DT_MAX:g}], not {type(dt).__name__}")
    try:
        value = float(dt)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError("dt", dt, f"a number of seconds in (0, {DT_MAX:g}]") from None
    if not 0 < value <= DT_MAX:
        raise ParameterError("dt", dt, f"a number of seconds in (0, {DT_MAX:g}]")
    return value


def _axes_mask(axes):
    if not isinstance(axes, str) or not axes or any(a not in AXIS_BITS for a in axes):
        raise ParameterError("axes", axes, "a string of the axes 'x', 'y', 'z' (e.g. 'xy')")
    return sum({AXIS_BITS[a] for a in axes})


class _Twin:
    """What :class:`Controller` and ``CController`` share: arguments, checks, the interface."""

    def _setup(self, design, law, tilt_limit, reference_jumps, rate):
        self.cfg, self._outer, self._inner = law_vectors(design, law, tilt_limit, reference_jumps, rate)
        self.law, self.design, self.rate = law, design, float(rate)
        self.tilt_limit, self.reference_jumps = float(tilt_limit), reference_jumps

    @staticmethod
    def _inputs(state, setpoint):
        if not isinstance(state, State):
            raise ParameterError("state", state, "a quadsym.controller.State")
        if not isinstance(setpoint, Setpoint):
            raise ParameterError("setpoint", setpoint, "a quadsym.controller.Setpoint")
        meas = np.array(state.position + state.velocity)
        ref = np.array(setpoint.position + setpoint.velocity + setpoint.acceleration)
        return meas, ref

    def _retune_vectors(self, design, tilt_limit):
        tilt = self.tilt_limit if tilt_limit is None else tilt_limit
        return law_vectors(design, self.law, tilt, self.reference_jumps, self.rate)

    @property
    def parameters(self):
        """The outer parameter vector in use, by name (the units of ``OUTER_LAYOUT``)."""
        from quadsym.export.functions import OUTER_LAYOUT

        out, k = {}, 0
        for name, size, _ in OUTER_LAYOUT:
            out[name] = tuple(float(v) for v in self._outer[k:k + size]) if size > 1 else float(self._outer[k])
            k += size
        return out


class Controller(_Twin):
    """The outer position law of a design as a stateful controller (the law as simulated and exported).

    Parameters
    ----------
    design : Design
        The vehicle and the per-axis design.
    law : {"pid", "backstepping"}
        The PID (26)-(38) or the backstepping law (11), (17)-(20).
    tilt_limit : float, optional
        Largest roll and pitch command (rad), in (0, pi/2); default pi/6.
    reference_jumps : {"compensate", "ignore"}, optional
        PID only: the integrator's re-initialisation at a reference jump (default) or none.
    rate : float, optional
        Nominal outer rate (Hz), any positive value; it only sets the nominal period of the
        parameter vector. Every step takes its own dt.

    Raises
    ------
    ParameterError
        If an argument is out of range.

    Examples
    --------
    >>> import quadsym
    >>> ctrl = quadsym.Controller(quadsym.preset("crazyflie"), law="pid")
    >>> here = quadsym.State(position=(0, 0, 1), velocity=(0, 0, 0))
    >>> ctrl.reset(here, quadsym.Setpoint(position=(0, 0, 1)))
    >>> cmd = ctrl.step(here, quadsym.Setpoint(position=(0.1, 0, 1)), dt=0.01)
    >>> round(cmd.pitch, 4) > 0  # pitch forward toward +x
    True
    """

    def __init__(self, design, law="pid", tilt_limit=math.pi / 6, reference_jumps="compensate", rate=100.0):
        from quadsym.export.functions import export_functions

        self._setup(design, law, tilt_limit, reference_jumps, rate)
        self._functions = export_functions(self.cfg)
        self._integ = np.zeros(3)
        self._prev_ref = np.zeros(3)
        self._prev_yaw = 0.0
        self._last_meas = np.zeros(6)
        self._last_ref = np.zeros(9)
        self._held = self._safe(Flags.NONE)

    def _safe(self, flags):
        """Level hover at the last yaw (the C export's safe_command)."""
        m, g = self._outer[0], self._outer[1]
        return Command(0.0, 0.0, float(self._prev_yaw), float(m * g), 0.0, Flags(flags))

    def _start(self, k, e):
        if self.law == "pid":
            value = -e / self._outer[2 + k]  # sigma(0) = -e(0)/lambda
            return float(value) if math.isfinite(value) else 0.0
        return 0.0

    @property
    def integrator(self):
        """The outer integrator (3): sigma = int e dt (m s) for the PID, rho = int r dt (m) for backstepping."""
        return tuple(float(v) for v in self._integ)

    @property
    def command(self):
        """The command of the last step (held until the next), a :class:`Command`."""
        return self._held

    @shared_doc(**TWIN_DOCS)
    def reset(self, state, setpoint):
        """Start (or restart) from a state and setpoint (as ``quadsym_reset``).

        The PID's integrator starts at sigma = -e(0)/lambda, so that it equals the backstepping law;
        backstepping's rho at 0. The held command is level hover.

        {{Parameters: first}}
        """
        from quadsym.export.functions import outer_index

        meas, ref = self._inputs(state, setpoint)
        for k in range(3):
            self._integ[k] = self._start(k, ref[k] - meas[k])
        # where a smooth reference was one period before (no spurious jump of -T v), as quadsym_reset()
        period = self._outer[outer_index("period")]
        self._prev_ref = np.array([ref[k] - period * ref[3 + k] + period * period / 2 * ref[6 + k] for k in range(3)])
        self._last_meas = meas.copy()
        self._last_ref = np.concatenate([self._prev_ref, np.zeros(6)])
        self._prev_yaw = setpoint.yaw
        self._held = self._safe(Flags.NONE)

    @shared_doc(**TWIN_DOCS)
    def reset_integrator(self, axes="xyz"):
        """Reset the outer integrator of some axes to its start for the last error (integral action 0).

        {{Parameters: axes}}
        """
        mask = _axes_mask(axes)
        for k in range(3):
            if mask & (1 << k):
                self._integ[k] = self._start(k, self._last_ref[k] - self._last_meas[k])

    @shared_doc(**TWIN_DOCS)
    def step(self, state, setpoint, dt, armed=True):
        """One outer step: the command for ``state`` toward ``setpoint``, ``dt`` after the previous step.

        {{Parameters: step}}

        {{Returns: command}}

        {{Raises: invalid}}
        """
        from quadsym.sim.buffers import evaluate

        meas, ref = self._inputs(state, setpoint)
        dt = check_dt(dt)
        on = 1.0 if armed else 0.0
        cmd, integ_next, status, _ = evaluate(
            self._functions["outer"], [meas, ref, self._integ, self._prev_ref, on, self._outer, dt, setpoint.yaw],
            [(5,), (3,), (1,), (3,)])
        if not (np.all(np.isfinite(cmd)) and np.all(np.isfinite(integ_next))):
            self._held = self._safe(Flags.BAD_OUTPUT)
            return self._held
        self._integ = integ_next
        flags = Flags(int(status[0] + 0.5))
        if not flags & Flags.BAD_SETPOINT:  # outside the envelope the held reference stays the previous one
            self._prev_ref = ref[0:3].copy()
        self._last_meas, self._last_ref = meas, ref
        self._prev_yaw = setpoint.yaw
        self._held = Command(*(float(v) for v in cmd), flags)
        return self._held

    @shared_doc(**TWIN_DOCS)
    def retune(self, design, tilt_limit=None):
        """New gains and limits, checked first, bumpless (the command does not jump).

        The integrator is set so that the new parameters give the last step's command at the last
        step's inputs (``quadsym_bumpless``); an axis whose new integral gain is 0 keeps it.

        {{Parameters: retune}}

        Raises
        ------
        ParameterError
            If the design or limit gives an invalid parameter; the controller is then unchanged.
        """
        from quadsym.sim.buffers import evaluate

        cfg, outer, inner = self._retune_vectors(design, tilt_limit)
        (integ,) = evaluate(self._functions["bumpless"], [self._last_meas, self._last_ref, self._integ, self._outer,
                                                          outer], [(3,)])
        if np.all(np.isfinite(integ)):
            self._integ = integ
        self.cfg, self._outer, self._inner, self.design = cfg, outer, inner, design
        if tilt_limit is not None:
            self.tilt_limit = float(tilt_limit)
