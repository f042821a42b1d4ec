"""The one list of estimators: name -> function, label and style, in the order they are taught.

The command line, ``report``, the pipeline, the benchmarks and the figures all follow it:
add an estimator here and it appears everywhere.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from collections.abc import Callable

from scipy.spatial.transform import Rotation

from .complementary import complementary, complementary_euler, complementary_offline
from .gyro import integrate_gyro, integrate_gyro_euler
from .inertial import inertial
from .madgwick import madgwick
from .mahony import mahony
from .tilt import accel_tilt


@dataclass(frozen=True)
class Estimator:
    """One estimator: ``run(t, gyro, accel, *, initial=None, valid=None[, params]) -> Rotation``.

    ``tuned`` says whether it has tunables (then it takes ``params=``, an
    :class:`~.params.EstimatorParams`).
    """

    name: str
    label: str
    color: str
    linestyle: object
    marker: str
    run: Callable[..., Rotation] = field(repr=False)
    tuned: bool = True


ESTIMATORS: dict[str, Estimator] = {e.name: e for e in (
    Estimator("gyro", "gyro integration", "#2912ba", "--", "s", integrate_gyro, tuned=False),
    Estimator("accel", "accelerometer tilt", "#d77e00", ":", "^", accel_tilt, tuned=False),
    Estimator("complementary", "complementary filter", "#327748", "-", "o", complementary),
    Estimator("madgwick", "Madgwick filter", "#1a4020", "-.", "D", madgwick),
    Estimator("mahony", "Mahony filter", "#684c5b", (0, (5, 1, 1, 1, 1, 1)), "v", mahony),
    Estimator("complementary_offline", "complementary, offline (zero-phase)", "#9e8ab2", (0, (1, 1)), "P",
              complementary_offline),
    Estimator("complementary_euler", "complementary (Euler form)", "#c50dff", (0, (6, 2)), "X", complementary_euler),
    Estimator("gyro_euler", "naive Euler-rate integration", "#819388", (0, (3, 1, 1, 1)), "*",
              integrate_gyro_euler, tuned=False),
    Estimator("inertial", "inertial-frame low-pass (VQF's idea)", "#2e003a", (0, (4, 1, 1, 1)), "h", inertial),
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
