"""The dynamic programme's arithmetic, compiled: the stage of every control from one state, and
the backward recursion of the cost-to-go over (step, SOC, engine state: off, split, parallel)
and, in the warm-up phase, the engine's temperature too (``warm_stage_totals``,
``backward_warm_kernel``).

A stage from SOC ``s`` and an engine state: the control's battery terminal power, held to the
charge limit at ``s`` (regeneration beyond it goes to the friction brakes, a running engine's
surplus is cut by the battery's protection) and feasible within the discharge limit; the
battery's current from that power by the closed-form root at ``s``'s OCV and resistance (no RC
branch; at the battery temperature the last replay measured at that step, the ambient before
any), and the limits at that temperature; a charging current stores only the coulombic share of its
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
from hev_env.plant.engine_thermal import engine_temperature_step

UNREACHED_KG = 1e6  # the cost-to-go of a state no plan reaches (a held engine off after the first step)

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
    discharge_limit_w: np.ndarray  # (S,) before the temperature's derating (limit_factor)
    charge_limit_w: np.ndarray
    capacity_ah: float
    coulombic_efficiency: float
    dt_s: float
    full_soc: float  # the battery takes no charge at or above it (inf: not on the grid)
    ocv_offset_v: np.ndarray  # (n,) per step, at the battery's temperature the last replay measured:
    resistance_factor: np.ndarray  # (n,) ... the OCV's offset, the factor on the resistances ...
    limit_factor: np.ndarray  # (n,) ... and on the power limits (QuasiStaticModel.battery_temperature_terms)


class WarmTables(NamedTuple):
    """The warm-up phase's stages (its first ``K`` steps, while a cold engine may still be held
    on): per step x temperature point x control, and the engine's lumped thermal model."""

    fuel_kg: np.ndarray  # (K, NT, U) the model's fuel with the engine at each temperature point
    feasible: np.ndarray  # (K, NT, U) within the engine and machine limits at each point
    released_feasible: np.ndarray  # (K, U) within them once released (the engine at the replay's temperature)
    reach: np.ndarray  # (K, 2) the first and last held temperature point a plan can be near (warm_reach)
    temp_grid_k: np.ndarray  # (NT,) uniform, from the start's temperature to the hold's threshold (the last: released)
    power_w: np.ndarray  # (U,) the engine's brake power while held (at least the warm-up power)
    lhv_j_per_kg: float
    ambient_k: float


@jit
def _uniform_point(grid, x):
    """(i, w): ``x`` lies between points i and i + 1 of the uniform ``grid``, a share w of the
    way (held at the ends)."""
    n = grid.size
    # (x - grid[0]) times a factor that does not depend on x, not their product divided: the plain
    # kernel ran 1.3x faster (measured), likely as the division no longer waits for the subtraction
    y = (x - grid[0]) * ((n - 1) / (grid[n - 1] - grid[0]))
    i = min(max(int(np.floor(y)), 0), n - 2)
    return i, min(max(y - i, 0.0), 1.0)


@jit
def _lerp(a, b, share):
    """a (1 - share) + b share, where an end of weight 0 counts for nothing even if infinite
    (a point next to an infeasible one)."""
    if share <= 0.0:
        return a
    if share >= 1.0:
        return b
    return a * (1.0 - share) + b * share


@jit
def _on_grid(t, values, soc):
    """``values`` (on the uniform SOC grid) at ``soc``, linearly."""
    i, w = _uniform_point(t.soc_grid, soc)
    return values[i] * (1.0 - w) + values[i + 1] * w


@jit
def uniform_point(grid, x):
    """:func:`_uniform_point`, callable from Python (the policy reads the same interpolation)."""
    return _uniform_point(grid, x)


@jit
def soc_cap(t, k, soc):
    """The highest SOC a stage from ``soc`` at step ``k`` may reach: where the plant's
    protection stops charge (the grid's full SOC), or ``soc`` itself once the pack takes no
    charge at all (at or above the full SOC, or too hot to charge)."""
    lim_c = _on_grid(t, t.charge_limit_w, soc) * t.limit_factor[k]
    return max(soc, t.full_soc) if lim_c > 0.0 else soc


