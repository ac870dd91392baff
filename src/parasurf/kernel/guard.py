"""Thin, checked access to the OpenCascade kernel.

Every kernel call of the B-rep layer goes through :func:`kernel`, which turns any
OCP exception (``Standard_Failure`` and its relatives, which do not share a Python
base class) into :class:`parasurf.errors.KernelError` with the kernel's own words.
:func:`checked` then refuses to trust a result until ``BRepCheck_Analyzer`` accepts
it, its bounding box is finite and, for solids, its volume is positive.
"""
from __future__ import annotations

import contextlib
import math

import numpy as np
from OCP.Bnd import Bnd_Box
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepBuilderAPI import (BRepBuilderAPI_GTransform, BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace,
                                BRepBuilderAPI_MakeSolid, BRepBuilderAPI_MakeWire, BRepBuilderAPI_Sewing,
                                BRepBuilderAPI_Transform)
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.BRepLib import BRepLib
from OCP.GProp import GProp_GProps
from OCP.gp import gp_Ax1, gp_Ax2, gp_Ax3, gp_Dir, gp_GTrsf, gp_Mat, gp_Pnt, gp_Trsf, gp_Vec, gp_XYZ
from OCP.ShapeFix import ShapeFix_Shape
from OCP.TColgp import TColgp_Array1OfPnt, TColgp_Array2OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal, TColStd_Array2OfReal
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Shape

from ..errors import KernelError, ParasurfError

__all__: list[str] = []


@contextlib.contextmanager
def kernel(operation: str):
    """Run a block of kernel calls; any kernel exception becomes ``KernelError(operation, ...)``."""
    try:
        yield
    except (ParasurfError, ValueError) as exc:
        if isinstance(exc, ParasurfError):
            raise
        # build123d reports its own failures as ValueError; they are kernel-side failures here
        # because every user input has been validated before this block is entered.
        raise KernelError(operation, f"ValueError: {exc}") from exc
    except Exception as exc:  # OCP exceptions have no common Python base class
        msg = str(exc) or "(no message)"
        raise KernelError(operation, f"{type(exc).__name__}: {msg}") from exc


def done(builder, operation: str):
    """Raise ``KernelError`` unless ``builder.IsDone()``; return its shape otherwise."""
    if not builder.IsDone():
        err = ""
        if hasattr(builder, "Error"):
            with contextlib.suppress(Exception):
                err = f" (error status {builder.Error()})"
        raise KernelError(operation, f"IsDone() returned false{err}")
    shape = builder.Shape()
    if shape is None or shape.IsNull():
        raise KernelError(operation, "the kernel returned a null shape")
    return shape


# -- conversions ------------------------------------------------------------------------------

def pnt(p) -> gp_Pnt:
    return gp_Pnt(float(p[0]), float(p[1]), float(p[2]))


def vec(v) -> gp_Vec:
    return gp_Vec(float(v[0]), float(v[1]), float(v[2]))


def gdir(v) -> gp_Dir:
    return gp_Dir(float(v[0]), float(v[1]), float(v[2]))


def ax1(point, direction) -> gp_Ax1:
    return gp_Ax1(pnt(point), gdir(direction))


def ax2(point, z, x) -> gp_Ax2:
    return gp_Ax2(pnt(point), gdir(z), gdir(x))


def ax3(point, z, x) -> gp_Ax3:
    return gp_Ax3(pnt(point), gdir(z), gdir(x))


def array1_pnt(points) -> TColgp_Array1OfPnt:
    pts = np.asarray(points, dtype=np.float64)
    arr = TColgp_Array1OfPnt(1, len(pts))
    for i, p in enumerate(pts, start=1):
        arr.SetValue(i, pnt(p))
    return arr


def array2_pnt(net) -> TColgp_Array2OfPnt:
    net = np.asarray(net, dtype=np.float64)
    n, m = net.shape[:2]
    arr = TColgp_Array2OfPnt(1, n, 1, m)
    for i in range(n):
        for j in range(m):
            arr.SetValue(i + 1, j + 1, pnt(net[i, j]))
    return arr


