"""Running a campaign's chunks on Dask distributed: an embedded LocalCluster, or an existing scheduler.

The embedded default is a ``LocalCluster`` with one single-threaded worker process per core, every socket on
127.0.0.1 and no dashboard. Its worker processes are children of this process and leave with it, also on
SIGKILL (distributed's ``AsyncProcess`` exits a child when the pipe from its parent closes). With a scheduler
address (``dask scheduler`` + ``dask worker``, or dask-jobqueue on SLURM) the workers are the cluster's.

Dask schedules the tasks and re-runs those of a worker that died; the client here only submits a bounded
window of chunks, and writes each result to the store as it arrives (``as_completed``). When a case's last chunk
is in, one more task of the same loop computes the robustness radius of its best attitude (a finished case whose
radius is missing, as after a killed client, gets it on the next run).
"""

from __future__ import annotations

import logging
import os
import sys
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator

import numpy as np

from ffsr_pin.errors import CampaignError
from ffsr_pin.campaign.cases import Campaign, Case
from ffsr_pin.campaign.forkserver import METHOD, start_worker_forkserver
from ffsr_pin.campaign.store import Store
from ffsr_pin.campaign.tasks import ChunkResult, chunk_task, radius_task

IN_FLIGHT_PER_THREAD = 4
"""Chunks submitted ahead per worker thread: enough to keep every worker busy, few enough for 10⁶ tasks."""
CONNECT_TIMEOUT = "10s"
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


@contextmanager
def dask_client(scheduler: str | None = None, workers: int = 0) -> Iterator:
    """A Dask client on ``scheduler`` (an address such as tcp://127.0.0.1:8786), or on an embedded LocalCluster."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as error:
            raise CampaignError(f"cannot reach the Dask scheduler at {scheduler} ({error})", "scheduler") from None
        try:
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
    from dask.distributed import as_completed
    from distributed import KilledWorker
    from tqdm import tqdm

    done = store.done_chunks(campaign.chunk)
    todo = iter([(case, chunk) for case in campaign.cases for chunk in range(campaign.chunks(case)) if (case.index, chunk) not in done])
    threads = max(1, sum(client.nthreads().values()))
    attitudes: dict[str, np.ndarray] = {}

    def submit(case: Case, chunk: int):
        if case.key not in attitudes:
            attitudes.clear()  # the chunks come case by case: keep one grid
            attitudes[case.key] = case.attitudes()
        start = chunk * campaign.chunk
        quaternions = attitudes[case.key][start:start + campaign.chunk]
        return client.submit(chunk_task, case, chunk, start, quaternions, key=f"ffsr-chunk-{case.key[:20]}-{chunk}", pure=False)

    def submit_radius(case: Case):
        centre, upper = store.radius_bracket(case.index)
        bar.total += 1
        bar.refresh()
        return client.submit(radius_task, case, centre, upper, key=f"ffsr-radius-{case.key[:20]}", pure=False)

    bar = tqdm(total=campaign.tasks, initial=len(done), desc="campaign", unit="task", file=sys.stderr,
               disable=not progress, leave=False)  # a radius task adds one when it is submitted
    cases = {case.index: case for case in campaign.cases}
    computed = radii = 0
    pending = as_completed()
    try:
        if robustness:
            for case_id in store.missing_radii():
                pending.add(submit_radius(cases[case_id]))
        for _ in range(IN_FLIGHT_PER_THREAD * threads):
            item = next(todo, None)
            if item is None:
                break
            pending.add(submit(*item))
        for future in pending:
            try:
                result = future.result()
            except KilledWorker as error:
                raise CampaignError(f"a task's workers kept dying ({error}); the database keeps every finished chunk",
                                    "worker") from None
            future.release()
            bar.update(1)
            if not isinstance(result, ChunkResult):  # a radius: its own transaction; no chunk left the window
                store.add_radius(result.case_index, result.radius.degrees)
                radii += 1
                continue
            case = cases[result.case_index]
            finished = store.add_chunk(case, result.start, result.samples, campaign)
            computed += 1
            if finished and robustness and store.missing_radii(case.index):
                pending.add(submit_radius(case))
            item = next(todo, None)
            if item is not None:
                pending.add(submit(*item))
    finally:
        bar.close()
    return RunStats(chunks=campaign.tasks, already_done=len(done), computed=computed, workers=len(client.nthreads()), radii=radii)
