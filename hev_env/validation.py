"""Model validation by the paper's method (Syed et al. 2006, Section III-B; docs/model.md §15).

For each signal: align the simulation with the measurement in time (a constant delay, found by
cross-correlating vehicle speed), form ``d = measured - simulated`` on the measured samples, and
report the mean and standard deviation of ``d``, the slope and offset of a least-squares line of
``d`` against the measured value (ideal: both zero), and the 90 % interval of ``d`` (its 5th and
95th percentiles).

Reading traces: CSV or Parquet with the column names of ``hev simulate``'s trace.csv, or any
names and units described by a mapping file (YAML)::

    columns:
      Time:        {signal: time_s, unit: s}
      VehSpd_kph:  {signal: speed_mps, unit: km/h}
      SOC_pct:     {signal: soc, unit: "%"}

Repairs, all reported: rows whose time is not finite are dropped; other NaN values are gaps,
left out of the statistics (never filled); the simulation is interpolated onto the measured
times, so different lengths and rates are fine. Refused with a message: time that goes
backwards, a missing column, a unit that cannot be converted, values implausible for the
signal's unit (a SOC of 60 "fraction", a speed of 300 m/s).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from .errors import ConfigError
from .table_files import read_table
from .yaml_files import read_yaml_file

if TYPE_CHECKING:
    from .cycles import Cycle

# signal: (unit of the trace, plausible range in that unit)
SIGNALS = {
    "speed_mps": ("m/s", (-10.0, 90.0)),
    "wheel_torque_nm": ("N m", (-2e4, 2e4)),
    "engine_speed_rpm": ("rpm", (-500.0, 1.2e4)),
    "engine_torque_nm": ("N m", (-500.0, 1000.0)),
    "generator_speed_rpm": ("rpm", (-3e4, 3e4)),
    "generator_torque_nm": ("N m", (-1000.0, 1000.0)),
    "motor_speed_rpm": ("rpm", (-3e4, 3e4)),
    "motor_torque_nm": ("N m", (-1000.0, 1000.0)),
    "battery_power_kw": ("kW", (-500.0, 500.0)),
    "battery_voltage_v": ("V", (0.0, 1500.0)),
    "battery_current_a": ("A", (-2000.0, 2000.0)),
    "soc": ("fraction", (-0.05, 1.05)),
    "battery_temp_c": ("degC", (-60.0, 120.0)),
}
DEFAULT_SIGNALS = tuple(SIGNALS)

# unit: (quantity, factor, offset) so that value_in_trace_unit = value * factor + offset
UNITS = {
    "s": ("time", 1.0, 0.0), "ms": ("time", 1e-3, 0.0), "min": ("time", 60.0, 0.0),
    "m/s": ("speed", 1.0, 0.0), "km/h": ("speed", 1 / 3.6, 0.0), "kph": ("speed", 1 / 3.6, 0.0),
    "mph": ("speed", 0.44704, 0.0),
    "N m": ("torque", 1.0, 0.0), "Nm": ("torque", 1.0, 0.0), "lbf ft": ("torque", 1.3558179483, 0.0),
    "rpm": ("rotation", 1.0, 0.0), "rad/s": ("rotation", 30.0 / np.pi, 0.0),
    "kW": ("power", 1.0, 0.0), "W": ("power", 1e-3, 0.0),
    "V": ("voltage", 1.0, 0.0), "A": ("current", 1.0, 0.0),
    "fraction": ("soc", 1.0, 0.0), "%": ("soc", 0.01, 0.0),
    "degC": ("temperature", 1.0, 0.0), "K": ("temperature", 1.0, -273.15), "degF": ("temperature", 5 / 9, -160 / 9),
}
QUANTITY = {"s": "time", "m/s": "speed", "N m": "torque", "rpm": "rotation", "kW": "power", "V": "voltage",
            "A": "current", "fraction": "soc", "degC": "temperature"}


@dataclass
class Trace:
    """A trace in the signal names and units of ``hev simulate`` (time in s, increasing)."""

    frame: pd.DataFrame
    source: str
    notes: list = field(default_factory=list)


def _read_mapping(path: str | Path) -> dict:
    raw = read_yaml_file(path, "mapping file")
    columns = raw.get("columns") if isinstance(raw, dict) else None
    if not isinstance(columns, dict):
        raise ConfigError(f"{path}: expected a 'columns:' mapping of file column -> {{signal: ..., unit: ...}}")
    for column, spec in columns.items():
        if not isinstance(spec, dict) or "signal" not in spec:
            raise ConfigError(f"{path}: columns.{column} needs a 'signal' (one of time_s, {', '.join(SIGNALS)})")
        extra = set(spec) - {"signal", "unit"}
        if extra:
            raise ConfigError(f"{path}: columns.{column}.{sorted(map(str, extra))[0]} is not a known key; allowed: signal, unit")
        signal, unit = spec["signal"], spec.get("unit")
        if not isinstance(signal, str) or (signal != "time_s" and signal not in SIGNALS):
            raise ConfigError(f"{path}: columns.{column}.signal = {str(signal)[:40]!r} is not known; allowed: time_s, "
                              f"{', '.join(SIGNALS)}")
        if unit is not None and (not isinstance(unit, str) or unit not in UNITS):
            raise ConfigError(f"{path}: columns.{column}.unit = {str(unit)[:40]!r} is not known; allowed: {', '.join(UNITS)}")
    return columns


def load_trace(path: str | Path | pd.DataFrame, mapping: str | Path | dict | None = None, source: str | None = None) -> Trace:
    """Read a measured or simulated trace, converted to the trace's names and units."""
    columns = _read_mapping(mapping) if isinstance(mapping, (str, Path)) else (mapping or {})
    notes = []
    if isinstance(path, pd.DataFrame):
        raw, source = path, source or "trace"
        lines = np.arange(raw.shape[0]) + 2
    else:
        time_column = next((c for c, spec in columns.items() if spec["signal"] == "time_s"), "time_s")
        wanted = list(columns) if columns else ["time_s", *SIGNALS]
        table = read_table(Path(path), "trace", time_column=str(time_column), min_rows=3, columns=wanted)
        raw, source, notes, lines = table.frame, str(path), list(table.notes), table.lines
    frame = pd.DataFrame(index=raw.index)
    if columns:
        for column, spec in columns.items():
            if column not in raw.columns:
                raise ConfigError(f"{source}: the mapping names column {column!r}, which the file does not have; "
                                  f"it has {', '.join(map(str, raw.columns))}")
            signal = spec["signal"]
            target_unit = "s" if signal == "time_s" else SIGNALS[signal][0]
            unit = spec.get("unit", target_unit)
            quantity, factor, offset = UNITS[unit]
            if quantity != QUANTITY[target_unit]:
                raise ConfigError(f"{source}: column {column!r} in {unit!r} cannot be {signal} (a {QUANTITY[target_unit]} "
                                  f"in {target_unit})")
            frame[signal] = pd.to_numeric(raw[column], errors="coerce") * factor + offset
    else:
        for column in raw.columns:
            if column == "time_s" or column in SIGNALS:
                frame[column] = pd.to_numeric(raw[column], errors="coerce")
    if "time_s" not in frame:
        raise ConfigError(f"{source}: no time column: name it time_s, or map one in a mapping file (columns: {{your_name: "
                          f"{{signal: time_s, unit: s}}}})")
    bad_time = ~np.isfinite(frame["time_s"].to_numpy())
    if bad_time.any():
        notes.append(f"{int(bad_time.sum())} rows without a finite time dropped")
        frame, lines = frame[~bad_time], lines[~bad_time]
    t = frame["time_s"].to_numpy()
    if t.size < 3:
        raise ConfigError(f"{source}: {t.size} rows with a finite time; a trace needs at least 3")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise ConfigError(f"{source}: time_s does not increase at line {lines[i]} ({float(t[i - 1])!r} then "
                          f"{float(t[i])!r}); sort the file or remove repeated samples")
    for signal in frame.columns:
        if signal == "time_s":
            continue
        values = frame[signal].to_numpy()
        lo, hi = SIGNALS[signal][1]
        finite = values[np.isfinite(values)]
        if finite.size and (finite.min() < lo or finite.max() > hi):
            unit = SIGNALS[signal][0]
            hint = " (is it in %? map it with unit: \"%\")" if signal == "soc" else ""
            raise ConfigError(f"{source}: {signal} spans {finite.min():.4g} .. {finite.max():.4g}, implausible in {unit} "
                              f"(expected within {lo:g} .. {hi:g}){hint}; give its unit in a mapping file")
        gaps = int((~np.isfinite(values)).sum())
        if gaps:
            notes.append(f"{signal}: {gaps} missing samples left out")
    return Trace(frame.reset_index(drop=True), source, notes)


