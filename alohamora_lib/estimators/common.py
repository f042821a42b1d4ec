"""What every estimator shares: the tau <-> alpha conversion, unit vectors, the start attitude, coasting,
gyro increments.

Neutral ground: the estimators import from here, never from each other; their input checks are
:mod:`alohamora_lib.validate`'s ``as_*``.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..constants import ACCEL_NEAR_ZERO, COURSE_DT
from ..errors import AlohamoraDataError
from ..rotations import from_euler_zyx, rotvec_to_quat


def time_constant(alpha: float, dt: float = COURSE_DT) -> float:
    """Time constant tau = -dt / ln(alpha), s, of a per-sample gyro weight ``alpha`` at sample period ``dt`` s.

    The exact inverse of :func:`alpha_for`; ``alpha * dt / (1 - alpha)`` is its first-order approximation."""
    if alpha >= 1:
        return np.inf
    return 0.0 if alpha <= 0 else float(-dt / np.log(alpha))


def alpha_for(tau: float, dt=COURSE_DT):
    """The per-sample gyro weight exp(-dt / tau) of time constant ``tau`` s at sample period ``dt`` s.

    ``dt`` a float or an array (then an array of weights, one per step). The one conversion of the
    library: after ``tau`` seconds without a gyro signal the estimate has moved 1 - 1/e = 63 % of the
    way to the accelerometer, at any rate; ``tau / (tau + dt)`` is its first-order approximation."""
    dt = np.asarray(dt, dtype=float)
    if np.isinf(tau):
        weight = np.ones_like(dt)
    elif tau == 0:
        weight = (dt <= 0).astype(float)  # no time, no decay; else all accelerometer
    else:
        weight = np.exp(-dt / tau)
    return float(weight) if weight.ndim == 0 else weight


def unit_vectors(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(N, 3)`` unit vectors of ``v`` and ``(N,)`` bool where ``v`` had a direction (zero rows stay zero)."""
    norm = np.linalg.norm(v, axis=1)
    ok = norm > ACCEL_NEAR_ZERO
    unit = np.divide(v, norm[:, None], out=np.zeros_like(v), where=ok[:, None])
    return unit, ok


def skew(v: np.ndarray) -> np.ndarray:
    """``(N, 3, 3)``: the cross-product matrices of ``v`` ``(N, 3)``, ``skew(v)[k] @ x == v[k] x x``."""
    out = np.zeros((len(v), 3, 3))
    out[:, 0, 1], out[:, 0, 2], out[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    out[:, 1, 0], out[:, 2, 0], out[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    return out


def tilt_from_gravity(accel, yaw=0.0) -> Rotation:
    """Roll and pitch from the direction of ``accel`` ``(N, 3)`` (any unit), with the given ``yaw`` (rad).

    A still accelerometer reads :math:`a/g = (-\\sin\\theta,\\ \\sin\\phi\\cos\\theta,\\ \\cos\\phi\\cos\\theta)`
    (ZYX angles), so :math:`\\phi = \\operatorname{atan2}(a_y, a_z)` and
    :math:`\\theta = \\operatorname{atan2}(-a_x, \\sqrt{a_y^2 + a_z^2})`.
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
    return from_euler_zyx(np.arctan2(ay, az), np.arctan2(-ax, np.hypot(ay, az)), yaw)


def single(rot: Rotation) -> Rotation:
    """The one rotation of ``rot`` (its first, if it holds several)."""
    return rot if rot.single else rot[0]


def start_attitude(initial: Rotation | None, accel: np.ndarray | None) -> Rotation:
    """``initial``, or by default the accelerometer tilt of the first sample with yaw 0 (identity without ``accel``)."""
    if initial is not None:
        return single(initial)
    return Rotation.identity() if accel is None else tilt_from_gravity(accel[:1])[0]


def valid_mask(valid, n: int) -> np.ndarray | None:
    """``(n,)`` bool of a gyro-fault mask (False = the gyro is wrong there), or None if all are valid."""
    if valid is None:
        return None
    valid = np.asarray(valid, dtype=bool)
    if valid.shape != (n,):
        raise AlohamoraDataError(f"valid must have shape ({n},), got {valid.shape}")
    return None if valid.all() else valid


def coast(gyro: np.ndarray, valid) -> np.ndarray:
    """The rates with the samples ``valid`` marks False set to zero: hold, do not integrate a false rate."""
    valid = valid_mask(valid, gyro.shape[0])
    return gyro if valid is None else np.where(valid[:, None], gyro, 0.0)


def increments(t: np.ndarray, gyro: np.ndarray, *, third_order: bool = False) -> np.ndarray:
    r"""``(N, 4)`` quaternions: identity, then the body rotation over each step (trapezoidal rate).

    With ``third_order``, each step's rotation vector is the integral of the parabola through the
    rates at k-2, k-1 and k (causal) plus the coning term of a rate that turns within the step,

    .. math:: 	heta_k = 	frac{\Delta t_k}{12}\,(5\omega_k + 8\omega_{k-1} - \omega_{k-2})
              + 	frac{\Delta t_k^2}{12}\,\omega_{k-1}	imes\omega_k

    (Bortz; the first step is trapezoidal): at 100 Hz and 20 rad/s, 0.1° of drift in 30 s where
    the plain trapezoid drifts 10°.
    """
    dt = np.diff(t)
    w = np.ascontiguousarray(np.asarray(gyro, dtype=float).T)          # (3, N): each pass on contiguous rows
    rotvec = 0.5 * (w[:, 1:] + w[:, :-1]) * dt
    if third_order and w.shape[1] > 2:
        rotvec[:, 1:] = (5.0 * w[:, 2:] + 8.0 * w[:, 1:-1] - w[:, :-2]) * (dt[1:] / 12.0)
        (ax, ay, az), (bx, by, bz) = w[:, :-1], w[:, 1:]                 # w_(k-1) x w_k
        rotvec += np.array([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx]) * (dt ** 2 / 12.0)
    out = np.empty((w.shape[1], 4))
    out[0] = (0.0, 0.0, 0.0, 1.0)
    out[1:] = rotvec_to_quat(rotvec.T)
    return out


def linear_recursion(a: np.ndarray, b: np.ndarray, start) -> np.ndarray:
    """All ``h_k = a_k h_(k-1) + b_k`` from ``h_(-1) = start``: ``a`` ``(N,)``, ``b`` ``(N, D)``, out ``(N, D)``.

    A Hillis-Steele scan over the affine maps ``h -> a h + b`` (``log2(N)`` vectorised steps
    instead of a loop of N), exact for any sequence of weights, so time-varying gains and
    irregular sample times cost nothing extra.
    """
    a = np.array(a, dtype=float, copy=True)
    b = np.array(b, dtype=float, copy=True)
    shift = 1
    while shift < len(a):
        b[shift:] += a[shift:, None] * b[:-shift]
        a[shift:] *= a[:-shift]
        shift *= 2
    return a[:, None] * np.asarray(start, dtype=float) + b
