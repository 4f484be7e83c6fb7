"""The quasi-static model (docs/model.md §14) against the plant in steady state: a constant speed
and a constant engine power request held for 200 s, the plant's mean fuel rate and battery power
over the last 100 s against the model's at that speed.

    python scripts/quasi_static_check.py [--vehicle escape_hybrid_2005]

Rows where a protection acted in the plant (the SOC drifting into a limit, say) or the model calls
the control infeasible are shown but left out of the summary: they are not the model's steady state.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import hev_env
from hev_env.control.layout import OVERRIDE_NAMES
from hev_env.control.quasi_static import QuasiStaticModel
from hev_env.simulation import DriveSession

SPEEDS_MPS = (8.0, 15.0, 25.0)
POWERS_W = (8000.0, 15000.0, 25000.0)
HOLD_S, AVERAGE_LAST_S = 200, 100


def _names(bits: int) -> str:
    return ", ".join(n for i, n in enumerate(OVERRIDE_NAMES) if bits & (1 << i)) or "-"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicle", default="escape_hybrid_2005")
    args = parser.parse_args()
    vehicle = hev_env.load_vehicle(args.vehicle)
    model = QuasiStaticModel(vehicle)
    print("| speed (m/s) | engine request (kW) | mode | plant fuel (g/s) | model fuel (g/s) | plant battery (kW) "
          "| model battery (kW) | protections in the plant |")
    print("|---|---|---|---|---|---|---|---|")
    worst_fuel = worst_batt_kw = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cruise.csv"
        for v in SPEEDS_MPS:
            path.write_text(f"time_s,speed_mps\n0,{v}\n{HOLD_S},{v}\n")
            cycle = hev_env.load_cycle(path)
            for power in POWERS_W:
                for parallel in (False, True):
                    session = DriveSession(vehicle, cycle, control_dt_s=1.0, soc_initial=0.6, engine_temp_c=90.0)
                    fuel, batt, speed, flags = [], [], [], 0
                    for k in range(HOLD_S - 1):
                        s = session.inputs()
                        record = session.step(power, parallel)
                        if k >= HOLD_S - 1 - AVERAGE_LAST_S:
                            fuel.append(record.fuel_kg)
                            batt.append(record.battery_power_w)
                            speed.append(s.speed_mps)
                            flags |= int(record.overrides)
                    ev = model.evaluate(float(np.mean(speed)), 0.0, 0.0, np.array([power]), np.array([parallel]))
                    plant_fuel, plant_batt = np.mean(fuel) * 1e3, np.mean(batt) / 1e3
                    model_fuel, model_batt = ev.fuel_kg_s[0] * 1e3, ev.battery_power_w[0] / 1e3
                    steady = flags == 0 and bool(ev.feasible[0])
                    if steady:
                        worst_fuel = max(worst_fuel, abs(plant_fuel / model_fuel - 1.0))
                        worst_batt_kw = max(worst_batt_kw, abs(plant_batt - model_batt))
                    note = _names(flags) + ("" if ev.feasible[0] else "; infeasible in the model")
                    print(f"| {v:g} | {power / 1e3:g} | {'parallel' if parallel else 'split'} | {plant_fuel:.3f} "
                          f"| {model_fuel:.3f} | {plant_batt:.2f} | {model_batt:.2f} | {note} |", flush=True)
    print(f"\nsteady rows: fuel within {worst_fuel * 100:.2f} %, battery power within {worst_batt_kw:.3f} kW")


if __name__ == "__main__":
    main()