def array1_real(values) -> TColStd_Array1OfReal:
    vals = np.asarray(values, dtype=np.float64).ravel()
    arr = TColStd_Array1OfReal(1, len(vals))
    for i, x in enumerate(vals, start=1):
        arr.SetValue(i, float(x))
    return arr


def array2_real(values) -> TColStd_Array2OfReal:
    vals = np.asarray(values, dtype=np.float64)
    n, m = vals.shape
    arr = TColStd_Array2OfReal(1, n, 1, m)
    for i in range(n):
        for j in range(m):
            arr.SetValue(i + 1, j + 1, float(vals[i, j]))
    return arr


def array1_int(values) -> TColStd_Array1OfInteger:
    vals = [int(x) for x in values]
    arr = TColStd_Array1OfInteger(1, len(vals))
    for i, x in enumerate(vals, start=1):
        arr.SetValue(i, x)
    return arr


def knots_and_mults(flat) -> tuple[np.ndarray, np.ndarray]:
    """Split a full knot vector into distinct knots and their multiplicities (OCC's form)."""
    flat = np.asarray(flat, dtype=np.float64)
    knots, mults = np.unique(flat, return_counts=True)
    return knots, mults


def rigid_trsf(matrix) -> gp_Trsf:
    """gp_Trsf of a rigid 4x4 row-vector matrix ``[x y z 1] @ M``."""
    m = np.asarray(matrix, dtype=np.float64)
    r = m[:3, :3].T  # column-vector rotation
    t = m[3, :3]
    trsf = gp_Trsf()
    trsf.SetValues(r[0, 0], r[0, 1], r[0, 2], t[0],
                   r[1, 0], r[1, 1], r[1, 2], t[1],
                   r[2, 0], r[2, 1], r[2, 2], t[2])
    return trsf


def general_trsf(matrix) -> gp_GTrsf:
    """gp_GTrsf (general affine map) of a 4x4 row-vector matrix."""
    m = np.asarray(matrix, dtype=np.float64)
    r = m[:3, :3].T
    t = m[3, :3]
    mat = gp_Mat(r[0, 0], r[0, 1], r[0, 2], r[1, 0], r[1, 1], r[1, 2], r[2, 0], r[2, 1], r[2, 2])
    return gp_GTrsf(mat, gp_XYZ(float(t[0]), float(t[1]), float(t[2])))


def transform_shape(shape: TopoDS_Shape, matrix) -> TopoDS_Shape:
    """Move a shape by an affine matrix; rigid maps keep the geometry types, others go through NURBS.

    A general affine map applied to a NURBS representation (BRepBuilderAPI_GTransform) is exact:
    it maps the control points and keeps knots and weights.
    """
    from ..analytic.transforms import is_rigid
    with kernel("BRepBuilderAPI_Transform"):
        if is_rigid(matrix, tol=1e-12):
            return done(BRepBuilderAPI_Transform(shape, rigid_trsf(matrix), True), "BRepBuilderAPI_Transform")
        return done(BRepBuilderAPI_GTransform(shape, general_trsf(matrix), True), "BRepBuilderAPI_GTransform")


# -- topology helpers -------------------------------------------------------------------------

def edge(curve, u0=None, u1=None):
    with kernel("BRepBuilderAPI_MakeEdge"):
        mk = BRepBuilderAPI_MakeEdge(curve) if u0 is None else BRepBuilderAPI_MakeEdge(curve, float(u0), float(u1))
        return TopoDS.Edge_s(done(mk, "BRepBuilderAPI_MakeEdge"))


def wire(edges):
    with kernel("BRepBuilderAPI_MakeWire"):
        mk = BRepBuilderAPI_MakeWire()
        for e in edges:
            mk.Add(e)
        return TopoDS.Wire_s(done(mk, "BRepBuilderAPI_MakeWire"))


