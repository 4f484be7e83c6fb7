# Toyota Prius, third generation (ZVW30, MY2010, P410 transaxle), THS-II.
# Every value names its source: [docs/vehicles.md §B2] etc. are sections of docs/vehicles.md (public
# figures and their original sources). EST marks a value derived or chosen by us, with the reasoning.
# The engine and machine maps come from scripts/make_vehicle_maps.py (run it to see how).
name: prius_2010
description: Toyota Prius Gen 3 (2010), 1.8 L 2ZR-FXE, 60 kW MG2, NiMH 201.6 V 6.5 Ah

vehicle:
  test_mass_kg: 1531                  # EPA equivalent test weight class 3375 lb [docs/vehicles.md §B2, 2nd]
  air_density_kg_m3: 1.204            # 20 C, 101.325 kPa
  drag_coefficient: 0.25              # Toyota [docs/vehicles.md §B2]
  frontal_area_m2: 2.25               # EST: NOT FOUND; chosen with rolling_coeff so that the coast-down road load at 50 mph, with the transaxle's spin and the machines' no-load drag, is 9.1 hp [docs/vehicles.md §B2, §F2]
  rolling_coeff: 0.0064               # EST: low-rolling-resistance P195/65R15; with the area above, the 9.1 hp coast-down at 50 mph
  rolling_speed_coeff_s_per_m: 0.0    # k_v: speed dependence of rolling resistance folded into b1/b2 (none here)
  rolling_constant: 1.0               # C_v
  surface_rolling_coeff: 0.0          # docs/model.md, road load: the paper's road-surface term, default 0
  b0_n: 0.0                           # road-load correction, not used before calibration
  b1_n_per_m_s: 0.0
  b2_n_per_m2_s2: 0.0
  wheelbase_m: 2.70                   # Toyota 75-years page [docs/vehicles.md §B2]
  cg_height_m: 0.55                   # EST: typical for a mid-size hatchback
  front_static_load_share: 0.60       # EST: front-engine FWD hatchback with the battery under the rear seat

wheels:
  rolling_radius_m: 0.305             # EST: unloaded 0.317 m for P195/65R15 [docs/vehicles.md §B2], minus ~4 % for the loaded radius
  front_wheel_inertia_kg_m2: 0.9      # EST: 15 in wheel + tyre (FASTSim uses 0.815 per wheel [docs/vehicles.md §C2]) + disc and half shaft
  rear_wheel_inertia_kg_m2: 0.8       # EST: per rear wheel, rolls with the car
  magic_formula_b: 10.0               # EST: typical dry-road longitudinal Magic Formula (Pacejka), slip stiffness B C mu N ~ 19 N per unit slip per N
  magic_formula_c: 1.9
  magic_formula_e: 0.97
  relaxation_length_m: 0.30           # EST: passenger-car tyres 0.2-0.5 m (Pacejka)
  low_speed_damping_n_s_per_m: 1700   # EST: half of critical for the tread spring and wheel at standstill
  low_speed_damping_fade_m_s: 1.0     # EST: the damping fades out by 1 m/s, where the relaxation itself damps

half_shafts:
  stiffness_nm_per_rad: 4000          # EST: ~8000 N m/rad per shaft; docs/model.md's T_half = K_s theta (half shafts) acts on the summed twist of both, so K_s is half of it
  damping_nm_s_per_rad: 25            # EST: about 10 % of critical for the driveline shuffle mode