def estimate_delay(measured: Trace, simulated: Trace, signal: str = "speed_mps", max_delay_s: float = 10.0,
                   rate_hz: float = 10.0) -> float:
    """Constant delay [s] of the measurement behind the simulation, by cross-correlation.

    Both signals are put on a ``rate_hz`` grid over their common time span; for each lag within
    ``max_delay_s`` the correlation coefficient over the overlapping part is computed, and the
    best lag is refined by a parabola through its neighbours. Positive: the measured signal lags
    the simulated one.
    """
    if signal not in measured.frame or signal not in simulated.frame:
        return 0.0
    tm, ts = measured.frame["time_s"].to_numpy(), simulated.frame["time_s"].to_numpy()
    start, end = max(tm[0], ts[0]), min(tm[-1], ts[-1])
    if end - start < 4 * max_delay_s:
        max_delay_s = max((end - start) / 4, 0.0)
    if max_delay_s <= 0:
        return 0.0
    grid = np.arange(start, end, 1.0 / rate_hz)
    m = _interp_finite(tm, measured.frame[signal].to_numpy(), grid)
    s = _interp_finite(ts, simulated.frame[signal].to_numpy(), grid)
    max_lag = int(round(max_delay_s * rate_hz))
    lags = np.arange(-max_lag, max_lag + 1)
    scores = np.array([_pearson(m[lag:], s[: s.size - lag]) if lag >= 0 else _pearson(m[: m.size + lag], s[-lag:])
                       for lag in lags])  # over the overlap only, so the edges do not bias the peak
    k = int(np.argmax(scores))
    shift = float(lags[k])
    if 0 < k < scores.size - 1:  # parabolic refinement of the peak
        y0, y1, y2 = scores[k - 1], scores[k], scores[k + 1]
        denom = y0 - 2 * y1 + y2
        if denom != 0:
            shift += 0.5 * (y0 - y2) / denom
    return shift / rate_hz


