"""Progress on a terminal for long work; quiet in pipes, with --json and with --quiet; verify's claims as they
finish."""

import os
import pty
import subprocess
import sys

import pytest

from quadsym import preset


def _run_with_terminal_stderr(argv, env):
    """Run ``quadsym argv`` with stderr on a pseudo-terminal; (exit code, stdout, what the terminal showed)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "quadsym", *argv], stdout=subprocess.PIPE, stderr=slave, env=env)
    os.close(slave)
    shown = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        shown += chunk
    out = proc.stdout.read()
    code = proc.wait(timeout=300)
    os.close(master)
    return code, out.decode(), shown.decode(errors="replace")


LONG = ["simulate", "--scenario", "hover", "--duration", "300"]


def test_terminal_shows_a_progress_bar(clean_env):
    code, out, shown = _run_with_terminal_stderr(LONG, clean_env)
    assert code == 0
    assert "simulating hover" in shown and "/300" in shown  # a bar over the 300 s simulated


@pytest.mark.parametrize("extra", [["--json"], ["--quiet"]])
def test_json_and_quiet_show_nothing_on_a_terminal(clean_env, extra):
    code, out, shown = _run_with_terminal_stderr(LONG + extra, clean_env)
    assert code == 0 and shown == ""


def test_a_pipe_shows_nothing(clean_env):
    done = subprocess.run([sys.executable, "-m", "quadsym", *LONG], capture_output=True, text=True, env=clean_env)
    assert done.returncode == 0 and done.stderr == ""


def test_the_api_is_quiet(capsys):
    from quadsym.missions.mission import simulate

    simulate(preset("ardrone2"), "hover", duration=20.0)
    assert capsys.readouterr().err == ""


def test_verify_reports_each_claim_as_it_is_decided():
    from quadsym.verify.certificate import certify

    seen = []
    cert = certify(preset("ardrone2"), fly=False, on_claim=seen.append)
    assert [c.name for c in seen] == [c.name for c in cert.claims] and len(seen) >= 10
