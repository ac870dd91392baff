"""Tests of parasurf.check.cross_check and the bulk evaluation in parasurf.kernel.evaluate.

The deliberate faults (a self-intersecting Ex. 6-3 revolution, a square swept along a too-tight
helix, a sphere moved by 1e-5 of its size, a radius wrong by 1e-5) must fail; the exact
constructions must pass. Several B-reps are built here directly with OCP / build123d, so the
check is tested independently of parasurf.brep.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.Geom import Geom_Ellipse, Geom_SurfaceOfLinearExtrusion, Geom_SurfaceOfRevolution
from OCP.GeomAPI import GeomAPI_PointsToBSpline
from OCP.gp import gp_Ax1, gp_Ax2, gp_Dir, gp_Elips, gp_Pnt, gp_Vec
from OCP.TColgp import TColgp_Array1OfPnt

import parasurf as ps
from parasurf.analytic import transforms
from parasurf.brep import build
from parasurf.check import CheckReport, cross_check
from parasurf.kernel import evaluate

SAMPLES = (24, 24)


def _ok(report: CheckReport):
    assert report.passed, report.reasons
    assert report.valid
    assert report.reasons == []


# -- passes --------------------------------------------------------------------------
def test_sphere_passes_exactly():
    s = ps.Sphere(2.0)
    r = cross_check(s, samples=SAMPLES)
    _ok(r)
    assert r.exact
    assert r.max_distance <= 1e-9 * r.size
    assert r.area_error <= 1e-9 and r.volume_error <= 1e-9
    assert abs(r.area_analytic - 4 * math.pi * 4) <= 1e-12 * 16 * math.pi
    assert abs(r.volume_analytic - 4 / 3 * math.pi * 8) <= 1e-12 * 32
    assert r.counts["degenerate"] >= 2 * SAMPLES[1]      # the two poles, one row each
    assert r.max_normal_angle <= 1e-6 and r.max_curvature_error <= 1e-6


def test_cylinder_passes():
    r = cross_check(ps.Cylinder(1.5, 4.0), samples=SAMPLES)
    _ok(r)
    assert r.volume_analytic is None
    assert abs(r.area_analytic - 2 * math.pi * 1.5 * 4.0) <= 1e-12 * r.area_analytic


def test_torus_passes():
    r = cross_check(ps.Torus(0.0, 3.0, 1.0, 1.0), samples=SAMPLES)
    _ok(r)
    assert abs(r.volume_brep - 2 * math.pi ** 2 * 3.0) <= 1e-9 * r.volume_brep


def test_bspline_surface_passes():
    rng = np.random.default_rng(7)
    u, v = np.meshgrid(np.linspace(0, 4, 5), np.linspace(0, 3, 6), indexing="ij")
    net = np.stack([u, v, 0.3 * np.sin(u) * np.cos(v) + 0.05 * rng.standard_normal(u.shape)], -1)
    s = ps.BSplineSurface(net, degree_u=3, degree_v=2)
    r = cross_check(s, samples=SAMPLES)
    _ok(r)
    assert r.counts["faces"] == 1


def test_cylinder_built_by_build123d_with_caps_compares_like_with_like():
    from build123d import Plane, Solid
    # the analytic cylinder is open; the solid adds two discs that carry no interior sample
    shape = Solid.make_cylinder(1.5, 4.0, Plane.YZ)   # axis along +x, as Cylinder
    r = cross_check(ps.Cylinder(1.5, 4.0), shape, samples=SAMPLES)
    _ok(r)
    assert r.counts["faces"] == 3 and r.counts["carrying_faces"] == 1
    assert r.volume_analytic is None and r.volume_brep is not None


def test_approximated_helical_sweep_passes_within_its_tolerance():
    sq = ps.Polyline([[-0.5, 2.5, 0], [0.5, 2.5, 0], [0.5, 3.5, 0], [-0.5, 3.5, 0]], closed=True)
    s = ps.Sweep.helical(sq, (0, 0, 0), (1, 0, 0), 3.0, 1.0)
    r = cross_check(s, samples=(16, 24))
    _ok(r)
    assert not r.exact
    # the fit records what it measured (tighter since the fits refine where their error is: 7.4e-9
    # here, under 1e-9 of the size); the check holds the B-rep to that recorded figure
    assert 0 < r.max_distance <= r.tolerance


# -- deliberate faults -----------------------------------------------------------------
def _ex63():
    # Ex. 6-3 about its own axis: ellipse a = 5, b = 1, major axis inclined i = pi/4 to the axis of
    # revolution through its centre. (The text's placement on the axis a0 a1 is a rigid motion.)
    return ps.Revolution(ps.Ellipse(5.0, 1.0).transform(transforms.rotate_z(math.pi / 4)))


def test_ex63_self_intersecting_revolution_fails_via_build():
    s = _ex63()
    b = build(s, solid=False)
    r = cross_check(s, b, samples=SAMPLES)
    assert not r.valid and not r.passed
    assert r.validity["self_intersection"] is True
    assert any("BRepAlgoAPI_Check" in x for x in r.reasons)
    # the geometry itself is exact: the failure is validity alone
    assert r.max_distance <= 1e-9 * r.size


def test_ex63_built_independently_as_one_face_fails():
    # one Geom_SurfaceOfRevolution face of the inclined ellipse (not parasurf.brep's construction)
    el = gp_Elips(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1), gp_Dir(math.cos(math.pi / 4), math.sin(math.pi / 4), 0)),
                  5.0, 1.0)
    face = BRepBuilderAPI_MakeFace(Geom_SurfaceOfRevolution(Geom_Ellipse(el), gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(1, 0, 0))),
                                   1e-7).Face()
    r = cross_check(_ex63(), face, samples=SAMPLES)
    assert not r.passed and not r.valid
    assert r.validity["brepcheck"] is True          # BRepCheck alone does not see it
    assert r.validity["self_intersection"] is True
    assert r.max_distance <= 1e-9 * r.size          # yet every sample lies on the face


@pytest.fixture(scope="module")
def tight_helix():
    """A 1 x 1 square advanced 0.5 per turn for 1.5 turns: successive turns overlap."""
    sq = ps.Polyline([[-0.5, 2.5, 0], [0.5, 2.5, 0], [0.5, 3.5, 0], [-0.5, 3.5, 0]], closed=True)
    s = ps.Sweep.helical(sq, (0, 0, 0), (1, 0, 0), 0.5, 1.5)
    return s, build(s)


def test_square_swept_along_too_tight_helix_fails(tight_helix):
    s, b = tight_helix
    r = cross_check(s, b, samples=(16, 24))
    assert not r.passed and not r.valid
    assert r.validity["self_intersection"] is True


def test_sphere_moved_by_1e5_of_size_fails():
    from build123d import Solid
    s = ps.Sphere(2.0)
    size = 4.0 * math.sqrt(3.0)         # bounding-box diagonal of the sphere
    shape = Solid.make_sphere(2.0).translate((1e-5 * size, 0, 0))
    r = cross_check(s, shape, samples=SAMPLES)
    assert r.valid and not r.passed
    assert any(x.startswith("max_distance") for x in r.reasons)
    # the moved sphere is 1e-5 size away at the points on the x axis (the poles)
    assert r.max_distance == pytest.approx(1e-5 * size, rel=1e-6)
    # size is the box diagonal of the samples, which need not reach the sphere's extremes
    assert 0.99 * size <= r.size <= size * (1 + 1e-12)
    # area and volume of a moved sphere are right: only the distance criterion fails
    assert r.area_error <= 1e-9 and r.volume_error <= 1e-9


def test_sphere_radius_wrong_by_1e5_fails_on_distance_area_and_volume():
    from build123d import Solid
    r = cross_check(ps.Sphere(2.0), Solid.make_sphere(2.0 * (1 + 1e-5)), samples=SAMPLES)
    assert r.valid and not r.passed
    assert r.max_distance == pytest.approx(2e-5, rel=1e-6)
    assert r.area_error == pytest.approx((1 + 1e-5) ** 2 - 1, rel=1e-6)
    assert r.volume_error == pytest.approx((1 + 1e-5) ** 3 - 1, rel=1e-6)
    assert sum(x.startswith(("max_distance", "area", "volume")) for x in r.reasons) == 3


def test_cylinder_radius_wrong_fails_and_translation_along_axis_is_caught_at_ends():
    from build123d import Plane, Solid
    c = ps.Cylinder(1.5, 4.0)
    r = cross_check(c, Solid.make_cylinder(1.5 * (1 + 1e-5), 4.0, Plane.YZ), samples=SAMPLES)
    assert not r.passed
    assert r.max_distance == pytest.approx(1.5e-5, rel=1e-6)
    # moved along its own axis: only the end rows are off (by at most the shift)
    shift = 1e-5 * r.size
    r2 = cross_check(c, Solid.make_cylinder(1.5, 4.0, Plane.YZ).translate((shift, 0, 0)),
                     samples=SAMPLES)
    assert not r2.passed
    assert 0 < r2.max_distance <= shift * (1 + 1e-9)


def test_wrong_normals_are_caught_where_positions_agree():
    # the B-rep of a plane is tilted about the sample line: distances vanish only on that line,
    # so here we instead compare a flat patch with a slightly bent one of the same boundary
    flat = ps.Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0])
    bent = ps.Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 1e-4])
    r = cross_check(flat, build(bent), samples=(16, 16))
    assert not r.passed
    assert r.max_normal_angle > 1e-6
    assert any(x.startswith("max_normal_angle") for x in r.reasons)


# -- the report ---------------------------------------------------------------------------
def test_report_to_dict_is_json_safe():
    r = cross_check(ps.Cylinder(1.0, 2.0), samples=(8, 8))
    d = r.to_dict()
    text = json.dumps(d, allow_nan=False)
    back = json.loads(text)
    assert back["volume_analytic"] is None
    assert back["samples"] == [8, 8]
    assert isinstance(back["timings"]["projection"], float)
    assert "distances" not in back
    full = json.loads(json.dumps(r.to_dict(per_sample=True), allow_nan=False))
    assert np.asarray(full["distances"]).shape == (8, 8)
    assert r.distances.shape == (8, 8) and np.max(r.distances) == r.max_distance
    for key in ("samples", "max_distance", "rms_distance", "max_normal_angle", "max_curvature_error",
                "area_analytic", "area_brep", "volume_analytic", "volume_brep", "valid", "passed",
                "size", "tolerance", "exact", "reasons", "timings"):
        assert key in back


def test_nan_becomes_none():
    from parasurf.check import _json_safe
    assert _json_safe({"a": np.float64("nan"), "b": [np.int64(3), np.inf], "c": np.bool_(True)}) == \
        {"a": None, "b": [3, None], "c": True}


def test_given_tolerance_makes_the_check_approximated():
    from build123d import Solid
    r = cross_check(ps.Sphere(2.0), Solid.make_sphere(2.0 * (1 + 1e-5)), samples=(8, 8), tolerance=1e-4)
    assert not r.exact and r.tolerance == 1e-4
    assert r.max_distance <= 1e-4
    assert r.passed, r.reasons


@pytest.mark.parametrize("kw,name", [
    ({"samples": (1, 8)}, "samples"), ({"samples": 8}, "samples"), ({"samples": (8, 2.5)}, "samples"),
    ({"tolerance": -1.0}, "tolerance"), ({"shape": "a sphere"}, "shape"),
])
def test_bad_arguments(kw, name):
    with pytest.raises(ValueError, match=name):
        cross_check(ps.Sphere(1.0), **kw)


def test_bad_surface():
    with pytest.raises(ValueError, match="surface"):
        cross_check("sphere")


# -- the bulk evaluator matches the kernel -------------------------------------------------
def _faces_for_evaluator_test():
    from build123d import Axis, Solid
    out = {}
    for name, s in [("sphere", Solid.make_sphere(2)), ("cyl", Solid.make_cylinder(1, 3)),
                    ("cone", Solid.make_cone(2, 1, 3)), ("torus", Solid.make_torus(3, 1))]:
        for i, f in enumerate(evaluate.faces_of(s.wrapped)):
            out[f"{name}{i}"] = f
        # the same, tilted and moved: no component of the frame is zero
        tilted = s.rotate(Axis((1, -2, 0.5), (0.3, 0.8, 0.5)), 37.0).translate((4, -3, 7))
        for i, f in enumerate(evaluate.faces_of(tilted.wrapped)):
            out[f"{name}{i}_tilted"] = f
    ax = gp_Ax2(gp_Pnt(0, 10, 0), gp_Dir(0, 0, 1), gp_Dir(math.cos(0.7), math.sin(0.7), 0))
    rev = Geom_SurfaceOfRevolution(Geom_Ellipse(gp_Elips(ax, 5.0, 1.0)), gp_Ax1(gp_Pnt(1, 2, 0), gp_Dir(1, 0.2, 0)))
    out["rev_ellipse"] = BRepBuilderAPI_MakeFace(rev, 1e-7).Face()
    arr = TColgp_Array1OfPnt(1, 6)
    for i in range(6):
        arr.SetValue(i + 1, gp_Pnt(i, 3 + math.sin(i), 0.3 * i))
    bc = GeomAPI_PointsToBSpline(arr).Curve()
    out["rev_bspline"] = BRepBuilderAPI_MakeFace(
        Geom_SurfaceOfRevolution(bc, gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(1, 0, 0))), 1e-7).Face()
    out["extrusion"] = BRepBuilderAPI_MakeFace(Geom_SurfaceOfLinearExtrusion(bc, gp_Dir(0.1, 0.2, 1)),
                                               0, 1, 0, 2, 1e-7).Face()
    for name, surf in [("paraboloid", ps.Paraboloid(0.5, 2.0)), ("hyperboloid", ps.Hyperboloid(1.0, 0.5, 1.0))]:
        for i, f in enumerate(evaluate.faces_of(build(surf).shape.wrapped)):
            out[f"{name}{i}"] = f
    net = np.stack(np.meshgrid(np.arange(4.0), np.arange(5.0), indexing="ij"), -1)
    net = np.concatenate([net, np.sin(net[..., :1]) * np.cos(net[..., 1:])], -1)
    w = 1 + 0.3 * np.sin(np.arange(20.0)).reshape(4, 5)
    nurbs = build(ps.BSplineSurface(net, degree_u=2, degree_v=3, weights=w)).shape
    out["nurbs"] = evaluate.faces_of(nurbs.wrapped)[0]
    return out


def test_bulk_evaluator_matches_kernel_d2():
    rng = np.random.default_rng(1)
    for name, f in _faces_for_evaluator_test().items():
        fg = evaluate.face_geometry(f)
        assert fg.evaluate is not None, name
        umin, umax, vmin, vmax = fg.bounds
        U, V = rng.uniform(umin, umax, 12), rng.uniform(vmin, vmax, 12)
        ours = fg.evaluate(U, V, 2)
        scale = max(1.0, float(np.linalg.norm(fg.box[1] - fg.box[0])))
        for k in range(12):
            P, d1u, d1v, d2u, d2v, d2uv = gp_Pnt(), gp_Vec(), gp_Vec(), gp_Vec(), gp_Vec(), gp_Vec()
            fg.surface.D2(float(U[k]), float(V[k]), P, d1u, d1v, d2u, d2v, d2uv)
            ref = [evaluate._xyz(x) for x in (P, d1u, d1v, d2u, d2uv, d2v)]
            for m in range(6):
                assert np.linalg.norm(ours[m][k] - ref[m]) <= 1e-11 * scale * 10, (name, m)


def test_bspline_evaluation_gathers_alike_with_and_without_the_span_table(monkeypatch):
    """The active points come from a table of span pairs on small surfaces and are gathered per point
    on large ones: both give the same numbers, on the rational NURBS and the paraboloid's patch."""
    rng = np.random.default_rng(4)
    faces = _faces_for_evaluator_test()
    for name in ("nurbs", "paraboloid0"):
        umin, umax, vmin, vmax = evaluate.face_geometry(faces[name]).bounds
        U, V = rng.uniform(umin, umax, 20000), rng.uniform(vmin, vmax, 20000)   # several blocks
        tabled = evaluate.face_geometry(faces[name]).evaluate(U, V, 2)
        monkeypatch.setattr(evaluate, "_TABLE_LIMIT", 0)
        gathered = evaluate.face_geometry(faces[name]).evaluate(U, V, 2)
        monkeypatch.undo()
        for a, b in zip(tabled, gathered):
            np.testing.assert_array_equal(a, b)


