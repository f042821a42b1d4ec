import warnings

import numpy as np
import pytest
import scipy.io

from alohamora_lib import data, prepare, repair, synthetic
from alohamora_lib.cli import main
from alohamora_lib.pipeline import run_estimators
from alohamora_lib.rotations import body_rates


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    root = tmp_path_factory.mktemp("synthetic")
    sims = {n: synthetic.simulate(n) for n in (1, 2)}
    for s in sims.values():
        synthetic.write_session(s, root)
    scipy.io.savemat(root / "IMUParams.mat", {"IMUParams": synthetic.IMU_PARAMS})
    return root, sims


def quietly(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


@pytest.mark.parametrize("number", [1, 2])
def test_the_clock_repair_finds_the_generators_offset(sessions, number):
    root, sims = sessions
    prep = quietly(prepare, data.load_dataset(number, root), repair={"clock"})
    assert prep.clock_offset == pytest.approx(sims[number].clock_offset, abs=0.003)
    assert prep.timestamps[0] == data.load_dataset(number, root).imu_ts[prep.imu_index[0]]


def test_the_scale_fit_recovers_the_generators_scale_error(sessions):
    root, _ = sessions
    preps = [quietly(prepare, data.load_dataset(n, root), repair={"dropouts", "clock"}) for n in (1, 2)]
    pairs = [(p.gyro, body_rates(p.t, p.truth), p.t, p.gyro_valid & ~p.in_gap) for p in preps]
    scale, per_set = repair.fit_gyro_scale(pairs)
    assert scale == pytest.approx(synthetic.GYRO_SCALE_ERROR, abs=0.01)
    assert per_set.shape == (2, 3)


def test_the_dropout_repair_marks_the_stuck_samples_and_the_filter_coasts(sessions):
    root, sims = sessions
    raw = quietly(prepare, data.load_dataset(1, root))
    fixed = quietly(prepare, data.load_dataset(1, root), repair="dropouts")
    start, stop = sims[1].dropout
    stuck = (fixed.timestamps - sims[1].imu_ts[0] >= start) & (fixed.timestamps - sims[1].imu_ts[0] < stop)
    assert np.array_equal(~fixed.gyro_valid, stuck)
    assert fixed.repairs["gyro_dropout"] == stuck.sum() and raw.gyro_valid.all()
    gyro_fixed = run_estimators(fixed)["gyro"][~fixed.gyro_valid]
    assert np.degrees((gyro_fixed[:-1].inv() * gyro_fixed[1:]).magnitude()).max() < 1e-9  # it holds



def test_vicon_glitches_are_left_out_of_scoring(sessions, tmp_path):
    root, _ = sessions
    import shutil
    shutil.copytree(root, tmp_path / "d")
    path = tmp_path / "d" / "Train" / "Vicon" / "viconRot2.mat"
    content = scipy.io.loadmat(path)
    rots = content["rots"]
    from scipy.spatial.transform import Rotation
    jump = Rotation.from_euler("z", 16, degrees=True).as_matrix()
    for k in (1500, 1501):  # out and back within two frames
        rots[:, :, k] = rots[:, :, k] @ jump
    scipy.io.savemat(path, {"rots": rots, "ts": content["ts"]})
    with pytest.warns(Warning, match="far faster than the gyro"):
        prep = prepare(data.load_dataset(2, tmp_path / "d"), repair={"glitches"})
    assert 0 < prep.repairs["vicon_glitch"] < 20
    near = np.abs(prep.timestamps - content["ts"][0, 1500]) < 0.05
    assert prep.in_gap[near].any()


def test_unknown_repairs_are_refused():
    assert repair.repairs_asked(True) == repair.ALL_REPAIRS and repair.repairs_asked(None) == frozenset()
    with pytest.raises(ValueError, match="unknown repair"):
        repair.repairs_asked({"magic"})


def test_estimate_with_repair_keeps_the_files_timestamps(tmp_path, default_root):
    out = tmp_path / "r.npz"
    assert main(["estimate", "--data", str(default_root), "--set", "1", "--out", str(out), "--repair"]) == 0
    result = np.load(out)
    ts = data.load_dataset(1, default_root).imu_ts
    assert np.all(np.isin(result["t"], ts))
    assert {"madgwick", "mahony", "complementary", "vicon"} <= set(result.files)
