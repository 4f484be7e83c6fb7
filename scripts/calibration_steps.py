"""What each fidelity change moved: the rule-based controller's EPA figures with the fidelity
changes (losses, coulombic efficiency, the engine's thermal model, the recalibration) switched on
one after the other, on both vehicles (docs/vehicles.md §F4).

    python scripts/calibration_steps.py            # a markdown table (5 s with a warm cache)

Every row keeps the rows above it. "FTP" is the FTP-75 as the EPA runs it, bag-weighted and
SOC-corrected (``epa_weighted_mpg``); without the thermal model every start is warm, so the first
rows are the hot-start figure the files were calibrated to before. Targets: EPA's unadjusted
figures (docs/vehicles.md §E3).
"""

from __future__ import annotations

import sys
from pathlib import Path

import hev_env
from hev_agents.rule_based import RuleBasedVSC, load_rule_config

sys.path.insert(0, str(Path(__file__).parent))
from make_vehicle_maps import MACHINE_SCALES, machine_losses  # noqa: E402

TARGETS = {"escape_hybrid_2005": (39.6, 39.44), "prius_2010": (71.95, 69.64)}
BEFORE = {  # the values of the files before the fidelity changes
    "escape_hybrid_2005": {"battery.accessory_power_w": 550.0},
    "prius_2010": {"battery.accessory_power_w": 200.0, "vehicle.frontal_area_m2": 2.40, "vehicle.rolling_coeff": 0.008},
}


def _old_no_load(name: str) -> dict:
    out = {}
    for machine, scale in MACHINE_SCALES[name].items():
        _, _, loss = machine_losses(scale, no_load="extrapolated")
        out[f"{machine}.loss_map.loss_w"] = loss.tolist()
    return out


def steps(name: str) -> list[tuple[str, dict, bool]]:
    """(label, vehicle overrides, the rule's brake fuel cut) per row, cumulative."""
    current = hev_env.load_vehicle(name)
    off = {"engine.thermal": None, "transmission.spin_loss": None, "transmission.mesh_efficiency": 1.0,
           "battery.coulombic_efficiency": 1.0, **_old_no_load(name), **BEFORE[name]}
    rows = [("before (hot, no transaxle losses, extrapolated no-load losses)", dict(off), False)]

    def without(*keys, **values):
        for k in keys:
            off.pop(k, None)
        off.update(values)
        return dict(off)

    rows.append(("+ no-load losses from ORNL's spin test", without(*_old_no_load(name)), False))
    rows.append(("+ transaxle spin loss (ORNL, scaled)", without("transmission.spin_loss"), False))
    rows.append(("+ gear-mesh efficiency", without("transmission.mesh_efficiency"), False))
    rows.append(("+ coulombic efficiency", without("battery.coulombic_efficiency"), False))
    if name == "prius_2010":
        rows.append(("+ road load refitted to the 9.1 hp coast-down", without("vehicle.frontal_area_m2",
                                                                              "vehicle.rolling_coeff"), False))
    rows.append(("+ rule cuts fuel while braking", dict(off), True))
    if name == "prius_2010":
        rows.append(("+ engine thermal model: cold-start FTP-75 (heat share 0.45)",
                     without("engine.thermal", **{"engine.thermal.heat_share": 0.45}), True))
        rows.append(("+ exhaust heat recirculation (heat share 0.6)", without("engine.thermal.heat_share"), True))
    else:
        rows.append(("+ engine thermal model: cold-start FTP-75", without("engine.thermal"), True))
    rows.append((f"+ accessory load recalibrated ({current.battery.accessory_power_w:g} W)",
                 without("battery.accessory_power_w"), True))
    return rows


def figures(name: str, overrides: dict, cut: bool) -> tuple[float, float]:
    vehicle = hev_env.load_vehicle(name, overrides)
    config = load_rule_config(vehicle=name, overrides={"brake_fuel_cut": cut})  # with the vehicle's own entries
    rule = lambda: RuleBasedVSC(config)  # noqa: E731
    ftp = hev_env.simulate(vehicle, "ftp75", rule()).metrics["epa_weighted_mpg"]
    hwfet = hev_env.simulate(vehicle, "hwfet", rule()).metrics["soc_corrected_mpg"]
    return ftp, hwfet


def main() -> None:
    print("| vehicle | change (cumulative) | FTP-75 mpg | vs EPA | HWFET mpg | vs EPA |")
    print("|---|---|---|---|---|---|")
    for name, (ftp_target, hwfet_target) in TARGETS.items():
        for label, overrides, cut in steps(name):
            ftp, hwfet = figures(name, overrides, cut)
            print(f"| {name} | {label} | {ftp:.2f} | {ftp / ftp_target - 1:+.1%} | {hwfet:.2f} | "
                  f"{hwfet / hwfet_target - 1:+.1%} |")


if __name__ == "__main__":
    main()
