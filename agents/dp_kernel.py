"""The dynamic programme's arithmetic, compiled: the stage of every control from one state, and
the backward recursion of the cost-to-go over (step, SOC, engine state: off, split, parallel).

A stage from SOC ``s`` and an engine state: the control's battery terminal power, held to the
charge limit at ``s`` (regeneration beyond it goes to the friction brakes, a running engine's
surplus is cut by the battery's protection) and feasible within the discharge limit; the
battery's current from that power by the closed-form root at ``s``'s OCV and resistance (no RC
branch, the reference temperature); a charging current stores only the coulombic share of its
charge; the SOC and fuel corrections of the transition class are added (``dp_stages``), the SOC
held below the one where the charge limit reaches zero (the plant's protection stops charge
there, whatever a correction measured elsewhere says); the next state's cost-to-go is
interpolated linearly on the uniform SOC grid. The battery's tables are read off the grid by the
same linear interpolation, so that a stage from a grid point in the recursion and from the same
SOC in the policy are one computation.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import prange

from hev_env.plant._jit import jit, jit_parallel

# The recursion's SOC points are independent within a step: the cores share them
# (hev_env.plant._jit.jit_parallel says which threading layer runs them).


class Tables(NamedTuple):
    """Everything a stage needs, per step ``k`` x control ``u``, per grid SOC, and scalars."""

    fuel_kg: np.ndarray  # (n, U) the model's fuel of the step
    battery_power_w: np.ndarray  # (n, U) terminal power, + discharging
    feasible: np.ndarray  # (n, U) within the engine and machine limits (and the warm-up)
    fuel_corr_kg: np.ndarray  # (n, 9) per transition class (dp_stages.CLASS_NAMES)
    soc_corr: np.ndarray  # (n, 9)
    state_after: np.ndarray  # (U,) the engine state the control leaves: 0 off, 1 split, 2 parallel
    soc_grid: np.ndarray  # (S,) uniform
    ocv_v: np.ndarray  # (S,)
    r_discharge_ohm: np.ndarray
    r_charge_ohm: np.ndarray
    discharge_limit_w: np.ndarray
    charge_limit_w: np.ndarray
    capacity_ah: float
    coulombic_efficiency: float
    dt_s: float
    full_soc: float  # the battery takes no charge at or above it (inf: not on the grid)


@jit
def _grid_point(t, soc):
    """(i, w): ``soc`` lies between grid points i and i + 1, a share w of the way (held at the ends)."""
    n = t.soc_grid.size
    x = (soc - t.soc_grid[0]) * (n - 1) / (t.soc_grid[n - 1] - t.soc_grid[0])
    i = min(max(int(np.floor(x)), 0), n - 2)
    return i, min(max(x - i, 0.0), 1.0)


@jit
def _on_grid(t, values, soc):
    """``values`` (on the uniform SOC grid) at ``soc``, linearly."""
    i, w = _grid_point(t, soc)
    return values[i] * (1.0 - w) + values[i + 1] * w


@jit
def stage_totals(t, next_cost, k, soc, fuel_out, next_out, total_out, ok_out):
    """For every control ``u`` from ``soc`` at step ``k``, from each engine state (row 0: off,
    1: running in power-split mode, 2: in parallel mode): the fuel [kg] into ``fuel_out``, the
    next SOC into ``next_out`` and fuel plus the cost-to-go ``next_cost`` (S, 3) into
    ``total_out`` (inf: infeasible or off the grid); ``ok_out[u]``: within the limits."""
    x0, x1 = t.soc_grid[0], t.soc_grid[t.soc_grid.size - 1]
    ocv = _on_grid(t, t.ocv_v, soc)
    r_dis, r_chg = _on_grid(t, t.r_discharge_ohm, soc), _on_grid(t, t.r_charge_ohm, soc)
    lim_d, lim_c = _on_grid(t, t.discharge_limit_w, soc), _on_grid(t, t.charge_limit_w, soc)
    per_coulomb = t.dt_s / (3600.0 * t.capacity_ah)
    for u in range(t.state_after.size):
        after = t.state_after[u]
        # beyond the charge limit, regeneration goes to the friction brakes and a running engine
        # is cut back by the battery's protection (its fuel here is the request's: an upper bound)
        pb = max(t.battery_power_w[k, u], -lim_c)
        ok = t.feasible[k, u] and pb <= lim_d
        ok_out[u] = ok
        r = r_dis if pb > 0.0 else r_chg
        current = 2.0 * pb / (ocv + np.sqrt(max(ocv * ocv - 4.0 * r * pb, 0.0)))
        stored = current if current >= 0.0 else t.coulombic_efficiency * current
        base = soc - stored * per_coulomb
        for e in range(3):
            c = 3 * e + after  # the transition class (dp_stages.CLASS_NAMES)
            fuel = t.fuel_kg[k, u] + t.fuel_corr_kg[k, c]
            # a replay's correction never carries the SOC past where the protection stops charge
            s_next = min(base + t.soc_corr[k, c], max(soc, t.full_soc))
            fuel_out[e, u] = fuel
            next_out[e, u] = s_next
            if ok and x0 <= s_next <= x1:
                i, w = _grid_point(t, s_next)
                total_out[e, u] = fuel + next_cost[i, after] * (1.0 - w) + next_cost[i + 1, after] * w
            else:
                total_out[e, u] = np.inf


@jit_parallel
def backward_kernel(t, cost_to_go, fuel, nxt, total, ok):
    """Fill ``cost_to_go[k]`` for k = n-1 .. 0 from ``cost_to_go[n]`` (the terminal cost), the
    grid's SOC points of a step in parallel threads; ``fuel``, ``nxt``, ``total``: (S, 3, U) and
    ``ok`` (S, U) scratch, a slice per SOC point."""
    n = t.fuel_kg.shape[0]
    for k in range(n - 1, -1, -1):
        for i in prange(t.soc_grid.size):
            stage_totals(t, cost_to_go[k + 1], k, t.soc_grid[i], fuel[i], nxt[i], total[i], ok[i])
            for e in range(3):
                best = np.inf
                for u in range(total.shape[2]):
                    best = min(best, total[i, e, u])
                cost_to_go[k, i, e] = best
