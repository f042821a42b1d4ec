"""Self-checks for the lessons' graded exercises, with hints for the usual mistakes.

Each ``check_<exercise>(student_function)`` runs the student's function on small cases whose
answer is known and on the loaded data, and compares it with the library. A passing check
prints one line; a failing one raises :class:`CheckFailed` whose message says, in plain
words, which case failed, what was expected, what came back, and (when the result matches a
usual mistake) a hint that names the mistake without handing over the solution: the
handout's accelerometer formula, degrees for radians, the gyro rows not reordered, uint16
counts wrapping around, the bias taken during motion, the increment multiplied on the wrong
side, Euler angles summed, ``atan`` for ``atan2``, the sign of pitch, alpha the wrong way
round. Tolerances (:data:`TOLERANCES`) accept float32 arithmetic. A function that still
raises ``NotImplementedError`` fails with :class:`NotAttempted`.

``thorough=True`` (the hidden tests of the graded notebooks) adds random cases and every
data set found; under :func:`hidden_cases` the random cases come from a seed of the
grader's. :func:`probe_cases` gives random inputs on which the grader compares a student's
function with the library's. :func:`yours_or_library` lets the rest of a lesson run on the
library's version while the student's is not written yet. Only the library's public API is
used.
"""
from __future__ import annotations

import contextlib
import contextvars
import functools
import inspect
import io
import warnings
import weakref

import numpy as np
from scipy.spatial.transform import Rotation

from . import (COURSE_TAU, GRAVITY, align, alpha_for, complementary, convert, find_datasets, integrate_gyro,
               load_dataset, prepare, resolve_root, tilt_from_gravity, time_constant)
from .rotations import euler_zyx, from_euler_zyx, up_in_body

G = GRAVITY

HINTS = {
    "handout": "this is the handout's formula (raw + b) / s, about 100 000 g at rest: it holds for a bias in counts and "
               "a scale in counts per g, but IMUParams stores s in g per count and b in g: let the units decide how "
               "raw, s and b combine (and give the result in m/s²)",
    "in_g": "the result is in g, not m/s²: one g is 9.81 m/s²",
    "degrees": "the numbers are 57.3 (180/pi) times too large: degrees per second where the library works in radians "
               "per second; the gyro's sensitivity is given in degrees per second: convert to radians once, and leave "
               "the result in radians (no np.degrees, no 180/pi)",
    "radians_twice": "the numbers are 57.3 (180/pi) times too small: converted to radians twice, or divided by 180/pi "
                     "where pi/180 was meant: convert degrees to radians once",
    "gyro_rows": "the gyro rows are not reordered: vals stores the gyro as wz, wx, wy (rows 3, 4, 5), and the result's "
                 "columns are wx, wy, wz",
    "bias_motion": "the bias is not the mean of the first n_rest samples: it must be taken at rest, at the start "
                   "(a bias taken during motion, or over the whole set, absorbs part of the motion)",
    "no_bias": "no bias was subtracted: at rest the gyro reads a few hundred counts, not 0; subtract its rest level, "
               "measured on the first n_rest samples, before scaling",
    "precision": "float16 keeps about 3 significant digits and float32 about 7 (which the check accepts unless its "
                 "errors add up): compute in float64, NumPy's default",
    "uint16": "some rates are about 1106 rad/s, 65536 counts: the counts are uint16, unsigned 16-bit integers, which "
              "cannot go below 0, so a subtraction below 0 wrapped around to 65536 minus a little: turn the counts into "
              "floats before subtracting",
    "euler_sum": "this adds the body rates to the Euler angles (roll += wx dt, pitch += wy dt, yaw += wz dt), the naive "
                 "method of this lesson: body rates are not Euler-angle rates once the body is tilted; turn the "
                 "attitude itself, as a rotation about the body's axes",
    "rotvec_degrees": "the turn is 57.3 (180/pi) times too small: Rotation.from_rotvec(..., degrees=True) reads its "
                      "vector in degrees, but rate times dt is in radians (rad/s times s): no degrees=True",
    "turn_degrees": "the turn is 57.3 (180/pi) times too large: the rates come in rad/s already, so rate times dt is in "
                    "radians: no np.degrees, no 180/pi",
    "gyro_step_rotation": "gyro_step returned a scipy Rotation: it must return the attitude as a (4,) quaternion [x, y, "
                          "z, w] (the Rotation's as_quat()), which integrate feeds into the next step",
    "slerp_frame": "the step from R_i to R_(i+1) is taken in the world frame but applied in the body frame, on the "
                   "right: the relative rotation must be measured in the frame in which it is applied",
    "slerp_end": "at t = ts[-1] (the last frame's time) there is no frame after it, so the index runs past the end: use "
                 "the last step, from frame M-2 to frame M-1, there (its fraction s is 1)",
    "vicon_length": "the mask has one entry per Vicon frame, shape (M,): it must have one per IMU sample, shape (N,), "
                    "True for the IMU samples inside Vicon's time range",
    "float32_time": "the timestamps lost their digits: unix times of about 1.3e9 s in float32 are 128 s apart; keep "
                    "timestamps in float64",
    "up_x_sign": "x has the wrong sign: at a positive pitch (nose down) world up leans towards the tail, the body's -x",
    "not_rotation": "return a scipy Rotation, of one rotation per requested time",
    "not_bool": "return booleans (True / False), one per IMU sample",
    "not_array": "the lesson's next cells compute with the result as an array (a list has no .T and cannot be "
                 "divided by a number)",
    "accel": "let the units decide the formula: s is in g per count, b in g, and the result in m/s²; the accelerometer "
             "is rows 0, 1, 2 of vals",
    "gyro": "the result is [wx, wy, wz] in rad/s, each with its rest level (the mean of its first n_rest samples) "
            "subtracted: check the factor per count, its unit and the row order",
    "overlap": "True exactly for the IMU samples from the first to the last Vicon timestamp, both ends included",
    "slerp": "each time t lies in one step, from frame i to frame i+1 (the last step for t = ts[-1]); the result turns "
             "from R[i] towards R[i+1] about one fixed axis, by the fraction of the step elapsed",
    "gyro_step": "turn the attitude q by the mean rate over the step, about the body's axes, for dt seconds",
    "quat_shape": "return a (4,) quaternion [x, y, z, w] (a Rotation's as_quat())",
    "quat_norm": "a rotation's quaternion has length 1: compose rotations, do not add quaternions",
    "integrate": "entry 0 is start, at t[0]; each next entry is your gyro_step from the previous entry over its own "
                 "step of time: N rotations in all",
    "roll_pitch": "roll and pitch in rad, one row [roll, pitch] per sample: work a few attitudes out by hand (level, "
                  "rolled, pitched, upside down), minding the course's sign of pitch (positive is nose down)",
    "gravity_in_body": "world up, (0, 0, 1) in the world, seen from the body: check your result at level, rolled 90° "
                       "and pitched 90° (nose down: up along the body's -x)",
    "complementary_step": "h_next blends the previous h, as seen from the new body frame, with the accelerometer's "
                          "direction, weighted alpha and 1 - alpha",
    "loop": "the one-step cases pass but the loop does not: carry h from step to step unchanged",
    "left_right": "the increment is multiplied on the wrong side: on the left it turns the body about the world's axes, "
                  "but the gyro measures turns about the body's own axes, which act on the other side",
    "atan": "roll is folded into ±90°: atan of the ratio a_y / a_z loses the signs of a_y and a_z; the two-argument "
            "arctangent keeps both",
    "alpha_swap": "alpha is the wrong way round: alpha is the weight of the gyro path, "
                  "h = alpha * (gyro prediction) + (1 - alpha) * (accelerometer) (the seed report's alpha is our 1 - alpha)",
    "alpha_swap_tau": "alpha is the wrong way round: alpha is the gyro path's weight, nearer 1 the longer tau is: "
                      "alpha = exp(-dt / tau), tau = -dt / ln(alpha); 1 - alpha is the accelerometer's weight",
    "transposed": "the array is transposed: return one row per sample",
    "scalar_first": "the quaternion is scalar-first: the library (and scipy) use scalar-last [x, y, z, w]",
    "trapezoid": "one sample's rate was used for the whole step: the rate over a step is the mean of its two samples' "
                 "rates (the trapezoid rule)",
    "strict": "the first and last Vicon instants count as inside: an IMU sample exactly at either end is True",
    "not_mask": "return a boolean mask of shape (N,), one entry per IMU sample, not the indices",
    "euler_lerp": "the interpolation takes the long way round ±180° (Euler angles or matrix entries interpolated): "
                  "interpolate the rotation from one frame to the next, about one fixed axis (lesson 02's SLERP)",
    "not_normalised": "the accelerometer reading was blended as it is, in m/s²: only its direction, of length 1, is "
                      "blended",
    "by_g": "the accelerometer reading was divided by g: under motion |a| is not 9.81, and only its direction (of "
            "length 1, whatever |a| is) is blended",
    "normalised_h": "leave h_next as the blend gives it, do not divide it by its length: the exercise asks for the "
                    "plain blend (a little shorter than 1; the filter normalises only when it builds the attitude)",
    "input_w_first": "q comes in scalar-last, [x, y, z, w], as scipy reads and writes quaternions: do not reorder it",
    "fixed_dt": "the steps are not all equally long: each step lasts the time between its two samples, not t[1] - t[0] "
                "or 0.01 s",
    "one_late": "each attitude is one sample late: the result starts with start at t[0], and entry k is the attitude "
                "after the step from t[k-1] to t[k]",
    "atan2_order": "np.arctan2(y, x) takes the opposite side first (y, then x): its two arguments are the other way "
                   "round",
    "pitch_sign": "pitch has the wrong sign: in this course positive pitch is nose down (a right-handed turn about the "
                  "body's y, which points to the left), and a nose-down body sees world up lean towards its tail, a "
                  "negative a_x",
    "step_forward": "the up direction is turned the wrong way: h is fixed in the world and seen from the previous body "
                    "frame; the body turned by step, so seen from the new frame h turns the opposite way, by the "
                    "inverse of step",
    "tau_dt": "tau and alpha are linked through the sample period dt: alpha = exp(-dt / tau), tau = -dt / ln(alpha)",
    "tau_sign": "the sign is off: alpha = exp(-dt / tau) is below 1 for every tau > 0, and tau = -dt / ln(alpha) is "
                "positive, because ln(alpha) < 0 for alpha in (0, 1)",
    "tau_log10": "np.log10 is the base-10 logarithm: exp and ln belong together, so use np.log (the natural logarithm)",
    "tau_approx": "that is only a first-order approximation of tau (alpha * dt / (1 - alpha) undoes alpha ≈ "
                  "tau / (tau + dt), dt / (1 - alpha) undoes alpha ≈ 1 - dt / tau), a few % off at alpha = 0.96: the "
                  "exercise asks for the exact inverse of alpha = exp(-dt / tau), tau = -dt / ln(alpha)",
    "tilt_degrees": "the angles are 57.3 (180/pi) times too large: roll_pitch returns roll and pitch in radians, as "
                    "np.arctan2 gives them: no np.degrees, no 180/pi",
    "unit_vector_g": "every value is 9.81 times the expected one: gravity_in_body returns the direction of world up in "
                     "the body frame, a unit vector (length 1, no unit), not the accelerometer's reading in m/s²: "
                     "leave out the 9.81",
    "inputs_radians_twice": "roll and pitch come in radians already: use them as they are, without np.radians or pi/180",
    "roll_sin_cos": "sin and cos of roll are swapped between y and z: at level (roll = pitch = 0) up is the body's z, "
                    "(0, 0, 1), and rolled by +90° (left side up) it is the body's y, (0, 1, 0)",
    "no_accel_term": "the accelerometer's part is missing: the new h blends the gyro's prediction (weight alpha) with "
                     "the accelerometer's direction (weight 1 - alpha)",
    "tau_inverted": "tau_from_alpha must undo alpha_from_tau: alpha = exp(-dt / tau) gives ln(alpha) = -dt / tau, so "
                    "tau = -dt / ln(alpha): dt divided by the logarithm, not multiplied by it",
    "alpha_approx": "that is only the first-order approximation of alpha, right while dt is much shorter than tau "
                    "(tau / (tau + dt) and 1 - dt / tau both are): the exercise asks for the exact weight, "
                    "alpha = exp(-dt / tau), the decay of a first-order low-pass over one step",
}

