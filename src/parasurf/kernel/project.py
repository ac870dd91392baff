"""Foot points on B-rep faces, vectorized in numpy, and the kernel's nearest-face normal.

:func:`project` finds the parameters (U, V) of the foot points of many points on one face read
by :func:`parasurf.kernel.evaluate.face_geometry`: in closed form on elementary surfaces, else
by a damped Newton iteration on |S(U, V) - P|^2 seeded by the caller's parameters or by the
nearest point of a grid on the face (k-d tree). The numpy evaluation only chooses the
parameters: :mod:`parasurf.check` evaluates every foot on the face's geometry (spot-checked by the
kernel, :mod:`parasurf.kernel.local`), so a wrong choice can only make a distance too large (a
point of the face that is not the nearest), never too small.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepGProp import BRepGProp_Face
from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
from OCP.gp import gp_Pnt, gp_Vec

from .. import _vec as v3
from ..errors import KernelError
from . import convert, guard, topo

if TYPE_CHECKING:
    from .evaluate import FaceGeom

__all__ = ["project", "box_distance", "normal_at"]

#: a seed farther than this times the part size from its point also tries the face grid
_SEED_DOUBT = 1e-6


def box_distance(P: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Distance from points (N, 3) to an axis-aligned box (2, 3); 0 inside."""
    d = np.maximum(np.maximum(box[0] - P, P - box[1]), 0.0)
    return v3.norm(d)


def _wrap_clip(fg: FaceGeom, U: np.ndarray, V: np.ndarray):
    """Bring parameters into the face's UV rectangle: wrap periodic ones, clip the rest.

    Returns U, V and a boolean mask of points that had to be clipped (foot outside the face).
    """
    umin, umax, vmin, vmax = fg.bounds
    out = []
    clipped = np.zeros(U.shape, dtype=bool)
    for x, lo, hi, per, T in ((U, umin, umax, fg.periodic[0], fg.periods[0]),
                              (V, vmin, vmax, fg.periodic[1], fg.periods[1])):
        eps = 1e-12 * max(1.0, abs(lo), abs(hi))
        if per and T > 0:
            x = lo + np.mod(x - lo, T)
            # a value just below lo wraps to lo + T; bring it back when that is outside the face
            x = np.where((x > hi + eps) & (lo + T - x < x - hi), x - T, x)
        c = np.clip(x, lo, hi)
        clipped |= np.abs(c - x) > eps * 10
        out.append(c)
    return out[0], out[1], clipped


#: how far beyond its longest cell diagonal a face may lie from its search grid (the cell's sag)
_GRID_SAG = 1.25


def _face_grid(fg: FaceGeom, n: int = 65):
    """(k-d tree, U, V, reach) of an n x n parameter grid of the face, cached on ``fg``: the tree of
    its points, their parameters, and how far the face may be from its nearest node (:func:`_cell_reach`)."""
    if fg._grid is None:
        from scipy.spatial import cKDTree
        umin, umax, vmin, vmax = fg.bounds
        us, vs = np.linspace(umin, umax, n), np.linspace(vmin, vmax, n)
        UU, VV = np.meshgrid(us, vs, indexing="ij")
        pts = fg.derivatives(UU.ravel(), VV.ravel(), 0)[0]
        fg._grid = (cKDTree(pts), UU.ravel(), VV.ravel(), _cell_reach(pts.reshape(n, n, 3)))
    return fg._grid


def _cell_reach(grid: np.ndarray) -> float:
    """How far a point of the face can be from the nearest node of its grid (n, n, 3): every
    point of a cell is within the cell's longest diagonal of each of its corners, widened by
    ``_GRID_SAG`` for the surface's bulge beyond the bilinear cell."""
    d1 = v3.norm(grid[1:, 1:] - grid[:-1, :-1])
    d2 = v3.norm(grid[1:, :-1] - grid[:-1, 1:])
    return _GRID_SAG * float(max(np.max(d1), np.max(d2))) if d1.size else 0.0


def grid_lower_bound(fg: FaceGeom, P: np.ndarray) -> np.ndarray:
    """A lower bound (N,) of the distance of points ``P`` (N, 3) to the face: the distance to the
    nearest node of its search grid less the grid's reach (:func:`_cell_reach`), at least 0."""
    tree, _, _, reach = _face_grid(fg)
    d, _ = tree.query(P)
    return np.maximum(d - reach, 0.0)


