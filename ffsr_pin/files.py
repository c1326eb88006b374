"""What an input file the user names is, when it is not a regular file one can read.

A configuration, a URDF or a campaign file is read whole; a folder, a FIFO (whose open blocks until a writer
comes), a device such as ``/dev/zero`` (endless) or a symbolic link that loops is refused before it is opened,
with what it is, rather than called "not found".
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

NOT_FOUND = "not found"


def file_problem(path: str | Path) -> str | None:
    """None when ``path`` is a regular file (through any symbolic links); else what it is, as a message's
    predicate: ``not found``, ``is a folder``, ``is a FIFO (named pipe), not a regular file``, ..."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return NOT_FOUND
    except OSError as error:
        if error.errno == errno.ELOOP:
            return "is a symbolic link that loops (it leads back to itself), not a file"
        if error.errno == errno.ENOTDIR:
            return NOT_FOUND
        return f"cannot be read ({error.strerror or type(error).__name__})"
    except ValueError:  # a NUL byte in the name
        return NOT_FOUND
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a folder"
    if stat.S_ISFIFO(mode):
        return "is a FIFO (named pipe), not a regular file"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "is a device, not a regular file"
    if stat.S_ISSOCK(mode):
        return "is a socket, not a regular file"
    return "is not a regular file"
