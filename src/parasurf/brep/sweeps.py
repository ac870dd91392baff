"""Sweep surfaces (Eq. 6-14 to 6-16, Ex. 6-4 to 6-6) as B-rep.

* Translation sweeps are prisms of the exact profile edges (``BRepPrimAPI_MakePrism``): exact.
* Helical, path (Ex. 6-6; frames "tangent", "frenet", "rmf") and general sweeps of a profile
  with an exact B-spline form: Q(t, s) = [P(t) 1][T(s)] is affine in P, so with
  P(t) = sum R_i(U) P_i the surface is sum R_i(U) D_i(s), D_i(s) = [P_i 1][T(s)], exactly
  (:mod:`.profiles`). The profile direction stays exact (lines, polygons, circles, ellipses,
  B-splines); only the pole curves D_i are fitted, in s, one knot vector for all, refined
  where their measured error is (:func:`parasurf.brep.fit.fit_curves`). The pole curves are
  read off the analytic surface itself: D_i = sum_k lambda_ik Q(t_k, s) for anchor points
  P(t_k) spanning the profile's plane (the barycentric coordinates of P_i), so any transform
  the analytic layer accepts is carried as it evaluates it. One face per smooth piece of the
  profile and per smooth span of the path (its breakpoints).
* Profiles without an exact form (hyperbolas): interpolating B-spline patches of the analytic
  surface, one per smooth span, refined where their error is.

Why not the kernel's pipe sweeps: ``BRepOffsetAPI_MakePipeShell`` carries the profile with its
own frame law (corrected Frenet, fixed binormal, discrete trihedron) and re-approximates the
result, so its (t, s) -> point map is not the analytic one and its deviation from the text's
frame is unknown until measured.

A closed planar profile closes the swept tube into a Solid with planar caps (the profile's images
at the two ends of the sweep).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
from OCP.Geom import Geom_BSplineSurface

from ..analytic import curves as analytic_curves
from ..analytic.base import TransformedCurve
from ..analytic.surfaces.sweep import PathSweep, Sweep
from ..errors import KernelError
from ..kernel import convert, guard, topo
from . import curves, fit, make, profiles
from .registry import Built, Request, Target, closes, construction, identity_param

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


def section_scale(profile) -> float:
    """Area / perimeter of a closed planar profile (r / 2 for a circle): the volume / area of
    its sweep, which sets the fit tolerance of a capped tube (``Request.target``)."""
    lo, hi = profile.domain
    p = profile.evaluate(np.unique(np.r_[np.linspace(lo, hi, 513), profile.breakpoints()]))
    c = p - p.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    x, y = c @ vt[0], c @ vt[1]
    area = 0.5 * abs(float(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1])))
    return area / max(float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))), 1e-300)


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
            assert spl is not None  # a Bezier piece is made only from the profile's polynomial spline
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


# -- the pole curves D_i(s) = [P_i 1][T(s)] ------------------------------------------------------
def _anchors(surface: Sweep, size: float) -> np.ndarray:
    """Profile parameters t_k whose points are affinely independent and span the profile's affine
    hull (2 for a segment, 3 for a planar curve, 4 otherwise): greedy farthest points."""
    prof = surface.profile
    t = np.unique(np.r_[np.linspace(*prof.domain, 129), prof.breakpoints()])
    p = prof.evaluate(t)
    chosen = [int(np.argmax(np.linalg.norm(p - p.mean(axis=0), axis=-1)))]
    while len(chosen) < 4:
        base = p[chosen]
        if len(chosen) == 1:
            dist = np.linalg.norm(p - base[0], axis=-1)
        else:
            q, _ = np.linalg.qr((base[1:] - base[0]).T)
            rel = p - base[0]
            dist = np.linalg.norm(rel - (rel @ q) @ q.T, axis=-1)
        k = int(np.argmax(dist))
        if not dist[k] > 1e-9 * size:
            break
        chosen.append(k)
    return t[chosen]


def _barycentric(poles: np.ndarray, anchors: np.ndarray, size: float) -> np.ndarray:
    """lambda (n, m) with sum_k lambda_ik [A_k 1] = [P_i 1] for the poles (n, 3) and anchor points (m, 3)."""
    a = np.c_[anchors, np.ones(len(anchors))]
    b = np.c_[poles, np.ones(len(poles))]
    lam, *_ = np.linalg.lstsq(a.T, b.T, rcond=None)
    off = float(np.max(np.abs(lam.T @ a - b)))
    if off > 1e-9 * max(size, 1.0):
        raise KernelError("sweep poles", f"the profile's poles leave the affine hull of its points by {off:.3g}")
    return lam.T


@dataclass(frozen=True)
class PoleCurves:
    """The pole curves of a sweep for the poles of several splines at once (one family to fit).

    ``lam`` (n, m) combines the swept anchor curves Q(t_k, s) (m of them) into the n pole curves.
    """

    surface: Sweep
    anchors: np.ndarray
    lam: np.ndarray

    @classmethod
    def of(cls, surface, splines: list, size: float) -> PoleCurves:
        t = _anchors(surface, size)
        poles = np.concatenate([s.poles for s in splines])
        return cls(surface, t, _barycentric(poles, surface.profile.evaluate(t), size))

    def __call__(self, s: np.ndarray):
        """(values, slopes) of the pole curves at s: each (len(s), n, 3)."""
        d = self.surface.grid_derivatives(self.anchors, s)
        q = self.surface.grid(self.anchors, s)
        return np.einsum("nk,ksj->snj", self.lam, q), np.einsum("nk,ksj->snj", self.lam, d.Qv)

    def speed(self, s0: float, s1: float) -> float:
        """Smallest |dD/ds| over the family on 17 samples: the scale of the sweep direction's tangent."""
        _, slopes = self(np.linspace(s0, s1, 17))
        return float(np.min(np.linalg.norm(slopes, axis=-1)))


