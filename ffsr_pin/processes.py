"""Child processes never outlive their parent.

Every process this toolkit starts (the meshcat viewer, the workers of a scan's process pool, Dask workers of a
campaign) calls :func:`die_with_parent` first: on Linux the kernel then sends it SIGKILL when its parent dies,
however the parent dies (``prctl(PR_SET_PDEATHSIG)``, see prctl(2)), so even ``kill -9`` of ``ffsr`` leaves no
orphan. The parent still stops its children itself on a normal exit, an error or a signal; this is the net
under that.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
from collections.abc import Callable, Iterator

_PR_SET_PDEATHSIG = 1


def die_with_parent(parent_pid: int | None = None, ignore_interrupt: bool = False) -> None:
    """Ask the kernel to SIGKILL this process when its parent dies.

    Args:
        parent_pid: the pid the parent had when it started us; if the parent has already gone (this process
            was reparented before the request took effect) the process exits at once.
        ignore_interrupt: ignore SIGINT (a Ctrl-C reaches the whole process group; the parent, which owns
            our lifetime, handles it and stops us), and let SIGTERM and SIGHUP end the process silently.

    Safe to call between fork and exec (``preexec_fn``) and as a pool initializer. A no-op where prctl is
    not available (not Linux): the parent's own clean-up then remains.
    """
    if ignore_interrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        for inherited in (signal.SIGTERM, signal.SIGHUP):  # a forked child has the parent's handlers: die quietly
            if signal.getsignal(inherited) != signal.SIG_IGN:  # but one ignored by the user (nohup) stays ignored
                signal.signal(inherited, signal.SIG_DFL)
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        return
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(1)


def terminate_pool(pool) -> None:
    """Stop a ``concurrent.futures.ProcessPoolExecutor`` now: cancel what is queued, kill its workers, wait for them."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # the executor keeps its workers here
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.kill()
    for process in processes:
        process.join(timeout=5)


def fork_context():
    """The ``fork`` start method's multiprocessing context where the platform has it (a pool whose workers inherit
    what the parent built before them), else None (the platform's default: the workers unpickle their arguments).
    Named, not left to the default: Python 3.14 makes ``forkserver`` the default on Linux."""
    import multiprocessing

    return multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def check_workers(workers: object, where: str) -> int:
    """A process count from the user: 0 (every core) up to the number of cores; otherwise an InputValueError
    naming ``where``. More processes than cores only add memory and switching, never speed."""
    from ffsr_pin.errors import InputValueError
    from ffsr_pin.quoting import quoted

    cores = available_cores()
    if isinstance(workers, bool) or not isinstance(workers, int) or not 0 <= workers <= cores:
        raise InputValueError(
            f"{where} must be an integer from 0 (every core) to {cores} (the cores of this machine), got {quoted(workers)}"
        )
    return workers


def pool_size(workers: int) -> int:
    """The number of processes to start for ``workers`` (0: every core), never more than the cores."""
    cores = available_cores()
    if workers < 0:
        from ffsr_pin.errors import InputValueError

        raise InputValueError(f"the number of workers must be ≥ 0 (0: every core), got {workers}")
    return min(workers or cores, cores)


# -- signals ------------------------------------------------------------------------------------------------


