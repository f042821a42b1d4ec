"""One call from a prepared recording to every estimate and its errors: what the report, CLI and lessons share."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from . import metrics
from .data import Prepared
from .estimators import ESTIMATORS, METHODS, estimator, tilt_from_gravity
from .rotations import euler_zyx

__all__ = ["METHODS", "euler_degrees", "initial_attitude", "run_estimators", "score"]


def initial_attitude(prep: Prepared) -> Rotation:
    """Where every estimator starts: the truth's first attitude, or the accelerometer tilt (yaw 0) without truth."""
    if prep.truth is not None:
        return prep.truth[0]
    return tilt_from_gravity(prep.accel[:1])[0]


def run_estimators(prep: Prepared, names=METHODS, *, tau: float | None = None, alpha: float | None = None,
                   params: dict | None = None) -> dict[str, Rotation]:
    """The estimators called ``names`` (of :data:`~alohamora_lib.estimators.ESTIMATORS`), all from the same start.

    Parameters
    ----------
    prep : Prepared
    names : iterable of str or "all"
        Which estimators; by default the assignment's three (:data:`METHODS`).
    tau, alpha : float, optional
        Time constant (s) or handout alpha (100 Hz) of the estimators that take one.
    params : dict, optional
        ``{name: {keyword: value}}``: more options per estimator.

    Returns ``{name: Rotation of length len(prep)}``. Samples that ``prep.gyro_valid`` marks as
    a gyro fault are coasted through; the accelerometer's yaw is the start's.
    """
    names = list(ESTIMATORS) if names == "all" else list(names)
    start = initial_attitude(prep)
    valid = None if prep.gyro_valid.all() else prep.gyro_valid
    out = {}
    for name in names:
        est = estimator(name)
        options = dict((params or {}).get(name, {}))
        if est.time_constant:
            options.setdefault("tau", tau)
            options.setdefault("alpha", alpha)
        out[name] = est.run(prep.t, prep.gyro, prep.accel, initial=start, valid=valid, **options)
    return out


def score(prep: Prepared, estimates: dict[str, Rotation]) -> dict[str, dict[str, float]]:
    """:func:`metrics.summarize` of each estimate against the truth, leaving out Vicon gaps."""
    if prep.truth is None:
        raise ValueError(f"{prep.source or 'this recording'} has no ground truth: nothing to score against")
    return {name: metrics.summarize(est, prep.truth, prep.in_gap) for name, est in estimates.items()}


def euler_degrees(rot: Rotation) -> np.ndarray:
    """``(N, 3)`` ZYX ``[roll, pitch, yaw]`` in degrees."""
    return np.degrees(euler_zyx(rot))
