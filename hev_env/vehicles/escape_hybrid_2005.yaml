# 2005 Ford Escape Hybrid FWD: the test vehicle of Syed et al., IEEE TVT 55(6), 2006 (tested at 1820 kg).
# Every value names its source: [docs/vehicles.md §A] etc. refer to the sections of docs/vehicles.md
# (public figures with their original sources). EST marks a value derived or chosen by us, with the
# reasoning. Much of this vehicle was never published (docs/vehicles.md §D); those values are
# physically reasoned estimates, several scaled from the better documented Prius Gen 3 (prius_2010.yaml).
# The engine and machine maps come from scripts/make_vehicle_maps.py (run it to see how).
name: escape_hybrid_2005
description: Ford Escape Hybrid FWD (2005), 2.3 L Atkinson I4, 70 kW MG2, 28 kW MG1, NiMH 330 V 5.5 Ah

vehicle:
  test_mass_kg: 1820                  # Syed et al. 2006, Sec. III-B [docs/vehicles.md §A]
  air_density_kg_m3: 1.204            # 20 C, 101.325 kPa
  drag_coefficient: 0.40              # EST: NOT FOUND for the 2005 body; a boxy compact SUV (the 2016 Escape, a sleeker body, is 0.355 [docs/vehicles.md §A])
  frontal_area_m2: 2.70               # EST: 0.85 x width 1.78 m x height 1.79 m [docs/vehicles.md §A, L x W x H]
  rolling_coeff: 0.0090               # EST: NOT FOUND; all-season P235/70R16 SUV tyres
  rolling_speed_coeff_s_per_m: 0.0    # k_v: speed dependence folded into b1/b2 (none here)
  rolling_constant: 1.0               # C_v
  surface_rolling_coeff: 0.0          # docs/model.md, road load: the paper's road-surface term, default 0
  b0_n: 30.0                          # road-load correction, calibrated (README): drag the model leaves out (brake-pad drag, wheel bearings, seals)
  b1_n_per_m_s: 0.0
  b2_n_per_m2_s2: 0.0
  wheelbase_m: 2.619                  # 103.1 in [docs/vehicles.md §A]
  cg_height_m: 0.68                   # EST: compact SUV
  front_static_load_share: 0.58       # EST: transverse front engine and transaxle, battery under the cargo floor

wheels:
  rolling_radius_m: 0.355             # EST: unloaded 0.368 m for P235/70R16 [docs/vehicles.md §A], minus ~3.5 % loaded
  front_wheel_inertia_kg_m2: 1.4      # EST: 16 in steel wheel + SUV tyre + disc and half shaft
  rear_wheel_inertia_kg_m2: 1.2       # EST: per rear wheel, rolls with the car
  magic_formula_b: 10.0               # EST: typical dry-road longitudinal Magic Formula (Pacejka)
  magic_formula_c: 1.9
  magic_formula_e: 0.97
  relaxation_length_m: 0.35           # EST: SUV tyre, 0.2-0.5 m range (Pacejka)
  low_speed_damping_n_s_per_m: 2200   # EST: half of critical for the tread spring and wheel at standstill
  low_speed_damping_fade_m_s: 1.0     # EST

half_shafts:
  stiffness_nm_per_rad: 5000          # EST: ~10 000 N m/rad per shaft; the K_s of docs/model.md (half shafts) acts on the summed twist of both
  damping_nm_s_per_rad: 30            # EST: about 10 % of critical for the driveline shuffle mode

