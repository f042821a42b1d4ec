"""The inertial-frame estimator: a shaken sensor, a slow one, a bias step, rest, causality, its parameters."""
import json

import numpy as np
import pytest

from alohamora_lib import (DEFAULT_ESTIMATOR, DEFAULT_PARAMS, ESTIMATORS, AlohamoraDataError, EstimatorParams,
                           complementary, inertial, metrics, rest_mask)
from alohamora_lib.estimators.inertial import lowpass
from alohamora_lib.families import FAMILIES, simulate_family
from alohamora_lib.synthetic import GOOD_IMU, simulate_imu


def rmse(est, truth) -> float:
    return float(np.sqrt(np.mean(metrics.tilt_error(est, truth) ** 2)))


def test_a_hand_carrying_the_sensor_is_not_taken_for_gravity():
    rec = simulate_family("translation", 100, 20, seed=3)     # 1-3 g of linear acceleration, never at rest
    ours, classic = rmse(inertial(rec.t, rec.gyro, rec.accel), rec.truth), rmse(
        complementary(rec.t, rec.gyro, rec.accel), rec.truth)
    assert ours < 1.5 and classic > 5 * ours, (ours, classic)


def test_on_a_slow_tumble_it_is_as_good_as_the_classic_filter():
    rec = simulate_imu(100, 30, seed=4, sensor=GOOD_IMU, flips=0, bursts=0)   # slow turns, the hand's shaking
    ours, classic = rmse(inertial(rec.t, rec.gyro, rec.accel), rec.truth), rmse(
        complementary(rec.t, rec.gyro, rec.accel), rec.truth)
    assert ours < 0.5 and ours < 1.1 * classic, (ours, classic)


def test_a_bias_step_in_motion_is_learnt():
    rec = simulate_family("bias_step", 100, 40, seed=3, sensor={**GOOD_IMU, "gyro_bias": 0.012})  # +0.03 rad/s at 21 s
    late = rec.t > 31
    learnt = metrics.tilt_error(inertial(rec.t, rec.gyro, rec.accel), rec.truth)[late].mean()
    held = metrics.tilt_error(inertial(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.replace(
        bias_in_motion=False)), rec.truth)[late].mean()
    assert learnt < 0.65 * held and learnt < 1.3, (learnt, held)


def test_rest_is_found_on_a_rest_and_not_on_a_slow_turn():
    p = DEFAULT_PARAMS
    t = np.arange(400) * 0.01
    rng = np.random.default_rng(0)
    accel = np.tile([0.0, 0.0, 9.81], (400, 1)) + rng.normal(0, 0.03, (400, 3))
    still = rng.normal(0, 0.007, (400, 3)) + [0.01, -0.005, 0.002]             # a consumer gyro's noise and bias
    turning = still + [0.0, 0.0, 0.1]                                          # 5.7 deg/s about the vertical
    kw = dict(window=p.rest_window, gyro_std=p.rest_gyro_std, gyro_mean=p.rest_gyro_mean, accel_std=p.rest_accel_std)
    assert rest_mask(t, still, accel, **kw)[60:].all()
    assert not rest_mask(t, turning, accel, **kw).any()                        # the accelerometer cannot see it


def test_it_is_causal_given_the_rate():
    rec = simulate_family("walking", 100, 20, seed=2)
    n = 1200
    full = inertial(rec.t, rec.gyro, rec.accel, rate=100.0).as_quat()[:n]
    part = inertial(rec.t[:n], rec.gyro[:n], rec.accel[:n], rate=100.0).as_quat()
    assert np.allclose(np.abs(np.sum(full * part, axis=1)), 1.0, atol=1e-12)


def test_the_low_pass_keeps_gravity_and_removes_a_hand():
    t = np.arange(6000) * 0.01
    hand = np.column_stack([2 * 9.81 * np.sin(2 * np.pi * 1.0 * t), np.zeros_like(t), np.zeros_like(t)])
    out = lowpass(hand + [0.0, 0.0, 9.81], 3.0, 0.01)
    assert np.abs(out[-1000:, 0]).max() < 0.02 * 9.81 * 2 and np.allclose(out[-1000:, 2], 9.81)


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_simulates_and_is_estimated(family):
    rec = simulate_family(family, 100, 10, seed=1)
    assert len(rec) == 1000 and rec.source.startswith(f"motion family {family}")
    assert rmse(inertial(rec.t, rec.gyro, rec.accel), rec.truth) < 3.0


def test_the_parameters_round_trip_through_json_and_a_printed_line():
    chosen = DEFAULT_PARAMS.replace(tau_acc=2.5, bias_at_rest=False)
    assert EstimatorParams.from_dict(json.loads(json.dumps(chosen.as_dict()))) == chosen
    assert EstimatorParams.parse(chosen.describe()) == chosen
    assert "tau_acc=2.5 s" in chosen.describe() and "rest_accel_std=0.15 m/s²" in chosen.describe()
    with pytest.raises(AlohamoraDataError, match="EstimatorParams has no tau_gyro"):
        EstimatorParams.from_dict({"tau_gyro": 0.3})
    with pytest.raises(AlohamoraDataError, match="params must be an EstimatorParams"):
        inertial(np.arange(10) * 0.01, np.zeros((10, 3)), np.tile([0, 0, 9.81], (10, 1)), params={"tau_acc": 3})


def test_the_registry_names_it_the_default_for_any_recording():
    assert DEFAULT_ESTIMATOR == "inertial" and ESTIMATORS[DEFAULT_ESTIMATOR].run is inertial
