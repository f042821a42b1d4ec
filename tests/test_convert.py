import numpy as np
import pytest

from alohamora_lib import convert
from alohamora_lib.errors import AlohamoraDataError
from alohamora_lib.synthetic import IMU_PARAMS


def raw(ax=0, ay=0, az=0, wx=0, wy=0, wz=0, n=1):
    """A (6, n) raw array in the file's row order [ax ay az wz wx wy]."""
    return np.tile(np.array([[ax], [ay], [az], [wz], [wx], [wy]], float), (1, n))


def test_known_accel_count_converts_to_known_value():
    # 605 counts on z: (605 * 0.00893549 - 4.42103827) g
    a = convert.accel_to_mps2(raw(az=605), IMU_PARAMS)
    assert a[0, 2] == pytest.approx(9.81 * (605 * 0.00893549 - 4.42103827))
    assert a.shape == (1, 3)


def test_accel_formula_gives_one_g_at_rest_and_the_handout_does_not():
    vals = raw(ax=511, ay=501, az=605)
    assert np.linalg.norm(convert.accel_to_mps2(vals, IMU_PARAMS)) / 9.81 == pytest.approx(1.0, abs=0.02)
    assert np.linalg.norm(convert.accel_handout(vals, IMU_PARAMS)) > 1e4


def test_gyro_rows_are_reordered_and_scaled():
    vals = np.hstack([raw(wx=374, wy=375, wz=370, n=10), raw(wx=384, wy=375, wz=370 - 10, n=1)])
    w = convert.gyro_to_rads(vals, bias_samples=10)
    assert np.allclose(w[:10], 0)
    assert w[10] == pytest.approx([10 * convert.GYRO_RAD_PER_COUNT, 0, -10 * convert.GYRO_RAD_PER_COUNT])
    assert convert.GYRO_RAD_PER_COUNT == pytest.approx(3300 / 1023 * np.pi / 180 * 0.3)


def test_explicit_bias_overrides_the_rest_period():
    w = convert.gyro_to_rads(raw(wx=380, wy=380, wz=380, n=3), bias_counts=[370, 380, 390])
    assert w[0] == pytest.approx(convert.GYRO_RAD_PER_COUNT * np.array([10, 0, -10]))


@pytest.mark.parametrize("shape", [(5, 10), (6,), (10, 6, 1)])
def test_wrong_shapes_are_refused(shape):
    with pytest.raises(AlohamoraDataError, match="6xN"):
        convert.accel_to_mps2(np.zeros(shape), IMU_PARAMS)


def test_bad_params_and_short_rest_are_refused():
    with pytest.raises(AlohamoraDataError, match="2x3"):
        convert.accel_to_mps2(raw(), np.zeros((3, 2)))
    with pytest.raises(AlohamoraDataError, match="200 samples"):
        convert.gyro_to_rads(raw(n=50))
