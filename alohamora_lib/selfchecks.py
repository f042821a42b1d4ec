"""Self-checks of the ungraded exercises: the answer is compared, and a wrong one is named.

Each ``check_*`` prints one line when the answer passes and raises :class:`Mismatch` when it
does not, with words that name the likely mistake (never the solution's code). Lesson 09:
:func:`check_tau` (tau for a new IMU from its rest recording) and :func:`check_mahony_step`
(one step of Mahony's filter, against the library's :func:`~alohamora_lib.mahony`).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from . import allan
from .constants import GRAVITY
from .estimators.mahony import mahony

UP = np.array([0.0, 0.0, 1.0])
#: A sensor the exercise does not describe: a mid-range MEMS IMU (rad/s/√Hz, m/s²/√Hz, rad/s).
MYSTERY_IMU = {"gyro_noise": 4e-4, "gyro_bias": 0.005, "bias_drift": 0.002, "scale_error": (0.003, -0.002, 0.002),
               "accel_noise": 1.5e-3}


class Mismatch(AssertionError):
    """A self-check failed; the message says what was expected, what came back and the likely mistake."""


def mystery_rest(duration: float = 120.0, rate: float = 100.0):
    """The exercise's rest recording: ``t`` (N,) s, ``gyro`` (N, 3) rad/s, ``accel`` (N, 3) m/s²."""
    return allan.simulate_rest(MYSTERY_IMU, rate, duration, seed=909)


# --- tau from a rest recording -----------------------------------------------------------------

def _near(x, y, rel) -> bool:
    return bool(np.isfinite(x) and abs(x / y - 1) <= rel)


def check_tau(tau, gyro, accel, dt: float, rel: float = 0.3) -> None:
    """Is ``tau`` (s) the time constant the rest recording ``gyro``, ``accel`` (N, 3) asks for?

    Accepted within ``rel`` of the crossing of the two Allan curves
    (:func:`~alohamora_lib.allan.tau_from_rest`) or of :func:`~alohamora_lib.allan.kalman_tau`.
    """
    T, g = allan.allan_deviation(np.asarray(gyro)[:, :2], dt)
    _, a = allan.allan_deviation(np.asarray(accel)[:, :2], dt)
    n_g, n_a = allan.noise_terms(T, g).density, allan.noise_terms(T, a).density
    expected = (allan.tau_from_rest(gyro, accel, dt), allan.kalman_tau(n_g, n_a))
    if tau is None:
        print("not attempted yet: set my_tau to your tau in seconds and run this cell again")
        return
    try:
        tau = float(tau)
    except (TypeError, ValueError):
        raise Mismatch(f"tau must be one number of seconds, got {tau!r}") from None
    if any(_near(tau, e, rel) for e in expected):
        print(f"tau = {tau:.3g} s: passed (the crossing of the two curves is at {expected[0]:.3g} s)")
        return
    k = expected[1]
    as_alpha = -dt / np.log(tau) if 0 < tau < 1 else np.inf    # the tau that tau would mean as an alpha
    guesses = [  # (how far off, in log ratio; the mistake it would be)
        (abs(np.log(as_alpha / k)), "this is a per-sample weight alpha, not a time in seconds: turn it into tau"),
        (abs(np.log(tau / (k * GRAVITY))), "9.81 times too long: the accelerometer's density is in m/s²/√Hz; "
                                           "its tilt noise, in rad/√Hz, is that divided by g"),
        (abs(np.log(tau / (k / GRAVITY))), "9.81 times too short: g is on the wrong side"),
        (abs(np.log(tau * k)), "the ratio is upside down: a noisier accelerometer must make the filter trust the "
                               "gyro longer")]
    off, hint = min(guesses) if tau > 0 else (np.inf, "")
    if off > np.log(1 + rel):
        hint = ("read the two noise densities again on the plot (slope -1/2 lines at T = 1 s) and put them "
                "into the relation between the Kalman gain and tau")
    raise Mismatch(f"tau = {tau:.3g} s, expected about {expected[1]:.3g} s (within {rel:.0%}): {hint}")


# --- one step of Mahony's filter ---------------------------------------------------------------

def _step(R, b, w, a, dt, kp, ki, mistake=None):
    """One Mahony step as :func:`~alohamora_lib.mahony` takes it, or with one named ``mistake``."""
    rate = w if mistake == "no_bias" else w - b
    pred = Rotation.from_rotvec(rate * dt) * R if mistake == "left" else R * Rotation.from_rotvec(rate * dt)
    seen = R if mistake == "previous" else pred
    v_est = seen.apply(UP) if mistake == "world_up" else seen.inv().apply(UP)
    v_meas = a if mistake == "raw_accel" else a / np.linalg.norm(a)
    e = np.cross(v_meas, v_est)
    turn = -e if mistake == "sign" else e
    R_new = pred * Rotation.from_rotvec(kp * turn * (1.0 if mistake == "no_dt" else dt))
    b_new = {"integral_sign": b + ki * e * dt, "no_integral": b}.get(mistake, b - ki * e * dt)
    return R_new, b_new


