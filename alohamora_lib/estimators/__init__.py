"""Attitude estimators, one a module, all called alike.

Every estimator takes time ``t`` ``(N,)`` in s (strictly increasing), body rates ``gyro``
``(N, 3)`` in rad/s and specific force ``accel`` ``(N, 3)`` in m/s² (body frame, pointing
**up** at rest), positionally; everything else is keyword-only, ``initial=`` (the
body-to-world attitude at ``t[0]``; by default the accelerometer tilt of the first sample
with yaw 0) and ``valid=`` (``(N,)`` bool, False where the gyro is known to be wrong: its
rate is taken as zero there) among it. Each returns a body-to-world
:class:`~scipy.spatial.transform.Rotation` of length N, and refuses inputs of other shapes,
NaN/Inf or a ``t`` that does not increase with an ``AlohamoraDataError``.
:data:`ESTIMATORS` lists them.
"""
from .common import tilt_from_gravity
from .bias import learn_gyro_bias
from .complementary import (COURSE_ALPHA, COURSE_TAU, DEFAULT_BIAS, DEFAULT_GATE, DEFAULT_TAU, FAULT_TAU, alpha_for,
                            complementary, complementary_euler, complementary_from_gyro, time_constant)
from .gyro import integrate_gyro, integrate_gyro_euler
from .madgwick import COURSE_BETA, DEFAULT_BETA, madgwick
from .mahony import COURSE_KI, COURSE_KP, DEFAULT_KI, DEFAULT_KP, mahony
from .inertial import COURSE_INERTIAL, DEFAULT_INERTIAL, InertialParams, inertial
from .registry import DEFAULT_ESTIMATOR, ESTIMATORS, METHODS, Estimator, estimator
from .rest import gyro_bias_at_rest, online_gyro_bias, rest_mask
from .tilt import accel_tilt

__all__ = ["COURSE_INERTIAL", "DEFAULT_ESTIMATOR", "DEFAULT_INERTIAL", "InertialParams", "inertial", "COURSE_ALPHA", "COURSE_BETA", "COURSE_KI", "COURSE_KP", "COURSE_TAU", "DEFAULT_BETA", "DEFAULT_BIAS", "DEFAULT_GATE", "DEFAULT_KI", "DEFAULT_KP",
           "DEFAULT_TAU", "ESTIMATORS", "Estimator", "FAULT_TAU", "METHODS", "accel_tilt", "alpha_for", "complementary",
           "complementary_euler", "complementary_from_gyro", "estimator", "gyro_bias_at_rest", "integrate_gyro",
           "integrate_gyro_euler", "learn_gyro_bias",
           "madgwick", "mahony", "online_gyro_bias", "rest_mask", "tilt_from_gravity", "time_constant"]
