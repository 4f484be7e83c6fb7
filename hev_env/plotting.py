"""Figures of a run and of a validation, drawn with matplotlib's object API (a ``Figure`` not
attached to any GUI or pyplot state).

``figure_of_run``: one panel per signal the run is about, on a shared time axis in s, with the
operating modes shaded (after Syed et al. 2006, Fig. 12): vehicle speed (target and actual, m/s),
SOC, battery power (kW), the speeds (rpm) and torques (N m) of the engine, MG1 and MG2, and the
cumulative fuel (g). ``figure_of_signal``: a validation figure (measured and simulated against
time; ``d = measured - simulated`` against the measured value with its least-squares line), its
title carrying the paper's Table II statistics as ``validation.statistics`` computed them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

MODE_COLOURS = {"ev": "#cfe8cf", "positive_split": "#cfe0f5", "negative_split": "#f6e0c8",
                "parallel": "#e6d3f0", "regen": "#f5d0d0"}

# trace column: (what it is, unit as printed); the units are the trace's (validation.SIGNALS)
QUANTITIES = {
    "time_s": ("time", "s"),
    "speed_mps": ("vehicle speed", "m/s"),
    "target_speed_mps": ("target speed", "m/s"),
    "accel_mps2": ("acceleration", "m/s²"),
    "distance_m": ("distance", "m"),
    "wheel_torque_nm": ("wheel torque", "N m"),
    "wheel_torque_demand_nm": ("wheel torque demand", "N m"),
    "engine_speed_rpm": ("engine speed", "rpm"),
    "engine_torque_nm": ("engine torque", "N m"),
    "generator_speed_rpm": ("MG1 (generator) speed", "rpm"),
    "generator_torque_nm": ("MG1 (generator) torque", "N m"),
    "motor_speed_rpm": ("MG2 (motor) speed", "rpm"),
    "motor_torque_nm": ("MG2 (motor) torque", "N m"),
    "battery_power_kw": ("battery power, + discharging", "kW"),
    "battery_voltage_v": ("battery voltage", "V"),
    "battery_current_a": ("battery current, + discharging", "A"),
    "soc": ("SOC", "fraction"),
    "battery_temp_c": ("battery temperature", "°C"),
    "engine_temp_c": ("engine temperature", "°C"),
    "fuel_rate_gps": ("fuel rate", "g/s"),
    "fuel_g": ("cumulative fuel", "g"),
}
UNIT_TEXT = {"degC": "°C"}  # a unit as validation.SIGNALS spells it -> as printed


def quantity(column: str) -> str:
    """What a trace column is, in words: ``speed_mps`` -> ``vehicle speed``."""
    return QUANTITIES.get(column, (column.replace("_", " "), ""))[0]


def label(column: str, unit: str | None = None) -> str:
    """An axis label with its unit: ``speed_mps`` -> ``vehicle speed (m/s)``."""
    unit = QUANTITIES.get(column, ("", ""))[1] if unit is None else UNIT_TEXT.get(unit, unit)
    return f"{quantity(column)} ({unit})" if unit else quantity(column)


def fit_text(slope: float, offset: float) -> str:
    """The fitted line as ``d = 0.0291 x - 0.0026`` (x the measured value)."""
    sign = "-" if offset < 0 else "+"
    return f"d = {slope:.3g} x {sign} {abs(offset):.3g}"


def statistics_text(row: dict, unit: str) -> str:
    """A row of ``validation.validate`` in the paper's Table II form (its numbers, not recomputed)."""
    if not all(math.isfinite(row[k]) for k in ("mean", "std", "slope", "offset", "ci90_low", "ci90_high")):
        return f"statistics not defined: n = {row['n']} (fewer than 3 samples)"
    u = UNIT_TEXT.get(unit, unit)
    return (f"mean {row['mean']:.4g} {u},  std {row['std']:.4g} {u},  slope {row['slope']:.4g},  "
            f"offset {row['offset']:.4g} {u},  90 % interval {row['ci90_low']:.4g} .. {row['ci90_high']:.4g} {u}"
            f"  (n = {row['n']})")


def _plain_ticks(*axes) -> None:
    """Tick labels as plain numbers: no offset (``1e-6+1e-2``) above the axis."""
    from matplotlib.ticker import ScalarFormatter

    for ax in axes:
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(ScalarFormatter(useOffset=False))