engine:
  inertia_kg_m2: 0.18                 # MODEL value "(unknown)" in Engine_2rz_0410.m [docs/vehicles.md §B2]
  idle_speed_rpm: 1000                # EST: NOT FOUND; THS runs the engine at about 1000 rpm when idling to warm up
  firing_speed_rpm: 800               # EST: fuel is injected once MG1 has spun it past this
  stall_speed_rpm: 500                # EST
  max_speed_rpm: 5400                 # EST: peak power at 5200 rpm [docs/vehicles.md §B2], small margin above
  fuel_lhv_mj_per_kg: 42.6            # US EPA gasoline, lower heating value [docs/vehicles.md §E5]
  fuel_density_kg_per_l: 0.745        # [docs/vehicles.md §E5]
  torque_lag:                         # EST: manifold filling and torque build-up of a port-injected engine
    order: 1
    time_constant_s: 0.15
  thermal:                            # lumped coolant and block, docs/model.md §2.4 [docs/vehicles.md §F1]
    heat_capacity_kj_per_k: 70          # EST: FASTSim's fitted 2.0 L Sonata HEV, 72.1 kJ/K (MODEL), by displacement, with the coolant loop
    heat_share: 0.6                   # EST: of the waste heat into the mass: 0.45 (between FASTSim's 0.5 cap, MODEL, and a textbook coolant share) plus the exhaust heat recirculation this engine has (PUB, repair manual)
    ambient_conductance_w_per_k: 15   # EST: ADVISOR's 10 W/K engine-to-hood (MODEL) plus the bay's convection; a parked engine cools over hours
    thermostat_open_c: 82             # Toyota engines of the era open at 80-84 C with 10 mm lift at 95 C (PUB; no page for the 2ZR-FXE)
    thermostat_full_c: 95
    radiator_conductance_w_per_k: 1500  # EST: the radiator rejects the full-load heat some 20 K above the opening
    warm_temp_c: 84                   # EST: where this thermostat holds the mass at part load (Gen 3 Prius owners log 88-92 C at the sensor, 2nd); the maps are the warm engine's
    friction_temp_exponent: 3.3       # EST: friction x1.88 at 22 C (against 84 C), from oil viscosity (sqrt of a 0W-20's ratio, 2.8) and CO2MPAS's 2.4-2.5 (MODEL)
  max_torque:                         # Engine_2rz_0410.m (MODEL) [docs/vehicles.md §B2]; 0 rpm point dropped
    speed_rpm: [1000, 1200, 1400, 1600, 1800, 2000, 2200, 2400, 2600, 2800, 3000, 3200, 3400, 3600, 3800, 4000, 4200, 4400, 4600, 4800, 5000, 5200]
    torque_nm: [105, 108, 112, 116, 120, 123, 127, 131, 133, 135, 137, 138, 140, 142, 142.5, 143, 141.5, 140, 139, 138, 136, 135]
  friction_torque:                    # EST: FMEP 0.55 + 0.10 N + 0.025 N^2 bar (N in 1000 rpm) of a modern four-cylinder, see the script
    speed_rpm: [1000, 1200, 1400, 1600, 1800, 2000, 2200, 2400, 2600, 2800, 3000, 3200, 3400, 3600, 3800, 4000, 4200, 4400, 4600, 4800, 5000, 5200]
    torque_nm: [9.653, 10.1, 10.57, 11.07, 11.6, 12.16, 12.74, 13.36, 14, 14.67, 15.37, 16.1, 16.86, 17.65, 18.46, 19.31, 20.18, 21.08, 22.01, 22.97, 23.95, 24.97]
  fuel_map:                           # scripts/make_vehicle_maps.py: BSFC map of Engine_2rz_0410.m [docs/vehicles.md §B2, §C3]; peak brake efficiency of this fuel map: 0.393 (LHV 42.6 MJ/kg)
    speed_rpm: [1000, 1200, 1400, 1600, 1800, 2000, 2200, 2400, 2600, 2800, 3000, 3200, 3400, 3600, 3800, 4000, 4200, 4400, 4600, 4800, 5000, 5200]
    torque_nm: [0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150]
    fuel_rate_g_per_s:
      - [0.06711, 0.1318, 0.1965, 0.2611, 0.3258, 0.3694, 0.4241, 0.4683, 0.5236, 0.5786, 0.6574, 0.7359, 0.8238, 0.9189, 0.9977, 1.078]
      - [0.08307, 0.1604, 0.2377, 0.315, 0.3924, 0.4433, 0.5089, 0.562, 0.6255, 0.688, 0.7784, 0.8755, 0.9718, 1.094, 1.188, 1.288]
      - [0.1004, 0.1901, 0.2799, 0.3696, 0.4594, 0.5152, 0.5913, 0.6528, 0.7298, 0.7953, 0.9, 1.008, 1.124, 1.26, 1.38, 1.497]
      - [0.1185, 0.2206, 0.3227, 0.4248, 0.5269, 0.5888, 0.6758, 0.7461, 0.8303, 0.9048, 1.019, 1.142, 1.273, 1.422, 1.564, 1.703]
      - [0.1369, 0.2514, 0.3658, 0.4803, 0.5948, 0.6624, 0.7603, 0.843, 0.9341, 1.027, 1.136, 1.273, 1.42, 1.566, 1.745, 1.901]
      - [0.1573, 0.2838, 0.4103, 0.5367, 0.6632, 0.7389, 0.8447, 0.9407, 1.043, 1.147, 1.251, 1.401, 1.578, 1.724, 1.922, 2.103]
      - [0.1783, 0.3168, 0.4552, 0.5937, 0.7321, 0.8127, 0.9331, 1.039, 1.152, 1.267, 1.382, 1.535, 1.728, 1.889, 2.096, 2.285]
      - [0.1997, 0.3502, 0.5006, 0.651, 0.8015, 0.8901, 1.022, 1.139, 1.262, 1.389, 1.515, 1.666, 1.877, 2.051, 2.268, 2.45]
      - [0.2242, 0.386, 0.5477, 0.7095, 0.8713, 0.9681, 1.107, 1.239, 1.373, 1.511, 1.649, 1.814, 2.033, 2.222, 2.435, 2.632]
      - [0.2536, 0.4256, 0.5976, 0.7696, 0.9415, 1.047, 1.197, 1.346, 1.486, 1.635, 1.784, 1.962, 2.199, 2.404, 2.623, 2.847]
      - [0.2875, 0.4678, 0.6481, 0.8285, 1.009, 1.126, 1.288, 1.454, 1.599, 1.759, 1.929, 2.112, 2.367, 2.587, 2.834, 3.076]
      - [0.3249, 0.5127, 0.7005, 0.8883, 1.076, 1.205, 1.374, 1.564, 1.72, 1.893, 2.066, 2.273, 2.536, 2.759, 3.049, 3.323]
      - [0.3632, 0.5612, 0.7592, 0.9572, 1.155, 1.291, 1.466, 1.675, 1.844, 2.021, 2.215, 2.437, 2.706, 2.944, 3.254, 3.56]
      - [0.4045, 0.6123, 0.8201, 1.028, 1.236, 1.377, 1.558, 1.796, 1.969, 2.158, 2.367, 2.615, 2.865, 3.145, 3.46, 3.801]
      - [0.4488, 0.6682, 0.8876, 1.107, 1.326, 1.465, 1.651, 1.911, 2.096, 2.288, 2.509, 2.784, 3.038, 3.348, 3.668, 4.046]
      - [0.4983, 0.7286, 0.9589, 1.189, 1.42, 1.553, 1.745, 2.028, 2.225, 2.44, 2.676, 2.957, 3.239, 3.555, 3.893, 4.294]
      - [0.5509, 0.7919, 1.033, 1.274, 1.515, 1.649, 1.847, 2.138, 2.355, 2.606, 2.822, 3.131, 3.445, 3.764, 4.122, 4.545]
      - [0.6053, 0.8571, 1.109, 1.361, 1.613, 1.741, 1.951, 2.249, 2.498, 2.776, 3.008, 3.323, 3.655, 3.977, 4.336, 4.78]
      - [0.6652, 0.9271, 1.189, 1.451, 1.713, 1.833, 2.047, 2.36, 2.655, 2.914, 3.238, 3.518, 3.854, 4.192, 4.552, 5.038]
      - [0.7268, 0.9989, 1.271, 1.543, 1.815, 1.927, 2.153, 2.483, 2.793, 3.066, 3.407, 3.701, 4.055, 4.393, 4.77, 5.299]
      - [0.7906, 1.073, 1.355, 1.638, 1.92, 2.029, 2.26, 2.596, 2.932, 3.22, 3.563, 3.888, 4.259, 4.595, 4.968, 5.563]
      - [0.8607, 1.152, 1.444, 1.735, 2.027, 2.133, 2.378, 2.721, 3.062, 3.376, 3.721, 4.06, 4.447, 4.818, 5.209, 5.831]

