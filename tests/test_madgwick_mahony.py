"""Known-answer tests of Madgwick's and Mahony's filters (alohamora_lib.madgwick, alohamora_lib.mahony)."""
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import data, estimators as filters, metrics, prepare
from alohamora_lib.errors import AlohamoraDataError
from alohamora_lib.estimators import COURSE_BETA, COURSE_KI, COURSE_KP, madgwick, mahony
from motion import jittered_time, moving_session as tumbling
from alohamora_lib.rotations import from_euler_zyx, up_in_body

P = filters.DEFAULT_PARAMS

G = 9.81


def constant(rot: Rotation, n: int) -> Rotation:
    return Rotation.from_quat(np.tile(rot.as_quat(), (n, 1)))


def run_madgwick(t, gyro, accel, initial=None, **kw):
    return madgwick(t, gyro, accel, params=P.replace(beta=kw.get("beta", COURSE_BETA)), initial=initial)


def run_mahony(t, gyro, accel, initial=None, **kw):
    return mahony(
        t, gyro, accel, params=P.replace(kp=kw.get("kp", COURSE_KP), ki=kw.get("ki", COURSE_KI)), initial=initial
    )


FILTERS = {"madgwick": run_madgwick, "mahony": run_mahony}


# --- with no gravity correction, both are gyro integration ------------------------------------

@pytest.mark.parametrize("rate", [(0.0, 0.0, 0.7), (1.2, -0.4, 2.5), (-3.0, 3.0, -3.0)])
def test_zero_gain_equals_gyro_integration_at_a_constant_rate(rate):
    t = jittered_time(600)
    gyro = np.tile(rate, (t.size, 1))
    accel = np.tile([1.0, -2.0, 9.0], (t.size, 1))  # inconsistent with the motion: must be ignored
    start = Rotation.from_euler("xyz", [0.3, -0.2, 1.0])
    ref = filters.integrate_gyro(t, gyro, initial=start)
    exact = start * Rotation.from_rotvec(np.outer(t, rate))
    for est in (madgwick(t, gyro, accel, params=P.replace(beta=0.0), initial=start),
                mahony(t, gyro, accel, params=P.replace(kp=0.0, ki=0.0), initial=start)):
        assert len(est) == t.size
        assert metrics.rotation_error(est, ref).max() < 1e-8
        assert metrics.rotation_error(est, exact).max() < 1e-6


@pytest.mark.parametrize("name", FILTERS)
def test_a_zero_accelerometer_sample_skips_the_correction(name):
    t, gyro, _, truth = tumbling(300)
    zero = np.zeros((t.size, 3))
    est = FILTERS[name](t, gyro, zero, truth[0])
    assert metrics.rotation_error(est, filters.integrate_gyro(t, gyro, initial=truth[0])).max() < 1e-8


# --- the gravity correction: convergence, tracking, frames ------------------------------------

@pytest.mark.parametrize("name", FILTERS)
@pytest.mark.parametrize("roll,pitch", [(0.5, -0.3), (-2.5, 1.2), (3.0, 0.0)])
def test_a_static_tilted_rig_converges_to_the_accelerometer_tilt(name, roll, pitch):
    t = np.arange(3000) * 0.01  # 30 s at 100 Hz, starting level: up to ~170 degrees off
    truth = from_euler_zyx(roll, pitch, 0.8)
    accel = np.tile(G * up_in_body(truth)[0], (t.size, 1))
    est = FILTERS[name](t, np.zeros((t.size, 3)), accel, Rotation.identity())
    err = metrics.tilt_error(est, constant(truth, t.size))
    assert err[0] > 25
    # Madgwick's fixed-length step chatters within ~2 beta dt rad of the optimum; Mahony settles exactly
    tol = np.degrees(2 * COURSE_BETA * 0.01) if name == "madgwick" else 1e-6
    assert err[-500:].max() < tol
    # and heading is never touched: yaw about world up is not observable from gravity
    assert abs(metrics.heading_error(est[-1:], constant(truth, 1))[0]) > 1


@pytest.mark.parametrize("name", FILTERS)
def test_default_start_is_the_first_accelerometer_tilt(name):
    t, gyro, accel, truth = tumbling(200)
    est = FILTERS[name](t, gyro, accel)
    assert metrics.rotation_error(est[:1], filters.tilt_from_gravity(accel[:1])).max() < 1e-9


