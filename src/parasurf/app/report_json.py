"""The run report as JSON: ``report.json``, machine-readable.

Per part, the record of :class:`~parasurf.app.record.PartRecord` (equations, the textbook's
printed values beside the expected and the computed ones with the errata, the cross-check
numbers, the status, the exported files with paths relative to the report); and a summary.
"""
from __future__ import annotations

import contextlib
import datetime
import importlib.metadata
import json
import os
import platform
from pathlib import Path

from ..io import atomic
from ..io.folder import ensure_folder
from .record import PART_FIELDS, Status

__all__ = ["SCHEMA_VERSION", "PART_FIELDS", "STATUS_ORDER", "build_report", "to_json", "write_json", "write_text"]

SCHEMA_VERSION = 1

#: the statuses, in the order the summary counts them
STATUS_ORDER = tuple(status.value for status in Status)


def _rel(path, root: Path | None) -> str | None:
    if path is None:
        return None
    if root is None:
        return str(path)
    return Path(os.path.relpath(Path(path).resolve(), root.resolve())).as_posix()


#: the report's versions: module name -> distribution (read from the installed metadata, so that
#: saying build123d's version does not import it: 1.8 s of a one-part build)
_DISTRIBUTIONS = (("parasurf", "parasurf"), ("numpy", "numpy"), ("build123d", "build123d"), ("OCP", "cadquery-ocp"))


def _versions() -> dict:
    out = {"python": platform.python_version()}
    for mod, dist in _DISTRIBUTIONS:
        with contextlib.suppress(Exception):
            out[mod] = importlib.metadata.version(dist)
    return out


def _part_entry(rec: dict, root: Path | None) -> dict:
    """A part's entry: the fields of ``PART_FIELDS`` with paths relative to ``root``, and the picture
    details when there are any."""
    p = {k: rec.get(k) for k in PART_FIELDS}
    files = {k: _rel(v, root) for k, v in (rec.get("files") or {}).items()}
    p["files"] = files
    p["step"] = files.get("step")
    p["pictures"] = {k: _rel(v, root) for k, v in (rec.get("pictures") or {}).items()}
    p["script"] = None if rec.get("script") is None else str(rec["script"])
    if rec.get("picture_problems"):
        p["picture_problems"] = list(rec["picture_problems"])
    if rec.get("picture_sources"):
        p["picture_sources"] = dict(rec["picture_sources"])
    return p


def _output_bytes(rec: dict) -> int:
    """Bytes of the files and pictures a part wrote (those still there)."""
    total = 0
    for path in list((rec.get("files") or {}).values()) + list((rec.get("pictures") or {}).values()):
        with contextlib.suppress(OSError):
            total += Path(path).stat().st_size
    return total


def _summary(parts: list[dict], out_bytes: int, elapsed: float | None) -> dict:
    counts = {s: sum(p["status"] == s for p in parts) for s in STATUS_ORDER}
    measured = [p for p in parts if p["max_distance"] is not None]
    worst = max(measured, key=lambda p: p["max_distance"], default=None)
    timed = [p for p in parts if (p.get("timings") or {}).get("total") is not None]
    slowest = max(timed, key=lambda p: p["timings"]["total"], default=None)
    return {
        "total": len(parts),
        **counts,
        "unexpected_passes": sum(bool(p["unexpected_pass"]) for p in parts),
        "ok": counts[Status.FAILED.value] == 0,
        "worst_deviation": None if worst is None else {
            "name": worst["name"], "max_distance": worst["max_distance"],
            "relative": (worst["max_distance"] / worst["size"]) if worst.get("size") else None,
        },
        "slowest": None if slowest is None else {"name": slowest["name"],
                                                 "seconds": slowest["timings"]["total"]},
        "output_bytes": out_bytes,
        "elapsed": elapsed,
        "versions": _versions(),
    }


def build_report(records, *, outdir=None, started: float | None = None, command: str = "build",
                 scripts=(), formats=(), unit: str = "mm") -> dict:
    """Assemble the report from ``process_part`` records.

    Parameters
    ----------
    records : list of dict
        ``PartRecord.to_dict()`` of what :func:`parasurf.app.pipeline.process_part` returned, one per part.
    outdir : path, optional
        The report's folder; file paths are made relative to it.
    started : float, optional
        ``time.time()`` at the start of the run.

    Returns
    -------
    dict
        ``{"schema": 1, "command", "generated", "unit", "formats", "scripts", "parts": [...],
        "summary": {...}}``. The summary has ``total``, ``passed``, ``flagged``, ``failed``,
        ``unexpected_passes``, ``ok`` (no failure), ``worst_deviation`` {name, max_distance,
        relative}, ``slowest`` {name, seconds}, ``output_bytes`` (exported files and pictures),
        ``elapsed`` (seconds) and ``versions``.
    """
    root = None if outdir is None else Path(outdir)
    parts = [_part_entry(rec, root) for rec in records]
    now = datetime.datetime.now(datetime.timezone.utc)
    summary = _summary(parts, sum(_output_bytes(rec) for rec in records),
                       None if started is None else max(now.timestamp() - started, 0.0))
    return {
        "schema": SCHEMA_VERSION,
        "command": command,
        "generated": now.isoformat(timespec="seconds"),
        "unit": "mm",
        "step_unit": unit,
        "formats": list(formats),
        "scripts": [str(s) for s in scripts],
        "parts": parts,
        "summary": summary,
    }


def write_text(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path``, whole or not at all.

    The folder is created when missing and its parent exists; otherwise ``ValueError`` naming the path.
    """
    ensure_folder(path)
    atomic.write_bytes(Path(path), text.encode("utf-8"))


def to_json(report: dict) -> str:
    """The report as JSON text (strict: no NaN or infinity)."""
    return json.dumps(report, indent=1, allow_nan=False, sort_keys=False) + "\n"


def write_json(report: dict, path) -> Path:
    """Write ``report`` to ``path`` as JSON, whole or not at all."""
    path = Path(path)
    write_text(path, to_json(report))
    return path
