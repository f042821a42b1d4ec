"""The graded exercises' self-checks: the library's versions pass, the usual mistakes fail with their hint."""
import inspect
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import GRAVITY, checks
from alohamora_lib.assignments.course import LESSONS
from alohamora_lib.checks import HINTS, REFERENCES, CheckFailed, NotAttempted
from alohamora_lib.constants import ADC_FULL_SCALE, COURSE_DT
from alohamora_lib.convert import DEFAULT_BIAS_SAMPLES
from paths import DEFAULT_DATA, REPO

K = 3300 / 1023 * np.pi / 180 * 0.3


@pytest.fixture(autouse=True)
def default_data(monkeypatch):
    monkeypatch.setenv("ALOHAMORA_DATA", str(DEFAULT_DATA))


CHECKS = {
    "accel_to_mps2": (checks.check_accel_to_mps2, ["accel_to_mps2"]),
    "gyro_to_rads": (checks.check_gyro_to_rads, ["gyro_to_rads"]),
    "overlap_mask": (checks.check_overlap_mask, ["overlap_mask"]),
    "slerp": (checks.check_slerp, ["slerp"]),
    "gyro_step": (checks.check_gyro_step, ["gyro_step"]),
    "integrate": (checks.check_integrate, ["integrate"]),
    "roll_pitch": (checks.check_roll_pitch, ["roll_pitch"]),
    "gravity_in_body": (checks.check_gravity_in_body, ["gravity_in_body"]),
    "complementary_step": (checks.check_complementary_step, ["complementary_step"]),
    "alpha_tau": (checks.check_alpha_tau, ["alpha_from_tau", "tau_from_alpha"]),
}


def published_solutions() -> dict:
    """The lessons' published solutions (their source notebooks' solution cells) by function name: each written
    from its formula with NumPy and scipy and the course's constants, none calling the library, so that the checks,
    which compare with the library, are held to an answer they do not share."""
    namespace = {"np": np, "Rotation": Rotation, "GRAVITY": GRAVITY, "ADC_FULL_SCALE": ADC_FULL_SCALE,
                 "DEFAULT_BIAS_SAMPLES": DEFAULT_BIAS_SAMPLES, "COURSE_DT": COURSE_DT}
    given = set(namespace)
    for lesson in LESSONS:
        cells = json.loads((REPO / "notebooks" / f"{lesson}.ipynb").read_text(encoding="utf-8"))["cells"]
        for cell in cells:
            meta = cell["metadata"].get("nbgrader", {})
            if meta.get("solution") and not meta.get("grade"):
                exec(compile("".join(cell["source"]), f"{lesson} {meta['grade_id']}", "exec"), namespace)
    return {name: f for name, f in namespace.items() if name not in given and callable(f)}


SOLUTIONS = published_solutions()


#: Exercises without a library version to compare with bit for bit: lesson 09's tau is judged within 30 % of the
#: rest's answer (``checks.lesson09``), not against one number.
NO_REFERENCE = {"choose_tau"}


def test_the_published_solutions_are_every_exercise_and_call_no_library_code():
    assert set(SOLUTIONS) == set(REFERENCES) | NO_REFERENCE
    used = {name for f in SOLUTIONS.values() for name in inspect.getclosurevars(f).globals}
    assert used <= {"np", "Rotation", "GRAVITY", "ADC_FULL_SCALE", *SOLUTIONS}, used


@pytest.mark.parametrize("exercise", sorted(CHECKS))
def test_the_published_solution_passes_every_case_in_one_line(exercise, capsys):
    """The hidden tests' cases (the visible ones, random ones, every data set): a superset of the visible check's."""
    check, names = CHECKS[exercise]
    check(*[SOLUTIONS[n] for n in names], thorough=True)
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 1 and "passed" in out[0], out


def rows(vals, order):
    return np.asarray(vals)[order].T.astype(float)


