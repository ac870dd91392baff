"""Bad input is a ValueError naming the input, raised before any kernel call; kernel failures are KernelError."""
import math

import numpy as np
import pytest

import parasurf as ps
from parasurf.analytic import transforms
from parasurf.brep import build
from parasurf.errors import KernelError
from parasurf.kernel import guard

PI = math.pi


def test_profile_crossing_the_axis():
    s = ps.Revolution(ps.Line([0, -1, 0], [2, 1, 0]))
    with pytest.raises(ValueError, match=r"profile: .*crosses the axis"):
        build(s)
    with pytest.raises(ValueError, match="crosses the axis"):
        build(s, solid=True)


def test_example_6_3_like_crossing_ellipse_is_built_only_on_request():
    e = ps.Ellipse(5, 1).transform(transforms.rotate_z(PI / 4))
    s = ps.Revolution(e)
    with pytest.raises(ValueError, match="solid=False"):
        build(s)
    b = build(s, solid=False)
    assert any("self-intersects" in n for n in b.notes)
    assert any("2 axis crossing" in n for n in b.notes)


def test_profile_touching_the_axis_inside():
    s = ps.Revolution(ps.Polyline([[0, 1, 0], [1, 0, 0], [2, 1, 0]]))
    with pytest.raises(ValueError, match=r"touches the axis .* t = 1"):
        build(s)


def test_profile_touching_the_axis_at_its_ends_is_fine():
    b = build(ps.Revolution(ps.Ellipse(1.0, 0.5, t_range=(0.0, PI))))
    assert type(b.shape).__name__ == "Solid"


def test_profile_on_the_axis():
    with pytest.raises(ValueError, match="lies on the axis"):
        build(ps.Revolution(ps.Line([0, 0, 0], [3, 0, 0])))


def test_circle_about_its_own_axis_is_degenerate():
    # the circle x = 0, y^2 + z^2 = 1 turned about x reproduces itself: no surface
    circle = ps.Ellipse(1, 1).transform(transforms.rotate_y(PI / 2))
    with pytest.raises(ValueError, match="runs along a circle of rotation"):
        build(ps.Revolution(circle))


def test_offset_line_in_a_plane_normal_to_the_axis_folds():
    # x = 0, y = 1, z in [-1, 1]: its meridian radius sqrt(1 + z^2) turns back at z = 0
    with pytest.raises(ValueError, match="runs along a circle of rotation"):
        build(ps.Revolution(ps.Line([0, 1, -1], [0, 1, 1])))


def test_skew_line_is_accepted():
    b = build(ps.Revolution(ps.Line([-1, 1, -1], [1, 1, 1])))
    assert b.exact


def test_solid_true_on_open_surfaces_says_why():
    # a cylinder, a cone and a partial revolution are capped with planar faces (issue 8); a profile
    # off the plane of the axis has no planar meridian region to cap it with
    with pytest.raises(ValueError, match=r"solid: .*cannot be capped .*not coplanar with the axis"):
        build(ps.Revolution(ps.Line([-1, 1, -1], [1, 1, 1]), angle=PI), solid=True)
    with pytest.raises(ValueError, match=r"solid: .*BezierSurface patch is an open surface"):
        build(ps.BezierSurface(np.random.default_rng(0).random((3, 3, 3))), solid=True)
    with pytest.raises(ValueError, match=r"solid: .*profile is not closed"):
        build(ps.Sweep.translation(ps.Line([0, 0, 0], [1, 0, 0]), [0, 0, 1]), solid=True)


def test_coincident_ruled_sections():
    c = ps.BezierCurve([[0, 0, 0], [1, 1, 0], [2, 0, 0]])
    with pytest.raises(ValueError, match="c0, c1: the two curves of the ruled surface coincide|degenerate"):
        build(ps.Ruled(c, c))


def test_translation_along_a_straight_profile_has_no_area():
    with pytest.raises(ValueError, match="degenerate"):
        build(ps.Sweep.translation(ps.Line([0, 0, 0], [1, 0, 0]), [2, 0, 0]))


