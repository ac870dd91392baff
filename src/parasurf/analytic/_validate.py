"""Input validation shared by the analytic layer.

Every public constructor validates with these helpers before anything is
computed, so a bad input is reported as a ``ValueError`` that names the
parameter, what was expected and what was given.
"""
from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from ._types import FloatArray

__all__: list[str] = []


def _describe(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def finite_array(name: str, value: Any, *, ndim: int | None = None, last: int | None = None,
                 min_len: int | None = None) -> FloatArray:
    """Return ``value`` as a new float64 array after checking it.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : array_like
        The input; never mutated (a copy is returned).
    ndim : int, optional
        Required number of dimensions.
    last : int, optional
        Required length of the last axis (3 for points).
    min_len : int, optional
        Minimum length of the first axis.
    """
    try:
        arr = np.array(value, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected an array of numbers, got {_describe(value)} ({exc})") from None
    if arr.dtype == object:
        raise ValueError(f"{name}: expected a regular (non-ragged) array of numbers, got {_describe(value)}")
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name}: expected a {ndim}-dimensional array, got shape {arr.shape}")
    if last is not None and (arr.ndim == 0 or arr.shape[-1] != last):
        raise ValueError(f"{name}: expected a last axis of length {last}, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name}: expected a non-empty array, got shape {arr.shape}")
    if min_len is not None and arr.shape[0] < min_len:
        raise ValueError(f"{name}: expected at least {min_len} entries along the first axis, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        where = tuple(int(i) for i in bad)
        raise ValueError(f"{name}: expected finite numbers, got {arr[where]} at index {where}")
    arr.setflags(write=False)
    return arr


def point(name: str, value: Any, dim: int = 3) -> FloatArray:
    """A single finite point of ``dim`` coordinates; 2-D points get z = 0 when ``dim`` is 3."""
    arr = finite_array(name, value, ndim=1)
    if dim == 3 and arr.shape[0] == 2:
        arr = np.array([arr[0], arr[1], 0.0])
        arr.setflags(write=False)
    if arr.shape[0] != dim:
        raise ValueError(f"{name}: expected {dim} coordinates, got {arr.shape[0]} ({_describe(value)})")
    return arr


def points(name: str, value: Any, *, min_len: int = 1) -> FloatArray:
    """An (n, 3) array of finite points; (n, 2) input gets z = 0."""
    arr = finite_array(name, value, ndim=2, min_len=min_len)
    if arr.shape[1] == 2:
        arr = np.concatenate([arr, np.zeros((arr.shape[0], 1))], axis=1)
        arr.setflags(write=False)
    if arr.shape[1] != 3:
        raise ValueError(f"{name}: expected points of 2 or 3 coordinates, got shape {arr.shape}")
    return arr


def net(name: str, value: Any, *, min_u: int = 2, min_v: int = 2) -> FloatArray:
    """An (n, m, 3) control net of finite points; (n, m, 2) input gets z = 0."""
    arr = finite_array(name, value, ndim=3)
    if arr.shape[2] == 2:
        arr = np.concatenate([arr, np.zeros(arr.shape[:2] + (1,))], axis=2)
        arr.setflags(write=False)
    if arr.shape[2] != 3:
        raise ValueError(f"{name}: expected points of 2 or 3 coordinates, got shape {arr.shape}")
    if arr.shape[0] < min_u or arr.shape[1] < min_v:
        raise ValueError(f"{name}: expected a net of at least {min_u} x {min_v} points, "
                         f"got {arr.shape[0]} x {arr.shape[1]}")
    return arr


def scalar(name: str, value: Any, *, positive: bool = False, nonnegative: bool = False) -> float:
    """A finite real number, optionally required > 0 or >= 0."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real | np.floating | np.integer):
        raise ValueError(f"{name}: expected a real number, got {_describe(value)}")
    x = float(value)
    if not np.isfinite(x):
        raise ValueError(f"{name}: expected a finite number, got {x}")
    if positive and not x > 0:
        raise ValueError(f"{name}: expected a number > 0, got {x}")
    if nonnegative and not x >= 0:
        raise ValueError(f"{name}: expected a number >= 0, got {x}")
    return x


def integer(name: str, value: Any, *, minimum: int | None = None) -> int:
    """An integer, optionally >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral | np.integer):
        raise ValueError(f"{name}: expected an integer, got {_describe(value)}")
    n = int(value)
    if minimum is not None and n < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {n}")
    return n


def interval(name: str, value: Any) -> tuple[float, float]:
    """A finite, strictly increasing pair (lo, hi)."""
    arr = finite_array(name, value, ndim=1)
    if arr.shape[0] != 2:
        raise ValueError(f"{name}: expected a pair (lo, hi), got {_describe(value)}")
    lo, hi = float(arr[0]), float(arr[1])
    if not hi > lo:
        raise ValueError(f"{name}: expected lo < hi, got ({lo}, {hi})")
    return lo, hi


def direction(name: str, value: Any) -> FloatArray:
    """A unit 3-vector from a finite, non-zero vector."""
    v = point(name, value)
    norm = float(np.linalg.norm(v))
    if not norm > 1e-300 or norm < 1e-12 * max(1.0, float(np.max(np.abs(v)))):
        raise ValueError(f"{name}: expected a non-zero direction, got {_describe(value)}")
    out = v / norm
    out.setflags(write=False)
    return out


def matrix4(name: str, value: Any) -> FloatArray:
    """A finite affine 4x4 matrix in the row-vector convention (last column [0, 0, 0, 1])."""
    m = finite_array(name, value, ndim=2)
    if m.shape != (4, 4):
        raise ValueError(f"{name}: expected a 4x4 matrix, got shape {m.shape}")
    if not np.allclose(m[:, 3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-14):
        raise ValueError(f"{name}: expected an affine matrix with last column [0, 0, 0, 1] "
                         f"(row-vector convention [x y z 1] @ M), got last column {m[:, 3].tolist()}")
    return m


def parameter(name: str, value: Any, lo: float, hi: float, *, slack: float = 1e-12) -> FloatArray:
    """Check a parameter array lies in [lo, hi] (a relative ``slack`` is clipped back in).

    Returns a float64 array of the same shape; raises ``ValueError`` naming the
    parameter, the domain and the worst offending value otherwise.
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers, got {_describe(value)}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite parameter values, got {arr[~np.isfinite(arr)].flat[0]}")
    eps = slack * max(1.0, abs(lo), abs(hi), hi - lo)
    if arr.size and (arr.min() < lo - eps or arr.max() > hi + eps):
        worst = arr.min() if arr.min() < lo - eps else arr.max()
        raise ValueError(f"{name}: expected values in the domain [{lo:.17g}, {hi:.17g}], got {worst:.17g}")
    return np.clip(arr, lo, hi)