MISTAKES = {
    "handout accel formula": (checks.check_accel_to_mps2, lambda v, p: (rows(v, [0, 1, 2]) + p[1]) / p[0], "handout"),
    "accel in g": (checks.check_accel_to_mps2, lambda v, p: rows(v, [0, 1, 2]) * p[0] + p[1], "in_g"),
    "gyro in degrees": (checks.check_gyro_to_rads, lambda v, n=200: np.degrees(
        K * (rows(v, [4, 5, 3]) - rows(v, [4, 5, 3])[:n].mean(axis=0))), "degrees"),
    "gyro rows as stored": (checks.check_gyro_to_rads, lambda v, n=200: K * (
        rows(v, [3, 4, 5]) - rows(v, [3, 4, 5])[:n].mean(axis=0)), "gyro_rows"),
    "bias over the whole set": (checks.check_gyro_to_rads, lambda v, n=200: K * (
        rows(v, [4, 5, 3]) - rows(v, [4, 5, 3]).mean(axis=0)), "bias_motion"),
    "bias after the rest": (checks.check_gyro_to_rads, lambda v, n=200: K * (
        rows(v, [4, 5, 3]) - rows(v, [4, 5, 3])[n:2 * n].mean(axis=0)), "bias_motion"),
    "overlap with strict ends": (checks.check_overlap_mask, lambda a, b: (a > b[0]) & (a < b[-1]), "strict"),
    "overlap as indices": (checks.check_overlap_mask, lambda a, b: np.flatnonzero((a >= b[0]) & (a <= b[-1])),
                           "not_mask"),
    "slerp increment on the wrong side": (checks.check_slerp, lambda R, ts, t: _slerp_world(R, ts, t), "slerp_frame"),
    "gyro step on the left": (checks.check_gyro_step, lambda q, a, b, dt: (
        Rotation.from_rotvec(0.5 * (a + b) * dt) * Rotation.from_quat(q)).as_quat(), "left_right"),
    "gyro step scalar first": (checks.check_gyro_step, lambda q, a, b, dt: np.roll(
        checks.reference_gyro_step(q, a, b, dt), 1), "scalar_first"),
    "gyro step without the mean rate": (checks.check_gyro_step, lambda q, a, b, dt: (
        Rotation.from_quat(q) * Rotation.from_rotvec(b * dt)).as_quat(), "trapezoid"),
    "roll with atan": (checks.check_roll_pitch, lambda a: np.column_stack(
        [np.arctan(a[:, 1] / a[:, 2]), np.arctan2(-a[:, 0], np.hypot(a[:, 1], a[:, 2]))]), "atan"),
    "tilt in degrees": (checks.check_roll_pitch, lambda a: np.degrees(checks.reference_roll_pitch(a)), "tilt_degrees"),
    "alpha the wrong way round": (checks.check_complementary_step, lambda h, s, a, al: (
        (1 - al) * s.inv().apply(h) + al * a / np.linalg.norm(a)), "alpha_swap"),
    "filter step turning the wrong way": (checks.check_complementary_step, lambda h, s, a, al: (
        al * s.apply(h) + (1 - al) * a / np.linalg.norm(a)), "step_forward"),
    "gyro without pi/180": (checks.check_gyro_to_rads, lambda v, n=200: np.degrees(K) * (
        rows(v, [4, 5, 3]) - rows(v, [4, 5, 3])[:n].mean(axis=0)), "degrees"),
    "gyro with pi/180 twice": (checks.check_gyro_to_rads, lambda v, n=200: np.radians(K) * (
        rows(v, [4, 5, 3]) - rows(v, [4, 5, 3])[:n].mean(axis=0)), "radians_twice"),
    "filter step divided by g": (checks.check_complementary_step, lambda h, s, a, al: (
        al * s.inv().apply(h) + (1 - al) * a / 9.81), "by_g"),
    "filter step normalised": (checks.check_complementary_step, lambda h, s, a, al: (
        lambda r: r / np.linalg.norm(r))(checks.reference_complementary_step(h, s, a, al)), "normalised_h"),
    "roll with atan2's arguments swapped": (checks.check_roll_pitch, lambda a: np.column_stack(
        [np.arctan2(a[:, 2], a[:, 1]), checks.reference_roll_pitch(a)[:, 1]]), "atan2_order"),
    "pitch with the wrong sign": (checks.check_roll_pitch, lambda a: checks.reference_roll_pitch(a) * [1, -1],
                                  "pitch_sign"),
    "gyro step reading q scalar first": (checks.check_gyro_step, lambda q, a, b, dt: (
        Rotation.from_quat(np.roll(q, -1)) * Rotation.from_rotvec(0.5 * (a + b) * dt)).as_quat(), "input_w_first"),
    "integrate with one fixed dt": (checks.check_integrate, lambda t, g, s: _integrate(t, g, s, fixed_dt=True),
                                    "fixed_dt"),
    "integrate one sample late": (checks.check_integrate, lambda t, g, s: _integrate(t, g, s, late=True), "one_late"),
    "integrate with one rotation too many": (checks.check_integrate, lambda t, g, s: _integrate(t, g, s, extra=True),
                                             "one_late"),
}


