"""The checks' hints, third round: each usual mistake named in its own words, the course's conventions said
right, no hint that hands over the solution's code, and no result accepted that the next exercise cannot use."""
import ast
import functools
import inspect
import re
import textwrap

import nbformat
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import checks
from alohamora_lib.checks import HINTS, REFERENCES, RETURNS, CheckFailed
from alohamora_lib.rotations import euler_zyx, from_euler_zyx
from paths import DEFAULT_DATA, REPO

K = 3300 / 1023 * np.pi / 180 * 0.3
#: The hints of alpha_from_tau and tau_from_alpha, whose relation another change sets (their texts state it).
ALPHA_TAU = {k for k in HINTS if k.startswith("tau_") or k in ("alpha_swap_tau", "alpha_approx")}


@pytest.fixture(autouse=True)
def default_data(monkeypatch):
    monkeypatch.setenv("ALOHAMORA_DATA", str(DEFAULT_DATA))


def _failure(run) -> str:
    with pytest.raises(CheckFailed) as err:
        run()
    return str(err.value)


# --- the mistakes of issue 26, each with its own words ------------------------------------------------------------

def _euler_sum(q, w_prev, w, dt):  # lesson 03's naive method inside one step
    angles = euler_zyx(Rotation.from_quat(q)).ravel() + 0.5 * (np.asarray(w_prev) + np.asarray(w)) * dt
    return from_euler_zyx(*angles).as_quat().ravel()


def _rotvec_in_degrees(q, w_prev, w, dt):
    turn = Rotation.from_rotvec(0.5 * (w_prev + w) * dt, degrees=True)
    return (Rotation.from_quat(q) * turn).as_quat()


def _vicon_length_mask(imu_ts, vicon_ts):
    return (vicon_ts >= imu_ts[0]) & (vicon_ts <= imu_ts[-1])


def _uint16_bias(vals, n_rest=200):  # the bias kept in the counts' own unsigned type: raw - bias wraps below 0
    raw = vals[[4, 5, 3]].T
    bias = np.round(raw[:n_rest].mean(axis=0)).astype(raw.dtype)
    return K * (raw - bias)


def _slerp_without_the_end_clip(R, ts, t):
    i = np.searchsorted(ts, t, side="right") - 1
    s = (t - ts[i]) / (ts[i + 1] - ts[i])
    return R[i] * Rotation.from_rotvec(s[:, None] * (R[i].inv() * R[i + 1]).as_rotvec())


def _returns_a_rotation(q, w_prev, w, dt):
    return Rotation.from_quat(q) * Rotation.from_rotvec(0.5 * (w_prev + w) * dt)


def _float32_times(imu_ts, vicon_ts):
    imu, vicon = imu_ts.astype(np.float32), vicon_ts.astype(np.float32)
    return (imu >= vicon[0]) & (imu <= vicon[-1])


MISTAKES = {  # mistake: (check, function, the hint's key, words it must say, words it must not)
    "Euler-angle addition in gyro_step": (checks.check_gyro_step, _euler_sum, "euler_sum",
                                          "adds the body rates to the Euler angles", "wrong side"),
    "from_rotvec(..., degrees=True)": (checks.check_gyro_step, _rotvec_in_degrees, "rotvec_degrees",
                                       "57.3 (180/pi) times too small", "too large"),
    "a turn in degrees": (checks.check_gyro_step, lambda q, a, b, dt: (Rotation.from_quat(q) * Rotation.from_rotvec(
        np.degrees(0.5 * (a + b)) * dt)).as_quat(), "turn_degrees", "57.3 (180/pi) times too large", "too small"),
    "a mask of Vicon's length": (checks.check_overlap_mask, _vicon_length_mask, "vicon_length",
                                 "one entry per Vicon frame, shape (M,)", "not the indices"),
    "the uint16 wrap-around": (checks.check_gyro_to_rads, _uint16_bias, "uint16", "about 1106 rad/s", "1023 steps"),
    "slerp without the end clip": (checks.check_slerp, _slerp_without_the_end_clip, "slerp_end",
                                   "raised IndexError", "ts[i] <= t"),
    "gyro_step returning a Rotation": (checks.check_gyro_step, _returns_a_rotation, "gyro_step_rotation",
                                       "returned a scipy Rotation", "e.g. R.as_quat"),
    "timestamps in float32": (checks.check_overlap_mask, _float32_times, "float32_time", "128 s apart", "both ends"),
    "pitch with the wrong sign": (checks.check_roll_pitch, lambda a: REFERENCES["roll_pitch"](a) * [1, -1],
                                  "pitch_sign", "positive pitch is nose down", "nose up (positive"),
}


