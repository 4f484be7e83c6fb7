"""Table lookups used by every subsystem: 1-D curves and 2-D maps.

All tables of a plant live in one flat float64 array (``tables``); a subsystem's parameters
hold only numbers and the integer offsets of its tables (:class:`Curve`, :class:`Map`). Passing
one array and tuples of plain numbers into compiled functions costs nanoseconds, where tuples
holding many arrays cost about 15 ns per array per call: the plant step calls dozens of them.

Axes are strictly increasing (checked when a vehicle is loaded). Outside the axis range the
value is held at the end point: extrapolating an efficiency or torque map is never safer than
holding its edge.
"""

from typing import NamedTuple

import numpy as np

from ._jit import jit


class Curve(NamedTuple):
    """y(x) stored as ``tables[x : x + n]`` and ``tables[y : y + n]``."""

    x: int
    y: int
    n: int


class Map(NamedTuple):
    """z(x0, x1) stored row-major as ``tables[z : z + n0 * n1]`` over two axes."""

    x0: int
    n0: int
    x1: int
    n1: int
    z: int


class TableBuilder:
    """Collects the tables of one plant into a flat array and hands out their offsets."""

    def __init__(self):
        self._chunks: list[np.ndarray] = []
        self._size = 0

    def add(self, values) -> int:
        arr = np.ascontiguousarray(np.asarray(values, dtype=np.float64).ravel())
        offset = self._size
        self._chunks.append(arr)
        self._size += arr.size
        return offset

    def curve(self, x, y) -> Curve:
        x = np.asarray(x, dtype=np.float64)
        return Curve(self.add(x), self.add(y), int(x.size))

    def curve_on(self, axis: Curve, y) -> Curve:
        """A second curve over an axis that is already stored."""
        return Curve(axis.x, self.add(y), axis.n)

    def map(self, x0, x1, z) -> Map:
        x0 = np.asarray(x0, dtype=np.float64)
        x1 = np.asarray(x1, dtype=np.float64)
        z = np.asarray(z, dtype=np.float64)
        assert z.shape == (x0.size, x1.size)
        return Map(self.add(x0), int(x0.size), self.add(x1), int(x1.size), self.add(z))

    def build(self) -> np.ndarray:
        return np.concatenate(self._chunks) if self._chunks else np.zeros(0)


@jit
def _bracket(tables, axis, n, x):
    """Index i with axis[i] <= x < axis[i+1] (clamped) and the weight of axis[i+1]."""
    if x <= tables[axis]:
        return 0, 0.0
    if x >= tables[axis + n - 1]:
        return n - 2, 1.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # bisection: maps have tens of points, this is a handful of compares
        mid = (lo + hi) >> 1
        if tables[axis + mid] <= x:
            lo = mid
        else:
            hi = mid
    w = (x - tables[axis + lo]) / (tables[axis + lo + 1] - tables[axis + lo])
    return lo, w


@jit
def interp1(tables, c, x):
    """Linear interpolation of a curve, held constant beyond its ends."""
    i, w = _bracket(tables, c.x, c.n, x)
    y0 = tables[c.y + i]
    return y0 + w * (tables[c.y + i + 1] - y0)


@jit
def interp2(tables, m, x0, x1):
    """Bilinear interpolation of a map, held at the edges."""
    i, wi = _bracket(tables, m.x0, m.n0, x0)
    j, wj = _bracket(tables, m.x1, m.n1, x1)
    row = m.z + i * m.n1 + j
    v00 = tables[row]
    v01 = tables[row + 1]
    v10 = tables[row + m.n1]
    v11 = tables[row + m.n1 + 1]
    return (1.0 - wi) * ((1.0 - wj) * v00 + wj * v01) + wi * ((1.0 - wj) * v10 + wj * v11)
