"""The default data: simulated sessions of the course's rig, in the course's file format.

A known, smooth trajectory (rest, then tumbling and shaking) is sampled the way the
real rig samples it, and passed *backwards* through the unit conversion to raw counts:

* IMU at ~100 Hz with jittered timestamps; 10-bit counts in row order
  ``[ax, ay, az, wz, wx, wy]``, written as uint16;
* accelerometer: the linear acceleration of the motion minus gravity (1 g up at rest), with noise,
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
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.io
from scipy.spatial.transform import Rotation

from .constants import ADC_FULL_SCALE, COURSE_DT, GRAVITY, SYNTHETIC_MARKER
from .convert import GYRO_RAD_PER_COUNT
from .prepared import Prepared
from .errors import AlohamoraDataError
from .files import claimed_folder, write_atomic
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
MARKER = SYNTHETIC_MARKER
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


def smooth_step(t, start, ramp=1.5):
    """0 before ``start`` (s), 1 after ``start + ramp``, a smooth cubic between (the same shape as ``t``)."""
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
        env = smooth_step(t, rest)
        return env[..., 0, None] * np.sum(amp * (np.sin(2 * np.pi * freq * t[..., None] + phase)
                                                 - np.sin(phase)), axis=-1)

    def position(t):
        t = np.asarray(t, float)[..., None]
        env = smooth_step(t, rest)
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

    n = int(duration / COURSE_DT)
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
    vals = np.clip(np.rint(counts), 0, ADC_FULL_SCALE).astype(np.uint16).T
    epoch = 1.30e9 + 86400.0 * number + rng.uniform(0, 3600)
    rots = vicon_ts = None
    offset = 0.0
    if train:
        offset = rng.uniform(0.005, 0.020)           # the Vicon clock runs ahead by this much
        v0, v1 = rng.uniform(0.2, 0.6), duration - rng.uniform(0.3, 0.9)
        m = int((v1 - v0) / COURSE_DT)
        true_vt = v0 + np.cumsum(np.full(m, COURSE_DT) + rng.normal(0, 0.0002, m))
        noise = Rotation.from_rotvec(rng.normal(0, np.radians(0.05), (m, 3)))
        mats = (attitude(true_vt) * noise).as_matrix()
        gap_at = int(rng.uniform(0.6, 0.8) * m)
        mats[gap_at:gap_at + int(rng.integers(8, 16)) * faults] = np.nan
        rots = np.moveaxis(mats, 0, 2)
        vicon_ts = true_vt + offset + epoch
    return Session(number, vals, t + epoch, rots, vicon_ts, truth, (start, stop), offset)


def _savemat(path: Path, arrays: dict) -> None:
    """``path`` holds the MATLAB file once complete, never a part of it."""
    write_atomic(path, lambda fh: scipy.io.savemat(fh, arrays, do_compression=True))


def write_session(session: Session, root: Path) -> list[Path]:
    """Write one session in the course layout under ``root``; returns the files written."""
    split = "Train" if session.rots is not None else "Test"
    imu = root / split / "IMU" / f"imuRaw{session.number}.mat"
    imu.parent.mkdir(parents=True, exist_ok=True)
    _savemat(imu, {"vals": session.vals, "ts": session.imu_ts[None, :]})
    written = [imu]
    if session.rots is not None:
        vic = root / split / "Vicon" / f"viconRot{session.number}.mat"
        vic.parent.mkdir(parents=True, exist_ok=True)
        _savemat(vic, {"rots": session.rots, "ts": session.vicon_ts[None, :]})
        written.append(vic)
    return written


#: The default data: (number, is a training set).
DEFAULT_SETS = ((1, True), (2, True), (3, False))


def write_default_data(out: str | os.PathLike, seed: int = DEFAULT_SEED, force: bool = False) -> list[Path]:
    """Generate the default data (two training sets and one test set, 30 s each) into ``out``.

    Refuses to write into an existing non-empty folder it did not create, unless ``force``.
    """
    out = Path(out)
    made = not out.exists()
    try:
        with claimed_folder(out, MARKER, "synthesize", force) as root:
            staging = root / f".synthesize.{os.getpid()}.part"  # filled first, moved into place once complete
            try:
                staging.mkdir()
                _savemat(staging / "IMUParams.mat", {"IMUParams": IMU_PARAMS})
                staged = [staging / "IMUParams.mat"]
                for number, train in DEFAULT_SETS:
                    staged += write_session(simulate(number, train=train, seed=seed), staging)
                written = []
                for path in staged:
                    target = root / path.relative_to(staging)
                    target.parent.mkdir(parents=True, exist_ok=True)
                    os.replace(path, target)
                    written.append(target)
            except AlohamoraDataError as exc:  # named as the file it was to become
                raise AlohamoraDataError(str(exc).replace(f"{staging}{os.sep}", f"{root}{os.sep}")) from None
            finally:
                shutil.rmtree(staging, ignore_errors=True)
    except BaseException:
        if made:  # a folder this run made and could not fill: not left half made
            shutil.rmtree(out, ignore_errors=True)
        raise
    return written


# --- any IMU at any rate ---------------------------------------------------------------------

#: A cheap, uncalibrated MEMS IMU like the course rig's, in physical units: gyro noise
#: density rad/s/sqrt(Hz), bias rad/s, bias drift rad/s (amplitude, over minutes), scale
#: error per axis (the course rig's: the handout's constant is 5-9 % off); accelerometer
#: noise density m/s²/sqrt(Hz). The scale error is what makes its best time constant short.
CHEAP_IMU = {"gyro_noise": 2e-3, "gyro_bias": 0.02, "bias_drift": 0.01, "scale_error": (0.09, 0.05, -0.04),
             "accel_noise": 3e-3}
#: A calibrated modern MEMS IMU (a phone, a flight controller): a seconds-long best time constant.
GOOD_IMU = {"gyro_noise": 1e-4, "gyro_bias": 0.002, "bias_drift": 0.001, "scale_error": (0.002, -0.002, 0.001),
            "accel_noise": 1.5e-3}
#: A consumer-grade MEMS IMU: 7 times :data:`GOOD_IMU`'s gyro noise, bias and bias instability.
CONSUMER_IMU = {**GOOD_IMU, "gyro_noise": 7e-4, "gyro_bias": 0.014, "bias_drift": 0.007, "accel_noise": 3e-3}


def _flips(rng, duration, rest, count):
    """Smooth 360-degree roll flips: ``(centres s, widths s)``, the rates that need a 2000 deg/s gyro."""
    centres = np.sort(rng.uniform(rest + 2.0, duration - 1.0, count))
    return centres, rng.uniform(0.45, 0.6, count)


def _flip_angle(t, centres, widths):
    """Roll added by the flips, rad: each a smooth step of 2*pi over its width."""
    t = np.asarray(t, float)[..., None]
    x = np.clip((t - centres + widths / 2) / widths, 0.0, 1.0)
    return 2 * np.pi * np.sum(x * x * x * (10 - 15 * x + 6 * x * x), axis=-1)


def sample_times(rate: float, duration: float, jitter: float, noise: np.random.Generator) -> np.ndarray:
    """``(int(duration * rate),)`` s: a clock at ``rate`` Hz from 0, each tick jittered by ``jitter`` of the period."""
    n = int(duration * rate)
    period = 1.0 / rate
    t = np.arange(n) * period + noise.uniform(-jitter, jitter, n) * period
    t[0] = 0.0
    return np.maximum.accumulate(t + np.arange(n) * 1e-12)


#: Step of the fine grid on which :func:`white_noise` draws the one noise that every rate samples, s.
NOISE_STEP = 2e-4


def white_noise(t: np.ndarray, rate: float, density: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``(N, D)`` white noise of ``density`` ``(D,)`` (unit/√Hz) at times ``t`` ``(N,)`` s sampled at ``rate`` Hz:
    each sample the mean over its period of one white noise drawn on a grid of :data:`NOISE_STEP` s from ``rng``.

    Its standard deviation is ``density * sqrt(rate)``, as a sensor's; and the same ``rng`` gives the
    same noise, averaged over other periods, at every rate (a Wiener path's increments over each period).
    """
    density = np.asarray(density, dtype=float)
    half = 0.5 / rate
    grid = np.arange(t[0] - half - NOISE_STEP, t[-1] + half + 2 * NOISE_STEP, NOISE_STEP)
    path = np.vstack([np.zeros((1, density.size)),
                      np.cumsum(rng.normal(0.0, np.sqrt(NOISE_STEP), (grid.size - 1, density.size)), axis=0)])
    at = np.column_stack([np.interp(t + half, grid, w) - np.interp(t - half, grid, w) for w in path.T])
    return at * rate * density


