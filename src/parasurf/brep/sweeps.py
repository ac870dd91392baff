"""Sweep surfaces (Eq. 6-14 to 6-16, Ex. 6-4 to 6-6) as B-rep.

* Translation sweeps are prisms of the exact profile edges (``BRepPrimAPI_MakePrism``): exact.
* Helical, path (Ex. 6-6; frames "tangent", "frenet", "rmf") and general sweeps: the kernel's
  pipe sweeps carry the profile with their own frame laws (corrected Frenet, fixed binormal,
  discrete trihedron) and re-approximate the result, so their (t, s) -> point map is not the
  analytic one. They are built instead as B-spline patches interpolating the analytic
  surface at its own parameters (:mod:`.fit`), one patch per smooth span of the profile
  (degree 1 across straight spans, where the sweep of a segment is exactly linear in t, since
  [P(t) 1][T(s)] is affine in P) and of the path; the verified parametric deviation bound is
  the recorded tolerance and ``exact`` is False.

A closed profile closes the swept tube into a Solid with planar caps (the profile's images at
the two ends of the sweep).
"""
from __future__ import annotations

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
from OCP.TopAbs import TopAbs_SOLID

from ..analytic import curves as C
from ..analytic.base import TransformedCurve
from ..errors import KernelError
from ..kernel import guard as K
from . import curves as KC
from . import fit as F
from .revolve import breakpoints
from .surfaces import Built, identity_param

__all__: list[str] = []


def _is_linear_span(curve) -> bool:
    if isinstance(curve, (C.Line, C.Polyline)):
        return True
    if isinstance(curve, TransformedCurve):
        return _is_linear_span(curve.base)
    spl = KC.polynomial_spline(curve)
    return spl is not None and spl.degree == 1 and spl.weights is None


def profile_closed(profile, size) -> bool:
    lo, hi = profile.domain
    e = profile.evaluate(np.array([lo, hi]))
    return bool(np.linalg.norm(e[1] - e[0]) <= 1e-9 * size)


def planar(points, size) -> bool:
    p = np.asarray(points) - np.mean(points, axis=0)
    if len(p) < 3:
        return True
    sv = np.linalg.svd(p, compute_uv=False)
    return bool(sv[-1] / np.sqrt(len(p)) <= 1e-9 * size)


def closes(surface, size) -> bool:
    """A sweep of a closed planar profile whose end sections are planar closes into a solid with caps."""
    prof = surface.profile
    if not profile_closed(prof, size):
        return False
    lo, hi = prof.domain
    t = np.linspace(lo, hi, 65)
    s0, s1 = surface.domain[1]
    ends = surface.grid(t, np.array([s0, s1]))
    return planar(ends[:, 0], size) and planar(ends[:, 1], size)


def check_path(surface, size):
    path = getattr(surface, "path", None)
    if path is not None:
        p = path.evaluate(np.linspace(*path.domain, 65))
        length = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
        if not length > 1e-12 * max(size, float(np.max(np.abs(p))) or 1.0):
            raise ValueError(f"path: the sweep path has zero length (it stays at {p[0].tolist()})")
    (s0, s1) = surface.domain[1]
    if not s1 > s0:
        raise ValueError(f"s_range: expected a sweep range of positive length, got ({s0}, {s1})")


def translation(surface, make_solid: bool, size: float) -> Built:
    vec = np.asarray(surface.vector, dtype=np.float64)
    edges = []
    for p in KC.pieces(surface.profile):
        if p.kind == "bezier":
            # the same curve as a B-spline (identical poles): BRepAlgoAPI_Check aborts on a
            # prism of a Geom_BezierCurve edge, not on the B-spline one
            spl = KC.polynomial_spline(surface.profile)
            edges.append(K.edge(spl.geom(), p.u0, p.u1))
        else:
            edges.append(p.edge())
    if make_solid:
        base = K.planar_face(K.wire(edges))
    else:
        base = edges[0] if len(edges) == 1 else K.wire(edges)
    with K.kernel("BRepPrimAPI_MakePrism"):
        shape = K.done(BRepPrimAPI_MakePrism(base, K.vec(vec), True), "BRepPrimAPI_MakePrism")
    if make_solid:
        sol = K.first(shape, TopAbs_SOLID)
        if sol is None:
            raise KernelError("BRepPrimAPI_MakePrism", "extruding the closed profile gave no solid")
        shape = sol
    return Built(shape, True, 0.0, "sweep-translation", None, size=size)


def fitted(surface, make_solid: bool, size: float, tol: float) -> Built:
    prof = surface.profile
    bu = breakpoints(prof)
    path = getattr(surface, "path", None)
    bv = breakpoints(path) if path is not None else np.asarray(surface.domain[1], dtype=np.float64)
    lin = _is_linear_span(prof)
    if len(bu) == 2 and profile_closed(prof, size):
        # a single patch closing on itself has two coincident boundary edges, which the Boolean
        # checks read as self-interference; two patches sewn along both joins do not
        bu = np.array([bu[0], 0.5 * (bu[0] + bu[1]), bu[1]])
    faces, geoms, devs, counts = [], [], [], []
    for i in range(len(bu) - 1):
        for j in range(len(bv) - 1):
            f = F.fit_patch(surface, (bu[i], bu[i + 1]), (bv[j], bv[j + 1]),
                            degree_u=1 if lin else 3, degree_v=3, tol=tol)
            geoms.append((i, j, f.geom))
            faces.append(K.face_from_surface(f.geom, 1e-7))
            devs.append(f.deviation)
            counts.append(f.samples)
    kind = {"helical": "sweep-helical", "path": "sweep-path"}.get(getattr(surface, "kind", ""), "sweep")
    frame = getattr(surface, "frame", None)
    note = (f"{kind}{' (frame ' + frame + ')' if frame else ''}: B-spline interpolation of the analytic "
            f"surface at its own (t, s), {len(faces)} patch(es), samples {counts[0][0]} x {counts[0][1]} "
            f"(first patch), max parametric deviation {max(devs):.3g} <= tolerance {tol:.3g}")
    notes = [note]
    if len(faces) == 1 and not make_solid:
        return Built(faces[0], False, float(tol), kind, identity_param, notes, size=size)
    if make_solid:
        s0, s1 = bv[0], bv[-1]
        for v, js in ((s0, 0), (s1, len(bv) - 2)):
            edges = []
            for i, j, g in geoms:
                if j == js:
                    with K.kernel("Geom_BSplineSurface.VIso"):
                        iso = g.VIso(float(v))
                    edges.append(K.edge(iso))
            w = K.wire(edges)
            with K.kernel("BRepBuilderAPI_MakeFace (cap)"):
                cap = K.done(BRepBuilderAPI_MakeFace(w, True), "BRepBuilderAPI_MakeFace (cap)")
            faces.append(cap)
        notes.append("closed profile: capped with the planar end sections into a solid")
    shell = K.sew(faces, max(10 * tol, 1e-7 * size))
    if make_solid:
        return Built(K.solid_from_shell(shell), False, float(tol), kind, None, notes, size=size)
    return Built(shell, False, float(tol), kind, None, notes, size=size)


def build(surface, make_solid: bool, size: float, tol: float) -> Built:
    check_path(surface, size)
    if getattr(surface, "kind", "") == "translation" and hasattr(surface, "vector"):
        return translation(surface, make_solid, size)
    return fitted(surface, make_solid, size, tol)