#: What each exercise returns, in which unit (said when a constant factor is off).
RETURNS = {"accel_to_mps2": "the acceleration in m/s², shape (N, 3)",
           "gyro_to_rads": "the body rates [wx, wy, wz] in rad/s, shape (N, 3)",
           "roll_pitch": "[roll, pitch] in radians, shape (N, 2)",
           "gravity_in_body": "world up in the body frame, a unit vector (no unit), shape (N, 3)",
           "complementary_step": "the blended up direction h_next (no unit, about length 1), shape (3,)",
           "alpha_from_tau": "alpha, the gyro's weight (no unit, between 0 and 1)",
           "tau_from_alpha": "tau, the time constant in seconds"}

#: The conversions of lesson 01, whose slightly wrong constants (1023 or 1024 steps, a median) are named.
LESSON_01 = ("accel_to_mps2", "gyro_to_rads")

#: Constant factors with a known cause; a single number is always some factor of another, so only these are named.
UNIT_FACTORS = {1000.0: "1000: mV and V", G: "9.81: g and m/s²", 180 / np.pi: "57.3: degrees and radians",
                1.0: "-1: a sign"}


#: Absolute tolerances of the checks, in each exercise's unit: far below one count of the sensor (one accelerometer
#: count is 0.09 m/s², one gyro count 0.017 rad/s) and far above the rounding of float32 arithmetic, which is
#: honest work (float32 carries about 7 digits; its error over a whole set is measured in tests/test_checks_cases.py).
TOLERANCES = {"accel_to_mps2": 1e-4, "gyro_to_rads": 1e-5, "roll_pitch": 1e-6, "gravity_in_body": 1e-6,
              "complementary_step": 1e-6, "complementary_loop": 1e-5, "gyro_step": 1e-5,
              "slerp_deg": 1e-3, "integrate_deg": 2e-3}

#: The seed of the hidden cases under :func:`hidden_cases`, None outside it (each thread and task has its own).
_HIDDEN_SEED: contextvars.ContextVar = contextvars.ContextVar("alohamora_hidden_seed", default=None)


@contextlib.contextmanager
def hidden_cases(seed: int):
    """Draw every check's ``thorough=True`` random cases from ``np.random.default_rng([seed, index])``.

    ``index`` is the check's own number (1 for accel_to_mps2 ... 9 for alpha_tau, 10 for integrate), so that
    each check gets its own stream; outside the context the cases are the public fixed ones. The grader wraps
    a student's hidden tests in it with a seed of its own, so that no table of the public cases answers them.
    Thread-safe: the seed is a context variable (a new thread starts outside any context).
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"hidden_cases needs a non-negative integer seed, got {seed!r}")
    token = _HIDDEN_SEED.set(int(seed))
    try:
        yield
    finally:
        _HIDDEN_SEED.reset(token)


def _thorough_rng(index: int, public: np.random.Generator | None = None) -> np.random.Generator:
    """The generator of check ``index``'s random thorough cases: ``public`` (or ``default_rng(index)``) outside
    :func:`hidden_cases`, ``default_rng([seed, index])`` inside it."""
    seed = _HIDDEN_SEED.get()
    if seed is not None:
        return np.random.default_rng([seed, index])
    return np.random.default_rng(index) if public is None else public


def _random_rotations(rng: np.random.Generator, public_state: int, num: int | None = None) -> Rotation:
    """Random rotations: from the fixed ``public_state`` outside :func:`hidden_cases` (the public cases), else ``rng``."""
    state = public_state if _HIDDEN_SEED.get() is None else rng
    return Rotation.random(num, random_state=state)


class CheckFailed(AssertionError):
    """A graded exercise gave a wrong answer; the message says which case, expected, got and a hint."""

    def _render_traceback_(self) -> list[str]:
        """What IPython and JupyterLab show: the message alone, not the checker's own frames."""
        return [f"\x1b[0;31m{type(self).__name__}\x1b[0m: {line}" if k == 0 else line
                for k, line in enumerate(str(self).splitlines())]


class NotAttempted(CheckFailed):
    """The exercise still raises ``NotImplementedError``."""


def _show(x) -> str:
    if isinstance(x, Rotation):
        x = x.as_quat()
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError):  # not an array of anything (a ragged list, an object)
        return f"{repr(x)[:200]} (a {type(x).__name__})"
    if arr.dtype == bool or arr.ndim == 0:
        return np.array2string(arr.ravel()[:12], separator=", ") if arr.ndim else str(arr)
    cut = arr.ndim > 1 and len(arr) > 3 or arr.ndim == 1 and len(arr) > 6  # rows of a table; a quaternion whole
    text = np.array2string(arr[:3] if cut else arr, precision=4, suppress_small=True, separator=", ",
                           max_line_width=100).replace("\n", " ")
    return f"{text}{' ...' if cut else ''} (shape {arr.shape})"


def _unwrap(func):
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    if not callable(func):
        raise CheckFailed(f"expected a function, got {type(func).__name__}: pass the function itself, without ()")
    return inspect.unwrap(func)


