"""Whole-or-nothing file writing, shared by the exporters and the report.

A file is written to a temporary file in the target's own folder (so the final rename is
atomic), flushed and fsync'ed, optionally checked, then renamed onto the target; on any
failure the temporary file is removed and an existing target is left untouched. While it is
written, the temporary file is locked (``fcntl.flock``), so that :func:`remove_stale` can
tell the leftovers of a killed run from a file another writer is still making. A file
system without room is :class:`NoSpace` (an ``OSError`` with the OS's words), also when a
kernel writer only says it failed.
"""
from __future__ import annotations

import contextlib
import errno
import os
import re
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # Windows: no advisory locks; a temporary file then never counts as held
    fcntl = None  # type: ignore[assignment]

__all__ = ["atomic_write", "write_bytes", "UMASK", "NoSpace", "is_temporary", "remove_stale", "TEMP_SUFFIX",
           "pause_at", "PAUSE_VARIABLE"]

# Read once so that a finished file gets the permissions an ordinary open() would give
# (mkstemp makes 0600 files); os.umask can only be read by setting it.
UMASK = os.umask(0)
os.umask(UMASK)

#: temporary files are ``.NAME.XXXXXXXX.part`` beside ``NAME`` (mkstemp's 8 random characters)
TEMP_SUFFIX = ".part"
_TEMP_PATTERN = re.compile(r"\..+\.[a-z0-9_]{8}" + re.escape(TEMP_SUFFIX))
#: the OS errors that say the file system has no room (a full disk, a quota)
_NO_ROOM = (errno.ENOSPC, errno.EDQUOT)
#: free bytes under which a writer's failure is taken for the file system being full: kernel
#: writers (OCCT's STL and glTF) only report that they failed, not why
_FULL_BELOW = 1 << 20


#: fault injection: ``STAGE=SECONDS[,STAGE=SECONDS...]`` makes :func:`pause_at` sleep at those
#: stages, so that a test can kill a run at a known point (tests/test_reliability_faults.py)
PAUSE_VARIABLE = "PARASURF_FAULT_PAUSE"


def pause_at(stage: str) -> None:
    """Sleep as long as ``PARASURF_FAULT_PAUSE`` says for ``stage`` (not at all when it is unset).

    Stages: ``written`` (a temporary file is whole, before its check), ``checked`` (before the
    rename), ``locked`` (a run has just taken its output folder's lock).
    """
    spec = os.environ.get(PAUSE_VARIABLE)
    if not spec:
        return
    for item in spec.split(","):
        name, _, seconds = item.partition("=")
        if name.strip() == stage:
            with contextlib.suppress(ValueError):
                time.sleep(max(float(seconds), 0.0))


class NoSpace(OSError):
    """The file system of ``filename`` has no room left (``errno`` ENOSPC or EDQUOT)."""


def is_temporary(name: str) -> bool:
    """Whether a file name is one of :func:`atomic_write`'s temporary files.

    Examples
    --------
    >>> is_temporary(".ball.step.k2j_x9qa.part"), is_temporary("ball.step")
    (True, False)
    """
    return _TEMP_PATTERN.fullmatch(name) is not None


def _held(path: str) -> bool:
    """Whether a live writer holds the lock of a temporary file."""
    if fcntl is None:
        return False
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return True  # gone or unreadable: not ours to remove
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return True
    finally:
        os.close(fd)  # closing releases a lock just taken
    return False


def remove_stale(folder, before: float) -> list[Path]:
    """Remove the temporary files in ``folder`` left by writers that died (killed, power cut).

    Parameters
    ----------
    folder : path
        The folder to clean (not its subfolders).
    before : float
        ``time.time()`` of the caller's start: only temporary files last changed before it are
        candidates, and only those no live writer holds locked.

    Returns
    -------
    list of Path
        The files removed.
    """
    removed = []
    with contextlib.suppress(FileNotFoundError, NotADirectoryError):
        with os.scandir(folder) as entries:
            for entry in entries:
                if not is_temporary(entry.name) or not entry.is_file(follow_symlinks=False):
                    continue
                with contextlib.suppress(FileNotFoundError):
                    if entry.stat(follow_symlinks=False).st_mtime < before and not _held(entry.path):
                        os.unlink(entry.path)
                        removed.append(Path(entry.path))
    return removed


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


def _no_room(exc: BaseException, folder: Path, target: Path) -> NoSpace | None:
    """The :class:`NoSpace` that ``exc`` (raised while writing into ``folder``) really is, if any."""
    if isinstance(exc, NoSpace):
        return exc
    if isinstance(exc, OSError) and exc.errno in _NO_ROOM:
        return NoSpace(exc.errno, exc.strerror or os.strerror(exc.errno), str(target))
    if not isinstance(exc, Exception):
        return None  # an interrupt is an interrupt
    try:
        st = os.statvfs(folder)
    except (OSError, AttributeError):  # AttributeError: no statvfs (Windows)
        return None
    if st.f_bavail * st.f_frsize < _FULL_BELOW:
        return NoSpace(errno.ENOSPC, os.strerror(errno.ENOSPC), str(target))
    return None


def _locked_temporary(target: Path, folder: Path) -> tuple[int, str]:
    """A new temporary file beside ``target``, and a descriptor holding its lock until closed."""
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=TEMP_SUFFIX, dir=folder)
    if fcntl is not None:
        with contextlib.suppress(OSError):  # a file system without locks: the file is then never held
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    return fd, tmp


def atomic_write(target: Path, produce: Callable[[str], None], check: Callable[[str], Any] | None = None):
    """Write via ``produce(tmp)``, fsync, ``check(tmp)``, then rename onto ``target``.

    Returns what ``check`` returns (None without a check). The temporary file lives in the
    target's folder, is locked while it is written and is removed on every failure,
    ``KeyboardInterrupt`` included.

    Raises
    ------
    NoSpace
        The file system has no room: an ``OSError`` saying so (ENOSPC, EDQUOT), or any failure of
        ``produce`` or ``check`` while less than 1 MiB is free there.
    """
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    fd, tmp = _locked_temporary(target, folder)
    try:
        produce(tmp)
        _fsync_file(tmp)
        pause_at("written")
        result = check(tmp) if check is not None else None
        pause_at("checked")
        os.chmod(tmp, 0o666 & ~UMASK)
        os.replace(tmp, target)
    except BaseException as exc:
        full = _no_room(exc, folder, target)
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        os.close(fd)
        if full is not None and full is not exc:
            raise full from exc
        raise
    os.close(fd)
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
