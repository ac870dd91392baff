"""4x4 homogeneous transformations in the text's row-vector convention.

A point is the row ``[x y z 1]`` and is moved by ``[x y z 1] @ M``; a tangent
vector is ``[x y z 0]``. Composition reads left to right: ``A @ B`` applies A
first, then B. Rotations are right-handed about their axis (Eq. 3-8 and the
rotation matrices of Sec. 3-9 in the text).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from . import _validate as V
from ._types import FloatArray

__all__ = [
    "translate", "scale", "rotate_x", "rotate_y", "rotate_z", "rotate_about",
    "align_axis_to_x", "apply_points", "apply_vectors", "is_rigid",
]


def translate(dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> FloatArray:
    """Translation matrix (Eq. 3-14): ``[x y z 1] @ M = [x+dx y+dy z+dz 1]``."""
    m = np.eye(4)
    m[3, :3] = [V.scalar("dx", dx), V.scalar("dy", dy), V.scalar("dz", dz)]
    return m


def scale(sx: float = 1.0, sy: float = 1.0, sz: float = 1.0) -> FloatArray:
    """Axis-aligned scaling matrix."""
    return np.diag([V.scalar("sx", sx), V.scalar("sy", sy), V.scalar("sz", sz), 1.0])


def _rot(c: float, s: float, i: int, j: int) -> FloatArray:
    m = np.eye(4)
    m[i, i] = c
    m[i, j] = s
    m[j, i] = -s
    m[j, j] = c
    return m


def rotate_x(theta: float) -> FloatArray:
    """Right-handed rotation about x: ``[0 1 0] -> [0 cos sin]``."""
    t = V.scalar("theta", theta)
    return _rot(np.cos(t), np.sin(t), 1, 2)


def rotate_y(theta: float) -> FloatArray:
    """Right-handed rotation about y: ``[0 0 1] -> [sin 0 cos]``, ``[1 0 0] -> [cos 0 -sin]``."""
    t = V.scalar("theta", theta)
    return _rot(np.cos(t), np.sin(t), 2, 0)


def rotate_z(theta: float) -> FloatArray:
    """Right-handed rotation about z: ``[1 0 0] -> [cos sin 0]``."""
    t = V.scalar("theta", theta)
    return _rot(np.cos(t), np.sin(t), 0, 1)


def rotate_about(point: Any, direction: Any, theta: float) -> FloatArray:
    """Right-handed rotation by ``theta`` about the axis through ``point`` along ``direction``.

    Equivalent to Eq. 6-9's ``[Tr][Rx][Ry] [R(theta)] [Ry]^-1 [Rx]^-1 [Tr]^-1`` but
    built directly (Rodrigues' formula), so it has no singular case when the
    axis is already along x.
    """
    p = V.point("point", point)
    n = V.direction("direction", direction)
    t = V.scalar("theta", theta)
    c, s = np.cos(t), np.sin(t)
    k = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    r_col = c * np.eye(3) + s * k + (1.0 - c) * np.outer(n, n)  # column-vector rotation
    m = np.eye(4)
    m[:3, :3] = r_col.T
    m[3, :3] = p - p @ r_col.T
    return m


def align_axis_to_x(point: Any, direction: Any) -> FloatArray:
    """Rigid matrix taking the axis (``point``, ``direction``) onto the +x axis, ``point`` to the origin.

    This is the role of ``[Tr][Rx][Ry][R̄y]`` in Eq. 6-9 (``[M2]`` of Ex. 6-3), built so
    that its rows are an orthonormal frame; its inverse is the placement matrix.
    """
    p = V.point("point", point)
    e1 = V.direction("direction", direction)
    helper = np.eye(3)[int(np.argmin(np.abs(e1)))]
    e2 = np.cross(e1, helper)
    e2 /= np.linalg.norm(e2)
    e3 = np.cross(e1, e2)
    r = np.stack([e1, e2, e3], axis=1)  # columns e1 e2 e3: world -> local is x @ r
    m = np.eye(4)
    m[:3, :3] = r
    m[3, :3] = -p @ r
    return m


def apply_points(pts: Any, m: FloatArray) -> FloatArray:
    """Move points ``(..., 3)`` by the affine matrix ``m`` (4x4): ``[p 1] @ m``."""
    p = np.asarray(pts, dtype=np.float64)
    out: FloatArray = p @ m[:3, :3] + m[3, :3]
    return out


def apply_vectors(vecs: Any, m: FloatArray) -> FloatArray:
    """Move tangent vectors ``(..., 3)`` by ``m`` (homogeneous coordinate 0: no translation)."""
    out: FloatArray = np.asarray(vecs, dtype=np.float64) @ m[:3, :3]
    return out


def is_rigid(m: Any, tol: float = 1e-12) -> bool:
    """True when the linear part of ``m`` is a proper rotation (orthonormal, det +1)."""
    r = np.asarray(m, dtype=np.float64)[:3, :3]
    return bool(np.allclose(r @ r.T, np.eye(3), rtol=0.0, atol=tol) and np.linalg.det(r) > 0)
