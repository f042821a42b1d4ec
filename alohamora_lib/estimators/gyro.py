"""Gyro integration: attitude from body rates alone, exactly, and the naive Euler-rate way."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..rotations import cumulative_product, euler_zyx, from_euler_zyx
from ..validate import as_gyro, as_times, as_vectors
from .common import coast, increments, start_attitude


def _start(initial, accel, n):
    """:func:`~.common.start_attitude`, with ``accel`` checked only where the start needs it."""
    return start_attitude(initial, None if initial is not None or accel is None else as_vectors("accel", accel, n))


def integrate_gyro(t, gyro, accel=None, *, initial: Rotation | None = None, valid=None) -> Rotation:
    """Attitude from body rates alone, by exact composition of small rotations.

    .. math:: R_k = R_{k-1}\\,\\exp\\!\\big(\\bar\\omega_k\\,\\Delta t_k\\big),
              \\quad \\bar\\omega_k = (\\omega_{k-1} + \\omega_k)/2

    The increment multiplies on the right because the gyro measures in the body frame.

    Parameters
    ----------
    t : (N,) array, s
    gyro : (N, 3) array, rad/s, body frame ``[wx, wy, wz]``
    accel : (N, 3) array, m/s², optional
        Only for the default start: the accelerometer tilt of the first sample.
    initial : Rotation, optional
        Body-to-world attitude at ``t[0]``; else the first sample's tilt (with ``accel``) or identity.
    valid : (N,) bool array, optional
        False where the gyro is known to be wrong (a dropout): the rate is taken as zero there.

    Returns
    -------
    Rotation of length N, body to world.
    """
    t = as_times(t)
    gyro = coast(as_gyro(gyro, t.size), valid)
    steps = increments(t, gyro)
    steps[0] = _start(initial, accel, t.size).as_quat()
    return Rotation.from_quat(cumulative_product(steps))


def integrate_gyro_euler(t, gyro, accel=None, *, initial: Rotation | None = None, valid=None) -> Rotation:
    """The naive method: add the body rates to the ZYX Euler angles as if they were Euler-angle rates.

    ``roll += wx dt``, ``pitch += wy dt``, ``yaw += wz dt``. Correct only for rotation
    about a single axis from level; kept for the lesson that shows why it is wrong.
    Same parameters as :func:`integrate_gyro`.
    """
    t = as_times(t)
    gyro = coast(as_gyro(gyro, t.size), valid)
    start = euler_zyx(_start(initial, accel, t.size))[0]
    dt = np.diff(t, prepend=t[0])
    angles = start + np.cumsum(gyro * dt[:, None], axis=0)
    return from_euler_zyx(*angles.T)
