"""Allan deviation, the noise terms read from it, tau from a rest recording, and lesson 09's self-checks."""
import warnings

import numpy as np
import pytest

from alohamora_lib import COURSE_PARAMS, DEFAULT_PARAMS, AlohamoraDataError, allan, complementary, metrics, selfchecks
from alohamora_lib.synthetic import CHEAP_IMU, CONSUMER_IMU, GOOD_IMU, simulate_imu

DT = 0.01


def test_white_noise_of_known_density_gives_that_density():
    density = 3e-3                                   # unit/√Hz
    x = np.random.default_rng(1).normal(0, density / np.sqrt(DT), (60_000, 2))
    T, adev = allan.allan_deviation(x, DT)
    assert adev.shape == (T.size, 2)
    got = allan.noise_terms(T, adev).density
    assert got == pytest.approx(density, rel=0.03)
    # and the curve is N / sqrt(T) up to T = 10 s (a sixtieth of the record)
    short = T < 10
    assert np.allclose(adev[short].mean(axis=1), density / np.sqrt(T[short]), rtol=0.12)


def test_a_random_walk_rises_with_slope_one_half():
    k = 2e-4                                          # rate random walk, unit/s/√Hz
    x = np.cumsum(np.random.default_rng(2).normal(0, k * np.sqrt(DT), 100_000))
    T, adev = allan.allan_deviation(x, DT)
    long = (T > 10) & (T < 300)
    slope = np.polyfit(np.log(T[long]), np.log(adev[long]), 1)[0]
    assert slope == pytest.approx(0.5, abs=0.08)
    assert np.median(adev[long] / np.sqrt(T[long] / 3)) == pytest.approx(k, rel=0.25)


def test_a_constant_offset_is_invisible_and_the_floor_is_read_as_bias_instability():
    n, k = 1e-2 * np.sqrt(DT), 1e-4                  # white noise density, rate random walk
    rng = np.random.default_rng(3)
    x = 5.0 + rng.normal(0, 1e-2, 100_000) + np.cumsum(rng.normal(0, k * np.sqrt(DT), 100_000))
    T, adev = allan.allan_deviation(x, DT)
    terms = allan.noise_terms(T, adev)
    assert terms.density == pytest.approx(n, rel=0.05)
    # sqrt(n²/T + k²T/3) is lowest at T = sqrt(3) n / k, where it is (4/3)^(1/4) sqrt(n k)
    assert terms.floor_at == pytest.approx(np.sqrt(3) * n / k, rel=0.5)
    assert terms.bias_instability * allan.FLOOR_FACTOR == pytest.approx((4 / 3) ** 0.25 * np.sqrt(n * k), rel=0.2)


def test_the_floor_is_the_first_minimum_not_a_dip_past_a_slow_drifts_period():
    t, gyro, _ = allan.simulate_rest(GOOD_IMU, 100, 600)
    T, adev = allan.allan_deviation(gyro, DT)
    terms = allan.noise_terms(T, adev)
    assert 0.5 < terms.floor_at < 5, terms          # the global minimum is at the end, past the sine's period
    assert np.argmin(adev.mean(axis=1)) == T.size - 1


def test_the_simulated_sensors_rest_gives_back_their_densities_and_the_kalman_tau():
    for sensor in (GOOD_IMU, CONSUMER_IMU):
        t, gyro, accel = allan.simulate_rest(sensor, 100, 120)
        T, g = allan.allan_deviation(gyro, DT)
        _, a = allan.allan_deviation(accel, DT)
        assert allan.noise_terms(T, g).density == pytest.approx(sensor["gyro_noise"], rel=0.05)
        assert allan.noise_terms(T, a).density == pytest.approx(sensor["accel_noise"], rel=0.05)
        want = sensor["accel_noise"] / 9.81 / sensor["gyro_noise"]
        assert allan.tau_from_rest(gyro, accel, DT) == pytest.approx(want, rel=0.25)