def _legend_outside(ax, **kwargs):
    """A legend to the right of the axes, off the data."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8, **kwargs)


def _shade_modes(ax, time, modes):
    """Shade each run of one operating mode across the axes (one collection per mode)."""
    modes = np.asarray(modes)
    if modes.size == 0:
        return
    edges = np.flatnonzero(modes[1:] != modes[:-1]) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [modes.size]])
    half = 0.5 * (time[1] - time[0]) if time.size > 1 else 0.5
    for mode in dict.fromkeys(modes[starts]):
        runs = starts[modes[starts] == mode], ends[modes[starts] == mode]
        spans = [(time[s] - half, time[e - 1] - time[s] + 2 * half) for s, e in zip(*runs)]
        ax.broken_barh(spans, (0, 1), transform=ax.get_xaxis_transform(),
                       color=MODE_COLOURS.get(mode, "#eeeeee"), lw=0, zorder=0)


def figure_of_run(trace: pd.DataFrame, title: str):
    """A matplotlib Figure (not attached to any GUI) of a trace: vehicle speed, SOC, battery power,
    machine speeds and torques, cumulative fuel, on one time axis with the operating modes shaded."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    t = trace["time_s"].to_numpy()
    fig = Figure(figsize=(12, 13), constrained_layout=True)
    axes = fig.subplots(6, 1, sharex=True, gridspec_kw={"height_ratios": [1.3, 0.8, 1.0, 1.1, 1.1, 0.8]})
    speed, soc, battery, rotation, torque, fuel = axes
    for ax in axes:
        _shade_modes(ax, t, trace["mode"])
        ax.grid(True, lw=0.4, alpha=0.5)

    speed.plot(t, trace["target_speed_mps"], label="target", color="0.55", lw=3.0, alpha=0.7)
    speed.plot(t, trace["speed_mps"], label="actual", color="k", lw=1.0)
    speed.set_ylabel(label("speed_mps"))

    soc.plot(t, trace["soc"], color="C4", lw=1.3, label="SOC")
    soc.set_ylabel(label("soc"))

    battery.axhline(0.0, color="0.4", lw=0.6)
    battery.plot(t, trace["battery_power_kw"], color="C1", lw=1.0, label="+ discharging\n- charging")
    battery.set_ylabel("battery power (kW)")

    for column, name, colour in (("engine", "engine", "C3"), ("generator", "MG1", "C0"), ("motor", "MG2", "C2")):
        rotation.plot(t, trace[f"{column}_speed_rpm"], color=colour, lw=1.0, label=name)
        torque.plot(t, trace[f"{column}_torque_nm"], color=colour, lw=1.0, label=name)
    rotation.set_ylabel("speed (rpm)")
    torque.set_ylabel("torque (N m)")

    fuel.plot(t, np.cumsum(trace["fuel_g_step"].to_numpy()), color="C5", lw=1.3, label="fuel burnt")
    fuel.set_ylabel(label("fuel_g"))
    fuel.set_ylim(bottom=0.0)
    fuel.set_xlabel(label("time_s"))
    if t.size:
        half = 0.5 * (t[1] - t[0]) if t.size > 1 else 0.5
        fuel.set_xlim(t[0] - half, t[-1] + half)  # the shaded span

    for ax in axes:
        _legend_outside(ax)
        ax.yaxis.set_label_coords(-0.055, 0.5)  # the y labels in one column, whatever the tick widths
    _plain_ticks(*axes)
    modes = [Patch(color=c, label=m.replace("_", " ")) for m, c in MODE_COLOURS.items()]
    fig.legend(handles=modes, loc="outside lower center", ncol=len(modes), fontsize=9, title="operating mode",
               title_fontsize=9, frameon=False)
    fig.suptitle(title)
    return fig


def plot_run(trace: pd.DataFrame, title: str, path: str | Path) -> None:
    """Write the figure of a trace (``figure_of_run``) to a PNG file."""
    figure_of_run(trace, title).savefig(path, dpi=110, format="png")


def rgb_array_of_run(trace: pd.DataFrame, title: str, dpi: int = 80) -> np.ndarray:
    """The figure as an (H, W, 3) uint8 array, for Gymnasium's ``rgb_array`` render mode."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = figure_of_run(trace, title)
    fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


def figure_of_signal(signal: str, unit: str, t, measured, simulated, row: dict):
    """A validation figure: measured and simulated against time, and ``d = measured - simulated``
    against the measured value with the least-squares line of ``row`` (``validation.validate``),
    the title carrying the row's statistics."""
    from matplotlib.figure import Figure

    t, measured, simulated = (np.asarray(a, dtype=float) for a in (t, measured, simulated))
    u = UNIT_TEXT.get(unit, unit)
    fig = Figure(figsize=(12, 4.8), constrained_layout=True)
    left, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": [2, 1]})
    left.plot(t, measured, label="measured", lw=1.8, color="k")
    left.plot(t, simulated, label="simulated", lw=0.9, color="C1")
    left.set_xlabel(label("time_s"))
    left.set_ylabel(label(signal, unit))
    left.legend(loc="lower left", bbox_to_anchor=(0.0, 1.01), ncol=2, fontsize=8, frameon=False, borderaxespad=0.0)
    d = measured - simulated
    if d.size and d.min() <= 0.0 <= d.max():  # the ideal d = 0, when it does not squash the data
        right.axhline(0.0, color="0.4", lw=0.6)
    right.plot(measured, d, ".", ms=2, alpha=0.5, color="C0", label="samples")
    if np.isfinite(row["slope"]) and measured.size:
        xs = np.array([measured.min(), measured.max()])
        right.plot(xs, row["slope"] * xs + row["offset"], "r-", lw=1.5, label=fit_text(row["slope"], row["offset"]))
    right.legend(loc="lower left", bbox_to_anchor=(0.0, 1.01), ncol=2, fontsize=8, frameon=False, borderaxespad=0.0)
    right.set_xlabel(f"measured {quantity(signal)} ({u})")
    right.set_ylabel(f"d = measured - simulated ({u})")
    for ax in (left, right):
        ax.grid(True, lw=0.4, alpha=0.5)
    _plain_ticks(left, right)
    delay = row.get("delay_s")
    delay_text = f", simulation shifted by {delay:+.2f} s" if delay is not None and math.isfinite(delay) else ""
    fig.suptitle(f"{quantity(signal)}: d = measured - simulated{delay_text}\n{statistics_text(row, unit)}", fontsize=10)
    return fig
