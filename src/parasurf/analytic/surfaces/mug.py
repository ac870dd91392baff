"""The handleless mug of Fig. 6-10: a cubic open B-spline profile revolved about the y axis.

The footnote to Sec. 6-2 gives the 25 defining polygon vertices of the profile (order k = 4,
i.e. degree 3, open uniform knot vector, Eq. 5-83 / 5-84). The profile lies in the xy plane,
starts on the axis at the outside bottom center [0, 0.684] and ends on it at the inside bottom
center [0, 0.897], so the revolution closes into a solid. The printed vertices were checked for
transcription errors (``tests/analytic/test_mug.py``); the two suspicious entries
(``[1.598 -0.288]``, a flared foot, and the doubled ``[0.302 0.684]``, a sharp corner) are
design features, so :data:`MUG_VERTICES` is the printed polygon without correction. The
reasoning and the mug's measures: ``docs/analytic.md`` ("The mug").
"""
from __future__ import annotations

import numpy as np

from .. import _validate as V
from ..splines import BSplineCurve
from .revolution import Revolution

__all__ = ["MUG_VERTICES", "MUG_DEGREE", "mug_profile", "mug"]

#: (25, 2) defining polygon vertices [x, y] of Fig. 6-10, exactly as printed in the footnote.
MUG_VERTICES = np.array([
    [0.0, 0.684], [0.302, 0.684], [0.302, 0.684], [1.598, -0.288], [1.088, 0.405],
    [0.374, 0.773], [0.848, 0.993], [1.232, 1.446], [1.451, 1.875], [1.502, 2.631],
    [1.448, 3.308], [1.226, 4.076], [1.397, 4.449], [1.398, 4.592], [1.268, 4.572],
    [1.241, 4.485], [1.109, 4.170], [1.214, 3.669], [1.313, 2.889], [1.310, 2.280],
    [1.172, 1.575], [0.629, 1.119], [0.281, 0.882], [0.278, 0.891], [0.0, 0.897],
])
MUG_VERTICES.setflags(write=False)

#: the footnote's order k = 4 is degree 3
MUG_DEGREE = 3


def mug_profile() -> BSplineCurve:
    """The mug's generating curve: the cubic (k = 4) open uniform B-spline of :data:`MUG_VERTICES`.

    Returns
    -------
    BSplineCurve
        In the xy plane (z = 0), domain (0, 22) with the text's integer knots (Eq. 5-84).
    """
    return BSplineCurve(MUG_VERTICES, degree=MUG_DEGREE)


def mug(angle: float = 2.0 * np.pi) -> Revolution:
    """The mug of Fig. 6-10: :func:`mug_profile` revolved about the y axis (Eq. 6-7, 6-9).

    Parameters
    ----------
    angle : float
        Sweep angle in (0, 2 pi]; less than a full turn gives a cut-away view.

    Returns
    -------
    Revolution
        Q(t, phi), t in [0, 22], phi in [0, angle], axis through the origin along +y.
    """
    angle = V.scalar("angle", angle)
    return Revolution(mug_profile(), axis_point=(0.0, 0.0, 0.0), axis_direction=(0.0, 1.0, 0.0), angle=angle)
