"""Start-up time of `quadsym gains --json` against `python -c "import numpy"`, same run.

The gains command must not import sympy, control or matplotlib; the target is
a ratio of medians <= 2.5. Runs alternate so that machine noise hits both alike.

    python benchmarks/bench_gains_startup.py [--runs N]
"""

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

TARGET = 2.5


def _time(cmd):
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=21)
    args = parser.parse_args(argv)
    exe = str(Path(sys.executable).with_name("quadsym"))
    gains_cmd = [exe, "gains", "--mass", "0.42", "--wn", "1.26", "--zeta", "0.60", "--lam", "1.0", "--json"]
    numpy_cmd = [sys.executable, "-c", "import numpy"]
    for cmd in (gains_cmd, numpy_cmd):  # warm the file cache
        _time(cmd)
    gains, numpy = [], []
    for _ in range(args.runs):
        gains.append(_time(gains_cmd))
        numpy.append(_time(numpy_cmd))
    g, n = statistics.median(gains), statistics.median(numpy)
    ratio = g / n
    print(f"quadsym gains --json : median {g * 1e3:7.1f} ms over {args.runs} runs")
    print(f"python -c 'import numpy': median {n * 1e3:7.1f} ms over {args.runs} runs")
    print(f"ratio of medians: {ratio:.2f} (target <= {TARGET}) {'OK' if ratio <= TARGET else 'OVER TARGET'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