def _call(name: str, case: str, func, *args, explain=None):
    """``func(*args)``; what it raises becomes a failed check (with ``explain(exception)``'s hint, if any)."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return func(*args)
    except NotImplementedError:
        raise NotAttempted(f"{name}: not attempted yet: it still raises NotImplementedError. Write it in the "
                           "exercise's cell (replace the raise line), run that cell, then this one.") from None
    except Exception as exc:  # the student's code failed: say where, in one message
        hint = explain(exc) if explain is not None else None
        raise CheckFailed(f"{name}: case '{case}' raised {type(exc).__name__}: {exc}"
                          + (f"\n  hint: {hint}" if hint else "")) from None


def _iterate(name: str, case: str, func, first, steps) -> list:
    """A filter's loop: ``first = func(first, *args)`` for each ``args`` of ``steps``; each output as a float array.

    A grader's stand-in for a student's function (its ``iterate``) runs the whole loop in one call.
    """
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    loop = getattr(func, "iterate", None)
    if loop is not None:
        return [np.asarray(h, dtype=float) for h in _call(name, case, loop, first, steps)]
    outputs = []
    for args in steps:
        first = np.asarray(_call(name, case, func, first, *args), dtype=float)
        outputs.append(first)
    return outputs


def _fail(name: str, case: str, expected, got, hint: str | None):
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    lines = [f"{name}: case '{case}' failed.", f"  expected: {_show(expected)}", f"  got:      {_show(got)}"]
    if hint:
        lines.append(f"  hint: {hint}")
    raise CheckFailed("\n".join(lines))


def _close(a, b, atol) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(np.isfinite(a))) and np.allclose(a, b, rtol=1e-6, atol=atol)


def _compare(name, case, got, expected, mistakes=(), atol=1e-6, hint=None):
    """Pass if ``got`` matches ``expected``; otherwise fail with the hint of the first mistake it matches."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    _an_array(name, case, got, expected)
    try:
        got_arr = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        _fail(name, case, expected, got, "return a NumPy array of numbers")
    expected = np.asarray(expected, dtype=float)
    if _close(got_arr, expected, atol):
        return
    if got_arr.shape != expected.shape:
        shape_hint = f"{HINTS['transposed']}, shape (N, {expected.shape[1]})" if got_arr.T.shape == expected.shape \
            and expected.ndim == 2 else f"the shape should be {expected.shape}, got {got_arr.shape}"
        _fail(name, case, expected, got_arr, shape_hint)
    if got_arr.ndim >= 1 and len(got_arr) > 3:  # show the worst row, not the first ones
        diff = np.abs(np.nan_to_num(got_arr - expected, nan=np.inf)).reshape(len(got_arr), -1).max(axis=1)
        k = int(np.argmax(diff))
        case, shown_expected, shown_got = f"{case}, worst at row {k} of {len(got_arr)}", expected[k], got_arr[k]
    else:
        shown_expected, shown_got = expected, got_arr
    for key, candidate in mistakes:
        if candidate is None or _close(candidate, expected, atol):  # on this case the mistake gives the right answer
            continue
        if _close(got_arr, candidate, max(atol, 1e-3 * np.abs(candidate).max())):
            _fail(name, case, shown_expected, shown_got, HINTS[key])
    factor = _constant_factor(got_arr, expected)
    if factor is not None:
        _fail(name, case, shown_expected, shown_got, _factor_hint(name, factor))
    if _short_float(got) is not None and not np.all(np.isfinite(got_arr)):
        hint = (f"the result is {_short_float(got)}, and some of its values overflowed to inf or nan (float16 stops "
                f"at 65504, a sum of a few hundred counts): {HINTS['precision']}")
    size = np.abs(expected).max() if expected.size else 0.0
    worst = np.abs(got_arr - expected).max() if got_arr.size else np.inf
    if np.isfinite(worst) and size > 0 and worst < 0.01 * size:
        close = (f"close, but not within the tolerance: the largest difference is {100 * worst / size:.2g} % of the "
                 f"values' size; {_small_difference(name, got, worst / size)}")
        hint = f"{close}. {hint}" if hint else close
    _fail(name, case, shown_expected, shown_got, hint)


def _short_float(got) -> np.dtype | None:
    """The dtype of ``got`` if it is a float shorter than float64 (float16, float32), else None."""
    dtype = getattr(got, "dtype", None)
    return dtype if dtype is not None and dtype.kind == "f" and dtype.itemsize < 8 else None


def _small_difference(name: str, got, relative: float) -> str:
    """What a difference of ``relative`` times the values' size suggests: rounding when it is that small (the
    result's short float type named when it has one), else a slightly wrong constant."""
    short = _short_float(got)
    if short is not None and relative < max(1e-4, 10 * np.finfo(short).eps):
        return f"the result is {short}, too coarse here: {HINTS['precision']}"
    if relative < 1e-4:
        return f"a difference the size of rounding: part of the computation in a short float type? {HINTS['precision']}"
    examples = " (1023 steps, not 1024) or a median where a mean is asked" if name in LESSON_01 else ""
    return f"look for a slightly wrong constant{examples}"


def _an_array(name: str, case: str, got, expected) -> None:
    """Fail unless ``got`` is a NumPy array where ``expected`` is one: the lesson's next cells compute with it."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    if np.ndim(expected) > 0 and not isinstance(got, np.ndarray):
        _fail(name, case, expected, got, f"return a NumPy array, not a {type(got).__name__}: {HINTS['not_array']}")


def _numbers(name: str, case: str, got, expected) -> np.ndarray:
    """``got`` as an array of numbers (its own float dtype kept), or a failed check saying it is not one."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    _an_array(name, case, got, expected)
    try:
        arr = np.asarray(got)
        return arr if arr.dtype.kind == "f" else arr.astype(float)
    except (TypeError, ValueError):
        _fail(name, case, expected, got, "return a NumPy array of numbers")


def _on_the_circle(got: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """``got`` ``(N, 2)`` [roll, pitch] with each roll that is the expected angle on the circle (+pi and -pi,
    or 2 pi apart) written as the expected one: only the difference is wrapped, any other roll is left as it is."""
    if got.shape != expected.shape or got.ndim != 2:
        return got
    diff = got[:, 0].astype(float) - expected[:, 0]
    wrapped = (diff + np.pi) % (2 * np.pi) - np.pi
    same = np.abs(wrapped) < 0.1  # the same angle, up to an error the comparison judges
    out = got.copy()
    out[same, 0] = expected[same, 0] + wrapped[same]
    return out


def _constant_factor(got, expected) -> float | None:
    """The factor f with ``got = f * expected`` on every element, if one explains the difference, else None.

    None when got and expected differ by more than one factor (an entry where one is 0 and the other is not),
    when f would be 0 or infinite, and for a single number unless f is one of :data:`UNIT_FACTORS`.
    """
    got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
    big = np.abs(expected) > 1e-3
    if got.shape != expected.shape or not big.any() or not np.all(np.isfinite(got)):
        return None
    factor = float(np.median(got[big] / expected[big]))
    if abs(factor) < 1e-6 or abs(factor - 1) <= 1e-3:
        return None
    if not np.allclose(got, factor * expected, rtol=1e-3, atol=1e-3 * abs(factor) * np.abs(expected).max()):
        return None
    if np.count_nonzero(big) < 2 and _unit_factor(factor) is None:
        return None
    return factor


def _unit_factor(factor: float) -> str | None:
    """The known cause of a constant factor other than 1 (:data:`UNIT_FACTORS`, either way round), or None."""
    for unit, cause in UNIT_FACTORS.items():
        if np.isclose(abs(factor), unit, rtol=1e-3) or np.isclose(abs(factor), 1 / unit, rtol=1e-3):
            return cause
    return None


def _factor_hint(name: str, factor: float) -> str:
    """The words for ``got = factor * expected``: the factor, its cause and what ``name`` returns in which unit
    (lesson 01's conversions: 57.3 either way in the words of the gyro's degrees)."""
    if name in LESSON_01 and np.isclose(factor, 180 / np.pi, rtol=1e-3):
        return HINTS["degrees"]
    if name in LESSON_01 and np.isclose(factor, np.pi / 180, rtol=1e-3):
        return HINTS["radians_twice"]
    cause = _unit_factor(factor)
    returns = f"; {name} returns {RETURNS[name]}" if name in RETURNS else ""
    return (f"every value is {factor:.4g} times the expected one: one constant factor is off"
            f"{f' ({cause})' if cause else ''}{returns}")


def _passed(name: str, cases: int) -> None:
    print(f"{name}: all {cases} cases passed.")


def _datasets(every: bool):
    """Raw sets of the data folder in use (the first training set, or all): the lessons' own data."""
    return _loaded(str(resolve_root(report=False).path), every)[0]


def _prepared(every: bool):
    """The training sets of :func:`_datasets`, prepared (physical units, Vicon on the IMU clock)."""
    return _loaded(str(resolve_root(report=False).path), every)[1]


@functools.lru_cache(maxsize=4)
def _loaded(root: str, every: bool):
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):  # the lesson said which data
        warnings.simplefilter("ignore")
        infos = find_datasets(root)
        training = [d.number for d in infos if d.has_vicon]
        numbers = [d.number for d in infos] if every else training[:1]
        raw = tuple(load_dataset(n, root) for n in numbers)
        return raw, tuple(prepare(d) for d in raw if d.rots is not None)


