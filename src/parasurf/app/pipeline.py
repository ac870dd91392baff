"""The per-part pipeline: part script -> B-rep -> cross-check -> STEP (+ STL, glTF) -> report.

``load_parts`` runs a part script (:mod:`parasurf.app.scripts`), ``process_part`` takes one
:class:`~parasurf.part.Part` through the stages (book values, build, check, independent
projection, export, pictures) and returns its :class:`~parasurf.app.record.PartRecord`, and
``run`` does that for many parts with a progress bar and writes ``report.json`` and
``report.html``.

A part that raises while being built, checked or exported is recorded as failed with its
reason; it never stops the run. Mistakes of the user (a missing script, a script that raises,
an unwritable output folder) are :class:`UserError` raised *before* anything is written.
"""
from __future__ import annotations

import contextlib
import json
import os
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UserError
from ..io import atomic
from ..kernel import memo
from ..part import Part
from .against import (
    AgainstFiles,
    attach,
    coverage_stage,
    foreign_build,
    judged_on_coverage,
    match_files,
    measures_stage,
    operations_stage,
    pictures_stage,
)
from .outdir import claimed
from .record import BookRow, IndependentSummary, PartRecord, Status
from .scripts import collect, load_parts, one_line

__all__ = ["UserError", "FORMATS", "UNITS", "load_parts", "collect", "book_values", "process_part", "run",
           "Progress", "PartRecord", "Status", "failed_record", "folder_error"]

#: export formats ``process_part`` knows, in the order they are written
FORMATS = ("step", "stl", "gltf")
#: STEP length units the command line accepts
UNITS = ("mm", "inch", "m")

#: grid of the shaded picture and of the Table 6-2 map (modest: the page stays light, the run fast)
_PICTURE_GRID = (40, 40)
_TYPE_GRID = (48, 48)
#: grid of the independent projection, and of the deviation map when the check has no per-sample distances
_DEVIATION_GRID = (16, 16)
#: cells per direction of the Table 6-2 share in the JSON report
_TYPE_SHARE_CELLS = 16


# ---------------------------------------------------------------------------
# kernel layers, imported on first use (the analytic side must not need OCP)
# ---------------------------------------------------------------------------
def _made(part: Part):
    """What the part's B-rep is made as (``solid``, ``thickness``, ``side``): the check holds it to that solid."""
    from ..check import Made

    return Made(part.solid, part.thickness, part.side)


def _build(part: Part):
    from .. import brep
    from ..check.subject import build_options

    if part.against is not None:
        return foreign_build(part)  # the user's B-rep is the one under check (app/against.py)
    return brep.build(part.surface, **{**part.build_options, **build_options(_made(part))})


def _check(part: Part, built, samples):
    from .. import check

    if part.against is not None:
        # the user's B-rep: how parasurf would make the part says nothing of how it was made, so
        # the surface is held to the faces that carry it
        return check.cross_check(part.surface, shape=built, samples=samples)
    made = _made(part)
    return check.cross_check(part.surface, shape=built, samples=samples, solid=made.solid,
                             thickness=made.thickness, side=made.side)


#: relative re-import tolerance of a STEP file against the in-memory shape (``export_step``'s default)
_REIMPORT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class _Checked:
    """A B-rep as the export stage gets it: the build, and what its file must measure.

    ``tolerance`` is the relative re-import tolerance of the STEP file against the in-memory
    shape; ``expected`` the formulas' figures the file must agree with too (``io.step.Expected``,
    None without).
    """

    built: Any
    tolerance: float = _REIMPORT_TOLERANCE
    expected: Any = None


def _checked(built, report) -> _Checked:
    """The :class:`_Checked` of ``built`` from the cross-check's ``report`` (None: no figures).

    File and in-memory shape are the same geometry measured by the same integrator; a fitted
    part's measures are only held to its recorded fit (the check's area and volume bound,
    ``measure_per_tolerance`` x tolerance / size), so the file is held to no less. Where the
    check compared all faces with a formula (the solid's, or the sheet's area), the file must
    agree with that formula too, to the same bound widened by the formula's error estimate.
    """
    from ..io import step

    if report is None:
        return _Checked(built)
    bound = max(float(report.bounds.get("area_rel", 0.0)), float(report.bounds.get("volume_rel", 0.0)))
    how = report.measures or {}
    if how.get("scope") not in ("solid", "surface") or report.area_analytic is None or judged_on_coverage(report):
        # an edited part judged on its covered samples does not measure what the formulas give
        return _Checked(built, max(_REIMPORT_TOLERANCE, bound))
    solid = how.get("scope") == "solid"
    source = f"solid's formula ({how.get('analytic_method')})" if solid else "analytic surface"
    expected = step.Expected(report.volume_analytic if solid else None, report.area_analytic,
                             bound + float(how.get("analytic_error") or 0.0), source)
    return _Checked(built, max(_REIMPORT_TOLERANCE, bound), expected)


