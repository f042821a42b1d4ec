"""Any rate, any sensor: the time-constant API, the acceleration gate, rest and the bias, the simulated IMU."""
import warnings

import numpy as np
import pytest

from alohamora_lib import (COURSE_ALPHA, COURSE_PARAMS, COURSE_TAU, DEFAULT_PARAMS, ESTIMATORS, AlohamoraDataError,
                           accel_tilt, alpha_for, complementary, integrate_gyro, metrics, rest_mask, online_gyro_bias,
                           gyro_bias_at_rest, time_constant)
from alohamora_lib.errors import ImplausibleDataWarning
from alohamora_lib.estimators import learn_gyro_bias
from alohamora_lib.estimators.common import linear_recursion
from alohamora_lib.synthetic import CONSUMER_IMU, GOOD_IMU, simulate_imu, white_noise


def test_the_linear_recursion_equals_its_loop_for_any_weights():
    rng = np.random.default_rng(3)
    a, b, start = rng.uniform(0, 1, 300), rng.normal(size=(300, 2)), np.array([0.5, -1.0])
    h, expected = start, []
    for ak, bk in zip(a, b, strict=True):
        h = ak * h + bk
        expected.append(h)
    assert np.allclose(linear_recursion(a, b, start), expected)


def test_alpha_is_the_100_hz_equivalent_of_tau_and_a_negative_tau_is_an_error():
    rec = simulate_imu(100, 8, seed=1)
    by_alpha = complementary(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.with_alpha(COURSE_ALPHA),
                             initial=rec.truth[0])
    by_tau = complementary(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.replace(tau=time_constant(COURSE_ALPHA)),
                           initial=rec.truth[0])
    assert metrics.rotation_error(by_alpha, by_tau).max() < 1e-9
    assert COURSE_TAU == pytest.approx(0.245, abs=1e-3) and alpha_for(COURSE_TAU) == pytest.approx(COURSE_ALPHA)
    with pytest.raises(AlohamoraDataError, match="tau"):
        DEFAULT_PARAMS.replace(tau=-1.0)


def test_one_tau_means_the_same_filter_at_every_rate_where_one_alpha_does_not():
    """The same motion at 50 and 400 Hz: tau's tilt error barely moves; the per-sample alpha is worse at both
    (the cheap sensor, at its own time constant)."""
    errors = {}
    for rate in (50, 400):
        rec = simulate_imu(rate, 20, seed=4)
        dt = float(np.median(np.diff(rec.t)))
        errors[rate] = [metrics.tilt_error(complementary(rec.t, rec.gyro, rec.accel, initial=rec.truth[0], **kw),
                                           rec.truth).mean()
                        for kw in ({"params": DEFAULT_PARAMS.replace(tau=COURSE_TAU)},
                                   {"params": DEFAULT_PARAMS.with_alpha(COURSE_ALPHA, dt)})]
    assert errors[400][0] == pytest.approx(errors[50][0], rel=0.1)
    assert errors[50][1] > 1.05 * errors[50][0] and errors[400][1] > 1.05 * errors[400][0]


def test_a_2000_dps_gyro_runs_through_every_estimator_and_only_deg_s_warns():
    rec = simulate_imu(400, 10, seed=5)
    assert np.abs(rec.gyro).max() > 20  # flips past 20 rad/s: a 10-bit course gyro could not report them
    with warnings.catch_warnings():
        warnings.simplefilter("error", ImplausibleDataWarning)
        for est in ESTIMATORS.values():
            out = est.run(rec.t, rec.gyro, rec.accel, initial=rec.truth[0])
            assert len(out) == len(rec) and np.all(np.isfinite(out.as_quat()))
    with pytest.warns(ImplausibleDataWarning, match="deg/s"):
        complementary(rec.t, np.degrees(rec.gyro), rec.accel)


#: Each estimator with each units mistake it can notice (gyro integration takes no
#: accelerometer; accelerometer tilt uses only its direction, in any unit).
UNIT_MISTAKES = [(name, "ms") for name in sorted(ESTIMATORS)] + [
    (name, "g") for name in sorted(ESTIMATORS) if name not in ("gyro", "gyro_euler", "accel")]


