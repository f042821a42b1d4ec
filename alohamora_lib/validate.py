"""Plausibility: what no working IMU or motion-capture system produces, stated once.

Each check is physics or a fact of the rig, and raises :class:`AlohamoraDataError` with one
line naming the file, the check, what was expected and what was seen (and, where one
explanation fits, which: "IMUParams rows swapped?", "timestamps in ms?"):

* **counts** — the rig's 10-bit ADC gives 0-1023; a channel that holds one value over a
  whole recording is stuck (or the array is all zeros, or logical);
* **sample period** — the median step between timestamps is an IMU's or a mocap's
  (:data:`~alohamora_lib.constants.SAMPLE_PERIOD_RANGE`);
* **gravity at rest** — over the rest period the accelerometer reads ``|a| ≈ g``
  (:data:`~alohamora_lib.constants.REST_GRAVITY_TOLERANCE`);
* **truth frame** — the body rates of the truth agree with the gyro's, as stored, better
  than those of the transposed rotations (world-to-body stored by mistake);
* **overlap** — the truth covers a meaningful part of the IMU's recording
  (:data:`~alohamora_lib.constants.MIN_OVERLAP`);
* **clock offset** — an offset at the edge of its search range is a failure to find one;
* **gyro against gravity** — as the body tilts, gravity turns in the body frame at the rate the
  gyro reports (``du/dt = u × ω`` for its direction ``u``): a gyro that says it turns 57 times
  faster, or the other way, is in another unit or has a flipped axis.

:func:`alohamora_lib.data.load_dataset` runs the first two, :func:`alohamora_lib.preparation.prepare`
the next four, :func:`alohamora_lib.recording.load_recording` the last.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from .constants import (ADC_FULL_SCALE, GRAVITY, MIN_OVERLAP, MIN_RATE_AGREEMENT, REST_GRAVITY_TOLERANCE,
                        SAMPLE_PERIOD_RANGE, STUCK_SAMPLES)
from .errors import AlohamoraDataError, ImplausibleDataWarning

#: Row names of the raw ``vals`` array, in the file's order.
CHANNELS = ("ax", "ay", "az", "wz", "wx", "wy")
_UNITS = (("ms", 1e3), ("µs", 1e6), ("ns", 1e9))


def check_counts(source, vals: np.ndarray) -> None:
    """Raw ``(6, N)`` counts (finite ones) must be 10-bit ADC counts and no channel may be stuck."""
    finite = vals[np.isfinite(vals)]
    if finite.size and (finite.min() < 0 or finite.max() > ADC_FULL_SCALE):
        lo, hi = finite.min(), finite.max()
        guess = ("16-bit ADC counts?" if hi > ADC_FULL_SCALE and hi <= 65535 and np.all(finite == np.round(finite))
                 else "values already in physical units?" if lo < 0 else "counts of another ADC?")
        raise AlohamoraDataError(
            f"{source}: counts check: 'vals' must be counts of the rig's 10-bit ADC (0-{ADC_FULL_SCALE}), "
            f"seen {lo:g} to {hi:g}: {guess}")
    if finite.size and finite.max() == 0:
        raise AlohamoraDataError(f"{source}: counts check: 'vals' is all zeros, expected 10-bit counts (a resting "
                                 "rig reads ~370-610): no sensor data was recorded")
    if finite.size and finite.max() <= 1:
        raise AlohamoraDataError(
            f"{source}: counts check: 'vals' holds only 0 and 1, expected 10-bit counts (a resting rig reads "
            f"~370-610): a logical (boolean) array saved instead of the counts?")
    n = vals.shape[1]
    if n > STUCK_SAMPLES:
        with np.errstate(invalid="ignore"):
            stuck = [CHANNELS[k] for k in range(6) if np.nanmax(vals[k]) == np.nanmin(vals[k])]
        if stuck:
            value = vals[CHANNELS.index(stuck[0]), 0]
            raise AlohamoraDataError(
                f"{source}: stuck-channel check: channel(s) {stuck} hold one value ({value:g} counts) over all "
                f"{n} samples; a working sensor's counts always vary by a few: the sensor is stuck or not "
                "connected")


def check_sample_period(source, ts: np.ndarray, what: str = "an IMU") -> None:
    """The median step of ``ts`` (s) must be a sampling period (:data:`SAMPLE_PERIOD_RANGE`)."""
    steps = np.diff(ts)
    steps = steps[steps > 0]
    if not steps.size:
        return
    dt = float(np.median(steps))
    lo, hi = SAMPLE_PERIOD_RANGE
    if lo <= dt <= hi:
        return
    if dt > hi:
        unit = next((name for name, f in _UNITS if lo <= dt / f <= hi), None)
        guess = f"timestamps in {unit}? (divide 'ts' by {dict(_UNITS)[unit]:g})" if unit else "not timestamps in s?"
    else:
        guess = "timestamps in minutes, hours or days, or sample indices scaled wrongly?"
    raise AlohamoraDataError(
        f"{source}: sample-period check: the median step of 'ts' is {dt:.6g} s, expected {lo:g}-{hi:g} s "
        f"for {what} (the course rig: 0.01 s): {guess}")


def _rest_magnitude(a: np.ndarray) -> float:
    return float(np.median(np.linalg.norm(a, axis=1)))


def check_rest_gravity(source, vals: np.ndarray, params: np.ndarray, n_rest: int) -> None:
    """Over the first ``n_rest`` samples (at rest), the accelerometer's ``|a|`` must be near :data:`GRAVITY`.

    When another reading of the file fits gravity instead (IMUParams' rows swapped, 1/scale
    stored, the gyro rows first), the message says which.
    """
    raw = np.asarray(vals[:, :n_rest], dtype=float)
    scale, bias = params
    seen = GRAVITY * _rest_magnitude(raw[:3].T * scale + bias)
    if abs(seen / GRAVITY - 1) <= REST_GRAVITY_TOLERANCE:
        return
    readings = {
        "IMUParams' rows swapped (the bias row first)?": raw[:3].T * bias + scale,
        "IMUParams holds 1/scale (the handout's form)?": raw[:3].T / scale + bias,
        "the gyro rows come first in 'vals' (expected [ax ay az wz wx wy])?": raw[3:].T * scale + bias,
    }
    fits = [why for why, a in readings.items()
            if np.all(np.isfinite(a)) and abs(_rest_magnitude(a) - 1) <= REST_GRAVITY_TOLERANCE]
    why = fits[0] if fits else "wrong IMUParams, or 'vals' not in the order [ax ay az wz wx wy]?"
    raise AlohamoraDataError(
        f"{source}: gravity-at-rest check: over the first {raw.shape[1]} samples (the rig at rest) |a| = "
        f"{seen:.4g} m/s², expected {GRAVITY} ± {REST_GRAVITY_TOLERANCE:.0%}: {why}")


def check_overlap(source, inside: int, total: int, imu_span, truth_span) -> None:
    """The truth must cover at least :data:`MIN_OVERLAP` of the ``total`` IMU samples (``inside`` are covered)."""
    if inside >= MIN_OVERLAP * total and inside >= 2:
        return
    raise AlohamoraDataError(
        f"{source}: overlap check: Vicon ({truth_span[0]:.3f}-{truth_span[1]:.3f} s) covers {inside} of the "
        f"IMU's {total} samples ({imu_span[0]:.3f}-{imu_span[1]:.3f} s), expected at least {MIN_OVERLAP:.0%}: "
        "the two files are not one recording, or their clocks differ")


def check_clock_offset(source, offset: float, max_offset: float, step: float) -> None:
    """An offset at the edge of ``±max_offset`` (s) is the search running out, not an offset found."""
    if abs(offset) < max_offset - step / 2:
        return
    raise AlohamoraDataError(
        f"{source}: clock-offset check: the best match of the gyro and Vicon rates lies at {offset * 1e3:+.0f} ms, "
        f"the edge of the search range (±{max_offset * 1e3:.0f} ms): no offset was found inside it (the course "
        "sets: 2-25 ms); the clocks differ by more, or the rates do not match")


def _agreement(gyro: np.ndarray, rates: np.ndarray) -> float:
    """Cosine between two ``(K, 3)`` rate series taken as one long vector: 1 same, -1 opposite."""
    norm = np.sqrt(np.sum(gyro ** 2) * np.sum(rates ** 2))
    return float(np.sum(gyro * rates) / norm) if norm > 0 else 0.0


def check_truth_frame(source, t: np.ndarray, gyro: np.ndarray, truth: Rotation, usable: np.ndarray,
                      body_rates) -> None:
    """The truth's body rates must agree with the gyro's, as stored, better than the transposed rotations'.

    ``body_rates(t, rotation)`` gives ``(N, 3)`` rad/s; ``usable`` ``(N,)`` bool leaves out gyro
    faults and Vicon gaps. Too little motion (or too few usable samples) to tell: no verdict.
    """
    if usable.sum() < 50 or np.sqrt(np.mean(np.sum(gyro[usable] ** 2, axis=1))) < 0.05:
        return
    stored = _agreement(gyro[usable], body_rates(t, truth)[usable])
    transposed = _agreement(gyro[usable], body_rates(t, truth.inv())[usable])
    if stored >= MIN_RATE_AGREEMENT and stored >= transposed:
        return
    if transposed > stored and transposed >= MIN_RATE_AGREEMENT:
        why = ("the transposed rotations fit: 'rots' holds world-to-body rotations, expected body-to-world "
               "(store each matrix transposed)")
    else:
        why = "neither fits: the Vicon file is not this IMU's partner, or the gyro's rows or signs are wrong"
    raise AlohamoraDataError(
        f"{source}: truth-frame check: the gyro's rates agree {stored:+.2f} with the Vicon body rates as stored "
        f"and {transposed:+.2f} with the transposed rotations', expected at least {MIN_RATE_AGREEMENT} as stored "
        f"(1 = the same): {why}")


#: Smoothing window of :func:`gyro_gravity_factor`, s: longer than the accelerometer's noise, shorter than a tilt.
GRAVITY_SMOOTHING = 0.1
#: Least tilting (RMS of ``du/dt`` along ``u × ω``, rad/s) and least correlation for a verdict of :func:`check_gyro_turns_gravity`.
MIN_TILTING, MIN_CORRELATION = 0.02, 0.5


#: Samples per piece in :func:`gyro_gravity_factor`: a long recording is summed piece by piece (memory).
CHUNK = 1_000_000


def gyro_gravity_factor(t: np.ndarray, gyro: np.ndarray, accel: np.ndarray) -> tuple[float, float, float]:
    """How fast gravity turns in the body frame as a multiple of what the gyro says: ``(factor, correlation, tilting)``.

    ``t`` (N,) s, ``gyro`` (N, 3) rad/s (less its median: a still, biased gyro is no verdict), ``accel``
    (N, 3). Both are smoothed over
    :data:`GRAVITY_SMOOTHING`; the factor is the least-squares slope of ``du/dt`` on ``u × ω``
    (about 0.9-1 for a right gyro: linear acceleration and noise pull it a little below 1),
    the correlation says how well the two agree, ``tilting`` is the RMS of ``du/dt`` along ``u × ω``, rad/s (the tilting
    the accelerometer sees, whatever the gyro's unit). A long recording is summed in pieces of
    :data:`CHUNK` samples (each padded by the smoothing window, so the sums are the same).
    """
    from scipy.ndimage import uniform_filter1d

    n = t.size
    width = max(1, int(round(GRAVITY_SMOOTHING / float(np.median(np.diff(t))))))
    bias = np.median(gyro[:: max(1, n // CHUNK)], axis=0)  # a bias turns nothing
    pp = ps = ss = p_sum = s_sum = 0.0
    for lo in range(0, n, CHUNK):
        hi = min(n, lo + CHUNK)
        a, b = max(0, lo - width - 1), min(n, hi + width + 1)
        acc = accel[a:b]
        norm = np.linalg.norm(acc, axis=1, keepdims=True)
        up = uniform_filter1d(acc / np.where(norm > 0, norm, 1.0), width, axis=0, mode="nearest")
        rate = uniform_filter1d(gyro[a:b] - bias, width, axis=0, mode="nearest")
        if a == 0 and b == n:
            predicted, seen = np.cross(up, rate).ravel(), np.gradient(up, t, axis=0).ravel()
        else:
            predicted = np.cross(up, rate)[lo - a:hi - a].ravel()
            seen = np.gradient(up, t[a:b], axis=0)[lo - a:hi - a].ravel()
        pp, ps, ss = pp + float(predicted @ predicted), ps + float(predicted @ seen), ss + float(seen @ seen)
        p_sum, s_sum = p_sum + float(predicted.sum()), s_sum + float(seen.sum())
    if pp == 0.0 or ss == 0.0:
        return float("nan"), 0.0, 0.0
    m = 3 * n
    spread = (m * pp - p_sum ** 2) * (m * ss - s_sum ** 2)
    correlation = (m * ps - p_sum * s_sum) / np.sqrt(spread) if spread > 0 else 0.0
    # how much the body tilts is what the accelerometer sees turn (the part of it along the gyro's
    # prediction: noise projects little): a gyro read in too coarse a unit must not hide a tilting body
    return ps / pp, float(correlation), abs(ps) / np.sqrt(pp * n)


def check_gyro_turns_gravity(source, t: np.ndarray, gyro: np.ndarray, accel: np.ndarray) -> None:
    """The gyro must turn gravity as the accelerometer sees it turn: not 57 times faster or slower, not backwards.

    No verdict on a recording that hardly tilts. A gyro that does not agree at all while the
    body tilts (axes swapped?) only warns: strong linear acceleration can blur the agreement.
    """
    if t.size < 20:
        return
    factor, correlation, tilting = gyro_gravity_factor(t, gyro, accel)
    if tilting < MIN_TILTING:
        return
    if abs(correlation) < MIN_CORRELATION:
        warnings.warn(f"{source}: gyro-against-gravity check: while the body tilts, the gyro's rates agree only "
                      f"{correlation:+.2f} with the turning of gravity in the accelerometer (a right gyro: 0.8-0.9): "
                      "are the gyro's axes in the accelerometer's order, each with its sign?", ImplausibleDataWarning,
                      stacklevel=4)
        return
    if factor < 0:
        raise AlohamoraDataError(
            f"{source}: gyro-against-gravity check: gravity turns the other way than the gyro says (factor "
            f"{factor:.2f}, a right gyro about 0.9-1): the gyro's signs are flipped, or the axes are not the "
            "accelerometer's")
    for unit_factor, unit in ((np.pi / 180, "deg/s read as rad/s"), (180 / np.pi, "rad/s read as deg/s")):
        if 0.5 * unit_factor < factor < 2 * unit_factor:
            raise AlohamoraDataError(
                f"{source}: gyro-against-gravity check: gravity turns {factor:.3g} times as fast as the gyro says "
                f"(a right gyro: about 0.9-1): {unit}? State the gyro's unit in the header or the arguments")
    if not 1 / 8 < factor < 8:
        raise AlohamoraDataError(
            f"{source}: gyro-against-gravity check: gravity turns {factor:.3g} times as fast as the gyro says "
            "(a right gyro: about 0.9-1): the gyro's unit or scale is wrong")
