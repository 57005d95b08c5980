# Alternative vestibular perception model: Young & Meiry otolith, Hosman & van der Vaart canal.
# Each channel: P(s) = gain * s^differentiations * prod(1 + tau_lead s) / prod(1 + tau_lag s).
# Schema: configs/perception/README.md; theory and sources: docs/perception.md.
name: young-meiry
description: >-
  Otolith model of Young and Meiry (1968) (the one Reid and Nahon use), semicircular-canal model
  of Hosman and van der Vaart (1978) driven by pitch rate, thresholds of Reid and Nahon (1985).
source: >-
  L. R. Young and J. L. Meiry, "A Revised Dynamic Otolith Model", Aerospace Medicine 39 (1968)
  606-608; R. J. A. W. Hosman and J. C. van der Vaart, "Vestibular Models and Thresholds of Motion
  Perception. Results of Tests in a Flight Simulator", Delft University of Technology, Report
  LR-265 (1978); L. D. Reid and M. A. Nahon, "Flight Simulation Motion-Base Drive Algorithms",
  UTIAS Reports 296, 297, 307 (1985-86) (thresholds).
channels:
  q:
    organ: semicircular canals (pitch rate -> perceived pitch rate)
    # Hosman's canal model acts on angular acceleration, (1 + 0.11 s)/((1 + 5.9 s)(1 + 0.005 s));
    # driven by rate it gains one s, and the gain 5.9 s makes its mid band unity.
    gain: 5.9
    differentiations: 1
    lead_time_constants_s: [0.11]        # tau_L [s]
    lag_time_constants_s: [5.9, 0.005]   # tau_1, tau_2 [s]
    threshold_deg_s: 3.6                 # [deg/s] (Reid & Nahon 1985)
    source: Hosman & van der Vaart (1978), semicircular-canal model; threshold Reid & Nahon (1985)
  fx:
    organ: otoliths (surge specific force -> perceived surge specific force)
    # Young & Meiry: 1.5 (s + 0.076) / ((s + 0.19)(s + 1.5)) in time-constant form
    gain: 0.4
    differentiations: 0
    lead_time_constants_s: [13.2]        # tau_a [s]
    lag_time_constants_s: [5.33, 0.66]   # tau_L, tau_S [s]
    threshold_m_s2: 0.17                 # [m/s^2] (Reid & Nahon 1985)
    source: Young & Meiry (1968), otolith model; threshold Reid & Nahon (1985)
  fz:
    organ: otoliths (heave specific force -> perceived heave specific force)
    gain: 0.4
    differentiations: 0
    lead_time_constants_s: [13.2]
    lag_time_constants_s: [5.33, 0.66]
    threshold_m_s2: 0.28                 # [m/s^2] (Reid & Nahon 1985)
    source: Young & Meiry (1968), otolith model; threshold Reid & Nahon (1985)
  # Lateral-directional channels (used only to judge six-axis cues): the same canal model for roll
  # and yaw rate, the same otolith model for sway. Thresholds roll rate 3.0 deg/s, yaw rate
  # 2.6 deg/s, sway specific force 0.17 m/s^2 as quoted from Reid & Nahon (1985); unverified.
  p:
    organ: semicircular canals (roll rate -> perceived roll rate)
    gain: 5.9
    differentiations: 1
    lead_time_constants_s: [0.11]
    lag_time_constants_s: [5.9, 0.005]
    threshold_deg_s: 3.0                 # [deg/s] (Reid & Nahon 1985; unverified)
    source: Hosman & van der Vaart (1978), semicircular-canal model; threshold Reid & Nahon (1985), unverified
  r:
    organ: semicircular canals (yaw rate -> perceived yaw rate)
    gain: 5.9
    differentiations: 1
    lead_time_constants_s: [0.11]
    lag_time_constants_s: [5.9, 0.005]
    threshold_deg_s: 2.6                 # [deg/s] (Reid & Nahon 1985; unverified)
    source: Hosman & van der Vaart (1978), semicircular-canal model; threshold Reid & Nahon (1985), unverified
  fy:
    organ: otoliths (sway specific force -> perceived sway specific force)
    gain: 0.4
    differentiations: 0
    lead_time_constants_s: [13.2]
    lag_time_constants_s: [5.33, 0.66]
    threshold_m_s2: 0.17                 # [m/s^2] (Reid & Nahon 1985; unverified)
    source: Young & Meiry (1968), otolith model; threshold Reid & Nahon (1985), unverified
