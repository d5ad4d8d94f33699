"""The twin of :class:`quadsym.controller.controller.Controller` on the compiled C export.

Each call goes through ctypes to the export's flight API (``quadsym_outer_step_dt``,
``quadsym_set_params``, ``quadsym_reset``, ...), the functions firmware calls; the export is
generated for the design, compiled once and cached (``quadsym.export.c_backend``).
"""

import ctypes
import math

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.common.docs import shared_doc
from quadsym.controller.controller import TWIN_DOCS, _Twin, _axes_mask, check_dt
from quadsym.controller.types import Command, Flags

__all__ = ["CController"]


class CController(_Twin):
    """The outer law of a design, run by its compiled C export one step at a time.

    Same interface and, in double precision, the same numbers bit for bit as
    :class:`quadsym.Controller`.

    Parameters
    ----------
    design : Design
        The vehicle and the per-axis design whose export is compiled.
    law : {"pid", "backstepping"}
        The outer law exported.
    tilt_limit : float, optional
        Largest roll and pitch command (rad), in (0, pi/2); default pi/6.
    reference_jumps : {"compensate", "ignore"}, optional
        PID only: the integrator's re-initialisation at a reference jump.
    rate : float, optional
        Nominal outer rate (Hz): the parameter vector's period (``quadsym_outer_step``).

    Raises
    ------
    ParameterError
        If an argument is out of range.
    quadsym.sim.compile.CompileError
        If there is no C compiler or the export does not build.
    """

    def __init__(self, design, law="pid", tilt_limit=math.pi / 6, reference_jumps="compensate", rate=100.0):
        from quadsym.export.c_backend import flight_library

        self._setup(design, law, tilt_limit, reference_jumps, rate)
        self._lib = flight_library(self.cfg)
        self._memory = ctypes.create_string_buffer(int(self._lib.quadsym_controller_size()))
        self._ptr = ctypes.cast(self._memory, ctypes.c_void_p)
        pointer, keep = self._params(self._outer, self._inner)
        if self._lib.quadsym_init(self._ptr, pointer) != 0:
            raise ParameterError("design", design, "parameters the C export accepts")
        del keep
        self._held = None

    @staticmethod
    def _params(outer, inner):
        joined = np.ascontiguousarray(np.concatenate([outer, inner]), dtype=float)
        return joined.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), joined

    def _structs(self, state, setpoint):
        lib = self._lib
        s, sp = lib.State(), lib.Setpoint()
        for k in range(3):
            s.position[k], s.velocity[k] = state.position[k], state.velocity[k]
            s.euler[k], s.body_rates[k] = state.euler[k], state.body_rates[k]
            sp.position[k], sp.velocity[k], sp.acceleration[k] = (setpoint.position[k], setpoint.velocity[k],
                                                                  setpoint.acceleration[k])
        sp.yaw = setpoint.yaw
        return s, sp

    @property
    def integrator(self):
        """The outer integrator (3), read from the C memory: sigma (m s, PID) or rho (m, backstepping)."""
        out = (ctypes.c_double * 3)()
        self._lib.quadsym_get_integrator(self._ptr, out)
        return tuple(float(v) for v in out)

    @property
    def command(self):
        """The command of the last step (held until the next), a :class:`Command`; None before any."""
        return self._held

    @property
    def memory(self):
        """The C controller memory (``quadsym_controller_t``), a ctypes buffer: for tests that corrupt it."""
        return self._memory

    @shared_doc(**TWIN_DOCS)
    def reset(self, state, setpoint):
        """``quadsym_reset``: start from a state and setpoint (as :meth:`quadsym.Controller.reset`).

        {{Parameters: first}}
        """
        self._inputs(state, setpoint)
        s, sp = self._structs(state, setpoint)
        self._lib.quadsym_reset(self._ptr, ctypes.byref(s), ctypes.byref(sp))

    @shared_doc(**TWIN_DOCS)
    def reset_integrator(self, axes="xyz"):
        """``quadsym_reset_integrator``: the integrator of some axes to its start for the last error.

        {{Parameters: axes}}
        """
        self._lib.quadsym_reset_integrator(self._ptr, _axes_mask(axes))

    @shared_doc(**TWIN_DOCS)
    def step(self, state, setpoint, dt, armed=True):
        """``quadsym_outer_step_dt``: one outer step (as :meth:`quadsym.Controller.step`).

        {{Parameters: step}}

        {{Returns: command}}

        {{Raises: invalid}}
        """
        self._inputs(state, setpoint)
        dt = check_dt(dt)
        s, sp = self._structs(state, setpoint)
        cmd = self._lib.Command()
        status = self._lib.quadsym_outer_step_dt(self._ptr, ctypes.byref(s), ctypes.byref(sp), dt, 1 if armed else 0,
                                                 ctypes.byref(cmd))
        self._held = Command(cmd.roll, cmd.pitch, cmd.yaw, cmd.thrust, cmd.vertical_accel, Flags(int(status)))
        return self._held

    @shared_doc(**TWIN_DOCS)
    def retune(self, design, tilt_limit=None):
        """``quadsym_set_params``: new gains and limits, checked first, bumpless.

        {{Parameters: retune}}

        Raises
        ------
        ParameterError
            If the design or limit gives an invalid parameter (the C memory is then unchanged).
        """
        cfg, outer, inner = self._retune_vectors(design, tilt_limit)
        pointer, keep = self._params(outer, inner)
        if self._lib.quadsym_set_params(self._ptr, pointer) != 0:
            raise ParameterError("design", design, "parameters quadsym_set_params accepts")
        del keep
        self.cfg, self._outer, self._inner, self.design = cfg, outer, inner, design
        if tilt_limit is not None:
            self.tilt_limit = float(tilt_limit)
