"""A real part: a 90-degree pipe elbow, a partial revolution capped as a solid and as a 3 mm wall.

The profile is the circle of radius r = 25 in the xy plane centred at [75 0 0] (Eq. 4-4),
revolved right-handed through phi = pi / 2 about the y axis (Eq. 6-1 with the axis of Eq. 6-9):
Q(t, phi) = [(75 + 25 cos t) cos phi, 25 sin t, -(75 + 25 cos t) sin phi]. It sweeps a quarter of a
torus: a DN 50 elbow of bend radius R = 75 mm (1.5 D), from the xy plane at phi = 0 to the yz
plane at phi = pi / 2.

1. ``part_elbow``: the solid (solid=True): the revolved surface and its two planar meridian caps,
   the discs at the ends. Pappus: V = (area of the disc) x (path of its centroid)
   = pi r^2 x R pi / 2 = 234375 pi^2 / 4 = 231318.853150532 mm^3.
2. ``part_elbow_wall``: a 3 mm wall around the 50 mm bore. Q_t x Q_phi points to the tube's
   centre line (at t = 0 it is [-cos 0.3, 0, sin 0.3]-like, towards [75 0 0]), so the wall goes
   on its "inside" side, tau in [-3, 0]: the material is the annulus 25 <= rho <= 28 about the
   centre line, swept through a quarter turn. Pappus again (the annulus' centroid is on the
   centre line): V = pi (28^2 - 25^2) x 75 pi / 2 = 11925 pi^2 / 2 = 58847.5162414953 mm^3.
   The rims at phi = 0 and pi / 2 are those annuli, planar.

Errata: none (not a worked example of the text).
"""
import math

import numpy as np

import parasurf as ps

BEND, BORE, WALL = 75.0, 25.0, 3.0
ELBOW = ps.Revolution(ps.Ellipse(BORE, BORE, center=(BEND, 0.0, 0.0)), axis_point=(0.0, 0.0, 0.0),
                      axis_direction=(0.0, 1.0, 0.0), angle=math.pi / 2)

PARTS = [
    ps.Part(
        name="part_elbow",
        surface=ELBOW,
        description="90-degree elbow, bore D 50, bend radius 75: a circle revolved a quarter turn, capped",
        equations=("6-1", "6-9", "4-4"),
        color=(0.70, 0.70, 0.74),
        solid=True,
    ),
    ps.Part(
        name="part_elbow_wall",
        surface=ELBOW,
        description="the same elbow as a pipe fitting: 3 mm wall around the 50 mm bore",
        equations=("6-1", "6-9", "4-4"),
        color=(0.45, 0.50, 0.58),
        thickness=WALL,
        side="inside",
    ),
]

#: the solids' volumes by Pappus (docstring)
VOLUMES = {
    "part_elbow": math.pi * BORE ** 2 * BEND * math.pi / 2,
    "part_elbow_wall": math.pi * ((BORE + WALL) ** 2 - BORE ** 2) * BEND * math.pi / 2,
}


def _on_torus(p):
    # (distance from the centre line)^2 = r^2, relative to r^2
    rho = np.hypot(p[..., 0], p[..., 2])
    return ((rho - BEND) ** 2 + p[..., 1] ** 2 - BORE ** 2) / BORE ** 2


CHECKS = [
    {"part": "part_elbow", "params": (0.0, 0.0), "point": (BEND + BORE, 0.0, 0.0), "what": "the outside of the bend, phi = 0"},
    {"part": "part_elbow", "params": (0.0, math.pi / 2), "point": (0.0, 0.0, -(BEND + BORE)),
     "what": "the outside of the bend, a quarter turn on"},
    {"part": "part_elbow", "params": (math.pi / 2, math.pi / 4),
     "point": (BEND * math.cos(math.pi / 4), BORE, -BEND * math.sin(math.pi / 4)), "what": "the top of the bore half way"},
    {"part": "part_elbow", "implicit": _on_torus, "what": "every point on the torus of the bend"},
]
