"""STEP for CAM: the format logic of :func:`parasurf.io.export.export_step`, in stages.

checked items (:mod:`.items`) -> revolved conics converted (:func:`converted`) -> the ways of
writing to try (:func:`writings`) -> XCAF document and STEP text (:func:`render`) -> re-read
and verified (:func:`verified`) -> atomic write of the first way that verifies
(:func:`write`). The OpenCascade calls are in :mod:`parasurf.kernel.exchange` and
:mod:`parasurf.kernel.prepare`; this module imports no OCP.
"""
from __future__ import annotations

import functools
import json
import math
import re
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..analytic import _validate as validate
from ..errors import CheckFailed, KernelError
from ..kernel import exchange, prepare, topo

# The OCP side of this module moved to the kernel; the old names stay importable here.
# isort: off
from ..kernel.exchange import DocEntry, ReadEntry, build_doc, read_step, step_bytes  # noqa: F401  # moved to kernel/exchange.py
from ..kernel.mesh import meshed_copy, triangle_count, write_glb, write_stl  # noqa: F401  # moved to kernel/mesh.py
from ..kernel.prepare import baked, exact_nurbs_conics, non_finite, prepared  # noqa: F401  # moved to kernel/prepare.py
from ..kernel.props import AREA_PIECES, PROPS_EPS, Props, _pieces, _spans, props, solid_props  # noqa: F401  # moved to kernel/props.py
from ..kernel.topo import bbox, compound, count  # noqa: F401  # moved to kernel/topo.py
# isort: on
from . import atomic
from .folder import ensure_folder
from .items import Item

__all__ = ["UNITS", "SCHEMAS", "COLOR_TOLERANCE", "EXACT_CONVERSION", "SolidProps", "Reimport", "Expected",
           "FormulaCheck", "StepItem",
           "StepReport", "StepOptions", "Writing", "scan_non_finite", "converted", "writings", "render",
           "verified", "write"]


def topods(obj):  # moved to kernel/topo.py (to_topods)
    """The ``TopoDS_Shape`` behind ``obj``, or None (:func:`parasurf.kernel.topo.to_topods`)."""
    return topo.to_topods(obj, strict=False)


#: file length unit -> (OCCT ``write.step.unit`` value, millimetres per unit)
UNITS: dict[str, tuple[str, float]] = {"mm": ("MM", 1.0), "inch": ("INCH", 25.4), "m": ("M", 1000.0)}

#: schema -> (OCCT ``write.step.schema`` value, the FILE_SCHEMA name the file must declare)
SCHEMAS: dict[str, tuple[str, str]] = {
    "AP214": ("AP214IS", "AUTOMOTIVE_DESIGN"),
    "AP242": ("AP242DIS", "AP242_MANAGED_MODEL_BASED_3D_ENGINEERING"),
}

#: largest difference allowed between a colour written and the one read back; STEP holds
#: 12 significant digits and OCCT passes colours through linear RGB, which costs ~1e-10.
COLOR_TOLERANCE = 1e-6

#: largest distance, relative to the item's bounding-box diagonal, allowed between a surface
#: of revolution of a conic and the rational B-spline form it is written as (that form is
#: exact: 1e-15 is measured; the margin covers the projection used to measure it)
EXACT_CONVERSION = 1e-10

# A NaN or infinity as the C library or OCCT would print it, outside quoted strings.
_NONFINITE = re.compile(rb"(?i)(?<![A-Z0-9_])[-+]?(nan|inf|infinity)(?![A-Z0-9_])|#(inf|ind|qnan|snan)")
_STRING = re.compile(rb"'(?:[^']|'')*'")


# --------------------------------------------------------------------------- reports

@dataclass(frozen=True)
class SolidProps:
    """Volume (mm^3), area (mm^2) and centroid (mm) of one solid."""

    volume: float
    area: float
    centroid: tuple[float, float, float]


