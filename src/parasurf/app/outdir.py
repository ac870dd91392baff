"""One writer per output folder, and what a run leaves in it.

:func:`claimed` holds the folder for a run: it takes the lock ``.parasurf.lock`` in the folder
(``fcntl.flock``, released when the run ends or its process dies, however it dies), so that
a second run into the same folder waits up to :data:`LOCK_WAIT` seconds and then says the
folder is in use; and, holding it, removes the temporary files of :mod:`parasurf.io.atomic`
that killed runs left behind. So ``report.json`` always describes the files beside it.

:func:`terminate_as_interrupt` makes SIGTERM what Ctrl-C is (:class:`Terminated`, a
``KeyboardInterrupt``): every cleanup that runs for one runs for the other.
"""
from __future__ import annotations

import _thread
import contextlib
import datetime
import errno
import functools
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..io import atomic

try:
    import fcntl
except ImportError:  # Windows: no advisory locks; one writer per folder is then the user's to keep
    fcntl = None  # type: ignore[assignment]

__all__ = ["LOCK_NAME", "LOCK_WAIT", "claimed", "Terminated", "terminate_as_interrupt", "EXIT_TERMINATED"]

#: the lock file of an output folder (kept: removing it would let a third run lock another file)
LOCK_NAME = ".parasurf.lock"
#: seconds a run waits for another run to release the folder; the environment variable
#: PARASURF_LOCK_WAIT overrides it (a number of seconds, 0 = do not wait)
LOCK_WAIT = 10.0
#: seconds between two attempts to take the lock
_POLL = 0.1
#: what flock says on a file system that has no locks
_NO_LOCKS = (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL)
#: exit status after SIGTERM (128 + 15, as a shell reports a process it ended)
EXIT_TERMINATED = 128 + signal.SIGTERM
#: exit status after Ctrl-C (128 + SIGINT)
EXIT_INTERRUPTED = 128 + signal.SIGINT


def _lock_wait() -> float:
    text = os.environ.get("PARASURF_LOCK_WAIT")
    if text is None:
        return LOCK_WAIT
    try:
        wait = float(text)
    except ValueError:
        raise UserError(f"PARASURF_LOCK_WAIT: expected a number of seconds, got {text!r}") from None
    if not wait >= 0:
        raise UserError(f"PARASURF_LOCK_WAIT: expected a number of seconds >= 0, got {text!r}")
    return wait


def _holder(path: Path) -> str:
    """Who holds the lock, as its holder wrote it (pid and start), for the message."""
    with contextlib.suppress(OSError, UnicodeDecodeError):
        text = " ".join(path.read_text(encoding="utf-8").split())
        if text:
            return f" ({text})"
    return ""


def _lock(folder: Path, wait: float) -> int:
    """A descriptor of ``folder``'s lock file holding its exclusive lock; UserError after ``wait`` s."""
    path = folder / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        raise UserError(f"{folder}: cannot create the folder's lock file ({exc.strerror or exc})") from None
    deadline = time.monotonic() + wait
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            break
        except BlockingIOError:
            if time.monotonic() >= deadline:
                os.close(fd)
                raise UserError(f"{folder}: the output folder is in use by another parasurf run{_holder(path)}; "
                                f"waited {wait:g} s (let it finish, or choose another folder with -o)") from None
            time.sleep(_POLL)
        except OSError as exc:
            if exc.errno in _NO_LOCKS:
                return fd  # a file system without locks (some network mounts): the run goes on unguarded
            os.close(fd)
            raise UserError(f"{folder}: cannot lock the output folder ({exc.strerror or exc})") from None
        except BaseException:
            os.close(fd)
            raise
    return fd


def _sign(fd: int) -> None:
    """Write who holds the lock into the lock file (read by a run that finds it taken)."""
    now = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    with contextlib.suppress(OSError):
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()}, since {now}\n".encode(), 0)


def _remove_stale(folder: Path, before: float) -> list[Path]:
    """Temporary files of killed runs, in the folder and its subfolders (pictures/)."""
    removed = atomic.remove_stale(folder, before)
    with contextlib.suppress(OSError):
        for sub in folder.iterdir():
            if sub.is_dir() and not sub.is_symlink():
                removed += atomic.remove_stale(sub, before)
    return removed


@contextlib.contextmanager
def claimed(folder, wait: float | None = None) -> Iterator[list[Path]]:
    """Hold an output folder for one run: its lock, and no temporary file of a dead run in it.

    Parameters
    ----------
    folder : path or None
        The output folder, which must exist (``None``: nothing to hold, for runs that write nothing).
    wait : float, optional
        Seconds to wait for another run to release it; default :data:`LOCK_WAIT` (or the
        environment's PARASURF_LOCK_WAIT).

    Yields
    ------
    list of Path
        The stale temporary files removed.

    Raises
    ------
    UserError
        Another run still holds the folder after ``wait`` seconds, or the lock file cannot be made
        or locked. On a file system without locks (``ENOLCK``: some network mounts) the run goes
        on without one.
    """
    if folder is None or fcntl is None:
        yield []
        return
    folder = Path(folder)
    started = time.time()
    fd = _lock(folder, _lock_wait() if wait is None else float(wait))
    try:
        _sign(fd)
        atomic.pause_at("locked")
        yield _remove_stale(folder, started)
    finally:
        os.close(fd)  # releases the lock


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived: handled exactly like an interrupt (Ctrl-C), then exit status 143."""


#: seconds before a SIGTERM that came during an import is raised again
_RETRY = 0.05


def _in_import(frame: Any) -> bool:
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def _handler(owner: int) -> Callable[[int, Any], None]:
    """The SIGTERM handler of process ``owner``: Terminated there, the default elsewhere."""
    def terminated(signum: int, frame: Any) -> None:
        if os.getpid() != owner:
            # A child forked while the handler was set (the kernel forks for its checks):
            # SIGTERM ends it as it would have, quietly.
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            os.kill(os.getpid(), signal.SIGTERM)
            return
        if _in_import(frame):
            # Raised inside an import (OCP's, say) it would become that import's failure
            # ("ImportError: initialization failed") and the part's: raise it once the import is done.
            threading.Timer(_RETRY, _thread.interrupt_main, args=(signal.SIGTERM,)).start()
            return
        # Once: a second SIGTERM must not cut short the cleanup the first one started.
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        raise Terminated("SIGTERM")
    return terminated


def _said(func: Callable[..., int], *args: Any, **kwargs: Any) -> int:
    """``func``'s exit status; an interrupt that escaped it (its last lines) in one line and its status."""
    try:
        return func(*args, **kwargs)
    except Terminated:
        print("parasurf: terminated (SIGTERM)", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("parasurf: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def terminate_as_interrupt(func: Callable[..., Any]) -> Callable[..., Any]:
    """Run the command ``func`` with SIGTERM raising :class:`Terminated`, then restore the previous handler.

    ``func`` returns an exit status; an interrupt it lets escape (SIGTERM or Ctrl-C while it
    prints its last lines) is said in one line and gives 143 or 130. Only in the main thread
    (where Python runs signal handlers); elsewhere ``func`` runs as is.
    """
    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        if threading.current_thread() is not threading.main_thread():
            return func(*args, **kwargs)
        previous = signal.signal(signal.SIGTERM, _handler(os.getpid()))
        try:
            return _said(func, *args, **kwargs)
        finally:
            signal.signal(signal.SIGTERM, previous)
    return wrapper
