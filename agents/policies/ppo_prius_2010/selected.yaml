timesteps: 250000
failed: 0
soc_corrected_l_per_100km: 3.6994479093751935
validation_cycles:
- synthetic:1001
- synthetic:1002
- synthetic:1003
- synthetic:1004
- synthetic:1005
- synthetic:1006