MISTAKES = {
    "sign": "the correction turns the estimate away from the measured up: the order of the two vectors in the "
            "cross product is reversed (the error is measured x estimated)",
    "integral_sign": "the attitude is right but the bias moves the wrong way: the integral term must move the "
                     "bias against the error, so that a bias that tilts the estimate is learnt, not doubled",
    "no_integral": "the bias never changes: the integral term (ki) is missing",
    "raw_accel": "the correction is 9.81 times too strong: the accelerometer sample must be normalised to a "
                 "unit vector before the cross product",
    "no_bias": "the bias estimate is not subtracted from the gyro before the prediction",
    "previous": "the error is measured on the previous attitude: measure it on the prediction of this step",
    "world_up": "the estimated up is in the world frame: the cross product needs world up seen in the body "
                "frame (the inverse rotation)",
    "left": "the gyro's turn is applied on the wrong side: a body-frame rate multiplies on the right",
    "no_dt": "the correction is not scaled by the time step: the gain times the error is a rate, turn by it "
             "over one step",
}

#: (attitude, bias rad/s, gyro rad/s, accel m/s², dt s, kp 1/s, ki 1/s²): cases where every mistake shows.
CASES = {
    "tilted 20 deg, turning": (Rotation.from_euler("ZYX", [30, 10, 17], degrees=True), np.array([0.02, -0.03, 0.01]),
                               np.array([0.4, -0.3, 0.6]), np.array([1.5, -2.0, 9.4]), 0.02, 2.0, 0.5),
    "upside down, slow": (Rotation.from_euler("ZYX", [-60, 5, 170], degrees=True), np.array([-0.05, 0.04, 0.0]),
                          np.array([0.1, 0.2, -0.1]), np.array([0.8, 1.2, -9.6]), 0.05, 1.0, 1.0),
    "at rest, biased": (Rotation.from_euler("ZYX", [0, 15, -10], degrees=True), np.array([0.03, 0.0, -0.02]),
                        np.array([0.03, 0.01, -0.02]), np.array([-2.5, 1.7, 9.3]), 0.01, 4.0, 2.0),
}


def reference_step(R, b, w, a, dt, kp, ki):
    """The library's step: :func:`~alohamora_lib.mahony` on two samples (gyro constant over the step)."""
    rots, bias = mahony([0.0, dt], np.vstack([w, w]), np.vstack([a, a]), kp=kp, ki=ki, initial=R, bias0=b,
                        return_bias=True)
    return rots[1], bias[1]


def _angle(R1, R2) -> float:
    return float(np.degrees((R1.inv() * R2).magnitude()))


def _as_result(out, case):
    if not (isinstance(out, tuple) and len(out) == 2):
        raise Mismatch(f"case '{case}': return two things, (the new attitude, the new bias), got {type(out).__name__}")
    R, b = out
    if not isinstance(R, Rotation) or not R.single:
        raise Mismatch(f"case '{case}': the attitude must be one scipy Rotation, got {type(R).__name__}")
    b = np.asarray(b, dtype=float)
    if b.shape != (3,):
        raise Mismatch(f"case '{case}': the bias must be a (3,) array in rad/s, got shape {b.shape}")
    return R, b


def check_mahony_step(step) -> None:
    """Compare ``step(R, b, w, a, dt, kp, ki) -> (R_new, b_new)`` with the library's Mahony on :data:`CASES`."""
    for case, args in CASES.items():
        R_ref, b_ref = reference_step(*args)
        try:
            out = step(*args)
        except NotImplementedError:
            print("not attempted yet: write mahony_step, then run this cell again")
            return
        R, b = _as_result(out, case)
        off, b_off = _angle(R, R_ref), float(np.abs(b - b_ref).max())
        if off < 1e-6 and b_off < 1e-9:
            continue
        named = [m for m in MISTAKES if (lambda Rm, bm: _angle(R, Rm) < 1e-6 and np.abs(b - bm).max() < 1e-9)(
            *_step(*args, mistake=m))]
        hint = MISTAKES[named[0]] if named else ("the attitude is off" if off >= 1e-6 else "the bias is off") + \
            ": compare each line with the derivation (predict, error, correct, integrate)"
        raise Mismatch(f"case '{case}': the attitude is {off:.3g} deg from the library's and the bias "
                       f"{b_off:.2g} rad/s off: {hint}")
    print(f"mahony_step: passed {len(CASES)} cases (the library's Mahony to 1e-6 deg)")
