"""Flat patterns (parasurf.analytic.develop) against closed forms derived by hand.

* cylinder: the rectangle 2 pi r x L (a partial turn: r angle x L);
* cone and frustum (any axis, full or partial turn): the annular sector with slant radii
  R = s r / |r2 - r1| (s the slant) and angle 2 pi |r2 - r1| / s, area (theta / 2)(R2^2 - R1^2);
* the neutral surface of a t-thick sheet at k t: cylinder radius r + k t, cone slant radii
  R + k t cot(a) (a the half-angle), so the arcs measure 2 pi (r + k t cos a);
* the elliptic cone of Ex. 6-11: |P| = u |v(w)|, the angle the arc length of the spherical image
  (measured here as great-circle chords of a fine polygon, Richardson-extrapolated);
* the tangent developable of a helix: developed into the tangents of the circle of radius 1/kappa,
  area kappa S (l1^2 - l0^2) / 2, edges S sqrt(1 + l^2 kappa^2);
* the rectangle-to-round transition: triangles and oblique-cone pieces summed by hand;
* a hyperbolic paraboloid and a sphere are refused with max |K| = 1 and 1/r^2 in the message.
"""
from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

import parasurf as ps
from parasurf.analytic.base import Curve
from parasurf.analytic.develop import ArcSegment, CurveSegment, LineSegment, develop, develop_faces, developability
from parasurf.analytic.measure import area as surface_area

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
CLOSED = 1e-9   # the bound of the closed forms


def rel(a, b):
    return abs(a - b) / abs(b)


def _arcs(p):
    return sorted((s for s in p.outline if isinstance(s, ArcSegment)), key=lambda s: s.radius)


# ---------------------------------------------------------------------------
# cylinder and cone (revolved lines)
# ---------------------------------------------------------------------------
def test_cylinder_is_a_rectangle():
    r, L = 2.0, 6.0
    p = develop(ps.Cylinder(r, L))
    assert p.kind == "rectangle"
    assert all(isinstance(s, LineSegment) for s in p.outline) and len(p.outline) == 4
    xmin, ymin, xmax, ymax = p.bbox
    assert rel(xmax - xmin, L) < CLOSED and rel(ymax - ymin, 2 * math.pi * r) < CLOSED
    assert rel(p.area, 2 * math.pi * r * L) < CLOSED
    assert rel(p.perimeter, 2 * (2 * math.pi * r + L)) < CLOSED
    assert p.proof.passed and p.proof.bound == CLOSED
    assert [q.kind for q in p.pieces] == ["cylindrical"]
    # bend lines: rulings parallel to the axis, each of length L
    assert p.rulings and all(rel(b.length, L) < CLOSED for b in p.rulings)


def test_partial_cylinder_about_an_axis():
    r, L, angle = 1.5, 4.0, 2.0
    s = ps.Revolution(ps.Line([r, 0, 0], [r, 0, L]), axis_direction=(0, 0, 1), angle=angle)
    p = develop(s)
    assert p.kind == "rectangle" and p.seam is None
    assert rel(p.area, r * angle * L) < CLOSED
    assert rel(p.perimeter, 2 * (r * angle + L)) < CLOSED
    with pytest.raises(ValueError, match="open in phi"):
        develop(s, seam=1.0)


@pytest.mark.parametrize("r1,r2,L", [(1.0, 3.0, 5.0), (3.0, 1.0, 5.0), (0.0, 2.0, 4.0)])
def test_cone_is_an_annular_sector(r1, r2, L):
    s = math.hypot(L, r2 - r1)
    R1, R2 = s * r1 / abs(r2 - r1), s * r2 / abs(r2 - r1)
    theta = 2 * math.pi * abs(r2 - r1) / s
    p = develop(ps.Cone(r1, r2, L))
    assert p.kind == "annular sector"
    arcs = _arcs(p)
    radii = [a.radius for a in arcs]
    assert np.allclose(radii, sorted(x for x in (R1, R2) if x > 0), rtol=CLOSED, atol=0)
    for a in arcs:
        assert rel(abs(a.end_angle - a.start_angle), theta) < CLOSED
    area = 0.5 * theta * (R2 ** 2 - R1 ** 2)
    assert rel(p.area, abs(area)) < CLOSED
    assert rel(p.proof.area_surface, math.pi * (r1 + r2) * s) < CLOSED
    assert rel(p.perimeter, theta * (R1 + R2) + 2 * s) < CLOSED
    assert p.proof.passed and max(p.proof.area_error, p.proof.max_length_error, p.proof.metric_error) < CLOSED


