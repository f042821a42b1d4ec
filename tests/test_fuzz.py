"""Random and corrupted input: the loaders and estimators give a valid result or the library's
own error, never anything else. Short in CI; a long run:

    ALOHAMORA_FUZZ=long python -m pytest tests/test_fuzz.py
"""
import os
import shutil
import warnings

import numpy as np
import pytest
import scipy.io
from hypothesis import HealthCheck, given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from alohamora_lib import data, estimators as filters, prepare
from alohamora_lib.errors import AlohamoraDataError

from paths import DEFAULT_DATA

settings.register_profile("ci", max_examples=25, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
settings.register_profile("long", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
PROFILE = "long" if os.environ.get("ALOHAMORA_FUZZ") == "long" else "ci"

IMU3 = "Test/IMU/imuRaw3.mat"
VICON1 = "Train/Vicon/viconRot1.mat"


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "course"
    shutil.copytree(DEFAULT_DATA, path, ignore=shutil.ignore_patterns("course"))
    return path


def valid_or_our_error(action):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = action()
        except AlohamoraDataError as exc:
            assert str(exc)
            return None
    return result


def check_prepared(prep):
    assert np.all(np.isfinite(prep.gyro)) and np.all(np.isfinite(prep.accel)) and np.all(np.diff(prep.t) > 0)
    if prep.truth is not None:
        assert np.all(np.isfinite(prep.truth.as_quat()))


@settings(settings.get_profile(PROFILE))
@given(st.binary(max_size=3000))
def test_random_bytes_as_a_mat_file(root, raw):
    original = (root / IMU3).read_bytes()
    try:
        (root / IMU3).write_bytes(raw)
        valid_or_our_error(lambda: data.load_dataset(3, root))
    finally:
        (root / IMU3).write_bytes(original)


@settings(settings.get_profile(PROFILE))
@given(st.data())
def test_corrupted_real_files(root, draw):
    name = draw.draw(st.sampled_from([IMU3, VICON1]))
    original = (root / name).read_bytes()
    raw = bytearray(original)
    for _ in range(draw.draw(st.integers(1, 20))):
        raw[draw.draw(st.integers(0, len(raw) - 1))] = draw.draw(st.integers(0, 255))
    raw = raw[: draw.draw(st.integers(0, len(raw)))]
    try:
        (root / name).write_bytes(bytes(raw))
        number = 3 if name == IMU3 else 1
        prep = valid_or_our_error(lambda: prepare(data.load_dataset(number, root)))
        if prep is not None:
            check_prepared(prep)
    finally:
        (root / name).write_bytes(original)


special = st.sampled_from([np.nan, np.inf, -np.inf, 0.0, 1023.0, 1e12, -5.0])
counts = st.one_of(st.floats(0, 1023), special)


@settings(settings.get_profile(PROFILE))
@given(st.integers(1, 400).flatmap(lambda n: st.tuples(
    arrays(float, st.sampled_from([(6, n), (5, n), (6, n + 1), (n,)]), elements=counts),
    arrays(float, st.sampled_from([(1, n), (1, n - 1), (n,)]), elements=st.one_of(st.floats(0, 100), special)))))
def test_random_arrays_in_an_imu_file(root, arrs):
    vals, ts = arrs
    original = (root / IMU3).read_bytes()
    try:
        scipy.io.savemat(root / IMU3, {"vals": vals, "ts": np.sort(ts, axis=-1) if ts.size else ts})
        prep = valid_or_our_error(lambda: prepare(data.load_dataset(3, root)))
        if prep is not None:
            check_prepared(prep)
    finally:
        (root / IMU3).write_bytes(original)


finite_or_not = st.one_of(st.floats(-50, 50), special)


@settings(settings.get_profile(PROFILE))
@given(st.integers(1, 60).flatmap(lambda n: st.tuples(
    arrays(float, st.sampled_from([(n,), (n + 1,)]), elements=st.one_of(st.floats(0, 10), special)),
    arrays(float, st.sampled_from([(n, 3), (n, 2)]), elements=finite_or_not),
    arrays(float, st.sampled_from([(n, 3), (n - 1, 3)]), elements=finite_or_not),
    st.one_of(st.floats(-1, 2), special))))
def test_random_estimator_inputs(inputs):
    t, gyro, accel, alpha = inputs
    t = np.sort(t)
    for estimate in (lambda: filters.complementary(t, gyro, accel, alpha=alpha),
                     lambda: filters.complementary_euler(t, gyro, accel, alpha=alpha),
                     lambda: filters.integrate_gyro(t, gyro),
                     lambda: filters.tilt_from_gravity(accel)):
        result = valid_or_our_error(estimate)
        if result is not None:
            assert np.all(np.isfinite(result.as_quat()))
