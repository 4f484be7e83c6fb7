"""The compile options of the plant code."""

import numpy as np

from hev_env.plant import _jit


def test_this_numba_takes_the_private_no_refcount_option():
    """The plant relies on numba's private ``_nrt`` option for 35-40 % of its speed and falls back
    silently without it: this test makes a numba release that drops it visible."""
    assert _jit.takes_nrt_option()
    assert _jit.NO_REFCOUNT == {"_nrt": False}


def test_code_compiled_without_refcounting_reads_and_writes_arrays():
    @_jit.jit
    def scaled_sum(x, out):
        total = 0.0
        for i in range(x.size):
            out[i] = 2.0 * x[i]
            total += out[i]
        return total

    x, out = np.arange(5.0), np.zeros(5)
    assert scaled_sum(x, out) == 20.0 and np.array_equal(out, 2.0 * x)