def test_ex6_01_cone_and_a_rigid_move_give_the_same_sector():
    # Ex. 6-1: [1 1 0]-[6 2 0] about x: radii 1 -> 2 over 5, slant sqrt(26)
    s = math.sqrt(26.0)
    cone = ps.Revolution(ps.Line([1, 1, 0], [6, 2, 0]))
    moved = cone.transform(ps.transforms.rotate_about((1, 2, 3), (1, 1, 0), 0.7))
    for surf in (cone, moved):
        p = develop(surf)
        assert np.allclose([a.radius for a in _arcs(p)], [s, 2 * s], rtol=CLOSED)
        assert rel(p.area, 0.5 * (2 * math.pi / s) * (4 * 26 - 26)) < CLOSED


def test_partial_cone_about_z():
    # frustum r 1 -> 2 over height 2, a quarter turn: sector angle (pi/2) |dr| / s
    s = math.hypot(1.0, 2.0)
    surf = ps.Revolution(ps.Line([1, 0, 0], [2, 0, 2]), axis_direction=(0, 0, 1), angle=math.pi / 2)
    p = develop(surf)
    theta = 0.5 * math.pi / s
    assert rel(p.area, 0.5 * theta * ((2 * s) ** 2 - s ** 2)) < CLOSED


def test_disc_closes_up_without_a_seam():
    # Fig. 6-3: a line perpendicular to the axis revolved: the annulus itself, two loops, no seam
    p = develop(ps.Revolution(ps.Line([0, 1, 0], [0, 3, 0])))
    assert p.closed_up and p.seam is None and p.loops == 2
    assert all(isinstance(s, ArcSegment) for s in p.outline)
    assert rel(p.area, math.pi * (9 - 1)) < CLOSED
    assert rel(p.perimeter, 2 * math.pi * (1 + 3)) < CLOSED
    assert p.rulings == () and [q.kind for q in p.pieces] == ["planar"]


# ---------------------------------------------------------------------------
# sheet thickness: the neutral surface
# ---------------------------------------------------------------------------
def test_neutral_cylinder_has_the_mean_radius():
    r, L, t, k = 50.0, 100.0, 4.0, 0.5
    p = develop(ps.Cylinder(r, L), thickness=t, kfactor=k)
    width = p.bbox[3] - p.bbox[1]
    assert rel(width, 2 * math.pi * (r + k * t)) < CLOSED
    assert p.thickness == t and p.kfactor == k and abs(abs(p.offset) - k * t) < 1e-12
    assert p.proof.passed


def test_neutral_cone_rolls_to_the_mean_diameter():
    # the hopper of examples/flat_frustum_hopper.py: s = 375, sin a = 0.6, cos a = 0.8
    cone = ps.Revolution(ps.Line([75, 0, 0], [300, 0, 300]), axis_direction=(0, 0, 1))
    p = develop(cone, thickness=3.0)   # the default K-factor 0.44: k t = 1.32
    inner, outer = _arcs(p)
    assert np.allclose([inner.radius, outer.radius], [125 + 1.76, 500 + 1.76], rtol=CLOSED)
    for arc, r in ((inner, 75.0), (outer, 300.0)):
        assert rel(arc.length, 2 * math.pi * (r + 1.32 * 0.8)) < CLOSED   # rolled: the neutral circle
    assert rel(p.area, 0.6 * math.pi * ((501.76) ** 2 - (126.76) ** 2)) < CLOSED
    assert p.proof.passed and p.proof.area_error < CLOSED


