"""What the B-rep's area and volume are held to: the solid's formulas, or the surface's.

When the caller says what was made (:class:`Made`: ``Part.solid``, ``thickness``, ``side``, as
the pipeline does) and the B-rep has solids, the figures are the solid's, from
:func:`parasurf.analytic.solids.solid_measures` (capped revolutions by Pappus, capped sweeps by
the divergence theorem, thickened sheets by Steiner's formula), never from the B-rep; they are
compared with the area of *all* the B-rep's faces and the volume of all its solids. Made as a
sheet (no solid), the analytic surface's area is compared with all the faces. Neither depends on
where a sample landed. A caller that says nothing (a bare shape, possibly with faces that do not
carry the surface) gets the surface compared with the faces that carry it (:mod:`.measures`).
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

from ..analytic import measure, solids
from ..analytic.base import Surface
from ..kernel import memo

__all__ = ["Made", "Scope", "Reference", "reference"]


@dataclass(frozen=True)
class Made:
    """What the B-rep was made as: the arguments of ``brep.build`` (``Part.solid``, ``thickness``, ``side``)."""

    solid: bool | str = "auto"
    thickness: float | None = None
    side: str = "outside"

    def sheet(self) -> float:
        """The offset tau of the B-rep sheet the samples are compared with: 0 (the surface itself) unless
        the wall is on both sides (``side="both"``), whose faces are the sheets at -t/2 and t/2; then
        the first of them."""
        if self.thickness is None:
            return 0.0
        lo, hi = solids.SIDES.get(self.side, (0.0, 1.0))
        taus = sorted((lo * self.thickness, hi * self.thickness))
        return 0.0 if 0.0 in taus else float(taus[0])


class Scope(str, enum.Enum):
    """Which B-rep faces the analytic figures are compared with."""

    #: every face and every solid, against the solid's formulas
    SOLID = "solid"
    #: every face, against the analytic surface (made as a sheet)
    SURFACE = "surface"
    #: the faces nearest to an interior sample, against the analytic surface (a bare shape)
    CARRYING = "carrying faces"


@dataclass(frozen=True)
class Reference:
    """The analytic area and volume a B-rep is held to, and where they come from.

    Attributes
    ----------
    area : float
    volume : float or None
        None when there is no enclosed volume to compare.
    scope : Scope
    method : str
        ``SolidMeasures.method`` ("pappus", "divergence", "steiner", "closed form") or "surface".
    error : float
        Estimated relative error of the figures (0 when not estimated).
    parts : list of (str, float)
        The solid's boundary faces and their areas (empty for the surface).
    notes : list of str
        Why the solid's formulas were not used, when they were not.
    """

    area: float
    volume: float | None
    scope: Scope
    method: str
    error: float = 0.0
    parts: list = field(default_factory=list)
    notes: list = field(default_factory=list)


def _surface(surface: Surface, scope: Scope, notes: list) -> Reference:
    # once per surface in a part's run (the part and each library operation checked against it)
    area = memo.of_object("analytic_area", surface, lambda: measure.area(surface))
    volume = memo.of_object("analytic_volume", surface, lambda: measure.volume(surface))
    return Reference(area, volume, scope, "surface", notes=notes)


def _solid(surface: Surface, made: Made) -> solids.SolidMeasures:
    """The formulas of the solid ``made`` (ValueError saying why there are none)."""
    if made.thickness is not None:
        found = memo.of_object("solid_measures", surface, lambda: solids.solid_measures(
            surface, thickness=made.thickness, side=made.side), key=(made.thickness, made.side))
    else:
        # the B-rep is a solid: ask for the solid's figures, with the reason when there are none
        found = memo.of_object("solid_measures", surface, lambda: solids.solid_measures(surface, solid=True))
    if found is None:   # solid_measures returns None only for solid="auto" or False, neither asked here
        raise ValueError("solid_measures: no figures for a solid")
    return found


def reference(surface: Surface, made: Made | None, has_solids: bool) -> Reference:
    """The :class:`Reference` of a B-rep made as ``made`` (None: not said) that has solids or not."""
    if made is None:
        return _surface(surface, Scope.CARRYING, [])
    if not has_solids:
        return _surface(surface, Scope.SURFACE, [])
    try:
        figures = _solid(surface, made)
    except ValueError as exc:
        note = f"no formula for the solid's volume and area ({exc}): the surface is compared with the faces carrying it"
        return _surface(surface, Scope.CARRYING, [note])
    error = float(figures.error_estimate)
    # NaN: the quadrature budget allowed no doubling, so no estimate (the bound alone applies)
    return Reference(figures.area, figures.volume, Scope.SOLID, figures.method, error if math.isfinite(error) else 0.0,
                     [(p.name, p.area) for p in figures.parts])