def sense(t, attitude, bias, lin, sensor: dict, noise: np.random.Generator, rate: float, *,
          gyro_range: float = np.radians(2000.0), accel_range: float = 16 * GRAVITY,
          same_noise: np.random.Generator | None = None) -> tuple[Rotation, np.ndarray, np.ndarray]:
    """What a MEMS IMU reads of a motion: ``(truth, gyro (N, 3) rad/s, accel (N, 3) m/s²)`` at times ``t`` (N,) s.

    ``attitude(t) -> Rotation`` is the true body-to-world attitude, ``bias`` ``(N, 3)`` the gyro
    bias, rad/s, ``lin`` ``(N, 3)`` the linear acceleration in the world frame, m/s²; ``sensor``
    a dict like :data:`GOOD_IMU` (noise as densities at the nominal ``rate``, Hz: the per-sample
    noise grows with the rate), drawn from ``noise`` or, given ``same_noise`` (a generator that does
    not depend on the rate), by :func:`white_noise`: the same noise at every rate.
    Readings clip at ``gyro_range`` (rad/s) and ``accel_range`` (m/s²).
    """
    truth = attitude(t)
    h = min(1e-4, 1.0 / rate / 20)
    body_rate = (attitude(t - h / 2).inv() * attitude(t + h / 2)).as_rotvec() / h
    gyro = body_rate * (1 + np.asarray(sensor["scale_error"])) + bias
    accel = truth.inv().apply(lin + [0.0, 0.0, GRAVITY])
    if same_noise is None:
        gyro += noise.normal(0, sensor["gyro_noise"] * np.sqrt(rate), gyro.shape)
        accel += noise.normal(0, sensor["accel_noise"] * np.sqrt(rate), accel.shape)
    else:
        both = white_noise(t, rate, [sensor["gyro_noise"]] * 3 + [sensor["accel_noise"]] * 3, same_noise)
        gyro, accel = gyro + both[:, :3], accel + both[:, 3:]
    gyro = np.clip(gyro, -gyro_range, gyro_range)
    return truth, gyro, np.clip(accel, -accel_range, accel_range)


