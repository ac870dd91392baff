"""Frame diagnosis of a kernel sweep: where its section frame leaves the analytic frames, and why.

The text's formula fixes the sweep's frame (Eq. 6-16's [T(s)]); the kernel's ``sweep``
(``BRepOffsetAPI_MakePipeShell``) follows its own law, corrected Frenet or Frenet. Along s the
kernel section's roll about the path tangent is measured against the formula's section, the
tangent frame (minimal rotation of the start tangent), the Frenet frame (undefined where the
curvature vanishes, flipping by pi at an inflection) and the rotation-minimizing frame (double
reflection, Wang, Juttler, Zheng & Liu 2008). The kernel's frame is read off the B-rep: the
swept trajectory of the section's start point is a chain of the solid's edges, cut by the plane
through C(s) normal to e(s). With the path's curvature, torsion and inflections, the roll says
where a twist starts and why: an inflection flips the Frenet frame, a torsion rolls the Frenet
frame against a rotation-minimizing one at the rate tau |C'|.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.gp import gp_Pnt, gp_Vec
from OCP.TopExp import TopExp

from ..analytic.surfaces.sweep import Sweep
from ..kernel import topo
from ._json import json_safe
from .curves import difference
from .paths import sweep_path
from .shapes import topods

__all__ = ["FrameDiagnosis", "frame_diagnosis"]

#: samples per lateral edge for the plane cuts (refined by Newton steps on the edge)
_EDGE_SAMPLES = 400
#: steps of the double-reflection table per diagnosis station
_RMF_REFINE = 16
#: curvature below this times 1/size counts as zero (no Frenet frame)
_FLAT = 1e-9


@dataclass
class FrameDiagnosis:
    """The kernel section frame's roll against the analytic frames along s.

    Attributes
    ----------
    s : (n,) ndarray
        Path parameters of the stations.
    formula, tangent, frenet, rmf : (n,) ndarray
        Signed roll (radians, right-handed about the path tangent, unwrapped along s) from the
        formula's section, the tangent frame, the Frenet frame and the rotation-minimizing frame
        to the kernel's section; NaN where undefined (no kernel point found, no Frenet frame).
    curvature, torsion : (n,) ndarray
        Of the analytic path (torsion NaN where the curvature vanishes).
    inflections : list of float
        s where the path's principal normal flips (its curvature passes through zero).
    twist_start : float or None
        The first s where |formula| exceeds ``threshold``; None when it never does.
    max_twist : float
        max |formula| (radians).
    threshold : float
    marked_point : (3,) ndarray
        Q(t0, s0), whose swept trajectory gives the kernel's frame.
    recovered : int
        Stations where the kernel's marked point was found.
    """

    s: np.ndarray
    formula: np.ndarray
    tangent: np.ndarray
    frenet: np.ndarray
    rmf: np.ndarray
    curvature: np.ndarray
    torsion: np.ndarray
    inflections: list = field(default_factory=list)
    twist_start: float | None = None
    max_twist: float = float("nan")
    threshold: float = 1e-3
    marked_point: np.ndarray | None = None
    recovered: int = 0

    def to_dict(self) -> dict:
        """JSON-ready (arrays as lists, NaN as None)."""
        return json_safe(asdict(self))


# ---------------------------------------------------------------------------
# the analytic path and its frames
# ---------------------------------------------------------------------------
def _jets(path, s: np.ndarray) -> list[np.ndarray]:
    """C, C', C'', C''' at s (:func:`_derivative`)."""
    return [_derivative(path, s, order) for order in range(4)]


def _derivative(path, s: np.ndarray, order: int) -> np.ndarray:
    """d^order C / ds^order: the path's exact derivative where it has one, else differences of its
    highest exact one (:func:`parasurf.interop.curves.difference`)."""
    if order == 0:
        return path.evaluate(s)
    top = path.max_derivative
    if order <= top:
        return path.derivative(s, order)
    return difference(lambda x: path.derivative(x, top), s, path.domain, order - top)


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / n


def _flat(v: np.ndarray, e: np.ndarray) -> np.ndarray:
    """The part of ``v`` across the unit tangent ``e``, normalised."""
    return _unit(v - np.einsum("ij,ij->i", v, e)[:, None] * e)


def _minimal_rotation(a: np.ndarray, b: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v rotated by the minimal rotation taking unit a onto unit b (Rodrigues), row-wise."""
    axis = np.cross(a, b)
    c = np.einsum("ij,ij->i", np.broadcast_to(a, b.shape), b)[:, None]
    vv = np.broadcast_to(v, b.shape)
    return c * vv + np.cross(axis, vv) + axis * (np.einsum("ij,ij->i", axis, vv)[:, None] / (1.0 + c))


