"""Finding rest: where the gyro and the accelerometer are both quiet, and what the gyro reads there.

A still IMU's gyro reads its bias. The course data rests only at the start, but any
recording may rest anywhere (a phone put down, a drone on the ground between flights):
:func:`rest_mask` finds every such stretch, :func:`gyro_bias_at_rest` averages the gyro
over them (offline), and :func:`online_gyro_bias` follows the bias as rests come (causal:
each sample uses only what came before it, as a real-time filter must).
"""
from __future__ import annotations

import numpy as np

from ..validate import as_inputs
from .common import alpha_for, linear_recursion

#: Length of the trailing window over which rest is judged, s.
REST_WINDOW = 0.5
#: Largest standard deviation of each gyro axis over the window at rest, rad/s (~1.7 deg/s).
REST_GYRO_STD = 0.03
#: Largest mean rate of each gyro axis over the window at rest, rad/s (~3 deg/s): bias, not motion.
REST_GYRO_MEAN = 0.05
#: Largest standard deviation of each accelerometer axis over the window at rest, m/s².
REST_ACCEL_STD = 0.15
#: Time constant of the online bias estimate while at rest, s.
REST_BIAS_TAU = 1.0


def _trailing_stats(t: np.ndarray, x: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per sample: the mean and standard deviation of ``x`` ``(D, N)`` over ``(t_k - window, t_k]``, each
    ``(D, N)``, and the count ``(N,)``. Rows are the channels: every pass runs along contiguous memory."""
    first = np.searchsorted(t, t - window, side="right")
    d = x.shape[0]
    sums = np.zeros((2 * d, t.size + 1))
    np.subtract(x, x[:, :1], out=sums[:d, 1:])  # sums of squares stay small: the variance does not drown in them
    np.multiply(sums[:d, 1:], sums[:d, 1:], out=sums[d:, 1:])
    sums.cumsum(axis=1, out=sums)                 # in place: a fresh array of this size costs more than the sum
    n = (np.arange(1, t.size + 1) - first).astype(float)
    window_sums = (sums[:, 1:] - np.take(sums, first, axis=1)) / n
    mean, square = window_sums[:d], window_sums[d:]
    return mean, np.sqrt(np.maximum(square - mean ** 2, 0.0)), n


def quiet_mask(t, gyro, accel, window, gyro_std, gyro_mean, accel_std) -> np.ndarray:
    """:func:`rest_mask` on checked arrays (no input checks, for an estimator that has made them)."""
    mean, std, n = _trailing_stats(t, np.vstack([gyro.T, accel.T]), window)
    offset = gyro[0]  # _trailing_stats measured the gyro from its first sample: add it back to the mean
    quiet = n >= 5
    for axis in range(3):
        quiet &= (std[axis] < gyro_std) & (np.abs(mean[axis] + offset[axis]) < gyro_mean) & (std[3 + axis] < accel_std)
    return quiet


def rest_mask(t, gyro, accel, *, window: float = REST_WINDOW, gyro_std: float = REST_GYRO_STD,
              gyro_mean: float = REST_GYRO_MEAN, accel_std: float = REST_ACCEL_STD) -> np.ndarray:
    """``(N,)`` bool: True where the trailing ``window`` s of both gyro and accelerometer are quiet.

    Quiet means every axis's standard deviation over the window is below ``gyro_std`` (rad/s)
    and ``accel_std`` (m/s²), every gyro axis's mean below ``gyro_mean`` (a slow, steady turn
    is motion, not bias), and the window holds at least 5 samples. Causal: sample k is
    judged on samples up to k.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(300) * 0.01
    >>> gyro = np.zeros((300, 3)); gyro[150:, 0] = np.sin(t[150:] * 20)   # moves after 1.5 s
    >>> accel = np.tile([0.0, 0.0, 9.81], (300, 1))
    >>> mask = rest_mask(t, gyro, accel)
    >>> bool(mask[100]), bool(mask[250])
    (True, False)
    """
    t, gyro, accel = as_inputs(t, gyro, accel)
    return quiet_mask(t, gyro, accel, window, gyro_std, gyro_mean, accel_std)


def gyro_bias_at_rest(t, gyro, accel, **rest) -> np.ndarray | None:
    """``(3,)`` rad/s: the mean gyro reading over every rest stretch of the recording, or None if it never rests.

    Offline: uses the whole recording. ``rest`` goes to :func:`rest_mask`.
    """
    mask = rest_mask(t, gyro, accel, **rest)
    return np.asarray(gyro, dtype=float)[mask].mean(axis=0) if mask.any() else None


def online_gyro_bias(t, gyro, accel, *, tau: float = REST_BIAS_TAU, start=None, window: float = REST_WINDOW,
                     gyro_std: float = REST_GYRO_STD, gyro_mean: float = REST_GYRO_MEAN,
                     accel_std: float = REST_ACCEL_STD, quiet: np.ndarray | None = None,
                     warm: bool = False) -> np.ndarray:
    r"""``(N, 3)`` rad/s: a causal bias estimate that learns only at rest.

    .. math:: b_j = b_{j-1} + r_j\,(1 - e^{-\Delta t_j / \tau})\,(\omega_j - b_{j-1})

    with :math:`r_j` = 1 where sample j is confirmed at rest — quiet (:func:`rest_mask`) both
    in the window ending at j and in the one that follows it, so the first samples of a
    motion are never learnt as bias — else 0: an exponential average of the resting gyro,
    held while the body moves. Sample k uses the estimate of the last sample at least
    ``window`` s before it (the one that could be confirmed by then): causal, a window
    late. ``start`` is the bias before the first sample (zero by default). ``quiet``: the
    :func:`rest_mask` of these arrays with these thresholds, if the caller has it already.
    ``warm``: the gain is at least :math:`1/c_j`, :math:`c_j` the samples confirmed so far, so the
    estimate starts as the plain mean of the first rest (not an exponential average from ``start``,
    which after a rest of :math:`\tau` s holds only 63 % of the bias).
    """
    t, gyro, accel = as_inputs(t, gyro, accel)
    if quiet is None:
        quiet = quiet_mask(t, gyro, accel, window, gyro_std, gyro_mean, accel_std)
    return rest_bias(t, gyro, quiet, tau=tau, window=window, start=start, warm=warm)


def rest_bias(t: np.ndarray, gyro: np.ndarray, quiet: np.ndarray, *, tau: float, window: float, start=None,
              warm: bool = False) -> np.ndarray:
    """:func:`online_gyro_bias` on checked arrays, given their ``quiet`` ``(N,)`` mask: no input checks (for an
    estimator that has made them)."""
    ahead = np.searchsorted(t, t + window, side="right") - 1       # last sample within a window after j
    half_step = 0.5 * float(np.median(np.diff(t))) if t.size > 1 else 0.0
    confirmed = quiet & quiet[ahead] & (t[ahead] >= t + window - half_step)  # the next window is recorded
    start = np.zeros(3) if start is None else np.asarray(start, dtype=float)
    at = np.flatnonzero(confirmed)                                 # the estimate moves only at these samples
    dt = np.diff(t, prepend=t[0])[at]
    gain = 1.0 - alpha_for(tau, dt)
    if warm:
        gain = np.maximum(gain, 1.0 / np.arange(1, at.size + 1))
    learnt = np.vstack([start, linear_recursion(1.0 - gain, gain[:, None] * gyro[at], start)])  # row c: after c of them
    back = np.searchsorted(t, t - window, side="right") - 1        # last sample a window before k
    count = np.cumsum(confirmed)
    return learnt[np.where(back >= 0, count[np.maximum(back, 0)], 0)]
