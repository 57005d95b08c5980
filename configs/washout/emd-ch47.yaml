# Set C of van Donge (2020): tuned with the Eigenmode Distortion method for the CH-47 at 20 kt,
# flown in the Desdemona experiment. Dampings not printed in the thesis are 1.0 (SRS default).
name: emd-ch47
description: EMD-tuned set for the CH-47 (set C)
source: van Donge (2020), TU Delft MSc thesis, washout table
surge:
  gain: 0.4
  high_pass: {order: 3, natural_frequency: 1.2, damping: 1.0, break_frequency: 0.6}
tilt_coordination: {natural_frequency: 0.5, damping: 1.0, rate_limit_deg_s: 3.0}
heave:
  gain: 0.5
  high_pass: {order: 3, natural_frequency: 1.0, damping: 0.9, break_frequency: 0.8}
pitch:
  gain: 0.8
  high_pass: {order: 2, natural_frequency: 0.5, damping: 1.0}
