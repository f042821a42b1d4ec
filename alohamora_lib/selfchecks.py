"""Self-checks of the ungraded exercises: the answer is compared, and a wrong one is named.

Each ``check_*`` prints one line when the answer passes, one saying so when it is not
written yet (None, or ``NotImplementedError``), and raises :class:`Mismatch` when it is wrong,
with words that name the likely mistake (never the solution's code or number). Lesson 01:
:func:`check_gyro_factor` (another board's datasheet); 02: :func:`check_clock_offset`; 05:
:func:`check_tau_choice`; 09: :func:`check_tau` (tau for a new IMU from its rest recording; lesson 09's graded
check of the same, and of a Mahony step, is :mod:`~alohamora_lib.checks.lesson09`).
"""
from __future__ import annotations

import numpy as np

from . import allan
from .constants import GRAVITY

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
        hint = (f"too {'long' if tau > k else 'short'}: read the two noise densities again on the plot (slope "
                "-1/2 lines at T = 1 s) and put them into the relation between the Kalman gain and tau")
    raise Mismatch(f"tau = {tau:.3g} s is more than {rel:.0%} off: {hint}")


# --- lessons 01, 02, 05: exercises that give the goal and the test, not the formula ---------------

def _nearest(value: float, guesses, rel: float) -> str | None:
    """The mistake whose predicted value (the pairs' first items) is nearest ``value``, within ``rel``."""
    scored = [(abs(np.log(value / v)), hint) for v, hint in guesses if v > 0 and value > 0]
    if not scored:
        return None
    off, hint = min(scored)
    return hint if off <= np.log(1 + rel) else None


def _number(x, what: str) -> float | None:
    if x is None:
        print(f"not attempted yet: set {what} and run this cell again")
        return None
    try:
        return float(x)
    except (TypeError, ValueError):
        raise Mismatch(f"{what} must be one number, got {x!r}") from None


#: Lesson 01's other IMU: a 12-bit ADC over 0-3.3 V and a rate sensor of 2.5 mV per deg/s.
DATASHEET = {"bits": 12, "full_scale_mv": 3300.0, "mv_per_dps": 2.5}


def gyro_factor(bits: int, full_scale_mv: float, mv_per_dps: float) -> float:
    """rad/s per count of a rate sensor of ``mv_per_dps`` mV/(deg/s) read by a ``bits``-bit ADC over
    ``full_scale_mv``."""
    return full_scale_mv / (2 ** bits - 1) / mv_per_dps * np.pi / 180


def check_gyro_factor(factor) -> None:
    """Is ``factor`` the rad/s per count of :data:`DATASHEET`'s sensor (within 0.1 %: 4095 or 4096 steps)?"""
    k = _number(factor, "factor (rad/s per count)")
    if k is None:
        return
    want = gyro_factor(**DATASHEET)
    if abs(k / want - 1) <= 1e-3:
        print(f"factor = {k:.6g} rad/s per count: passed ({np.degrees(k):.4f} deg/s per count)")
        return
    hint = _nearest(k, [
        (want * 180 / np.pi, "57.3 times too large: that is deg/s per count; the library works in rad/s"),
        (want * np.pi / 180, "57.3 times too small: radians converted twice"),
        (want / 1000, "1000 times too small: the ADC's range and the sensitivity must be in the same unit "
                      "(volts and millivolts mixed)"),
        (want * 1000, "1000 times too large: the ADC's range and the sensitivity must be in the same unit "
                      "(volts and millivolts mixed)"),
        (want * 4095 / 1023, "4 times too large: this ADC has 12 bits, not the course rig's 10"),
        (1 / want, "upside down: that is counts per rad/s"),
        (want * DATASHEET["mv_per_dps"] ** 2, "the sensitivity must divide: more millivolts per deg/s means "
                                              "fewer deg/s in one count"),
        (want * 0.3 * DATASHEET["mv_per_dps"], "that is the course rig's 0.3 (1/3.33 mV per deg/s): this sensor "
                                                "gives 2.5 mV per deg/s"),
    ], 0.01) or (f"too {'large' if k > want else 'small'}: go through the chain again: counts to millivolts "
                 "(the ADC), millivolts to deg/s (the sensor), deg/s to rad/s")
    raise Mismatch(f"factor = {k:.6g} rad/s per count is not this board's: {hint}")


