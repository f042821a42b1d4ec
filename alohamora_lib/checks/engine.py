"""The comparison engine of the checks: a student's answer against the library's, and the words when they differ.

A check calls the student's function through :func:`call` (what it raises becomes a failed check), compares its
answer with :func:`compare` (arrays) or :func:`compare_rotations` (scipy Rotations), and fails with :func:`fail`:
one message with the case, what was expected, what came back and a hint from :mod:`.hints` (the first usual
mistake the answer matches, else what its difference suggests: a constant factor, rounding, a slightly wrong
constant).
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from .. import GRAVITY
from .hints import HINTS, RETURNS

#: The conversions of lesson 01, whose slightly wrong constants (1023 or 1024 steps, a median) are named.
LESSON_01 = ("accel_to_mps2", "gyro_to_rads")

#: Constant factors with a known cause; a single number is always some factor of another, so only these are named.
UNIT_FACTORS = {1000.0: "1000: mV and V", GRAVITY: "9.81: g and m/s²", 180 / np.pi: "57.3: degrees and radians",
                1.0: "-1: a sign"}

#: Absolute tolerances of the checks, in each exercise's unit: far below one count of the sensor (one accelerometer
#: count is 0.09 m/s², one gyro count 0.017 rad/s) and far above the rounding of float32 arithmetic, which is
#: honest work (float32 carries about 7 digits; its error over a whole set is measured in
#: tests/test_checks_cases.py).
TOLERANCES = {"accel_to_mps2": 1e-4, "gyro_to_rads": 1e-5, "roll_pitch": 1e-6, "gravity_in_body": 1e-6,
              "complementary_step": 1e-6, "complementary_loop": 1e-5, "gyro_step": 1e-5,
              "slerp_deg": 1e-3, "integrate_deg": 2e-3}


class CheckFailed(AssertionError):
    """A graded exercise gave a wrong answer; the message says which case, expected, got and a hint."""

    def _render_traceback_(self) -> list[str]:
        """What IPython and JupyterLab show: the message alone, not the checker's own frames."""
        return [f"\x1b[0;31m{type(self).__name__}\x1b[0m: {line}" if k == 0 else line
                for k, line in enumerate(str(self).splitlines())]


class NotAttempted(CheckFailed):
    """The exercise still raises ``NotImplementedError``."""


def show(x) -> str:
    """``x`` in a message: a few rows of an array with its shape, a whole quaternion, a short repr of anything else."""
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


def call(name: str, case: str, func, *args, explain=None):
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


def iterate(name: str, case: str, func, first, steps) -> list:
    """A filter's loop: ``first = func(first, *args)`` for each ``args`` of ``steps``; each output as a float array.

    A grader's stand-in for a student's function (its ``iterate``) runs the whole loop in one call.
    """
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    loop = getattr(func, "iterate", None)
    if loop is not None:
        return [np.asarray(h, dtype=float) for h in call(name, case, loop, first, steps)]
    outputs = []
    for args in steps:
        first = np.asarray(call(name, case, func, first, *args), dtype=float)
        outputs.append(first)
    return outputs


def fail(name: str, case: str, expected, got, hint: str | None):
    """Raise :class:`CheckFailed`: the case, what was expected, what came back, and the hint."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    lines = [f"{name}: case '{case}' failed.", f"  expected: {show(expected)}", f"  got:      {show(got)}"]
    if hint:
        lines.append(f"  hint: {hint}")
    raise CheckFailed("\n".join(lines))


def fail_named(name: str, failed: list) -> None:
    """Fail on the first of ``failed`` ``(case, expected, got, mistakes, hint)`` that matches a usual mistake, with
    the mistake every such case matches (two mistakes can agree on one case); else on the first, with its hint."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    named = [f for f in failed if f[3]]
    if not named:
        case, expected, got, _, hint = failed[0]
        fail(name, case, expected, got, hint)
    common = set.intersection(*(set(f[3]) for f in named))
    case, expected, got, keys, _ = named[0]
    fail(name, case, expected, got, HINTS[next((k for k in keys if k in common), keys[0])])