mg1:
  model: empirical
  inertia_kg_m2: 0.0226               # MODEL value of Motor_int.m [docs/vehicles.md §B2]
  max_speed_rpm: 13500                # openinverter P410 (cites ORNL) [docs/vehicles.md §B2]
  reference_voltage_v: 201.6          # EST: the maps hold at the boosted bus; the boost converter is not modelled, so they are referred to the nominal pack voltage
  torque_envelope:                    # EST: 0.7 x the MG2 curve (the source's convention for the generator), capped at 42 kW [docs/vehicles.md §B2]
    speed_rpm: [0, 1000, 2000, 3000, 4000, 5000, 6000, 8000, 10000, 12000, 13500]
    torque_nm: [140, 140, 140, 133.7, 100.3, 80.2, 66.8, 50.1, 40.1, 33.4, 29.7]
  switching_loss_share: 0.3           # EST: part of the inverter loss that scales with bus voltage
  torque_lag:                         # EST: current-loop and inverter response
    order: 1
    time_constant_s: 0.01
  pmsm:                               # EST dq parameters of a ~40 kW IPM machine (used when model: pmsm_dq)
    pole_pairs: 4
    stator_resistance_ohm: 0.05
    d_inductance_h: 0.0006
    q_inductance_h: 0.0011
    pm_flux_linkage_wb: 0.075
    max_current_a: 350
    current_bandwidth_rad_s: 2000
    electrical_step_s: 0.00005
  loss_map:                           # scripts/make_vehicle_maps.py: from the ORNL 2010 Prius motor efficiency map of Motor_int.m [docs/vehicles.md §B2, §C3]; 0 N m column: ORNL 2004 Prius MG2 spin-loss test [§C4]
    speed_rpm: [0, 500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5500, 6000, 6500, 7000, 7500, 8000, 8500, 9000, 9500, 1e+04, 1.05e+04, 1.1e+04, 1.15e+04, 1.2e+04]
    torque_nm: [0, 7, 14, 21, 28, 35, 42, 49, 56, 63, 70, 77, 84, 91, 98, 105, 112, 119, 126, 133, 140]
    loss_w:
      - [0, 100.6, 201.2, 305.4, 426.4, 568.9, 711.5, 904.2, 1113, 1304, 1581, 1933, 2225, 2595, 3137, 3521, 3766, 4010, 4634, 5788, 8461]
      - [6.254, 244.3, 345, 449.1, 570.1, 712.7, 855.2, 1048, 1257, 1448, 1725, 2077, 2368, 2739, 3281, 3665, 3910, 4154, 4777, 5932, 8605]
      - [13.81, 285.1, 401.5, 499.2, 634.9, 777.5, 920.1, 1073, 1244, 1448, 1787, 2016, 2395, 2688, 3153, 3665, 4078, 4846, 5655, 7175, 7894]
      - [22.68, 332.2, 482.7, 591.3, 727.9, 865.4, 1030, 1222, 1504, 1678, 1940, 2253, 2513, 2990, 3356, 3894, 4453, 5272, 5945, 7340, 7929]
      - [32.86, 366.5, 481.3, 645.6, 784.6, 943.2, 1109, 1307, 1584, 1748, 1961, 2241, 2467, 2924, 3094, 3881, 4468, 5471, 6150, 7227, 7607]
      - [44.34, 429.9, 591.7, 728.5, 850.8, 973.1, 1141, 1315, 1593, 1752, 2014, 2315, 2607, 3005, 3400, 3891, 4459, 5241, 5821, 6338, 6672]
      - [57.13, 476.2, 645.6, 757.6, 891.3, 1021, 1179, 1320, 1468, 1721, 1990, 2276, 2674, 2931, 3383, 3788, 4260, 4810, 5093, 5376, 5659]
      - [71.23, 488.7, 699.7, 808, 941.1, 1055, 1212, 1352, 1521, 1711, 1931, 2222, 2641, 3019, 3466, 3667, 3912, 4156, 4401, 4645, 4890]
      - [86.63, 550.2, 754.5, 848.8, 951, 1070, 1203, 1357, 1497, 1684, 1872, 2242, 2567, 3046, 3473, 3721, 3969, 4217, 4465, 4713, 4961]
      - [103.3, 541.5, 733, 848.8, 902.2, 996.9, 1130, 1267, 1477, 1695, 1957, 2275, 2616, 2834, 3053, 3271, 3489, 3707, 3925, 4143, 4361]
      - [121.4, 636.7, 733.8, 814.9, 820.5, 964.5, 1133, 1294, 1511, 1809, 2092, 2301, 2511, 2720, 2929, 3138, 3347, 3557, 3766, 3975, 4184]
      - [140.7, 656.3, 797.5, 799.5, 884.6, 1016, 1246, 1643, 2059, 2316, 2573, 2831, 3088, 3345, 3603, 3860, 4117, 4375, 4632, 4890, 5147]
      - [161.3, 776.2, 870, 842.2, 965, 1085, 1360, 1792, 2326, 2616, 2907, 3198, 3489, 3779, 4070, 4361, 4651, 4942, 5233, 5524, 5814]
      - [183.3, 712, 828.7, 896.2, 1003, 1175, 1600, 2016, 2304, 2592, 2880, 3168, 3456, 3744, 4032, 4320, 4608, 4896, 5184, 5472, 5760]
      - [206.5, 686.5, 832.1, 930.5, 1080, 1350, 1792, 2091, 2389, 2688, 2986, 3285, 3584, 3882, 4181, 4480, 4778, 5077, 5376, 5674, 5973]
      - [231.1, 735.5, 943.2, 1053, 1255, 1600, 1920, 2240, 2560, 2880, 3200, 3520, 3840, 4160, 4480, 4800, 5120, 5440, 5760, 6080, 6400]
      - [256.9, 799.7, 1020, 1163, 1418, 1872, 2246, 2620, 2995, 3369, 3743, 4117, 4492, 4866, 5240, 5615, 5989, 6363, 6738, 7112, 7486]
      - [284.1, 849.7, 1128, 1321, 1619, 2095, 2514, 2933, 3351, 3770, 4189, 4608, 5027, 5446, 5865, 6284, 6703, 7122, 7541, 7960, 8379]
      - [312.6, 899.6, 1242, 1444, 1804, 2293, 2752, 3210, 3669, 4128, 4586, 5045, 5504, 5962, 6421, 6880, 7338, 7797, 8256, 8714, 9173]
      - [342.4, 931.7, 1211, 1500, 1936, 2421, 2905, 3389, 3873, 4357, 4841, 5325, 5809, 6294, 6778, 7262, 7746, 8230, 8714, 9198, 9682]
      - [373.4, 971.3, 1258, 1579, 2207, 2759, 3310, 3862, 4414, 4966, 5517, 6069, 6621, 7173, 7724, 8276, 8828, 9380, 9931, 1.048e+04, 1.103e+04]
      - [405.8, 1050, 1357, 1765, 2424, 3031, 3637, 4243, 4849, 5455, 6061, 6667, 7273, 7880, 8486, 9092, 9698, 1.03e+04, 1.091e+04, 1.152e+04, 1.212e+04]
      - [439.6, 1205, 1479, 1933, 2578, 3222, 3866, 4511, 5155, 5799, 6444, 7088, 7733, 8377, 9021, 9666, 1.031e+04, 1.095e+04, 1.16e+04, 1.224e+04, 1.289e+04]
      - [474.6, 1327, 1667, 2110, 2813, 3516, 4220, 4923, 5626, 6329, 7033, 7736, 8439, 9142, 9846, 1.055e+04, 1.125e+04, 1.196e+04, 1.266e+04, 1.336e+04, 1.407e+04]
      - [510.9, 1676, 1955, 2233, 2977, 3721, 4465, 5209, 5953, 6698, 7442, 8186, 8930, 9674, 1.042e+04, 1.116e+04, 1.191e+04, 1.265e+04, 1.34e+04, 1.414e+04, 1.488e+04]

