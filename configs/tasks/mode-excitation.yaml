# Free response of the chosen eigenmode: initial condition along its eigenvector, scaled so that the
# peak pitch rate is the stated amplitude.
name: mode-excitation
kind: mode-excitation
description: free response of the fastest mode, peak pitch rate 3 deg/s
duration_s: 10
step_s: 0.01
parameters:
  mode: fastest
  peak_pitch_rate_deg_s: 3.0
