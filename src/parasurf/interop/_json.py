"""JSON-safe plain values for report.json: numbers as Python numbers, NaN and inf as None (a registry by type)."""
from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

__all__ = ["json_safe"]


@functools.singledispatch
def json_safe(x: Any) -> Any:
    """``x`` with numpy scalars and arrays made plain, tuples made lists, non-finite floats made None.

    Anything without a rule becomes its ``str``.
    """
    return str(x)


@json_safe.register(type(None))
@json_safe.register(str)
def _(x):
    return x


@json_safe.register(dict)
def _(x):
    return {str(k): json_safe(v) for k, v in x.items()}


@json_safe.register(list)
@json_safe.register(tuple)
def _(x):
    return [json_safe(v) for v in x]


@json_safe.register(np.ndarray)
def _(x):
    return json_safe(x.tolist())


@json_safe.register(bool)
@json_safe.register(np.bool_)
def _(x):
    return bool(x)


@json_safe.register(int)
@json_safe.register(np.integer)
def _(x):
    return int(x)


@json_safe.register(float)
@json_safe.register(np.floating)
def _(x):
    return float(x) if math.isfinite(float(x)) else None
