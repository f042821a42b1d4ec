"""Lesson 01's checks: counts to physical units (``accel_to_mps2``, ``gyro_to_rads``)."""
from __future__ import annotations

import numpy as np

from .. import GRAVITY, convert
from .engine import TOLERANCES, call, compare, fail
from .hints import HINTS
from .inputs import PARAMS, datasets, rest_then_motion
from .skeleton import Exercise, check_of

# --- accel_to_mps2 ----------------------------------------------------------------------------------------------


def _accel_mistakes(vals, params):
    raw = np.asarray(vals, dtype=float)
    s, b = params
    handout = (raw[:3].T + b) / s
    return [("handout", handout), ("handout", GRAVITY * handout), ("in_g", raw[:3].T * s + b),
            ("gyro_rows", GRAVITY * (raw[[3, 4, 5]].T * s + b))]


def _judge_accel(func, case, vals, params) -> None:
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name = "accel_to_mps2"
    got = call(name, case, func, vals.copy(), params.copy())
    compare(name, case, got, convert.accel_to_mps2(vals, params), _accel_mistakes(vals, params),
            atol=TOLERANCES[name], hint=HINTS["accel"])


def _gravity_check(func, thorough: bool) -> int:
    """|a| at rest about 1 g on the lesson's set (the handout's formula gives about 100 000 g): cases passed."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    for d in datasets(False)[:1]:
        rest = np.linalg.norm(np.asarray(func(d.vals.copy(), d.params.copy()))[:200], axis=1).mean() / GRAVITY
        if abs(rest - 1) > 0.03:
            fail("accel_to_mps2", f"gravity check on set {d.number}", "|a| at rest about 1 g", f"{rest:.4g} g",
                 HINTS["handout"])
        return 1
    return 0


ACCEL = Exercise(
    "accel_to_mps2", 1, ("accel_to_mps2",),
    fixed=lambda rng: [("one sample of a board lying flat", np.array([[511], [501], [605], [370], [374], [376]]),
                        PARAMS),
                       ("five samples, shape (6, 5) -> (5, 3)", rng.integers(300, 700, (6, 5)), PARAMS)],
    random=lambda rng: [(f"random counts {i}", rng.integers(0, 1024, (6, 7)), PARAMS * rng.uniform(0.8, 1.2, (2, 3)))
                        for i in range(3)],
    data=lambda every: [(f"set {d.number}, the data in use", d.vals, d.params) for d in datasets(every)],
    judge=_judge_accel, extra=_gravity_check)

check_accel_to_mps2 = check_of(ACCEL, """Check ``accel_to_mps2(vals, params) -> (N, 3)`` m/s²: ``9.81 * (raw * s + b)``
on rows 0-2.""")

# --- gyro_to_rads -----------------------------------------------------------------------------------------------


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


def _judge_gyro(func, case, vals, n_rest) -> None:
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name = "gyro_to_rads"
    got = call(name, case, func, vals.copy(), n_rest)
    compare(name, case, got, convert.gyro_to_rads(vals, bias_samples=n_rest), _gyro_mistakes(vals, n_rest),
            atol=TOLERANCES[name], hint=_wrapped_hint(got, vals, n_rest) or HINTS["gyro"])


GYRO = Exercise(
    "gyro_to_rads", 2, ("gyro_to_rads",),
    fixed=lambda rng: [("rest for 200 samples, then turning", rest_then_motion(rng), 200),
                       ("rest for 50 samples, n_rest=50", rest_then_motion(rng, 120, 50), 50)],
    random=lambda rng: [(f"random rest then motion {i}", rest_then_motion(rng, 300, r), r)
                        for i, r in enumerate((20, 100))],
    data=lambda every: [(f"set {d.number}, the data in use", d.vals, 200) for d in datasets(every)],
    judge=_judge_gyro)

check_gyro_to_rads = check_of(GYRO, """Check ``gyro_to_rads(vals, n_rest=200) -> (N, 3)`` rad/s ``[wx, wy, wz]``,
bias from the first n_rest samples.""")
