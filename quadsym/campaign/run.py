"""Run a campaign: its flights on this process, on local processes, or on a Dask cluster; then its summary.

The flights are split into batches, each a task (``quadsym.campaign.flights.fly_batch``)
that returns records of scalars only: memory grows with the number of flights by
one small record each, never by a trajectory, and is estimated before any flight
(:data:`RECORD_BYTES` per flight against :data:`MEMORY_BUDGET_MB`, which
``QUADSYM_CAMPAIGN_MEMORY_MB`` overrides). The batches are made as they are
submitted, never all at once. The records are put in flight
order, so the result depends on the spec alone, not on who flew what: flight
``k`` draws from ``SeedSequence(seed, spawn_key=(k,))``. The worst flights are
re-flown afterwards, by their index, to keep their paths.

- ``workers = 1`` (and no scheduler): this process, one flight after another.
- ``workers > 1``: a ``concurrent.futures.ProcessPoolExecutor`` with the
  ``spawn`` start method (safe with CasADi and threads; each worker imports
  quadsym and loads the compiled loop once, from the disk cache the parent
  filled first); at most the cores this process may run on
  (``os.sched_getaffinity``) and the flights. A killed worker's batches are
  flown again on a fresh pool (``quadsym.campaign.workers``).
- ``scheduler = "tcp://HOST:PORT"`` (or ``tls://`` with certificates): the same tasks
  on a Dask distributed cluster (``quadsym.campaign.cluster``); its workers need
  quadsym installed.

Bit-identical records need the same compiled loop everywhere: workers on
other machines must compile it with the same compiler and flags (or fall back
to CasADi's virtual machine, whose numbers may differ in the last bits).
"""

import math
import os
import time
from dataclasses import dataclass, field

import numpy as np

from quadsym.common.errors import ParameterError

__all__ = ["CampaignResult", "RECORD_BYTES", "MEMORY_BUDGET_MB", "usable_cores", "check_memory", "run_campaign",
           "summarise", "worst_flights"]

#: Memory one flight takes while its campaign is flown, summarised and written (bytes): its record
#: (a dict of 36 scalars: 1.6 KiB), its share of the summary, of ``CampaignResult.table()`` and of the
#: pandas table written; measured with ``tracemalloc`` over 20000 records: 4.4 KiB at the peak, rounded up.
RECORD_BYTES = 5120
#: Memory the records of one campaign may take (MiB): 2048 MiB is 419430 flights.
#: ``QUADSYM_CAMPAIGN_MEMORY_MB`` overrides it.
MEMORY_BUDGET_MB = 2048


@dataclass
class CampaignResult:
    """A flown campaign.

    Parameters
    ----------
    spec : CampaignSpec
        What was flown.
    records : list of dict
        One per flight, in flight order (``quadsym.campaign.flights.fly_flight``).
    summary : dict
        :func:`summarise` of the records.
    worst : dict
        Flight index -> SimulationResult of the worst flights (re-flown).
    wall_time_s : float
        Time the flights took (s), re-flights excluded.
    workers : int
        Processes (or Dask workers) that flew them.
    workers_requested : int
        Processes asked for (``workers`` is at most the usable cores and the flights).
    """

    spec: object
    records: list
    summary: dict
    worst: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    workers: int = 1
    workers_requested: int = 1

    def table(self):
        """The records as columns: name -> NumPy array (no pandas needed).

        Returns
        -------
        dict
            Column name -> array of one value per flight.
        """
        names = list(self.records[0])
        return {name: np.array([r[name] for r in self.records]) for name in names}


def _batches(n, parts):
    """Flight indices in ``parts`` or more contiguous batches, at most 64 flights each; made one by one."""
    size = max(1, min(64, math.ceil(n / max(1, parts))))
    return (list(range(start, min(n, start + size))) for start in range(0, n, size))


