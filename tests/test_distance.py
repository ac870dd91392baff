"""kernel.distance.FaceSetDistance: the faces' distance as BRepExtrema_DistShapeShape gives it, set up once.

The reference is ``BRepExtrema_DistShapeShape`` between a vertex and the compound of the faces
(OCCT's own general query, one per point), and closed forms where the shape has them. Points lie
near faces, edges and corners, inside and outside solids, and over trimmed-away parts of faces.
The last tests pin the defect this fixed: measured against a solid, a sample inside it was at
distance 0, so a B-rep that bulged out over the analytic surface passed on distance.
"""
from __future__ import annotations

import numpy as np
import pytest
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder, BRepPrimAPI_MakeSphere
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

import parasurf as ps
from _shapes import brepextrema  # OpenCascade's own distance (one DistShapeShape per point)
from parasurf.brep import build
from parasurf.check import cross_check
from parasurf.kernel import distance, topo


def _box_with_hole():
    box = BRepPrimAPI_MakeBox(20.0, 10.0, 6.0).Shape()
    hole = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(10, 5, -1), gp_Dir(0, 0, 1)), 3.0, 8.0).Shape()
    return BRepAlgoAPI_Cut(box, hole).Shape()


SHAPES = {
    "sphere solid": lambda: BRepPrimAPI_MakeSphere(5.0).Shape(),
    "box": lambda: BRepPrimAPI_MakeBox(4.0, 3.0, 2.0).Shape(),
    "box with a hole (trimmed faces)": _box_with_hole,
    "fitted tube": lambda: topo.to_topods(build(ps.PathSweep(
        ps.Ellipse(2.0, 2.0).transform(ps.transforms.rotate_y(np.pi / 2)),
        ps.BSplineCurve(np.array([[0, 0, 0], [20, 0, 0], [30, 15, 5], [35, 30, 10.0]]), degree=3),
        frame="rmf"), solid=True).shape),
}


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_matches_distshapeshape_to_the_faces(name):
    shape = SHAPES[name]()
    box = topo.bbox(shape)
    rng = np.random.default_rng(7)
    # around and inside the box: points near faces, edges, corners, holes and far away
    points = rng.uniform(box[0] - 2.0, box[1] + 2.0, size=(60, 3))
    points = np.vstack([points, box[0], box[1], 0.5 * (box[0] + box[1])])
    got = distance.face_distances(shape, points)
    want = brepextrema(shape, points)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * float(np.linalg.norm(box[1] - box[0])))


def test_closed_forms_inside_and_outside_a_solid():
    sphere = BRepPrimAPI_MakeSphere(5.0).Shape()
    points = np.array([[0, 0, 4.0], [0, 3, 3.0], [6, 0, 0], [0, 0, 0.5], [1, 1, 1]])
    want = np.abs(np.linalg.norm(points, axis=1) - 5.0)
    np.testing.assert_allclose(distance.face_distances(sphere, points), want, atol=1e-9)
    # a box: distance to a corner, along an edge, to a face, from the inside
    box = BRepPrimAPI_MakeBox(4.0, 3.0, 2.0).Shape()
    points = np.array([[5, 4, 3.0], [2, -1, -1.0], [2, 1.5, 3.0], [2, 1.5, 0.5]])
    want = [np.sqrt(3.0), np.sqrt(2.0), 1.0, 0.5]
    np.testing.assert_allclose(distance.face_distances(box, points), want, atol=1e-9)
    assert distance.shape_distance(sphere, np.array([0, 0, 4.0])) == pytest.approx(1.0, abs=1e-9)


def test_a_brep_that_bulges_over_the_surface_fails_on_distance():
    """The analytic samples of a radius-5 sphere lie inside a radius-5.1 solid: 0.1 away from its face."""
    report = cross_check(ps.Sphere(5.0), build(ps.Sphere(5.1), solid=True), samples=(8, 8), solid=True)
    assert not report.passed
    assert report.max_distance == pytest.approx(0.1, abs=1e-9)
    cylinder = cross_check(ps.Cylinder(5.0, 10.0), build(ps.Cylinder(5.1, 10.0), solid=True), samples=(8, 8),
                           solid=True)
    assert cylinder.max_distance == pytest.approx(0.1, abs=1e-9)


def test_one_projection_for_many_points_finds_what_one_per_point_finds():
    # GeomAPI_ProjectPointOnSurf initialised once and performed per point (its sampling kept)
    # against a fresh projector per point, on a B-spline revolution and a B-spline patch
    import parasurf as ps
    from parasurf.analytic.surfaces.mug import mug
    from parasurf.brep import build
    from parasurf.kernel import distance, evaluate
    net = np.stack(np.meshgrid(np.arange(5.0), np.arange(4.0), indexing="ij"), -1)
    net = np.concatenate([net, np.sin(net[..., :1]) * np.cos(net[..., 1:])], -1)
    rng = np.random.default_rng(11)
    for surface in (mug(), ps.BSplineSurface(net, degree_u=3, degree_v=2)):
        for fg in map(evaluate.face_geometry, evaluate.faces_of(build(surface).shape.wrapped)):
            if fg.kind == "plane":
                continue
            umin, umax, vmin, vmax = fg.bounds
            points = fg.derivatives(rng.uniform(umin, umax, 12), rng.uniform(vmin, vmax, 12), 0)[0]
            points = points + rng.normal(scale=0.05, size=points.shape)
            once = distance.SurfaceProjection(fg.surface, fg.bounds)
            for p in points:
                a, b = distance.project_on_face(fg.surface, fg.bounds, p), once(p)
                assert (a is None) == (b is None)
                if a is not None:
                    assert abs(a[0] - b[0]) <= 1e-12 and abs(a[0] - fg.ocp_foot(p)[0]) <= 1e-12
