"""Attitude estimators: gyro integration, accelerometer tilt and complementary filters.

Every estimator takes time ``t`` ``(N,)`` in s, body rates ``gyro`` ``(N, 3)`` in rad/s
and/or specific force ``accel`` ``(N, 3)`` in m/s², and returns a body-to-world
:class:`~scipy.spatial.transform.Rotation` of length N.
"""
from __future__ import annotations

import numpy as np
from scipy.signal import lfilter
from scipy.spatial.transform import Rotation

from .convert import GYRO_RAD_PER_COUNT
from .errors import AlohamoraDataError
from .rotations import (UP, cumulative_product, euler_zyx, from_euler_zyx, minimal_rotation_quat, quat_multiply,
                        quat_rotate, rotvec_to_quat)

#: Weight of the gyro path in :func:`complementary`, one value for every set.
#:
#: Chosen on the six course training sets: the mean tilt error against Vicon over
#: alpha = 0.90 ... 0.97 is 1.72, 1.67, 1.64, 1.61, 1.59, **1.57**, 1.59 degrees
#: (``python benchmarks/accuracy.py --sweep``). Chosen leave-one-set-out instead (tune on
#: five sets, score the sixth) alpha is 0.955-0.965 and the held-out mean is 1.59 degrees:
#: choosing alpha on the sets it is scored on flatters it by only 0.02 degrees.
#: At the IMU's 100 Hz, alpha = 0.96 is a
#: time constant of 0.24 s: short, because the raw gyro is poor (its scale is off by up to
#: 9 % and it drops out for seconds at a time), so the filter leans on gravity early.
DEFAULT_ALPHA = 0.96


#: Largest body rate (rad/s) accepted: the whole 10-bit range of the sensor, 1023 counts.
GYRO_LIMIT = 1023 * GYRO_RAD_PER_COUNT


#: Gyro weight where the gyro is known to be faulty (``valid`` False): as on raw data,
#: tau = 0.24 s. On the repaired course sets it lowers the mean tilt error from 1.09 to
#: 1.02 degrees (alpha 0.99) against keeping the clean-gyro alpha through the dropouts.
FAULT_ALPHA = DEFAULT_ALPHA


