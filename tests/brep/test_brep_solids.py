"""Capped solids (issue 8): partial revolutions, cylinders and cones with their planar caps, sweeps
and lofts of closed sections; one face per smooth piece. Volumes by the accurate integrator
(kernel.props) against closed forms derived by hand, and against analytic.solids."""
from __future__ import annotations

import math

import numpy as np
import pytest
from OCP.BRep import BRep_Tool

import parasurf as ps
from parasurf.analytic import transforms
from parasurf.analytic.solids import solid_measures
from parasurf.brep import build
from parasurf.kernel import guard, props, topo

PI = math.pi


def _kinds(b):
    return sorted(type(BRep_Tool.Surface_s(f)).__name__ for f in topo.faces(b.shape))


def _volume(b):
    return props.props(b.shape).volume


def _valid_solid(b):
    return type(b.shape).__name__ == "Solid" and guard.analyzer_ok(b.shape.wrapped)


@pytest.mark.parametrize("make, volume, kinds", [
    (lambda: ps.Cylinder(5.0, 10.0), PI * 25 * 10, ["Geom_CylindricalSurface", "Geom_Plane", "Geom_Plane"]),
    (lambda: ps.Cone(2.0, 4.0, 3.0), PI * 3 * (4 + 8 + 16) / 3, ["Geom_ConicalSurface", "Geom_Plane", "Geom_Plane"]),
    (lambda: ps.Cone(0.0, 4.0, 3.0), PI * 3 * 16 / 3, ["Geom_ConicalSurface", "Geom_Plane"]),
])
def test_cylinder_and_cone_get_their_end_discs(make, volume, kinds):
    s = make()
    assert type(build(s).shape).__name__ == "Face"          # "auto" keeps the open surface
    b = build(s, solid=True)
    assert _valid_solid(b) and b.exact and _kinds(b) == sorted(kinds)
    assert _volume(b) == pytest.approx(volume, rel=1e-12)
    assert solid_measures(s, solid=True).volume == pytest.approx(volume, rel=1e-12)


def test_a_90_degree_elbow_gets_its_meridian_caps():
    # a circle r = 2 centred 5 from the y axis turned a quarter about it: Pappus V = pi r^2 x 5 pi / 2
    s = ps.Revolution(ps.Ellipse(2, 2, center=(5, 0, 0)), axis_direction=(0, 1, 0), angle=PI / 2)
    assert type(build(s).shape).__name__ == "Shell"          # "auto": open at both meridians
    b = build(s, solid=True)
    assert _valid_solid(b) and b.exact
    assert _kinds(b).count("Geom_Plane") == 2 and _kinds(b).count("Geom_ToroidalSurface") == 2
    assert _volume(b) == pytest.approx(PI * 4 * 5 * PI / 2, rel=1e-12)
    assert any("meridian caps" in n for n in b.notes)


@pytest.mark.parametrize("angle", [0.3, PI / 2, PI, 1.9 * PI])
def test_partial_revolution_of_an_open_profile_is_closed_by_the_axis_and_its_end_discs(angle):
    # the segment [1 2 0] -> [4 3 0] about x: the meridian region is the trapezoid under it (radius
    # 2 to 3 over x in [1, 4]), area 7.5, centroid radius (r1^2 + r1 r2 + r2^2) / (3 (r1 + r2) / 2)
    b = build(ps.Revolution(ps.Line([1, 2, 0], [4, 3, 0]), angle=angle), solid=True)
    assert _valid_solid(b)
    full = PI * 3 * (4 + 6 + 9) / 3
    assert _volume(b) == pytest.approx(full * angle / (2 * PI), rel=1e-12)


def test_two_ends_at_one_height_are_joined_directly():
    # [0 1] -> [1 1.5] -> [0 2] about x through 1 rad: the triangle (0,1), (1,1.5), (0,2), area 1/2, centroid
    # radius 1.5 (the radial segment at x = 0 closes it, the two to the axis would overlap): V = 1 x 1.5 x 0.5
    b = build(ps.Revolution(ps.Polyline([[0, 1, 0], [1, 1.5, 0], [0, 2, 0]]), angle=1.0), solid=True)
    assert _valid_solid(b)
    assert _volume(b) == pytest.approx(0.75, rel=1e-12)


def test_a_spline_profile_with_a_c0_knot_gives_one_face_per_smooth_piece():
    # a quadratic B-spline with a double knot: C0 there (a corner); its revolution is two faces
    prof = ps.BSplineCurve([[0, 1, 0], [1, 1, 0], [2, 2, 0], [3, 2, 0], [4, 1.5, 0]], degree=2,
                           knots=[0, 0, 0, 1, 1, 2, 2, 2])
    b = build(ps.Revolution(prof), solid=False)
    assert _kinds(b).count("Geom_SurfaceOfRevolution") == 2
    smooth = ps.BSplineCurve([[0, 1, 0], [1, 1, 0], [2, 2, 0], [3, 2, 0], [4, 1.5, 0]], degree=2)
    assert topo.count(build(ps.Revolution(smooth), solid=False).shape, "face") == 1
    capped = build(ps.Revolution(prof, angle=2.0), solid=True)
    assert _volume(capped) == pytest.approx(solid_measures(ps.Revolution(prof, angle=2.0), solid=True).volume,
                                            rel=1e-12)