@dataclass(frozen=True)
class Reimport:
    """How the re-read file compares with what was written (all relative, dimensionless).

    Attributes
    ----------
    volume, area : float or None
        Largest |read - written| / |written| over the item and each of its solids
        (volume None for items without solids).
    centroid : float
        Largest centroid distance divided by the item's bounding-box diagonal.
    file_volume, file_area, file_centroid : float or None
        The same for the validation properties stored in the file (None where the
        file carries none for the item).
    color : float
        Largest absolute difference of the sRGB components.
    """

    volume: float | None
    area: float
    centroid: float
    file_volume: float | None
    file_area: float | None
    file_centroid: float | None
    color: float


@dataclass(frozen=True)
class Expected:
    """An item's volume and area from its formulas (never from a B-rep), and how closely the file must agree.

    Attributes
    ----------
    volume, area : float or None
        The formulas' figures (``parasurf.analytic.solids.solid_measures``); None where there is none.
    tolerance : float
        Relative: the file's figures may differ from these by this much plus the re-import tolerance
        (the cross-check's bound for the part, widened by the formulas' own error estimate).
    source : str
        Where the figures come from, for messages ("formula (pappus)", ...).
    """

    volume: float | None
    area: float | None
    tolerance: float
    source: str = "formula"

    @classmethod
    def of(cls, where: str, value) -> Expected | None:
        """``value`` validated (None stays None); ValueError naming ``where``."""
        if value is None:
            return None
        if not isinstance(value, Expected):
            raise ValueError(f"{where}: expected a parasurf.io.step.Expected or None, got {validate._describe(value)}")
        for name in ("volume", "area"):
            figure = getattr(value, name)
            if figure is not None:
                validate.scalar(f"{where}.{name}", figure, positive=True)
        validate.scalar(f"{where}.tolerance", value.tolerance, positive=True)
        return value


@dataclass(frozen=True)
class FormulaCheck:
    """The file and the in-memory shape against the formulas (relative differences; None without a figure).

    ``file_volume``, ``file_area``: |file - formula| / formula; ``memory_volume``, ``memory_area``:
    |in-memory - formula| / formula (reported, not held to: the cross-check holds the in-memory shape).
    """

    source: str
    tolerance: float
    volume: float | None
    area: float | None
    file_volume: float | None
    file_area: float | None
    memory_volume: float | None
    memory_area: float | None


@dataclass(frozen=True)
class StepItem:
    """One product of a STEP file as written, in millimetres.

    ``volume`` is None for an item without solids (a face or shell); ``centroid`` is then
    the area centroid. ``solids`` lists each solid's properties in file order. ``n_faces``
    counts the faces as written (after ``split_closed``). ``formula`` compares the file and the
    shape with the item's :class:`Expected` figures, when it has them and the file was verified.
    """

    name: str
    color: tuple[float, float, float]
    n_solids: int
    n_faces: int
    volume: float | None
    area: float
    centroid: tuple[float, float, float]
    solids: tuple[SolidProps, ...]
    reimport: Reimport | None
    formula: FormulaCheck | None = None