def close(a, b, atol) -> bool:
    """Whether ``a`` and ``b`` have one shape and agree within ``atol`` (and a relative 1e-6), ``a`` finite."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(np.isfinite(a))) and np.allclose(a, b, rtol=1e-6, atol=atol)


def compare(name, case, got, expected, mistakes=(), atol=1e-6, hint=None):
    """Pass if ``got`` matches ``expected``; otherwise fail with the hint of the first mistake it matches."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    an_array(name, case, got, expected)
    try:
        got_arr = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        fail(name, case, expected, got, "return a NumPy array of numbers")
    expected = np.asarray(expected, dtype=float)
    if close(got_arr, expected, atol):
        return
    if got_arr.shape != expected.shape:
        transposed = got_arr.T.shape == expected.shape and expected.ndim == 2
        fail(name, case, expected, got_arr, f"{HINTS['transposed']}, shape (N, {expected.shape[1]})" if transposed
             else f"the shape should be {expected.shape}, got {got_arr.shape}")
    if got_arr.ndim >= 1 and len(got_arr) > 3:  # show the worst row, not the first ones
        diff = np.abs(np.nan_to_num(got_arr - expected, nan=np.inf)).reshape(len(got_arr), -1).max(axis=1)
        k = int(np.argmax(diff))
        case, shown_expected, shown_got = f"{case}, worst at row {k} of {len(got_arr)}", expected[k], got_arr[k]
    else:
        shown_expected, shown_got = expected, got_arr
    for key, candidate in mistakes:
        if candidate is None or close(candidate, expected, atol):  # on this case the mistake gives the right answer
            continue
        if close(got_arr, candidate, max(atol, 1e-3 * np.abs(candidate).max())):
            fail(name, case, shown_expected, shown_got, HINTS[key])
    factor = constant_factor(got_arr, expected)
    if factor is not None:
        fail(name, case, shown_expected, shown_got, factor_hint(name, factor))
    fail(name, case, shown_expected, shown_got, _difference_hint(name, got, got_arr, expected, hint))


def _difference_hint(name: str, got, got_arr: np.ndarray, expected: np.ndarray, hint: str | None) -> str | None:
    """The hint of a difference no usual mistake explains: an overflow of a short float, a near miss, or ``hint``."""
    if short_float(got) is not None and not np.all(np.isfinite(got_arr)):
        hint = (f"the result is {short_float(got)}, and some of its values overflowed to inf or nan (float16 stops "
                f"at 65504, a sum of a few hundred counts): {HINTS['precision']}")
    size = np.abs(expected).max() if expected.size else 0.0
    worst = np.abs(got_arr - expected).max() if got_arr.size else np.inf
    if np.isfinite(worst) and size > 0 and worst < 0.01 * size:
        near = (f"close, but not within the tolerance: the largest difference is {100 * worst / size:.2g} % of the "
                f"values' size; {small_difference(name, got, worst / size)}")
        hint = f"{near}. {hint}" if hint else near
    return hint


def short_float(got) -> np.dtype | None:
    """The dtype of ``got`` if it is a float shorter than float64 (float16, float32), else None."""
    dtype = getattr(got, "dtype", None)
    return dtype if dtype is not None and dtype.kind == "f" and dtype.itemsize < 8 else None


def small_difference(name: str, got, relative: float) -> str:
    """What a difference of ``relative`` times the values' size suggests: rounding when it is that small (the
    result's short float type named when it has one), else a slightly wrong constant."""
    short = short_float(got)
    if short is not None and relative < max(1e-4, 10 * np.finfo(short).eps):
        return f"the result is {short}, too coarse here: {HINTS['precision']}"
    if relative < 1e-4:
        return f"a difference the size of rounding: part of the computation in a short float type? {HINTS['precision']}"
    examples = " (1023 steps, not 1024) or a median where a mean is asked" if name in LESSON_01 else ""
    return f"look for a slightly wrong constant{examples}"


