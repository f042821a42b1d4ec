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
#: Readings beyond these are no sensor's and are refused (rad/s, m/s²): 140 times the widest MEMS
#: gyro's range (deg/s read as rad/s stays under 4000), and 1000 g.
MAX_SENSOR_RATE, MAX_SENSOR_ACCEL = 1e4, 1e4

# -- input limits (checked by :mod:`alohamora_lib.validate`, nowhere else) ------------------------
#: A recording's median accelerometer magnitude, as a multiple of :data:`GRAVITY`, lies in this band;
#: outside it the stated unit is wrong (a recording is refused, an estimator's input warns of g).
GRAVITY_BAND = (0.5, 2.0)
#: At rest the accelerometer's mean direction within this cosine of an axis's minus side reads -g there.
MINUS_G_COSINE = 0.8
#: The start over which the accelerometer's sign at rest is checked, s.
REST_START = 1.0
#: A step between IMU timestamps longer than this (s) is reported as a jump.
MAX_IMU_STEP = 0.1
#: A repair may drop at most this fraction of a file's samples (and must leave two); more is refused.
MAX_DROPPED_FRACTION = 0.5
#: Repeated timestamps on more than this fraction of the samples: the clock is coarser than the sampling.
COARSE_CLOCK_FRACTION = 0.05
#: Estimators' time with at least this many samples is a recording: a median step past
#: ``SAMPLE_PERIOD_RANGE`` warns of ms or µs.
MIN_RECORDING_SAMPLES = 10
#: A recording shorter than this (s) is estimated with a warning: the filters settle over a few of their
#: time constants (the default 2 s) and the gyro bias is learnt over the first seconds.
SHORT_RECORDING = 5.0
#: At rest the accelerometer reads 1 g (pointing up): its mean magnitude over the rest period must lie
#: within this fraction of :data:`GRAVITY` (the course sets read 0.986-1.0 g; the default data 1.0 g).
REST_GRAVITY_TOLERANCE = 0.25
#: Median sample period of an IMU or a motion-capture system, s: 20 µs (50 kHz) to 0.5 s (2 Hz).
SAMPLE_PERIOD_RANGE = (2e-5, 0.5)
#: The truth must cover at least this fraction of the IMU's samples (the course sets: 0.96-0.995).
MIN_OVERLAP = 0.5
#: Least agreement (cosine of gyro and Vicon body rates, 0-1) between the gyro and the truth
#: as stored; the course sets reach 0.67-0.97 (set 2 with its dropouts the lowest).
MIN_RATE_AGREEMENT = 0.3
#: A raw channel that holds one value over more samples than this is stuck, not measuring.
STUCK_SAMPLES = 500

#: The file ``synthesize`` writes into the default data's folder: a folder holding it is generated data.
SYNTHETIC_MARKER = ".alohamora-generated"