@dataclass(frozen=True)
class StepReport:
    """What :func:`parasurf.io.export.export_step` wrote and how the re-read file compared.

    Attributes
    ----------
    path : str
        The file written.
    unit, schema : str
        As requested ("mm", "inch", "m"; "AP214", "AP242").
    bytes : int
        File size.
    tolerance : float
        Relative tolerance the re-import was held to.
    verified : bool
        Whether the file was re-read and checked (``verify=True``).
    validation_properties : int
        Number of geometric validation property definitions in the file.
    items : tuple of StepItem
    split_closed, pcurves : bool
        How the file kept was written; ``split_closed`` is False when no face needed splitting.
    notes : tuple of str
        What was converted for the file and why (a surface of revolution of a conic is
        written as its exact rational B-spline form, with the deviation measured), then
        the ways of writing tried before the one kept that did not verify, and why.
    """

    path: str
    unit: str
    schema: str
    bytes: int
    tolerance: float
    verified: bool
    validation_properties: int
    items: tuple[StepItem, ...]
    split_closed: bool = False
    pcurves: bool = False
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (tuples become lists)."""
        return json.loads(json.dumps(asdict(self)))


# --------------------------------------------------------------------------- options

@dataclass(frozen=True)
class StepOptions:
    """The validated options of one STEP export (see ``export_step`` for their meaning).

    ``pcurves`` None tries with, then without.
    """

    unit: str
    schema: str
    verify: bool
    tolerance: float
    split_closed: bool
    pcurves: bool | None
    expected: tuple = ()

    @classmethod
    def of(cls, unit, schema, *, verify, tolerance, split_closed, pcurves, expected=None) -> StepOptions:
        """Validate the arguments (ValueError naming the parameter); ``expected`` is checked against the
        number of items by :meth:`expected_for`."""
        if unit not in UNITS:
            raise ValueError(f"unit: expected one of {sorted(UNITS)}, got {validate._describe(unit)}")
        if schema not in SCHEMAS:
            raise ValueError(f"schema: expected one of {sorted(SCHEMAS)}, got {validate._describe(schema)}")
        for flag, value in (("verify", verify), ("split_closed", split_closed),
                            ("pcurves", True if pcurves is None else pcurves)):
            if not isinstance(value, bool):
                raise ValueError(f"{flag}: expected True or False, got {validate._describe(value)}")
        tol = validate.scalar("tolerance", tolerance, positive=True)
        if expected is not None and (isinstance(expected, str | Expected) or not hasattr(expected, "__len__")):
            raise ValueError(f"expected: expected a sequence with one Expected (or None) per item, "
                             f"got {validate._describe(expected)}")
        figures = () if expected is None else tuple(Expected.of(f"expected[{i}]", e) for i, e in enumerate(expected))
        return cls(unit, schema, verify, tol, split_closed, pcurves, figures)

    def expected_for(self, n_items: int) -> tuple:
        """One :class:`Expected` or None per item; ValueError when ``expected`` has another length."""
        if not self.expected:
            return (None,) * n_items
        if len(self.expected) != n_items:
            raise ValueError(f"expected: expected {n_items} entries (one per item), got {len(self.expected)}")
        return self.expected


@dataclass(frozen=True)
class Writing:
    """One way of writing the items: closed faces split or not, pcurves or not, the shapes as written."""

    split_closed: bool
    pcurves: bool
    shapes: tuple

    def describe(self) -> str:
        return f"split_closed={self.split_closed}, pcurves={self.pcurves}"


@dataclass(frozen=True)
class Verified:
    """What the re-read file showed: one comparison per item (None unverified), property count, and
    per item the comparison with its formulas (None without)."""

    reimports: list
    validation_properties: int
    formulas: list = field(default_factory=list)


# --------------------------------------------------------------------------- stages

def scan_non_finite(data: bytes, what: str) -> None:
    """CheckFailed when ``data`` holds a NaN or infinity token outside quoted strings."""
    bare = _STRING.sub(b"''", data)
    m = _NONFINITE.search(bare)
    if m:
        raise CheckFailed(f"{what}: the file text holds a non-finite number {m.group(0).decode(errors='replace')!r}")


def converted(items: list[Item]) -> tuple[list[Item], list[str]]:
    """Items with their revolved conics in the exact rational B-spline form, and notes.

    The properties stay those of the shape as given, so the re-import check also holds the
    converted file to them (see :func:`parasurf.kernel.prepare.exact_nurbs_conics`).
    """
    out, notes = [], []
    for it in items:
        shape, why = prepare.exact_nurbs_conics(it.shape, EXACT_CONVERSION * it.size)
        out.append(replace(it, shape=shape) if why else it)
        notes += [f"item {it.name!r}: {w}" for w in why]
    return out, notes


def writings(items: list[Item], options: StepOptions) -> list[Writing]:
    """The ways of writing to try, in order of preference.

    OCCT 7.9.3 does not read every way of writing a shape back as written (see the
    split_closed and pcurves parameters of ``export_step``): (split, pcurves), (split, no
    pcurves), (unsplit, pcurves), (unsplit, no pcurves), as the options allow; splitting
    only when it changes a face; only the first when nothing is verified.
    """
    curves = (True, False) if options.pcurves is None else (options.pcurves,)
    out = []
    if options.split_closed:
        split = tuple(prepare.prepared(it.shape, split_closed=True) for it in items)
        if any(topo.count(w, "face") != it.n_faces for w, it in zip(split, items)):
            out += [Writing(True, c, split) for c in curves]
    plain = tuple(prepare.prepared(it.shape, split_closed=False) for it in items)
    out += [Writing(False, c, plain) for c in curves]
    return out if options.verify else out[:1]


def render(items: list[Item], writing: Writing, options: StepOptions) -> bytes:
    """The STEP text of one way of writing (XCAF document -> bytes), scanned for non-finite numbers."""
    unit_code, mm_per_unit = UNITS[options.unit]
    schema_code, _ = SCHEMAS[options.schema]
    entries = [exchange.DocEntry(it.name, it.color, w, it.props) for it, w in zip(items, writing.shapes)]
    data = exchange.step_bytes(entries, unit_code=unit_code, schema_code=schema_code, centroid_scale=mm_per_unit,
                               pcurves=writing.pcurves)
    scan_non_finite(data, "STEP")
    return data


def _solid_volume(solid: Props) -> float:
    """The volume of one solid's Props (never None: items refuses solids without one)."""
    if solid.volume is None:
        raise ValueError("a solid without a volume")
    return solid.volume


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


