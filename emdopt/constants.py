"""Physical constants, defined once."""

from __future__ import annotations

import math

GRAVITY = 9.81
"""Gravitational acceleration [m/s^2] (vehicle model and washout alike; EMD-REFERENCE sec. 1)."""

DEFAULT_TILT_RATE_LIMIT = math.radians(3.0)
"""Tilt-coordination rate limit [rad/s], below the pitch-rate perception threshold (sec. 3)."""

KNOT = 0.514444
"""One knot [m/s]."""
