"""Helpers for the B-rep tests: distances from points to a shape's faces, face geometry, volumes."""
import numpy as np
import pytest
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp
from OCP.gp import gp_Pnt
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_FACE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Compound


def _raw(shape):
    return getattr(shape, "wrapped", shape)


def face_list(shape):
    exp = TopExp_Explorer(_raw(shape), TopAbs_FACE)
    out = []
    while exp.More():
        out.append(TopoDS.Face_s(exp.Current()))
        exp.Next()
    return out


def _faces_compound(shape):
    # distances to a Solid are zero inside it: measure to its faces only
    b = BRep_Builder()
    comp = TopoDS_Compound()
    b.MakeCompound(comp)
    for f in face_list(shape):
        b.Add(comp, f)
    return comp


def max_distance(shape, points):
    """Largest distance from ``points (..., 3)`` to the faces of ``shape``."""
    comp = _faces_compound(shape)
    worst = 0.0
    for p in np.asarray(points, dtype=np.float64).reshape(-1, 3):
        v = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
        d = BRepExtrema_DistShapeShape(comp, v)
        assert d.IsDone()
        worst = max(worst, d.Value())
    return worst


def geom_types(shape):
    return [type(BRep_Tool.Surface_s(f)).__name__ for f in face_list(shape)]


def geom_surfaces(shape):
    return [BRep_Tool.Surface_s(f) for f in face_list(shape)]


def volume(shape):
    props = GProp_GProps()
    BRepGProp.VolumePropertiesGK_s(_raw(shape), props, 1e-12)
    return props.Mass()


def area(shape):
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(_raw(shape), props, 1e-12)
    return props.Mass()


def xyz(p):
    return np.array([p.X(), p.Y(), p.Z()])


@pytest.fixture
def brep_tools():
    class T:
        pass
    t = T()
    for f in (max_distance, geom_types, geom_surfaces, volume, area, face_list, xyz):
        setattr(t, f.__name__, staticmethod(f))
    return t


def revolution_face_volume(shape, panels_u=16, order=8):
    """Volume enclosed by faces with rectangular (U, V) domains, by the divergence theorem
    V = 1/3 sum_faces +- int int P . (P_U x P_V) dU dV, Gauss-Legendre per knot span of the
    meridian (exact for the polynomial integrand in V) and ``panels_u`` panels in the angle.
    Independent of the kernel's own (GProp) integrators, which stall near 1e-7 relative on
    many-span revolved B-splines."""
    from OCP.BRepTools import BRepTools
    from OCP.gp import gp_Vec
    from OCP.TopAbs import TopAbs_REVERSED
    xg, wg = np.polynomial.legendre.leggauss(order)
    total = 0.0
    for f in face_list(shape):
        g = BRep_Tool.Surface_s(f)
        u0, u1, v0, v1 = BRepTools.UVBounds_s(f)
        vb = [v0, v1]
        basis = getattr(g, "BasisCurve", None)
        if basis is not None:
            c = basis()
            while type(c).__name__ == "Geom_TrimmedCurve":
                c = c.BasisCurve()
            if hasattr(c, "NbKnots"):
                vb += [c.Knot(i) for i in range(1, c.NbKnots() + 1) if v0 < c.Knot(i) < v1]
        vb = np.unique(vb)
        ub = np.linspace(u0, u1, panels_u + 1)
        acc = 0.0
        p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
        for a, b in zip(ub[:-1], ub[1:]):
            us = 0.5 * (b - a) * xg + 0.5 * (a + b)
            for c_, d_ in zip(vb[:-1], vb[1:]):
                vs = 0.5 * (d_ - c_) * xg + 0.5 * (c_ + d_)
                for i, u in enumerate(us):
                    for j, v in enumerate(vs):
                        g.D1(float(u), float(v), p, du, dv)
                        P = np.array([p.X(), p.Y(), p.Z()])
                        n = np.cross([du.X(), du.Y(), du.Z()], [dv.X(), dv.Y(), dv.Z()])
                        acc += wg[i] * wg[j] * 0.25 * (b - a) * (d_ - c_) * float(P @ n)
        total += -acc if f.Orientation() == TopAbs_REVERSED else acc
    return abs(total) / 3.0
