# The chosen eigenmode alone, from trim: a short smooth (raised-cosine) pulse forces the state
# equation along a real vector of the mode's own invariant subspace, so the response starts at
# zero, stays a pure mode and decays with it; scaled so that the peak of its rate channel (rate:
# q, p, r, or dominant: the largest of these in the mode; pitch rate on a longitudinal model) is the
# stated amplitude (see configs/tasks/README.md).
name: mode-excitation
kind: mode-excitation
description: the fastest mode excited from trim, peak rate 3 deg/s
duration_s: 10
step_s: 0.01
parameters:
  mode: fastest
  peak_rate_deg_s: 3.0
  rate: dominant        # q, p, r or dominant
  pulse_s: 0.5          # length of the forcing pulse [s]
