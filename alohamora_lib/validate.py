"""Every input check, stated once: what the library refuses, warns about or repairs, and its limits.

Three kinds, by name:

* ``validate_*`` refuse (or warn about) data that cannot be what it claims, with
  :class:`AlohamoraDataError`: one line naming the file, the check, what was expected and what was
  seen (and, where one explanation fits, which: "IMUParams rows swapped?", "timestamps in ms?");
* ``as_*`` coerce an estimator's arguments (``t``, ``gyro``, ``accel``, a weight, a gain) to
  checked arrays and floats, refusing what cannot be coerced;
* :func:`keep_samples` and :func:`report_time_jumps` are the repairs every loader shares: samples
  dropped (repeated timestamps, NaN counts) or clock jumps, counted in ``repairs`` and said loudly.

Every limit is a named constant of :mod:`alohamora_lib.constants`. The checks of physics and the rig:

* **timestamps** — finite, never backwards (:func:`validate_timestamps`; the estimators: strictly
  increasing); repeated ones are dropped by :func:`keep_samples`, jumps over
  :data:`~alohamora_lib.constants.MAX_IMU_STEP` reported;
* **ranges** — readings beyond :data:`~alohamora_lib.constants.MAX_SENSOR_RATE` or
  :data:`~alohamora_lib.constants.MAX_SENSOR_ACCEL` are refused, rates beyond
  :data:`~alohamora_lib.constants.IMPLAUSIBLE_RATE` warn (deg/s?);
* **units** — a recording's median step within :data:`~alohamora_lib.constants.SAMPLE_PERIOD_RANGE`, its
  median ``|a|`` within :data:`~alohamora_lib.constants.GRAVITY_BAND` of g; -g along an axis at rest refused
  unless the sign is stated (:func:`validate_accel_sign`);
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

:func:`alohamora_lib.data.load_dataset` runs the timestamp, counts and sample-period checks,
:func:`alohamora_lib.preparation.prepare` the next four, :func:`alohamora_lib.recording.load_recording`
the timestamp, range, unit and gyro-against-gravity checks (and warns of a recording too short to estimate
well, :func:`warn_short`), every estimator the ``as_*``.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from .constants import (ADC_FULL_SCALE, COARSE_CLOCK_FRACTION, GRAVITY, GRAVITY_BAND, IMPLAUSIBLE_RATE, MAX_DROPPED_FRACTION,
                        MAX_IMU_STEP, MAX_SENSOR_ACCEL, MAX_SENSOR_RATE, MIN_OVERLAP, MIN_RATE_AGREEMENT,
                        MIN_RECORDING_SAMPLES, MINUS_G_COSINE, REST_GRAVITY_TOLERANCE, REST_START, SAMPLE_PERIOD_RANGE,
                        SHORT_RECORDING, STUCK_SAMPLES)
from .errors import AlohamoraDataError, DataRepairWarning, ImplausibleDataWarning, ShortRecordingWarning

#: Row names of the raw ``vals`` array, in the file's order.
CHANNELS = ("ax", "ay", "az", "wz", "wx", "wy")
_UNITS = (("ms", 1e3), ("µs", 1e6), ("ns", 1e9))


# --- timestamps: one validator, one repeated-sample rule, one time-jump repair --------------------

def validate_timestamps(where: str, t: np.ndarray, name: str = "time", strict: bool = False) -> None:
    """``t`` (N,) s must be finite and never run backwards; ``strict`` (the estimators, which drop
    nothing): it must increase at every step. ``where`` (a file, or empty) starts the message."""
    at = f"{where}: " if where else ""
    bad = ~np.isfinite(t)
    if bad.any():
        raise AlohamoraDataError(f"{at}{name} holds {bad.sum()} NaN/Inf value(s), first at sample {np.argmax(bad)}")
    steps = np.diff(t)
    if strict:
        if np.any(steps <= 0):
            raise AlohamoraDataError(f"{at}{name} must increase strictly")
        return
    back = np.flatnonzero(steps < 0)
    if back.size:
        i = back[0]
        raise AlohamoraDataError(f"{at}time runs backwards at {back.size} step(s), first from sample {i} to {i + 1} "
                                 f"({t[i]:.13g} -> {t[i + 1]:.13g} s); the samples' order cannot be trusted")


def as_timestamps(where, ts, n: int) -> np.ndarray:
    """A file's ``ts`` as ``(n,)`` seconds, one per sample, at least two (:func:`validate_timestamps`)."""
    ts = np.asarray(ts, dtype=float).ravel()
    if ts.size != n:
        raise AlohamoraDataError(f"{where}: 'ts' has {ts.size} timestamps for {n} samples; they must match")
    if n < 2:
        raise AlohamoraDataError(f"{where}: needs at least 2 samples, has {n}")
    validate_timestamps(where, ts, "'ts'")
    return ts


