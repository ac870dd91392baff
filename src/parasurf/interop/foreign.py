"""A user's own B-rep, whatever holds it: build123d, CadQuery (Shape or Workplane), OCP, or a STEP file.

:func:`foreign_shape` is a registry by type (``functools.singledispatch``): a path (``str`` or
``os.PathLike``) is read by :func:`parasurf.kernel.exchange.read_step_isolated` (the text checked,
then OCCT in a child process with a time limit and a memory cap: the file is the user's, possibly
damaged), its product chosen by name when the file holds several (:func:`choose_product`); any
shape object goes through :func:`parasurf.interop.shapes.topods` (build123d and CadQuery shapes,
a CadQuery ``Workplane``, a ``TopoDS_Shape``). The result, :class:`ForeignShape`, says where the
B-rep came from and is itself a shape to every consumer (its ``wrapped`` is the ``TopoDS_Shape``),
so ``cross_check(surface, shape=...)``, ``measure`` and the exports take it as they take a
build123d shape. A file is read once per process while it is unchanged (:func:`step_entries`).
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from OCP.TopoDS import TopoDS_Shape

from ..kernel import exchange
from .shapes import topods

__all__ = ["ForeignShape", "foreign_shape", "step_entries", "step_products", "choose_product", "STEP_SUFFIXES"]

#: file name endings read as STEP (compared ignoring case)
STEP_SUFFIXES = (".step", ".stp")

#: the library a shape object comes from, by the top-level package of its type
_LIBRARIES = {"build123d": "build123d", "cadquery": "CadQuery", "OCP": "OCP"}


@dataclass(frozen=True)
class ForeignShape:
    """A B-rep the user brings, and where it came from.

    Attributes
    ----------
    shape : TopoDS_Shape
    source : str
        "STEP file", "build123d", "CadQuery" or "OCP" (the library of the object given).
    path : str or None
        The STEP file (absolute), when read from one.
    product : str or None
        The product name of the chosen free shape of the file (None when it has none).
    products : tuple of (str or None)
        Every product name of the file, in its order.
    props : Props or None
        The reader's accurate area, volume and centroid of the chosen shape
        (:class:`parasurf.kernel.props.Props`), when read from a file.
    min_coverage : float or None
        The coverage the check is to require of it (``cross_check(min_coverage=...)``, which it
        gives when the call does not: an edited part's surviving share); None for all of it.

    A ForeignShape also answers what the pipeline reads of a build (``kind``, ``exact``,
    ``tolerance``, ``notes``): it is held to the exact bounds, as any shape given to the check.
    """

    shape: TopoDS_Shape
    source: str
    path: str | None = None
    product: str | None = None
    products: tuple = ()
    props: Any = field(default=None, repr=False)
    min_coverage: float | None = None

    @property
    def wrapped(self) -> TopoDS_Shape:
        """The ``TopoDS_Shape``: a ForeignShape is taken as a shape wherever build123d's are."""
        return self.shape

    @property
    def kind(self) -> str:
        return f"foreign ({self.describe()})"

    @property
    def exact(self) -> bool:
        return True

    @property
    def tolerance(self) -> None:
        return None

    @property
    def notes(self) -> tuple[str, ...]:
        return (f"the B-rep under check is the user's: {self.describe()}",)

    def describe(self) -> str:
        """One line: what the B-rep is and where it came from."""
        if self.path is None:
            return f"{self.source} {self.shape.ShapeType().name.removeprefix('TopAbs_').lower()}"
        product = "" if len(self.products) <= 1 else f", product {self.product!r}"
        return f"{self.source} {Path(self.path).name}{product}"


def _stamp(path: Path) -> tuple[int, int]:
    stat = path.stat()
    return stat.st_mtime_ns, stat.st_size


@functools.lru_cache(maxsize=16)
def _read(path: str, stamp: tuple[int, int]) -> tuple:
    # ``stamp`` is in the key so that a file written again is read again
    return tuple(exchange.read_step_isolated(path))


def _step_path(path: Any, name: str) -> Path:
    """``path`` as an existing STEP file (absolute), or ValueError naming ``name``."""
    p = Path(os.fspath(path)).expanduser()
    if p.suffix.lower() not in STEP_SUFFIXES:
        raise ValueError(f"{name}: expected a STEP file ({', '.join(STEP_SUFFIXES)}), got {str(path)!r}")
    if not p.is_file():
        raise ValueError(f"{name}: no STEP file at {str(path)!r}")
    return p.resolve()


def step_entries(path: Any, *, name: str = "shape") -> tuple:
    """The free shapes of a STEP file (:class:`parasurf.kernel.exchange.ReadEntry`), read once while unchanged.

    Raises
    ------
    ValueError
        ``path`` is no STEP file name or no file is there (the message names ``name``).
    KernelError
        The text check refuses it (a dangling or duplicated entity id, an overflowing number:
        the entity is named), OpenCascade cannot read it (the reader's words), or the read timed
        out, crashed or ran out of memory (:func:`parasurf.kernel.exchange.read_step_isolated`).
    """
    p = _step_path(path, name)
    return _read(str(p), _stamp(p))


def step_products(path: Any, *, name: str = "shape") -> list:
    """The product names of a STEP file's free shapes, in their order (None for a shape without a name)."""
    return [entry.name for entry in step_entries(path, name=name)]


def choose_product(entries, product: str | None, *, where: str = "the file", name: str = "shape"):
    """The only entry of a file of one product (whatever its name); else the one named ``product``.

    Raises
    ------
    ValueError
        The file holds no shape, or several products and none or more than one is named
        ``product`` (or ``product`` is None); the message lists the names, so that the user can
        pick one.
    """
    names = [e.name for e in entries]
    if not entries:
        raise ValueError(f"{name}: {where} holds no shape")
    if len(entries) == 1:
        return entries[0]
    if product is None:
        raise ValueError(f"{name}: {where} holds {len(entries)} products {names}: name the one to check")
    found = [e for e in entries if e.name == product]
    if len(found) != 1:
        what = "no product" if not found else f"{len(found)} products"
        raise ValueError(f"{name}: {where} holds {what} named {product!r} (its products: {names})")
    return found[0]


def _library(obj: Any) -> str:
    root = type(obj).__module__.partition(".")[0]
    return _LIBRARIES.get(root, type(obj).__name__)


@functools.singledispatch
def foreign_shape(obj: Any, product: str | None = None, *, name: str = "shape") -> ForeignShape:
    """The user's B-rep ``obj`` as a :class:`ForeignShape`.

    Parameters
    ----------
    obj : STEP file path (str or os.PathLike), build123d Shape, CadQuery Shape or Workplane, TopoDS_Shape
    product : str, optional
        The product to take from a STEP file holding several (its name as the file gives it); a
        file of one product gives that one, and a shape object is one product already.
    name : str
        The argument's name in error messages.

    Returns
    -------
    ForeignShape

    Raises
    ------
    ValueError
        ``obj`` holds no shape, names no STEP file, or the product is not found (see
        :func:`choose_product`).

    Examples
    --------
    >>> import build123d as bd
    >>> foreign_shape(bd.Solid.make_box(1, 2, 3)).describe()
    'build123d solid'
    """
    try:
        shape = topods(obj)
    except ValueError:
        raise ValueError(f"{name}: expected a STEP file path or a build123d / CadQuery / OCP shape, "
                         f"got {type(obj).__name__}") from None
    return ForeignShape(shape, _library(obj))


@foreign_shape.register
def _(obj: ForeignShape, product: str | None = None, *, name: str = "shape") -> ForeignShape:
    return obj


@foreign_shape.register(str)
@foreign_shape.register(os.PathLike)
def _(obj, product: str | None = None, *, name: str = "shape") -> ForeignShape:
    path = _step_path(obj, name)
    entries = step_entries(path, name=name)
    entry = choose_product(entries, product, where=f"{path.name}", name=name)
    return ForeignShape(entry.shape, "STEP file", str(path), entry.name, tuple(e.name for e in entries),
                        entry.props)
