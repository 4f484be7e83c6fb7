"""The figures carry the panels, labels and statistics they claim (structure, not pixels)."""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from hev_env import simulate
from hev_env.plotting import (MODE_COLOURS, QUANTITIES, figure_of_run, figure_of_signal, fit_text, label,
                              rgb_array_of_run)
from hev_env.validation import SIGNALS, load_trace, plot_signal, validate

RUN_YLABELS = ["vehicle speed (m/s)", "SOC (fraction)", "battery power (kW)", "speed (rpm)", "torque (N m)",
               "cumulative fuel (g)"]


@pytest.fixture(scope="module")
def trace():
    return simulate("escape_hybrid_2005", "stop_and_go", "rule").trace


def drawn(fig):
    FigureCanvasAgg(fig).draw()
    return fig


def offset_texts(fig):
    return [axis.get_offset_text().get_text() for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)]


def test_run_figure_has_the_panels_on_one_time_axis(trace):
    fig = drawn(figure_of_run(trace, "escape, stop_and_go, rule"))
    axes = fig.axes
    assert [ax.get_ylabel() for ax in axes] == RUN_YLABELS  # no twin axes, no mph
    assert [ax.get_xlabel() for ax in axes] == [""] * 5 + ["time (s)"]
    assert all(ax.get_shared_x_axes().joined(axes[0], ax) for ax in axes)
    speed_lines = {line.get_label() for line in axes[0].get_lines()}
    assert speed_lines == {"target", "actual"}
    assert {line.get_label() for line in axes[3].get_lines()} >= {"engine", "MG1", "MG2"}
    assert {line.get_label() for line in axes[4].get_lines()} >= {"engine", "MG1", "MG2"}
    fuel = axes[5].get_lines()[0].get_ydata()
    assert fuel[-1] == pytest.approx(trace["fuel_g_step"].sum()) and np.all(np.diff(fuel) >= 0)
    # the modes are shaded in every panel and named in a figure legend
    assert all(len(ax.collections) >= trace["mode"].nunique() for ax in axes)
    (modes,) = fig.legends
    assert [t.get_text() for t in modes.get_texts()] == [m.replace("_", " ") for m in MODE_COLOURS]
    assert all(text == "" for text in offset_texts(fig))
    assert fig._suptitle.get_text() == "escape, stop_and_go, rule"


def test_run_legends_are_outside_the_data(trace):
    fig = drawn(figure_of_run(trace, "t"))
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        assert legend is not None
        assert legend.get_window_extent(renderer).x0 >= ax.get_window_extent(renderer).x1
    box = fig.legends[0].get_window_extent(renderer)
    assert all(box.y1 <= ax.get_window_extent(renderer).y0 for ax in fig.axes)  # below the time axis


def test_run_figure_of_a_short_or_empty_trace(trace):
    assert rgb_array_of_run(trace.iloc[:3], "t").shape[2] == 3
    assert rgb_array_of_run(trace.iloc[:0], "t").dtype == np.uint8


def test_labels_name_every_validated_signal_with_its_unit():
    assert set(SIGNALS) <= set(QUANTITIES)
    assert label("speed_mps") == "vehicle speed (m/s)"
    assert label("battery_temp_c", "degC") == "battery temperature (°C)"
    assert label("engine_torque_nm", "N m") == "engine torque (N m)"
    assert label("some_column", "V") == "some column (V)"


def test_fit_text_writes_the_sign_once():
    assert fit_text(0.0291, -0.0026) == "d = 0.0291 x - 0.0026"
    assert fit_text(-0.0291, 0.0026) == "d = -0.0291 x + 0.0026"
    assert fit_text(0.0, 0.0) == "d = 0 x + 0"


def validation_of(trace, signal, scale, offset):
    measured = trace[["time_s", signal]].copy()
    measured[signal] = measured[signal] * scale + offset
    report = validate(load_trace(measured), load_trace(trace), [signal])
    t, m, s = report.aligned[signal]
    return report.rows[0], t, m, s


def test_validation_figure_labels_fit_and_statistics(trace):
    row, t, m, s = validation_of(trace, "speed_mps", 1.03, -0.08)
    fig = drawn(figure_of_signal("speed_mps", row["unit"], t, m, s, row))
    left, right = fig.axes
    assert left.get_ylabel() == "vehicle speed (m/s)" and left.get_xlabel() == "time (s)"
    assert right.get_xlabel() == "measured vehicle speed (m/s)"
    assert right.get_ylabel() == "d = measured - simulated (m/s)"
    fit = [t.get_text() for t in right.get_legend().get_texts()][-1]
    assert fit == fit_text(row["slope"], row["offset"]) and " - " in fit and "+ -" not in fit
    title = fig._suptitle.get_text()
    for key in ("mean", "std", "slope", "offset"):  # the row's numbers, as validate computed them
        assert f"{key} {row[key]:.4g}" in title
    assert f"90 % interval {row['ci90_low']:.4g} .. {row['ci90_high']:.4g} m/s" in title
    assert f"n = {row['n']}" in title
    renderer = fig.canvas.get_renderer()
    for ax in (left, right):
        assert ax.get_legend().get_window_extent(renderer).y0 >= ax.get_window_extent(renderer).y1


def test_validation_figure_has_no_offset_notation(trace):
    """Values 0.01 +- 1e-6 would otherwise be ticked as ``1e-6+1e-2``."""
    t = trace["time_s"].to_numpy()
    m = 0.01 + 1e-6 * np.sin(t)
    s = m - 1e-7 * np.cos(t)
    row = {"mean": 1e-7, "std": 1e-7, "slope": 0.01, "offset": 0.0, "ci90_low": 0.0, "ci90_high": 2e-7,
           "n": t.size, "delay_s": 0.0}
    fig = drawn(figure_of_signal("soc", "fraction", t, m, s, row))
    assert all(text == "" for text in offset_texts(fig))


def test_validation_figure_with_undefined_statistics(trace, tmp_path):
    row = {"mean": float("nan"), "std": float("nan"), "slope": float("nan"), "offset": float("nan"),
           "ci90_low": float("nan"), "ci90_high": float("nan"), "n": 2, "delay_s": 0.0}
    fig = drawn(figure_of_signal("soc", "fraction", np.array([0.0, 1.0]), np.array([0.5, 0.5]),
                                 np.array([0.5, 0.5]), row))
    assert "not defined" in fig._suptitle.get_text()
    plot_signal("soc", "fraction", np.array([0.0, 1.0]), np.array([0.5, 0.5]), np.array([0.5, 0.5]), row,
                tmp_path / "soc.png")
    assert (tmp_path / "soc.png").read_bytes()[:4] == b"\x89PNG"
