# Equivalent consumption minimisation strategy (agents/ecms.py). EST values, tuned for
# charge-sustaining operation on ftp75 / hwfet.
equivalence_factor: 2.6      # s0: joules of fuel per joule of battery chemical energy (about 1 / (eta_engine eta_charge))
soc_gain: 40.0               # s = s0 + soc_gain (target - soc): adaptive, SOC feedback
soc_target: 0.60
regen_reserve_efficiency: 0.6  # as the rule: lower the SOC target at speed by the share braking returns
power_levels: 24             # engine power candidates between the minimum and the engine's peak
engine_min_power_w: 4000
start_penalty_g: 0.3         # fuel-equivalent cost of starting the engine (start fuel, wear, NVH)
min_on_time_s: 4.0           # once started, the engine runs at least this long