def _rmf(path, s: np.ndarray, r0: np.ndarray) -> np.ndarray:
    """The rotation-minimizing transport of r0 to every s, by double reflection on a refined table."""
    fine = np.linspace(s[0], s[-1], _RMF_REFINE * (len(s) - 1) + 1)
    c = path.evaluate(fine)
    e = _unit(_derivative(path, fine, 1))
    r = np.empty_like(e)
    r[0] = r0
    for i in range(len(fine) - 1):           # sequential by nature
        v1 = c[i + 1] - c[i]
        c1 = v1 @ v1
        rl = r[i] - (2.0 / c1) * (v1 @ r[i]) * v1
        tl = e[i] - (2.0 / c1) * (v1 @ e[i]) * v1
        v2 = e[i + 1] - tl
        c2 = v2 @ v2
        ri = rl - (2.0 / c2) * (v2 @ rl) * v2 if c2 > 0 else rl
        r[i + 1] = ri / np.linalg.norm(ri)
    return r[::_RMF_REFINE]


def _frenet(d1: np.ndarray, d2: np.ndarray, r0: np.ndarray, size: float) -> np.ndarray:
    """r0 carried by the Frenet frame (fixed coordinates in (N, B)); NaN where the curvature vanishes."""
    e = _unit(d1)
    kappa = np.linalg.norm(np.cross(d1, d2), axis=-1) / np.linalg.norm(d1, axis=-1) ** 3
    n = _flat(d2, e)
    b = np.cross(e, n)
    a0, b0 = float(r0 @ n[0]), float(r0 @ b[0])
    out = a0 * n + b0 * b
    out[~(kappa * size > _FLAT)] = np.nan
    return out


def _inflections(s: np.ndarray, d1: np.ndarray, d2: np.ndarray) -> list[float]:
    """s where the binormal direction C' x C'' reverses (linear interpolation of its component)."""
    bn = np.cross(d1, d2)
    out = []
    for i in range(len(s) - 1):
        f0, f1 = bn[i] @ bn[i], bn[i + 1] @ bn[i]
        if f0 > 0 and f1 < 0:
            out.append(float(s[i] + (s[i + 1] - s[i]) * f0 / (f0 - f1)))
    return out


# ---------------------------------------------------------------------------
# the kernel's marked point
# ---------------------------------------------------------------------------
def _edge_ends(edge) -> tuple[np.ndarray, np.ndarray]:
    pts = []
    for v in (TopExp.FirstVertex_s(edge), TopExp.LastVertex_s(edge)):
        p = BRep_Tool.Pnt_s(v)
        pts.append(np.array([p.X(), p.Y(), p.Z()]))
    return pts[0], pts[1]


def _lateral_chain(shape, start: np.ndarray, path_points: np.ndarray, tangents: np.ndarray, tol: float) -> list:
    """(edge, forward) from ``start`` along the sweep: at each end the edge advancing most along the path."""
    edges = [e for e in topo.edges(shape, unique=True) if not BRep_Tool.Degenerated_s(e)]
    ends = [_edge_ends(e) for e in edges]
    chain: list[tuple[Any, bool]] = []                 # (TopoDS_Edge, forward)
    used: set[int] = set()
    here = start
    while len(chain) < len(edges):
        e_local = tangents[int(np.argmin(np.linalg.norm(path_points - here, axis=-1)))]
        best, best_adv, far, forward = None, 0.0, here, True
        for k, (a, b) in enumerate(ends):
            for p, q, fwd in ((a, b, True), (b, a, False)):
                chord = q - p
                if (k not in used and np.linalg.norm(p - here) <= tol
                        and chord @ e_local > max(best_adv, 1e-3 * np.linalg.norm(chord))):
                    best, best_adv, far, forward = k, float(chord @ e_local), q, fwd
        if best is None:
            break
        used.add(best)
        chain.append((edges[best], forward))
        here = far
    return chain


