"""Campaign throughput in simulated seconds per wall second: batched flights (quadsym.campaign.batch) and
one-at-a-time flights (simulate() per flight) on 1 and 2 workers, against the compiled loop alone and,
when asked, crazyflow's batched simulator, all measured in this run; the single-flight CLI path too.

Targets (issue 21): a figure-8 campaign on 2 workers >= 12,000 simulated s/s and >= 5x crazyflow's
batched rate; each batched flight within 1.5x the CPU of the compiled loop alone; the CLI's single
30 s figure-8 at a real-time factor >= 5,000; 10^5 flights of 30 s in under 5 minutes on 2 cores, with a
peak memory that does not grow with the number of flights (``--memory 10000,100000``).

Other processes may share the cores: the load average is printed, and CPU time per flight is the
figure that load disturbs least.

    python benchmarks/bench_campaign.py [--flights N] [--batch-size B] [--with-crazyflow]
                                        [--memory N1,N2] [--scenario figure8]
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from quadsym import preset
from quadsym.campaign.flights import DEFAULT_BATCH_SIZE, CampaignSpec, fly_flight, same_record
from quadsym.campaign.run import run_campaign

RATE_TARGET, CRAZYFLOW_RATIO, LOOP_RATIO, CLI_TARGET = 12000.0, 5.0, 1.5, 5000.0


def _cpu_seconds():
    """CPU time of this process and of its reaped children (the pool's workers) (s)."""
    total = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        usage = resource.getrusage(who)
        total += usage.ru_utime + usage.ru_stime
    return total


def _simulated(records):
    return sum(r["sim_time_s"] for r in records if r["sim_time_s"] == r["sim_time_s"])  # NaN: diverged


def _alone(spec, flights):
    """One flight after another through simulate() (the path before batching)."""
    return [fly_flight(spec, k) for k in flights]


def _one_at_a_time(spec, workers):
    """The campaign flown flight by flight (simulate() each), on ``workers`` spawned processes."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if workers == 1:
        return _alone(spec, range(spec.flights))
    size = max(1, spec.flights // (4 * workers))
    parts = [list(range(s, min(spec.flights, s + size))) for s in range(0, spec.flights, size)]
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        return [r for part in pool.map(_alone, [spec] * len(parts), parts) for r in part]


def _timed(fly, flights):
    cpu, start = _cpu_seconds(), time.perf_counter()
    records = list(fly())
    wall, cpu = time.perf_counter() - start, _cpu_seconds() - cpu  # pool start-up included: what a user waits for
    return {"wall_s": wall, "rate": _simulated(records) / wall, "cpu_ms_per_flight": 1e3 * cpu / flights,
            "records": records, "sim_per_flight": _simulated(records) / flights}


def _loop_alone(spec):
    """The compiled K-period loop alone, no flight-mode machine, no logging: baked plant (run_loop) and the
    campaign's plant-as-input loop, in runs of 1000 periods over a hover-then-figure-8 reference (s/s, CPU)."""
    from quadsym.campaign.loop import CampaignLoop
    from quadsym.missions.mission import simulate
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.sim.run_loop import initial_loop_state, run_loop

    flight = simulate(spec.design, spec.scenario, spec.controller)  # compiles the 1000-period runs
    refs = np.ascontiguousarray(flight.reference[1:1001])
    cfg = LoopConfig(spec.design, spec.controller)
    s0 = initial_loop_state(cfg, flight.state[1], np.zeros(3))
    out = {}
    for name, loop in (("baked plant (run_loop)", run_loop), ("plant as input (campaign)", CampaignLoop())):
        loop(cfg, s0, refs)
        best_wall, best_cpu = float("inf"), float("inf")
        for _ in range(15):
            cpu, start = time.process_time(), time.perf_counter()
            loop(cfg, s0, refs)
            best_wall = min(best_wall, time.perf_counter() - start)
            best_cpu = min(best_cpu, time.process_time() - cpu)
        out[name] = {"rate": len(refs) / cfg.rate / best_wall, "cpu_per_sim_s": best_cpu / (len(refs) / cfg.rate)}
    return out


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


def _simulate(spec, repeats=7):
    """``simulate()`` end to end in this process (set-up, machine, logging included): the best of ``repeats``."""
    from quadsym.missions.mission import simulate

    simulate(spec.design, spec.scenario)  # compiled libraries loaded outside the timing
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        result = simulate(spec.design, spec.scenario)
        best = min(best, time.perf_counter() - start)
    return {"rtf": result.t[-1] / best, "wall_s": best, "reported_rtf": result.t[-1] / result.wall_time_s}


_CRAZYFLOW = r'''
import json, sys, time
import numpy as np
from crazyflow.control import Control
from crazyflow.sim import Sim
batch, seconds = int(sys.argv[1]), float(sys.argv[2])
sim = Sim(n_worlds=batch, n_drones=1, control=Control.state, freq=500, state_freq=100, device="cpu")
sim.reset()
cmd = np.zeros((batch, 1, 16))  # 0.4.0: position, velocity, acceleration, quaternion (x, y, z, w), body rates
cmd[..., 2] = 0.75
cmd[..., 12] = 1.0
per_control = sim.freq // sim.control_freq
sim.state_control(cmd)
sim.step(per_control)  # JIT compilation outside the timing
steps = int(seconds * sim.control_freq)
start = time.perf_counter()
for _ in range(steps):
    sim.state_control(cmd)
    sim.step(per_control)
np.asarray(sim.data.states.pos)  # wait for the device
wall = time.perf_counter() - start
sim.close()
print(json.dumps({"batch": batch, "rate": batch * steps / sim.control_freq / wall}))
'''


def _crazyflow(batch=1000, seconds=10.0):
    """crazyflow 0.4.0 (JAX/MuJoCo, not a dependency) installed from PyPI into a throwaway venv, holding a
    hover state command in ``batch`` worlds: its batched rate (simulated s per wall s), or why not."""
    with tempfile.TemporaryDirectory(prefix="crazyflow-") as tmp:
        venv = Path(tmp) / "venv"
        try:
            subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, capture_output=True)
            python = venv / "bin" / "python"
            subprocess.run([str(python), "-m", "pip", "install", "-q", "crazyflow==0.4.0"], check=True,
                           capture_output=True, text=True)
            script = Path(tmp) / "flow.py"
            script.write_text(_CRAZYFLOW)
            out = subprocess.run([str(python), str(script), str(batch), str(seconds)], check=True, cwd=tmp,
                                 capture_output=True, text=True, env={**os.environ, "JAX_PLATFORMS": "cpu"})
        except subprocess.CalledProcessError as exc:
            return {"error": (exc.stderr or "").strip().splitlines()[-1:] or [str(exc)]}
        return json.loads(out.stdout.strip().splitlines()[-1])


