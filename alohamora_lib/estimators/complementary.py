"""The complementary filter: gyro for fast motion, gravity for slow tilt.

Its one parameter is a **time constant** ``tau`` (s): motion faster than ``tau`` is
believed from the gyro, slower tilt from gravity. Each step's gyro weight follows from
that step's own sample period, exactly as a first-order low-pass of time constant ``tau``
decays over ``dt_k`` seconds,

.. math:: \\alpha_k = e^{-\\Delta t_k / \\tau}
          \\qquad (\\approx \\tau / (\\tau + \\Delta t_k) \\text{ to first order in } \\Delta t_k / \\tau),

so one ``tau`` means the same filter at 50 Hz, 1000 Hz or on irregular timestamps. The
handout's per-sample ``alpha`` is accepted too, as its equivalent at the course rig's
100 Hz: ``params.with_alpha(alpha)`` sets ``tau = -0.01 / ln(alpha)`` (:func:`time_constant`;
the first-order approximation ``alpha * 0.01 / (1 - alpha)`` is 2 % shorter at alpha = 0.96).
Every tunable is a field of :class:`~.params.EstimatorParams` (``tau``, ``gate``, ``bias``,
``fault_tau``), passed as ``params=``.

Choosing tau
------------
``tau`` should be about the time over which the gyro's own errors (bias, scale error,
noise integrated into angle) grow as large as the accelerometer's short-term errors
(linear acceleration, vibration). The defaults serve a calibrated modern MEMS IMU (a
phone, a flight controller) at any rate: ``tau`` = :data:`DEFAULT_TAU` (2 s) with the gyro
bias learnt while running (``bias="learn"``, :mod:`~alohamora_lib.estimators.bias`), so that
a bias cannot build up over the long time constant (:data:`~.params.DEFAULT_PARAMS`). The
course rig's raw gyro is poor (scale 5-9 % off, dropouts): its best ``tau`` is 0.245 s
(:data:`~.params.COURSE_TAU`), repaired 1.245 s (``repair.REPAIRED_TAU``), without bias
learning (:data:`~.params.COURSE_PARAMS`); the course pipeline passes those.
With ground truth, sweep it: ``benchmarks/accuracy.py --sweep`` for the course sets,
``benchmarks/modern_imu.py --classic`` for simulated modern IMUs.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..constants import GRAVITY
from ..rotations import UP, euler_zyx, from_euler_zyx, minimal_rotation_quat, quat_multiply, quat_rotate
from ..validate import as_inputs
from .common import alpha_for, coast, linear_recursion, start_attitude, tilt_from_gravity, unit_vectors, valid_mask
from .gyro import integrate_gyro
from .bias import learn_gyro_bias
from .params import DEFAULT_PARAMS, EstimatorParams, as_params
from .rest import online_gyro_bias


def step_weights(t: np.ndarray, tau: float) -> np.ndarray:
    """``(N,)`` gyro weight of each step, :math:`e^{-\\Delta t_k / \\tau}` (:func:`alpha_for`); the first is 1 (the start is given)."""
    return alpha_for(tau, np.diff(t, prepend=t[0]))


def accel_trust(accel: np.ndarray, gate: float | None) -> np.ndarray:
    """``(N,)`` in [0, 1]: how far to trust each accelerometer sample, by how far ``|a|`` is from g (see :data:`~.params.DEFAULT_GATE`)."""
    if gate is None:
        return np.ones(len(accel))
    off = np.abs(np.linalg.norm(accel, axis=1) / GRAVITY - 1.0)
    if gate == 0:
        return (off == 0).astype(float)
    return np.clip(2.0 - off / gate, 0.0, 1.0)


def complementary(t, gyro, accel, *, params: EstimatorParams = DEFAULT_PARAMS, initial: Rotation | None = None,
                  valid=None) -> Rotation:
    """Complementary filter on the rotation: gyro for fast motion, gravity for slow tilt.

    The direction of world up (opposite to gravity) in the body frame, :math:`h_k`, is filtered:

    .. math:: h_k = \\alpha_k\\,A_k\\,h_{k-1} + (1 - \\alpha_k)\\,\\frac{a_k}{\\lVert a_k\\rVert},
              \\qquad \\alpha_k = e^{-\\Delta t_k / \\tau}

    where :math:`A_k` carries :math:`h` along with the gyro's rotation over the step.
    :math:`\\alpha` is the weight of the **gyro path**: tau = inf (alpha = 1) is pure gyro
    integration, tau = 0 (alpha = 0) pure accelerometer tilt. The seed report names alpha
    the other way round (its alpha is the accelerometer weight, 1 - ours).

    The attitude is the gyro-integrated one, :math:`P_k`, turned by the smallest rotation
    that makes its "up" agree with :math:`h_k`; heading comes from the gyro alone. In the
    gyro's world frame the recursion is a plain moving average of
    :math:`u_k = P_k a_k / \\lVert a_k\\rVert`, computed as one vectorised scan (no loop over samples).

    Parameters
    ----------
    t : (N,) array, s
    gyro : (N, 3) array, rad/s, body frame
    accel : (N, 3) array, m/s², body frame (points up at rest)
    params : EstimatorParams
        Reads ``tau`` (s; see the module's "Choosing tau"; ``params.with_alpha(alpha)`` for the
        handout's alpha), ``gate`` (fraction of g, :func:`accel_trust`; None trusts every sample;
        a zero reading, free fall, never contributes), ``bias`` and ``fault_tau`` (s, the time
        constant through gyro faults). ``bias="learn"`` (the default): the gyro bias is learnt
        while running, in motion from the corrections gravity asks for and at rest from the gyro
        itself (:func:`~alohamora_lib.estimators.bias.learn_gyro_bias`), and subtracted;
        ``"rest"``: learnt only where the IMU rests (:func:`~.rest.online_gyro_bias`); ``"none"``:
        the gyro as given (the course sets, whose bias is taken at the start).
    initial : Rotation, optional
        Attitude at ``t[0]``; by default the accelerometer tilt of the first sample, yaw 0.
    valid : (N,) bool array, optional
        False where the gyro is known to be wrong: the filter holds its attitude there and
        coasts on the accelerometer with time constant ``fault_tau``.

    Returns
    -------
    Rotation of length N, body to world.
    """
    return _complementary(t, gyro, accel, params, initial, valid, offline=False)


def complementary_offline(t, gyro, accel, *, params: EstimatorParams = DEFAULT_PARAMS,
                          initial: Rotation | None = None, valid=None) -> Rotation:
    """:func:`complementary` run backwards too and averaged: zero phase, no lag, but it needs the whole
    record (for analysing a recording afterwards, not for flying)."""
    return _complementary(t, gyro, accel, params, initial, valid, offline=True)


def _complementary(t, gyro, accel, params, initial, valid, *, offline: bool) -> Rotation:
    t, gyro, accel = as_inputs(t, gyro, accel)
    params = as_params(params)
    if params.bias == "rest":
        gyro = gyro - online_gyro_bias(t, gyro, accel)
    elif params.bias == "learn":
        gyro = gyro - learn_gyro_bias(t, gyro, accel, trust=accel_trust(accel, params.gate), initial=initial,
                                      valid=valid_mask(valid, t.size))
    gyro_only = integrate_gyro(t, gyro, initial=start_attitude(initial, accel), valid=valid)
    return complementary_from_gyro(t, gyro_only, accel, params=params, offline=offline, valid=valid)


def complementary_from_gyro(t, gyro_only: Rotation, accel: np.ndarray, *, params: EstimatorParams = DEFAULT_PARAMS,
                            offline: bool = False, valid=None) -> Rotation:
    """:func:`complementary` given the gyro-integrated attitude ``(N,)`` (``params.bias`` is not read: the
    gyro is as integrated): lets a caller reuse it across time constants."""
    t = np.asarray(t, dtype=float)
    params = as_params(params)
    measured, ok = unit_vectors(np.asarray(accel, dtype=float))
    gain, trust, step_gain = _gains(t, accel, params, valid)
    q = gyro_only.as_quat()
    u_world = quat_rotate(q, measured)
    # h_world_k = (1 - g_k) h_world_(k-1) + g_k u_k, from the initial attitude's up (UP)
    h_world = linear_recursion(1.0 - gain, gain[:, None] * u_world, UP)
    if offline:  # the same recursion backwards in time, from the last sample's own reading
        back = (np.r_[step_gain[1:], 0.0] * trust)[::-1]
        last = u_world[-1] if ok[-1] else h_world[-1]
        h_world = 0.5 * (h_world + linear_recursion(1.0 - back, back[:, None] * u_world[::-1], last)[::-1])
    h_body = quat_rotate(q, h_world, inverse=True)
    h_body /= np.linalg.norm(h_body, axis=1, keepdims=True)
    gyro_up = quat_rotate(q, np.broadcast_to(UP, h_body.shape), inverse=True)
    # gyro_only * correction, on quaternion arrays: scipy's Rotation objects are much slower here
    return Rotation.from_quat(quat_multiply(q, minimal_rotation_quat(h_body, gyro_up)))


def _gains(t, accel, params: EstimatorParams, valid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(gain, trust, step_gain)``, each ``(N,)``: the accelerometer's weight per step, its gate's
    part, and its time constant's part (``1 - alpha_k``, ``fault_tau`` where the gyro is faulty)."""
    _, ok = unit_vectors(np.asarray(accel, dtype=float))
    step_gain = 1.0 - step_weights(t, params.tau)  # 1 - alpha_k, from the step's own dt
    valid = valid_mask(valid, t.size)
    if valid is not None:
        step_gain[~valid] = 1.0 - step_weights(t, params.fault_tau)[~valid]
    trust = accel_trust(accel, params.gate) * ok
    gain = step_gain * trust
    gain[0] = 0.0  # the start attitude is given: the first correction comes with the second sample
    return gain, trust, step_gain


