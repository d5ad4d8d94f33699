"""Run a campaign: its flights on this process, on local processes, or on a Dask cluster; then its summary.

The flights are split into batches, each a task (``quadsym.campaign.flights.fly_batch``)
that returns records of scalars only: memory grows with the number of flights by
one small record each, never by a trajectory. The records are put in flight
order, so the result depends on the spec alone, not on who flew what: flight
``k`` draws from ``SeedSequence(seed, spawn_key=(k,))``. The worst flights are
re-flown afterwards, by their index, to keep their paths.

- ``workers = 1`` (and no scheduler): this process, ``spec.batch_size`` flights at a time side by side.
- ``workers > 1``: a ``concurrent.futures.ProcessPoolExecutor`` with the
  ``spawn`` start method (safe with CasADi and threads; each worker imports
  quadsym and loads the compiled loop once, from the disk cache the parent
  filled first).
- ``scheduler = "tcp://HOST:PORT"``: the same tasks on a Dask distributed
  cluster (``distributed.Client``); its workers need quadsym installed.

Bit-identical records need the same compiled loop everywhere: workers on
other machines must compile it with the same compiler and flags (or fall back
to CasADi's virtual machine, whose numbers may differ in the last bits).
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from quadsym.common.errors import ParameterError

__all__ = ["CampaignResult", "run_campaign", "summarise", "worst_flights"]


@dataclass
class CampaignResult:
    """A flown campaign.

    Parameters
    ----------
    spec : CampaignSpec
        What was flown.
    records : FlightTable
        One per flight, in flight order (``quadsym.campaign.flights.fly_flight``); iterates dicts.
    summary : dict
        :func:`summarise` of the records.
    worst : dict
        Flight index -> SimulationResult of the worst flights (re-flown).
    wall_time_s : float
        Time the flights took (s), re-flights excluded.
    workers : int
        Processes (or Dask workers) that flew them.
    """

    spec: object
    records: list
    summary: dict
    worst: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    workers: int = 1

    def table(self):
        """The records as columns: name -> NumPy array (no pandas needed).

        Returns
        -------
        dict
            Column name -> array of one value per flight.
        """
        if hasattr(self.records, "columns"):  # a quadsym.campaign.files.FlightTable
            return self.records.columns()
        names = list(self.records[0])
        return {name: np.array([r[name] for r in self.records]) for name in names}


def _batches(n, parts, largest=64):
    """Flight indices in ``parts`` or more contiguous batches, at most ``largest`` flights each."""
    size = max(1, min(largest, math.ceil(n / max(1, parts))))
    return [list(range(start, min(n, start + size))) for start in range(0, n, size)]


def _warm_up(spec):
    """Compile (or load from the disk cache) the loop once here, before any worker asks for it."""
    from quadsym.campaign.flights import fly_flight, nominal_spec

    fly_flight(nominal_spec(spec), 0)


def _serial(spec, progress, records):
    from quadsym.campaign.flights import fly_batch

    for batch in _batches(spec.flights, 1, spec.batch_size):
        records.extend(fly_batch(spec, batch))
        progress(len(batch))
    return records


def _processes(spec, workers, progress, records):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from quadsym.campaign.flights import fly_batch

    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = [pool.submit(fly_batch, spec, batch) for batch in _batches(spec.flights, 4 * workers, spec.batch_size)]
        for future in as_completed(futures):
            done = future.result()
            records.extend(done)
            progress(len(done))
    return records


def _dask(spec, scheduler, progress, records):
    try:
        from distributed import Client
    except ImportError:
        raise ParameterError("scheduler", scheduler, "used with dask[distributed] installed "
                                                     "(pip install 'quadsym[campaign]')") from None

    from quadsym.campaign.flights import fly_batch

    with Client(scheduler, set_as_default=False) as client:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        futures = [client.submit(fly_batch, spec, batch, pure=False)
                   for batch in _batches(spec.flights, 4 * workers, spec.batch_size)]
        for future in futures:  # in order: the progress lags the fastest worker by a batch at most
            done = future.result()
            records.extend(done)
            progress(len(done))
    return records, workers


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

    import heapq

    return [r["flight"] for r in heapq.nsmallest(count, records, key=badness)]  # sorted()[:count], in O(count) memory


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
    worst = worst_flights(records, 10)
    by_index = {r["flight"]: r for r in records if r["flight"] in worst}
    return {
        "flights": n, "successes": successes, "success_rate": successes / n, "confidence": confidence,
        "clopper_pearson": list(binomial_interval(successes, n, confidence, "clopper-pearson")),
        "wilson": list(binomial_interval(successes, n, confidence, "wilson")),
        "lower_bound": lower_bound(successes, n, confidence),
        "failures": dict(sorted(kinds.items())),
        "metrics": {name: {"unit": unit, **quantiles([r[name] for r in records])} for name, unit in METRICS.items()},
        "worst": [{"flight": k, "seed": by_index[k]["seed"], "failure": by_index[k]["failure"],
                   "max_error_m": by_index[k]["max_error_m"]} for k in worst],
    }


def run_campaign(spec, workers=1, scheduler=None, progress=None, keep_worst=5, table=None):
    """Fly every flight of ``spec`` and summarise them.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    workers : int
        Local processes (>= 1); ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://HOST:PORT``) to fly the flights on.
    progress : callable, optional
        ``progress(n)`` after every ``n`` flights done (a progress bar's ``update``).
    keep_worst : int
        How many of the worst flights to re-fly and keep whole (>= 0).
    table : FlightTable, optional
        Where the records go as the batches come (``quadsym.campaign.files.FlightTable``: given a
        directory, it writes them there and keeps only the summary's columns). Default: a table in memory.

    Returns
    -------
    CampaignResult
        Records in flight order, the summary and the worst flights.
    """
    from numbers import Integral

    from quadsym.campaign.flights import fly_flight

    if isinstance(workers, bool) or not isinstance(workers, Integral) or workers < 1:
        raise ParameterError("workers", workers, "an integer >= 1")
    if isinstance(keep_worst, bool) or not isinstance(keep_worst, Integral) or keep_worst < 0:
        raise ParameterError("keep_worst", keep_worst, "an integer >= 0")
    if scheduler is not None and (not isinstance(scheduler, str) or "://" not in scheduler):
        raise ParameterError("scheduler", scheduler, "an address such as tcp://127.0.0.1:8786")
    from quadsym.campaign.files import FlightTable

    progress = progress or (lambda n: None)
    records = FlightTable() if table is None else table
    start = time.perf_counter()
    if scheduler is not None:
        _, workers = _dask(spec, scheduler, progress, records)
    elif workers > 1 and spec.flights > 1:
        _warm_up(spec)
        _processes(spec, min(workers, spec.flights), progress, records)
    else:
        _serial(spec, progress, records)
        workers = 1
    wall = time.perf_counter() - start
    records.sort()
    worst = {k: fly_flight(spec, k, keep=True)[1] for k in worst_flights(records, keep_worst)}
    worst = {k: flight for k, flight in worst.items() if flight is not None}  # a diverged flight has no path
    return CampaignResult(spec, records, summarise(spec, records), worst, wall, workers)
