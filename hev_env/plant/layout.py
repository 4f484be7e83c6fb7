"""Index layout of the plant's state, command, environment, output and energy-book arrays.

The compiled code passes plain float arrays; these module constants name their slots (numba
folds them in as compile-time constants). ``*_NAMES`` tuples give the public column names.
"""

from . import electric_machine as em

# --- state -----------------------------------------------------------------------------------
S_OMEGA_ENG = 0  # rad/s, carrier = engine
S_OMEGA_MOT = 1  # rad/s, MG2
S_OMEGA_WR = 2  # rad/s, right front wheel
S_OMEGA_WL = 3  # rad/s, left front wheel
S_SPEED = 4  # m/s, vehicle
S_TWIST = 5  # rad, summed half-shaft twist theta
S_SLIP_R = 6  # transient tyre slip, right
S_SLIP_L = 7
S_ENG_LAG = 8  # 2 slots
S_ENG_MODE = 10  # ENGINE_OFF / STARTING / ON
S_MG1 = 11  # em.STATE_SIZE slots
S_MG2 = S_MG1 + em.STATE_SIZE
S_GB_LAG = S_MG2 + em.STATE_SIZE  # 2 slots
S_BRAKE_LAG = S_GB_LAG + 2  # 2 slots
S_SOC = S_BRAKE_LAG + 2  # fraction
S_V_RC = S_SOC + 1  # V
S_BATT_TEMP = S_V_RC + 1  # K
S_V_TERM = S_BATT_TEMP + 1  # V, terminal voltage of the last step (bus voltage for the machines)
S_ACCEL = S_V_TERM + 1  # m/s^2, last step (for load transfer)
S_DISTANCE = S_ACCEL + 1  # m
S_TIME = S_DISTANCE + 1  # s
STATE_SIZE = S_TIME + 1

# --- actuator commands -------------------------------------------------------------------------
C_ENGINE_TORQUE = 0  # N m, T_eng_des
C_FUEL_ON = 1  # 0/1
C_MG1_TORQUE = 2  # N m
C_MG2_TORQUE = 3  # N m
C_GEN_BRAKE = 4  # 0..1 engage command
C_BRAKE_TORQUE = 5  # N m, total friction brake torque demand at the wheels
COMMAND_NAMES = (
    "engine_torque_nm", "fuel_on", "mg1_torque_nm", "mg2_torque_nm", "gen_brake", "brake_torque_nm",
)
COMMAND_SIZE = len(COMMAND_NAMES)

# --- environment inputs ------------------------------------------------------------------------
E_GRADE = 0  # rise over run (0.05 = 5 %)
E_MU_ROAD = 1  # tyre-road friction limit
E_AMBIENT_K = 2
ENV_NAMES = ("grade", "mu_road", "ambient_temp_k")
ENV_SIZE = len(ENV_NAMES)

# --- outputs (one row per sample) --------------------------------------------------------------
OUTPUT_NAMES = (
    "time_s", "speed_mps", "accel_mps2", "distance_m", "wheel_torque_nm",
    "engine_speed_rad_s", "engine_torque_nm", "engine_mode", "fuel_rate_kg_s",
    "generator_speed_rad_s", "generator_torque_nm", "generator_power_w",
    "motor_speed_rad_s", "motor_torque_nm", "motor_power_w",
    "battery_power_w", "battery_voltage_v", "battery_current_a", "soc", "battery_temp_k",
    "battery_discharge_limit_w", "battery_charge_limit_w", "battery_limit_violation", "battery_power_infeasible",
    "gen_brake_torque_nm", "gen_brake_capacity_nm", "gen_brake_locked", "owc_torque_nm", "owc_locked",
    "front_brake_torque_nm", "rear_brake_torque_nm", "tyre_force_n", "tyre_slip", "front_normal_load_n",
    "mode", "numeric_fault",
)
O = {name: i for i, name in enumerate(OUTPUT_NAMES)}
O_TIME, O_SPEED, O_ACCEL, O_DISTANCE, O_WHEEL_TORQUE = 0, 1, 2, 3, 4
O_ENG_SPEED, O_ENG_TORQUE, O_ENG_MODE, O_FUEL_RATE = 5, 6, 7, 8
O_GEN_SPEED, O_GEN_TORQUE, O_GEN_POWER = 9, 10, 11
O_MOT_SPEED, O_MOT_TORQUE, O_MOT_POWER = 12, 13, 14
O_BATT_POWER, O_BATT_VOLTAGE, O_BATT_CURRENT, O_SOC, O_BATT_TEMP = 15, 16, 17, 18, 19
O_DIS_LIMIT, O_CHG_LIMIT, O_LIMIT_VIOLATION, O_POWER_INFEASIBLE = 20, 21, 22, 23
O_GB_TORQUE, O_GB_CAPACITY, O_GB_LOCKED, O_OWC_TORQUE, O_OWC_LOCKED = 24, 25, 26, 27, 28
O_FRONT_BRAKE, O_REAR_BRAKE, O_TYRE_FORCE, O_TYRE_SLIP, O_FRONT_LOAD = 29, 30, 31, 32, 33
O_MODE, O_NUMERIC_FAULT = 34, 35
OUTPUT_SIZE = len(OUTPUT_NAMES)

# --- operating modes (MODEL.md §5) ---------------------------------------------------------------
MODE_EV = 0
MODE_POSITIVE_SPLIT = 1
MODE_NEGATIVE_SPLIT = 2
MODE_PARALLEL = 3
MODE_REGEN = 4
MODE_NAMES = ("ev", "positive_split", "negative_split", "parallel", "regen")

# --- energy books (MODEL.md §7), J, accumulated since reset ---------------------------------------
BOOK_NAMES = (
    "fuel_chemical",  # in: fuel mass x LHV
    "battery_chemical",  # in: integral of OCV I (negative when the run charged the battery)
    "engine_loss", "mg1_loss", "mg2_loss", "battery_loss", "accessories",
    "generator_brake_slip", "one_way_clutch", "friction_brakes", "tyre_slip", "half_shaft_damping",
    "aero_drag", "rolling_resistance", "road_load_correction", "grade",
    "stored_initial",  # kinetic + spring + magnetic energy at reset
)
B = {name: i for i, name in enumerate(BOOK_NAMES)}
B_FUEL, B_BATT_CHEM = 0, 1
B_ENGINE_LOSS, B_MG1_LOSS, B_MG2_LOSS, B_BATT_LOSS, B_ACCESSORY = 2, 3, 4, 5, 6
B_GB_SLIP, B_OWC, B_BRAKES, B_TYRE, B_DAMPING = 7, 8, 9, 10, 11
B_AERO, B_ROLL, B_OTHER, B_GRADE = 12, 13, 14, 15
B_STORED_INITIAL = 16
BOOK_SIZE = len(BOOK_NAMES)
SINK_BOOKS = tuple(range(B_ENGINE_LOSS, B_GRADE + 1))
assert B["grade"] == B_GRADE and B["stored_initial"] == B_STORED_INITIAL
