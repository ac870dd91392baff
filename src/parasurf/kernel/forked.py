"""Kernel work in child processes forked from a helper, so that the caller itself never forks.

OCCT work that may run for minutes or crash (the Boolean self-interference check) runs in a
child process that can be stopped. Forking the caller for each such child costs the caller
twice: the fork copies its page tables (5 ms for a 600 MB process), and while the child lives
every page the caller writes is copied first. A 256 x 256 cross-check of a sphere takes 65 ms
beside a child forked from it and 45 ms without one (measured, benchmarks/bench_check.py).

So the first :func:`start` forks one *helper* from the caller and every job is a child of the
helper: the caller only sends the job's function and arguments (a shape as ``BinTools`` bytes,
:func:`shape_bytes`) over a pipe. A job answers on a connection of its own, which the caller
waits on with a time limit and can :meth:`Job.kill`; the helper reaps each job and sends its
exit code after it, so a job that dies (a crash in OCCT) is reported with its signal.

The helper ends when the caller's end of its pipe closes (the caller exited), killing the jobs
still running. A process forked from the caller (a fork's child) starts a helper of its own.
Where the platform cannot fork, :func:`start` returns None and the caller runs the work itself.
"""
from __future__ import annotations

import contextlib
import faulthandler
import gc
import io
import os
import signal
import threading
import time
from multiprocessing import connection, reduction
from typing import Any

from OCP.BinTools import BinTools
from OCP.TopoDS import TopoDS_Shape

from .._waits import sliced

__all__ = ["Job", "start", "shape_bytes", "shape_from_bytes", "helper_pid"]

#: seconds between the helper's looks at its jobs where the system has no process file descriptors
_POLL_SECONDS = 0.05
#: above every descriptor the helper may have inherited (os.closerange closes the range at once)
_MAX_FD = 1 << 20


def shape_bytes(shape) -> bytes:
    """``shape`` (a TopoDS_Shape) in OCCT's binary B-rep format: every number to the bit."""
    buffer = io.BytesIO()
    BinTools.Write_s(shape, buffer)
    return buffer.getvalue()


def shape_from_bytes(data: bytes) -> TopoDS_Shape:
    """The shape :func:`shape_bytes` wrote."""
    shape = TopoDS_Shape()
    try:
        BinTools.Read_s(shape, io.BytesIO(data))
    except Exception as exc:  # noqa: BLE001 - OCCT's Storage errors have no common Python base
        raise ValueError(f"shape_from_bytes: no shape in the data ({type(exc).__name__})") from None
    if shape.IsNull():
        raise ValueError("shape_from_bytes: no shape in the data")
    return shape


class Job:
    """A function running in a child of the helper, and the connection it answers on.

    On that connection the helper sends ``("pid", pid)`` once the child is forked (the caller
    does not wait for it), the child one ``("value", result)``, and, after the child has
    exited, the helper ``("exit", code)`` (negative: the signal that ended it), as
    ``multiprocessing`` gives it. The pid and the child's answer may come in either order.
    """

    def __init__(self, conn) -> None:
        self._conn = conn
        self._pid: int | None = None
        self._answer: tuple[str, Any] | None = None
        self._done = False

    @property
    def running(self) -> bool:
        """Whether the job has neither answered nor been stopped."""
        return not self._done

    def _read(self) -> None:
        """One message: the pid, or the answer (an EOF is the helper gone: an unknown exit)."""
        try:
            kind, value = self._conn.recv()
        except (EOFError, OSError):
            kind, value = "exit", None
        if kind == "pid":
            self._pid = int(value)
        elif self._answer is None:
            self._answer = (kind, value)

    @property
    def pid(self) -> int | None:
        """The child's pid (waits for the helper to have forked it); None if the helper is gone."""
        while self._pid is None and not self._done and self._answer != ("exit", None):
            self._read()
        return self._pid

    def result(self, timeout: float) -> tuple[str, Any]:
        """``("value", result)``, ``("exit", code)`` (the child died before answering; None: unknown)
        or ``("timeout", None)`` when nothing came within ``timeout`` seconds (the job is then killed)."""
        if self._done:
            raise RuntimeError("Job.result: the job has already given its result")
        deadline = time.monotonic() + max(0.0, timeout)
        while self._answer is None:
            try:
                ready = sliced(self._conn.poll, max(0.0, deadline - time.monotonic()))   # parasurf/_waits.py
            except OSError:
                ready = True           # read it: the EOF says the helper is gone
            if not ready:
                self.kill()
                return "timeout", None
            self._read()
        answer = self._answer
        self.close()
        return answer

    def kill(self) -> None:
        """Stop the job if it still runs (it answers nothing more)."""
        if not self._done and self._answer is None:
            pid = self.pid
            # the helper reports an exit only after the child's answer or its death, so a job
            # that has not answered still runs (or is a zombie): its pid is nobody else's
            if pid is not None and self._answer is None and not self._conn.poll(0):
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(pid, signal.SIGKILL)
        self.close()

    def close(self) -> None:
        self._done = True
        with contextlib.suppress(OSError):
            self._conn.close()


