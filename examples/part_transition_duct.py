"""A real part: rectangle-to-round transition ducts, one capped as a solid and one with a 2 mm wall.

Both are ruled surfaces between a rectangular section at z = 0 and a round one of radius 50 at
z = 100 (Eq. 6-43): Q(u, w) = (1 - u) R(w) + u C(w), each section's parameter mapped linearly onto
w in [0, 1] -- the rulings join points of equal relative parameter. The circle starts at the
angle theta0 of the rectangle's first point and runs counter-clockwise with it.

1. ``part_transition_duct``: the closed polygon R through the corners [60 40], [-60 40], [-60 -40],
   [60 -40] (a 120 x 80 mm opening; each side a quarter of w, so each side is ruled to a quarter
   of the circle), theta0 = atan2(40, 60). The surface has creases along the rulings from the
   corners; it is built as one face per side and capped with the two planar sections. Its volume
   in closed form: the section at height u h is (1 - u) R + u C, whose area by Green,
   A(u) = (1 - u)^2 A_R + u^2 A_C + 2 u (1 - u) M with the mixed area
   M = 1/2 loop integral of (R x C')_z dw = 25 integral over theta of R(theta) . [cos theta, sin theta],
   so V = h integral of A(u) du = h (A_R + A_C + M) / 3. Side k runs linearly from corner P_k to
   P_k+1 while theta runs over [theta_k, theta_k + pi/2], theta_k = theta0 + k pi / 2, and
   integral of (P_k + (P_k+1 - P_k)(theta - theta_k) / (pi/2)) . e(theta) dtheta is exact with
   integral of e = [sin, -cos] and integral of (theta - theta_k) e = (pi/2) [sin, -cos](theta_k+1)
   + [cos, sin](theta_k+1) - [cos, sin](theta_k). With A_R = 9600 and A_C = 2500 pi:
   M = 8828.32781632895 and V = 876076.981676781 mm^3.

2. ``part_transition_duct_wall``: the rectangle rounded, R the uniform periodic cubic B-spline
   (Eq. 5-83, knots 0, 1, ..., 14, domain [3, 11]) of the eight control points at the corners and
   mid-sides of the same rectangle, a C2 closed curve, so the duct is smooth and can be thickened.
   Q_u x Q_w points into the duct, so the 2 mm wall is put on its "inside" side (tau in [-2, 0]):
   the sections are the duct's inner dimensions. Its volume is Steiner's

       V = integral over the sheet of (t + H t^2 + K t^3 / 3) dA     (side "inside"),

   with H and K from the fundamental forms (Eq. 6-45, 6-46, 6-47, 6-48): E = Q_u.Q_u, F = Q_u.Q_w,
   G = Q_w.Q_w, L = Q_uu.n = 0, M = Q_uw.n, N = Q_ww.n, K = (L N - M^2) / (E G - F^2),
   H = (E N - 2 F M + G L) / (2 (E G - F^2)), dA = |Q_u x Q_w| du dw. It is integrated below by
   Gauss-Legendre on each knot span of R (24 x 24 points; 12 x 12 agree to 3e-15), the B-spline
   and its derivatives evaluated from the uniform cubic B-spline's matrix form
   P(x) = [x^3 x^2 x 1] [B] [P_i .. P_i+3], [B] = 1/6 [[-1 3 -3 1] [3 -6 3 0] [-3 0 3 0] [1 4 1 0]],
   all written here (numpy only, no parasurf): V = 67455.3880773147 mm^3.

Errata: none (not a worked example of the text).
"""
import math

import numpy as np

import parasurf as ps

HEIGHT, RADIUS, WALL = 100.0, 50.0, 2.0
CORNERS = np.array([[60, 40], [-60, 40], [-60, -40], [60, -40]], dtype=float)
THETA0 = math.atan2(40.0, 60.0)


def mixed_area(corners=CORNERS, radius=RADIUS, theta0=THETA0):
    """M = r / 2 integral of R(theta) . e(theta) dtheta over the four sides, in closed form (docstring)."""
    total = 0.0
    for k in range(4):
        a, b = corners[k], corners[(k + 1) % 4]
        t0, t1 = theta0 + k * math.pi / 2, theta0 + (k + 1) * math.pi / 2
        flat = np.array([math.sin(t1) - math.sin(t0), math.cos(t0) - math.cos(t1)])
        slope = (math.pi / 2) * np.array([math.sin(t1), -math.cos(t1)]) \
            + np.array([math.cos(t1) - math.cos(t0), math.sin(t1) - math.sin(t0)])
        total += a @ flat + (b - a) @ slope / (math.pi / 2)
    return 0.5 * radius * total


MIXED = mixed_area()
DUCT_VOLUME = HEIGHT / 3.0 * (120.0 * 80.0 + math.pi * RADIUS ** 2 + MIXED)

RECTANGLE = ps.Polyline(np.c_[CORNERS, np.zeros(4)], closed=True)
ROUND = ps.Ellipse(RADIUS, RADIUS, t_range=(THETA0, THETA0 + 2 * math.pi), center=(0, 0, HEIGHT))