def pole_surface(spline: curves.Spline, knots_s: np.ndarray, coef: np.ndarray, degree_s: int):
    """Geom_BSplineSurface sum R_i(U) D~_i(s): the spline in U, the fitted pole curves (n_s, n_i, 3) in V."""
    net = np.swapaxes(coef, 0, 1)
    uk, um = convert.knots_and_mults(spline.knots)
    vk, vm = convert.knots_and_mults(knots_s)
    args = (convert.array1_real(uk), convert.array1_real(vk), convert.array1_int(um), convert.array1_int(vm),
            int(spline.degree), int(degree_s))
    with guard.kernel("Geom_BSplineSurface (sweep)"):
        if spline.weights is None:
            return Geom_BSplineSurface(convert.array2_pnt(net), *args)
        w = np.repeat(np.asarray(spline.weights, dtype=np.float64)[:, None], net.shape[1], axis=1)
        return Geom_BSplineSurface(convert.array2_pnt(net), convert.array2_real(w), *args)


@dataclass
class SweptSheets:
    """Sheets swept through one family fit: ``geoms[span][spline index]``, the s-spans, the fits, and
    the pole curves' smallest speed |dD/ds| (their slope error over it bounds the normal's turn)."""

    splines: list
    spans: np.ndarray
    geoms: list
    fits: list
    speed: float

    @property
    def deviation(self) -> float:
        return max(f.deviation for f in self.fits)

    @property
    def angle(self) -> float:
        """A bound of the normal's turn: the largest slope error of a pole curve over the smallest speed."""
        return max(f.slope_deviation for f in self.fits) / max(self.speed, 1e-300)

    @property
    def seconds(self) -> float:
        return sum(f.seconds for f in self.fits)

    def face(self, spline_index: int, span: int, u: tuple[float, float]):
        g = self.geoms[span][spline_index]
        s0, s1 = self.spans[span], self.spans[span + 1]
        with guard.kernel("BRepBuilderAPI_MakeFace (sweep)"):
            return guard.done(BRepBuilderAPI_MakeFace(g, float(u[0]), float(u[1]), float(s0), float(s1), 1e-7),
                              "BRepBuilderAPI_MakeFace (sweep)")


def sweep_splines(surface, splines: list, request: Request, target: Target) -> SweptSheets:
    """Sweep every spline (several sheets at once) with one fit of all their pole curves per s-span."""
    family = PoleCurves.of(surface, splines, request.size)
    s0, s1 = surface.domain[1]
    spans = np.unique(np.r_[s0, s1, surface.breakpoints()[1]].astype(np.float64))
    tol = target.tight
    assert tol is not None  # set by Target.__post_init__
    speed = family.speed(s0, s1)
    slope_tol = target.angle * speed
    sizes = np.cumsum([0] + [len(s.poles) for s in splines])
    geoms, fits = [], []
    for a, b in zip(spans[:-1], spans[1:]):
        done = fit.fit_curves(family, float(a), float(b), tol=tol, slope_tol=slope_tol, degree=fit.DEGREE)
        fits.append(done)
        geoms.append([pole_surface(spl, done.knots, done.coefficients[:, sizes[i]:sizes[i + 1]], done.degree)
                      for i, spl in enumerate(splines)])
    return SweptSheets(list(splines), spans, geoms, fits, speed)


def _cap(swept: SweptSheets, pieces: list, index: dict, end: int):
    """The planar face bounded by the section s = s0 (end 0) or s1 (end 1) of the swept pieces."""
    span = 0 if end == 0 else len(swept.spans) - 2
    s = float(swept.spans[0 if end == 0 else -1])
    edges = []
    for p in pieces:
        with guard.kernel("Geom_BSplineSurface.VIso"):
            iso = swept.geoms[span][index[id(p.spline)]].VIso(s)
        edges.append(make.edge(iso, p.u[0], p.u[1]))
    return make.planar_face(make.wire(edges))


def spline_indices(pieces: list) -> tuple[list, dict]:
    """The distinct splines of the pieces, in order, and each one's index by id."""
    splines: list = []
    index: dict[int, int] = {}
    for p in pieces:
        if id(p.spline) not in index:
            index[id(p.spline)] = len(splines)
            splines.append(p.spline)
    return splines, index


