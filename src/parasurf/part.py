"""Part scripts: what a plain Python file exposes to ``parasurf build``.

A part script is an ordinary Python file that builds parasurf objects and lists
them in a module-level ``PARTS`` (a list of :class:`Part`), or defines a function
``parts()`` returning that list. It imports nothing from the kernel side; the
command line builds the B-rep, cross-checks and exports. Numpy only.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .analytic import _validate
from .analytic.base import Surface

__all__ = ["Part", "BookValue"]


@dataclass(frozen=True)
class BookValue:
    """A value the text prints, beside the one parasurf computes.

    Attributes
    ----------
    label : str
        What it is, e.g. ``"Q(0.5, pi/3)"``.
    params : tuple of float
        The surface parameters (u, v) at which the text evaluates.
    book : tuple of float
        The printed point, as printed (errata included).
    expected : tuple of float
        The mathematically correct point, derived independently of parasurf's code.
    erratum : str
        Empty when the text is right; otherwise what the text got wrong.
    """

    label: str
    params: tuple[float, float]
    book: tuple[float, ...]
    expected: tuple[float, ...]
    erratum: str = ""

    def computed(self, surface: "Surface") -> np.ndarray:
        """The point parasurf computes at ``params``."""
        return surface.evaluate(*self.params)


@dataclass(frozen=True)
class Part:
    """One part of a part script.

    Parameters
    ----------
    name : str
        File-safe name (letters, digits, ``-`` and ``_``); names the STEP file.
    surface : parasurf Surface
        The analytic surface; the B-rep is built from it.
    description : str
        One line for the report.
    equations : tuple of str
        The text's equations it implements, e.g. ``("6-1",)``.
    color : tuple of float
        RGB in [0, 1], written into the STEP file.
    solid : {"auto", True, False}
        Build a solid where the geometry closes ("auto"), insist on one, or keep a face/shell.
    thickness : float, optional
        Thicken an open surface into a solid of this thickness.
    book : tuple of BookValue
        Values the text prints, reported beside the computed ones.
    flag : str, optional
        Why this part is expected not to pass (e.g. Ex. 6-3 self-intersects); the gallery
        then reports it as flagged with this reason rather than as a failure.
    samples : (int, int)
        Cross-check grid.
    build_options : dict
        Extra keyword arguments for ``to_brep``.
    """

    name: str
    surface: Any
    description: str = ""
    equations: tuple[str, ...] = ()
    color: tuple[float, float, float] = (0.62, 0.66, 0.72)
    solid: Any = "auto"
    thickness: float | None = None
    book: tuple[BookValue, ...] = ()
    flag: str | None = None
    samples: tuple[int, int] = (64, 64)
    build_options: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name or not all(c.isalnum() or c in "-_" for c in self.name):
            raise ValueError(f"name: expected a non-empty file-safe name (letters, digits, - and _), got {self.name!r}")
        if not isinstance(self.surface, Surface):
            raise ValueError(f"surface: expected a parasurf Surface, got {type(self.surface).__name__}")
        rgb = _validate.finite_array("color", self.color, ndim=1)
        if rgb.shape != (3,) or rgb.min() < 0 or rgb.max() > 1:
            raise ValueError(f"color: expected three numbers in [0, 1], got {self.color!r}")
        if self.solid not in ("auto", True, False):
            raise ValueError(f"solid: expected 'auto', True or False, got {self.solid!r}")
        if self.thickness is not None:
            _validate.scalar("thickness", self.thickness, positive=True)
        n = tuple(self.samples)
        if len(n) != 2 or any(_validate.integer("samples", k, minimum=2) < 2 for k in n):
            raise ValueError(f"samples: expected two integers >= 2, got {self.samples!r}")
        for b in self.book:
            if not isinstance(b, BookValue):
                raise ValueError(f"book: expected BookValue entries, got {type(b).__name__}")