def test_zero_length_sweep_path():
    class Still(ps.Curve):
        @property
        def domain(self):
            return (0.0, 1.0)

        def _evaluate(self, s):
            return np.zeros(np.shape(s) + (3,))

        def _derivative(self, s, n):
            return np.zeros(np.shape(s) + (3,))

    with pytest.raises(ValueError):
        # the analytic layer or the B-rep layer may refuse first; either way before the kernel
        build(ps.PathSweep(ps.Line([0, -1, 0], [0, 1, 0]), Still()))


def test_bad_options():
    s = ps.Cylinder(1, 1)
    with pytest.raises(ValueError, match="solid: expected 'auto', True or False"):
        build(s, solid="yes")
    with pytest.raises(ValueError, match="thickness"):
        build(s, thickness=0.0)
    with pytest.raises(ValueError, match="thickness"):
        build(s, thickness="thick")
    with pytest.raises(ValueError, match="solid, thickness"):
        build(s, solid=True, thickness=0.1)
    with pytest.raises(ValueError, match="tolerance"):
        build(s, tolerance=-1.0)
    with pytest.raises(ValueError, match="surface: expected a parasurf Surface"):
        build("sphere")


def test_kernel_exceptions_become_kernel_error():
    from OCP.Geom import Geom_Ellipse
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt
    with pytest.raises(KernelError, match="Geom_Ellipse: Standard_ConstructionError"):
        with guard.kernel("Geom_Ellipse"):
            Geom_Ellipse(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 1.0, 2.0)  # major < minor


def test_is_done_false_becomes_kernel_error():
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeWire
    with pytest.raises(KernelError, match="IsDone"):
        guard.done(BRepBuilderAPI_MakeWire(), "BRepBuilderAPI_MakeWire")


def test_unverified_results_are_refused():
    from OCP.TopoDS import TopoDS_Shape
    with pytest.raises(KernelError, match="null shape"):
        guard.checked(TopoDS_Shape(), "test", notes=[])


def test_inside_out_solid_is_reversed():
    b = build(ps.Sphere(1.0))
    notes: list = []
    fixed = guard.checked(b.shape.wrapped.Reversed(), "test", notes=notes)
    assert guard.volume(fixed) == pytest.approx(4 / 3 * PI, rel=1e-10)
    assert any("inside out" in n for n in notes)


def test_thickness_beyond_the_curvature_radius_is_refused_before_the_kernel():
    # a unit cylinder's normal points to the axis: a wall of 1.5 inward would pass the axis (the
    # offset sheet folds where 1 - k tau = 0); refused by solid_measures' own check, naming its limit
    with pytest.raises(ValueError, match=r"thickness: expected at most 1 on side 'outside'"):
        build(ps.Cylinder(1.0, 2.0), thickness=1.5)
    with pytest.raises(ValueError, match=r"thickness: expected at most 2 on side 'both'"):
        build(ps.Cylinder(1.0, 2.0), thickness=2.5, side="both")
    with pytest.raises(ValueError, match="side: expected one of 'outside', 'inside', 'both'"):
        build(ps.Cylinder(1.0, 2.0), thickness=0.1, side="middle")


def test_thickened_sheet_with_a_crease_is_refused():
    # a square tube has creases along its corners: Steiner's formula (and the wall) needs a continuous normal
    square = ps.Polyline([[0, 0, 0], [0, 2, 0], [0, 2, 2], [0, 0, 2]], closed=True)
    with pytest.raises(ValueError, match="thickness: the sheet has a crease"):
        build(ps.Sweep.translation(square, [5, 0, 0]), thickness=0.1)


def test_solid_true_on_a_loft_between_non_planar_closed_sections():
    warped = ps.Polyline([[0, 0, 0], [2, 0, 0.5], [2, 2, 0], [0, 2, 0.5]], closed=True)
    flat = ps.Polyline([[0, 0, 3], [2, 0, 3], [2, 2, 3], [0, 2, 3]], closed=True)
    with pytest.raises(ValueError, match="not planar"):
        build(ps.Ruled(warped, flat), solid=True)
    b = build(ps.Ruled(warped, flat))  # "auto": the open shell
    assert type(b.shape).__name__ in ("Shell", "Face")