# the rounded rectangle: a uniform periodic cubic B-spline (its first three points repeated at the end)
ROUNDED = np.array([[60, 0], [60, 40], [0, 40], [-60, 40], [-60, 0], [-60, -40], [0, -40], [60, -40]], dtype=float)
_WRAPPED = np.r_[ROUNDED, ROUNDED[:3]]
_START = (ROUNDED[0] + 4 * ROUNDED[1] + ROUNDED[2]) / 6.0          # the curve at t = 3
THETA_ROUNDED = math.atan2(_START[1], _START[0])
ROUNDED_CURVE = ps.BSplineCurve(np.c_[_WRAPPED, np.zeros(len(_WRAPPED))], degree=3, knots=np.arange(15.0))
ROUNDED_ROUND = ps.Ellipse(RADIUS, RADIUS, t_range=(THETA_ROUNDED, THETA_ROUNDED + 2 * math.pi),
                           center=(0, 0, HEIGHT))

_B = np.array([[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 0, 3, 0], [1, 4, 1, 0]], dtype=float) / 6.0


def _rounded_jet(w):
    """R(w), R'(w), R''(w) of the periodic cubic B-spline, w in [0, 1) (t = 3 + 8 w), by its matrix form."""
    t = 8.0 * np.asarray(w, dtype=float)
    i = np.minimum(np.floor(t).astype(int), 7)
    x = (t - i)[:, None]
    pts = np.stack([ROUNDED[(i + j) % 8] for j in range(4)], axis=1)          # (n, 4, 2)
    out = []
    for powers in ([x ** 3, x ** 2, x, 1 + 0 * x], [3 * x ** 2, 2 * x, 1 + 0 * x, 0 * x], [6 * x, 2 + 0 * x, 0 * x, 0 * x]):
        row = np.concatenate(powers, axis=1)                                   # (n, 4)
        out.append(np.einsum("nk,kj,njc->nc", row, _B, pts))
    scale = [1.0, 8.0, 64.0]
    return [np.c_[p * s, np.zeros(len(p))] for p, s in zip(out, scale)]


def wall_volume(order=24, thickness=WALL):
    """Steiner's volume (side "inside") of the rounded duct, by the fundamental forms (docstring)."""
    x, wg = np.polynomial.legendre.leggauss(order)
    u, wu = 0.5 * (x + 1), 0.5 * wg
    total = 0.0
    for k in range(8):
        w, ww = (k + u) / 8.0, wu / 8.0
        r, r1, r2 = _rounded_jet(w)
        th = THETA_ROUNDED + 2 * math.pi * w
        e = np.stack([np.cos(th), np.sin(th), 0 * th], axis=-1)
        c, c1, c2 = RADIUS * e + [0, 0, HEIGHT], 2 * math.pi * RADIUS * np.cross([0, 0, 1], e), \
            -(2 * math.pi) ** 2 * RADIUS * e
        uu = u[:, None, None]
        qu, qw = (c - r)[None], (1 - uu) * r1[None] + uu * c1[None]
        quw, qww = (c1 - r1)[None], (1 - uu) * r2[None] + uu * c2[None]
        big = np.cross(qu, qw)
        da = np.linalg.norm(big, axis=-1)
        n = big / da[..., None]
        ee, ff, gg = (qu * qu).sum(-1), (qu * qw).sum(-1), (qw * qw).sum(-1)
        mm, nn = (quw * n).sum(-1), (qww * n).sum(-1)
        det = ee * gg - ff ** 2
        k_gauss, h_mean = -mm ** 2 / det, (ee * nn - 2 * ff * mm) / (2 * det)
        f = (thickness + h_mean * thickness ** 2 + k_gauss * thickness ** 3 / 3.0) * da
        total += float(np.einsum("i,j,ij->", wu, ww, f))
    return total


PARTS = [
    ps.Part(
        name="part_transition_duct",
        surface=ps.Ruled(RECTANGLE, ROUND),
        description="rectangle-to-round transition 120 x 80 mm to D 100 mm, 100 mm long, capped (one face per side)",
        equations=("6-43",),
        color=(0.60, 0.64, 0.70),
        solid=True,
    ),
    ps.Part(
        name="part_transition_duct_wall",
        surface=ps.Ruled(ROUNDED_CURVE, ROUNDED_ROUND),
        description="rounded-rectangle-to-round duct (periodic cubic B-spline to D 100 mm), 2 mm wall outside",
        equations=("6-43", "5-83", "6-45", "6-46", "6-47", "6-48"),
        color=(0.50, 0.55, 0.62),
        thickness=WALL,
        side="inside",
    ),
]

#: the solids' volumes by the closed form and the independent integral of the docstring
VOLUMES = {"part_transition_duct": DUCT_VOLUME, "part_transition_duct_wall": wall_volume()}

CHECKS = [
    {"part": "part_transition_duct", "params": (0.0, 0.25), "point": (-60.0, 40.0, 0.0),
     "what": "the rectangle's second corner"},
    {"part": "part_transition_duct", "params": (1.0, 0.0),
     "point": (RADIUS * math.cos(THETA0), RADIUS * math.sin(THETA0), HEIGHT), "what": "the circle's start"},
    {"part": "part_transition_duct", "params": (0.5, 0.125),
     "point": (0.5 * (0.0 + RADIUS * math.cos(THETA0 + math.pi / 4)),
               0.5 * (40.0 + RADIUS * math.sin(THETA0 + math.pi / 4)), 0.5 * HEIGHT),
     "what": "half way up the ruling from the middle of the first side"},
    {"part": "part_transition_duct_wall", "params": (0.0, 0.0), "point": (50.0, 100.0 / 3.0, 0.0),
     "what": "the rounded section's start (P0 + 4 P1 + P2) / 6"},
]