def _dist(a, b, size: float) -> float:
    return float(np.linalg.norm(np.subtract(a, b))) / size


def _compare(item: Item, back: exchange.ReadEntry) -> Reimport:
    vols = ([_rel(back.props.volume, item.props.volume)]
            if item.props.volume is not None and back.props.volume is not None else [])
    areas = [_rel(back.props.area, item.props.area)]
    cents = [_dist(back.props.centroid, item.props.centroid, item.size)]
    for got, want in zip(back.solids, item.solids):
        vols.append(_rel(_solid_volume(got), _solid_volume(want)))
        areas.append(_rel(got.area, want.area))
        cents.append(_dist(got.centroid, want.centroid, item.size))
    fv = (_rel(back.file_volume, item.props.volume)
          if back.file_volume is not None and item.props.volume is not None else None)
    fa = _rel(back.file_area, item.props.area) if back.file_area is not None else None
    fc = _dist(back.file_centroid, item.props.centroid, item.size) if back.file_centroid is not None else None
    col = float(np.max(np.abs(np.subtract(back.color, item.color)))) if back.color is not None else math.inf
    return Reimport(max(vols) if vols else None, max(areas), max(cents), fv, fa, fc, col)


def _formula_check(item: Item, back: exchange.ReadEntry, expected: Expected | None) -> FormulaCheck | None:
    """The file's and the in-memory shape's volume and area against the formulas' (None without figures)."""
    if expected is None:
        return None

    def rel(value, reference):
        return None if value is None or reference is None else _rel(value, reference)
    return FormulaCheck(expected.source, expected.tolerance, expected.volume, expected.area,
                        rel(back.props.volume, expected.volume), rel(back.props.area, expected.area),
                        rel(item.props.volume, expected.volume), rel(item.props.area, expected.area))


def _formula_note(figure: str, formula: FormulaCheck | None) -> str:
    """Which of file and in-memory shape the formula sides with, for a message about ``figure``."""
    if formula is None or getattr(formula, figure, None) is None:
        return ""
    return (f"; {figure} by the {formula.source} {getattr(formula, figure):.12g}: the file's is "
            f"{getattr(formula, 'file_' + figure):.3g} from it, the in-memory shape's "
            f"{getattr(formula, 'memory_' + figure):.3g}")


def _figure_problems(where: str, item: Item, back: exchange.ReadEntry, d: Reimport, tol: float,
                     formula: FormulaCheck | None) -> list[str]:
    """File against in-memory shape (volume, area, centroid), and file against the formulas."""
    bad = []
    for figure in ("volume", "area", "centroid"):
        value = getattr(d, figure)
        if value is not None and not value <= tol:
            shown = ("" if figure == "centroid" else
                     f" (file {getattr(back.props, figure):.12g}, in memory {getattr(item.props, figure):.12g})")
            bad.append(f"{where}: re-imported {figure} differs by {value:.3g} (relative) from the in-memory "
                       f"shape's{shown}, tolerance {tol:g}{_formula_note(figure, formula)}")
    if formula is None:
        return bad
    for figure in ("volume", "area"):
        value, bound = getattr(formula, "file_" + figure), formula.tolerance + tol
        if value is not None and not value <= bound:
            bad.append(f"{where}: the file's {figure} {getattr(back.props, figure):.12g} differs from the "
                       f"{figure} by the {formula.source} {getattr(formula, figure):.12g} by {value:.3g} (relative), "
                       f"tolerance {bound:.3g}; the in-memory shape's is {getattr(formula, 'memory_' + figure):.3g} "
                       "from it")
    return bad


