"""Allan deviation of a rest recording, the noise terms read from it, and the filter's tau from them.

A sensor at rest reads a constant plus its errors. Average ``n`` samples (a cluster of
length :math:`T = n\\,\\Delta t`) and compare neighbouring clusters: the **Allan variance**

.. math:: \\sigma^2(T) = \\tfrac12 \\big\\langle (\\bar x_{k+1} - \\bar x_k)^2 \\big\\rangle

says how much the average over :math:`T` still wanders. On a log-log plot each kind of
error has its own slope: white noise of density :math:`N` (unit/√Hz) falls as
:math:`N/\\sqrt{T}` (slope -1/2; for a gyro, the *angle random walk*), a wandering bias
makes a floor near :math:`0.664\\,B` (:math:`B`, the *bias instability*), and a random walk
of the bias rises as :math:`K\\sqrt{T/3}` (slope +1/2).

Choosing tau (the complementary filter as a Kalman filter's steady state): a gyro's angle,
left alone for :math:`T`, is off by about :math:`T\\,\\sigma_g(T)`; the accelerometer's tilt,
averaged over :math:`T`, by about :math:`\\sigma_a(T)/g`. The filter should trust the gyro
for as long as its angle is the better of the two: :func:`tau_from_rest` returns the
:math:`T` where the two curves cross. For white noise alone that is the steady-state Kalman
gain's time constant, :math:`\\tau = (N_a / g) / N_g` (:func:`kalman_tau`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import GRAVITY
from .errors import AlohamoraDataError

#: The log-log slope of an Allan deviation curve where white noise rules it, and how far the curve may stray
#: from it where it is read as white noise.
WHITE_NOISE_SLOPE, WHITE_SLOPE = -0.5, 0.15
#: The Allan floor of a bias instability B is 0.664 B (IEEE Std 952, flicker noise).
FLOOR_FACTOR = 0.664


def _as_samples(x, dt) -> tuple[np.ndarray, float]:
    x = np.asarray(x, dtype=float)
    if x.ndim not in (1, 2) or len(x) < 9 or not np.all(np.isfinite(x)):
        raise AlohamoraDataError(f"a rest recording must be a finite (N,) or (N, k) array with N >= 9 samples, "
                                 f"got shape {x.shape}")
    if not (np.isfinite(dt) and dt > 0):
        raise AlohamoraDataError(f"the sample period dt must be a positive number of seconds, got {dt}")
    return x, float(dt)


def allan_deviation(x, dt: float, points: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """Overlapping Allan deviation of samples ``x`` taken every ``dt`` s.

    Parameters
    ----------
    x : (N,) or (N, k) array
        A rest recording (any unit: rad/s for a gyro, m/s² for an accelerometer).
    dt : float
        Sample period, s.
    points : int
        Number of cluster lengths, log-spaced from ``dt`` to a third of the recording.

    Returns
    -------
    T : (K,) ndarray, s
        Cluster lengths.
    adev : (K,) or (K, k) ndarray
        Allan deviation at each ``T``, in the unit of ``x``.
    """
    x, dt = _as_samples(x, dt)
    n = len(x)
    sizes = np.unique(np.geomspace(1, (n - 1) // 3, points).astype(int))
    theta = np.concatenate([np.zeros((1,) + x.shape[1:]), np.cumsum(x, axis=0)]) * dt
    out = []
    for m in sizes:
        d = theta[2 * m:] - 2 * theta[m:-m] + theta[:-2 * m]
        out.append(np.sqrt(np.mean(d ** 2, axis=0) / 2) / (m * dt))
    return sizes * dt, np.array(out)


@dataclass(frozen=True)
class NoiseTerms:
    """What a rest recording's Allan deviation says about one sensor axis (or the mean of its axes).

    Attributes
    ----------
    density : float
        White-noise density N, unit/√Hz (the slope -1/2 line read at T = 1 s).
    bias_instability : float
        B, unit: the floor of the curve divided by :data:`FLOOR_FACTOR`.
    floor_at : float
        T of the floor, s: averaging longer than this no longer helps.
    """

    density: float
    bias_instability: float
    floor_at: float


def noise_terms(T, adev) -> NoiseTerms:
    """Read the noise density and the bias instability off an Allan deviation curve.

    ``T`` (K,) s and ``adev`` (K,) or (K, k) as :func:`allan_deviation` returns them (axes
    averaged). The floor is the curve's first minimum (a bias that wanders slowly, as a sine
    would, can dip lower again at lengths past its period). The density is the median of :math:`\\sigma(T)\\sqrt{T}`
    over the cluster lengths before the floor where the curve still falls at a slope near -1/2.
    """
    T = np.asarray(T, dtype=float)
    a = np.asarray(adev, dtype=float)
    a = a.mean(axis=1) if a.ndim == 2 else a
    if T.shape != a.shape or T.size < 3:
        raise AlohamoraDataError(f"T and adev must be matching curves of 3 points or more, got {T.shape}, {a.shape}")
    low = _floor(a)
    slope = np.gradient(np.log(a), np.log(T))
    white = (np.arange(T.size) <= low) & (np.abs(slope - WHITE_NOISE_SLOPE) < WHITE_SLOPE)
    white[0] |= not white.any()
    density = float(np.median(a[white] * np.sqrt(T[white])))
    return NoiseTerms(density, float(a[low] / FLOOR_FACTOR), float(T[low]))


def _floor(a: np.ndarray) -> int:
    """Index of the curve's floor: its first point lower than the next three (else its lowest)."""
    for i in range(a.size - 3):
        if a[i] < a[i + 1:i + 4].min():
            return i
    return int(np.argmin(a))


