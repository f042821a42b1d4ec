"""The plausibility checks: they refuse what no rig produces, and real data passes them with room to spare."""
import re
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import data, prepare, validate
from alohamora_lib.constants import GRAVITY, MIN_OVERLAP, MIN_RATE_AGREEMENT, REST_GRAVITY_TOLERANCE
from alohamora_lib.convert import accel_to_mps2
from alohamora_lib.errors import AlohamoraDataError, DataRepairWarning, ImplausibleDataWarning
from alohamora_lib.rotations import body_rates


def prepare_quietly(root, number, repair):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        prep = prepare(data.load_dataset(number, root), repair=repair)
    return prep, [w for w in caught if not issubclass(w.category, DataRepairWarning)], caught


@pytest.mark.parametrize("repair", [None, True])
def test_every_course_set_passes_every_check(course_root, repair):
    sets = data.find_datasets(course_root)
    assert [d.number for d in sets] == list(range(1, 11))
    repaired = {6, 2} if repair else {6}  # set 6's NaN frames; with repairs, set 2's Vicon glitch
    for info in sets:
        prep, other, caught = prepare_quietly(course_root, info.number, repair)
        assert not other, (info.number, [str(w.message) for w in other])
        assert bool(caught) == (info.number in repaired), (info.number, [str(w.message) for w in caught])
        if info.number == 6:  # its NaN frames are still a counted repair
            assert prep.repairs["vicon_dropped"] == 129


def test_the_default_data_passes_every_check(default_root):
    for info in data.find_datasets(default_root):
        for repair in (None, True):
            prepare_quietly(default_root, info.number, repair)


def margins(root):
    """Per training set: |a| at rest / g, agreement as stored, and Vicon's share of the IMU samples."""
    out = []
    for info in data.find_datasets(root):
        if not info.has_vicon:
            continue
        prep, _, _ = prepare_quietly(root, info.number, None)
        ds = data.load_dataset(info.number, root)
        rest = np.median(np.linalg.norm(accel_to_mps2(ds.vals[:, :200], ds.params), axis=1)) / GRAVITY
        ok = prep.gyro_valid & ~prep.in_gap
        agree = validate._agreement(prep.gyro[ok], body_rates(prep.t, prep.truth)[ok])
        out.append((rest, agree, len(prep) / ds.vals.shape[1]))
    return np.array(out)


def test_the_course_data_passes_with_room_to_spare(course_root):
    rest, agree, overlap = margins(course_root).T
    assert np.all(np.abs(rest - 1) < REST_GRAVITY_TOLERANCE / 5)
    assert np.all(agree > 2 * MIN_RATE_AGREEMENT)
    assert np.all(overlap > 1.8 * MIN_OVERLAP)


@pytest.mark.parametrize("factor, unit", [(1e3, "ms"), (1e6, "µs"), (1e9, "ns")])
def test_a_period_far_too_long_names_the_unit(factor, unit):
    ts = 1.3e9 + np.arange(500) * 0.01
    validate.validate_sample_period("f.mat", ts)
    with pytest.raises(AlohamoraDataError, match=rf"f.mat: sample-period check: .*timestamps in {unit}\?"):
        validate.validate_sample_period("f.mat", ts * factor)


def test_an_offset_at_the_edge_of_the_search_is_no_offset():
    validate.validate_clock_offset("v.mat", 0.099, 0.1, 0.001)
    for edge in (0.1, -0.1):
        with pytest.raises(AlohamoraDataError, match="edge of the search range"):
            validate.validate_clock_offset("v.mat", edge, 0.1, 0.001)


def test_gravity_at_rest_names_what_fits_instead():
    params = np.array([[-0.0094, -0.0094, 0.0089], [4.82, 4.73, -4.42]])
    vals = np.tile([[511], [501], [605], [370], [374], [376]], 300).astype(float)
    validate.validate_rest_gravity("i.mat", vals, params, 200)
    with pytest.raises(AlohamoraDataError, match="rows swapped"):
        validate.validate_rest_gravity("i.mat", vals, params[::-1], 200)
    with pytest.raises(AlohamoraDataError, match="1/scale"):
        validate.validate_rest_gravity("i.mat", vals, np.vstack([1 / params[0], params[1]]), 200)


