# The experiment's reposition manoeuvre (van Donge 2020; ADS-33E acceleration-deceleration MTE
# adapted for a cargo helicopter): stabilised hover, accelerate to about 30 kt, decelerate to a
# stable hover over the target 400 m further, height held; no wind or turbulence. Flown on the
# linear closed-loop model by a simulated pilot (speed on longitudinal cyclic, height on
# collective). The 20 kt model is flown between 0 and 30 kt, up to 20 kt from its trim point.
name: accel-decel
kind: accel-decel
description: hover - accelerate to 30 kt - decelerate to hover 400 m further, height held
duration_s: 70
step_s: 0.01
parameters:
  start_speed_kt: 0
  cruise_speed_kt: 30
  distance_m: 400
  accel_time_s: 20      # each of the acceleration and deceleration phases (raised-cosine profile)
  hover_before_s: 5
