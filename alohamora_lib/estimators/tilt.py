"""Accelerometer tilt: roll and pitch from the direction of gravity; yaw is not observable."""
from __future__ import annotations

from scipy.spatial.transform import Rotation

from ..rotations import euler_zyx
from ..validate import as_times, as_vectors
from .common import single, tilt_from_gravity


def accel_tilt(t, gyro, accel, *, initial: Rotation | None = None, valid=None) -> Rotation:
    """Roll and pitch of every sample from gravity alone (:func:`tilt_from_gravity`); yaw held.

    Parameters
    ----------
    t : (N,) array, s, or None
    gyro : (N, 3) array, or None
        Not used: gravity alone gives the tilt. Taken so that every estimator is called alike.
    accel : (N, 3) array, m/s², body frame (only its direction matters)
    initial : Rotation, optional
        Its yaw is the heading reported throughout (gravity says nothing about heading); 0 by default.
    valid : (N,) bool array, optional
        Not used (the gyro's faults do not touch this method).

    Returns
    -------
    Rotation of length N, body to world.
    """
    if t is not None:
        accel = as_vectors("accel", accel, as_times(t).size)
    yaw = 0.0 if initial is None else euler_zyx(single(initial))[0, 2]
    return tilt_from_gravity(accel, yaw)
