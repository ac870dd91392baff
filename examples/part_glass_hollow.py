"""A real part: a tumbler, a closed profile with its hollow revolved into one solid, whole and cut away.

The profile is the wall section of the glass in the xz plane (x the radius), a polygon that starts
and ends on the z axis, revolved about it (Eq. 6-1 edge by edge, the axis placed by Eq. 6-9; as
Fig. 6-4):

    [0 8] -> [27.8 8] -> [37 100] -> [40 100] -> [30 0] -> [0 0]

the inner bottom (8 mm thick), the inside (a cone to radius 37 at the rim, parallel to the
outside), the 3 mm rim, the outside (radius 40 at z = 100 down to 30 at the foot) and the foot.
Both ends lie on the axis, so with the axis segment between them the section is closed and the
revolution bounds a solid; that segment revolves to nothing and is no face. The hollow is the
glass's inside: one solid bounded by the inner bottom disc, the inner cone, the rim annulus, the
outer cone and the foot disc.

Volumes by Pappus, here as frusta (pi h (r1^2 + r1 r2 + r2^2) / 3):

    V = pi 100 (30^2 + 30 40 + 40^2) / 3 - pi 92 (27.8^2 + 27.8 37 + 37^2) / 3
      = pi (370000 - 291680.48) / 3 = 26106.50667 pi = 82016.0095548929 mm^3,

and the cut-away part (the same profile revolved through 3 pi / 2, capped with its two planar
meridian sections, the section closed along the axis) 3/4 of it: 61512.0071661697 mm^3.

Errata: none (not a worked example of the text).
"""
import math

import numpy as np

import parasurf as ps

WALL_SECTION = [[0, 0, 8], [27.8, 0, 8], [37, 0, 100], [40, 0, 100], [30, 0, 0], [0, 0, 0]]
PROFILE = ps.Polyline(WALL_SECTION)
AXIS = dict(axis_point=(0.0, 0.0, 0.0), axis_direction=(0.0, 0.0, 1.0))


def frustum(h, r1, r2):
    return math.pi * h * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0


VOLUME = frustum(100.0, 30.0, 40.0) - frustum(92.0, 27.8, 37.0)

PARTS = [
    ps.Part(
        name="part_glass_hollow",
        surface=ps.Revolution(PROFILE, **AXIS),
        description="tumbler D 80 x 100: closed wall section (3 mm rim, 8 mm bottom) revolved, one hollow solid",
        equations=("6-1", "6-9"),
        color=(0.70, 0.85, 0.90),
        solid=True,
    ),
    ps.Part(
        name="part_glass_cutaway",
        surface=ps.Revolution(PROFILE, angle=1.5 * math.pi, **AXIS),
        description="the tumbler cut away: the wall section revolved through 270 degrees, capped with its meridians",
        equations=("6-1", "6-9"),
        color=(0.60, 0.78, 0.86),
        solid=True,
    ),
]

#: the solids' volumes by Pappus (docstring)
VOLUMES = {"part_glass_hollow": VOLUME, "part_glass_cutaway": 0.75 * VOLUME}


def _on_a_face(p):
    # every point lies on one of the five revolved edges (relative to the rim radius)
    r, z = np.hypot(p[..., 0], p[..., 1]), p[..., 2]
    outside = np.abs(r - (30.0 + 0.1 * z))
    inside = np.abs(r - (27.0 + 0.1 * z))
    rim = np.abs(z - 100.0) + np.maximum(0, 37.0 - r) + np.maximum(0, r - 40.0)
    bottom = np.abs(z - 8.0) + np.maximum(0, r - 27.8)
    foot = np.abs(z) + np.maximum(0, r - 30.0)
    return np.minimum.reduce([outside, inside, rim, bottom, foot]) / 40.0


CHECKS = [
    {"part": "part_glass_hollow", "params": (3.0, 0.0), "point": (40.0, 0.0, 100.0), "what": "the rim's outer edge"},
    {"part": "part_glass_hollow", "params": (1.5, math.pi / 2), "point": (0.0, 32.4, 54.0),
     "what": "half way down the inside, a quarter turn on (radius 27 + 0.1 z)"},
    {"part": "part_glass_hollow", "implicit": _on_a_face,
     "what": "on the outside, the inside, the rim, the bottom or the foot"},
    {"part": "part_glass_hollow", "volume": VOLUME, "what": "Pappus: the outer frustum less the hollow"},
    {"part": "part_glass_cutaway", "implicit": _on_a_face, "what": "the same faces, through 270 degrees"},
]
