"""Whole-or-nothing file writing, shared by the exporters and the report.

A file is written to a temporary file in the target's own folder (so the final rename is
atomic), flushed and fsync'ed, optionally checked, then renamed onto the target; on any
failure the temporary file is removed and an existing target is left untouched.
"""
from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["atomic_write", "write_bytes", "UMASK"]

# Read once so that a finished file gets the permissions an ordinary open() would give
# (mkstemp makes 0600 files); os.umask can only be read by setting it.
UMASK = os.umask(0)
os.umask(UMASK)


def _fsync_file(tmp: str) -> None:
    with open(tmp, "rb+") as f:
        f.flush()
        os.fsync(f.fileno())


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return  # platforms without directory handles: the rename is as durable as they allow
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(target: Path, produce: Callable[[str], None], check: Callable[[str], Any] | None = None):
    """Write via ``produce(tmp)``, fsync, ``check(tmp)``, then rename onto ``target``.

    Returns what ``check`` returns (None without a check). The temporary file lives in the
    target's folder and is removed on every failure, ``KeyboardInterrupt`` included.
    """
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=folder)
    os.close(fd)
    try:
        produce(tmp)
        _fsync_file(tmp)
        result = check(tmp) if check is not None else None
        os.chmod(tmp, 0o666 & ~UMASK)
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    _fsync_dir(folder)
    return result


def bytes_producer(data: bytes) -> Callable[[str], None]:
    """A ``produce`` callable for :func:`atomic_write` that writes ``data``."""
    def produce(tmp: str) -> None:
        with open(tmp, "wb") as f:
            f.write(data)
    return produce


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` whole or not at all."""
    atomic_write(Path(path), bytes_producer(data))