def _problems(item: Item, back: exchange.ReadEntry, d: Reimport, tol: float,
              formula: FormulaCheck | None = None) -> list[str]:
    where = f"item {item.name!r}"
    bad = []
    if back.name != item.name:
        bad.append(f"{where}: name read back as {back.name!r}")
    if not d.color <= COLOR_TOLERANCE:
        bad.append(f"{where}: colour read back as {back.color}, wrote {item.color}")
    if len(back.solids) != len(item.solids):
        bad.append(f"{where}: {len(back.solids)} solid(s) read back, wrote {len(item.solids)}")
    if (back.props.volume is None) != (item.props.volume is None):
        bad.append(f"{where}: volume read back as {back.props.volume}, wrote {item.props.volume}")
    bad += _figure_problems(where, item, back, d, tol, formula)
    for figure, present in (("file_volume", item.props.volume is not None), ("file_area", True),
                           ("file_centroid", True)):
        value = getattr(d, figure)
        if value is None and present:
            bad.append(f"{where}: the file's validation property {figure[5:]} was not read back")
        elif value is not None and not value <= tol:
            bad.append(f"{where}: the file's validation property {figure[5:]} differs by {value:.3g} (relative)")
    return bad


def _count_validation_props(text: bytes) -> dict[str, int]:
    found = re.findall(rb"PROPERTY_DEFINITION\(\s*'geometric validation property'\s*,\s*'([^']*)'", text)
    names = [f.decode().lower() for f in found]
    return {k: names.count(k) for k in ("volume", "surface area", "centroid")}


def _reread_step(tmp: str) -> list[exchange.ReadEntry]:
    # A seam of its own so that tests can inject a verification failure. Read in a child
    # process (text checked, time-limited, memory-capped): a file OCCT hangs or crashes on
    # is a failed verification, not a hung or dead export.
    return exchange.read_step_isolated(tmp)


def _text_checks(tmp: str, data: bytes, items: list[Item], options: StepOptions) -> int:
    """The file holds the bytes rendered, declares the schema and the validation properties; their count."""
    text = Path(tmp).read_bytes()
    if text != data:
        raise CheckFailed(f"STEP: the temporary file {tmp} does not hold the bytes written")
    scan_non_finite(text, "STEP")
    schema_name = SCHEMAS[options.schema][1]
    header = re.search(rb"FILE_SCHEMA\s*\(\s*\(\s*'([^']*)'", text)
    if header is None or not header.group(1).upper().startswith(schema_name.encode()):
        raise CheckFailed(f"STEP: FILE_SCHEMA is {header.group(1) if header else None!r}, expected {schema_name}")
    counts = _count_validation_props(text)
    wanted = {"volume": sum(it.props.volume is not None for it in items),
              "surface area": len(items), "centroid": len(items)}
    if any(counts[k] < v for k, v in wanted.items()):
        raise CheckFailed(f"STEP: validation properties {counts} in the file, expected at least {wanted}")
    return sum(counts.values())


#: the sub-shapes whose numbers must come back as written
_COUNTED = ("solid", "face", "edge")


def _topology_problems(items: list[Item], written: tuple, back: list[exchange.ReadEntry]) -> list[str]:
    """Items whose solids, faces or (distinct) edges read back in another number than written."""
    bad = []
    for it, shape, b in zip(items, written, back):
        wrote = [topo.count(shape, kind, unique=True) for kind in _COUNTED]
        read = [topo.count(b.shape, kind, unique=True) for kind in _COUNTED]
        if wrote != read:
            bad.append(f"item {it.name!r}: read back {dict(zip(_COUNTED, read))}, wrote {dict(zip(_COUNTED, wrote))}")
    return bad


