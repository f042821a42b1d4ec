"""alohamora_lib: IMU attitude estimation against ground truth, for the Alohamora lessons and beyond.

Conventions: rotations map body to world, world z is up, Euler angles are ZYX
returned as ``[roll, pitch, yaw]``, quaternions are scalar-last ``[x, y, z, w]``,
units are s, rad/s and m/s².

Everything a lesson needs is here; display code lives in :mod:`alohamora_lib.viz`,
imported where it is drawn.
"""
from . import metrics
from .constants import COURSE_RATE, GRAVITY
from .data import Dataset, find_datasets, load_dataset, resolve_root
from .diagnostics import dropout_mask, gyro_dropouts, vicon_body_rate
from .errors import AlohamoraDataError, DataRepairWarning
from .estimators import (COURSE_ALPHA, COURSE_BETA, COURSE_KI, COURSE_KP, COURSE_TAU, DEFAULT_BETA, DEFAULT_BIAS,
                         DEFAULT_GATE, DEFAULT_KI, DEFAULT_KP, DEFAULT_TAU, ESTIMATORS, FAULT_TAU, METHODS, accel_tilt,
                         alpha_for, complementary, complementary_euler,
                         complementary_from_gyro, gyro_bias_at_rest, integrate_gyro, integrate_gyro_euler, madgwick,
                         mahony, online_gyro_bias, rest_mask, tilt_from_gravity, time_constant)
from .estimators import (COURSE_PARAMS, DEFAULT_ESTIMATOR, DEFAULT_PARAMS, EstimatorParams, complementary_offline,
                         inertial)
from .pipeline import euler_degrees, initial_attitude, params_for, run_estimators, score
from .preparation import prepare
from .prepared import Prepared
from .recording import load_recording, write_recording
from .repair import REPAIRED_ALPHA, REPAIRED_TAU
from .rotations import align_vectors_minimal, euler_zyx, from_euler_zyx, up_in_body

__version__ = "0.2.0"

__all__ = ["AlohamoraDataError", "COURSE_RATE", "COURSE_ALPHA", "COURSE_BETA", "COURSE_KI", "COURSE_KP",
           "COURSE_TAU", "DEFAULT_BETA", "DEFAULT_BIAS", "DEFAULT_GATE", "DEFAULT_KI", "DEFAULT_KP", "DEFAULT_TAU",
           "DataRepairWarning", "Dataset", "ESTIMATORS", "FAULT_TAU", "GRAVITY", "METHODS", "Prepared",
           "REPAIRED_ALPHA", "REPAIRED_TAU", "accel_tilt", "alpha_for", "complementary", "complementary_euler",
           "complementary_from_gyro", "euler_degrees", "find_datasets", "gyro_bias_at_rest", "initial_attitude",
           "integrate_gyro", "integrate_gyro_euler", "load_dataset", "load_recording", "madgwick", "mahony",
           "metrics", "online_gyro_bias", "prepare", "resolve_root", "rest_mask", "params_for", "run_estimators",
           "score", "tilt_from_gravity", "time_constant", "align_vectors_minimal", "dropout_mask", "euler_zyx",
           "from_euler_zyx", "gyro_dropouts", "up_in_body", "vicon_body_rate", "write_recording", "COURSE_PARAMS",
           "DEFAULT_ESTIMATOR", "DEFAULT_PARAMS", "EstimatorParams", "complementary_offline", "inertial"]
