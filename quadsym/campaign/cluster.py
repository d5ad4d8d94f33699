"""The flights on a Dask distributed cluster: the address checked, TLS, a handshake within a deadline, timeouts.

- The address is ``tcp://HOST:PORT`` or ``tls://HOST:PORT`` (checked before any
  connection; ``inproc://`` reaches only a scheduler in this very process).
- ``tls://`` takes its certificates from a small TOML file (``--scheduler-security
  FILE``: ``ca_file``, ``cert``, ``key``) or from Dask's own configuration
  (``DASK_DISTRIBUTED__COMM__TLS__CA_FILE``, ``..._TLS__CLIENT__CERT``,
  ``..._TLS__CLIENT__KEY``), passed to ``distributed.Client(security=...)``.
- Before a ``Client`` is made, one connection asks the endpoint who it is
  (Dask's ``identity`` call), the TCP connection, Dask's handshake and the answer
  all within ``connect_timeout``: an endpoint that accepts TCP but does not
  speak Dask (a web server, a listener that never answers) is refused in that
  time instead of hanging.
- While the flights fly, a cluster left without a worker for ``worker_timeout``
  seconds, and a scheduler lost (the client closed after Dask's own reconnection
  attempts), end the campaign with :class:`CampaignFailure`. Dask flies a dead
  worker's tasks again on another worker by itself (``distributed.scheduler.allowed-failures``
  times); records depend on flight indices alone, so they do not change.

Dask moves pickles: whoever can reach the scheduler runs code on its workers
(``docs/dask-security.md``).
"""

import os
import time

from quadsym.campaign.workers import CampaignFailure, describe, fly_batch_task
from quadsym.common.errors import ParameterError

__all__ = ["CONNECT_TIMEOUT", "WORKER_TIMEOUT", "check_scheduler", "load_security", "fly_on_cluster"]

#: Seconds to connect to the scheduler and hear its handshake (s).
CONNECT_TIMEOUT = 10.0
#: Seconds a cluster may go without any worker before the campaign gives up (s).
WORKER_TIMEOUT = 60.0

_SCHEMES = ("tcp", "tls")
_SECURITY_KEYS = {"ca_file": "the certificate authority that signed the scheduler's certificate (PEM)",
                  "cert": "this client's certificate (PEM)", "key": "this client's private key (PEM)"}
_ADDRESS = "an address tcp://HOST:PORT or tls://HOST:PORT of a Dask scheduler"


def _tls_configured():
    """Whether Dask's configuration (``DASK_DISTRIBUTED__COMM__TLS__*``) names a CA file and a client certificate."""
    import dask

    return bool(dask.config.get("distributed.comm.tls.ca-file", None)) and \
        bool(dask.config.get("distributed.comm.tls.client.cert", None))


def check_scheduler(address, security=None):
    """A scheduler address checked without connecting.

    Parameters
    ----------
    address : str
        ``tcp://HOST:PORT`` or ``tls://HOST:PORT``.
    security : str, os.PathLike, distributed.security.Security or None
        Certificates for ``tls://``; None: Dask's configuration.

    Returns
    -------
    str
        The address.

    Raises
    ------
    ParameterError
        Not a string, another scheme (``inproc://``, ``ucx://``, none), no host, a port that is
        not 1-65535, ``tls://`` with no certificates, or certificates with ``tcp://``.
    """
    from urllib.parse import urlsplit

    if not isinstance(address, str) or "://" not in address:
        raise ParameterError("--scheduler", address, _ADDRESS)
    scheme = address.split("://", 1)[0].lower()
    if scheme == "inproc":
        raise ParameterError("--scheduler", address, _ADDRESS + " (inproc:// reaches only a scheduler inside "
                                                                 "this process)")
    if scheme not in _SCHEMES:
        raise ParameterError("--scheduler", address, _ADDRESS)
    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError:
        raise ParameterError("--scheduler", address, _ADDRESS + " (PORT from 1 to 65535)") from None
    if not parts.hostname or port is None or not 1 <= port <= 65535 or parts.path not in ("", "/") \
            or parts.query or parts.fragment or parts.username is not None:
        raise ParameterError("--scheduler", address, _ADDRESS + " (PORT from 1 to 65535)")
    if scheme == "tls" and security is None and not _tls_configured():
        raise ParameterError("--scheduler", address, "a tls:// address with certificates: --scheduler-security FILE "
                                                     "or DASK_DISTRIBUTED__COMM__TLS__CA_FILE and "
                                                     "DASK_DISTRIBUTED__COMM__TLS__CLIENT__CERT (and __KEY)")
    if scheme == "tcp" and security is not None:
        raise ParameterError("--scheduler-security", os.fspath(security) if isinstance(security, (str, os.PathLike))
                             else security, "used with a tls:// scheduler address (tcp:// is not encrypted)")
    return address


