"""Madgwick's gradient-descent attitude filter (IMU form: gyro and accelerometer, no magnetometer).

S. O. H. Madgwick, *An efficient orientation filter for inertial and inertial/magnetic
sensor arrays* (2010); Madgwick, Harrison & Vaidyanathan, ICORR 2011.

Conventions (as everywhere in the library): the quaternion :math:`q` maps **body to
world**, world z points **up**, and a still accelerometer reads :math:`+g` along the
body's "up". The code works on Hamilton quaternions written scalar-first,
:math:`q = (w, x, y, z)`, because that is how the algebra below is written; the result is
handed back as a scipy :class:`~scipy.spatial.transform.Rotation` (scalar-last ``[x, y, z, w]``).

The idea
--------
The gyro alone gives the quaternion rate

.. math:: \\dot q_\\omega = \\tfrac12\\, q \\otimes (0, \\omega)

(:math:`\\omega` in the body frame, so it multiplies on the right), which drifts. Gravity
fixes roll and pitch: if :math:`q` were right, world up :math:`g = (0, 0, 0, 1)` seen in the
body, :math:`q^* \\otimes g \\otimes q`, would equal the measured direction
:math:`\\hat a = a / \\lVert a \\rVert`. Madgwick measures the disagreement with

.. math::

    f(q) = q^* \\otimes g \\otimes q - \\hat a =
    \\begin{pmatrix}
        2(xz - wy) - \\hat a_x \\\\
        2(wx + yz) - \\hat a_y \\\\
        2(\\tfrac12 - x^2 - y^2) - \\hat a_z
    \\end{pmatrix}

(the first term is the third row of the rotation matrix: world up in body coordinates),
whose Jacobian with respect to :math:`(w, x, y, z)` is

.. math::

    J(q) = \\begin{pmatrix}
        -2y &  2z & -2w & 2x \\\\
         2x &  2w &  2z & 2y \\\\
          0 & -4x & -4y &  0
    \\end{pmatrix}

so that the gradient of :math:`\\tfrac12 \\lVert f \\rVert^2` is :math:`\\nabla f = J^T f`
(four numbers). One gradient-descent step per sample, of fixed length, is blended into
the gyro rate:

.. math::

    \\dot q = \\tfrac12\\, q \\otimes (0, \\omega) \\;-\\; \\beta\\, \\frac{\\nabla f}{\\lVert \\nabla f \\rVert}

:math:`\\beta` (rad/s) is how fast gravity may turn the estimate; Madgwick relates it to
the gyro's error rate :math:`\\tilde\\omega` by :math:`\\beta = \\sqrt{3/4}\\,\\tilde\\omega`.
:math:`\\beta = 0` is pure gyro integration. The gradient has no component about world
up, so heading is never corrected: it comes from the gyro, as in the complementary filter.

Discretisation (what the code does at sample :math:`k`, :math:`\\Delta t_k = t_k - t_{k-1}`):

1. **predict** with the gyro, exactly as :func:`~alohamora_lib.estimators.gyro.integrate_gyro`
   does: :math:`q^- = q_{k-1} \\otimes \\exp\\big(\\tfrac12 \\bar\\omega_k \\Delta t_k\\big)`,
   :math:`\\bar\\omega_k = (\\omega_{k-1} + \\omega_k)/2` (the closed form of the gyro term
   for a constant rate over the step);
2. **correct** with gravity: :math:`q_k = \\operatorname{normalise}\\big(q^- - \\beta\\,\\Delta t_k\\,
   \\nabla f(q^-) / \\lVert \\nabla f(q^-) \\rVert\\big)`, with :math:`\\hat a = \\hat a_k`.

This is Madgwick's Euler step split in two (identical to first order in
:math:`\\Delta t`); the split makes :math:`\\beta = 0` reproduce ``integrate_gyro`` to
rounding error. The correction is skipped at a zero accelerometer sample (free fall:
no gravity direction) and when :math:`\\nabla f = 0` (the estimate already agrees).
Because the step has a fixed length, the estimate never settles exactly: at rest it
chatters within about :math:`2\\beta\\,\\Delta t` rad of the accelerometer's tilt
(0.2 deg at the course rig's beta and 100 Hz).

The gains
---------
:data:`DEFAULT_BETA` = 0.04 rad/s, for a calibrated modern IMU at any rate, is the best of
beta = 0.01 ... 0.175 on simulated modern IMUs (``benchmarks/modern_imu.py --classic``'s recordings:
inclination RMSE 0.61 deg on the good sensor, 1.11 on the consumer one; 0.175: 1.83, 1.83),
close to Madgwick's own 0.041. :data:`COURSE_BETA`, the course rig's, was chosen by ``python benchmarks/tuning.py`` on the six course
training sets (start = Vicon's first attitude; score = mean tilt error against Vicon,
Vicon gaps left out; beta = 0 ... 2 rad/s). Leave-one-set-out (tune on five sets, score
the sixth) chose beta = 0.175, 0.15, 0.2, 0.175, 0.175, 0.15 for held-out sets 1-6 and
scored them 1.52, 1.72, 1.51, 1.50, 1.94, 1.95 deg (mean 1.69). Tuned on all six, the best
beta is **0.175 rad/s**, mean tilt error 1.66 deg (beta = 0.1: 1.77, 0.3: 1.75, 0.033: 3.24,
0 i.e. gyro only: 12.98). By Madgwick's rule that is a gyro error of
0.175 / sqrt(3/4) = 0.2 rad/s (12 deg/s), four times his suggested beta = 0.041 for a good
gyro: this IMU's raw gyro scale is off by up to 9 % and it drops out for seconds at a time.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from ..rotations import quat_normalised, quat_product
from ..validate import as_inputs
from .common import coast, increments, start_attitude, unit_vectors
from .params import DEFAULT_PARAMS, EstimatorParams, as_params

def madgwick(t, gyro, accel, *, params: EstimatorParams = DEFAULT_PARAMS, initial: Rotation | None = None,
             valid=None) -> Rotation:
    """Madgwick's gradient-descent filter: gyro prediction, one fixed-length gravity step per sample.

    .. math:: \\dot q = \\tfrac12\\, q \\otimes (0, \\omega) - \\beta\\,\\nabla f / \\lVert \\nabla f \\rVert,
              \\qquad f(q) = q^* \\otimes g \\otimes q - a / \\lVert a \\rVert

    See the module docstring for the derivation, the Jacobian and the discretisation.

    Parameters
    ----------
    t, gyro, accel, initial, valid
        As every estimator takes them (:mod:`alohamora_lib.estimators`). Only the direction of
        ``accel`` is used; a zero sample skips the correction.
    params : EstimatorParams
        Reads ``beta`` (>= 0, rad/s): the gravity gain, per second (each step moves at most ``beta * dt`` along the gradient,
        so the same beta means the same filter at any rate); 0 is pure gyro integration.

    Returns
    -------
    Rotation of length N, body to world: the attitude at every sample, the first the start attitude.

    Raises
    ------
    AlohamoraDataError
        For inputs an estimator refuses, or ``params`` that are not an EstimatorParams.
    """
    t, gyro, accel = as_inputs(t, gyro, accel)
    beta = as_params(params).beta
    start = start_attitude(initial, accel).as_quat()
    steps = increments(t, coast(gyro, valid))           # (N, 4) scalar-last exp(w_bar dt / 2), vectorised
    unit, ok = unit_vectors(accel)
    step_len = np.zeros(t.size)
    step_len[1:] = beta * np.diff(t)        # length of the gravity step at each sample
    step_len[~ok] = 0.0
    q = tuple(float(c) for c in start)
    out = [q]
    # Plain Python floats: a per-sample loop over lists is several times faster than numpy indexing.
    for step, (ax, ay, az), h in zip(steps[1:].tolist(), unit[1:].tolist(), step_len[1:].tolist()):
        # 1. predict: q <- q (x) exp(w_bar dt / 2)   (body increment on the right)
        x, y, z, w = quat_product(q, step)
        if h > 0.0:
            # 2. correct: f = (world up seen in the body) - measured up; grad = J^T f
            f1 = 2.0 * (x * z - w * y) - ax
            f2 = 2.0 * (w * x + y * z) - ay
            f3 = 1.0 - 2.0 * (x * x + y * y) - az
            gw = -2.0 * y * f1 + 2.0 * x * f2
            gx = 2.0 * z * f1 + 2.0 * w * f2 - 4.0 * x * f3
            gy = -2.0 * w * f1 + 2.0 * z * f2 - 4.0 * y * f3
            gz = 2.0 * x * f1 + 2.0 * y * f2
            gn = math.sqrt(gw * gw + gx * gx + gy * gy + gz * gz)
            if gn > 0.0:
                s = h / gn
                x, y, z, w = x - s * gx, y - s * gy, z - s * gz, w - s * gw
        q = quat_normalised((x, y, z, w))
        out.append(q)
    return Rotation.from_quat(np.array(out))
