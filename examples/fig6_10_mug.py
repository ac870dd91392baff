"""Fig. 6-10: the handleless mug, a B-spline surface of revolution about the y axis.

The footnote of Sec. 6-2 prints the 25 defining polygon vertices of the mug's profile, an
open B-spline of order k = 4 (degree 3, the open uniform knot vector of Eq. 5-84, basis of
Eq. 5-83), drawn in the xy plane and revolved about the y axis (Eq. 6-7 with the axis
placed by Eq. 6-9). The profile runs from the outside bottom centre [0 0.684] out to the
foot, up the outside wall, over the rim and back down the inside to the inside bottom
centre [0 0.897]; both ends lie on the axis, so the surface closes: "the mug has both an
inside and an outside", and it bounds the solid clay.

The polygon is parasurf's :data:`parasurf.analytic.surfaces.mug.MUG_VERTICES`, exactly as printed
(checked for transcription errors in tests/analytic/test_mug.py: the outlying vertex
[1.598 -0.288] is the flared foot and the doubled [0.302 0.684] the sharp bottom corner,
both genuine). The text gives no units; the sketch was on graph paper, so two parts:

- ``fig6_10_mug``: as printed, in the sketch's units (4.6 units tall);
- ``fig6_10_mug_mm``: the same polygon read in inches and scaled by 25.4 to millimetres,
  a 117 mm tall, 75 mm wide mug (about 257 ml to the rim), for the STEP file.

Open uniform knots make the curve start and end at its first and last vertices, so
Q(0, phi) = [0 0.684 0] and Q(22, phi) = [0 0.897 0] for every phi.

Errata: none found in the vertices.
"""
import parasurf as ps
from parasurf.analytic.surfaces.mug import MUG_VERTICES, mug

INCH = 25.4

PARTS = [
    ps.Part(
        name="fig6_10_mug",
        surface=mug(),
        description="Fig. 6-10: the handleless mug, 25-vertex cubic B-spline profile revolved about y (sketch units)",
        equations=("6-7", "6-9", "5-83", "5-84"),
        color=(0.80, 0.50, 0.30),
        solid=True,
    ),
    ps.Part(
        name="fig6_10_mug_mm",
        surface=ps.Revolution(ps.BSplineCurve(MUG_VERTICES * INCH, degree=3), axis_point=(0, 0, 0),
                              axis_direction=(0, 1, 0)),
        description="Fig. 6-10's mug read in inches, in mm: 117 mm tall stoneware mug",
        equations=("6-7", "6-9", "5-83", "5-84"),
        color=(0.75, 0.45, 0.28),
        solid=True,
    ),
]

CHECKS = [
    {"part": "fig6_10_mug", "params": (0.0, 1.0), "point": (0.0, 0.684, 0.0), "what": "outside bottom centre"},
    {"part": "fig6_10_mug", "params": (22.0, 2.0), "point": (0.0, 0.897, 0.0), "what": "inside bottom centre"},
    {"part": "fig6_10_mug_mm", "params": (22.0, 0.0), "point": (0.0, 0.897 * INCH, 0.0), "what": "inside bottom centre"},
]