_MEMORY = r'''
import json, resource, sys, tempfile, time
from quadsym import preset
from quadsym.campaign.files import FlightTable
from quadsym.campaign.flights import CampaignSpec
from quadsym.campaign.run import run_campaign
if __name__ == "__main__":  # not in the spawned workers, which import this script
    flights, workers, scenario = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    duration = None if sys.argv[4] == "mission" else float(sys.argv[4])
    spec = CampaignSpec(preset("ardrone2"), flights, scenario, duration=duration)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = run_campaign(spec, workers=workers, keep_worst=0, table=FlightTable(tmp))
        wall = time.perf_counter() - start
        result.records.close()
    def kb(who):
        return resource.getrusage(who).ru_maxrss
    sim = sum(r["sim_time_s"] for r in result.records if r["sim_time_s"] == r["sim_time_s"])
    print(json.dumps({"flights": flights, "wall_s": wall, "rate": sim / wall, "parent_mb": kb(resource.RUSAGE_SELF) / 1024,
                      "worker_mb": kb(resource.RUSAGE_CHILDREN) / 1024}))
'''


def _memory(counts, workers, scenario, duration):
    """Wall time and peak resident memory of campaigns of each count of flights (a fresh process each)."""
    with tempfile.TemporaryDirectory(prefix="campaign-memory-") as tmp:
        script = Path(tmp) / "memory.py"  # a file, not -c: the spawned workers re-import their parent's main
        script.write_text(_MEMORY)
        for n in counts:
            run = subprocess.run([sys.executable, str(script), str(n), str(workers), scenario,
                                  "mission" if duration is None else str(duration)], check=True,
                                 capture_output=True, text=True)
            yield json.loads(run.stdout.strip().splitlines()[-1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--flights", type=int, default=1024, help="batched campaign flights (one-at-a-time: 1/8)")
    parser.add_argument("--batch-size", type=int, default=DEFAULT_BATCH_SIZE)
    parser.add_argument("--scenario", default="figure8")
    parser.add_argument("--cli-repeats", type=int, default=3)
    parser.add_argument("--with-crazyflow", action="store_true",
                        help="install crazyflow 0.4.0 into a throwaway venv (PyPI) and measure its batched rate")
    parser.add_argument("--memory", metavar="N1,N2", help="also fly campaigns of N1 and N2 flights on 2 workers in "
                                                          "fresh processes: wall time and peak memory")
    parser.add_argument("--memory-duration", type=float, metavar="S",
                        help="simulated time of each --memory flight (s; default the whole mission): the table "
                             "grows by a row a flight whatever its length")
    parser.add_argument("--memory-only", action="store_true", help="only the --memory campaigns")
    parser.add_argument("--memory-workers", type=int, default=2, help="workers of the --memory campaigns")
    args = parser.parse_args(argv)
    if args.memory_only:
        return _report_memory(args)
    design = preset("ardrone2")
    spec = CampaignSpec(design, args.flights, args.scenario, seed=0, batch_size=args.batch_size)
    few = CampaignSpec(design, max(2, args.flights // 8), args.scenario, seed=0, batch_size=args.batch_size)
    load = os.getloadavg()[0]
    run_campaign(CampaignSpec(design, 2, args.scenario), keep_worst=0)  # compile once, outside the timing
    loops = _loop_alone(spec)
    batched = {w: _timed(lambda w=w: run_campaign(spec, workers=w, keep_worst=0).records, spec.flights) for w in (1, 2)}
    alone = {w: _timed(lambda w=w: _one_at_a_time(few, w), few.flights) for w in (1, 2)}
    same = all(same_record(a, b) for a, b in zip(batched[1]["records"], batched[2]["records"]))
    same_alone = all(same_record(a, b) for a, b in zip(alone[1]["records"], batched[1]["records"]))
    cli = _cli(args.scenario, args.cli_repeats)
    e2e = _simulate(spec)
    print(f"{args.scenario} campaign, default uncertainty, {os.cpu_count()} cores, load average {load:.1f} before "
          f"and {os.getloadavg()[0]:.1f} after (other processes compete for the cores)")
    for name, loop in loops.items():
        print(f"  compiled loop alone, {name:<26}: {loop['rate']:8.0f} simulated s/s "
              f"(CPU {1e3 * loop['cpu_per_sim_s']:.3f} ms per simulated s)")
    base = loops["plant as input (campaign)"]
    for label, runs, n in (("batched", batched, spec.flights), ("one at a time", alone, few.flights)):
        for w, r in runs.items():
            loop_cpu = 1e3 * base["cpu_per_sim_s"] * r["sim_per_flight"]
            extra = (f", batch {spec.batch_size}" if label == "batched" else "")
            print(f"  {label:<13} {w} worker(s), {n} flights{extra}: {r['rate']:8.0f} simulated s/s  "
                  f"CPU {r['cpu_ms_per_flight']:6.1f} ms/flight = {r['cpu_ms_per_flight'] / loop_cpu:.2f}x the "
                  f"compiled loop alone")
    print(f"  batched over one at a time: {batched[1]['rate'] / alone[1]['rate']:.1f}x on 1 worker, "
          f"{batched[2]['rate'] / alone[2]['rate']:.1f}x on 2")
    ratio = batched[1]["cpu_ms_per_flight"] / (1e3 * base["cpu_per_sim_s"] * batched[1]["sim_per_flight"])
    print(f"  each batched flight {ratio:.2f}x the compiled loop alone (target <= {LOOP_RATIO}): "
          f"{'OK' if ratio <= LOOP_RATIO else 'ABOVE TARGET'}")
    print(f"  2-worker batched campaign {batched[2]['rate']:.0f} simulated s/s (target >= {RATE_TARGET:.0f}): "
          f"{'OK' if batched[2]['rate'] >= RATE_TARGET else 'BELOW TARGET'}")
    print(f"  records identical on 1 and 2 workers: {same}; one at a time = batched: {same_alone}")
    print(f"  single flight, quadsym simulate --json: real-time factor {cli['rtf_reported']:.0f} "
          f"(its wall_time_s {cli['wall_time_s']:.4f} s for {cli['sim_time_s']:.1f} s; whole process "
          f"{cli['process_wall_s']:.2f} s); simulate() end to end {e2e['rtf']:.0f} "
          f"(target >= {CLI_TARGET:.0f}: {'OK' if cli['rtf_reported'] >= CLI_TARGET else 'BELOW TARGET'})")
    if args.with_crazyflow:
        flow = _crazyflow()
        if "error" in flow:
            print(f"  crazyflow 0.4.0: not measured ({' '.join(flow['error'])})")
        else:
            r = batched[2]["rate"] / flow["rate"]
            print(f"  crazyflow 0.4.0 batched ({flow['batch']} worlds, 1 process): {flow['rate']:.0f} simulated s/s; "
                  f"quadsym's 2-worker batched campaign / crazyflow = {r:.2f}x (target >= {CRAZYFLOW_RATIO:g})")
    else:
        print("  crazyflow: not measured (--with-crazyflow installs 0.4.0 into a throwaway venv)")
    if args.memory:
        _report_memory(args)
    return 0


def _report_memory(args):
    if args.memory:
        counts = [int(n) for n in args.memory.split(",")]
        what = "whole missions" if args.memory_duration is None else f"{args.memory_duration:g} s"
        for m in _memory(counts, args.memory_workers, args.scenario, args.memory_duration):
            print(f"  {m['flights']:>7} flights ({what}) on {args.memory_workers} worker(s), table written as it goes: {m['wall_s']:7.1f} s "
                  f"({m['rate']:.0f} simulated s/s), peak memory {m['parent_mb']:.0f} MB (parent), "
                  f"{m['worker_mb']:.0f} MB (largest worker)", flush=True)
        print("  (peak memory of the parent: the records go to the table as they come, but the process pool's "
              "futures hold each batch's records until the campaign ends)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