def test_profile_off_the_axis_plane_cannot_be_capped():
    with pytest.raises(ValueError, match="cannot be capped"):
        build(ps.Revolution(ps.Line([-1, 1, -1], [1, 1, 1])), solid=True)


def test_sweep_of_a_polygon_is_one_face_per_side_and_capped():
    # a 2 x 1 rectangle in the yz plane swept along a quarter circle of radius 10 about z (its normal
    # plane holds the axis): Pappus V = 2 x (10 pi / 2), the centroid on the path
    rect = ps.Polyline([[0, -1, -0.5], [0, 1, -0.5], [0, 1, 0.5], [0, -1, 0.5]], closed=True)
    path = ps.Ellipse(10, 10, t_range=(-PI / 2, 0)).transform(transforms.translate(0, 10, 0))
    s = ps.PathSweep(rect, path, "rmf")
    b = build(s, solid=True)
    assert _valid_solid(b) and not b.exact
    assert topo.count(b.shape, "face") == 4 + 2
    assert _volume(b) == pytest.approx(2 * 10 * PI / 2, rel=1e-7)
    assert b.fit_seconds > 0 and any("pole curves" in n for n in b.notes)


def test_closed_spline_profile_swept_along_a_helix_matches_the_divergence_theorem():
    # a helical sweep of a closed cubic B-spline: analytic.solids (divergence theorem) is the reference
    prof = ps.BSplineCurve([[0, 3, 0], [0, 4, 0.5], [0, 4, 1.5], [0, 3, 2], [0, 2.5, 1], [0, 3, 0]], degree=3)
    s = ps.Sweep.helical(prof, [0, 0, 0], [1, 0, 0], 6.0, 0.5)
    b = build(s, solid=True)
    assert _valid_solid(b)
    ref = solid_measures(s, solid=True).volume
    assert abs(_volume(b) - ref) <= 1e-7 * ref


def test_rectangle_to_round_is_one_face_per_side():
    # the closed polygon 4 x 2 ruled to a circle of radius 1.5 at height 3 (Eq. 6-43): before issue 8 one
    # smooth patch could not fit the corners. V = h / 3 (A_rect + A_circle + M), M the mixed area
    th0 = math.atan2(1, 2)
    corners = np.array([[2, 1], [-2, 1], [-2, -1], [2, -1]], float)
    rect = ps.Polyline(np.c_[corners, np.zeros(4)], closed=True)
    circle = ps.Ellipse(1.5, 1.5, t_range=(th0, th0 + 2 * PI), center=(0, 0, 3))
    b = build(ps.Ruled(rect, circle))
    assert _valid_solid(b) and not b.exact and b.kind == "ruled-fitted"
    assert topo.count(b.shape, "face") == 4 + 2
    mixed = 0.0
    for k in range(4):                                       # 1.5 / 2 int R(theta) . e(theta) dtheta per side
        a, c = corners[k], corners[(k + 1) % 4]
        t0, t1 = th0 + k * PI / 2, th0 + (k + 1) * PI / 2
        flat = np.array([math.sin(t1) - math.sin(t0), math.cos(t0) - math.cos(t1)])
        slope = PI / 2 * np.array([math.sin(t1), -math.cos(t1)]) + np.array([math.cos(t1) - math.cos(t0),
                                                                           math.sin(t1) - math.sin(t0)])
        mixed += a @ flat + (c - a) @ slope / (PI / 2)
    volume = 3 / 3 * (8 + PI * 2.25 + 0.75 * mixed)
    assert _volume(b) == pytest.approx(volume, rel=1e-9)


def test_loft_exact_when_the_sections_share_one_form():
    a, b_, z = [3.0, 2.0, 1.5], [1.0, 1.5, 1.5], [0.0, 2.0, 4.0]
    secs = [ps.Ellipse(a[i], b_[i], center=(0, 0, z[i])) for i in range(3)]
    gram = np.array([[4, 2, -1], [2, 16, 2], [-1, 2, 4]]) / 15.0
    b = build(ps.Loft(secs, ruled=False))
    assert _valid_solid(b) and b.exact and b.kind == "loft"
    assert _volume(b) == pytest.approx(2.0 * PI * np.array(a) @ gram @ np.array(b_), rel=1e-12)
    ruled = build(ps.Loft(secs, ruled=True))
    assert _valid_solid(ruled) and ruled.exact and ruled.kind == "loft-ruled"
    # one face per pair of neighbours and quarter arc of the ellipses' rational form, and the two caps
    assert topo.count(ruled.shape, "face") == 2 * 4 + 2


def test_loft_fitted_between_sections_of_different_forms():
    square = ps.Polyline([[1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]], closed=True)
    secs = [square, ps.Ellipse(1.2, 1.2, t_range=(PI / 4, 2.25 * PI), center=(0, 0, 2)),
            ps.Ellipse(1.0, 1.0, t_range=(PI / 4, 2.25 * PI), center=(0, 0, 4))]
    s = ps.Loft(secs, ruled=False)
    b = build(s)
    assert _valid_solid(b) and not b.exact and 0 < b.tolerance
    ref = solid_measures(s, solid=True).volume
    assert abs(_volume(b) - ref) <= 1e-7 * ref
