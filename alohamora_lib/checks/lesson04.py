"""Lesson 04's checks: tilt from the accelerometer (``roll_pitch``, ``gravity_in_body``)."""
from __future__ import annotations

import numpy as np

from .. import GRAVITY
from ..rotations import euler_zyx
from .engine import TOLERANCES, call, close, compare, numbers
from .hints import HINTS
from .inputs import prepared
from .references import reference_gravity_in_body, reference_roll_pitch
from .skeleton import Exercise, check_of

# --- roll_pitch -------------------------------------------------------------------------------------------------


def on_the_circle(got: np.ndarray, expected: np.ndarray) -> np.ndarray:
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


def _tilt_mistakes(accel, expected) -> list:
    ax, ay, az = np.asarray(accel).T
    with np.errstate(divide="ignore", invalid="ignore"):
        atan_roll = np.column_stack([np.arctan(ay / az), np.arctan2(-ax, np.hypot(ay, az))])
        atan_both = np.column_stack([np.arctan(ay / az), np.arctan(-ax / np.hypot(ay, az))])
    swapped = np.column_stack([np.arctan2(az, ay), np.arctan2(np.hypot(ay, az), -ax)])
    return [("atan", atan_roll), ("atan", atan_both), ("tilt_degrees", np.degrees(expected)),
            ("atan2_order", swapped), ("atan2_order", np.column_stack([swapped[:, 0], expected[:, 1]])),
            ("atan2_order", np.column_stack([expected[:, 0], swapped[:, 1]])),
            ("pitch_sign", np.column_stack([expected[:, 0], -expected[:, 1]]))]


def _judge_tilt(func, case, accel) -> None:
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name = "roll_pitch"
    got = call(name, case, func, accel.copy())
    expected = reference_roll_pitch(accel)
    got_arr = on_the_circle(numbers(name, case, got, expected), expected)
    compare(name, case, got_arr, expected, _tilt_mistakes(accel, expected), atol=TOLERANCES[name],
            hint=HINTS["roll_pitch"])


def _tilt_fixed(rng) -> list:
    angles = np.radians([[0, 0], [30, 0], [0, -40], [120, 20], [-150, 10], [180, 0], [10, 80]])
    known = GRAVITY * reference_gravity_in_body(angles[:, 0], angles[:, 1])
    return [("level, rolled 30°, pitched -40°, rolled 120° and -150°, upside down, pitched 80°", known),
            ("the same readings in g instead of m/s² (only the direction matters)", known / GRAVITY)]


TILT = Exercise(
    "roll_pitch", 6, ("roll_pitch",), fixed=_tilt_fixed,
    random=lambda rng: [("random directions", rng.normal(0, 1, (20, 3)))],
    data=lambda every: [(f"set {p.number}, the data in use", p.accel) for p in prepared(every)],
    judge=_judge_tilt)

check_roll_pitch = check_of(TILT, """Check ``roll_pitch(accel) -> (N, 2)`` ``[roll, pitch]`` rad:
``atan2(ay, az)``, ``atan2(-ax, sqrt(ay² + az²))``.""")

# --- gravity_in_body --------------------------------------------------------------------------------------------


def _judge_up(func, case, roll, pitch) -> None:
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name = "gravity_in_body"
    got = call(name, case, func, roll.copy(), pitch.copy())
    expected = reference_gravity_in_body(roll, pitch)
    sin_cos = np.column_stack([-np.sin(pitch), np.cos(roll) * np.cos(pitch), np.sin(roll) * np.cos(pitch)])
    mistakes = [("inputs_radians_twice", reference_gravity_in_body(np.radians(roll), np.radians(pitch))),
                ("unit_vector_g", GRAVITY * expected), ("roll_sin_cos", sin_cos)]
    flipped = expected * [-1, 1, 1]
    compare(name, case, got, expected, mistakes, atol=TOLERANCES[name],
            hint=HINTS["up_x_sign"] if close(got, flipped, 1e-6) else HINTS["gravity_in_body"])


def _up_data(every: bool) -> list:
    cases = []
    for p in prepared(every):
        rp = euler_zyx(p.truth)
        cases.append((f"set {p.number}: Vicon's roll and pitch", rp[:, 0], rp[:, 1]))
    return cases


UP = Exercise(
    "gravity_in_body", 7, ("gravity_in_body",),
    fixed=lambda rng: [("level", np.zeros(1), np.zeros(1)),
                       ("rolled 30°, pitched -40°, both", np.radians([30, 0, 30]), np.radians([0, -40, 20])),
                       ("upside down; and pitched -90° (nose straight up)", np.radians([180, 0]),
                        np.radians([0, -90]))],
    random=lambda rng: [("random attitudes", rng.uniform(-np.pi, np.pi, 25), rng.uniform(-1.5, 1.5, 25))],
    data=_up_data, judge=_judge_up)

check_gravity_in_body = check_of(UP, """Check ``gravity_in_body(roll, pitch) -> (N, 3)``: world up in the body
frame, ``(-sin θ, sin φ cos θ, cos φ cos θ)``.""")