@pytest.mark.parametrize("name, mistake", UNIT_MISTAKES)
def test_time_in_ms_or_accel_in_g_warns_in_every_estimator_that_takes_them(name, mistake):
    rec = simulate_imu(200, 20, seed=2)
    t, accel = (rec.t * 1000, rec.accel) if mistake == "ms" else (rec.t, rec.accel / 9.81)
    with pytest.warns(ImplausibleDataWarning, match="is t in ms or µs" if mistake == "ms" else "is it in g"):
        ESTIMATORS[name].run(t, rec.gyro, accel, initial=rec.truth[0])


def test_the_acceleration_gate_keeps_a_10_g_burst_from_tilting_the_estimate():
    rec = simulate_imu(200, 30, seed=6, bursts=12, shake=0.0)
    cheap = COURSE_PARAMS  # the cheap sensor's own tuning: tau 0.245 s, the bias as given
    gated = complementary(rec.t, rec.gyro, rec.accel, initial=rec.truth[0], params=cheap)
    open_ = complementary(rec.t, rec.gyro, rec.accel, initial=rec.truth[0], params=cheap.replace(gate=None))
    assert metrics.tilt_error(gated, rec.truth).max() < 0.5 * metrics.tilt_error(open_, rec.truth).max()


def test_rest_is_found_anywhere_and_the_bias_is_learnt_from_it():
    t = np.arange(3000) * 0.01
    bias = np.array([0.02, -0.01, 0.015])
    gyro = np.tile(bias, (t.size, 1)) + np.random.default_rng(0).normal(0, 0.002, (t.size, 3))
    moving = (t > 5) & (t < 15)
    gyro[moving, 0] += 2.0 * np.sin(3 * t[moving])
    accel = np.tile([0.0, 0.0, 9.81], (t.size, 1))
    accel[moving] += np.column_stack([np.sin(3 * t[moving]), np.cos(2 * t[moving]), 0 * t[moving]])
    rest = rest_mask(t, gyro, accel)
    assert rest[(t > 1) & (t < 5)].all() and rest[(t > 16)].all() and not rest[(t > 6) & (t < 15)].any()
    assert gyro_bias_at_rest(t, gyro, accel) == pytest.approx(bias, abs=5e-4)
    online = online_gyro_bias(t, gyro, accel)
    assert online[0] == pytest.approx(np.zeros(3))            # nothing learnt yet
    held = online[(t > 5.6) & (t < 15)]
    assert np.abs(held - held[0]).max() < 1e-3 and held[0] == pytest.approx(bias, abs=1e-3)  # held in motion
    assert online[-1] == pytest.approx(bias, abs=1e-3)


def test_the_best_tau_is_short_for_a_cheap_gyro_and_seconds_for_a_good_one():
    def best(sensor):
        rec = simulate_imu(100, 40, seed=7, sensor=sensor)
        taus = (0.12, 0.24, 0.5, 1.0, 2.0, 4.0)
        errs = [metrics.tilt_error(complementary(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.replace(tau=x),
                                                             initial=rec.truth[0]),
                                   rec.truth).mean() for x in taus]
        return taus[int(np.argmin(errs))]
    assert best(None) <= 0.5 and best(GOOD_IMU) >= 1.0


def test_the_simulated_motion_is_the_same_at_every_rate():
    slow, fast = simulate_imu(50, 10, seed=8), simulate_imu(1000, 10, seed=8)
    k = np.searchsorted(fast.t, slow.t).clip(0, len(fast) - 1)
    close = np.abs(fast.t[k] - slow.t) < 2e-4
    assert close.mean() > 0.1 and metrics.rotation_error(slow.truth[close], fast.truth[k[close]]).max() < 1.0


