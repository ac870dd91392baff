"""Worked examples 6-1, 6-2 and 6-3 of Sec. 6-2 at their printed parameters.

Expected values are derived here by hand (closed forms, explicit sums of the defining points,
plain vector geometry), never from parasurf's own output; the text's matrix route is reproduced
with parasurf's matrix helpers only to compare it with the direct form.

Errata found in the printed examples (each has a test below asserting the correct value):

Ex. 6-2
  1. Erratum: the text prints the product [A][G] with homogeneous column [1 1 1 1]; correct is
     [0 0 0 2] because the rows of [A] sum to 0, 0, 0 and 2 (so with the factor 1/2 the product is
     a proper homogeneous polynomial whose constant term has weight 1 and the others weight 0).
  2. Erratum: in the t = 0.5 step the parameter vector appears as the two-row block [1 1 1 1; 8 4 2 1]
     (a fraction 1/8 [1 2 4 8] garbled in transcription); correct is [t^3 t^2 t 1] = [1/8 1/4 1/2 1]
     because t = 1/2.
  3. Erratum: in the same step the fourth row of [A][G] is printed [1 6 0 1]; correct is [4 6 0 2]
     because it is 2 P2 = 2 [2 3 0 1] (the line above it prints the x entry correctly as 4).
  4. Erratum: the text cites "Eqs. (5-44), (5-52) and (5-53)" for the four matrices [S], [T], [A], [G]
     ([S] is Eq. 6-8), and the transcription breaks off before the result; correct is
     Q(0.5, pi/3) = [49/16, 33/32, 33 sqrt(3)/32] = [3.0625, 1.03125, 1.78618] because
     P(1/2) = (-P1 + 9 P2 + 9 P3 - P4)/16 = [49/16, 33/16, 0], turned by pi/3 about x.

Ex. 6-3
  5. Erratum: the text transforms "the center of the ellipse originally at a" as [10 10 10 1] times
     the matrix it has just printed for [M1], and prints [20/sqrt2 0 0 1]; correct is
     a1 [M2] = [10 10 0 1][M2] = [20/sqrt2 0 0 1] because the center is a1 = [10 10 0] (as the
     problem states) and only [M2] (not [M1], which takes the axis to z) puts it on the x axis;
     [10 10 10 1][M1] is [10/sqrt2 0 10/sqrt2 1] and a1 [M1] = [0 0 20/sqrt2 1].
  6. Erratum: the combined matrix [G][S][Tr_x][M2]^-1 (with the factor 1/2 taken out) is printed
     with bottom row [20 20 0 0]; correct is [20 20 0 2] because its homogeneous entry is
     2 x 1 (the point's weight must stay 1 after the factor 1/2).
  7. Erratum: at t = pi/2, phi = pi/6 the bottom row is printed [20 20 0 1]; correct is [20 20 0 2]
     for the same reason; only then is the printed result's weight 1 consistent
     ((1/2)(0 + 2) = 1, whereas the printed row gives 1/2).
  8. Erratum: "Translating the origin to (h, n)" should read "to h on the x axis" (a translation by
     h = 20/sqrt2 along x, the [Tr_x] that follows), and the origin-centered surface is said to be
     "shown in Fig. 6-10", which is the mug (it is Fig. 6-11).
  The printed [M1], [M2] and [M2]^-1 (including the bottom row [0 10 10 1] of [M2]^-1, which is a0
  as it must be) are correct, and so is the printed answer [37/4, 10 - sqrt(6)/4, 1/4]; the tests
  below check every one of them.
  Note: the problem statement does not say which plane through the axis holds the ellipse; the
  book's chain fixes it (the local y axis maps to world -y: the plane x + z = 10, spanned by the
  axis and y). Another choice would turn the answer about the axis.
"""
from __future__ import annotations

import numpy as np
import pytest

from parasurf.analytic import transforms as T
from parasurf.analytic.curves import PARABOLIC_BLEND_MATRIX, Ellipse, Line, ParabolicBlend
from parasurf.analytic.surfaces.revolution import Revolution, axis_alignment, matrix_form_point, s_matrix