@pytest.mark.parametrize("name", FILTERS)
def test_tracks_a_tumbling_motion_from_a_wrong_start(name):
    t, gyro, accel, truth = tumbling(1500)
    wrong = truth[0] * Rotation.from_rotvec([0.4, -0.3, 0.0])  # 29 degrees of tilt off
    est = FILTERS[name](t, gyro, accel, wrong)
    err = metrics.tilt_error(est, truth)
    assert err[0] > 20
    assert err[-300:].max() < 0.5  # perfect gyro and no linear acceleration: small residual


@pytest.mark.parametrize("name", FILTERS)
def test_gravity_bounds_the_tilt_drift_of_a_biased_gyro(name):
    t, gyro, accel, truth = tumbling(3000)
    biased = gyro + [0.03, -0.02, 0.01]
    gyro_only = metrics.tilt_error(filters.integrate_gyro(t, biased, initial=truth[0]), truth)
    fused = metrics.tilt_error(FILTERS[name](t, biased, accel, truth[0]), truth)
    assert gyro_only[-1] > 20
    assert fused[-500:].max() < 2.5


# --- Mahony's integral term learns a constant gyro bias -----------------------------------------

def test_mahony_learns_a_constant_gyro_bias_on_a_level_static_rig():
    t = np.arange(12000) * 0.01  # 120 s at 100 Hz
    bias = np.array([0.02, -0.015, 0.01])  # rad/s; z lies along gravity and cannot be seen
    accel = np.tile([0.0, 0.0, G], (t.size, 1))
    est, learnt = mahony(t, np.tile(bias, (t.size, 1)), accel, params=P.replace(kp=1.0, ki=0.3),
                         initial=Rotation.identity(), return_bias=True)
    assert learnt.shape == (t.size, 3)
    assert np.allclose(learnt[0], 0.0)
    assert np.abs(learnt[-1, :2] - bias[:2]).max() < 1e-5       # within 1e-5 rad/s (0.0006 deg/s)
    assert abs(learnt[-1, 2]) < 1e-12                           # the gravity-axis bias is not learnt
    assert metrics.tilt_error(est, constant(Rotation.identity(), t.size))[-100:].max() < 1e-4


def test_mahony_learns_the_bias_perpendicular_to_gravity_on_a_tilted_rig():
    t = np.arange(12000) * 0.01
    truth = from_euler_zyx(0.7, -0.4, 0.0)
    up = up_in_body(truth)[0]
    bias = np.array([0.01, 0.02, -0.015])
    est, learnt = mahony(t, np.tile(bias, (t.size, 1)), np.tile(G * up, (t.size, 1)), params=P.replace(kp=1.0, ki=0.3),
                         initial=truth, return_bias=True)
    across = bias - up * (bias @ up)  # the observable part
    assert np.abs(learnt[-1] - across).max() < 1e-4
    assert metrics.tilt_error(est, constant(truth, t.size))[-100:].max() < 1e-3


def test_without_the_integral_term_a_bias_leaves_a_steady_tilt_offset():
    t = np.arange(6000) * 0.01
    bias = np.array([0.02, 0.0, 0.0])
    accel = np.tile([0.0, 0.0, G], (t.size, 1))
    level = constant(Rotation.identity(), t.size)
    kp = 1.0
    p_only = metrics.tilt_error(mahony(t, np.tile(bias, (t.size, 1)), accel, params=P.replace(kp=kp, ki=0.0),
                                       initial=Rotation.identity()), level)
    # steady state of the P loop: sin(offset before the correction) = |b| / kp, and the
    # correction then removes b dt of it (the gyro's drift over one step)
    assert p_only[-1] == pytest.approx(np.degrees(np.arcsin(0.02 / kp) - 0.02 * 0.01), rel=1e-6)
    pi = metrics.tilt_error(mahony(t, np.tile(bias, (t.size, 1)), accel, params=P.replace(kp=kp, ki=0.3),
                                   initial=Rotation.identity()), level)
    assert pi[-1] < 1e-3


def test_mahony_starts_from_a_given_bias():
    t = np.arange(500) * 0.01
    bias = np.array([0.1, -0.2, 0.3])
    gyro = np.tile(bias, (t.size, 1))
    accel = np.tile([0.0, 0.0, G], (t.size, 1))
    est = mahony(t, gyro, accel, params=P.replace(kp=0.0, ki=0.0), initial=Rotation.identity(), bias0=bias)
    assert metrics.rotation_error(est, constant(Rotation.identity(), t.size)).max() < 1e-9


# --- input validation --------------------------------------------------------------------------

