"""STEP for CAM, STL and glTF for viewing: atomic, validated writers.

Every writer here follows the same sequence, so that a file at the target path is
always whole and checked, and a failure leaves nothing behind:

1. Validate the input before anything is written: null shapes, shapes without faces,
   solids of zero (or negative) volume and non-finite geometry (a NaN or infinity in a
   vertex, a pole, weight or knot, a placement or the bounding box) are a ``ValueError``
   naming the item.
2. Produce the file content into a temporary file in the target's folder, flushed and
   ``fsync``-ed. STEP text is rendered in memory first and scanned for ``NAN``/``INF``
   tokens before it touches the disk.
3. Re-read the temporary file and check it (STEP: names, colours, validation
   properties, and per solid volume, area and centroid after re-import; STL/glTF:
   triangle count and the mesh's bounding box). A failure raises
   :class:`parasurf.errors.CheckFailed`. OCCT 7.9.3 does not read back every STEP
   rendering of every shape as written, so :func:`export_step` tries a few (closed
   faces split or not, pcurves or not) and keeps the first that verifies. Surfaces of
   revolution of an ellipse, parabola or hyperbola are written in their exact rational
   B-spline form (deviation measured, recorded in ``StepReport.notes``), which readers
   outside OpenCascade accept where they refuse the revolved conic (arris 0.9.1 does).
4. ``os.replace`` it onto the target and ``fsync`` the folder. On any failure the
   temporary file is removed and an existing target is left as it was.

Units. parasurf's model unit is the millimetre: shape coordinates are millimetres.
``unit`` is the STEP file's length unit; the geometry is scaled into it by OCCT and
the file declares it, so the file re-read in millimetres has the original size.
glTF files are written in metres with +Y up, as the glTF specification requires.

Volumes, areas and centroids (reported, written as STEP validation properties, and
compared after re-import) are integrated over the faces' knot spans cut into small
pieces: OCCT's whole-face integration is off by up to 4e-5 on spline faces.

Colours are sRGB triples in [0, 1] (what a colour picker shows); STEP files hold them
as given, glTF converts them to its linear base colour.

All OpenCascade calls live in :mod:`parasurf._step`.
"""
from __future__ import annotations

import json
import math
import os
import re
import struct
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from . import step as K
from ..analytic import _validate as V
from . import atomic as _atomic_mod
from ..errors import CheckFailed, KernelError

__all__ = ["export_step", "export_stl", "export_gltf", "StepReport", "StepItem", "SolidProps",
           "Reimport", "MeshReport", "UNITS", "SCHEMAS", "DEFAULT_COLOR"]

#: file length unit -> (OCCT ``write.step.unit`` value, millimetres per unit)
UNITS: dict[str, tuple[str, float]] = {"mm": ("MM", 1.0), "inch": ("INCH", 25.4), "m": ("M", 1000.0)}

#: schema -> (OCCT ``write.step.schema`` value, the FILE_SCHEMA name the file must declare)
SCHEMAS: dict[str, tuple[str, str]] = {
    "AP214": ("AP214IS", "AUTOMOTIVE_DESIGN"),
    "AP242": ("AP242DIS", "AP242_MANAGED_MODEL_BASED_3D_ENGINEERING"),
}

#: colour of an item given none (the :class:`parasurf.part.Part` default)
DEFAULT_COLOR = (0.62, 0.66, 0.72)

#: largest difference allowed between a colour written and the one read back; STEP holds
#: 12 significant digits and OCCT passes colours through linear RGB, which costs ~1e-10.
COLOR_TOLERANCE = 1e-6

#: largest distance, relative to the item's bounding-box diagonal, allowed between a surface
#: of revolution of a conic and the rational B-spline form it is written as (that form is
#: exact: 1e-15 is measured; the margin covers the projection used to measure it)
EXACT_CONVERSION = 1e-10

#: a solid whose volume is at most this times its bounding-box diagonal cubed is "zero volume"
ZERO_VOLUME = 1e-12

_UMASK = _atomic_mod.UMASK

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
class StepItem:
    """One product of a STEP file as written, in millimetres.

    ``volume`` is None for an item without solids (a face or shell); ``centroid`` is then
    the area centroid. ``solids`` lists each solid's properties in file order. ``n_faces``
    counts the faces as written (after ``split_closed``).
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


@dataclass(frozen=True)
class StepReport:
    """What :func:`export_step` wrote and how the re-read file compared.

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
        How the file kept was written (see :func:`export_step`); ``split_closed`` is False
        when no face needed splitting.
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


