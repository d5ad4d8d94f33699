"""`make demo` installs quadsym alone; `make test` installs the test extras. Read from make's own dry
run (-n -B: every command printed, none run), so that what is checked is what make would do."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def dry_run(target, tmp_path):
    if shutil.which("make") is None:
        pytest.skip("make is not installed")
    # MAKE=true: the demo's recursive $(MAKE) line is run even under -n; as `true` it does nothing
    done = subprocess.run(["make", "--no-print-directory", "-n", "-B", target, f"VENV={tmp_path / 'venv'}",
                           f"OUT={tmp_path / 'out'}", "MAKE=true"], cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return [line for line in done.stdout.splitlines() if re.search(r"pip install", line)]


def test_the_demo_installs_the_package_without_the_test_extras(tmp_path):
    installs = dry_run("demo", tmp_path)
    assert any(re.search(r"pip install --quiet -e \.(\s|$)", line) for line in installs), installs
    assert not any("[test]" in line or ".[" in line for line in installs), installs
    assert not (tmp_path / "venv").exists()  # a dry run: nothing was made


def test_the_test_target_installs_the_test_extras(tmp_path):
    installs = dry_run("test", tmp_path)
    assert any('-e ".[test]"' in line for line in installs), installs


def test_both_start_from_a_fresh_clone(tmp_path):
    """Each target's install makes the .venv itself (a fresh clone has none)."""
    for target in ("demo", "test"):
        done = subprocess.run(["make", "--no-print-directory", "-n", "-B", target, f"VENV={tmp_path / 'venv'}",
                               f"OUT={tmp_path / 'out'}", "MAKE=true"], cwd=REPO, capture_output=True, text=True)
        assert f"-m venv {tmp_path / 'venv'}" in done.stdout, target