def not_repeated(t: np.ndarray) -> np.ndarray:
    """``(N,)`` bool: the samples kept by the one repeated-sample rule (the first of equal timestamps)."""
    return np.r_[True, np.diff(t) > 0]


def keep_samples(where, what: str, keep: np.ndarray, repairs: dict, key: str, why: str, hint: str = "",
                 stacklevel: int = 3) -> np.ndarray:
    """Record (``repairs[key]``) and announce the samples a repair drops (``keep`` False); refuse when
    fewer than two would be left or more than :data:`~alohamora_lib.constants.MAX_DROPPED_FRACTION` would go."""
    dropped = int(np.sum(~keep))
    if dropped:
        if keep.sum() < 2 or dropped > MAX_DROPPED_FRACTION * keep.size:
            raise AlohamoraDataError(f"{where}: {dropped} of {keep.size} {what} are {why}: too many to repair")
        warnings.warn(f"{where}: dropped {dropped} of {keep.size} {what} ({why}){hint}", DataRepairWarning,
                      stacklevel=stacklevel)
    repairs[key] = repairs.get(key, 0) + dropped
    return keep


def drop_repeated(where, t: np.ndarray, arrays: list, repairs: dict, key: str, stacklevel: int = 5):
    """``t, arrays, kept indices`` without the samples whose timestamp repeats (:func:`not_repeated`,
    :func:`keep_samples`); a clock coarser than the sampling is named.

    The checks run in this order: fewer than two distinct timestamps is refused first (nothing
    to estimate: no step, no clock to name), then the repeats are counted and announced."""
    keep = not_repeated(t)
    if keep.all() and keep.size >= 2:
        repairs[key] = repairs.get(key, 0)
        return t, arrays, np.arange(t.size)  # nothing to drop: no copies
    if keep.sum() < 2:
        held = ("no samples" if t.size == 0 else "one sample" if t.size == 1
                else f"{t.size} samples, all at one timestamp ({float(t[0]):.13g} s)")
        raise AlohamoraDataError(f"{where}: {held}; at least two samples with distinct timestamps are needed")
    hint = ""
    if np.sum(~keep) > COARSE_CLOCK_FRACTION * keep.size:  # many repeats: the clock's resolution, not a glitch
        hint = (f"; the time column moves in steps of {float(np.diff(t[keep]).min()):.3g} s, coarser than the "
                "sensor samples: export finer timestamps (µs, or s with more decimals)")
    keep_samples(where, "samples", keep, repairs, key, "repeated timestamps", hint, stacklevel)
    return t[keep], [None if a is None else a[keep] for a in arrays], np.flatnonzero(keep)


def warn_short(where, t: np.ndarray, stacklevel: int = 3) -> None:
    """Warn (:class:`~alohamora_lib.errors.ShortRecordingWarning`) of a recording ``t`` (N,) s shorter than
    :data:`~alohamora_lib.constants.SHORT_RECORDING`: it is estimated, but the filters have not settled."""
    span = float(t[-1] - t[0])
    if span < SHORT_RECORDING:
        warnings.warn(f"{where}: {t.size} samples over {span:.3g} s, shorter than the {SHORT_RECORDING:g} s the "
                      "estimators need to settle (the filters' time constants, the gyro bias at rest): its "
                      "attitudes are computed, but poorly; record longer", ShortRecordingWarning, stacklevel=stacklevel)


