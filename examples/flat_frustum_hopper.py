"""A real part: a conical hopper, a frustum rolled from 3 mm mild-steel plate.

The hopper's inside is the line from [75 0 0] (outlet radius 75 mm) to [300 0 300] (top radius
300 mm, 300 mm higher) revolved through 2 pi about the z axis (Eq. 6-1 with the arbitrary-axis
placement of Eq. 6-9): a right circular frustum, developable (K = 0, Eq. 6-48).

By hand: the slant is s = sqrt(225^2 + 300^2) = 375 (a 3-4-5 triangle), sin a = 225/375 = 0.6 and
cos a = 0.8 for the half-angle a. The apex lies s r1 / (r2 - r1) = 125 below the outlet along the
slant, so the developed annular sector has slant radii R1 = 125 and R2 = 500 and the angle
2 pi r / R = 2 pi 0.6 = 1.2 pi (216 degrees); its area (1.2 pi / 2)(500^2 - 125^2) = 140625 pi is the
frustum's pi (r1 + r2) s = pi 375^2, as it must be.

The plate is 3 mm thick; rolled with the K-factor 0.44 the neutral surface lies k t = 1.32 mm
outside the inside surface (on the convex side). It is the frustum moved 1.32 mm along the normal
[cos a, -sin a] (radius and height in the meridian): radii 75 + 1.32 x 0.8 = 76.056 and
300 + 1.056 = 301.056 (mean diameters 152.112 and 602.112), the apex moved so that the slant
radii grow by k t cot a = 1.32 x 4/3 = 1.76 to 126.76 and 501.76, the angle unchanged:
area (1.2 pi / 2)(501.76^2 - 126.76^2) = 0.6 pi (500^2 - 125^2 + 2 x 1.76 x 375) = 0.6 pi x 235695
= 141417 pi. The arcs then measure 1.2 pi x 126.76 = 2 pi 76.056 and 1.2 pi x 501.76 = 2 pi 301.056:
rolled, they close on the neutral circles.

Errata: none (not an example of the text).
"""
import math

import parasurf as ps

R1, R2, HEIGHT, T, K = 75.0, 300.0, 300.0, 3.0, 0.44

#: The hand-derived pattern (see the docstring), for tests/test_flat_cli.py.
FLAT_EXPECTED = {
    "flat_frustum_hopper": {
        "slant_radii": (125.0, 500.0),
        "angle": 1.2 * math.pi,
        "area": 140625.0 * math.pi,
        "perimeter": 1.2 * math.pi * (125.0 + 500.0) + 2 * 375.0,
        "neutral_slant_radii": (126.76, 501.76),
        "neutral_area": 141417.0 * math.pi,
        "neutral_perimeter": 1.2 * math.pi * (126.76 + 501.76) + 2 * 375.0,
        "thickness": T,
        "kfactor": K,
    },
}

PARTS = [
    ps.Part(
        name="flat_frustum_hopper",
        surface=ps.Revolution(ps.Line([R1, 0.0, 0.0], [R2, 0.0, HEIGHT]), axis_point=(0, 0, 0),
                              axis_direction=(0, 0, 1)),
        description="hopper: frustum r 75 -> 300 mm, 300 mm high, 3 mm mild steel (flat: annular sector 216 deg)",
        equations=("6-1", "6-9", "6-48"),
        color=(0.55, 0.58, 0.62),
        solid=False,
        thickness=T,
    ),
]

CHECKS = [
    {"part": "flat_frustum_hopper", "params": (0.0, 0.0), "point": (R1, 0.0, 0.0), "what": "the outlet"},
    {"part": "flat_frustum_hopper", "params": (1.0, math.pi / 2), "point": (R2 * math.cos(math.pi / 2), R2, HEIGHT),
     "what": "the top rim, a quarter turn about z"},
]

DEVELOPABLE = {"flat_frustum_hopper": True}