def load_security(path):
    """The TLS certificates of a ``--scheduler-security`` TOML file, as a ``distributed.security.Security``.

    The file holds paths, relative ones to the file's folder::

        ca_file = "ca.pem"        # the authority that signed the scheduler's (and workers') certificates
        cert = "client.pem"       # this client's certificate
        key = "client-key.pem"    # its private key (optional when cert holds both)

    Parameters
    ----------
    path : str or os.PathLike
        The file (at most 1 MiB, ``quadsym.common.small_files``).

    Returns
    -------
    distributed.security.Security
        With ``require_encryption=True``.

    Raises
    ------
    ParameterError
        Not a small regular TOML file, an unknown or missing key, or a path that is not a regular file.
    OSError
        The file cannot be read.
    """
    from pathlib import Path

    from distributed.security import Security

    from quadsym.common.small_files import load_small_toml

    where = f"--scheduler-security {Path(path).name}"
    data = load_small_toml(path, where)
    unknown = sorted(set(data) - set(_SECURITY_KEYS))
    if unknown:
        raise ParameterError(f"{where}: {unknown[0]}", data[unknown[0]], "one of the keys " + ", ".join(_SECURITY_KEYS))
    files = {}
    for key, what in _SECURITY_KEYS.items():
        value = data.get(key)
        if value is None and key == "key":
            continue
        if not isinstance(value, str) or not value:
            raise ParameterError(f"{where}: {key}", value, f"the path of {what}")
        file = Path(path).parent / value
        if not file.is_file():
            raise ParameterError(f"{where}: {key}", value, f"the path of an existing file: {what}")
        files[key] = str(file)
    return Security(tls_ca_file=files["ca_file"], tls_client_cert=files["cert"], tls_client_key=files.get("key"),
                    require_encryption=True)


def _security(address, security):
    """``security`` as a Security object (or None for tcp://)."""
    if not address.lower().startswith("tls://"):
        return None
    from distributed.security import Security

    if security is None:
        return Security()  # Dask's configuration: DASK_DISTRIBUTED__COMM__TLS__*
    if isinstance(security, Security):
        return security
    return load_security(security)