@jit
def soc_after(t, k, soc, next_out, within_out):
    """Each control's SOC after step ``k`` from ``soc``, from each engine state, corrections
    included (``next_out`` (3, U)), and whether its battery power is within the discharge limit
    (``within_out``): the terminal power held to the charge limit at ``soc`` (regeneration beyond
    it goes to the friction brakes, a running engine's surplus is cut by the battery's
    protection; its fuel stays the request's, an upper bound), the current by the closed-form
    root at ``soc``'s OCV and resistance (at the step's battery temperature), a charging current
    storing only the coulombic share;
    a replay's correction never carries the SOC past where the protection stops charge."""
    ocv = _on_grid(t, t.ocv_v, soc) + t.ocv_offset_v[k]
    f_r, f_lim = t.resistance_factor[k], t.limit_factor[k]
    r_dis, r_chg = _on_grid(t, t.r_discharge_ohm, soc) * f_r, _on_grid(t, t.r_charge_ohm, soc) * f_r
    lim_d, lim_c = _on_grid(t, t.discharge_limit_w, soc) * f_lim, _on_grid(t, t.charge_limit_w, soc) * f_lim
    per_coulomb = t.dt_s / (3600.0 * t.capacity_ah)
    cap = soc_cap(t, k, soc)
    for u in range(t.state_after.size):
        after = t.state_after[u]
        pb = max(t.battery_power_w[k, u], -lim_c)
        r = r_dis if pb > 0.0 else r_chg
        current = 2.0 * pb / (ocv + np.sqrt(max(ocv * ocv - 4.0 * r * pb, 0.0)))
        stored = current if current >= 0.0 else t.coulombic_efficiency * current
        base = soc - stored * per_coulomb
        within_out[u] = pb <= lim_d
        for e in range(3):
            next_out[e, u] = min(base + t.soc_corr[k, 3 * e + after], cap)


@jit
def stage_totals(t, next_cost, k, soc, fuel_out, next_out, total_out, ok_out, best_out, within):
    """For every control ``u`` from ``soc`` at step ``k``, from each engine state (row 0: off,
    1: running in power-split mode, 2: in parallel mode): the fuel [kg] into ``fuel_out``, the
    next SOC into ``next_out`` (``soc_after``) and fuel plus the cost-to-go ``next_cost`` (S, 3)
    into ``total_out`` (inf: infeasible or off the grid), its least over the controls into
    ``best_out`` (3,); ``ok_out[u]``: within the limits; ``within`` (U,) scratch."""
    x0, x1 = t.soc_grid[0], t.soc_grid[t.soc_grid.size - 1]
    soc_after(t, k, soc, next_out, within)
    for u in range(t.state_after.size):
        ok_out[u] = t.feasible[k, u] and within[u]
    for e in range(3):  # (the controls innermost: the arrays' own order)
        best = np.inf
        for u in range(t.state_after.size):
            after = t.state_after[u]
            fuel = t.fuel_kg[k, u] + t.fuel_corr_kg[k, 3 * e + after]  # (3 e + after: dp_stages.CLASS_NAMES)
            fuel_out[e, u] = fuel
            s_next = next_out[e, u]
            if ok_out[u] and x0 <= s_next <= x1:
                i, w = _uniform_point(t.soc_grid, s_next)
                total = fuel + _lerp(next_cost[i, after], next_cost[i + 1, after], w)
            else:
                total = np.inf
            total_out[e, u] = total
            best = min(best, total)
        best_out[e] = best


@jit
def _warm_temps(t, w, thermal, k, temp_k, held, fuel_out, temp_out, point_out, share_out, feasible_out, first_state):
    """The part of a warm-up stage the SOC does not change, from the engine at ``temp_k``
    (``held`` on or not) at step ``k``: each control's fuel from each engine state
    (``fuel_out``), the engine's next temperature (``temp_out``; released: inf) and the
    temperature points it lies between (``point_out``, ``share_out``; at or above the threshold
    the released point), and whether the control is within the engine's and machines' limits
    and, while held, runs the engine (``feasible_out``). Engine states below ``first_state`` are
    left out."""
    nt = w.temp_grid_k.size
    threshold = w.temp_grid_k[nt - 1]
    j, wj = _uniform_point(w.temp_grid_k, temp_k)
    for u in range(t.state_after.size):
        after = t.state_after[u]
        if held:
            model = w.fuel_kg[k, j, u] * (1.0 - wj) + w.fuel_kg[k, j + 1, u] * wj
            feasible_out[u] = (w.feasible[k, j, u] or wj >= 1.0) and (w.feasible[k, j + 1, u] or wj <= 0.0) \
                and after != 0
        else:
            model = t.fuel_kg[k, u]
            feasible_out[u] = w.released_feasible[k, u]
        for e in range(first_state, 3):
            fuel = model + t.fuel_corr_kg[k, 3 * e + after]
            fuel_out[e, u] = fuel
            if held:  # the plant's lumped thermal model over the step, with this stage's fuel
                temp_next = engine_temperature_step(thermal, temp_k, fuel / t.dt_s * w.lhv_j_per_kg, w.power_w[u],
                                                    w.ambient_k, t.dt_s)
            else:
                temp_next = np.inf
            temp_out[e, u] = temp_next
            if temp_next >= threshold:
                point_out[e, u], share_out[e, u] = nt - 2, 1.0
            else:
                point_out[e, u], share_out[e, u] = _uniform_point(w.temp_grid_k, temp_next)