R2 = np.sqrt(2.0)


# --------------------------------------------------------------------------- Ex. 6-1
def test_ex_6_1_cone_point():
    s = Revolution(Line([1, 1, 0], [6, 2, 0]))
    # by hand: x = 1 + 5 t, y = 1 + t; at t = 1/2, phi = pi/3 (cos 1/2, sin sqrt3/2)
    expected = np.array([7 / 2, 3 / 2 * 0.5, 3 / 2 * np.sqrt(3) / 2])
    np.testing.assert_allclose(s.evaluate(0.5, np.pi / 3), expected, rtol=0, atol=1e-15)
    # the text rounds 3 sqrt(3)/4 = 1.299 to 1.3: rounding, not an erratum
    np.testing.assert_allclose(s.evaluate(0.5, np.pi / 3), [3.5, 0.75, 1.3], rtol=0, atol=1.1e-3)


# --------------------------------------------------------------------------- Ex. 6-2
P = np.array([[0, 1, 0], [2, 3, 0], [4, 1, 0], [5, 2, 0]], float)
G_HOMOGENEOUS = np.concatenate([P, np.ones((4, 1))], axis=1)  # the text's [G]


def test_ex_6_2_ag_rows_by_hand():
    """[A][G] row by row, by hand, in homogeneous coordinates.

    Erratum (1): the text prints the homogeneous column of [A][G] as [1 1 1 1]; correct is [0 0 0 2]
    because the rows of [A] sum to 0, 0, 0, 2.
    Erratum (3): the text prints the fourth row as [1 6 0 1] in the t = 0.5 step; correct is [4 6 0 2]
    because the row is 2 P2.
    """
    p1, p2, p3, p4 = G_HOMOGENEOUS
    rows = np.array([-p1 + 3 * p2 - 3 * p3 + p4,
                     2 * p1 - 5 * p2 + 4 * p3 - p4,
                     -p1 + p3,
                     2 * p2])
    np.testing.assert_array_equal(rows, [[-1, 7, 0, 0], [1, -11, 0, 0], [4, 0, 0, 0], [4, 6, 0, 2]])
    printed = np.array([[-1, 7, 0, 1], [1, -11, 0, 1], [4, 0, 0, 1], [4, 6, 0, 1]], float)
    np.testing.assert_array_equal(rows[:, :3], printed[:, :3])  # Cartesian columns are right
    assert not np.array_equal(rows[:, 3], printed[:, 3])  # the homogeneous column is not
    # the library's [A] (Eq. 5-44 as printed in Ex. 6-2) gives the same product
    np.testing.assert_array_equal(PARABOLIC_BLEND_MATRIX @ G_HOMOGENEOUS, rows)
    np.testing.assert_allclose(ParabolicBlend(*P).coefficients, rows[:, :3] / 2, rtol=0, atol=0)


def test_ex_6_2_t_vector_and_point():
    """[T] at t = 1/2 and the result Q(0.5, pi/3).

    Erratum (2): the text prints [T] as [1 1 1 1; 8 4 2 1]; correct is [1/8 1/4 1/2 1] because t = 1/2.
    Erratum (4): the result is missing; correct is [49/16, 33/32, 33 sqrt(3)/32] because
    P(1/2) = (-P1 + 9 P2 + 9 P3 - P4)/16.
    """
    t = 0.5
    tvec = np.array([t ** 3, t ** 2, t, 1.0])
    np.testing.assert_array_equal(tvec, [1 / 8, 1 / 4, 1 / 2, 1])
    ag_half = np.array([[-1, 7, 0, 0], [1, -11, 0, 0], [4, 0, 0, 0], [4, 6, 0, 2]]) / 2
    row = tvec @ ag_half
    np.testing.assert_allclose(row, [49 / 16, 33 / 16, 0, 1], rtol=0, atol=1e-15)
    # independently: the midpoint of the uniform parabolic blend
    np.testing.assert_allclose(row[:3], (-P[0] + 9 * P[1] + 9 * P[2] - P[3]) / 16, rtol=0, atol=1e-15)
    expected = np.array([49 / 16, 33 / 16 * 0.5, 33 / 16 * np.sqrt(3) / 2])
    s = Revolution(ParabolicBlend(*P))
    np.testing.assert_allclose(s.evaluate(0.5, np.pi / 3), expected, rtol=0, atol=1e-15)
    # the book's route [T][A][G][S] with parasurf's [S] gives the same
    np.testing.assert_allclose(matrix_form_point(row, np.pi / 3), np.append(expected, 1.0), rtol=0, atol=1e-15)