def face_from_surface(surface, tol=1e-7):
    with kernel("BRepBuilderAPI_MakeFace"):
        return TopoDS.Face_s(done(BRepBuilderAPI_MakeFace(surface, tol), "BRepBuilderAPI_MakeFace"))


def planar_face(w):
    with kernel("BRepBuilderAPI_MakeFace (planar)"):
        return TopoDS.Face_s(done(BRepBuilderAPI_MakeFace(w, True), "BRepBuilderAPI_MakeFace (planar)"))


def sew(faces, tol: float):
    """Sew faces into one shape (a shell when they connect)."""
    with kernel("BRepBuilderAPI_Sewing"):
        sewing = BRepBuilderAPI_Sewing(float(tol))
        for f in faces:
            sewing.Add(f)
        sewing.Perform()
        shape = sewing.SewedShape()
        if shape.IsNull():
            raise KernelError("BRepBuilderAPI_Sewing", "the kernel returned a null shape")
        return shape


def first(shape, kind):
    exp = TopExp_Explorer(shape, kind)
    if not exp.More():
        return None
    return exp.Current()


def count(shape, kind) -> int:
    exp = TopExp_Explorer(shape, kind)
    n = 0
    while exp.More():
        n += 1
        exp.Next()
    return n


def faces(shape):
    exp = TopExp_Explorer(shape, TopAbs_FACE)
    out = []
    while exp.More():
        out.append(TopoDS.Face_s(exp.Current()))
        exp.Next()
    return out


def solid_from_shell(shape):
    """Make a solid from a closed shell, oriented so that its volume is positive."""
    shell = shape if shape.ShapeType() == TopAbs_SHELL else first(shape, TopAbs_SHELL)
    if shell is None:
        raise KernelError("BRepBuilderAPI_MakeSolid", "sewing produced no shell")
    with kernel("BRepBuilderAPI_MakeSolid"):
        mk = BRepBuilderAPI_MakeSolid(TopoDS.Shell_s(shell))
        sol = TopoDS.Solid_s(done(mk, "BRepBuilderAPI_MakeSolid"))
        BRepLib.OrientClosedSolid_s(sol)
    return sol


def free_edge_count(shape) -> int:
    """Edges bounding only one face (seams, which a face uses twice, and degenerate edges excluded)."""
    from OCP.BRep import BRep_Tool
    from OCP.TopExp import TopExp
    from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape
    m = TopTools_IndexedDataMapOfShapeListOfShape()
    with kernel("TopExp.MapShapesAndAncestors"):
        TopExp.MapShapesAndAncestors_s(shape, TopAbs_EDGE, TopAbs_FACE, m)
        n = 0
        for i in range(1, m.Extent() + 1):
            e = TopoDS.Edge_s(m.FindKey(i))
            if BRep_Tool.Degenerated_s(e):
                continue
            fl = m.FindFromIndex(i)
            if fl.Size() == 1 and not BRep_Tool.IsClosed_s(e, TopoDS.Face_s(fl.First())):
                n += 1
    return n


def closed_shell(shape):
    """The shape as one shell when it has no free (boundary) edges, else None."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Shell
    if free_edge_count(shape):
        return None
    if count(shape, TopAbs_SHELL) == 1:
        return TopoDS.Shell_s(first(shape, TopAbs_SHELL))
    b = BRep_Builder()
    sh = TopoDS_Shell()
    b.MakeShell(sh)
    for f in faces(shape):
        b.Add(sh, f)
    sh.Closed(True)
    return sh


def normal_at(shape, point):
    """(distance, unit normal) of the face of ``shape`` nearest to ``point``, orientation included."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepGProp import BRepGProp_Face
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    best = None
    with kernel("GeomAPI_ProjectPointOnSurf"):
        for f in faces(shape):
            proj = GeomAPI_ProjectPointOnSurf(pnt(point), BRep_Tool.Surface_s(f))
            if proj.NbPoints() == 0:
                continue
            d = proj.LowerDistance()
            if best is None or d < best[0]:
                u, v = proj.LowerDistanceParameters()
                best = (d, f, u, v)
        if best is None:
            raise KernelError("GeomAPI_ProjectPointOnSurf", "no projection onto any face")
        d, f, u, v = best
        p, nrm = gp_Pnt(), gp_Vec()
        BRepGProp_Face(f).Normal(u, v, p, nrm)
    n = np.array([nrm.X(), nrm.Y(), nrm.Z()])
    return d, n / (np.linalg.norm(n) or 1.0)


