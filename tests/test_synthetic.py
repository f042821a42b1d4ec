import warnings

import numpy as np
import pytest
import scipy.io

from alohamora_lib import data, metrics, prepare, synthetic
from alohamora_lib.errors import AlohamoraDataError
from alohamora_lib.pipeline import run_estimators


def shipped_files(root):
    """The generated data's files (not a student's course data in data/course/)."""
    return [root / "IMUParams.mat", *(root / "Train").rglob("*.mat"), *(root / "Test").rglob("*.mat")]


def test_generation_is_deterministic():
    a, b = synthetic.simulate(1), synthetic.simulate(1)
    assert np.array_equal(a.vals, b.vals) and np.array_equal(a.imu_ts, b.imu_ts)
    assert not np.array_equal(a.vals, synthetic.simulate(1, seed=5).vals)


def test_the_shipped_default_data_is_what_the_generator_writes(tmp_path, default_root):
    synthetic.write_default_data(tmp_path / "fresh")
    for f in sorted(shipped_files(default_root)):
        rel = f.relative_to(default_root)
        shipped, fresh = scipy.io.loadmat(f), scipy.io.loadmat(tmp_path / "fresh" / rel)
        for key in (k for k in shipped if not k.startswith("__")):
            assert np.array_equal(shipped[key], fresh[key], equal_nan=True), (rel, key)


def test_files_have_the_course_format(default_root):
    imu = scipy.io.loadmat(default_root / "Train" / "IMU" / "imuRaw1.mat")
    vic = scipy.io.loadmat(default_root / "Train" / "Vicon" / "viconRot1.mat")
    params = scipy.io.loadmat(default_root / "IMUParams.mat")["IMUParams"]
    assert imu["vals"].dtype == np.uint16 and imu["vals"].shape[0] == 6 and imu["vals"].max() <= 1023
    assert imu["ts"].shape == (1, imu["vals"].shape[1])
    assert vic["rots"].shape[:2] == (3, 3) and vic["ts"].shape == (1, vic["rots"].shape[2])
    assert np.allclose(params, synthetic.IMU_PARAMS)
    assert np.isnan(vic["rots"]).all(axis=(0, 1)).sum() > 0
    size = sum(f.stat().st_size for f in shipped_files(default_root))
    assert size < 2_000_000


def test_the_sessions_look_like_the_rig():
    s = synthetic.simulate(1)
    dt = np.diff(s.imu_ts)
    assert 0.0095 < np.median(dt) < 0.0099 and 0.0098 < dt.mean() < 0.0102
    counts = s.vals.astype(float)
    still = counts[:, :200]
    assert np.allclose(still[[4, 5, 3]].mean(axis=1), synthetic.GYRO_BIAS_COUNTS, atol=1.0)
    moving = s.imu_ts - s.imu_ts[0] > 8
    frozen = np.all(np.abs(counts[3:] - 383) <= 1, axis=0) & moving
    assert 80 < frozen.sum() < 200
    assert s.vicon_ts[0] > s.imu_ts[0] and s.vicon_ts[-1] < s.imu_ts[-1]


@pytest.mark.parametrize("number", [1, 2])
def test_the_pipeline_recovers_the_generators_truth(tmp_path, number):
    """Without the sensor faults, every method is as good as its physics allows."""
    root = tmp_path / "clean"
    synthetic.write_session(synthetic.simulate(number, faults=False), root)
    scipy.io.savemat(root / "IMUParams.mat", {"IMUParams": synthetic.IMU_PARAMS})
    prep = prepare(data.load_dataset(number, root))
    session = synthetic.simulate(number, faults=False)
    keep = (session.imu_ts >= prep.timestamps[0]) & (session.imu_ts <= prep.timestamps[-1])
    # Vicon differs from the true attitude only by its noise and its clock offset
    assert metrics.rotation_error(prep.truth, session.truth_imu[keep]).mean() < 1.5
    errors = {m: metrics.tilt_error(e, prep.truth).mean() for m, e in run_estimators(prep).items()}
    assert errors["gyro"] < 1.0 and errors["accel"] < 5.0 and errors["complementary"] < 2.5, errors


def test_faults_make_the_gyro_fail_and_the_filter_survive(default_root):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prep = prepare(data.load_dataset(1, default_root))
    errors = {m: metrics.tilt_error(e, prep.truth, prep.in_gap).mean() for m, e in run_estimators(prep).items()}
    assert errors["gyro"] > 5 and errors["complementary"] < min(errors["gyro"], errors["accel"])
    assert prep.repairs["vicon_dropped"] > 0 and prep.in_gap.sum() > 0


def test_refuses_to_write_into_a_folder_it_did_not_make(tmp_path):
    (tmp_path / "mine.txt").write_text("precious")
    with pytest.raises(AlohamoraDataError, match="not made by 'synthesize'"):
        synthetic.write_default_data(tmp_path)
    assert (tmp_path / "mine.txt").read_text() == "precious"
    synthetic.write_default_data(tmp_path / "new")
    synthetic.write_default_data(tmp_path / "new")  # its own folder: regenerating is fine