engine:
  inertia_kg_m2: 0.20                 # EST: NOT FOUND; 2.3 L four with a light flywheel (the Prius 1.8 L model value is 0.18)
  idle_speed_rpm: 1000                # EST: NOT FOUND
  firing_speed_rpm: 800               # EST
  stall_speed_rpm: 500                # EST
  max_speed_rpm: 6250                 # EST: peak power at 6000 rpm [docs/vehicles.md §A], small margin above
  fuel_lhv_mj_per_kg: 42.6            # US EPA gasoline, lower heating value [docs/vehicles.md §E5]
  fuel_density_kg_per_l: 0.745        # [docs/vehicles.md §E5]
  torque_lag:                         # EST: manifold filling and torque build-up of a port-injected engine
    order: 1
    time_constant_s: 0.15
  thermal:                            # lumped coolant and block, docs/model.md §2.4 [docs/vehicles.md §F1]
    heat_capacity_kj_per_k: 85          # EST: FASTSim's fitted 2.0 L Sonata HEV, 72.1 kJ/K (MODEL), by displacement, with the coolant loop
    heat_share: 0.45                  # EST: of the waste heat into the mass, between FASTSim's 0.5 cap (MODEL) and a textbook coolant share
    ambient_conductance_w_per_k: 15   # EST: ADVISOR's 10 W/K engine-to-hood (MODEL) plus the bay's convection; a parked engine cools over hours
    thermostat_open_c: 85             # EST: no 2005 figure found; a typical 85 C thermostat
    thermostat_full_c: 95
    radiator_conductance_w_per_k: 1500  # EST: the radiator rejects the full-load heat some 20 K above the opening
    warm_temp_c: 87                   # EST: where this thermostat holds the mass at part load (Gen 3 Prius owners log 88-92 C at the sensor, 2nd); the maps are the warm engine's
    friction_temp_exponent: 3.3       # EST: friction x1.93 at 22 C (against 87 C), from oil viscosity (sqrt of a 0W-20's ratio, 2.8) and CO2MPAS's 2.4-2.5 (MODEL)
  max_torque:                         # EST: the 2ZR curve shape scaled to 129 lb-ft (175 N m) at 4500 rpm and 133 hp (99.2 kW, 158 N m) at 6000 rpm [docs/vehicles.md §A]
    speed_rpm: [1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5500, 6000]
    torque_nm: [128, 142, 150, 160, 167, 172, 174, 175, 171, 165, 158]
  friction_torque:                    # EST: FMEP 0.55 + 0.10 N + 0.025 N^2 bar (N in 1000 rpm) of a modern four-cylinder, see the script
    speed_rpm: [1000, 1200, 1400, 1600, 1800, 2000, 2200, 2400, 2600, 2800, 3000, 3200, 3400, 3600, 3800, 4000, 4200, 4400, 4600, 4800, 5000, 5200, 5400, 5600, 5800, 6000]
    torque_nm: [12.14, 12.7, 13.3, 13.93, 14.59, 15.29, 16.03, 16.8, 17.61, 18.46, 19.34, 20.26, 21.21, 22.2, 23.23, 24.29, 25.39, 26.52, 27.69, 28.9, 30.14, 31.41, 32.73, 34.08, 35.46, 36.88]
  fuel_map:                           # scripts/make_vehicle_maps.py: BSFC map of Engine_2rz_0410.m [docs/vehicles.md §B2, §C3] scaled by displacement 2261/1797 and to a peak brake efficiency of 0.360 (EST, see the script)
    speed_rpm: [1000, 1200, 1400, 1600, 1800, 2000, 2200, 2400, 2600, 2800, 3000, 3200, 3400, 3600, 3800, 4000, 4200, 4400, 4600, 4800, 5000, 5200, 5400, 5600, 5800, 6000]
    torque_nm: [0, 12.58, 25.16, 37.75, 50.33, 62.91, 75.49, 88.07, 100.7, 113.2, 125.8, 138.4, 151, 163.6, 176.1, 188.7]
    fuel_rate_g_per_s:
      - [0.09219, 0.181, 0.2699, 0.3587, 0.4476, 0.5075, 0.5826, 0.6434, 0.7193, 0.7948, 0.9031, 1.011, 1.132, 1.262, 1.371, 1.481]
      - [0.1141, 0.2203, 0.3266, 0.4328, 0.539, 0.609, 0.6991, 0.772, 0.8593, 0.9451, 1.069, 1.203, 1.335, 1.502, 1.631, 1.769]
      - [0.1379, 0.2612, 0.3845, 0.5078, 0.6311, 0.7077, 0.8123, 0.8968, 1.003, 1.093, 1.236, 1.385, 1.544, 1.731, 1.895, 2.056]
      - [0.1628, 0.3031, 0.4433, 0.5835, 0.7238, 0.8088, 0.9284, 1.025, 1.141, 1.243, 1.4, 1.568, 1.749, 1.953, 2.148, 2.34]
      - [0.188, 0.3453, 0.5026, 0.6598, 0.8171, 0.9099, 1.044, 1.158, 1.283, 1.411, 1.561, 1.749, 1.951, 2.151, 2.397, 2.611]
      - [0.2161, 0.3898, 0.5636, 0.7373, 0.9111, 1.015, 1.16, 1.292, 1.432, 1.575, 1.718, 1.925, 2.167, 2.369, 2.641, 2.889]
      - [0.245, 0.4352, 0.6253, 0.8155, 1.006, 1.116, 1.282, 1.428, 1.582, 1.741, 1.899, 2.108, 2.374, 2.594, 2.88, 3.138]
      - [0.2744, 0.481, 0.6877, 0.8943, 1.101, 1.223, 1.404, 1.564, 1.734, 1.908, 2.081, 2.289, 2.578, 2.818, 3.115, 3.366]
      - [0.308, 0.5302, 0.7525, 0.9747, 1.197, 1.33, 1.521, 1.702, 1.887, 2.076, 2.265, 2.491, 2.793, 3.053, 3.345, 3.616]
      - [0.3484, 0.5846, 0.8209, 1.057, 1.293, 1.438, 1.645, 1.848, 2.041, 2.246, 2.45, 2.695, 3.021, 3.302, 3.603, 3.911]
      - [0.3949, 0.6426, 0.8904, 1.138, 1.386, 1.546, 1.769, 1.997, 2.196, 2.417, 2.649, 2.901, 3.251, 3.553, 3.894, 4.226]
      - [0.4463, 0.7043, 0.9622, 1.22, 1.478, 1.656, 1.887, 2.148, 2.363, 2.601, 2.839, 3.123, 3.483, 3.79, 4.189, 4.565]
      - [0.4989, 0.7709, 1.043, 1.315, 1.587, 1.773, 2.014, 2.302, 2.533, 2.776, 3.043, 3.348, 3.717, 4.045, 4.47, 4.891]
      - [0.5557, 0.8412, 1.127, 1.412, 1.698, 1.892, 2.141, 2.467, 2.705, 2.965, 3.251, 3.592, 3.936, 4.32, 4.753, 5.222]
      - [0.6166, 0.918, 1.219, 1.521, 1.822, 2.012, 2.269, 2.625, 2.879, 3.143, 3.447, 3.825, 4.173, 4.6, 5.038, 5.558]
      - [0.6846, 1.001, 1.317, 1.634, 1.95, 2.134, 2.398, 2.786, 3.056, 3.352, 3.676, 4.062, 4.45, 4.883, 5.348, 5.898]
      - [0.7568, 1.088, 1.419, 1.75, 2.081, 2.266, 2.538, 2.937, 3.236, 3.58, 3.877, 4.302, 4.733, 5.171, 5.663, 6.243]
      - [0.8315, 1.177, 1.523, 1.869, 2.215, 2.391, 2.68, 3.089, 3.432, 3.814, 4.132, 4.564, 5.022, 5.463, 5.957, 6.567]
      - [0.9138, 1.274, 1.633, 1.993, 2.353, 2.518, 2.812, 3.243, 3.647, 4.004, 4.448, 4.833, 5.294, 5.759, 6.253, 6.921]
      - [0.9984, 1.372, 1.746, 2.12, 2.494, 2.647, 2.958, 3.41, 3.836, 4.212, 4.68, 5.085, 5.57, 6.034, 6.552, 7.279]
      - [1.086, 1.474, 1.862, 2.25, 2.637, 2.787, 3.105, 3.566, 4.028, 4.424, 4.895, 5.341, 5.85, 6.312, 6.825, 7.642]
      - [1.182, 1.583, 1.983, 2.384, 2.784, 2.93, 3.267, 3.738, 4.206, 4.638, 5.112, 5.577, 6.109, 6.618, 7.156, 8.01]
      - [1.279, 1.682, 2.085, 2.488, 2.892, 3.043, 3.392, 3.882, 4.368, 4.816, 5.308, 5.792, 6.344, 6.873, 7.432, 8.319]
      - [1.381, 1.786, 2.19, 2.594, 2.999, 3.155, 3.518, 4.026, 4.529, 4.995, 5.505, 6.006, 6.579, 7.127, 7.707, 8.627]
      - [1.489, 1.893, 2.297, 2.701, 3.106, 3.268, 3.643, 4.17, 4.691, 5.173, 5.702, 6.221, 6.814, 7.382, 7.982, 8.935]
      - [1.602, 2.005, 2.407, 2.81, 3.213, 3.381, 3.769, 4.313, 4.853, 5.352, 5.898, 6.435, 7.049, 7.636, 8.257, 9.243]

