"""The one list of estimators: name -> function, label and style, in the order they are taught.

The command line, ``report``, the pipeline, the benchmarks and the figures all follow it:
add an estimator here and it appears everywhere.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from collections.abc import Callable

from scipy.spatial.transform import Rotation

from .complementary import complementary, complementary_euler
from .gyro import integrate_gyro, integrate_gyro_euler
from .inertial import COURSE_INERTIAL, inertial
from .madgwick import COURSE_BETA, madgwick
from .mahony import COURSE_KI, COURSE_KP, mahony
from .tilt import accel_tilt


@dataclass(frozen=True)
class Estimator:
    """One estimator: ``run(t, gyro, accel, *, initial=None, valid=None, **params) -> Rotation``.

    ``time_constant`` says whether it takes ``tau=``/``alpha=``; ``course`` holds the course
    rig's own parameters, which the pipeline passes on course sets (its time constant is
    ``COURSE_TAU``); ``realtime`` is False for a filter that needs the whole record.
    """

    name: str
    label: str
    color: str
    linestyle: object
    marker: str
    run: Callable[..., Rotation] = field(repr=False)
    time_constant: bool = False
    realtime: bool = True
    course: dict = field(default_factory=dict)


ESTIMATORS: dict[str, Estimator] = {e.name: e for e in (
    Estimator("gyro", "gyro integration", "#2912ba", "--", "s", integrate_gyro),
    Estimator("accel", "accelerometer tilt", "#d77e00", ":", "^", accel_tilt),
    Estimator("complementary", "complementary filter", "#327748", "-", "o", complementary, time_constant=True,
              course={"bias": None}),
    Estimator("madgwick", "Madgwick filter", "#1a4020", "-.", "D", madgwick, course={"beta": COURSE_BETA}),
    Estimator("mahony", "Mahony filter", "#684c5b", (0, (5, 1, 1, 1, 1, 1)), "v", mahony,
              course={"kp": COURSE_KP, "ki": COURSE_KI}),
    Estimator("complementary_offline", "complementary, offline (zero-phase)", "#9e8ab2", (0, (1, 1)), "P",
              partial(complementary, offline=True), time_constant=True, realtime=False,
              course={"bias": None}),
    Estimator("complementary_euler", "complementary (Euler form)", "#c50dff", (0, (6, 2)), "X", complementary_euler,
              time_constant=True),
    Estimator("gyro_euler", "naive Euler-rate integration", "#819388", (0, (3, 1, 1, 1)), "*",
              integrate_gyro_euler),
    Estimator("inertial", "inertial-frame low-pass (VQF's idea)", "#2e003a", (0, (4, 1, 1, 1)), "h", inertial,
              course={"params": COURSE_INERTIAL}),
)}

#: The estimator for any recording that is not a course set: what ``estimate --recording`` names as its answer.
DEFAULT_ESTIMATOR = "inertial"

#: The three methods of the assignment, in the order they are taught.
METHODS = ("gyro", "accel", "complementary")


def estimator(name: str) -> Estimator:
    """The registered estimator called ``name``, or a ValueError listing the names."""
    try:
        return ESTIMATORS[name]
    except KeyError:
        raise ValueError(f"no estimator {name!r}; choose from {list(ESTIMATORS)}") from None
