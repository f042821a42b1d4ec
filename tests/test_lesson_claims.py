"""The numbers the lessons' text states about the data, on the default data and (when present) the course data:
lesson 02's gaps and what SLERP invents across them, its exercise 1's gap limits, lesson 04's tilt error against
acceleration. Each lesson also asserts its claim in a "Check yourself" cell; these hold the words to the data."""
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import GRAVITY, align, find_datasets, load_dataset, metrics, prepare, tilt_from_gravity

LIMITS = (0.020, 0.050, 0.100, 0.500)  # s, lesson 02's exercise 1
EDGES = np.array([0, 0.02, 0.05, 0.1, 0.2, 0.4])  # | |a| - g |, g: lesson 04's bins


def _training(root):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the lessons count the repairs; here they are expected
        return {info.number: load_dataset(info.number, root) for info in find_datasets(root) if info.has_vicon}


def gaps(ds):
    """Lesson 02's gap figure for one set: ``[(seconds, degrees turned, degrees SLERP-to-gyro)]`` per long gap,
    and the samples each limit of exercise 1 flags."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        vicon, vts, _ = align.clean_vicon(ds.rots, ds.vicon_ts)
        p = prepare(ds)
    tk = ds.imu_ts[align.overlap_mask(ds.imu_ts, vts)]
    found = []
    for i in np.flatnonzero(np.diff(vts) > align.MAX_GAP):
        k = np.flatnonzero((p.timestamps > vts[i]) & (p.timestamps < vts[i + 1]))
        steps = Rotation.from_rotvec(p.gyro[k] * np.diff(np.r_[vts[i], p.timestamps[k]])[:, None])
        path = [vicon[i]]
        for s in steps:
            path.append(path[-1] * s)
        gyro = Rotation.concatenate(path[1:])
        apart = np.degrees((align.slerp_vicon(vicon, vts, p.timestamps[k]).inv() * gyro).magnitude()).max()
        found.append((vts[i + 1] - vts[i], np.degrees((vicon[i].inv() * vicon[i + 1]).magnitude()), apart))
    return found, [int(align.gap_mask(vts, tk, mg).sum()) for mg in LIMITS]


def tilt_bins(ds):
    """Lesson 04's median accelerometer tilt error per acceleration bin (NaN: under 10 samples)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        q = prepare(ds)
    d = np.abs(np.linalg.norm(q.accel, axis=1) / GRAVITY - 1)[~q.in_gap]
    e = metrics.tilt_error(tilt_from_gravity(q.accel), q.truth, q.in_gap)
    which = np.digitize(d, EDGES) - 1
    return np.array([np.median(e[which == b]) if np.sum(which == b) >= 10 else np.nan for b in range(5)])


def test_default_data_gaps_are_short_and_harmless_and_every_limit_below_500_ms_flags_them_alike(default_root):
    for n, ds in _training(default_root).items():
        found, flagged = gaps(ds)
        assert len(found) == 1, (n, found)                       # "each set has one gap of 0.12-0.14 s"
        seconds, turned, apart = found[0]
        assert 0.115 < seconds < 0.145 and apart < 1, (n, found)
        assert flagged[0] == flagged[1] == flagged[2] > flagged[3] == 0, (n, flagged)
    found, _ = gaps(_training(default_root)[1])
    assert round(found[0][0], 2) == 0.14 and round(found[0][1], 1) == 2.5    # "lasts 0.14 s, turns 2.5°"


def test_course_set_6_gaps_are_long_and_slerp_invents_motion_there(course_root):
    sets = _training(course_root)
    found, flagged = gaps(sets[6])
    assert [round(s, 2) for s, _, _ in found] == [0.29, 1.02]              # "last 0.29 and 1.02 s"
    assert [round(t) for _, t, _ in found] == [77, 103]                    # "turns 77° and 103°"
    assert 12 < max(a for _, _, a in found) < 15                           # "up to about 14°"
    assert flagged[0] > flagged[1] == flagged[2] > flagged[3], flagged     # 20 and 500 ms differ from 50
    jitter = {n: gaps(sets[n])[1] for n in (3, 4, 5)}
    assert all(7 <= f[0] <= 13 and f[1] == 0 for f in jitter.values()), jitter   # "7-13 samples on sets 3-5"


@pytest.mark.parametrize("which", ["default", "course"])
def test_tilt_error_beyond_2_percent_of_g_is_at_least_half_again_the_rest_value(which, request):
    root = request.getfixturevalue(f"{which}_root")
    low, high = {"default": (0.9, 2.8), "course": (0.5, 1.05)}[which]      # "0.5-1°", "0.9-2.8°"
    for n, ds in _training(root).items():
        med = tilt_bins(ds)
        assert low <= round(med[0], 1) <= high and 1.5 * med[0] < np.nanmin(med[1:]), (n, med)
        if which == "course":
            assert 2 * med[0] < np.nanmin(med[1:]) and np.nanmax(med[1:4]) < 7 * med[0], (n, med)