def test_flat_part_ignores_thickness():
    p = develop(ps.Revolution(ps.Line([0, 1, 0], [0, 3, 0])), thickness=2.0)
    assert p.offset == 0.0 and rel(p.area, 8 * math.pi) < CLOSED


def test_kfactor_and_thickness_are_checked():
    with pytest.raises(ValueError, match="kfactor"):
        develop(ps.Cylinder(1, 1), thickness=0.1, kfactor=1.5)
    with pytest.raises(ValueError, match="thickness"):
        develop(ps.Cylinder(1, 1), thickness=-1)


# ---------------------------------------------------------------------------
# the elliptic cone of Ex. 6-11
# ---------------------------------------------------------------------------
def _spherical_image_length(a, b, c, n):
    w = np.linspace(0, 2 * np.pi, n + 1)
    e = np.stack([a * np.cos(w), b * np.sin(w), np.full_like(w, c)], -1)
    e /= np.linalg.norm(e, axis=-1, keepdims=True)
    return float(np.sum(2 * np.arcsin(0.5 * np.linalg.norm(np.diff(e, axis=0), axis=-1))))


def test_elliptic_cone_keeps_apex_distance_and_spherical_angle():
    a, b, c = 2.0, 1.0, 3.0
    p = develop(ps.EllipticCone(a, b, c))
    assert p.kind == "elliptic cone sector"
    # the angle: great-circle polygon of the spherical image, error O(h^2) removed by Richardson
    l1, l2 = _spherical_image_length(a, b, c, 4000), _spherical_image_length(a, b, c, 8000)
    angle = (4 * l2 - l1) / 3
    ends = p.map(np.array([1.0, 1.0]), np.array([0.0, 2 * np.pi]))
    got = math.atan2(ends[1, 1], ends[1, 0]) % (2 * math.pi)
    assert rel(got, angle) < 1e-9
    # apex distance kept: |P(u, w)| = u |[a cos w, b sin w, c]|
    u, w = np.array([0.3, 0.7, 1.0]), np.array([0.4, 2.0, 5.5])
    assert np.allclose(np.linalg.norm(p.map(u, w), axis=-1),
                       u * np.sqrt((a * np.cos(w)) ** 2 + (b * np.sin(w)) ** 2 + c * c), rtol=1e-13)
    # area: (1/2) int |v x v'| dw, by scipy's quad on the hand formula
    hand, _ = integrate.quad(lambda t: 0.5 * math.sqrt((b * c * math.cos(t)) ** 2 + (a * c * math.sin(t)) ** 2
                                                       + (a * b) ** 2), 0, 2 * math.pi, epsabs=0, epsrel=1e-13)
    assert rel(p.proof.area_surface, hand) < 1e-11 and rel(p.area, hand) < 1e-11
    assert rel(p.area, surface_area(ps.EllipticCone(a, b, c))) < 1e-11
    assert p.proof.passed


def test_circular_elliptic_cone_is_the_circular_sector():
    a, c = 1.5, 2.0
    p = develop(ps.EllipticCone(a, a, c, u_range=(0.5, 1.0)))
    ell = math.hypot(a, c)
    arcs = _arcs(p)
    assert np.allclose([x.radius for x in arcs], [0.5 * ell, ell], rtol=CLOSED)
    assert rel(abs(arcs[1].end_angle - arcs[1].start_angle), 2 * math.pi * a / ell) < CLOSED


def test_elliptic_cone_with_thickness_is_integrated():
    p = develop(ps.EllipticCone(2.0, 1.0, 3.0, u_range=(0.2, 1.0)), thickness=0.05)
    assert p.kind == "ruled" and p.proof.passed and p.proof.bound == 1e-8
    assert p.proof.area_error < 1e-12 and p.proof.max_length_error < 1e-12


