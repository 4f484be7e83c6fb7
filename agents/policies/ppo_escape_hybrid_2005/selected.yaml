timesteps: 200000
failed: 0
soc_corrected_l_per_100km: 6.847659887917555
validation_cycles:
- synthetic:1001
- synthetic:1002
- synthetic:1003
- synthetic:1004
- synthetic:1005
- synthetic:1006
