"""Imported by the campaign's forkserver process, and only there (:data:`.forkserver.WORKER_MODULES`).

The server would leave by itself once its parent has gone (it reads a pipe from the parent to end-of-file),
but a moment after the parent, with its imports to tear down. Asking the kernel to SIGKILL it when the parent
dies (:func:`~ffsr_pin.processes.die_with_parent`) makes it leave with the parent, and a SIGINT from the
terminal's Ctrl-C is the client's to handle. Its forks, the workers, do not inherit the request; they leave
through distributed's pipe from their nanny in the client.
"""

from ffsr_pin.processes import die_with_parent

die_with_parent(ignore_interrupt=True)
