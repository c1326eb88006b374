"""Running a campaign's chunks on Dask distributed: an embedded LocalCluster, or an existing scheduler.

The embedded default is a ``LocalCluster`` with one single-threaded worker process per core, every socket on
127.0.0.1 and no dashboard. Its worker processes are children of this process and leave with it, also on
SIGKILL (distributed's ``AsyncProcess`` exits a child when the pipe from its parent closes). With a scheduler
address (``dask scheduler`` + ``dask worker``, or dask-jobqueue on SLURM) the workers are the cluster's.

Connecting to a scheduler, its handshake included, has one deadline (:data:`CONNECT_TIMEOUT`); a port nothing
listens on is said at once, a service that answers in another protocol is "not a Dask scheduler", and a
cluster without a worker for :data:`NO_WORKER_TIMEOUT` (at the start, or once they have all gone) ends the run
with a message rather than waiting for ever.

Dask schedules the tasks and re-runs those of a worker that died; the client here only submits a bounded
window of chunks, and writes each result to the store as it arrives (``wait`` for the first done). When a case's last chunk
is in, one more task of the same loop computes the robustness radius of its best attitude (a finished case whose
radius is missing, as after a killed client, gets it on the next run). A capture case is one task, its window.
"""

from __future__ import annotations

import logging
import os
import socket
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from ffsr_pin.campaign.cases import Campaign, Case
from ffsr_pin.campaign.forkserver import METHOD, start_worker_forkserver
from ffsr_pin.campaign.store import Store
from ffsr_pin.campaign.tasks import CaptureResult, ChunkResult, capture_task, chunk_task, radius_task
from ffsr_pin.errors import CampaignError
from ffsr_pin.quoting import quoted

IN_FLIGHT_PER_THREAD = 4
"""Chunks submitted ahead per worker thread: enough to keep every worker busy, few enough for 10⁶ tasks."""
CONNECT_TIMEOUT = "10s"
"""Connecting to a scheduler and its handshake, together (distributed's own connect timeout covers only the
first; a listener that never answers would otherwise hold the client for ever)."""
NO_WORKER_TIMEOUT = "60s"
"""How long a run waits for a worker when the cluster has none (dask config ``ffsr.campaign.no-worker-timeout``)."""
WORKER_CHECK_S = 5.0
"""While no result arrives, how often the client asks whether the cluster still has a worker [s]."""
EMBEDDED_WORKER_CONFIG = {
    "distributed.worker.multiprocessing-method": METHOD,
    "distributed.admin.tick.interval": "500ms",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.profile.enabled": False,
}
"""The embedded cluster's workers are forks of the warm server of :mod:`.forkserver`, and its event loops wake
less often.

The workers inherit the client's environment, not distributed's ``pre-spawn-environ``: in particular not glibc's
``MALLOC_TRIM_THRESHOLD_=65536``, which also fixes the mmap threshold at 128 kB. The engine's batched arrays
cross it at every stage, and with it a chunk took 5-10 % longer than in a plain process (16.1 core-s against
15.2 for Example 2's 4096 attitudes on 1 worker).

Each of the cluster's event loops (the scheduler's and nannies' in the client, each worker's) otherwise wakes
every 20 ms to time itself, every 100 ms to read its worker's memory and every 500 ms for the dashboard's
metrics (there is no dashboard), and each worker samples its task's stack every 10 ms for a profile nobody
shows. On 2 cores busy with 2 workers that took CPU from the chunks: 0.32 s of the client's and about 4 % of
the workers' over 4096 attitudes of Example 2 (run 6.0 s, 5.7 s with these settings). An existing cluster's
workers (a scheduler address) keep that cluster's own configuration."""


@dataclass
class RunStats:
    """What one run did: chunks in the campaign, already in the database, and computed now."""

    chunks: int
    already_done: int
    computed: int
    workers: int
    radii: int = 0
    """Robustness radii computed now."""


def _no_worker_timeout() -> float:
    import dask
    from dask.utils import parse_timedelta

    return parse_timedelta(dask.config.get("ffsr.campaign.no-worker-timeout", NO_WORKER_TIMEOUT), "s")


def _connect(scheduler: str):
    """A client of the scheduler at ``scheduler``, or a :class:`CampaignError` that says what is there instead."""
    from dask.distributed import Client
    from distributed.comm import parse_address, parse_host_port

    class _DeadlineClient(Client):
        """distributed's Client, whose start (connection and handshake) has one deadline: its ``timeout``."""

        def start(self, **kwargs):
            try:
                super().start(callback_timeout=kwargs.get("timeout"), **kwargs)
            except BaseException:
                self.close(timeout=1)
                raise

    def refused(why: str) -> CampaignError:
        return CampaignError(
            f"cannot reach the Dask scheduler at {scheduler} ({why}); start it (dask scheduler), or check the address",
            "scheduler",
        )

    try:
        scheme, location = parse_address(scheduler)
        if scheme == "tcp":  # a port that nothing listens on is said at once, not after the deadline
            with socket.create_connection(parse_host_port(location), timeout=5):
                pass
    except (OSError, TimeoutError) as error:
        raise refused(error.strerror or str(error) or type(error).__name__) from None
    except (ValueError, TypeError) as error:
        raise CampaignError(
            f"{quoted(scheduler)} is not a scheduler address such as tcp://127.0.0.1:8786 ({error})", "scheduler"
        ) from None
    try:
        return _DeadlineClient(scheduler, timeout=CONNECT_TIMEOUT)
    except TimeoutError:
        raise CampaignError(
            f"{scheduler} accepted the connection but did not answer as a Dask scheduler within {CONNECT_TIMEOUT}; "
            "is it one?",
            "scheduler",
        ) from None
    except OSError as error:
        raise refused(str(error)) from None
    except (
        Exception
    ) as error:  # another protocol's bytes read as Dask's frames: any error, or a MemoryError for a huge size
        raise CampaignError(
            f"{scheduler} is not a Dask scheduler (its answer is not Dask's protocol: {type(error).__name__}); "
            "check the address and port",
            "scheduler",
        ) from None


