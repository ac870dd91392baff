"""Cross-check projection: parasurf's bulk foot points against OpenCascade's own projection, same run.

10,000 analytic sample points (a 100 x 100 grid over the domain) are projected onto the
exact B-rep face built by ``parasurf.brep.build``:

(a) a sphere (r = 2): ``Geom_SphericalSurface``, foot point in closed form;
(b) a bicubic B-spline patch (the 10 x 10 net of ``bench_patches``): ``Geom_BSplineSurface``,
    vectorized Newton iteration on the face's own poles/knots evaluated in numpy, seeded by the
    build's ``face_param`` (the path ``cross_check`` takes), and again unseeded (k-d tree seeds);
(c) the Fig. 6-10 mug: a ``Geom_SurfaceOfRevolution`` of a 25-pole cubic B-spline profile,
    Newton on the numpy evaluation of the basis curve turned about the axis, seeded and unseeded;

against ``GeomAPI_ProjectPointOnSurf`` called per point without a seed (``Init(P, surface,
umin, umax, vmin, vmax)``), which is what a plain OCP cross-check would do. On the B-spline
face OCP takes milliseconds per point, so it is timed on 500 evenly spread points and its
per-point cost extrapolated to 10,000 (said so in the row's note).

Also reported: point, normal, K and H at the 10,000 feet by the kernel per point
(``GeomLProp_SLProps``) against :func:`parasurf.kernel.local.local_props` (the face's numpy
evaluator, confirmed by the kernel on a spread and the farthest feet), which is what
``cross_check`` uses; and the whole ``cross_check`` at 256 x 256 samples on the sphere, the mug
and the B-spline patch, and a capped B-spline vase (a solid: its lateral face and two discs), in
microseconds per sample (target <= 1.5, issue 11), with the share
that is per part rather than per sample (B-rep area, volume, validity) said in the note.

Target: the bulk projection of 10,000 points onto an exact face in at most 50 ms, on the path
``cross_check`` takes with a ``BrepBuild`` (closed form, or seeded by ``face_param``); the
unseeded B-spline row (a bare shape) is reported against OCP without a time target. Distances
are compared with OCP's on every timed point (max |difference| relative to the part size, must
stay below 1e-9).

Measured (2 shared cores, load 0.8; see ``out/bench.json`` for the latest run): sphere closed
form 0.9 ms against OCP 40 ms; bicubic B-spline seeded 16 ms against OCP 4.7 s extrapolated
(300x), unseeded 58 ms; mug seeded 7.6 ms against OCP 5.9 s (770x), unseeded 37 ms; point,
normal, K, H at the feet 3.2 / 14 / 7.2 ms against GeomLProp's 45-50 ms (14x / 3.5x / 6.3x).
Whole cross_check 256 x 256 (load 1.0, 2026-12-24, second session): sphere 0.64, mug 1.14,
bicubic B-spline 1.25 and the capped vase (a solid of three faces) 1.12 us/sample, all PASS
(before it: 1.07, 2.04, 2.68 and 6.1). What did it: the Boolean check's child forked from a
helper, not from the caller (kernel/forked.py, 20 ms of copy-on-write a check); glibc's
allocator thresholds settled (_malloc.py, 7,000-11,000 page faults a check); component-wise
dot, cross and norm (_vec.py); no GProp plain area beside the accurate one; revolved faces
evaluated V major on the seeds' grid; a capped solid's lateral face seeded by the build.
Agreement with OCP 1.6-2.9e-16 of the size.
"""
from __future__ import annotations

import time

import numpy as np

import parasurf as ps
from parasurf.analytic.surfaces.mug import mug
from parasurf.brep import build
from parasurf.kernel import distance as kernel_distance
from parasurf.kernel import evaluate as OP
from parasurf.kernel import local as kernel_local

N = 100
TARGET_MS = 50.0
#: samples per side of the whole cross-check, and its target in microseconds per sample (issue 11)
WHOLE = 256
WHOLE_TARGET_US = 1.5
OCP_SUBSET_BSPLINE = 500
AGREE = 1e-9


