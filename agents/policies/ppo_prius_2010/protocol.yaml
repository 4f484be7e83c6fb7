training_cycles:
- stop_and_go
- synthetic
- synthetic
- synthetic
training_note: '''synthetic'': a fresh random cycle each episode, drawn from the run''s
  random stream'
validation_cycles:
- synthetic:1001
- synthetic:1002
- synthetic:1003
- synthetic:1004
- synthetic:1005
- synthetic:1006
test_cycles:
- ftp75
- udds
- hwfet
- wltc
- nedc
test_held_out:
  ftp75:
    held_out: true
  udds:
    held_out: true
  hwfet:
    held_out: true
  wltc:
    held_out: true
  nedc:
    held_out: true