def _handshake(address, security, timeout):
    """What the endpoint says it is, Dask's handshake included, within ``timeout`` seconds (on its own loop)."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    from distributed.comm import connect

    args = security.get_connection_args("client") if security is not None else {}

    async def ask():
        comm = await connect(address, timeout=timeout, **args)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    def run():
        return asyncio.run(asyncio.wait_for(ask(), timeout))

    with ThreadPoolExecutor(1) as thread:  # its own event loop, whatever loop the caller runs
        return thread.submit(run).result()


def _connect(address, security, timeout):
    """A ``distributed.Client`` of a scheduler that answered the handshake."""
    import asyncio

    from distributed import Client

    start = time.monotonic()
    try:
        reply = _handshake(address, security, timeout)
    except (asyncio.TimeoutError, TimeoutError):
        raise CampaignFailure(f"--scheduler {address}: no Dask scheduler answered within {timeout:g} s (an endpoint "
                              f"that accepts connections but does not speak Dask?)") from None
    except Exception as exc:  # refused, reset, closed mid-handshake, a TLS error, a reply that is not Dask's
        reason = " ".join(str(exc).split())[:200] or type(exc).__name__
        raise CampaignFailure(f"--scheduler {address}: cannot reach a Dask scheduler ({reason})") from None
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        raise CampaignFailure(f"--scheduler {address}: the endpoint answered but is not a Dask scheduler")
    left = max(1.0, timeout - (time.monotonic() - start))
    try:
        return Client(address, security=security, timeout=left, set_as_default=False)
    except Exception as exc:
        reason = " ".join(str(exc).split())[:200] or type(exc).__name__
        raise CampaignFailure(f"--scheduler {address}: could not connect a client ({reason})") from None


def _workers(client):
    """Workers and threads the scheduler has now: (count, threads); None when it cannot be asked."""
    try:
        info = client.scheduler_info()
    except Exception:
        return None
    workers = info.get("workers", {})
    count = info.get("n_workers", len(workers))
    threads = info.get("total_threads", sum(w.get("nthreads", 1) for w in workers.values()))
    return count, threads


def fly_on_cluster(spec, make_batches, address, progress, security=None, connect_timeout=CONNECT_TIMEOUT,
                   worker_timeout=WORKER_TIMEOUT):
    """Fly ``batches`` on the Dask cluster at ``address``.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    make_batches : callable
        ``make_batches(parts)``: an iterator of ``parts`` or more batches of flight indices; called
        with four times the cluster's threads, consumed as the cluster frees up (twice its threads
        in flight).
    address : str
        Checked by :func:`check_scheduler`.
    progress : callable
        ``progress(n)`` after every ``n`` flights done.
    security : str, os.PathLike, distributed.security.Security or None
        TLS certificates for ``tls://`` (a file for :func:`load_security`); None: Dask's configuration.
    connect_timeout : float
        Seconds to connect and hear the scheduler's handshake (s).
    worker_timeout : float
        Seconds without any worker before giving up (s).

    Returns
    -------
    records : list of dict
        In the order they came back.
    workers : int
        Workers of the cluster when the flights began.

    Raises
    ------
    CampaignFailure
        No Dask scheduler answers, the scheduler was lost, no worker was left for ``worker_timeout``,
        or Dask gave up on a batch whose workers died more than ``allowed-failures`` times.
    """
    import threading

    from distributed import KilledWorker

    client = _connect(address, _security(address, security), connect_timeout)
    records = []
    with client:
        count, threads = _workers(client) or (0, 0)
        window = max(2, 2 * threads)
        batches = iter(make_batches(4 * max(1, threads)))
        pending, more, alone_since, lost_since = {}, True, None, None
        finished = threading.Event()  # set by each future as it finishes; looked at every second at least
        while True:
            while more and len(pending) < window:
                batch = next(batches, None)
                if batch is None:
                    more = False
                else:
                    future = client.submit(fly_batch_task, spec, batch, pure=False)
                    pending[future] = batch
                    future.add_done_callback(lambda _: finished.set())
            if not pending:
                return records, max(1, count)
            finished.wait(1.0)
            finished.clear()
            done = [f for f in pending if f.done()]
            for future in done:
                batch = pending.pop(future)
                if future.status == "cancelled" or client.status in ("closing", "closed"):
                    raise CampaignFailure(f"--scheduler {address}: lost the Dask scheduler; {len(records)} of "
                                          f"{spec.flights} flights flown, the campaign was not finished")
                try:
                    got = future.result()
                except KilledWorker:
                    import dask

                    allowed = dask.config.get("distributed.scheduler.allowed-failures", "?")
                    raise CampaignFailure(f"--scheduler {address}: Dask gave up on {describe(batch, spec)}: workers "
                                          f"died while it was on them (more than distributed.scheduler."
                                          f"allowed-failures = {allowed} times); {len(records)} of {spec.flights} "
                                          f"flights flown, the campaign was not finished") from None
                records.extend(got)
                progress(len(got))
            now = time.monotonic()
            if client.status != "running":
                lost_since = lost_since or now
                if now - lost_since > connect_timeout:
                    raise CampaignFailure(f"--scheduler {address}: lost the Dask scheduler; {len(records)} of "
                                          f"{spec.flights} flights flown, the campaign was not finished")
                continue
            lost_since = None
            if done:
                alone_since = None  # a batch came back: some worker is there
                continue
            workers = _workers(client)  # asked only when nothing came back for a second
            if workers is not None and workers[0] == 0:
                alone_since = alone_since or now
                if now - alone_since > worker_timeout:
                    raise CampaignFailure(f"--scheduler {address}: no Dask worker left for {worker_timeout:g} s; "
                                          f"{len(records)} of {spec.flights} flights flown, the campaign was "
                                          f"not finished")
            else:
                alone_since = None