mg1:
  model: empirical
  inertia_kg_m2: 0.030                # EST: NOT FOUND; a 28 kW generator rotor (Prius MG1 model value 0.0226)
  max_speed_rpm: 13000                # EST: NOT FOUND; with the ratios below it caps the engine at 6000 rpm until about 75 mph, as Car and Driver reports [docs/vehicles.md §A]
  reference_voltage_v: 330            # nominal pack voltage [docs/vehicles.md §A]
  torque_envelope:                    # EST: 75 N m (1.5 x the reaction of the engine's peak torque, 175/a) up to 28 kW [docs/vehicles.md §A: 28 kW]
    speed_rpm: [0, 1000, 2000, 3000, 3565, 4000, 6000, 8000, 10000, 13000]
    torque_nm: [75, 75, 75, 75, 75, 66.8, 44.6, 33.4, 26.7, 20.6]
  switching_loss_share: 0.3           # EST
  torque_lag:
    order: 1
    time_constant_s: 0.01             # EST
  pmsm:                               # EST dq parameters of a ~30 kW IPM machine (used when model: pmsm_dq)
    pole_pairs: 4
    stator_resistance_ohm: 0.06
    d_inductance_h: 0.0008
    q_inductance_h: 0.0014
    pm_flux_linkage_wb: 0.065
    max_current_a: 250
    current_bandwidth_rad_s: 2000
    electrical_step_s: 0.00005
  loss_map:                           # scripts/make_vehicle_maps.py: from the ORNL 2010 Prius motor efficiency map of Motor_int.m [docs/vehicles.md §B2, §C3]; 0 N m column: ORNL 2004 Prius MG2 spin-loss test [§C4], torque and loss scaled (EST)
    speed_rpm: [0, 500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5500, 6000, 6500, 7000, 7500, 8000, 8500, 9000, 9500, 1e+04, 1.05e+04, 1.1e+04, 1.15e+04, 1.2e+04]
    torque_nm: [0, 3.75, 7.5, 11.25, 15, 18.75, 22.5, 26.25, 30, 33.75, 37.5, 41.25, 45, 48.75, 52.5, 56.25, 60, 63.75, 67.5, 71.25, 75]
    loss_w:
      - [0, 53.9, 107.8, 163.6, 228.4, 304.8, 381.1, 484.4, 596.2, 698.5, 847, 1036, 1192, 1390, 1680, 1886, 2017, 2148, 2482, 3101, 4533]
      - [3.35, 130.9, 184.8, 240.6, 305.4, 381.8, 458.1, 561.4, 673.2, 775.5, 924, 1113, 1269, 1467, 1757, 1963, 2094, 2225, 2559, 3178, 4610]
      - [7.401, 152.7, 215.1, 267.4, 340.1, 416.5, 492.9, 575, 666.4, 775.8, 957.3, 1080, 1283, 1440, 1689, 1963, 2185, 2596, 3029, 3844, 4229]
      - [12.15, 177.9, 258.6, 316.8, 390, 463.6, 551.6, 654.6, 805.6, 899.1, 1039, 1207, 1346, 1602, 1798, 2086, 2386, 2824, 3185, 3932, 4248]
      - [17.6, 196.3, 257.8, 345.9, 420.3, 505.3, 594.4, 700.4, 848.7, 936.6, 1051, 1200, 1322, 1566, 1658, 2079, 2394, 2931, 3295, 3872, 4075]
      - [23.75, 230.3, 317, 390.3, 455.8, 521.3, 611.2, 704.7, 853.3, 938.3, 1079, 1240, 1397, 1610, 1821, 2085, 2389, 2808, 3118, 3396, 3574]
      - [30.61, 255.1, 345.9, 405.8, 477.5, 547.2, 631.4, 707.4, 786.2, 922, 1066, 1219, 1432, 1570, 1812, 2029, 2282, 2577, 2729, 2880, 3032]
      - [38.16, 261.8, 374.8, 432.8, 504.2, 565.2, 649.4, 724.2, 814.9, 916.8, 1035, 1191, 1415, 1617, 1857, 1965, 2096, 2227, 2357, 2488, 2619]
      - [46.41, 294.8, 404.2, 454.7, 509.4, 573, 644.4, 726.8, 802.1, 902.4, 1003, 1201, 1375, 1632, 1860, 1993, 2126, 2259, 2392, 2525, 2658]
      - [55.36, 290.1, 392.7, 454.7, 483.3, 534.1, 605.2, 678.5, 791.2, 907.9, 1048, 1219, 1402, 1518, 1635, 1752, 1869, 1986, 2102, 2219, 2336]
      - [65.02, 341.1, 393.1, 436.6, 439.6, 516.7, 607, 693, 809.3, 969.3, 1121, 1233, 1345, 1457, 1569, 1681, 1793, 1905, 2017, 2130, 2242]
      - [75.37, 351.6, 427.2, 428.3, 473.9, 544.5, 667.7, 879.9, 1103, 1241, 1379, 1516, 1654, 1792, 1930, 2068, 2206, 2344, 2482, 2619, 2757]
      - [86.42, 415.8, 466.1, 451.2, 517, 581, 728.4, 959.9, 1246, 1402, 1557, 1713, 1869, 2025, 2180, 2336, 2492, 2648, 2803, 2959, 3115]
      - [98.18, 381.4, 443.9, 480.1, 537.4, 629.4, 857.1, 1080, 1234, 1389, 1543, 1697, 1851, 2006, 2160, 2314, 2469, 2623, 2777, 2932, 3086]
      - [110.6, 367.8, 445.8, 498.5, 578.7, 723.4, 959.9, 1120, 1280, 1440, 1600, 1760, 1920, 2080, 2240, 2400, 2560, 2720, 2880, 3040, 3200]
      - [123.8, 394, 505.3, 564, 672.5, 857.1, 1028, 1200, 1371, 1543, 1714, 1886, 2057, 2228, 2400, 2571, 2743, 2914, 3085, 3257, 3428]
      - [137.6, 428.4, 546.4, 623, 759.6, 1003, 1203, 1404, 1604, 1805, 2005, 2206, 2406, 2607, 2807, 3008, 3208, 3409, 3609, 3810, 4011]
      - [152.2, 455.2, 604.3, 707.6, 867.4, 1122, 1347, 1571, 1795, 2020, 2244, 2469, 2693, 2918, 3142, 3366, 3591, 3815, 4040, 4264, 4489]
      - [167.5, 481.9, 665.1, 773.6, 966.6, 1228, 1474, 1720, 1966, 2211, 2457, 2703, 2948, 3194, 3440, 3685, 3931, 4177, 4423, 4668, 4914]
      - [183.4, 499.1, 648.8, 803.7, 1037, 1297, 1556, 1815, 2075, 2334, 2593, 2853, 3112, 3372, 3631, 3890, 4150, 4409, 4668, 4928, 5187]
      - [200.1, 520.3, 673.7, 846, 1182, 1478, 1773, 2069, 2365, 2660, 2956, 3251, 3547, 3843, 4138, 4434, 4729, 5025, 5320, 5616, 5912]
      - [217.4, 562.3, 726.9, 945.4, 1299, 1624, 1948, 2273, 2598, 2922, 3247, 3572, 3896, 4221, 4546, 4871, 5195, 5520, 5845, 6169, 6494]
      - [235.5, 645.5, 792.3, 1036, 1381, 1726, 2071, 2416, 2762, 3107, 3452, 3797, 4142, 4488, 4833, 5178, 5523, 5868, 6214, 6559, 6904]
      - [254.2, 710.9, 893.3, 1130, 1507, 1884, 2260, 2637, 3014, 3391, 3767, 4144, 4521, 4898, 5274, 5651, 6028, 6405, 6781, 7158, 7535]
      - [273.7, 897.6, 1047, 1196, 1595, 1993, 2392, 2791, 3189, 3588, 3987, 4385, 4784, 5183, 5581, 5980, 6379, 6777, 7176, 7575, 7973]