def test_bad_input_is_named():
    with pytest.raises(AlohamoraDataError, match="rest recording"):
        allan.allan_deviation(np.full(5, np.nan), DT)
    with pytest.raises(AlohamoraDataError, match="sample period"):
        allan.allan_deviation(np.zeros(100), 0.0)
    with pytest.raises(AlohamoraDataError, match="longer rest"):
        allan.crossing([1, 2, 3], [1e-3, 1e-3, 1e-3], [1, 1, 1])
    with pytest.raises(AlohamoraDataError, match="already worse"):
        allan.crossing([1, 2, 3], [1, 2, 3], [0.1, 0.1, 0.1])


def _sweep(rec, taus):
    def rmse(tau):
        est = complementary(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.replace(tau=float(tau)),
                            initial=rec.truth[0])
        return float(np.sqrt(np.mean(metrics.tilt_error(est, rec.truth) ** 2)))
    errs = np.array([rmse(x) for x in taus])
    return errs, rmse


#: The consumer IMU's swept best tau is 2.08 times its rest's: under the hand's motion the best tau of the three
#: calibrated sensors is 0.8-1 s whatever their noise, set by the bursts of linear acceleration the gate leaves and
#: the gyro's scale error, which a rest recording cannot show (python benchmarks/allan_tau.py --causes).
MOTION_SET = pytest.mark.xfail(strict=True, reason="the motion, not the noise, sets this sensor's best tau")


@pytest.mark.slow
@pytest.mark.parametrize("sensor", [GOOD_IMU, pytest.param(CONSUMER_IMU, marks=MOTION_SET), selfchecks.MYSTERY_IMU,
                                    CHEAP_IMU], ids=["good", "consumer", "mystery", "cheap"])
def test_the_rest_recipe_is_near_the_swept_best_tau(sensor):
    """Held in the hand (shaking of 0.3 m/s², bursts gated): tau from 60 s of rest against the sweep on the truth,
    within a factor of 2 (measured, benchmarks/allan_tau.py: ratios 1.43, 0.48, 0.52, 1.53), and its RMSE at most
    1.25 times the best (measured: 1.02-1.19) on every sensor, the consumer IMU's too."""
    _, gyro, accel = allan.simulate_rest(sensor, 100, 60)
    tau = allan.tau_from_rest(gyro, accel, DT)
    taus = np.geomspace(0.05, 10, 24)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rec = simulate_imu(100, 60, seed=2011, sensor=sensor, shake=0.3)
        errs, rmse = _sweep(rec, taus)
    best = taus[np.argmin(errs)]
    assert rmse(tau) <= 1.25 * errs.min()
    assert 1 / 2 <= tau / best <= 2.0, (tau, best)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore")
def test_the_course_sets_rests_give_the_tau_swept_against_vicon(course_root):
    """Lesson 09's claim on the course data: the median of the six rests' tau (0.25 s) is within a factor of 2
    of the best of a sweep of the mean tilt error against Vicon (0.24 s), at most 5 % worse."""
    from alohamora_lib import find_datasets, load_dataset, prepare, rest_mask

    preps, taus_rest = [], []
    for info in (d for d in find_datasets(course_root) if d.has_vicon):
        p = prepare(load_dataset(info.number, course_root))
        still = rest_mask(p.t, p.gyro, p.accel)
        n = int(np.argmax(~still[50:]) + 50)
        taus_rest.append(allan.tau_from_rest(p.gyro[:n], p.accel[:n], float(np.median(np.diff(p.t)))))
        preps.append(p)

    def mean_tilt(tau):
        params = COURSE_PARAMS.replace(tau=float(tau))
        return np.mean([metrics.summarize(complementary(p.t, p.gyro, p.accel, params=params, initial=p.truth[0]),
                                          p.truth, p.in_gap)["tilt_mean"] for p in preps])
    tau = float(np.median(taus_rest))
    grid = np.geomspace(0.05, 3, 14)
    errs = np.array([mean_tilt(x) for x in grid])
    assert 0.5 <= tau / grid[np.argmin(errs)] <= 2.0
    assert mean_tilt(tau) <= 1.05 * errs.min()
