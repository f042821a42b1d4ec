import numpy as np
import pytest
from hypothesis import given, strategies as st
from scipy.spatial.transform import Rotation

from alohamora_lib import metrics
from alohamora_lib.rotations import from_euler_zyx

angles = st.floats(-3.0, 3.0)


@given(angles, st.floats(-1.4, 1.4), angles, angles)
def test_tilt_error_ignores_yaw_and_heading_error_sees_only_yaw(roll, pitch, yaw, dyaw):
    truth = from_euler_zyx([roll], [pitch], [yaw])
    est = Rotation.from_euler("z", [dyaw]) * truth  # the same attitude turned about world z
    assert metrics.tilt_error(est, truth)[0] == pytest.approx(0, abs=1e-5)
    assert metrics.heading_error(est, truth)[0] == pytest.approx(-np.degrees(dyaw), abs=1e-6)
    assert metrics.rotation_error(est, truth)[0] == pytest.approx(abs(np.degrees(dyaw)), abs=1e-5)


def test_a_pure_tilt_is_seen_fully_by_tilt_and_rotation_errors():
    truth = Rotation.identity(3)
    est = Rotation.from_euler("x", [[5], [-10], [20]], degrees=True)
    assert metrics.tilt_error(est, truth) == pytest.approx([5, 10, 20])
    assert metrics.rotation_error(est, truth) == pytest.approx([5, 10, 20])
    assert metrics.heading_error(est, truth) == pytest.approx([0, 0, 0], abs=1e-9)


def test_euler_rmse_wraps_angles():
    truth = from_euler_zyx(np.radians([179.0, -179.0]), [0, 0], [0, 0])
    est = from_euler_zyx(np.radians([-179.0, 179.0]), [0, 0], [0, 0])
    assert metrics.euler_rmse(est, truth)["roll"] == pytest.approx(2.0)
    assert metrics.wrap_deg(np.array([190.0, -190.0, 180.0])) == pytest.approx([-170, 170, 180])


def test_excluded_samples_are_left_out():
    truth = Rotation.identity(4)
    est = Rotation.from_euler("x", [[1], [1], [90], [1]], degrees=True)
    exclude = np.array([False, False, True, False])
    assert metrics.summarize(est, truth, exclude)["tilt_mean"] == pytest.approx(1.0)
    assert metrics.tilt_error(est, truth, exclude).shape == (3,)
    with pytest.raises(ValueError, match="exclude"):
        metrics.tilt_error(est, truth, exclude[:2])
    with pytest.raises(ValueError, match="samples"):
        metrics.tilt_error(est[:2], truth)
