"""Every file the ``ffsr`` command writes: atomically, and never over an existing file without ``--force``.

An output is written to a temporary file in the destination's folder, flushed to the disk (fsync), and only then
given its name. A crash, a full disk or a signal in the middle leaves the old file (or none), never a truncated
one; the temporary file is removed unless the process is killed outright (SIGKILL), and then it is a hidden
``.NAME.*.tmp`` next to the destination.

The name is claimed at the moment of writing, after the suffix is added: without ``force`` the temporary file is
hard-linked to the destination, which fails if the destination exists, so of two runs racing for one name only
one succeeds. :func:`destination` also checks before the computation, so that a long run fails early.
"""

from __future__ import annotations

import contextlib
import errno
import io
import os
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

from ffsr_pin.errors import InputValueError
from ffsr_pin.files import NOT_FOUND, file_problem
from ffsr_pin.processes import signals_held
from ffsr_pin.quoting import printable, shortened, without_surrogates


def destination(path: str | Path | None, suffixes: tuple[str, ...], flag: str, force: bool) -> Path | None:
    """The file an output flag names, with the first of ``suffixes`` added when it has none.

    Refuses a folder or a device as the name (tested before a suffix is added, so that ``--urdf out/`` is not
    written as ``out.urdf`` beside the folder, nor ``--urdf /dev/full`` as ``/dev/full.urdf``), another suffix, a
    missing folder, a folder that cannot be written (probed now, so that a long run fails before it computes),
    and an existing file or symbolic link (a dangling one included) without ``force``. Checked again when the
    file is written (:func:`write_bytes`).
    """
    if path is None:
        return None
    path = Path(path)
    if not path.name or path.name == "..":  # '.', '/', '..': a folder, which has no name to add a suffix to
        raise InputValueError(f"{flag} {shortened(str(path))} is a folder; give a file name")
    _refuse_special(path, flag)
    if path.suffix.lower() not in suffixes:
        if path.suffix and not path.name.startswith("."):
            raise InputValueError(f"{flag} {shortened(str(path))}: give a file name ending in {' or '.join(suffixes)}")
        path = path.with_name(path.name + suffixes[0])
        _refuse_special(path, flag)
    if not path.parent.is_dir():
        raise InputValueError(f"{flag} {shortened(str(path))}: the folder {shortened(str(path.parent))} does not exist")
    if os.path.lexists(path) and not force:
        what = "is a symbolic link" if path.is_symlink() else "exists"
        raise InputValueError(
            f"{flag} {shortened(str(path))} {what}; choose another file name or add --force to overwrite it"
        )
    _probe_folder(path, flag)
    return path


def _refuse_special(path: Path, flag: str) -> None:
    """Refuse a name that is a folder, a device, a FIFO or a socket (through symbolic links): not a file to write."""
    if not os.path.lexists(path):
        return
    problem = file_problem(path)
    if problem is not None and problem != NOT_FOUND and not problem.startswith("cannot be read"):
        raise InputValueError(f"{flag} {shortened(str(path))} {problem}; give a file name")


def _probe_folder(path: Path, flag: str) -> None:
    """Create and remove a hidden file in ``path``'s folder: a read-only file system or a folder without write
    permission is said now, naming the flag, rather than after the computation."""
    try:
        with signals_held():  # a signal between creating the probe and removing it would leave it behind
            handle, probe = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            os.close(handle)
            with contextlib.suppress(OSError):
                os.unlink(probe)
    except OSError as error:
        if error.errno not in (errno.EROFS, errno.EACCES, errno.EPERM):
            raise _naming(error, path) from None
        why = "a read-only file system" if error.errno == errno.EROFS else "permission denied"
        raise InputValueError(
            f"{flag} {shortened(str(path))}: the folder {shortened(str(path.parent))} cannot be written ({why}); "
            "choose another folder"
        ) from None


@contextlib.contextmanager
def atomic_file(path: Path, force: bool, flag: str = "the output") -> Iterator[BinaryIO]:
    """A binary file to write ``path`` through; it gets its name only when the block ends without an error."""
    path = Path(path)
    temporary: str | None = None
    stream: BinaryIO | None = None
    try:
        with signals_held():  # the file is known to the clean-up below before a signal can interrupt
            handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            stream = os.fdopen(handle, "wb")
        with stream:
            yield stream
            stream.flush()
            os.fsync(stream.fileno())
            with contextlib.suppress(OSError):  # mkstemp makes 0600; the output has the usual mode when it appears
                umask = os.umask(0)
                os.umask(umask)
                os.fchmod(stream.fileno(), 0o666 & ~umask)
        _publish(temporary, path, force, flag)
        announce(path)
    except BaseException as error:
        if stream is not None:
            with contextlib.suppress(OSError):
                stream.close()
        if temporary is not None:
            with contextlib.suppress(OSError):
                os.unlink(temporary)
        if isinstance(error, OSError):
            raise _naming(error, path) from None
        raise


