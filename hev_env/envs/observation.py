"""The environment's observation: physical quantities scaled to about [-1, 1] in one place.

Each entry is (name, unit, physical low, physical high); the observation is the value mapped
linearly from [low, high] to [-1, 1] and clipped there, so the Box bounds are exact.
"""

from __future__ import annotations

import numpy as np

PREVIEW_S = (1.0, 2.0, 5.0, 10.0)  # target speed this far ahead
_PREVIEW = np.array(PREVIEW_S)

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
    ("discharge_limit", "kW", 0.0, 100.0),
    ("charge_limit", "kW", 0.0, 100.0),
    ("engine_temp", "degC", -30.0, 120.0),
    ("warm_up", "0/1", 0.0, 1.0),  # the low-level control holds the cold engine on
)
NAMES = tuple(f[0] for f in FEATURES)
_LOW = np.array([f[2] for f in FEATURES])
_HIGH = np.array([f[3] for f in FEATURES])
SIZE = len(FEATURES)


_SPAN = 2.0 / (_HIGH - _LOW)
_OFFSET = -2.0 * _LOW / (_HIGH - _LOW) - 1.0


def scale(physical: np.ndarray) -> np.ndarray:
    """Physical values (in FEATURES order and units) to the float32 observation in [-1, 1]."""
    scaled = physical * _SPAN + _OFFSET
    return np.minimum(np.maximum(scaled, -1.0), 1.0).astype(np.float32)  # (np.clip costs more on 18 values)


def unscale(observation: np.ndarray) -> np.ndarray:
    return _LOW + (np.asarray(observation, dtype=np.float64) + 1.0) * 0.5 * (_HIGH - _LOW)


def table() -> str:
    """The observation table of the environment's manual (markdown)."""
    lines = ["| index | observation | unit | physical range mapped to [-1, 1] |", "|---|---|---|---|"]
    for i, (name, unit, lo, hi) in enumerate(FEATURES):
        lines.append(f"| {i} | {name} | {unit} | {lo:g} .. {hi:g} |")
    return "\n".join(lines)


def preview_speeds(cycle, times_s) -> np.ndarray:
    """The cycle's target speed ``PREVIEW_S`` after each of ``times_s``: (len(times_s), 4)."""
    return np.interp(np.asarray(times_s, dtype=np.float64)[:, None] + _PREVIEW, cycle.time_s, cycle.speed_mps)


def from_inputs(s, cycle, preview=None) -> np.ndarray:
    """The observation of a :class:`~hev_env.control.SupervisoryInput` on a cycle: the one
    function the environment, the batched environment and a trained policy used as a controller
    call. ``preview`` (the four target speeds ahead, :func:`preview_speeds`) saves the lookup when
    known. A SupervisoryInput of arrays (one entry per vehicle) with ``preview`` of shape
    (4, vehicles) gives the observations of a batch, one row per vehicle."""
    if preview is None:
        preview = np.interp(s.time_s + _PREVIEW, cycle.time_s, cycle.speed_mps)
    a, b, c, d = preview
    physical = np.array([
        s.speed_mps,
        s.target_speed_mps,
        a, b, c, d,
        s.accel_mps2,
        s.demand_power_w * 1e-3,
        s.soc,
        s.battery_temp_c,
        s.engine_on * 1.0,
        s.engine_speed_rad_s * 30.0 / np.pi,
        s.gen_brake_locked * 1.0,
        s.grade,
        s.discharge_limit_w * 1e-3,
        s.charge_limit_w * 1e-3,
        s.engine_temp_c,
        s.warm_up * 1.0,
    ])
    return scale(physical if physical.ndim == 1 else physical.T)
