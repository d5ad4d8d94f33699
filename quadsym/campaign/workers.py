"""The flights on local worker processes: batches submitted as workers free up, a killed worker's batch retried.

A batch is a task (:func:`fly_batch_task`: ``quadsym.campaign.flights.fly_batch``)
that returns records of scalars. The batches come from an iterator and are
submitted as workers free up (at most ``workers + 1`` in flight), so a campaign of
many flights never holds more than a few batches' indices.

When a worker process dies (killed by the out-of-memory killer, a signal, a crash
in compiled code), ``concurrent.futures`` breaks the whole pool: every batch in
flight fails with it. The records already returned are kept; a fresh pool is
started and the batches that were in flight are flown again, each alone, so a
second death names the batch that caused it. A batch is retried at most
:data:`MAX_RETRIES` times; then :class:`CampaignFailure` names it. Flights are
decided by their index alone, so the retried campaign's records equal an
unbroken one's.

Fault injection (tests only): with ``QUADSYM_FAULT_KILL_BATCH=K`` a worker kills
itself (SIGKILL) when it starts the batch whose first flight is ``K``; with
``K:PATH`` it does so only if ``PATH`` does not exist yet, and creates it (the
first time only, whichever process gets there first).
"""

import os
import signal
from collections import deque

__all__ = ["CampaignFailure", "MAX_RETRIES", "FAULT_ENV", "fly_batch_task", "fly_processes"]

#: Times a batch whose worker died is flown again before the campaign fails.
MAX_RETRIES = 2

#: The environment variable of the fault-injection hook (tests only).
FAULT_ENV = "QUADSYM_FAULT_KILL_BATCH"


class CampaignFailure(OSError):
    """The flights could not be flown: workers died, the cluster was lost or never answered.

    An environment problem, not bad input; an ``OSError`` so that the CLI reports it in one
    line with exit code 2, as it reports a file it cannot read.
    """


def _fault_hook(batch):
    """Kill this process on the batch ``QUADSYM_FAULT_KILL_BATCH`` names (tests' fault injection)."""
    hook = os.environ.get(FAULT_ENV)
    if not hook or not len(batch):
        return
    first, _, marker = hook.partition(":")
    if int(first) != int(batch[0]):
        return
    if marker:
        try:
            os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
        except FileExistsError:
            return  # it died on this batch once already
    os.kill(os.getpid(), signal.SIGKILL)


def fly_batch_task(spec, batch):
    """The task of a worker (local process or Dask): fly the flights of ``batch``.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    batch : sequence of int
        Flight indices.

    Returns
    -------
    list of dict
        Their records (``quadsym.campaign.flights.fly_batch``), in the order given.
    """
    from quadsym.campaign.flights import fly_batch

    _fault_hook(batch)
    return fly_batch(spec, batch)


def describe(batch, spec):
    """``flights 64-127 of seed 3``: a batch as the messages name it."""
    which = f"flight {batch[0]}" if len(batch) == 1 else f"flights {batch[0]}-{batch[-1]}"
    return f"the batch of {which} (seed {spec.seed})"


def fly_processes(spec, batches, workers, progress, retries=MAX_RETRIES):
    """Fly ``batches`` on ``workers`` local processes (``spawn``), retrying those of a killed worker.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    batches : iterable of list of int
        Flight indices, batch by batch; consumed as workers free up.
    workers : int
        Processes (>= 1).
    progress : callable
        ``progress(n)`` after every ``n`` flights done.
    retries : int
        Times a batch in flight when a worker died is flown again (>= 0).

    Returns
    -------
    list of dict
        The records, in the order they came back.

    Raises
    ------
    CampaignFailure
        A batch was in flight when a worker died more than ``retries`` times.
    """
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    context = multiprocessing.get_context("spawn")
    batches = iter(batches)
    records, suspects, deaths = [], deque(), {}
    more = True
    while True:
        pending, broken = {}, []
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
        try:
            while True:
                if suspects:  # after a death: each batch that was in flight alone, so that a death names it
                    if not pending:
                        batch = suspects.popleft()
                        pending[pool.submit(fly_batch_task, spec, batch)] = batch
                else:
                    while more and len(pending) <= workers:
                        batch = next(batches, None)
                        if batch is None:
                            more = False
                        else:
                            pending[pool.submit(fly_batch_task, spec, batch)] = batch
                if not pending:
                    return records
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                if any(isinstance(f.exception(), BrokenProcessPool) for f in done):
                    wait(pending)  # the pool is broken: every future in it is done (most with the same error)
                    done = set(pending)
                for future in sorted(done, key=lambda f: pending[f][0]):
                    batch = pending.pop(future)
                    if isinstance(future.exception(), BrokenProcessPool):
                        broken.append(batch)
                        continue
                    got = future.result()  # a Python error in a flight is raised here, as it is
                    records.extend(got)
                    progress(len(got))
                if broken:
                    break
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        for batch in broken:
            deaths[batch[0]] = deaths.get(batch[0], 0) + 1
            if deaths[batch[0]] > retries:
                raise CampaignFailure(f"a local worker died {deaths[batch[0]]} times flying {describe(batch, spec)} "
                                      f"({retries} retries on a fresh pool); {len(records)} of {spec.flights} "
                                      f"flights flown, the campaign was not finished")
        suspects.extend(broken)