def usable_cores():
    """The cores this process may run on (``os.sched_getaffinity``; ``os.cpu_count`` where there is none).

    Returns
    -------
    int
        At least 1.
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def memory_budget_mb():
    """The records' memory budget (MiB): ``QUADSYM_CAMPAIGN_MEMORY_MB``, or :data:`MEMORY_BUDGET_MB`."""
    text = os.environ.get("QUADSYM_CAMPAIGN_MEMORY_MB")
    if text is None:
        return MEMORY_BUDGET_MB
    if not text.isascii() or not text.isdigit() or not 1 <= int(text) <= 1 << 30:
        raise ParameterError("QUADSYM_CAMPAIGN_MEMORY_MB", text, "a whole number of MiB from 1 to 2^30")
    return int(text)


def check_memory(flights, parameter="flights"):
    """Refuse a campaign whose records would not fit the memory budget, before anything is flown.

    Parameters
    ----------
    flights : int
        The campaign's flights.
    parameter : str
        The name the error gives them (``--flights`` from the CLI).

    Raises
    ------
    ParameterError
        ``flights * RECORD_BYTES`` over :func:`memory_budget_mb`.
    """
    budget = memory_budget_mb()
    most = budget * (1 << 20) // RECORD_BYTES
    if flights > most:
        raise ParameterError(parameter, flights, f"at most {most} flights (their records take about "
                                                 f"{RECORD_BYTES} bytes each, the budget is {budget} MiB: "
                                                 f"QUADSYM_CAMPAIGN_MEMORY_MB)")


def _warm_up(spec):
    """Compile (or load from the disk cache) the loop once here, before any worker asks for it."""
    from quadsym.campaign.flights import fly_flight, nominal_spec

    fly_flight(nominal_spec(spec), 0)


def _serial(spec, progress):
    from quadsym.campaign.flights import fly_flight

    records = []
    for k in range(spec.flights):
        records.append(fly_flight(spec, k))
        progress(1)
    return records


def worst_flights(records, count):
    """Indices of the ``count`` worst flights: failed ones first, then by largest position error.

    Parameters
    ----------
    records : list of dict
        The campaign's records.
    count : int
        How many.

    Returns
    -------
    list of int
        Flight indices, worst first.
    """
    def badness(r):
        error = r["max_error_m"] if math.isfinite(r["max_error_m"]) else math.inf
        return (not r["failed"], -error, r["flight"])

    return [r["flight"] for r in sorted(records, key=badness)[:count]]


def summarise(spec, records, confidence=0.95):
    """The summary of a campaign's records.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    records : list of dict
        Its records.
    confidence : float
        Confidence level of the bounds, in (0, 1).

    Returns
    -------
    dict
        ``flights``, ``successes``, ``success_rate``, ``confidence``,
        ``clopper_pearson`` and ``wilson`` (two-sided intervals),
        ``lower_bound`` (one-sided Clopper-Pearson), ``failures`` (count per
        kind), ``metrics`` (quantiles per metric, ``quadsym.campaign.stats``)
        and ``worst`` (index, seed, failure and largest error of the 10 worst flights).
    """
    from quadsym.campaign.flights import METRICS
    from quadsym.campaign.stats import binomial_interval, lower_bound, quantiles

    n = len(records)
    successes = sum(1 for r in records if not r["failed"])
    kinds = {}
    for r in records:
        if r["failed"]:
            kinds[r["failure"]] = kinds.get(r["failure"], 0) + 1
    by_index = {r["flight"]: r for r in records}
    return {
        "flights": n, "successes": successes, "success_rate": successes / n, "confidence": confidence,
        "clopper_pearson": list(binomial_interval(successes, n, confidence, "clopper-pearson")),
        "wilson": list(binomial_interval(successes, n, confidence, "wilson")),
        "lower_bound": lower_bound(successes, n, confidence),
        "failures": dict(sorted(kinds.items())),
        "metrics": {name: {"unit": unit, **quantiles([r[name] for r in records])} for name, unit in METRICS.items()},
        "worst": [{"flight": k, "seed": by_index[k]["seed"], "failure": by_index[k]["failure"],
                   "max_error_m": by_index[k]["max_error_m"]} for k in worst_flights(records, 10)],
    }


