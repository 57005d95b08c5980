"""emdopt: Eigenmode Distortion (EMD) analysis and optimising tuning of motion cueing."""

from __future__ import annotations

__version__ = "0.1.0"