@jit
def _soc_points(t, next_soc, point_out, share_out):
    """Where each next SOC ``next_soc`` (3, U) lies on the grid: between points ``point_out``
    and + 1, a share ``share_out`` of the way (off the grid: ``point_out`` -1). The warm-up
    phase's temperature points all share them, so they are found once per SOC point."""
    x0, x1 = t.soc_grid[0], t.soc_grid[t.soc_grid.size - 1]
    for e in range(3):
        for u in range(t.state_after.size):
            s_next = next_soc[e, u]
            if x0 <= s_next <= x1:
                point_out[e, u], share_out[e, u] = _uniform_point(t.soc_grid, s_next)
            else:
                point_out[e, u], share_out[e, u] = -1, 0.0


@jit
def _warm_totals(t, next_cost, fuel, point, share, feasible, soc_point, soc_share, within, total_out, ok_out,
                 best_out, first_state):
    """A warm-up stage's fuel plus the cost-to-go ``next_cost`` (S, 3, NT), bilinear in the next
    SOC (on the grid where :func:`_soc_points` put it) and temperature, from the parts
    :func:`soc_after` and :func:`_warm_temps` computed; the least over the controls per engine
    state into ``best_out`` (3,). Engine states below ``first_state`` are left out: their rows of
    ``total_out`` and ``best_out`` are not written."""
    for u in range(t.state_after.size):
        ok_out[u] = feasible[u] and within[u]
    for e in range(first_state, 3):  # (the controls innermost: the arrays' own order)
        best = np.inf
        for u in range(t.state_after.size):
            i = soc_point[e, u]
            if ok_out[u] and i >= 0:
                after, ws, jn, wn = t.state_after[u], soc_share[e, u], point[e, u], share[e, u]
                total = fuel[e, u] + _lerp(
                    _lerp(next_cost[i, after, jn], next_cost[i + 1, after, jn], ws),
                    _lerp(next_cost[i, after, jn + 1], next_cost[i + 1, after, jn + 1], ws), wn)
            else:
                total = np.inf
            total_out[e, u] = total
            best = min(best, total)
        best_out[e] = best


@jit
def warm_stage_totals(t, w, thermal, next_cost, k, soc, temp_k, held, fuel_out, next_out, temp_out, total_out, ok_out,
                      within, point, share, feasible, soc_point, soc_share, best):
    """``stage_totals`` for a step ``k`` of the warm-up phase, from ``soc``, the engine at
    ``temp_k`` and, with ``held``, held on by the low-level control (engine off infeasible);
    ``next_cost`` (S, 3, NT) over the SOC, the engine state and the warm-up temperature points
    (the last: released), interpolated bilinearly. Held, the fuel is the table's between the
    temperature points about ``temp_k`` and the next temperature the plant's lumped thermal
    model's with the stage's fuel (``temp_out``; at the threshold the hold ends); released, the
    stage is priced as after the phase (the engine at the replay's temperature; ``temp_out``
    inf). Scratch: ``within``, ``feasible`` (U,), ``point``, ``share``, ``soc_point``,
    ``soc_share`` (3, U), ``best`` (3,)."""
    soc_after(t, k, soc, next_out, within)
    _soc_points(t, next_out, soc_point, soc_share)
    _warm_temps(t, w, thermal, k, temp_k, held, fuel_out, temp_out, point, share, feasible, 0)
    _warm_totals(t, next_cost, fuel_out, point, share, feasible, soc_point, soc_share, within, total_out, ok_out,
                 best, 0)


