import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from alohamora_lib import estimators as filters, metrics
from alohamora_lib.errors import AlohamoraDataError
from motion import jittered_time, moving_session
from alohamora_lib.rotations import euler_zyx, from_euler_zyx, up_in_body

DEFAULT = filters.DEFAULT_PARAMS
NO_BIAS = DEFAULT.replace(bias="none")  # the gyro as given


@settings(max_examples=25, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3))
def test_constant_rate_integrates_to_the_exact_rotation(wx, wy, wz):
    t = jittered_time(300)
    w = np.array([wx, wy, wz])
    start = Rotation.from_euler("xyz", [0.3, -0.2, 1.0])
    est = filters.integrate_gyro(t, np.tile(w, (t.size, 1)), initial=start)
    exact = start * Rotation.from_rotvec(np.outer(t, w))
    assert metrics.rotation_error(est, exact).max() < 1e-6


def test_integration_tracks_a_tumbling_motion_and_the_naive_euler_form_does_not():
    t, gyro, _, truth = moving_session()
    exact = filters.integrate_gyro(t, gyro, initial=truth[0])
    naive = filters.integrate_gyro_euler(t, gyro, initial=truth[0])
    assert metrics.rotation_error(exact, truth).max() < 0.05
    assert metrics.rotation_error(naive, truth).max() > 5


def test_naive_euler_integration_is_right_about_a_single_axis_from_level():
    t = jittered_time(200)
    gyro = np.tile([0.0, 0.0, 0.7], (t.size, 1))
    naive = filters.integrate_gyro_euler(t, gyro)
    assert np.allclose(euler_zyx(naive)[:, 2], 0.7 * t)


@settings(max_examples=30)
@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(0.1, 30))
def test_accel_tilt_recovers_roll_and_pitch_from_gravity(roll, pitch, g):
    still = g * up_in_body(from_euler_zyx(roll, pitch, 0.4))
    est = euler_zyx(filters.tilt_from_gravity(still, yaw=0.25))[0]
    assert np.allclose(est, [roll, pitch, 0.25], atol=1e-9)


def test_alpha_one_is_gyro_integration_and_alpha_zero_is_accel_tilt():
    t, gyro, accel, truth = moving_session()
    rng = np.random.default_rng(3)
    noisy_accel = accel + rng.normal(0, 0.5, accel.shape)
    biased_gyro = gyro + 0.02
    one = filters.complementary(t, biased_gyro, noisy_accel, params=NO_BIAS.with_alpha(1.0), initial=truth[0])
    assert metrics.rotation_error(one, filters.integrate_gyro(t, biased_gyro, initial=truth[0])).max() < 1e-9
    zero = filters.complementary(t, biased_gyro, noisy_accel, params=DEFAULT.with_alpha(0.0), initial=truth[0])
    assert metrics.tilt_error(zero[1:], filters.tilt_from_gravity(noisy_accel[1:])).max() < 1e-6
    assert metrics.rotation_error(zero[:1], truth[:1])[0] < 1e-9  # the given start


def test_complementary_beats_both_inputs_when_gyro_is_biased_and_accel_is_noisy():
    t, gyro, accel, truth = moving_session(n=3000)
    rng = np.random.default_rng(4)
    gyro = gyro + [0.03, -0.02, 0.01]
    accel = accel + rng.normal(0, 1.0, accel.shape)
    err = {name: metrics.tilt_error(est, truth).mean() for name, est in {
        "gyro": filters.integrate_gyro(t, gyro, initial=truth[0]),
        "accel": filters.tilt_from_gravity(accel),
        "complementary": filters.complementary(t, gyro, accel, initial=truth[0]),
    }.items()}
    assert err["complementary"] < 0.6 * min(err["gyro"], err["accel"]), err


def test_complementary_keeps_the_gyro_heading_and_its_default_start_is_level_yaw_zero():
    t, gyro, accel, truth = moving_session()
    comp = filters.complementary(t, gyro, accel, initial=truth[0])
    assert np.abs(metrics.heading_error(comp, truth)).max() < 0.5
    default = filters.complementary(t, gyro, accel)
    assert euler_zyx(default[0])[0, 2] == pytest.approx(0.0)
    assert metrics.tilt_error(default[:1], truth[:1])[0] < 1e-6


def test_a_zero_accel_sample_skips_the_correction_instead_of_dividing_by_zero():
    t, gyro, accel, truth = moving_session()
    accel[300:310] = 0.0
    comp = filters.complementary(t, gyro, accel, initial=truth[0])
    assert np.all(np.isfinite(comp.as_quat()))
    assert metrics.tilt_error(comp, truth).max() < 1.0


def test_euler_form_matches_the_rotation_form_for_small_tilts_and_holds_its_limits():
    t, gyro, accel, truth = moving_session()
    small = filters.complementary_euler(t, gyro * 0.05, accel, params=DEFAULT.with_alpha(0.0))
    assert metrics.tilt_error(small, filters.tilt_from_gravity(accel)).max() < 1e-6
    gyro_only = filters.complementary_euler(t, gyro, accel, params=DEFAULT.with_alpha(1.0), initial=truth[0])
    assert metrics.rotation_error(gyro_only, filters.integrate_gyro_euler(t, gyro, initial=truth[0])).max() < 1e-6