def _export(fmt: str, part: Part, checked: _Checked, path: Path, unit: str):
    from ..io import export

    # (part, shape) entries: the export takes the part's name and colour from it.
    items = [(part, checked.built)]
    if fmt == "step":
        return export.export_step(items, path, unit=unit, tolerance=checked.tolerance,
                                  expected=None if checked.expected is None else [checked.expected])
    if fmt == "stl":
        return export.export_stl(items, path)
    return export.export_gltf(items, path)


def _project_distances(built, surface, grid, offset: float = 0.0):
    from ..check import independent_distances

    return independent_distances(surface, built, grid, offset)


def _classify(surface, u, v):
    from ..analytic import differential

    return differential.classify(surface, u, v)


def _write_bytes(path: Path, data: bytes) -> None:
    """Write whole or not at all (see :mod:`parasurf.io.atomic`)."""
    atomic.write_bytes(path, data)


# ---------------------------------------------------------------------------
# book values
# ---------------------------------------------------------------------------
def _float(x):
    """A JSON-safe float (None for missing or non-finite values)."""
    if x is None:
        return None
    try:
        f = float(x)
    except (TypeError, ValueError):
        return None
    return f if np.isfinite(f) else None


def _value_tolerance(x: float) -> float:
    """How closely a computed coordinate must match an expected one written as ``x``.

    An expected value written with three or more decimals (``0.433``) is taken as rounded
    to that precision, so it is matched to half a unit of its last digit; a short one
    (``2.0``, ``0.25``) or a full-precision one is matched to 1e-9 relative.
    """
    exponent = Decimal(repr(float(x))).as_tuple().exponent
    decimals = -exponent if isinstance(exponent, int) else 0
    rounded = 0.5 * 10.0 ** (-decimals) if 3 <= decimals <= 8 else 0.0
    return max(rounded, 1e-9 * max(1.0, abs(float(x))))


def book_values(part: Part) -> list[BookRow]:
    """The text's printed values beside the expected and the computed ones, one row per ``BookValue``."""
    rows = []
    for b in part.book:
        computed = np.asarray(b.computed(part.surface), dtype=float).reshape(-1)
        expected = np.asarray(b.expected, dtype=float).reshape(-1)
        if computed.shape != expected.shape:
            err, tol, agrees = None, None, False
        else:
            diff = np.abs(computed - expected)
            tols = np.array([_value_tolerance(x) for x in expected])
            err, tol, agrees = float(diff.max()), float(tols.max()), bool(np.all(diff <= tols))
        rows.append(BookRow(b.label, [float(p) for p in b.params], [float(x) for x in b.book],
                            [float(x) for x in expected], [float(x) for x in computed], b.erratum, err, tol, agrees))
    return rows


def _fmt_point(p) -> str:
    return "(" + ", ".join(f"{x:.6g}" for x in p) + ")"


# ---------------------------------------------------------------------------
# one part: the stages
# ---------------------------------------------------------------------------
@dataclass
class _Work:
    """One part on its way through the stages: what each stage produced, and the record."""

    part: Part
    record: PartRecord
    grid: tuple[int, int]
    built: Any = None
    report: Any = None          # the cross-check's CheckReport
    independent: tuple | None = None   # (us, vs, distances) of the independent projection
    operations: bool = False    # check the library operations too (app/against.py)


def _start_record(part: Part, script, unit: str) -> PartRecord:
    surface = part.surface
    return PartRecord(name=part.name, script=None if script is None else str(script),
                      description=part.description, equations=list(part.equations),
                      surface=type(surface).__name__, param_names=list(surface.param_names),
                      domain=[[float(a) for a in interval] for interval in surface.domain],
                      flag=part.flag, step_unit=unit)


def _book_stage(work: _Work) -> None:
    record = work.record
    record.book = book_values(work.part)
    for row in record.book:
        if not row.agrees:
            record.problems.append(f"book value {row.label}: computed {_fmt_point(row.computed)} "
                                   f"differs from expected {_fmt_point(row.expected)}")


