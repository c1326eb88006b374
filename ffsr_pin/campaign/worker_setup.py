"""Preloaded into each worker process of the embedded cluster (Dask's ``preload``).

A terminal's Ctrl-C sends SIGINT to the whole process group, the embedded workers included. The client
alone handles it: it stops submitting, closes the cluster, and its workers leave with it. A worker ignores
SIGINT, so it neither prints a traceback nor dies in the middle of a chunk that the client might still commit.
"""

from __future__ import annotations

import signal


def dask_setup(worker) -> None:  # called by distributed in the worker process, on its main thread
    signal.signal(signal.SIGINT, signal.SIG_IGN)