def test_ex_6_2_blend_ends_and_tangents():
    c = ParabolicBlend(*P)
    np.testing.assert_allclose(c.evaluate(0.0), P[1], atol=1e-15)  # starts at P2
    np.testing.assert_allclose(c.evaluate(1.0), P[2], atol=1e-15)  # ends at P3
    np.testing.assert_allclose(c.derivative(0.0), (P[2] - P[0]) / 2, atol=1e-15)  # [2 0 0]
    np.testing.assert_allclose(c.derivative(1.0), (P[3] - P[1]) / 2, atol=1e-15)  # [1.5 -0.5 0]
    s = Revolution(c)
    # the surface's end circles are those of P2 and P3 (radii 3 and 1, at x = 2 and 4)
    q = s.grid([0.0, 1.0], np.linspace(0, 2 * np.pi, 9))
    np.testing.assert_allclose(q[..., 0], [[2.0] * 9, [4.0] * 9], atol=1e-15)
    np.testing.assert_allclose(np.hypot(q[..., 1], q[..., 2]), [[3.0] * 9, [1.0] * 9], atol=1e-15)


# --------------------------------------------------------------------------- Ex. 6-3
A0 = np.array([0.0, 10.0, 10.0])
A1 = np.array([10.0, 10.0, 0.0])
A, B, INC = 5.0, 1.0, np.pi / 4
PRINTED_Q = np.array([37 / 4, 10 - np.sqrt(6) / 4, 1 / 4])


def _ex63_chain():
    return axis_alignment(A0, A1 - A0)


def test_ex_6_3_direction_cosines_and_printed_matrices():
    al = _ex63_chain()
    np.testing.assert_allclose(al.c, [1 / R2, 0, -1 / R2], atol=1e-16)
    assert al.d == pytest.approx(1 / R2, rel=1e-15)
    np.testing.assert_allclose(al.Tr[3, :3], [0, -10, -10])
    np.testing.assert_allclose(al.Rx, np.diag([1, -1, -1, 1]), atol=1e-16)
    np.testing.assert_allclose(al.Ry, [[1 / R2, 0, 1 / R2, 0], [0, 1, 0, 0], [-1 / R2, 0, 1 / R2, 0], [0, 0, 0, 1]],
                               atol=1e-16)
    m1_printed = [[1 / R2, 0, 1 / R2, 0], [0, -1, 0, 0], [1 / R2, 0, -1 / R2, 0], [-10 / R2, 10, 10 / R2, 1]]
    m2_printed = [[1 / R2, 0, -1 / R2, 0], [0, -1, 0, 0], [-1 / R2, 0, -1 / R2, 0], [10 / R2, 10, 10 / R2, 1]]
    m2inv_printed = [[R2 / 2, 0, -R2 / 2, 0], [0, -1, 0, 0], [-R2 / 2, 0, -R2 / 2, 0], [0, 10, 10, 1]]
    np.testing.assert_allclose(al.M1, m1_printed, atol=1e-14)
    np.testing.assert_allclose(al.M2, m2_printed, atol=1e-14)
    np.testing.assert_allclose(al.M2_inv, m2inv_printed, atol=1e-14)
    # [M2]^-1 is the inverse (independently, by numpy), and its bottom row is a0
    np.testing.assert_allclose(np.linalg.inv(np.array(m2_printed)), m2inv_printed, atol=1e-14)
    np.testing.assert_allclose(np.array(m2inv_printed)[3, :3], A0)


