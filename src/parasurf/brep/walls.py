"""Thickened sheets: both sides of the wall from the analytic offset Q + tau n, the rims, one solid.

The material of ``thickness`` t occupies the offsets Q + tau n, n = Q_u x Q_v / |Q_u x Q_v|
(Eq. 6-13), tau in [0, t] ("outside"), [-t, 0] ("inside") or [-t/2, t/2] ("both"), as in
:func:`parasurf.analytic.solids.solid_measures`, whose Steiner figures the solid must match.
Its boundary: the two sheets tau0 and tau1, and along every open edge of the domain the rim
strip Q(s) + tau n(s) -- ruled, its rulings the straight normal segments. Per surface kind:

* revolutions of a profile in a plane through the axis: the offsets are revolutions of the
  offset profiles P + tau nu in that plane (nu the profile's in-plane normal, the surface
  normal at phi = 0), so the wall is the planar region between them (closed by the normal
  segments at the profile's ends) revolved: exact where the offset profiles are (a line's
  offset is a line, a circle's the concentric circle: cylinders, cones, planes, spheres,
  tori), the rest a cubic B-spline fitted to the offset profile per smooth span;
* sweeps whose offset is the sweep of an offset profile (rotation-minimizing and translation
  sweeps of profiles in their normal plane): both sheets swept together with one fit of all
  pole curves (:mod:`.sweeps`), exact across the profile where its offset is a line or circle;
* anything else: the sheet itself where its builder knows it exactly (B-spline and Bézier
  patches, lofts), the offsets interpolating B-splines fitted to Q + tau n per smooth patch,
  refined where their measured error (and normal angle) is, and the rims ruled exactly between
  the two sheets' edge curves.

Every fit aims at ``Request.target(t / 2)``: a side within e moves the volume by at most
area x e, so the volume stays within ``VOLUME_FIT`` of Steiner's. A surface that closes
(sphere, torus) has no rims: its two sheets bound a hollow solid.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeSolid
from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
from OCP.Geom import Geom_Circle
from OCP.ShapeFix import ShapeFix_Face
from OCP.TopoDS import TopoDS

from ..analytic.solids import SIDES
from ..analytic.surfaces.revolution import Revolution
from ..analytic.surfaces.sweep import Sweep
from ..errors import KernelError
from ..kernel import convert, guard, topo
from . import curves, fit, make, profiles, revolve, sheet, sweeps
from .registry import Request, Target

__all__ = ["Wall", "offsets", "wall"]


def offsets(thickness: float, side: str) -> tuple[float, float]:
    """[tau0, tau1] along the unit normal; a negative thickness takes the other side."""
    lo, hi = SIDES[side]
    a, b = lo * thickness, hi * thickness
    return (min(a, b) + 0.0, max(a, b) + 0.0)


@dataclass
class Wall:
    """A thickened sheet: the solid, whether every face is the exact offset, the tolerance its fits
    were held to, their largest measured deviation, the time they took and what was decided."""

    shape: Any
    exact: bool
    tolerance: float
    deviation: float = 0.0
    seconds: float = 0.0
    notes: list = field(default_factory=list)


def unit_normals(d) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals n = N / |N|, N = Q_u x Q_v, and |N| from ``Derivatives`` (any shape)."""
    big = np.cross(d.Qu, d.Qv)
    length = np.linalg.norm(big, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(length > 0, big / np.where(length > 0, length, 1.0), np.nan), length[..., 0]


class OffsetPoints:
    """The offset sheet Q + tau n of an analytic surface on tensor grids (numpy).

    At a degenerate point (a pole, where Q_u x Q_v = 0) n is the limit of the normals just
    inside the domain: taken 1e-7 of the parameter range towards the middle.
    """

    def __init__(self, surface, tau: float):
        self.surface, self.tau = surface, float(tau)

    def normals(self, us, vs) -> np.ndarray:
        n, length = unit_normals(self.surface.grid_derivatives(us, vs))
        bad = ~(length > 1e-12 * max(float(np.nanmax(length)), 1e-300))
        if bad.any():
            (u0, u1), (v0, v1) = self.surface.domain
            uu, vv = np.meshgrid(us, vs, indexing="ij")
            nu = uu[bad] + 1e-7 * (0.5 * (u0 + u1) - uu[bad])
            nv = vv[bad] + 1e-7 * (0.5 * (v0 + v1) - vv[bad])
            n[bad] = unit_normals(self.surface.derivatives(nu, nv))[0]
        return n

    def __call__(self, us, vs) -> np.ndarray:
        return self.surface.grid(us, vs) + self.tau * self.normals(us, vs)


def wall_target(request: Request, taus) -> Target:
    """What the fits of a wall of thickness tau1 - tau0 are held to (see the module docstring)."""
    return request.target(0.5 * (taus[1] - taus[0]))


# -- open sides of the domain and assembling two sheets ------------------------------------------
def open_sides(surface) -> list[tuple[int, int]]:
    """The sides (fixed, end) of the domain that are open boundaries: fixed 0 is u = u0 / u1, 1 is
    v = v0 / v1; a side glued to its opposite (a seam, either way round) or collapsed to a point
    (a pole) is not. Decided on 129 samples per side against 1e-9 of the extent."""
    (u0, u1), (v0, v1) = surface.domain
    q = surface.grid(np.linspace(u0, u1, 129), np.linspace(v0, v1, 129))
    tol = 1e-9 * max(surface.extent(), 1e-300)
    sides = []
    for fixed, (e0, e1) in ((0, (q[0], q[-1])), (1, (q[:, 0], q[:, -1]))):
        if np.max(np.linalg.norm(e0 - e1, axis=-1)) <= tol or np.max(np.linalg.norm(e0 - e1[::-1], axis=-1)) <= tol:
            continue
        for end, e in ((0, e0), (1, e1)):
            if np.max(np.linalg.norm(e - e.mean(axis=0), axis=-1)) > tol:
                sides.append((fixed, end))
    return sides


@dataclass(frozen=True)
class Sheets:
    """The two sheets of a wall as grids of patches ``grids[k][i][j]`` (i along u, j along v), and
    the analytic surface and offsets they stand for (a rim that cannot be ruled exactly is fitted)."""

    surface: Any
    taus: tuple
    grids: tuple

    def side(self, k: int, fixed: int, end: int) -> list:
        """The patches of sheet k on one side of the domain (fixed 0: u = u0 / u1, 1: v = v0 / v1)."""
        grid = self.grids[k]
        if fixed == 0:
            return list(grid[0 if end == 0 else -1])
        return [row[0 if end == 0 else -1] for row in grid]

    def fitted_rim(self, fixed: int, end: int, patch: sheet.Patch, tol: float):
        """The rim strip Q + tau n along one patch's side, fitted in its running parameter (degree 1 across)."""
        lo, hi = patch.v if fixed == 0 else patch.u
        at = (patch.u if fixed == 0 else patch.v)[end]
        sides = [OffsetPoints(self.surface, tau) for tau in self.taus]

        def family(x):
            pts = [o(np.array([at]), x)[0] if fixed == 0 else o(x, np.array([at]))[:, 0] for o in sides]
            return np.stack(pts, axis=1), None
        done = fit.fit_curves(family, float(lo), float(hi), tol=tol)
        spl = [curves.Spline(np.asarray(done.coefficients[:, k]), None, done.knots, done.degree) for k in (0, 1)]
        return sheet.ruled_between(spl[0].geom(), spl[1].geom())


def rims(sheets: Sheets, sides: list, tol: float) -> list:
    """The rim faces along the open ``sides``: ruled exactly between the two sheets' edge curves
    (fitted to the analytic strip where their weights differ: a NURBS sheet beside a fitted one)."""
    faces = []
    for fixed, end in sides:
        for a, b in zip(sheets.side(0, fixed, end), sheets.side(1, fixed, end)):
            try:
                g = sheet.ruled_between(a.iso(fixed, end), b.iso(fixed, end))
            except sheet.DifferentWeights:
                g = sheets.fitted_rim(fixed, end, a, tol)
            faces.append(make.face_from_surface(g, 1e-7))
    return faces


def _hollow(shells: list):
    """Two closed shells as the outer and inner boundary of one solid (the larger volume outside)."""
    solids = [make.solid_from_shell(s) for s in shells]
    outer, inner = sorted(solids, key=guard.volume, reverse=True)
    with guard.kernel("BRepBuilderAPI_MakeSolid (hollow)"):
        ms = BRepBuilderAPI_MakeSolid(topo.first(outer, "shell"))
        ms.Add(TopoDS.Shell_s(topo.first(inner, "shell").Reversed()))
        return guard.done(ms, "BRepBuilderAPI_MakeSolid (hollow)")


def assemble(sheets: Sheets, sides: list, sew_tol: float):
    """The solid bounded by two sheets (grids of patches) and the rims along the open sides."""
    faces = [[p.face() for row in grid for p in row] for grid in sheets.grids]
    if not sides:
        return _hollow([make.sew(f, sew_tol) for f in faces])
    shell = make.sew(faces[0] + faces[1] + rims(sheets, sides, 0.1 * sew_tol), sew_tol)
    if topo.free_edge_count(shell):
        raise KernelError("thicken", f"the sheets and rims do not close ({topo.free_edge_count(shell)} free edges)")
    return make.solid_from_shell(shell)


# -- the general case ------------------------------------------------------------------------------------
def layout(surface, size: float) -> tuple[np.ndarray, np.ndarray]:
    """The patch rectangles: the domain cut at its breakpoints, a closed direction at least in two."""
    (u0, u1), (v0, v1) = surface.domain
    bu, bv = surface.breakpoints()
    us = np.unique(np.r_[u0, u1, bu].astype(np.float64))
    vs = np.unique(np.r_[v0, v1, bv].astype(np.float64))
    q = surface.grid(np.linspace(u0, u1, 65), np.linspace(v0, v1, 65))
    tol = 1e-9 * size
    if len(us) == 2 and np.max(np.linalg.norm(q[0] - q[-1], axis=-1)) <= tol:
        us = np.array([u0, 0.5 * (u0 + u1), u1])
    if len(vs) == 2 and np.max(np.linalg.norm(q[:, 0] - q[:, -1], axis=-1)) <= tol:
        vs = np.array([v0, 0.5 * (v0 + v1), v1])
    return us, vs


def _known(patches, u, v, tol: float):
    """The builder's identity patch (exact, or fitted within ``tol``) holding the rectangle u x v, or None."""
    for p in patches or ():
        if p.identity and p.deviation <= tol and p.u[0] <= u[0] + 1e-12 and u[1] <= p.u[1] + 1e-12 \
                and p.v[0] <= v[0] + 1e-12 and v[1] <= p.v[1] + 1e-12:
            return sheet.Patch(u, v, p.geom, exact=p.exact, deviation=p.deviation, angle=p.angle)
    return None


def _fitted_sheet(surface, tau, us, vs, target: Target, known=None) -> tuple[list, list]:
    """A sheet as a grid of patches: the builder's exact ones at tau = 0 where it has them, else fits."""
    points = OffsetPoints(surface, tau)
    tol = target.distance
    grid, fits = [], []
    for i in range(len(us) - 1):
        row = []
        for j in range(len(vs) - 1):
            u, v = (float(us[i]), float(us[i + 1])), (float(vs[j]), float(vs[j + 1]))
            found = _known(known, u, v, tol) if tau == 0 else None
            if found is None:
                done = fit.fit_grid(points, u, v, tol=tol, normals=points.normals, angle_tol=target.angle,
                                    mean_tol=target.mean)
                fits.append(done)
                found = sheet.Patch(u, v, done.geom, exact=False, deviation=done.deviation, angle=done.angle)
            row.append(found)
        grid.append(row)
    return grid, fits


def general_wall(surface, taus, request: Request, known=None) -> Wall:
    """Both sheets as patches (exact where the builder knows the sheet, else fitted), rims ruled between."""
    target = wall_target(request, taus)
    us, vs = layout(surface, request.size)
    sheets, fits = [], []
    for tau in taus:
        grid, done = _fitted_sheet(surface, tau, us, vs, target, known)
        sheets.append(grid)
        fits += done
    patches = [p for grid in sheets for row in grid for p in row]
    deviation = max(p.deviation for p in patches)
    tol = request.record(target, deviation, max(p.angle for p in patches))
    seconds = sum(f.seconds for f in fits)
    shape = assemble(Sheets(surface, taus, tuple(sheets)), open_sides(surface), max(10 * tol, 1e-9 * request.size))
    mean = max((f.mean for f in fits), default=0.0)
    notes = [f"{len(fits)} offset face(s) fitted as B-spline surfaces to Q + tau n within {target.distance:.3g} "
             f"(measured deviation {deviation:.3g}, mean signed deviation {mean:.3g} <= {target.mean:.3g}, normals "
             f"within {target.angle:.3g} rad, {seconds:.2f} s; tolerance {tol:.3g}); rims ruled between the sheets' "
             "edges"]
    exact = all(p.exact for p in patches)
    return Wall(shape, exact, 0.0 if exact else tol, deviation, seconds, notes)


@functools.singledispatch
def wall(surface, taus, request: Request, known=None) -> Wall:
    """The thickened solid of ``surface`` over the offsets ``taus``; a registry by surface class.

    ``known`` are the patches the surface's own builder made (:class:`~.sheet.Patch`), reused as
    the sheet tau = 0 where exact.
    """
    return general_wall(surface, taus, request, known)


# -- revolutions: the meridian region revolved --------------------------------------------------------------
@dataclass(frozen=True)
class _Meridian:
    """The profile's plane: its normal m (= axis x radial) and the in-plane unit normal nu(t) = P' x m / |P'|."""

    profile: Any
    m: np.ndarray

    def offset(self, tau: float):
        """t -> (P + tau nu, its t-derivative), each (len(t), 3)."""
        def f(t):
            t = np.asarray(t, dtype=np.float64)
            p, d1, d2 = self.profile.evaluate(t), self.profile.derivative(t, 1), self.profile.derivative(t, 2)
            speed = np.linalg.norm(d1, axis=-1, keepdims=True)
            nu = np.cross(d1, self.m) / speed
            dnu = np.cross(d2, self.m) / speed - nu * (np.einsum("ij,ij->i", d1, d2)[:, None] / speed ** 2)
            return p + tau * nu, d1 + tau * dnu
        return f


def _circle_offset(piece, target, tol: float):
    """The concentric circle through the offset of a circular piece (same kernel range), or None."""
    if not isinstance(piece.geom, Geom_Circle):
        return None
    centre = convert.xyz(piece.geom.Location())
    t = np.linspace(piece.t0, piece.t1, 17)
    radius = np.linalg.norm(target(t)[0] - centre, axis=-1)
    if np.ptp(radius) > tol or not radius[0] > tol:
        return None
    with guard.kernel("Geom_Circle (offset)"):
        g = Geom_Circle(piece.geom.Circ())
        g.SetRadius(float(radius.mean()))
    return make.edge(g, piece.u0, piece.u1), 0.0


def _offset_edges(pcs: list, profile, target, tol: float, angle: float) -> tuple[list, list]:
    """Edges of the offset profile: exact for lines and circles, else fitted per smooth span (its tangent
    within ``angle``; the fits' turn is then their slope error over the profile's smallest speed)."""
    edges, fits = [], []
    for p in pcs:
        if p.kind == "line":
            ends = target(np.array([p.t0, p.t1]))[0]
            edges.append(curves.line_piece(ends[0], ends[1], 0.0, 1.0).edge())
            continue
        exact = _circle_offset(p, target, tol)
        if exact is not None:
            edges.append(exact[0])
            continue
        cuts = np.unique(np.r_[p.t0, p.t1, [b for b in profile.breakpoints() if p.t0 < b < p.t1]])
        for a, b in zip(cuts[:-1], cuts[1:]):
            speed = float(np.min(np.linalg.norm(target(np.linspace(a, b, 17))[1], axis=-1)))
            done = fit.fit_curves(target, float(a), float(b), tol=tol, slope_tol=angle * speed)
            fits.append((done, done.slope_deviation / max(speed, 1e-300)))
            spl = curves.Spline(np.asarray(done.coefficients), None, done.knots, done.degree)  # U = t
            edges.append(make.edge(spl.geom()))
    return edges, fits


def _region(sides: list, closed: bool, ends: tuple):
    """The planar face between the two offset profiles (their edge lists), closed by the normal
    segments at the ends, or the face with a hole between two closed offset profiles."""
    if not closed:
        a, b = ends
        edges = sides[0] + [curves.line_piece(a[1], b[1], 0.0, 1.0).edge()] + sides[1][::-1] \
            + [curves.line_piece(b[0], a[0], 0.0, 1.0).edge()]
        return make.planar_face(make.wire(edges))
    wires = [make.wire(e) for e in sides]
    faces = [make.planar_face(w) for w in wires]
    outer = int(np.argmax([topo.bbox_diagonal(f, optimal=False) for f in faces]))
    with guard.kernel("BRepBuilderAPI_MakeFace (annulus)"):
        mk = BRepBuilderAPI_MakeFace(TopoDS.Face_s(faces[outer]))
        mk.Add(TopoDS.Wire_s(wires[1 - outer].Reversed()))
        fix = ShapeFix_Face(TopoDS.Face_s(guard.done(mk, "BRepBuilderAPI_MakeFace (annulus)")))
        fix.FixOrientation()
        fix.Perform()
        return fix.Face()


@wall.register
def _(surface: Revolution, taus, request: Request, known=None) -> Wall:
    """The region between the offset profiles revolved (module docstring); skew profiles: the general case."""
    an = revolve.check(surface, False, [])
    if not an.coplanar or an.crosses:
        return general_wall(surface, taus, request, known)
    target = wall_target(request, taus)
    tol = target.tight
    assert tol is not None  # set by Target.__post_init__
    meridian = _Meridian(surface.profile, np.cross(an.n, an.e1))
    pcs = curves.split(curves.pieces(surface.profile), profiles.c1_breaks(surface.profile))
    lo, hi = surface.profile.domain
    sides, fits, ends = [], [], []
    for tau in taus:
        offset = meridian.offset(tau)
        edges, done = ([p.edge() for p in pcs], []) if tau == 0 else \
            _offset_edges(pcs, surface.profile, offset, tol, target.angle)
        sides.append(edges)
        fits += done
        ends.append(offset(np.array([lo, hi]))[0])
    face = _region(sides, an.closed, tuple(ends))
    with guard.kernel("BRepPrimAPI_MakeRevol (wall)"):
        shape = guard.done(BRepPrimAPI_MakeRevol(face, convert.ax1(an.a0, an.n), float(surface.angle), True),
                           "BRepPrimAPI_MakeRevol (wall)")
    solid = topo.first(shape, "solid")
    if solid is None:
        raise KernelError("BRepPrimAPI_MakeRevol (wall)", "revolving the wall's meridian region gave no solid")
    deviation, seconds = max((f.deviation for f, _ in fits), default=0.0), sum(f.seconds for f, _ in fits)
    recorded = request.record(target, deviation, max((turn for _, turn in fits), default=0.0))
    how = (f"{len(fits)} span(s) fitted within {tol:.3g} (measured {deviation:.3g}, {seconds:.2f} s; tolerance "
           f"{recorded:.3g})" if fits else "exact (lines and circles: offsets are elementary surfaces)")
    notes = [f"wall: the meridian region between the offset profiles P + tau nu, tau in [{taus[0]:g}, {taus[1]:g}], "
             f"revolved; offset profiles {how}"]
    return Wall(solid, not fits, recorded if fits else 0.0, deviation, seconds, notes)


# -- sweeps whose offsets are sweeps of offset profiles ------------------------------------------------------
def _offset_profile(surface, tau: float, size: float):
    """t -> (P_tau(t), d/dt) with Q + tau n = [P_tau 1][T(s)] for every s, or None when no such
    profile exists (checked on 33 x 9 samples: P_tau = (Q + tau n - T_3) T_lin^-1 must not depend on s)."""
    (t0, t1), (s0, s1) = surface.domain
    ss = np.linspace(s0, s1, 9)
    tt = np.linspace(t0, t1, 33)
    mats = surface.transform_at(ss)
    pts = OffsetPoints(surface, tau)(tt, ss)
    back = np.einsum("tsj,sjk->tsk", pts - mats[None, :, 3, :3], np.linalg.inv(mats[:, :3, :3]))
    if np.max(np.linalg.norm(back - back[:, :1], axis=-1)) > 1e-9 * size:
        return None
    lin = np.linalg.inv(mats[0, :3, :3])
    shift = mats[0, 3, :3]

    def f(t):
        t = np.asarray(t, dtype=np.float64)
        d = surface.grid_derivatives(t, np.array([s0]))
        n, length = unit_normals(d)
        big_u = np.cross(d.Quu, d.Qv) + np.cross(d.Qu, d.Quv)
        dn = (big_u - n * np.einsum("...i,...i->...", n, big_u)[..., None]) / length[..., None]
        q = surface.grid(t, np.array([s0]))
        return ((q + tau * n - shift) @ lin)[:, 0], ((d.Qu + tau * dn) @ lin)[:, 0]
    return f


def _offset_pieces(surface, pieces: list[profiles.ProfilePiece], tau: float, request: Request, target: Target):
    """The sheet tau's profile pieces (moved exactly, else fitted where U is t), or None; with the fits
    as (CurveFit, the turn of its tangent: slope error over the offset profile's smallest speed)."""
    if tau == 0:
        return list(pieces), []
    offset = _offset_profile(surface, tau, request.size)
    if offset is None:
        return None
    out, fits = [], []
    for p in pieces:
        moved = profiles.moved_piece(p, offset, surface.profile, 1e-10 * request.size)
        if moved is None:
            if not p.identity:
                return None
            speed = float(np.min(np.linalg.norm(offset(np.linspace(*p.t, 17))[1], axis=-1)))
            assert target.tight is not None  # set by Target.__post_init__
            moved, done = profiles.fitted_piece(p, offset, target.tight, target.angle * speed)
            fits.append((done, done.slope_deviation / max(speed, 1e-300)))
        out.append(moved)
    return out, fits


@wall.register
def _(surface: Sweep, taus, request: Request, known=None) -> Wall:
    """Both sheets swept with one pole-curve fit when the offsets are sweeps of offset profiles."""
    target = wall_target(request, taus)
    pieces = profiles.spline_pieces(surface.profile, request.size)
    found = None if pieces is None else [_offset_pieces(surface, pieces, tau, request, target) for tau in taus]
    if found is None or any(f is None for f in found):
        return general_wall(surface, taus, request, known)
    sides_pieces = [f[0] for f in found]
    splines, index = sweeps.spline_indices(sides_pieces[0] + sides_pieces[1])
    swept = sweeps.sweep_splines(surface, splines, request, target)
    spans = swept.spans
    grids = [[[sheet.Patch(p.t, (float(spans[j]), float(spans[j + 1])), swept.geoms[j][index[id(p.spline)]],
                           identity=False, exact=False,
                           bounds=(p.u[0], p.u[1], float(spans[j]), float(spans[j + 1])))
               for j in range(len(spans) - 1)] for p in side] for side in sides_pieces]
    fits = [f for side in found for f in side[1]]
    # a fitted offset profile is swept exactly: its error adds to the pole curves' (a rigid frame keeps lengths)
    deviation = swept.deviation + max((f.deviation for f, _ in fits), default=0.0)
    tol = request.record(target, deviation, swept.angle + max((turn for _, turn in fits), default=0.0))
    shape = assemble(Sheets(surface, taus, tuple(grids)), open_sides(surface), max(10 * tol, 1e-9 * request.size))
    seconds = swept.seconds + sum(f.seconds for f, _ in fits)
    notes = [f"wall: both sheets swept as offset profiles (tau in [{taus[0]:g}, {taus[1]:g}]; {len(fits)} offset "
             f"piece(s) fitted, the rest exact), pole curves fitted within {target.tight:.3g} (measured "
             f"{deviation:.3g}), {seconds:.2f} s; tolerance {tol:.3g}; rims ruled between the sheets' edges"]
    return Wall(shape, False, tol, deviation, seconds, notes)
