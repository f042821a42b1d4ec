"""The graded checks of lesson 09: one step of Mahony's filter, and tau chosen from a rest recording.

As every graded check (:mod:`alohamora_lib.checks`): a passing check prints one line; a failing
one raises :class:`~alohamora_lib.checks.CheckFailed` naming the case, what was expected, what
came back and, when the result matches a usual mistake, words that name it (never the
solution's code); a function that still raises ``NotImplementedError`` fails with
:class:`~alohamora_lib.checks.NotAttempted`. ``thorough=True`` (the hidden tests) adds random
cases, drawn from the grader's seed under :func:`~alohamora_lib.checks.hidden_cases`.

- :func:`check_mahony_step`: ``mahony_step(R, b, w, a, dt, kp, ki) -> (R_new, b_new)`` against
  the library's :func:`~alohamora_lib.mahony` run for one step.
- :func:`check_choose_tau`: ``choose_tau(gyro, accel, dt) -> tau`` (s) against the rest's answer
  (:func:`~alohamora_lib.selfchecks.check_tau`), on the mystery IMU's rest and on other sensors'.

The library's version of the step is :func:`~.references.reference_mahony_step` and its probe
:func:`~.probes.probe_mahony`, in the package's tables beside the other exercises'.
"""
from __future__ import annotations

import contextlib
import io

import numpy as np
from scipy.spatial.transform import Rotation

from .. import allan, selfchecks
from .engine import CheckFailed, NotAttempted, call, show
from .inputs import random_rotations, thorough_rng
from .references import UP, angle_between, mahony_case, reference_mahony_step
from .skeleton import unwrap


# --- one step of Mahony's filter -----------------------------------------------------------------------------

def mahony_variant(R, b, w, a, dt, kp, ki, mistake=None):
    """One Mahony step as :func:`~alohamora_lib.mahony` takes it, or with one named ``mistake``
    (:data:`MAHONY_HINTS`)."""
    rate = w if mistake == "no_bias" else w - b
    turn = Rotation.from_rotvec(rate * dt)
    pred = turn * R if mistake == "gyro_left" else R * turn
    seen = R if mistake == "previous" else pred
    v_est = seen.apply(UP) if mistake == "world_up" else seen.inv().apply(UP)
    v_meas = a if mistake == "raw_accel" else a / np.linalg.norm(a)
    e = np.cross(v_meas, v_est)
    e = kp * e if mistake == "gain_in_error" else e            # the gain put into the error, then applied again
    gain = kp * kp if mistake == "gain_twice" else kp
    correction = Rotation.from_rotvec(gain * (-e if mistake == "sign" else e) * (1.0 if mistake == "no_dt" else dt))
    R_new = correction * pred if mistake == "correction_left" else pred * correction
    b_new = {"integral_sign": b + ki * e * dt, "no_integral": b}.get(mistake, b - ki * e * dt)
    return R_new, b_new


#: The usual mistakes in a Mahony step, in words that name them (no code, no formula the prompt leaves out).
MAHONY_HINTS = {
    "sign": "the correction has the wrong sign: it turns the estimate away from the measured up instead of "
            "towards it (the two vectors of the cross product in the other order, or the correction subtracted)",
    "gain_twice": "the correction is k_P times too strong: the proportional gain is applied twice; apply it once, "
                  "where the error becomes a turn rate",
    "gain_in_error": "the correction is k_P times too strong and the bias moves k_P times too fast: the error was "
                     "multiplied by the proportional gain, which is applied again in the correction; the error is "
                     "the bare cross product, each term applies its own gain once",
    "raw_accel": "the correction is as many times too strong as the accelerometer reads m/s² (about 9.81): the "
                 "accelerometer sample is not normalised; make it a unit vector before the cross product",
    "correction_left": "the correction is on the wrong side of the product: the error is measured in the body frame, "
                       "so its turn follows the prediction on the right, as a body-frame rate does, not on the left",
    "gyro_left": "the gyro's turn is applied on the wrong side: a body-frame rate multiplies the attitude on the "
                 "right",
    "integral_sign": "the attitude is right but the bias moves the wrong way: the integral term must move the bias "
                     "against the error, so that a bias that tilts the estimate is learnt, not doubled",
    "no_integral": "the bias never changes: the integral term (k_I) is missing",
    "no_bias": "the bias estimate is not subtracted from the gyro before the prediction",
    "previous": "the error is measured on the previous attitude: measure it on this step's prediction",
    "world_up": "the estimated up is in the world frame: the cross product needs world up seen in the body frame "
                "(the inverse rotation)",
    "no_dt": "the correction is not scaled by the time step: the gain times the error is a rate; turn by it over "
             "one step",
}

#: (attitude, bias rad/s, gyro rad/s, accel m/s², dt s, kp 1/s, ki 1/s²): cases where every mistake shows.
MAHONY_CASES = {
    "tilted 20°, turning": (Rotation.from_euler("ZYX", [30, 10, 17], degrees=True), np.array([0.02, -0.03, 0.01]),
                            np.array([0.4, -0.3, 0.6]), np.array([1.5, -2.0, 9.4]), 0.02, 2.0, 0.5),
    "upside down, slow": (Rotation.from_euler("ZYX", [-60, 5, 170], degrees=True), np.array([-0.05, 0.04, 0.0]),
                          np.array([0.1, 0.2, -0.1]), np.array([0.8, 1.2, -9.6]), 0.05, 1.5, 1.0),
    "at rest, biased": (Rotation.from_euler("ZYX", [0, 15, -10], degrees=True), np.array([0.03, 0.0, -0.02]),
                        np.array([0.05, 0.06, -0.03]), np.array([-2.5, 1.7, 9.3]), 0.02, 4.0, 2.0),
}