def test_face_boxes_enclose_their_faces():
    """Every face's box (its geometry's own where it has one: poles, a turned sector, a torus's
    radii) holds a dense grid of the face's points, on faces in tilted frames and on part turns."""
    from OCP.BRep import BRep_Tool

    from parasurf.analytic.surfaces.mug import mug

    faces = dict(_faces_for_evaluator_test())
    for i, f in enumerate(evaluate.faces_of(build(mug(), solid=True).topods)):
        faces[f"mug{i}"] = f
    # a profile off the axis's half planes (the whole turn's box) and one in a half plane through a
    # tilted axis (the turned sector's box), each over part turns
    arr = TColgp_Array1OfPnt(1, 6)
    for i in range(6):
        arr.SetValue(i + 1, gp_Pnt(1.0 + i, 0.3 * i, 3.0 + math.sin(i) + 0.2 * i))
    planar = Geom_SurfaceOfRevolution(GeomAPI_PointsToBSpline(arr).Curve(),
                                      gp_Ax1(gp_Pnt(1.0, 0.0, 0.0), gp_Dir(1.0, 0.3, 0.2)))
    twisted = BRep_Tool.Surface_s(faces["rev_bspline"])
    turns = {"part_turn": (0.3, 2.0), "past_the_seam": (5.0, 7.1), "narrow": (1.2, 1.25), "across": (-2.5, 2.5)}
    for name, (lo, hi) in turns.items():
        faces[f"twisted_{name}"] = BRepBuilderAPI_MakeFace(twisted, lo, hi, 0.1, 4.9, 1e-7).Face()
        faces[f"planar_{name}"] = BRepBuilderAPI_MakeFace(planar, lo, hi, 0.0, 1.0, 1e-7).Face()
    own = 0
    for name, f in faces.items():
        fg = evaluate.face_geometry(f)
        if fg.kind in ("plane", "cylinder", "cone", "sphere") and not evaluate.is_untrimmed(fg):
            continue    # OCCT's box of the trimmed face: the UV rectangle's corners lie outside it
        own += fg.kind in ("bspline", "bezier", "revolution", "torus", "extrusion")
        umin, umax, vmin, vmax = fg.bounds
        U, V = np.meshgrid(np.linspace(umin, umax, 161), np.linspace(vmin, vmax, 161), indexing="ij")
        points = fg.evaluate(U.ravel(), V.ravel(), 0)[0]
        scale = float(np.linalg.norm(fg.box[1] - fg.box[0]))
        assert np.all(points >= fg.box[0] - 1e-12 * scale) and np.all(points <= fg.box[1] + 1e-12 * scale), name
    assert own >= 12   # two tori, the paraboloids and hyperboloid, the NURBS, the mug, the turns


