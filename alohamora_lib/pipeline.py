"""One call from a prepared set to every estimate and its errors: what the report and lessons share."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from . import metrics
from .align import Prepared
from .filters import DEFAULT_ALPHA, accel_tilt, complementary, integrate_gyro
from .rotations import euler_zyx

#: The three methods of the assignment, in the order they are taught.
METHODS = ("gyro", "accel", "complementary")


def initial_attitude(prep: Prepared) -> Rotation:
    """Where every estimator starts: Vicon's first attitude, or the accelerometer tilt (yaw 0) on a test set."""
    if prep.truth is not None:
        return prep.truth[0]
    return accel_tilt(prep.accel[:1])[0]


def run_estimators(prep: Prepared, alpha: float = DEFAULT_ALPHA) -> dict[str, Rotation]:
    """Gyro integration, accelerometer tilt and the complementary filter, all from the same start.

    Returns a dict ``{'gyro', 'accel', 'complementary'}`` of body-to-world rotations of
    length ``len(prep)``. The accelerometer's yaw is held at the start's yaw (it cannot see yaw).
    Samples that ``prep.gyro_valid`` marks as a gyro fault are coasted through.
    """
    start = initial_attitude(prep)
    start_yaw = euler_zyx(start)[0, 2]
    valid = None if prep.gyro_valid.all() else prep.gyro_valid
    return {
        "gyro": integrate_gyro(prep.t, prep.gyro, start, valid),
        "accel": accel_tilt(prep.accel, yaw=start_yaw),
        "complementary": complementary(prep.t, prep.gyro, prep.accel, alpha, start, valid),
    }


def score(prep: Prepared, estimates: dict[str, Rotation]) -> dict[str, dict[str, float]]:
    """:func:`metrics.summarize` of each estimate against the truth, leaving out Vicon gaps."""
    if prep.truth is None:
        raise ValueError(f"set {prep.number} has no Vicon: nothing to score against")
    return {name: metrics.summarize(est, prep.truth, prep.in_gap) for name, est in estimates.items()}


def euler_degrees(rot: Rotation) -> np.ndarray:
    """``(N, 3)`` ZYX ``[roll, pitch, yaw]`` in degrees."""
    return np.degrees(euler_zyx(rot))
