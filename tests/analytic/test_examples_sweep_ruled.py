"""The text's worked examples on sweeps, ruled and developable surfaces, at their printed parameters.

Every expected value is derived by hand in the test that uses it; where the printed value is
wrong the test asserts the correct one and says why.

Errata found
------------
* Ex. 6-5 — Erratum: the text prints the Hermite matrix of Eq. 5-27 with second row
  ``-3 3 -2 1``; correct is ``-3 3 -2 -1``. The printed product matrix (second row
  ``6 -9 0 0``) and the printed answer Q(0.5, 0.5) = [3 1.5 5] follow from the wrong row;
  with it the curve misses its own end point (P(1) = [9 0 0] instead of P2 = [3 0 0]).
  The correct answer is Q(0.5, 0.5) = [1.5 1.5 5].
* Sec. 6-8 ruled-surface example — not an erratum but a gap: the seed text keeps only the last
  line, Q(0.5, 0.5) = 0.5 [1.125 1 0] + 0.5 [1.5 1 6] = [1.3125 1 3]; the defining curves are lost
  (a search of the public code and page corpora for the original data found nothing). The curves
  here are chosen to agree with every printed number and remark (the same ones as
  ``examples/sec6_08_ruled.py``): P(0, w) a cubic Bezier with a cusp at w = 1/2 through
  [1.125 1 0], P(1, w) a smooth cubic Bezier in z = 6 through [1.5 1 6]. Only the printed
  combination is the text's; the curves are ours.
* Ex. 6-4, Ex. 6-6 and Ex. 6-11: no errata (Ex. 6-6 prints no numbers; Ex. 6-4's
  [5 -1.5 0] and every line of Ex. 6-11 check out).
"""
import numpy as np
import pytest

from parasurf.analytic.base import Curve
from parasurf.analytic.curves import HermiteCubic, Line, Polyline
from parasurf.analytic.differential import curvature, fundamental_forms, grid_curvature, is_developable
from parasurf.analytic.splines import BezierCurve
from parasurf.analytic.surfaces.quadrics import EllipticCone
from parasurf.analytic.surfaces.ruled import Ruled
from parasurf.analytic.surfaces.sweep import PathSweep, Sweep


# -- Ex. 6-4: a line swept along one helical turn ------------------------------------
def ex64_T(s, l=10.0):
    """The text's [T(s)]: rotation 2 pi s about x, then translation l s along x (ufuncs + np.stack only)."""
    c, sn = np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)
    z, o = np.zeros_like(s), np.ones_like(s)
    return np.stack([np.stack([o, z, z, z], -1), np.stack([z, c, sn, z], -1),
                     np.stack([z, -sn, c, z], -1), np.stack([l * s, z, z, o], -1)], -2)


def test_ex_6_4_helical_sweep():
    """P(t) = [0 3t 0]; at s = 1/2, cos 2 pi s = -1, sin = 0, l s = 5:
    Q(0.5, 0.5) = [0 1.5 0 1][T(0.5)] = [5  -1.5  0], as printed (so l = 10)."""
    line = Line([0, 0, 0], [0, 3, 0])
    by_matrix = Sweep(line, ex64_T)
    named = Sweep.helical(line, (0, 0, 0), (1, 0, 0), pitch=10.0, turns=1.0)
    assert np.allclose(by_matrix(0.5, 0.5), [5.0, -1.5, 0.0], rtol=0, atol=1e-14)
    assert np.allclose(named(0.5, 0.5), [5.0, -1.5, 0.0], rtol=0, atol=1e-14)
    assert named.kind == "helical" and named.params["pitch"] == 10.0 and named.params["turns"] == 1.0
    # a quarter turn: y -> z, x advances l/4; a full turn: back in the xy plane, advanced l
    t = np.linspace(0, 1, 5)
    assert np.allclose(named(t, np.full(5, 0.25)), np.stack([2.5 + 0 * t, 0 * t, 3 * t], -1), atol=1e-14)
    assert np.allclose(named(t, np.full(5, 1.0)), np.stack([10 + 0 * t, 3 * t, 0 * t], -1), atol=1e-13)
    us, ss = np.linspace(0, 1, 4), np.linspace(0, 1, 9)
    assert np.allclose(named.grid(us, ss), by_matrix.grid(us, ss), rtol=0, atol=1e-13)
    for a, b in zip(named.grid_derivatives(us, ss), by_matrix.grid_derivatives(us, ss)):
        assert np.allclose(a, b, rtol=0, atol=1e-12)
    # the helicoid Q = [10 s, 3t cos 2 pi s, 3t sin 2 pi s] has Q_s = [10, -6 pi t sin, 6 pi t cos]
    d = named.derivatives(0.5, 0.5)
    assert np.allclose(d.Qv, [10.0, 0.0, -3 * np.pi], atol=1e-13)