def library_clock_offset(dataset) -> float:
    """Vicon clock minus IMU clock, s, as the library's clock repair finds it for ``dataset`` (lesson 07)."""
    import warnings

    from .preparation import prepare

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the lesson has shown the set's repairs already
        return float(prepare(dataset, repair={"clock"}).clock_offset)


def check_clock_offset(offset, dataset, tolerance: float = 0.003) -> None:
    """Is ``offset`` (s, Vicon clock minus IMU clock) within ``tolerance`` of the library's for ``dataset``?"""
    d = _number(offset, "offset (s)")
    if d is None:
        return
    expected = library_clock_offset(dataset)
    if abs(d - expected) <= tolerance:
        print(f"offset = {1e3 * d:.1f} ms: passed (the library finds {1e3 * expected:.1f} ms)")
        return
    hint = None
    if abs(expected) > 2 * tolerance:
        if abs(d + expected) <= tolerance:
            hint = ("the sign is reversed: the offset is Vicon's clock minus the IMU's, positive when Vicon's "
                    "timestamps run ahead")
        elif min(abs(d - expected - h) for h in (-0.005, 0.005)) <= tolerance / 2:
            hint = ("half a sample off: a rate from two frames belongs to the instant between them, not to "
                    "the first")
        elif abs(d) < tolerance / 3:
            hint = "zero: the timestamps alone cannot show it; compare something both sensors measure"
    hint = hint or _nearest(abs(d), [(abs(expected) * 1000, "in milliseconds: give it in seconds"),
                                     (abs(expected) / 0.01, "in samples: give it in seconds")], 0.2)
    hint = hint or (f"too {'large' if d > expected else 'small'}: leave the gyro's dropouts and Vicon's gaps out "
                    "of the comparison, or they pull it, and step the shift finely (a millisecond)")
    raise Mismatch(f"offset = {d:.4g} s is more than {1e3 * tolerance:.0f} ms off: {hint}")


def check_tau_choice(tau, taus, mean_curve, curves: dict, slack: float = 0.05) -> None:
    """Is ``tau`` (s) within ``slack`` of the lowest mean tilt error of the sweep (``taus``, ``mean_curve``)?

    ``curves`` ``{set: (K,) errors}``, each set's own sweep, to recognise a tau tuned on one set.
    """
    x = _number(tau, "my_tau (s)")
    if x is None:
        return
    taus, mean_curve = np.asarray(taus, float), np.asarray(mean_curve, float)
    if not taus[0] <= x <= taus[-1]:
        raise Mismatch(f"tau = {x:.3g} s is outside the sweep ({taus[0]:g}-{taus[-1]:g} s): "
                       + ("a per-sample weight alpha is not a time constant in seconds" if 0.8 < x < 1 else
                          "choose within the range you measured"))
    at = float(np.interp(np.log(x), np.log(taus), mean_curve))
    best = float(mean_curve.min())
    if at <= (1 + slack) * best:
        print(f"tau = {x:.3g} s: passed, mean tilt error {at:.2f} deg, the sweep's lowest {best:.2f} deg; "
              "now defend it below")
        return
    own = {n: taus[np.argmin(c)] for n, c in curves.items()}
    tuned = [n for n, t in own.items() if abs(np.log(x / t)) < 0.1]
    if tuned:
        hint = f"that is set {tuned[0]}'s own best: one tau must serve every set, and a new one"
    elif 0.8 < x < 1:
        hint = "a per-sample weight alpha, not a time constant in seconds"
    elif x < taus[np.argmin(mean_curve)]:
        hint = "too short: the accelerometer's errors under motion dominate there"
    else:
        hint = "too long: the gyro's errors (scale, dropouts) have grown by then"
    raise Mismatch(f"tau = {x:.3g} s: mean tilt error {at:.2f} deg, {at / best - 1:.0%} above the sweep's lowest "
                   f"({best:.2f} deg, within {slack:.0%} passes): {hint}")
