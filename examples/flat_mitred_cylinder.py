"""A real part: one leg of a 90-degree mitred elbow, a cylinder cut at 45 degrees.

The leg of a pipe elbow is the cylinder of radius 100 mm about the z axis between the plane
z = 0 and the mitre plane z = 300 + y (45 degrees). It is the ruled surface (Eq. 6-43)

    Q(u, w) = P(0, w)(1 - u) + P(1, w) u

between the circle P(0, w) = [100 cos t, 100 sin t, 0] and its image P(1, w) on the mitre plane,
[100 cos t, 100 sin t, 300 + 100 sin t] (t = 2 pi w): both the exact rational quadratic circle of
nine control points (Eq. 5-83, 5-84, weights 1 and sqrt(2)/2), the second one sheared by
z' = z + y + 300, which keeps it exact. The rulings are parallel (a cylinder, K = 0 by Eq. 6-48).

The seam is cut along the shortest ruling, w = 3/4 (t = 3 pi/2, y = -100), 200 mm long. By hand
the pattern is the classic sine template: unrolled from the seam, the height at the arc length
x is 300 - 100 cos(x / 100) over the width 2 pi 100 = 200 pi; area 2 pi 100 x 300 = 60000 pi (the
cosine integrates to zero), perimeter 200 pi (the bottom) + 2 x 200 (the seam twice) + the
length of the sine curve, which is the perimeter of the mitre ellipse with semi-axes 100 sqrt 2 and
100, 4 (100 sqrt 2) E(1/2) (E the complete elliptic integral of the second kind, parameter m = 1/2).

Errata: none (not an example of the text).
"""
import math

import numpy as np

import parasurf as ps

R, L = 100.0, 300.0
SEAM = 0.75
_S = math.sqrt(0.5)
_SQUARE = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (1, 0)]
CIRCLE = ps.BSplineCurve([[R * x, R * y, 0.0] for x, y in _SQUARE], degree=2,
                         knots=[0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], weights=[1, _S, 1, _S, 1, _S, 1, _S, 1])
SHEAR = np.eye(4)
SHEAR[1, 2] = 1.0   # z' = z + y (row-vector convention [x y z 1] @ M)
SHEAR[3, 2] = L     # ... + 300
MITRE = CIRCLE.transform(SHEAR)

PARTS = [
    ps.Part(
        name="flat_mitred_cylinder",
        surface=ps.Ruled(CIRCLE, MITRE),
        description="elbow leg: cylinder r 100 mm cut by the 45-degree plane z = 300 + y (flat: sine template)",
        equations=("6-43", "6-48", "5-83"),
        color=(0.62, 0.70, 0.66),
        solid=False,
    ),
]

CHECKS = [
    {"part": "flat_mitred_cylinder", "params": (1.0, SEAM), "point": (0.0, -R, L - R), "what": "the seam top"},
    {"part": "flat_mitred_cylinder", "params": (1.0, 0.25), "point": (0.0, R, L + R), "what": "the highest point"},
    {"part": "flat_mitred_cylinder", "implicit": lambda p: (p[..., 0] ** 2 + p[..., 1] ** 2 - R * R) / (R * R),
     "what": "x^2 + y^2 = r^2"},
]

DEVELOPABLE = {"flat_mitred_cylinder": True}
