"""``Prepared``, the value every estimator runs on: built by keyword only, with its defaults stated once."""
import numpy as np
import pytest

from alohamora_lib import Prepared, synthetic


def test_prepared_is_built_by_keyword_only():
    t = np.arange(5) * 0.01
    with pytest.raises(TypeError):
        Prepared(None, t, t, np.zeros((5, 3)), np.zeros((5, 3)))  # positionally: which array is which?
    prep = Prepared(number=None, t=t, timestamps=t + 3, gyro=np.zeros((5, 3)), accel=np.zeros((5, 3)))
    assert prep.truth is None and len(prep) == 5 and prep.source == "" and prep.repairs == {}
    assert not prep.in_gap.any() and prep.gyro_valid.all() and np.array_equal(prep.imu_index, np.arange(5))


def test_every_source_carries_no_private_key_in_its_repairs(tmp_path):
    from alohamora_lib.recording import load_recording, write_recording
    prep = load_recording(write_recording(synthetic.simulate_imu(duration=20.0), tmp_path / "rec.npz"))
    assert not [k for k in prep.repairs if k.startswith("_")] and len(prep.imu_index) == len(prep)
