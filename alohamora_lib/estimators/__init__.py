"""Attitude estimators, one a module, all called alike.

Every estimator takes time ``t`` ``(N,)`` in s (strictly increasing), body rates ``gyro``
``(N, 3)`` in rad/s and specific force ``accel`` ``(N, 3)`` in m/s² (body frame, pointing
**up** at rest), positionally; everything else is keyword-only: ``params=`` (an :class:`EstimatorParams`, every
tunable of every estimator in one frozen dataclass), ``initial=`` (the
body-to-world attitude at ``t[0]``; by default the accelerometer tilt of the first sample
with yaw 0) and ``valid=`` (``(N,)`` bool, False where the gyro is known to be wrong: its
rate is taken as zero there) among it. Each returns a body-to-world
:class:`~scipy.spatial.transform.Rotation` of length N, and refuses inputs of other shapes,
NaN/Inf or a ``t`` that does not increase with an ``AlohamoraDataError``.
:data:`ESTIMATORS` lists them.
"""
from .common import alpha_for, tilt_from_gravity, time_constant
from .bias import learn_gyro_bias
from .params import (BIAS_MODES, COURSE_ALPHA, COURSE_BETA, COURSE_KI, COURSE_KP, COURSE_PARAMS, COURSE_TAU, DEFAULT_BETA,
                     DEFAULT_BIAS, DEFAULT_GATE, DEFAULT_KI, DEFAULT_KP, DEFAULT_PARAMS, DEFAULT_TAU, FAULT_TAU,
                     EstimatorParams)
from .complementary import complementary, complementary_euler, complementary_from_gyro, complementary_offline
from .gyro import integrate_gyro, integrate_gyro_euler
from .madgwick import madgwick
from .mahony import mahony
from .inertial import inertial
from .registry import DEFAULT_ESTIMATOR, ESTIMATORS, METHODS, Estimator, estimator
from .rest import gyro_bias_at_rest, online_gyro_bias, rest_mask
from .tilt import accel_tilt

__all__ = ["BIAS_MODES", "COURSE_ALPHA", "COURSE_BETA", "COURSE_KI", "COURSE_KP", "COURSE_PARAMS", "COURSE_TAU",
           "DEFAULT_BETA", "DEFAULT_BIAS", "DEFAULT_ESTIMATOR", "DEFAULT_GATE", "DEFAULT_KI", "DEFAULT_KP",
           "DEFAULT_PARAMS", "DEFAULT_TAU", "ESTIMATORS", "Estimator", "EstimatorParams", "FAULT_TAU", "METHODS",
           "accel_tilt", "alpha_for", "complementary", "complementary_euler", "complementary_from_gyro",
           "complementary_offline", "estimator", "gyro_bias_at_rest", "inertial", "integrate_gyro",
           "integrate_gyro_euler", "learn_gyro_bias", "madgwick", "mahony", "online_gyro_bias", "rest_mask",
           "tilt_from_gravity", "time_constant"]
