import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import data, diagnostics, prepare, synthetic
from alohamora_lib.prepared import Prepared


def test_vicon_body_rate_recovers_a_constant_rate():
    t = np.arange(0, 2, 0.01)
    w = np.array([0.3, -0.5, 1.2])
    truth = Rotation.from_euler("x", 20, degrees=True) * Rotation.from_rotvec(np.outer(t, w))
    prep = Prepared(number=1, t=t, timestamps=t + 100, gyro=np.zeros((t.size, 3)), accel=np.zeros((t.size, 3)),
                    truth=truth)
    assert np.allclose(diagnostics.vicon_body_rate(prep), w)


def test_the_generators_dropout_is_found_where_it_was_put():
    session = synthetic.simulate(1)
    found = diagnostics.gyro_dropouts(session.vals, session.imu_ts)
    assert len(found) == 1
    t0 = session.imu_ts[0]
    start, stop = session.dropout
    assert found[0].t_start - t0 == pytest.approx(start, abs=0.02)
    assert found[0].t_stop - t0 == pytest.approx(stop, abs=0.02)
    assert found[0].samples == found[0].stop - found[0].start > 50


def test_a_still_rig_has_no_dropout_and_the_mask_covers_the_prepared_samples(default_root):
    session = synthetic.simulate(2, faults=False)
    assert diagnostics.gyro_dropouts(session.vals, session.imu_ts) == []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = data.load_dataset(1, default_root)
        prep = prepare(ds)
    found = diagnostics.gyro_dropouts(ds.vals, ds.imu_ts)
    mask = diagnostics.dropout_mask(prep, found)
    assert mask.sum() == sum(d.samples for d in found)
    assert np.array_equal(ds.imu_ts[prep.imu_index], prep.timestamps)


def test_a_stuck_gyro_on_a_still_rig_is_not_called_a_dropout():
    session = synthetic.simulate(1)
    vals = session.vals.copy()
    vals[3:, 50:150] = 383            # stuck during the rest period: nothing moves, nothing to report
    found = diagnostics.gyro_dropouts(vals, session.imu_ts)
    assert all(d.start > 150 for d in found) and len(found) == 1
