"""Named constants, each stated once: physics, the course rig's sensor, and numerical thresholds."""
from __future__ import annotations

#: Standard gravity, m/s².
GRAVITY = 9.81
#: Largest count of the ArduIMU's 10-bit ADC (counts run 0 ... ADC_FULL_SCALE).
ADC_FULL_SCALE = 1023
#: The course rig's sample rate, Hz: the rate at which the handout's per-sample alpha is meant.
COURSE_RATE = 100.0
#: The course rig's sample period, s (``1 / COURSE_RATE``).
COURSE_DT = 1.0 / COURSE_RATE
#: An accelerometer reading shorter than this (m/s²) has no direction: free fall, or a zeroed sample.
ACCEL_NEAR_ZERO = 1e-9
#: Body rates beyond this (rad/s, ~2300 deg/s) are past what MEMS gyros report: probably deg/s.
IMPLAUSIBLE_RATE = 40.0