def test_ex_6_3_center_on_x_axis():
    """Erratum (5): the text prints [10 10 10 1][M1] = [20/sqrt2 0 0 1]; correct is
    [10 10 0 1][M2] = [20/sqrt2 0 0 1] because the center is a1 and only [M2] puts the axis on x."""
    al = _ex63_chain()
    m1 = np.array([[1 / R2, 0, 1 / R2, 0], [0, -1, 0, 0], [1 / R2, 0, -1 / R2, 0], [-10 / R2, 10, 10 / R2, 1]])
    m2 = np.array([[1 / R2, 0, -1 / R2, 0], [0, -1, 0, 0], [-1 / R2, 0, -1 / R2, 0], [10 / R2, 10, 10 / R2, 1]])
    np.testing.assert_allclose(np.array([10, 10, 0, 1]) @ m2, [20 / R2, 0, 0, 1], atol=1e-14)
    np.testing.assert_allclose(np.array([10, 10, 10, 1]) @ m1, [10 / R2, 0, 10 / R2, 1], atol=1e-14)
    np.testing.assert_allclose(np.array([10, 10, 0, 1]) @ m1, [0, 0, 20 / R2, 1], atol=1e-14)
    # h is the distance of the center from a0 along the axis
    assert np.linalg.norm(A1 - A0) == pytest.approx(20 / R2, rel=1e-15)
    np.testing.assert_allclose(T.apply_points(A1, al.M2), [20 / R2, 0, 0], atol=1e-14)


def _combined_matrix(phi):
    """[G][S(phi)][Tr_x][M2]^-1 by hand, times 2 (the text's factor 1/2 taken out)."""
    s, c = np.sin(phi), np.cos(phi)
    return np.array([[5 * (1 - s), -5 * R2 * c, -5 * (1 + s), 0],
                     [-(1 + s), -R2 * c, (1 - s), 0],
                     [0, 0, 0, 0],
                     [20, 20, 0, 2]])


@pytest.mark.parametrize("phi", [0.0, np.pi / 6, 1.0, 4.0])
def test_ex_6_3_combined_matrix(phi):
    """Erratum (6): the text prints the bottom row of (2x) [G][S][Tr_x][M2]^-1 as [20 20 0 0]; correct is
    [20 20 0 2] because the point's weight 1 is doubled by taking out the factor 1/2."""
    al = _ex63_chain()
    g = np.diag([A, B, 0.0, 1.0]) @ T.rotate_z(INC)  # [N][G] of the text: scale then incline by i
    np.testing.assert_allclose(g, [[5 * R2 / 2, 5 * R2 / 2, 0, 0], [-R2 / 2, R2 / 2, 0, 0], [0, 0, 0, 0],
                                   [0, 0, 0, 1]], atol=1e-14)
    combined = g @ s_matrix(phi) @ al.placement(20 / R2)
    np.testing.assert_allclose(2 * combined, _combined_matrix(phi), atol=1e-13)
    assert _combined_matrix(phi)[3].tolist() != [20, 20, 0, 0]


def test_ex_6_3_point_by_the_books_route():
    """Erratum (7): the text prints the bottom row at phi = pi/6 as [20 20 0 1]; correct is [20 20 0 2]
    because otherwise the result's weight is 1/2, not the printed 1. The printed point itself is right."""
    al = _ex63_chain()
    t, phi = np.pi / 2, np.pi / 6
    tvec = np.array([np.cos(t), np.sin(t), 0.0, 1.0])
    printed_step = np.array([[5 / 2, -5 * np.sqrt(6) / 2, -15 / 2, 0], [-3 / 2, -np.sqrt(6) / 2, 1 / 2, 0],
                             [0, 0, 0, 0], [20, 20, 0, 1]])
    np.testing.assert_allclose(_combined_matrix(phi)[:3], printed_step[:3], atol=1e-14)  # rows 1-3 right
    q = 0.5 * tvec @ _combined_matrix(phi)
    np.testing.assert_allclose(q, np.append(PRINTED_Q, 1.0), atol=1e-14)
    assert 0.5 * (tvec @ printed_step)[3] == 0.5  # the printed bottom row gives weight 1/2, not 1
    # the same through parasurf's helpers: [T][N][G] row, then [S] and the placement
    g = np.diag([A, B, 0.0, 1.0]) @ T.rotate_z(INC)
    np.testing.assert_allclose(matrix_form_point(tvec @ g, phi, al.placement(20 / R2)), np.append(PRINTED_Q, 1.0),
                               atol=1e-13)
    np.testing.assert_allclose(PRINTED_Q, [9.25, 9.388, 0.25], atol=5e-4)


