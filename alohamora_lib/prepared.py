"""The central value: one recording ready for estimation (:class:`Prepared`).

Every source makes one: :func:`alohamora_lib.preparation.prepare` from a course set,
:func:`alohamora_lib.recording.load_recording` from any recording,
:func:`alohamora_lib.synthetic.simulate_imu` from a simulated IMU. Built by keyword only.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation


@dataclass(kw_only=True)
class Prepared:
    """One recording ready for estimation: physical units, one clock, truth at the IMU samples.

    Attributes
    ----------
    number : int or None
        Set number (None for a recording that is not a course set).
    t : (N,) ndarray
        Time in seconds since the first kept IMU sample.
    timestamps : (N,) ndarray
        The kept IMU samples' own timestamps, s, as in the file.
    gyro : (N, 3) ndarray
        Body angular rate ``[wx, wy, wz]``, rad/s.
    accel : (N, 3) ndarray
        Specific force ``[ax, ay, az]``, m/s², body frame (points up at rest).
    truth : Rotation of length N, or None
        Ground-truth body-to-world attitude at ``timestamps`` (Vicon SLERPed); None without truth.
    in_gap : (N,) bool ndarray
        True where the truth is not to be trusted (inside a Vicon gap longer than ``align.MAX_GAP``).
        Default: nowhere.
    imu_index : (N,) int ndarray
        Index of each kept sample in the raw file (``dataset.vals[:, imu_index]``). Default: every sample.
    repairs : dict
        What was repaired, with counts (``vicon_dropped``, ``vicon_reorthonormalised``,
        ``imu_outside_vicon``, ``in_gap``, and the loader's, see :class:`~alohamora_lib.data.Dataset`);
        the keys are named in the README's conventions.
    gyro_valid : (N,) bool ndarray
        False where the gyro is known to be wrong (a dropout, with the ``"dropouts"`` repair).
    clock_offset : float
        Truth clock minus IMU clock, s (estimated with the ``"clock"`` repair, else 0).
    source : str
        Where the data came from (a file or folder), for messages.
    """

    number: int | None
    t: np.ndarray
    timestamps: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray
    truth: Rotation | None = None
    in_gap: np.ndarray | None = None
    imu_index: np.ndarray | None = None
    repairs: dict = field(default_factory=dict)
    gyro_valid: np.ndarray | None = None
    clock_offset: float = 0.0
    source: str = ""

    def __post_init__(self):
        if self.in_gap is None:
            self.in_gap = np.zeros(self.t.size, dtype=bool)
        if self.imu_index is None:
            self.imu_index = np.arange(self.t.size)
        if self.gyro_valid is None:
            self.gyro_valid = np.ones(self.t.size, dtype=bool)

    def __len__(self) -> int:
        return self.t.size
