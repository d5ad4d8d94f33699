"""Bounded campaign inputs (issue 23, point 4): every case bounded in time (subprocess timeouts) and,
where a read or an allocation could grow, in memory (RLIMIT_AS in the child).

- ``--uncertainty /dev/zero`` and a FIFO are refused before any read (exit 2, one line);
- TOML the parser cannot take (arrays nested past the recursion limit, a 5000-digit int) and an
  int beyond a double's range are refused with exit 2 and one line;
- ``--flights 10^9`` is refused from the memory estimate before anything is built;
- ``--workers 1000`` flies on the usable cores at most, and the JSON says how many were used;
- batches are made as they are submitted, never all at once.
"""

import json
import os
import subprocess
import sys

import pytest

from quadsym.common.errors import ParameterError

LIMIT_BYTES = 3 << 30  # address space of a child (B): imports fit, a read of /dev/zero or 10^9 batches do not


def _limited():
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (LIMIT_BYTES, LIMIT_BYTES))


def _run(quadsym_exe, env, *args, timeout=60):
    return subprocess.run([quadsym_exe, "campaign", *args], capture_output=True, text=True, env=env,
                          timeout=timeout, preexec_fn=_limited)


def _one_line(out, *words):
    assert out.returncode == 2 and out.stdout == "", (out.returncode, out.stdout, out.stderr[-2000:])
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr[-2000:]
    for word in words:
        assert word in lines[0], lines[0]


def _cli(*args):
    from quadsym.cli.main import main

    return main(list(args))


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_uncertainty_dev_zero_is_refused_before_reading(quadsym_exe, clean_env):
    _one_line(_run(quadsym_exe, clean_env, "--flights", "2", "--uncertainty", "/dev/zero"),
              "--uncertainty zero", "a regular file", "character device")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_uncertainty_fifo_is_refused_without_waiting_for_a_writer(quadsym_exe, clean_env, tmp_path):
    fifo = tmp_path / "u.toml"
    os.mkfifo(fifo)
    _one_line(_run(quadsym_exe, clean_env, "--flights", "2", "--uncertainty", str(fifo), timeout=30),
              "--uncertainty u.toml", "a regular file", "FIFO")


@pytest.mark.parametrize("text, words", [
    ("[mass]\ndist = \"fixed\"\nvalue = " + "[" * 100_000 + "]" * 100_000 + "\n", "nested too deep"),
    ("[mass]\ndist = \"fixed\"\nvalue = 1" + "0" * 5000 + "\n", "valid TOML"),           # past Python's 4300 digits
    ("[mass]\ndist = \"fixed\"\nvalue = 1" + "0" * 400 + "\n", "[mass] value"),           # parsed, beyond a double
    ("x" * ((1 << 20) + 1), "at most 1048576 bytes"),
])
def test_uncertainty_toml_python_cannot_take_exits_2_in_one_line(tmp_path, capsys, text, words):
    path = tmp_path / "u.toml"
    path.write_text(text)
    assert _cli("campaign", "--flights", "2", "--uncertainty", str(path)) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--uncertainty u.toml" in err and words in err, err[-500:]
    assert len(err) < 600  # the value is cut, not printed whole


def test_a_billion_flights_are_refused_from_the_memory_estimate(quadsym_exe, clean_env):
    # 10^9 records of RECORD_BYTES each: 4.8 TiB, far over the 2 GiB budget
    out = _run(quadsym_exe, clean_env, "--flights", str(10**9), "--workers", "2", timeout=60)
    _one_line(out, "--flights", "at most", "QUADSYM_CAMPAIGN_MEMORY_MB")
    from quadsym.campaign.run import RECORD_BYTES

    most = 2048 * (1 << 20) // RECORD_BYTES
    assert f"at most {most} flights" in out.stderr


def test_the_memory_budget_is_the_environment_s(monkeypatch):
    from quadsym.campaign.run import RECORD_BYTES, check_memory

    monkeypatch.setenv("QUADSYM_CAMPAIGN_MEMORY_MB", "1")
    most = (1 << 20) // RECORD_BYTES
    check_memory(most)
    with pytest.raises(ParameterError, match=f"at most {most} flights"):
        check_memory(most + 1)
    for bad in ("0", "-5", "1e3", "２"):  # the last a full-width digit
        monkeypatch.setenv("QUADSYM_CAMPAIGN_MEMORY_MB", bad)
        with pytest.raises(ParameterError, match="QUADSYM_CAMPAIGN_MEMORY_MB"):
            check_memory(1)


def test_batches_are_made_one_by_one(clean_env):
    # 10^12 flights: a list of their batches would not fit in the child's memory
    code = ("import itertools; from quadsym.campaign.run import _batches; "
            "print(list(itertools.islice(_batches(10**12, 8), 2)) == [list(range(64)), list(range(64, 128))])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=clean_env, timeout=60,
                         preexec_fn=_limited)
    assert out.returncode == 0 and out.stdout.strip() == "True", out.stderr[-2000:]


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="no CPU affinity here")
def test_usable_cores_are_the_affinity_not_the_machine(clean_env):
    # a child pinned to one core: os.cpu_count() still says every core of the machine
    code = "from quadsym.campaign.run import usable_cores; import os; os.sched_setaffinity(0, {0}); print(usable_cores())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=clean_env, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "1", out.stderr[-2000:]
    from quadsym.campaign.run import usable_cores

    assert usable_cores() == len(os.sched_getaffinity(0))


def test_a_thousand_workers_fly_on_the_usable_cores_and_say_so(monkeypatch, capsys):
    import quadsym.campaign.run as run

    monkeypatch.setattr(run, "usable_cores", lambda: 1)  # one core: the flights fly in this process
    assert _cli("campaign", "--flights", "3", "--scenario", "hover", "--duration", "10.5", "--workers", "1000",
                "--worst", "0", "--json") == 0
    report = json.loads(capsys.readouterr().out)
    assert report["workers"] == 1 and report["workers_requested"] == 1000 and report["flights"] == 3