def _build_stage(work: _Work) -> None:
    from ..kernel import topo
    from ..kernel import validity as kernel_validity

    built = work.built = _build(work.part)
    # the Boolean self-interference check (seconds on a fitted wall) runs in a forked child while
    # the measures, check and projection go on; the check collects it (kernel/memo.py)
    kernel_validity.start_self_intersection(topo.to_topods(built))
    record = work.record
    record.kind, record.exact, record.tolerance = built.kind, built.exact, _float(built.tolerance)
    record.notes = [str(n) for n in (built.notes or ())]


#: the cross-check's figures a record carries, by the same names
_CHECK_FIGURES = ("max_distance", "rms_distance", "max_normal_angle", "max_curvature_error", "area_analytic",
                  "area_brep", "volume_analytic", "volume_brep", "size")


def _check_stage(work: _Work) -> None:
    report = work.report = _check(work.part, work.built, work.grid)
    record = work.record
    record.samples = list(work.grid)
    record.distance_bound = _float(report.tolerance)
    for key in _CHECK_FIGURES:
        setattr(record, key, _float(getattr(report, key)))
    # beside the accurate measures of the measures stage, which ran first
    record.measures = {**dict(report.measures or {}), **record.measures}
    record.valid, record.check_passed = bool(report.valid), bool(report.passed)
    record.check_reasons = [str(r) for r in report.reasons]
    # the check's own stages (projection, validity, measures, ...) beside the pipeline's
    record.timings.update({f"check_{k}": float(v) for k, v in (report.timings or {}).items() if k != "total"})
    if not report.passed:
        record.problems.extend(record.check_reasons or ["the cross-check failed"])


#: how the independent projection measures (check.independent_distances)
_INDEPENDENT_METHOD = ("BRepExtrema to the faces (DistShapeShape's face, edge and vertex searches, each set "
                       "up once)")


def _independent_summary(measured) -> IndependentSummary:
    us, vs, d = measured
    ok = np.isfinite(d)
    worst = at = None
    if ok.any():
        i, j = np.unravel_index(np.argmax(np.where(ok, d, -np.inf)), d.shape)
        worst, at = float(d[i, j]), [float(us[i]), float(vs[j])]
    return IndependentSummary([int(us.size), int(vs.size)], _INDEPENDENT_METHOD, worst, at,
                              int(d.size - ok.sum()))


def _independent_stage(work: _Work) -> None:
    # A second opinion on a grid of its own: an approximated B-rep fitted through the
    # check's very sample points would otherwise look exact there (seen on sweeps).
    work.independent = _project_distances(work.built, work.part.surface, _DEVIATION_GRID,
                                          _made(work.part).sheet())
    record = work.record
    summary = record.independent = _independent_summary(work.independent)
    bound = record.distance_bound
    # an edited part judged on its covered samples is far from the formula where it was cut:
    # its independent figure is the coverage's (app/against.py, coverage_stage)
    # max_distance and at are None together (_independent_summary: no finite distance)
    if (summary.max_distance is not None and summary.at is not None and bound is not None
            and summary.max_distance > bound and not judged_on_coverage(work.report)):
        at = ", ".join(f"{x:.6g}" for x in summary.at)
        record.problems.append(f"independent projection ({summary.method}): max distance "
                               f"{summary.max_distance:.3g} at ({at}) exceeds the bound {bound:.3g}")
    if summary.unmeasured:
        record.problems.append(f"independent projection: {summary.unmeasured} sample(s) could not be measured")


#: (label in a problem, timing key, stage): each needs the ones before; the first that raises ends the run
_STAGES: tuple[tuple[str, str, Callable[[_Work], None]], ...] = (
    ("book values", "book", _book_stage),
    ("build", "build", _build_stage),
    # app/against.py: what never fails a part, before the check, while the Boolean check's child works
    ("measures", "measures", measures_stage),
    ("operations", "operations", operations_stage),
    ("check", "check", _check_stage),
    ("independent projection", "independent", _independent_stage),
    # app/against.py: the coverage (and a user's B-rep measured again)
    ("coverage", "coverage", coverage_stage),
)


def _run_stages(work: _Work) -> None:
    for label, key, stage in _STAGES:
        started = time.perf_counter()
        try:
            stage(work)
        except KeyboardInterrupt:
            raise
        except Exception as exc:  # noqa: BLE001 - one part's failure is recorded, the run goes on
            work.record.problems.append(f"{label}: {one_line(exc)}")
            return
        work.record.timings[key] = time.perf_counter() - started


