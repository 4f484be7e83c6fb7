timesteps: 600000
failed: 0
soc_corrected_l_per_100km: 6.452049815179298
validation_cycles:
- synthetic:1001
- synthetic:1002
- synthetic:1003
- synthetic:1004
