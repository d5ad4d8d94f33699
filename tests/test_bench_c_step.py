"""The hand-written C of benchmarks/bench_c_step.py computes the generated outer step: its check passes.

Only the correctness check (``--check-only``): the two hand-written steps against the generated
``quadsym_outer``, every output, on both input sets, every branch reached. Speed is not asserted.
"""

import os
import re
import shutil
import subprocess
import sys

import pytest

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="a C compiler is needed")


@pytest.fixture(scope="module")
def check_output(repo):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # no source tree leaking in
    done = subprocess.run([sys.executable, str(repo / "benchmarks" / "bench_c_step.py"), "--check-only"],
                          cwd=repo, capture_output=True, text=True, env=env, timeout=300)
    return done


def test_handwritten_steps_equal_the_generated_one(check_output):
    assert check_output.returncode == 0, check_output.stdout[-3000:] + check_output.stderr[-3000:]
    checks = re.findall(r"^check \(([^)]*)\): 4096 inputs, .*?: (\w+) \(", check_output.stdout, re.MULTILINE)
    assert checks == [("4x wider ranges, positions 1.5x", "ok"), ("4x wider ranges, positions 1.5x, yawed", "ok"),
                      ("benchmark inputs", "ok")]
    assert "ns/step" not in check_output.stdout  # the check alone: no timing


def test_check_inputs_reach_every_branch(check_output):
    assert check_output.returncode == 0, check_output.stdout[-3000:] + check_output.stderr[-3000:]
    wide = check_output.stdout.split("check (4x wider ranges, positions 1.5x): tilt", 1)[1].split("check (", 1)[0]
    counts = dict((name.strip(), int(n)) for name, n in re.findall(r"([a-z_][a-z_ ]*) (\d+)", "tilt" + wide))
    expected = {"tilt x clipped", "tilt y clipped", "thrust clipped", "f_z floored", "disarmed",
                "outside the envelope", "too fast", "accelerating too hard", "too far", "not a number", "grounded",
                "integrator at a bound", "x", "y", "z"}
    assert set(counts) == expected, counts
    assert all(n > 0 for n in counts.values()), counts