# ---------------------------------------------------------------------------
# general ruled surfaces: the tangent developable of a helix
# ---------------------------------------------------------------------------
class _HelixTangentCurve(Curve):
    """h(t) + lam T(t): the helix h = [a cos t, a sin t, c t] moved lam along its unit tangent."""

    def __init__(self, a, c, lam, t_max):
        self.a, self.c, self.lam, self.t_max = a, c, lam, t_max
        self.ell = math.hypot(a, c)

    @property
    def domain(self):
        return (0.0, self.t_max)

    def _evaluate(self, t):
        a, c, k = self.a, self.c, self.lam / self.ell
        return np.stack([a * np.cos(t) - k * a * np.sin(t), a * np.sin(t) + k * a * np.cos(t), c * t + k * c], -1)

    def _derivative(self, t, n):
        a, k = self.a, self.lam / self.ell
        ct, st = np.cos(t), np.sin(t)
        if n == 1:
            return np.stack([-a * st - k * a * ct, a * ct - k * a * st, np.full_like(t, self.c)], -1)
        return np.stack([-a * ct + k * a * st, -a * st - k * a * ct, np.zeros_like(t)], -1)


def test_tangent_developable_of_a_helix():
    a, c, l0, l1, T = 1.0, 0.5, 0.3, 1.5, 3.0
    ell = math.hypot(a, c)
    kappa, S = a / ell ** 2, ell * T
    surf = ps.Ruled(_HelixTangentCurve(a, c, l0, T), _HelixTangentCurve(a, c, l1, T))
    assert developability(surf).developable
    p = develop(surf)
    assert p.kind == "ruled" and [q.kind for q in p.pieces] == ["tangent developable"]
    assert rel(p.area, kappa * S * (l1 ** 2 - l0 ** 2) / 2) < 1e-10
    lengths = {e.edge: e.pattern for e in p.proof.edges}
    assert rel(lengths["u=0"], S * math.sqrt(1 + (l0 * kappa) ** 2)) < 1e-10
    assert rel(lengths["u=1"], S * math.sqrt(1 + (l1 * kappa) ** 2)) < 1e-10
    assert rel(lengths["w=0"], l1 - l0) < 1e-12
    # the map against the plane development (circle of radius 1/kappa and its tangents), up to a
    # rigid motion: all pairwise distances agree
    rng = np.random.default_rng(1)
    u, w = rng.random(25), rng.random(25)
    lam, s = l0 + u * (l1 - l0), S * w
    z = np.exp(1j * kappa * s) / kappa + lam * 1j * np.exp(1j * kappa * s)
    hand = np.stack([z.real, z.imag], -1)
    got = p.map(u, w)
    d_hand = np.linalg.norm(hand[:, None] - hand[None], axis=-1)
    d_got = np.linalg.norm(got[:, None] - got[None], axis=-1)
    assert np.max(np.abs(d_got - d_hand)) < 1e-10 * S
    uu, ww = p.inverse(got)
    assert np.allclose(uu, u, atol=1e-10) and np.allclose(ww, w, atol=1e-10)


def test_a_strip_wound_past_a_full_turn_overlaps():
    # the developed edge of regression turns by kappa S = a T / sqrt(a^2 + c^2): 2.7 rad for T = 3,
    # 8 rad (more than 2 pi) for T = 9, and then the pattern crosses itself
    short = develop(ps.Ruled(_HelixTangentCurve(1.0, 0.5, 0.3, 3.0), _HelixTangentCurve(1.0, 0.5, 1.5, 3.0)))
    long = develop(ps.Ruled(_HelixTangentCurve(1.0, 0.5, 0.3, 9.0), _HelixTangentCurve(1.0, 0.5, 1.5, 9.0)))
    assert not short.overlaps and long.overlaps and long.proof.passed