# ---------------------------------------------------------------------------
# one part: files
# ---------------------------------------------------------------------------
def _export_summary(d: dict) -> dict:
    """What the report keeps of an export report: size, unit, and the re-read comparison."""
    keep = ("unit", "schema", "bytes", "tolerance", "verified", "validation_properties", "split_closed", "pcurves",
            "notes", "triangles", "deflection")
    out = {k: d[k] for k in keep if k in d}
    items = d.get("items") or []
    if items:
        out["items"] = [{k: it.get(k) for k in ("name", "n_solids", "n_faces", "volume", "area", "reimport", "formula")}
                        for it in items]
    return out


def _file_name(name: str, fmt: str) -> str:
    return f"{name}.{'glb' if fmt == 'gltf' else fmt}"


def _write_exports(work: _Work, outdir: Path, formats: tuple[str, ...], unit: str) -> None:
    """Export in each format until one fails (the failure becomes a problem of the part).

    The formats after STEP are written while the STEP file's re-read child works
    (:func:`parasurf.kernel.isolated_read.meanwhile`), so their time is not added to its wait;
    what they wrote counts only if the STEP file verified (a part whose export fails keeps no file).
    """
    from ..kernel import isolated_read

    record = work.record
    started = time.perf_counter()
    checked = _checked(work.built, work.report)
    early: dict[str, tuple] = {}

    def write(fmt: str) -> tuple:
        path = outdir / _file_name(work.part.name, fmt)
        begun = time.perf_counter()
        try:
            return path, _export(fmt, work.part, checked, path, unit), None
        except (KeyboardInterrupt, atomic.NoSpace):
            raise  # a full disk is the folder's, not the part's: the run stops (exit 2, the OS's words)
        except Exception as exc:  # noqa: BLE001
            return path, None, exc
        finally:
            record.timings[f"export_{fmt}"] = time.perf_counter() - begun

    def meanwhile() -> None:
        for fmt in formats[1:]:
            early[fmt] = write(fmt)
            if early[fmt][2] is not None:
                break
    for fmt in formats:
        if fmt in early:
            outcome = early[fmt]
        elif fmt == "step" and len(formats) > 1:
            with isolated_read.meanwhile(meanwhile):
                outcome = write(fmt)
            # the STEP export's own time, without the formats written while it waited
            record.timings["export_step"] -= sum(record.timings.get(f"export_{f}", 0.0) for f in early)
        else:
            outcome = write(fmt)
        path, written, exc = outcome
        if exc is not None:
            record.problems.append(f"export {fmt}: {one_line(exc)}")
            for later, (other, _, _) in early.items():   # written while a STEP file that failed was read
                if later not in record.files:
                    with contextlib.suppress(FileNotFoundError):
                        other.unlink()
            break
        record.files[fmt] = str(path)
        if written is not None:
            record.exports[fmt] = _export_summary(written.to_dict())
    record.timings["export"] = time.perf_counter() - started


def _export_stage(work: _Work, outdir: Path, formats: tuple[str, ...], unit: str) -> None:
    """Files only for a part that has not failed; a failed part leaves none of its name behind."""
    record = work.record
    if work.built is not None and record.status is not Status.FAILED and formats:
        _write_exports(work, outdir, formats, unit)
    if record.status is Status.FAILED:
        # A file that exists is one that checked out: drop what this part wrote before
        # it failed, and any file of the same name left by an earlier run.
        for fmt in FORMATS:
            with contextlib.suppress(FileNotFoundError):
                (outdir / _file_name(work.part.name, fmt)).unlink()
        record.files, record.exports = {}, {}


def _check_distances(work: _Work):
    """(us, vs, distances (n, m), source) for the deviation map.

    Taken from the cross-check report when it carries per-sample distances; otherwise the
    independent projection's, measured here when the run did not get that far.
    """
    report, surface = work.report, work.part.surface
    if report.distances is not None and np.asarray(report.distances).size == int(np.prod(report.samples)):
        nu, nv = (int(n) for n in report.samples)
        (u0, u1), (v0, v1) = surface.domain
        us = np.linspace(u0, u1, nu) if report.us is None else np.asarray(report.us, float)
        vs = np.linspace(v0, v1, nv) if report.vs is None else np.asarray(report.vs, float)
        return us, vs, np.asarray(report.distances, float).reshape(nu, nv), f"cross-check samples, {nu}x{nv}"
    measured = work.independent
    us, vs, d = (measured if measured is not None else
                 _project_distances(work.built, surface, _DEVIATION_GRID, _made(work.part).sheet()))
    return us, vs, d, "OpenCascade projection (BRepExtrema) on a {}x{} grid".format(*_DEVIATION_GRID)