def _best(fn, repeats):
    best, out = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _bspline_surface():
    import importlib.util
    from pathlib import Path
    spec = importlib.util.spec_from_file_location("bench_patches", Path(__file__).with_name("bench_patches.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.make_surface()[0]


def _ocp_unseeded(fg, P):
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    from OCP.gp import gp_Pnt
    umin, umax, vmin, vmax = (float(x) for x in fg.bounds)
    pr = GeomAPI_ProjectPointOnSurf()
    out = np.empty(P.shape[0])
    for i, p in enumerate(P):
        pr.Init(gp_Pnt(float(p[0]), float(p[1]), float(p[2])), fg.surface, umin, umax, vmin, vmax)
        out[i] = pr.LowerDistance() if pr.NbPoints() else np.inf
    return out


def _case(name, surface, rows, ocp_subset=None, repeats=5):
    b = build(surface)
    (u0, u1), (v0, v1) = surface.domain
    us, vs = np.linspace(u0, u1, N), np.linspace(v0, v1, N)
    P = surface.grid(us, vs).reshape(-1, 3)
    size = float(np.linalg.norm(P.max(0) - P.min(0)))
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    faces = OP.faces_of(b.shape.wrapped)
    assert len(faces) == 1, f"{name}: expected one face, got {len(faces)}"
    fg = OP.face_geometry(faces[0])
    seeds = None
    if b.face_param is not None:
        fp = np.asarray(b.face_param(uu.ravel(), vv.ravel()))
        seeds = (fp[..., 0], fp[..., 1])

    variants = [("closed form" if fg.foot is not None else "seeded" if seeds is not None else "unseeded (k-d tree)", seeds)]
    if fg.foot is None and seeds is not None:
        variants.append(("unseeded (k-d tree)", None))
    ours = {}
    for label, sd in variants:
        def go(sd=sd):
            fg._grid = None          # the k-d tree is built per face and counted in the time
            return OP.project(fg, P, sd, size)
        sec, res = _best(go, repeats)
        ours[label] = (sec, res)

    sub = np.arange(P.shape[0]) if ocp_subset is None else np.unique(np.linspace(0, P.shape[0] - 1, ocp_subset).astype(int))
    t_ocp, d_ocp = _best(lambda: _ocp_unseeded(fg, P[sub]), 1 if ocp_subset else 3)
    t_ocp_full = t_ocp * P.shape[0] / sub.size
    note_ocp = ("per point, unseeded" if ocp_subset is None else
                f"per point, unseeded; timed on {sub.size} points, extrapolated to {P.shape[0]}")
    rows.append({"bench": "check", "case": f"{name}: project 10,000 points", "library": "OCP GeomAPI_ProjectPointOnSurf",
                 "seconds": t_ocp_full, "points": P.shape[0], "points_per_s": P.shape[0] / t_ocp_full,
                 "ratio": None, "target": "", "status": "", "max_rel_diff": None, "note": note_ocp})
    for label, (sec, res) in ours.items():
        d = res[2]
        diff = float(np.max(np.abs(d[sub] - d_ocp)) / size)
        # the target is on the path cross_check takes (closed form, or seeded by face_param);
        # the unseeded B-spline row is a reference (a bare shape without face_param)
        targeted = label != "unseeded (k-d tree)"
        ok = sec * 1e3 <= TARGET_MS and diff <= AGREE
        status = ("PASS" if ok else "FAIL") if targeted else ("PASS" if diff <= AGREE else "FAIL")
        rows.append({"bench": "check", "case": f"{name}: project 10,000 points", "library": f"parasurf bulk ({label})",
                     "seconds": sec, "points": P.shape[0], "points_per_s": P.shape[0] / sec,
                     "ratio": t_ocp_full / sec, "target": f"<= {TARGET_MS:g} ms" if targeted else "agreement only",
                     "status": status,
                     "max_rel_diff": diff,
                     "note": f"{sec * 1e3:.1f} ms; max |d - d_OCP| / size = {diff:.2g}; max d / size = {d.max() / size:.2g}"})
    # point, normal, K, H at every foot: the kernel per point against parasurf's numpy evaluation
    # confirmed by the kernel on a spread and the farthest feet (what cross_check does)
    res = ours[variants[0][0]][1]
    t_kernel, kernel = _best(lambda: kernel_distance.local_props(fg.surface, res[0], res[1]), 3)
    rows.append({"bench": "check", "case": f"{name}: point, normal, K, H at 10,000 feet", "library": "OCP GeomLProp_SLProps",
                 "seconds": t_kernel, "points": P.shape[0], "points_per_s": P.shape[0] / t_kernel, "ratio": None,
                 "target": "", "status": "", "max_rel_diff": None, "note": "per-point loop through the binding"})
    check = kernel_local.LocalCheck()
    sec, mine = _best(lambda: kernel_local.local_props(fg, res[0], res[1], res[2], size, check, 0), 3)
    diff = float(np.max(np.linalg.norm(mine.points - kernel.points, axis=-1)) / size)
    rows.append({"bench": "check", "case": f"{name}: point, normal, K, H at 10,000 feet",
                 "library": "parasurf kernel.local (numpy, spot-checked)", "seconds": sec, "points": P.shape[0],
                 "points_per_s": P.shape[0] / sec, "ratio": t_kernel / sec, "target": "agreement only",
                 "status": "PASS" if diff <= AGREE and not check.disagreed else "FAIL", "max_rel_diff": diff,
                 "note": f"{check.verified // 3} feet also by the kernel, {check.kernel // 3} singular ones only by it"})
    return b


def _vase():
    """A cubic B-spline profile (6 points, radius 22-55 mm over 240 mm) revolved about z: as a
    solid it is capped by two discs, three faces (what a user's closed revolved part is)."""
    points = np.array([[10 * r, 0.0, 10 * z] for r, z in
                       ((4.0, 0.0), (5.5, 3.0), (3.0, 9.0), (2.2, 14.0), (3.6, 20.0), (4.2, 24.0))])
    return ps.Revolution(ps.BSplineCurve(points, degree=3), axis_point=(0, 0, 0), axis_direction=(0, 0, 1))


def _whole(label: str, surface, solid="auto") -> dict:
    """The whole cross_check at WHOLE x WHOLE samples: microseconds per sample (best of 3)."""
    from parasurf.check import cross_check
    b = build(surface, solid=solid)
    cross_check(surface, b, samples=(16, 16), solid=solid)        # imports and first calls out of the timing
    sec, r = _best(lambda: cross_check(surface, b, samples=(WHOLE, WHOLE), solid=solid), 3)
    per = sec / r.n_points * 1e6
    fixed = r.timings.get("measures", 0.0) + r.timings.get("validity", 0.0)
    parts = ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in r.timings.items() if k != "total")
    return {"bench": "check", "case": f"{label}: whole cross_check {WHOLE} x {WHOLE}", "library": "parasurf",
            "seconds": sec, "points": r.n_points, "points_per_s": r.n_points / sec, "ratio": None,
            "target": f"<= {WHOLE_TARGET_US:g} us/sample", "status": "PASS" if r.passed and per <= WHOLE_TARGET_US else "FAIL",
            "max_rel_diff": r.max_distance / r.size,
            "note": (f"{per:.2f} us/sample ({(sec - fixed) / r.n_points * 1e6:.2f} without the per-part area, "
                     f"volume and validity); {parts}")}


def run() -> list[dict]:
    rows: list[dict] = []
    sphere = ps.Sphere(2.0)
    _case("sphere", sphere, rows)
    _case("bicubic B-spline", _bspline_surface(), rows, ocp_subset=OCP_SUBSET_BSPLINE, repeats=3)
    _case("mug (B-spline profile revolved)", mug(), rows, ocp_subset=OCP_SUBSET_BSPLINE, repeats=3)
    for label, surface in (("sphere", sphere), ("mug", mug()), ("bicubic B-spline", _bspline_surface())):
        rows.append(_whole(label, surface))
    rows.append(_whole("capped B-spline vase (solid, 3 faces)", _vase(), solid=True))
    return rows


if __name__ == "__main__":
    for row in run():
        print(row)