# -- Ex. 6-5: a normalized cubic spline segment swept along z ------------------------
HERMITE_CORRECT = np.array([[2, -2, 1, 1], [-3, 3, -2, -1], [0, 0, 1, 0], [1, 0, 0, 0]], float)
HERMITE_PRINTED = np.array([[2, -2, 1, 1], [-3, 3, -2, 1], [0, 0, 1, 0], [1, 0, 0, 0]], float)
G65 = np.array([[0, 3, 0, 1], [3, 0, 0, 1], [3, 0, 0, 0], [3, 0, 0, 0]], float)  # P1 P2 P1' P2' (homogeneous)


def test_ex_6_5_cubic_spline_sweep_erratum():
    """Erratum: the text prints Q(0.5, 0.5) = [3 1.5 5]; correct is [1.5 1.5 5].

    Why: the printed Hermite matrix has second row -3 3 -2 1 instead of -3 3 -2 -1 (Eq. 5-27).
    With the correct row, [N][G] = [[0 6 0 0], [0 -9 0 0], [3 0 0 0], [0 3 0 1]], i.e.
    C(t) = [3t, 6t^3 - 9t^2 + 3, 0]: C(0) = P1 = [0 3 0], C(1) = P2 = [3 0 0], C'(0) = C'(1) = [3 0 0],
    and C(0.5) = [1.5, 0.75 - 2.25 + 3, 0] = [1.5 1.5 0]; the sweep adds 10 s = 5 along z.
    The printed product [[0 6 0 0], [6 -9 0 0], ...] is what the wrong row gives, and it puts
    the curve's end at [1 1 1 1][N][G] = [9 0 0], not at P2.
    """
    # the printed product matrix is exactly what the mistyped row produces ...
    printed_product = np.array([[0, 6, 0, 0], [6, -9, 0, 0], [3, 0, 0, 0], [0, 3, 0, 1]], float)
    assert np.array_equal(HERMITE_PRINTED @ G65, printed_product)
    # ... and it violates the end point: P(1) = [9 0 0] != P2
    assert np.array_equal(np.ones(4) @ printed_product, [9, 0, 0, 1])
    assert np.array_equal(np.array([0.125, 0.25, 0.5, 1]) @ printed_product, [3, 1.5, 0, 1])  # the printed [3 1.5 (5)]
    correct_product = HERMITE_CORRECT @ G65
    assert np.array_equal(correct_product, [[0, 6, 0, 0], [0, -9, 0, 0], [3, 0, 0, 0], [0, 3, 0, 1]])
    assert np.array_equal(np.ones(4) @ correct_product, [3, 0, 0, 1])

    curve = HermiteCubic([0, 3, 0], [3, 0, 0], [3, 0, 0], [3, 0, 0])
    named = Sweep.translation(curve, [0, 0, 10])

    def T(s):
        z, o = np.zeros_like(s), np.ones_like(s)
        return np.stack([np.stack([o, z, z, z], -1), np.stack([z, o, z, z], -1),
                         np.stack([z, z, o, z], -1), np.stack([z, z, 10 * s, o], -1)], -2)

    by_matrix = Sweep(curve, T)
    for sw in (named, by_matrix):
        assert np.allclose(sw(0.5, 0.5), [1.5, 1.5, 5.0], rtol=0, atol=1e-14)
        assert not np.allclose(sw(0.5, 0.5), [3.0, 1.5, 5.0])
        assert np.allclose(sw(1.0, 0.0), [3.0, 0.0, 0.0], atol=1e-14)   # P2, not [9 0 0]
        t = np.linspace(0, 1, 7)
        assert np.allclose(sw(t, np.full(7, 0.3)), np.stack([3 * t, 6 * t ** 3 - 9 * t ** 2 + 3, 3 + 0 * t], -1),
                           atol=1e-13)
    assert named.kind == "translation" and np.allclose(named.params["vector"], [0, 0, 10])
    # a translational sweep of a planar curve is a cylinder: developable
    assert is_developable(named)


# -- Ex. 6-6: a square swept along a curved path, normal on the tangent ------------
class Ex66Path(Curve):
    """x = 10 s, y = cos(pi s) - 1, z = 0 with exact derivatives to order 3."""

    max_derivative = 3

    @property
    def domain(self):
        return (0.0, 1.0)

    def _evaluate(self, s):
        return np.stack([10 * s, np.cos(np.pi * s) - 1, 0 * s], -1)

    def _derivative(self, s, n):
        p = np.pi
        y = [-p * np.sin(p * s), -p ** 2 * np.cos(p * s), p ** 3 * np.sin(p * s)][n - 1]
        x = [10 + 0 * s, 0 * s, 0 * s][n - 1]
        return np.stack([x, y, 0 * s], -1)


