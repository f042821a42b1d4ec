"""The checks' cases: float32 arithmetic scored right, roll on the circle, hidden cases per seed, the probes."""
import hashlib
import threading

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import checks
from alohamora_lib.checks import HINTS, REFERENCES, CheckFailed
from paths import DEFAULT_DATA

F = np.float32
K32 = F(3300) / F(1023) * F(np.pi) / F(180) * F(0.3)


@pytest.fixture(autouse=True)
def default_data(monkeypatch):
    monkeypatch.setenv("ALOHAMORA_DATA", str(DEFAULT_DATA))


# --- the reference solutions, written in float32 throughout ---------------------------------------------------

def accel32(vals, params, dtype=F):
    scale, bias = np.asarray(params, dtype)
    return dtype(9.81) * (np.asarray(vals)[[0, 1, 2]].T.astype(dtype) * scale + bias)


def gyro32(vals, n_rest=200, dtype=F):
    raw = np.asarray(vals)[[4, 5, 3]].T.astype(dtype)
    k = dtype(3300) / dtype(1023) * dtype(np.pi) / dtype(180) * dtype(0.3)
    return k * (raw - raw[:n_rest].mean(axis=0, dtype=dtype))


def slerp32(R, ts, t):
    i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2)
    s = ((t - ts[i]) / (ts[i + 1] - ts[i])).astype(F)  # times stay float64: unix seconds need it
    delta = (R[i].inv() * R[i + 1]).as_rotvec().astype(F)
    return R[i] * Rotation.from_rotvec(s[:, None] * delta)


def gyro_step32(q, w_prev, w, dt):
    mean = F(0.5) * (np.asarray(w_prev, F) + np.asarray(w, F))
    turn = Rotation.from_rotvec(mean * F(dt))
    return (Rotation.from_quat(np.asarray(q, F)) * turn).as_quat().astype(F)


def integrate32(t, gyro, start):
    q = [start.as_quat().astype(F)]
    for k in range(1, len(t)):
        q.append(gyro_step32(q[-1], gyro[k - 1], gyro[k], t[k] - t[k - 1]))
    return Rotation.from_quat(np.array(q))


def roll_pitch32(accel):
    ax, ay, az = np.asarray(accel, F).T
    return np.column_stack([np.arctan2(ay, az), np.arctan2(-ax, np.sqrt(ay**2 + az**2))])


def gravity32(roll, pitch):
    roll, pitch = np.asarray(roll, F), np.asarray(pitch, F)
    return np.column_stack([-np.sin(pitch), np.sin(roll) * np.cos(pitch), np.cos(roll) * np.cos(pitch)])


def step32(h, step, accel, alpha):
    a = np.asarray(accel, F)
    return F(alpha) * step.inv().apply(np.asarray(h, F)).astype(F) + F(1 - alpha) * a / np.linalg.norm(a)


FLOAT32 = {  # lesson: (check, the float32 solution)
    "01 accel_to_mps2": (checks.check_accel_to_mps2, accel32),
    "01 gyro_to_rads": (checks.check_gyro_to_rads, gyro32),
    "02 slerp": (checks.check_slerp, slerp32),
    "03 gyro_step": (checks.check_gyro_step, gyro_step32),
    "03 integrate": (checks.check_integrate, integrate32),
    "04 roll_pitch": (checks.check_roll_pitch, roll_pitch32),
    "04 gravity_in_body": (checks.check_gravity_in_body, gravity32),
    "05 complementary_step": (checks.check_complementary_step, step32),
}


@pytest.mark.parametrize("thorough", [False, True], ids=["visible", "hidden"])
@pytest.mark.parametrize("exercise", sorted(FLOAT32))
def test_float32_arithmetic_passes(exercise, thorough, capsys):
    check, func = FLOAT32[exercise]
    check(func, thorough=thorough)
    assert "passed" in capsys.readouterr().out