def test_bulk_projection_finds_kernel_foot_points():
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    rng = np.random.default_rng(2)
    for name, f in _faces_for_evaluator_test().items():
        fg = evaluate.face_geometry(f)
        size = float(np.linalg.norm(fg.box[1] - fg.box[0]))
        umin, umax, vmin, vmax = fg.bounds
        # points near the face: on it, displaced along the normal by 1e-3 size
        U = rng.uniform(umin + 0.1 * (umax - umin), umax - 0.1 * (umax - umin), 10)
        V = rng.uniform(vmin + 0.1 * (vmax - vmin), vmax - 0.1 * (vmax - vmin), 10)
        S, Su, Sv = fg.evaluate(U, V, 1)
        n = np.cross(Su, Sv)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        P = S + 1e-3 * size * n
        Uf, Vf, d, clipped, conv = evaluate.project(fg, P, None, size)
        for k in range(10):
            pr = GeomAPI_ProjectPointOnSurf(gp_Pnt(*P[k]), fg.surface, umin, umax, vmin, vmax)
            assert abs(d[k] - pr.LowerDistance()) <= 1e-9 * size, name
        assert np.allclose(d, 1e-3 * size, rtol=1e-6, atol=1e-9 * size), name


# -- more passes: B-spline revolutions, moved surfaces, thickened faces -------------------------
def test_mug_bspline_revolution_passes_at_1e9_area_and_volume():
    # GProp's own area/volume of this face are 4e-8 / 3e-8 off; the check integrates the face
    from parasurf.analytic.surfaces.mug import mug
    m = mug()
    r = cross_check(m, samples=(48, 16))
    _ok(r)
    assert r.area_error <= 1e-9 and r.volume_error <= 1e-9
    assert r.measures["area_method"] == ["quadrature"] and r.measures["volume_method"] == ["quadrature"]


