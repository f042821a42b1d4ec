"""The ungraded exercises' self-checks: a right answer passes, each usual mistake is named, no hint gives code."""
import numpy as np
import pytest

from alohamora_lib import allan, selfchecks
from alohamora_lib.selfchecks import MISTAKES, Mismatch, check_mahony_step, check_tau

DT = 0.01


def right_step(R, b, w, a, dt, kp, ki):
    """A student's correct Mahony step, written from the lesson's four lines (not the library's code)."""
    from scipy.spatial.transform import Rotation
    pred = R * Rotation.from_rotvec((w - b) * dt)
    e = np.cross(a / np.linalg.norm(a), pred.inv().apply([0.0, 0.0, 1.0]))
    return pred * Rotation.from_rotvec(kp * e * dt), b - ki * e * dt


def test_a_right_mahony_step_passes_and_matches_the_library(capsys):
    check_mahony_step(right_step)
    assert "passed 3 cases" in capsys.readouterr().out


@pytest.mark.parametrize("mistake", sorted(MISTAKES))
def test_each_mistake_in_the_mahony_step_is_named(mistake):
    with pytest.raises(Mismatch) as err:
        check_mahony_step(lambda *args: selfchecks._step(*args, mistake=mistake))
    assert MISTAKES[mistake] in str(err.value)


def test_every_mistake_changes_the_result_in_every_case_and_no_two_look_alike():
    for args in selfchecks.CASES.values():
        results = [selfchecks._step(*args, mistake=m) for m in [None, *MISTAKES]]
        for i, (Ri, bi) in enumerate(results):
            for Rj, bj in results[i + 1:]:
                assert selfchecks._angle(Ri, Rj) > 1e-5 or np.abs(bi - bj).max() > 1e-8


def test_a_step_of_the_wrong_shape_or_not_written_is_said(capsys):
    def unwritten(*args):
        raise NotImplementedError
    check_mahony_step(unwritten)
    assert "not attempted" in capsys.readouterr().out
    with pytest.raises(Mismatch, match="return two things"):
        check_mahony_step(lambda *args: right_step(*args)[0])
    with pytest.raises(Mismatch, match="one scipy Rotation"):
        check_mahony_step(lambda *args: (right_step(*args)[0].as_quat(), right_step(*args)[1]))


def test_no_hint_holds_code():
    for text in MISTAKES.values():
        for code in ("from_rotvec", "np.", "cross(", "inv()", "apply(", "=", "*"):
            assert code not in text, (code, text)


@pytest.fixture(scope="module")
def mystery():
    _, gyro, accel = selfchecks.mystery_rest()
    return gyro, accel, allan.tau_from_rest(gyro, accel, DT)


def test_the_mystery_imus_tau_passes_and_its_usual_mistakes_are_named(mystery, capsys):
    gyro, accel, tau = mystery
    check_tau(tau, gyro, accel, DT)
    assert "passed" in capsys.readouterr().out
    check_tau(None, gyro, accel, DT)
    assert "not attempted" in capsys.readouterr().out
    n_g, n_a = selfchecks.MYSTERY_IMU["gyro_noise"], selfchecks.MYSTERY_IMU["accel_noise"]
    for wrong, words in ((n_a / n_g, "divided by g"), (n_a / n_g / 9.81 ** 2, "wrong side"),
                         (9.81 * n_g / n_a, "upside down"), (np.exp(-DT / tau), "per-sample weight alpha"),
                         (3 * tau, "read the two noise densities"), ("soon", "one number")):
        with pytest.raises(Mismatch, match=words):
            check_tau(wrong, gyro, accel, DT)
