"""Simulated recordings by motion family: what a hand, a runner, a motor or a drifting gyro do to an IMU.

Each family is one kind of real motion, simulated at any rate for any sensor
(:data:`~alohamora_lib.synthetic.GOOD_IMU`, :data:`~alohamora_lib.synthetic.CONSUMER_IMU`):

* ``translation``: the sensor carried by a hand: sustained linear acceleration of 1-3 g at
  0.5-3 Hz through the whole motion, no rest, while it tumbles slowly;
* ``rotation``: fast rotation, 5-30 rad/s, for the whole motion, no rest;
* ``walking``: steps of 1-3 g at 1.5-3 Hz (walking, then running), the arm's swing, turns;
* ``vibration``: a motor's vibration, 20-200 Hz of 0.5-2 g, on a slow tumble (the sensor
  averages over its sample period, as a MEMS decimation filter does, so nothing aliases to 0 Hz);
* ``bias_step``: the gyro bias jumps by 2.5 times the sensor's bias in the middle of the motion;
* ``rests``: today's benchmark motion (:func:`~alohamora_lib.synthetic.simulate_imu` with flips,
  bursts and five rests).

Every recording starts with :data:`START_REST` s at rest (the sensor picked up) and
carries the sensor's slowly drifting bias. The motion is the same at every rate for a
seed; the noise is the rate's own. Linear acceleration is zero-mean over the motion (a
hand that ends where it started): otherwise no estimator could tell it from gravity.
"""
from __future__ import annotations

import numpy as np

from .constants import GRAVITY
from .errors import AlohamoraDataError
from .prepared import Prepared
from .rotations import from_euler_zyx
from .synthetic import GOOD_IMU, smooth_step, sample_times, sense, simulate_imu

#: Rest at the start of every recording, s.
START_REST = 2.0
FAMILIES = ("translation", "rotation", "walking", "vibration", "bias_step", "rests")


def _sines(rng, freq, amp, count=3):
    """A sum of ``count`` sines per axis: ``f(t) -> (N, 3)``, frequencies in ``freq`` (Hz), amplitudes in ``amp``."""
    f = rng.uniform(*freq, size=(3, count))
    a = rng.uniform(*amp, size=(3, count)) / np.sqrt(count)
    p = rng.uniform(0, 2 * np.pi, size=(3, count))
    return lambda t: np.sum(a * np.sin(2 * np.pi * f * np.asarray(t, float)[..., None, None] + p), axis=-1)


def _tumble(rng, scale=1.0):
    """Slow tumbling: roll ±30°, pitch ±20°, yaw ±90° at 0.05-0.4 Hz, times ``scale``: ``(N, 3)`` rad."""
    wave = _sines(rng, (0.05, 0.4), (0.5, 1.0))
    return lambda t: scale * np.radians([30, 20, 90]) * (wave(t) - wave(START_REST))


def _motion(family: str, rng, sensor: dict):
    """``(angles(t) -> (N, 3) rad roll, pitch, yaw, lin(t) -> (N, 3) m/s² world, step (N,3) rad/s or None)``."""
    g = GRAVITY
    if family == "translation":
        return _tumble(rng), _sines(rng, (0.5, 3.0), (0.7 * g, 2.0 * g)), None
    if family == "rotation":
        spin = rng.uniform(8.0, 15.0) * rng.choice([-1, 1])       # rad/s, steady roll spin
        wave = _sines(rng, (0.5, 1.5), (0.6, 1.0))               # rad: ± about 50° at up to 1.5 Hz
        tumble = _tumble(rng)
        return (lambda t: tumble(t) + np.column_stack([spin * (t - START_REST), np.zeros_like(t), np.zeros_like(t)])
                + 0.9 * (wave(t) - wave(START_REST))), _sines(rng, (0.5, 3.0), (0.05 * g, 0.1 * g)), None
    if family == "walking":
        cadence = rng.uniform(1.5, 2.0)
        return _walk_angles(rng, cadence), _steps(rng, cadence), None
    if family == "vibration":
        return _tumble(rng), _sines(rng, (0.5, 3.0), (0.05 * g, 0.1 * g)), None
    if family == "bias_step":
        direction = rng.normal(size=3)
        step = 2.5 * sensor["gyro_bias"] * direction / np.linalg.norm(direction)
        return _tumble(rng, 1.5), _sines(rng, (0.5, 3.0), (0.1 * g, 0.3 * g)), step
    raise AlohamoraDataError(f"no motion family {family!r}; choose from {list(FAMILIES)}")


