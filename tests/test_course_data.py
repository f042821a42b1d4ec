"""The claims of the README and the lessons, checked on the real course data (skipped without it)."""
import warnings

import numpy as np
import pytest

from alohamora_lib import COURSE_ALPHA, COURSE_PARAMS, DataRepairWarning, data, metrics, prepare
from alohamora_lib.pipeline import run_estimators

TRAINING = [1, 2, 3, 4, 5, 6]


@pytest.fixture(scope="module")
def prepared(course_root):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataRepairWarning)
        return {n: prepare(data.load_dataset(n, course_root)) for n in TRAINING}


def test_the_course_layout_is_found(course_root):
    found = data.find_datasets(course_root)
    assert [d.number for d in found if d.has_vicon] == TRAINING
    assert [d.number for d in found if d.split == "Test"] == [7, 8, 9, 10]


@pytest.mark.parametrize("number", TRAINING)
def test_the_fixed_accel_formula_reads_one_g_at_rest(prepared, number):
    at_rest = np.linalg.norm(prepared[number].accel[:150], axis=1) / 9.81
    assert at_rest.mean() == pytest.approx(0.99, abs=0.02)


def test_set_6_has_129_nan_vicon_frames_dropped_loudly(course_root):
    with pytest.warns(DataRepairWarning, match="dropped 129 of 3081 Vicon frames"):
        prep = prepare(data.load_dataset(6, course_root))
    assert prep.repairs["vicon_dropped"] == 129 and prep.in_gap.sum() > 100


@pytest.mark.parametrize("number", TRAINING)
def test_complementary_beats_gyro_and_accel_on_every_training_set(prepared, number):
    prep = prepared[number]
    errors = {m: metrics.tilt_error(e, prep.truth, prep.in_gap).mean()
              for m, e in run_estimators(prep, params=COURSE_PARAMS.with_alpha(COURSE_ALPHA)).items()}
    assert errors["complementary"] < min(errors["gyro"], errors["accel"]), errors
    assert errors["complementary"] < 2.0, errors


def test_the_accelerometer_agrees_with_vicon_on_the_quiet_start(prepared):
    for prep in prepared.values():
        from alohamora_lib import tilt_from_gravity
        quiet = slice(0, 150)
        err = metrics.tilt_error(tilt_from_gravity(prep.accel[quiet]), prep.truth[quiet]).mean()
        assert err < 1.0


@pytest.fixture(scope="module")
def repaired(course_root):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataRepairWarning)
        return {n: prepare(data.load_dataset(n, course_root), repair=True) for n in TRAINING}


def test_with_repairs_the_complementary_filter_reaches_1_1_degrees(repaired):
    from alohamora_lib.repair import REPAIRED_ALPHA
    params = COURSE_PARAMS.with_alpha(REPAIRED_ALPHA)
    tilt = [metrics.tilt_error(run_estimators(p, params=params)["complementary"], p.truth, p.in_gap).mean()
            for p in repaired.values()]
    assert np.mean(tilt) <= 1.10, tilt


@pytest.mark.parametrize("number", [1, 2, 4, 5])
def test_repairs_halve_the_rotation_error_on_the_sets_with_dropouts(prepared, repaired, number):
    from alohamora_lib.repair import REPAIRED_ALPHA
    before = metrics.rotation_error(run_estimators(prepared[number])["complementary"], prepared[number].truth,
                                    prepared[number].in_gap).mean()
    p = repaired[number]
    est = run_estimators(p, params=COURSE_PARAMS.with_alpha(REPAIRED_ALPHA))["complementary"]
    after = metrics.rotation_error(est, p.truth, p.in_gap).mean()
    assert after < 0.5 * before, (before, after)
    assert p.repairs["gyro_dropout"] > 100


def test_the_clock_offsets_are_a_few_to_25_ms(repaired):
    offsets = {n: p.clock_offset for n, p in repaired.items()}
    assert all(0.002 <= o <= 0.030 for o in offsets.values()), offsets
