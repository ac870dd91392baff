"""Accurate area, volume and centroid of a shape, by OCCT's integration over small pieces.

OCCT's default integration takes each face as one smooth patch and misses its target by up to
4e-4 on a rational B-spline sphere; cut at every knot and into pieces of equal area the same
integration agrees with the closed forms to 1e-12 (see :func:`props`).
"""
from __future__ import annotations

from dataclasses import dataclass

from OCP.BRepGProp import BRepGProp
from OCP.GeomAbs import GeomAbs_Shape
from OCP.GProp import GProp_GProps
from OCP.ShapeUpgrade import ShapeUpgrade_ShapeDivideArea, ShapeUpgrade_ShapeDivideContinuity
from OCP.TopoDS import TopoDS_Shape

from ..errors import KernelError
from . import topo

__all__ = ["Props", "props", "solid_props", "PROPS_EPS", "AREA_PIECES"]

#: relative accuracy asked of OCCT's integration of volume and area, per face; the
#: fixed-order default is off by 4e-4 on a rational B-spline sphere.
PROPS_EPS = 1e-9

#: faces are cut into pieces of 1/AREA_PIECES of the total area for the integrals
AREA_PIECES = 64


@dataclass(frozen=True)
class Props:
    """Volume, area and centroid of a shape, in model units (mm, mm^2, mm^3).

    ``volume`` is None for a shape without solids; ``centroid`` is then the area centroid.
    """

    volume: float | None
    area: float
    centroid: tuple[float, float, float]


def _spans(shape: TopoDS_Shape) -> TopoDS_Shape:
    """A copy of ``shape`` divided at every knot of its surfaces (and of the curves they sweep).

    OCCT's integrators take each face as one smooth patch: across the 23 spans of the
    B-spline profile of a revolved bottle they are off by 2.5e-5 (adaptive Gauss) or 9e-8
    (Gauss-Kronrod, which reports 2.6e-6). Cut at the knots (C3 criterion, which every
    knot of a cubic breaks) each face is one polynomial or analytic patch. The input is
    not touched.
    """
    try:
        div = ShapeUpgrade_ShapeDivideContinuity(shape)
        div.SetSurfaceCriterion(GeomAbs_Shape.GeomAbs_C3)
        div.SetBoundaryCriterion(GeomAbs_Shape.GeomAbs_C3)
        div.SetPCurveCriterion(GeomAbs_Shape.GeomAbs_C3)
        div.Perform()
        out = div.Result()
    except Exception as exc:  # noqa: BLE001
        raise KernelError("ShapeUpgrade_ShapeDivideContinuity", str(exc)) from None
    return shape if out.IsNull() else out


def _pieces(shape: TopoDS_Shape, max_area: float) -> TopoDS_Shape:
    """A copy of ``shape`` with every face cut into pieces of at most ``max_area``."""
    try:
        div = ShapeUpgrade_ShapeDivideArea(shape)
        div.MaxArea = max_area
        div.Perform()
        out = div.Result()
    except Exception as exc:  # noqa: BLE001
        raise KernelError("ShapeUpgrade_ShapeDivideArea", str(exc)) from None
    return shape if out.IsNull() else out


def props(shape: TopoDS_Shape) -> Props:
    """Volume, area and centroid, by OCCT's adaptive Gauss integration over small pieces.

    On whole faces the integration misses its target (Eps 1e-9): areas by 4e-5 on a
    translational sweep of a cubic spline, 3e-5 on a bilinear patch, 2e-7 on a rational
    B-spline sphere; the volume of a bottle revolved from a 23-span B-spline profile by
    2.5e-5 (Gauss-Kronrod: 9e-8, and its centroid goes wrong on some split spheres).
    Cut at the knots (:func:`_spans`) and into ``AREA_PIECES`` pieces of equal area, the
    same integration agrees with the closed forms to 1e-12 on those surfaces and with the
    analytic layer's Pappus volume of the bottle to 3e-10.
    """
    spans = _spans(shape)
    try:
        rough = GProp_GProps()
        BRepGProp.SurfaceProperties_s(spans, rough, PROPS_EPS)
        if not rough.Mass() > 0:
            raise KernelError("BRepGProp.SurfaceProperties", f"area {rough.Mass()} of a shape with faces")
        pieces = _pieces(spans, rough.Mass() / AREA_PIECES)
        ga = GProp_GProps()
        BRepGProp.SurfaceProperties_s(pieces, ga, PROPS_EPS)
        area = ga.Mass()
        if topo.count(shape, "solid"):
            gv = GProp_GProps()
            BRepGProp.VolumeProperties_s(pieces, gv, PROPS_EPS)
            volume = gv.Mass()
            c = gv.CentreOfMass()
        else:
            volume = None
            c = ga.CentreOfMass()
    except KernelError:
        raise
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepGProp properties", str(exc)) from None
    return Props(volume, area, (c.X(), c.Y(), c.Z()))


def solid_props(shape: TopoDS_Shape, whole: Props | None = None) -> list[Props]:
    """:func:`props` of every solid of ``shape``, in exploration order; ``whole`` (the
    shape's own properties) is reused when the shape is one solid and nothing else."""
    solids = topo.solids(shape)
    if whole is not None and len(solids) == 1 and topo.count(solids[0], "face") == topo.count(shape, "face"):
        return [whole]
    return [props(s) for s in solids]