def _check_inputs(t, *arrays):
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise AlohamoraDataError("t must be real numbers (s)") from None
    if t.ndim != 1 or t.size < 1:
        raise AlohamoraDataError(f"t must be a non-empty 1-D array of seconds, got shape {t.shape}")
    if np.any(np.diff(t) <= 0):
        raise AlohamoraDataError("t must increase strictly")
    if not np.all(np.isfinite(t)):
        raise AlohamoraDataError("t holds NaN/Inf")
    out = []
    for name, a in arrays:
        try:
            a = np.asarray(a, dtype=float)
        except (TypeError, ValueError):
            raise AlohamoraDataError(f"{name} must be real numbers") from None
        if a.shape != (t.size, 3):
            raise AlohamoraDataError(f"{name} must have shape ({t.size}, 3) to match t, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise AlohamoraDataError(f"{name} holds {np.sum(~np.isfinite(a))} NaN/Inf values")
        if name == "gyro" and a.size and np.abs(a).max() > GYRO_LIMIT:
            raise AlohamoraDataError(
                f"gyro reaches {np.abs(a).max():.1f} rad/s, beyond anything the 10-bit sensor can report "
                f"({GYRO_LIMIT:.1f} rad/s): are the rates in deg/s? The estimators take rad/s")
        out.append(a)
    return t, out


def _check_alpha(alpha):
    if not isinstance(alpha, (int, float, np.floating, np.integer)) or not 0.0 <= alpha <= 1.0:
        raise AlohamoraDataError(f"alpha is the gyro weight and must lie in [0, 1], got {alpha}")


def time_constant(alpha: float, dt: float = 0.01) -> float:
    """Time constant tau = alpha*dt/(1-alpha), s, of a complementary filter at sample period ``dt``."""
    return np.inf if alpha >= 1 else alpha * dt / (1 - alpha)


def alpha_for(tau: float, dt: float = 0.01) -> float:
    """The alpha whose time constant at sample period ``dt`` is ``tau`` s (inverse of :func:`time_constant`)."""
    return tau / (tau + dt)


def _increments(t: np.ndarray, gyro: np.ndarray) -> np.ndarray:
    """``(N, 4)`` quaternions: identity, then the body rotation over each step (trapezoidal rate)."""
    dt = np.diff(t)
    mean_rate = 0.5 * (gyro[1:] + gyro[:-1])
    return np.vstack([[0.0, 0.0, 0.0, 1.0], rotvec_to_quat(mean_rate * dt[:, None])])


def _coast(gyro: np.ndarray, valid) -> np.ndarray:
    """The rates with the samples a fault mask marks invalid set to zero: hold, do not integrate a false rate."""
    if valid is None:
        return gyro
    valid = np.asarray(valid, dtype=bool)
    if valid.shape != (gyro.shape[0],):
        raise AlohamoraDataError(f"valid must have shape ({gyro.shape[0]},), got {valid.shape}")
    return np.where(valid[:, None], gyro, 0.0)


def integrate_gyro(t, gyro, initial: Rotation | None = None, valid=None) -> Rotation:
    """Attitude from body rates alone, by exact composition of small rotations.

    .. math:: R_k = R_{k-1}\\,\\exp\\!\\big(\\bar\\omega_k\\,\\Delta t_k\\big),
              \\quad \\bar\\omega_k = (\\omega_{k-1} + \\omega_k)/2

    The increment multiplies on the right because the gyro measures in the body frame.

    Parameters
    ----------
    t : (N,) array, s
    gyro : (N, 3) array, rad/s, body frame ``[wx, wy, wz]``
    initial : Rotation, optional
        Body-to-world attitude at ``t[0]``; identity by default.
    valid : (N,) bool array, optional
        False where the gyro is known to be wrong (a dropout): the rate is taken as zero there.
    """
    t, (gyro,) = _check_inputs(t, ("gyro", gyro))
    gyro = _coast(gyro, valid)
    start = Rotation.identity() if initial is None else _single(initial)
    steps = _increments(t, gyro)
    steps[0] = start.as_quat()
    return Rotation.from_quat(cumulative_product(steps))


def integrate_gyro_euler(t, gyro, initial: Rotation | None = None) -> Rotation:
    """The naive method: add the body rates to the ZYX Euler angles as if they were Euler-angle rates.

    ``roll += wx dt``, ``pitch += wy dt``, ``yaw += wz dt``. Correct only for rotation
    about a single axis from level; kept for the lesson that shows why it is wrong.
    """
    t, (gyro,) = _check_inputs(t, ("gyro", gyro))
    start = euler_zyx(Rotation.identity() if initial is None else _single(initial))[0]
    dt = np.diff(t, prepend=t[0])
    angles = start + np.cumsum(gyro * dt[:, None], axis=0)
    return from_euler_zyx(*angles.T)


def accel_tilt(accel, yaw=0.0) -> Rotation:
    """Roll and pitch from the direction of gravity; yaw is not observable and is held.

    For ZYX angles the still accelerometer reads
    :math:`a/g = (-\\sin\\theta,\\ \\sin\\phi\\cos\\theta,\\ \\cos\\phi\\cos\\theta)`, so

    .. math:: \\phi = \\operatorname{atan2}(a_y, a_z), \\qquad
              \\theta = \\operatorname{atan2}\\!\\big(-a_x, \\sqrt{a_y^2 + a_z^2}\\big)

    Parameters
    ----------
    accel : (N, 3) array, m/s² (any unit: only the direction matters)
    yaw : float or (N,) array, rad
        The heading to report, since gravity says nothing about it.
    """
    try:
        accel = np.atleast_2d(np.asarray(accel, dtype=float))
    except (TypeError, ValueError):
        raise AlohamoraDataError("accel must be real numbers") from None
    if accel.ndim != 2 or accel.shape[1] != 3:
        raise AlohamoraDataError(f"accel must have shape (N, 3), got {accel.shape}")
    if not np.all(np.isfinite(accel)):
        raise AlohamoraDataError(f"accel holds {np.sum(~np.isfinite(accel))} NaN/Inf values")
    ax, ay, az = accel.T
    roll = np.arctan2(ay, az)
    pitch = np.arctan2(-ax, np.hypot(ay, az))
    return from_euler_zyx(roll, pitch, yaw)


def _single(rot: Rotation) -> Rotation:
    return rot if rot.single else rot[0]


def _initial(initial, accel):
    return accel_tilt(accel[:1])[0] if initial is None else _single(initial)


def complementary(t, gyro, accel, alpha: float = DEFAULT_ALPHA, initial: Rotation | None = None,
                  valid=None) -> Rotation:
    """Complementary filter on the rotation: gyro for fast motion, gravity for slow tilt.

    The direction of gravity in the body frame, :math:`h_k`, is filtered:

    .. math:: h_k = \\alpha\\,A_k\\,h_{k-1} + (1 - \\alpha)\\,\\frac{a_k}{\\lVert a_k\\rVert}

    where :math:`A_k` carries :math:`h` along with the gyro's rotation over the step.
    ``alpha`` is the weight of the **gyro path**: alpha = 1 is pure gyro integration,
    alpha = 0 is pure accelerometer tilt. Its time constant is
    tau = alpha*dt/(1-alpha) (0.24 s for alpha = 0.96 at 100 Hz). The seed report
    names alpha the other way round (its alpha is the accelerometer weight, 1 - ours).

    The attitude is the gyro-integrated one, :math:`P_k`, turned by the smallest
    rotation that makes its "up" agree with :math:`h_k`; heading comes from the gyro,
    because gravity does not see it.

    In the gyro's world frame the recursion becomes a plain exponential moving
    average of :math:`u_k = P_k\\,a_k/\\lVert a_k\\rVert`, which is what the code computes
    (one ``lfilter`` call, no loop over samples). A zero accelerometer reading (free
    fall) contributes nothing: the correction is skipped there.

    Parameters
    ----------
    t : (N,) array, s
    gyro : (N, 3) array, rad/s, body frame
    accel : (N, 3) array, m/s², body frame
    alpha : float in [0, 1]
        Gyro weight per sample.
    initial : Rotation, optional
        Attitude at ``t[0]``; by default the accelerometer tilt of the first sample, yaw 0.
    valid : (N,) bool array, optional
        False where the gyro is known to be wrong: the filter holds its attitude there and
        coasts on the accelerometer, with the gyro weight :data:`FAULT_ALPHA` (through a
        dropout the gyro says nothing, so gravity must steer tilt quickly).
    """
    t, (gyro, accel) = _check_inputs(t, ("gyro", gyro), ("accel", accel))
    _check_alpha(alpha)
    gyro_only = integrate_gyro(t, gyro, _initial(initial, accel), valid)
    return complementary_from_gyro(gyro_only, accel, alpha, valid=valid)


def _moving_average(u: np.ndarray, alphas: np.ndarray, start: np.ndarray) -> np.ndarray:
    """``h_k = a_k h_(k-1) + (1 - a_k) u_k`` from ``h_(-1) = start``, for piecewise-constant ``a_k``.

    One ``lfilter`` call per run of equal alphas (one run, unless a fault mask changes alpha).
    """
    out = np.empty_like(u)
    edges = np.r_[0, np.flatnonzero(np.diff(alphas)) + 1, len(u)]
    previous = start
    for a, b in zip(edges[:-1], edges[1:]):
        alpha = alphas[a]
        out[a:b] = lfilter([1.0 - alpha], [1.0, -alpha], u[a:b], axis=0, zi=alpha * previous[None, :])[0]
        previous = out[b - 1]
    return out


def complementary_from_gyro(gyro_only: Rotation, accel: np.ndarray, alpha: float, offline: bool = False,
                            valid=None, fault_alpha: float | None = None) -> Rotation:
    """:func:`complementary` given the gyro-integrated attitude ``(N,)``: lets a caller reuse it across alphas.

    With ``offline``, the zero-phase version of :func:`complementary_offline`. Where ``valid``
    is False the gyro weight is ``fault_alpha`` (default :data:`FAULT_ALPHA`).
    """
    _check_alpha(alpha)
    fault_alpha = FAULT_ALPHA if fault_alpha is None else fault_alpha
    _check_alpha(fault_alpha)
    norm = np.linalg.norm(accel, axis=1, keepdims=True)
    measured = np.divide(accel, norm, out=np.zeros_like(accel), where=norm > 1e-9)
    q = gyro_only.as_quat()
    u_world = quat_rotate(q, measured)
    u_world[0] = UP  # the start attitude is given: the first correction comes with the second sample
    alphas = np.full(len(u_world), float(alpha))
    if valid is not None:
        alphas[~np.asarray(valid, dtype=bool)] = fault_alpha
    # h_world_k = alpha*h_world_(k-1) + (1-alpha)*u_k, starting from the initial attitude's up (UP)
    h_world = _moving_average(u_world, alphas, UP)
    if offline:  # the same recursion run backwards in time, from the last sample's own reading
        h_world = 0.5 * (h_world + _moving_average(u_world[::-1], alphas[::-1], u_world[-1])[::-1])
    h_body = quat_rotate(q, h_world, inverse=True)
    h_body /= np.linalg.norm(h_body, axis=1, keepdims=True)
    gyro_up = quat_rotate(q, np.broadcast_to(UP, h_body.shape), inverse=True)
    # gyro_only * correction, on quaternion arrays: scipy's Rotation objects are much slower here
    return Rotation.from_quat(quat_multiply(q, minimal_rotation_quat(h_body, gyro_up)))


def complementary_offline(t, gyro, accel, alpha: float = DEFAULT_ALPHA, initial: Rotation | None = None,
                          valid=None) -> Rotation:
    """The complementary filter for recorded data: forward and backward in time, averaged.

    The forward filter lags: its gravity estimate at sample k averages the *past* readings.
    Run the same recursion backwards and average the two, and the lag cancels (a zero-phase
    filter). It needs the whole record, so it is for analysing a flight afterwards, not for
    flying; same parameters and return value as :func:`complementary`.
    """
    t, (gyro, accel) = _check_inputs(t, ("gyro", gyro), ("accel", accel))
    _check_alpha(alpha)
    gyro_only = integrate_gyro(t, gyro, _initial(initial, accel), valid)
    return complementary_from_gyro(gyro_only, accel, alpha, offline=True, valid=valid)


def complementary_euler(t, gyro, accel, alpha: float = DEFAULT_ALPHA, initial: Rotation | None = None) -> Rotation:
    """The seed's per-axis form: each Euler angle filtered on its own.

    .. math:: \\phi_k = \\alpha(\\phi_{k-1} + \\omega_x\\Delta t) + (1-\\alpha)\\,\\phi^{acc}_k,
              \\quad \\theta_k \\text{ likewise with } \\omega_y, \\quad \\psi_k = \\psi_{k-1} + \\omega_z\\Delta t

    It treats body rates as Euler-angle rates and ignores that roll wraps at ±180°,
    so it fails under large, combined rotations; kept for comparison.
    """
    t, (gyro, accel) = _check_inputs(t, ("gyro", gyro), ("accel", accel))
    _check_alpha(alpha)
    start = euler_zyx(_initial(initial, accel))[0]
    tilt = euler_zyx(accel_tilt(accel))
    dt = np.diff(t, prepend=t[0])
    angles = np.empty((t.size, 3))
    drive = alpha * gyro[:, :2] * dt[:, None] + (1 - alpha) * tilt[:, :2]
    drive[0] = start[:2]
    angles[:, :2] = lfilter([1.0], [1.0, -alpha], drive, axis=0)  # y_k = alpha*y_(k-1) + drive_k
    angles[:, 2] = start[2] + np.cumsum(gyro[:, 2] * dt)
    return from_euler_zyx(*angles.T)


# The gradient-descent and PI-correction filters live in their own modules (one filter a
# module, each with its derivation) and are part of this module's interface too.
from .madgwick import DEFAULT_BETA, madgwick  # noqa: E402,F401
from .mahony import DEFAULT_KI, DEFAULT_KP, mahony  # noqa: E402,F401
