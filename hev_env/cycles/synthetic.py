"""Random drive cycles for training: stop-to-stop trips in two characters.

A cycle is a sequence of trips, each an idle and then speed levels reached at a drawn
acceleration, held with a random wander, and a stop. Two styles (``TripStyle``) set the ranges:

* ``synthetic`` (``MIXED``), urban and highway trips from one random stream, so that a policy sees
  sustained highway cruising as well as city driving:
  - idle 2-30 s (the first at least 3 s); one to four levels a trip;
  - each level urban 3-20 m/s (60 %) or highway 20-33 m/s, held 5-120 s (highway up to 300 s);
  - wander: a random walk of 0.15 m/s per sqrt(s), pulled back to the level by 5 % a second,
    so |accel| is typically below 0.3 m/s^2 when cruising;
  - acceleration 0.4-1.5 m/s^2, deceleration 0.5-1.5 m/s^2.
  Its time is mostly on the highway. Over 20 draws (seeds 0-19) the means are 66 km/h (55-83),
  0.17 stops per km (0.07-0.32) and 6 % of the time at rest (2-9 %). The city schedules are quite
  different: the UDDS runs at 31.5 km/h, with 1.4 stops per km and 19 % at rest.
* ``urban`` (``URBAN``), urban trips only, with the city schedules' character:
  - idle 5-40 s; one to three levels a trip;
  - each level 3-14 m/s (85 %) or an arterial 14-25 m/s, held 3-40 s (arterial 5-60 s);
  - wander 0.25 m/s per sqrt(s), pulled back by 10 % a second;
  - acceleration 0.5-1.5 m/s^2, deceleration 0.5-1.5 m/s^2.
  Over 20 draws (seeds 0-19), the means are 27 km/h (21-36), 1.4 stops per km (0.9-1.8), 24 % at
  rest (15-28 %), and 0.61 m/s^2 RMS acceleration while moving (UDDS: 0.68).

Both styles limit launches to 25 W/kg of speed x acceleration (a moderate driver, not wide open
throttle). Speeds are sampled at 1 Hz. Trips are added until a drawn duration (600-1500 s) is
reached, so the last one can run past it (the longest of 300 mixed draws: 2093 s). Every cycle
ends at rest. Every number comes from the ``numpy.random.Generator`` passed in, so an environment
seeded through ``reset(seed=...)`` draws the same cycles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .cycle import Cycle, cycle_from_frame

SPECIFIC_POWER_W_PER_KG = 25.0  # speed x acceleration bound of the drawn launches (EST, moderate)


def _ramp(v0: float, v1: float, accel: float) -> np.ndarray:
    """1 Hz speeds from v0 to v1 (exclusive of v0) at |accel|, power-limited when speeding up."""
    out, v = [], v0
    while abs(v1 - v) > 1e-9:
        if v1 > v:
            a = min(accel, SPECIFIC_POWER_W_PER_KG / max(v, 1.0))
            v = min(v + a, v1)
        else:
            v = max(v - accel, v1)
        out.append(v)
    return np.asarray(out)


@dataclass(frozen=True)
class TripStyle:
    """The ranges one character of random trips is drawn from (inclusive; see the module
    docstring). All EST: chosen for the character of the driving, not fitted to any one trace."""

    name: str
    description: str
    idle_s: tuple[int, int]  # the idle before each trip (the first at least 3 s)
    levels: tuple[int, int]  # speed levels per trip
    slow_share: float  # a level is slow if a uniform draw falls below this, else fast
    slow_mps: tuple[float, float]
    fast_mps: tuple[float, float]
    hold_slow_s: tuple[int, int]  # how long a level is held
    hold_fast_s: tuple[int, int]
    wander_pull: float  # the wander's pull back to the level, per second
    wander_mps: float  # the wander's random step per sqrt(s)
    accel_mps2: tuple[float, float]
    decel_mps2: tuple[float, float]


MIXED = TripStyle("synthetic", "random stop-to-stop trips", idle_s=(2, 30), levels=(1, 4), slow_share=0.6,
                  slow_mps=(3.0, 20.0), fast_mps=(20.0, 33.0), hold_slow_s=(5, 120), hold_fast_s=(5, 300),
                  wander_pull=0.05, wander_mps=0.15, accel_mps2=(0.4, 1.5), decel_mps2=(0.5, 1.5))
URBAN = TripStyle("urban", "random urban stop-to-stop trips", idle_s=(5, 40), levels=(1, 3), slow_share=0.85,
                  slow_mps=(3.0, 14.0), fast_mps=(14.0, 25.0), hold_slow_s=(3, 40), hold_fast_s=(5, 60),
                  wander_pull=0.1, wander_mps=0.25, accel_mps2=(0.5, 1.5), decel_mps2=(0.5, 1.5))
STYLES = {style.name: style for style in (MIXED, URBAN)}


def synthetic_cycle(rng: np.random.Generator, name: str | None = None, style: TripStyle = MIXED) -> Cycle:
    """A random cycle of stop-to-stop trips of ``style`` (see the module docstring)."""
    name = style.name if name is None else name
    duration = rng.uniform(600.0, 1500.0)
    speeds: list[np.ndarray] = [np.zeros(1)]
    total, first = 1, True
    while total < duration:
        idle = int(rng.integers(max(style.idle_s[0], 3) if first else style.idle_s[0], style.idle_s[1] + 1))
        first = False
        parts = [np.zeros(idle)]
        v = 0.0
        for _ in range(int(rng.integers(style.levels[0], style.levels[1] + 1))):
            fast = rng.random() >= style.slow_share
            level = rng.uniform(*style.fast_mps) if fast else rng.uniform(*style.slow_mps)
            parts.append(_ramp(v, level, rng.uniform(*style.accel_mps2) if level > v else rng.uniform(*style.decel_mps2)))
            low, high = style.hold_fast_s if fast else style.hold_slow_s
            hold = int(rng.integers(low, high + 1))
            wander = np.empty(hold)
            x = 0.0
            for i in range(hold):  # Ornstein-Uhlenbeck wander about the level
                x += -style.wander_pull * x + style.wander_mps * rng.standard_normal()
                wander[i] = x
            parts.append(np.maximum(level + wander, 0.5))
            v = float(parts[-1][-1])
        parts.append(_ramp(v, 0.0, rng.uniform(*style.decel_mps2)))
        trip = np.concatenate(parts)
        speeds.append(trip)
        total += trip.size
    speeds.append(np.zeros(3))
    v = np.concatenate(speeds)
    t = np.arange(v.size, dtype=np.float64)
    frame = pd.DataFrame({"time_s": t, "speed_mps": v})  # through the checks a user file gets
    return cycle_from_frame(name, frame, f"{style.description}, {t[-1]:.0f} s (hev_env.cycles.synthetic)", name)
