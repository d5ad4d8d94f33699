"""Lyapunov checks per second: batched (CasADi map, zero-copy buffers) against a per-sample Python loop, same run.

Target: ratio >= 100.

    python benchmarks/bench_lyapunov.py
"""

import statistics
import time

import numpy as np

from quadsym.sim.buffers import evaluate
from quadsym.verify.lyapunov import _random_batch, lyapunov_function

TARGET = 100.0


def main():
    rng = np.random.default_rng(0)
    n = 20000
    m, kr, ki, p1, r, rho = _random_batch(n, rng)
    batched = lyapunov_function().map(n)
    single = lyapunov_function()
    evaluate(batched, [r, rho, p1, kr, ki, m], [(n,)] * 3)  # warm up
    times = []
    for _ in range(5):
        start = time.perf_counter()
        _, l_dot, closed = evaluate(batched, [r, rho, p1, kr, ki, m], [(n,)] * 3)
        np.max(np.abs(l_dot - closed))
        times.append(time.perf_counter() - start)
    batched_rate = n / statistics.median(times)
    loop_n = 2000
    start = time.perf_counter()
    worst = 0.0
    for k in range(loop_n):
        _, l_dot, closed = single(r[k], rho[k], p1[k], kr[k], ki[k], m[k])
        worst = max(worst, abs(float(l_dot) - float(closed)))
    loop_rate = loop_n / (time.perf_counter() - start)
    print(f"batched (CasADi map, {n} samples): {batched_rate:12.0f} checks/s")
    print(f"per-sample Python loop          : {loop_rate:12.0f} checks/s")
    ratio = batched_rate / loop_rate
    print(f"ratio {ratio:.0f} (target >= {TARGET:g}) {'OK' if ratio >= TARGET else 'BELOW TARGET'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