def _pearson(a: np.ndarray, b: np.ndarray) -> float:
    a = a - a.mean()
    b = b - b.mean()
    denom = np.sqrt((a @ a) * (b @ b))
    return float(a @ b / denom) if denom > 0 else -1.0


def _interp_finite(t, y, grid):
    ok = np.isfinite(y)
    return np.interp(grid, t[ok], y[ok]) if ok.sum() >= 2 else np.zeros_like(grid)


def statistics(d: np.ndarray, measured: np.ndarray) -> dict:
    """The paper's Table II quantities for the differences ``d`` at the measured values."""
    n = d.size
    if n < 3:
        return {"mean": float("nan"), "std": float("nan"), "slope": float("nan"), "offset": float("nan"),
                "ci90_low": float("nan"), "ci90_high": float("nan"), "n": int(n)}
    spread = measured - measured.mean()
    denom = float(spread @ spread)
    slope = float(spread @ (d - d.mean()) / denom) if denom > 0 else 0.0
    return {"mean": float(d.mean()), "std": float(d.std(ddof=1)), "slope": slope,
            "offset": float(d.mean() - slope * measured.mean()),
            "ci90_low": float(np.percentile(d, 5)), "ci90_high": float(np.percentile(d, 95)), "n": int(n)}


@dataclass
class ValidationReport:
    delay_s: float
    rows: list
    notes: list
    aligned: dict  # signal -> (time, measured, simulated) on the measured samples, for the figures

    def markdown(self) -> str:
        lines = [f"delay removed: {self.delay_s:+.2f} s (measured behind simulated)", "",
                 "| signal | unit | mean | std | slope | offset | 90 % interval | n |", "|---|---|---|---|---|---|---|---|"]
        for r in self.rows:
            lines.append(f"| {r['signal']} | {r['unit']} | {r['mean']:.4g} | {r['std']:.4g} | {r['slope']:.4g} | "
                         f"{r['offset']:.4g} | {r['ci90_low']:.4g} .. {r['ci90_high']:.4g} | {r['n']} |")
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