@pytest.mark.parametrize("run, says", [
    (lambda: checks.check_accel_to_mps2(lambda v, p: accel32(v, p, np.float16)), "the result is float16, too coarse"),
    (lambda: checks.check_gyro_to_rads(lambda v, n=200: gyro32(v, n, np.float16)),
     "the result is float16, and some of its values overflowed to inf"),
    (lambda: checks.check_accel_to_mps2(lambda v, p: accel32(v, p) + F(0.01)),  # a real mistake, in float32
     "close, but not within the tolerance"),
    (lambda: checks.check_gyro_to_rads(lambda v, n=200: gyro32(v, n) * F(1023 / 1024)), "1023 steps, not 1024"),
    (lambda: checks.check_roll_pitch(lambda a: roll_pitch32(a) * F([1, -1])), HINTS["pitch_sign"]),
    (lambda: checks.check_gravity_in_body(lambda r, p: F(9.81) * gravity32(r, p)), HINTS["unit_vector_g"]),
], ids=["accel in float16", "gyro in float16", "accel off by 0.01 m/s² in float32", "gyro 1023/1024 in float32",
        "pitch negated in float32", "gravity_in_body in m/s² in float32"])
def test_precision_is_named_only_when_it_is_the_cause(run, says):
    with pytest.raises(CheckFailed) as err:
        run()
    text = str(err.value)
    assert says in text, text
    assert (HINTS["precision"] in text) == ("float16" in says), text  # rounding named only where it is the cause


def test_the_precision_hint_replaces_the_wrong_constant_one():
    with pytest.raises(CheckFailed) as err:
        checks.check_accel_to_mps2(lambda v, p: accel32(v, p, np.float16))
    assert "1023 steps" not in str(err.value) and HINTS["precision"] in str(err.value)


# --- roll on the circle -----------------------------------------------------------------------------------------

def test_roll_is_compared_on_the_circle_not_copied_where_it_is_pi():
    def pi_roll(accel):  # roll = pi on every row: right only where the body is upside down
        out = REFERENCES["roll_pitch"](accel)
        out[:, 0] = np.pi
        return out

    with pytest.raises(CheckFailed, match="roll_pitch: case"):
        checks.check_roll_pitch(pi_roll)

    def other_side(accel):  # each roll of ±pi given as the other sign, and one roll 2 pi away: the same angles
        out = REFERENCES["roll_pitch"](accel)
        near_pi = np.abs(np.abs(out[:, 0]) - np.pi) < 1e-6
        out[near_pi, 0] = -out[near_pi, 0]
        out[:1, 0] += 2 * np.pi
        return out

    checks.check_roll_pitch(other_side)
    expected = np.array([[np.pi, 0.1], [0.2, 0.3]])
    assert np.allclose(checks.on_the_circle(np.array([[-np.pi, 0.1], [np.pi, 0.3]]), expected),
                       [[np.pi, 0.1], [np.pi, 0.3]])  # only the same angle is rewritten


# --- hidden cases --------------------------------------------------------------------------------------------------

SYNTHETIC = {  # exercise: check, exercise functions; the digest of its thorough random cases with the public seeds
    "accel_to_mps2": (checks.check_accel_to_mps2, ["accel_to_mps2"], "e768b5acc55493da"),
    "gyro_to_rads": (checks.check_gyro_to_rads, ["gyro_to_rads"], "701f9665e368936c"),
    "overlap_mask": (checks.check_overlap_mask, ["overlap_mask"], "e01071aee27959a4"),
    "slerp": (checks.check_slerp, ["slerp"], "e85b01ba5933c8b5"),
    "gyro_step": (checks.check_gyro_step, ["gyro_step"], "836f15e6ad523aad"),
    "integrate": (checks.check_integrate, ["integrate"], "766027505308288e"),  # new: before, only the data sets
    "roll_pitch": (checks.check_roll_pitch, ["roll_pitch"], "2fadff4cc0acf631"),
    "gravity_in_body": (checks.check_gravity_in_body, ["gravity_in_body"], "5c913254d7026fcd"),
    "complementary_step": (checks.check_complementary_step, ["complementary_step"], "3e5a3abcacde0c2e"),
    "alpha_tau": (checks.check_alpha_tau, ["alpha_from_tau", "tau_from_alpha"], None),  # its cases are changing
    "mahony_step": (checks.check_mahony_step, ["mahony_step"], "bd81879f1ae4013f"),  # lesson 09 (checks/lesson09.py)
}