def _surface_picture(work: _Work):
    from . import pictures

    surface = work.part.surface
    (u0, u1), (v0, v1) = surface.domain
    us, vs = np.linspace(u0, u1, _PICTURE_GRID[0]), np.linspace(v0, v1, _PICTURE_GRID[1])
    derivatives = surface.grid_derivatives(us, vs)
    n = np.cross(derivatives.Qu, derivatives.Qv)
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.where(norm > 0, n / np.where(norm > 0, norm, 1.0), np.nan)
    return pictures.render_surface(surface.grid(us, vs), n, work.part.color), None


def _deviation_picture(work: _Work):
    from . import pictures

    if work.built is None or work.report is None:
        raise ValueError("no B-rep to compare with")
    us, vs, dist, source = _check_distances(work)
    data = pictures.render_deviation(us, vs, dist, param_names=tuple(work.part.surface.param_names),
                                     bound=_float(work.report.tolerance), unit="mm")
    return data, source


def _cell_centres(surface, cells: tuple[int, int]):
    """(us, vs) at the centres of a grid of cells: the poles and seams on the domain's edges are left
    out, where the normal and so the Table 6-2 class are undefined."""
    (u0, u1), (v0, v1) = surface.domain
    return (u0 + (np.arange(cells[0]) + 0.5) * (u1 - u0) / cells[0],
            v0 + (np.arange(cells[1]) + 0.5) * (v1 - v0) / cells[1])


def _type_picture(work: _Work):
    from . import pictures

    surface = work.part.surface
    us, vs = _cell_centres(surface, _TYPE_GRID)
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    return pictures.render_types(us, vs, _classify(surface, uu, vv), param_names=tuple(surface.param_names)), None


#: the three report pictures, in the order they are drawn: kind -> (work -> (PNG bytes, source or None))
_PICTURES = {"surface": _surface_picture, "deviation": _deviation_picture, "types": _type_picture}


def _pictures_stage(work: _Work, folder: Path) -> None:
    """Draw the three PNGs of a part; a picture that cannot be drawn says why instead."""
    from . import pictures

    record = work.record
    started = time.perf_counter()
    folder.mkdir(parents=True, exist_ok=True)
    for kind, draw in _PICTURES.items():
        try:
            data, source = draw(work)
            if source is not None:
                record.picture_sources[kind] = source
        except Exception as exc:  # noqa: BLE001 - a picture must not sink the part; say why instead
            record.picture_problems.append(f"{kind} picture: {one_line(exc)}")
            data = pictures.render_message(f"no {kind} picture:\n{one_line(exc)[:120]}")
        path = folder / f"{work.part.name}-{kind}.png"
        _write_bytes(path, data)
        record.pictures[kind] = str(path)
    record.timings["pictures"] = time.perf_counter() - started


def _flat_stage(work: _Work, outdir: Path) -> None:
    """The flat pattern of a developable part that has not failed, beside its STEP (app/flat_stage.py)."""
    from .flat_stage import flat_stage, forget

    started = time.perf_counter()
    if work.record.status is not Status.FAILED:
        flat_stage(work, outdir)
    else:
        forget(work.part.name, outdir)  # as for its STEP: no pattern of a failed part is left behind
    work.record.timings["flat"] = time.perf_counter() - started


def _surface_types(part: Part) -> dict:
    """Share of each Table 6-2 class over a coarse grid of cell centres (for the JSON report)."""
    us, vs = _cell_centres(part.surface, (_TYPE_SHARE_CELLS, _TYPE_SHARE_CELLS))
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    kinds = np.asarray(_classify(part.surface, uu, vv))
    values, counts = np.unique(kinds, return_counts=True)
    return {str(k): float(c) / kinds.size for k, c in zip(values, counts)}


def _surface_types_stage(work: _Work) -> None:
    started = time.perf_counter()
    try:
        work.record.surface_types = _surface_types(work.part)
    except Exception as exc:  # noqa: BLE001 - the share table is informative only
        work.record.surface_types = {"error": one_line(exc)}
    work.record.timings["surface_types"] = time.perf_counter() - started


