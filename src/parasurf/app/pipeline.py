"""The per-part pipeline: part script -> B-rep -> cross-check -> STEP (+ STL, glTF) -> report.

``load_parts`` runs a part script (see :mod:`parasurf.part`), ``process_part``
takes one :class:`~parasurf.part.Part` through the kernel layers and returns a
plain, JSON-ready record, and ``run`` does that for many parts with a progress
bar and writes ``report.json`` and ``report.html``.

A part that raises while being built, checked or exported is recorded as
failed with its reason; it never stops the run. Mistakes of the user (a missing
script, a script that raises, an unwritable output folder) are
:class:`UserError` raised *before* anything is written.
"""
from __future__ import annotations

import contextlib
import os
import runpy
import sys
import tempfile
import time
import traceback
from decimal import Decimal
from pathlib import Path

import numpy as np

from ..io import atomic as _atomic
from ..errors import ParasurfError, UserError
from ..part import Part

__all__ = ["UserError", "FORMATS", "UNITS", "load_parts", "collect", "book_values", "process_part", "run", "Progress"]

#: export formats ``process_part`` knows, in the order they are written
FORMATS = ("step", "stl", "gltf")
#: STEP length units the command line accepts
UNITS = ("mm", "inch", "m")

#: grid of the shaded picture and of the Table 6-2 map (modest: the page stays light, the run fast)
_PICTURE_GRID = (40, 40)
_TYPE_GRID = (48, 48)
#: grid of the fallback deviation map when the check report has no per-sample distances
_DEVIATION_GRID = (16, 16)




# ---------------------------------------------------------------------------
# loading part scripts
# ---------------------------------------------------------------------------
def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _script_location(exc: BaseException, script: Path) -> str:
    """``file:line`` of the deepest traceback frame inside ``script`` (where its author can look)."""
    if isinstance(exc, SyntaxError) and exc.filename and Path(exc.filename).resolve() == script:
        return f"{script}:{exc.lineno}"
    line = None
    for frame in traceback.extract_tb(exc.__traceback__):
        with contextlib.suppress(OSError):
            if Path(frame.filename).resolve() == script:
                line = frame.lineno
    return f"{script}:{line}" if line is not None else str(script)


def _syntax_message(exc: SyntaxError, script: Path) -> str:
    where = ""
    if exc.filename and Path(exc.filename).resolve() != script:
        where = f" (in {exc.filename}:{exc.lineno})"  # a module the script imports
    return f"{type(exc).__name__}: {exc.msg}{where}"


@contextlib.contextmanager
def _script_dir_on_path(folder: Path):
    # Running ``python PART.py`` puts the script's folder first on sys.path; do the same,
    # so a part script can import a helper module next to it.
    sys.path.insert(0, str(folder))
    try:
        yield
    finally:
        with contextlib.suppress(ValueError):
            sys.path.remove(str(folder))