@dataclass(frozen=True)
class MeshReport:
    """What :func:`export_stl` / :func:`export_gltf` wrote.

    Attributes
    ----------
    path, format : str
        File written and "stl" or "glb".
    bytes, triangles : int
        File size and triangle count read back from the file.
    deflection, angular_deflection : float
        Linear (mm) and angular (rad) meshing deflection.
    shape_bbox : ((3,), (3,))
        Exact bounding box of the shape(s), mm, model axes.
    mesh_bbox : ((3,), (3,))
        Bounding box of the vertices read back, in the file's own axes and unit
        (STL: mm, model axes; glTF: metres, +Y up).
    names : tuple of str
        Item names (glTF nodes); empty for STL.
    """

    path: str
    format: str
    bytes: int
    triangles: int
    deflection: float
    angular_deflection: float
    shape_bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    mesh_bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    names: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (tuples become lists)."""
        return json.loads(json.dumps(asdict(self)))


# --------------------------------------------------------------------------- inputs

@dataclass(frozen=True)
class _Item:
    name: str
    color: tuple[float, float, float]
    shape: Any  # TopoDS_Shape, identity location
    props: K.Props
    solids: tuple[K.Props, ...]
    n_faces: int
    size: float  # bounding-box diagonal, mm
    box: np.ndarray


def _is_shape(obj) -> bool:
    return K.topods(obj) is not None or K.topods(getattr(obj, "shape", None)) is not None


def _shape_of(obj):
    """TopoDS_Shape of a Shape, a TopoDS_Shape or a parasurf BrepBuild (``.shape``)."""
    return K.topods(obj) if K.topods(obj) is not None else K.topods(getattr(obj, "shape", None))


def _entry(i: int, entry) -> tuple[str | None, Any, Any]:
    """(name or None, shape object, colour or None) of one entry of ``items``."""
    if _is_shape(entry):
        label = getattr(entry, "label", None)
        return (label if isinstance(label, str) and label else None), entry, None
    if isinstance(entry, (tuple, list)) and len(entry) in (2, 3):
        head, shape = entry[0], entry[1]
        if hasattr(head, "name") and hasattr(head, "color") and not isinstance(head, str):
            if len(entry) == 3:
                raise ValueError(f"items[{i}]: expected (part, shape), got a 3-tuple starting with a Part")
            return head.name, shape, head.color
        if isinstance(head, str):
            return head, shape, (entry[2] if len(entry) == 3 else None)
    if hasattr(entry, "surface") and hasattr(entry, "name"):
        raise ValueError(f"items[{i}]: expected a shape with the part, got the Part {entry.name!r} alone "
                         f"(a Part holds the analytic surface, not the B-rep): pass (part, shape)")
    raise ValueError(f"items[{i}]: expected a Shape, (name, shape), (name, shape, rgb) or (part, shape), "
                     f"got {V._describe(entry)}")


def _color(where: str, value) -> tuple[float, float, float]:
    rgb = V.finite_array(where, value, ndim=1)
    if rgb.shape != (3,) or rgb.min() < 0 or rgb.max() > 1:
        raise ValueError(f"{where}: expected three sRGB numbers in [0, 1], got {V._describe(value)}")
    return tuple(float(c) for c in rgb)


def _name(where: str, value) -> str:
    if not isinstance(value, str) or not value or not value.isascii() or not value.isprintable():
        raise ValueError(f"{where}: expected a non-empty printable ASCII name, got {V._describe(value)}")
    return value


def _normalise(items, names, colors) -> list[tuple[str, tuple[float, float, float], Any]]:
    """Items as (name, colour, shape object), validated for form only (no kernel calls)."""
    single = _is_shape(items) or (isinstance(items, tuple) and len(items) in (2, 3)
                                  and (isinstance(items[0], str) or hasattr(items[0], "color"))
                                  and _is_shape(items[1]))
    seq = [items] if single else items
    if isinstance(seq, (str, bytes)) or not hasattr(seq, "__iter__"):
        raise ValueError(f"items: expected a Shape or a list of items, got {V._describe(items)}")
    seq = list(seq)
    if not seq:
        raise ValueError("items: expected at least one item, got an empty list")
    for what, given in (("names", names), ("colors", colors)):
        if given is not None and (isinstance(given, str) or len(given) != len(seq)):
            raise ValueError(f"{what}: expected {len(seq)} entries (one per item), got {V._describe(given)}")
    out = []
    for i, entry in enumerate(seq):
        name, shape, color = _entry(i, entry)
        if names is not None:
            name = names[i]
        if colors is not None:
            color = colors[i]
        name = _name(f"items[{i}] name", name if name is not None else f"item{i + 1}")
        color = _color(f"items[{i}] ({name!r}) color", DEFAULT_COLOR if color is None else color)
        out.append((name, color, shape))
    return out


def _checked(where: str, name: str, color, obj) -> _Item:
    """Refuse what cannot make a valid file; measure what can. Raises ValueError naming ``where``."""
    shape = _shape_of(obj)
    label = f"{where} ({name!r})"
    if shape is None:
        raise ValueError(f"{label}: expected a build123d Shape or TopoDS_Shape, got {type(obj).__name__}")
    if shape.IsNull():
        raise ValueError(f"{label}: expected a shape with geometry, got a null shape")
    why = K.non_finite(shape)
    if why is not None:
        raise ValueError(f"{label}: expected finite geometry, but {why}")
    n_faces = K.count(shape, "face")
    if n_faces == 0:
        raise ValueError(f"{label}: expected a shape with faces, got one with none ({shape.ShapeType().name})")
    shape = K.baked(shape)
    box = K.bbox(shape)
    if box is None:
        raise ValueError(f"{label}: expected a bounded shape, got one whose bounding box is void or open")
    size = float(np.linalg.norm(box[1] - box[0]))
    if not size > 0:
        raise ValueError(f"{label}: expected a shape of non-zero size, got a bounding box of diagonal {size}")
    total = K.props(shape)
    solids = tuple(K.solid_props(shape, total))
    for k, sp in enumerate(solids):
        if not sp.volume > ZERO_VOLUME * size ** 3:
            raise ValueError(f"{label}: expected solids of positive volume, but solid {k} has volume "
                             f"{sp.volume:.6g} mm^3 (zero, or inside-out when negative)")
    numbers = [total.area, *total.centroid] + ([total.volume] if total.volume is not None else [])
    if not np.all(np.isfinite(numbers)) or not total.area > 0:
        raise ValueError(f"{label}: expected finite, positive properties, got area {total.area}, "
                         f"volume {total.volume}, centroid {total.centroid}")
    return _Item(name, color, shape, total, solids, n_faces, size, box)


def _target(path) -> Path:
    try:
        p = Path(os.fsdecode(path))
    except TypeError:
        raise ValueError(f"path: expected a file path, got {V._describe(path)}") from None
    if p.is_dir():
        raise ValueError(f"path: expected a file path, got the folder {str(p)!r}")
    return p


# --------------------------------------------------------------------------- atomic write

_atomic = _atomic_mod.atomic_write
_write_bytes = _atomic_mod.bytes_producer


def _scan_non_finite(data: bytes, what: str) -> None:
    """CheckFailed when ``data`` holds a NaN or infinity token outside quoted strings."""
    bare = _STRING.sub(b"''", data)
    m = _NONFINITE.search(bare)
    if m:
        raise CheckFailed(f"{what}: the file text holds a non-finite number {m.group(0).decode(errors='replace')!r}")


# --------------------------------------------------------------------------- STEP

def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


def _dist(a, b, size: float) -> float:
    return float(np.linalg.norm(np.subtract(a, b))) / size


def _compare(item: _Item, back: K.ReadEntry) -> Reimport:
    vols = ([_rel(back.props.volume, item.props.volume)] if item.props.volume is not None and back.props.volume is not None
            else [])
    areas = [_rel(back.props.area, item.props.area)]
    cents = [_dist(back.props.centroid, item.props.centroid, item.size)]
    for got, want in zip(back.solids, item.solids):
        vols.append(_rel(got.volume, want.volume))
        areas.append(_rel(got.area, want.area))
        cents.append(_dist(got.centroid, want.centroid, item.size))
    fv = (_rel(back.file_volume, item.props.volume)
          if back.file_volume is not None and item.props.volume is not None else None)
    fa = _rel(back.file_area, item.props.area) if back.file_area is not None else None
    fc = _dist(back.file_centroid, item.props.centroid, item.size) if back.file_centroid is not None else None
    col = float(np.max(np.abs(np.subtract(back.color, item.color)))) if back.color is not None else math.inf
    return Reimport(max(vols) if vols else None, max(areas), max(cents), fv, fa, fc, col)


def _step_problems(item: _Item, back: K.ReadEntry, d: Reimport, tol: float) -> list[str]:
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
    for field in ("volume", "area", "centroid"):
        value = getattr(d, field)
        if value is not None and not value <= tol:
            bad.append(f"{where}: re-imported {field} differs by {value:.3g} (relative), tolerance {tol:g}")
    for field, present in (("file_volume", item.props.volume is not None), ("file_area", True),
                           ("file_centroid", True)):
        value = getattr(d, field)
        if value is None and present:
            bad.append(f"{where}: the file's validation property {field[5:]} was not read back")
        elif value is not None and not value <= tol:
            bad.append(f"{where}: the file's validation property {field[5:]} differs by {value:.3g} (relative)")
    return bad


def _count_validation_props(text: bytes) -> dict[str, int]:
    found = re.findall(rb"PROPERTY_DEFINITION\(\s*'geometric validation property'\s*,\s*'([^']*)'", text)
    names = [f.decode().lower() for f in found]
    return {k: names.count(k) for k in ("volume", "surface area", "centroid")}


def export_step(items, path, unit: str = "mm", schema: str = "AP214", *, names=None, colors=None,
                verify: bool = True, tolerance: float = 1e-6, split_closed: bool = True,
                pcurves: bool | None = None) -> StepReport:
    """Write shapes to a STEP file for CAM, atomically, and check the file by re-reading it.

    Each item becomes one STEP product with its name, its colour, and geometric
    validation properties (volume, surface area, centroid) that a receiving system can
    check its import against.

    Parameters
    ----------
    items : Shape, or list of entries
        A build123d Shape (or ``TopoDS_Shape``, or a parasurf ``BrepBuild``), or a list
        whose entries are each one of: a shape; ``(name, shape)``; ``(name, shape, rgb)``;
        ``(part, shape)`` with ``part`` a :class:`parasurf.part.Part` (its ``name`` and
        ``color`` are used). A shape may be a solid, a compound of solids, a shell or a
        face; coordinates are millimetres. Default name: the build123d ``label``, else
        ``"item<k>"``; default colour :data:`DEFAULT_COLOR`.
    path : str or os.PathLike
        Target file; its folder must exist and be writable.
    unit : {"mm", "inch", "m"}
        The file's length unit; the geometry is scaled into it.
    schema : {"AP214", "AP242"}
        AP214 (automotive_design) or AP242 (managed model based 3D engineering).
    names : sequence of str, optional
        One printable ASCII name per item, overriding the entries' names.
    colors : sequence of (3,) sRGB in [0, 1], optional
        One colour per item, overriding the entries' colours.
    verify : bool
        Re-read the temporary file and compare (default); False only writes atomically.
    tolerance : float
        Relative tolerance of the re-import check: volumes and areas relative to their
        value, centroids relative to the item's bounding-box diagonal.
    split_closed : bool
        Split faces that are closed in a periodic direction (a full sphere's single face)
        in two (ShapeUpgrade_ShapeDivideClosed) where that verifies, else write them as they
        are (default); False never splits. OCCT writes such a face with a VERTEX_LOOP bound
        that STEP readers outside OpenCascade may refuse (arris 0.9.1 does). Geometry,
        volume and area are unchanged, which the re-import check confirms.
    pcurves : bool, optional
        Write each edge's parametric curves on its faces (PCURVE) or not; None (default)
        tries with, then without. OCCT 7.9.3 reads neither choice back correctly for every
        shape: with pcurves, the split sphere of ``parasurf.brep`` (a left-handed spherical
        surface on a reversed face) comes back with twice its volume; without them, the
        brep paraboloid of Eq. 6-5 comes back with its centroid 1.7 % off.

    A surface of revolution of an ellipse, parabola or hyperbola is written as its exact
    rational B-spline form (``_step.exact_nurbs_conics``: distance to the original surface
    measured, at most ``EXACT_CONVERSION`` times the item's size, 1e-15 mm measured), with a
    note; the properties written and checked stay those of the shape as given.

    When ``verify`` is on, the ways of writing allowed by ``split_closed`` and ``pcurves``
    are tried in the order (split, pcurves), (split, no pcurves), (unsplit, pcurves),
    (unsplit, no pcurves); the first file that verifies is kept, and the report records
    how it was written and why the others were rejected.

    Returns
    -------
    StepReport

    Raises
    ------
    ValueError
        Bad arguments, or an item that is null, has no faces, has a solid of zero or
        negative volume, or holds non-finite geometry — before anything is written.
    parasurf.errors.CheckFailed
        The written file does not read back as written (no file is left).
    parasurf.errors.KernelError
        OpenCascade failed to translate or write.
    OSError
        The folder cannot be written (nothing is left behind).
    """
    if unit not in UNITS:
        raise ValueError(f"unit: expected one of {sorted(UNITS)}, got {V._describe(unit)}")
    if schema not in SCHEMAS:
        raise ValueError(f"schema: expected one of {sorted(SCHEMAS)}, got {V._describe(schema)}")
    for flag, value in (("verify", verify), ("split_closed", split_closed),
                        ("pcurves", True if pcurves is None else pcurves)):
        if not isinstance(value, bool):
            raise ValueError(f"{flag}: expected True or False, got {V._describe(value)}")
    tol = V.scalar("tolerance", tolerance, positive=True)
    target = _target(path)
    checked = [_checked(f"items[{i}]", n, c, s) for i, (n, c, s) in enumerate(_normalise(items, names, colors))]
    # Revolved conics go to the file in their exact rational B-spline form (see
    # _step.exact_nurbs_conics); the properties stay those of the shape as given, so the
    # re-import check below also holds the converted file to them.
    conversions: list[str] = []
    for k, it in enumerate(checked):
        shape, why = K.exact_nurbs_conics(it.shape, EXACT_CONVERSION * it.size)
        if why:
            checked[k] = replace(it, shape=shape)
            conversions += [f"item {it.name!r}: {w}" for w in why]

    unit_code, mm_per_unit = UNITS[unit]
    schema_code, schema_name = SCHEMAS[schema]

    def render(written: list, curve: bool) -> bytes:
        entries = [K.DocEntry(it.name, it.color, w, it.props) for it, w in zip(checked, written)]
        data = K.step_bytes(entries, unit_code=unit_code, schema_code=schema_code, centroid_scale=mm_per_unit,
                            pcurves=curve)
        _scan_non_finite(data, "STEP")
        return data

    def check(tmp: str, data: bytes):
        text = Path(tmp).read_bytes()
        if text != data:
            raise CheckFailed(f"STEP: the temporary file {tmp} does not hold the bytes written")
        _scan_non_finite(text, "STEP")
        header = re.search(rb"FILE_SCHEMA\s*\(\s*\(\s*'([^']*)'", text)
        if header is None or not header.group(1).upper().startswith(schema_name.encode()):
            raise CheckFailed(f"STEP: FILE_SCHEMA is {header.group(1) if header else None!r}, expected {schema_name}")
        counts = _count_validation_props(text)
        wanted = {"volume": sum(it.props.volume is not None for it in checked),
                  "surface area": len(checked), "centroid": len(checked)}
        if any(counts[k] < v for k, v in wanted.items()):
            raise CheckFailed(f"STEP: validation properties {counts} in the file, expected at least {wanted}")
        if not verify:
            return [None] * len(checked), sum(counts.values())
        try:
            back = _reread_step(tmp)
        except KernelError as exc:
            raise CheckFailed(f"STEP: the file does not read back ({exc})") from None
        if len(back) != len(checked):
            raise CheckFailed(f"STEP: {len(back)} product(s) read back, wrote {len(checked)}")
        deltas, problems = [], []
        for it, b in zip(checked, back):
            d = _compare(it, b)
            deltas.append(d)
            problems += _step_problems(it, b, d, tol)
        if problems:
            raise CheckFailed("STEP re-import failed: " + "; ".join(problems))
        return deltas, sum(counts.values())

    # OCCT 7.9.3 does not read every way of writing a shape back as written (see the
    # split_closed and pcurves parameters); the writing choices are tried in order of
    # preference and the first file that verifies is kept, each rejected one in ``notes``.
    curves = (True, False) if pcurves is None else (pcurves,)
    options = []
    if split_closed:
        split = [K.prepared(it.shape, split_closed=True) for it in checked]
        if any(K.count(w, "face") != it.n_faces for w, it in zip(split, checked)):
            options += [(True, split, c) for c in curves]
    plain = [K.prepared(it.shape, split_closed=False) for it in checked]
    options += [(False, plain, c) for c in curves]
    if not verify:
        options = options[:1]
    notes: list[str] = []
    for k, (split_closed, written, pcurves) in enumerate(options):
        data = render(written, pcurves)
        try:
            deltas, n_props = _atomic(target, _write_bytes(data), lambda tmp: check(tmp, data))
            break
        except CheckFailed as exc:
            if k + 1 == len(options):
                if notes:
                    raise CheckFailed(f"{exc} (other ways of writing failed too: " + "; ".join(notes) + ")") from None
                raise
            notes.append(f"split_closed={split_closed}, pcurves={pcurves} did not verify: {exc}")
    out = tuple(StepItem(it.name, it.color, len(it.solids), K.count(w, "face"), it.props.volume, it.props.area,
                         it.props.centroid, tuple(SolidProps(s.volume, s.area, s.centroid) for s in it.solids), d)
                for it, w, d in zip(checked, written, deltas))
    return StepReport(str(target), unit, schema, target.stat().st_size, tol, verify, n_props, out,
                      split_closed, pcurves, tuple(conversions + notes))


def _reread_step(tmp: str) -> list[K.ReadEntry]:
    # A seam of its own so that tests can inject a verification failure.
    return K.read_step(tmp)


# --------------------------------------------------------------------------- meshes

def _deflections(tolerance, angular_tolerance, size: float) -> tuple[float, float]:
    lin = 1e-3 * size if tolerance is None else V.scalar("tolerance", tolerance, positive=True)
    ang = V.scalar("angular_tolerance", angular_tolerance, positive=True)
    if not ang < math.pi:
        raise ValueError(f"angular_tolerance: expected a number in (0, pi), got {ang}")
    return lin, ang


def _box_tuple(box: np.ndarray):
    return tuple(tuple(float(x) for x in row) for row in box)


def _within(points: np.ndarray, box: np.ndarray, margin: float) -> float:
    """Largest distance by which ``points (n, 3)`` stick out of ``box (2, 3)`` (0 when inside)."""
    below = np.max(box[0] - points, initial=0.0)
    above = np.max(points - box[1], initial=0.0)
    return float(max(below, above)) - margin


_STL_DTYPE = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def read_stl_binary(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Triangles ``(n, 3, 3)`` and normals ``(n, 3)`` of a binary STL, float64; ValueError if malformed."""
    if len(data) < 84:
        raise ValueError(f"STL: expected at least 84 bytes, got {len(data)}")
    (n,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * n:
        raise ValueError(f"STL: header says {n} triangles ({84 + 50 * n} bytes), file has {len(data)} bytes")
    rec = np.frombuffer(data, dtype=_STL_DTYPE, count=n, offset=84)
    return rec["v"].astype(np.float64), rec["normal"].astype(np.float64)


def export_stl(shape, path, tolerance: float | None = None, angular_tolerance: float = 0.2) -> MeshReport:
    """Write a binary STL for viewing, atomically, and check it by re-reading.

    Parameters
    ----------
    shape : Shape or list of entries
        A build123d Shape / ``TopoDS_Shape`` / parasurf ``BrepBuild`` (solid, compound,
        shell or face, mm), or a list of entries as for :func:`export_step` (all go into
        the one mesh; STL holds no names or colours). Nothing is modified: copies are meshed.
    path : str or os.PathLike
        Target file.
    tolerance : float, optional
        Linear deflection in mm (largest chord distance); default 1e-3 times the
        largest item's bounding-box diagonal.
    angular_tolerance : float
        Angular deflection in radians, in (0, pi).

    Returns
    -------
    MeshReport

    Raises
    ------
    ValueError
        Bad arguments or a shape refused as by :func:`export_step`.
    parasurf.errors.CheckFailed
        The file read back has no triangles, non-finite vertices, a triangle count other
        than the mesh's, or vertices outside the shape's box by more than the deflection.
    """
    target = _target(path)
    checked = [_checked(f"shape[{i}]" if not _is_shape(shape) else "shape", n, c, s)
               for i, (n, c, s) in enumerate(_normalise(shape, None, None))]
    box = _union_box(checked)
    lin, ang = _deflections(tolerance, angular_tolerance, max(it.size for it in checked))
    meshed = K.compound([K.meshed_copy(it.shape, lin, ang) for it in checked])
    expected = K.triangle_count(meshed)

    def check(tmp: str):
        data = Path(tmp).read_bytes()
        try:
            tri, normals = read_stl_binary(data)
        except ValueError as exc:
            raise CheckFailed(str(exc)) from None
        return _mesh_checks("STL", tri.reshape(-1, 3), normals, len(tri), expected, box, lin), len(tri)

    mesh_box, n = _atomic(target, lambda tmp: K.write_stl(meshed, tmp), check)
    return MeshReport(str(target), "stl", target.stat().st_size, n, lin, ang, _box_tuple(box),
                      _box_tuple(mesh_box))


def _union_box(checked: list[_Item]) -> np.ndarray:
    return np.array([np.min([it.box[0] for it in checked], axis=0), np.max([it.box[1] for it in checked], axis=0)])


def _mesh_checks(fmt: str, pts: np.ndarray, normals: np.ndarray | None, n: int, expected: int,
                 box: np.ndarray, margin: float) -> np.ndarray:
    if n == 0:
        raise CheckFailed(f"{fmt}: the file holds no triangles")
    if n != expected:
        raise CheckFailed(f"{fmt}: the file holds {n} triangles, the mesh has {expected}")
    if not np.all(np.isfinite(pts)) or (normals is not None and not np.all(np.isfinite(normals))):
        raise CheckFailed(f"{fmt}: the file holds non-finite vertex or normal values")
    # float32 storage rounds each coordinate by up to 2^-24 of its magnitude
    slack = margin + 2.0 ** -23 * float(np.max(np.abs(box)))
    out = _within(pts, box, slack)
    if out > 0:
        raise CheckFailed(f"{fmt}: vertices lie {out + slack:.6g} outside the shape's bounding box "
                          f"(allowed {slack:.6g})")
    return np.array([pts.min(axis=0), pts.max(axis=0)])


# glTF: (x, y, z) mm, +Z up  ->  (x, z, -y) m, +Y up
_ZUP_TO_GLTF = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]) * 1e-3


def _gltf_box(box: np.ndarray) -> np.ndarray:
    corners = np.array(np.meshgrid(*box.T, indexing="ij")).reshape(3, -1).T  # (8, 3)
    mapped = corners @ _ZUP_TO_GLTF
    return np.array([mapped.min(axis=0), mapped.max(axis=0)])


def _node_matrix(node: dict) -> np.ndarray:
    """4x4 column-vector matrix of a glTF node (``matrix`` or T * R * S)."""
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T
    t = np.array(node.get("translation", [0, 0, 0]), dtype=np.float64)
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    s = np.array(node.get("scale", [1, 1, 1]), dtype=np.float64)
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r * s
    m[:3, 3] = t
    return m


_GL_TYPES = {5120: "i1", 5121: "u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
_GL_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def read_glb(data: bytes) -> dict[str, Any]:
    """Parse a binary glTF 2.0: world-space positions ``(n, 3)`` (metres, +Y up), triangle
    count, node names. ValueError when the container or its accessors are malformed."""
    if len(data) < 20:
        raise ValueError(f"glb: expected at least 20 bytes, got {len(data)}")
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or length != len(data):
        raise ValueError(f"glb: bad header (magic {magic!r}, version {version}, length {length} of {len(data)})")
    chunks, off = {}, 12
    while off + 8 <= len(data):
        clen, ctype = struct.unpack_from("<I4s", data, off)
        chunks.setdefault(ctype, data[off + 8: off + 8 + clen])
        off += 8 + clen
    if b"JSON" not in chunks:
        raise ValueError("glb: no JSON chunk")
    doc = json.loads(chunks[b"JSON"])
    binary = chunks.get(b"BIN\x00", b"")

    def accessor(k: int) -> np.ndarray:
        acc = doc["accessors"][k]
        view = doc["bufferViews"][acc["bufferView"]]
        dt = np.dtype(_GL_TYPES[acc["componentType"]])
        width = _GL_WIDTH[acc["type"]]
        stride = view.get("byteStride", dt.itemsize * width)
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        count = acc["count"]
        if start + stride * (count - 1) + dt.itemsize * width > len(binary):
            raise ValueError(f"glb: accessor {k} runs past the binary chunk")
        raw = np.frombuffer(binary, dtype=np.uint8, count=stride * (count - 1) + dt.itemsize * width, offset=start)
        rows = np.lib.stride_tricks.as_strided(raw, shape=(count, dt.itemsize * width), strides=(stride, 1))
        return np.ascontiguousarray(rows).view(dt).reshape(count, width).astype(np.float64)

    positions, triangles, names = [], 0, []

    def visit(k: int, parent: np.ndarray) -> None:
        node = doc["nodes"][k]
        m = parent @ _node_matrix(node)
        if "name" in node:
            names.append(node["name"])
        if "mesh" in node:
            for prim in doc["meshes"][node["mesh"]]["primitives"]:
                if prim.get("mode", 4) != 4:
                    raise ValueError(f"glb: primitive mode {prim.get('mode')} (only triangles expected)")
                p = accessor(prim["attributes"]["POSITION"])
                positions.append(p @ m[:3, :3].T + m[:3, 3])
                nonlocal triangles
                triangles += (accessor(prim["indices"]).shape[0] if "indices" in prim else p.shape[0]) // 3
        for c in node.get("children", []):
            visit(c, m)

    scene = doc.get("scenes", [{}])[doc.get("scene", 0)]
    for k in scene.get("nodes", []):
        visit(k, np.eye(4))
    pts = np.concatenate(positions) if positions else np.zeros((0, 3))
    return {"positions": pts, "triangles": triangles, "names": names}


def export_gltf(shape_or_items, path, tolerance: float | None = None, angular_tolerance: float = 0.2, *,
                names=None, colors=None) -> MeshReport:
    """Write a binary glTF (.glb) for viewing, atomically, and check it by re-reading.

    One node per item, named, with the item's colour as its material. The file is in
    metres with +Y up (glTF convention): model (x, y, z) mm -> (x, z, -y) / 1000.

    Parameters
    ----------
    shape_or_items : Shape or list of entries
        As ``items`` of :func:`export_step`.
    path : str or os.PathLike
        Target file; binary glTF only (a ``.gltf`` path, which would need a separate
        ``.bin``, is refused).
    tolerance : float, optional
        Linear deflection in mm; default 1e-3 times the largest item's bounding-box diagonal.
    angular_tolerance : float
        Angular deflection in radians, in (0, pi).
    names, colors : optional
        As for :func:`export_step`.

    Returns
    -------
    MeshReport
        ``mesh_bbox`` is in metres, +Y up.
    """
    target = _target(path)
    if target.suffix.lower() == ".gltf":
        raise ValueError(f"path: expected a binary glTF (.glb) path, got {str(target)!r}")
    checked = [_checked(f"items[{i}]", n, c, s)
               for i, (n, c, s) in enumerate(_normalise(shape_or_items, names, colors))]
    box = _union_box(checked)
    lin, ang = _deflections(tolerance, angular_tolerance, max(it.size for it in checked))
    entries = [K.DocEntry(it.name, it.color, K.meshed_copy(it.shape, lin, ang), it.props) for it in checked]
    expected = sum(K.triangle_count(e.shape) for e in entries)
    gbox = _gltf_box(box)

    def check(tmp: str):
        try:
            got = read_glb(Path(tmp).read_bytes())
        except (ValueError, KeyError, IndexError, TypeError) as exc:
            raise CheckFailed(f"glTF: the file does not parse ({exc})") from None
        mesh_box = _mesh_checks("glTF", got["positions"], None, got["triangles"], expected, gbox, lin * 1e-3)
        missing = [it.name for it in checked if it.name not in got["names"]]
        if missing:
            raise CheckFailed(f"glTF: no node named {missing}")
        return mesh_box, got["triangles"]

    mesh_box, n = _atomic(target, lambda tmp: K.write_glb(entries, tmp), check)
    return MeshReport(str(target), "glb", target.stat().st_size, n, lin, ang, _box_tuple(box),
                      _box_tuple(mesh_box), tuple(it.name for it in checked))
