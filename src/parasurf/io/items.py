"""What every export takes: items normalised to (name, colour, shape), then checked and measured.

:func:`normalise` validates the form of ``items`` (a shape, a list of shapes, ``(name,
shape)``, ``(name, shape, rgb)`` or ``(part, shape)`` entries, with optional ``names`` and
``colors``) without any kernel call; :func:`checked` refuses what cannot make a valid file
(null, no faces, non-finite geometry, solids of zero volume) with a ``ValueError`` naming the
item, and measures the rest (:class:`Item`).
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..analytic import _validate as validate
from ..kernel import prepare, topo
from ..kernel.props import Props, props, solid_props

__all__ = ["DEFAULT_COLOR", "ZERO_VOLUME", "Entry", "Item", "is_shape", "normalise", "checked", "target",
           "union_box"]

#: colour of an item given none (the :class:`parasurf.part.Part` default)
DEFAULT_COLOR = (0.62, 0.66, 0.72)

#: a solid whose volume is at most this times its bounding-box diagonal cubed is "zero volume"
ZERO_VOLUME = 1e-12


@dataclass(frozen=True)
class Entry:
    """One item as given: its name, sRGB colour and shape object (not yet checked)."""

    name: str
    color: tuple[float, float, float]
    shape: Any


@dataclass(frozen=True)
class Item:
    """One checked item: the shape with the identity location, its properties and its box (mm)."""

    name: str
    color: tuple[float, float, float]
    shape: Any  # TopoDS_Shape, identity location
    props: Props
    solids: tuple[Props, ...]
    n_faces: int
    size: float  # bounding-box diagonal, mm
    box: np.ndarray


def _shape_of(obj):
    """TopoDS_Shape of a Shape, a TopoDS_Shape or a parasurf BrepBuild (``.shape``); None otherwise."""
    shape = topo.to_topods(obj, strict=False)
    return shape if shape is not None else topo.to_topods(getattr(obj, "shape", None), strict=False)


def is_shape(obj) -> bool:
    """Whether ``obj`` is (or holds, as ``.shape``) a kernel shape."""
    return _shape_of(obj) is not None


def _entry(i: int, entry) -> tuple[str | None, Any, Any]:
    """(name or None, shape object, colour or None) of one entry of ``items``."""
    if is_shape(entry):
        label = getattr(entry, "label", None)
        return (label if isinstance(label, str) and label else None), entry, None
    if isinstance(entry, tuple | list) and len(entry) in (2, 3):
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
                     f"got {validate._describe(entry)}")


def _color(where: str, value) -> tuple[float, float, float]:
    rgb = validate.finite_array(where, value, ndim=1)
    if rgb.shape != (3,) or rgb.min() < 0 or rgb.max() > 1:
        raise ValueError(f"{where}: expected three sRGB numbers in [0, 1], got {validate._describe(value)}")
    red, green, blue = (float(c) for c in rgb)
    return red, green, blue


def _name(where: str, value) -> str:
    if not isinstance(value, str) or not value or not value.isascii() or not value.isprintable():
        raise ValueError(f"{where}: expected a non-empty printable ASCII name, got {validate._describe(value)}")
    return value


def _sequence(items) -> list:
    """``items`` as a list of entries (one shape or one (name, shape[, rgb]) tuple is a list of one)."""
    single = is_shape(items) or (isinstance(items, tuple) and len(items) in (2, 3)
                                 and (isinstance(items[0], str) or hasattr(items[0], "color"))
                                 and is_shape(items[1]))
    seq = [items] if single else items
    if isinstance(seq, str | bytes) or not hasattr(seq, "__iter__"):
        raise ValueError(f"items: expected a Shape or a list of items, got {validate._describe(items)}")
    seq = list(seq)
    if not seq:
        raise ValueError("items: expected at least one item, got an empty list")
    return seq


def normalise(items, names=None, colors=None) -> list[Entry]:
    """Items as entries (name, colour, shape object), validated for form only (no kernel calls)."""
    seq = _sequence(items)
    for what, given in (("names", names), ("colors", colors)):
        if given is not None and (isinstance(given, str) or len(given) != len(seq)):
            raise ValueError(f"{what}: expected {len(seq)} entries (one per item), got {validate._describe(given)}")
    out = []
    for i, entry in enumerate(seq):
        name, shape, color = _entry(i, entry)
        if names is not None:
            name = names[i]
        if colors is not None:
            color = colors[i]
        name = _name(f"items[{i}] name", name if name is not None else f"item{i + 1}")
        color = _color(f"items[{i}] ({name!r}) color", DEFAULT_COLOR if color is None else color)
        out.append(Entry(name, color, shape))
    return out


def _refused(label: str, shape) -> str | None:
    """Why ``shape`` cannot make a valid file (before it is measured), or None."""
    if shape.IsNull():
        return f"{label}: expected a shape with geometry, got a null shape"
    why = prepare.non_finite(shape)
    if why is not None:
        return f"{label}: expected finite geometry, but {why}"
    if topo.count(shape, "face") == 0:
        return f"{label}: expected a shape with faces, got one with none ({shape.ShapeType().name})"
    return None


def _measured(label: str, shape, size: float) -> tuple[Props, tuple[Props, ...]]:
    """The shape's properties and its solids', refusing zero or negative volumes and non-finite values."""
    total = props(shape)
    solids = tuple(solid_props(shape, total))
    for k, sp in enumerate(solids):
        if sp.volume is None:   # solid_props measures solids: each has a volume
            raise ValueError(f"{label}: solid {k} has no volume")
        if not sp.volume > ZERO_VOLUME * size ** 3:
            raise ValueError(f"{label}: expected solids of positive volume, but solid {k} has volume "
                             f"{sp.volume:.6g} mm^3 (zero, or inside-out when negative)")
    numbers = [total.area, *total.centroid] + ([total.volume] if total.volume is not None else [])
    if not np.all(np.isfinite(numbers)) or not total.area > 0:
        raise ValueError(f"{label}: expected finite, positive properties, got area {total.area}, "
                         f"volume {total.volume}, centroid {total.centroid}")
    return total, solids


def checked(where: str, entry: Entry) -> Item:
    """Refuse what cannot make a valid file; measure what can. Raises ValueError naming ``where``."""
    shape = _shape_of(entry.shape)
    label = f"{where} ({entry.name!r})"
    if shape is None:
        raise ValueError(f"{label}: expected a build123d Shape or TopoDS_Shape, got {type(entry.shape).__name__}")
    why = _refused(label, shape)
    if why is not None:
        raise ValueError(why)
    n_faces = topo.count(shape, "face")
    shape = prepare.baked(shape)
    box = topo.bbox(shape)
    if box is None:
        raise ValueError(f"{label}: expected a bounded shape, got one whose bounding box is void or open")
    size = float(np.linalg.norm(box[1] - box[0]))
    if not size > 0:
        raise ValueError(f"{label}: expected a shape of non-zero size, got a bounding box of diagonal {size}")
    total, solids = _measured(label, shape, size)
    return Item(entry.name, entry.color, shape, total, solids, n_faces, size, box)


def target(path) -> Path:
    """The target file of an export; ValueError for what is not a file path."""
    try:
        p = Path(os.fsdecode(path))
    except TypeError:
        raise ValueError(f"path: expected a file path, got {validate._describe(path)}") from None
    if p.is_dir():
        raise ValueError(f"path: expected a file path, got the folder {str(p)!r}")
    return p


def union_box(items: list[Item]) -> np.ndarray:
    """The box (2, 3) around every item's box."""
    return np.array([np.min([it.box[0] for it in items], axis=0), np.max([it.box[1] for it in items], axis=0)])
