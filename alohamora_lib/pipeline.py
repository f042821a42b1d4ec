"""One call from a prepared recording to every estimate and its errors: what the report, CLI and lessons share."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from . import metrics
from .errors import AlohamoraDataError
from .prepared import Prepared
from .estimators import COURSE_PARAMS, DEFAULT_PARAMS, ESTIMATORS, METHODS, EstimatorParams, estimator
from .estimators.common import start_attitude
from .rotations import euler_zyx

__all__ = ["METHODS", "euler_degrees", "initial_attitude", "params_for", "run_estimators", "score"]


def initial_attitude(prep: Prepared) -> Rotation:
    """Where every estimator starts: the truth's first attitude, or the accelerometer tilt (yaw 0) without truth."""
    return start_attitude(None if prep.truth is None else prep.truth[0], prep.accel)


def params_for(prep: Prepared) -> EstimatorParams:
    """The parameters a recording runs on by default: :data:`~.estimators.COURSE_PARAMS` for a course set
    (``prep.number`` given: the rig's poor raw gyro, its bias taken at the start), else
    :data:`~.estimators.DEFAULT_PARAMS` (any calibrated IMU)."""
    return COURSE_PARAMS if prep.number is not None else DEFAULT_PARAMS


def run_estimators(prep: Prepared, names=METHODS, *, params: EstimatorParams | None = None) -> dict[str, Rotation]:
    """The estimators called ``names`` (of :data:`~alohamora_lib.estimators.ESTIMATORS`), all from the same start.

    Parameters
    ----------
    prep : Prepared
    names : iterable of str or "all"
        Which estimators; by default the assignment's three (:data:`METHODS`).
    params : EstimatorParams, optional
        Every estimator's tunables; by default :func:`params_for` ``prep``. For the handout's alpha:
        ``COURSE_PARAMS.with_alpha(alpha)``.

    Returns ``{name: Rotation of length len(prep)}``. Samples that ``prep.gyro_valid`` marks as
    a gyro fault are coasted through; the accelerometer's yaw is the start's.
    """
    names = list(ESTIMATORS) if names == "all" else list(names)
    params = params_for(prep) if params is None else params
    start = initial_attitude(prep)
    out = {}
    for name in names:
        est = estimator(name)
        tuned = {"params": params} if est.tuned else {}
        out[name] = est.run(prep.t, prep.gyro, prep.accel, initial=start, valid=prep.gyro_valid, **tuned)
    return out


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