# ---------------------------------------------------------------------------
# one part
# ---------------------------------------------------------------------------
def _formats(formats) -> tuple[str, ...]:
    if isinstance(formats, str):
        formats = [f for f in formats.split(",") if f.strip()]
    out = []
    for f in formats:
        f = str(f).strip().lower()
        if f not in FORMATS:
            raise ValueError(f"formats: expected entries of {', '.join(FORMATS)}, got {f!r}")
        if f not in out:
            out.append(f)
    return tuple(sorted(out, key=FORMATS.index))


def _unit(unit) -> str:
    if unit not in UNITS:
        raise ValueError(f"unit: expected one of {', '.join(UNITS)}, got {unit!r}")
    return unit


def _grid(part: Part, cap) -> tuple[int, int]:
    """The cross-check grid: the part's own, capped by ``cap`` where that is smaller."""
    if cap is None:
        n_u, n_v = part.samples
    else:
        n_u, n_v = (min(a, b) for a, b in zip(part.samples, cap))
    return n_u, n_v


def process_part(part: Part, outdir=None, *, formats=("step", "stl"), unit: str = "mm",
                 pictures: bool = True, samples=None, script=None, against: AgainstFiles | None = None,
                 operations: bool = False) -> PartRecord:
    """Build, cross-check and export one part; returns its record.

    Parameters
    ----------
    part : Part
        The part (from a part script).
    outdir : path, optional
        Folder for the exported files and pictures; ``None`` writes nothing (``parasurf check``).
    formats : sequence of {"step", "stl", "gltf"}
        Export formats; the files are named after the part. Files are written only for
        parts that pass or are flagged, so a file that exists is one that checked out: for
        a failed part, files of its name in ``outdir`` (an earlier run's) are removed.
    unit : {"mm", "inch", "m"}
        The STEP file's length unit (the model is in millimetres; the export scales it).
    pictures : bool
        Draw the three report pictures (only when ``outdir`` is given).
    samples : (int, int), optional
        Cross-check grid cap; the part's own ``samples`` is used where it is smaller.
    script : path, optional
        The part script it came from, for the record.
    against : AgainstFiles, optional
        The run's ``--against`` files (:func:`parasurf.app.against.match_files`): the part's file,
        if it has one, is checked in place of parasurf's build (as ``Part.against`` is).
    operations : bool
        Also check the build123d / CadQuery operations for the part (``record.operations``).

    Returns
    -------
    PartRecord
        What every stage found; ``status`` (passed / flagged / failed) weighs the book values, the
        cross-check, the independent projection (max distance to the B-rep faces on a 16 x 16
        grid of its own, which fails the part when over the check's distance bound) and the
        export. ``to_dict()`` is its entry of report.json.
    """
    if not isinstance(part, Part):
        raise ValueError(f"part: expected a parasurf.Part, got {type(part).__name__}")
    formats = _formats(formats)
    _unit(unit)
    outdir = None if outdir is None else Path(outdir)
    if outdir is not None:
        outdir.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    part = attach(part, against)
    work = _Work(part, _start_record(part, script, unit), _grid(part, samples), operations=bool(operations))
    # every stage measures the same B-rep: its face readings and integrals are made once
    # (kernel/memo.py); a file read back is another shape and is measured on its own
    with memo.shared():
        _run_stages(work)
        if outdir is not None:
            _export_stage(work, outdir, formats, unit)
            _flat_stage(work, outdir)
            if pictures:
                _pictures_stage(work, outdir / "pictures")
                pictures_stage(work, outdir / "pictures")
    _surface_types_stage(work)
    work.record.timings["total"] = time.perf_counter() - started
    return work.record


# ---------------------------------------------------------------------------
# many parts
# ---------------------------------------------------------------------------
def _prepare_outdir(outdir: Path) -> None:
    """Create ``outdir`` and prove it writable, or raise a one-line UserError."""
    if outdir.exists() and not outdir.is_dir():
        raise UserError(f"{outdir}: output path exists and is not a folder")
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=outdir, prefix=".parasurf-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise UserError(f"{outdir}: cannot write the output folder ({exc.strerror or exc})") from None


