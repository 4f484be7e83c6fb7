"""The environment's observation: physical quantities scaled to about [-1, 1] in one place.

Each entry is (name, unit, physical low, physical high); the observation is the value mapped
linearly from [low, high] to [-1, 1] and clipped there, so the Box bounds are exact.
"""

from __future__ import annotations

import numpy as np

PREVIEW_S = (1.0, 2.0, 5.0, 10.0)  # target speed this far ahead

FEATURES = (
    ("speed", "m/s", -5.0, 45.0),
    ("target_speed", "m/s", 0.0, 45.0),
    *((f"target_speed_in_{int(p)}s", "m/s", 0.0, 45.0) for p in PREVIEW_S),
    ("acceleration", "m/s^2", -5.0, 5.0),
    ("demand_power", "kW", -150.0, 150.0),
    ("soc", "fraction", 0.0, 1.0),
    ("battery_temp", "degC", -30.0, 70.0),
    ("engine_on", "0/1", 0.0, 1.0),
    ("engine_speed", "rpm", 0.0, 7000.0),
    ("gen_brake_locked", "0/1", 0.0, 1.0),
    ("grade", "rise/run", -0.3, 0.3),
    ("progress", "fraction", 0.0, 1.0),
    ("discharge_limit", "kW", 0.0, 100.0),
    ("charge_limit", "kW", 0.0, 100.0),
)
NAMES = tuple(f[0] for f in FEATURES)
_LOW = np.array([f[2] for f in FEATURES])
_HIGH = np.array([f[3] for f in FEATURES])
SIZE = len(FEATURES)


def scale(physical: np.ndarray) -> np.ndarray:
    """Physical values (in FEATURES order and units) to the float32 observation in [-1, 1]."""
    return np.clip(2.0 * (physical - _LOW) / (_HIGH - _LOW) - 1.0, -1.0, 1.0).astype(np.float32)


def unscale(observation: np.ndarray) -> np.ndarray:
    return _LOW + (np.asarray(observation, dtype=np.float64) + 1.0) * 0.5 * (_HIGH - _LOW)


def table() -> str:
    """The observation table of the environment's manual (markdown)."""
    lines = ["| index | observation | unit | physical range mapped to [-1, 1] |", "|---|---|---|---|"]
    for i, (name, unit, lo, hi) in enumerate(FEATURES):
        lines.append(f"| {i} | {name} | {unit} | {lo:g} .. {hi:g} |")
    return "\n".join(lines)
