# Vestibular perception model for the longitudinal cues (default set).
# Each channel: P(s) = gain * s^differentiations * prod(1 + tau_lead s) / prod(1 + tau_lag s).
# Schema: configs/perception/README.md; theory and sources: docs/perception.md.
name: telban-cardullo
description: >-
  Semicircular-canal and otolith models of Telban and Cardullo (2005), with the perception
  thresholds of Reid and Nahon (1985) that they also use.
source: >-
  R. J. Telban and F. M. Cardullo, "Motion Cueing Algorithm Development: Human-Centered Linear and
  Nonlinear Approaches", NASA CR-2005-213747 (2005), ch. 3 (vestibular models);
  L. D. Reid and M. A. Nahon, "Flight Simulation Motion-Base Drive Algorithms", Parts 1-3,
  UTIAS Reports 296, 297, 307 (1985-86) (thresholds).
channels:
  q:
    organ: semicircular canals (pitch rate -> perceived pitch rate)
    # 5.73 s (cupula long time constant) x 80 s (adaptation): unity gain in the mid band
    gain: 458.4
    differentiations: 2            # s^2: adaptation high-pass and the canal's rate washout
    lead_time_constants_s: [0.06]  # neural lead tau_L [s]
    lag_time_constants_s: [80.0, 5.73, 0.005]  # adaptation tau_a, long tau_1, short tau_2 [s]
    threshold_deg_s: 3.6           # pitch-rate threshold [deg/s] (Reid & Nahon 1985)
    source: Telban & Cardullo (2005), semicircular-canal model; threshold Reid & Nahon (1985)
  fx:
    organ: otoliths (surge specific force -> perceived surge specific force)
    gain: 0.4                      # K [-]
    differentiations: 0
    lead_time_constants_s: [10.0]  # tau_a [s]
    lag_time_constants_s: [5.0, 0.016]  # tau_L, tau_S [s]
    threshold_m_s2: 0.17           # surge specific-force threshold [m/s^2] (Reid & Nahon 1985)
    source: Telban & Cardullo (2005), otolith model (parameters of Hosman & van der Vaart 1978); threshold Reid & Nahon (1985)
  fz:
    organ: otoliths (heave specific force -> perceived heave specific force)
    gain: 0.4
    differentiations: 0
    lead_time_constants_s: [10.0]
    lag_time_constants_s: [5.0, 0.016]
    threshold_m_s2: 0.28           # heave specific-force threshold [m/s^2] (Reid & Nahon 1985)
    source: Telban & Cardullo (2005), otolith model (parameters of Hosman & van der Vaart 1978); threshold Reid & Nahon (1985)
  # Lateral-directional channels (used only to judge six-axis cues): the same canal model for roll
  # and yaw rate, the same otolith model for sway specific force. Thresholds roll rate 3.0 deg/s,
  # yaw rate 2.6 deg/s, sway specific force 0.17 m/s^2 as quoted from Reid & Nahon (1985) in the
  # motion-cueing literature; not checked against the original report (unverified).
  p:
    organ: semicircular canals (roll rate -> perceived roll rate)
    gain: 458.4
    differentiations: 2
    lead_time_constants_s: [0.06]
    lag_time_constants_s: [80.0, 5.73, 0.005]
    threshold_deg_s: 3.0           # roll-rate threshold [deg/s] (Reid & Nahon 1985; unverified)
    source: Telban & Cardullo (2005), semicircular-canal model (pitch parameters); threshold Reid & Nahon (1985), unverified
  r:
    organ: semicircular canals (yaw rate -> perceived yaw rate)
    gain: 458.4
    differentiations: 2
    lead_time_constants_s: [0.06]
    lag_time_constants_s: [80.0, 5.73, 0.005]
    threshold_deg_s: 2.6           # yaw-rate threshold [deg/s] (Reid & Nahon 1985; unverified)
    source: Telban & Cardullo (2005), semicircular-canal model (pitch parameters); threshold Reid & Nahon (1985), unverified
  fy:
    organ: otoliths (sway specific force -> perceived sway specific force)
    gain: 0.4
    differentiations: 0
    lead_time_constants_s: [10.0]
    lag_time_constants_s: [5.0, 0.016]
    threshold_m_s2: 0.17           # sway specific-force threshold [m/s^2] (Reid & Nahon 1985; unverified)
    source: Telban & Cardullo (2005), otolith model (surge parameters); threshold Reid & Nahon (1985), unverified
