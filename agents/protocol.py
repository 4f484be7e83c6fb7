"""A training run's cycles by role, kept apart: the cycles it trains on, the validation cycles that
choose its policy (``best/``), and the test cycles that are only reported (the run's
``eval_cycles``). ``hev train`` writes them to ``protocol.yaml`` in the run folder.

Kept apart means more than different names: FTP-75 is the UDDS (bags 1-2) and, after the soak,
its first 505 s again (bag 3), so a run trained on ``udds`` has seen ftp75's trace. Two cycles
overlap when they share a stretch of trace of at least ``SEGMENT_S + STRIDE_S`` (130 s) that is
not all at rest. A
validation cycle that overlaps a training cycle is refused (the selection would score training
data); a test cycle that does is reported as not held out, with the reason.

Random training cycles (``synthetic``, ``urban``) are drawn afresh from the run's random stream
each episode; a validation or test cycle ``synthetic:SEED`` (``urban:SEED``) is the generator's
draw from its own seed, which the stream practically never reproduces (its state is 128 bits).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

import hev_env
from hev_env.cycles.synthetic import STYLES
from hev_env.errors import ConfigError

FRESH = tuple(STYLES)  # training-cycle entries drawn afresh each episode: "synthetic", "urban"
SEGMENT_S = 120  # seconds of a trace (at 1 Hz, not all at rest) that, found in another, make two cycles overlap
STRIDE_S = 10  # the pieces looked for start every this many seconds: any shared stretch of 130 s is found
MATCH_MPS = 0.05  # speeds equal within this


def training_cycles(env_kwargs: dict) -> list[str]:
    """The cycles the environment trains on: its ``training_cycles`` with ``cycle: random``, else
    the one ``cycle``."""
    from hev_env.envs.power_split import TRAINING_CYCLES

    cycle = env_kwargs.get("cycle", "ftp75")
    if isinstance(cycle, str) and cycle == "random":
        return [str(c) for c in env_kwargs.get("training_cycles", TRAINING_CYCLES)]
    return [str(cycle)]


@lru_cache(maxsize=64)
def _trace(name: str) -> np.ndarray:
    """The speed trace at 1 Hz [m/s]."""
    c = hev_env.load_cycle(name)
    t = np.arange(0.0, float(c.time_s[-1]) + 1e-9, 1.0)
    return np.interp(t, c.time_s, c.speed_mps)


def _runs_inside(small: np.ndarray, big: np.ndarray) -> bool:
    """Some ``SEGMENT_S`` of ``small``'s driving appears in ``big``."""
    w = SEGMENT_S
    if small.size < w or big.size < w:
        return False
    windows = np.lib.stride_tricks.sliding_window_view(big, w)
    for start in range(0, small.size - w + 1, STRIDE_S):  # each 120 s piece of small not all at rest
        piece = small[start:start + w]
        if piece.max() < 1.0:
            continue
        if (np.abs(windows - piece).max(axis=1) <= MATCH_MPS).any():
            return True
    return False


@lru_cache(maxsize=256)
def overlap(a: str, b: str) -> bool:
    """Cycles ``a`` and ``b`` (names or files) share a stretch of ``SEGMENT_S + STRIDE_S`` (130 s)
    of driving (fresh random draws, ``synthetic`` or ``urban``, overlap nothing)."""
    if a in FRESH or b in FRESH:
        return False
    if a == b:
        return True
    ta, tb = _trace(a), _trace(b)
    return _runs_inside(ta, tb) or _runs_inside(tb, ta)


def protocol(params: dict) -> dict:
    """The run's cycles by role, and for each test cycle whether it is held out from training;
    ConfigError if a validation cycle overlaps a training or test cycle."""
    training = training_cycles(params.get("env_kwargs") or {})
    validation = [str(c) for c in params.get("validation_cycles") or []]
    test = [str(c) for c in params.get("eval_cycles") or []]
    for v in validation:
        for role, cycles in (("training", training), ("test (eval_cycles)", test)):
            hit = [c for c in cycles if overlap(v, c)]
            if hit:
                raise ConfigError(f"validation cycle {v!r} overlaps the {role} cycle {hit[0]!r}: validation cycles choose "
                                  "the policy, so they must be kept apart from the cycles it trains on and is tested on")
    held_out = {}
    for t in test:
        seen = [c for c in training if overlap(t, c)]
        held_out[t] = {"held_out": not seen}
        if seen:
            held_out[t]["why_not"] = f"its trace overlaps the training cycle(s) {', '.join(seen)}"
    return {"training_cycles": training,
            "training_note": "; ".join(f"{name!r}: a fresh random cycle each episode, drawn from the run's random stream"
                                       for name in FRESH if name in training),
            "validation_cycles": validation, "test_cycles": test, "test_held_out": held_out}


def not_held_out(record: dict) -> list[str]:
    """The test cycles of a protocol record that the run trained on (or on a part of)."""
    return [c for c, r in record.get("test_held_out", {}).items() if not r["held_out"]]
