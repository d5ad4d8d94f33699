"""Campaigns that survive faults (issue 23, points 5 and 6), every address on the loopback, every case bounded
in time (subprocess timeouts; Dask timeouts of a few seconds).

- a local worker killed on a batch (fault injection: the worker SIGKILLs itself the first time) is replaced,
  the batch flown again, and the records equal those of a campaign nobody killed (flown in this process);
- a batch that kills its worker every time fails the campaign in one line naming it, exit 2, and the files
  already in ``--out`` stay as they were;
- Dask: an endpoint that accepts TCP but is not Dask (a web server, a listener that never answers) gives exit
  2 and one line within 30 s; ``inproc://``, ``tls://`` without certificates and malformed addresses one line
  at once; all workers lost, and the scheduler lost, end the campaign in one line instead of hanging; a Dask
  worker killed on a batch is replaced by its nanny, and the records do not change; a batch Dask gives up on
  (its workers died more than ``allowed-failures`` times) is named;
- TLS: a LocalCluster on 127.0.0.1 with certificates made here (openssl), reached with ``--scheduler-security``
  and with Dask's ``DASK_DISTRIBUTED__COMM__TLS__*`` configuration; a bad security file exits 2 naming the key.
"""

import json
import os
import shutil
import socket
import subprocess
import sys
import time

import pytest

from quadsym import preset
from quadsym.campaign.flights import CampaignSpec, same_record
from quadsym.campaign.run import run_campaign

SPEC = CampaignSpec(preset("ardrone2"), 8, "hover", seed=5, duration=10.5)
KILLED = 4  # the batch whose first flight is 4 kills its worker (batches of 1 on 2 processes, of 2 on 1 Dask thread)
FLOWN = ("--flights", "8", "--scenario", "hover", "--duration", "10.5", "--seed", "5", "--worst", "0")


@pytest.fixture(scope="module")
def clean():
    """The records of a campaign nobody killed, flown in this process."""
    return run_campaign(SPEC, workers=1, keep_worst=0).records


def _same(a, b):
    return len(a) == len(b) and all(same_record(x, y) for x, y in zip(a, b))


def _one_line(out, *words):
    assert out.returncode == 2 and out.stdout == "", (out.returncode, out.stdout, out.stderr[-3000:])
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr[-3000:]
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def _cli(*args):
    from quadsym.cli.main import main

    return main(list(args))


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _need_two_cores():
    if hasattr(os, "sched_getaffinity") and len(os.sched_getaffinity(0)) < 2:
        pytest.skip("one usable core: the campaign flies in one process, no worker to kill")


# --- local worker processes -----------------------------------------------------------------------

def test_a_killed_local_worker_s_batch_is_flown_again_with_the_same_records(clean, monkeypatch, tmp_path):
    import quadsym.campaign.run as run

    monkeypatch.setattr(run, "usable_cores", lambda: 2, raising=False)  # two processes even on one core
    marker = tmp_path / "killed"
    monkeypatch.setenv("QUADSYM_FAULT_KILL_BATCH", f"{KILLED}:{marker}")
    result = run_campaign(SPEC, workers=2, keep_worst=0)
    assert marker.exists()  # a worker did die on the batch
    assert result.workers == 2 and _same(result.records, clean)
    assert result.summary == run.summarise(SPEC, clean)


def test_a_batch_that_always_kills_its_worker_fails_in_one_line_keeping_the_files(quadsym_exe, clean_env,
                                                                                 tmp_path):
    _need_two_cores()
    out = tmp_path / "c"
    out.mkdir()
    before = {"campaign.json": b'{"an earlier": "campaign"}', "notes.txt": b"the user's"}
    for name, data in before.items():
        (out / name).write_bytes(data)
    env = {**clean_env, "QUADSYM_FAULT_KILL_BATCH": str(KILLED)}
    done = subprocess.run([quadsym_exe, "campaign", *FLOWN, "--workers", "2", "--out", str(out), "--force"],
                          capture_output=True, text=True, env=env, timeout=120)
    _one_line(done, "died 3 times", f"flight {KILLED} ", "seed 5", "2 retries")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


# --- Dask: endpoints that are not Dask, addresses, lost workers and scheduler -----------------------------