def test_first_fundamental_form_of_the_map():
    """E, F, G of the pattern's Jacobian against the surface's own derivatives (independent of the proof)."""
    surf = ps.Ruled(_HelixTangentCurve(1.0, 0.5, 0.3, 3.0), _HelixTangentCurve(1.0, 0.5, 1.5, 3.0))
    p = develop(surf)
    u, w = np.meshgrid(np.linspace(0.05, 0.95, 7), np.linspace(0.03, 0.97, 9), indexing="ij")
    pu, pw = p.jacobian(u, w)
    d = surf.derivatives(u, w)
    for a, b, x, y in ((pu, pu, d.Qu, d.Qu), (pu, pw, d.Qu, d.Qv), (pw, pw, d.Qv, d.Qv)):
        assert np.allclose(np.sum(a * b, -1), np.sum(x * y, -1), rtol=0, atol=1e-10 * np.max(np.sum(d.Qv ** 2, -1)))


def test_rulings_along_w_are_swapped_back():
    # patch_bspline.py's exact quarter cylinder r = 10, height 20: degree 2 in u (the arc), 1 in w
    import runpy

    ns = runpy.run_path(str(EXAMPLES / "patch_bspline.py"))
    surf = next(p.surface for p in ns["PARTS"] if p.name == "patch_nurbs_quarter_cylinder")
    p = develop(surf)
    assert p.transposed and p.kind == "ruled"
    xmin, ymin, xmax, ymax = p.bbox
    assert sorted([xmax - xmin, ymax - ymin]) == pytest.approx(sorted([5 * math.pi, 20.0]), rel=1e-12)
    assert rel(p.area, 100 * math.pi) < 1e-12
    u, w = np.array([0.1, 0.5, 0.9]), np.array([0.2, 0.5, 0.7])
    uu, ww = p.inverse(p.map(u, w))
    assert np.allclose(uu, u, atol=1e-10) and np.allclose(ww, w, atol=1e-10)
    pu, pw = p.jacobian(u, w)
    d = surf.derivatives(u, w)
    assert np.allclose(np.sum(pu * pu, -1), np.sum(d.Qu * d.Qu, -1), rtol=1e-12)
    assert np.allclose(np.sum(pw * pw, -1), np.sum(d.Qv * d.Qv, -1), rtol=1e-12)
    # the sheet on the convex side whichever way the patch's normal points: mean radius 10 + k t
    thick = develop(surf, thickness=1.0, kfactor=0.5)
    assert rel(thick.area, 0.5 * math.pi * 10.5 * 20.0) < 1e-12


# ---------------------------------------------------------------------------
# the composite: the rectangle-to-round transition of examples/flat_transition.py
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def transition():
    import runpy

    return runpy.run_path(str(EXAMPLES / "flat_transition.py"))["TRANSITION"]


A, B, R, H = 200.0, 150.0, 100.0, 250.0


def _transition_area():
    triangles = 2 * A * math.hypot(B - R, H) + 2 * B * math.hypot(A - R, H)
    cone, _ = integrate.quad(lambda t: 0.5 * R * math.hypot(H, R - A * math.cos(t) - B * math.sin(t)),
                             0, math.pi / 2, epsabs=0, epsrel=1e-13)
    return triangles + 4 * cone


def test_transition_is_one_connected_pattern(transition):
    p = develop(transition)
    assert p.loops == 1 and p.seam == 0.0
    assert [q.kind for q in p.pieces] == ["planar", "conical"] * 4 + ["planar"]
    assert rel(p.area, _transition_area()) < 1e-12
    assert rel(p.perimeter, 2 * (2 * A + 2 * B) + 2 * math.pi * R + 2 * math.hypot(B - R, H)) < 1e-12
    # the rectangle's sides are straight in the pattern, the circle's quarters are curves
    kinds = {(type(s).__name__, s.edge) for s in p.outline}
    assert kinds == {("LineSegment", "u=0"), ("CurveSegment", "u=1"), ("LineSegment", "w=0 (seam, start)"),
                     ("LineSegment", "w=1 (seam, end)")}
    # bend lines only on the cone pieces, all fanning out of the four corners
    apexes = {tuple(np.round(b.start, 6)) for b in p.rulings}
    assert len(apexes) == 4
    assert p.proof.passed and p.proof.integration_error < 1e-12


