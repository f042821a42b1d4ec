"""Raw ADC counts of the ArduIMU+ V2 to physical units.

The course files store six rows of 10-bit counts in the order
``[ax, ay, az, wz, wx, wy]``. This module turns them into

* specific force in m/s², body frame, ``(N, 3)`` as ``[ax, ay, az]``;
* angular rate in rad/s, body frame, ``(N, 3)`` as ``[wx, wy, wz]``.

Accelerometer
-------------
The handout writes ``a = (raw + b) / s``, right for ``b`` in counts and ``s`` in counts per g;
the values in ``IMUParams.mat`` are in g per count and g, and with them it gives a magnitude
of about 100 000 g at rest. With the stored units, the same line is

.. math:: a_g = \\text{raw}\\cdot s + b \\quad [g], \\qquad a = 9.81\\,a_g \\quad [m/s^2]

which gives :math:`|a| \\approx 0.99\\,g` at rest on every set.

Gyro
----
Per the handout (3.3 V reference, 10-bit ADC, 0.3 scale of the rate sensor, degrees):

.. math:: \\omega = \\frac{3300}{1023}\\,\\frac{\\pi}{180}\\,0.3\\,(\\text{raw} - b_g) \\quad [rad/s]

with the bias :math:`b_g` taken as the mean of the first samples, while the rig lies still.
"""
from __future__ import annotations

import numpy as np

from .constants import ADC_FULL_SCALE, GRAVITY
from .errors import AlohamoraDataError
from .validate import as_counts, as_imu_params

#: Gyro sensitivity of the handout, rad/s per count: 3.3 V over the 10-bit range, 0.3 of a degree per mV.
GYRO_RAD_PER_COUNT = 3300.0 / ADC_FULL_SCALE * np.pi / 180.0 * 0.3
#: Rows of the raw ``vals`` array holding ``[ax, ay, az]``.
ACCEL_ROWS = (0, 1, 2)
#: Rows of the raw ``vals`` array holding ``[wx, wy, wz]`` (the file stores wz first).
GYRO_ROWS = (4, 5, 3)
#: Samples at the start of a set used for the gyro bias (the rig is at rest there).
DEFAULT_BIAS_SAMPLES = 200


def _accel_counts(vals: np.ndarray, params: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The accelerometer's ``(N, 3)`` raw counts, and the scale and bias rows of ``params``, checked."""
    scale, bias = as_imu_params(params)
    return as_counts(vals)[list(ACCEL_ROWS)].T, scale, bias


def accel_to_mps2(vals: np.ndarray, params: np.ndarray) -> np.ndarray:
    """Accelerometer counts to specific force.

    Parameters
    ----------
    vals : (6, N) array
        Raw counts in the file's row order ``[ax, ay, az, wz, wx, wy]``.
    params : (2, 3) array
        ``IMUParams``: row 0 the scale (g per count), row 1 the bias (g), per axis.

    Returns
    -------
    (N, 3) array
        Specific force ``[ax, ay, az]`` in m/s², body frame. At rest it points
        up: ``+9.81`` on the axis that points away from the ground.

    Examples
    --------
    >>> import numpy as np
    >>> params = np.array([[-0.0094, -0.0094, 0.0089], [4.82, 4.73, -4.42]])
    >>> vals = np.array([[511], [501], [605], [370], [374], [376]])
    >>> accel_to_mps2(vals, params).round(2)
    array([[0.16, 0.2 , 9.46]])
    """
    raw, scale, bias = _accel_counts(vals, params)
    return GRAVITY * (raw * scale + bias)


def accel_handout(vals: np.ndarray, params: np.ndarray) -> np.ndarray:
    """The handout's formula ``(raw + b) / s``, in g, ``(N, 3)``: kept to show that it fails."""
    raw, scale, bias = _accel_counts(vals, params)
    return (raw + bias) / scale


def gyro_bias(vals: np.ndarray, n: int = DEFAULT_BIAS_SAMPLES) -> np.ndarray:
    """Gyro bias in counts, ``(3,)`` as ``[wx, wy, wz]``: the mean of the first ``n`` samples."""
    raw = as_counts(vals)[list(GYRO_ROWS)].T
    if n < 1:
        raise AlohamoraDataError(f"the gyro bias needs at least 1 sample, got n={n}")
    if raw.shape[0] < n:
        raise AlohamoraDataError(f"the gyro bias needs {n} samples at rest, the data has {raw.shape[0]}")
    return raw[:n].mean(axis=0)


def gyro_to_rads(vals: np.ndarray, bias_samples: int = DEFAULT_BIAS_SAMPLES,
                 bias_counts: np.ndarray | None = None, scale: np.ndarray | None = None) -> np.ndarray:
    """Gyro counts to angular rate.

    Parameters
    ----------
    vals : (6, N) array
        Raw counts, as :func:`accel_to_mps2` takes them.
    bias_samples : int
        Number of samples at the start (rig at rest) whose mean is the bias.
    bias_counts : (3,) array, optional
        Bias in counts as ``[wx, wy, wz]``; overrides ``bias_samples``.
    scale : (3,) array, optional
        Per-axis correction of the handout's constant (true rate / handout rate), e.g.
        :data:`alohamora_lib.repair.GYRO_SCALE`, fitted against Vicon.

    Returns
    -------
    (N, 3) array
        Body angular rate ``[wx, wy, wz]`` in rad/s.

    Examples
    --------
    >>> import numpy as np
    >>> vals = np.zeros((6, 3)); vals[4] = [374, 374, 384]  # wx row
    >>> gyro_to_rads(vals, bias_samples=2)[:, 0].round(4)
    array([0.    , 0.    , 0.1689])
    """
    raw = as_counts(vals)[list(GYRO_ROWS)].T
    b = gyro_bias(vals, bias_samples) if bias_counts is None else np.asarray(bias_counts, dtype=float)
    rate = GYRO_RAD_PER_COUNT * (raw - b)
    return rate if scale is None else rate * np.asarray(scale, dtype=float)
