"""A real part: an intake transition lofted through three sections, smooth and ruled.

Three sections in parallel planes (Eq. 4-4 ellipses, all over t in [0, 2 pi], so the same t
corresponds): an elliptic intake 120 x 60 mm at z = 0 (a0 = 60, b0 = 30), an ellipse 90 x 70 at
z = 50 (a1 = 45, b1 = 35) and a round outlet D 80 at z = 100 (a2 = b2 = 40). The loft
Q(u, w) = sum_i L_i(u) S_i(w), u in [0, 2], passes through section i at u = i.

1. ``part_loft_three``: the smooth loft, degree min(3, N - 1) = 2 in u: the quadratic
   interpolating the sections (the Lagrange basis on u = 0, 1, 2). Every point is blended with
   the same weights, so the section at u is the ellipse [a(u) cos t, b(u) sin t, z(u)] with
   a(u) = sum a_i L_i(u), b(u) likewise and z(u) = 50 u (a quadratic through collinear heights
   is the line). Its area is pi a(u) b(u), so V = 50 pi integral_0^2 a(u) b(u) du = 50 pi a^T G b
   with the Gram matrix of the Lagrange basis G_ij = integral_0^2 L_i L_j du =
   [[4, 2, -1], [2, 16, 2], [-1, 2, 4]] / 15 (by hand: L0 = x (x - 1) / 2, L1 = 1 - x^2,
   L2 = x (x + 1) / 2 with x = u - 1):
   G b = [150, 700, 200] / 15 and a^T G b = (60 150 + 45 700 + 40 200) / 15 = 48500 / 15, so
   V = 50 pi 48500 / 15 = 161666.67 pi = 507890.812330350 mm^3.
2. ``part_loft_three_ruled``: the ruled loft (Eq. 6-43 between neighbours), two frusta of
   elliptic cones: on each span a(u), b(u) are linear and integral_0^1 a b du =
   (a0 b0 + a1 b1) / 3 + (a0 b1 + a1 b0) / 6, so
   V = 50 pi ((1800 + 1575) / 3 + (2100 + 1350) / 6 + (1575 + 1600) / 3 + (1800 + 1400) / 6)
     = 50 pi (1125 + 575 + 1058.33 + 533.33) = 164583.33 pi = 517053.790903320 mm^3.

Both are exact B-spline surfaces (the sections share one rational form) capped with the two planar
end sections.

Errata: none (not a worked example of the text).
"""
import math

import numpy as np

import parasurf as ps

SECTIONS = [(60.0, 30.0, 0.0), (45.0, 35.0, 50.0), (40.0, 40.0, 100.0)]
CURVES = [ps.Ellipse(a, b, center=(0.0, 0.0, z)) for a, b, z in SECTIONS]
GRAM = np.array([[4.0, 2.0, -1.0], [2.0, 16.0, 2.0], [-1.0, 2.0, 4.0]]) / 15.0
A = np.array([s[0] for s in SECTIONS])
B = np.array([s[1] for s in SECTIONS])
STEP = 50.0

PARTS = [
    ps.Part(
        name="part_loft_three",
        surface=ps.Loft(CURVES, ruled=False),
        description="intake transition: smooth (quadratic) loft through an ellipse 120x60, an ellipse 90x70 and D 80",
        equations=("4-4",),
        color=(0.35, 0.62, 0.55),
        solid=True,
    ),
    ps.Part(
        name="part_loft_three_ruled",
        surface=ps.Loft(CURVES, ruled=True),
        description="the same three sections lofted ruled: two elliptic cone frusta (Eq. 6-43 between neighbours)",
        equations=("6-43", "4-4"),
        color=(0.45, 0.55, 0.40),
        solid=True,
    ),
]


def _ruled_volume():
    spans = [(0, 1), (1, 2)]
    return math.pi * STEP * sum((A[i] * B[i] + A[j] * B[j]) / 3 + (A[i] * B[j] + A[j] * B[i]) / 6 for i, j in spans)


#: the solids' volumes by the closed forms of the docstring
VOLUMES = {"part_loft_three": math.pi * STEP * float(A @ GRAM @ B), "part_loft_three_ruled": _ruled_volume()}


def _on_ellipses(p):
    # every point lies on the ellipse of its height: (x / a(u))^2 + (y / b(u))^2 = 1 with u = z / 50
    u = p[..., 2] / STEP
    lagrange = np.stack([(u - 1) * (u - 2) / 2, -u * (u - 2), u * (u - 1) / 2])
    a, b = np.tensordot(A, lagrange, axes=1), np.tensordot(B, lagrange, axes=1)
    return (p[..., 0] / a) ** 2 + (p[..., 1] / b) ** 2 - 1.0


CHECKS = [
    {"part": "part_loft_three", "params": (1.0, 0.25), "point": (0.0, 35.0, 50.0), "what": "the middle section at t = pi/2"},
    {"part": "part_loft_three", "params": (0.5, 0.0), "point": (60 * 0.375 + 45 * 0.75 - 40 * 0.125, 0.0, 25.0),
     "what": "half way to the middle section, a(0.5) = (3 a0 + 6 a1 - a2) / 8"},
    {"part": "part_loft_three", "implicit": _on_ellipses, "what": "on the ellipse a(u), b(u) of its height"},
    {"part": "part_loft_three_ruled", "params": (0.5, 0.0), "point": (52.5, 0.0, 25.0), "what": "half way up the first ruling"},
]
