"""Type aliases of the analytic layer (numpy arrays of float64 and their inputs)."""
from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__: list[str] = []

#: a float64 array of any shape
FloatArray = npt.NDArray[np.float64]
#: an integer index array
IndexArray = npt.NDArray[np.intp]
#: a boolean mask
BoolArray = npt.NDArray[np.bool_]
