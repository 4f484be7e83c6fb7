"""Drive cycles: a target speed (and grade) against time, which the driver model follows.

Built in:

* ``udds``, ``hwfet``: the EPA schedules (public domain, ``data/README.md`` gives provenance).
* ``ftp75``: UDDS and then its first 505 s again, the 10 min hot soak skipped: 1874 s, 17.77 km.
* ``stop_and_go``: a test-track schedule of six launches to 10-20 m/s and stops, 153 s.
* ``wot_0_60_0``: the paper's run: a target that rises faster than any car (8 m/s^2) to 26.82 m/s
  (60 mph), so the driver holds the accelerator down, a 20 s hold at 26.82 m/s, then a target
  that falls at 3 m/s^2 to rest.

``synthetic:SEED`` (e.g. ``synthetic:7``): one random cycle of city and highway trips from
``hev_env.cycles.synthetic``, the same for the same seed (training environments draw fresh ones).

User files: CSV or Parquet with the columns ``time_s``, ``speed_mps`` and optionally ``grade``
(rise over run). Loading checks that time starts at 0 and increases, that speed is finite and
non-negative, that |acceleration| stays below 10 m/s^2 and |grade| below 0.3.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ConfigError

MAX_ACCEL_MPS2 = 10.0
MAX_GRADE = 0.3
MPH = 0.44704  # m/s


@dataclass(frozen=True)
class Cycle:
    """A target speed schedule. Arrays are float64 of equal length; time starts at 0."""

    name: str
    time_s: np.ndarray
    speed_mps: np.ndarray
    grade: np.ndarray
    description: str = ""

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1])

    @property
    def distance_km(self) -> float:
        return float(np.trapezoid(self.speed_mps, self.time_s) / 1000.0)

    @property
    def max_speed_mps(self) -> float:
        return float(self.speed_mps.max())

    def target_speed(self, t) -> np.ndarray:
        return np.interp(t, self.time_s, self.speed_mps)

    def summary(self) -> dict:
        return {"name": self.name, "duration_s": self.duration_s, "distance_km": round(self.distance_km, 3),
                "max_speed_mps": round(self.max_speed_mps, 2), "description": self.description}


def _read_data(name: str) -> pd.DataFrame:
    with resources.files("hev_env.cycles").joinpath(f"data/{name}.csv").open("r") as f:
        return pd.read_csv(f)


def _from_frame(name: str, frame: pd.DataFrame, description: str, source: str) -> Cycle:
    missing = [c for c in ("time_s", "speed_mps") if c not in frame.columns]
    if missing:
        raise ConfigError(f"{source}: missing column(s) {', '.join(missing)}; a cycle needs time_s and speed_mps "
                          f"(and optionally grade); found {', '.join(map(str, frame.columns)) or 'none'}")
    unknown = [c for c in frame.columns if c not in ("time_s", "speed_mps", "grade")]
    if unknown:
        raise ConfigError(f"{source}: unknown column {unknown[0]!r}; allowed: time_s, speed_mps, grade")
    try:
        t = frame["time_s"].to_numpy(dtype=np.float64)
        v = frame["speed_mps"].to_numpy(dtype=np.float64)
        g = frame["grade"].to_numpy(dtype=np.float64) if "grade" in frame.columns else np.zeros_like(t)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{source}: non-numeric values: {exc}") from None
    if t.size < 2:
        raise ConfigError(f"{source}: a cycle needs at least 2 rows, found {t.size}")
    for col, arr in (("time_s", t), ("speed_mps", v), ("grade", g)):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise ConfigError(f"{source}: row {bad[0] + 2}: {col} = {float(arr[bad[0]])!r} is not a finite number")
    if t[0] != 0.0:
        raise ConfigError(f"{source}: row 2: time_s = {float(t[0])!r}; a cycle must start at time_s = 0")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0]) + 1
        raise ConfigError(f"{source}: row {i + 2}: time_s = {float(t[i])!r} does not increase (previous {float(t[i - 1])!r})")
    if np.any(v < 0):
        i = int(np.flatnonzero(v < 0)[0])
        raise ConfigError(f"{source}: row {i + 2}: speed_mps = {float(v[i])!r} is negative; allowed: >= 0")
    accel = np.diff(v) / dt
    if np.any(np.abs(accel) > MAX_ACCEL_MPS2):
        i = int(np.flatnonzero(np.abs(accel) > MAX_ACCEL_MPS2)[0]) + 1
        raise ConfigError(f"{source}: row {i + 2}: acceleration {accel[i - 1]:.2f} m/s^2 from the previous row; "
                          f"allowed: |a| <= {MAX_ACCEL_MPS2:g} m/s^2 (is speed in m/s and time in s?)")
    if np.any(np.abs(g) > MAX_GRADE):
        i = int(np.flatnonzero(np.abs(g) > MAX_GRADE)[0])
        raise ConfigError(f"{source}: row {i + 2}: grade = {float(g[i])!r}; allowed: |grade| <= {MAX_GRADE} (rise over run)")
    return Cycle(name, t, v, g, description)


def _udds() -> Cycle:
    return _from_frame("udds", _read_data("udds"), "EPA Urban Dynamometer Driving Schedule (FTP-72)", "udds")


def _hwfet() -> Cycle:
    return _from_frame("hwfet", _read_data("hwfet"), "EPA Highway Fuel Economy Test", "hwfet")


def _ftp75() -> Cycle:
    udds = _udds()
    first = udds.time_s <= 505.0
    t = np.concatenate([udds.time_s, udds.time_s[-1] + udds.time_s[first][1:]])
    v = np.concatenate([udds.speed_mps, udds.speed_mps[first][1:]])
    return Cycle("ftp75", t, v, np.zeros_like(t), "FTP-75: UDDS, then its first 505 s again (hot soak skipped)")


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
    v60 = 60 * MPH
    t_up = v60 / 8.0
    points = [(0.0, 0.0), (1.0, 0.0), (1.0 + t_up, v60), (21.0 + t_up, v60), (21.0 + t_up + v60 / 3.0, 0.0),
              (26.0 + t_up + v60 / 3.0, 0.0)]
    time, speed = _segments(points)
    return Cycle("wot_0_60_0", time, speed, np.zeros_like(time),
                 "the paper's run: full accelerator 0-60 mph, 20 s hold at 60 mph, braking to rest")


BUILT_IN = {"udds": _udds, "hwfet": _hwfet, "ftp75": _ftp75, "stop_and_go": _stop_and_go, "wot_0_60_0": _wot_0_60_0}


def cycle_names() -> list[str]:
    return list(BUILT_IN)


def load_cycle(name_or_path: str | Path | Cycle) -> Cycle:
    """A built-in cycle by name, or a CSV / Parquet file (columns time_s, speed_mps[, grade])."""
    if isinstance(name_or_path, Cycle):
        return name_or_path
    text = str(name_or_path)
    if text in BUILT_IN:
        return BUILT_IN[text]()
    if text.startswith("synthetic:"):  # a random training cycle, fixed by its seed
        from .synthetic import synthetic_cycle

        seed = text.split(":", 1)[1]
        if not seed.isdigit():
            raise ConfigError(f"cycle {text!r}: the seed after 'synthetic:' must be a whole number >= 0, e.g. synthetic:7")
        return synthetic_cycle(np.random.default_rng(int(seed)), name=f"synthetic_{int(seed)}")
    path = Path(text)
    if path.suffix.lower() in (".csv", ".parquet", ".pq"):
        if not path.is_file():
            raise ConfigError(f"{text}: no such cycle file")
        try:
            frame = pd.read_parquet(path) if path.suffix.lower() != ".csv" else pd.read_csv(path)
        except ImportError as exc:
            raise ConfigError(f"{text}: reading Parquet needs pyarrow or fastparquet ({exc})") from None
        except (ValueError, OSError, pd.errors.ParserError) as exc:
            raise ConfigError(f"{text}: cannot be read as {path.suffix[1:].upper()}: {str(exc).splitlines()[0]}") from None
        return _from_frame(path.stem, frame, f"user cycle from {path.name}", text)
    close = difflib.get_close_matches(text, list(BUILT_IN), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ConfigError(f"unknown cycle {text!r}{hint} (built-in: {', '.join(BUILT_IN)}; synthetic:SEED; or a .csv/.parquet file)")
