# Equivalent consumption minimisation strategy (agents/ecms.py). EST values, tuned on twenty random
# cycles (synthetic:100 .. 109, mostly highway, and urban:100 .. 109, city driving; cold starts) for
# the least SOC-corrected fuel that ends every one within 0.015 of its initial SOC (python
# scripts/tune_ecms.py [--vehicle prius_2010] reproduces the search); checked on the built-in cycles
# and on 22 other random ones, synthetic:1 .. 6 and 1001 .. 1006, urban:1 .. 6 and 1001 .. 1004 (README).
# The first tuning, on the mixed cycles alone (2.65, 20, reserve 0.5), ended 6 of those 22 beyond 0.02.
# The warm-up terms were searched afterwards, the others kept (docs/model.md §14, scripts/tune_ecms.py).
equivalence_factor: 2.95     # EST s0: J of fuel per J of battery chemical energy (the DP's costate at SOC 0.6 on ftp75: about 2.8)
soc_gain: 28.0               # EST s += soc_gain (target - soc): proportional SOC feedback (weaker ends long cycles off target)
soc_integral_gain: 0.003     # EST s += soc_integral_gain * integral (target - soc) dt [1/s]: adapts s0 to the cycle
soc_integral_limit: 0.5      # EST bound on the integral term of s (anti-windup)
soc_target: 0.60
regen_reserve: 0.6           # EST lower the SOC target at speed by this share of the kinetic energy (braking returns 0.3-0.6 of it)
warm_up_feedback: 0.0        # share of the SOC feedback acting while a cold engine is held on (0: none; store what it must make)
warm_up_release_s: 150.0     # EST [s] time constant over which the SOC stored above the target in the warm-up is spent (0: at once)
power_levels: 96             # engine power candidates between the minimum and the engine's peak (the DP: 48; the
                             # environment's chooser designs: 24). From 24, 96 saves 0.14-0.30 % of fuel on the Escape's
                             # standard cycles and up to 0.39 % on the Prius's, at the same settings, which the
                             # search at 96 still ranks first within the band (scripts/tune_ecms.py --power-levels 24,96)
candidate_min_power_w: 4000  # smallest engine power candidate (as the DP's)
start_penalty_g: 0.1         # EST start once engine-on's accumulated cost advantage reaches this fuel equivalent
stop_penalty_g: 0.2          # EST stop once engine-off's accumulated advantage reaches this (braking: stop at once)
vehicles:                    # per-vehicle entries, applied over the ones above
  prius_2010:
    equivalence_factor: 2.75 # EST: the first tuning's; the twenty-cycle search ranks it 0.02 % behind its winner, so it stays
    warm_up_release_s: 200.0 # EST: the search's best for these terms (and for its winner's)