class Progress:
    """Progress on a stream (stderr): a bar redrawn in place on a terminal, else a line per finished part.

    ``enabled`` True draws the bar, False shows nothing, None (default) draws the bar when the
    stream is a terminal and otherwise writes one line per finished part (its name, status and
    seconds), so that a long run in a log or a pipe says what it does.
    """

    def __init__(self, total: int, *, stream=None, enabled: bool | None = None, width: int = 24):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        terminal = bool(isatty and isatty())
        self.enabled = terminal if enabled is None else bool(enabled)
        self.lines = enabled is None and not terminal
        self.total, self.width = total, width
        self.done, self.failed, self.start = 0, 0, time.perf_counter()
        self._last = 0
        self._begun: dict[str, float] = {}

    def _draw(self, label: str) -> None:
        if not self.enabled:
            return
        filled = int(self.width * self.done / max(self.total, 1))
        bar = "#" * filled + "-" * (self.width - filled)
        text = (f"[{bar}] {self.done}/{self.total}"
                f"{f' ({self.failed} failed)' if self.failed else ''} {label} "
                f"{time.perf_counter() - self.start:6.1f}s")
        pad = max(self._last - len(text), 0)
        self._last = len(text)
        self.stream.write("\r" + text + " " * pad)
        self.stream.flush()

    def _line(self, name: str, status: Status, seconds: float | None) -> None:
        took = "" if seconds is None else f" in {seconds:.1f} s"
        self.stream.write(f"parasurf: [{self.done}/{self.total}] {name} {Status(status).value}{took}\n")
        self.stream.flush()

    def begin(self, name: str) -> None:
        self._begun[name] = time.perf_counter()
        self._draw(name)

    def advance(self, name: str, status: Status, seconds: float | None = None) -> None:
        """One part finished; ``seconds`` it took (default: since :meth:`begin` of that name)."""
        self.done += 1
        self.failed += status == Status.FAILED
        begun = self._begun.pop(name, None)
        if seconds is None and begun is not None:
            seconds = time.perf_counter() - begun
        if self.lines:
            self._line(name, status, seconds)
        self._draw(name)

    def close(self) -> None:
        if self.enabled:
            self._draw("done")
            self.stream.write("\n")
            self.stream.flush()


def folder_error(outdir, exc: OSError) -> UserError:
    """The one-line error of an output folder that cannot be written (not a part's export failing)."""
    return UserError(f"{outdir}: cannot write ({exc.strerror or exc}"
                     f"{', ' + exc.filename if getattr(exc, 'filename', None) else ''})")


def failed_record(part: Part, script, unit: str, reason: str, outdir=None) -> PartRecord:
    """The record of a part that gave none (its worker died): failed with ``reason``.

    As for any failed part, no file of its name is left in ``outdir``.
    """
    record = _start_record(part, script, unit)
    record.problems.append(reason)
    if outdir is not None:
        for fmt in FORMATS:
            with contextlib.suppress(FileNotFoundError):
                (Path(outdir) / _file_name(part.name, fmt)).unlink()
    return record


def _process_all(pairs, outdir, bar: Progress, **options) -> list[PartRecord]:
    records = []
    try:
        for script, part in pairs:
            bar.begin(part.name)
            try:
                record = process_part(part, outdir, script=script, **options)
            except OSError as exc:
                # Exports failing are the part's; this is the folder itself (pictures) failing.
                raise folder_error(outdir, exc) from None
            records.append(record)
            bar.advance(part.name, record.status)
    finally:
        bar.close()
    return records


def _process_in_workers(pairs, outdir, bar: Progress, *, jobs: int, scheduler, **options) -> list[PartRecord]:
    """:func:`_process_all` in ``jobs`` worker processes, or on the Dask cluster at ``scheduler``.

    The records come back in the order of ``pairs`` (the report's, as in a serial run); the bar
    advances as parts finish. A part whose worker died is failed with the reason.
    """
    from . import parallel

    tasks = parallel.longest_first(parallel.tasks_of(pairs), _previous_seconds(outdir))
    records: list = [None] * len(tasks)
    settings = parallel.Options(outdir=None if outdir is None else str(outdir.resolve()), **options)

    def done(outcome) -> None:
        script, part = pairs[outcome.index]
        if outcome.folder_error is not None:
            raise UserError(outcome.folder_error)
        record = outcome.record
        if record is None:
            record = failed_record(part, script, options["unit"], outcome.crashed, outdir)
        records[outcome.index] = record
        # the part's own seconds: since begin() would count the time it waited for a worker
        bar.advance(part.name, record.status, record.timings.get("total"))

    def started(task) -> None:
        bar.begin(task.name)

    try:
        if scheduler is not None:
            from . import dask_runner

            dask_runner.run_on_cluster(tasks, settings, scheduler, done, on_start=started)
        else:
            parallel.run_in_processes(tasks, settings, jobs, done, on_start=started)
    finally:
        bar.close()
    return records