@pytest.mark.parametrize("matrix", [transforms.rotate_z(0.4) @ transforms.translate(1, 2, 3), transforms.scale(2.0, 1.0, 0.5)])
def test_transformed_sphere_passes(matrix):
    s = ps.Sphere(1.5).transform(matrix)
    r = cross_check(s, samples=SAMPLES)
    _ok(r)
    det = abs(np.linalg.det(np.asarray(matrix)[:3, :3]))
    assert abs(r.volume_brep - det * 4 / 3 * math.pi * 1.5 ** 3) <= 1e-9 * r.volume_brep


def test_thickened_patch_compares_the_carrying_face_only():
    s = ps.Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0.5])
    r = cross_check(s, build(s, thickness=0.1), samples=(12, 12))
    _ok(r)
    assert r.counts["faces"] == 6 and r.counts["carrying_faces"] == 1
    assert r.volume_analytic is None and r.volume_brep > 0


def test_brep_volume_of_capped_cylinder_is_exact():
    from build123d import Plane, Solid
    r = cross_check(ps.Cylinder(1.5, 4.0), Solid.make_cylinder(1.5, 4.0, Plane.YZ), samples=(8, 8))
    assert r.measures["volume_method"] == ["quadrature"]
    assert abs(r.volume_brep - math.pi * 1.5 ** 2 * 4.0) <= 1e-12 * r.volume_brep


def test_self_intersection_timeout_is_reported_not_hidden(tight_helix):
    # the Boolean check of this self-intersecting sweep takes seconds; 0.05 s cannot finish it
    s, b = tight_helix
    r = cross_check(s, b, samples=(8, 8), self_intersection_timeout=0.05)
    assert r.validity["timed_out"] is True
    assert r.validity["self_intersection"] is None
    assert not r.valid and not r.passed
    assert any("timed out" in x for x in r.reasons)


def test_face_integrals_and_untrimmed_test():
    from build123d import Face, Plane, Solid
    sphere_face = evaluate.face_geometry(evaluate.faces_of(Solid.make_sphere(1.25).wrapped)[0])
    assert evaluate.is_untrimmed(sphere_face)
    a, flux, _ = evaluate.face_integrals(sphere_face)
    assert abs(a - 4 * math.pi * 1.25 ** 2) <= 1e-13 * a
    assert abs(abs(flux) / 3 - 4 / 3 * math.pi * 1.25 ** 3) <= 1e-13 * a
    torus_face = evaluate.face_geometry(evaluate.faces_of(Solid.make_torus(3.0, 0.5).wrapped)[0])
    assert abs(evaluate.face_integrals(torus_face)[0] - 4 * math.pi ** 2 * 3.0 * 0.5) <= 1e-13 * 60
    holed = Face.make_rect(4, 4) - Face.make_rect(1, 1)
    assert not evaluate.is_untrimmed(evaluate.face_geometry(evaluate.faces_of(holed.wrapped)[0]))
    disc = Solid.make_cylinder(1.0, 1.0).faces().filter_by(Plane.XY)[0]
    assert not evaluate.is_untrimmed(evaluate.face_geometry(disc.wrapped))


def test_gauss_panels_no_longer_than_pi_integrate_low_trigonometric_polynomials():
    # the claim face_integrals rests on for the directions it does not refine: 16-node
    # Gauss-Legendre integrates cos(k U + c), k <= 4, on panels of length <= pi to rounding
    # (the integrals written by hand), and not on one panel of 2 pi (1e-10 for k = 4)
    from parasurf.analytic import quadrature
    for lo, length in [(0.0, 2 * math.pi), (-1.3, math.pi), (0.4, 4.0), (2.0, 0.25)]:
        hi = lo + length
        x, w = quadrature.rule(lo, hi, [], evaluate._turn_panels(lo, hi))
        for k in range(1, 5):
            for c in (0.0, 0.3, -1.1):
                exact = (math.sin(k * hi + c) - math.sin(k * lo + c)) / k
                assert abs(w @ np.cos(k * x + c) - exact) <= 1e-15 * length
    x, w = quadrature.rule(0.0, 2 * math.pi, [], 1)
    assert abs(w @ np.cos(4 * x)) > 1e-11


def test_refine_spans_leaves_fixed_directions_as_they_start():
    from parasurf.analytic import quadrature
    asked = []

    def pair_sums(u_pieces, v_pieces):
        asked.append(([p for *_, p in u_pieces], [p for *_, p in v_pieces]))
        return np.full((len(u_pieces), len(v_pieces), 1), 1.0 / v_pieces[0][2])   # changes with v only

    value, conv = quadrature.refine_spans(pair_sums, ([0.0, 1.0], [0.0, 1.0]), (3, 1),
                                          lambda change, total, share: abs(change[0]) < 0.2, fixed=(True, False))
    # by 0.125 from 4 to 8 panels in v, below 0.2; u never doubled
    assert conv and value[0] == 1 / 8 and {u for us, _ in asked for u in us} == {3}
    assert [v for _, vs in asked for v in vs] == [1, 2, 4, 8]


