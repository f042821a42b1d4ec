"""What the benchmarks share: the training sets, the tilt score, and leave-one-set-out choice."""
from __future__ import annotations

import warnings

import numpy as np

from alohamora_lib import data, metrics, prepare
from alohamora_lib.estimators.common import coast as coast_through_faults


def training_sets(root, repair=None, coast=False):
    """Every training set under ``root``, prepared (repair warnings silenced: they are counted in ``repairs``).

    With ``coast``, the gyro is zeroed where ``gyro_valid`` is False, for peers that take no fault mask.
    """
    from dataclasses import replace

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sets = [prepare(data.load_dataset(d.number, root), repair=repair)
                for d in data.find_datasets(root) if d.has_vicon]
    if coast:
        sets = [replace(p, gyro=coast_through_faults(p.gyro, p.gyro_valid)) for p in sets]
    return sets


def mean_tilt(est, prep) -> float:
    """Mean tilt error (deg) of ``est`` against ``prep``'s truth, Vicon gaps left out."""
    return float(metrics.tilt_error(est, prep.truth, prep.in_gap).mean())


def leave_one_out(errors: np.ndarray) -> list[tuple[int, float]]:
    """``errors`` ``(P, S)`` per parameter and set: for each held-out set s, (the parameter best on the others, its
    error on s)."""
    out = []
    for s in range(errors.shape[1]):
        best = int(np.argmin(np.delete(errors, s, axis=1).mean(axis=1)))
        out.append((best, float(errors[best, s])))
    return out