def load_parts(path) -> list[Part]:
    """Run a part script and return the parts it lists.

    Parameters
    ----------
    path : str or os.PathLike
        A Python file with a module-level ``PARTS`` list of :class:`~parasurf.part.Part`,
        or a function ``parts()`` returning such a list.

    Returns
    -------
    list of Part

    Raises
    ------
    UserError
        The file is missing or not a file, the script raises (reported in one line as
        ``file:line: Type: message``), it defines neither ``PARTS`` nor ``parts()``, or
        what it lists is not a list of ``Part`` with distinct names.
    """
    script = Path(path)
    if not script.exists():
        raise UserError(f"{script}: no such file")
    if not script.is_file():
        raise UserError(f"{script}: not a file")
    script = script.resolve()
    try:
        with _script_dir_on_path(script.parent):
            namespace = runpy.run_path(str(script), run_name="__parasurf_part__")
    except KeyboardInterrupt:
        raise
    except SyntaxError as exc:
        raise UserError(f"{_script_location(exc, script)}: {_syntax_message(exc, script)}") from None
    except SystemExit as exc:
        raise UserError(f"{script}: the script called sys.exit({exc.code!r})") from None
    except BaseException as exc:  # noqa: BLE001 - any error of the script is the user's to see
        raise UserError(f"{_script_location(exc, script)}: {_one_line(exc)}") from None

    if "PARTS" in namespace:
        found, where = namespace["PARTS"], "PARTS"
    elif callable(namespace.get("parts")):
        try:
            found = namespace["parts"]()
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001
            raise UserError(f"{_script_location(exc, script)}: parts() raised {_one_line(exc)}") from None
        where = "parts()"
    else:
        raise UserError(f"{script}: defines neither a PARTS list nor a parts() function")

    if isinstance(found, Part):
        found = [found]
    if not isinstance(found, (list, tuple)):
        raise UserError(f"{script}: {where}: expected a list of parasurf.Part, got {type(found).__name__}")
    names = set()
    for i, p in enumerate(found):
        if not isinstance(p, Part):
            raise UserError(f"{script}: {where}[{i}]: expected a parasurf.Part, got {type(p).__name__}")
        if p.name in names:
            raise UserError(f"{script}: {where}[{i}]: part name {p.name!r} is used twice")
        names.add(p.name)
    if not found:
        raise UserError(f"{script}: {where} is empty")
    return list(found)


# ---------------------------------------------------------------------------
# kernel layers, imported on first use (the analytic side must not need OCP)
# ---------------------------------------------------------------------------
def _build(part: Part):
    from .. import brep

    options = dict(part.build_options)
    options.setdefault("solid", part.solid)
    if part.thickness is not None:
        options.setdefault("thickness", part.thickness)
    return brep.build(part.surface, **options)


def _check(part: Part, built, samples):
    from .. import check

    return check.cross_check(part.surface, shape=built, samples=samples)


def _export(fmt: str, part: Part, built, path: Path, unit: str):
    from ..io import export

    # (part, shape) entries: the export takes the part's name and colour from it.
    items = [(part, built)]
    if fmt == "step":
        return export.export_step(items, path, unit=unit)
    if fmt == "stl":
        return export.export_stl(items, path)
    return export.export_gltf(items, path)


def _classify(surface, u, v):
    from ..analytic import differential

    return differential.classify(surface, u, v)


# ---------------------------------------------------------------------------
# one part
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


def book_values(part: Part) -> list[dict]:
    """The text's printed values beside the expected and the computed ones.

    Each entry: ``label, params, book, expected, computed, erratum, error`` (largest
    |computed - expected| over the coordinates), ``tolerance`` and ``agrees``.
    """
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
        rows.append({
            "label": b.label,
            "params": [float(p) for p in b.params],
            "book": [float(x) for x in b.book],
            "expected": [float(x) for x in expected],
            "computed": [float(x) for x in computed],
            "erratum": b.erratum,
            "error": err,
            "tolerance": tol,
            "agrees": agrees,
        })
    return rows


def _sample_distances(report, built, surface, independent=None):
    """(us, vs, distances (n, m), source) for the deviation map.

    Taken from the cross-check report when it carries per-sample distances; otherwise the
    pipeline's own projection ``independent`` (us, vs, d), measured here when not given.
    """
    d = getattr(report, "distances", None)
    samples = getattr(report, "samples", None)
    if d is not None and samples is not None and len(samples) == 2:
        nu, nv = (int(n) for n in samples)
        d = np.asarray(d, dtype=float)
        if d.size == nu * nv:
            # The check samples the domain on a linspace grid, boundaries included.
            (u0, u1), (v0, v1) = surface.domain
            us = np.asarray(getattr(report, "us", None) if getattr(report, "us", None) is not None
                            else np.linspace(u0, u1, nu), float)
            vs = np.asarray(getattr(report, "vs", None) if getattr(report, "vs", None) is not None
                            else np.linspace(v0, v1, nv), float)
            return us, vs, d.reshape(nu, nv), f"cross-check samples, {nu}x{nv}"
    us, vs, d = independent if independent is not None else _project_distances(built, surface, _DEVIATION_GRID)
    return us, vs, d, "OpenCascade projection (BRepExtrema) on a {}x{} grid".format(*_DEVIATION_GRID)


