"""Mahony's explicit complementary filter, with the integral term that learns the gyro bias.

R. Mahony, T. Hamel & J.-M. Pflimlin, *Nonlinear complementary filters on the special
orthogonal group*, IEEE Trans. Automatic Control 53(5), 2008 (the "explicit" form).

Conventions (as everywhere in the library): the attitude :math:`R` (quaternion :math:`q`)
maps **body to world**, world z points **up**, and a still accelerometer reads :math:`+g`
along the body's "up". The code works on Hamilton quaternions written scalar-first,
:math:`q = (w, x, y, z)`; the result is a scipy :class:`~scipy.spatial.transform.Rotation`
(scalar-last ``[x, y, z, w]``).

The idea
--------
Compare two directions of "up" in the body frame: the measured one,
:math:`v_{meas} = a / \\lVert a \\rVert`, and the one the estimate predicts,
:math:`v_{est} = R^T e_z` (the third row of :math:`R`). Their cross product

.. math:: e = v_{meas} \\times v_{est}

is a body-frame rotation rate whose direction is the axis that turns :math:`v_{est}`
towards :math:`v_{meas}` and whose size is the sine of the angle between them. It feeds
back like a PI controller:

.. math::

    \\dot b = -k_I\\, e, \\qquad
    \\omega_{corr} = \\omega - b + k_P\\, e, \\qquad
    \\dot q = \\tfrac12\\, q \\otimes (0, \\omega_{corr})

:math:`k_P` (1/s) is the crossover frequency: below about :math:`k_P` rad/s gravity wins,
above it the gyro does (:math:`k_I = 0` is a first-order complementary filter with time
constant :math:`1/k_P`). The integral term :math:`k_I` (1/s²) makes a **constant gyro bias**
:math:`b` observable in the two axes perpendicular to gravity: at rest, a biased gyro tilts
the estimate, :math:`e` becomes non-zero, and :math:`b` integrates until the drift stops.
The bias about the gravity axis is invisible to the accelerometer (:math:`e \\perp v_{meas}`)
and is not learnt; neither is heading corrected.

Discretisation (what the code does at sample :math:`k`, :math:`\\Delta t_k = t_k - t_{k-1}`):

1. **predict** with the bias-corrected gyro, integrated exactly over the step:
   :math:`q^- = q_{k-1} \\otimes \\exp\\big(\\tfrac12 (\\bar\\omega_k - b)\\Delta t_k\\big)`,
   :math:`\\bar\\omega_k = (\\omega_{k-1} + \\omega_k)/2` (as in
   :func:`~alohamora_lib.estimators.gyro.integrate_gyro`);
2. **error** from the prediction and the current sample: :math:`e = \\hat a_k \\times v_{est}(q^-)`;
3. **correct** the attitude, :math:`q_k = q^- \\otimes \\exp\\big(\\tfrac12 k_P e\\,\\Delta t_k\\big)`,
   and the bias, :math:`b \\leftarrow b - k_I e\\,\\Delta t_k`.

This splits the single update of the equations above into two rotations (the same to
first order in :math:`\\Delta t`); with :math:`k_P = k_I = 0` it reproduces
``integrate_gyro`` to rounding error. Mahony's reference code instead compares the
*previous* estimate :math:`q_{k-1}` with :math:`a_k`, one sample apart: under fast
rotation that pulls the estimate by about :math:`\\omega\\,\\Delta t` (1.7 deg at 3 rad/s,
100 Hz), and on the course data it costs 0.17 deg of mean tilt error (1.74 against
1.57 deg, both at the best kp = 4). At a zero accelerometer sample (free fall) steps 2-3
are skipped: the attitude follows the gyro and the bias is held.

The gains
---------
The defaults, :data:`DEFAULT_KP` = 0.5 1/s and :data:`DEFAULT_KI` = 0.05 1/s², for a
calibrated modern IMU at any rate, are the best of kp = 0.25 ... 4 and ki = 0 ... 0.05 on
simulated modern IMUs (``benchmarks/modern_imu.py --classic``'s recordings: inclination RMSE 0.53 deg
on the good sensor, 0.90 on the consumer one; kp = 4, ki = 0: 1.98, 1.99): a long time
constant, with the integral term learning the bias. :data:`COURSE_KP` and :data:`COURSE_KI`,
the course rig's, were chosen by ``python benchmarks/tuning.py`` on
the six course training sets (start = Vicon's first attitude; score = mean tilt error
against Vicon, Vicon gaps left out), over kp = 0.1 ... 20 1/s and ki = 0 ... 2 1/s².
Leave-one-set-out (tune on five, score the sixth) chose kp = 3.5, 3.5, 4.5, 3.5, 4, 4 with
ki = 0 for held-out sets 1-6 and scored them 1.59, 1.79, 1.43, 1.43, 1.80, 1.51 deg
(mean 1.59). Tuned on all six: **kp = 4 1/s, ki = 0**, mean tilt error 1.573 deg (with
kp = 4: ki = 0.01: 1.574, 0.1: 1.582, 0.3: 1.604, 1: 1.651; kp = 2: 1.67, kp = 10: 1.72).
The time constant 1/kp = 0.25 s is the complementary filter's (alpha = 0.96: 0.245 s), and
with ki = 0 the two are the same first-order filter written two ways: on every course set
their mean tilt errors agree to 0.01 deg (``python benchmarks/peers.py``).

The integral term does not help on this data: the gyro bias is already removed from the
first 200 still samples, and what remains (a scale error of up to 9 %, dropouts of
seconds) is not a constant bias, so an integrator only lags. A small ``ki`` costs almost
nothing (0.01 adds 0.001 deg); use 0.01-0.1 for a gyro whose bias drifts after start-up
or is not removed beforehand (the tests show it learning a constant bias).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import AlohamoraDataError
from ..rotations import quat_normalised, quat_product
from ..validate import as_inputs
from .common import coast, start_attitude, unit_vectors
from .params import DEFAULT_PARAMS, EstimatorParams, as_params

def _turn(q, rx, ry, rz):
    """``q (x) exp(r / 2)`` for scalar-last ``q = (x, y, z, w)`` and a body rotation vector ``r``, rad."""
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    if angle > 1e-8:
        c = math.cos(0.5 * angle)
        s = math.sin(0.5 * angle) / angle
    else:  # cos(a/2) ~ 1 - a^2/8, sin(a/2)/a ~ 1/2 - a^2/48: exact to rounding here
        c = 1.0 - angle * angle / 8.0
        s = 0.5 - angle * angle / 48.0
    return quat_product(q, (s * rx, s * ry, s * rz, c))


def mahony(t, gyro, accel, *, params: EstimatorParams = DEFAULT_PARAMS, initial: Rotation | None = None,
           valid=None, bias0: np.ndarray | None = None, return_bias: bool = False):
    """Mahony's explicit complementary filter (with gyro-bias estimation when ``ki`` > 0; off by default).

    .. math:: e = \\hat a \\times R^T e_z, \\quad \\dot b = -k_I e, \\quad
              \\dot q = \\tfrac12\\, q \\otimes (0,\\ \\omega - b + k_P e)

    See the module docstring for the derivation and the discretisation.

    Parameters
    ----------
    t, gyro, accel, initial, valid
        The estimators' common inputs (:mod:`alohamora_lib.estimators`); a zero ``accel`` sample
        (only its direction is used) skips the correction and the bias update.
    params : EstimatorParams
        Reads ``kp`` (>= 0, 1/s), the proportional gain (0, with ``ki = 0``, is pure gyro
        integration), and ``ki`` (>= 0, 1/s²), the integral gain of the bias estimate (0 holds
        the bias at its start value).
    bias0 : (3,) array, rad/s, optional
        Gyro bias estimate at ``t[0]`` (body frame); zero by default.
    return_bias : bool
        Also return the bias estimate at every sample.

    Returns
    -------
    Rotation of length N
        Body-to-world attitude at every sample; the first is the start attitude.
    (N, 3) ndarray, rad/s
        Only with ``return_bias=True``: the estimate :math:`b` after each sample (body frame).

    Raises
    ------
    AlohamoraDataError
        For inputs an estimator refuses, ``params`` that are not an EstimatorParams, or a ``bias0``
        that is not a finite ``(3,)`` array.
    """
    t, gyro, accel = as_inputs(t, gyro, accel)
    gyro = coast(gyro, valid)
    params = as_params(params)
    kp, ki = params.kp, params.ki
    b0 = np.zeros(3) if bias0 is None else np.asarray(bias0, dtype=float)
    if b0.shape != (3,) or not np.all(np.isfinite(b0)):
        raise AlohamoraDataError(f"bias0 must be a finite (3,) array in rad/s, got {b0!r}")
    start = start_attitude(initial, accel).as_quat()
    dt = np.diff(t)
    mean_rate = 0.5 * (gyro[1:] + gyro[:-1])
    unit, ok = unit_vectors(accel)
    q = tuple(float(c) for c in start)
    bx, by, bz = (float(c) for c in b0)
    kp, ki = float(kp), float(ki)
    out = [q]
    biases = [(bx, by, bz)]
    # Plain Python floats: a per-sample loop over lists is several times faster than numpy indexing.
    for h, (gx, gy, gz), (ax, ay, az), valid in zip(dt.tolist(), mean_rate.tolist(), unit[1:].tolist(),
                                                    ok[1:].tolist()):
        # 1. predict with the bias-corrected gyro: q <- q (x) exp((w_bar - b) dt / 2)
        q = _turn(q, (gx - bx) * h, (gy - by) * h, (gz - bz) * h)
        if valid:
            # 2. error e = v_meas x v_est, with v_est = world up in the body (third row of R)
            x, y, z, w = q
            vx = 2.0 * (x * z - w * y)
            vy = 2.0 * (w * x + y * z)
            vz = 1.0 - 2.0 * (x * x + y * y)
            ex = ay * vz - az * vy
            ey = az * vx - ax * vz
            ez = ax * vy - ay * vx
            # 3. correct the attitude, q <- q (x) exp(kp e dt / 2), and integrate the bias, b <- b - ki e dt
            if kp > 0.0:
                q = _turn(q, kp * ex * h, kp * ey * h, kp * ez * h)
            bx -= ki * ex * h
            by -= ki * ey * h
            bz -= ki * ez * h
        q = quat_normalised(q)
        out.append(q)
        biases.append((bx, by, bz))
    rot = Rotation.from_quat(np.array(out))
    return (rot, np.array(biases)) if return_bias else rot
