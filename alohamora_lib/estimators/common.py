"""What every estimator shares: input checks, unit vectors, the start attitude, coasting, gyro increments.

Neutral ground: the estimators import from here, never from each other.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from ..constants import (ACCEL_NEAR_ZERO, GRAVITY, IMPLAUSIBLE_RATE, MAX_SENSOR_ACCEL, MAX_SENSOR_RATE,
                         SAMPLE_PERIOD_RANGE)
from ..errors import AlohamoraDataError, ImplausibleDataWarning
from ..rotations import from_euler_zyx, rotvec_to_quat


def check_time(t) -> np.ndarray:
    """``(N,)`` float seconds, strictly increasing and finite, or an :class:`AlohamoraDataError`."""
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise AlohamoraDataError("t must be real numbers (s)") from None
    if t.ndim != 1 or t.size < 1:
        raise AlohamoraDataError(f"t must be a non-empty 1-D array of seconds, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise AlohamoraDataError("t holds NaN/Inf")
    steps = np.diff(t)
    if np.any(steps <= 0):
        raise AlohamoraDataError("t must increase strictly")
    if t.size >= 10 and np.median(steps) > SAMPLE_PERIOD_RANGE[1]:  # a recording, not a step or two
        warnings.warn(f"t steps by {np.median(steps):.4g} (median), slower than any IMU if these are seconds: is t "
                      "in ms or µs? The estimators take seconds", ImplausibleDataWarning, stacklevel=4)
    return t


def check_vectors(name: str, a, n: int, limit: float | None = None, unit: str = "") -> np.ndarray:
    """``(n, 3)`` finite float array (within ``±limit``), or an :class:`AlohamoraDataError` naming ``name``."""
    try:
        a = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise AlohamoraDataError(f"{name} must be real numbers") from None
    if a.shape != (n, 3):
        raise AlohamoraDataError(f"{name} must have shape ({n}, 3) to match t, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise AlohamoraDataError(f"{name} holds {np.sum(~np.isfinite(a))} NaN/Inf values")
    if limit is not None and a.size and max(a.max(), -a.min()) > limit:
        beyond = np.abs(a).max(axis=1) > limit
        i = int(np.argmax(beyond))
        raise AlohamoraDataError(f"{name} reads {np.abs(a[i]).max():.3g} {unit} at sample {i} ({int(beyond.sum())} "
                                 f"sample(s) beyond {limit:g} {unit}), far past any sensor's range: a corrupt value")
    return a


def check_inputs(t, gyro, accel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Checked ``t (N,)`` s, ``gyro (N, 3)`` rad/s and ``accel (N, 3)`` m/s².

    Any finite rate is accepted; rates beyond :data:`~alohamora_lib.constants.IMPLAUSIBLE_RATE`
    (past what any MEMS gyro reports) only warn, since they usually mean deg/s; so do a median
    sample period over half a second (ms or µs?) and an accelerometer whose median length is
    about 1 (g?).
    """
    t = check_time(t)
    gyro = check_gyro(gyro, t.size)
    accel = check_vectors("accel", accel, t.size, MAX_SENSOR_ACCEL, "m/s²")
    length = float(np.median(np.linalg.norm(accel, axis=1)))  # check_time refused an empty t
    if 0.5 < length < 2.0:
        warnings.warn(f"accel's median length is {length:.3g}: is it in g? The estimators take m/s² (multiply by "
                      f"{GRAVITY}); the complementary filter's gate and the rest detector measure in m/s²",
                      ImplausibleDataWarning, stacklevel=3)
    return t, gyro, accel


def check_gyro(gyro, n: int) -> np.ndarray:
    """``(n, 3)`` rad/s; warns (does not refuse) beyond :data:`~alohamora_lib.constants.IMPLAUSIBLE_RATE`."""
    gyro = check_vectors("gyro", gyro, n, MAX_SENSOR_RATE, "rad/s")
    peak = float(np.abs(gyro).max()) if gyro.size else 0.0
    if peak > IMPLAUSIBLE_RATE:
        warnings.warn(f"gyro reaches {peak:.1f} rad/s ({np.degrees(peak):.0f} deg/s), beyond what MEMS gyros "
                      "report: are these deg/s? The estimators take rad/s", ImplausibleDataWarning, stacklevel=4)
    return gyro


def check_weight(name: str, value) -> float:
    """A weight in [0, 1] (alpha), as float."""
    if not isinstance(value, (int, float, np.floating, np.integer)) or not 0.0 <= value <= 1.0:
        raise AlohamoraDataError(f"{name} is the gyro weight and must lie in [0, 1], got {value}")
    return float(value)


def check_gain(name: str, value, unit: str) -> float:
    """A finite, non-negative gain in ``unit``, as float."""
    if not isinstance(value, (int, float, np.floating, np.integer)) or not (np.isfinite(value) and value >= 0):
        raise AlohamoraDataError(f"{name} is a gain in {unit} and must be finite and >= 0, got {value}")
    return float(value)


def unit_vectors(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(N, 3)`` unit vectors of ``v`` and ``(N,)`` bool where ``v`` had a direction (zero rows stay zero)."""
    norm = np.linalg.norm(v, axis=1)
    ok = norm > ACCEL_NEAR_ZERO
    unit = np.divide(v, norm[:, None], out=np.zeros_like(v), where=ok[:, None])
    return unit, ok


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


def increments(t: np.ndarray, gyro: np.ndarray) -> np.ndarray:
    """``(N, 4)`` quaternions: identity, then the body rotation over each step (trapezoidal rate)."""
    dt = np.diff(t)
    mean_rate = 0.5 * (gyro[1:] + gyro[:-1])
    return np.vstack([[0.0, 0.0, 0.0, 1.0], rotvec_to_quat(mean_rate * dt[:, None])])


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
