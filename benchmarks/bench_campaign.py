"""Campaign throughput: flights per second and simulated seconds per wall second on 1, 2 and every
core, next to the single-flight CLI path (``quadsym simulate --json``), all measured in this run.

Targets: the 2-worker speed-up over 1 worker >= 1.7 (on a machine with two idle cores); the CLI's
single-flight real-time factor >= 2000 (its reported ``wall_time_s``; ``simulate()`` end to end, the
flight-mode machine and logging included, is reported beside it), with the mission's look-ahead and
without it (the machine consulted before every 0.1 s chunk). If crazyflow (a batched JAX simulator) imports,
its batched real-time factor is measured too; it is not a dependency.

    python benchmarks/bench_campaign.py [--flights N] [--scenario figure8]
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from quadsym import preset
from quadsym.campaign.flights import CampaignSpec, same_record
from quadsym.campaign.run import run_campaign

SPEED_UP_TARGET = 1.7


def _cpu_seconds():
    """CPU time of this process and of its reaped children (the pool's workers) (s)."""
    import resource

    total = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        usage = resource.getrusage(who)
        total += usage.ru_utime + usage.ru_stime
    return total


def _campaign(spec, workers):
    cpu = _cpu_seconds()
    start = time.perf_counter()
    result = run_campaign(spec, workers=workers, keep_worst=0)
    wall = time.perf_counter() - start  # pool start-up included: what a user waits for
    cpu = _cpu_seconds() - cpu  # the pool's workers are reaped when run_campaign returns
    simulated = sum(r["sim_time_s"] for r in result.records if r["sim_time_s"] == r["sim_time_s"])  # not NaN
    return {"workers": workers, "wall_s": wall, "flights_per_s": spec.flights / wall, "rtf": simulated / wall,
            "cpu_ms_per_flight": 1e3 * cpu / spec.flights, "cores_busy": cpu / wall,
            "success_rate": result.summary["success_rate"], "records": result.records}


def _cli(scenario, repeats):
    exe = Path(sys.executable).with_name("quadsym")
    rtf, wall = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        out = subprocess.run([str(exe), "simulate", "--scenario", scenario, "--json"], capture_output=True, text=True,
                             check=True)
        wall.append(time.perf_counter() - start)
        report = json.loads(out.stdout)
        rtf.append(report["sim_time_s"] / report["wall_time_s"])
    return {"rtf_reported": sorted(rtf)[len(rtf) // 2], "process_wall_s": sorted(wall)[len(wall) // 2],
            "sim_time_s": report["sim_time_s"], "wall_time_s": report["wall_time_s"]}


def _simulate(scenario, lookahead, repeats=5):
    """``simulate()`` end to end in this process (set-up, machine, logging included): the best of ``repeats``."""
    from quadsym.missions.mission import simulate

    design = preset("ardrone2")
    simulate(design, scenario, lookahead=lookahead)  # compiled libraries loaded outside the timing
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        result = simulate(design, scenario, lookahead=lookahead)
        best = min(best, time.perf_counter() - start)
    return {"rtf": result.t[-1] / best, "wall_s": best, "reported_rtf": result.t[-1] / result.wall_time_s}


def _crazyflow(sim_seconds, batch=256):
    """crazyflow's batched simulator holding a hover state command in ``batch`` worlds (its README's API)."""
    try:
        import numpy as np
        from crazyflow.control import Control
        from crazyflow.sim import Sim
    except ImportError:
        return None
    try:
        sim = Sim(n_worlds=batch, n_drones=1, control=Control.state, freq=500, state_freq=100, device="cpu")
        sim.reset()
        cmd = np.zeros((batch, 1, 13))
        cmd[..., 2] = 0.75
        per_control = sim.freq // sim.control_freq
        sim.state_control(cmd)
        sim.step(per_control)  # JIT compile outside the timing
        steps = int(sim_seconds * sim.control_freq)
        start = time.perf_counter()
        for _ in range(steps):
            sim.state_control(cmd)
            sim.step(per_control)
        wall = time.perf_counter() - start
        sim.close()
    except Exception as exc:  # another crazyflow version: report it, do not fail the benchmark
        return {"error": f"{type(exc).__name__}: {exc}"}
    return {"batch": batch, "rtf": batch * sim_seconds / wall}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--flights", type=int, default=48)
    parser.add_argument("--scenario", default="figure8")
    parser.add_argument("--cli-repeats", type=int, default=3)
    args = parser.parse_args(argv)
    spec = CampaignSpec(preset("ardrone2"), args.flights, args.scenario, seed=0)
    run_campaign(CampaignSpec(spec.design, 1, args.scenario), keep_worst=0)  # compile once, outside the timing
    cores = os.cpu_count() or 1
    runs = [_campaign(spec, w) for w in sorted({1, 2, cores})]
    same = all(len(r["records"]) == len(runs[0]["records"]) and all(
        same_record(a, b) for a, b in zip(r["records"], runs[0]["records"])) for r in runs)
    cli = _cli(args.scenario, args.cli_repeats)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{args.flights} flights of {args.scenario} (default uncertainty), {cores} cores, load average "
          f"{load:.1f} when done (other processes compete for the cores: compare CPU per flight)")
    for r in runs:
        print(f"  {r['workers']:>2} worker(s): {r['wall_s']:7.2f} s  {r['flights_per_s']:7.2f} flights/s  "
              f"real-time factor {r['rtf']:7.0f}  CPU {r['cpu_ms_per_flight']:5.1f} ms/flight on "
              f"{r['cores_busy']:.2f} cores  success {100 * r['success_rate']:.1f} %")
    one = runs[0]
    for r in runs[1:]:
        ratio = r["flights_per_s"] / one["flights_per_s"]
        note = f" (target >= {SPEED_UP_TARGET})" if r["workers"] == 2 else ""
        print(f"  speed-up {r['workers']} vs 1 worker: {ratio:.2f}x{note}")
    print(f"  single flight, quadsym simulate --json: real-time factor {cli['rtf_reported']:.0f} "
          f"(its wall_time_s {cli['wall_time_s']:.3f} s for {cli['sim_time_s']:.1f} s; whole process "
          f"{cli['process_wall_s']:.2f} s)")
    for lookahead in (True, False):
        e2e = _simulate(args.scenario, lookahead)
        print(f"  simulate() end to end, lookahead={lookahead!s:<5}: real-time factor {e2e['rtf']:.0f} "
              f"({e2e['wall_s'] * 1e3:.1f} ms; its wall_time_s gives {e2e['reported_rtf']:.0f})")
    print(f"  CLI real-time factor target >= 2000: {'OK' if cli['rtf_reported'] >= 2000 else 'BELOW TARGET'}")
    flow = _crazyflow(10.0)
    if flow is None:
        print("  crazyflow: not importable, skipped")
    elif "error" in flow:
        print(f"  crazyflow: importable but its API differs ({flow['error']}), skipped")
    else:
        print(f"  crazyflow batched ({flow['batch']} worlds): real-time factor {flow['rtf']:.0f}")
    print(f"  records identical across worker counts: {same}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