mg2:
  model: empirical
  inertia_kg_m2: 0.040                # EST: NOT FOUND; a 70 kW traction rotor
  max_speed_rpm: 13000                # EST: NOT FOUND; 12 200 rpm at the 102 mph top speed [docs/vehicles.md §A] with the ratios below
  reference_voltage_v: 330            # [docs/vehicles.md §A]
  torque_envelope:                    # EST: 250 N m to a 2675 rpm corner, then 70 kW [docs/vehicles.md §A: 70 kW, peak in 3000-5000 rpm]
    speed_rpm: [0, 1000, 2000, 2675, 3000, 4000, 5000, 6000, 8000, 10000, 13000]
    torque_nm: [250, 250, 250, 250, 222.8, 167.1, 133.7, 111.4, 83.6, 66.8, 51.4]
  switching_loss_share: 0.3           # EST
  torque_lag:
    order: 1
    time_constant_s: 0.01             # EST
  pmsm:                               # EST dq parameters of a 70 kW IPM machine
    pole_pairs: 4
    stator_resistance_ohm: 0.035
    d_inductance_h: 0.0004
    q_inductance_h: 0.0009
    pm_flux_linkage_wb: 0.11
    max_current_a: 450
    current_bandwidth_rad_s: 2000
    electrical_step_s: 0.00005
  loss_map:                           # scripts/make_vehicle_maps.py: from the ORNL 2010 Prius motor efficiency map of Motor_int.m [docs/vehicles.md §B2, §C3]; 0 N m column: ORNL 2004 Prius MG2 spin-loss test [§C4], torque and loss scaled (EST)
    speed_rpm: [0, 500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5500, 6000, 6500, 7000, 7500, 8000, 8500, 9000, 9500, 1e+04, 1.05e+04, 1.1e+04, 1.15e+04, 1.2e+04]
    torque_nm: [0, 12.5, 25, 37.5, 50, 62.5, 75, 87.5, 100, 112.5, 125, 137.5, 150, 162.5, 175, 187.5, 200, 212.5, 225, 237.5, 250]
    loss_w:
      - [0, 179.7, 359.3, 545.3, 761.4, 1016, 1270, 1615, 1987, 2328, 2823, 3452, 3972, 4634, 5602, 6288, 6725, 7161, 8274, 1.034e+04, 1.511e+04]
      - [11.17, 436.3, 616, 802, 1018, 1273, 1527, 1871, 2244, 2585, 3080, 3709, 4229, 4891, 5858, 6545, 6981, 7418, 8531, 1.059e+04, 1.537e+04]
      - [24.67, 509.1, 717, 891.4, 1134, 1388, 1643, 1917, 2221, 2586, 3191, 3600, 4277, 4800, 5630, 6545, 7282, 8654, 1.01e+04, 1.281e+04, 1.41e+04]
      - [40.5, 593.1, 862, 1056, 1300, 1545, 1839, 2182, 2685, 2997, 3465, 4022, 4488, 5340, 5993, 6954, 7952, 9415, 1.062e+04, 1.311e+04, 1.416e+04]
      - [58.67, 654.5, 859.5, 1153, 1401, 1684, 1981, 2335, 2829, 3122, 3503, 4002, 4406, 5221, 5525, 6930, 7979, 9770, 1.098e+04, 1.291e+04, 1.358e+04]
      - [79.18, 767.6, 1057, 1301, 1519, 1738, 2037, 2349, 2844, 3128, 3596, 4133, 4656, 5366, 6071, 6948, 7963, 9359, 1.039e+04, 1.132e+04, 1.191e+04]
      - [102, 850.4, 1153, 1353, 1592, 1824, 2105, 2358, 2621, 3073, 3554, 4064, 4775, 5235, 6041, 6764, 7607, 8590, 9095, 9600, 1.011e+04]
      - [127.2, 872.7, 1249, 1443, 1681, 1884, 2165, 2414, 2716, 3056, 3448, 3969, 4716, 5391, 6189, 6549, 6985, 7422, 7858, 8295, 8731]
      - [154.7, 982.5, 1347, 1516, 1698, 1910, 2148, 2423, 2674, 3008, 3342, 4004, 4584, 5440, 6201, 6644, 7087, 7530, 7973, 8416, 8859]
      - [184.5, 966.9, 1309, 1516, 1611, 1780, 2017, 2262, 2637, 3026, 3494, 4063, 4672, 5062, 5451, 5840, 6230, 6619, 7008, 7398, 7787]
      - [216.7, 1137, 1310, 1455, 1465, 1722, 2023, 2310, 2698, 3231, 3736, 4110, 4483, 4857, 5230, 5604, 5978, 6351, 6725, 7098, 7472]
      - [251.2, 1172, 1424, 1428, 1580, 1815, 2226, 2933, 3676, 4136, 4595, 5055, 5514, 5974, 6434, 6893, 7353, 7812, 8272, 8731, 9191]
      - [288.1, 1386, 1554, 1504, 1723, 1937, 2428, 3200, 4153, 4672, 5191, 5710, 6230, 6749, 7268, 7787, 8306, 8825, 9344, 9864, 1.038e+04]
      - [327.3, 1271, 1480, 1600, 1791, 2098, 2857, 3600, 4114, 4629, 5143, 5657, 6172, 6686, 7200, 7714, 8229, 8743, 9257, 9772, 1.029e+04]
      - [368.8, 1226, 1486, 1662, 1929, 2411, 3200, 3733, 4266, 4800, 5333, 5866, 6400, 6933, 7466, 7999, 8533, 9066, 9599, 1.013e+04, 1.067e+04]
      - [412.6, 1313, 1684, 1880, 2242, 2857, 3428, 4000, 4571, 5142, 5714, 6285, 6857, 7428, 7999, 8571, 9142, 9714, 1.028e+04, 1.086e+04, 1.143e+04]
      - [458.8, 1428, 1821, 2077, 2532, 3342, 4011, 4679, 5347, 6016, 6684, 7353, 8021, 8690, 9358, 1.003e+04, 1.069e+04, 1.136e+04, 1.203e+04, 1.27e+04, 1.337e+04]
      - [507.3, 1517, 2014, 2359, 2891, 3740, 4489, 5237, 5985, 6733, 7481, 8229, 8977, 9725, 1.047e+04, 1.122e+04, 1.197e+04, 1.272e+04, 1.347e+04, 1.421e+04, 1.496e+04]
      - [558.2, 1606, 2217, 2579, 3222, 4095, 4914, 5733, 6552, 7371, 8190, 9009, 9828, 1.065e+04, 1.147e+04, 1.228e+04, 1.31e+04, 1.392e+04, 1.474e+04, 1.556e+04, 1.638e+04]
      - [611.4, 1664, 2163, 2679, 3458, 4322, 5187, 6051, 6916, 7780, 8645, 9509, 1.037e+04, 1.124e+04, 1.21e+04, 1.297e+04, 1.383e+04, 1.47e+04, 1.556e+04, 1.643e+04, 1.729e+04]
      - [666.9, 1734, 2246, 2820, 3941, 4926, 5912, 6897, 7882, 8867, 9853, 1.084e+04, 1.182e+04, 1.281e+04, 1.379e+04, 1.478e+04, 1.576e+04, 1.675e+04, 1.773e+04, 1.872e+04, 1.971e+04]
      - [724.7, 1874, 2423, 3151, 4329, 5412, 6494, 7577, 8659, 9741, 1.082e+04, 1.191e+04, 1.299e+04, 1.407e+04, 1.515e+04, 1.624e+04, 1.732e+04, 1.84e+04, 1.948e+04, 2.056e+04, 2.165e+04]
      - [784.9, 2152, 2641, 3452, 4603, 5753, 6904, 8055, 9205, 1.036e+04, 1.151e+04, 1.266e+04, 1.381e+04, 1.496e+04, 1.611e+04, 1.726e+04, 1.841e+04, 1.956e+04, 2.071e+04, 2.186e+04, 2.301e+04]
      - [847.4, 2370, 2978, 3767, 5023, 6279, 7535, 8791, 1.005e+04, 1.13e+04, 1.256e+04, 1.381e+04, 1.507e+04, 1.633e+04, 1.758e+04, 1.884e+04, 2.009e+04, 2.135e+04, 2.26e+04, 2.386e+04, 2.512e+04]
      - [912.3, 2992, 3491, 3987, 5315, 6644, 7973, 9302, 1.063e+04, 1.196e+04, 1.329e+04, 1.462e+04, 1.595e+04, 1.728e+04, 1.86e+04, 1.993e+04, 2.126e+04, 2.259e+04, 2.392e+04, 2.525e+04, 2.658e+04]

