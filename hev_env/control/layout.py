"""Slots of the control state array and of a control-step row, and the override flags."""

from ..plant import layout as PL

# --- control state (persists between control steps) ---------------------------------------------
K_DRIVER_INTEGRAL = 0  # integral of the speed error, m
K_SPEED_INTEGRAL = 1  # integral of the engine-speed error, rad
K_ENGINE_TORQUE = 2  # last delivered engine torque (the ECU's estimate), N m
K_GB_LOCKED = 3  # generator brake locked last step
K_GB_ENGAGED = 4  # generator brake commanded on
K_ENGINE_WAS_ON = 5
K_ENGINE_STARTS = 6
K_ENGINE_ON_STEPS = 7
K_STEPS = 8
K_MODE_STEPS = 9  # 5 slots, one per operating mode
K_ERR_SQ_SUM = 14  # sum of squared speed error, (m/s)^2 per plant step
K_ERR_MAX = 15
K_OVERRIDE_STEPS = 16  # 8 slots, steps with each override flag
K_ENGINE_TARGET = 24  # the rate-limited engine speed target, rad/s
K_FORCED_ON = 25  # the SOC-floor protection holds the engine on (until the SOC recovers)
CONTROL_STATE_SIZE = K_FORCED_ON + 1

# --- override flags (bits): where protection changed the supervisory request -----------------------
OVERRIDE_NAMES = (
    "engine_forced_on",  # SOC below its floor, or MG1 would overspeed with the engine stopped
    "engine_speed_limited",  # the operating-line speed is outside what MG1's speed range allows
    "engine_power_limited",  # more than the engine can give, or than MG1 can react at its speed
    "gen_brake_refused",  # engagement asked far from synchronous speed or with no brake fitted
    "discharge_limited",  # MG2 torque cut to the battery's discharge limit
    "charge_limited",  # regeneration or charging cut to the battery's charge limit
    "engine_off_refused",  # engine kept on: stopping it would overspeed MG1
)
OVERRIDE_ENGINE_FORCED_ON = 1
OVERRIDE_ENGINE_SPEED_LIMITED = 2
OVERRIDE_ENGINE_POWER_LIMITED = 4
OVERRIDE_GEN_BRAKE_REFUSED = 8
OVERRIDE_DISCHARGE_LIMITED = 16
OVERRIDE_CHARGE_LIMITED = 32
OVERRIDE_ENGINE_OFF_REFUSED = 64

# --- one row per control step: the plant outputs at its end, then these --------------------------
ROW_EXTRA_NAMES = ("target_speed_mps", "accel_pedal", "brake_pedal", "wheel_torque_demand_nm",
                   "demand_power_w", "overrides", "fuel_kg_step")
R_TARGET = PL.OUTPUT_SIZE
R_ACCEL_PEDAL = R_TARGET + 1
R_BRAKE_PEDAL = R_TARGET + 2
R_WHEEL_DEMAND = R_TARGET + 3
R_DEMAND_POWER = R_TARGET + 4
R_OVERRIDES = R_TARGET + 5
R_FUEL_STEP = R_TARGET + 6
ROW_NAMES = PL.OUTPUT_NAMES + ROW_EXTRA_NAMES
ROW_SIZE = len(ROW_NAMES)