mg2:
  model: empirical
  inertia_kg_m2: 0.0226               # MODEL value of Motor_int.m [docs/vehicles.md §B2]
  max_speed_rpm: 13500                # openinverter P410 (cites ORNL) [docs/vehicles.md §B2]
  reference_voltage_v: 201.6          # EST: see mg1
  torque_envelope:                    # Motor_int.m max-torque curve (MODEL, 200 N m vs 207 published) [docs/vehicles.md §B2], 13500 rpm at constant power (EST)
    speed_rpm: [0, 500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5500, 6000, 6500, 7000, 7500, 8000, 8500, 9000, 9500, 10000, 10500, 11000, 11500, 12000, 13500]
    torque_nm: [200, 200, 200, 200, 200, 194, 186, 161, 142, 122, 103, 90, 77.5, 70, 63.5, 58, 52, 49, 45, 43, 40, 37.5, 34.3, 32.9, 31.8, 28.3]
  switching_loss_share: 0.3           # EST
  torque_lag:
    order: 1
    time_constant_s: 0.01             # EST
  pmsm:                               # EST dq parameters of a 60 kW IPM machine, 207 N m at 250 A [docs/vehicles.md §B2: 60 kW, 207 N m]
    pole_pairs: 4
    stator_resistance_ohm: 0.04
    d_inductance_h: 0.0004
    q_inductance_h: 0.0009
    pm_flux_linkage_wb: 0.10
    max_current_a: 400
    current_bandwidth_rad_s: 2000
    electrical_step_s: 0.00005
  loss_map:                           # scripts/make_vehicle_maps.py: from the ORNL 2010 Prius motor efficiency map of Motor_int.m [docs/vehicles.md §B2, §C3]; 0 N m column: ORNL 2004 Prius MG2 spin-loss test [§C4]
    speed_rpm: [0, 500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5500, 6000, 6500, 7000, 7500, 8000, 8500, 9000, 9500, 1e+04, 1.05e+04, 1.1e+04, 1.15e+04, 1.2e+04]
    torque_nm: [0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160, 170, 180, 190, 200]
    loss_w:
      - [0, 143.7, 287.5, 436.3, 609.2, 812.8, 1016, 1292, 1590, 1863, 2259, 2762, 3178, 3707, 4481, 5031, 5380, 5729, 6620, 8269, 1.209e+04]
      - [8.934, 349.1, 492.8, 641.6, 814.5, 1018, 1222, 1497, 1795, 2068, 2464, 2967, 3383, 3913, 4687, 5236, 5585, 5934, 6825, 8475, 1.229e+04]
      - [19.73, 407.2, 573.6, 713.1, 907.1, 1111, 1314, 1533, 1777, 2069, 2553, 2880, 3421, 3840, 4504, 5236, 5826, 6923, 8078, 1.025e+04, 1.128e+04]
      - [32.4, 474.5, 689.6, 844.7, 1040, 1236, 1471, 1746, 2148, 2398, 2772, 3218, 3590, 4272, 4795, 5563, 6362, 7532, 8493, 1.049e+04, 1.133e+04]
      - [46.94, 523.6, 687.6, 922.3, 1121, 1347, 1585, 1868, 2263, 2498, 2802, 3201, 3525, 4177, 4420, 5544, 6383, 7816, 8786, 1.032e+04, 1.087e+04]
      - [63.34, 614.1, 845.3, 1041, 1215, 1390, 1630, 1879, 2276, 2502, 2877, 3307, 3725, 4293, 4856, 5559, 6370, 7487, 8316, 9055, 9531]
      - [81.62, 680.3, 922.3, 1082, 1273, 1459, 1684, 1886, 2097, 2459, 2844, 3252, 3820, 4188, 4833, 5411, 6086, 6872, 7276, 7680, 8084]
      - [101.8, 698.1, 999.6, 1154, 1344, 1507, 1732, 1931, 2173, 2445, 2759, 3175, 3773, 4313, 4951, 5239, 5588, 5937, 6287, 6636, 6985]
      - [123.8, 786, 1078, 1213, 1359, 1528, 1718, 1938, 2139, 2406, 2674, 3203, 3667, 4352, 4961, 5315, 5670, 6024, 6379, 6733, 7087]
      - [147.6, 773.5, 1047, 1213, 1289, 1424, 1614, 1809, 2110, 2421, 2795, 3250, 3738, 4049, 4361, 4672, 4984, 5295, 5607, 5918, 6230]
      - [173.4, 909.5, 1048, 1164, 1172, 1378, 1619, 1848, 2158, 2585, 2989, 3288, 3587, 3885, 4184, 4483, 4782, 5081, 5380, 5679, 5978]
      - [201, 937.6, 1139, 1142, 1264, 1452, 1781, 2346, 2941, 3309, 3676, 4044, 4412, 4779, 5147, 5514, 5882, 6250, 6617, 6985, 7353]
      - [230.5, 1109, 1243, 1203, 1379, 1549, 1942, 2560, 3322, 3738, 4153, 4568, 4984, 5399, 5814, 6230, 6645, 7060, 7476, 7891, 8306]
      - [261.8, 1017, 1184, 1280, 1433, 1678, 2286, 2880, 3292, 3703, 4114, 4526, 4937, 5349, 5760, 6172, 6583, 6994, 7406, 7817, 8229]
      - [295, 980.7, 1189, 1329, 1543, 1929, 2560, 2986, 3413, 3840, 4266, 4693, 5120, 5546, 5973, 6400, 6826, 7253, 7679, 8106, 8533]
      - [330.1, 1051, 1347, 1504, 1793, 2286, 2743, 3200, 3657, 4114, 4571, 5028, 5485, 5942, 6400, 6857, 7314, 7771, 8228, 8685, 9142]
      - [367, 1142, 1457, 1661, 2026, 2674, 3208, 3743, 4278, 4813, 5347, 5882, 6417, 6952, 7486, 8021, 8556, 9091, 9625, 1.016e+04, 1.069e+04]
      - [405.9, 1214, 1611, 1887, 2313, 2992, 3591, 4189, 4788, 5386, 5985, 6583, 7182, 7780, 8379, 8977, 9576, 1.017e+04, 1.077e+04, 1.137e+04, 1.197e+04]
      - [446.5, 1285, 1774, 2063, 2578, 3276, 3931, 4586, 5242, 5897, 6552, 7207, 7862, 8518, 9173, 9828, 1.048e+04, 1.114e+04, 1.179e+04, 1.245e+04, 1.31e+04]
      - [489.1, 1331, 1730, 2143, 2766, 3458, 4150, 4841, 5533, 6224, 6916, 7608, 8299, 8991, 9682, 1.037e+04, 1.107e+04, 1.176e+04, 1.245e+04, 1.314e+04, 1.383e+04]
      - [533.5, 1388, 1796, 2256, 3153, 3941, 4729, 5517, 6306, 7094, 7882, 8670, 9459, 1.025e+04, 1.103e+04, 1.182e+04, 1.261e+04, 1.34e+04, 1.419e+04, 1.498e+04, 1.576e+04]
      - [579.8, 1499, 1938, 2521, 3464, 4329, 5195, 6061, 6927, 7793, 8659, 9525, 1.039e+04, 1.126e+04, 1.212e+04, 1.299e+04, 1.385e+04, 1.472e+04, 1.559e+04, 1.645e+04, 1.732e+04]
      - [627.9, 1721, 2113, 2762, 3682, 4603, 5523, 6444, 7364, 8285, 9205, 1.013e+04, 1.105e+04, 1.197e+04, 1.289e+04, 1.381e+04, 1.473e+04, 1.565e+04, 1.657e+04, 1.749e+04, 1.841e+04]
      - [678, 1896, 2382, 3014, 4019, 5023, 6028, 7033, 8037, 9042, 1.005e+04, 1.105e+04, 1.206e+04, 1.306e+04, 1.407e+04, 1.507e+04, 1.607e+04, 1.708e+04, 1.808e+04, 1.909e+04, 2.009e+04]
      - [729.8, 2394, 2793, 3189, 4252, 5315, 6379, 7442, 8505, 9568, 1.063e+04, 1.169e+04, 1.276e+04, 1.382e+04, 1.488e+04, 1.595e+04, 1.701e+04, 1.807e+04, 1.914e+04, 2.02e+04, 2.126e+04]