# --- the library's version of every exercise, with the exercise's signature -------------------------------

def reference_accel_to_mps2(vals, params):
    """``(N, 3)`` m/s² from ``(6, N)`` counts and ``(2, 3)`` IMUParams: :func:`convert.accel_to_mps2`."""
    return convert.accel_to_mps2(vals, params)


def reference_gyro_to_rads(vals, n_rest=200):
    """``(N, 3)`` rad/s ``[wx, wy, wz]``, bias = mean of the first ``n_rest`` samples: :func:`convert.gyro_to_rads`."""
    return convert.gyro_to_rads(vals, bias_samples=n_rest)


def reference_overlap_mask(imu_ts, vicon_ts):
    """``(N,)`` bool, IMU samples inside ``[vicon_ts[0], vicon_ts[-1]]``: :func:`align.overlap_mask`."""
    return align.overlap_mask(np.asarray(imu_ts), np.asarray(vicon_ts))


def reference_slerp(R, ts, t):
    """Rotation ``(N,)``: ``R`` ``(M,)`` at times ``ts`` (s) SLERPed to times ``t``: :func:`align.slerp_vicon`."""
    return align.slerp_vicon(R, np.asarray(ts, dtype=float), np.asarray(t, dtype=float))


def reference_gyro_step(q, w_prev, w, dt):
    """``(4,)`` ``[x, y, z, w]``: attitude ``q`` turned by the mean body rate (rad/s) over ``dt`` s, via integrate_gyro."""
    rates = np.vstack([np.asarray(w_prev, dtype=float), np.asarray(w, dtype=float)])
    return integrate_gyro(np.array([0.0, float(dt)]), rates, initial=Rotation.from_quat(q))[-1].as_quat()


def reference_integrate(t, gyro, start):
    """Rotation ``(N,)`` from ``(N,)`` s, ``(N, 3)`` rad/s and the start attitude: :func:`integrate_gyro`."""
    return integrate_gyro(np.asarray(t, dtype=float), np.asarray(gyro, dtype=float), initial=start)


def reference_roll_pitch(accel):
    """``(N, 2)`` ``[roll, pitch]`` in rad from ``(N, 3)`` accelerometer readings: :func:`tilt_from_gravity`."""
    return euler_zyx(tilt_from_gravity(np.asarray(accel, dtype=float)))[:, :2]


def reference_gravity_in_body(roll, pitch):
    """``(N, 3)`` unit vector: world up in the body frame at ``roll``, ``pitch`` (rad, ``(N,)``): ``up_in_body``."""
    return up_in_body(from_euler_zyx(np.asarray(roll, float), np.asarray(pitch, float), 0.0))


def reference_complementary_step(h, step, accel, alpha):
    """``(3,)``: ``alpha * step.inv().apply(h) + (1 - alpha) * accel / |accel|``, the recursion of ``complementary``."""
    a = np.asarray(accel, dtype=float)
    return alpha * step.inv().apply(np.asarray(h, dtype=float)) + (1 - alpha) * a / np.linalg.norm(a)


def reference_alpha_from_tau(tau, dt=0.01):
    """Gyro weight alpha = exp(-dt / tau) for time constant ``tau`` s at sample period ``dt`` s: :func:`alpha_for`."""
    return alpha_for(tau, dt)


def reference_tau_from_alpha(alpha, dt=0.01):
    """Time constant tau = -dt / ln(alpha), s, of gyro weight ``alpha`` at sample period ``dt`` s: :func:`time_constant`."""
    return time_constant(alpha, dt)


REFERENCES = {name[len("reference_"):]: f for name, f in list(globals().items()) if name.startswith("reference_")}


# --- probes: random valid inputs on which a student's function is compared with the library's, bit for bit -----

def _probe_times(rng, n: int, start: float = 0.0) -> np.ndarray:
    """``(n,)`` increasing times, s: steps of 8-12 ms from ``start``."""
    return start + np.cumsum(rng.uniform(0.008, 0.012, n))


def _probe_slerp(rng):
    ts = _probe_times(rng, int(rng.integers(4, 8)))
    return Rotation.random(len(ts), random_state=rng), ts, np.sort(rng.uniform(ts[0], ts[-1], int(rng.integers(3, 9))))


def _probe_overlap(rng):
    start = 1.2e9 + rng.uniform(0, 1e8)  # unix seconds, as the files store them
    return _probe_times(rng, int(rng.integers(8, 20)), start), _probe_times(rng, 6, start + rng.uniform(-0.03, 0.06))


def _probe_integrate(rng):
    n = int(rng.integers(5, 12))
    return _probe_times(rng, n), rng.normal(0, 1.5, (n, 3)), Rotation.random(random_state=rng)


def _probe_gyro(rng):
    n_rest = int(rng.integers(5, 20))
    return _rest_then_motion(rng, n_rest + int(rng.integers(5, 15)), n_rest), n_rest


def _probe_step(rng):
    h = up_in_body(Rotation.random(random_state=rng))[0] * rng.uniform(0.97, 1.0)
    accel = rng.normal(0, 2, 3) + [0, 0, G]
    return h, Rotation.from_rotvec(rng.normal(0, 0.03, 3)), accel, float(rng.uniform(0.9, 0.999))


#: For each exercise, one random probe (its argument tuple) drawn from a generator.
_PROBES = {
    "accel_to_mps2": lambda rng: (rng.integers(0, 1024, (6, int(rng.integers(3, 9)))).astype(np.uint16),
                                  PARAMS * rng.uniform(0.9, 1.1, (2, 3))),
    "gyro_to_rads": _probe_gyro,
    "overlap_mask": _probe_overlap,
    "slerp": _probe_slerp,
    "gyro_step": lambda rng: (Rotation.random(random_state=rng).as_quat(), rng.normal(0, 1.5, 3),
                              rng.normal(0, 1.5, 3), float(rng.uniform(0.005, 0.02))),
    "integrate": _probe_integrate,
    "roll_pitch": lambda rng: (rng.normal(0, 4, (int(rng.integers(3, 9)), 3)) + [0, 0, G],),
    "gravity_in_body": lambda rng: (lambda n: (rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.5, 1.5, n)))(
        int(rng.integers(3, 9))),
    "complementary_step": _probe_step,
    "alpha_from_tau": lambda rng: (float(rng.uniform(0.05, 2.0)), float(rng.uniform(0.002, 0.03))),
    "tau_from_alpha": lambda rng: (float(rng.uniform(0.8, 0.999)), float(rng.uniform(0.002, 0.03))),
}

#: How many probes :func:`probe_cases` gives each exercise.
PROBES_PER_EXERCISE = 4


