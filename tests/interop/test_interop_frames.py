"""Ex. 6-6 through build123d: the square swept along a spline through 41 points of the exact path.

The path x = 10 s, y = cos(pi s) - 1 has an inflection at s = 1/2 (y'' = -pi^2 cos(pi s) = 0):
there the Frenet frame's principal normal reverses, so a Frenet sweep rolls the section by pi
while the text's [T(s)] (the tangent frame, for a plane path also the rotation-minimizing one)
does not roll at all. The corrected-Frenet sweep follows the formula to the path spline's error.
"""
from __future__ import annotations

import importlib
import json
import math

import numpy as np
import pytest

from parasurf.check import cross_check
from parasurf.interop import check_operations, frame_diagnosis, operations
from parasurf.interop.reference import reference_volume

EX66 = importlib.import_module("parasurf.examples.ex6_06_square_sweep").PARTS[0].surface


@pytest.fixture(scope="module")
def build123d_sweeps():
    ops = operations(EX66, libraries=("build123d",), n_points=41)
    return {op.options["is_frenet"]: op for op in ops}


def test_the_two_frame_modes(build123d_sweeps):
    assert sorted(build123d_sweeps) == [False, True]
    for op in build123d_sweeps.values():
        assert op.error is None and op.construction == "sweep"
        path = next(rec for rec in op.inputs if rec.role == "path")
        assert path.kind == "spline" and path.n_points == 41


def test_corrected_frenet_follows_the_formula(build123d_sweeps):
    op = check_operations(EX66, [build123d_sweeps[False]], samples=(33, 33), self_intersection_timeout=60)[0]
    assert 1e-5 < op.max_distance < 5e-5          # the 2.3e-5: the 41-point spline's error
    assert op.passed, op.reasons
    diag = frame_diagnosis(EX66, build123d_sweeps[False].shape, n=81)
    assert diag.recovered == 81
    assert diag.twist_start is None and diag.max_twist < 1e-4
    assert np.nanmax(np.abs(diag.rmf)) < 1e-4 and np.nanmax(np.abs(diag.tangent)) < 1e-4


def test_frenet_flips_at_the_inflection(build123d_sweeps):
    diag = frame_diagnosis(EX66, build123d_sweeps[True].shape, n=81)
    assert diag.inflections == pytest.approx([0.5], abs=1e-6)
    assert 0.45 <= diag.twist_start <= 0.5
    before, after = diag.s < 0.45, (diag.s > 0.55) & np.isfinite(diag.formula)
    # before the inflection the kernel keeps the formula's section; after it, rolled by pi ...
    assert np.max(np.abs(diag.formula[before])) < 1e-3
    assert np.allclose(np.abs(diag.formula[after]), math.pi, atol=1e-2)
    # ... because it follows the Frenet frame, which is what flips there
    frenet = diag.frenet[(before | after) & np.isfinite(diag.frenet)]
    assert np.max(np.abs(frenet)) < 1e-3
    assert np.isnan(diag.frenet[np.argmin(np.abs(diag.s - 0.5))])   # no Frenet frame at the inflection
    json.dumps(diag.to_dict())


def test_frenet_sweep_is_off_near_the_inflection(build123d_sweeps):
    report = cross_check(EX66, build123d_sweeps[True].shape, samples=(33, 33), self_intersection_timeout=60)
    # the square turned by up to 45 degrees moves its corners by up to sqrt(2) - 1 = 0.414
    assert 0.37 <= report.max_distance <= math.sqrt(2) - 1 + 1e-9
    assert not report.passed
    worst = np.unravel_index(np.argmax(report.distances), report.distances.shape)
    assert abs(report.vs[worst[1]] - 0.5) < 0.05


@pytest.mark.slow
def test_frenet_sweep_volume_error(build123d_sweeps):
    # accurate quadrature on the kernel's twisted faces takes ~10 s
    op = check_operations(EX66, [build123d_sweeps[True]], samples=(17, 17), self_intersection_timeout=60)[0]
    assert 0.045 < op.volume_error < 0.053         # the 4.9 %
    assert not op.passed


def test_reference_volume_is_the_closed_form():
    # section area 4 times the path length (the section stays normal to the path, its centre on it):
    # 4 (2 / pi) sqrt(100 + pi^2) E(m), m = pi^2 / (100 + pi^2)
    from scipy.special import ellipe
    exact = 4 * (2 / math.pi) * math.sqrt(100 + math.pi ** 2) * ellipe(math.pi ** 2 / (100 + math.pi ** 2))
    assert reference_volume(EX66) == pytest.approx(exact, rel=1e-12)


def test_torsion_rolls_the_frame_on_the_helix_of_ex6_04():
    # Ex. 6-4 turns a line about x with pitch 10: its centre (radius r = 1.5) traces a helix of
    # curvature r / (r^2 + c^2) and torsion c / (r^2 + c^2), c = 10 / (2 pi). The formula's motion
    # carries the Frenet frame of that helix; a rotation-minimizing frame rolls against it by
    # tau |C'| per unit s, tau L over the turn (L = sqrt((2 pi r)^2 + 10^2)).
    surface = importlib.import_module("parasurf.examples.ex6_04_helical_sweep").PARTS[0].surface
    r, c = 1.5, 10 / (2 * math.pi)
    tau, length = c / (r * r + c * c), math.hypot(2 * math.pi * r, 10.0)
    ops = {(op.library, op.options["is_frenet"]): op for op in operations(surface, n_points=41)}
    frenet = frame_diagnosis(surface, ops["cadquery", True].shape, n=21)
    assert frenet.curvature == pytest.approx(np.full(21, r / (r * r + c * c)), rel=1e-6)
    assert frenet.torsion == pytest.approx(np.full(21, tau), rel=1e-3)   # C''' by differences
    assert frenet.max_twist < 0.01                      # CadQuery's Frenet sweep keeps the formula's frame
    assert abs(frenet.rmf[-1]) == pytest.approx(tau * length, rel=1e-3)
    # build123d sweeps an open section by Shell.sweep, whose frame is the corrected Frenet one
    # whatever is_frenet says: both modes give one shape, rolling with the torsion
    for mode in (False, True):
        roll = frame_diagnosis(surface, ops["build123d", mode].shape, n=21)
        assert abs(roll.formula[-1]) == pytest.approx(tau * length, rel=0.05)
        assert np.max(np.abs(roll.rmf)) < 0.1 * tau * length
        assert roll.twist_start == pytest.approx(0.05, abs=0.051)
