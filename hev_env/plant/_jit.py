"""The one place that decides how plant code is compiled.

Every function that runs at the plant rate is decorated with :func:`jit`. With
``NUMBA_DISABLE_JIT=1`` numba returns the plain Python function, so the same code runs
uncompiled for debugging and coverage.
"""

from numba import njit

# cache=True keeps compiled machine code next to the sources, so a new process starts in
# a second instead of recompiling the plant; error_model="numpy" lets 0/0 give NaN instead
# of raising, which the plant's own finite checks then report.
jit = njit(cache=True, error_model="numpy", fastmath=False)
