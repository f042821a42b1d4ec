"""The ungraded exercises' self-checks: a right answer passes, each usual mistake is named, no hint gives code
(lesson 09's graded Mahony step: tests/test_checks_lesson09.py)."""
import numpy as np
import pytest

from alohamora_lib import allan, selfchecks
from alohamora_lib.selfchecks import Mismatch, check_tau

DT = 0.01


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


# --- lessons 01, 02, 05 ---------------------------------------------------------------------------

def test_the_datasheet_factor_passes_and_each_slip_is_named(capsys):
    right = 3300 / 4095 / 2.5 * np.pi / 180            # mV per count / mV per deg/s, in rad/s
    selfchecks.check_gyro_factor(right)
    selfchecks.check_gyro_factor(3300 / 4096 / 2.5 * np.pi / 180)
    assert capsys.readouterr().out.count("passed") == 2
    for wrong, words in ((np.degrees(right), "deg/s per count"), (right / 1000, "volts and millivolts"),
                         (3300 / 1023 / 2.5 * np.pi / 180, "12 bits"), (1 / right, "upside down"),
                         (3300 / 4095 * 2.5 * np.pi / 180, "must divide"), (3300 / 4095 * 0.3 * np.pi / 180, "0.3"),
                         (0.1, "too large: go through the chain")):
        with pytest.raises(Mismatch, match=words) as err:
            selfchecks.check_gyro_factor(wrong)
        assert f"{right:.4g}" not in str(err.value)      # the answer is never printed


def _student_offset(p, ds, midpoint=True, dropouts=True):
    """A student's offset: |gyro| against |Vicon's body rate| shifted by 1 ms steps, gaps (and dropouts) left out."""
    from alohamora_lib import dropout_mask, gyro_dropouts
    t = p.t
    rate = np.linalg.norm((p.truth[:-1].inv() * p.truth[1:]).as_rotvec(), axis=1) / np.diff(t)
    t_rate = 0.5 * (t[:-1] + t[1:]) if midpoint else t[:-1]
    good = ~p.in_gap & ~(dropout_mask(p, gyro_dropouts(ds.vals, ds.imu_ts)) if dropouts else False)
    grid = np.arange(t[0] + 0.2, t[-1] - 0.2, 0.001)
    gyro = np.interp(grid, t, np.linalg.norm(p.gyro, axis=1))
    lags = np.arange(-0.1, 0.1005, 0.001)
    score = []
    for lag in lags:
        ok = (np.interp(grid, t, good * 1.0) == 1) & (np.interp(grid + lag, t, good * 1.0) == 1)
        score.append(np.corrcoef(gyro[ok], np.interp(grid + lag, t_rate, rate)[ok])[0, 1])
    return float(lags[np.argmax(score)])


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore")
def test_a_students_clock_offset_passes_and_its_slips_are_named(capsys):
    from alohamora_lib import load_dataset, prepare
    from paths import DEFAULT_DATA
    ds = load_dataset(1, DEFAULT_DATA)                  # the default data's set 1: a dropout, an offset of 16 ms
    p = prepare(ds)
    want = selfchecks.library_clock_offset(ds)
    selfchecks.check_clock_offset(_student_offset(p, ds), ds)
    assert "passed" in capsys.readouterr().out
    slips = ((_student_offset(p, ds, midpoint=False), "half a sample"), (-want, "sign is reversed"),
             (1000 * want, "in milliseconds"), (0.0, "timestamps alone"),
             (_student_offset(p, ds, dropouts=False), "dropouts"))
    for wrong, words in slips:
        with pytest.raises(Mismatch, match=words) as err:
            selfchecks.check_clock_offset(wrong, ds)
        if abs(abs(wrong) - abs(want)) > 1e-3:         # the answer is never printed (only the student's own)
            assert f"{1e3 * want:.1f}" not in str(err.value) and f"{want:.3f}" not in str(err.value)


def test_a_tau_choice_in_the_flat_bottom_passes_and_others_say_which_side_they_fall():
    taus = np.geomspace(0.02, 5, 30)
    mean_curve = 1.5 + (np.log(taus / 0.25)) ** 2      # lowest at 0.25 s
    curves = {1: 1.5 + np.log(taus / 0.8) ** 2, 2: mean_curve}
    selfchecks.check_tau_choice(0.25, taus, mean_curve, curves)
    selfchecks.check_tau_choice(None, taus, mean_curve, curves)
    for wrong, words in ((0.8, "set 1's own best"), (0.96, "alpha"), (0.03, "too short"), (3.0, "too long"),
                         (20.0, "outside the sweep")):
        with pytest.raises(Mismatch, match=words):
            selfchecks.check_tau_choice(wrong, taus, mean_curve, curves)
