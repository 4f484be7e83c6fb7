"""Drive cycles: a target speed (and grade) against time, which the driver model follows.

Built in:

* ``udds``, ``hwfet``: the EPA schedules (public domain, ``data/README.md`` gives provenance);
  ``hwfet`` starts warm, as the EPA runs it after a warm-up drive.
* ``ftp75``: the FTP-75 as the EPA runs it (40 CFR 86.137): a cold start, bag 1 (the UDDS's first
  505 s), bag 2 (the rest of the UDDS), a 10 min soak with the engine off (the run's clock skips
  it; the engine and battery cool), bag 3 (the first 505 s again, a hot start): 1874 s driven,
  17.77 km. Metrics give each bag and the EPA's weighted figure (docs/model.md §12.4).
* ``ftp75_hot``: the same schedule from a warm engine without the soak (the FTP before this
  procedure existed here).
* ``wltc``: WLTC class 3b (UN GTR No. 15, the WLTP's cycle for cars above 34 W/kg and 120 km/h),
  1800 s, 23.27 km, four phases (low 0-589 s, medium 590-1022 s, high 1023-1477 s, extra-high
  1478-1800 s); ``nedc``: the NEDC (UNECE R83), four ECE-15 urban cycles and the EUDC, 1179 s,
  11.01 km. Both start cold, as the regulations run them (after a soak at 23-25 °C).
* ``stop_and_go``: a test-track schedule of six launches to 10-20 m/s and stops, 153 s.
* ``wot_0_60_0``: the paper's run: a target that rises faster than any car (8 m/s^2) to 26.82 m/s
  (60 mph), so the driver holds the accelerator down, a 20 s hold at 26.82 m/s, then a target
  that falls at 3 m/s^2 to rest; from a warm engine, as a performance test is run.

``synthetic:SEED`` (e.g. ``synthetic:7``): one random cycle of city and highway trips from
``hev_env.cycles.synthetic``, the same for the same seed (training environments draw fresh ones);
``urban:SEED``: one of urban trips only (short, slow, stop-dense: the character of the city
schedules, which the mixed trips lack).

User files: CSV or Parquet with the columns ``time_s``, ``speed_mps`` and optionally ``grade``
(rise over run). Loading checks that time starts at 0 and increases, that speed is finite and
non-negative, that |acceleration| stays below 10 m/s^2 and |grade| below 0.3.
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ConfigError, did_you_mean
from ..units import MPS_PER_MPH
from ..table_files import read_table
from .cycle import Cycle, cycle_from_frame
from .synthetic import STYLES, synthetic_cycle


def _read_data(name: str) -> pd.DataFrame:
    with resources.files("hev_env.cycles").joinpath(f"data/{name}.csv").open("r") as f:
        return pd.read_csv(f)


def _udds() -> Cycle:
    return cycle_from_frame("udds", _read_data("udds"), "EPA Urban Dynamometer Driving Schedule (FTP-72)", "udds")


def _hwfet() -> Cycle:
    frame = _read_data("hwfet")
    cycle = cycle_from_frame("hwfet", frame, "EPA Highway Fuel Economy Test, after a warm-up run (warm start)", "hwfet")
    return dataclasses.replace(cycle, warm_start=True)


FTP_BAG1_END_S = 505.0  # the UDDS's transient phase
FTP_SOAK_S = 600.0  # 40 CFR 86.137: a 10 min hot soak between the bags 2 and 3 (the bag 3 is a hot start)


def _ftp_schedule(name: str, description: str, **procedure) -> Cycle:
    udds = _udds()
    first = udds.time_s <= FTP_BAG1_END_S
    end2 = float(udds.time_s[-1])
    t = np.concatenate([udds.time_s, end2 + udds.time_s[first][1:]])
    v = np.concatenate([udds.speed_mps, udds.speed_mps[first][1:]])
    bags = (("bag1", 0.0, FTP_BAG1_END_S), ("bag2", FTP_BAG1_END_S, end2), ("bag3", end2, end2 + FTP_BAG1_END_S))
    return Cycle(name, t, v, np.zeros_like(t), description, bags=bags, **procedure)


def _wltc() -> Cycle:
    return cycle_from_frame("wltc", _read_data("wltc"), "WLTC class 3b (WLTP, UN GTR No. 15): low, medium, high and "
                                                        "extra-high phases, cold start", "wltc")


def _nedc() -> Cycle:
    return cycle_from_frame("nedc", _read_data("nedc"), "NEDC (UNECE R83): four ECE-15 urban cycles and the EUDC, "
                                                        "cold start", "nedc")


def _ftp75() -> Cycle:
    return _ftp_schedule("ftp75", "FTP-75 as the EPA runs it: cold start, bag 1 (0-505 s), bag 2 (505-1369 s), a 10 min "
                                  "soak with the engine off, bag 3 (the first 505 s again, hot start)",
                         soaks=((1369.0, FTP_SOAK_S),))


def _ftp75_hot() -> Cycle:
    return _ftp_schedule("ftp75_hot", "FTP-75 schedule from a warm start, without the soak", warm_start=True)


def _segments(points) -> tuple[np.ndarray, np.ndarray]:
    """A 10 Hz schedule through (time, speed) corner points, linear between them, held to a
    whole number of seconds (so that a 1 s control step divides it)."""
    points = list(points) + [(float(np.ceil(points[-1][0] - 1e-9)), points[-1][1])]
    times, speeds = zip(*points)
    t = np.round(np.arange(0.0, times[-1] + 1e-9, 0.1), 10)
    return t, np.interp(t, times, speeds)


def _stop_and_go() -> Cycle:
    # six launches at 1.5-2 m/s^2 to 10, 15, 20, 12, 18, 10 m/s, a short cruise, 2-3 m/s^2 stops
    points = [(0.0, 0.0), (3.0, 0.0)]
    t = 3.0
    for peak, accel, cruise, decel, dwell in [(10, 2.0, 5, 2.5, 6), (15, 1.8, 6, 2.5, 6), (20, 1.5, 8, 3.0, 6),
                                              (12, 2.0, 5, 2.5, 6), (18, 1.6, 6, 3.0, 6), (10, 2.0, 4, 2.5, 5)]:
        t += peak / accel
        points.append((t, peak))
        t += cruise
        points.append((t, peak))
        t += peak / decel
        points.append((t, 0.0))
        t += dwell
        points.append((t, 0.0))
    time, speed = _segments(points)
    return Cycle("stop_and_go", time, speed, np.zeros_like(time),
                 "test-track stop-and-go: six launches to 10-20 m/s and stops")


def _wot_0_60_0() -> Cycle:
    v60 = 60 * MPS_PER_MPH
    t_up = v60 / 8.0
    points = [(0.0, 0.0), (1.0, 0.0), (1.0 + t_up, v60), (21.0 + t_up, v60), (21.0 + t_up + v60 / 3.0, 0.0),
              (26.0 + t_up + v60 / 3.0, 0.0)]
    time, speed = _segments(points)
    return Cycle("wot_0_60_0", time, speed, np.zeros_like(time),
                 "the paper's run: full accelerator 0-60 mph, 20 s hold at 60 mph, braking to rest (warm start, "
                 "as a performance test is run)", warm_start=True)


BUILT_IN = {"udds": _udds, "hwfet": _hwfet, "ftp75": _ftp75, "ftp75_hot": _ftp75_hot, "wltc": _wltc, "nedc": _nedc,
            "stop_and_go": _stop_and_go, "wot_0_60_0": _wot_0_60_0}


def cycle_names() -> list[str]:
    return list(BUILT_IN)


def load_cycle(name_or_path: str | Path | Cycle) -> Cycle:
    """A built-in cycle by name, or a CSV / Parquet file (columns time_s, speed_mps[, grade])."""
    if isinstance(name_or_path, Cycle):
        return name_or_path
    text = str(name_or_path)
    if text in BUILT_IN:
        return BUILT_IN[text]()
    style, colon, seed = text.partition(":")
    if style in STYLES and colon:  # a random training cycle, fixed by its seed
        if not seed.isdigit():
            raise ConfigError(f"cycle {text!r}: the seed after '{style}:' must be a whole number >= 0, e.g. {style}:7")
        return synthetic_cycle(np.random.default_rng(int(seed)), name=f"{style}_{int(seed)}", style=STYLES[style])
    path = Path(text)
    if path.suffix.lower() in (".csv", ".parquet", ".pq"):
        table = read_table(path, "cycle")
        return cycle_from_frame(path.stem, table.frame, f"user cycle from {path.name}", text, table.lines)
    raise ConfigError(f"unknown cycle {text!r}{did_you_mean(text, BUILT_IN)} (built-in: {', '.join(BUILT_IN)}; synthetic:SEED, urban:SEED; or a .csv/.parquet file)")