def probe_cases(name: str, seed: int) -> list[tuple]:
    """:data:`PROBES_PER_EXERCISE` argument tuples of random valid inputs for exercise ``name``.

    Drawn from ``np.random.default_rng([seed, 100 + k])``, ``k`` the exercise's position in :data:`REFERENCES`
    (no check's case, public or hidden, comes from these streams); small arrays, plain floats and scipy
    Rotations, so that they cross a process boundary as JSON. The grader compares a student's function with
    ``REFERENCES[name]`` on them, bit for bit.
    """
    if name not in _PROBES:
        raise KeyError(f"no probes for {name!r}: the exercises are {sorted(_PROBES)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"probe_cases needs a non-negative integer seed, got {seed!r}")
    rng = np.random.default_rng([int(seed), 100 + list(REFERENCES).index(name)])
    return [_PROBES[name](rng) for _ in range(PROBES_PER_EXERCISE)]


_OUTCOMES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # function -> passed the check the student ran
_QUIET: list = []  # non-empty while a check runs on the checker's own behalf (not remembered)


def _remembered(check):
    """``check`` that records, for :func:`yours_or_library`, whether each function given to it passed."""
    @functools.wraps(check)
    def run(*funcs, **kwargs):
        __tracebackhide__ = True  # IPython shows the message, not the checker's frames
        try:
            check(*funcs, **kwargs)
        except CheckFailed:
            _remember(funcs, False)
            raise
        _remember(funcs, True)
    return run


def _remember(funcs, passed: bool) -> None:
    for f in funcs if not _QUIET else ():
        with contextlib.suppress(TypeError):  # not a plain function (no weak reference): nothing to remember
            _OUTCOMES[inspect.unwrap(f)] = passed


def _checked(func) -> bool | None:
    """True / False if the student ran ``func``'s check and it passed / failed; None if it was not checked."""
    try:
        return _OUTCOMES.get(func)
    except TypeError:
        return None


def _quietly(check, func) -> None:
    """Run ``check(func)`` on the checker's behalf: no printout, not remembered as the student's check."""
    _QUIET.append(True)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            check(func)
    finally:
        _QUIET.pop()


def yours_or_library(func, library=None):
    """``func`` itself if it passes its check, else the library's version, so that the lesson's next cells run.

    A function that still raises ``NotImplementedError`` is used until it does, the library's version
    standing in, said in one line the first time. A function that fails its check (quietly re-run here)
    is replaced by the library's version at once, said in one line: that it failed its check above, or,
    when its check was not run on it, that it was not checked yet, and then what the check says.
    ``library`` defaults to the reference of the exercise of the same name (:data:`REFERENCES`). The
    graded checks always test the student's own function.
    """
    mine = inspect.unwrap(func)
    name = mine.__name__
    if library is None and name not in REFERENCES:
        raise KeyError(f"no library version of {name!r}: the exercises are {sorted(REFERENCES)}; pass library=")
    check = CHECKS.get(name) if library is None else None
    library = REFERENCES[name] if library is None else library
    told = []
    if check is not None:
        checked = _checked(mine)
        try:
            _quietly(check, mine)
        except NotAttempted:
            pass
        except CheckFailed as failed:
            what = {False: "did not pass its check (above)",
                    None: "has not been checked yet (its check cell was not run) and fails its check, run here (below)"
                    }.get(checked, "fails its check, run here (below)")
            why = "" if checked is False else "\n  " + str(failed).replace("\n", "\n  ")
            print(f"{name} {what}, so the rest of the lesson uses the library's version: "
                  "the cells below run and show what they should. Fix yours, then run its cell, its check and "
                  f"this cell again.{why}")
            return functools.wraps(mine)(lambda *args, **kwargs: library(*args, **kwargs))

    @functools.wraps(mine)
    def yours_first(*args, **kwargs):  # the grader does not count this wrapper as a call of the library
        try:
            return mine(*args, **kwargs)
        except NotImplementedError:
            if not told:
                print(f"{name} is not written yet: the rest of the lesson uses the library's version instead.")
                told.append(True)
            return library(*args, **kwargs)
    return yours_first


# --- lesson 01 ----------------------------------------------------------------------------------------------

PARAMS = np.array([[-0.0094, -0.0094, 0.0089], [4.82, 4.73, -4.42]])


def _accel_mistakes(vals, params):
    raw = np.asarray(vals, dtype=float)
    s, b = params
    handout = (raw[:3].T + b) / s
    return [("handout", handout), ("handout", G * handout), ("in_g", raw[:3].T * s + b),
            ("gyro_rows", G * (raw[[3, 4, 5]].T * s + b))]


@_remembered
def check_accel_to_mps2(accel_to_mps2, thorough: bool = False) -> None:
    """Check ``accel_to_mps2(vals, params) -> (N, 3)`` m/s²: ``9.81 * (raw * s + b)`` on rows 0-2."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "accel_to_mps2", _unwrap(accel_to_mps2)
    rng = np.random.default_rng(1)
    cases = [("one sample of a board lying flat", np.array([[511], [501], [605], [370], [374], [376]]), PARAMS),
             ("five samples, shape (6, 5) -> (5, 3)", rng.integers(300, 700, (6, 5)), PARAMS)]
    if thorough:
        rng = _thorough_rng(1, rng)
        cases += [(f"random counts {i}", rng.integers(0, 1024, (6, 7)),
                   PARAMS * rng.uniform(0.8, 1.2, (2, 3))) for i in range(3)]
    cases += [(f"set {d.number}, the data in use", d.vals, d.params) for d in _datasets(thorough)]
    for case, vals, params in cases:
        got = _call(name, case, func, vals.copy(), params.copy())
        _compare(name, case, got, convert.accel_to_mps2(vals, params), _accel_mistakes(vals, params),
                 atol=TOLERANCES[name], hint=HINTS["accel"])
    for d in _datasets(False)[:1]:  # the gravity check on the lesson's set
        rest = np.linalg.norm(np.asarray(func(d.vals.copy(), d.params.copy()))[:200], axis=1).mean() / G
        if abs(rest - 1) > 0.03:
            _fail(name, f"gravity check on set {d.number}", "|a| at rest about 1 g", f"{rest:.4g} g", HINTS["handout"])
        cases.append("gravity check")
    _passed(name, len(cases))


def _gyro_mistakes(vals, n_rest):
    raw = np.asarray(vals, dtype=float)
    k = convert.GYRO_RAD_PER_COUNT
    ordered = raw[list(convert.GYRO_ROWS)].T
    bias = ordered[:n_rest].mean(axis=0)
    stored = raw[[3, 4, 5]].T
    return [("degrees", np.degrees(k * (ordered - bias))),
            ("gyro_rows", k * (stored - stored[:n_rest].mean(axis=0))),
            ("bias_motion", k * (ordered - ordered.mean(axis=0))),
            ("bias_motion", k * (ordered - ordered[-n_rest:].mean(axis=0))),
            ("bias_motion", k * (ordered - ordered[n_rest:2 * n_rest].mean(axis=0))),
            ("no_bias", k * ordered)]


def _wrapped_hint(got, vals, n_rest) -> str | None:
    """The uint16 hint if ``got`` is the right rate plus whole turns of 65536 counts somewhere (a subtraction of
    unsigned counts that wrapped around below 0), else None."""
    try:
        got = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return None
    expected = convert.gyro_to_rads(vals, bias_samples=n_rest)
    if got.shape != expected.shape or not np.all(np.isfinite(got)):
        return None
    turns = (got - expected) / (65536 * convert.GYRO_RAD_PER_COUNT)
    whole = np.abs(turns - np.round(turns)) < 0.01  # up to a count's difference (a rounded bias)
    return HINTS["uint16"] if np.any(np.round(turns) != 0) and np.all(whole) else None


def _rest_then_motion(rng, n=400, rest=200):
    """``(6, n)`` counts: at rest (bias plus one count of noise) for ``rest`` samples, then turning."""
    vals = np.empty((6, n))
    vals[:3] = rng.integers(480, 620, (3, 1)) + rng.integers(-1, 2, (3, n))
    bias = np.array([[371.0], [374.0], [376.0]])
    vals[3:] = bias + rng.integers(-1, 2, (3, n))
    vals[3:, rest:] += np.round(60 * np.sin(np.linspace(0, 3, n - rest)) * np.array([[1.0], [-0.5], [0.8]]))
    return vals.astype(np.uint16)


@_remembered
def check_gyro_to_rads(gyro_to_rads, thorough: bool = False) -> None:
    """Check ``gyro_to_rads(vals, n_rest=200) -> (N, 3)`` rad/s ``[wx, wy, wz]``, bias from the first n_rest samples."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "gyro_to_rads", _unwrap(gyro_to_rads)
    rng = np.random.default_rng(2)
    cases = [("rest for 200 samples, then turning", _rest_then_motion(rng), 200),
             ("rest for 50 samples, n_rest=50", _rest_then_motion(rng, 120, 50), 50)]
    if thorough:
        rng = _thorough_rng(2, rng)
        cases += [(f"random rest then motion {i}", _rest_then_motion(rng, 300, r), r) for i, r in enumerate((20, 100))]
    cases += [(f"set {d.number}, the data in use", d.vals, 200) for d in _datasets(thorough)]
    for case, vals, n_rest in cases:
        got = _call(name, case, func, vals.copy(), n_rest)
        _compare(name, case, got, convert.gyro_to_rads(vals, bias_samples=n_rest), _gyro_mistakes(vals, n_rest),
                 atol=TOLERANCES[name], hint=_wrapped_hint(got, vals, n_rest) or HINTS["gyro"])
    _passed(name, len(cases))


# --- lesson 02 ----------------------------------------------------------------------------------------------

@_remembered
def check_overlap_mask(overlap_mask, thorough: bool = False) -> None:
    """Check ``overlap_mask(imu_ts, vicon_ts) -> (N,)`` bool: True inside ``[vicon_ts[0], vicon_ts[-1]]``."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "overlap_mask", _unwrap(overlap_mask)
    imu = np.arange(6.0)
    cases = [("IMU 0..5 s, Vicon 1..4 s (ends inclusive)", imu, np.array([1.0, 2.5, 4.0])),
             ("IMU starts after Vicon", imu + 0.5, np.array([0.0, 3.0, 4.2])),
             ("Vicon covers everything", imu, np.array([-1.0, 7.0]))]
    if thorough:
        rng = _thorough_rng(3)
        for i in range(3):
            ts = np.sort(rng.uniform(0, 10, 50))
            cases.append((f"random clocks {i}", ts, np.sort(rng.uniform(0, 10, 30))))
    cases += [(f"set {d.number}, the data in use", d.imu_ts, d.vicon_ts) for d in _datasets(thorough)
              if d.vicon_ts is not None]
    for case, imu_ts, vicon_ts in cases:
        got = _call(name, case, func, imu_ts.copy(), vicon_ts.copy())
        expected = align.overlap_mask(imu_ts, vicon_ts)
        _an_array(name, case, got, expected)
        got_arr = np.asarray(got)
        if got_arr.shape != expected.shape:
            vicon_length = got_arr.shape == vicon_ts.shape and got_arr.dtype == bool
            _fail(name, case, expected, got_arr, HINTS["vicon_length" if vicon_length else "not_mask"])
        if got_arr.dtype != bool:
            _fail(name, case, expected, got_arr, HINTS["not_bool"])
        if not np.array_equal(got_arr, expected):
            _fail(name, case, expected, got_arr, _overlap_hint(got_arr, imu_ts, vicon_ts))
    _passed(name, len(cases))


def _overlap_hint(got, imu_ts, vicon_ts) -> str:
    """The hint of a wrong mask: strict ends, timestamps rounded to float32, or the general one."""
    strict = (imu_ts > vicon_ts[0]) & (imu_ts < vicon_ts[-1])
    imu32, vicon32 = imu_ts.astype(np.float32), vicon_ts.astype(np.float32)
    if np.array_equal(got, strict):
        return HINTS["strict"]
    if any(np.array_equal(got, m) for m in ((imu32 >= vicon32[0]) & (imu32 <= vicon32[-1]),
                                            (imu32 > vicon32[0]) & (imu32 < vicon32[-1]))):
        return HINTS["float32_time"]
    return HINTS["overlap"]


def _slerp_mistakes(R, ts, t):
    i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2)
    s = (t - ts[i]) / (ts[i + 1] - ts[i])
    world = (R[i + 1] * R[i].inv()).as_rotvec()
    wrong_side = R[i] * Rotation.from_rotvec(s[:, None] * world)
    e0, e1 = euler_zyx(R[i]), euler_zyx(R[i + 1])
    lerp = from_euler_zyx(*((1 - s)[:, None] * e0 + s[:, None] * e1).T)
    return [("slerp_frame", wrong_side), ("euler_lerp", lerp)]


def _slerp_crash(ts, t, exc: Exception) -> str | None:
    """The hint of a slerp that raised ``exc``: an IndexError where a time is the last frame's is the end's."""
    return HINTS["slerp_end"] if type(exc).__name__ == "IndexError" and np.any(t >= ts[-1]) else None


def _rotation_case(name, case, got, expected: Rotation, mistakes, hint, tol_deg=TOLERANCES["slerp_deg"]):
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    if not isinstance(got, Rotation):
        _fail(name, case, expected, got, HINTS["not_rotation"])
    if got.single or len(got) != len(expected):
        _fail(name, case, f"{len(expected)} rotations", f"{1 if got.single else len(got)} rotation(s)",
              HINTS["not_rotation"])
    angle = np.degrees((got.inv() * expected).magnitude())
    if angle.max() <= tol_deg:
        return
    worst = int(np.argmax(angle))
    for key, candidate in mistakes:
        if np.degrees((got.inv() * candidate).magnitude()).max() <= max(tol_deg, 1e-3):
            _fail(name, f"{case}, largest difference {angle[worst]:.3g}° at entry {worst}", expected[worst],
                  got[worst], HINTS[key])
    if angle[worst] < 0.01:  # a hundredth of a degree: rounding that adds up, or a slightly wrong time
        hint = (f"the largest difference is only {angle[worst]:.2g}°: if part of the computation is float32 or "
                f"float16, its rounding adds up: {HINTS['precision']}; otherwise: {hint}")
    _fail(name, f"{case}, largest difference {angle[worst]:.3g}° at entry {worst}", expected[worst], got[worst], hint)


@_remembered
def check_slerp(slerp, thorough: bool = False) -> None:
    """Check ``slerp(R, ts, t) -> Rotation (N,)``: ``R_i * exp(s * log(R_i^-1 R_(i+1)))`` between the frames around t."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "slerp", _unwrap(slerp)
    tilted = Rotation.from_euler("x", 90, degrees=True)
    cases = [("identity to 90° about z, t = 0, 0.25, 0.5, 1 s", Rotation.from_euler("z", [[0], [90]], degrees=True),
              np.array([0.0, 1.0]), np.array([0.0, 0.25, 0.5, 1.0])),
             ("start tilted 90° about x, then 60° more about body z", tilted * Rotation.from_euler(
                 "z", [[0], [60]], degrees=True), np.array([0.0, 0.5]), np.array([0.1, 0.25, 0.4])),
             ("yaw +170° to -170°: the short way, through 180°", from_euler_zyx(0.0, 0.0, np.radians([170, -170])),
              np.array([0.0, 1.0]), np.array([0.5])),
             ("three frames, times between and on them", Rotation.from_euler("xyz", [[0, 0, 0], [30, 10, 0],
                                                                                    [30, 40, 80]], degrees=True),
              np.array([0.0, 0.01, 0.03]), np.array([0.0, 0.005, 0.01, 0.02, 0.03]))]
    if thorough:
        rng = _thorough_rng(4)
        for i in range(2):
            ts = np.cumsum(rng.uniform(0.005, 0.02, 20))
            cases.append((f"random frames {i}", _random_rotations(rng, i + 10, 20), ts,
                          np.sort(rng.uniform(ts[0], ts[-1], 40))))
    for d in _datasets(thorough):
        if d.rots is None:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            vicon, vts, _ = align.clean_vicon(d.rots, d.vicon_ts)
        tk = d.imu_ts[align.overlap_mask(d.imu_ts, vts)]
        cases.append((f"set {d.number}, Vicon onto the IMU clock", vicon, vts, tk))
    for case, R, ts, t in cases:
        got = _call(name, case, func, R, ts.copy(), t.copy(), explain=functools.partial(_slerp_crash, ts, t))
        _rotation_case(name, case, got, align.slerp_vicon(R, ts, t), _slerp_mistakes(R, ts, t), HINTS["slerp"])
    _passed(name, len(cases))


# --- lesson 03 ----------------------------------------------------------------------------------------------

def _step_mistakes(q, w_prev, w, dt):
    R = Rotation.from_quat(q)
    mean = 0.5 * (np.asarray(w_prev) + np.asarray(w))
    read_w_first = Rotation.from_quat(np.roll(q, -1)) * Rotation.from_rotvec(mean * dt)
    return [("left_right", (Rotation.from_rotvec(mean * dt) * R).as_quat()),
            ("input_w_first", read_w_first.as_quat()), ("input_w_first", np.roll(read_w_first.as_quat(), 1)),
            ("trapezoid", (R * Rotation.from_rotvec(np.asarray(w) * dt)).as_quat()),
            ("trapezoid", (R * Rotation.from_rotvec(np.asarray(w_prev) * dt)).as_quat()),
            ("rotvec_degrees", (R * Rotation.from_rotvec(mean * dt, degrees=True)).as_quat()),
            ("turn_degrees", (R * Rotation.from_rotvec(np.degrees(mean) * dt)).as_quat())] + [
        ("euler_sum", _euler_sum(R, rate, dt, seq)) for rate in (mean, np.asarray(w, dtype=float))
        for seq in ("xyz", "XYZ", "zyx", "ZYX")]


def _euler_sum(R: Rotation, rate, dt: float, seq: str) -> np.ndarray:
    """``(4,)``: the naive step, body rates added to the Euler angles of ``seq`` (angles in the order of its axes)."""
    order = ["xyz".index(axis) for axis in seq.lower()]
    return Rotation.from_euler(seq, R.as_euler(seq) + np.asarray(rate)[order] * dt).as_quat()


def _step_hints(got, expected, q, w_prev, w, dt) -> tuple[list, str]:
    """The keys of the usual mistakes of ``gyro_step`` that ``got`` matches, and the hint if it matches none."""
    matched = [key for key, candidate in _step_mistakes(q, w_prev, w, dt) if _same_quat(got, candidate)]
    if abs(np.linalg.norm(got) - 1) > 1e-3:
        return matched, HINTS["quat_norm"]
    if _same_quat(got, expected, 1e-3):
        off = min(np.abs(got - expected).max(), np.abs(got + expected).max())
        return matched, f"close: {_small_difference('gyro_step', got, off)}"
    return matched, HINTS["gyro_step"]


def _fail_named(name: str, failed: list) -> None:
    """Fail on the first of ``failed`` ``(case, expected, got, mistakes, hint)`` that matches a usual mistake, with
    the mistake every such case matches (two mistakes can agree on one case); else on the first, with its hint."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    named = [f for f in failed if f[3]]
    if not named:
        case, expected, got, _, hint = failed[0]
        _fail(name, case, expected, got, hint)
    common = set.intersection(*(set(f[3]) for f in named))
    case, expected, got, keys, _ = named[0]
    _fail(name, case, expected, got, HINTS[next((k for k in keys if k in common), keys[0])])


def _same_quat(a, b, tol=TOLERANCES["gyro_step"]) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and (np.allclose(a, b, atol=tol) or np.allclose(a, -b, atol=tol))


@_remembered
def check_gyro_step(gyro_step, thorough: bool = False) -> None:
    """Check ``gyro_step(q, w_prev, w, dt) -> (4,)`` ``[x, y, z, w]``: ``q * exp((w_prev + w) / 2 * dt)``."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "gyro_step", _unwrap(gyro_step)
    level = np.array([0.0, 0.0, 0.0, 1.0])
    tilted = Rotation.from_euler("x", 90, degrees=True).as_quat()
    cases = [("from level, 90°/s about z for 1 s", level, np.array([0, 0, np.pi / 2]), np.array([0, 0, np.pi / 2]), 1.0),
             ("tilted 90° about x, then 0.5 rad/s about body z for 0.1 s", tilted, np.array([0, 0, 0.5]),
              np.array([0, 0, 0.5]), 0.1),
             ("tilted, the rate changes during the step", tilted, np.array([0.2, -0.1, 0.4]),
              np.array([0.6, 0.3, -0.2]), 0.01),
             ("no rotation", tilted, np.zeros(3), np.zeros(3), 0.01)]
    if thorough:
        rng = _thorough_rng(5)
        cases += [(f"random attitude and rates {i}", _random_rotations(rng, i).as_quat(),
                   rng.normal(0, 2, 3), rng.normal(0, 2, 3), float(rng.uniform(0.005, 0.05))) for i in range(4)]
    failed = []
    for case, q, w_prev, w, dt in cases:
        got = _call(name, case, func, q.copy(), w_prev.copy(), w.copy(), dt)
        expected = reference_gyro_step(q, w_prev, w, dt)
        if isinstance(got, Rotation):  # integrate could not use it
            _fail(name, case, expected, got, HINTS["gyro_step_rotation"])
        got_arr = _numbers(name, case, got, expected)
        if got_arr.shape != (4,):
            _fail(name, case, expected, got_arr, HINTS["quat_shape"])
        if _same_quat(np.roll(got_arr, -1), expected) and not _same_quat(got_arr, expected):
            _fail(name, case, expected, got_arr, HINTS["scalar_first"])
        if not _same_quat(got_arr, expected):
            failed.append((case, expected, got_arr, *_step_hints(got_arr, expected, q, w_prev, w, dt)))
    if failed:
        _fail_named(name, failed)
    _passed(name, len(cases))


@_remembered
def check_integrate(integrate, thorough: bool = False) -> None:
    """Check ``integrate(t, gyro, start) -> Rotation (N,)``: ``start`` at t[0], then one gyro step per sample."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "integrate", _unwrap(integrate)
    t2 = np.arange(201) * 0.01
    y_then_x = np.zeros((201, 3))
    y_then_x[t2 <= 1.0, 1] = np.pi / 2
    y_then_x[t2 > 1.0, 0] = np.pi / 2
    cases = [("90°/s about y for 1 s, then about x, from level", t2, y_then_x, Rotation.identity()),
             ("three samples, uneven steps, tilted start", np.array([0.0, 0.01, 0.03]),
              np.array([[0.1, 0.2, 0.3], [0.3, -0.2, 0.1], [0.0, 0.5, -0.4]]), Rotation.from_euler("x", 40, degrees=True))]
    if thorough:
        rng = _thorough_rng(10)
        cases.append(("random rates, uneven steps, random start", np.cumsum(rng.uniform(0.005, 0.02, 60)),
                      rng.normal(0, 2, (60, 3)), _random_rotations(rng, 30)))
    for p in _prepared(thorough):
        n = len(p.t) if thorough else min(len(p.t), 1500)
        cases.append((f"set {p.number}, first {n} samples", p.t[:n], p.gyro[:n], p.truth[0]))
    for case, t, gyro, start in cases:
        try:  # a failure here may be the student's gyro_step's: say so first
            _integrate_case(name, case, func, t, gyro, start)
        except CheckFailed as failed:
            blame = _failing_helper(func, "gyro_step", check_gyro_step)
            if blame is None:
                raise
            raise CheckFailed(f"{failed}\n  but first: {blame}") from None
    _passed(name, len(cases))


def _integrate_case(name, case, func, t, gyro, start) -> None:
    """One case of :func:`check_integrate`: ``func`` against the library's integration of ``gyro`` from ``start``."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    got = _call(name, case, func, t.copy(), gyro.copy(), start)
    if isinstance(got, Rotation) and not got.single and abs(len(got) - len(t)) == 1:
        _fail(name, case, f"{len(t)} rotations, one per sample", f"{len(got)} rotations",
              f"{HINTS['one_late']}: {len(t)} in all, one per sample of t")
    _rotation_case(name, case, got, integrate_gyro(t, gyro, initial=start), _integrate_mistakes(t, gyro, start),
                   HINTS["integrate"], tol_deg=TOLERANCES["integrate_deg"])


def _integrate_mistakes(t, gyro, start):
    """Usual wrong answers of ``integrate``: turns about the world's axes, one fixed dt, one sample late."""
    steps = 0.5 * (gyro[1:] + gyro[:-1])
    left, fixed = [start], [start]
    for inc, inc_fixed in zip(Rotation.from_rotvec(steps * np.diff(t)[:, None]),
                              Rotation.from_rotvec(steps * (t[1] - t[0]))):
        left.append(inc * left[-1])
        fixed.append(fixed[-1] * inc_fixed)
    right = integrate_gyro(t, gyro, initial=start)
    return [("left_right", Rotation.concatenate(left)), ("fixed_dt", Rotation.concatenate(fixed)),
            ("one_late", Rotation.concatenate([start, right[:-1]]))]


def _failing_helper(func, helper: str, check) -> str | None:
    """If ``func`` calls the student's ``helper`` and that fails ``check``, say so (the mistake is there, not here)."""
    try:
        mine = inspect.getclosurevars(func).globals.get(helper)
    except (TypeError, ValueError):  # not a plain Python function (a builtin, a proxy)
        return None
    if not callable(mine) or mine is REFERENCES.get(helper):
        return None
    try:
        _quietly(check, mine)
    except CheckFailed as failed:
        lines = str(failed).splitlines()
        hint = next((ln.strip()[len("hint: "):] for ln in lines if ln.strip().startswith("hint: ")), None)
        said = f"{lines[0]} {hint}" if hint else lines[0]
        return f"your {helper}, which this function calls, fails its own check ({said}): fix {helper} first"
    return None


# --- lesson 04 ----------------------------------------------------------------------------------------------

@_remembered
def check_roll_pitch(roll_pitch, thorough: bool = False) -> None:
    """Check ``roll_pitch(accel) -> (N, 2)`` ``[roll, pitch]`` rad: ``atan2(ay, az)``, ``atan2(-ax, sqrt(ay² + az²))``."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "roll_pitch", _unwrap(roll_pitch)
    angles = np.radians([[0, 0], [30, 0], [0, -40], [120, 20], [-150, 10], [180, 0], [10, 80]])
    known = G * reference_gravity_in_body(angles[:, 0], angles[:, 1])
    cases = [("level, rolled 30°, pitched -40°, rolled 120° and -150°, upside down, pitched 80°", known),
             ("the same readings in g instead of m/s² (only the direction matters)", known / G)]
    if thorough:
        rng = _thorough_rng(6)
        cases.append(("random directions", rng.normal(0, 1, (20, 3))))
    cases += [(f"set {p.number}, the data in use", p.accel) for p in _prepared(thorough)]
    for case, accel in cases:
        got = _call(name, case, func, accel.copy())
        expected = reference_roll_pitch(accel)
        got_arr = _on_the_circle(_numbers(name, case, got, expected), expected)
        ax, ay, az = np.asarray(accel).T
        with np.errstate(divide="ignore", invalid="ignore"):
            atan_roll = np.column_stack([np.arctan(ay / az), np.arctan2(-ax, np.hypot(ay, az))])
            atan_both = np.column_stack([np.arctan(ay / az), np.arctan(-ax / np.hypot(ay, az))])
        swapped = np.column_stack([np.arctan2(az, ay), np.arctan2(np.hypot(ay, az), -ax)])
        sign = np.column_stack([expected[:, 0], -expected[:, 1]])
        _compare(name, case, got_arr, expected, [("atan", atan_roll), ("atan", atan_both),
                                                 ("tilt_degrees", np.degrees(expected)), ("atan2_order", swapped),
                                                 ("atan2_order", np.column_stack([swapped[:, 0], expected[:, 1]])),
                                                 ("atan2_order", np.column_stack([expected[:, 0], swapped[:, 1]])),
                                                 ("pitch_sign", sign)], atol=TOLERANCES[name],
                 hint=HINTS["roll_pitch"])
    _passed(name, len(cases))


@_remembered
def check_gravity_in_body(gravity_in_body, thorough: bool = False) -> None:
    """Check ``gravity_in_body(roll, pitch) -> (N, 3)``: world up in the body frame, ``(-sin θ, sin φ cos θ, cos φ cos θ)``."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "gravity_in_body", _unwrap(gravity_in_body)
    cases = [("level", np.zeros(1), np.zeros(1)),
             ("rolled 30°, pitched -40°, both", np.radians([30, 0, 30]), np.radians([0, -40, 20])),
             ("upside down; and pitched -90° (nose straight up)", np.radians([180, 0]), np.radians([0, -90]))]
    if thorough:
        rng = _thorough_rng(7)
        cases.append(("random attitudes", rng.uniform(-np.pi, np.pi, 25), rng.uniform(-1.5, 1.5, 25)))
    for p in _prepared(thorough):
        rp = euler_zyx(p.truth)
        cases.append((f"set {p.number}: Vicon's roll and pitch", rp[:, 0], rp[:, 1]))
    for case, roll, pitch in cases:
        got = _call(name, case, func, roll.copy(), pitch.copy())
        expected = reference_gravity_in_body(roll, pitch)
        flipped = expected * [-1, 1, 1]
        sin_cos = np.column_stack([-np.sin(pitch), np.cos(roll) * np.cos(pitch), np.sin(roll) * np.cos(pitch)])
        _compare(name, case, got, expected, [("inputs_radians_twice", reference_gravity_in_body(np.radians(roll),
                                                                                                np.radians(pitch))),
                                             ("unit_vector_g", G * expected), ("roll_sin_cos", sin_cos)],
                 atol=TOLERANCES[name],
                 hint=HINTS["up_x_sign"] if _close(got, flipped, 1e-6) else HINTS["gravity_in_body"])
    _passed(name, len(cases))


# --- lesson 05 ----------------------------------------------------------------------------------------------

@_remembered
def check_complementary_step(complementary_step, thorough: bool = False) -> None:
    """Check ``complementary_step(h, step, accel, alpha) -> (3,)``: ``alpha * step⁻¹ h + (1 - alpha) a / |a|``."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, func = "complementary_step", _unwrap(complementary_step)
    up = np.array([0.0, 0.0, 1.0])
    turn = Rotation.from_euler("x", 10, degrees=True)
    cases = [("still and level, alpha 0.96", up, Rotation.identity(), np.array([0.0, 0.0, 9.81]), 0.96),
             ("level, accelerometer tilted, no turn, alpha 0.9", up, Rotation.identity(), np.array([0.0, 4.0, 9.0]), 0.9),
             ("turned 10° about body x, still accelerometer, alpha 0.98", up, turn, np.array([0.0, 0.0, 9.81]), 0.98),
             ("alpha 1: pure gyro", np.array([0.0, 0.6, 0.8]), turn, np.array([1.0, 2.0, 9.0]), 1.0),
             ("alpha 0: pure accelerometer", np.array([0.0, 0.6, 0.8]), turn, np.array([1.0, 2.0, 9.0]), 0.0)]
    if thorough:
        rng = _thorough_rng(8)
        cases += [(f"random {i}", up_in_body(_random_rotations(rng, i))[0], _random_rotations(rng, i + 20),
                   rng.normal(0, 5, 3), float(rng.uniform(0, 1))) for i in range(4)]
    for case, h, step, accel, alpha in cases:
        got = _call(name, case, func, h.copy(), step, accel.copy(), alpha)
        a_unit = accel / np.linalg.norm(accel)
        mistakes = [("alpha_swap", (1 - alpha) * step.inv().apply(h) + alpha * a_unit),
                    ("step_forward", alpha * step.apply(h) + (1 - alpha) * a_unit),
                    ("not_normalised", alpha * step.inv().apply(h) + (1 - alpha) * accel),
                    ("by_g", alpha * step.inv().apply(h) + (1 - alpha) * accel / G),
                    ("no_accel_term", alpha * step.inv().apply(h))]
        right = reference_complementary_step(h, step, accel, alpha)
        mistakes.append(("normalised_h", right / np.linalg.norm(right)))
        _compare(name, case, got, right, mistakes, atol=TOLERANCES[name], hint=HINTS["complementary_step"])
    for p in _prepared(thorough):
        n = len(p.t) if thorough else min(len(p.t), 1500)
        t, gyro, accel = p.t[:n], p.gyro[:n], p.accel[:n]
        case = f"set {p.number}, first {n} samples, the filter's up direction against the library's"
        gyro_only = integrate_gyro(t, gyro, initial=p.truth[0])
        turns = gyro_only[:-1].inv() * gyro_only[1:]
        steps = [(turns[k - 1], accel[k], alpha_for(COURSE_TAU, t[k] - t[k - 1])) for k in range(1, n)]
        h = up_in_body(p.truth[0])[0]
        ups = [h] + [x / np.linalg.norm(x) for x in _iterate(name, case, func, h, steps)]
        expected = up_in_body(complementary(t, gyro, accel, tau=COURSE_TAU, bias=None, gate=None,
                                                   initial=p.truth[0]))
        _compare(name, case, np.array(ups), expected, atol=TOLERANCES["complementary_loop"],
                 hint=HINTS["loop"])
        cases.append(case)
    _passed(name, len(cases))


@_remembered
def check_alpha_tau(alpha_from_tau, tau_from_alpha, thorough: bool = False) -> None:
    """Check ``alpha_from_tau(tau, dt) = exp(-dt / tau)`` and ``tau_from_alpha(alpha, dt) = -dt / ln(alpha)``."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    a_func, t_func = _unwrap(alpha_from_tau), _unwrap(tau_from_alpha)
    cases = [(0.245, 0.01), (1.0, 0.01), (0.245, 0.005), (0.05, 0.02)]
    if thorough:
        rng = _thorough_rng(9)
        cases += [(float(rng.uniform(0.01, 5)), float(rng.uniform(0.001, 0.05))) for _ in range(5)]
    for tau, dt in cases:
        case = f"tau = {tau:g} s, dt = {dt:g} s"
        alpha = reference_alpha_from_tau(tau, dt)
        got = _call("alpha_from_tau", case, a_func, tau, dt)
        _compare("alpha_from_tau", case, got, alpha,
                 [("alpha_swap_tau", 1 - alpha), ("tau_dt", np.exp(-1 / tau)), ("tau_sign", np.exp(dt / tau)),
                  ("alpha_approx", tau / (tau + dt)), ("alpha_approx", 1 - dt / tau)],
                 atol=1e-12, hint=_fixed_dt_hint(got, reference_alpha_from_tau(tau), dt, 1e-12))
        # the inverse is asked of a weight alpha_from_tau was never asked for: nothing it kept answers it
        tau = 1.5 * tau
        alpha = reference_alpha_from_tau(tau, dt)
        case = f"alpha = {alpha:.6g}, dt = {dt:g} s"
        got = _call("tau_from_alpha", case, t_func, alpha, dt)
        _compare("tau_from_alpha", case, got, tau,
                 [("alpha_swap_tau", -dt / np.log(1 - alpha)), ("tau_dt", -1 / np.log(alpha)),
                  ("tau_sign", dt / np.log(alpha)), ("tau_log10", -dt / np.log10(alpha)),
                  ("tau_inverted", -dt * np.log(alpha)), ("tau_inverted", -np.log(alpha) / dt),
                  ("tau_approx", alpha * dt / (1 - alpha)), ("tau_approx", dt / (1 - alpha))],
                 atol=1e-9, hint=_fixed_dt_hint(got, reference_tau_from_alpha(alpha), dt, 1e-9))
    _passed("alpha_from_tau and tau_from_alpha", 2 * len(cases))


def _fixed_dt_hint(got, at_001, dt: float, atol: float) -> str:
    """The hint of alpha_from_tau / tau_from_alpha: own words when ``got`` is the answer at dt = 0.01 s, not at ``dt``."""
    try:
        fixed = abs(dt - 0.01) > 1e-12 and _close(got, at_001, atol)
    except (TypeError, ValueError):  # not a number: _compare says so
        fixed = False
    if fixed:
        return (f"fails at dt = {dt:g} s, right only at dt = 0.01 s: does your function use dt? Use the dt it is "
                f"given, not 0.01; {HINTS['tau_dt']}")
    return HINTS["tau_dt"]


#: The check of each exercise by the name of its function (:func:`yours_or_library` re-runs it).
CHECKS = {"accel_to_mps2": check_accel_to_mps2, "gyro_to_rads": check_gyro_to_rads,
          "overlap_mask": check_overlap_mask, "slerp": check_slerp, "gyro_step": check_gyro_step,
          "integrate": check_integrate, "roll_pitch": check_roll_pitch, "gravity_in_body": check_gravity_in_body,
          "complementary_step": check_complementary_step,
          "alpha_from_tau": lambda f: check_alpha_tau(f, reference_tau_from_alpha),
          "tau_from_alpha": lambda f: check_alpha_tau(reference_alpha_from_tau, f)}
import sys  # noqa: E402  (lesson 09's graded checks, a module of their own, entered in the tables above)
from . import checks_lesson09  # noqa: E402
check_mahony_step, check_choose_tau = checks_lesson09.register(sys.modules[__name__])
