"""kernel.evaluate's tensor-product grid evaluation against its point-by-point evaluation and the kernel.

The grid path (``FaceGeom.grid``, :func:`parasurf.kernel.evaluate.grid_blocks`) contracts the two
directions of a B-spline, Bezier, revolution or extrusion face separately; it must give the same
points and derivatives as evaluating every grid point on its own, which the kernel's own
``GeomLProp_SLProps`` (via ``BRepAdaptor_Surface.D2``) checks independently here. The face
quadrature that runs on it is checked against closed forms (sphere, cylinder, torus areas and
volumes) in tests/brep/test_brep_props.py and tests/test_check.py.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_NurbsConvert
from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism, BRepPrimAPI_MakeSphere
from OCP.Geom import Geom_BSplineCurve
from OCP.gp import gp_Pnt, gp_Vec
from OCP.TColgp import TColgp_Array1OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal
from OCP.TopoDS import TopoDS

import parasurf as ps
from parasurf.brep import build
from parasurf.kernel import evaluate, memo, topo


def _kernel_d2(face, u, v):
    """S, S_U, S_V, S_UU, S_UV, S_VV at one parameter pair by the kernel (BRepAdaptor_Surface.D2)."""
    ad = BRepAdaptor_Surface(face, False)
    p, du, dv, duu, dvv, duv = gp_Pnt(), gp_Vec(), gp_Vec(), gp_Vec(), gp_Vec(), gp_Vec()
    ad.D2(float(u), float(v), p, du, dv, duu, dvv, duv)
    xyz = lambda g: [g.X(), g.Y(), g.Z()]  # noqa: E731
    return [xyz(p), xyz(du), xyz(dv), xyz(duu), xyz(duv), xyz(dvv)]


def _bspline_curve():
    pts = [(0, 0, 0), (10, 4, 0), (20, -3, 2), (30, 5, 1), (40, 0, 3)]
    poles = TColgp_Array1OfPnt(1, len(pts))
    for i, p in enumerate(pts, 1):
        poles.SetValue(i, gp_Pnt(*map(float, p)))
    knots, mults = TColStd_Array1OfReal(1, 3), TColStd_Array1OfInteger(1, 3)
    for i, (k, m) in enumerate(((0.0, 4), (0.5, 1), (1.0, 4)), 1):
        knots.SetValue(i, k)
        mults.SetValue(i, m)
    return Geom_BSplineCurve(poles, knots, mults, 3)


def _faces():
    sphere = BRepPrimAPI_MakeSphere(7.0).Shape()
    nurbs = BRepBuilderAPI_NurbsConvert(sphere, True).Shape()          # rational B-spline
    prism = BRepPrimAPI_MakePrism(BRepBuilderAPI_MakeEdge(_bspline_curve()).Edge(), gp_Vec(0, 0, 12)).Shape()
    glass = build(ps.Revolution(ps.BSplineCurve(np.array([[0, 0, 0], [30, 0, 0], [25, 0, 40], [40, 0, 90.0]]),
                                                degree=3), angle=2 * math.pi)).shape
    return {"rational bspline": topo.faces(nurbs)[0], "extrusion": topo.faces(prism)[0],
            "revolution": topo.faces(topo.to_topods(glass))[0]}


FACES = _faces()


@pytest.mark.parametrize("name", sorted(FACES))
def test_grid_matches_pointwise_and_kernel(name):
    fg = evaluate.face_geometry(FACES[name])
    assert fg.grid is not None, f"{name}: {fg.kind} face has no grid evaluation"
    umin, umax, vmin, vmax = fg.bounds
    U, V = np.linspace(umin, umax, 13), np.linspace(vmin, vmax, 11)
    UU, VV = np.meshgrid(U, V, indexing="ij")
    pointwise = fg.evaluate(UU.ravel(), VV.ravel(), 2)
    blocks = list(evaluate.grid_blocks(fg, U, V, 2, max_points=40))   # several blocks of rows
    assert len(blocks) > 1
    gridded = [np.concatenate([arrays[k] for _, arrays in blocks]) for k in range(6)]
    scale = float(np.max(np.abs(pointwise[0])))
    for k in range(6):
        assert gridded[k].shape == pointwise[k].shape
        np.testing.assert_allclose(gridded[k], pointwise[k], rtol=0, atol=1e-11 * scale * 10 ** k)
    # the kernel, at a few grid points (its own evaluator: an independent reference)
    for i, j in ((0, 0), (6, 5), (12, 10), (3, 8)):
        want = _kernel_d2(FACES[name], U[i], V[j])
        for k in range(6):
            np.testing.assert_allclose(gridded[k][i * V.size + j], want[k], rtol=0, atol=1e-9 * scale * 10 ** k)


def test_grid_falls_back_to_pointwise_on_other_faces():
    face = topo.faces(BRepPrimAPI_MakeSphere(3.0).Shape())[0]        # an elementary sphere: no grid
    fg = evaluate.face_geometry(face)
    assert fg.grid is None
    U, V = np.linspace(0, 6, 5), np.linspace(-1, 1, 4)
    (rows, (S,)), = list(evaluate.grid_blocks(fg, U, V, 0))
    assert rows == slice(0, 5)
    np.testing.assert_allclose(np.linalg.norm(S, axis=-1), 3.0, atol=1e-14)


def test_face_integrals_on_grid_match_closed_forms():
    """Area 4 pi r^2 and flux 3 V = 4 pi r^3 of the rational sphere, through the grid path."""
    r = 7.0
    nurbs = BRepBuilderAPI_NurbsConvert(BRepPrimAPI_MakeSphere(r).Shape(), True).Shape()
    fg = evaluate.face_geometry(topo.faces(nurbs)[0])
    area, flux, _ = evaluate.face_integrals(fg)
    assert abs(area - 4 * math.pi * r ** 2) <= 1e-13 * 4 * math.pi * r ** 2
    assert abs(abs(flux) - 4 * math.pi * r ** 3) <= 1e-12 * 4 * math.pi * r ** 3


def test_memo_shares_face_readings_only_inside_a_block():
    face = FACES["rational bspline"]
    assert evaluate.face_geometry(face) is not evaluate.face_geometry(face)
    with memo.shared():
        first = evaluate.face_geometry(face)
        assert evaluate.face_geometry(face) is first
        assert evaluate.face_geometry(TopoDS.Face_s(face.Reversed())) is not first     # oriented: another reading
    assert evaluate.face_geometry(face) is not first