def _previous_seconds(outdir) -> dict[str, float]:
    """Seconds per part name in the report an earlier run left in ``outdir`` (none readable: empty)."""
    if outdir is None:
        return {}
    try:
        parts = json.loads((Path(outdir) / "report.json").read_text(encoding="utf-8"))["parts"]
        return {str(p["name"]): float(p["timings"]["total"]) for p in parts}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _jobs(jobs) -> int:
    if isinstance(jobs, bool) or not isinstance(jobs, int | np.integer) or jobs < 1:
        raise ValueError(f"jobs: expected a positive number of worker processes, got {jobs!r}")
    return int(jobs)


def run(paths, outdir=None, *, formats=("step", "stl"), unit: str = "mm", progress=None,
        pictures: bool = True, samples=None, stream=None, command: str = "build", jobs: int = 1,
        scheduler: str | None = None, against=(), min_coverage: float | None = None,
        operations: bool = False) -> dict:
    """Process the parts of many part scripts and write the report.

    Parameters
    ----------
    paths : sequence of path
        Part scripts. All are loaded before anything is processed or written, so a user
        error leaves no partial output.
    outdir : path, optional
        Output folder (created). ``None`` checks only: nothing is exported or written.
    formats, unit, pictures, samples
        As for :func:`process_part`.
    progress : bool, optional
        Draw the progress bar on ``stream`` (default stderr); by default only when it is a TTY.
    command : str
        Recorded in the report (``build``, ``check``, ``gallery``).
    jobs : int
        Worker processes (:mod:`parasurf.app.parallel`); 1 (or a single part) processes the parts in
        this process. The report is the same either way, parts in the same order.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:8786``): the parts are processed on
        its workers instead (:mod:`parasurf.app.dask_runner`), ``jobs`` is then not used.
    against : sequence of path
        STEP files of the user's own B-reps (``check --against``), one per part by product name or
        file name, or one file for a run of one part (:func:`parasurf.app.against.match_files`):
        each is checked in place of parasurf's build.
    min_coverage : float, optional
        With ``against``: the share of the samples each file must carry (an edited part).
    operations : bool
        Also check the build123d / CadQuery operations of every revolution, sweep and ruled part.

    Returns
    -------
    dict
        The report (see :func:`parasurf.app.report_json.build_report`); also written to
        ``outdir/report.json`` and ``outdir/report.html`` when ``outdir`` is given.

    Raises
    ------
    UserError
        A script cannot be loaded, two parts share a name, ``outdir`` cannot be written, or an
        ``against`` file cannot be read or matched to a part.
    """
    from . import report_html, report_json

    formats = _formats(formats)
    _unit(unit)
    jobs = _jobs(jobs)
    if not paths:
        raise UserError("no part scripts given")
    # a run that will process its parts here (one job, or presumably one part) imports the kernel
    # while the scripts load in their child process
    here = scheduler is None and (jobs == 1 or len(paths) == 1)
    pairs = collect(paths, meanwhile="parasurf.brep.build" if here else None)
    if min_coverage is not None and not against:
        raise UserError("--min-coverage: only with --against (the share of the samples the user's B-rep carries)")
    files = match_files(against, [part for _, part in pairs], min_coverage) if against else None
    outdir = None if outdir is None else Path(outdir)
    if outdir is not None:
        _prepare_outdir(outdir)
    # One writer per folder: the report must describe the files beside it (app/outdir.py).
    with claimed(outdir):
        started = time.time()
        bar = Progress(len(pairs), stream=stream, enabled=progress)
        options = {"formats": formats, "unit": unit, "pictures": pictures, "samples": samples, "against": files,
                   "operations": bool(operations)}
        if scheduler is None and min(jobs, len(pairs)) == 1:
            records = _process_all(pairs, outdir, bar, **options)
        else:
            records = _process_in_workers(pairs, outdir, bar, jobs=jobs, scheduler=scheduler, **options)
        report = report_json.build_report([r.to_dict() for r in records], outdir=outdir, started=started,
                                          command=command, scripts=[str(p) for p in paths], formats=formats, unit=unit)
        if outdir is not None:
            try:
                report_json.write_json(report, outdir / "report.json")
                report_html.write_html(report, outdir / "report.html", pictures_root=outdir)
            except OSError as exc:
                raise UserError(f"{outdir}: cannot write the report ({exc.strerror or exc})") from None
    return report
