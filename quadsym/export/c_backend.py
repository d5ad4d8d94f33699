"""Run the exported C controller and vehicle model from Python (``quadsym simulate --backend c``).

The export of a :class:`~quadsym.sim.closed_loop.LoopConfig` is generated, compiled
into a shared library (cached by a hash of its sources, next to the other
compiled code) and driven through ctypes: ``quadsym_init``, ``quadsym_reset``
and ``quadsym_sil_run``, the functions a firmware integrator calls.
"""

import ctypes
import hashlib
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from quadsym.sim.cache import load_trusted
from quadsym.sim.compile import CompileError, compiler_available

__all__ = ["CController", "flight_library"]

_LIBRARIES = {}


class _State(ctypes.Structure):
    _fields_ = [("position", ctypes.c_double * 3), ("velocity", ctypes.c_double * 3),
                ("euler", ctypes.c_double * 3), ("body_rates", ctypes.c_double * 3)]


class _Setpoint(ctypes.Structure):
    _fields_ = [("position", ctypes.c_double * 3), ("velocity", ctypes.c_double * 3),
                ("acceleration", ctypes.c_double * 3), ("yaw", ctypes.c_double)]


def _library(cfg, cc="cc"):
    """Build (or reuse) the shared library of ``cfg``'s double-precision export."""
    from quadsym.export.c_export import STRICT_FLAGS, generate_sources, render_sources

    if cfg in _LIBRARIES:
        return _LIBRARIES[cfg]
    if not compiler_available(cc):
        raise CompileError(f"no C compiler {cc!r} on PATH")
    generated, sizes = generate_sources(cfg, "double")
    files = {**generated, **render_sources(cfg, "double", sizes)}
    sources = ("quadsym_generated.c", "quadsym_controller.c", "quadsym_plant.c", "quadsym_sil.c")
    digest = hashlib.sha256("".join(files[k] for k in sorted(files) if k.endswith((".c", ".h"))).encode())

    def build(partial):
        with tempfile.TemporaryDirectory() as tmp:
            for name, text in files.items():
                Path(tmp, name).write_text(text)
            proc = subprocess.run([cc, "-O2", "-fPIC", "-shared", *STRICT_FLAGS, "-o", str(partial),
                                   *(str(Path(tmp, s)) for s in sources), "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            raise CompileError(f"{cc} failed on the export: {proc.stderr.strip()[:2000]}")

    # loaded only if the cache trusts it (this user's, private, hash-checked: quadsym.sim.cache)
    handle = load_trusted(f"quadsym_export_{digest.hexdigest()[:16]}.so", build, lambda lib: ctypes.CDLL(str(lib)))
    handle.quadsym_controller_size.restype = ctypes.c_ulong
    handle.quadsym_init.restype = ctypes.c_int
    handle.quadsym_init.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    handle.quadsym_reset.argtypes = [ctypes.c_void_p, ctypes.POINTER(_State), ctypes.POINTER(_Setpoint)]
    dptr = ctypes.POINTER(ctypes.c_double)
    handle.quadsym_sil_run.restype = ctypes.c_uint32
    handle.quadsym_sil_run.argtypes = [ctypes.c_void_p, dptr, dptr, dptr, ctypes.c_int, dptr]
    _LIBRARIES[cfg] = handle
    return handle


def _pointer(array):
    return array.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


class CController:
    """One instance of the exported controller (its own memory), flying the exported vehicle model.

    Parameters
    ----------
    cfg : LoopConfig
        The loop to export: design, law, rates, limits. Its double-precision
        export is compiled (or loaded from the cache) on construction.

    Attributes
    ----------
    status : int
        Status flags of every :meth:`run` so far, OR-ed together.

    Raises
    ------
    CompileError
        If there is no C compiler, the build fails, or ``quadsym_init``
        rejects the default parameters.
    """

    def __init__(self, cfg):
        self.lib = _library(cfg)
        self.memory = ctypes.create_string_buffer(int(self.lib.quadsym_controller_size()))
        if self.lib.quadsym_init(ctypes.cast(self.memory, ctypes.c_void_p), None) != 0:
            raise CompileError("quadsym_init rejected the exported default parameters")
        self.status = 0

    def reset(self, plant_state, reference_position):
        """quadsym_reset from a plant state (16) and the first reference position (3).

        Parameters
        ----------
        plant_state : sequence of 16 floats
            Plant state: position (m), velocity (m/s), Euler angles (rad),
            body rates (rad/s), rotor speeds (rad/s); the first 12 are used.
        reference_position : sequence of 3 or 9 floats
            First reference position (m), or the whole first reference:
            position (m), velocity (m/s), acceleration (m/s^2).
        """
        state = _State()
        setpoint = _Setpoint()
        for k in range(3):
            state.position[k] = plant_state[k]
            state.velocity[k] = plant_state[3 + k]
            state.euler[k] = plant_state[6 + k]
            state.body_rates[k] = plant_state[9 + k]
            setpoint.position[k] = reference_position[k]
            if len(reference_position) == 9:
                setpoint.velocity[k] = reference_position[3 + k]
                setpoint.acceleration[k] = reference_position[6 + k]
        self.lib.quadsym_reset(ctypes.cast(self.memory, ctypes.c_void_p), ctypes.byref(state), ctypes.byref(setpoint))

    def run(self, plant_state, references, armed):
        """Fly ``len(references)`` periods from ``plant_state``; return the plant states after each (K, 16).

        Parameters
        ----------
        plant_state : array_like of 16 floats
            Plant state to start from (see :meth:`reset`); not modified.
        references : array_like, shape (K, 9)
            Per outer period: reference position (m), velocity (m/s) and
            acceleration (m/s^2).
        armed : array_like of K floats
            Per period, 1 to fly, 0 for motors off (> 0.5 counts as armed).

        Returns
        -------
        numpy.ndarray, shape (K, 16)
            The plant state after each period. The C status flags are OR-ed
            into :attr:`status`.
        """
        x = np.ascontiguousarray(plant_state, dtype=float).copy()
        refs = np.ascontiguousarray(references, dtype=float)
        on = np.ascontiguousarray(armed, dtype=float)
        out = np.empty((len(refs), 16))
        self.status |= int(self.lib.quadsym_sil_run(ctypes.cast(self.memory, ctypes.c_void_p), _pointer(x),
                                                    _pointer(refs), _pointer(on), len(refs), _pointer(out)))
        return out


# ---- issue #12 (additive): the flight-stack API of the export, one step at a time ----

class _Command(ctypes.Structure):
    _fields_ = [("roll", ctypes.c_double), ("pitch", ctypes.c_double), ("yaw", ctypes.c_double),
                ("thrust", ctypes.c_double), ("vertical_accel", ctypes.c_double), ("status", ctypes.c_uint32)]


def flight_library(cfg):
    """The ctypes handle of ``cfg``'s double export with the flight API's signatures declared.

    Parameters
    ----------
    cfg : LoopConfig
        The loop to export (compiled once, then cached like :class:`CController`'s).

    Returns
    -------
    ctypes.CDLL
        ``quadsym_init``, ``quadsym_set_params``, ``quadsym_check_params``, ``quadsym_reset``,
        ``quadsym_reset_integrator``, ``quadsym_get_integrator``, ``quadsym_outer_step_dt``,
        ``quadsym_inner_step``, ``quadsym_initialized`` typed; structs ``State``, ``Setpoint``,
        ``Command`` as attributes.

    Raises
    ------
    CompileError
        If there is no C compiler or the build fails.
    """
    lib = _library(cfg)
    if getattr(lib, "_flight_api", False):
        return lib
    void, dptr = ctypes.c_void_p, ctypes.POINTER(ctypes.c_double)
    lib.quadsym_check_params.restype = ctypes.c_int
    lib.quadsym_check_params.argtypes = [dptr]
    lib.quadsym_set_params.restype = ctypes.c_int
    lib.quadsym_set_params.argtypes = [void, dptr]
    lib.quadsym_init.argtypes = [void, dptr]
    lib.quadsym_initialized.restype = ctypes.c_int
    lib.quadsym_initialized.argtypes = [void]
    lib.quadsym_reset_integrator.argtypes = [void, ctypes.c_uint]
    lib.quadsym_get_integrator.restype = ctypes.c_int
    lib.quadsym_get_integrator.argtypes = [void, dptr]
    lib.quadsym_outer_step_dt.restype = ctypes.c_uint32
    lib.quadsym_outer_step_dt.argtypes = [void, ctypes.POINTER(_State), ctypes.POINTER(_Setpoint), ctypes.c_double,
                                          ctypes.c_int, ctypes.POINTER(_Command)]
    lib.quadsym_outer_step.restype = ctypes.c_uint32
    lib.quadsym_outer_step.argtypes = [void, ctypes.POINTER(_State), ctypes.POINTER(_Setpoint), ctypes.c_int,
                                       ctypes.POINTER(_Command)]
    lib.quadsym_inner_step.restype = ctypes.c_uint32
    lib.quadsym_inner_step.argtypes = [void, ctypes.POINTER(_State), ctypes.POINTER(_Command), ctypes.c_int, dptr]
    lib.State, lib.Setpoint, lib.Command = _State, _Setpoint, _Command
    lib._flight_api = True
    return lib