def exact_profile(surface, pieces: list, make_solid: bool, request: Request, target: Target) -> Built:
    """The sweep of a profile in exact B-spline form: pole curves fitted in s (module docstring)."""
    splines, index = spline_indices(pieces)
    swept = sweep_splines(surface, splines, request, target)
    tol = request.record(target, swept.deviation, swept.angle)
    faces = [swept.face(index[id(p.spline)], j, p.u) for j in range(len(swept.spans) - 1) for p in pieces]
    kind = {"helical": "sweep-helical", "path": "sweep-path"}.get(surface.kind, "sweep")
    frame = f" (frame {surface.frame})" if isinstance(surface, PathSweep) else ""
    notes = [f"{kind}{frame}: the profile exact ({len(pieces)} piece(s) in B-spline form), its pole curves "
             f"[P_i 1][T(s)] fitted in s over {len(swept.spans) - 1} span(s) ({max(f.nodes for f in swept.fits)} "
             f"nodes at most), max deviation {swept.deviation:.3g} <= {target.tight:.3g} (tolerance {tol:.3g}), "
             f"{swept.seconds:.2f} s"]
    single = len(faces) == 1 and pieces[0].identity
    if single and not make_solid:
        return Built(faces[0], False, float(tol), kind, identity_param, notes, fit_seconds=swept.seconds)
    if make_solid:
        faces += [_cap(swept, pieces, index, end) for end in (0, 1)]
        notes.append("closed profile: capped with the planar end sections into a solid")
    shell = make.sew(faces, max(10 * tol, 1e-9 * request.size))
    shape = make.solid_from_shell(shell) if make_solid else shell
    return Built(shape, False, float(tol), kind, None, notes, fit_seconds=swept.seconds)


def fitted_patches(surface, make_solid: bool, request: Request, target: Target) -> Built:
    """Interpolating B-spline patches of the analytic surface, one per smooth span (no exact profile form)."""
    (t0, t1), (s0, s1) = surface.domain
    bu = np.unique(np.r_[t0, t1, profiles.c1_breaks(surface.profile)].astype(np.float64))
    bv = np.unique(np.r_[s0, s1, surface.breakpoints()[1]].astype(np.float64))
    if len(bu) == 2 and profile_closed(surface.profile, request.size):
        bu = np.array([bu[0], 0.5 * (bu[0] + bu[1]), bu[1]])  # a face closing on itself: see :mod:`.profiles`
    lin = _is_linear_span(surface.profile)
    fits = [[fit.fit_patch(surface, (bu[i], bu[i + 1]), (bv[j], bv[j + 1]), degree_u=1 if lin else fit.DEGREE,
                           tol=target.distance, angle_tol=target.angle, mean_tol=target.mean)
             for j in range(len(bv) - 1)]
            for i in range(len(bu) - 1)]
    flat = [f for row in fits for f in row]
    tol = request.record(target, max(f.deviation for f in flat), max(f.angle for f in flat))
    seconds = sum(f.seconds for f in flat)
    kind = {"helical": "sweep-helical", "path": "sweep-path"}.get(surface.kind, "sweep")
    notes = [f"{kind}: B-spline interpolation of the analytic surface at its own (t, s), {len(flat)} patch(es), "
             f"samples {flat[0].samples[0]} x {flat[0].samples[1]} (first patch), max parametric deviation "
             f"{max(f.deviation for f in flat):.3g} <= tolerance {tol:.3g}, {seconds:.2f} s"]
    faces = [make.face_from_surface(f.geom, 1e-7) for f in flat]
    if len(faces) == 1 and not make_solid:
        return Built(faces[0], False, float(tol), kind, identity_param, notes, fit_seconds=seconds)
    if make_solid:
        for j, v in ((0, bv[0]), (-1, bv[-1])):
            with guard.kernel("Geom_BSplineSurface.VIso"):
                edges = [make.edge(row[j].geom.VIso(float(v))) for row in fits]
            faces.append(make.planar_face(make.wire(edges)))
        notes.append("closed profile: capped with the planar end sections into a solid")
    shell = make.sew(faces, max(10 * tol, 1e-9 * request.size))
    return Built(make.solid_from_shell(shell) if make_solid else shell, False, float(tol), kind, None, notes,
                 fit_seconds=seconds)


@construction(Sweep)
def build(surface, request: Request, make_solid: bool) -> Built:
    """A prism for a translation sweep, else the exact profile swept by fitted pole curves (module docstring)."""
    check_path(surface, request.size)
    if surface.kind == "translation":
        return translation(surface, make_solid)
    target = request.target(section_scale(surface.profile) if make_solid else None)
    pieces = profiles.spline_pieces(surface.profile, request.size)
    if pieces is None:
        return fitted_patches(surface, make_solid, request, target)
    return exact_profile(surface, pieces, make_solid, request, target)