def _reference_sums(fg, rule_u, rule_v, centre):
    """The 15 sums of face_integrals on one fixed grid of rules, written out independently of
    kernel.evaluate's integrands: [area, flux, |flux|, vector, first, linear, square] about centre."""
    (us, wu), (vs, wv) = rule_u, rule_v
    out = np.zeros(15)
    for rows, (S, Su, Sv) in evaluate.grid_blocks(fg, us, vs, 1):
        n = np.cross(Su, Sv)
        d = S - centre
        a = np.sqrt(np.einsum("ij,ij->i", n, n))
        f = np.einsum("ij,ij->i", d, n)
        w = np.einsum("i,j->ij", wu[rows], wv).ravel()
        out[0:3] += [w @ a, w @ f, w @ np.abs(f)]
        out[3:6] += w @ n
        out[6:9] += (w * a) @ d
        out[9:12] += w @ (d * n)
        out[12:15] += w @ (d * d * n)
    return out


def _face(surface, *bounds):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    return evaluate.face_geometry(BRepBuilderAPI_MakeFace(surface, *bounds, 1e-7).Face())


def test_faces_turned_or_slid_are_integrated_exactly_where_they_are_and_refined_elsewhere():
    from OCP.Geom import Geom_ConicalSurface, Geom_ToroidalSurface
    from OCP.gp import gp_Ax3

    from parasurf.analytic import quadrature
    faces = {name: evaluate.face_geometry(f) for name, f in _faces_for_evaluator_test().items()}
    kinds = {"cylinder": (2, 1), "cone": (2, 1), "torus": (2, 2), "revolution": (2, 0), "extrusion": (0, 1)}
    seen = set()
    for name, fg in faces.items():
        if fg.kind in kinds:
            assert fg.exact == kinds[fg.kind], name
            seen.add(fg.kind)
        elif fg.kind == "sphere":
            assert fg.exact == (2, 1), name      # V over [-pi/2, pi/2]: one panel
            seen.add(fg.kind)
        elif fg.kind in ("bspline", "bezier", "plane"):
            assert fg.exact == (0, 0), name
    assert seen == set(kinds) | {"sphere"}
    frame = gp_Ax3(gp_Pnt(1, 2, 3), gp_Dir(0.2, -0.3, 1.0))
    # a cone face across its apex (R + V sin a changes sign) and a spindle torus (R < r):
    # |N| has a kink in V there, which only refinement handles
    across = _face(Geom_ConicalSurface(frame, 0.4, 1.0), 0.0, 2 * math.pi, -3.0, 2.0)
    off = _face(Geom_ConicalSurface(frame, 0.4, 1.0), 0.0, 2 * math.pi, -2.0, 2.0)
    spindle = _face(Geom_ToroidalSurface(frame, 1.0, 1.5), 0.0, math.pi, 0.0, 2 * math.pi)
    assert across.exact == (2, 0) and off.exact == (2, 1) and spindle.exact == (1, 0)
    faces.update(across=across, off=off, spindle=spindle)
    # every figure against a fine fixed rule (8 panels of 16 nodes per span each way)
    for name, fg in faces.items():
        if fg.evaluate is None or fg.kind == "plane" or not any(fg.exact):
            continue
        area, flux, vector = evaluate.face_integrals(fg)
        m = evaluate.face_moments(fg)
        umin, umax, vmin, vmax = fg.bounds
        bu, bv = evaluate.face_breaks(fg)
        if fg.kind in ("cone", "torus") and not all(fg.exact):
            # the reference's own panel edges at the kink: the apex, or where R + r cos V = 0
            kink = [x for x in _kinks(fg) if vmin < x < vmax]
            assert len(bv) == len(kink) and np.allclose(bv, sorted(kink)), name
        u_rule, v_rule = quadrature.rule(umin, umax, bu, 8), quadrature.rule(vmin, vmax, bv, 8)
        ref = _reference_sums(fg, u_rule, v_rule, m.centre)
        size = float(np.linalg.norm(fg.box[1] - fg.box[0]))
        assert abs(area - ref[0]) <= 1e-13 * ref[0], name
        assert abs(flux - (ref[1] + m.centre @ ref[3:6])) <= 1e-13 * ref[0] * (size + np.linalg.norm(m.centre)), name
        assert np.abs(vector - ref[3:6]).max() <= 1e-13 * ref[0], name
        assert np.abs(m.first - ref[6:9]).max() <= 1e-13 * ref[0] * size, name
        assert np.abs(m.linear - ref[9:12]).max() <= 1e-13 * ref[0] * size, name
        assert np.abs(m.square - ref[12:15]).max() <= 1e-13 * ref[0] * size ** 2, name


def test_cone_feet_on_either_nappe_and_across_the_apex():
    # OCCT's cone runs through its apex: a face on the far nappe (R + V sin a < 0) or across it
    # gets its points' feet back, not their mirror images on the near nappe
    from OCP.Geom import Geom_ConicalSurface
    from OCP.gp import gp_Ax3

    from parasurf.kernel import project
    frame = gp_Ax3(gp_Pnt(1, 2, 3), gp_Dir(0.2, -0.3, 1.0))
    surface = Geom_ConicalSurface(frame, 0.4, 1.0)           # apex at V = -1 / sin(0.4) = -2.57
    rng = np.random.default_rng(3)
    for v0, v1 in [(0.5, 4.0), (-9.0, -3.0), (-6.0, 2.0)]:
        fg = _face(surface, 0.0, 2 * math.pi, v0, v1)
        u = rng.uniform(0.0, 2 * math.pi, 400)
        v = rng.uniform(v0, v1, 400)
        points = fg.derivatives(u, v, 0)[0]
        U, V, dist, clipped, _ = project.project(fg, points, None, 10.0)
        assert dist.max() <= 1e-12 * 10 and not clipped.any(), (v0, v1)
        assert np.abs(V - v).max() <= 1e-12 * 10, (v0, v1)


def test_revolved_line_through_the_axis_is_matched_on_both_cones():
    # the line (-60, 25) -> (90, -40) crosses the x axis at t = 25/65: two cones tip to tip,
    # built as two faces on one conical surface. Lateral areas pi r s of the two cones.
    s = ps.Revolution(ps.Line([-60, 25, 0], [90, -40, 0]))
    r = cross_check(s, build(s, solid=False), samples=(40, 40))
    apex = np.array([-60 + 150 * 25 / 65, 0.0])
    s1, s2 = np.hypot(*(np.array([-60.0, 25.0]) - apex)), np.hypot(*(np.array([90.0, -40.0]) - apex))
    assert abs(r.area_brep - math.pi * (25 * s1 + 40 * s2)) <= 1e-12 * r.area_brep
    assert r.max_distance <= 1e-12 * r.size and r.coverage.fraction == 1.0
    assert [x.split(":")[0] for x in r.reasons] == ["BRepAlgoAPI_Check"]     # the tips touch: as the text says