#: How far (deg, rad/s) a step may be from the library's: float32 arithmetic passes, every mistake fails.
MAHONY_TOLERANCE = (1e-4, 1e-7)


def _mahony_result(case, out):
    """``out`` as ``(Rotation, (3,) array)``, or a failed check saying what came back instead."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    if not (isinstance(out, tuple) and len(out) == 2):
        raise CheckFailed(f"mahony_step: case '{case}': return two things, (the new attitude, the new bias), "
                                 f"got {show(out)}")
    R, b = out
    if not isinstance(R, Rotation) or not R.single:
        raise CheckFailed(f"mahony_step: case '{case}': the attitude must be one scipy Rotation (the next "
                                 f"step starts from it), got {type(R).__name__}")
    try:
        b = np.asarray(b, dtype=float)
    except (TypeError, ValueError):
        b = np.full(0, np.nan)
    if b.shape != (3,) or not np.all(np.isfinite(b)):
        raise CheckFailed(f"mahony_step: case '{case}': the bias must be a (3,) array of numbers in rad/s, "
                                 f"got {show(out[1])}")
    return R, b


def check_mahony_step(mahony_step, thorough: bool = False) -> None:
    """Check ``mahony_step(R, b, w, a, dt, kp, ki) -> (R_new, b_new)`` against the library's Mahony filter."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    func = unwrap(mahony_step)
    cases = list(MAHONY_CASES.items())
    if thorough:
        rng = thorough_rng(11)
        cases += [(f"random {i}", mahony_case(rng, random_rotations(rng, 50 + i))) for i in range(4)]
    tol_deg, tol_bias = MAHONY_TOLERANCE
    for case, args in cases:
        R_ref, b_ref = reference_mahony_step(*args)
        R, b = _mahony_result(case, call("mahony_step", case, func, *args))
        off, b_off = angle_between(R, R_ref), float(np.abs(b - b_ref).max())
        if off < tol_deg and b_off < tol_bias:
            continue
        named = [m for m in MAHONY_HINTS
                 if (lambda Rm, bm: angle_between(R, Rm) < tol_deg and np.abs(b - bm).max() < tol_bias)(
                     *mahony_variant(*args, mistake=m))]
        hint = MAHONY_HINTS[named[0]] if named else (
            ("the attitude is off" if off >= tol_deg else "the attitude is right but the bias is off")
            + ": compare each line with the derivation (predict, error, correct, integrate)")
        raise CheckFailed(
            f"mahony_step: case '{case}' failed.\n  expected: attitude {show(R_ref)}, bias "
            f"{show(b_ref)}\n  got:      attitude {show(R)} ({off:.3g}° from the expected), "
            f"bias {show(b)}\n  hint: {hint}")
    print(f"mahony_step: all {len(cases)} cases passed (the library's Mahony to {tol_deg:g}°).")


# --- tau chosen from a rest recording ----------------------------------------------------------------------------

def _random_sensor(rng) -> dict:
    """A MEMS IMU's noise (densities log-uniform over the range of the library's sensors), for a hidden rest."""
    gyro_noise = float(np.exp(rng.uniform(np.log(1e-4), np.log(2e-3))))
    return {"gyro_noise": gyro_noise, "gyro_bias": 20 * gyro_noise, "bias_drift": 5 * gyro_noise,
            "accel_noise": float(np.exp(rng.uniform(np.log(1e-3), np.log(4e-3))))}


def _rest_cases(thorough: bool):
    """``(name, gyro, accel, dt)`` rest recordings: the mystery IMU's, two of the library's sensors and (thorough) two
    random ones."""
    from ..synthetic import CHEAP_IMU, GOOD_IMU

    _, gyro, accel = selfchecks.mystery_rest()
    cases = [("the mystery IMU's two minutes of rest", gyro, accel, 0.01)]
    for name, sensor in (("a calibrated modern IMU", GOOD_IMU), ("a cheap IMU", CHEAP_IMU)):
        _, gyro, accel = allan.simulate_rest(sensor, 100, 60, seed=31)
        cases.append((f"a minute of {name} at rest", gyro, accel, 0.01))
    if thorough:
        rng = thorough_rng(12)
        for i in range(2):
            rate = float(rng.choice([50.0, 100.0, 200.0]))
            _, gyro, accel = allan.simulate_rest(_random_sensor(rng), rate, 60, seed=int(rng.integers(2**31)))
            cases.append((f"random sensor {i}, a minute at {rate:g} Hz", gyro, accel, 1 / rate))
    return cases


def check_choose_tau(choose_tau, thorough: bool = False) -> None:
    """Check ``choose_tau(gyro, accel, dt) -> tau`` (s) on rest recordings: within 30 % of the rest's answer."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    func = unwrap(choose_tau)
    cases = _rest_cases(thorough)
    for case, gyro, accel, dt in cases:
        tau = call("choose_tau", case, func, gyro.copy(), accel.copy(), dt)
        if tau is None:
            raise NotAttempted("choose_tau: not attempted yet: it returns None. Write it in the exercise's "
                                      "cell, run that cell, then this one.")
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                selfchecks.check_tau(tau, gyro, accel, dt)
        except selfchecks.Mismatch as failed:
            raise CheckFailed(f"choose_tau: case '{case}' (dt = {dt:g} s) failed: {failed}") from None
    print(f"choose_tau: all {len(cases)} cases passed.")
