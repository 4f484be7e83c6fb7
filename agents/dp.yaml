# Dynamic programming over (SOC, engine off / split / parallel; the engine's temperature while a cold
# engine may be held on) (agents/dp.py, docs/model.md §14.1): the grids and the plant iterations.
soc_min: 0.40                 # the SOC grid: the plan never leaves it
soc_max: 0.80
soc_step: 0.001
power_levels: 48              # engine power candidates per mode (ECMS uses 96, the environment's chooser designs 24)
candidate_min_power_w: 4000   # smallest engine power candidate
final_soc_penalty_kg: 5.0     # per unit of final SOC off its target: far above what the SOC is worth in fuel
start_cost_g: 0.7             # EST: an engine start's fuel-equivalent before a replay measures it (spin-up ~5 kJ and its fuel)
min_iterations: 3             # solve -> replay in the plant -> correct the stages, at least this often ...
max_iterations: 10            # ... and at most this often
fuel_tolerance: 0.003         # stop iterating once plan and replay agree on the fuel to this share ...
soc_tolerance: 0.003          # ... and on the final SOC to this
warm_up_temp_step_k: 3.0      # while a cold engine may be held on, its temperature is a state on points this far apart at most, up to the hold's threshold (0: not a state)
smoothing_g: 0.01             # then, from the best policy, the same stages driven with near-ties (within this [g] of the best) going to the step before's engine power ...
smoothing_iterations: 3       # ... for this many more replays (the first on the best policy's stages, each later one after learning the one before); the best confirmed replay of all is the answer (0: none)