def _kinks(fg):
    """V where |N| of a cone or spindle torus face vanishes (written from their parametrisations)."""
    from OCP.GeomAdaptor import GeomAdaptor_Surface
    ad = GeomAdaptor_Surface(fg.surface)
    if fg.kind == "cone":
        g = ad.Cone()
        return [-g.RefRadius() / math.sin(g.SemiAngle())]
    g = ad.Torus()
    c = math.acos(-g.MajorRadius() / g.MinorRadius())
    return [c, 2 * math.pi - c]


def test_square_patch_on_a_box_face_finds_the_face_among_six():
    from build123d import Solid
    # the top face of a 2 x 3 x 1 box at z = 1; the analytic square covers it exactly
    sq = ps.Bilinear([0, 0, 1], [0, 3, 1], [2, 0, 1], [2, 3, 1])
    r = cross_check(sq, Solid.make_box(2, 3, 1), samples=(12, 12))
    _ok(r)
    assert r.counts["faces"] == 6 and r.counts["carrying_faces"] == 1
    assert abs(r.area_brep - 6.0) <= 1e-12 * 6


def test_seeded_and_unseeded_projection_agree():
    u, v = np.meshgrid(np.linspace(0, 4, 6), np.linspace(0, 3, 5), indexing="ij")
    net = np.stack([u, v, 0.4 * np.sin(u) * np.cos(1.3 * v)], -1)
    s = ps.BSplineSurface(net, degree_u=3, degree_v=3)
    b = build(s)
    assert b.face_param is not None
    seeded = cross_check(s, b, samples=(20, 20))
    bare = cross_check(s, b.shape, samples=(20, 20))      # no face_param: grid seeds
    _ok(seeded)
    _ok(bare)
    assert abs(seeded.max_distance - bare.max_distance) <= 1e-12 * seeded.size


def test_tolerances_argument():
    from build123d import Solid

    from parasurf.analytic.base import Tolerances
    shape = Solid.make_sphere(2.0 * (1 + 1e-8))
    assert not cross_check(ps.Sphere(2.0), shape, samples=(8, 8)).passed
    loose = Tolerances(distance=1e-7)
    r = cross_check(ps.Sphere(2.0), shape, samples=(8, 8), tolerances=loose)
    assert r.passed, r.reasons
    assert r.bounds["distance"] == pytest.approx(1e-7 * r.size)
    with pytest.raises(ValueError, match="tolerances"):
        cross_check(ps.Sphere(2.0), shape, tolerances={"distance": 1e-7})


def test_projection_recovers_from_bad_seeds():
    # seeds that point at the wrong place must not survive: the grid takes over where they miss
    u, v = np.meshgrid(np.linspace(0, 4, 6), np.linspace(0, 3, 5), indexing="ij")
    s = ps.BSplineSurface(np.stack([u, v, 0.4 * np.sin(u) * np.cos(1.3 * v)], -1))
    fg = evaluate.face_geometry(evaluate.faces_of(build(s).shape.wrapped)[0])
    (u0, u1), (v0, v1) = s.domain
    uu, vv = np.meshgrid(np.linspace(u0, u1, 15), np.linspace(v0, v1, 15), indexing="ij")
    P = s.evaluate(uu, vv).reshape(-1, 3)
    size = float(np.linalg.norm(P.max(0) - P.min(0)))
    good = np.asarray(build(s).face_param(uu.ravel(), vv.ravel()))
    bad = good.copy()
    bad[::2] = good[::-1][::2]                       # half the seeds belong to other points
    for seeds in (good, bad):
        U, V, d, _, conv = evaluate.project(fg, P, (seeds[:, 0], seeds[:, 1]), size)
        assert np.all(conv)
        assert np.max(d) <= 1e-12 * size
        assert np.allclose(np.stack([U, V], -1), good, atol=1e-9)


def test_ruled_surface_with_a_cusp_passes_area_at_1e9():
    # Sec. 6-8: P(0, w) has a cusp at w = 1/2, so |Q_u x Q_w| vanishes like the distance to the
    # corner point (0, 1/2); both integrals are graded towards it (GProp alone is 4e-6 off)
    c0 = ps.BezierCurve([[0, 0, 0], [2.5, 2, 0], [-0.5, 0, 0], [3, 2, 0]])
    c1 = ps.BezierCurve([[0, 0, 6], [1, 2, 6], [2, 0, 6], [3, 2, 6]])
    s = ps.Ruled(c0, c1)
    r = cross_check(s, samples=(12, 12))
    _ok(r)
    assert r.area_error <= 1e-9
    assert r.measures["area_method"] == ["quadrature"]


def test_bspline_with_one_pole_moved_by_1e5_of_size_fails():
    from scipy.interpolate import BSpline as SciBSpline
    u, v = np.meshgrid(np.linspace(0, 4, 6), np.linspace(0, 3, 5), indexing="ij")
    net = np.stack([u, v, 0.05 * np.sin(u) * np.cos(v)], -1)      # a nearly flat sheet
    s = ps.BSplineSurface(net)
    r0 = cross_check(s, samples=(17, 17))
    _ok(r0)
    moved = net.copy()
    delta = 1e-5 * r0.size
    moved[2, 2, 2] += delta                                        # along z, ~ the normal
    r = cross_check(s, build(ps.BSplineSurface(moved)), samples=(17, 17))
    assert not r.passed and any(x.startswith("max_distance") for x in r.reasons)
    # expected: delta * max N_2(u) N_2(v) over the samples, the basis from scipy (independent)
    (u0, u1), (v0, v1) = s.domain
    ku, kv = np.asarray(s.knots_u), np.asarray(s.knots_v)
    us, vs = np.unique(r.us), np.unique(r.vs)                      # where the check sampled
    assert len(us) == 17 and len(vs) == 17
    nu = SciBSpline.basis_element(ku[2:2 + 5], extrapolate=False)(us)
    nv = SciBSpline.basis_element(kv[2:2 + 5], extrapolate=False)(vs)
    expected = delta * np.nanmax(np.outer(np.nan_to_num(nu), np.nan_to_num(nv)))
    assert r.max_distance == pytest.approx(expected, rel=1e-3)