def _good(n=50):
    t = np.arange(n) * 0.01
    return t, np.zeros((n, 3)), np.tile([0.0, 0.0, G], (n, 1))


@pytest.mark.parametrize("name", FILTERS)
@pytest.mark.parametrize("case", ["t_not_increasing", "t_2d", "t_empty", "gyro_shape", "accel_shape",
                                  "gyro_transposed"])
def test_bad_inputs_raise_a_data_error(name, case):
    t, gyro, accel = _good()
    if case == "t_not_increasing":
        t = t.copy()
        t[10] = t[9]
    elif case == "t_2d":
        t = t[:, None]
    elif case == "t_empty":
        t, gyro, accel = t[:0], gyro[:0], accel[:0]
    elif case == "gyro_shape":
        gyro = gyro[:-1]
    elif case == "accel_shape":
        accel = accel[:, :2]
    elif case == "gyro_transposed":
        gyro = gyro.T
    with pytest.raises(AlohamoraDataError):
        FILTERS[name](t, gyro, accel)


@pytest.mark.parametrize("gain", [-0.1, np.nan, np.inf])
def test_bad_gains_raise_a_data_error(gain):
    t, gyro, accel = _good()
    with pytest.raises(AlohamoraDataError, match="beta"):
        madgwick(t, gyro, accel, params=P.replace(beta=gain))
    with pytest.raises(AlohamoraDataError, match="kp"):
        mahony(t, gyro, accel, params=P.replace(kp=gain))
    with pytest.raises(AlohamoraDataError, match="ki"):
        mahony(t, gyro, accel, params=P.replace(ki=gain))


def test_a_bad_initial_bias_raises_a_data_error():
    t, gyro, accel = _good()
    with pytest.raises(AlohamoraDataError, match="bias"):
        mahony(t, gyro, accel, bias0=[0.0, 0.0])


def test_a_single_sample_returns_the_start():
    start = Rotation.from_euler("xyz", [0.1, 0.2, 0.3])
    for est in (madgwick([0.0], [[0, 0, 0]], [[0, 0, G]], initial=start),
                mahony([0.0], [[0, 0, 0]], [[0, 0, G]], initial=start)):
        assert len(est) == 1
        assert metrics.rotation_error(est, constant(start, 1))[0] < 1e-9


# --- on the generated default data, both beat gyro integration in tilt -------------------------

def test_both_beat_gyro_integration_on_the_default_data(default_root):
    numbers = [d.number for d in data.find_datasets(default_root) if d.has_vicon]
    assert numbers
    for n in numbers:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prep = prepare(data.load_dataset(n, default_root))
        start = prep.truth[0]
        tilt = {
            name: metrics.tilt_error(est, prep.truth, prep.in_gap).mean()
            for name, est in {
                "gyro": filters.integrate_gyro(prep.t, prep.gyro, initial=start),
                "madgwick": madgwick(prep.t, prep.gyro, prep.accel, params=P.replace(beta=COURSE_BETA), initial=start),
                "mahony": mahony(
                    prep.t, prep.gyro, prep.accel, params=P.replace(kp=COURSE_KP, ki=COURSE_KI), initial=start
                ),
            }.items()
        }   # the default data is the course rig's: its gains
        assert tilt["madgwick"] < 0.5 * tilt["gyro"], (n, tilt)
        assert tilt["mahony"] < 0.5 * tilt["gyro"], (n, tilt)


def test_the_course_gains_reach_the_documented_tilt_error_on_the_course_data(course_root):
    """The numbers in the module docstrings: mean over the six sets of the mean tilt error, at the course rig's
    gains (``COURSE_BETA``, ``COURSE_KP``, ``COURSE_KI``; the defaults are for a modern IMU)."""
    numbers = [d.number for d in data.find_datasets(course_root) if d.has_vicon]
    tilt = {"madgwick": [], "mahony": []}
    for n in numbers:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prep = prepare(data.load_dataset(n, course_root))
        start = prep.truth[0]
        tilt["madgwick"].append(metrics.tilt_error(run_madgwick(prep.t, prep.gyro, prep.accel, initial=start),
                                                   prep.truth, prep.in_gap).mean())
        tilt["mahony"].append(metrics.tilt_error(run_mahony(prep.t, prep.gyro, prep.accel, initial=start),
                                                 prep.truth, prep.in_gap).mean())
    assert np.mean(tilt["madgwick"]) == pytest.approx(1.658, abs=0.005)
    assert np.mean(tilt["mahony"]) == pytest.approx(1.573, abs=0.005)