def complementary_euler(t, gyro, accel, *, params: EstimatorParams = DEFAULT_PARAMS,
                        initial: Rotation | None = None, valid=None) -> Rotation:
    """The seed's per-axis form: each Euler angle filtered on its own.

    .. math:: \\phi_k = \\alpha_k(\\phi_{k-1} + \\omega_x\\Delta t) + (1-\\alpha_k)\\,\\phi^{acc}_k,
              \\quad \\theta_k \\text{ likewise with } \\omega_y, \\quad \\psi_k = \\psi_{k-1} + \\omega_z\\Delta t

    It treats body rates as Euler-angle rates and ignores that roll wraps at ±180°,
    so it fails under large, combined rotations; kept as the lessons' foil. Reads ``params.tau``
    only. Where ``valid`` is False the rates are taken as zero.
    """
    t, gyro, accel = as_inputs(t, gyro, accel)
    gyro = coast(gyro, valid)
    weight = step_weights(t, as_params(params).tau)
    start = euler_zyx(start_attitude(initial, accel))[0]
    tilt = euler_zyx(tilt_from_gravity(accel))
    dt = np.diff(t, prepend=t[0])
    angles = np.empty((t.size, 3))
    drive = weight[:, None] * gyro[:, :2] * dt[:, None] + (1 - weight[:, None]) * tilt[:, :2]
    drive[0] = start[:2]
    weight[0] = 0.0
    angles[:, :2] = linear_recursion(weight, drive, np.zeros(2))
    angles[:, 2] = start[2] + np.cumsum(gyro[:, 2] * dt)
    return from_euler_zyx(*angles.T)