def kalman_tau(gyro_density: float, accel_density: float) -> float:
    """Time constant, s, of the steady-state Kalman filter for white noise alone: ``(N_a / g) / N_g``.

    ``gyro_density`` rad/s/√Hz, ``accel_density`` m/s²/√Hz (its tilt noise is that over g).
    """
    if not (gyro_density > 0 and accel_density > 0):
        raise AlohamoraDataError(f"noise densities must be positive, got gyro {gyro_density}, accel {accel_density}")
    return float(accel_density / GRAVITY / gyro_density)


def crossing(T, gyro_angle, accel_tilt) -> float:
    """The first ``T`` (s) where the gyro's angle error ``gyro_angle`` (rad) reaches ``accel_tilt`` (rad).

    All three (K,) arrays on the same ``T`` grid; interpolated in log-log. Beyond the grid the
    two curves are extended along their last slopes.
    """
    T, g, a = (np.asarray(v, dtype=float) for v in (T, gyro_angle, accel_tilt))
    d = np.log(g) - np.log(a)
    if d[0] >= 0:
        raise AlohamoraDataError("the gyro is already worse than the accelerometer at the shortest T: tau would be "
                                 f"below {T[0]:g} s (trust the accelerometer)")
    up = np.flatnonzero(d >= 0)
    if up.size:
        i = up[0]
        w = -d[i - 1] / (d[i] - d[i - 1])
        return float(np.exp(np.log(T[i - 1]) + w * (np.log(T[i]) - np.log(T[i - 1]))))
    rate = (d[-1] - d[-2]) / (np.log(T[-1]) - np.log(T[-2]))
    if rate <= 0:
        raise AlohamoraDataError("the gyro stays better than the accelerometer over the whole recording: record a "
                                 "longer rest to find where they cross")
    return float(T[-1] * np.exp(-d[-1] / rate))


def tau_from_rest(gyro, accel, dt: float) -> float:
    """The complementary filter's tau, s, from a rest recording alone.

    ``gyro`` (N, 3) rad/s and ``accel`` (N, 3) m/s² at rest, every ``dt`` s. The gyro's
    angle error over T, :math:`T\\sigma_g(T)`, crosses the accelerometer's tilt error
    :math:`\\sigma_a(T)/g` at tau (axes x and y: tilt). See the module docstring.
    """
    T, g = allan_deviation(np.asarray(gyro)[:, :2], dt)
    _, a = allan_deviation(np.asarray(accel)[:, :2], dt)
    return crossing(T, T * g.mean(axis=1), a.mean(axis=1) / GRAVITY)


def simulate_rest(sensor: dict, rate: float = 100.0, duration: float = 600.0, *, seed: int = 2011):
    """A rest recording of a simulated sensor (as :func:`~alohamora_lib.synthetic.simulate_imu`'s).

    ``sensor`` a dict like :data:`~alohamora_lib.synthetic.GOOD_IMU`; level, still, for
    ``duration`` s at ``rate`` Hz. Returns ``t`` (N,) s, ``gyro`` (N, 3) rad/s, ``accel``
    (N, 3) m/s²: the sensor model's bias, its slow drift (a sine of a 50-200 s
    period) and its white noise, drawn as ``simulate_imu`` draws them (not the same draws).
    """
    rng = np.random.default_rng([seed, 7])
    n = int(duration * rate)
    t = np.arange(n) / rate
    drift = sensor["bias_drift"] * np.sin(2 * np.pi * rng.uniform(0.005, 0.02, 3) * t[:, None]
                                          + rng.uniform(0, 2 * np.pi, 3))
    gyro = rng.normal(0, sensor["gyro_bias"], 3) + drift + rng.normal(0, sensor["gyro_noise"] * np.sqrt(rate), (n, 3))
    accel = rng.normal(0, sensor["accel_noise"] * np.sqrt(rate), (n, 3)) + [0.0, 0.0, GRAVITY]
    return t, gyro, accel