def _random_cases(exercise: str) -> str:
    """The digest of the arguments the thorough check gives beyond the visible one (the data sets left out)."""
    check, names, _ = SYNTHETIC[exercise]

    def calls(thorough):
        seen = []

        def recorder(name):
            def call(*args):
                if name == names[0]:
                    seen.append(args)
                return REFERENCES[name](*args)
            return call
        check(*[recorder(n) for n in names], thorough=thorough)
        return seen
    extra = calls(True)[len(calls(False)):]
    digest = hashlib.sha256()
    for args in extra:
        for a in args:
            digest.update(np.asarray(a.as_quat() if isinstance(a, Rotation) else a, dtype=float).tobytes())
    return digest.hexdigest()[:16]


@pytest.fixture
def no_data(monkeypatch):
    monkeypatch.setattr(checks.inputs, "loaded", lambda root, every: ((), ()))


@pytest.mark.parametrize("exercise", sorted(SYNTHETIC))
def test_hidden_cases_differ_per_seed_and_the_public_ones_are_unchanged(exercise, no_data):
    public = _random_cases(exercise)
    if SYNTHETIC[exercise][2] is not None:
        assert public == SYNTHETIC[exercise][2]  # the digest of the cases before hidden_cases existed
    with checks.hidden_cases(11):
        first = _random_cases(exercise)
        assert _random_cases(exercise) == first  # one seed, one set of cases
    with checks.hidden_cases(12):
        second = _random_cases(exercise)
    assert len({public, first, second}) == 3
    assert _random_cases(exercise) == public  # outside the context again


def test_hidden_cases_are_per_thread(no_data):
    with checks.hidden_cases(11):
        expected = {11: _random_cases("slerp")}
    with checks.hidden_cases(12):
        expected[12] = _random_cases("slerp")
    barrier, got = threading.Barrier(2), {}

    def grade(seed):
        with checks.hidden_cases(seed):
            barrier.wait()  # both threads inside their own context at once
            got[seed] = _random_cases("slerp")

    threads = [threading.Thread(target=grade, args=(seed,)) for seed in (11, 12)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert got == expected


@pytest.mark.parametrize("seed", [-1, 1.5, "7", True])
def test_hidden_cases_refuse_a_seed_that_is_not_a_natural_number(seed):
    with pytest.raises(ValueError, match="non-negative integer seed"):
        with checks.hidden_cases(seed):
            pass


# --- probes ----------------------------------------------------------------------------------------------------------

def _finite(value) -> bool:
    if isinstance(value, tuple):  # a filter's step: (attitude, bias)
        return all(_finite(v) for v in value)
    arr = value.as_quat() if isinstance(value, Rotation) else np.asarray(value)
    return arr.size > 0 and bool(np.all(np.isfinite(arr.astype(float))))


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_probes_are_valid_small_and_seeded(name):
    from alohamora_lib.assignments import wire

    probes = checks.probe_cases(name, 5)
    assert 3 <= len(probes) <= 5 and all(isinstance(args, tuple) for args in probes)
    for args in probes:
        assert _finite(REFERENCES[name](*args))
        assert len(wire.encode((list(args), {}))) < 4000  # small enough to cross as JSON
    again, other = checks.probe_cases(name, 5), checks.probe_cases(name, 6)
    digest = [wire.encode((list(a), {})) for a in probes]
    assert digest == [wire.encode((list(a), {})) for a in again]
    assert digest != [wire.encode((list(a), {})) for a in other]


def test_probes_exist_for_every_exercise_and_no_other():
    assert set(checks.PROBES) == set(REFERENCES)
    with pytest.raises(KeyError, match="no probes for 'nope'"):
        checks.probe_cases("nope", 1)


def test_tau_from_alpha_cannot_answer_with_what_alpha_from_tau_was_asked():
    """A pair that keeps alpha_from_tau's inputs to answer tau_from_alpha with them earns nothing."""
    seen = {}

    def alpha_from_tau(tau, dt=0.01):
        alpha = float(np.exp(-dt / tau))
        seen[(alpha, float(dt))] = seen["last"] = tau
        return alpha

    def tau_from_alpha(alpha, dt=0.01):
        return seen.get((float(alpha), float(dt)), seen.get("last", 1.0))

    with pytest.raises(checks.CheckFailed, match="tau_from_alpha"):
        checks.check_alpha_tau(alpha_from_tau, tau_from_alpha)
    checks.check_alpha_tau(alpha_from_tau, lambda alpha, dt=0.01: float(-dt / np.log(alpha)))
