"""Figures of a run in the style of Syed et al. (2006), Fig. 12: speeds above, torques below, with the
operating modes shaded."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

MODE_COLOURS = {"ev": "#cfe8cf", "positive_split": "#cfe0f5", "negative_split": "#f6e0c8",
                "parallel": "#e6d3f0", "regen": "#f5d0d0"}


def _shade_modes(ax, time, modes):
    """Shade each run of one operating mode across the axes."""
    modes = np.asarray(modes)
    if modes.size == 0:
        return
    edges = np.flatnonzero(modes[1:] != modes[:-1]) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [modes.size]])
    half = 0.5 * (time[1] - time[0]) if time.size > 1 else 0.5
    for s, e in zip(starts, ends):
        ax.axvspan(time[s] - half, time[e - 1] + half, color=MODE_COLOURS.get(modes[s], "#eeeeee"), lw=0, zorder=0)


def figure_of_run(trace: pd.DataFrame, title: str):
    """A matplotlib Figure (not attached to any GUI) of a trace in the style of Fig. 12."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    t = trace["time_s"].to_numpy()
    fig = Figure(figsize=(11, 7), constrained_layout=True)
    top, bottom = fig.subplots(2, 1, sharex=True)
    for ax in (top, bottom):
        _shade_modes(ax, t, trace["mode"])
    top.plot(t, trace["engine_speed_rpm"], label="engine speed", color="C3")
    top.plot(t, trace["generator_speed_rpm"], label="MG1 speed", color="C0")
    top.set_ylabel("speed (rpm)")
    vehicle = top.twinx()
    vehicle.plot(t, trace["speed_mps"] * 2.23694, label="vehicle speed", color="k", lw=1.5)
    vehicle.plot(t, trace["target_speed_mps"] * 2.23694, label="target", color="k", lw=0.8, ls="--")
    vehicle.set_ylabel("vehicle speed (mph)")
    lines = top.get_lines() + vehicle.get_lines()
    top.legend(lines, [l.get_label() for l in lines], loc="upper left", fontsize=8, ncol=4)
    bottom.plot(t, trace["engine_torque_nm"], label="engine torque", color="C3")
    bottom.plot(t, trace["generator_torque_nm"], label="MG1 torque", color="C0")
    bottom.plot(t, trace["motor_torque_nm"], label="MG2 torque", color="C2")
    bottom.set_ylabel("torque (N m)")
    bottom.set_xlabel("time (s)")
    handles, labels = bottom.get_legend_handles_labels()
    handles += [Patch(color=c, label=m.replace("_", " ")) for m, c in MODE_COLOURS.items()]
    bottom.legend(handles=handles, loc="upper left", fontsize=8, ncol=4)
    top.set_title(title)
    return fig


def plot_run(trace: pd.DataFrame, title: str, path: str | Path) -> None:
    """Write the Fig. 12-style figure of a trace to a PNG file."""
    figure_of_run(trace, title).savefig(path, dpi=110, format="png")


def rgb_array_of_run(trace: pd.DataFrame, title: str, dpi: int = 80) -> np.ndarray:
    """The figure as an (H, W, 3) uint8 array, for Gymnasium's ``rgb_array`` render mode."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = figure_of_run(trace, title)
    fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
