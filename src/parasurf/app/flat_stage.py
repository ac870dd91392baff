"""The gallery's and build's ``flat`` stage: the flat pattern of every developable part, beside its STEP.

A part whose surface is developable (K = 0, Eq. 6-48; :func:`parasurf.analytic.develop.developability`
decides first, which is cheap, so curved parts are skipped fast) is developed and written by
:func:`parasurf.app.flat.flat_part`, the ``parasurf flat`` command's own code, as ``NAME.flat.dxf``
and ``NAME.flat.svg`` (``NAME-1.flat.dxf`` ... for a part developed into several patterns). The
part's record gets a :class:`FlatSummary` (``record.flat``; None for a part that is not developable):
the files, the outline's area and perimeter, the proof's relative errors, the K-factor and the
thickness. The stage never fails a part: a pattern that misses its proof is reported as such.
"""
from __future__ import annotations

import base64
import contextlib
import html
import os
import shutil
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from . import flat

__all__ = ["PatternFigures", "FlatSummary", "summarize", "forget", "flat_stage", "html_section"]


@dataclass(frozen=True)
class PatternFigures:
    """One pattern of a part as the report shows it.

    ``dxf`` and ``svg`` are file names in the output folder (report.json's, so relative to it).
    Errors are relative (:class:`parasurf.analytic.develop.FlatProof`): ``boundary_error`` the worst
    boundary edge, ``perimeter_error``, ``ruling_error``, ``area_error`` and ``metric_error`` (the
    first fundamental form E, F, G of the pattern against the surface's at the samples), all held to
    ``bound``; ``dxf_area_error`` and ``dxf_perimeter_error`` are measured on the DXF read back.
    """

    name: str
    dxf: str
    svg: str
    kind: str
    method: str
    area: float
    perimeter: float
    boundary_error: float
    perimeter_error: float
    ruling_error: float
    area_error: float
    metric_error: float
    strain: float
    bound: float
    proof_passed: bool
    dxf_area_error: float
    dxf_perimeter_error: float
    dxf_passed: bool
    bend_lines: int


@dataclass(frozen=True)
class FlatSummary:
    """A developable part's flat patterns: ``status`` (flat.FlatStatus value), why not, and the figures."""

    status: str
    reason: str
    kfactor: float
    thickness: float
    patterns: tuple[PatternFigures, ...]

    @property
    def files(self) -> list[str]:
        return [f for p in self.patterns for f in (p.dxf, p.svg)]

    def to_dict(self) -> dict:
        out = asdict(self)
        out["patterns"] = [asdict(p) for p in self.patterns]
        out["files"] = self.files
        return out


def _file(stem: str, suffix: str) -> str:
    return f"{stem}.flat.{suffix}"


def _figures(r: flat.PatternRecord) -> PatternFigures:
    proof, check = r.proof, r.dxf_check
    boundary = max((e.rel_error for e in proof.edges), default=0.0)
    return PatternFigures(r.name, _file(r.name, "dxf"), _file(r.name, "svg"), r.kind, r.method, r.area,
                          r.perimeter, boundary, proof.perimeter_error, proof.ruling_error, proof.area_error,
                          proof.metric_error, proof.strain, proof.bound, bool(proof.passed),
                          check.area_error, check.perimeter_error, bool(check.passed), r.bend_lines)


def summarize(found: flat.FlatRecord, options: flat.FlatOptions, thickness: float) -> FlatSummary | None:
    """The record's entry of what ``flat_part`` found (None: the part is not developable)."""
    if found.status is flat.FlatStatus.SKIPPED:
        return None
    return FlatSummary(found.status.value, found.reason, options.kfactor, thickness,
                       tuple(_figures(r) for r in found.patterns))


def forget(name: str, outdir: Path) -> None:
    """Remove ``NAME.flat.dxf`` and ``NAME.flat.svg`` (an earlier run's) of a part that has no pattern now."""
    for suffix in ("dxf", "svg"):
        with contextlib.suppress(FileNotFoundError):
            (outdir / _file(name, suffix)).unlink()


def flat_stage(work: Any, outdir: Path) -> None:
    """Develop ``work.part`` when it is developable and write its patterns into ``outdir``.

    ``flat_part`` writes ``STEM.dxf`` and ``STEM.svg`` into a private folder inside ``outdir``; they
    are moved to ``STEM.flat.dxf`` and ``STEM.flat.svg`` (an atomic rename on the same file system),
    so no name of another file of the run is ever touched.
    """
    part, options = work.part, flat.FlatOptions()
    # the command's rule: the part's own thickness, else 0 (the gallery gives no --thickness)
    thickness = 0.0 if part.thickness is None else float(part.thickness)
    scratch = Path(tempfile.mkdtemp(dir=outdir, prefix=".flat-"))
    try:
        found = flat.flat_part(part, "" if work.record.script is None else work.record.script, scratch, options)
        for r in found.patterns:
            os.replace(scratch / r.dxf, outdir / _file(r.name, "dxf"))
            os.replace(scratch / r.svg, outdir / _file(r.name, "svg"))
    except Exception as exc:  # noqa: BLE001 - the pattern is an extra: it never sinks the part
        found = flat.FlatRecord(part.name, "", flat.FlatStatus.FAILED, f"{type(exc).__name__}: {exc}", None)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    work.record.flat = summarize(found, options, thickness)
    if not found.patterns:
        forget(part.name, outdir)


# ---------------------------------------------------------------------------
# report.html
# ---------------------------------------------------------------------------
def _svg_uri(path: Path) -> str | None:
    try:
        data = path.read_bytes()
    except OSError:
        return None
    return "data:image/svg+xml;base64," + base64.b64encode(data).decode("ascii")


def _row(p: dict) -> str:
    cells = [p["name"], p["kind"], f"{p['area']:.6g}", f"{p['perimeter']:.6g}"] + [
        f"{p[k]:.1e}" for k in ("boundary_error", "ruling_error", "area_error", "metric_error",
                                "dxf_area_error", "dxf_perimeter_error")]
    ok = p["proof_passed"] and p["dxf_passed"]
    cells.append(f"{p['bound']:.0e} " + ("met" if ok else "MISSED"))
    return "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>"


def html_section(p: dict, root: Path | None) -> list[str]:
    """The part's flat-pattern section of report.html (empty for a part without a pattern)."""
    found = p.get("flat")
    if not found:
        return []
    out = [f"<h3>Flat pattern</h3><p>{html.escape(found['status'])}"
           f"{': ' + html.escape(found['reason']) if found['reason'] else ''} — K-factor {found['kfactor']:g}, "
           f"thickness {found['thickness']:g}, files {html.escape(', '.join(found['files']))}</p>"]
    pics = []
    for pattern in found["patterns"]:
        uri = _svg_uri(Path(pattern["svg"]) if root is None else Path(root) / pattern["svg"])
        if uri is not None:
            pics.append(f'<figure><img alt="{html.escape(pattern["name"])} flat pattern" width="320" src="{uri}">'
                        f'<figcaption>flat pattern {html.escape(pattern["name"])} (CUT outline, BEND lines)'
                        f'</figcaption></figure>')
    if pics:
        out.append('<div class="pics">' + "".join(pics) + "</div>")
    head = ["pattern", "kind", "area", "perimeter", "boundary err", "ruling err", "area err", "E F G err",
            "DXF area err", "DXF perimeter err", "bound"]
    out.append("<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>"
               + "".join(_row(x) for x in found["patterns"]) + "</table>")
    return out
