"""Is a B-rep valid: ``BRepCheck_Analyzer``, the Boolean self-interference check, a finite box.

The self-interference check (``BRepAlgoAPI_Check`` with small-edge and self-interference tests)
can run for minutes on a bad sweep and cannot be interrupted from Python, so
:func:`self_intersection` runs it in a child process (:mod:`.forked`: a child of a helper, so
that the caller does not fork) and stops the child after a time limit; a timeout is reported
as such, never taken as a verdict.
"""
from __future__ import annotations

import contextlib
import signal
import time
from dataclasses import dataclass, field

import numpy as np
from OCP.BRepAlgoAPI import BRepAlgoAPI_Check
from OCP.BRepCheck import BRepCheck_Analyzer

from . import forked, memo, topo

__all__ = ["SelfIntersection", "PendingCheck", "analyzer_valid", "start_self_intersection", "self_intersection",
           "bbox_finite"]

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


def _checked_bytes(data: bytes) -> tuple:
    """The check of the shape ``data`` holds (:func:`.forked.shape_bytes`): (ok, statuses, error)."""
    try:
        ok, statuses = _boolean_check(forked.shape_from_bytes(data))
        return ok, statuses, ""
    except Exception as exc:  # noqa: BLE001 - the caller reports it
        return None, [], f"{type(exc).__name__}: {exc}"


class PendingCheck:
    """A Boolean self-interference check running in a child process while the caller goes on.

    :func:`start_self_intersection` starts it (a job of :mod:`.forked`: the caller does not
    fork); :meth:`result` waits for it, at most until ``timeout`` seconds after the start (the
    child's own running time), then stops the child.
    """

    def __init__(self, shape) -> None:
        self.shape = topo.to_topods(shape)
        self.started = time.monotonic()
        self._result: SelfIntersection | None = None
        self._job = forked.start(_checked_bytes, forked.shape_bytes(self.shape))

    @property
    def running(self) -> bool:
        """Whether the child still works on the check (started and neither collected nor stopped)."""
        return self._job is not None and self._job.running

    def result(self, timeout: float) -> SelfIntersection:
        """The check's verdict; a child still running ``timeout`` s after the start is stopped (timed out)."""
        if self._result is not None:
            return self._result
        if self._job is None:           # no fork on this platform: run in-process when collected
            ok, statuses = _boolean_check(self.shape)
            self._result = SelfIntersection(ok, statuses, mode="in-process (no fork)")
            return self._result
        if not self._job.running:
            return SelfIntersection(None, error="the check was stopped before its result was collected")
        kind, value = self._job.result(timeout - (time.monotonic() - self.started))
        if kind == "value":
            ok, statuses, error = value
            result = SelfIntersection(ok, statuses, error=error)
        elif kind == "timeout":
            result = SelfIntersection(None, timed_out=True)
        else:
            result = SelfIntersection(None, error=f"the check process died ({_death(value)})")
        self._result = result
        return result

    def close(self) -> None:
        """Stop the child if it still runs (a check never collected)."""
        if self._job is not None:
            self._job.kill()


def _death(code: int | None) -> str:
    if code is None:
        return "its exit is unknown: the helper process is gone"
    if code < 0:
        with contextlib.suppress(ValueError):
            return f"signal {signal.Signals(-code).name}"
        return f"signal {-code}"
    return f"exit code {code}"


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