@jit
def warm_reach(t, w, thermal, reach_out):
    """Fill ``reach_out`` (K, 2): per step of the warm-up phase, the first and last held
    temperature point a plan can be near. The temperature after a step rises with the one before
    it, so the least and the most heat of any running control (its fuel from the tables, with the
    least and the most correction of any transition class at that step) from the ends of the
    interval reachable before the step carry it forward; its ends are widened by one point for
    the interpolation between points."""
    steps, nt, size = w.fuel_kg.shape[0], w.temp_grid_k.size, t.state_after.size
    threshold = w.temp_grid_k[nt - 1]
    step_k = w.temp_grid_k[1] - w.temp_grid_k[0]
    lo = hi = w.temp_grid_k[0]
    for k in range(steps):
        reach_out[k, 0] = max(int(np.floor((lo - w.temp_grid_k[0]) / step_k)) - 1, 0)
        reach_out[k, 1] = min(int(np.ceil((hi - w.temp_grid_k[0]) / step_k)) + 1, nt - 2)
        corr_lo, corr_hi = np.inf, -np.inf
        for c in range(t.fuel_corr_kg.shape[1]):
            corr_lo, corr_hi = min(corr_lo, t.fuel_corr_kg[k, c]), max(corr_hi, t.fuel_corr_kg[k, c])
        new_lo, new_hi = np.inf, -np.inf
        jl, wl = _uniform_point(w.temp_grid_k, lo)
        jh, wh = _uniform_point(w.temp_grid_k, hi)
        for u in range(size):
            if t.state_after[u] == 0:
                continue
            fuel_l = w.fuel_kg[k, jl, u] * (1.0 - wl) + w.fuel_kg[k, jl + 1, u] * wl + corr_lo
            fuel_h = w.fuel_kg[k, jh, u] * (1.0 - wh) + w.fuel_kg[k, jh + 1, u] * wh + corr_hi
            new_lo = min(new_lo, engine_temperature_step(thermal, lo, max(fuel_l, 0.0) / t.dt_s * w.lhv_j_per_kg,
                                                         w.power_w[u], w.ambient_k, t.dt_s))
            new_hi = max(new_hi, engine_temperature_step(thermal, hi, fuel_h / t.dt_s * w.lhv_j_per_kg,
                                                         w.power_w[u], w.ambient_k, t.dt_s))
        lo, hi = min(new_lo, threshold), min(new_hi, threshold)


@jit_parallel
def backward_kernel(t, cost_to_go, k_first, fuel, nxt, total, ok, within):
    """Fill ``cost_to_go[k]`` for k = n-1 .. ``k_first`` from ``cost_to_go[n]`` (the terminal
    cost), the grid's SOC points of a step in parallel threads; ``fuel``, ``nxt``, ``total``:
    (S, 3, U), ``ok`` and ``within`` (S, U) scratch, a slice per SOC point."""
    n = t.fuel_kg.shape[0]
    for k in range(n - 1, k_first - 1, -1):
        for i in prange(t.soc_grid.size):
            stage_totals(t, cost_to_go[k + 1], k, t.soc_grid[i], fuel[i], nxt[i], total[i], ok[i], cost_to_go[k, i],
                         within[i])


@jit_parallel
def backward_warm_kernel(t, w, thermal, cost_to_go, nxt, total, ok, within, fuel, temp, point, share, feasible,
                         soc_point, soc_share):
    """Fill ``cost_to_go[k]`` (S, 3, NT) for k = K-1 .. 0 of the warm-up phase from
    ``cost_to_go[K]``, the engine warming by ``thermal`` (``EngineThermalParams``; a parallel
    kernel takes it as an argument of its own, not nested in ``w``); the temperature points below the last are held on, the last released; a
    held point beyond the step's reach (``WarmTables.reach``) takes its nearest reached point's
    cost (what a reached point next to it interpolates towards), and a held engine off after the
    first step costs ``UNREACHED_KG``. Scratch: ``nxt``, ``total``, ``soc_share`` (S, 3, U),
    ``soc_point`` (S, 3, U) integers, ``ok``, ``within`` (S, U); per temperature point ``fuel``,
    ``temp``, ``share`` (NT, 3, U), ``point`` (NT, 3, U) integers, ``feasible`` (NT, U)."""
    steps, nt = w.fuel_kg.shape[0], w.temp_grid_k.size
    for k in range(steps - 1, -1, -1):
        for j in range(nt):  # what does not depend on the SOC, once per temperature point
            held = j < nt - 1
            _warm_temps(t, w, thermal, k, w.temp_grid_k[j], held, fuel[j], temp[j], point[j], share[j], feasible[j],
                        1 if held and k > 0 else 0)
        for i in prange(t.soc_grid.size):
            soc_after(t, k, t.soc_grid[i], nxt[i], within[i])
            _soc_points(t, nxt[i], soc_point[i], soc_share[i])  # (the same for every temperature point)
            for j in range(nt):
                held = j < nt - 1
                if held and not (w.reach[k, 0] <= j <= w.reach[k, 1]):
                    continue
                first = 1 if held and k > 0 else 0
                _warm_totals(t, cost_to_go[k + 1], fuel[j], point[j], share[j], feasible[j], soc_point[i], soc_share[i],
                             within[i], total[i], ok[i], cost_to_go[k, i, :, j], first)
                for e in range(first):
                    cost_to_go[k, i, e, j] = UNREACHED_KG
            for j in range(nt - 1):  # a held point beyond the reach: its nearest reached point's
                if j < w.reach[k, 0] or j > w.reach[k, 1]:
                    jr = min(max(j, w.reach[k, 0]), w.reach[k, 1])
                    for e in range(3):
                        cost_to_go[k, i, e, j] = cost_to_go[k, i, e, jr]