def _ex63_revolution():
    al = _ex63_chain()
    profile = Ellipse(A, B).transform(T.rotate_z(INC) @ al.placement(np.linalg.norm(A1 - A0)))
    return Revolution(profile, axis_point=A0, axis_direction=A1 - A0)


def test_ex_6_3_point_verified_by_geometry():
    """The printed answer, checked without any matrix: axial offset, radius and angle on its circle."""
    d = (A1 - A0) / np.linalg.norm(A1 - A0)
    # profile point at t = pi/2 relative to the center, in (axial, radial) coordinates of the
    # ellipse's plane: [-b sin i, b cos i]
    axial, radial = -B * np.sin(INC), B * np.cos(INC)
    e_r = np.array([0.0, -1.0, 0.0])  # the book's local y axis in world (from [M2]^-1, row 2)
    e_b = np.cross(d, e_r)  # right-handed: direction of travel at phi = 0
    expected = A1 + axial * d + radial * (np.cos(np.pi / 6) * e_r + np.sin(np.pi / 6) * e_b)
    np.testing.assert_allclose(expected, PRINTED_Q, atol=1e-14)
    w = PRINTED_Q - A1
    assert w @ d == pytest.approx(axial, abs=1e-14)  # on the plane of its rotation circle
    assert np.linalg.norm(w - (w @ d) * d) == pytest.approx(radial, abs=1e-14)  # at the ellipse's distance
    assert np.linalg.norm(w) == pytest.approx(1.0, abs=1e-14)  # |P - center| = b at t = pi/2
    np.testing.assert_allclose(_ex63_revolution().evaluate(np.pi / 2, np.pi / 6), PRINTED_Q, atol=1e-13)


def test_ex_6_3_profile_and_self_intersection():
    s = _ex63_revolution()
    d = (A1 - A0) / np.linalg.norm(A1 - A0)
    p = s.profile.evaluate(np.linspace(0, 2 * np.pi, 9))
    # the ellipse lies in the plane spanned by the axis and y, centered at a1
    normal = np.cross(d, [0, 1, 0])
    np.testing.assert_allclose((p - A1) @ normal, 0.0, atol=1e-13)
    np.testing.assert_allclose(s.profile.evaluate(0.0), A1 + A * (np.cos(INC) * d + np.sin(INC) * np.array([0, -1, 0])),
                               atol=1e-13)
    # the profile crosses the axis (signed distance changes sign), hence the surface intersects itself
    signed = (p - A1) @ np.array([0, -1, 0])
    assert signed.min() < 0 < signed.max()
    # phi = 0 reproduces the profile and the Rodrigues form matches the chain at any (t, phi)
    al = _ex63_chain()
    g = np.diag([A, B, 0.0, 1.0]) @ T.rotate_z(INC)
    t = np.linspace(0, 2 * np.pi, 7)[:, None]
    phi = np.linspace(0, 2 * np.pi, 5)[None, :]
    tvec = np.stack(np.broadcast_arrays(np.cos(t), np.sin(t), 0 * t, 1 + 0 * t), axis=-1)
    chain = matrix_form_point(tvec @ g, phi, al.placement(20 / R2))
    np.testing.assert_allclose(chain[..., :3], s.evaluate(t, phi), atol=1e-12)
