"""The exported controller's safety behaviour, driven from Python through ctypes (the C side is tests/c/)."""

import ctypes
import math

import numpy as np
import pytest

from quadsym import preset
from quadsym.export.c_backend import CController, _Setpoint, _State
from quadsym.sim.closed_loop import LoopConfig
from quadsym.export.functions import OUTER_LAYOUT, outer_vector

BAD_STATE, BAD_SETPOINT, TILT_X, TILT_Y, THRUST = 0x100, 0x200, 0x1, 0x2, 0x4


class _Command(ctypes.Structure):
    _fields_ = [("roll", ctypes.c_double), ("pitch", ctypes.c_double), ("yaw", ctypes.c_double),
                ("thrust", ctypes.c_double), ("vertical_accel", ctypes.c_double), ("status", ctypes.c_uint32)]


def _index(name):
    k = 0
    for n, size, _ in OUTER_LAYOUT:
        if n == name:
            return k
        k += size
    raise KeyError(name)


@pytest.fixture(scope="module")
def controller():
    cfg = LoopConfig(preset("ardrone2"), "pid")
    c = CController(cfg)
    c.lib.quadsym_outer_step.restype = ctypes.c_uint32
    c.lib.quadsym_outer_step.argtypes = [ctypes.c_void_p, ctypes.POINTER(_State), ctypes.POINTER(_Setpoint),
                                         ctypes.c_int, ctypes.POINTER(_Command)]
    c.limits = outer_vector(cfg)
    return c


@pytest.fixture(autouse=True)
def fresh(controller):
    """Every test starts from quadsym_reset at hover."""
    state = np.zeros(16)
    state[2] = 0.75
    controller.reset(state, (0.0, 0.0, 0.75))


def _step(c, position=(0, 0, 0.75), velocity=(0, 0, 0), target=(0, 0, 0.75), acceleration=(0, 0, 0)):
    state, setpoint, command = _State(), _Setpoint(), _Command()
    for k in range(3):
        state.position[k], state.velocity[k] = position[k], velocity[k]
        setpoint.position[k], setpoint.acceleration[k] = target[k], acceleration[k]
    status = c.lib.quadsym_outer_step(ctypes.cast(c.memory, ctypes.c_void_p), ctypes.byref(state),
                                      ctypes.byref(setpoint), 1, ctypes.byref(command))
    return status, command


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_state_gives_safe_output(controller, value):
    status, cmd = _step(controller, position=(value, 0, 0.75))
    assert status & BAD_STATE
    assert (cmd.roll, cmd.pitch) == (0.0, 0.0) and math.isfinite(cmd.thrust)


def test_non_finite_setpoint_is_flagged(controller):
    status, cmd = _step(controller, target=(0, math.nan, 0.75))
    assert status & BAD_SETPOINT and all(math.isfinite(v) for v in (cmd.roll, cmd.pitch, cmd.thrust))


@pytest.mark.parametrize("magnitude", [1e-310, 1.0, 1e3, 1e300])
def test_extreme_setpoints_stay_within_limits(controller, magnitude):
    tilt = controller.limits[_index("tilt")]
    low, high = controller.limits[_index("thrust_min")], controller.limits[_index("thrust_max")]
    rng = np.random.default_rng(1)
    for _ in range(50):
        target = rng.normal(size=3) * magnitude
        status, cmd = _step(controller, target=tuple(target), acceleration=tuple(rng.normal(size=3) * magnitude))
        values = (cmd.roll, cmd.pitch, cmd.thrust)
        if all(math.isfinite(v) for v in values) and not status & 0x1000:
            assert abs(cmd.roll) <= tilt * (1 + 1e-12) and abs(cmd.pitch) <= tilt * (1 + 1e-12)
            assert low * (1 - 1e-12) <= cmd.thrust <= high * (1 + 1e-12)
        else:
            assert status & 0x1000  # a non-finite result is never returned unflagged


def test_negative_fz_gives_minimum_thrust(controller):
    # -15 m/s^2: inside the setpoint envelope (20 m/s^2), and m (g + a_z) < 0
    status, cmd = _step(controller, acceleration=(0, 0, -15))
    assert status & THRUST and cmd.thrust == pytest.approx(controller.limits[_index("thrust_min")])


@pytest.mark.parametrize("field, value", [("velocity", (0, 0, -1000)), ("target", (0, 0, -1000)),
                                          ("velocity", (1000, 0, 0)), ("acceleration", (0, 0, -50))])
def test_setpoint_outside_the_envelope_is_flagged_and_not_flown(controller, field, value):
    kwargs = {field: value}
    if field == "velocity":  # the setpoint's velocity (the state stays at hover)
        state, setpoint, command = _State(), _Setpoint(), _Command()
        state.position[2] = setpoint.position[2] = 0.75
        for k in range(3):
            setpoint.velocity[k] = value[k]
        status = controller.lib.quadsym_outer_step(ctypes.cast(controller.memory, ctypes.c_void_p),
                                                   ctypes.byref(state), ctypes.byref(setpoint), 1,
                                                   ctypes.byref(command))
        cmd = command
    else:
        status, cmd = _step(controller, **kwargs)
    assert status & BAD_SETPOINT
    v = preset("ardrone2").vehicle
    assert (cmd.roll, cmd.pitch) == (0.0, 0.0) and cmd.thrust == pytest.approx(v.mass * v.gravity, rel=1e-12)
