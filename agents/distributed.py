"""Jobs on Ray (https://docs.ray.io): the same function over many arguments, on a local Ray
instance (all cores of this machine) or a cluster, unchanged.

Where the jobs run: ``address`` (``"ray://head:10001"``, ``"auto"``), else the ``RAY_ADDRESS``
environment variable, else a local instance that Ray starts and stops with this process. A
process already connected to Ray keeps its connection. On a cluster every node needs this
project installed in the same version (``pip install -e ".[scale]"``): the jobs import it there.

Ray is an optional dependency (the ``scale`` extra); without it :func:`ray_map` says how to get it.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Sequence

from hev_env.errors import ConfigError


def share_cores(threads: int) -> None:
    """This worker's share of the cores for numba's parallel loops (the DP's recursion): OpenMP's
    threads spin while they wait, so workers that each take every core slow each other down (two
    benchmark workers of two threads each on two cores: 5x slower)."""
    import numba

    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


def _on_one_cpu(fn, a):
    share_cores(1)  # a task holds one CPU
    return fn(a)


def require_ray():
    try:
        import ray
    except ImportError:
        raise ConfigError("the Ray backend needs Ray: pip install -e '.[scale]' (or pip install 'ray[rllib]>=2.61,<3' optuna)") from None
    return ray


def connect(address: str | None = None):
    """Ray, initialised: an existing connection, ``address``, ``RAY_ADDRESS``, or a local instance."""
    ray = require_ray()
    if not ray.is_initialized():
        target = address or os.environ.get("RAY_ADDRESS") or None
        try:
            ray.init(address=target, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
        except ConnectionError as exc:
            raise ConfigError(f"cannot reach the Ray cluster at {target!r}: {exc}") from None
    return ray


def ray_map(fn: Callable[[Any], Any], args: Sequence[Any], address: str | None = None,
            done: Callable[[int], None] | None = None) -> list:
    """``[fn(a) for a in args]``, each call a Ray task of one CPU, the results in the order of
    ``args``; ``done(i)`` as task ``i`` finishes. A failed task cancels the others and
    raises its error here."""
    ray = connect(address)
    remote = ray.remote(num_cpus=1, max_retries=0)(_on_one_cpu)
    refs = [remote.remote(fn, a) for a in args]
    index = {ref: i for i, ref in enumerate(refs)}
    results: list = [None] * len(refs)
    pending = list(refs)
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            i = index[ready[0]]
            try:
                results[i] = ray.get(ready[0])
            except ray.exceptions.RayTaskError as exc:  # the job's own exception, as it would be raised locally
                cause = getattr(exc, "cause", None)
                raise (cause if isinstance(cause, Exception) else exc.as_instanceof_cause()) from None
            if done:
                done(i)
    finally:
        for ref in pending:  # a failure or Ctrl-C: the queued tasks do not run on
            ray.cancel(ref, force=True)
    return results
