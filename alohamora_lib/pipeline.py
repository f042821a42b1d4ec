"""One call from a prepared recording to every estimate and its errors: what the report, CLI and lessons share."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from . import metrics
from .errors import AlohamoraDataError
from .prepared import Prepared
from .estimators import (COURSE_TAU, DEFAULT_BIAS, DEFAULT_GATE, DEFAULT_TAU, ESTIMATORS, METHODS, estimator,
                         time_constant)
from .estimators.common import start_attitude
from .rotations import euler_zyx

__all__ = ["METHODS", "euler_degrees", "filter_settings", "initial_attitude", "run_estimators", "score"]


def initial_attitude(prep: Prepared) -> Rotation:
    """Where every estimator starts: the truth's first attitude, or the accelerometer tilt (yaw 0) without truth."""
    return start_attitude(None if prep.truth is None else prep.truth[0], prep.accel)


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
    a gyro fault are coasted through; the accelerometer's yaw is the start's. A course set
    (``prep.number`` given) runs on the course rig's tuning — ``COURSE_TAU`` unless ``tau`` or
    ``alpha`` says otherwise, the gyro bias as prepared (``bias=None``), ``COURSE_BETA``,
    ``COURSE_KP``, ``COURSE_KI`` (each estimator's ``course``); any other recording on the
    estimators' own defaults, for a modern IMU.
    """
    names = list(ESTIMATORS) if names == "all" else list(names)
    start = initial_attitude(prep)
    out = {}
    for name in names:
        est = estimator(name)
        options = dict((params or {}).get(name, {}))
        if est.time_constant:
            course_tau = COURSE_TAU if prep.number is not None and tau is None and alpha is None else None
            options.setdefault("tau", tau if course_tau is None else course_tau)
            options.setdefault("alpha", alpha)
        if prep.number is not None:  # a course set: the rig's own parameters
            for key, value in est.course.items():
                options.setdefault(key, value)
        out[name] = est.run(prep.t, prep.gyro, prep.accel, initial=start, valid=prep.gyro_valid, **options)
    return out


def filter_settings(prep: Prepared, *, tau: float | None = None, alpha: float | None = None,
                    bias: str | None | bool = False) -> dict:
    """What :func:`run_estimators` gives the complementary filter on ``prep``: ``{"tau", "bias", "gate"}``.

    ``bias=False`` means "not stated" (the default for ``prep``); ``bias`` is then the mode used,
    ``"none"`` for None.
    """
    course = prep.number is not None
    if tau is None and alpha is None:
        tau = COURSE_TAU if course else DEFAULT_TAU
    elif alpha is not None:
        tau = time_constant(alpha)
    if bias is False:
        bias = None if course else DEFAULT_BIAS
    return {"tau": float(tau), "bias": "none" if bias is None else str(bias), "gate": DEFAULT_GATE}


def score(prep: Prepared, estimates: dict[str, Rotation]) -> dict[str, dict[str, float]]:
    """:func:`metrics.summarize` of each estimate against the truth, leaving out Vicon gaps."""
    where = prep.source or (f"set {prep.number}" if prep.number is not None else "this recording")
    if prep.truth is None:
        raise AlohamoraDataError(f"{where}: has no ground truth: nothing to score against")
    if prep.in_gap.all():
        raise AlohamoraDataError(f"{where}: all {len(prep)} samples fall inside gaps of the truth (frames further "
                                 "apart than the gap limit): nothing to score them against")
    return {name: metrics.summarize(est, prep.truth, prep.in_gap) for name, est in estimates.items()}


def euler_degrees(rot: Rotation) -> np.ndarray:
    """``(N, 3)`` ZYX ``[roll, pitch, yaw]`` in degrees."""
    return np.degrees(euler_zyx(rot))