def wait_for_a_worker(client, where: str, note: str = "") -> None:
    """Return when the cluster has a worker; a :class:`CampaignError` after :data:`NO_WORKER_TIMEOUT` without one
    (``note`` ends its message)."""
    timeout = _no_worker_timeout()
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise CampaignError(
            f"the Dask cluster at {where} has had no worker for {timeout:g} s; start workers (dask worker {where}){note}",
            "no_worker",
        ) from None


@contextmanager
def dask_client(scheduler: str | None = None, workers: int = 0) -> Iterator:
    """A Dask client on ``scheduler`` (an address such as tcp://127.0.0.1:8786), or on an embedded LocalCluster."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = _connect(scheduler)
        try:
            wait_for_a_worker(client, scheduler)
            yield client
        finally:
            client.close()
        return
    import dask

    start_worker_forkserver()  # at once if ``ffsr campaign`` started it already
    with dask.config.set(EMBEDDED_WORKER_CONFIG):  # read as the cluster creates its nannies
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.CRITICAL,  # a worker may log a failed heartbeat while the cluster closes
            preload=["ffsr_pin.campaign.worker_setup"],
            # Without a dashboard the scheduler still serves its HTTP routes (health, metrics), on 8787 by
            # default, with a three-line warning when that port is taken: a free port, on loopback.
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
        )
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def run_campaign(campaign: Campaign, store: Store, client, progress: bool = True, robustness: bool = True) -> RunStats:
    """Compute every chunk missing from ``store`` on ``client``'s cluster, committing each as it finishes.

    ``robustness``: also the robustness radius of each finished case's best attitude, where it is missing."""
    from dask.distributed import wait
    from distributed import KilledWorker
    from tqdm import tqdm

    done = store.done_chunks(campaign.chunk)
    todo = iter(
        [
            (case, chunk)
            for case in campaign.cases
            for chunk in range(campaign.chunks(case))
            if (case.index, chunk) not in done
        ]
    )
    threads = max(1, sum(client.nthreads().values()))
    attitudes: dict[str, np.ndarray] = {}

    def submit(case: Case, chunk: int):
        if case.capture:  # its whole window is one task
            return client.submit(capture_task, case, key=f"ffsr-capture-{case.key[:20]}", pure=False)
        if case.key not in attitudes:
            attitudes.clear()  # the chunks come case by case: keep one grid
            attitudes[case.key] = case.attitudes()
        start = chunk * campaign.chunk
        quaternions = attitudes[case.key][start : start + campaign.chunk]
        return client.submit(
            chunk_task, case, chunk, start, quaternions, key=f"ffsr-chunk-{case.key[:20]}-{chunk}", pure=False
        )

    def submit_radius(case: Case):
        centre, upper = store.radius_bracket(case.index)
        bar.total += 1
        bar.refresh()
        return client.submit(radius_task, case, centre, upper, key=f"ffsr-radius-{case.key[:20]}", pure=False)

    bar = tqdm(
        total=campaign.tasks,
        initial=len(done),
        desc="campaign",
        unit="task",
        file=sys.stderr,
        disable=not progress,
        leave=False,
    )  # a radius task adds one when it is submitted
    cases = {case.index: case for case in campaign.cases}
    computed = radii = 0
    pending: set = set()
    where = client.scheduler.address

    def finished() -> list:
        """The futures done so far, at least one; asks for a worker while none is done (all may have died)."""
        while True:
            try:
                ready, _ = wait(pending, timeout=WORKER_CHECK_S, return_when="FIRST_COMPLETED")
                pending.difference_update(ready)
                return list(ready)
            except TimeoutError:
                wait_for_a_worker(client, where, "; the database keeps every finished chunk")

    try:
        if robustness:
            for case_id in store.missing_radii():
                pending.add(submit_radius(cases[case_id]))
        for _ in range(IN_FLIGHT_PER_THREAD * threads):
            item = next(todo, None)
            if item is None:
                break
            pending.add(submit(*item))
        while pending:
            for future in finished():
                try:
                    result = future.result()
                except KilledWorker as error:
                    raise CampaignError(
                        f"a task's workers kept dying ({error}); the database keeps every finished chunk", "worker"
                    ) from None
                future.release()
                bar.update(1)
                if isinstance(result, CaptureResult):  # a capture case's window: one transaction, no radius
                    store.add_capture(cases[result.case_index], result.payload)
                    computed += 1
                    item = next(todo, None)
                    if item is not None:
                        pending.add(submit(*item))
                    continue
                if not isinstance(result, ChunkResult):  # a radius: its own transaction; no chunk left the window
                    store.add_radius(result.case_index, result.radius.degrees)
                    radii += 1
                    continue
                case = cases[result.case_index]
                last = store.add_chunk(case, result.start, result.samples, campaign)
                computed += 1
                if last and robustness and store.missing_radii(case.index):
                    pending.add(submit_radius(case))
                item = next(todo, None)
                if item is not None:
                    pending.add(submit(*item))
    finally:
        bar.close()
    return RunStats(
        chunks=campaign.tasks, already_done=len(done), computed=computed, workers=len(client.nthreads()), radii=radii
    )