@dataclass
class _Track:
    """The kernel's trajectory of the marked point, sampled in the order of travel.

    ``points`` (m, 3); sample i lies on ``adaptors[edge[i]]`` at parameter ``params[i]``.
    """

    points: np.ndarray
    edge: np.ndarray
    params: np.ndarray
    adaptors: list


def _track(chain: list) -> _Track:
    points: list[list[float]] = []
    edge: list[int] = []
    params: list[float] = []
    adaptors: list[BRepAdaptor_Curve] = []
    for k, (topo_edge, forward) in enumerate(chain):
        adaptor = BRepAdaptor_Curve(topo_edge)
        us = np.linspace(adaptor.FirstParameter(), adaptor.LastParameter(), _EDGE_SAMPLES)
        us = us if forward else us[::-1]
        points.extend([p.X(), p.Y(), p.Z()] for p in (adaptor.Value(float(u)) for u in us))
        edge.extend([k] * len(us))
        params.extend(us)
        adaptors.append(adaptor)
    return _Track(np.array(points).reshape(-1, 3), np.array(edge, dtype=int), np.array(params), adaptors)


def _newton(adaptor, u: float, bounds: tuple[float, float], c: np.ndarray, e: np.ndarray) -> np.ndarray:
    """The point of one edge on the plane (x - c) . e = 0 near parameter u (Newton, kept on the edge)."""
    lo, hi = min(bounds), max(bounds)
    for _ in range(4):
        p, d = gp_Pnt(), gp_Vec()
        adaptor.D1(u, p, d)
        slope = d.X() * e[0] + d.Y() * e[1] + d.Z() * e[2]
        if slope == 0:
            break
        u = float(np.clip(u - ((np.array([p.X(), p.Y(), p.Z()]) - c) @ e) / slope, lo, hi))
    p = adaptor.Value(u)
    return np.array([p.X(), p.Y(), p.Z()])


def _cut(track: _Track, c: np.ndarray, e: np.ndarray, tol: float) -> np.ndarray:
    """The track's point on the plane through c normal to e nearest to c (NaN when none).

    Samples within ``tol`` of the plane count as on it; beyond either end the track is extended
    by its last chord for one step, so the end stations find the ends of a section that stops
    slightly off the analytic end plane.
    """
    pts = track.points
    g = (pts - c) @ e
    g[np.abs(g) <= tol] = 0.0
    found = []
    for i in np.nonzero(g[:-1] * g[1:] <= 0)[0]:
        lam = g[i] / (g[i] - g[i + 1]) if g[i] != g[i + 1] else 0.0
        k = track.edge[i]
        if track.edge[i + 1] == k:
            u = track.params[i] + lam * (track.params[i + 1] - track.params[i])
            found.append(_newton(track.adaptors[k], float(u), (track.params[i], track.params[i + 1]), c, e))
        else:
            found.append(pts[i] + lam * (pts[i + 1] - pts[i]))
    for end, inner in ((0, 1), (-1, -2)):        # one chord beyond either end
        lam = g[end] / (g[end] - g[inner]) if g[end] != g[inner] else 0.0    # P = P_end + lam (P_inner - P_end)
        if g[end] * g[inner] > 0 and -1.0 <= lam < 0.0:
            found.append(pts[end] + lam * (pts[inner] - pts[end]))
    if not found:
        return np.full(3, np.nan)
    candidates = np.array(found)
    return candidates[int(np.argmin(np.linalg.norm(candidates - c, axis=-1)))]


def _kernel_points(shape, start, c: np.ndarray, e: np.ndarray, size: float) -> np.ndarray:
    """m(s) for every station: the kernel's trajectory of ``start`` cut by the normal planes."""
    tol = 1e-5 * size
    chain = _lateral_chain(shape, start, c, e, tol)
    if not chain:
        return np.full(c.shape, np.nan)
    track = _track(chain)
    return np.array([_cut(track, c[i], e[i], tol) for i in range(len(c))])