@pytest.mark.parametrize("mistake", sorted(MISTAKES))
def test_each_mistake_gets_words_that_name_it(mistake):
    check, func, key, says, not_says = MISTAKES[mistake]
    text = _failure(lambda: check(func, thorough=True))
    assert HINTS[key] in text and says in text and not_says not in text, text


def test_integrate_on_a_gyro_step_returning_a_rotation_is_sent_to_gyro_step_not_an_index_error():
    code = """
def gyro_step(q, w_prev, w, dt):  # returns the Rotation itself
    return Rotation.from_quat(q) * Rotation.from_rotvec(0.5 * (w_prev + w) * dt)

def integrate(t, gyro, start):
    q = [start.as_quat()]
    for k in range(1, len(t)):
        q.append(gyro_step(q[-1], gyro[k - 1], gyro[k], t[k] - t[k - 1]))
    return Rotation.from_quat(q)
"""
    namespace = {"np": np, "Rotation": Rotation}
    exec(compile(code, "lesson-03", "exec"), namespace)
    text = _failure(lambda: checks.check_integrate(namespace["integrate"]))
    assert "fix gyro_step first" in text and HINTS["gyro_step_rotation"].split(":")[0] in text, text


def test_the_pitch_of_each_case_matches_its_words():
    def wrong_only_when_pitched_up(roll, pitch):
        out = REFERENCES["gravity_in_body"](roll, pitch)
        return np.where((np.asarray(pitch) < -1.5)[:, None], -out, out)

    text = _failure(lambda: checks.check_gravity_in_body(wrong_only_when_pitched_up))
    assert "nose straight up" in text and "nose down" not in text.split("expected:")[0], text
    assert (from_euler_zyx(0.0, np.radians(-90), 0.0).apply([1, 0, 0]) @ [0, 0, 1]) > 0.99  # nose up indeed


def test_up_is_never_called_gravity():
    """Lesson 04's gravity_in_body and lesson 05's h point up (at rest): the words say 'up' for them."""
    texts = list(HINTS.values()) + list(RETURNS.values())
    for text in texts:
        assert not re.search(r"gravity('s)? direction|direction of gravity|gravity along", text), text
    assert "world up" in RETURNS["gravity_in_body"] and "up direction" in RETURNS["complementary_step"]
    assert "nose down" in HINTS["pitch_sign"] and "negative a_x" in HINTS["pitch_sign"]


# --- no hint hands over the solution ----------------------------------------------------------------------------------

def _squeezed(text: str) -> str:
    return re.sub(r"\s+", "", text)


def _solution_sources() -> list[str]:
    """The published solution cells of the graded lessons and the reference functions' source."""
    sources = [textwrap.dedent(inspect.getsource(f)) for f in REFERENCES.values()]
    for path in sorted((REPO / "notebooks").glob("0[1-59]-*.ipynb")):
        for cell in nbformat.read(path, as_version=4).cells:
            if cell.metadata.get("nbgrader", {}).get("grade_id", "").startswith("ex-"):
                sources.append(cell.source)
    return sources


def _solution_fragments() -> set[str]:
    """Every expression of the solutions of ten characters or more (calls, arithmetic, indexing, comparisons),
    without spaces: a hint containing one of them prints part of a solution line."""
    fragments = set()
    for source in _solution_sources():
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, (ast.Call, ast.BinOp, ast.Subscript, ast.Compare, ast.BoolOp)):
                text = _squeezed(ast.unparse(node))
                if len(text) >= 10:
                    fragments.add(text)
    return fragments


#: Formulas the prompts used to give and now leave to the student (in the words the hints used).
FORMULAS = ["raw * s + b", "(w_prev + w)", "arctan2(ay", "arctan2(a_y", "arctan2(-ax", "sin φ cos θ", "cos φ cos θ",
            "exp(s * log", "exp(w dt)", "t[k] - t[k-1]", "[4, 5, 3]", "step⁻¹ h", "(1 - alpha) * accel"]