def test_a_web_server_is_not_a_scheduler(quadsym_exe, clean_env):
    port = _free_port()
    server = subprocess.Popen([sys.executable, "-m", "http.server", "--bind", "127.0.0.1", str(port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(200):  # until it listens (10 s at most)
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            time.sleep(0.05)
        done = subprocess.run([quadsym_exe, "campaign", *FLOWN, "--scheduler", f"tcp://127.0.0.1:{port}"],
                              capture_output=True, text=True, env=clean_env, timeout=30)  # the default timeouts
    finally:
        server.kill()
        server.wait(timeout=10)
    _one_line(done, f"--scheduler tcp://127.0.0.1:{port}", "Dask scheduler")


def test_a_listener_that_never_answers_is_refused_within_the_connect_timeout(quadsym_exe, clean_env):
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        address = f"tcp://127.0.0.1:{listener.getsockname()[1]}"
        done = subprocess.run([quadsym_exe, "campaign", *FLOWN, "--scheduler", address, "--connect-timeout", "2"],
                              capture_output=True, text=True, env=clean_env, timeout=30)
    _one_line(done, f"--scheduler {address}", "no Dask scheduler answered within 2 s")


@pytest.mark.parametrize("address, words", [
    ("inproc://127.0.0.1/1/1", "inproc:// reaches only"),
    ("tls://127.0.0.1:9", "--scheduler-security FILE"),
    ("tcp://127.0.0.1:notaport", "PORT from 1 to 65535"),
    ("tcp://127.0.0.1:0", "PORT from 1 to 65535"),
    ("tcp://:8786", "PORT from 1 to 65535"),
    ("ucx://127.0.0.1:8786", "tcp://HOST:PORT or tls://HOST:PORT"),
])
def test_addresses_dask_cannot_use_exit_2_in_one_line_at_once(address, words, capsys):
    assert _cli("campaign", *FLOWN, "--scheduler", address) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--scheduler" in err and words in err, err[-2000:]


def _local_cluster(**options):
    from distributed import LocalCluster

    defaults = dict(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                    dashboard_address=None)
    return LocalCluster(**{**defaults, **options})


def test_a_dask_worker_s_address_is_not_a_scheduler_s():
    from quadsym.campaign.workers import CampaignFailure

    with _local_cluster() as cluster:
        worker = next(iter(cluster.scheduler.workers))  # it speaks Dask, but it is a worker
        with pytest.raises(CampaignFailure, match="answered but is not a Dask scheduler"):
            run_campaign(SPEC, scheduler=worker, keep_worst=0, connect_timeout=5)


def test_losing_every_worker_ends_the_campaign_after_the_worker_timeout():
    from quadsym.campaign.workers import CampaignFailure

    with _local_cluster() as cluster:
        def progress(n):
            cluster.scale(0)  # every worker gone after the first batch, before the next ones are submitted
            for _ in range(200):
                if not cluster.scheduler.workers:
                    break
                time.sleep(0.05)

        with pytest.raises(CampaignFailure, match="no Dask worker left for 2 s"):
            run_campaign(SPEC, scheduler=cluster.scheduler_address, keep_worst=0, progress=progress,
                         connect_timeout=3, worker_timeout=2)


def test_losing_the_scheduler_ends_the_campaign_in_one_message():
    from quadsym.campaign.workers import CampaignFailure

    with _local_cluster() as cluster:
        def progress(n):
            cluster.close(timeout=10)  # the scheduler and its worker gone after the first batch

        with pytest.raises(CampaignFailure, match="lost the Dask scheduler") as info:
            run_campaign(SPEC, scheduler=cluster.scheduler_address, keep_worst=0, progress=progress,
                         connect_timeout=3, worker_timeout=30)
        assert "\n" not in str(info.value)


def test_a_killed_dask_worker_is_replaced_and_the_records_do_not_change(clean, monkeypatch, tmp_path):
    marker = tmp_path / "killed"
    monkeypatch.setenv("QUADSYM_FAULT_KILL_BATCH", f"{KILLED}:{marker}")  # seen by the worker processes only
    with _local_cluster(processes=True) as cluster:
        result = run_campaign(SPEC, scheduler=cluster.scheduler_address, keep_worst=0, connect_timeout=10,
                              worker_timeout=30)
    assert marker.exists() and _same(result.records, clean)


def test_a_batch_dask_gives_up_on_is_named_in_one_message(monkeypatch):
    import dask

    from quadsym.campaign.workers import CampaignFailure

    monkeypatch.setenv("QUADSYM_FAULT_KILL_BATCH", str(KILLED))  # every time: the nanny's new worker dies too
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):  # Dask gives up on the first death
        with _local_cluster(processes=True) as cluster:
            # the batch that died, or one queued on the same worker: Dask counts a death against both
            with pytest.raises(CampaignFailure, match=r"Dask gave up on the batch of flights \d+-\d+ \(seed 5\)"):
                run_campaign(SPEC, scheduler=cluster.scheduler_address, keep_worst=0, connect_timeout=10,
                             worker_timeout=30)


# --- Dask over TLS ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def certificates(tmp_path_factory):
    """A certificate authority and one certificate it signed for 127.0.0.1 (scheduler, workers and client)."""
    if shutil.which("openssl") is None:
        pytest.skip("openssl is needed to make the test certificates")
    d = tmp_path_factory.mktemp("tls")
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    (d / "ext.cnf").write_text("subjectAltName=IP:127.0.0.1\n")
    for command in (
        ["openssl", "req", "-x509", *ec, "-keyout", "ca-key.pem", "-out", "ca.pem", "-days", "2",
         "-subj", "/CN=quadsym test authority"],
        ["openssl", "req", *ec, "-keyout", "key.pem", "-out", "cert.csr", "-subj", "/CN=127.0.0.1"],
        ["openssl", "x509", "-req", "-in", "cert.csr", "-CA", "ca.pem", "-CAkey", "ca-key.pem", "-CAcreateserial",
         "-out", "cert.pem", "-days", "2", "-extfile", "ext.cnf"],
    ):
        subprocess.run(command, cwd=d, check=True, capture_output=True, timeout=60)
    (d / "security.toml").write_text('ca_file = "ca.pem"\ncert = "cert.pem"\nkey = "key.pem"\n')
    return d


@pytest.fixture(scope="module")
def tls_cluster(certificates):
    from distributed.security import Security

    ca, cert, key = (str(certificates / name) for name in ("ca.pem", "cert.pem", "key.pem"))
    security = Security(tls_ca_file=ca, tls_scheduler_cert=cert, tls_scheduler_key=key, tls_worker_cert=cert,
                        tls_worker_key=key, tls_client_cert=cert, tls_client_key=key, require_encryption=True)
    with _local_cluster(protocol="tls", security=security) as cluster:
        assert cluster.scheduler_address.startswith("tls://127.0.0.1:")
        yield cluster


def test_tls_with_a_security_file(tls_cluster, certificates, clean):
    result = run_campaign(SPEC, scheduler=tls_cluster.scheduler_address, keep_worst=0,
                          security=certificates / "security.toml", connect_timeout=10)
    assert _same(result.records, clean)


def test_tls_with_dask_s_configuration_from_the_environment(tls_cluster, certificates, quadsym_exe, clean_env):
    env = {**clean_env, "DASK_DISTRIBUTED__COMM__TLS__CA_FILE": str(certificates / "ca.pem"),
           "DASK_DISTRIBUTED__COMM__TLS__CLIENT__CERT": str(certificates / "cert.pem"),
           "DASK_DISTRIBUTED__COMM__TLS__CLIENT__KEY": str(certificates / "key.pem")}
    done = subprocess.run([quadsym_exe, "campaign", "--flights", "2", "--scenario", "hover", "--duration", "10.5",
                           "--worst", "0", "--scheduler", tls_cluster.scheduler_address, "--json"],
                          capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    assert json.loads(done.stdout)["flights"] == 2


@pytest.mark.parametrize("text, words", [
    ('ca_file = "ca.pem"\ncert = "cert.pem"\nkey = "key.pem"\ncode = "x"\n', "code"),
    ('ca_file = "ca.pem"\n', "cert"),
    ('ca_file = "nowhere.pem"\ncert = "cert.pem"\n', "ca_file"),
    ('ca_file = ' + "[" * 50_000 + "]" * 50_000 + "\n", "nested too deep"),
])
def test_a_bad_security_file_exits_2_naming_the_key(certificates, tmp_path, capsys, text, words):
    path = certificates / f"bad{abs(hash(text)) % 1000}.toml"
    path.write_text(text)
    assert _cli("campaign", *FLOWN, "--scheduler", "tls://127.0.0.1:9", "--scheduler-security", str(path),
                "--connect-timeout", "2") == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and f"--scheduler-security {path.name}" in err and words in err, err
