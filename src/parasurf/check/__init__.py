"""Cross-check an analytic surface against its OpenCascade B-rep.

``cross_check(surface, shape)`` samples the analytic surface on a grid over its domain and
measures, against the B-rep:

distance
    From every sample point Q(u, v) to the nearest B-rep face. Foot points are found in bulk
    (:mod:`parasurf._occ_project`: closed form on planes, cylinders, cones, spheres and tori;
    a vectorized Newton iteration on the face's own B-spline / Bézier / revolution / extrusion
    geometry, seeded by the build's ``face_param`` when the shape has one face, else by the
    nearest point of a 65 x 65 grid on the face), then **re-evaluated by the kernel**
    (``GeomLProp_SLProps``: point, normal, curvature at the foot parameters); the distance is
    measured from the kernel's point. Faces are pruned with their bounding boxes; faces of a
    type without a bulk evaluator are projected per point by OCP. Then:

    * a foot whose residual is not along the kernel normal (not a true foot point: a seam, a
      pole, Newton not converged) and not clipped to the face boundary is re-projected by
      OCP's unseeded ``GeomAPI_ProjectPointOnSurf`` on that face;
    * every point still above the distance bound (a boundary foot, or a local minimum) is
      measured against the whole shape by ``BRepExtrema_DistShapeShape``, worst first, at most
      ``MAX_FALLBACK`` points (the rest keep their upper bound, said in ``notes`` and
      ``counts["upper_bound"]``; ``max_distance`` is exact as the worst point goes first);
    * an evenly spread subsample of ``OCP_SUBSAMPLE`` points is always re-projected unseeded
      by OCP as an independent check (``counts["ocp_closer"]`` counts the points where OCP
      found a nearer foot; their distance is then OCP's).

    Every reported distance is therefore a distance to a point the kernel evaluated; the
    numpy evaluation only chooses parameters, so an error there can make a distance too large
    but never too small.
normal angle
    Between the analytic unit normal (Eq. 6-13) and the kernel's face normal at the foot,
    orientation-insensitive (the angle to the nearer of n and -n).
curvature
    K and H of the analytic surface (Eq. 6-45 to 6-48, :mod:`parasurf.analytic.differential`)
    against the kernel's ``GeomLProp_SLProps`` values at the foot (H compared after aligning the
    normals). ``max_curvature_error`` is max(|dH| / kappa, |dK| / kappa^2) with kappa =
    max(1 / size, max |principal curvature| of the analytic samples): a dimensionless error
    relative to the curvature scale of the part.
    Skipped for normals and curvature, with counts: points where either normal is undefined
    (poles, apices: |Q_u x Q_v| <= 1e-10 of its maximum, or the kernel reports no normal;
    ``counts["degenerate"]``) and points on a possible crease of the analytic surface
    (breakpoints such as polyline vertices and knots, and the domain boundary in a direction
    that closes up; ``counts["creases"]``). A point on an edge shared by two faces (a cap
    meeting the surface) is as near to either face; its normal is compared with the nearer-
    tangent one among the faces within the distance bound (``counts["edge_switched"]``).
area and volume
    The analytic area (:func:`parasurf.analytic.measure.area`) against the area of the B-rep
    faces that *carry* the surface: the faces nearest to at least one interior sample (not on
    the boundary of the parameter domain). Cap faces a solid adds to an open surface carry no
    interior sample, so like is compared with like. GProp (``SurfaceProperties``,
    ``VolumePropertiesGK``) is only good to 1e-8 .. 1e-5 on B-spline revolutions and NURBS
    faces even at eps = 1e-12 (measured: the Fig. 6-10 mug 4e-8 area, 3e-8 volume; a NURBS
    ellipsoid 7e-6 area), too coarse for the 1e-9 bound. So an untrimmed curved face (one
    wire whose edges' p-curves all run along the sides of its UV rectangle) is integrated by
    composite Gauss-Legendre on its own kernel geometry (knot-aligned, refined to 1e-14);
    planar and trimmed faces by GProp. Volumes of solids by the divergence theorem over their
    faces the same way (planar faces exactly from their GProp area; ``VolumePropertiesGK``
    when a face is neither). ``measures`` says which method was used and gives GProp's own
    figures beside them. Volumes exist for closed analytic surfaces only
    (:func:`parasurf.analytic.measure.is_closed`).
validity
    ``BRepCheck_Analyzer``; the Boolean self-interference check ``BRepAlgoAPI_Check(shape,
    test_small_edges=True, test_self_interference=True)`` run in a **forked child process**
    with a time limit (``self_intersection_timeout`` seconds, default 120) so that it can be
    stopped; a timeout makes ``valid`` False with the reason stated (never hidden); and for
    solids a positive volume and a finite bounding box.

Bounds (``passed`` needs ``valid`` and every bound; each failure is a line in ``reasons``)
    ========================  =========================  =================================
    criterion                 exact construction         approximated construction
    ========================  =========================  =================================
    max_distance              1e-9 size                  its recorded tolerance (default
                                                         1e-6 size)
    area, volume (relative)   1e-9                       max(1e-9, 10 tol / size)
    max_normal_angle          1e-6 rad                   max(1e-6, 1e3 tol / size) rad
    max_curvature_error       1e-6                       0.05
    ========================  =========================  =================================

    The exact figures are the fields of the ``tolerances`` argument (``Tolerances.distance``
    = 1e-9 for distance/size, area and volume; ``Tolerances.angle`` = 1e-6 rad;
    ``Tolerances.approximation`` = 1e-6 for approximated builds that record no tolerance).
    ``size`` is the bounding-box diagonal of the analytic samples. A given ``tolerance``
    (absolute, model units) replaces the distance bound and makes the construction count as
    approximated. The approximated bounds for area, normals and curvature are heuristics: a
    deviation e of wavelength L tilts the normal by ~2 pi e / L and changes the curvature by
    ~(2 pi / L)^2 e.
"""
from __future__ import annotations