def test_the_truth_frame_check_says_which_fits():
    t = np.arange(2000) * 0.01
    truth = Rotation.from_rotvec(np.c_[np.sin(t), np.cos(0.7 * t), 0.3 * t])
    gyro = body_rates(t, truth)
    usable = np.ones(t.size, bool)
    validate.validate_truth_frame("v.mat", t, gyro, truth, usable, body_rates)
    with pytest.raises(AlohamoraDataError, match="the transposed rotations fit"):
        validate.validate_truth_frame("v.mat", t, gyro, truth.inv(), usable, body_rates)
    with pytest.raises(AlohamoraDataError, match="neither fits"):
        validate.validate_truth_frame("v.mat", t, np.roll(gyro, 700, axis=0) * [1, -1, 1], truth, usable,
                                       body_rates)
    still = np.zeros_like(gyro)  # a rig that never moves: no verdict
    validate.validate_truth_frame("v.mat", t, still, truth.inv(), usable, body_rates)


@pytest.fixture(scope="module")
def phone():
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    return simulate_imu(200, 30, seed=4, sensor=GOOD_IMU)


def test_a_right_gyro_turns_gravity_as_the_accelerometer_sees_it(phone):
    factor, correlation, tilting = validate.gyro_gravity_factor(phone.t, phone.gyro, phone.accel)
    assert 0.85 < factor < 1.05 and correlation > 0.8 and tilting > 1
    validate.validate_gyro_turns_gravity("rec.csv", phone.t, phone.gyro, phone.accel)  # no error


@pytest.mark.parametrize("gyro, says", [
    (lambda g: np.degrees(g), "deg/s read as rad/s?"),
    (lambda g: np.radians(g), "rad/s read as deg/s?"),
    (lambda g: -g, "gravity turns the other way than the gyro says"),
    (lambda g: 10 * g, "the gyro's unit or scale is wrong"),
])
def test_a_gyro_in_another_unit_or_turning_backwards_is_refused(phone, gyro, says):
    with pytest.raises(AlohamoraDataError, match=re.escape(says)):
        validate.validate_gyro_turns_gravity("rec.csv", phone.t, gyro(phone.gyro), phone.accel)


def test_swapped_gyro_axes_warn_and_a_still_biased_gyro_gets_no_verdict(phone):
    with pytest.warns(ImplausibleDataWarning, match="axes in the accelerometer's order"):
        validate.validate_gyro_turns_gravity("rec.csv", phone.t, phone.gyro[:, [1, 0, 2]], phone.accel)
    rng = np.random.default_rng(0)
    t = np.arange(0, 20, 0.01)
    still_gyro = 0.05 + rng.normal(0, 0.01, (t.size, 3))  # a cheap gyro's bias, lying on a table
    still_accel = [0, 0, 9.81] + rng.normal(0, 0.05, (t.size, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        validate.validate_gyro_turns_gravity("rec.csv", t, still_gyro, still_accel)


def test_every_course_set_turns_gravity_as_its_gyro_says(course_root):
    for number in range(1, 7):
        prep, _, _ = prepare_quietly(course_root, number, repair=None)
        factor, correlation, _ = validate.gyro_gravity_factor(prep.t, prep.gyro, prep.accel)
        assert 0.8 < factor < 1.1 and correlation > 0.7, (number, factor, correlation)


def test_a_long_recording_is_summed_in_pieces_with_the_same_result(phone, monkeypatch):
    """gyro_gravity_factor in pieces of CHUNK samples (memory on long recordings) gives what one piece gives."""
    whole = validate.gyro_gravity_factor(phone.t, phone.gyro, phone.accel)
    monkeypatch.setattr(validate, "CHUNK", 777)
    pieces = validate.gyro_gravity_factor(phone.t, phone.gyro, phone.accel)
    assert np.allclose(pieces, whole, rtol=1e-4), (pieces, whole)  # the bias then from every k-th sample


def test_a_gyro_labelled_in_too_coarse_a_unit_does_not_hide_the_tilting(phone):
    """rad/s labelled deg/s makes the gyro 57 times too small: the tilting is what the accelerometer sees."""
    factor, _, tilting = validate.gyro_gravity_factor(phone.t, phone.gyro * np.pi / 180, phone.accel)
    assert 0.5 * 180 / np.pi < factor < 2 * 180 / np.pi and tilting > validate.MIN_TILTING