def test_samples_stagger_off_uniform_fit_nodes():
    """A B-rep that matches the surface only at uniform nodes must not pass on those nodes."""
    from parasurf.check import _sample_params
    t = _sample_params(0.0, 1.0, 33)
    assert t[0] == 0.0 and t[-1] == 1.0 and np.all(np.diff(t) > 0)
    for nodes in (17, 33, 65, 129):                               # uniform / dyadic fit grids
        grid = np.linspace(0.0, 1.0, nodes)
        gap = np.min(np.abs(t[1:-1, None] - grid[None, :]), axis=1)
        assert gap.min() > 1e-3 / (nodes - 1)


# -- the stages' own pieces -------------------------------------------------------------------
def test_build_that_says_it_self_intersects_is_not_valid():
    # The decision is the build's field, not a reading of its notes: a sound sphere whose build
    # says "self-intersecting" fails validity with that reason.
    import dataclasses
    b = dataclasses.replace(build(ps.Sphere(1.0)), self_intersecting=True)
    r = cross_check(ps.Sphere(1.0), b, samples=(8, 8))
    assert not r.valid and not r.passed
    assert r.validity["self_intersection"] is True
    assert any("BrepBuild.self_intersecting" in x for x in r.reasons)
    assert r.max_distance <= 1e-9 * r.size           # the geometry itself is right


def test_bounds_follow_the_tolerances_table():
    from parasurf.check.bounds import bounds
    from parasurf.tolerances import Tolerances
    t = Tolerances()
    exact = bounds(t, 2.0, True)
    assert exact.to_dict() == {"distance": 2e-9, "area_rel": 1e-9, "volume_rel": 1e-9, "normal_angle": 1e-6,
                               "curvature": 1e-6}
    # recorded fit tolerance 2e-6 on size 2: relative 1e-6; area 10 x, angle 1000 x (module table)
    fit = bounds(t, 2.0, False, recorded=2e-6)
    assert fit.to_dict() == pytest.approx({"distance": 2e-6, "area_rel": 1e-5, "volume_rel": 1e-5,
                                           "normal_angle": 1e-3, "curvature": 0.05})
    given = bounds(t, 2.0, True, given=1e-4)       # a given bound makes the check approximated
    assert not given.exact and given.distance == 1e-4
    strict = bounds(Tolerances(curvature_error=1e-8, angle=1e-7), 2.0, True)
    assert (strict.curvature, strict.normal_angle) == (1e-8, 1e-7)


def test_props_is_one_integrator_with_error_estimates():
    # Closed forms of a sphere of radius 1.5: area 4 pi r^2, volume 4/3 pi r^3.
    from build123d import Solid

    from parasurf.kernel import props
    shape = Solid.make_sphere(1.5).wrapped
    p = props.props(shape)
    area, volume = 4 * math.pi * 1.5 ** 2, 4 / 3 * math.pi * 1.5 ** 3
    assert abs(p.area - area) <= 1e-12 * area and abs(p.volume - volume) <= 1e-12 * volume
    assert 0 < p.area_error <= 1e-9 * area and 0 < p.volume_error <= 1e-9 * volume
    faces = [evaluate.face_geometry(f) for f in evaluate.faces_of(shape)]
    per_face = [props.face_area(f) for f in faces]
    assert [f.method for f in per_face] == ["quadrature"]
    assert sum(f.area for f in per_face) == p.area   # the check's figure is the export's
    solid = props.solid_volume(props.topo.solids(shape)[0], faces)
    assert solid.method == "quadrature" and solid.volume == p.volume


# -- the solid's figures (issue 8) ------------------------------------------------------
#: a flanged bushing: bore 5, shank 7 x 15 long, flange 12 x 3 thick, as a closed meridian polygon
BUSHING = [(5, 0, 0), (12, 0, 0), (12, 0, 3), (7, 0, 3), (7, 0, 15), (5, 0, 15)]


def _bushing_closed_forms() -> tuple[float, float]:
    # Pappus on the two rectangles of the meridian (flange r 5..12 x z 0..3, shank r 5..7 x z 3..15);
    # area: three cylinders (r 12 x 3, r 7 x 12, bore r 5 x 15) and three annuli (bottom 5..12,
    # the flange's top 7..12, the shank's end 5..7)
    volume = math.pi * ((12 ** 2 - 5 ** 2) * 3 + (7 ** 2 - 5 ** 2) * 12)
    area = (2 * math.pi * (12 * 3 + 7 * 12 + 5 * 15)
            + math.pi * ((12 ** 2 - 5 ** 2) + (12 ** 2 - 7 ** 2) + (7 ** 2 - 5 ** 2)))
    return volume, area


@pytest.mark.parametrize("grid", [(2, 2), (5, 5), (64, 64)])
def test_samples_cap_only_sampling_never_what_is_measured(grid):
    # a revolved polyline bushing: its area and volume are the solid's over all faces, whatever the grid
    s = ps.Revolution(ps.Polyline(BUSHING, closed=True), axis_point=(0, 0, 0), axis_direction=(0, 0, 1))
    r = cross_check(s, samples=grid, solid="auto")
    _ok(r)
    volume, area = _bushing_closed_forms()
    assert r.measures["scope"] == "solid" and r.measures["analytic_method"] == "pappus"
    assert r.counts["measured_faces"] == r.counts["faces"]
    assert abs(r.volume_analytic - volume) <= 1e-12 * volume and abs(r.area_analytic - area) <= 1e-12 * area
    assert abs(r.volume_brep - volume) <= 1e-9 * volume and abs(r.area_brep - area) <= 1e-9 * area


def _frustum_wall(r1, r2, h, t, n_r, n_z):
    """Volume and area of a conical wall: the meridian segment (r1, 0) -> (r2, h) offset by t along the
    unit normal (n_r, n_z). Pappus on the t x L rectangle; two conical sheets and two conical rim bands."""
    slant = math.hypot(r2 - r1, h)
    o1, o2 = r1 + t * n_r, r2 + t * n_r
    volume = 2 * math.pi * (slant * t) * (0.5 * (r1 + r2) + 0.5 * t * n_r)
    area = math.pi * (r1 + r2) * slant + math.pi * (o1 + o2) * slant + math.pi * (r1 + o1) * t + math.pi * (r2 + o2) * t
    return volume, area