def simulate_imu(rate: float = 100.0, duration: float = 60.0, *, seed: int = DEFAULT_SEED, sensor: dict | None = None,
                 gyro_range: float = np.radians(2000.0), accel_range: float = 16 * GRAVITY, flips: int = 3,
                 bursts: int = 8, burst_peak: float = 10 * GRAVITY, shake: float = 0.15 * GRAVITY,
                 jitter: float = 0.01, pauses: int = 0, pause: float = 4.0, stops: bool = False,
                 same_noise: bool = False) -> Prepared:
    """A recording of any MEMS IMU at any rate: the same motion for the same ``seed``, whatever ``rate``.

    The motion: a rest of 3 s, then tumbling (roll ±40°, pitch ±30°, yaw ±120°, 0.1-1.5 Hz),
    ``flips`` fast 360° roll flips (peaks of 20-27 rad/s), the hand's shaking (linear
    acceleration of up to about ``shake`` m/s², 0.5-3 Hz: what no gate can remove) and
    ``bursts`` short half-sine bursts of linear acceleration up to ``burst_peak`` (m/s²,
    0.05-0.25 s each; with ``stops`` each push is followed by its stop, one full sine
    period, so that the body ends at rest as a hand does, and a filter that low-passes
    acceleration in the world frame, as vqf does, sees what it expects). The
    sensor (:data:`CHEAP_IMU` by default, or :data:`GOOD_IMU`): white noise given as a
    density (so the per-sample noise grows with the rate, as in a real sensor), a gyro bias
    that drifts slowly, a gyro scale error, and clipping at ``gyro_range`` (rad/s) and
    ``accel_range`` (m/s²). Timestamps jitter by ``jitter`` of the period. ``pauses``
    rests of ``pause`` s each (the board put down: no motion, no linear acceleration, no
    flip) are spread evenly over the motion, as in a recording that starts and stops. With
    ``same_noise`` the sensor's white noise is the same at every rate too (:func:`white_noise`),
    so that what changes with the rate is the sampling alone.

    Returns
    -------
    Prepared
        ``t`` (N,) s, ``gyro`` (N, 3) rad/s, ``accel`` (N, 3) m/s², ``truth`` the true
        attitude; ``number`` None, ``source`` naming the simulation.
    """

    if not (np.isfinite(rate) and rate > 0 and duration > 0):
        raise AlohamoraDataError(f"rate (Hz) and duration (s) must be positive, got {rate}, {duration}")
    sensor = {**CHEAP_IMU, **(sensor or {})}
    motion = np.random.default_rng(seed)            # the motion: the same at every rate
    rest = 3.0
    freq = motion.uniform(0.1, 1.5, size=(3, 3))
    phase = motion.uniform(0, 2 * np.pi, size=(3, 3))
    amp = np.radians([[25, 10, 5], [18, 8, 4], [80, 30, 10]])
    centres, widths = _flips(motion, duration, rest, flips)
    rests = rest + (np.arange(pauses) + 1) * (duration - rest) / (pauses + 1)
    clear = np.all(np.abs(centres[:, None] - rests[None, :]) > pause / 2 + 1.5, axis=1) if pauses else True
    centres, widths = centres[clear], widths[clear]
    b_at = np.sort(motion.uniform(rest + 1.0, duration - 0.5, bursts))
    b_len = motion.uniform(0.05, 0.25, bursts)
    b_dir = motion.normal(size=(bursts, 3))
    b_dir *= motion.uniform(0.3, 1.0, (bursts, 1)) * burst_peak / np.linalg.norm(b_dir, axis=1, keepdims=True)
    s_freq = motion.uniform(0.5, 3.0, size=(3, 3))
    s_phase = motion.uniform(0, 2 * np.pi, size=(3, 3))
    s_amp = motion.uniform(0.2, 0.5, size=(3, 3)) * shake
    drift_f = motion.uniform(0.005, 0.02, 3)
    bias0 = motion.normal(0, sensor["gyro_bias"], 3)

    def moving(tt):
        """1 while the board moves, 0 while it rests (the start and the pauses), smooth between."""
        env = smooth_step(tt, rest, ramp=2.0)
        for c in rests:
            env = env * (1.0 - smooth_step(tt, c - pause / 2 - 1.0, ramp=1.0)
                         * (1.0 - smooth_step(tt, c + pause / 2, ramp=1.0)))
        return env

    def attitude(tt):
        tt = np.asarray(tt, float)
        env = moving(tt)[..., None]
        ang = env * np.sum(amp * (np.sin(2 * np.pi * freq * tt[..., None, None] + phase) - np.sin(phase)), axis=-1)
        return from_euler_zyx(ang[..., 0] + _flip_angle(tt, centres, widths), ang[..., 1], ang[..., 2])

    noise = np.random.default_rng([seed, int(round(rate * 1000))])   # the sensor's noise: its own per rate
    t = sample_times(rate, duration, jitter, noise)
    bias = bias0 + sensor["bias_drift"] * np.sin(2 * np.pi * drift_f * t[:, None])
    lin = moving(t)[:, None] * np.sum(s_amp * np.sin(2 * np.pi * s_freq * t[:, None, None]
                                                                         + s_phase), axis=-1)
    for c, w, d in zip(b_at, b_len, b_dir, strict=True):
        x = (t - c) / w
        push = np.where((x >= 0) & (x <= 1), np.sin((2 if stops else 1) * np.pi * np.clip(x, 0, 1)), 0.0)
        lin += moving(c) * push[:, None] * d
    truth, gyro, accel = sense(t, attitude, bias, lin, sensor, noise, rate, gyro_range=gyro_range,
                               accel_range=accel_range,
                               same_noise=np.random.default_rng([seed, 11]) if same_noise else None)
    return Prepared(number=None, t=t, timestamps=t, gyro=gyro, accel=accel, truth=truth,
                    source=f"simulated IMU, {rate:g} Hz, seed {seed}")
