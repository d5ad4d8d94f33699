"""The 12.6 s figure-8 at 500 Hz: quadsym's compiled CasADi loop against a NumPy RK4 loop, same run.

Target: ratio >= 500 (a real-time factor in the thousands).

    python benchmarks/bench_simulation.py [--repeats N]
"""

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from numpy_loop import NumpyLoop  # noqa: E402

from quadsym import preset  # noqa: E402
from quadsym.sim.closed_loop import LoopConfig  # noqa: E402
from quadsym.sim.plant import hover_state  # noqa: E402
from quadsym.sim.run_loop import initial_loop_state, run_loop  # noqa: E402
from quadsym.sim.trajectories import FigureEight  # noqa: E402

TARGET = 500.0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs of the (slow) NumPy loop")
    args = parser.parse_args(argv)
    design = preset("ardrone2")
    cfg = LoopConfig(design, "pid")
    periods = int(round(4 * math.pi * cfg.rate))
    t = np.arange(periods) / cfg.rate
    refs = np.hstack(FigureEight().evaluate(t))
    x0 = hover_state(design.vehicle, tuple(refs[0, 0:3]))
    s0 = initial_loop_state(cfg, x0, np.zeros(3))
    run_loop(cfg, s0, refs)  # build and compile once, outside the timing
    quadsym_times = []
    for _ in range(50 * args.repeats):  # a run takes milliseconds: many, so that the median is steady
        start = time.perf_counter()
        states, _ = run_loop(cfg, s0, refs)
        quadsym_times.append(time.perf_counter() - start)
    loop = NumpyLoop(design)
    numpy_times = []
    for _ in range(max(1, args.repeats)):
        start = time.perf_counter()
        reference = loop.run(x0, np.zeros(3), refs)
        numpy_times.append(time.perf_counter() - start)
    q, n = statistics.median(quadsym_times), statistics.median(numpy_times)
    sim_time = periods / cfg.rate
    difference = np.abs(states[:, 0:16] - reference).max()
    print(f"figure-8, {sim_time:.1f} s simulated, plant and inner loop at {cfg.inner_rate:g} Hz, outer at {cfg.rate:g} Hz")
    print(f"quadsym (CasADi mapaccum, compiled): median {q * 1e3:8.2f} ms  real-time factor {sim_time / q:10.0f}")
    print(f"NumPy RK4 loop                     : median {n * 1e3:8.2f} ms  real-time factor {sim_time / n:10.1f}")
    print(f"ratio {n / q:.0f} (target >= {TARGET:g}) {'OK' if n / q >= TARGET else 'BELOW TARGET'}")
    print(f"largest state difference between the two: {difference:.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