import math
import multiprocessing as _mp
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from OCP.BRepAlgoAPI import BRepAlgoAPI_Check
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp
from OCP.Bnd import Bnd_Box
from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
from OCP.GeomLProp import GeomLProp_SLProps
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_SOLID
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS_Shape
from OCP.gp import gp_Pnt

from ..kernel import evaluate as OP
from ..analytic import _validate as V
from ..analytic import measure
from ..analytic.base import DEFAULT_TOLERANCES, Surface, Tolerances
from ..errors import KernelError

__all__ = ["CheckReport", "cross_check", "independent_distances"]

#: points sent to OCP's unseeded projection as an independent check of the bulk projection
OCP_SUBSAMPLE = 16
#: at most this many points get a per-point kernel fallback; the rest keep their upper bounds
MAX_FALLBACK = 200
#: default time limit of the Boolean self-interference check (seconds)
SELF_INTERSECTION_TIMEOUT = 120.0
_AREA_EPS = 1e-12     # GProp on planar faces (exact enough there)
_GPROP_EPS = 1e-9     # GProp on curved faces: the reported figure and the trimming test


@dataclass
class CheckReport:
    """What :func:`cross_check` found.

    Attributes
    ----------
    samples : (int, int)
        Sample grid over the analytic domain.
    n_points : int
    size : float
        Bounding-box diagonal of the analytic samples.
    tolerance : float
        The distance bound used (absolute, model units).
    exact : bool
        Whether the exact bounds applied.
    max_distance, rms_distance : float
        Sample-to-B-rep distances (absolute).
    max_normal_angle : float or None
        Radians, orientation-insensitive; None when no point had both normals.
    max_curvature_error : float or None
        Relative to the curvature scale (see the module docstring); None when not computed.
    area_analytic, area_brep : float
        Area of the analytic surface and of the B-rep faces that carry it.
    area_error : float or None
        |area_brep - area_analytic| / area_analytic.
    volume_analytic, volume_brep : float or None
        None for open surfaces / shapes without a solid.
    volume_error : float or None
    valid : bool
        BRepCheck, self-interference, positive volume and finite box.
    passed : bool
        ``valid`` and every bound met.
    reasons : list of str
        One line per failed criterion.
    bounds : dict
        The bound of every criterion.
    counts : dict
        faces, carrying_faces, degenerate (skipped for normals/curvature), fallback (per-point
        kernel projections), upper_bound (points left with an upper bound only),
        ocp_subsample, ocp_closer (subsample points where OCP found a nearer foot).
    validity : dict
        brepcheck, self_intersection (True = interference found, None = not decided),
        statuses, timed_out, solid_volumes, bbox_finite.
    timings : dict
        Seconds: analytic, projection (bulk foot search), kernel_eval, fallback, measures,
        validity, total.
    kind : str
    notes : list of str
    us, vs : ndarray (n_u,), (n_v,)
        The sample parameters.
    distances : ndarray (n_u, n_v)
        Distance of every sample to the B-rep (for deviation maps).
    measures : dict
        How the B-rep area and volume were obtained ("quadrature" / "gprop" / "gprop-GK") and
        GProp's own figures beside them (``area_brep_gprop``, ``volume_brep_gprop``).
    """

    samples: tuple
    n_points: int
    size: float
    tolerance: float
    exact: bool
    max_distance: float
    rms_distance: float
    max_normal_angle: float | None
    max_curvature_error: float | None
    area_analytic: float | None
    area_brep: float | None
    area_error: float | None
    volume_analytic: float | None
    volume_brep: float | None
    volume_error: float | None
    valid: bool
    passed: bool
    reasons: list = field(default_factory=list)
    bounds: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    validity: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    kind: str = ""
    notes: list = field(default_factory=list)
    measures: dict = field(default_factory=dict)
    us: np.ndarray | None = field(default=None, repr=False)
    vs: np.ndarray | None = field(default=None, repr=False)
    distances: np.ndarray | None = field(default=None, repr=False)

    _PER_SAMPLE = ("us", "vs", "distances")

    def to_dict(self, per_sample: bool = False) -> dict:
        """A JSON-safe dict: plain Python numbers, NaN and inf as None, tuples as lists.

        The per-sample arrays (``us``, ``vs``, ``distances``) are left out unless ``per_sample``.
        """
        d = {k: v for k, v in asdict(self).items() if per_sample or k not in self._PER_SAMPLE}
        return _json_safe(d)