def _integrate(t, gyro, start, fixed_dt=False, late=False, extra=False):
    out = [start.as_quat()] * (2 if late or extra else 1)
    for k in range(1, len(t) - (1 if late else 0)):
        dt = t[1] - t[0] if fixed_dt else t[k] - t[k - 1]
        out.append(checks.reference_gyro_step(out[-1], gyro[k - 1], gyro[k], dt))
    return Rotation.from_quat(out)


def test_a_right_integrate_on_a_wrong_gyro_step_is_sent_to_fix_gyro_step_first():
    code = """
def gyro_step(q, w_prev, w, dt):  # the increment on the wrong side
    return (Rotation.from_rotvec(0.5 * (w_prev + w) * dt) * Rotation.from_quat(q)).as_quat()

def integrate(t, gyro, start):
    out = [start.as_quat()]
    for k in range(1, len(t)):
        out.append(gyro_step(out[-1], gyro[k - 1], gyro[k], t[k] - t[k - 1]))
    return Rotation.from_quat(out)
"""
    namespace = {"np": np, "Rotation": Rotation}
    exec(compile(code, "lesson-03", "exec"), namespace)
    with pytest.raises(CheckFailed) as err:
        checks.check_integrate(namespace["integrate"])
    assert "your gyro_step, which this function calls, fails its own check" in str(err.value)
    assert "fix gyro_step first" in str(err.value)


def test_a_failure_shows_the_whole_quaternion_and_only_its_message_in_a_notebook():
    with pytest.raises(CheckFailed) as err:
        checks.check_gyro_step(lambda q, a, b, dt: np.roll(checks.reference_gyro_step(q, a, b, dt), 1))
    got = next(line for line in str(err.value).splitlines() if "got:" in line)
    assert got.split("]")[0].count(",") == 3 and "..." not in got and "shape (4,)" in got, got
    shown = err.value._render_traceback_()  # IPython shows these lines instead of a traceback
    assert shown[0].endswith(str(err.value).splitlines()[0]) and "CheckFailed" in shown[0]
    assert len(shown) == len(str(err.value).splitlines()) and not any("File" in line for line in shown)


@pytest.mark.parametrize("func, says", [
    (lambda v, n=200: K / 1000 * (rows(v, [4, 5, 3]) - rows(v, [4, 5, 3])[:n].mean(axis=0)),
     "every value is 0.001 times the expected one"),  # 3.3 V where 3300 mV is meant
    (lambda v, n=200: -K * (rows(v, [4, 5, 3]) - rows(v, [4, 5, 3])[:n].mean(axis=0)),
     "every value is -1 times the expected one"),
    (lambda v, n=200: K * 1023 / 1024 * (rows(v, [4, 5, 3]) - np.median(rows(v, [4, 5, 3])[:n], axis=0)),
     "close, but not within the tolerance"),
])
def test_an_unlisted_mistake_still_gets_told_its_size(func, says):
    with pytest.raises(CheckFailed) as err:
        checks.check_gyro_to_rads(func)
    assert says in str(err.value), str(err.value)


