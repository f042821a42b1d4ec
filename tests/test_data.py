import shutil

import numpy as np
import pytest
import scipy.io

from alohamora_lib import data
from alohamora_lib.errors import AlohamoraDataError


@pytest.fixture
def copy_of_default(tmp_path, default_root):
    root = tmp_path / "course"
    shutil.copytree(default_root, root, ignore=shutil.ignore_patterns("course"))
    return root


def test_the_default_data_is_found_and_loaded(default_root):
    found = data.find_datasets(default_root)
    assert [(d.number, d.split, d.has_vicon) for d in found] == [(1, "Train", True), (2, "Train", True),
                                                                 (3, "Test", False)]
    ds = data.load_dataset(1, default_root)
    assert ds.vals.shape[0] == 6 and ds.vals.dtype == np.uint16
    assert ds.imu_ts.shape == (ds.vals.shape[1],)
    assert ds.rots.shape[:2] == (3, 3) and ds.vicon_ts.shape == (ds.rots.shape[2],)
    assert ds.paths["imu"].name == "imuRaw1.mat" and ds.paths["vicon"].name == "viconRot1.mat"
    test = data.load_dataset(3, default_root)
    assert not test.has_vicon and test.vicon_ts is None


def test_root_order_argument_then_environment_then_course_drop_then_default(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv(data.ENV_VAR, raising=False)
    monkeypatch.setattr(data, "COURSE_DROP", tmp_path / "nothing-here")
    monkeypatch.setattr(data, "_reported", set())
    assert data.resolve_root().path == data.DEFAULT_ROOT
    assert "generated default data" in capsys.readouterr().out
    drop = tmp_path / "drop"
    (drop / "Train" / "IMU").mkdir(parents=True)
    monkeypatch.setattr(data, "COURSE_DROP", drop)
    assert data.resolve_root().reason.startswith("course data found")
    monkeypatch.setenv(data.ENV_VAR, str(drop))
    assert data.resolve_root().path == drop and "ALOHAMORA_DATA" in data.resolve_root().reason
    assert data.resolve_root(drop).reason == "given as argument"


def test_unknown_set_lists_the_available_ones(default_root):
    with pytest.raises(AlohamoraDataError, match=r"no set 9 .*available sets: \[1, 2, 3\]"):
        data.load_dataset(9, default_root)


def test_missing_folder_and_empty_folder_are_clear(tmp_path):
    with pytest.raises(AlohamoraDataError, match="does not exist"):
        data.find_datasets(tmp_path / "nope")
    (tmp_path / "stray.txt").write_text("x")
    with pytest.raises(AlohamoraDataError, match=r"no data sets .*stray.txt"):
        data.find_datasets(tmp_path)


def test_missing_params_file_names_the_file_and_lists_the_folder(copy_of_default):
    (copy_of_default / "IMUParams.mat").unlink()
    with pytest.raises(AlohamoraDataError, match=r"IMUParams.mat: file not found; its folder holds"):
        data.load_dataset(1, copy_of_default)


@pytest.mark.parametrize("content, message", [
    ({"vals": np.zeros((5, 10)), "ts": np.zeros((1, 10))}, r"6xN"),
    ({"vals": np.zeros((6, 10)), "ts": np.arange(9.0)[None]}, r"9 timestamps for 10 samples"),
    ({"vals": np.zeros((6, 3)), "ts": np.array([[0.0, 1.0, 0.5]])}, r"time runs backwards at 1 step"),
    ({"vals": np.zeros((6, 3))}, r"missing key\(s\) \['ts'\]"),
    ({"vals": np.full((6, 3), 1j), "ts": np.arange(3.0)[None]}, r"real numbers"),
])
def test_broken_imu_files_name_the_file_and_the_problem(copy_of_default, content, message):
    path = copy_of_default / "Test" / "IMU" / "imuRaw3.mat"
    scipy.io.savemat(path, content)
    with pytest.raises(AlohamoraDataError, match=r"imuRaw3.mat: .*" + message):
        data.load_dataset(3, copy_of_default)


@pytest.mark.parametrize("raw, message", [(b"", "empty"), (b"hello, this is text\n" * 10, "a text file"),
                                          (bytes(range(256)), "not a readable"),
                                          (b"\x89HDF\r\n\x1a\n" + bytes(200), "v7.3")])
def test_unreadable_files_are_clear(copy_of_default, raw, message):
    (copy_of_default / "Test" / "IMU" / "imuRaw3.mat").write_bytes(raw)
    with pytest.raises(AlohamoraDataError, match=message):
        data.load_dataset(3, copy_of_default)


def test_wrong_vicon_shape_is_clear(copy_of_default):
    scipy.io.savemat(copy_of_default / "Train" / "Vicon" / "viconRot2.mat",
                     {"rots": np.zeros((9, 10)), "ts": np.arange(10.0)[None]})
    with pytest.raises(AlohamoraDataError, match=r"viconRot2.mat: 'rots' must be 3x3xM"):
        data.load_dataset(2, copy_of_default)
