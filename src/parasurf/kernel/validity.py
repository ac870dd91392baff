"""Is a B-rep valid: ``BRepCheck_Analyzer``, the Boolean self-interference check, a finite box.

The self-interference check (``BRepAlgoAPI_Check`` with small-edge and self-interference tests)
can run for minutes on a bad sweep and cannot be interrupted from Python, so
:func:`self_intersection` runs it in a forked child process and stops the child after a time
limit; a timeout is reported as such, never taken as a verdict.
"""
from __future__ import annotations

import multiprocessing
import time
from dataclasses import dataclass, field

import numpy as np
from OCP.BRepAlgoAPI import BRepAlgoAPI_Check
from OCP.BRepCheck import BRepCheck_Analyzer

from . import memo, topo

__all__ = ["SelfIntersection", "PendingCheck", "analyzer_valid", "start_self_intersection", "self_intersection",
           "bbox_finite"]

#: seconds the parent waits for a finished child to exit before it moves on
_JOIN_SECONDS = 5.0


@dataclass(frozen=True)
class SelfIntersection:
    """What the Boolean self-interference check found.

    Attributes
    ----------
    ok : bool or None
        True when ``BRepAlgoAPI_Check`` found the shape valid for Boolean operations, False when
        it found interference or invalid sub-shapes, None when undecided (timeout, error).
    statuses : list of str
        The distinct ``BOPAlgo_CheckStatus`` names it reported.
    timed_out : bool
    error : str
        Why the check could not decide (empty otherwise).
    mode : str
        "forked child", or "in-process (no fork)" where the platform cannot fork.
    """

    ok: bool | None
    statuses: list = field(default_factory=list)
    timed_out: bool = False
    error: str = ""
    mode: str = "forked child"


def analyzer_valid(shape) -> bool:
    """``BRepCheck_Analyzer(shape).IsValid()``."""
    return bool(BRepCheck_Analyzer(topo.to_topods(shape)).IsValid())


def _boolean_check(shape) -> tuple[bool, list]:
    check = BRepAlgoAPI_Check(shape, True, True)
    statuses = sorted({str(result.GetCheckStatus()).split(".")[-1] for result in check.Result()})
    return bool(check.IsValid()), statuses


def _child(shape, connection) -> None:
    try:
        ok, statuses = _boolean_check(shape)
        connection.send((ok, statuses, ""))
    except Exception as exc:  # noqa: BLE001 - the parent reports it
        connection.send((None, [], f"{type(exc).__name__}: {exc}"))
    finally:
        connection.close()


class PendingCheck:
    """A Boolean self-interference check running in a forked child while the caller goes on.

    :func:`start_self_intersection` forks it; :meth:`result` waits for it, at most until
    ``timeout`` seconds after the start (the child's own running time), then stops the child.
    """

    def __init__(self, shape) -> None:
        self.shape = topo.to_topods(shape)
        self.started = time.monotonic()
        self._result: SelfIntersection | None = None
        self._process = self._parent = None
        self._forked = False
        try:
            context = multiprocessing.get_context("fork")
        except ValueError:  # no fork on this platform: run in-process when collected
            return
        self._parent, child = context.Pipe(duplex=False)
        self._process = context.Process(target=_child, args=(self.shape, child), daemon=True)
        self._process.start()
        self._forked = True
        child.close()

    def result(self, timeout: float) -> SelfIntersection:
        """The check's verdict; a child still running ``timeout`` s after the start is stopped (timed out)."""
        if self._result is not None:
            return self._result
        if self._forked and (self._process is None or self._parent is None):
            return SelfIntersection(None, error="the check was stopped before its result was collected")
        if self._process is None or self._parent is None:
            ok, statuses = _boolean_check(self.shape)
            self._result = SelfIntersection(ok, statuses, mode="in-process (no fork)")
            return self._result
        result = SelfIntersection(None, timed_out=True)
        if self._parent.poll(max(0.0, timeout - (time.monotonic() - self.started))):
            try:
                ok, statuses, error = self._parent.recv()
                result = SelfIntersection(ok, statuses, error=error)
            except EOFError:
                result = SelfIntersection(None, error=f"the check process died (exit code {self._process.exitcode})")
        self.close()
        self._result = result
        return result

    def close(self) -> None:
        """Stop the child if it still runs and release the pipe (a check never collected)."""
        if self._process is not None:
            if self._process.is_alive():
                self._process.terminate()
            self._process.join(_JOIN_SECONDS)
            self._process = None
        if self._parent is not None:
            self._parent.close()
            self._parent = None


def start_self_intersection(shape) -> PendingCheck:
    """Fork the check of :func:`self_intersection` now and collect it later (:meth:`PendingCheck.result`).

    Inside a :func:`parasurf.kernel.memo.shared` block the started check is remembered for the
    shape: a later start or :func:`self_intersection` of it gets this one instead of forking
    another, and the block's end stops a check that nobody collected.
    """
    shape = topo.to_topods(shape)
    pending = memo.recalled("self_intersection", shape)
    if pending is None:
        pending = PendingCheck(shape)
        memo.remember("self_intersection", shape, pending, closing=pending.close)
    return pending


def self_intersection(shape, timeout: float) -> SelfIntersection:
    """``BRepAlgoAPI_Check(shape, test_small_edges=True, test_self_interference=True)``, stopped after ``timeout`` s.

    A check started for the same shape in the open :func:`parasurf.kernel.memo.shared` block
    (:func:`start_self_intersection`) is collected, its time limit counted from its start.
    """
    shape = topo.to_topods(shape)
    pending = memo.recalled("self_intersection", shape)
    if pending is None:
        pending = PendingCheck(shape)
    return pending.result(timeout)


def bbox_finite(shape) -> bool:
    """Whether the (fast, loose) bounding box of ``shape`` is neither void nor open nor infinite."""
    box = topo.bbox(shape, optimal=False)
    return box is not None and bool(np.all(np.isfinite(box)))