transmission:
  sun_teeth: 30                       # P410 power-split planetary [docs/vehicles.md §B2]
  ring_teeth: 78
  motor_to_ring_ratio: 2.636          # MG2 reduction planetary 58/22 [docs/vehicles.md §B2]
  ring_to_axle_ratio: 3.267           # total ring-to-axle reduction, repair manual [docs/vehicles.md §B2]
  carrier_inertia_kg_m2: 0.02         # EST: carrier, pinions, damper hub
  sun_inertia_kg_m2: 0.002            # EST
  ring_side_inertia_kg_m2: 0.05       # EST: ring gear, counter shaft and final drive, referred to the ring
  mesh_efficiency: 0.965              # EST, calibrated (README): two loaded meshes ring to axle at about 0.98 each (0.985 a typical figure) [docs/vehicles.md §F2]
  spin_loss:                          # ORNL/TM-2006/423 Table 3.7, 2004 Prius: gears + planetary with MG1, oil at 25 C (PUB, via two transcriptions), x 0.64 [docs/vehicles.md §F2]
    axle_rpm: [0, 120, 243, 366, 484, 608, 731, 851, 972, 1095, 1215, 1335, 1460, 2000]
    loss_w: [0, 52.48, 116.6, 188.8, 262.6, 353, 448.9, 553, 666.3, 770.2, 900.7, 1049, 1223, 1969]