def test_transition_seam_where_the_user_says(transition):
    # the seam on the middle of the x = +A side, the ruling from [A 0 0] to [R 0 H]
    p = develop(transition, seam=2.5 / 9)
    assert p.seam == pytest.approx(2.5 / 9)
    assert rel(p.area, _transition_area()) < 1e-12
    assert rel(p.perimeter, 2 * (2 * A + 2 * B) + 2 * math.pi * R + 2 * math.hypot(A - R, H)) < 1e-12
    u, w = np.array([0.2, 0.5, 0.9]), np.array([0.1, 0.6, 0.95])
    uu, ww = p.inverse(p.map(u, w))
    assert np.allclose(uu, u, atol=1e-9) and np.allclose(ww, w, atol=1e-9)


# ---------------------------------------------------------------------------
# refusals and approximations
# ---------------------------------------------------------------------------
def _max_k(message):
    return float(re.search(r"max \|K\| = ([0-9.eE+-]+)", message).group(1))


def test_hyperbolic_paraboloid_is_refused_with_max_K():
    # Q = [u, w, u w]: K = -1 / (1 + u^2 + w^2)^2, largest |K| = 1 at (0, 0)
    hp = ps.Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match=r"not developable") as err:
        develop(hp)
    assert rel(_max_k(str(err.value)), 1.0) < 1e-6
    assert "(u, w) = (0, 0)" in str(err.value)


def test_sphere_is_refused_with_max_K():
    with pytest.raises(ValueError, match="not developable") as err:
        develop(ps.Sphere(2.0))
    assert rel(_max_k(str(err.value)), 0.25) < 1e-6
    with pytest.raises(ValueError, match="neither the theta- nor the phi-lines are straight"):
        develop(ps.Sphere(2.0), strain_ok=True)


def test_near_developable_only_on_request_with_strain():
    eps = 1e-3
    twisted = ps.Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, eps])   # K ~ -eps^2
    assert not developability(twisted).developable
    with pytest.raises(ValueError, match="strain_ok"):
        develop(twisted)
    p = develop(twisted, strain_ok=True)
    assert not p.proof.developable and p.proof.passed
    assert 0 < p.proof.strain < 10 * eps ** 2


def test_faces_meeting_along_curves():
    # Fig. 6-4: a closed polygon revolved: a cylinder, two discs and a cone, creases between them
    surf = ps.Revolution(ps.Polyline([[0, 1, 0], [0, 2, 0], [3, 3, 0], [4, 3, 0], [4, 1, 0]], closed=True))
    with pytest.raises(ValueError, match="develop_faces"):
        develop(surf)
    faces = develop_faces(surf)
    assert len(faces) == 5 and all(f.proof.passed for f in faces)
    assert rel(sum(f.area for f in faces), surface_area(surf)) < 1e-10


def test_segments_are_consistent():
    p = develop(ps.EllipticCone(2.0, 1.0, 3.0, u_range=(0.5, 1.0)))
    curves = [s for s in p.outline if isinstance(s, CurveSegment)]
    assert len(curves) == 2
    for s in curves:
        fit = s.points(1e-3)
        poly = float(np.sum(np.linalg.norm(np.diff(fit.points, axis=0), axis=-1)))
        assert s.length - fit.length_bound <= poly <= s.length and fit.max_sagitta <= 1e-3
    # consecutive segments meet
    for a, b in zip(p.outline, p.outline[1:] + p.outline[:1]):
        assert math.dist(a.end, b.start) < 1e-12 * p.perimeter


def test_analytic_develop_stays_numpy_only():
    code = ("import sys, parasurf.analytic.develop; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('OCP', 'ezdxf', 'build123d', 'cadquery')]; "
            "sys.exit(1 if bad else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
