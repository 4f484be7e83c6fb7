"""Derive the engine and machine maps of the shipped vehicle files from public data.

    python scripts/make_vehicle_maps.py prius_2010       # prints the YAML map blocks
    python scripts/make_vehicle_maps.py escape_hybrid_2005

Source: scripts/data/prius_2010_public_maps.json, a transcription of the 2010 Prius engine
BSFC map (Engine_2rz_0410.m) and ORNL-derived motor efficiency map (Motor_int.m) from the
public repository huckl3b3rry87/Powertrain-Design2 (commit in the JSON). The file's own notes
list its placeholders; this script keeps only the measured region and states every fill-in:

* Fuel map: fuel rate = BSFC x power where torque >= 40 N m (the 0 and 10-30 N m columns
  of the source are placeholders or non-monotonic). Below 40 N m the fuel rate follows the
  Willans line from the 40 N m point down to the zero-torque fuel, which is the friction power
  over the marginal efficiency fitted on 40-150 N m, so map and friction curve agree at T = 0.
* Friction: FMEP = 0.55 + 0.10 (N/1000) + 0.025 (N/1000)^2 bar (EST, a typical modern
  four-cylinder), T_f = FMEP V_d / (4 pi).
* Machine losses: loss = T omega (1/eta - 1) on the motoring map; the 0 N m column (no-load
  iron and windage loss) is ORNL's measured spin loss of the 2004 Prius MG2 (spin_loss_w), scaled
  by the machine's peak torque over that MG2's 400 N m (EST: rotor volume); the 0 rpm row (placeholder 0.2) takes the 500 rpm losses less their no-load part
  as the map extrapolates it linearly from 10 and 20 N m (at stall only copper loss remains), so a
  machine at rest without torque loses nothing. Losses are taken equal when generating.
* Escape Hybrid (no public maps): the same maps scaled, as ADVISOR scales components: engine
  torque by displacement 2261/1797, speed axis extended to 6000 rpm holding the 5200 rpm BSFC
  row, fuel scaled so that the peak brake efficiency is 0.36 (EST, see ESCAPE_PEAK_EFFICIENCY);
  MG2 and MG1 torque and loss by their peak torque over the source's 200 N m.
"""

import argparse
import json
from pathlib import Path

import numpy as np

DATA = json.loads((Path(__file__).parent / "data" / "prius_2010_public_maps.json").read_text())
MEASURED_FROM_NM = 40.0
# EST: a 2005 port-injected Atkinson four without cooled EGR. The 2004 Prius 1NZ-FXE peaks near
# 0.37 (docs/vehicles.md §B1, 2nd); the 2ZR map above (2010, cooled EGR) near 0.39. 0.36 also
# brings the Escape's HWFET fuel economy onto the EPA figure (README, calibration).
ESCAPE_PEAK_EFFICIENCY = 0.36


def friction_torque_nm(speed_rpm, displacement_l):
    n = np.asarray(speed_rpm) / 1000.0
    fmep_pa = (0.55 + 0.10 * n + 0.025 * n * n) * 1e5
    return fmep_pa * displacement_l * 1e-3 / (4.0 * np.pi)


def engine_maps(displacement_l, torque_scale, extend_to_rpm=None, peak_efficiency=None):
    e = DATA["engine"]
    speed = np.array(e["speed_rpm"][1:], float)  # drop the 0 rpm row (not physical)
    torque_src = np.array(e["torque_nm"], float)
    bsfc = np.array(e["bsfc_g_per_kwh"], float)[1:]
    keep = torque_src >= MEASURED_FROM_NM
    t_meas = torque_src[keep] * torque_scale
    bsfc = bsfc[:, keep]
    if extend_to_rpm:
        extra = np.arange(speed[-1] + 200.0, extend_to_rpm + 1.0, 200.0)
        speed = np.concatenate([speed, extra])
        bsfc = np.vstack([bsfc, np.repeat(bsfc[-1:], extra.size, axis=0)])
    omega = speed * np.pi / 30.0
    fuel_meas = bsfc * t_meas[None, :] * omega[:, None] / 3.6e6  # g/s
    lhv_j_per_g = 42.6e3
    fill = np.arange(0.0, t_meas[0], 10.0 * torque_scale)
    torque = np.concatenate([fill, t_meas])
    fuel = np.zeros((speed.size, torque.size))
    t_f = friction_torque_nm(speed, displacement_l)
    for i in range(speed.size):
        slope = np.polyfit(t_meas, fuel_meas[i], 1)[0]  # g/s per N m: 1 / marginal efficiency
        f0 = min(slope * t_f[i], fuel_meas[i, 0])  # friction power at the marginal efficiency
        fuel[i, : fill.size] = f0 + (fuel_meas[i, 0] - f0) * fill / t_meas[0]
        fuel[i, fill.size:] = fuel_meas[i]
    eff_peak = (torque[None, :] * omega[:, None] / (fuel * lhv_j_per_g + 1e-12)).max()
    if peak_efficiency is not None:  # a less efficient engine of the same shape: more fuel everywhere
        fuel = fuel * eff_peak / peak_efficiency
        eff_peak = peak_efficiency
    return speed, torque, fuel, t_f, eff_peak


