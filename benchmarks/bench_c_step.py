"""ns per outer controller step: the exported C (backstepping, double) against hand-written C, same run; SIL speed.

Target: generated step <= 0.7x the straightforward hand-written step (the paper's (17)-(20) with their
trigonometric calls). Also reported: a hand-written step with cos(atan x) = 1/sqrt(1+x^2) (no sin/cos),
and the software-in-the-loop real-time factor of the export's ``quadsym_sil`` on the 12.6 s figure-8
(500 Hz inner loop and plant, 100 Hz outer), simulated seconds / wall seconds of the whole process.

    python benchmarks/bench_c_step.py [--repeats N] [--passes N] [--sil-repeats N] [--cc CC] [--check-only]

The harness (``benchmarks/c/bench_harness.c``) first checks that the hand-written steps agree with the
generated one on every input, every output (cmd, integ_next, status, prev_ref_next), to 1e-12 and fails
otherwise; it prints how many inputs took each branch (tilt, thrust, f_z floor, disarmed, setpoint envelope,
ground, integrator bounds). ``--check-only`` runs that check alone (no timing, no SIL): exit 0 if it passes.
"""

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from quadsym import preset
from quadsym.sim.closed_loop import LoopConfig
from quadsym.export.functions import outer_vector
from quadsym.export.c_export import STRICT_FLAGS, build_export, export_c

TARGET = 0.7
HERE = Path(__file__).resolve().parent
HARNESS = HERE / "c" / "bench_harness.c"
HANDWRITTEN = HERE / "c" / "handwritten_backstepping.c"


def _run(cmd, what, **kwargs):
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kwargs)
    if proc.returncode != 0:
        raise SystemExit(f"{what} failed (exit {proc.returncode}):\n{proc.stdout}{proc.stderr}")
    return proc


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="timed repetitions per implementation (median)")
    parser.add_argument("--passes", type=int, default=50, help="passes over the 4096 inputs per repetition")
    parser.add_argument("--sil-repeats", type=int, default=7, help="timed runs of quadsym_sil (median)")
    parser.add_argument("--cc", default="cc")
    parser.add_argument("--check-only", action="store_true",
                        help="only check the hand-written steps against the generated one (no timing, no SIL)")
    args = parser.parse_args(argv)
    design = preset("ardrone2")
    cfg = LoopConfig(design, "backstepping")
    prm = outer_vector(cfg)
    with tempfile.TemporaryDirectory(prefix="quadsym-bench-c-") as tmp:
        export = Path(tmp, "export")
        export_c(design, export, law="backstepping", precision="double", check=True)
        binary = Path(tmp, "bench_harness")
        _run([args.cc, "-O2", *STRICT_FLAGS, "-I", export, HARNESS, HANDWRITTEN,
              *(export / name for name in ("quadsym_generated.c", "quadsym_controller.c", "quadsym_plant.c", "quadsym_sil.c")),
              "-lm", "-o", binary], "compiling the harness")
        values = [repr(float(v)) for v in prm]
        print(f"outer step, design {design.name}, law backstepping, double, {args.cc} -O2 {' '.join(STRICT_FLAGS)}")
        if args.check_only:
            print(_run([binary, "check", *values], "the harness check").stdout.rstrip())
            return 0
        out = _run([binary, args.passes, args.repeats, *values], "the harness").stdout
        print(out.rstrip())
        match = re.search(r"^RESULT (.*)$", out, re.MULTILINE)
        if not match:
            raise SystemExit("the harness printed no RESULT line")
        result = {k: float(v) for k, v in (item.split("=") for item in match.group(1).split())}
        ok = result["ratio"] <= TARGET
        print(f"generated / straightforward hand-written = {result['ratio']:.3f} (target <= {TARGET:g}) "
              f"{'OK' if ok else 'ABOVE TARGET'}")

        build_export(export, cc=args.cc)
        reference = export / "reference_figure8.csv"
        rows = sum(1 for line in reference.read_text().splitlines()[1:] if line.strip())
        sim_time = rows / cfg.rate
        one_row = Path(tmp, "one_row.csv")
        one_row.write_text("\n".join(reference.read_text().splitlines()[:2]) + "\n")
        sil = export / "quadsym_sil"
        _run([sil, reference, Path(tmp, "flight.csv")], "quadsym_sil")  # warm the page cache
        walls, overheads = [], []
        for _ in range(args.sil_repeats):
            start = time.perf_counter()
            _run([sil, reference, Path(tmp, "flight.csv")], "quadsym_sil")
            walls.append(time.perf_counter() - start)
            start = time.perf_counter()
            _run([sil, one_row, Path(tmp, "one.csv")], "quadsym_sil (one row)")
            overheads.append(time.perf_counter() - start)
        flown = len(Path(tmp, "flight.csv").read_text().splitlines()) - 1
        if flown != rows:
            raise SystemExit(f"quadsym_sil wrote {flown} rows for {rows} reference rows")
        wall, overhead = statistics.median(walls), statistics.median(overheads)
        inproc = _run([binary, "sil", reference, args.sil_repeats], "the harness (SIL in process)").stdout
        match = re.search(r"^RESULT (.*)$", inproc, re.MULTILINE)
        if not match:
            raise SystemExit("the harness printed no SIL RESULT line")
        sil_result = {k: float(v) for k, v in (item.split("=") for item in match.group(1).split())}
        print(f"SIL: ./quadsym_sil reference_figure8.csv out.csv, {sim_time:.2f} s simulated "
              f"({rows} outer steps at {cfg.rate:g} Hz, {rows * cfg.inner_steps} inner + plant steps at "
              f"{cfg.inner_rate:g} Hz): median wall {wall * 1e3:.2f} ms over {args.sil_repeats} runs, "
              f"real-time factor {sim_time / wall:.0f}")
        print(f"     process start-up alone (a one-row run): median {overhead * 1e3:.2f} ms; the rest of the wall "
              f"time beyond the flight itself is reading and writing the CSV files")
        print(f"     the flight itself (quadsym_sil_run in process, no I/O): median "
              f"{sil_result['sil_wall_s'] * 1e3:.2f} ms, real-time factor {sil_result['sil_rtf']:.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