def _swapped_roll(roll, pitch):
    return np.column_stack([-np.sin(pitch), np.cos(roll) * np.cos(pitch), np.sin(roll) * np.cos(pitch)])


def _alpha_tau(alpha_from_tau=None, tau_from_alpha=None):
    return lambda: checks.check_alpha_tau(alpha_from_tau or REFERENCES["alpha_from_tau"],
                                          tau_from_alpha or REFERENCES["tau_from_alpha"])


FACTOR = "one constant factor is off"


@pytest.mark.parametrize("run, says, not_says", [
    (lambda: checks.check_gravity_in_body(_swapped_roll), HINTS["roll_sin_cos"], ["every value is 0 times", FACTOR]),
    (lambda: checks.check_gravity_in_body(lambda r, p: 9.81 * checks.reference_gravity_in_body(r, p)),
     HINTS["unit_vector_g"], ["the result is in g", "multiply raw * s + b by 9.81"]),
    (lambda: checks.check_gravity_in_body(lambda r, p: checks.reference_gravity_in_body(np.radians(r), np.radians(p))),
     HINTS["inputs_radians_twice"], ["57.3 (180/pi) times too large"]),
    (lambda: checks.check_gravity_in_body(lambda r, p: -checks.reference_gravity_in_body(r, p)),
     "every value is -1 times the expected one: one constant factor is off (-1: a sign); gravity_in_body returns "
     "world up in the body frame, a unit vector (no unit)", ["1000: mV and V", "9.81: g and m/s²"]),
    (lambda: checks.check_roll_pitch(lambda a: checks.reference_roll_pitch(a).T),
     "the array is transposed: return one row per sample, shape (N, 2)", ["(N, 3)"]),
    (lambda: checks.check_complementary_step(lambda h, s, a, al: al * s.inv().apply(h)),
     HINTS["no_accel_term"], [FACTOR, "0.96 times"]),
    (_alpha_tau(tau_from_alpha=lambda alpha, dt=0.01: -dt * np.log(alpha)), HINTS["tau_inverted"], [FACTOR]),
    (_alpha_tau(alpha_from_tau=lambda tau, dt=0.01: 1 - dt / tau), HINTS["alpha_approx"], ["1023 steps, not 1024"]),
    (_alpha_tau(alpha_from_tau=lambda tau, dt=0.01: tau / (tau + dt)), HINTS["alpha_approx"], [FACTOR]),
    (_alpha_tau(tau_from_alpha=lambda alpha, dt=0.01: alpha * dt / (1 - alpha)), HINTS["tau_approx"], [FACTOR]),
    (_alpha_tau(tau_from_alpha=lambda alpha, dt=0.01: dt / (1 - alpha)), HINTS["tau_approx"], [FACTOR, "1.042"]),
    (_alpha_tau(tau_from_alpha=lambda alpha, dt=0.01: dt / np.log(alpha)), HINTS["tau_sign"], [FACTOR]),
    (_alpha_tau(alpha_from_tau=lambda tau, dt=0.01: np.exp(dt / tau)), HINTS["tau_sign"], [FACTOR]),
    (_alpha_tau(tau_from_alpha=lambda alpha, dt=0.01: -dt / np.log10(alpha)), HINTS["tau_log10"], [FACTOR]),
    (_alpha_tau(alpha_from_tau=lambda tau, dt=0.01: np.exp(-0.01 / tau)),
     "fails at dt = 0.005 s, right only at dt = 0.01 s: does your function use dt?", [FACTOR, "0.98 times"]),
    (_alpha_tau(tau_from_alpha=lambda alpha, dt=0.01: -0.01 / np.log(alpha)),
     "fails at dt = 0.005 s, right only at dt = 0.01 s: does your function use dt?", [FACTOR, "2 times"]),
], ids=["gravity sin and cos of roll swapped", "gravity in m/s²", "gravity's radians converted again",
        "gravity upside down: a factor, in the exercise's unit",
        "roll and pitch transposed", "blend without the accelerometer", "tau inverted", "alpha's approximation",
        "alpha's other approximation", "tau's approximation", "tau's other approximation", "tau's sign",
        "alpha's sign", "tau with log10", "alpha at a fixed dt",
        "tau at a fixed dt"])