def report_time_jumps(where, t: np.ndarray, repairs: dict, stacklevel: int = 3) -> None:
    """Count (``repairs["imu_time_jumps"]``) and announce steps of ``t`` over :data:`~alohamora_lib.constants.MAX_IMU_STEP`."""
    steps = np.diff(t)
    jumps = steps > MAX_IMU_STEP
    repairs["imu_time_jumps"] = int(jumps.sum())
    if jumps.any():
        warnings.warn(f"{where}: the IMU clock jumps by up to {steps.max():.2f} s at {jumps.sum()} place(s): the gyro "
                      "is integrated across them", DataRepairWarning, stacklevel=stacklevel)


# --- an estimator's arguments: coerced, or refused ------------------------------------------------

def as_times(t) -> np.ndarray:
    """``(N,)`` float seconds, strictly increasing and finite, or an :class:`AlohamoraDataError`."""
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise AlohamoraDataError("t must be real numbers (s)") from None
    if t.ndim != 1 or t.size < 1:
        raise AlohamoraDataError(f"t must be a non-empty 1-D array of seconds, got shape {t.shape}")
    validate_timestamps("", t, "t", strict=True)
    steps = np.diff(t)
    if t.size >= MIN_RECORDING_SAMPLES and np.median(steps) > SAMPLE_PERIOD_RANGE[1]:  # a recording, not a step or two
        warnings.warn(f"t steps by {np.median(steps):.4g} (median), slower than any IMU if these are seconds: is t "
                      "in ms or µs? The estimators take seconds", ImplausibleDataWarning, stacklevel=4)
    return t