def an_array(name: str, case: str, got, expected) -> None:
    """Fail unless ``got`` is a NumPy array where ``expected`` is one: the lesson's next cells compute with it."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    if np.ndim(expected) > 0 and not isinstance(got, np.ndarray):
        fail(name, case, expected, got, f"return a NumPy array, not a {type(got).__name__}: {HINTS['not_array']}")


def numbers(name: str, case: str, got, expected) -> np.ndarray:
    """``got`` as an array of numbers (its own float dtype kept), or a failed check saying it is not one."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    an_array(name, case, got, expected)
    try:
        arr = np.asarray(got)
        return arr if arr.dtype.kind == "f" else arr.astype(float)
    except (TypeError, ValueError):
        fail(name, case, expected, got, "return a NumPy array of numbers")


def constant_factor(got, expected) -> float | None:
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
    if np.count_nonzero(big) < 2 and unit_factor(factor) is None:
        return None
    return factor


def unit_factor(factor: float) -> str | None:
    """The known cause of a constant factor other than 1 (:data:`UNIT_FACTORS`, either way round), or None."""
    for unit, cause in UNIT_FACTORS.items():
        if np.isclose(abs(factor), unit, rtol=1e-3) or np.isclose(abs(factor), 1 / unit, rtol=1e-3):
            return cause
    return None


def factor_hint(name: str, factor: float) -> str:
    """The words for ``got = factor * expected``: the factor, its cause and what ``name`` returns in which unit
    (lesson 01's conversions: 57.3 either way in the words of the gyro's degrees)."""
    if name in LESSON_01 and np.isclose(factor, 180 / np.pi, rtol=1e-3):
        return HINTS["degrees"]
    if name in LESSON_01 and np.isclose(factor, np.pi / 180, rtol=1e-3):
        return HINTS["radians_twice"]
    cause = unit_factor(factor)
    returns = f"; {name} returns {RETURNS[name]}" if name in RETURNS else ""
    return (f"every value is {factor:.4g} times the expected one: one constant factor is off"
            f"{f' ({cause})' if cause else ''}{returns}")


def compare_rotations(name, case, got, expected: Rotation, mistakes, hint, tol_deg=TOLERANCES["slerp_deg"]):
    """Pass if ``got`` is a Rotation of ``len(expected)`` within ``tol_deg`` degrees of ``expected`` everywhere;
    otherwise fail at the worst entry, with the hint of the first of ``mistakes`` ``(key, Rotation)`` it matches."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    if not isinstance(got, Rotation):
        fail(name, case, expected, got, HINTS["not_rotation"])
    if got.single or len(got) != len(expected):
        fail(name, case, f"{len(expected)} rotations", f"{1 if got.single else len(got)} rotation(s)",
             HINTS["not_rotation"])
    angle = np.degrees((got.inv() * expected).magnitude())
    if angle.max() <= tol_deg:
        return
    worst = int(np.argmax(angle))
    where = f"{case}, largest difference {angle[worst]:.3g}° at entry {worst}"
    for key, candidate in mistakes:
        if np.degrees((got.inv() * candidate).magnitude()).max() <= max(tol_deg, 1e-3):
            fail(name, where, expected[worst], got[worst], HINTS[key])
    if angle[worst] < 0.01:  # a hundredth of a degree: rounding that adds up, or a slightly wrong time
        hint = (f"the largest difference is only {angle[worst]:.2g}°: if part of the computation is float32 or "
                f"float16, its rounding adds up: {HINTS['precision']}; otherwise: {hint}")
    fail(name, where, expected[worst], got[worst], hint)


def same_quat(a, b, tol=TOLERANCES["gyro_step"]) -> bool:
    """Whether quaternions ``a`` and ``b`` ``(4,)`` are one rotation within ``tol`` (q and -q are one)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and (np.allclose(a, b, atol=tol) or np.allclose(a, -b, atol=tol))
