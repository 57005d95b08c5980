# Set A of van Donge (2020): an EMD set tuned earlier for the AH-64 Apache short-period mode,
# flown on the CH-47 in the Desdemona experiment. Second-order surge and heave high-passes, no tilt
# coordination.
name: emd-ah64
description: EMD-tuned set for the AH-64 short-period mode (set A)
source: van Donge (2020), TU Delft MSc thesis, washout table
surge:
  gain: 0.3
  high_pass: {order: 2, natural_frequency: 1.25, damping: 1.0}
tilt_coordination: null
heave:
  gain: 0.8
  high_pass: {order: 2, natural_frequency: 1.2, damping: 1.0}
pitch:
  gain: 1.0
  high_pass: {order: 2, natural_frequency: 0.2, damping: 1.0}
