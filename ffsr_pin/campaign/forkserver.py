"""The process the embedded cluster's workers are forked from, warmed up while the client starts.

Distributed spawns each worker as a fresh interpreter by default. Every one of them then imports Dask,
Pinocchio and the batched engine (about 1 s of CPU on the 2-core reference machine) before its first chunk,
while the client, which has imported them already, waits. With multiprocessing's *forkserver* method the
imports happen once, in a server process started as the first thing ``ffsr campaign`` does: they overlap the
client's own imports, and each worker is a fork of that warm server.

The server is single-threaded (fork is safe there, unlike a fork of the client with its event-loop threads).
It leaves with its parent, SIGKILL of the parent included (:mod:`.forkserver_preload`); the workers leave
through distributed's own pipe from their nanny in the client. Only the standard library is
imported here, so starting it costs the client nothing.
"""

from __future__ import annotations

import multiprocessing
from multiprocessing import forkserver

WORKER_MODULES = [
    "ffsr_pin.campaign.forkserver_preload",
    "distributed",
    "ffsr_pin.campaign.tasks",
    "ffsr_pin.campaign.worker_setup",
]
"""Imported by the server before it forks a worker: its own lifetime guard, then all a worker needs for a chunk."""

METHOD = "forkserver"


def start_worker_forkserver() -> None:
    """Start the server (once per process; later calls return at once) with :data:`WORKER_MODULES` preloaded."""
    multiprocessing.get_context(METHOD).set_forkserver_preload(WORKER_MODULES)  # read when it starts, just below
    forkserver.ensure_running()