def ex66_T(s):
    """The text's [T(s)] with psi = atan(-pi sin(pi s) / 10), as printed."""
    psi = np.arctan(-np.pi * np.sin(np.pi * s) / 10)
    c, sn = np.cos(psi), np.sin(psi)
    z, o = np.zeros_like(s), np.ones_like(s)
    return np.stack([np.stack([c, sn, z, z], -1), np.stack([-sn, c, z, z], -1),
                     np.stack([z, z, o, z], -1), np.stack([10 * s, np.cos(np.pi * s) - 1, z, o], -1)], -2)


SQUARE = Polyline([[0, -1, 1], [0, -1, -1], [0, 1, -1], [0, 1, 1]], closed=True)


def test_ex_6_6_square_sweep():
    """At s = 1/2: tan psi = -pi/10, cos psi = 10/d, sin psi = -pi/d, d = sqrt(100 + pi^2), and
    P1 [0 -1 1 1][T] = [-(-1) sin psi ... ] = [5 - pi/d, -1 - 10/d, 1]."""
    text = Sweep(SQUARE, ex66_T)
    path = Ex66Path()
    ps = PathSweep(SQUARE, path, frame="tangent")
    d = np.sqrt(100 + np.pi ** 2)
    for sw in (text, ps):
        assert np.allclose(sw(0.0, 0.5), [5 - np.pi / d, -1 - 10 / d, 1.0], rtol=0, atol=1e-14)
        assert np.allclose(sw(2.0, 1.0), [10.0, -1.0, -1.0], atol=1e-14)   # P3 at s = 1: psi = 0
    ts, ss = np.linspace(0, 4, 17), np.linspace(0, 1, 21)
    assert np.allclose(ps.grid(ts, ss), text.grid(ts, ss), rtol=0, atol=1e-13)
    # exact derivatives agree too, Q_ss included (hyper-duals on the text's matrix, jets on the path)
    for a, b in zip(ps.grid_derivatives(ts, ss), text.grid_derivatives(ts, ss)):
        assert np.allclose(a, b, rtol=0, atol=1e-12)
    # the profile normal stays on the path tangent: the square's image lies in the plane through
    # C(s) normal to [10, -pi sin(pi s), 0], and its plane normal [1 0 0][T] is parallel to it
    tangent = np.stack([10 + 0 * ss, -np.pi * np.sin(np.pi * ss), 0 * ss], -1)
    tangent /= np.linalg.norm(tangent, axis=-1, keepdims=True)
    for sw in (text, ps):
        off = sw.grid(ts, ss) - path(ss)[None]
        assert np.abs(np.einsum("tsi,si->ts", off, tangent)).max() < 1e-13
    normal_image = ex66_T(ss)[:, 0, :3]
    assert np.abs(np.cross(normal_image, tangent)).max() < 1e-15
    # a planar path's rotation-minimizing frame is the in-plane rotation: rmf = tangent here
    rmf = PathSweep(SQUARE, path, frame="rmf")
    assert np.allclose(rmf.grid(ts, ss), ps.grid(ts, ss), rtol=0, atol=1e-12)
    # the path has an inflection at s = 1/2 (y'' = -pi^2 cos(pi s) = 0): no Frenet frame there
    with pytest.raises(ValueError, match="frenet.*non-zero curvature"):
        PathSweep(SQUARE, path, frame="frenet")


# -- Sec. 6-8: ruled surface between a cusped and a smooth curve --------------------
C0 = BezierCurve([[0, 0, 0], [2.5, 2, 0], [-0.5, 0, 0], [3, 2, 0]])
C1 = BezierCurve([[0, 0, 6], [1, 2, 6], [2, 0, 6], [3, 2, 6]])