class Interrupted(KeyboardInterrupt):
    """SIGINT, SIGTERM or SIGHUP, raised like Ctrl-C's KeyboardInterrupt so that every ``finally`` runs."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


_received: int | None = None
_swallowed: int | None = None
_holding = 0
"""Depth of :func:`signals_held` blocks."""
_held: int | None = None
"""A stop signal that arrived inside a :func:`signals_held` block."""
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _on_signal(signum: int, frame) -> None:
    global _received, _held
    if _received is None:  # one clean exit: a second SIGTERM or SIGHUP does not cut the clean-up short
        for other in (signal.SIGTERM, signal.SIGHUP):
            signal.signal(other, signal.SIG_IGN)
    _received = signum
    if _holding:
        _held = signum  # raised when :func:`signals_held`'s block ends
        return
    raise Interrupted(signum)


def _on_unraisable(unraisable) -> None:
    """Python swallows an exception raised where it cannot propagate (an at-fork hook while the pool forks a
    worker, a ``__del__``); an interrupt lost that way stays pending for :func:`raise_if_interrupted`.
    Anything else is said on one line."""
    global _swallowed
    if issubclass(unraisable.exc_type, KeyboardInterrupt):
        _swallowed = getattr(unraisable.exc_value, "signum", signal.SIGINT)
        return
    try:
        sys.stderr.write(f"ffsr: warning: ignored {unraisable.exc_type.__name__}: {unraisable.exc_value}\n")
    except (OSError, ValueError):
        pass


def stop_on_signals() -> Callable[[], None]:
    """Make SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` (each one not ignored: ``nohup ffsr ...`` survives
    the hang-up); returns the function that restores the previous handlers. Main thread only (``signal.signal``
    raises ValueError elsewhere)."""
    global _received, _swallowed, _held
    _received = _swallowed = _held = None
    # A signal the program was started with ignored (nohup's SIGHUP, a background job's SIGINT) stays ignored.
    previous = {s: signal.signal(s, _on_signal) for s in STOP_SIGNALS if signal.getsignal(s) != signal.SIG_IGN}
    previous_hook, sys.unraisablehook = sys.unraisablehook, _on_unraisable

    def restore() -> None:
        global _received, _swallowed, _held
        sys.unraisablehook = previous_hook  # the state first: a signal while the handlers are put back leaves none
        _received = _swallowed = _held = None
        for s, handler in previous.items():
            try:
                signal.signal(s, handler)
            except (TypeError, ValueError):
                pass

    return restore


def received_signal() -> int | None:
    """The stop signal that arrived since :func:`stop_on_signals`, if any: a library that turned its
    :class:`Interrupted` into an error of its own (numpy's import, say, into an ImportError) was interrupted."""
    return _received


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold back the :class:`Interrupted` of SIGINT, SIGTERM and SIGHUP for the block: one that arrives meanwhile is
    raised when the block ends. For the few instructions between creating a temporary file and entering the ``try``
    that removes it, where the exception would leave the file behind. Python runs signal handlers in the main
    thread whichever thread the kernel delivered the signal to, so the hold is this handler's flag, not a signal
    mask (``pthread_sigmask`` masks one thread: a pool's or a test runner's other thread still received it).
    Without :func:`stop_on_signals`' handlers in place, nothing is held."""
    global _holding, _held
    _holding += 1
    try:
        yield
    finally:  # also when the block raised: the signal wins over the block's error (its status is the signal's)
        _holding -= 1
        if not _holding and _held is not None:
            signum, _held = _held, None
            raise Interrupted(signum)


def signal_handled() -> None:
    """The command ended on a stop signal as it is meant to (the viewer on Ctrl-C): :func:`raise_if_interrupted`
    has nothing left to raise."""
    global _received, _swallowed
    _received = _swallowed = None


def raise_if_interrupted() -> None:
    """Raise :class:`Interrupted` if a stop signal arrived but its exception was swallowed: said unraisable
    (:func:`_on_unraisable`), or caught by a library's bare ``except:`` (the module initialisation of Cython's
    memoryview registers it with ``collections.abc`` under one, so a signal during the import of lxml's or
    numpy.random's extension was lost and the command ran to its end). Called where the command goes on only if
    no :class:`Interrupted` propagates: before its output is printed, and once it returned."""
    signum = _swallowed if _swallowed is not None else _received
    if signum is not None and not _holding:
        raise Interrupted(signum)


# -- one call beside the caller ---------------------------------------------------------------------------------


class CallBeside:
    """``function(*args)`` computed in a forked child process while the caller goes on with other work, so that
    two independent computations (the tangency method and the edge finder of ``ffsr plan``) share the cores.

    The child inherits the caller's memory (no problem is pickled or built again), dies with its parent
    (:func:`die_with_parent`, Ctrl-C being the parent's) and sends back the pickled value with the
    ``UserWarning`` messages it raised, which :meth:`result` raises again in the caller. If the child fails for
    any reason (an error of ``function``, a value that does not pickle, a killed child), :meth:`result` calls
    ``function(*args)`` in the caller: the same value or the same exception as without a child, at the cost of
    the time. Where there is no ``fork`` (not POSIX), ``parallel`` is False, or other threads run (a fork copies
    only this one, and the locks the others hold: a notebook's kernel has several), nothing is forked and
    :meth:`result` computes it then. Use it as a context manager: leaving the block stops a child still running.
    """

    def __init__(self, function: Callable, *args, parallel: bool = True) -> None:
        self.function, self.args = function, args
        self.pid: int | None = None
        self._pipe: int | None = None
        self.forked = False
        """Whether a child was started (it stays True after the child ended)."""
        import threading

        if parallel and hasattr(os, "fork") and threading.active_count() == 1:
            self._fork()

    def _fork(self) -> None:
        for stream in (sys.stdout, sys.stderr):  # what is buffered now must not be written twice
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        read, write = os.pipe()
        parent = os.getpid()
        with signals_held():  # the child is known to __exit__ before a signal can interrupt
            pid = os.fork()
            if pid == 0:
                self._child(parent, read, write)  # never returns
            self.pid, self._pipe, self.forked = pid, read, True
        os.close(write)

    def _child(self, parent: int, read: int, write: int) -> None:
        """In the child: compute, send, leave without running the parent's clean-up (inside the parent's
        :func:`signals_held`, so no signal's exception can carry the child into the parent's code)."""
        import pickle
        import warnings

        try:
            os.close(read)
            die_with_parent(parent, ignore_interrupt=True)
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", UserWarning)
                value = self.function(*self.args)
            said = [(str(w.message), w.category) for w in caught if issubclass(w.category, UserWarning)]
            payload = pickle.dumps((value, said))
            with os.fdopen(write, "wb") as out:
                out.write(payload)
        finally:
            os._exit(0)

    def ready(self) -> bool:
        """Whether the child's answer has begun to arrive (the child has written it, or its first 64 KiB, or ended):
        then :meth:`result` waits no longer than the rest takes; True without a child (:meth:`result` computes it)."""
        if self._pipe is None:
            return True
        import select

        return bool(select.select([self._pipe], [], [], 0.0)[0])

    def result(self):
        """The value of ``function(*args)``: the child's, or computed here if there is none or it failed."""
        import pickle
        import warnings

        received = b""
        if self._pipe is not None:
            with os.fdopen(self._pipe, "rb") as pipe:
                self._pipe = None
                received = pipe.read()
            self._reap()
        if not received:  # no child, or it failed: here, as if there had been none
            return self.function(*self.args)
        try:
            value, said = pickle.loads(received)
        except Exception:  # cut short (the child was killed while it wrote): here, as if there had been none
            return self.function(*self.args)
        for message, category in said:
            warnings.warn(message, category, stacklevel=2)
        return value

    def _reap(self, kill: bool = False) -> None:
        if self.pid is None:
            return
        if kill:
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        try:
            os.waitpid(self.pid, 0)
        except ChildProcessError:
            pass
        self.pid = None

    def __enter__(self) -> CallBeside:
        return self

    def __exit__(self, *exc) -> None:
        if self._pipe is not None:
            os.close(self._pipe)
            self._pipe = None
        self._reap(kill=True)