def verified(tmp: str, data: bytes, items: list[Item], options: StepOptions, written: tuple | None = None
             ) -> Verified:
    """Check the temporary file: its text, then (``verify``) names, colours, properties and the
    numbers of solids, faces and edges (against ``written``, the shapes as written) re-read."""
    n_props = _text_checks(tmp, data, items, options)
    if not options.verify:
        return Verified([None] * len(items), n_props)
    try:
        back = _reread_step(tmp)
    except KernelError as exc:
        raise CheckFailed(f"STEP: the file does not read back ({exc})") from None
    if len(back) != len(items):
        raise CheckFailed(f"STEP: {len(back)} product(s) read back, wrote {len(items)}")
    deltas, formulas, problems = [], [], []
    for it, b, expected in zip(items, back, options.expected_for(len(items))):
        d, formula = _compare(it, b), _formula_check(it, b, expected)
        deltas.append(d)
        formulas.append(formula)
        problems += _problems(it, b, d, options.tolerance, formula)
    if written is not None:
        problems += _topology_problems(items, written, back)
    if problems:
        raise CheckFailed("STEP re-import failed: " + "; ".join(problems))
    return Verified(deltas, n_props, formulas)


def _report(target: Path, items: list[Item], writing: Writing, result: Verified, options: StepOptions,
            notes: list[str]) -> StepReport:
    formulas = result.formulas or [None] * len(items)
    out = tuple(StepItem(it.name, it.color, len(it.solids), topo.count(w, "face"), it.props.volume, it.props.area,
                         it.props.centroid,
                         tuple(SolidProps(_solid_volume(s), s.area, s.centroid) for s in it.solids), d, f)
                for it, w, d, f in zip(items, writing.shapes, result.reimports, formulas))
    return StepReport(str(target), options.unit, options.schema, target.stat().st_size, options.tolerance,
                      options.verify, result.validation_properties, out, writing.split_closed, writing.pcurves,
                      tuple(notes))


def _memory_problems(items: list[Item], options: StepOptions) -> list[str]:
    """Items whose in-memory shape already disagrees with its formulas: no file can agree with both."""
    bad = []
    for it, expected in zip(items, options.expected_for(len(items))):
        for figure in ("volume", "area") if expected is not None else ():
            value, reference = getattr(it.props, figure), getattr(expected, figure)
            if value is None or reference is None:
                continue
            bound = expected.tolerance + options.tolerance
            if not _rel(value, reference) <= bound:
                bad.append(f"item {it.name!r}: the in-memory shape's {figure} {value:.12g} differs from the "
                           f"{figure} by the {expected.source} {reference:.12g} by {_rel(value, reference):.3g} "
                           f"(relative), tolerance {bound:.3g}")
    return bad


def write(items: list[Item], target: Path, options: StepOptions) -> StepReport:
    """Write the first way of writing that verifies, atomically; CheckFailed naming them all when none does.

    An item whose in-memory shape disagrees with its :class:`Expected` figures is refused first
    (CheckFailed, nothing written): no way of writing can make the file agree with both.
    """
    problems = _memory_problems(items, options) if options.verify else []
    if problems:
        raise CheckFailed("STEP not written: " + "; ".join(problems) + " (no file can agree with both)")
    ensure_folder(target)   # only now: a refused item leaves no new folder behind
    items, notes = converted(items)
    ways = writings(items, options)
    rejected: list[str] = []
    for k, writing in enumerate(ways):
        data = render(items, writing, options)
        try:
            result = atomic.atomic_write(target, atomic.bytes_producer(data),
                                         functools.partial(verified, data=data, items=items, options=options,
                                                           written=writing.shapes))
            break
        except CheckFailed as exc:
            if k + 1 == len(ways):
                if rejected:
                    others = "; ".join(rejected)
                    raise CheckFailed(f"{exc} (other ways of writing failed too: {others})") from None
                raise
            rejected.append(f"{writing.describe()} did not verify: {exc}")
    return _report(target, items, writing, result, options, notes + rejected)
