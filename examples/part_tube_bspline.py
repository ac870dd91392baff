"""A real part: a 10 mm tube bent along a 3-D cubic B-spline, as a solid bar and as a 1.5 mm wall.

The path is the open uniform cubic B-spline (Eq. 5-83, knots [0 0 0 0 1 2 3 3 3 3] of Eq. 5-84)
of the control polygon [0 0 0], [40 0 0], [70 30 10], [80 70 30], [60 100 50], [20 110 60] mm.
It starts at the origin along +x (the first leg of the polygon), so the profile, the circle of
radius r = 5 in the yz plane,

    P(t) = [0, 5 sin t, -5 cos t],  0 <= t <= 2 pi  (Eq. 4-4, turned +90 degrees about y),

lies in the plane through the path's start normal to its tangent. It is carried along the path
with the rotation-minimizing frame (double reflection, Ex. 6-6 with frame "rmf"), the sweep
Q(t, s) = C(s) + (P(t) - C(0)) M(s) of Eq. 6-16. The smallest radius of curvature of the path is
46.3 mm, far above the tube's outer radius, so the tube does not overlap itself.

Volumes, independently of parasurf. Every section is the same circle, normal to the path, with
its centre on it, so the volume is the section area times the path length (Pappus-Guldin: the
element (1 - kappa x) dA ds integrates to A ds, x being measured from the centroid, whatever the
frame's twist):

    V_bar  = pi r^2 L,
    V_wall = pi ((r + t)^2 - r^2) L = pi L (2 r t + t^2)   (t = 1.5 outside the bar).

The wall is Steiner's V = integral of (t - H t^2 + K t^3 / 3) dA too: the offset tube at distance
tau has the area element (r + tau)(1 - kappa (r + tau) cos theta) dtheta ds, whose theta-integral
2 pi (r + tau) ds is linear in tau, so the integral of K dA is 0 and that of H dA is -pi L (H signed
towards the normal Q_t x Q_s, which points out of the bar here), giving the same figure.

The length L = integral of |C'(s)| ds over [0, 3] is computed below by the hodograph (the
derivative B-spline of degree 2 with control points 3 (P_{i+1} - P_i) / (t_{i+4} - t_{i+1})),
the Cox-de Boor recursion written here, and 40-point Gauss-Legendre per knot span (20 points
agree to 6e-16): L = 199.624614601883 mm, so

    V_bar = 25 pi L = 15678.4805677243 mm^3,   V_wall = 17.25 pi L = 10818.1515917297 mm^3.

Errata: none (not a worked example of the text).
"""
import math

import numpy as np

import parasurf as ps

R, WALL = 5.0, 1.5
POLYGON = np.array([[0, 0, 0], [40, 0, 0], [70, 30, 10], [80, 70, 30], [60, 100, 50], [20, 110, 60]], dtype=float)
KNOTS = np.array([0, 0, 0, 0, 1, 2, 3, 3, 3, 3], dtype=float)


def _basis(i, k, x, t):
    """Cox-de Boor N_{i,k}(x) on the knots t (degree k), the last span closed at its right end."""
    if k == 0:
        last = (x == t[-1]) & (t[i] < t[i + 1]) & (t[i + 1] == t[-1])
        return np.where(((t[i] <= x) & (x < t[i + 1])) | last, 1.0, 0.0)
    left = (x - t[i]) / (t[i + k] - t[i]) if t[i + k] > t[i] else 0.0 * x
    right = (t[i + k + 1] - x) / (t[i + k + 1] - t[i + 1]) if t[i + k + 1] > t[i + 1] else 0.0 * x
    return left * _basis(i, k - 1, x, t) + right * _basis(i + 1, k - 1, x, t)


def path_length(points=POLYGON, knots=KNOTS, order=40):
    """L = integral of |C'(s)| ds by the hodograph of the cubic B-spline and Gauss-Legendre per span."""
    p = 3
    hodograph = [p * (points[i + 1] - points[i]) / (knots[i + p + 1] - knots[i + 1]) for i in range(len(points) - 1)]
    x, w = np.polynomial.legendre.leggauss(order)
    total = 0.0
    for a in range(3):
        s = a + 0.5 * (x + 1.0)
        d = sum(_basis(i, 2, s, knots[1:-1])[:, None] * q for i, q in enumerate(hodograph))
        total += 0.5 * float(np.sum(w * np.linalg.norm(d, axis=-1)))
    return total


LENGTH = path_length()
PROFILE = ps.Ellipse(R, R).transform(ps.transforms.rotate_y(math.pi / 2))
PATH = ps.BSplineCurve(POLYGON, degree=3)
TUBE = ps.PathSweep(PROFILE, PATH, frame="rmf")

PARTS = [
    ps.Part(
        name="part_tube_bspline",
        surface=TUBE,
        description="10 mm round bar bent along a 3-D cubic B-spline path (rotation-minimizing frame), capped",
        equations=("6-16", "5-83", "5-84", "4-4"),
        color=(0.72, 0.45, 0.20),
        solid=True,
    ),
    ps.Part(
        name="part_tube_bspline_wall",
        surface=TUBE,
        description="the same bend as a tube: 1.5 mm wall outside the 10 mm bore",
        equations=("6-16", "5-83", "5-84", "4-4"),
        color=(0.55, 0.60, 0.66),
        thickness=WALL,
    ),
]

#: the solids' volumes by the closed forms of the docstring (tests/brep/test_brep_examples.py)
VOLUMES = {
    "part_tube_bspline": math.pi * R ** 2 * LENGTH,
    "part_tube_bspline_wall": math.pi * ((R + WALL) ** 2 - R ** 2) * LENGTH,
}

CHECKS = [
    {"part": "part_tube_bspline", "params": (0.0, 0.0), "point": (0.0, 0.0, -5.0),
     "what": "the profile's start P(0) at the path's start"},
    {"part": "part_tube_bspline", "params": (math.pi / 2, 0.0), "point": (0.0, 5.0, 0.0),
     "what": "a quarter turn round the profile at the path's start"},
]