def _grid_seeds(fg: FaceGeom, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(U, V) of the grid point nearest to each point (N, 3)."""
    tree, gu, gv, _ = _face_grid(fg)
    _, idx = tree.query(P)
    return gu[idx].copy(), gv[idx].copy()


def _grid_restarts(fg: FaceGeom, p: np.ndarray, r: np.ndarray, size: float):
    """Points whose seed residual r (N, 3) exceeds ``_SEED_DOUBT * size`` and whose nearest grid
    point is nearer than the seed: their indices into ``p`` and the grid's (U, V) for them."""
    d_seed = v3.norm(r)
    doubt = np.nonzero(~(d_seed <= _SEED_DOUBT * size))[0]
    if not doubt.size:
        return doubt, np.empty(0), np.empty(0)
    ug, vg = _grid_seeds(fg, p[doubt])
    d_grid = v3.norm(fg.derivatives(ug, vg, 0)[0] - p[doubt])
    nearer = d_grid < d_seed[doubt]
    return doubt[nearer], ug[nearer], vg[nearer]


def _short_step(step: np.ndarray, periodic: bool, period: float) -> np.ndarray:
    """A step across the seam of a periodic direction is short, not a whole period."""
    if periodic and period > 0:
        return np.mod(step + 0.5 * period, period) - 0.5 * period
    return step


def _newton_step(fg: FaceGeom, u, v, p, derivs):
    """One damped Newton step on |S(U, V) - P|^2 from (u, v) (N,); returns the new (u, v), the
    steps taken and their length in model units (N,)."""
    S, Su, Sv, Suu, Suv, Svv = derivs
    r = S - p
    gu_, gv_ = v3.dot(Su, r), v3.dot(Sv, r)
    guu, guv, gvv = (v3.dot(Su, Su), v3.dot(Su, Sv),
                     v3.dot(Sv, Sv))
    a = guu + v3.dot(r, Suu)
    b = guv + v3.dot(r, Suv)
    c = gvv + v3.dot(r, Svv)
    det = a * c - b * b
    # Gauss-Newton where the full Hessian is not positive definite (far from the foot)
    bad = (det <= 0) | (a <= 0)
    a, b, c = np.where(bad, guu, a), np.where(bad, guv, b), np.where(bad, gvv, c)
    lam = 1e-14 * (guu + gvv) + 1e-300   # damping keeps poles (|S_U| = 0) solvable
    a, c = a + lam, c + lam
    det = a * c - b * b
    du = -(c * gu_ - b * gv_) / det
    dv = -(a * gv_ - b * gu_) / det
    nu, nv, _ = _wrap_clip(fg, u + du, v + dv)
    step_u = _short_step(nu - u, fg.periodic[0], fg.periods[0])
    step_v = _short_step(nv - v, fg.periodic[1], fg.periods[1])
    move = np.sqrt(guu) * np.abs(step_u) + np.sqrt(gvv) * np.abs(step_v)
    return nu, nv, step_u, step_v, move


def _on_boundary(fg: FaceGeom, U: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Feet on a non-periodic side of the UV rectangle (where Newton pushed them)."""
    umin, umax, vmin, vmax = fg.bounds
    eps_u, eps_v = 1e-12 * max(1.0, abs(umin), abs(umax)), 1e-12 * max(1.0, abs(vmin), abs(vmax))
    on_edge = np.zeros(U.shape, dtype=bool)
    if not fg.periodic[0]:
        on_edge |= (U <= umin + eps_u) | (U >= umax - eps_u)
    if not fg.periodic[1]:
        on_edge |= (V <= vmin + eps_v) | (V >= vmax - eps_v)
    return on_edge


def _closed_form(fg: FaceGeom, P: np.ndarray):
    """:func:`project` on an elementary surface: the foot in closed form."""
    U, V = fg.foot_params(P)
    U, V, clipped = _wrap_clip(fg, U, V)
    r = P - fg.derivatives(U, V, 0)[0]
    return U, V, np.sqrt(v3.dot(r, r)), clipped, np.ones(P.shape[0], dtype=bool)


#: a foot whose last Newton step moved at most this share of the part size keeps the derivatives
#: of that step, carried to the foot to first order (see :func:`project`'s ``jet``)
JET_STEP = 1e-12
#: at most this many points keep them (6 x 3 doubles each: 38 MB here); more evaluate again
JET_MAX_POINTS = 1 << 18


def project(fg: FaceGeom, P: np.ndarray, seeds: tuple[np.ndarray, np.ndarray] | None, size: float,
            max_iter: int = 30, jet: bool = False):
    """Foot-point parameters of points ``P`` (N, 3) on face ``fg`` (numpy only).

    Seeds closer than ``_SEED_DOUBT * size`` to their point are trusted; the others also try the
    nearest grid point and restart from it when it is nearer.

    Returns
    -------
    U, V : (N,) float
    dist : (N,) float
        |P - S(U, V)| with the numpy evaluation.
    clipped : (N,) bool
        The unconstrained foot lies outside the face's UV rectangle (the point returned is on
        the face boundary, so ``dist`` is an upper bound of the distance to the face).
    converged : (N,) bool
        Newton converged (always True for closed-form feet).
    jet : (6, N, 3) ndarray and (N,) bool, only when ``jet`` is True
        [S, S_U, S_V, S_UU, S_UV, S_VV] at the feet where the mask is True: those whose last
        Newton step was at most ``JET_STEP`` of ``size``, from that step's own evaluation
        carried over the step to first order (the point and first derivatives; the error is
        of the step's square, below 1e-24 of the size; the second derivatives are off by
        the step times the third, 1e-12 of their scale at most). The caller need not evaluate
        those feet again (the exact rebuild's seeded feet: all of them). Rows where the mask
        is False are undefined; all are False (and the array empty) on closed-form faces and
        beyond ``JET_MAX_POINTS`` points.
    """
    if fg.foot is not None:
        found = _closed_form(fg, P)
        return (*found, np.empty((6, 0, 3)), np.zeros(P.shape[0], dtype=bool)) if jet else found
    n = P.shape[0]
    if seeds is not None:
        U, V, _ = _wrap_clip(fg, np.asarray(seeds[0], float), np.asarray(seeds[1], float))
        U, V = U.copy(), V.copy()
    else:
        U, V = _grid_seeds(fg, P)
    grid_pending = seeds is not None       # decided after the first iteration, from its residuals
    # seeds on a tensor grid of the face (the samples' own, mapped by the build): the first
    # evaluation the tensor-product way (the basis at nu + nv parameters, not at nu nv)
    tensor = _tensor_grid(U, V) if seeds is not None and fg.grid is not None else None
    converged = np.zeros(n, dtype=bool)
    S_final = np.empty((n, 3))
    kept = np.empty((6, n, 3)) if jet and n <= JET_MAX_POINTS else None
    has_jet = np.zeros(n, dtype=bool)
    jet_tol = JET_STEP * max(size, 1e-300)
    active = np.arange(n)
    # Newton converges quadratically: after a step of length delta the error left is about
    # kappa delta^2 (kappa ~ 10 / size for a reasonable patch), so delta <= 1e-9 size leaves
    # ~1e-17 size -- the kernel's foot-point test in cross_check re-verifies every point.
    step_tol = 1e-9 * max(size, 1e-300)
    for _ in range(max_iter):
        if active.size == 0:
            break
        u, v, p = U[active], V[active], P[active]
        derivs = fg.derivatives(u, v, 2) if tensor is None else _on_grid(fg, *tensor)
        tensor = None
        restart = np.empty(0, dtype=int)
        if grid_pending:
            grid_pending = False
            better, ub, vb = _grid_restarts(fg, p, derivs[0] - p, size)
            if better.size:
                # restart those from the grid point (their Newton step at the seed is dropped)
                U[active[better]], V[active[better]] = ub, vb
                keep = np.ones(active.size, dtype=bool)
                keep[better] = False
                restart = active[better]
                active, u, v, p = active[keep], u[keep], v[keep], p[keep]
                derivs = [x[keep] for x in derivs]
        nu, nv, step_u, step_v, move = _newton_step(fg, u, v, p, derivs)
        U[active], V[active] = nu, nv
        done = move <= step_tol
        # the point after a converged step, to first order (error ~ kappa step^2 <= 1e-17 size);
        # it only ranks faces: cross_check evaluates every foot again (kernel.local)
        S, Su, Sv = derivs[:3]
        S_final[active[done]] = (S + Su * step_u[:, None] + Sv * step_v[:, None])[done]
        converged[active[done]] = True
        if kept is not None:
            _keep_jet(kept, has_jet, active, derivs, step_u, step_v, done & (move <= jet_tol))
        active = np.concatenate([active[~done], restart])
    U, V, clipped = _wrap_clip(fg, U, V)
    rest = np.nonzero(~converged)[0]
    if rest.size:
        S_final[rest] = fg.derivatives(U[rest], V[rest], 0)[0]
    found = (U, V, v3.norm(P - S_final), clipped | _on_boundary(fg, U, V), converged)
    if not jet:
        return found
    return (*found, kept, has_jet) if kept is not None else (*found, np.empty((6, 0, 3)), has_jet)


def _major_grid(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(a, b) when the parameters (A, B) (N,) are the grid a x b with A major (B running
    fastest); else None."""
    n = A.shape[0]
    changes = np.nonzero(A[1:] != A[0])[0]
    nb = int(changes[0]) + 1 if changes.size else n
    if nb < 2 or n % nb or n // nb < 2:
        return None
    AA, BB = A.reshape(-1, nb), B.reshape(-1, nb)
    if not (np.array_equal(AA, np.broadcast_to(AA[:, :1], AA.shape))
            and np.array_equal(BB, np.broadcast_to(BB[:1], BB.shape))):
        return None
    return AA[:, 0].copy(), BB[0].copy()


def _tensor_grid(U: np.ndarray, V: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool] | None:
    """(us, vs, transposed) when the points' parameters (N,) are the grid us x vs in U-major
    order (transposed False) or V-major order (True: a build whose U is the samples' v); else None."""
    if U.shape[0] < 4:
        return None
    found = _major_grid(U, V)
    if found is not None:
        return found[0], found[1], False
    found = _major_grid(V, U)
    return None if found is None else (found[1], found[0], True)


def _on_grid(fg: FaceGeom, us: np.ndarray, vs: np.ndarray, transposed: bool) -> list[np.ndarray]:
    """``fg.derivatives`` on the grid us x vs (:func:`grid_blocks`), U major or, ``transposed``, V major."""
    from .evaluate import GRID_BLOCK, grid_blocks

    if transposed and fg.grid_v_major and fg.grid is not None and us.size * vs.size <= GRID_BLOCK:
        return list(fg.grid(vs, 2)(us, v_major=True))
    blocks = [arrays for _, arrays in grid_blocks(fg, us, vs, 2)]
    out = list(blocks[0]) if len(blocks) == 1 else [np.concatenate(parts) for parts in zip(*blocks)]
    if transposed:
        out = [np.ascontiguousarray(x.reshape(us.size, vs.size, 3).transpose(1, 0, 2)).reshape(-1, 3) for x in out]
    return out


def _keep_jet(kept: np.ndarray, has_jet: np.ndarray, active: np.ndarray, derivs, du: np.ndarray,
              dv: np.ndarray, take: np.ndarray) -> None:
    """Store in ``kept`` (6, N, 3) the derivatives at the feet ``active[take]``, carried over the
    Newton step (du, dv) just taken to first order."""
    if not np.any(take):
        return
    if take.all() and active.size == has_jet.size:     # every foot at once (in order): no gathers
        S, Su, Sv, Suu, Suv, Svv = derivs
        a, b = du[:, None], dv[:, None]
        for out, x, y, z in ((kept[0], S, Su, Sv), (kept[1], Su, Suu, Suv), (kept[2], Sv, Suv, Svv)):
            np.multiply(y, a, out=out)
            out += x
            out += z * b
        kept[3], kept[4], kept[5] = Suu, Suv, Svv
        has_jet[:] = True
        return
    index = active[take]
    S, Su, Sv, Suu, Suv, Svv = (x[take] for x in derivs)
    a, b = du[take][:, None], dv[take][:, None]
    kept[0, index] = S + Su * a + Sv * b
    kept[1, index] = Su + Suu * a + Suv * b
    kept[2, index] = Sv + Suv * a + Svv * b
    kept[3, index], kept[4, index], kept[5, index] = Suu, Suv, Svv
    has_jet[index] = True


def normal_at(shape, point):
    """(distance, unit normal (3,)) of the face of ``shape`` nearest to ``point`` (3,), orientation
    included (``GeomAPI_ProjectPointOnSurf`` on every face, then ``BRepGProp_Face.Normal``)."""
    best = None
    with guard.kernel("GeomAPI_ProjectPointOnSurf"):
        for f in topo.faces(shape):
            proj = GeomAPI_ProjectPointOnSurf(convert.pnt(point), BRep_Tool.Surface_s(f))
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
    n = convert.xyz(nrm)
    return d, n / (np.linalg.norm(n) or 1.0)
