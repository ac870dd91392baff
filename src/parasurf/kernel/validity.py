"""Is a B-rep valid: ``BRepCheck_Analyzer``, the Boolean self-interference check, a finite box.

The self-interference check (``BRepAlgoAPI_Check`` with small-edge and self-interference tests)
can run for minutes on a bad sweep and cannot be interrupted from Python, so
:func:`self_intersection` runs it in a forked child process and stops the child after a time
limit; a timeout is reported as such, never taken as a verdict.
"""
from __future__ import annotations

import multiprocessing
from dataclasses import dataclass, field

import numpy as np
from OCP.BRepAlgoAPI import BRepAlgoAPI_Check
from OCP.BRepCheck import BRepCheck_Analyzer

from . import topo

__all__ = ["SelfIntersection", "analyzer_valid", "self_intersection", "bbox_finite"]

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


def self_intersection(shape, timeout: float) -> SelfIntersection:
    """``BRepAlgoAPI_Check(shape, test_small_edges=True, test_self_interference=True)``, stopped after ``timeout`` s."""
    shape = topo.to_topods(shape)
    try:
        context = multiprocessing.get_context("fork")
    except ValueError:  # no fork on this platform: run in-process, without a time limit
        ok, statuses = _boolean_check(shape)
        return SelfIntersection(ok, statuses, mode="in-process (no fork)")
    parent, child = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(shape, child), daemon=True)
    process.start()
    child.close()
    result = SelfIntersection(None)
    if parent.poll(timeout):
        try:
            ok, statuses, error = parent.recv()
            result = SelfIntersection(ok, statuses, error=error)
        except EOFError:
            result = SelfIntersection(None, error=f"the check process died (exit code {process.exitcode})")
    else:
        result = SelfIntersection(None, timed_out=True)
    if process.is_alive():
        process.terminate()
    process.join(_JOIN_SECONDS)
    parent.close()
    return result


def bbox_finite(shape) -> bool:
    """Whether the (fast, loose) bounding box of ``shape`` is neither void nor open nor infinite."""
    box = topo.bbox(shape, optimal=False)
    return box is not None and bool(np.all(np.isfinite(box)))