def test_time_constant_and_alpha_are_inverse():
    assert filters.time_constant(0.99, 0.01) == pytest.approx(-0.01 / np.log(0.99))   # 0.995 s, not 0.99
    assert filters.alpha_for(filters.time_constant(0.96)) == pytest.approx(0.96, abs=1e-12)
    assert filters.time_constant(0.0) == 0.0 and filters.alpha_for(0.0) == 0.0 and filters.alpha_for(np.inf) == 1.0
    assert filters.time_constant(1.0) == np.inf
    assert 0 < filters.COURSE_ALPHA < 1


@pytest.mark.parametrize("alpha", [-0.1, 1.5])
def test_alpha_outside_the_unit_interval_is_refused(alpha):
    t, gyro, accel, _ = moving_session(50)
    with pytest.raises(AlohamoraDataError, match="alpha"):
        filters.complementary(t, gyro, accel, params=DEFAULT.with_alpha(alpha))


def test_mismatched_inputs_are_refused():
    t, gyro, accel, _ = moving_session(50)
    with pytest.raises(AlohamoraDataError, match="shape"):
        filters.complementary(t, gyro[:-1], accel)
    with pytest.raises(AlohamoraDataError, match="increase"):
        filters.integrate_gyro(t[::-1], gyro)
    with pytest.raises(AlohamoraDataError, match=r"\(N, 3\)"):
        filters.tilt_from_gravity(np.zeros((4, 2)))


def reference_complementary(t, gyro, accel, tau, start, valid=None, fault_tau=filters.FAULT_TAU,
                            gate=filters.DEFAULT_GATE):
    """The complementary filter as a readable per-sample loop: what the vectorised library must equal."""
    from alohamora_lib.rotations import align_vectors_minimal
    valid = np.ones(len(t), bool) if valid is None else valid
    gyro_only = filters.integrate_gyro(t, gyro, initial=start, valid=valid)
    h = up_in_body(start)[0]
    ups = [h]
    for k in range(1, len(t)):
        step = gyro_only[k - 1].inv() * gyro_only[k]          # the body's turn over the step
        dt = t[k] - t[k - 1]
        a = np.exp(-dt / (tau if valid[k] else fault_tau))   # the step's own gyro weight
        norm = np.linalg.norm(accel[k])
        measured = accel[k] / norm if norm > 1e-9 else np.zeros(3)
        off = abs(norm / 9.81 - 1)                                          # the acceleration gate
        trust = 1.0 if gate is None else min(1.0, max(0.0, 2 - off / gate))
        if norm <= 1e-9:
            trust = 0.0
        h = step.inv().apply(h)
        h = h + trust * (1 - a) * (measured - h)
        ups.append(h / np.linalg.norm(h))
    return gyro_only * align_vectors_minimal(np.array(ups), up_in_body(gyro_only))


def test_the_vectorised_filter_equals_the_reference_loop():
    t, gyro, accel, truth = moving_session(600)
    rng = np.random.default_rng(7)
    accel = accel + rng.normal(0, 0.8, accel.shape)
    accel[200:205] = 0.0
    valid = np.ones(len(t), bool)
    valid[300:380] = False
    for kwargs in ({}, {"valid": valid}):
        loop = reference_complementary(t, gyro, accel, filters.time_constant(0.97), truth[0], **kwargs)
        fast = filters.complementary(t, gyro, accel, params=NO_BIAS.with_alpha(0.97), initial=truth[0], **kwargs)
        assert metrics.rotation_error(loop, fast).max() < 1e-6


def test_invalid_gyro_samples_are_coasted_through():
    t, gyro, accel, truth = moving_session(400)
    valid = np.ones(len(t), bool)
    valid[100:200] = False
    stuck = gyro.copy()
    stuck[100:200] = 0.5  # a false rate where the gyro froze
    held = filters.integrate_gyro(t, stuck, initial=truth[0], valid=valid)[100:200]
    assert np.degrees((held[:-1].inv() * held[1:]).magnitude()).max() < 1e-9
    coasted = filters.complementary(t, stuck, accel, params=NO_BIAS.with_alpha(0.99), initial=truth[0], valid=valid)
    fooled = filters.complementary(t, stuck, accel, params=NO_BIAS.with_alpha(0.99), initial=truth[0])
    assert metrics.tilt_error(coasted, truth).mean() < metrics.tilt_error(fooled, truth).mean()


def test_the_offline_filter_is_closer_to_the_truth_than_the_causal_one():
    t, gyro, accel, truth = moving_session(2000)
    rng = np.random.default_rng(5)
    gyro = gyro + [0.02, -0.02, 0.0]
    accel = accel + rng.normal(0, 1.0, accel.shape)
    causal = metrics.tilt_error(
        filters.complementary(t, gyro, accel, params=DEFAULT.with_alpha(0.98), initial=truth[0]), truth
    ).mean()
    offline = metrics.tilt_error(filters.complementary_offline(t, gyro, accel, params=DEFAULT.with_alpha(0.98),
                                                               initial=truth[0]), truth).mean()
    assert offline < causal