def run_campaign(spec, workers=1, scheduler=None, progress=None, keep_worst=5, security=None,
                 connect_timeout=None, worker_timeout=None):
    """Fly every flight of ``spec`` and summarise them.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    workers : int
        Local processes (>= 1), at most the usable cores (:func:`usable_cores`) and the flights;
        ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://HOST:PORT``, or ``tls://HOST:PORT``)
        to fly the flights on (``quadsym.campaign.cluster``).
    progress : callable, optional
        ``progress(n)`` after every ``n`` flights done (a progress bar's ``update``).
    keep_worst : int
        How many of the worst flights to re-fly and keep whole (>= 0).
    security : str, os.PathLike or distributed.security.Security, optional
        With a ``tls://`` scheduler: its certificates (a TOML file of ``ca_file``, ``cert``,
        ``key``); None: Dask's configuration (``DASK_DISTRIBUTED__COMM__TLS__*``).
    connect_timeout : float, optional
        Seconds to reach the scheduler and hear its handshake (s); default
        ``quadsym.campaign.cluster.CONNECT_TIMEOUT``.
    worker_timeout : float, optional
        Seconds the cluster may have no worker before the campaign fails (s); default
        ``quadsym.campaign.cluster.WORKER_TIMEOUT``.

    Returns
    -------
    CampaignResult
        Records in flight order, the summary and the worst flights.

    Raises
    ------
    ParameterError
        Bad arguments, or more flights than the memory budget holds (:func:`check_memory`).
    quadsym.campaign.workers.CampaignFailure
        A local batch killed its worker more than ``MAX_RETRIES`` times again, or the Dask
        cluster did not answer, was lost or had no worker left (an ``OSError``).
    """
    from numbers import Integral

    from quadsym.campaign.flights import fly_flight

    if isinstance(workers, bool) or not isinstance(workers, Integral) or workers < 1:
        raise ParameterError("workers", workers, "an integer >= 1")
    if isinstance(keep_worst, bool) or not isinstance(keep_worst, Integral) or keep_worst < 0:
        raise ParameterError("keep_worst", keep_worst, "an integer >= 0")
    check_memory(spec.flights)
    progress = progress or (lambda n: None)
    requested = int(workers)
    if scheduler is not None:
        from quadsym.campaign.cluster import CONNECT_TIMEOUT, WORKER_TIMEOUT, check_scheduler, fly_on_cluster
        from quadsym.common.checks import positive

        check_scheduler(scheduler, security)
        connect_timeout = positive("connect_timeout", CONNECT_TIMEOUT if connect_timeout is None else connect_timeout,
                                   "s")
        worker_timeout = positive("worker_timeout", WORKER_TIMEOUT if worker_timeout is None else worker_timeout, "s")
        start = time.perf_counter()
        records, workers = fly_on_cluster(spec, lambda parts: _batches(spec.flights, parts), scheduler, progress,
                                          security, connect_timeout, worker_timeout)
    else:
        workers = min(requested, usable_cores(), spec.flights)
        start = time.perf_counter()
        if workers > 1:
            from quadsym.campaign.workers import fly_processes

            _warm_up(spec)
            records = fly_processes(spec, _batches(spec.flights, 4 * workers), workers, progress)
        else:
            records = _serial(spec, progress)
    wall = time.perf_counter() - start
    records.sort(key=lambda r: r["flight"])
    worst = {k: fly_flight(spec, k, keep=True)[1] for k in worst_flights(records, keep_worst)}
    worst = {k: flight for k, flight in worst.items() if flight is not None}  # a diverged flight has no path
    return CampaignResult(spec, records, summarise(spec, records), worst, wall, workers, requested)