def announce(path: Path) -> None:
    """Every file a command writes is announced the same way, on stderr (stdout stays the table or the JSON)."""
    with contextlib.suppress(OSError):
        size = os.stat(path).st_size
        print(
            f"ffsr: wrote {printable(str(path))} ({size / 1e6:.2f} MB)"
            if size >= 100_000
            else f"ffsr: wrote {printable(str(path))} ({size / 1e3:.1f} kB)",
            file=sys.stderr,
        )


def _naming(error: OSError, path: Path) -> OSError:
    """The error with the destination's name (not the temporary file's), for the one-line message."""
    return type(error)(error.errno, error.strerror, str(path)) if error.errno is not None else error


def _publish(temporary: str, path: Path, force: bool, flag: str) -> None:
    if force:
        os.replace(temporary, path)
    else:
        try:
            os.link(temporary, path)  # atomic, and fails if the name is taken
        except FileExistsError:
            raise InputValueError(
                f"{flag} {shortened(str(path))} exists (written while this run was computing?); "
                "choose another file name or add --force to overwrite it"
            ) from None
        except OSError as error:
            if error.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK):
                raise
            # a file system without hard links: claim the name exclusively, then move the full file onto it; the
            # empty claim never stays (held signals, and removed if the move fails)
            with signals_held():
                try:
                    os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
                except FileExistsError:
                    raise InputValueError(
                        f"{flag} {shortened(str(path))} exists; add --force to overwrite it"
                    ) from None
                try:
                    os.replace(temporary, path)
                except BaseException:
                    with contextlib.suppress(OSError):
                        os.unlink(path)
                    raise
        else:
            os.unlink(temporary)
    with contextlib.suppress(OSError):  # the new name itself survives a crash
        folder = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(folder)
        finally:
            os.close(folder)


def write_bytes(path: Path, data: bytes, force: bool, flag: str = "the output") -> int:
    """Write ``data`` to ``path`` atomically; returns the size [bytes]."""
    with atomic_file(path, force, flag) as stream:
        stream.write(data)
    return len(data)


def write_text(path: Path, write: Callable[[io.TextIOBase], None], force: bool, flag: str = "the output") -> Path:
    """Stream text into ``path`` atomically: ``write`` gets a text stream (UTF-8, newline as written)."""
    with atomic_file(path, force, flag) as stream:
        text = io.TextIOWrapper(stream, encoding="utf-8", newline="")
        write(text)
        text.flush()
        text.detach()
    return path


def write_figure(path: Path, figure, force: bool, flag: str = "--plot", dpi: int = 120) -> Path:
    """Render a Matplotlib figure in memory, in the format of ``path``'s suffix, then write it atomically."""
    write_bytes(path, render_figure(path, figure, dpi), force, flag)
    return path


def render_figure(path: Path, figure, dpi: int = 120) -> bytes:
    """A Matplotlib figure's bytes in the format of ``path``'s suffix (the figure is closed afterwards)."""
    buffer = io.BytesIO()
    _no_surrogates(figure)
    try:
        figure.savefig(buffer, format=path.suffix.lstrip(".").lower() or "png", dpi=dpi)
    finally:
        _close(figure)
    return buffer.getvalue()


def _no_surrogates(figure) -> None:
    """Every text of ``figure`` with the bytes of a file name that is not UTF-8 (``bad\\xff.yaml``) written as escapes:
    matplotlib cannot draw a lone surrogate, and a title naming such a file made the figure fail."""
    for text in figure.findobj(lambda artist: hasattr(artist, "get_text") and hasattr(artist, "set_text")):
        content = text.get_text()
        if isinstance(content, str) and any(0xD800 <= ord(ch) <= 0xDFFF for ch in content):
            text.set_text(without_surrogates(content))


def _close(figure) -> None:
    """Release a pyplot figure (figures made with ``Figure()`` need nothing)."""

    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None:
        with contextlib.suppress(Exception):
            pyplot.close(figure)


FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
"""Figure formats by file suffix; a name without one gets ``.png``."""
