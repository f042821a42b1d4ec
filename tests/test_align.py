import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import align, metrics
from alohamora_lib.errors import AlohamoraDataError, DataRepairWarning


def vicon_frames(m=50, seed=0):
    ts = 100.0 + 0.01 * np.arange(m)
    rots = Rotation.random(m, random_state=seed)
    return rots, ts


def test_slerp_at_the_vicon_knots_returns_the_vicon_rotations():
    rots, ts = vicon_frames()
    at_knots = align.slerp_vicon(rots, ts, ts)
    assert metrics.rotation_error(at_knots, rots).max() < 1e-9


def test_slerp_halfway_is_the_half_rotation():
    a, b = Rotation.identity(), Rotation.from_euler("z", 40, degrees=True)
    mid = align.slerp_vicon(Rotation.concatenate([a, b]), np.array([0.0, 1.0]), np.array([0.5]))
    assert mid.as_euler("zyx", degrees=True)[0] == pytest.approx([20, 0, 0])


def test_nan_and_non_rotation_frames_are_dropped_with_a_count():
    rots, ts = vicon_frames(20)
    mats = np.moveaxis(rots.as_matrix(), 0, 2).copy()
    mats[:, :, 3:6] = np.nan
    mats[:, :, 8] *= 2.0              # scaled: not a rotation
    mats[:, :, 9] = np.diag([1, 1, -1])  # reflection
    mats[:, :, 10] += 1e-4            # a small deviation: repaired, kept
    with pytest.warns(DataRepairWarning) as caught:
        kept, kept_ts, counts = align.clean_vicon(mats, ts, "viconRotX.mat")
    messages = [str(w.message) for w in caught]
    assert any("viconRotX.mat: dropped 5 of 20 Vicon frames" in m for m in messages), messages
    assert any("re-orthonormalised 1" in m for m in messages), messages
    assert counts == {"vicon_dropped": 5, "vicon_reorthonormalised": 1}
    assert len(kept) == 15 and 103.0 + 0.01 not in kept_ts
    assert np.allclose(kept_ts, np.delete(ts, [3, 4, 5, 8, 9]))


def test_all_frames_invalid_is_a_clear_error():
    mats = np.full((3, 3, 5), np.nan)
    with pytest.raises(AlohamoraDataError, match="fewer than 2 valid"), pytest.warns(DataRepairWarning):
        align.clean_vicon(mats, np.arange(5.0), "v.mat")


def test_overlap_and_gap_masks():
    vicon_ts = np.array([1.0, 1.01, 1.02, 1.10, 1.11])
    imu_ts = np.array([0.99, 1.0, 1.005, 1.05, 1.105, 1.11, 1.2])
    assert align.overlap_mask(imu_ts, vicon_ts).tolist() == [False, True, True, True, True, True, False]
    assert align.gap_mask(vicon_ts, np.array([1.0, 1.005, 1.05, 1.105, 1.11])).tolist() == [
        False, False, True, False, False]
