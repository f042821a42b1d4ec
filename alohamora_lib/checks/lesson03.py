"""Lesson 03's checks: gyro integration (``gyro_step``, ``integrate``)."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .. import integrate_gyro
from .engine import TOLERANCES, CheckFailed, call, compare_rotations, fail, numbers, same_quat, small_difference
from .hints import HINTS
from .inputs import prepared, random_rotations
from .references import reference_gyro_step
from .skeleton import Exercise, check_of, failing_helper

# --- gyro_step --------------------------------------------------------------------------------------------------


def _euler_sum(R: Rotation, rate, dt: float, seq: str) -> np.ndarray:
    """``(4,)``: the naive step, body rates added to the Euler angles of ``seq`` (angles in the order of its axes)."""
    order = ["xyz".index(axis) for axis in seq.lower()]
    return Rotation.from_euler(seq, R.as_euler(seq) + np.asarray(rate)[order] * dt).as_quat()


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


def _step_hints(got, expected, q, w_prev, w, dt) -> tuple[list, str]:
    """The keys of the usual mistakes of ``gyro_step`` that ``got`` matches, and the hint if it matches none."""
    matched = [key for key, candidate in _step_mistakes(q, w_prev, w, dt) if same_quat(got, candidate)]
    if abs(np.linalg.norm(got) - 1) > 1e-3:
        return matched, HINTS["quat_norm"]
    if same_quat(got, expected, 1e-3):
        off = min(np.abs(got - expected).max(), np.abs(got + expected).max())
        return matched, f"close: {small_difference('gyro_step', got, off)}"
    return matched, HINTS["gyro_step"]


def _judge_step(func, case, q, w_prev, w, dt):
    """Raise on an answer of the wrong kind; return a wrong quaternion's failure, told with the other cases'."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name = "gyro_step"
    got = call(name, case, func, q.copy(), w_prev.copy(), w.copy(), dt)
    expected = reference_gyro_step(q, w_prev, w, dt)
    if isinstance(got, Rotation):  # integrate could not use it
        fail(name, case, expected, got, HINTS["gyro_step_rotation"])
    got_arr = numbers(name, case, got, expected)
    if got_arr.shape != (4,):
        fail(name, case, expected, got_arr, HINTS["quat_shape"])
    if same_quat(np.roll(got_arr, -1), expected) and not same_quat(got_arr, expected):
        fail(name, case, expected, got_arr, HINTS["scalar_first"])
    if not same_quat(got_arr, expected):
        return (case, expected, got_arr, *_step_hints(got_arr, expected, q, w_prev, w, dt))
    return None


def _step_fixed(rng) -> list:
    level = np.array([0.0, 0.0, 0.0, 1.0])
    tilted = Rotation.from_euler("x", 90, degrees=True).as_quat()
    return [("from level, 90°/s about z for 1 s", level, np.array([0, 0, np.pi / 2]), np.array([0, 0, np.pi / 2]),
             1.0),
            ("tilted 90° about x, then 0.5 rad/s about body z for 0.1 s", tilted, np.array([0, 0, 0.5]),
             np.array([0, 0, 0.5]), 0.1),
            ("tilted, the rate changes during the step", tilted, np.array([0.2, -0.1, 0.4]),
             np.array([0.6, 0.3, -0.2]), 0.01),
            ("no rotation", tilted, np.zeros(3), np.zeros(3), 0.01)]


STEP = Exercise(
    "gyro_step", 5, ("gyro_step",), fixed=_step_fixed,
    random=lambda rng: [(f"random attitude and rates {i}", random_rotations(rng, i).as_quat(), rng.normal(0, 2, 3),
                         rng.normal(0, 2, 3), float(rng.uniform(0.005, 0.05))) for i in range(4)],
    judge=_judge_step)

check_gyro_step = check_of(STEP, """Check ``gyro_step(q, w_prev, w, dt) -> (4,)`` ``[x, y, z, w]``:
``q * exp((w_prev + w) / 2 * dt)``.""")

# --- integrate --------------------------------------------------------------------------------------------------


def _integrate_mistakes(t, gyro, start):
    """Usual wrong answers of ``integrate``: turns about the world's axes, one fixed dt, one sample late."""
    steps = 0.5 * (gyro[1:] + gyro[:-1])
    left, fixed = [start], [start]
    for inc, inc_fixed in zip(Rotation.from_rotvec(steps * np.diff(t)[:, None]),
                              Rotation.from_rotvec(steps * (t[1] - t[0])), strict=True):
        left.append(inc * left[-1])
        fixed.append(fixed[-1] * inc_fixed)
    right = integrate_gyro(t, gyro, initial=start)
    return [("left_right", Rotation.concatenate(left)), ("fixed_dt", Rotation.concatenate(fixed)),
            ("one_late", Rotation.concatenate([start, right[:-1]]))]


def _integrate_case(name, case, func, t, gyro, start) -> None:
    """One case: ``func`` against the library's integration of ``gyro`` from ``start``."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    got = call(name, case, func, t.copy(), gyro.copy(), start)
    if isinstance(got, Rotation) and not got.single and abs(len(got) - len(t)) == 1:
        fail(name, case, f"{len(t)} rotations, one per sample", f"{len(got)} rotations",
             f"{HINTS['one_late']}: {len(t)} in all, one per sample of t")
    compare_rotations(name, case, got, integrate_gyro(t, gyro, initial=start), _integrate_mistakes(t, gyro, start),
                      HINTS["integrate"], tol_deg=TOLERANCES["integrate_deg"])


def _judge_integrate(func, case, t, gyro, start) -> None:
    """A failure here may be the student's gyro_step's: then it says so first."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    try:
        _integrate_case("integrate", case, func, t, gyro, start)
    except CheckFailed as failed:
        blame = failing_helper(func, "gyro_step", check_gyro_step, reference_gyro_step)
        if blame is None:
            raise
        raise CheckFailed(f"{failed}\n  but first: {blame}") from None


def _integrate_fixed(rng) -> list:
    t2 = np.arange(201) * 0.01
    y_then_x = np.zeros((201, 3))
    y_then_x[t2 <= 1.0, 1] = np.pi / 2
    y_then_x[t2 > 1.0, 0] = np.pi / 2
    return [("90°/s about y for 1 s, then about x, from level", t2, y_then_x, Rotation.identity()),
            ("three samples, uneven steps, tilted start", np.array([0.0, 0.01, 0.03]),
             np.array([[0.1, 0.2, 0.3], [0.3, -0.2, 0.1], [0.0, 0.5, -0.4]]),
             Rotation.from_euler("x", 40, degrees=True))]


def _integrate_data(every: bool) -> list:
    cases = []
    for p in prepared(every):
        n = len(p.t) if every else min(len(p.t), 1500)
        cases.append((f"set {p.number}, first {n} samples", p.t[:n], p.gyro[:n], p.truth[0]))
    return cases


INTEGRATE = Exercise(
    "integrate", 10, ("integrate",), fixed=_integrate_fixed,
    random=lambda rng: [("random rates, uneven steps, random start", np.cumsum(rng.uniform(0.005, 0.02, 60)),
                         rng.normal(0, 2, (60, 3)), random_rotations(rng, 30))],
    data=_integrate_data, judge=_judge_integrate)

check_integrate = check_of(INTEGRATE, """Check ``integrate(t, gyro, start) -> Rotation (N,)``: ``start`` at t[0],
then one gyro step per sample.""")
