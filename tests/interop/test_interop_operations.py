"""The operations a CAD user makes (build123d, CadQuery), checked against closed forms.

Expected values are closed forms (pi r^2 L) or facts of the libraries (CadQuery 2.8 has no
B-spline from poles), never numbers read off the code under test.
"""
from __future__ import annotations

import importlib
import json
import math

import numpy as np
import pytest

import parasurf as ps
from parasurf.interop import check_operations, measure, operations
from parasurf.interop.curves import curve_input, deviation
from parasurf.interop.libraries import Build123d

R, L = 1.5, 4.0


@pytest.fixture(scope="module")
def solid_cylinder():
    """The profile [0 0 0] -> [0 R 0] -> [L R 0] -> [L 0 0] about x: both ends on the axis, a solid cylinder."""
    return ps.Revolution(ps.Polyline([[0, 0, 0], [0, R, 0], [L, R, 0], [L, 0, 0]]))


@pytest.fixture(scope="module")
def cylinder_ops(solid_cylinder):
    return check_operations(solid_cylinder, operations(solid_cylinder), samples=(17, 17),
                            self_intersection_timeout=60)


def test_cylinder_revolve_is_the_formula(cylinder_ops):
    assert [op.library for op in cylinder_ops] == ["build123d", "cadquery"]
    for op in cylinder_ops:
        assert op.construction == "revolve" and op.error is None
        assert op.exact and op.inputs_exact
        assert op.max_distance < 1e-12
        assert op.volume_error < 1e-12
        assert op.volume_brep == pytest.approx(math.pi * R * R * L, rel=1e-12)
        assert op.valid and op.passed, op.reasons


def test_cylinder_revolve_call_reads_like_user_code(cylinder_ops):
    bd, cq = cylinder_ops
    assert bd.call.startswith("revolve(Face(Wire([Polyline(") and "Axis((0, 0, 0), (1, 0, 0))" in bd.call
    assert cq.call.startswith('Workplane("XY").add(') and ".revolve(360" in cq.call


def test_measure_of_the_library_solid_is_pi_r2_l(cylinder_ops):
    m = measure(cylinder_ops[0].shape)
    assert m.volume == pytest.approx(math.pi * R * R * L, rel=1e-12)
    assert m.area == pytest.approx(2 * math.pi * R * L + 2 * math.pi * R * R, rel=1e-12)


def test_to_dict_is_json(cylinder_ops):
    d = cylinder_ops[0].to_dict()
    json.dumps(d)
    for key in ("library", "call", "max_distance", "max_normal_angle", "area_error", "volume_error", "valid",
                "passed"):
        assert key in d
    assert "shape" not in d and "report" not in d


def test_a_library_error_is_a_result():
    # Ex. 6-3's ellipse crosses its axis: OpenCascade's revolve refuses it in both libraries
    surface = importlib.import_module("parasurf.examples.ex6_03_arbitrary_axis").PARTS[0].surface
    ops = operations(surface)
    assert len(ops) == 2 and all(op.error for op in ops)
    assert all(op.shape is None for op in ops)
    checked = check_operations(surface, ops)
    for op in checked:
        assert op.checked and op.passed is False and op.valid is False
        assert op.reasons == [f"the library raised: {op.error}"]
    json.dumps([op.to_dict() for op in checked])


def test_cadquery_has_no_bspline_from_poles():
    ops = operations(ps.mug(), n_points=41)
    by_library = {op.library: op.inputs[0] for op in ops}
    assert by_library["build123d"].kind == "bspline" and by_library["build123d"].n_points is None
    assert by_library["build123d"].distance < 1e-12
    assert by_library["cadquery"].kind == "spline" and by_library["cadquery"].n_points == 41
    assert "BSpline(profile_poles, profile_knots, 3)" in ops[0].call


def test_bilinear_is_a_ruled_loft_between_two_edges():
    surface = ps.Bilinear([0, 0, 0], [0, 1, 1], [1, 0, 1], [1, 1, 0])
    ops = check_operations(surface, operations(surface), samples=(9, 9), self_intersection_timeout=60)
    for op in ops:
        assert op.construction == "loft" and op.passed, op.reasons
        assert op.max_distance < 1e-12


def test_spline_input_deviation_is_measured():
    # a hyperbola is no curve of either library: a spline through N points, whose deviation
    # shrinks with N (fourth order for a not-a-knot cubic interpolant)
    curve = ps.Hyperbola(1.0, 1.0, 1.0, -1.0)
    library = Build123d()
    devs = []
    for n in (11, 21):
        spec = curve_input(curve, n_points=n)
        assert spec.kind == "spline" and spec.n_points == n and len(spec.points) == n
        devs.append(deviation(spec, library.wire([spec])).distance)
    assert 0 < devs[1] < devs[0] / 8


def test_unknown_surface_has_no_operation():
    patch = ps.BezierSurface(np.array([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 1]]], dtype=float))
    assert operations(patch) == []


def test_bad_arguments():
    with pytest.raises(ValueError, match="surface"):
        operations("not a surface")
    with pytest.raises(ValueError, match="libraries"):
        operations(ps.Sphere(1.0), libraries=("freecad",))