def as_vectors(name: str, a, n: int, limit: float | None = None, unit: str = "") -> np.ndarray:
    """``(n, 3)`` finite float array (within ``±limit``), or an :class:`AlohamoraDataError` naming ``name``."""
    try:
        a = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise AlohamoraDataError(f"{name} must be real numbers") from None
    if a.shape != (n, 3):
        raise AlohamoraDataError(f"{name} must have shape ({n}, 3) to match t, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise AlohamoraDataError(f"{name} holds {np.sum(~np.isfinite(a))} NaN/Inf values")
    if limit is not None and a.size and max(a.max(), -a.min()) > limit:
        beyond = np.abs(a).max(axis=1) > limit
        i = int(np.argmax(beyond))
        raise AlohamoraDataError(f"{name} reads {np.abs(a[i]).max():.3g} {unit} at sample {i} ({int(beyond.sum())} "
                                 f"sample(s) beyond {limit:g} {unit}), far past any sensor's range: a corrupt value")
    return a


def warn_fast_gyro(gyro: np.ndarray, where: str = "", advice: str = "? The estimators take rad/s",
                   stacklevel: int = 5) -> None:
    """Warn (never refuse: a 4000 deg/s gyro exists) of rates beyond :data:`~alohamora_lib.constants.IMPLAUSIBLE_RATE`."""
    peak = float(max(gyro.max(), -gyro.min())) if gyro.size else 0.0
    if peak > IMPLAUSIBLE_RATE:
        warnings.warn(f"{where + ': the ' if where else ''}gyro reaches {peak:.1f} rad/s ({np.degrees(peak):.0f} "
                      f"deg/s), beyond what MEMS gyros report: are these deg/s{advice}", ImplausibleDataWarning,
                      stacklevel=stacklevel)


def as_gyro(gyro, n: int) -> np.ndarray:
    """``(n, 3)`` rad/s; warns (does not refuse) beyond :data:`~alohamora_lib.constants.IMPLAUSIBLE_RATE`."""
    gyro = as_vectors("gyro", gyro, n, MAX_SENSOR_RATE, "rad/s")
    warn_fast_gyro(gyro)  # its caller's caller: the estimator's user
    return gyro


def as_inputs(t, gyro, accel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Checked ``t (N,)`` s, ``gyro (N, 3)`` rad/s and ``accel (N, 3)`` m/s².

    Any finite rate is accepted; rates beyond :data:`~alohamora_lib.constants.IMPLAUSIBLE_RATE`
    (past what any MEMS gyro reports) only warn, since they usually mean deg/s; so do a median
    sample period over half a second (ms or µs?) and an accelerometer whose median length lies in
    :data:`~alohamora_lib.constants.GRAVITY_BAND` read as m/s² (g?).
    """
    t = as_times(t)
    gyro = as_gyro(gyro, t.size)
    accel = as_vectors("accel", accel, t.size, MAX_SENSOR_ACCEL, "m/s²")
    length = float(np.median(np.linalg.norm(accel, axis=1)))  # as_times refused an empty t
    if GRAVITY_BAND[0] < length < GRAVITY_BAND[1]:
        warnings.warn(f"accel's median length is {length:.3g}: is it in g? The estimators take m/s² (multiply by "
                      f"{GRAVITY}); the complementary filter's gate and the rest detector measure in m/s²",
                      ImplausibleDataWarning, stacklevel=3)
    return t, gyro, accel


def as_weight(name: str, value) -> float:
    """A weight in [0, 1] (alpha), as float."""
    if not isinstance(value, (int, float, np.floating, np.integer)) or not 0.0 <= value <= 1.0:
        raise AlohamoraDataError(f"{name} is the gyro weight and must lie in [0, 1], got {value}")
    return float(value)


def as_gain(name: str, value, unit: str) -> float:
    """A finite, non-negative gain in ``unit``, as float."""
    if not isinstance(value, (int, float, np.floating, np.integer)) or not (np.isfinite(value) and value >= 0):
        raise AlohamoraDataError(f"{name} is a gain in {unit} and must be finite and >= 0, got {value}")
    return float(value)


# --- a recording's values and units --------------------------------------------------------------

def validate_ranges(where, gyro: np.ndarray, accel: np.ndarray) -> None:
    """Refuse readings far beyond any sensor's range (a 1e300 spike), naming the first sample."""
    try:
        as_vectors("gyro", gyro, len(gyro), MAX_SENSOR_RATE, "rad/s")
        as_vectors("accel", accel, len(accel), MAX_SENSOR_ACCEL, "m/s^2")
    except AlohamoraDataError as exc:
        raise AlohamoraDataError(f"{where}: the {exc}; drop or fix those rows before loading") from None


def validate_accel_sign(where, t: np.ndarray, accel: np.ndarray) -> None:
    """Refuse an accelerometer that reads -g along any axis over its first :data:`~alohamora_lib.constants.REST_START`
    s (the gravity direction at rest, whatever the axis: a device that starts on its side too) unless its sign
    is stated (``accel_sign``)."""
    first = accel[t - t[0] <= REST_START]
    mean = first.mean(axis=0)
    g = float(np.linalg.norm(mean))
    axis = int(np.argmax(np.abs(mean)))
    if not GRAVITY_BAND[0] * GRAVITY <= g <= GRAVITY_BAND[1] * GRAVITY or mean[axis] >= -MINUS_G_COSINE * g:
        return
    lay = "face down" if axis == 2 else f"on its side (its -{'xyz'[axis]} axis up)"
    raise AlohamoraDataError(
        f"{where}: accelerometer-sign check: over the first {first.shape[0]} samples ({REST_START:g} s) it reads "
        f"{mean[axis]:.2f} m/s^2 on {'xyz'[axis]}, expected +g along up at rest: its sign is CoreMotion's (iOS; pass "
        f"accel_sign=-1 to flip it), or the device lay {lay} at the start (pass accel_sign=1 to use it as it is)")


def validate_units(where, t: np.ndarray, gyro: np.ndarray, accel: np.ndarray, how) -> None:
    """Refuse what the stated units cannot mean: a sample rate, gyro rates or a gravity off by a unit factor.

    ``how(kind)`` says how to state the ``"time"``, ``"gyro"`` or ``"accel"`` unit (ends each message).
    """
    step = float(np.median(np.diff(t)))
    lo, hi = SAMPLE_PERIOD_RANGE
    if not lo <= step <= hi:
        hint = "a finer unit (ms, µs) read as a coarser one?" if step > hi else "a coarser unit read as a finer one?"
        raise AlohamoraDataError(f"{where}: the median time step is {step:.3g} s ({1 / step:.3g} Hz), outside "
                                 f"{lo:g}-{hi:g} s: is the time unit right ({hint})? {how('time')}")
    warn_fast_gyro(gyro, str(where), " read as rad/s? " + how("gyro"), stacklevel=4)
    g = float(np.median(np.sqrt(np.einsum("ij,ij->i", accel, accel))))  # no (N, 3) temporary: long recordings
    low, high = GRAVITY_BAND
    if not low * GRAVITY <= g <= high * GRAVITY:
        if g < 0.2:
            hint = "near 0: acceleration without gravity (a 'linear acceleration' sensor) cannot give tilt"
        elif low <= g <= high:
            hint = "about 1: g read as m/s^2?"
        elif 50 <= g <= 200:
            hint = "about 9.81 times g: m/s^2 read as g?"
        else:
            hint = "not gravity's 9.81"
        raise AlohamoraDataError(f"{where}: the accelerometer's median magnitude is {g:.3g} m/s^2 ({hint}); "
                                 + how("accel"))
    validate_gyro_turns_gravity(where, t, gyro, accel)


# --- the course rig's raw counts -----------------------------------------------------------------

def as_counts(vals) -> np.ndarray:
    """Raw ``(6, N)`` counts as floats, refused unless 10-bit ADC counts (the file-level check: :func:`validate_counts`)."""
    vals = np.asarray(vals)
    if vals.ndim != 2 or vals.shape[0] != 6:
        raise AlohamoraDataError(f"raw IMU values must be 6xN, got shape {vals.shape}")
    vals = vals.astype(float)
    finite = vals[np.isfinite(vals)]
    if finite.size and (finite.min() < 0 or finite.max() > ADC_FULL_SCALE):
        raise AlohamoraDataError(
            f"raw IMU values must be counts of the rig's 10-bit ADC (0-{ADC_FULL_SCALE}), got "
            f"{finite.min():g} to {finite.max():g}: counts of another ADC (16-bit?) or values already in physical units")
    return vals


def as_imu_params(params) -> tuple[np.ndarray, np.ndarray]:
    """``IMUParams`` ``(2, 3)`` as its scale row and bias row."""
    params = np.asarray(params, dtype=float)
    if params.shape != (2, 3):
        raise AlohamoraDataError(f"IMUParams must be 2x3 (scale row, bias row), got shape {params.shape}")
    return params[0], params[1]


def validate_imu_params(source, params: np.ndarray) -> None:
    """A file's ``IMUParams``: ``(2, 3)``, finite, with non-zero scales."""
    if params.shape != (2, 3):
        raise AlohamoraDataError(f"{source}: IMUParams must be 2x3 (scale row, bias row), got {params.shape}")
    if not np.all(np.isfinite(params)) or np.any(params[0] == 0):
        raise AlohamoraDataError(f"{source}: IMUParams must be finite with non-zero scales, got {params.tolist()}")


def validate_counts(source, vals: np.ndarray) -> None:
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


def validate_sample_period(source, ts: np.ndarray, what: str = "an IMU") -> None:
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


def validate_rest_gravity(source, vals: np.ndarray, params: np.ndarray, n_rest: int) -> None:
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


def validate_overlap(source, inside: int, total: int, imu_span, truth_span) -> None:
    """The truth must cover at least :data:`MIN_OVERLAP` of the ``total`` IMU samples (``inside`` are covered)."""
    if inside >= MIN_OVERLAP * total and inside >= 2:
        return
    raise AlohamoraDataError(
        f"{source}: overlap check: Vicon ({truth_span[0]:.3f}-{truth_span[1]:.3f} s) covers {inside} of the "
        f"IMU's {total} samples ({imu_span[0]:.3f}-{imu_span[1]:.3f} s), expected at least {MIN_OVERLAP:.0%}: "
        "the two files are not one recording, or their clocks differ")


def validate_clock_offset(source, offset: float, max_offset: float, step: float) -> None:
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


def validate_truth_frame(source, t: np.ndarray, gyro: np.ndarray, truth: Rotation, usable: np.ndarray,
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
#: Least tilting (RMS of ``du/dt`` along ``u × ω``, rad/s) and least correlation for a verdict of :func:`validate_gyro_turns_gravity`.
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


def validate_gyro_turns_gravity(source, t: np.ndarray, gyro: np.ndarray, accel: np.ndarray) -> None:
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