class _Helper:
    """The caller's helper process and its end of the pipe (the caller is ``owner``)."""

    def __init__(self) -> None:
        self.owner = os.getpid()
        self.lock = threading.Lock()
        mine, theirs = connection.Pipe(duplex=True)
        pid = os.fork()
        if pid == 0:                                      # the helper
            try:
                mine.close()
                _detach(theirs.fileno())
                _serve(theirs)
            finally:
                os._exit(0)
        theirs.close()
        self.pid, self.conn = pid, mine

    def alive(self) -> bool:
        if os.getpid() != self.owner:
            return False
        try:
            done, _ = os.waitpid(self.pid, os.WNOHANG)
        except ChildProcessError:
            return False
        return done == 0

    def start(self, function, args: tuple) -> Job:
        job_end, child_end = connection.Pipe(duplex=True)
        try:
            with self.lock:
                self.conn.send((function, args))
                reduction.send_handle(self.conn, child_end.fileno(), self.pid)
        finally:
            child_end.close()
        return Job(job_end)


_helper: _Helper | None = None
_helper_lock = threading.Lock()


def _running_helper() -> _Helper | None:
    global _helper
    if not hasattr(os, "fork"):
        return None
    with _helper_lock:
        if _helper is None or not _helper.alive():
            if _helper is not None and os.getpid() == _helper.owner:
                with contextlib.suppress(OSError):
                    _helper.conn.close()
            _helper = _Helper()
        return _helper


def start(function, *args) -> Job | None:
    """Run ``function(*args)`` in a child of the helper; None where the platform cannot fork.

    ``function`` must be importable by name (a module-level function) and ``args`` picklable:
    pass a shape as :func:`shape_bytes`. What it returns is sent back (pickled); what it raises
    ends the child with exit code 1 (catch what the caller should be told).
    """
    helper = _running_helper()
    if helper is None:
        return None
    try:
        return helper.start(function, args)
    except (EOFError, OSError):          # the helper died since it was looked at: once more
        global _helper
        with _helper_lock:
            _helper = None
        helper = _running_helper()
        assert helper is not None
        return helper.start(function, args)


def helper_pid() -> int | None:
    """The pid of this process's helper, None before the first :func:`start`."""
    helper = _helper
    return helper.pid if helper is not None and helper.owner == os.getpid() else None


# ---------------------------------------------------------------------------
# the helper's side
# ---------------------------------------------------------------------------
def _detach(keep: int) -> None:
    """The helper keeps none of its caller's files but the pipe ``keep`` and stderr.

    A file the caller holds open would otherwise stay open here for the caller's whole life:
    an output folder's lock (``flock``, released when its last descriptor closes) would outlive
    the run that took it, and a pipe on stdout would not end when the caller closes it. The
    objects of the caller are frozen for the garbage collector first: none of them may close a
    descriptor number that a job's connection has since been given. Stdout goes to stderr (the
    kernel's chatter in a job must not land in the caller's report), stdin reads nothing.
    """
    gc.freeze()
    with contextlib.suppress(OSError):        # a caller without stderr or /dev/null: left as they are
        os.dup2(2, 1)
        devnull = os.open(os.devnull, os.O_RDONLY)
        os.dup2(devnull, 0)
        os.close(devnull)
    os.closerange(3, keep)
    os.closerange(keep + 1, _MAX_FD)


def _exit_code(status: int) -> int:
    return -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)


def _run_job(fd: int, function, args: tuple) -> None:
    """A job (a child of the helper): run, answer, exit."""
    faulthandler.disable()     # a crash is the caller's one-line report (its signal), not a traceback dump here
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    conn = connection.Connection(fd)
    code = 1
    try:
        conn.send(("value", function(*args)))
        code = 0
    finally:
        conn.close()
        os._exit(code)


def _serve(control) -> None:
    """The helper's loop: fork each job sent on ``control``; report each exit on the job's connection."""
    # Ctrl-C reaches the whole process group: the caller stops its jobs itself
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    jobs: dict[int, tuple[Any, int | None]] = {}       # pid -> (helper's end of its connection, pidfd)
    pidfd_open = getattr(os, "pidfd_open", None)
    while True:
        waits = [control] + [fd for _, fd in jobs.values() if fd is not None]
        polled = any(fd is None for _, fd in jobs.values())
        ready = connection.wait(waits, timeout=_POLL_SECONDS if polled else None)
        if control in ready:
            try:
                function, args = control.recv()
                fd = reduction.recv_handle(control)
            except (EOFError, OSError):                 # the caller is gone: so are its jobs
                for pid in jobs:
                    with contextlib.suppress(ProcessLookupError):
                        os.kill(pid, signal.SIGKILL)
                return
            pid = os.fork()
            if pid == 0:
                control.close()
                for end, pidfd in jobs.values():
                    end.close()
                    if pidfd is not None:
                        os.close(pidfd)
                _run_job(fd, function, args)
            pidfd = None
            if pidfd_open is not None:
                with contextlib.suppress(OSError):
                    pidfd = pidfd_open(pid)
            end = connection.Connection(fd)
            with contextlib.suppress(OSError):
                end.send(("pid", pid))
            jobs[pid] = (end, pidfd)
        for pid in list(jobs):
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                end, pidfd = jobs.pop(pid)
                with contextlib.suppress(OSError):
                    end.send(("exit", _exit_code(status)))
                end.close()
                if pidfd is not None:
                    os.close(pidfd)
