# Lateral-directional tuning problem for `emdopt tune --tuning lateral` (docs/tuning.md#six-axes):
# the Dutch roll of the six-axis Cessna 172 (JSBSim c172x, 100 kt, 4000 ft) on the SRS hexapod along
# an aileron doublet and the free response of the Dutch roll. The longitudinal channels are fixed at set C (emd-ch47); the roll, sway,
# roll-tilt and yaw gains and frequencies are free, their dampings fixed at the SRS default 1.0.
# --vehicle and --trim override the vehicle and trim named here.
name: lateral
description: c172x six-axis Dutch roll at 100 kt, SRS hexapod, aileron doublet and mode excitation
vehicle: c172x-6dof
trim_kt: 100
axes: all                 # the coupled six-axis vehicle, washout and cues (q, fx, fz, p, r, fy)
structure:
  surge_order: 3
  heave_order: 3
  tilt: true
  pitch: true
  sway_order: 3           # 0 (none), 1, 2 or 3, as surge_order
  roll_tilt: true         # roll tilt coordination (low-pass of fy onto roll)
  roll: true              # second-order roll-rate high-pass
  yaw_order: 2            # 0 (none), 1 (s/(s + w_b)) or 2 (second order, like pitch)
parameters:               # free: {min, max}; fixed: {fixed: value}; a lateral one not named is fixed
                          # at its default (LATERAL_DEFAULTS: the lateral channels of emd-ch47)
  # longitudinal channels: set C (van Donge 2020)
  surge.gain: {fixed: 0.4}
  surge.natural_frequency: {fixed: 1.2}     # rad/s
  surge.damping: {fixed: 1.0}
  surge.break_frequency: {fixed: 0.6}       # rad/s
  tilt.natural_frequency: {fixed: 0.5}      # rad/s
  tilt.damping: {fixed: 1.0}
  heave.gain: {fixed: 0.5}
  heave.natural_frequency: {fixed: 1.0}     # rad/s
  heave.damping: {fixed: 0.9}
  heave.break_frequency: {fixed: 0.8}       # rad/s
  pitch.gain: {fixed: 0.8}
  pitch.natural_frequency: {fixed: 0.5}     # rad/s
  pitch.damping: {fixed: 1.0}
  # lateral and directional channels: free gains and frequencies
  roll.gain: {min: 0.1, max: 1.0}
  roll.natural_frequency: {min: 0.1, max: 3.0}      # rad/s
  roll.damping: {fixed: 1.0}
  sway.gain: {min: 0.1, max: 1.0}
  sway.natural_frequency: {min: 0.2, max: 3.0}      # rad/s
  sway.damping: {fixed: 1.0}
  sway.break_frequency: {min: 0.05, max: 2.0}       # rad/s
  roll_tilt.natural_frequency: {min: 0.2, max: 3.0} # rad/s
  roll_tilt.damping: {fixed: 1.0}
  yaw.gain: {min: 0.1, max: 1.0}
  yaw.natural_frequency: {min: 0.1, max: 3.0}       # rad/s
  yaw.damping: {fixed: 1.0}
cost: perceived
objective: {modal: 1.0, task: 1.0}
perceived:
  perception: telban-cardullo   # has the lateral channels p, r (canals) and fy (otoliths)
  mode_channel: dominant        # scale each mode on the rotational cue it moves most (q, p or r) ...
  mode_amplitude_deg_s: 3.0     # ... to this peak rate [deg/s] (the Dutch roll: its roll or yaw rate)
  weights: {q: 1.0, fx: 1.0, fz: 1.0, p: 1.0, r: 1.0, fy: 1.0}
in_phase: true                  # no inverted cue in any of the six channels of the judged mode
weights: {q: 1.0, fx: 0.1, fz: 1.0, p: 1.0, r: 1.0, fy: 0.1}   # ratio cost (reported beside the perceived one)
modes:
  - {mode: Dutch roll, weight: 1.0}   # the fastest stable mode named Dutch roll in the band
platform: srs
tasks: [aileron-doublet, mode-excitation]   # the mode excitation flies the judged mode, scaled on its dominant rate
margin_m: 0.02
check_rates: false
tilt_rate_limit_deg_s: 3.0
roll_tilt_rate_limit_deg_s: 3.0       # limit on the roll tilt-coordination rate p_tc
step_s: 0.2
baselines: [emd-ch47, emd-ah64, desdemona]   # their lateral channels: docs/washout.md, shipped lateral settings
starts: {published: true, spread: 1, seed: 1}
# formulation numeric: the exact sensitivity recursions where they take the six washout inputs; until
# then a six-axis problem is built symbolic (one CasADi expression, differentiated by CasADi)
solver: {max_iter: 300, tol: 1.0e-6, hessian: exact, mu_strategy: monotone, mu_decrease: 0.05, formulation: numeric}
