"""The default data: simulated sessions of the course's rig, in the course's file format.

A known, smooth trajectory (rest, then tumbling and shaking) is sampled the way the
real rig samples it, and passed *backwards* through the unit conversion to raw counts:

* IMU at ~100 Hz with jittered timestamps; 10-bit counts in row order
  ``[ax, ay, az, wz, wx, wy]``, written as uint16;
* accelerometer: gravity plus the linear acceleration of the motion, with noise,
  inverted through ``a_g = raw * scale + bias`` with the real ``IMUParams`` values;
* gyro: the body rate through the handout's constant, with a bias near the real
  one, noise, a scale error like the real sensor's and a dropout stretch where all
  three channels freeze near 383 counts while the body keeps turning;
* Vicon on its own ~100 Hz clock, starting later and ending earlier than the IMU,
  with a small clock offset and a short run of all-NaN frames.

Everything is drawn from ``numpy.random.default_rng(seed + number)``: deterministic.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.io
from scipy.spatial.transform import Rotation

from .constants import GRAVITY
from .convert import GYRO_RAD_PER_COUNT
from .errors import AlohamoraDataError
from .repair import GYRO_SCALE
from .rotations import from_euler_zyx

#: The course's ``IMUParams``: accelerometer scale (g/count) and bias (g) per axis.
IMU_PARAMS = np.array([[-0.00941012, -0.00944606, 0.00893549],
                       [4.81660203, 4.72727773, -4.42103827]])
#: Gyro bias in counts, ``[wx, wy, wz]``, near the real sensor's.
GYRO_BIAS_COUNTS = np.array([373.6, 375.4, 369.7])
#: True rate / rate by the handout's constant, per axis: the course rig's, as fitted against Vicon.
GYRO_SCALE_ERROR = GYRO_SCALE
#: Marker file that says a folder was written by :func:`write_default_data`.
MARKER = ".alohamora-generated"
DEFAULT_SEED = 2011


@dataclass
class Session:
    """One simulated session: the raw arrays as the files hold them, and the truth behind them."""

    number: int
    vals: np.ndarray          # (6, N) uint16
    imu_ts: np.ndarray        # (N,) s
    rots: np.ndarray | None   # (3, 3, M) or None for a test set
    vicon_ts: np.ndarray | None
    truth_imu: Rotation       # true attitude at the IMU samples
    dropout: tuple[float, float]  # seconds since the IMU start
    clock_offset: float = 0.0     # Vicon clock minus IMU clock, s


def _envelope(t, start, ramp=1.5):
    x = np.clip((t - start) / ramp, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def _trajectory(rng, rest):
    """Smooth Euler angles (rad) and position (m) as functions of time since the start."""
    freq = rng.uniform(0.08, 0.3, size=(3, 3))
    phase = rng.uniform(0, 2 * np.pi, size=(3, 3))
    amp = np.radians([[30, 12, 5], [20, 10, 4], [60, 25, 10]]) * rng.uniform(0.7, 1.2, size=(3, 1))
    pfreq = rng.uniform(0.6, 1.6, size=(3, 2))
    pamp = rng.uniform(0.005, 0.015, size=(3, 2))

    def angles(t):
        t = np.asarray(t, float)[..., None]
        env = _envelope(t, rest)
        return env[..., 0, None] * np.sum(amp * (np.sin(2 * np.pi * freq * t[..., None] + phase)
                                                 - np.sin(phase)), axis=-1)

    def position(t):
        t = np.asarray(t, float)[..., None]
        env = _envelope(t, rest)
        return env * np.sum(pamp * np.sin(2 * np.pi * pfreq * t[..., None]), axis=-1)

    def attitude(t):
        roll, pitch, yaw = np.moveaxis(angles(t), -1, 0)
        return from_euler_zyx(roll, pitch, yaw)

    return attitude, position


def _body_rate(attitude, t, h=1e-4):
    """``(N, 3)`` rad/s: central difference of the attitude, in the body frame."""
    return (attitude(t - h / 2).inv() * attitude(t + h / 2)).as_rotvec() / h


def _linear_accel(position, t, h=1e-3):
    return (position(t + h) - 2 * position(t) + position(t - h)) / h ** 2


def simulate(number: int, duration: float = 30.0, train: bool = True, seed: int = DEFAULT_SEED,
             faults: bool = True) -> Session:
    """Simulate one session of the rig.

    Parameters
    ----------
    number : int
        Set number; also varies the random draw.
    duration : float
        Length of the IMU record, s.
    train : bool
        Whether to produce Vicon (a training set) or not (a test set).
    seed : int
        Base seed; the draw uses ``seed + number``.
    faults : bool
        Whether to add the real sensor's faults (gyro scale error and dropout, Vicon
        NaN frames). Without them the pipeline should recover the truth closely.
    """
    rng = np.random.default_rng(seed + number)
    rest = rng.uniform(4.5, 6.0)
    attitude, position = _trajectory(rng, rest)

    n = int(duration / 0.01)
    dt = np.clip(0.0095 + rng.exponential(0.0005, n - 1), 0.0088, 0.014)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    truth = attitude(t)

    # accelerometer: specific force (gravity up + motion), in g, body frame
    force_world = _linear_accel(position, t) / GRAVITY + np.array([0.0, 0.0, 1.0])
    force_body = truth.inv().apply(force_world) + rng.normal(0, 0.006, (n, 3))
    accel_counts = (force_body - IMU_PARAMS[1]) / IMU_PARAMS[0]

    # gyro: rate through the handout constant (with the sensor's scale error), bias, noise
    rate = _body_rate(attitude, t)
    scale_error = GYRO_SCALE_ERROR if faults else 1.0
    gyro_counts = rate / (GYRO_RAD_PER_COUNT * scale_error) + GYRO_BIAS_COUNTS + rng.normal(0, 0.6, (n, 3))
    start = rng.uniform(0.35, 0.55) * duration
    stop = start + rng.uniform(1.0, 1.8)
    frozen = (t >= start) & (t < stop) & faults
    gyro_counts[frozen] = 383 + rng.integers(-1, 2, size=(frozen.sum(), 3))

    counts = np.column_stack([accel_counts, gyro_counts[:, 2], gyro_counts[:, 0], gyro_counts[:, 1]])
    vals = np.clip(np.rint(counts), 0, 1023).astype(np.uint16).T
    epoch = 1.30e9 + 86400.0 * number + rng.uniform(0, 3600)
    rots = vicon_ts = None
    offset = 0.0
    if train:
        offset = rng.uniform(0.005, 0.020)           # the Vicon clock runs ahead by this much
        v0, v1 = rng.uniform(0.2, 0.6), duration - rng.uniform(0.3, 0.9)
        m = int((v1 - v0) / 0.01)
        true_vt = v0 + np.cumsum(np.full(m, 0.01) + rng.normal(0, 0.0002, m))
        noise = Rotation.from_rotvec(rng.normal(0, np.radians(0.05), (m, 3)))
        mats = (attitude(true_vt) * noise).as_matrix()
        gap_at = int(rng.uniform(0.6, 0.8) * m)
        mats[gap_at:gap_at + int(rng.integers(8, 16)) * faults] = np.nan
        rots = np.moveaxis(mats, 0, 2)
        vicon_ts = true_vt + offset + epoch
    return Session(number, vals, t + epoch, rots, vicon_ts, truth, (start, stop), offset)


def write_session(session: Session, root: Path) -> list[Path]:
    """Write one session in the course layout under ``root``; returns the files written."""
    split = "Train" if session.rots is not None else "Test"
    imu = root / split / "IMU" / f"imuRaw{session.number}.mat"
    imu.parent.mkdir(parents=True, exist_ok=True)
    scipy.io.savemat(imu, {"vals": session.vals, "ts": session.imu_ts[None, :]}, do_compression=True)
    written = [imu]
    if session.rots is not None:
        vic = root / split / "Vicon" / f"viconRot{session.number}.mat"
        vic.parent.mkdir(parents=True, exist_ok=True)
        scipy.io.savemat(vic, {"rots": session.rots, "ts": session.vicon_ts[None, :]}, do_compression=True)
        written.append(vic)
    return written


#: The default data: (number, is a training set).
DEFAULT_SETS = ((1, True), (2, True), (3, False))


def write_default_data(out: str | os.PathLike, seed: int = DEFAULT_SEED, force: bool = False) -> list[Path]:
    """Generate the default data (two training sets and one test set, 30 s each) into ``out``.

    Refuses to write into an existing non-empty folder it did not create, unless ``force``.
    """
    root = Path(out)
    if root.exists() and not root.is_dir():
        raise AlohamoraDataError(f"{root}: exists and is not a folder")
    ours = (root / MARKER).is_file()
    if root.is_dir() and any(root.iterdir()) and not ours and not force:
        raise AlohamoraDataError(
            f"{root}: not empty and not made by 'synthesize'; choose another folder or pass --force")
    root.mkdir(parents=True, exist_ok=True)
    (root / MARKER).write_text("Generated by 'python -m alohamora_lib synthesize'; safe to regenerate.\n")
    params = root / "IMUParams.mat"
    scipy.io.savemat(params, {"IMUParams": IMU_PARAMS})
    written = [params]
    for number, train in DEFAULT_SETS:
        written += write_session(simulate(number, train=train, seed=seed), root)
    return written
