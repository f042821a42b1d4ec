"""Lesson 09's graded checks: a right Mahony step and a right tau pass (float32 too), each usual mistake is named,
no two mistakes look alike, no hint holds the solution's code (the Mahony step's hidden cases per seed and its probes:
tests/test_checks_cases.py), tau's hidden rests come from the grader's seed."""
import contextlib

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import checks, selfchecks
from alohamora_lib.checks import lesson09 as checks_lesson09, references
from alohamora_lib.checks import CheckFailed, NotAttempted
from alohamora_lib.checks.lesson09 import MAHONY_CASES, MAHONY_HINTS, check_choose_tau, check_mahony_step
from test_hints import _solution_fragments, _squeezed

DT = 0.01


def right_step(R, b, w, a, dt, kp, ki, dtype=float):
    """A student's correct Mahony step, written from the lesson's four lines (not the library's code)."""
    w, b, a = (np.asarray(x, dtype) for x in (w, b, a))
    pred = R * Rotation.from_rotvec((w - b) * dtype(dt))
    e = np.cross(a / np.linalg.norm(a), pred.inv().apply([0.0, 0.0, 1.0]).astype(dtype))
    return pred * Rotation.from_rotvec(dtype(kp) * e * dtype(dt)), b - dtype(ki) * e * dtype(dt)


def _failure(run) -> str:
    with pytest.raises(CheckFailed) as err:
        run()
    return str(err.value)


@pytest.mark.parametrize("thorough", [False, True], ids=["visible", "hidden"])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_a_right_mahony_step_passes_in_float64_and_float32(thorough, dtype, capsys):
    check_mahony_step(lambda *args: right_step(*args, dtype=dtype), thorough=thorough)
    assert "cases passed" in capsys.readouterr().out


@pytest.mark.parametrize("mistake", sorted(MAHONY_HINTS))
def test_each_mistake_in_the_mahony_step_is_named(mistake):
    text = _failure(lambda: check_mahony_step(
        lambda *args: checks_lesson09.mahony_variant(*args, mistake=mistake), thorough=True))
    assert MAHONY_HINTS[mistake] in text, text


def test_every_mistake_changes_the_result_in_every_case_and_no_two_look_alike():
    tol_deg, tol_bias = checks_lesson09.MAHONY_TOLERANCE
    for args in MAHONY_CASES.values():
        results = [checks_lesson09.mahony_variant(*args, mistake=m) for m in [None, *MAHONY_HINTS]]
        for i, (Ri, bi) in enumerate(results):
            for Rj, bj in results[i + 1:]:
                assert references.angle_between(Ri, Rj) > 10 * tol_deg or np.abs(bi - bj).max() > 10 * tol_bias


def test_a_step_of_the_wrong_shape_or_not_written_is_said():
    def unwritten(*args):
        raise NotImplementedError
    with pytest.raises(NotAttempted):
        check_mahony_step(unwritten)
    assert "return two things" in _failure(lambda: check_mahony_step(lambda *args: right_step(*args)[0]))
    assert "one scipy Rotation" in _failure(lambda: check_mahony_step(
        lambda *args: (right_step(*args)[0].as_quat(), right_step(*args)[1])))
    assert "(3,) array" in _failure(lambda: check_mahony_step(lambda *args: (right_step(*args)[0], [0.0, 0.0])))


def test_the_library_step_is_the_lessons_four_lines():
    for args in MAHONY_CASES.values():
        R_ref, b_ref = references.reference_mahony_step(*args)
        R, b = right_step(*args)
        assert references.angle_between(R, R_ref) < 1e-9 and np.allclose(b, b_ref, atol=1e-12)


def test_the_grader_finds_the_mahony_step_in_the_checks_tables():
    assert checks.REFERENCES["mahony_step"] is references.reference_mahony_step
    assert checks.CHECKS["mahony_step"] is check_mahony_step and checks.check_mahony_step is check_mahony_step
    probes = checks.probe_cases("mahony_step", 3)
    for args in probes:
        R, b = checks.REFERENCES["mahony_step"](*args)
        assert R.single and b.shape == (3,) and np.all(np.isfinite(b))


def test_no_mahony_hint_holds_the_solutions_code():
    fragments = _solution_fragments()
    assert "Rotation.from_rotvec(kp*e*dt)" in fragments            # lesson 09's solution is among them
    for key, text in MAHONY_HINTS.items():
        assert not [f for f in fragments if f in _squeezed(text)], key
        for code in ("from_rotvec", "np.", "cross(", "inv()", "apply(", "=", "*"):
            assert code not in text, (key, code)


# --- tau from a rest recording -----------------------------------------------------------------------------------

def test_a_right_tau_passes_and_a_wrong_one_is_named(capsys):
    check_choose_tau(lambda gyro, accel, dt: selfchecks.allan.tau_from_rest(gyro, accel, dt), thorough=True)
    assert "all 5 cases passed" in capsys.readouterr().out
    with pytest.raises(NotAttempted):
        check_choose_tau(lambda gyro, accel, dt: None)
    alpha = _failure(lambda: check_choose_tau(
        lambda gyro, accel, dt: float(np.exp(-dt / selfchecks.allan.tau_from_rest(gyro, accel, dt)))))
    assert "per-sample weight alpha" in alpha and "mystery IMU" in alpha, alpha
    fixed = _failure(lambda: check_choose_tau(lambda gyro, accel, dt: 0.38))  # the mystery IMU's tau, for every IMU
    assert "a calibrated modern IMU" in fixed and "too short" in fixed, fixed


def test_the_hidden_rests_differ_per_seed_and_the_public_ones_are_fixed():
    def random_rests(seed):
        rests = []

        def recorder(gyro, accel, dt):
            rests.append(gyro[:5].copy())
            return selfchecks.allan.tau_from_rest(gyro, accel, dt)
        with checks.hidden_cases(seed) if seed is not None else contextlib.nullcontext():
            check_choose_tau(recorder, thorough=True)
        return rests[3:]
    public, first, again, second = (random_rests(s) for s in (None, 11, 11, 12))
    assert len(first) == 2 and all(np.array_equal(x, y) for x, y in zip(first, again, strict=True))
    assert not any(np.array_equal(x, y) for x, y in zip(first, second, strict=True))
    assert not any(np.array_equal(x, y) for x, y in zip(public, first, strict=True))