def test_sec_6_8_ruled_surface():
    """Q(0.5, 0.5) = P(0, 0.5)(1 - 0.5) + P(1, 0.5)(0.5) = 0.5[1.125 1 0] + 0.5[1.5 1 6] = [1.3125 1 3].

    The curves are reconstructed (see the module docstring). By hand with the cubic Bernstein
    weights at w = 1/2, (1, 3, 3, 1)/8: P(0, 1/2) = [(7.5 - 1.5 + 3)/8, (6 + 0 + 2)/8, 0] = [1.125 1 0],
    P(1, 1/2) = [(3 + 6 + 3)/8, (6 + 2)/8, 6] = [1.5 1 6].
    """
    r = Ruled(C0, C1)
    assert np.allclose(r(0.0, 0.5), [1.125, 1.0, 0.0], rtol=0, atol=1e-15)
    assert np.allclose(r(1.0, 0.5), [1.5, 1.0, 6.0], rtol=0, atol=1e-15)
    assert np.allclose(r(0.5, 0.5), [1.3125, 1.0, 3.0], rtol=0, atol=1e-15)
    # P(0, w) has a cusp at w = 1/2: its hodograph 3[(1-w)^2 (B1-B0) + 2w(1-w)(B2-B1) + w^2 (B3-B2)]
    # vanishes there (B3 - B0 = B1 - B2), while the second derivative 3(B3 - B2 - B1 + B0) = [3 0 0]
    # and the third 6(B3 - 3 B2 + 3 B1 - B0) = 6 [12 8 0] are not parallel: an ordinary cusp
    assert np.allclose(C0.derivative(0.5), 0.0, atol=1e-14)
    assert np.allclose(C0.derivative(0.5, 2), [3.0, 0.0, 0.0], atol=1e-13)
    assert np.allclose(C0.derivative(0.5, 3), [72.0, 48.0, 0.0], atol=1e-12)
    # P(1, w) is smooth: its hodograph's x component is 3 for every w
    w = np.linspace(0, 1, 101)
    assert np.allclose(C1.derivative(w)[:, 0], 3.0)
    # at the cusp the surface is degenerate (Q_w = 0 at u = 0): curvature is NaN, not a crash
    assert np.isnan(curvature(r, 0.0, 0.5).K)
    assert np.isfinite(curvature(r, 0.5, 0.5).K)
    # the rulings are straight lines: z = 6u independent of w
    assert np.allclose(r(np.full(101, 0.25), w)[:, 2], 1.5)


# -- Ex. 6-11: the elliptic cone is developable ------------------------------------
@pytest.mark.parametrize("a,b,c", [(1.0, 2.0, 3.0), (0.5, 0.5, 4.0), (3.0, 1.0, 0.2)])
def test_ex_6_11_elliptic_cone_is_developable(a, b, c):
    """Q = [a u cos w, b u sin w, c u]: Q_u x Q_w = [-bcu cos w, -acu sin w, abu],
    |Q_u x Q_w|^2 = (abu)^2 {(c/a cos w)^2 + (c/b sin w)^2 + 1}, A = 0, B = 0, C = abc u^2, so
    K = (AC - B^2)/|Q_u x Q_w|^4 = 0 for u > 0 (Eq. 6-48). At u = 0 |Q_u x Q_w| = 0: the text
    takes K = 0 there by L'Hopital; parasurf reports NaN (degenerate) and is_developable skips it."""
    cone = EllipticCone(a, b, c)
    u, w = np.meshgrid(np.linspace(0.05, 1, 9), np.linspace(0, 2 * np.pi, 13), indexing="ij")
    d = cone.derivatives(u, w)
    n = np.cross(d.Qu, d.Qv)
    assert np.allclose(n, np.stack([-b * c * u * np.cos(w), -a * c * u * np.sin(w), a * b * u], -1), atol=1e-14)
    w2 = (a * b * u) ** 2 * ((c / a * np.cos(w)) ** 2 + (c / b * np.sin(w)) ** 2 + 1)
    assert np.allclose(np.einsum("...i,...i->...", n, n), w2, rtol=1e-13)
    f = fundamental_forms(cone, u, w)
    W = np.sqrt(w2)
    assert np.allclose(f.L * W, 0.0, atol=1e-13)                # A
    assert np.allclose(f.M * W, 0.0, atol=1e-13)                # B
    assert np.allclose(f.N * W, a * b * c * u ** 2, rtol=1e-12)  # C
    k = curvature(cone, u, w)
    assert np.all(np.abs(k.K) <= 1e-14 * np.maximum(np.abs(k.k_min), np.abs(k.k_max)) ** 2)
    assert is_developable(cone)
    # the apex is degenerate, and K -> 0 as u -> 0+ (the L'Hopital limit)
    assert np.isnan(curvature(cone, 0.0, 1.0).K)
    assert abs(curvature(cone, 1e-8, 1.0).K) < 1e-6
    g = grid_curvature(cone, np.linspace(0, 1, 5), np.linspace(0, 2 * np.pi, 7))
    assert np.all(np.isnan(g.K[0])) and np.all(np.isfinite(g.K[1:]))
