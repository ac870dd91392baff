"""Frame diagnosis of a kernel sweep: where its section frame leaves the analytic frames, and why.

A sweep's section is carried along the path by a frame; the text's formula fixes one (Eq. 6-16's
[T(s)]), and the kernel (``BRepOffsetAPI_MakePipeShell`` behind build123d's and CadQuery's
``sweep``) follows its own law: corrected Frenet (``is_frenet=False``) or Frenet. Along s this
module measures the roll of the kernel's section about the path tangent against

* the formula's own section (Q(t0, s) - C(s)),
* the tangent frame (the minimal rotation taking the start tangent onto e(s)),
* the Frenet frame (e, N, B) -- undefined where the curvature vanishes, flipping at an inflection,
* the rotation-minimizing frame (double reflection, Wang, Juttler, Zheng & Liu 2008).

The kernel's section frame is recovered from the B-rep itself: the swept trajectory of the
section's start point Q(t0, s0) is a chain of edges of the solid (a polygon vertex's lateral
edge, a smooth section's seam); cut by the plane through C(s) normal to the path tangent e(s) it
gives the marked point m(s), and the roll is the signed angle about e(s) between m(s) - C(s)
and the analytic frame's image of the same point. Curvature and torsion of the path, its
inflections (where the principal normal flips) and the s where the twist first exceeds
``threshold`` say where it starts and why: an inflection flips the Frenet frame by pi, a
torsion makes the Frenet frame roll where a rotation-minimizing frame does not.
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


def _derivative(path, s, order):
    """The path's exact derivative where it has one, else a 5-point difference of the order below."""
    if order == 0:
        return path.evaluate(s)
    if order <= path.max_derivative:
        return path.derivative(s, order)
    lo, hi = path.domain
    h = 1e-3 * (hi - lo)
    c = np.clip(s, lo + 2 * h, hi - 2 * h)
    f = [_derivative(path, c + k * h, order - 1) for k in (-2, -1, 1, 2)]
    return (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h)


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
    """Edges from ``start`` along the sweep: at each end the edge that advances most along the path."""
    edges = [e for e in topo.edges(shape, unique=True) if not BRep_Tool.Degenerated_s(e)]
    ends = [_edge_ends(e) for e in edges]
    chain, used, here = [], set(), start
    while len(chain) < len(edges):
        e_local = tangents[int(np.argmin(np.linalg.norm(path_points - here, axis=-1)))]
        best, best_adv = None, 0.0
        for k, (a, b) in enumerate(ends):
            if k in used:
                continue
            for p, q, forward in ((a, b, True), (b, a, False)):
                chord = q - p
                if np.linalg.norm(p - here) <= tol and chord @ e_local > max(best_adv, 1e-3 * np.linalg.norm(chord)):
                    best, best_adv, far, direction = k, float(chord @ e_local), q, forward
        if best is None:
            break
        used.add(best)
        chain.append((edges[best], direction))
        here = far
    return [edge for edge, _ in chain]


def _cut(adaptors: list, c: np.ndarray, e: np.ndarray, tol: float) -> np.ndarray:
    """The point of the chain on the plane through c normal to e nearest to c (NaN when none).

    Samples within ``tol`` of the plane count as on it, so that the end stations find the
    chain's end points.
    """
    best, best_d = np.full(3, np.nan), np.inf
    for adaptor, us, pts in adaptors:
        g = (pts - c) @ e
        g[np.abs(g) <= tol] = 0.0
        for i in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) <= 0)[0]:
            u = us[i] + (us[i + 1] - us[i]) * (g[i] / (g[i] - g[i + 1]) if g[i] != g[i + 1] else 0.0)
            for _ in range(3):                       # Newton on g(u) = (P(u) - c) . e
                p, d = gp_Pnt(), gp_Vec()
                adaptor.D1(u, p, d)
                slope = d.X() * e[0] + d.Y() * e[1] + d.Z() * e[2]
                if slope == 0:
                    break
                u = float(np.clip(u - ((np.array([p.X(), p.Y(), p.Z()]) - c) @ e) / slope, us[0], us[-1]))
            p = adaptor.Value(u)
            q = np.array([p.X(), p.Y(), p.Z()])
            if np.linalg.norm(q - c) < best_d:
                best, best_d = q, float(np.linalg.norm(q - c))
    return best


def _kernel_points(shape, start, c: np.ndarray, e: np.ndarray, size: float) -> np.ndarray:
    """m(s) for every station: the kernel's trajectory of ``start`` cut by the normal planes."""
    tol = 1e-5 * size
    chain = _lateral_chain(shape, start, c, e, tol)
    adaptors = []
    for edge in chain:
        adaptor = BRepAdaptor_Curve(edge)
        us = np.linspace(adaptor.FirstParameter(), adaptor.LastParameter(), _EDGE_SAMPLES)
        pts = np.array([[p.X(), p.Y(), p.Z()] for p in (adaptor.Value(float(u)) for u in us)])
        adaptors.append((adaptor, us, pts))
    return np.array([_cut(adaptors, c[i], e[i], tol) for i in range(len(c))])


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
