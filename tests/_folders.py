"""Helpers shared by the tests that run parasurf in child processes against one output folder."""
from __future__ import annotations

import fcntl
import os
from pathlib import Path

from parasurf.app import outdir


def locked_by_other(folder: Path) -> bool:
    """Whether another process holds the output folder's lock (tried without waiting)."""
    try:
        fd = os.open(folder / outdir.LOCK_NAME, os.O_RDONLY)
    except FileNotFoundError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False