def validate(measured: Trace, simulated: Trace, signals=None, max_delay_s: float = 10.0) -> ValidationReport:
    """Table II statistics of ``measured - simulated`` for each signal both traces carry."""
    signals = list(signals) if signals else [s for s in DEFAULT_SIGNALS if s in measured.frame and s in simulated.frame]
    for s in signals:
        if s not in SIGNALS:
            raise ConfigError(f"unknown signal {s!r}; allowed: {', '.join(SIGNALS)}")
        for trace in (measured, simulated):
            if s not in trace.frame:
                raise ConfigError(f"{trace.source}: has no {s} column; it has {', '.join(c for c in trace.frame if c != 'time_s')}")
    if not signals:
        raise ConfigError(f"no signal in both {measured.source} and {simulated.source}; signals: {', '.join(SIGNALS)}")
    delay = estimate_delay(measured, simulated, max_delay_s=max_delay_s)
    tm = measured.frame["time_s"].to_numpy()
    ts = simulated.frame["time_s"].to_numpy() + delay  # the simulation shifted onto the measurement
    inside = (tm >= ts[0]) & (tm <= ts[-1])
    notes = list(measured.notes) + list(simulated.notes)
    if (~inside).any():
        notes.append(f"{int((~inside).sum())} measured samples outside the simulated time span left out")
    rows, aligned = [], {}
    for s in signals:
        m = measured.frame[s].to_numpy()
        sim_values = simulated.frame[s].to_numpy()
        ok_sim = np.isfinite(sim_values)
        sim_on_m = np.interp(tm, ts[ok_sim], sim_values[ok_sim]) if ok_sim.sum() >= 2 else np.full_like(tm, np.nan)
        keep = inside & np.isfinite(m) & np.isfinite(sim_on_m)
        stats = statistics(m[keep] - sim_on_m[keep], m[keep])
        rows.append({"signal": s, "unit": SIGNALS[s][0], **stats, "delay_s": delay})
        aligned[s] = (tm[keep], m[keep], sim_on_m[keep])
    return ValidationReport(delay, rows, notes, aligned)


def cycle_from_trace(measured: Trace) -> "Cycle":
    """The measured speed as a cycle for the driver to follow (time from 0, gaps interpolated,
    negative speeds held at 0)."""
    from .cycles import Cycle

    frame = measured.frame
    if "speed_mps" not in frame:
        raise ConfigError(f"{measured.source}: no speed_mps to drive; give a cycle or a simulated trace")
    t = frame["time_s"].to_numpy() - frame["time_s"].iloc[0]
    v = frame["speed_mps"].to_numpy()
    ok = np.isfinite(v)
    if ok.sum() < 2:
        raise ConfigError(f"{measured.source}: speed_mps has fewer than 2 finite samples to drive")
    return Cycle("measured", t, np.clip(np.interp(t, t[ok], v[ok]), 0.0, None), np.zeros_like(t),
                 f"the measured speed of {measured.source}")


def simulate_measured(measured: Trace, vehicle, cycle=None, controller="rule", control_dt_s: float = 0.1) -> Trace:
    """A simulation to validate ``measured`` against: ``vehicle`` driven by ``controller`` over
    ``cycle``, or by default over the measured speed itself (on the measurement's clock)."""
    from .simulation import simulate

    drive_cycle = cycle_from_trace(measured) if cycle is None else cycle
    result = simulate(vehicle, drive_cycle, controller, control_dt_s=control_dt_s)
    sim = result.trace.copy()
    if cycle is None:
        sim["time_s"] += measured.frame["time_s"].iloc[0]
    return load_trace(sim, source=f"simulation of {result.vehicle.name} on {result.cycle.name}")


def plot_signal(signal: str, unit: str, t, measured, simulated, row: dict, path: str | Path) -> None:
    """Simulated and measured against time; d against the measured value with its fitted line; the
    row's statistics in the title (``plotting.figure_of_signal``)."""
    from .plotting import figure_of_signal

    figure_of_signal(signal, unit, t, measured, simulated, row).savefig(path, dpi=100, format="png")