def _json_safe(x):
    if isinstance(x, dict):
        return {str(k): _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, np.ndarray):
        return _json_safe(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return v if math.isfinite(v) else None
    if x is None or isinstance(x, str):
        return x
    return str(x)


# ---------------------------------------------------------------------------
# inputs
# ---------------------------------------------------------------------------
def _resolve_shape(surface, shape):
    """(TopoDS_Shape, exact, recorded tolerance or None, face_param, kind, notes)."""
    if shape is None:
        from ..brep import build
        shape = build(surface)
    if hasattr(shape, "shape") and hasattr(shape, "exact"):          # a BrepBuild
        topo = _topods(shape.shape)
        tol = float(shape.tolerance) if shape.tolerance else None
        return (topo, bool(shape.exact), tol, getattr(shape, "face_param", None),
                str(getattr(shape, "kind", "")), list(getattr(shape, "notes", []) or []))
    return _topods(shape), True, None, None, "", []


def _topods(shape) -> TopoDS_Shape:
    if isinstance(shape, TopoDS_Shape):
        return shape
    wrapped = getattr(shape, "wrapped", None)
    if isinstance(wrapped, TopoDS_Shape):
        return wrapped
    raise ValueError(f"shape: expected a build123d Shape, an OCP TopoDS_Shape or a BrepBuild, "
                     f"got {type(shape).__name__}")


# Interior samples sit an irrational fraction of a cell off the uniform grid: a fitted B-rep
# interpolates the analytic surface at uniform (often dyadic) nodes, where it is exact by
# construction, so samples on those nodes would hide the fit's error between them.
_STAGGER = (3.0 - 5.0 ** 0.5) / 2.0 - 0.5  # golden-section offset, -0.118 of a cell


def _sample_params(lo: float, hi: float, n: int) -> np.ndarray:
    """``n`` parameters over [lo, hi]: both ends, and interior points staggered off the uniform grid."""
    t = np.linspace(0.0, 1.0, n)
    t[1:-1] += _STAGGER / (n - 1)
    return lo + (hi - lo) * t


def _samples_arg(samples) -> tuple[int, int]:
    if not isinstance(samples, (tuple, list)) or len(samples) != 2:
        raise ValueError(f"samples: expected a pair (n_u, n_v) of integers >= 2, got {samples!r}")
    return V.integer("samples[0]", samples[0], minimum=2), V.integer("samples[1]", samples[1], minimum=2)


# ---------------------------------------------------------------------------
# kernel evaluation
# ---------------------------------------------------------------------------
def _kernel_eval(fg: OP.FaceGeom, U: np.ndarray, V_: np.ndarray):
    """Point, unit normal, K and H of the kernel surface at (U, V) (GeomLProp_SLProps).

    Returns points (N, 3), normals (N, 3) (NaN where undefined), K (N,), H (N,) (NaN where
    the curvature is undefined).
    """
    n = U.shape[0]
    pts = np.empty((n, 3))
    nrm = np.full((n, 3), np.nan)
    K = np.full(n, np.nan)
    H = np.full(n, np.nan)
    props = GeomLProp_SLProps(fg.surface, 2, 1e-12)
    for i in range(n):
        props.SetParameters(float(U[i]), float(V_[i]))
        p = props.Value()
        pts[i] = (p.X(), p.Y(), p.Z())
        if props.IsNormalDefined():
            d = props.Normal()
            nrm[i] = (d.X(), d.Y(), d.Z())
            if props.IsCurvatureDefined():
                K[i] = props.GaussianCurvature()
                H[i] = props.MeanCurvature()
    return pts, nrm, K, H


def _ocp_project(fg: OP.FaceGeom, p: np.ndarray):
    """OCP's own unseeded projection of one point onto the face's surface within its UV bounds.

    Returns (distance, U, V) of the nearest solution, or None when OCP finds none.
    """
    umin, umax, vmin, vmax = (float(x) for x in fg.bounds)
    pr = GeomAPI_ProjectPointOnSurf(gp_Pnt(*map(float, p)), fg.surface, umin, umax, vmin, vmax)
    if pr.NbPoints() == 0:
        return None
    u, v = pr.LowerDistanceParameters()
    return float(pr.LowerDistance()), float(u), float(v)


def _shape_distance(topo, p: np.ndarray) -> float:
    vert = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
    ds = BRepExtrema_DistShapeShape(vert, topo)
    if not ds.IsDone() or ds.NbSolution() == 0:
        raise KernelError("BRepExtrema_DistShapeShape", "no distance solution")
    return float(ds.Value())


# ---------------------------------------------------------------------------
# validity
# ---------------------------------------------------------------------------
def _si_child(topo, conn):
    try:
        chk = BRepAlgoAPI_Check(topo, True, True)
        statuses = sorted({str(r.GetCheckStatus()).split(".")[-1] for r in chk.Result()})
        conn.send((bool(chk.IsValid()), statuses, ""))
    except Exception as exc:  # noqa: BLE001 - the parent reports it
        conn.send((None, [], f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


def _self_intersection(topo, timeout: float) -> dict:
    """BRepAlgoAPI_Check with self-interference, in a forked child stopped after ``timeout`` s."""
    try:
        ctx = _mp.get_context("fork")
    except ValueError:  # no fork on this platform: run in-process, without a time limit
        chk = BRepAlgoAPI_Check(topo, True, True)
        st = sorted({str(r.GetCheckStatus()).split(".")[-1] for r in chk.Result()})
        return {"ok": bool(chk.IsValid()), "statuses": st, "timed_out": False, "error": "",
                "mode": "in-process (no fork)"}
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_si_child, args=(topo, child), daemon=True)
    proc.start()
    child.close()
    out = {"ok": None, "statuses": [], "timed_out": False, "error": "", "mode": "forked child"}
    if parent.poll(timeout):
        try:
            ok, st, err = parent.recv()
            out.update(ok=ok, statuses=st, error=err)
        except EOFError:
            out["error"] = f"the check process died (exit code {proc.exitcode})"
    else:
        out["timed_out"] = True
    if proc.is_alive():
        proc.terminate()
    proc.join(5)
    parent.close()
    return out


def _solids(topo) -> list:
    out = []
    exp = TopExp_Explorer(topo, TopAbs_SOLID)
    while exp.More():
        out.append(exp.Current())
        exp.Next()
    return out


def _validity(topo, timeout: float, reasons: list) -> tuple[bool, dict, list]:
    info: dict[str, Any] = {}
    ok = True
    info["brepcheck"] = bool(BRepCheck_Analyzer(topo).IsValid())
    if not info["brepcheck"]:
        ok = False
        reasons.append("BRepCheck_Analyzer: the shape is not valid")
    si = _self_intersection(topo, timeout)
    info["self_intersection_mode"] = si["mode"]
    info["statuses"] = si["statuses"]
    info["timed_out"] = si["timed_out"]
    if si["timed_out"]:
        ok = False
        info["self_intersection"] = None
        reasons.append(f"self-intersection check (BRepAlgoAPI_Check) timed out after {timeout:g} s: "
                       "validity not established")
    elif si["ok"] is None:
        ok = False
        info["self_intersection"] = None
        reasons.append(f"self-intersection check (BRepAlgoAPI_Check) failed: {si['error']}")
    else:
        info["self_intersection"] = not si["ok"]
        if not si["ok"]:
            ok = False
            reasons.append("BRepAlgoAPI_Check: " + (", ".join(si["statuses"]) or "not valid")
                           + " (self-intersecting or invalid for Boolean operations)")
    box = Bnd_Box()
    BRepBndLib.Add_s(topo, box)
    finite = (not box.IsVoid()) and bool(np.all(np.isfinite(box.Get())))
    info["bbox_finite"] = finite
    if not finite:
        ok = False
        reasons.append("bounding box is void or not finite")
    solids = _solids(topo)
    vols = []
    for s in solids:
        props = GProp_GProps()
        BRepGProp.VolumePropertiesGK_s(s, props, 1e-10)
        vols.append(float(props.Mass()))
    info["solid_volumes"] = vols
    if any(not v > 0 for v in vols):
        ok = False
        reasons.append(f"a solid has a non-positive volume ({min(vols):.6g})")
    return ok, info, solids


# ---------------------------------------------------------------------------
# the check
# ---------------------------------------------------------------------------
def _creases(surface, us: np.ndarray, vs: np.ndarray) -> np.ndarray:
    """Samples (flat, n_u * n_v) where the analytic surface may have a crease.

    Those on a breakpoint (polyline vertex, knot; :func:`measure._surface_breaks`) and, in a
    direction that closes up, on the domain boundary (a closed polygon's first vertex). There
    the one-sided derivatives need not give the normal of the B-rep face the point lands on.
    """
    bu, bv = measure._surface_breaks(surface)
    (u0, u1), (v0, v1) = surface.domain
    eu, ev = 1e-9 * max(1.0, u1 - u0), 1e-9 * max(1.0, v1 - v0)
    cu = np.zeros(us.shape, dtype=bool)
    cv = np.zeros(vs.shape, dtype=bool)
    for b in bu:
        cu |= np.abs(us - b) <= eu
    for b in bv:
        cv |= np.abs(vs - b) <= ev
    q_u = surface.grid(np.array([u0, u1]), np.linspace(v0, v1, 17))
    q_v = surface.grid(np.linspace(u0, u1, 17), np.array([v0, v1]))
    tol = 1e-9 * float(np.linalg.norm(np.ptp(np.concatenate([q_u.reshape(-1, 3), q_v.reshape(-1, 3)]), axis=0)))
    if np.max(np.linalg.norm(q_u[0] - q_u[1], axis=-1)) <= tol:
        cu[[0, -1]] = True
    if np.max(np.linalg.norm(q_v[:, 0] - q_v[:, 1], axis=-1)) <= tol:
        cv[[0, -1]] = True
    return (cu[:, None] | cv[None, :]).ravel()


def _gprop_area(face, eps: float | None = None) -> float:
    props = GProp_GProps()
    if eps is None:
        BRepGProp.SurfaceProperties_s(face, props)
    else:
        BRepGProp.SurfaceProperties_s(face, props, eps)
    return float(props.Mass())


def _face_quadrature(fg: OP.FaceGeom):
    """(area, flux about 0, vector) by quadrature when the face is its whole UV rectangle, else None."""
    if fg.evaluate is None or fg.kind == "plane" or not OP.is_untrimmed(fg):
        return None
    try:
        return OP.face_integrals(fg)
    except RuntimeError:
        return None


def _brep_area(fg: OP.FaceGeom) -> tuple[float, str, float]:
    """(area, method, GProp area) of one face.

    GProp's ``SurfaceProperties`` is only good to 1e-8 .. 1e-5 on B-spline revolutions and NURBS
    (measured: the Fig. 6-10 mug 4e-8, a NURBS ellipsoid 7e-6, even with eps = 1e-12; its
    default rule 6 % off on the mug), too coarse for a 1e-9 comparison; so untrimmed curved
    faces are integrated by composite Gauss-Legendre on the face's own kernel geometry
    (:func:`parasurf._occ_project.face_integrals`). Planes and trimmed faces keep GProp (exact
    enough on planes: their boundary integrals are of lines and arcs).
    """
    g = _gprop_area(fg.face, _GPROP_EPS if fg.kind != "plane" else _AREA_EPS)
    q = _face_quadrature(fg)
    return (q[0], "quadrature", g) if q is not None else (g, "gprop", g)


def _brep_volume(solid, v_gk: float, known: list) -> tuple[float, str]:
    """Volume of one solid by the divergence theorem over its faces, V = 1/3 sum ∬ (S - c) . N.

    Untrimmed curved faces by quadrature, planar faces exactly as (O - c) . N_plane times their
    GProp area (S - c is constant along N on a plane); the outward normal is S_U x S_V on FORWARD
    faces and its opposite on REVERSED ones. Falls back to ``VolumePropertiesGK`` (``v_gk``) when
    a face is neither, or when the sum disagrees with GK by more than 1e-3. ``known`` holds
    FaceGeom objects already read (their quadratures are cached).
    """
    from OCP.TopAbs import TopAbs_REVERSED
    fgs = []
    for f in OP.faces_of(solid):
        same = next((g for g in known if g.face.IsSame(f)), None)
        fgs.append((f, same if same is not None else OP.face_geometry(f)))
    box = np.array([fg.box for _, fg in fgs])
    centre = 0.5 * (box[:, 0].min(axis=0) + box[:, 1].max(axis=0))
    total = 0.0
    for f, fg in fgs:
        sign = -1.0 if f.Orientation() == TopAbs_REVERSED else 1.0
        if fg.kind == "plane":
            u, v = np.array([fg.bounds[0]]), np.array([fg.bounds[2]])
            S, Su, Sv = fg.evaluate(u, v, 1)
            total += sign * float((S[0] - centre) @ np.cross(Su[0], Sv[0])) * _gprop_area(fg.face, _AREA_EPS)
            continue
        q = _face_quadrature(fg)
        if q is None:
            return v_gk, "gprop-GK"
        total += sign * (q[1] - centre @ q[2])
    vol = total / 3.0
    if not abs(vol - v_gk) <= 1e-3 * abs(v_gk):
        return v_gk, "gprop-GK"
    return vol, "quadrature"


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Orientation-insensitive angle between unit vectors (N, 3), accurate near 0."""
    cr = np.linalg.norm(np.cross(a, b), axis=-1)
    dot = np.abs(np.einsum("ij,ij->i", a, b))
    return np.arctan2(cr, dot)


def cross_check(surface: Surface, shape=None, samples=(64, 64), tolerance=None, *,
                self_intersection_timeout: float = SELF_INTERSECTION_TIMEOUT,
                tolerances: Tolerances = DEFAULT_TOLERANCES) -> CheckReport:
    """Cross-check ``surface`` against its B-rep (see the module docstring for every criterion).

    Parameters
    ----------
    surface : Surface
        The analytic (reference) surface.
    shape : build123d Shape, TopoDS_Shape or BrepBuild, optional
        The B-rep; built with ``parasurf.brep.build(surface)`` when None. A BrepBuild supplies
        ``exact``, its recorded ``tolerance`` and ``face_param`` (projection seeds); a bare
        shape is held to the exact bounds unless ``tolerance`` is given.
    samples : (int, int)
        Grid over the analytic domain, boundaries included; n_u * n_v points.
    tolerance : float, optional
        Absolute distance bound; replaces the default and marks the check as approximated.
    self_intersection_timeout : float
        Seconds allowed for the Boolean self-interference check.
    tolerances : Tolerances
        ``distance`` (exact bound relative to the size; also the exact area/volume bound),
        ``approximation`` (default bound of approximated builds without a recorded tolerance)
        and ``angle`` (exact normal bound, radians).

    Returns
    -------
    CheckReport
    """
    t_start = time.perf_counter()
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    nu, nv = _samples_arg(samples)
    if tolerance is not None:
        tolerance = V.scalar("tolerance", tolerance, positive=True)
    self_intersection_timeout = V.scalar("self_intersection_timeout", self_intersection_timeout, positive=True)
    if not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances: expected a parasurf Tolerances, got {type(tolerances).__name__}")
    if shape is not None:
        if not (hasattr(shape, "shape") and hasattr(shape, "exact")):
            _topods(shape)  # validate before any work
    timings: dict[str, float] = {}
    topo, exact, rec_tol, face_param, kind, notes = _resolve_shape(surface, shape)

    # -- analytic samples ------------------------------------------------
    t0 = time.perf_counter()
    (u0, u1), (v0, v1) = surface.domain
    us, vs = _sample_params(u0, u1, nu), _sample_params(v0, v1, nv)
    Q = surface.grid(us, vs).reshape(-1, 3)
    D = surface.grid_derivatives(us, vs)
    n_a = np.cross(D.Qu, D.Qv).reshape(-1, 3)
    n_len = np.linalg.norm(n_a, axis=-1)
    degenerate_a = ~(n_len > 1e-10 * n_len.max()) if n_len.max() > 0 else np.ones(n_len.shape, bool)
    with np.errstate(invalid="ignore", divide="ignore"):
        n_a = n_a / n_len[:, None]
    try:
        from ..analytic.differential import curvature_from_derivatives
        with np.errstate(invalid="ignore", divide="ignore"):
            curv = curvature_from_derivatives(D)
        H_a, K_a = np.asarray(curv.H).ravel(), np.asarray(curv.K).ravel()
    except ImportError:  # pragma: no cover - differential is part of the package
        H_a = K_a = None
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    interior = np.zeros((nu, nv), dtype=bool)
    interior[1:-1, 1:-1] = True
    interior = interior.ravel()
    size = float(np.linalg.norm(Q.max(axis=0) - Q.min(axis=0)))
    if not size > 0:
        raise ValueError("surface: all samples coincide; the surface has no size to check against")
    timings["analytic"] = time.perf_counter() - t0

    # -- bounds ------------------------------------------------------------
    if tolerance is not None:
        exact = False
        dist_bound = tolerance
    elif exact:
        dist_bound = tolerances.distance * size
    else:
        dist_bound = rec_tol if rec_tol else tolerances.approximation * size
    rel = dist_bound / size
    if exact:
        bounds = {"distance": dist_bound, "area_rel": tolerances.distance,
                  "volume_rel": tolerances.distance, "normal_angle": tolerances.angle,
                  "curvature": 1e-6}
    else:
        bounds = {"distance": dist_bound, "area_rel": max(1e-9, 10 * rel), "volume_rel": max(1e-9, 10 * rel),
                  "normal_angle": max(tolerances.angle, 1e3 * rel), "curvature": 0.05}

    # -- bulk projection ----------------------------------------------------
    t0 = time.perf_counter()
    faces = [OP.face_geometry(f) for f in OP.faces_of(topo)]
    if not faces:
        raise ValueError("shape: the shape has no faces")
    N = Q.shape[0]
    seeds = None
    if face_param is not None and len(faces) == 1:
        fp = np.asarray(face_param(uu.ravel(), vv.ravel()), dtype=float)
        seeds = (fp[..., 0], fp[..., 1])
    best = np.full(N, np.inf)
    best_face = np.full(N, -1)
    best_U = np.zeros(N)
    best_V = np.zeros(N)
    best_clip = np.zeros(N, dtype=bool)
    order = np.argsort([float(np.min(OP.box_distance(Q, fg.box))) for fg in faces])
    unsupported = []
    for k in order:
        fg = faces[k]
        cand = np.nonzero(OP.box_distance(Q, fg.box) <= best + dist_bound)[0]
        if cand.size == 0:
            continue
        if fg.evaluate is None:
            # per-point OCP calls are slow: skip points already within the bound on another face
            # (their verdict cannot change; the nearest face stays the one they lie on)
            cand = cand[~(best[cand] <= dist_bound)]
            unsupported.append(int(k))
            if cand.size == 0:
                continue
            res = [(_ocp_project(fg, Q[i]) or (np.inf, 0.0, 0.0)) for i in cand]
            d = np.array([r[0] for r in res])
            U = np.array([r[1] for r in res])
            Vp = np.array([r[2] for r in res])
            clip = np.zeros(cand.size, dtype=bool)
        else:
            sd = None if seeds is None else (seeds[0][cand], seeds[1][cand])
            U, Vp, d, clip, _ = OP.project(fg, Q[cand], sd, size)
        upd = d < best[cand]
        idx = cand[upd]
        best[idx], best_face[idx], best_U[idx], best_V[idx], best_clip[idx] = d[upd], k, U[upd], Vp[upd], clip[upd]
    timings["projection"] = time.perf_counter() - t0
    if unsupported:
        notes = notes + [f"faces {unsupported} have no bulk evaluator "
                         f"({', '.join(sorted({faces[k].kind for k in unsupported}))}): projected per point by OCP"]

    # -- kernel evaluation at the feet ---------------------------------------
    t0 = time.perf_counter()
    lost = best_face < 0
    if np.any(lost):
        # no face produced a foot (unsupported faces where OCP found none): evaluate face 0 at
        # its parameter centre, so that the distance is large and the global fallback decides
        best_face[lost] = 0
        best_U[lost] = 0.5 * (faces[0].bounds[0] + faces[0].bounds[1])
        best_V[lost] = 0.5 * (faces[0].bounds[2] + faces[0].bounds[3])
        best_clip[lost] = True
    P_k = np.empty((N, 3))
    n_k = np.full((N, 3), np.nan)
    K_k = np.full(N, np.nan)
    H_k = np.full(N, np.nan)
    for k in np.unique(best_face):
        sel = np.nonzero(best_face == k)[0]
        P_k[sel], n_k[sel], K_k[sel], H_k[sel] = _kernel_eval(faces[k], best_U[sel], best_V[sel])
    r = Q - P_k
    dist = np.linalg.norm(r, axis=-1)
    timings["kernel_eval"] = time.perf_counter() - t0

    # -- fallbacks: not a true foot point, or clipped and failing ---------------
    t0 = time.perf_counter()
    with np.errstate(invalid="ignore"):
        tangential = np.linalg.norm(r - np.einsum("ij,ij->i", r, n_k)[:, None] * n_k, axis=-1)
    not_foot = ~(tangential <= 1e-7 * dist + 1e-12 * size)      # NaN normal counts as not verified
    need_face = np.nonzero(not_foot & ~best_clip)[0]
    fallback = 0
    upper_bound = 0
    shape_measured = np.zeros(N, dtype=bool)
    for i in need_face:
        if fallback >= MAX_FALLBACK:
            break
        fallback += 1
        res = _ocp_project(faces[best_face[i]], Q[i])
        if res is not None and res[0] < dist[i]:
            best_U[i], best_V[i] = res[1], res[2]
            pk, nk, kk, hk = _kernel_eval(faces[best_face[i]], best_U[i:i + 1], best_V[i:i + 1])
            P_k[i], n_k[i], K_k[i], H_k[i] = pk[0], nk[0], kk[0], hk[0]
            dist[i] = float(np.linalg.norm(Q[i] - P_k[i]))
    # A failing distance may be a boundary foot or a local minimum: measure it globally against
    # the whole shape (worst first, so that max_distance is exact whenever it is decided here).
    failing = np.nonzero(dist > dist_bound)[0]
    failing = failing[np.argsort(-dist[failing])]
    for i in failing:
        if fallback >= MAX_FALLBACK:
            upper_bound += 1
            continue
        fallback += 1
        d = _shape_distance(topo, Q[i])
        if d < dist[i] - 1e-12 * size:
            dist[i] = d
            shape_measured[i] = True
    # an independent unseeded OCP projection of a subsample of points
    sub = np.unique(np.linspace(0, N - 1, min(OCP_SUBSAMPLE, N)).astype(int))
    closer = 0
    sub_diff = 0.0
    for i in sub:
        res = _ocp_project(faces[best_face[i]], Q[i])
        if res is None:
            continue
        if res[0] < dist[i] - 1e-12 * size:
            closer += 1
            dist[i] = res[0]
            shape_measured[i] = True
        sub_diff = max(sub_diff, abs(res[0] - dist[i]))
    timings["fallback"] = time.perf_counter() - t0

    # -- normals and curvature -------------------------------------------------
    crease = _creases(surface, us, vs)
    usable = ~degenerate_a & np.all(np.isfinite(n_k), axis=-1) & ~shape_measured & ~crease
    degenerate = int(np.count_nonzero(degenerate_a | ~np.all(np.isfinite(n_k), axis=-1)))
    # A point on an edge shared by two faces (a cap meeting the surface along its boundary) is
    # as near to either; its normal is compared with the face it is tangent to.
    t0 = time.perf_counter()
    ang = np.full(N, np.nan)
    ang[usable] = _angle(n_a[usable], n_k[usable])
    edge_switched = 0
    if len(faces) > 1:
        bad = np.nonzero(usable & (ang > bounds["normal_angle"]))[0]
        for k, fg in enumerate(faces):
            if bad.size == 0:
                break
            sel = bad[(best_face[bad] != k) & (OP.box_distance(Q[bad], fg.box) <= dist[bad] + dist_bound)]
            if sel.size == 0 or fg.evaluate is None:
                continue
            U, Vp, _, _, _ = OP.project(fg, Q[sel], None, size)
            pk, nk, kk, hk = _kernel_eval(fg, U, Vp)
            dk = np.linalg.norm(Q[sel] - pk, axis=-1)
            with np.errstate(invalid="ignore"):
                ak = _angle(n_a[sel], nk)
            take = (dk <= dist[sel] + dist_bound) & (ak < ang[sel])
            idx = sel[take]
            ang[idx], n_k[idx], K_k[idx], H_k[idx] = ak[take], nk[take], kk[take], hk[take]
            edge_switched += int(idx.size)
            bad = bad[ang[bad] > bounds["normal_angle"]]
    timings["fallback"] += time.perf_counter() - t0
    max_angle = float(np.max(ang[usable])) if np.any(usable) else None
    max_curv = None
    if H_a is not None:
        cu = usable & np.isfinite(K_k) & np.isfinite(H_k) & np.isfinite(K_a) & np.isfinite(H_a)
        if np.any(cu):
            sign = np.sign(np.einsum("ij,ij->i", n_a[cu], n_k[cu]))
            kmax = np.abs(H_a[cu]) + np.sqrt(np.maximum(H_a[cu] ** 2 - K_a[cu], 0.0))
            kappa = max(1.0 / size, float(np.max(kmax)))
            eH = np.abs(H_a[cu] - sign * H_k[cu]) / kappa
            eK = np.abs(K_a[cu] - K_k[cu]) / kappa ** 2
            max_curv = float(max(np.max(eH), np.max(eK)))

    # -- measures ----------------------------------------------------------------
    t0 = time.perf_counter()
    area_a = measure.area(surface)
    carrying = sorted(int(k) for k in np.unique(best_face[interior & (best_face >= 0)]))
    if not carrying:
        carrying = sorted(int(k) for k in np.unique(best_face[best_face >= 0]))
    area_b = 0.0
    area_g = 0.0
    methods = set()
    for k in carrying:
        a, how, ag = _brep_area(faces[k])
        area_b += a
        area_g += ag
        methods.add(how)
    area_err = abs(area_b - area_a) / area_a if area_a > 0 else None
    vol_a = measure.volume(surface)
    timings["measures"] = time.perf_counter() - t0

    # -- validity ----------------------------------------------------------------
    t0 = time.perf_counter()
    reasons: list[str] = []
    valid, vinfo, solids = _validity(topo, self_intersection_timeout, reasons)
    vol_b = None
    vol_methods = set()
    if solids:
        vol_b = 0.0
        for sol, v_gk in zip(solids, vinfo["solid_volumes"]):
            v, how = _brep_volume(sol, v_gk, faces)
            vol_b += v
            vol_methods.add(how)
    vol_err = abs(vol_b - vol_a) / vol_a if (vol_a is not None and vol_b is not None and vol_a > 0) else None
    timings["validity"] = time.perf_counter() - t0

    # -- verdict -----------------------------------------------------------------
    max_d = float(np.max(dist))
    rms_d = float(np.sqrt(np.mean(dist ** 2)))
    if not max_d <= bounds["distance"]:
        worst = int(np.argmax(dist))
        i, j = divmod(worst, nv)
        reasons.append(f"max_distance {max_d:.3g} exceeds {bounds['distance']:.3g} "
                       f"({max_d / size:.3g} of the size {size:.6g}; worst at "
                       f"{surface.param_names[0]}={us[i]:.6g}, {surface.param_names[1]}={vs[j]:.6g})")
    if area_err is not None and not area_err <= bounds["area_rel"]:
        reasons.append(f"area: analytic {area_a:.12g}, B-rep {area_b:.12g} (faces {carrying}): "
                       f"relative error {area_err:.3g} exceeds {bounds['area_rel']:.3g}")
    if vol_err is not None and not vol_err <= bounds["volume_rel"]:
        reasons.append(f"volume: analytic {vol_a:.12g}, B-rep {vol_b:.12g}: "
                       f"relative error {vol_err:.3g} exceeds {bounds['volume_rel']:.3g}")
    if max_angle is not None and not max_angle <= bounds["normal_angle"]:
        reasons.append(f"max_normal_angle {max_angle:.3g} rad exceeds {bounds['normal_angle']:.3g}")
    if max_curv is not None and not max_curv <= bounds["curvature"]:
        reasons.append(f"max_curvature_error {max_curv:.3g} exceeds {bounds['curvature']:.3g}")
    if upper_bound:
        notes = notes + [f"{upper_bound} points kept an upper-bound distance (more than {MAX_FALLBACK} "
                         "needed a per-point kernel fallback)"]
    passed = bool(valid and not reasons)
    timings["total"] = time.perf_counter() - t_start
    counts = {"faces": len(faces), "carrying_faces": len(carrying), "degenerate": degenerate,
              "creases": int(np.count_nonzero(crease)), "edge_switched": edge_switched,
              "fallback": fallback, "upper_bound": upper_bound, "ocp_subsample": int(sub.size),
              "ocp_closer": closer}
    vinfo["ocp_subsample_max_difference"] = sub_diff
    measures = {"area_method": sorted(methods), "area_brep_gprop": area_g,
                "volume_method": sorted(vol_methods),
                "volume_brep_gprop": float(sum(vinfo["solid_volumes"])) if solids else None}
    return CheckReport(
        samples=(nu, nv), n_points=N, size=size, tolerance=float(bounds["distance"]), exact=bool(exact),
        max_distance=max_d, rms_distance=rms_d, max_normal_angle=max_angle, max_curvature_error=max_curv,
        area_analytic=area_a, area_brep=area_b, area_error=area_err,
        volume_analytic=vol_a, volume_brep=vol_b, volume_error=vol_err,
        valid=bool(valid), passed=passed, reasons=reasons, bounds=bounds, counts=counts, validity=vinfo,
        timings=timings, kind=kind, notes=list(notes), measures=measures,
        us=us, vs=vs, distances=dist.reshape(nu, nv).copy(),
    )


def independent_distances(surface: Surface, shape, grid=(16, 16)):
    """Distances of the analytic points on a uniform ``grid`` to the shape's faces, by OpenCascade alone.

    A second opinion beside :func:`cross_check`: no seeds, no numpy evaluation of the B-rep,
    one ``BRepExtrema_DistShapeShape`` query per point (OCP has no batched projection), on a
    grid of its own. Against a solid a point inside is at distance 0, so the distance is
    taken to the faces.

    Parameters
    ----------
    surface : Surface
    shape : build123d Shape, TopoDS_Shape or BrepBuild
    grid : (int, int)

    Returns
    -------
    us : (n,) ndarray, vs : (m,) ndarray, distances : (n, m) ndarray (NaN where the query failed)
    """
    from OCP.BRep import BRep_Builder
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopoDS import TopoDS_Compound

    grid = _samples_arg(tuple(grid))
    shape = getattr(shape, "shape", shape)
    shape = getattr(shape, "wrapped", shape)
    # Against a solid a point inside is at distance 0; measure to its faces instead.
    faces, builder = TopoDS_Compound(), BRep_Builder()
    builder.MakeCompound(faces)
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        builder.Add(faces, explorer.Current())
        explorer.Next()
    shape = faces
    (u0, u1), (v0, v1) = surface.domain
    us, vs = np.linspace(u0, u1, grid[0]), np.linspace(v0, v1, grid[1])
    pts = surface.grid(us, vs).reshape(-1, 3)
    out = np.full(len(pts), np.nan)
    for i, p in enumerate(pts):  # one kernel query per point: OCP has no batched projection
        vertex = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
        dist = BRepExtrema_DistShapeShape(vertex, shape)
        if dist.IsDone():
            out[i] = dist.Value()
    return us, vs, out.reshape(grid)