def _hint_texts() -> dict[str, str]:
    """Every hint a check can give: the table, the returns, and what the checks say of each mistake above."""
    texts = {f"HINTS[{k!r}]": v for k, v in HINTS.items() if k not in ALPHA_TAU}
    texts.update({f"RETURNS[{k!r}]": v for k, v in RETURNS.items()})
    for mistake, (check, func, *_) in MISTAKES.items():
        texts[mistake] = _failure(functools.partial(check, func)).split("  hint: ", 1)[-1]
    return texts


def test_the_fragments_are_found_where_they_are():
    fragments = _solution_fragments()
    assert {"step.inv().apply(h)", "np.arctan2(ay,az)", "Rotation.from_quat(q)"} <= fragments
    assert len(fragments) > 50


def test_no_hint_contains_the_solutions_code_or_a_formula_left_to_the_student():
    fragments = _solution_fragments()
    for where, text in _hint_texts().items():
        squeezed = _squeezed(text)
        code = [f for f in fragments if f in squeezed]
        formulas = [f for f in FORMULAS if _squeezed(f) in squeezed]
        assert not code and not formulas, f"{where} gives away {code or formulas}: {text}"


@pytest.mark.parametrize("run", [
    lambda: checks.check_complementary_step(lambda h, s, a, al: list(REFERENCES["complementary_step"](h, s, a, al))),
    lambda: checks.check_roll_pitch(lambda a: REFERENCES["roll_pitch"](a).tolist()),
    lambda: checks.check_gyro_to_rads(lambda v, n=200: REFERENCES["gyro_to_rads"](v, n).tolist()),
    lambda: checks.check_overlap_mask(lambda a, b: list(REFERENCES["overlap_mask"](a, b))),
], ids=["filter step", "roll and pitch", "gyro", "overlap mask"])
def test_a_list_where_the_next_cells_need_an_array_fails_and_says_why(run):
    text = _failure(run)
    assert "return a NumPy array, not a list" in text and HINTS["not_array"] in text, text


def test_a_ragged_result_is_shown_not_crashed_on():
    text = _failure(lambda: checks.check_roll_pitch(lambda a: [[1.0, 2.0], [3.0]]))
    assert "return a NumPy array, not a list" in text and "[[1.0, 2.0], [3.0]]" in text, text


# --- the prompts: goal, conventions, inputs and outputs, the test; the derivation only where one is stuck ---------

#: The autograded exercises' prompt cells, by lesson.
PROMPTS = {"01-raw-to-physical": ["task-accel_to_mps2", "task-gyro_to_rads"],
           "02-aligning-vicon": ["task-overlap_mask", "task-slerp"],
           "03-gyro-integration": ["task-gyro_step", "task-integrate"],
           "04-accelerometer-tilt": ["task-gravity_in_body", "task-roll_pitch"],
           "05-complementary-filter": ["task-alpha_tau", "task-complementary_step"],
           "09-choosing-tau": ["task-choose_tau", "task-mahony_step"]}


def _prompts() -> dict[str, str]:
    found = {}
    for lesson, ids in PROMPTS.items():
        for cell in nbformat.read(REPO / "notebooks" / f"{lesson}.ipynb", as_version=4).cells:
            gid = cell.metadata.get("nbgrader", {}).get("grade_id")
            if gid in ids:
                found[gid] = cell.source
    assert len(found) == sum(map(len, PROMPTS.values())), sorted(found)
    return found


@pytest.mark.parametrize("gid", [g for ids in PROMPTS.values() for g in ids])
def test_a_prompt_gives_the_goal_and_the_test_and_leaves_the_derivation(gid):
    text = _prompts()[gid]
    for part in ("**Goal**", "**Conventions**", "**In and out**", "**Test**"):
        assert part in text, f"{gid} lacks {part}"
    shown = re.sub(r"<details>.*?</details>", "", text, flags=re.S)  # what a student reads without asking
    formulas = [m for m in re.findall(r"\$+([^$]+)\$+", shown) if "=" in m]
    code = [f for f in _solution_fragments() if f in _squeezed(shown)]
    assert not formulas and not code, f"{gid} gives {formulas or code}"