def test_a_lesson_04_or_05_mistake_gets_its_own_words_not_a_wrong_factor(run, says, not_says):
    with pytest.raises(CheckFailed) as err:
        run()
    text = str(err.value)
    assert says in text and not any(old in text for old in not_says), text


@pytest.mark.parametrize("got, expected, factor", [
    ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], None),          # 0 times: no factor explains a swap
    ([0.1, 0.0, 0.96], [0.0, 0.0, 1.0], None),         # one entry scaled, another off
    ([2.0, 4.0], [1.0, 2.0], 2.0),
    ([1.0, 0.0], [0.0, 0.0], None),                    # infinite
    (1.042, 1.0, None),                                # a single number: only a unit's factor is named
    (9.81, 1.0, 9.81),
    ([-0.5, 0.2], [0.5, -0.2], -1.0),
])
def test_a_constant_factor_is_named_only_when_it_explains_every_entry(got, expected, factor):
    found = checks.constant_factor(np.array(got), np.array(expected))
    assert found == pytest.approx(factor) if factor is not None else found is None


def test_the_fallback_says_when_a_function_was_not_checked_yet(capsys):
    def roll_pitch(accel):  # pitch's sign wrong, and its check cell never run
        return checks.reference_roll_pitch(accel) * [1, -1]

    checks.yours_or_library(roll_pitch)
    out = capsys.readouterr().out
    assert "roll_pitch has not been checked yet (its check cell was not run) and fails its check, run here" in out, out
    assert HINTS["pitch_sign"] in out and "did not pass its check (above)" not in out, out


def _slerp_world(R, ts, t):
    i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2)
    s = (t - ts[i]) / (ts[i + 1] - ts[i])
    return R[i] * Rotation.from_rotvec(s[:, None] * (R[i + 1] * R[i].inv()).as_rotvec())


@pytest.mark.parametrize("mistake", sorted(MISTAKES))
def test_a_usual_mistake_fails_with_its_hint(mistake):
    check, func, hint = MISTAKES[mistake]
    with pytest.raises(CheckFailed) as err:
        check(func)
    text = str(err.value)
    assert "expected:" in text and "got:" in text and "case '" in text, text
    assert HINTS[hint] in text, text


def test_alpha_the_wrong_way_round_in_alpha_from_tau():
    with pytest.raises(CheckFailed, match=r"wrong way round.*alpha = exp\(-dt / tau\)"):
        checks.check_alpha_tau(lambda tau, dt=0.01: 1 - np.exp(-dt / tau), REFERENCES["tau_from_alpha"])
    with pytest.raises(CheckFailed, match=r"wrong way round.*tau = -dt / ln\(alpha\)"):
        checks.check_alpha_tau(REFERENCES["alpha_from_tau"], lambda alpha, dt=0.01: -dt / np.log(1 - alpha))


def test_a_stub_is_not_attempted_and_the_fallback_says_so_once(capsys):
    def accel_to_mps2(vals, params):
        raise NotImplementedError()

    with pytest.raises(NotAttempted, match="not attempted"):
        checks.check_accel_to_mps2(accel_to_mps2)
    fallback = checks.yours_or_library(accel_to_mps2)
    vals, params = np.full((6, 4), 500), checks.PARAMS
    assert np.allclose(fallback(vals, params), REFERENCES["accel_to_mps2"](vals, params))
    fallback(vals, params)
    assert capsys.readouterr().out.count("accel_to_mps2 is not written yet") == 1
    with pytest.raises(NotAttempted):  # the check tests the student's own function, not the fallback
        checks.check_accel_to_mps2(fallback)