def _walk_angles(rng, cadence):
    """The arm's swing at half the step rate (pitch ±25°, roll ±8°) and turns of the walker (yaw)."""
    turns = _sines(rng, (0.02, 0.1), (1.0, 2.0))
    phase = rng.uniform(0, 2 * np.pi)

    def angles(t):
        swing = np.sin(np.pi * _step_phase(t, cadence) + phase)
        return np.column_stack([np.radians(8) * swing, np.radians(25) * swing,
                                2.0 * (turns(t) - turns(START_REST))[:, 2]])
    return angles


def _step_phase(t, cadence):
    """Steps taken since the start, at ``cadence`` Hz walking, then up to 1.5 times that running."""
    t = np.asarray(t, float)
    return cadence * (t + 0.25 * np.maximum(t - 30.0, 0.0) ** 2 / 30.0)   # speeds up after 30 s


def _steps(rng, cadence):
    """Each step an impulse up (1-3 g peak), the sway forward and sideways: zero-mean, world frame, m/s²."""
    peak = rng.uniform(1.0, 3.0) * GRAVITY

    def lin(t):
        s = 2 * np.pi * _step_phase(t, cadence)
        pulse = np.maximum(np.sin(s), 0.0) ** 4
        up = peak * (pulse - 3.0 / 16.0) / (1 - 3.0 / 16.0)          # sin^4 on half the period: mean 3/16
        return np.column_stack([0.3 * GRAVITY * np.sin(s + 0.5), 0.2 * GRAVITY * np.sin(0.5 * s), up])
    return lin


def _vibration(rng, t, rate):
    """``(N, 3)`` m/s²: 2-4 tones of 20-200 Hz, 0.5-2 g in all, each averaged over the sample period."""
    count = rng.integers(2, 5)
    f = rng.uniform(20.0, 200.0, count)
    amp = rng.uniform(0.5, 2.0) * GRAVITY * rng.dirichlet(np.ones(count))
    axis = rng.normal(size=(count, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    p = rng.uniform(0, 2 * np.pi, count)
    w, period = 2 * np.pi * f, 1.0 / rate
    mean = (np.cos(w * (t[:, None] - period) + p) - np.cos(w * t[:, None] + p)) / (w * period)
    return (amp * mean) @ axis


def simulate_family(family: str, rate: float = 100.0, duration: float = 60.0, *, seed: int = 0,
                    sensor: dict | None = None, same_noise: bool = False) -> Prepared:
    """One recording of motion ``family`` (one of :data:`FAMILIES`) at ``rate`` Hz, ``duration`` s.

    Returns a :class:`~alohamora_lib.prepared.Prepared`: ``t`` (N,) s, ``gyro`` (N, 3) rad/s,
    ``accel`` (N, 3) m/s², ``truth`` the true attitude, ``source`` naming the family. The motion is the
    same at every rate; with ``same_noise`` the sensor's noise is too (``synthetic.white_noise``).
    """
    sensor = {**GOOD_IMU, **(sensor or {})}
    if not (np.isfinite(rate) and rate > 0 and duration > START_REST):
        raise AlohamoraDataError(f"rate must be > 0 Hz and duration > {START_REST} s, got {rate}, {duration}")
    if family == "rests":
        rec = simulate_imu(rate, duration, seed=seed, sensor=sensor, flips=8, pauses=5, stops=True,
                           same_noise=same_noise)
        rec.source = f"motion family rests, {rate:g} Hz, seed {seed}"
        return rec
    index = FAMILIES.index(family) if family in FAMILIES else 99
    rng = np.random.default_rng([seed, index])
    angles, lin, step = _motion(family, rng, sensor)
    bias0 = rng.normal(0, sensor["gyro_bias"], 3)
    drift_f = rng.uniform(0.005, 0.02, 3)

    def attitude(tt):
        return from_euler_zyx(*(smooth_step(tt, START_REST, ramp=1.0)[:, None] * angles(tt)).T)

    noise = np.random.default_rng([seed, int(round(rate * 1000)), 7])
    t = sample_times(rate, duration, 0.01, noise)
    bias = bias0 + sensor["bias_drift"] * np.sin(2 * np.pi * drift_f * t[:, None])
    if step is not None:
        middle = (START_REST + duration) / 2                            # the step: half-way through the motion
        bias = bias + np.where(t[:, None] >= middle, step, 0.0)
    moving = smooth_step(t, START_REST, ramp=1.0)[:, None]
    linear = moving * (lin(t) + (_vibration(rng, t, rate) if family == "vibration" else 0.0))
    truth, gyro, accel = sense(t, attitude, bias, linear, sensor, noise, rate,
                               same_noise=np.random.default_rng([seed, index, 11]) if same_noise else None)
    return Prepared(number=None, t=t, timestamps=t, gyro=gyro, accel=accel, truth=truth,
                    source=f"motion family {family}, {rate:g} Hz, seed {seed}")