def test_the_same_noise_at_every_rate_is_a_sensor_s_noise_averaged_over_each_period():
    """``white_noise`` from one generator: at 100 and 1000 Hz the std of a density, and the 1000 Hz noise
    averaged over each 100 Hz period is the 100 Hz noise (so a rate changes the sampling alone)."""
    density = np.array([7e-4, 3e-3])
    slow_t, fast_t = np.arange(2000) * 0.01 + 0.005, np.arange(20000) * 0.001 + 0.0005
    slow = white_noise(slow_t, 100.0, density, np.random.default_rng(5))
    fast = white_noise(fast_t, 1000.0, density, np.random.default_rng(5))
    assert np.allclose(slow.std(axis=0) / density, 10.0, rtol=0.06)
    assert np.allclose(fast.std(axis=0) / density, np.sqrt(1000.0), rtol=0.03)
    averaged = fast.reshape(2000, 10, 2).mean(axis=1)
    assert all(np.corrcoef(averaged[:, i], slow[:, i])[0, 1] > 0.95 for i in range(2))


@pytest.mark.parametrize("sensor", ["good", "consumer"])
@pytest.mark.parametrize("rate", [50, 1000])
def test_the_defaults_on_a_modern_imu_beat_gyro_alone_and_accelerometer_alone(sensor, rate):
    """``complementary(t, gyro, accel)`` and nothing else, on a calibrated modern IMU with rests, 10 g pushes and
    a drifting bias: better than either sensor alone, and near the best time constant
    (``benchmarks/modern_imu.py --classic``)."""
    spec = {"good": GOOD_IMU, "consumer": CONSUMER_IMU}[sensor]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rec = simulate_imu(rate, 40, seed=7, sensor={**spec, "gyro_bias": 0.02}, flips=3, pauses=2, stops=True)
        default = metrics.tilt_error(complementary(rec.t, rec.gyro, rec.accel), rec.truth).mean()
        gyro = metrics.tilt_error(integrate_gyro(rec.t, rec.gyro, initial=rec.truth[0]), rec.truth).mean()
        accel = metrics.tilt_error(accel_tilt(rec.t, rec.gyro, rec.accel), rec.truth).mean()
        unlearnt = metrics.tilt_error(
            complementary(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.replace(bias="none")), rec.truth).mean()
    assert default < 0.5 * gyro and default < 0.8 * accel, (default, gyro, accel)
    assert default < 0.6 * unlearnt, (default, unlearnt)   # learning the 1.1 deg/s bias is what makes tau 2 s work


def test_the_learnt_bias_follows_a_bias_that_changes_while_the_body_moves():
    rec = simulate_imu(200, 120, seed=8, sensor={**GOOD_IMU, "gyro_bias": 0.0, "bias_drift": 0.0}, stops=True)
    t = rec.t
    true_bias = np.where(t[:, None] < 60, [0.01, -0.02, 0.015], [-0.015, 0.01, 0.02])  # a step at 60 s, in motion
    gyro = rec.gyro + true_bias
    learnt = learn_gyro_bias(t, gyro, rec.accel, trust=np.ones(len(t)))
    for at in (55, 115):   # 55 s, and 55 s after the step (learnt in motion alone): all three axes within a
        k = np.searchsorted(t, at)   # quarter of the step; the axis along gravity is the hardest to see
        assert np.abs(learnt[k] - true_bias[k]).max() < 0.0075, (at, learnt[k], true_bias[k])
    assert np.all(np.isfinite(learnt))


@pytest.mark.parametrize("tau, dt", [(0.245, 0.01), (2.0, 0.001), (0.05, 0.02)])
def test_alpha_is_the_exact_decay_of_a_first_order_filter_and_tau_its_inverse(tau, dt):
    """alpha = exp(-dt / tau): after tau seconds (tau / dt steps, the power of alpha) without a gyro signal the
    estimate has moved 1 - 1/e = 63 % of the way to the accelerometer, at any rate; tau / (tau + dt) is only its
    approximation."""
    assert 1 - alpha_for(tau, dt) ** (tau / dt) == pytest.approx(1 - np.exp(-1), rel=1e-12)
    assert time_constant(alpha_for(tau, dt), dt) == pytest.approx(tau, rel=1e-12)
    assert alpha_for(tau, dt) != pytest.approx(tau / (tau + dt), abs=1e-9)
    weights = alpha_for(tau, np.array([dt, 2 * dt]))
    assert weights[1] == pytest.approx(weights[0] ** 2)   # two short steps are one long one