transmission:
  sun_teeth: 30                       # EST: NOT FOUND for the Ford/Aisin transaxle; THS uses 30/78 [docs/vehicles.md §B2]
  ring_teeth: 78
  motor_to_ring_ratio: 2.6            # EST: NOT FOUND; a THS-like MG2 reduction
  ring_to_axle_ratio: 3.7             # EST: NOT FOUND; with the above, MG2 12 200 rpm at 102 mph and MG1 13 000 rpm with the engine at 6000 rpm near 75 mph [docs/vehicles.md §A]
  carrier_inertia_kg_m2: 0.025        # EST
  sun_inertia_kg_m2: 0.003            # EST
  ring_side_inertia_kg_m2: 0.08       # EST: ring, counter shaft and final drive, referred to the ring
  mesh_efficiency: 0.965              # EST, calibrated (README): two loaded meshes ring to axle at about 0.98 each (0.985 a typical figure) [docs/vehicles.md §F2]
  spin_loss:                          # ORNL/TM-2006/423 Table 3.7, 2004 Prius: gears + planetary with MG1, oil at 25 C (PUB, via two transcriptions), x 0.8 [docs/vehicles.md §F2]
    axle_rpm: [0, 120, 243, 366, 484, 608, 731, 851, 972, 1095, 1215, 1335, 1460, 2000]
    loss_w: [0, 65.6, 145.8, 236, 328.2, 441.2, 561.1, 691.2, 832.9, 962.7, 1126, 1312, 1528, 2462]

