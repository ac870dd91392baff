"""Memory of the accurate measures: integrated in blocks, at most 100 MB for one face (issue 11).

Issue 11 measured 387 MB allocated by the volume quadrature of the hull section's thickened offset
face (then a degree-(9, 9) B-spline with 74 x 106 poles; the fit now makes it degree 5, 30 x 40).
Both are measured here: the hull section as the gallery builds it, and a face of that old size made
directly. The figure is the peak of what Python and numpy allocate (tracemalloc traces numpy's
arrays), not the process's resident set, so it does not depend on what else the process imported.
No timing.
"""
import math
import tracemalloc

import pytest
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.Geom import Geom_BSplineSurface
from OCP.gp import gp_Pnt
from OCP.TColgp import TColgp_Array2OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal

from parasurf.app import scripts
from parasurf.brep import build
from parasurf.kernel import memo, props

MB = 2 ** 20


def _peak(fn):
    tracemalloc.start()
    try:
        with memo.shared():
            out = fn()
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.slow
def test_hull_section_measures_allocate_under_100_mb():
    part = scripts.load_parts("examples/part_hull_section.py")[0]
    shape = build(part.surface, solid=part.solid, thickness=part.thickness, side=part.side,
                  **part.build_options).topods
    measured, peak = _peak(lambda: props.props(shape))
    assert measured.volume is not None and measured.volume > 0
    assert peak <= 100 * MB, f"{peak / MB:.0f} MB"


def _knots(n: int, degree: int):
    spans = n - degree
    knots, mults = TColStd_Array1OfReal(1, spans + 1), TColStd_Array1OfInteger(1, spans + 1)
    for i in range(spans + 1):
        knots.SetValue(i + 1, float(i))
        mults.SetValue(i + 1, degree + 1 if i in (0, spans) else 1)
    return knots, mults


@pytest.mark.slow
def test_a_74_by_106_degree_9_face_measures_under_100_mb():
    nu, nv, degree = 74, 106, 9
    poles = TColgp_Array2OfPnt(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            poles.SetValue(i + 1, j + 1, gp_Pnt(10.0 * i, 10.0 * j, 30.0 * math.sin(0.2 * i) * math.cos(0.15 * j)))
    (ku, mu), (kv, mv) = _knots(nu, degree), _knots(nv, degree)
    face = BRepBuilderAPI_MakeFace(Geom_BSplineSurface(poles, ku, kv, mu, mv, degree, degree), 1e-7).Face()
    measured, peak = _peak(lambda: props.props(face))
    # the plane it waves over is 730 x 1050; the waves add a little
    assert 730 * 1050 < measured.area < 1.2 * 730 * 1050
    assert peak <= 100 * MB, f"{peak / MB:.0f} MB"
