"""An independent NumPy implementation of the closed loop (benchmarks/numpy_loop.py) flies the same path."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from quadsym import preset
from quadsym.sim.closed_loop import LoopConfig
from quadsym.sim.plant import hover_state
from quadsym.sim.run_loop import initial_loop_state, run_loop
from quadsym.sim.trajectories import FigureEight, GoalPoints

_SPEC = importlib.util.spec_from_file_location(
    "numpy_loop", Path(__file__).resolve().parents[1] / "benchmarks" / "numpy_loop.py")
numpy_loop = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(numpy_loop)


def _bobbing(t):
    """x = 0.3 sin 2t, z = 0.75 + 0.2 sin 3t: a vertical acceleration of up to 1.8 m/s^2 in the reference."""
    zero = np.zeros_like(t)
    pos = np.stack([0.3 * np.sin(2 * t), zero, 0.75 + 0.2 * np.sin(3 * t)], axis=1)
    vel = np.stack([0.6 * np.cos(2 * t), zero, 0.6 * np.cos(3 * t)], axis=1)
    acc = np.stack([-1.2 * np.sin(2 * t), zero, -1.8 * np.sin(3 * t)], axis=1)
    return np.hstack([pos, vel, acc])


@pytest.mark.parametrize("name", ["ardrone2", "crazyflie"])
@pytest.mark.parametrize("path", ["figure8", "steps", "bobbing"])
def test_numpy_loop_matches_quadsym(name, path):
    design = preset(name)
    cfg = LoopConfig(design, "pid")
    t = np.arange(250) / cfg.rate
    if path == "bobbing":  # the PID's attitude is realised at g + the reference's vertical acceleration
        refs = _bobbing(t)
        assert np.abs(refs[:, 8]).max() > 1.5
    else:
        trajectory = FigureEight() if path == "figure8" else GoalPoints([(0, 0, 0.75), (0.8, -0.6, 1.0), (0, 0, 0.75)],
                                                                         0.8)
        refs = np.hstack(trajectory.evaluate(t))
    x0 = hover_state(design.vehicle, (0.0, 0.0, 0.75))
    ours, _ = run_loop(cfg, initial_loop_state(cfg, x0, np.zeros(3)), refs)
    theirs = numpy_loop.NumpyLoop(design).run(x0, np.zeros(3), refs)
    np.testing.assert_allclose(ours[:, 0:16], theirs, rtol=1e-9, atol=1e-9)
    if path == "steps":
        assert np.abs(ours[:, 6:8]).max() > 0.05  # the steps tilt the vehicle: the comparison is not trivial
        assert np.abs(ours[:, 6:8]).max() <= math.pi / 6 + 0.3
