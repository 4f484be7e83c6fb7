"""Table lookups used by every subsystem: 1-D curves and 2-D maps.

Axes are strictly increasing (checked when a vehicle is loaded). Outside the axis range the
value is held at the end point: extrapolating an efficiency or torque map is never safer than
holding its edge.
"""

import numpy as np

from ._jit import jit


@jit
def _bracket(axis, x):
    """Index i with axis[i] <= x < axis[i+1] (clamped) and the weight of axis[i+1]."""
    n = axis.shape[0]
    if x <= axis[0]:
        return 0, 0.0
    if x >= axis[n - 1]:
        return n - 2, 1.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # bisection: maps have tens of points, this is a handful of compares
        mid = (lo + hi) >> 1
        if axis[mid] <= x:
            lo = mid
        else:
            hi = mid
    w = (x - axis[lo]) / (axis[lo + 1] - axis[lo])
    return lo, w


@jit
def interp1(axis, values, x):
    """Linear interpolation of a curve, held constant beyond its ends."""
    i, w = _bracket(axis, x)
    return values[i] + w * (values[i + 1] - values[i])


@jit
def interp2(axis0, axis1, table, x0, x1):
    """Bilinear interpolation of ``table[i0, i1]`` over (axis0, axis1), held at the edges."""
    i, wi = _bracket(axis0, x0)
    j, wj = _bracket(axis1, x1)
    v00 = table[i, j]
    v01 = table[i, j + 1]
    v10 = table[i + 1, j]
    v11 = table[i + 1, j + 1]
    return (1.0 - wi) * ((1.0 - wj) * v00 + wj * v01) + wi * ((1.0 - wj) * v10 + wj * v11)


def as_axis(values) -> np.ndarray:
    """A contiguous float64 copy of an axis or table for the compiled code."""
    return np.ascontiguousarray(np.asarray(values, dtype=np.float64))