def volume(shape, eps: float = 1e-10) -> float:
    """Volume by adaptive Gauss-Kronrod (``VolumePropertiesGK``); the default Gauss rule of
    ``VolumeProperties`` is only good to ~1e-4 relative on NURBS faces."""
    props = GProp_GProps()
    with kernel("BRepGProp.VolumePropertiesGK"):
        BRepGProp.VolumePropertiesGK_s(shape, props, float(eps))
    return float(props.Mass())


def area(shape, eps: float = 1e-10) -> float:
    props = GProp_GProps()
    with kernel("BRepGProp.SurfacePropertiesGK"):
        BRepGProp.SurfaceProperties_s(shape, props, float(eps))
    return float(props.Mass())


def bbox(shape) -> np.ndarray:
    box = Bnd_Box()
    with kernel("BRepBndLib.Add"):
        BRepBndLib.Add_s(shape, box)
    if box.IsVoid():
        raise KernelError("BRepBndLib.Add", "the bounding box is void")
    return np.array(box.Get(), dtype=np.float64).reshape(2, 3)


def analyzer_ok(shape) -> bool:
    with kernel("BRepCheck_Analyzer"):
        return bool(BRepCheck_Analyzer(shape).IsValid())


def fix(shape):
    with kernel("ShapeFix_Shape"):
        sf = ShapeFix_Shape(shape)
        sf.Perform()
        return sf.Shape()


def checked(shape, operation: str, *, notes: list[str], allow_invalid: bool = False):
    """Verify a kernel result; return the (possibly re-oriented) shape.

    Checks, in order: not null; ``BRepCheck_Analyzer`` valid (one ``ShapeFix_Shape`` pass is
    tried first when it is not); finite bounding box; positive volume for solids (a
    negative volume is fixed by reversing the solid). ``allow_invalid`` (known
    self-intersecting inputs) turns an invalid analyser verdict into a note.
    """
    if shape is None or shape.IsNull():
        raise KernelError(operation, "the kernel returned a null shape")
    if not analyzer_ok(shape):
        fixed = fix(shape)
        if not fixed.IsNull() and analyzer_ok(fixed):
            notes.append(f"{operation}: BRepCheck_Analyzer rejected the raw result; ShapeFix_Shape repaired it")
            shape = fixed
        elif allow_invalid:
            notes.append(f"{operation}: BRepCheck_Analyzer reports the shape invalid (expected for this input)")
        else:
            raise KernelError(operation, "BRepCheck_Analyzer reports the result invalid")
    box = bbox(shape)
    if not np.all(np.isfinite(box)):
        raise KernelError(operation, f"non-finite bounding box {box.tolist()}")
    if shape.ShapeType() == TopAbs_SOLID:
        vol = volume(shape)
        if vol < 0:
            shape = shape.Reversed()
            notes.append(f"{operation}: solid was inside out (volume {vol:.6g}); reversed")
            vol = volume(shape)
        if not vol > 0 or not math.isfinite(vol):
            raise KernelError(operation, f"solid has non-positive volume {vol!r}")
    return shape


def wrap(shape):
    """The build123d wrapper (Solid, Shell, Face, Compound) of a TopoDS shape."""
    from build123d import Shape
    with kernel("build123d Shape.cast"):
        return Shape.cast(shape)