ORNL_2004_MG2_PEAK_TORQUE_NM = 400.0  # the 2004 Prius MG2 of the spin-loss test (docs/vehicles.md §C4)


def spin_loss_w(speed_rpm):
    """The 2004 Prius MG2's no-load spin loss [W]: a least-squares fit of ORNL/TM-2006/423
    Table 3.7, 'motor rotor' column, 494-6006 rpm, oil at 25 C (docs/research/spin_losses.md;
    docs/vehicles.md §C4), P = 0.0320 n + 7.47e-6 n^2. Beyond 6006 rpm it is extrapolated; the
    field-weakening current a machine needs at zero torque above its corner speed is not in it."""
    n = np.asarray(speed_rpm, float)
    return 0.0320 * n + 7.47e-6 * n * n


def machine_losses(torque_scale, no_load="spin_test"):
    """(speed rpm, torque N m, loss W) of a machine of ``torque_scale`` times the source's 200 N m;
    ``no_load="extrapolated"`` gives the 0 N m column as the earlier files had it (linear from the
    10 and 20 N m columns), for comparisons."""
    m = DATA["motor"]
    speed = np.array(m["speed_rpm"], float)
    torque = np.array(m["torque_nm"], float)
    eta = np.array(m["efficiency"], float)
    omega = speed * np.pi / 30.0
    loss = torque[None, :] * omega[:, None] * (1.0 / eta - 1.0)
    extrapolated = np.maximum(2.0 * loss[:, 1] - loss[:, 2], 0.0)  # the maps' no-load loss, extrapolated
    loss[0] = np.maximum(loss[1] - extrapolated[1], 0.0)  # at stall only the torque's copper loss
    # no-load: the published spin-loss test of the 2004 MG2 (400 N m), scaled by this machine's peak
    # torque over its (iron and magnet volume go with the rotor's volume, which goes with the torque)
    if no_load == "extrapolated":
        loss[1:, 0] = extrapolated[1:] * torque_scale
    else:
        loss[1:, 0] = spin_loss_w(speed[1:]) * torque[-1] * torque_scale / ORNL_2004_MG2_PEAK_TORQUE_NM
    loss[0, 0] = 0.0
    loss[:, 1:] *= torque_scale  # the measured map, scaled to this machine (the no-load column is already)
    return speed, torque * torque_scale, loss


def flow(a, digits=4):
    a = np.asarray(a, float)
    if a.ndim == 1:
        return "[" + ", ".join(f"{v:.{digits}g}" for v in a) + "]"
    return "\n" + "\n".join("      - " + flow(row, digits) for row in a)


MACHINE_SCALES = {  # peak torque over the source's 200 N m, per machine
    "prius_2010": {"mg1": 0.7, "mg2": 1.0},
    "escape_hybrid_2005": {"mg1": 75.0 / 200.0, "mg2": 250.0 / 200.0},
}


def main(name):
    if name not in MACHINE_SCALES:
        raise SystemExit(f"unknown vehicle {name!r}")
    mg = MACHINE_SCALES[name]
    if name == "prius_2010":
        speed, torque, fuel, t_f, eff = engine_maps(1.797, 1.0)
    else:
        speed, torque, fuel, t_f, eff = engine_maps(2.261, 2261.0 / 1797.0, extend_to_rpm=6000,
                                                    peak_efficiency=ESCAPE_PEAK_EFFICIENCY)
    print(f"# peak brake efficiency of this fuel map: {eff:.3f} (LHV 42.6 MJ/kg)")
    print("engine:")
    print("  friction_torque:")
    print(f"    speed_rpm: {flow(speed)}")
    print(f"    torque_nm: {flow(t_f)}")
    print("  fuel_map:")
    print(f"    speed_rpm: {flow(speed)}")
    print(f"    torque_nm: {flow(torque)}")
    print(f"    fuel_rate_g_per_s: {flow(fuel)}")
    for key, scale in mg.items():
        s, t, loss = machine_losses(scale)
        print(f"{key}:")
        print("  loss_map:")
        print(f"    speed_rpm: {flow(s)}")
        print(f"    torque_nm: {flow(t)}")
        print(f"    loss_w: {flow(loss)}")


def parse_args(argv=None):
    parser = argparse.ArgumentParser(
        description="Print the engine and machine map blocks (YAML) of a shipped vehicle file, derived from the "
                    "public 2010 Prius maps in scripts/data/prius_2010_public_maps.json (see the module docstring).")
    parser.add_argument("vehicle", nargs="?", default="prius_2010", choices=sorted(MACHINE_SCALES),
                        help="the vehicle whose maps to print (default prius_2010)")
    return parser.parse_args(argv)


if __name__ == "__main__":
    main(parse_args().vehicle)