def _independent_summary(measured, surface) -> dict:
    us, vs, d = measured
    ok = np.isfinite(d)
    out = {"grid": [int(us.size), int(vs.size)], "method": "BRepExtrema_DistShapeShape to the faces",
           "max_distance": None, "at": None, "unmeasured": int(d.size - ok.sum())}
    if ok.any():
        i, j = np.unravel_index(np.argmax(np.where(ok, d, -np.inf)), d.shape)
        out["max_distance"] = float(d[i, j])
        out["at"] = [float(us[i]), float(vs[j])]
    return out


def _project_distances(built, surface, grid):
    from ..check import independent_distances

    return independent_distances(surface, built, grid)


def _pictures(part: Part, built, report, independent, folder: Path, unit: str) -> tuple[dict, list[str], dict]:
    """Write the three PNGs of a part; returns ({kind: path}, problems, {kind: where the data came from})."""
    from . import pictures as P

    surface = part.surface
    names = tuple(getattr(surface, "param_names", ("u", "v")))
    (u0, u1), (v0, v1) = surface.domain
    folder.mkdir(parents=True, exist_ok=True)
    written, problems, sources = {}, [], {}

    def draw(kind, fn):
        try:
            data = fn()
        except Exception as exc:  # noqa: BLE001 - a picture must not sink the part; say why instead
            problems.append(f"{kind} picture: {_one_line(exc)}")
            data = P.render_message(f"no {kind} picture:\n{_one_line(exc)[:120]}")
        path = folder / f"{part.name}-{kind}.png"
        _write_bytes(path, data)
        written[kind] = path

    def surface_picture():
        us, vs = np.linspace(u0, u1, _PICTURE_GRID[0]), np.linspace(v0, v1, _PICTURE_GRID[1])
        pts = surface.grid(us, vs)
        d = surface.grid_derivatives(us, vs)
        n = np.cross(d.Qu, d.Qv)
        norm = np.linalg.norm(n, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            n = np.where(norm > 0, n / np.where(norm > 0, norm, 1.0), np.nan)
        return P.render_surface(pts, n, part.color)

    def deviation_picture():
        if built is None or report is None:
            raise ValueError("no B-rep to compare with")
        us, vs, dist, source = _sample_distances(report, built, surface, independent)
        sources["deviation"] = source
        bound = _float(getattr(report, "tolerance", None))  # the check's distance bound
        return P.render_deviation(us, vs, dist, param_names=names, bound=bound, unit=unit)

    def type_picture():
        # Cell centres: the poles and seams on the domain's edges are left out, where the
        # normal and so the Table 6-2 class are undefined.
        nu, nv = _TYPE_GRID
        us = u0 + (np.arange(nu) + 0.5) * (u1 - u0) / nu
        vs = v0 + (np.arange(nv) + 0.5) * (v1 - v0) / nv
        uu, vv = np.meshgrid(us, vs, indexing="ij")
        return P.render_types(us, vs, _classify(surface, uu, vv), param_names=names)

    draw("surface", surface_picture)
    draw("deviation", deviation_picture)
    draw("types", type_picture)
    return written, problems, sources


def _surface_types(part: Part) -> dict:
    """Share of each Table 6-2 class over a coarse grid of cell centres (for the JSON report)."""
    (u0, u1), (v0, v1) = part.surface.domain
    n = 16
    us = u0 + (np.arange(n) + 0.5) * (u1 - u0) / n
    vs = v0 + (np.arange(n) + 0.5) * (v1 - v0) / n
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    kinds = np.asarray(_classify(part.surface, uu, vv))
    values, counts = np.unique(kinds, return_counts=True)
    return {str(k): float(c) / kinds.size for k, c in zip(values, counts)}


def process_part(part: Part, outdir=None, *, formats=("step", "stl"), unit: str = "mm",
                 pictures: bool = True, samples=None, script=None) -> dict:
    """Build, cross-check and export one part; returns its JSON-ready record.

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

    Returns
    -------
    dict
        ``name, script, description, equations, status ("passed" / "flagged" / "failed"),
        reason, problems, flag, unexpected_pass, book, max_distance, rms_distance,
        max_normal_angle, max_curvature_error, area_analytic, area_brep, volume_analytic,
        volume_brep, size, distance_bound, valid, passed, check_reasons, independent, kind, exact,
        notes, files, exports, step, pictures, surface_types, timings`` (seconds per stage).
        ``passed`` is the cross-check's verdict; ``status`` also weighs the book values, the
        independent projection (``independent``: max distance to the B-rep faces on a 16 x 16
        grid of its own, which fails the part when over the check's distance bound) and the
        export. Paths are absolute; the report makes them relative to itself.
    """
    if not isinstance(part, Part):
        raise ValueError(f"part: expected a parasurf.Part, got {type(part).__name__}")
    formats = _formats(formats)
    _unit(unit)
    outdir = None if outdir is None else Path(outdir)
    if outdir is not None:
        outdir.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    timings: dict[str, float] = {}
    rec: dict = {
        "name": part.name,
        "script": None if script is None else str(script),
        "description": part.description,
        "equations": list(part.equations),
        "param_names": list(getattr(part.surface, "param_names", ("u", "v"))),
        "domain": [[float(a) for a in iv] for iv in part.surface.domain],
        "surface": type(part.surface).__name__,
        "flag": part.flag,
        "unit": "mm",
        "step_unit": unit,
        "kind": None, "exact": None, "tolerance": None, "notes": [],
        "samples": None,
        "max_distance": None, "rms_distance": None, "max_normal_angle": None, "max_curvature_error": None,
        "area_analytic": None, "area_brep": None, "volume_analytic": None, "volume_brep": None,
        "size": None, "distance_bound": None, "independent": None, "valid": None, "passed": None, "check_reasons": [],
        "book": [], "surface_types": {}, "files": {}, "exports": {}, "step": None, "pictures": {},
    }
    problems: list[str] = []
    built = report = independent = None

    stage = "book values"
    try:
        t = time.perf_counter()
        rec["book"] = book_values(part)
        for row in rec["book"]:
            if not row["agrees"]:
                problems.append(f"book value {row['label']}: computed {_fmt_point(row['computed'])} "
                                f"differs from expected {_fmt_point(row['expected'])}")
        timings["book"] = time.perf_counter() - t

        stage = "build"
        t = time.perf_counter()
        built = _build(part)
        timings["build"] = time.perf_counter() - t
        rec["kind"] = getattr(built, "kind", None)
        rec["exact"] = getattr(built, "exact", None)
        rec["tolerance"] = _float(getattr(built, "tolerance", None))
        rec["notes"] = [str(n) for n in (getattr(built, "notes", None) or ())]

        stage = "check"
        t = time.perf_counter()
        n = tuple(part.samples) if samples is None else tuple(min(a, b) for a, b in zip(part.samples, samples))
        report = _check(part, built, n)
        timings["check"] = time.perf_counter() - t
        rec["samples"] = list(n)
        rec["distance_bound"] = _float(getattr(report, "tolerance", None))
        for key in ("max_distance", "rms_distance", "max_normal_angle", "max_curvature_error",
                    "area_analytic", "area_brep", "volume_analytic", "volume_brep", "size"):
            rec[key] = _float(getattr(report, key, None))
        rec["valid"] = bool(getattr(report, "valid", False))
        rec["passed"] = bool(getattr(report, "passed", False))
        rec["check_reasons"] = [str(r) for r in (getattr(report, "reasons", None) or ())]
        if not rec["passed"]:
            problems.extend(rec["check_reasons"] or ["the cross-check failed"])

        # A second opinion on a grid of its own: an approximated B-rep fitted through the
        # check's very sample points would otherwise look exact there (seen on sweeps).
        stage = "independent projection"
        t = time.perf_counter()
        independent = _project_distances(built, part.surface, _DEVIATION_GRID)
        timings["independent"] = time.perf_counter() - t
        rec["independent"] = _independent_summary(independent, part.surface)
        worst, bound = rec["independent"]["max_distance"], rec["distance_bound"]
        if worst is not None and bound is not None and worst > bound:
            at = ", ".join(f"{x:.6g}" for x in rec["independent"]["at"])
            problems.append(f"independent projection ({rec['independent']['method']}): max distance "
                            f"{worst:.3g} at ({at}) exceeds the bound {bound:.3g}")
        if rec["independent"]["unmeasured"]:
            problems.append(f"independent projection: {rec['independent']['unmeasured']} sample(s) "
                            f"could not be measured")
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # noqa: BLE001 - one part's failure is recorded, the run goes on
        problems.append(f"{stage}: {_one_line(exc)}")

    # Status: a flagged part is expected not to pass; failing is then what it should do.
    if not problems:
        status, reason = "passed", ""
        rec["unexpected_pass"] = part.flag is not None
        if part.flag is not None:
            reason = f"flagged ({part.flag}) but passed"
    elif part.flag is not None:
        status, reason = "flagged", part.flag
        rec["unexpected_pass"] = False
    else:
        status, reason = "failed", "; ".join(problems)
        rec["unexpected_pass"] = False
    rec["status"], rec["reason"], rec["problems"] = status, reason, problems

    if outdir is not None:
        if built is not None and status != "failed" and formats:
            t = time.perf_counter()
            for fmt in formats:
                path = outdir / _file_name(part.name, fmt)
                try:
                    written = _export(fmt, part, built, path, unit)
                except KeyboardInterrupt:
                    raise
                except Exception as exc:  # noqa: BLE001
                    problems.append(f"export {fmt}: {_one_line(exc)}")
                    rec["status"] = "flagged" if part.flag is not None else "failed"
                    rec["reason"] = part.flag if part.flag is not None else "; ".join(problems)
                    rec["unexpected_pass"] = False
                    break
                rec["files"][fmt] = str(path)
                to_dict = getattr(written, "to_dict", None)
                if callable(to_dict):
                    rec["exports"][fmt] = _export_summary(to_dict())
            timings["export"] = time.perf_counter() - t
        if rec["status"] == "failed":
            # A file that exists is one that checked out: drop what this part wrote before
            # it failed, and any file of the same name left by an earlier run.
            for fmt in FORMATS:
                with contextlib.suppress(FileNotFoundError):
                    (outdir / _file_name(part.name, fmt)).unlink()
            rec["files"] = {}
            rec["exports"] = {}
        rec["step"] = rec["files"].get("step")
        if pictures:
            t = time.perf_counter()
            written, trouble, sources = _pictures(part, built, report, independent, outdir / "pictures", "mm")
            rec["pictures"] = {k: str(v) for k, v in written.items()}
            rec["picture_sources"] = sources
            rec["picture_problems"] = trouble
            timings["pictures"] = time.perf_counter() - t
    try:
        rec["surface_types"] = _surface_types(part)
    except Exception as exc:  # noqa: BLE001 - the share table is informative only
        rec["surface_types"] = {"error": _one_line(exc)}
    timings["total"] = time.perf_counter() - t_start
    rec["timings"] = timings
    return rec


def _export_summary(d: dict) -> dict:
    """What the report keeps of an export report: size, unit, and the re-read comparison."""
    keep = ("unit", "schema", "bytes", "verified", "validation_properties", "split_closed", "pcurves", "notes",
            "triangles", "deflection")
    out = {k: d[k] for k in keep if k in d}
    items = d.get("items") or []
    if items:
        out["items"] = [{k: it.get(k) for k in ("name", "n_solids", "n_faces", "volume", "area", "reimport")}
                        for it in items]
    return out


def _file_name(name: str, fmt: str) -> str:
    return f"{name}.{'glb' if fmt == 'gltf' else fmt}"


def _fmt_point(p) -> str:
    return "(" + ", ".join(f"{x:.6g}" for x in p) + ")"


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


def _write_bytes(path: Path, data: bytes) -> None:
    """Write whole or not at all (see :mod:`parasurf._atomic`)."""
    _atomic.write_bytes(path, data)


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


# ---------------------------------------------------------------------------
# many parts
# ---------------------------------------------------------------------------
class Progress:
    """A one-line progress bar on a stream (stderr): counts, current part, elapsed time.

    Draws only when ``enabled``; redraws in place with a carriage return.
    """

    def __init__(self, total: int, *, stream=None, enabled: bool | None = None, width: int = 24):
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled, self.total, self.width = enabled, total, width
        self.done, self.failed, self.start = 0, 0, time.perf_counter()
        self._last = 0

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

    def begin(self, name: str) -> None:
        self._draw(name)

    def advance(self, name: str, status: str) -> None:
        self.done += 1
        self.failed += status == "failed"
        self._draw(name)

    def close(self) -> None:
        if self.enabled:
            self._draw("done")
            self.stream.write("\n")
            self.stream.flush()


def collect(paths) -> list[tuple[Path, Part]]:
    """Load every part script in ``paths``; (script, part) pairs with names unique over all."""
    pairs, seen = [], {}
    for path in paths:
        for part in load_parts(path):
            if part.name in seen:
                raise UserError(f"{path}: part name {part.name!r} is also used in {seen[part.name]}")
            seen[part.name] = path
            pairs.append((Path(path), part))
    return pairs


def run(paths, outdir=None, *, formats=("step", "stl"), unit: str = "mm", progress=None,
        pictures: bool = True, samples=None, stream=None, command: str = "build") -> dict:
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

    Returns
    -------
    dict
        The report (see :func:`parasurf.report.build_report`); also written to
        ``outdir/report.json`` and ``outdir/report.html`` when ``outdir`` is given.

    Raises
    ------
    UserError
        A script cannot be loaded, two parts share a name, or ``outdir`` cannot be written.
    """
    from . import report as _report

    formats = _formats(formats)
    _unit(unit)
    if not paths:
        raise UserError("no part scripts given")
    pairs = collect(paths)
    outdir = None if outdir is None else Path(outdir)
    if outdir is not None:
        _prepare_outdir(outdir)
    started = time.time()
    bar = Progress(len(pairs), stream=stream, enabled=progress)
    records = []
    try:
        for script, part in pairs:
            bar.begin(part.name)
            try:
                rec = process_part(part, outdir, formats=formats, unit=unit, pictures=pictures,
                                   samples=samples, script=script)
            except OSError as exc:
                # Exports failing are the part's; this is the folder itself (pictures) failing.
                raise UserError(f"{outdir}: cannot write ({exc.strerror or exc}"
                                f"{', ' + exc.filename if getattr(exc, 'filename', None) else ''})") from None
            records.append(rec)
            bar.advance(part.name, rec["status"])
    finally:
        bar.close()
    rep = _report.build_report(records, outdir=outdir, started=started, command=command,
                               scripts=[str(p) for p in paths], formats=formats, unit=unit)
    if outdir is not None:
        try:
            _report.write_json(rep, outdir / "report.json")
            _report.write_html(rep, outdir / "report.html", pictures_root=outdir)
        except OSError as exc:
            raise UserError(f"{outdir}: cannot write the report ({exc.strerror or exc})") from None
    return rep