# ---------------------------------------------------------------------------
# the diagnosis
# ---------------------------------------------------------------------------
def _roll(reference: np.ndarray, kernel: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Signed angle about e from the reference direction to the kernel's, unwrapped along s."""
    a, b = _flat(reference, e), _flat(kernel, e)
    ang = np.arctan2(np.einsum("ij,ij->i", e, np.cross(a, b)), np.einsum("ij,ij->i", a, b))
    ok = np.isfinite(ang)
    ang[ok] = np.unwrap(ang[ok])
    return ang


def frame_diagnosis(sweep_surface: Sweep, shape: Any, n: int = 101, threshold: float = 1e-3) -> FrameDiagnosis:
    """The roll of a kernel sweep's section frame against the analytic frames along s (module docstring).

    Parameters
    ----------
    sweep_surface : Sweep or PathSweep
        The analytic sweep the kernel's shape was made for.
    shape : build123d / CadQuery shape or Workplane, TopoDS_Shape
        The kernel's sweep (e.g. an :class:`~parasurf.interop.operations.Operation`'s shape).
    n : int
        Stations along s, ends included.
    threshold : float
        Roll (radians) against the formula at which the twist counts as started.

    Returns
    -------
    FrameDiagnosis

    Examples
    --------
    >>> import importlib
    >>> from parasurf.interop import frame_diagnosis, operations
    >>> ex66 = importlib.import_module("parasurf.examples.ex6_06_square_sweep").PARTS[0].surface
    >>> frenet = [op for op in operations(ex66, libraries=("build123d",)) if op.options["is_frenet"]][0]
    >>> d = frame_diagnosis(ex66, frenet.shape, n=41)
    >>> [round(s, 6) for s in d.inflections], d.twist_start, round(d.max_twist, 3)
    ([0.5], 0.5, 3.142)
    """
    if not isinstance(sweep_surface, Sweep):
        raise ValueError(f"sweep_surface: expected a parasurf Sweep or PathSweep, got {type(sweep_surface).__name__}")
    if int(n) < 2:
        raise ValueError(f"n: expected at least 2 stations, got {n}")
    placed = sweep_path(sweep_surface)
    path = placed.path
    s = np.linspace(*path.domain, int(n))
    c, d1, d2, d3 = _jets(path, s)
    e = _unit(d1)
    size = float(np.linalg.norm(np.ptp(c, axis=0))) or 1.0
    t0 = placed.section.domain[0]
    marked = placed.section.evaluate(t0)
    r0 = _flat((marked - c[0])[None], e[:1])[0]
    formula = sweep_surface.evaluate(np.full(int(n), sweep_surface.profile.domain[0]), s) - c
    kernel = _kernel_points(topods(shape), marked, c, e, max(size, 1e-300)) - c
    cross = np.linalg.norm(np.cross(d1, d2), axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        curvature = cross / np.linalg.norm(d1, axis=-1) ** 3
        torsion = np.einsum("ij,ij->i", np.cross(d1, d2), d3) / cross ** 2
    torsion[~(curvature * size > _FLAT)] = np.nan
    rolls = {name: _roll(ref, kernel, e) for name, ref in (
        ("formula", formula), ("tangent", _minimal_rotation(e[0], e, r0)), ("frenet", _frenet(d1, d2, r0, size)),
        ("rmf", _rmf(path, s, r0)))}
    twisted = np.nonzero(np.abs(np.nan_to_num(rolls["formula"])) > threshold)[0]
    finite = rolls["formula"][np.isfinite(rolls["formula"])]
    return FrameDiagnosis(s=s, curvature=curvature, torsion=torsion, inflections=_inflections(s, d1, d2),
                          twist_start=float(s[twisted[0]]) if twisted.size else None,
                          max_twist=float(np.max(np.abs(finite))) if finite.size else float("nan"),
                          threshold=float(threshold), marked_point=marked,
                          recovered=int(np.count_nonzero(np.all(np.isfinite(kernel), axis=-1))), **rolls)