generator_brake:                      # the paper's one-way generator brake (Eq. 12-13); numbers NOT FOUND
  capacity_nm: 150                    # EST: 3 x the MG1 reaction of the engine's peak torque in parallel mode
  friction_factor:                    # EST: static over kinetic friction of a wet clutch
    slip_rpm: [0, 10, 100]
    factor: [1.0, 0.85, 0.8]
  engage_time_constant_s: 0.1         # EST: tau_gb
  engage_max_slip_rpm: 50             # EST: the controller engages only below this MG1 speed

brakes:
  front_share: 0.70                   # EST: typical front bias (docs/model.md, brakes)
  max_torque_nm: 7500                 # EST: about 1.2 g at the test mass
  lag:
    order: 1
    time_constant_s: 0.08             # EST: hydraulic build-up

battery:
  capacity_ah: 5.5                    # [docs/vehicles.md §A, 2nd]
  open_circuit_voltage:               # EST: the Prius Gen 3 pack OCV [docs/vehicles.md §B2] per cell (168 cells), times 250 cells [docs/vehicles.md §A]
    soc: [0, 0.03704, 0.07407, 0.1111, 0.1481, 0.1852, 0.2222, 0.2593, 0.2963, 0.3333, 0.3704, 0.4074, 0.4444, 0.4815, 0.5185, 0.5556, 0.5926, 0.6296, 0.6667, 0.7037, 0.7407, 0.7778, 0.8148, 0.8519, 0.8889, 0.9259, 0.963, 1]
    voltage_v: [252.98, 290.18, 300.06, 303.99, 307.25, 310.13, 312.37, 314.42, 316.06, 317.49, 318.68, 319.6, 320.37, 321.06, 321.61, 322.05, 322.49, 322.92, 323.35, 323.75, 324.35, 325.39, 326.43, 328.07, 330.09, 333.36, 337.95, 346.76]
  ocv_temp_coeff_v_per_k: -0.075      # EST: NiMH about -0.3 mV/K per cell, 250 cells
  internal_resistance:                # EST: NOT FOUND; D-size high-power NiMH cells of ~2 mOhm, 250 in series (the Prius table's SOC shape, scaled to 0.50 Ohm at mid SOC)
    soc: [0, 0.03704, 0.07407, 0.1111, 0.1481, 0.1852, 0.2222, 0.2593, 0.2963, 0.3333, 0.3704, 0.4074, 0.4444, 0.4815, 0.5185, 0.5556, 0.5926, 0.6296, 0.6667, 0.7037, 0.7407, 0.7778, 0.8148, 0.8519, 0.8889, 0.9259, 0.963, 1]
    discharge_ohm: [0.5083, 0.5047, 0.5, 0.4965, 0.4929, 0.4882, 0.4846, 0.487, 0.4882, 0.4905, 0.4929, 0.4941, 0.4965, 0.4988, 0.5012, 0.5035, 0.5059, 0.5142, 0.5225, 0.5296, 0.5378, 0.5508, 0.565, 0.578, 0.591, 0.6253, 0.6596, 0.6939]
    charge_ohm: [0.5556, 0.5437, 0.5319, 0.5201, 0.5165, 0.5118, 0.5083, 0.5083, 0.5083, 0.5095, 0.513, 0.5165, 0.5201, 0.5236, 0.5272, 0.5307, 0.5343, 0.5414, 0.5485, 0.5591, 0.5745, 0.5898, 0.6064, 0.6265, 0.6454, 0.6832, 0.7258, 0.7683]
  resistance_activation_k: 3000       # EST: NiMH resistance roughly doubles from 25 C to 0 C
  reference_temp_c: 25
  rc_resistance_ohm: 0.10             # EST: polarisation branch, ~20 % of the ohmic resistance
  rc_capacitance_f: 400               # EST: 40 s time constant
  heat_capacity_j_per_k: 45000        # EST: 50 kg pack [docs/vehicles.md §A, 2nd] at ~0.9 kJ/(kg K)
  cooling_w_per_k: 25                 # EST: cabin-air fan cooling
  accessory_power_w: 650              # EST, calibrated (README): 12 V loads, inverter coolant pump and battery fan of a 2005 SUV on a dyno test, through the DC/DC converter
  coulombic_efficiency: 0.985        # EST: NiMH charge efficiency at mid SOC, between a module maker's 0.99 and NREL's 0.905 full-charge test [docs/vehicles.md §F3]
  discharge_power_max_w: 36000        # EST: NOT FOUND; ~110 A at 330 V, below the pack's maximum-power point
  charge_power_max_w: 30000           # EST: NOT FOUND
  power_limit_vs_soc:                 # EST: charge-sustaining window about 40-70 % (FASTSim's Ford C-MAX uses 0.4-0.8 [docs/vehicles.md §A])
    soc: [0.0, 0.30, 0.40, 0.70, 0.80, 1.0]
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
  warm_up_engine_on_below_c: 50       # EST: no Ford figure found; FASTSim's Sonata HEV uses 62 C (MODEL) [docs/vehicles.md §F1]
  warm_up_power_w: 5000              # EST: a light load that heats the catalyst and the coolant
