"""Looking for what is wrong with the data: Vicon-derived body rates and gyro dropouts.

The lessons use these to show the data's faults against Vicon (see ``07-beyond``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .convert import GYRO_ROWS
from .prepared import Prepared
from .rotations import body_rates

#: Raw count at which the ArduIMU's three gyro channels freeze during a dropout.
DROPOUT_LEVEL = 383


@dataclass(frozen=True)
class Dropout:
    """A stretch of raw samples ``[start, stop)`` where the gyro was stuck, with its times (s, file clock)."""

    start: int
    stop: int
    t_start: float
    t_stop: float

    @property
    def samples(self) -> int:
        return self.stop - self.start


def vicon_body_rate(prep: Prepared) -> np.ndarray:
    """``(N, 3)`` rad/s: the body rate Vicon implies at each IMU sample of ``prep``.

    Between consecutive samples, :math:`\\omega \\approx \\log(R_k^T R_{k+1}) / \\Delta t`
    (body frame); the step rates sit at the steps' midpoints and are interpolated onto
    the samples. Meaningless inside Vicon gaps (``prep.in_gap``).
    """
    if prep.truth is None:
        raise ValueError(f"set {prep.number} has no Vicon")
    return body_rates(prep.t, prep.truth)


def gyro_dropouts(vals: np.ndarray, imu_ts: np.ndarray, level: int = DROPOUT_LEVEL, tol: int = 1,
                  min_samples: int = 20, min_accel_std: float = 1.0) -> list[Dropout]:
    """Stretches where all three raw gyro channels sit within ``tol`` counts of ``level`` while the rig moves.

    Parameters
    ----------
    vals : (6, N) array
        Raw counts, file row order ``[ax, ay, az, wz, wx, wy]``.
    imu_ts : (N,) array
        Their timestamps, s.
    level, tol : int
        The stuck value and the tolerance, counts.
    min_samples : int
        Shortest stretch reported (a still rig never sits at 383 on all three axes: the
        resting bias is ~370-376).
    min_accel_std : float
        The accelerometer must show motion over the stretch: the standard deviation of at
        least one raw accelerometer channel, in counts, above this (at rest it is ~0.5;
        in the course data's dropouts 4-24).
    """
    counts = np.asarray(vals, dtype=float)[list(GYRO_ROWS)].T
    stuck = np.all(np.abs(counts - level) <= tol, axis=1)
    edges = np.flatnonzero(np.diff(np.r_[0, stuck.astype(int), 0]))
    accel = np.asarray(vals, dtype=float)[:3]
    return [Dropout(int(a), int(b), float(imu_ts[a]), float(imu_ts[b - 1]))
            for a, b in zip(edges[::2], edges[1::2], strict=True)
            if b - a >= min_samples and accel[:, a:b].std(axis=1).max() > min_accel_std]


def dropout_mask(prep: Prepared, dropouts: list[Dropout]) -> np.ndarray:
    """``(N,)`` bool over ``prep``'s samples: True inside any of ``dropouts`` (raw-sample stretches)."""
    mask = np.zeros(len(prep), dtype=bool)
    for d in dropouts:
        mask |= (prep.imu_index >= d.start) & (prep.imu_index < d.stop)
    return mask