generator_brake:                      # THS-II has no generator brake: zero capacity, never locks
  capacity_nm: 0.0
  friction_factor:
    slip_rpm: [0, 10, 100]
    factor: [1.0, 0.85, 0.8]
  engage_time_constant_s: 0.1
  engage_max_slip_rpm: 50

brakes:
  front_share: 0.70                   # EST: typical front bias of a FWD car (docs/model.md, brakes: most effort on the front)
  max_torque_nm: 6000                 # EST: about 1.3 g at the test mass
  lag:
    order: 1
    time_constant_s: 0.08             # EST: hydraulic build-up

battery:
  capacity_ah: 6.5                    # Battery_int.m, citing INL/EXT-13-28025 [docs/vehicles.md §B2]
  open_circuit_voltage:               # pack OCV, Battery_int.m (INL-derived) [docs/vehicles.md §B2]
    soc: [0, 0.03704, 0.07407, 0.1111, 0.1481, 0.1852, 0.2222, 0.2593, 0.2963, 0.3333, 0.3704, 0.4074, 0.4444, 0.4815, 0.5185, 0.5556, 0.5926, 0.6296, 0.6667, 0.7037, 0.7407, 0.7778, 0.8148, 0.8519, 0.8889, 0.9259, 0.963, 1]
    voltage_v: [170, 195, 201.64, 204.28, 206.47, 208.41, 209.91, 211.29, 212.39, 213.35, 214.15, 214.77, 215.29, 215.75, 216.12, 216.42, 216.71, 217, 217.29, 217.56, 217.96, 218.66, 219.36, 220.46, 221.82, 224.02, 227.1, 233.02]
  ocv_temp_coeff_v_per_k: -0.05       # EST: NiMH about -0.3 mV/K per cell, 168 cells
  internal_resistance:                # pack resistance, Battery_int.m [docs/vehicles.md §B2]
    soc: [0, 0.03704, 0.07407, 0.1111, 0.1481, 0.1852, 0.2222, 0.2593, 0.2963, 0.3333, 0.3704, 0.4074, 0.4444, 0.4815, 0.5185, 0.5556, 0.5926, 0.6296, 0.6667, 0.7037, 0.7407, 0.7778, 0.8148, 0.8519, 0.8889, 0.9259, 0.963, 1]
    discharge_ohm: [0.43, 0.427, 0.423, 0.42, 0.417, 0.413, 0.41, 0.412, 0.413, 0.415, 0.417, 0.418, 0.42, 0.422, 0.424, 0.426, 0.428, 0.435, 0.442, 0.448, 0.455, 0.466, 0.478, 0.489, 0.5, 0.529, 0.558, 0.587]
    charge_ohm: [0.47, 0.46, 0.45, 0.44, 0.437, 0.433, 0.43, 0.43, 0.43, 0.431, 0.434, 0.437, 0.44, 0.443, 0.446, 0.449, 0.452, 0.458, 0.464, 0.473, 0.486, 0.499, 0.513, 0.53, 0.546, 0.578, 0.614, 0.65]
  resistance_activation_k: 3000       # EST: NiMH resistance roughly doubles from 25 C to 0 C
  reference_temp_c: 25
  rc_resistance_ohm: 0.08             # EST: polarisation branch, ~20 % of the ohmic resistance
  rc_capacitance_f: 500               # EST: 40 s time constant
  heat_capacity_j_per_k: 45000        # EST: 110 lb pack [docs/vehicles.md §B2] (50 kg) at ~0.9 kJ/(kg K)
  cooling_w_per_k: 25                 # EST: cabin-air fan cooling
  accessory_power_w: 250              # EST, calibrated (README): 12 V loads on a dyno test, through the DC/DC converter (LED-era electronics, electric water pump)
  coulombic_efficiency: 0.985        # EST: NiMH charge efficiency at mid SOC, between a module maker's 0.99 and NREL's 0.905 full-charge test [docs/vehicles.md §F3]
  discharge_power_max_w: 21000        # observed discharge limit (scan tool) [docs/vehicles.md §B2]
  charge_power_max_w: 25000           # observed charge limit (scan tool) [docs/vehicles.md §B2]
  power_limit_vs_soc:                 # EST: the control window of about 40 % SOC [docs/vehicles.md §B1]
    soc: [0.0, 0.30, 0.40, 0.75, 0.85, 1.0]
    discharge_factor: [0.0, 0.0, 1.0, 1.0, 1.0, 1.0]
    charge_factor: [1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
  power_limit_vs_temp:                # EST: NiMH derates when cold and above 50 C
    temp_c: [-30, -10, 0, 10, 45, 55, 65]
    factor: [0.2, 0.5, 0.8, 1.0, 1.0, 0.5, 0.0]
  soc_min: 0.20                       # EST: hard limits (a run that leaves them has failed)
  soc_max: 0.90

driver:                               # the driver model (EST: tuned for RMS tracking below 0.1 m/s on the EPA cycles)
  speed_gain_per_s: 1.2               # acceleration asked per m/s of speed error
  integral_gain_per_s2: 0.15
  preview_s: 1.0                      # feed-forward of the target's acceleration over this horizon
  hold_brake_share: 0.3               # brake pedal that holds the car at a standstill target
  stop_speed_m_s: 0.3                 # below this with a zero target the driver holds the brake

control:                              # the low-level controller (EST: engineering choices)
  min_engine_request_w: 500              # a supervisory request below this is engine off (EV)
  engine_speed_bandwidth_rad_s: 6.0   # MG1's engine-speed loop
  engine_speed_damping_ratio: 1.0
  engine_speed_ramp_rpm_per_s: 1500   # how fast the engine speed target may move
  soc_engine_forced_on: 0.35          # below this SOC the engine runs, whatever is asked
  forced_charge_power_w: 8000         # and charges the battery with this on top of the drive
  regen_min_speed_m_s: 1.0            # regeneration fades out between these speeds towards a stop
  regen_full_speed_m_s: 3.0
  warm_up_engine_on_below_c: 40       # 2nd: a Gen 3 Prius runs its engine below 40 C coolant (owners' scan-tool logs) [docs/vehicles.md §F1]
  warm_up_power_w: 4000              # EST: a light load that heats the catalyst and the coolant