def test_after_a_failed_check_the_rest_of_the_lesson_runs_on_the_library_and_says_so(capsys):
    def accel_to_mps2(vals, params):   # the handout's formula: fails its check
        scale, bias = params
        return (vals[[0, 1, 2]].T + bias) / scale

    with pytest.raises(CheckFailed):
        checks.check_accel_to_mps2(accel_to_mps2)   # the check cell, run and failed
    fallback = checks.yours_or_library(accel_to_mps2)
    vals, params = np.full((6, 4), 500), checks.PARAMS
    assert np.allclose(fallback(vals, params), REFERENCES["accel_to_mps2"](vals, params))
    assert "did not pass its check (above), so the rest of the lesson uses the library's version" in \
        capsys.readouterr().out
    with pytest.raises(CheckFailed, match="handout"):  # the graded check still tests the student's own function
        checks.check_accel_to_mps2(fallback)
    def gyro_to_rads(vals, n_rest=200):   # right: kept
        return REFERENCES["gyro_to_rads"](vals, n_rest)

    right = checks.yours_or_library(gyro_to_rads)
    assert inspect.unwrap(right) is gyro_to_rads and capsys.readouterr().out == ""


def test_a_crashing_function_is_reported_in_one_message():
    with pytest.raises(CheckFailed, match=r"raised ZeroDivisionError"):
        checks.check_overlap_mask(lambda a, b: 1 / 0)


def test_a_filter_loop_reaches_the_grader_as_one_call_per_set_with_the_same_verdicts():
    """The grader's stand-in for a student's step (a proxy with ``iterate``) gets each set's whole loop in one call,
    not one call per sample (each call crosses into the sandbox): the same passes and the same failures."""
    calls = {"step": 0, "loop": 0}

    def stand_in(step):
        def call(h, turn, accel, alpha):
            calls["step"] += 1
            return step(h, turn, accel, alpha)

        def iterate(first, steps):
            calls["loop"] += 1
            out = []
            for args in steps:
                first = np.asarray(step(first, *args), dtype=float)
                out.append(first)
            return out
        call.iterate = iterate
        return call

    checks.check_complementary_step(stand_in(REFERENCES["complementary_step"]))
    sets = calls["loop"]
    assert sets >= 1 and calls["step"] == 5, calls  # the five one-step cases; every loop in one call
    def renormalising(h, s, a, al):  # right for the unit h of the one-step cases, not for the loop's h
        return REFERENCES["complementary_step"](h / np.linalg.norm(h), s, a, al)
    for func in (renormalising, stand_in(renormalising)):
        with pytest.raises(CheckFailed, match="carry h from step to step unchanged"):
            checks.check_complementary_step(func)


def test_the_fallback_gives_no_sign_of_grading(capsys, monkeypatch):
    """yours_or_library says the same whatever the environment: a graded kernel cannot tell it is graded."""
    def accel_to_mps2(vals, params):   # the handout's formula, its check never run in this kernel
        scale, bias = params
        return (vals[[0, 1, 2]].T + bias) / scale

    checks.yours_or_library(accel_to_mps2)
    at_home = capsys.readouterr().out
    monkeypatch.setenv("ALOHAMORA_GRADING", "1")  # what the grader's sandbox used to set
    checks.yours_or_library(accel_to_mps2)
    assert capsys.readouterr().out == at_home and "has not been checked yet" in at_home
    source = "".join(p.read_text() for p in Path(checks.__file__).parent.glob("*.py"))
    assert "yours_or_library" in source and "GRADING" not in source and "os.environ" not in source