def test_thickened_frustum_is_held_to_steiner_and_its_closed_form():
    s = ps.Revolution(ps.Line([20, 0, 0], [12, 0, 15]), axis_point=(0, 0, 0), axis_direction=(0, 0, 1))
    n = s.normal(0.5, 0.0)                     # in the xz plane: (n_r, 0, n_z)
    volume, area = _frustum_wall(20, 12, 15, 1.5, n[0], n[2])
    r = cross_check(s, samples=(8, 8), thickness=1.5)
    _ok(r)
    assert r.measures["scope"] == "solid" and r.measures["analytic_method"] == "steiner"
    assert abs(r.volume_analytic - volume) <= 1e-12 * volume and abs(r.area_analytic - area) <= 1e-12 * area
    assert abs(r.volume_brep - volume) <= 1e-9 * volume


def test_solid_figures_fail_a_solid_that_is_not_the_formulas():
    # a 1.5 mm wall checked as the 1.6 mm wall it was said to be: the mid-surface is right (the
    # distances pass), the solid's volume and area are not
    s = ps.Revolution(ps.Line([20, 0, 0], [12, 0, 15]), axis_point=(0, 0, 0), axis_direction=(0, 0, 1))
    r = cross_check(s, build(s, thickness=1.5), samples=(8, 8), thickness=1.6)
    assert not r.passed and r.max_distance <= r.tolerance
    assert any(x.startswith("volume: the solid's formulas") for x in r.reasons), r.reasons
    assert any(x.startswith("area: the solid's formulas") and "(all 4 faces)" in x for x in r.reasons), r.reasons


def test_no_formula_for_the_solid_falls_back_to_the_surface_with_a_note():
    # a square sheet said to be made "auto" but handed a box: no formula closes the sheet into that
    # solid, so the sheet is compared with the face carrying it, and a note says why
    from build123d import Solid
    sq = ps.Bilinear([0, 0, 1], [0, 3, 1], [2, 0, 1], [2, 3, 1])
    r = cross_check(sq, Solid.make_box(2, 3, 1), samples=(12, 12), solid="auto")
    _ok(r)
    assert r.measures["scope"] == "carrying faces" and r.volume_analytic is None
    assert abs(r.area_brep - 6.0) <= 1e-12 * 6
    assert any(n.startswith("no formula for the solid's volume and area") for n in r.notes), r.notes


def test_offset_samples_are_the_parallel_surface():
    # the sphere of radius 2 offset by 0.5 along its normal is the sphere of radius 2 + 0.5 s, s = +1 when
    # the normal points out: same points, normals and curvatures (Eq. 6-45 to 6-48 on each)
    from parasurf.check.sample import offset, sample
    from parasurf.tolerances import DEFAULT_TOLERANCES
    s = ps.Sphere(2.0)
    grid = (9, 7)
    base = sample(s, grid, DEFAULT_TOLERANCES)
    out = float(np.sign(s.normal(0.7, 0.4) @ s.evaluate(0.7, 0.4)))
    moved = offset(base, s, 0.5)
    bigger = sample(ps.Sphere(2.0 + 0.5 * out), grid, DEFAULT_TOLERANCES)
    assert np.max(np.linalg.norm(moved.points - bigger.points, axis=-1)) <= 1e-12
    ok = ~bigger.degenerate
    assert np.allclose(moved.mean[ok], bigger.mean[ok], rtol=1e-12, atol=0)
    assert np.allclose(moved.gaussian[ok], bigger.gaussian[ok], rtol=1e-12, atol=0)


def test_a_wall_on_both_sides_is_checked_on_its_offset_sheets():
    # a tube of radii 1.75 and 2.25 along +x, built by build123d: the cylinder of radius 2 thickened
    # by 0.5 on both sides. Its faces are the offset sheets; the surface itself lies inside the wall.
    from build123d import Plane, Solid
    tube = Solid.make_cylinder(2.25, 6.0, Plane.YZ) - Solid.make_cylinder(1.75, 6.0, Plane.YZ)
    s = ps.Revolution(ps.Line([0, 2, 0], [6, 2, 0]))
    r = cross_check(s, tube, samples=(12, 12), thickness=0.5, side="both")
    _ok(r)
    volume = math.pi * (2.25 ** 2 - 1.75 ** 2) * 6
    area = 2 * math.pi * (2.25 + 1.75) * 6 + 2 * math.pi * (2.25 ** 2 - 1.75 ** 2)
    assert abs(r.volume_analytic - volume) <= 1e-12 * volume and abs(r.area_analytic - area) <= 1e-12 * area
    assert r.max_distance <= 1e-9 * r.size and any(n.startswith("samples on the offset sheet") for n in r.notes)
    from parasurf.check import independent_distances
    _, _, d = independent_distances(s, tube, (6, 6), offset=-0.25)
    _, _, inside = independent_distances(s, tube, (6, 6))
    # the surface itself is 0.25 inside the wall, but for its end circles on the annular end faces
    assert np.nanmax(d) <= 1e-9 * r.size and abs(np.nanmin(inside[1:-1]) - 0.25) <= 1e-9


def test_a_revolved_face_is_refined_only_in_its_hard_spans(monkeypatch):
    # the mug's profile turns sharply in its span [2, 3] (|C'| drops to 0.16): that span alone
    # goes on to 8 and 16 panels, a few others to 4, the rest stop at the first doubling (2).
    # The figures are those of 16 panels in every span.
    from parasurf.analytic import quadrature
    from parasurf.analytic.surfaces.mug import mug
    fg = next(f for f in map(evaluate.face_geometry, evaluate.faces_of(build(mug()).shape.wrapped))
              if f.kind == "revolution")
    asked = []
    real = evaluate._pair_sums      # (fg, U pieces, V pieces, centre): the V pieces asked for
    monkeypatch.setattr(evaluate, "_pair_sums", lambda *a: asked.append([(lo, p) for lo, _, p in a[2]]) or real(*a))
    area, flux, vector = evaluate.face_integrals(fg)
    m = evaluate.face_moments(fg)
    assert [len(x) for x in asked[:2]] == [22, 22] and len(asked[2]) <= 6
    assert [(lo, p) for x in asked[3:] for lo, p in x] == [(2.0, 8), (2.0, 16)]
    umin, umax, vmin, vmax = fg.bounds
    bu, bv = evaluate.face_breaks(fg)
    ref = _reference_sums(fg, quadrature.rule(umin, umax, bu, 2), quadrature.rule(vmin, vmax, bv, 16), m.centre)
    size = float(np.linalg.norm(fg.box[1] - fg.box[0]))
    assert abs(area - ref[0]) <= 1e-14 * ref[0]
    assert np.abs(vector - ref[3:6]).max() <= 1e-14 * ref[0]
    assert np.abs(m.square - ref[12:15]).max() <= 1e-14 * ref[0] * size ** 2
