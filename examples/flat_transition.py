"""A rectangle-to-round transition piece (duct work): planar triangles and oblique-cone pieces.

The classic sheet-metal transition joins a 400 x 300 rectangular duct (z = 0) to a round one of
radius 100 (z = 250), both centred on the z axis. It is one ruled surface (Eq. 6-43),

    Q(u, w) = P(0, w)(1 - u) + P(1, w) u,

between P(0, w) on the rectangle and P(1, w) on the circle, made of nine spans (w in [0, 1] in
ninths): over a span where P(1, w) stands still at the circle point facing a side, the rulings
fan from that side to the point, a planar triangle; over a span where P(0, w) stands still at a
corner, they fan from the corner to a quarter of the circle, an oblique cone. Both curves are
degree-2 rational B-splines (Eq. 5-83, 5-84) with one knot vector and equal weights: a quarter
circle is exact with weights [1, sqrt(2)/2, 1], a straight side has [1, 1, 1]. The curves start at
the middle of the y = -150 side, where the seam (the short ruling from [0 -150 0] to [0 -100 250])
is cut. Along the ruling where a triangle meets a cone both contain the side's direction (the
circle's tangent there is parallel to the side), so the tangent plane is continuous: the part is
G1 and every piece has K = 0 (Eq. 6-48): it develops into one connected pattern.

By hand, with A = 200, B = 150, r = 100, h = 250:

- triangles on the 400 sides: 2 x A sqrt((B - r)^2 + h^2) = 400 sqrt(65000); on the 300 sides
  2 x B sqrt((A - r)^2 + h^2) = 300 sqrt(72500);
- each of the four cone pieces (r / 2) int_0^(pi/2) sqrt(h^2 + (r - A cos p - B sin p)^2) dp
  (|(P(p) - C) x P'(p)| / 2 for the corner C = [A B 0] and P(p) = [r cos p, r sin p, h]);
- the pattern's perimeter: 2 (2A + 2B) + 2 pi r + 2 sqrt((B - r)^2 + h^2) (rectangle, circle, and
  the seam ruling twice).

Errata: none (not an example of the text).
"""
import math

import numpy as np

import parasurf as ps

A, B, R, H = 200.0, 150.0, 100.0, 250.0
SEAM = 0.0   # w of the seam ruling: the middle of the y = -B side
_C = [(A, -B), (A, B), (-A, B), (-A, -B)]                    # rectangle corners, counter-clockwise
_FACING = [-0.5 * math.pi, 0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi]   # circle points facing the sides


def _spans():
    """(c0 control points, c1 control points, middle weight) of the nine spans, in order."""
    spans = []
    mid = (0.0, -B)
    corners = [mid] + _C + [mid]
    for i in range(5):
        a, b = corners[i], corners[i + 1]
        p = (R * math.cos(_FACING[i]), R * math.sin(_FACING[i]))
        spans.append(([a, ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2), b], [p, p, p], 1.0))   # a triangle
        if i < 4:
            t0, t1 = _FACING[i], _FACING[i + 1]
            arc = [(R * math.cos(t0), R * math.sin(t0)),
                   (R * (math.cos(t0) + math.cos(t1)), R * (math.sin(t0) + math.sin(t1))),
                   (R * math.cos(t1), R * math.sin(t1))]
            spans.append(([b, b, b], arc, math.sqrt(0.5)))                                 # a cone
    return spans


def _curves():
    spans = _spans()
    p0, p1, wts = [spans[0][0][0]], [spans[0][1][0]], [1.0]
    for c0, c1, wm in spans:
        p0 += c0[1:]
        p1 += c1[1:]
        wts += [wm, 1.0]
    n = len(spans)
    knots = [0.0] * 3 + [float(k) for k in range(1, n) for _ in range(2)] + [float(n)] * 3
    rect = ps.BSplineCurve([[x, y, 0.0] for x, y in p0], degree=2, knots=knots, weights=wts)
    circle = ps.BSplineCurve([[x, y, H] for x, y in p1], degree=2, knots=knots, weights=wts)
    return rect, circle


RECTANGLE, CIRCLE = _curves()
TRANSITION = ps.Ruled(RECTANGLE, CIRCLE)


def _cone_piece_area() -> float:
    # the hand formula above by 64-point Gauss-Legendre on [0, pi/2] (analytic integrand: rounding only)
    x, w = np.polynomial.legendre.leggauss(64)
    p = 0.25 * math.pi * (1.0 + x)
    return 0.5 * R * 0.25 * math.pi * float(w @ np.sqrt(H * H + (R - A * np.cos(p) - B * np.sin(p)) ** 2))


#: The flat pattern's figures derived by hand (see the docstring), for tests/test_flat_cli.py.
FLAT_EXPECTED = {
    "flat_transition": {
        "area": 2 * A * math.sqrt((B - R) ** 2 + H * H) + 2 * B * math.sqrt((A - R) ** 2 + H * H)
                + 4 * _cone_piece_area(),
        "perimeter": 2 * (2 * A + 2 * B) + 2 * math.pi * R + 2 * math.sqrt((B - R) ** 2 + H * H),
        "seam": SEAM,
    },
}

PARTS = [
    ps.Part(
        name="flat_transition",
        surface=TRANSITION,
        description="rectangle 400 x 300 to round r 100, 250 high: 4 planar triangles + 4 oblique cones (K = 0)",
        equations=("6-43", "6-48", "5-83"),
        color=(0.70, 0.72, 0.78),
        solid=False,
    ),
]

CHECKS = [
    {"part": "flat_transition", "params": (0.0, 0.0), "point": (0.0, -B, 0.0), "what": "the seam on the rectangle"},
    {"part": "flat_transition", "params": (1.0, 0.0), "point": (0.0, -R, H), "what": "the seam on the circle"},
    {"part": "flat_transition", "params": (0.0, 1.5 / 9), "point": (A, -B, 0.0), "what": "a cone's apex, the corner"},
    {"part": "flat_transition", "params": (1.0, 1.5 / 9), "point": (R * math.sqrt(0.5), -R * math.sqrt(0.5), H),
     "what": "the middle of the first quarter circle (rational quadratic arc, its shoulder point)"},
]

DEVELOPABLE = {"flat_transition": True}
