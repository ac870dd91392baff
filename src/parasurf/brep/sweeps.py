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

from ..analytic import curves as analytic_curves
from ..analytic.base import TransformedCurve
from ..analytic.surfaces.sweep import PathSweep, Sweep
from ..errors import KernelError
from ..kernel import convert, guard, topo
from . import curves, fit, make
from .registry import Built, Request, closes, construction, identity_param

__all__: list[str] = []


def _is_linear_span(curve) -> bool:
    if isinstance(curve, analytic_curves.Line | analytic_curves.Polyline):
        return True
    if isinstance(curve, TransformedCurve):
        return _is_linear_span(curve.base)
    spl = curves.polynomial_spline(curve)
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


@closes.register
def _(surface: Sweep, size: float) -> tuple[bool, str]:
    """A sweep of a closed planar profile whose end sections are planar closes into a solid with caps."""
    prof = surface.profile
    if profile_closed(prof, size):
        lo, hi = prof.domain
        t = np.linspace(lo, hi, 65)
        s0, s1 = surface.domain[1]
        ends = surface.grid(t, np.array([s0, s1]))
        if planar(ends[:, 0], size) and planar(ends[:, 1], size):
            return True, ""
    return False, "the swept profile is not closed (or its end sections are not planar)"


def _path(surface):
    """The path of a path sweep, else None."""
    return surface.path if isinstance(surface, PathSweep) else None


def check_path(surface, size):
    """Refuse a path of zero length and an empty sweep range, before the kernel."""
    path = _path(surface)
    if path is not None:
        p = path.evaluate(np.linspace(*path.domain, 65))
        length = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
        if not length > 1e-12 * max(size, float(np.max(np.abs(p))) or 1.0):
            raise ValueError(f"path: the sweep path has zero length (it stays at {p[0].tolist()})")
    (s0, s1) = surface.domain[1]
    if not s1 > s0:
        raise ValueError(f"s_range: expected a sweep range of positive length, got ({s0}, {s1})")


def translation(surface, make_solid: bool) -> Built:
    """The prism of the exact profile edges along the sweep's vector: exact."""
    vec = np.asarray(surface.vector, dtype=np.float64)
    edges = []
    for p in curves.pieces(surface.profile):
        if p.kind == "bezier":
            # the same curve as a B-spline (identical poles): BRepAlgoAPI_Check aborts on a
            # prism of a Geom_BezierCurve edge, not on the B-spline one
            spl = curves.polynomial_spline(surface.profile)
            edges.append(make.edge(spl.geom(), p.u0, p.u1))
        else:
            edges.append(p.edge())
    if make_solid:
        base = make.planar_face(make.wire(edges))
    else:
        base = edges[0] if len(edges) == 1 else make.wire(edges)
    with guard.kernel("BRepPrimAPI_MakePrism"):
        shape = guard.done(BRepPrimAPI_MakePrism(base, convert.vec(vec), True), "BRepPrimAPI_MakePrism")
    if make_solid:
        sol = topo.first(shape, "solid")
        if sol is None:
            raise KernelError("BRepPrimAPI_MakePrism", "extruding the closed profile gave no solid")
        shape = sol
    return Built(shape, True, 0.0, "sweep-translation", None)


def _caps(geoms: list, bv: np.ndarray) -> list:
    """The planar faces bounded by the sections s = bv[0] and s = bv[-1] of the fitted patches
    ``geoms`` [(i, j, Geom_BSplineSurface)]."""
    caps = []
    for v, js in ((bv[0], 0), (bv[-1], len(bv) - 2)):
        edges = []
        for _, j, g in geoms:
            if j == js:
                with guard.kernel("Geom_BSplineSurface.VIso"):
                    iso = g.VIso(float(v))
                edges.append(make.edge(iso))
        w = make.wire(edges)
        with guard.kernel("BRepBuilderAPI_MakeFace (cap)"):
            caps.append(guard.done(BRepBuilderAPI_MakeFace(w, True), "BRepBuilderAPI_MakeFace (cap)"))
    return caps


def fitted(surface, make_solid: bool, size: float, tol: float) -> Built:
    """Fitted B-spline patches, one per smooth span of the profile and of the path (module docstring)."""
    prof = surface.profile
    (t0, t1), (s0, s1) = surface.domain
    inner_t, inner_s = surface.breakpoints()
    bu = np.unique(np.r_[t0, t1, inner_t].astype(np.float64))
    bv = np.unique(np.r_[s0, s1, inner_s].astype(np.float64))
    lin = _is_linear_span(prof)
    if len(bu) == 2 and profile_closed(prof, size):
        # a single patch closing on itself has two coincident boundary edges, which the Boolean
        # checks read as self-interference; two patches sewn along both joins do not
        bu = np.array([bu[0], 0.5 * (bu[0] + bu[1]), bu[1]])
    faces, geoms, devs, counts = [], [], [], []
    for i in range(len(bu) - 1):
        for j in range(len(bv) - 1):
            f = fit.fit_patch(surface, (bu[i], bu[i + 1]), (bv[j], bv[j + 1]),
                              degree_u=1 if lin else 3, degree_v=3, tol=tol)
            geoms.append((i, j, f.geom))
            faces.append(make.face_from_surface(f.geom, 1e-7))
            devs.append(f.deviation)
            counts.append(f.samples)
    kind = {"helical": "sweep-helical", "path": "sweep-path"}.get(surface.kind, "sweep")
    frame = surface.frame if isinstance(surface, PathSweep) else None
    note = (f"{kind}{' (frame ' + frame + ')' if frame else ''}: B-spline interpolation of the analytic "
            f"surface at its own (t, s), {len(faces)} patch(es), samples {counts[0][0]} x {counts[0][1]} "
            f"(first patch), max parametric deviation {max(devs):.3g} <= tolerance {tol:.3g}")
    notes = [note]
    if len(faces) == 1 and not make_solid:
        return Built(faces[0], False, float(tol), kind, identity_param, notes)
    if make_solid:
        faces += _caps(geoms, bv)
        notes.append("closed profile: capped with the planar end sections into a solid")
    shell = make.sew(faces, max(10 * tol, 1e-7 * size))
    if make_solid:
        return Built(make.solid_from_shell(shell), False, float(tol), kind, None, notes)
    return Built(shell, False, float(tol), kind, None, notes)


@construction(Sweep)
def build(surface, request: Request, make_solid: bool) -> Built:
    """A prism for a translation sweep, else fitted patches (module docstring)."""
    check_path(surface, request.size)
    if surface.kind == "translation":
        return translation(surface, make_solid)
    return fitted(surface, make_solid, request.size, request.tolerance)
