# MOOG 6DOF2000E small electric hexapod, described by its per-DOF datasheet limits
# (MOOG 6DOF2000E datasheet). z is down: the heave acceleration limits -0.5 g / +0.7 g are entered as
# printed, in that frame. The lateral-directional limits (sway +/-0.259 m, 0.5 m/s, +/-0.6 g; roll
# +/-21 deg, 30 deg/s, 500 deg/s^2; yaw +/-22 deg, 40 deg/s, 400 deg/s^2) are the same datasheet
# table as reproduced in public integration code for this platform, whose surge, heave and pitch
# rows equal the ones above; they were not checked against a printed copy of the datasheet.
name: moog-6dof2000e
kind: box
description: MOOG 6DOF2000E electric hexapod, per-DOF limits
source: MOOG 6DOF2000E datasheet
axes:
  x: {min_m: -0.241, max_m: 0.259, max_velocity_m_s: 0.5, acceleration_m_s2: [-5.886, 5.886]}
  z: {min_m: -0.178, max_m: 0.178, max_velocity_m_s: 0.3, acceleration_m_s2: [-4.905, 6.867]}
  theta: {min_deg: -22, max_deg: 22, max_velocity_deg_s: 30, acceleration_deg_s2: [-500, 500]}
  y: {min_m: -0.259, max_m: 0.259, max_velocity_m_s: 0.5, acceleration_m_s2: [-5.886, 5.886]}
  phi: {min_deg: -21, max_deg: 21, max_velocity_deg_s: 30, acceleration_deg_s2: [-500, 500]}
  psi: {min_deg: -22, max_deg: 22, max_velocity_deg_s: 40, acceleration_deg_s2: [-400, 400]}
