"""Lesson 05's checks: the complementary filter (``complementary_step``, ``alpha_from_tau`` and ``tau_from_alpha``)."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .. import COURSE_PARAMS, COURSE_TAU, GRAVITY, alpha_for, complementary, integrate_gyro
from ..rotations import up_in_body
from .engine import TOLERANCES, call, close, compare, iterate
from .hints import HINTS
from .inputs import prepared, random_rotations
from .references import reference_alpha_from_tau, reference_complementary_step, reference_tau_from_alpha
from .skeleton import Exercise, check_of

# --- complementary_step -----------------------------------------------------------------------------------------


def _judge_step(func, case, h, step, accel, alpha) -> None:
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name = "complementary_step"
    got = call(name, case, func, h.copy(), step, accel.copy(), alpha)
    a_unit = accel / np.linalg.norm(accel)
    mistakes = [("alpha_swap", (1 - alpha) * step.inv().apply(h) + alpha * a_unit),
                ("step_forward", alpha * step.apply(h) + (1 - alpha) * a_unit),
                ("not_normalised", alpha * step.inv().apply(h) + (1 - alpha) * accel),
                ("by_g", alpha * step.inv().apply(h) + (1 - alpha) * accel / GRAVITY),
                ("no_accel_term", alpha * step.inv().apply(h))]
    right = reference_complementary_step(h, step, accel, alpha)
    mistakes.append(("normalised_h", right / np.linalg.norm(right)))
    compare(name, case, got, right, mistakes, atol=TOLERANCES[name], hint=HINTS["complementary_step"])


def _filter_loops(func, thorough: bool) -> int:
    """The student's step as the filter's loop on each set in use, against the library's filter: cases passed."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name, sets = "complementary_step", prepared(thorough)
    for p in sets:
        n = len(p.t) if thorough else min(len(p.t), 1500)
        t, gyro, accel = p.t[:n], p.gyro[:n], p.accel[:n]
        case = f"set {p.number}, first {n} samples, the filter's up direction against the library's"
        gyro_only = integrate_gyro(t, gyro, initial=p.truth[0])
        turns = gyro_only[:-1].inv() * gyro_only[1:]
        steps = [(turns[k - 1], accel[k], alpha_for(COURSE_TAU, t[k] - t[k - 1])) for k in range(1, n)]
        h = up_in_body(p.truth[0])[0]
        ups = [h] + [x / np.linalg.norm(x) for x in iterate(name, case, func, h, steps)]
        expected = up_in_body(complementary(t, gyro, accel, params=COURSE_PARAMS.replace(gate=None),
                                            initial=p.truth[0]))
        compare(name, case, np.array(ups), expected, atol=TOLERANCES["complementary_loop"], hint=HINTS["loop"])
    return len(sets)


def _step_fixed(rng) -> list:
    up = np.array([0.0, 0.0, 1.0])
    turn = Rotation.from_euler("x", 10, degrees=True)
    return [("still and level, alpha 0.96", up, Rotation.identity(), np.array([0.0, 0.0, 9.81]), 0.96),
            ("level, accelerometer tilted, no turn, alpha 0.9", up, Rotation.identity(), np.array([0.0, 4.0, 9.0]),
             0.9),
            ("turned 10° about body x, still accelerometer, alpha 0.98", up, turn, np.array([0.0, 0.0, 9.81]), 0.98),
            ("alpha 1: pure gyro", np.array([0.0, 0.6, 0.8]), turn, np.array([1.0, 2.0, 9.0]), 1.0),
            ("alpha 0: pure accelerometer", np.array([0.0, 0.6, 0.8]), turn, np.array([1.0, 2.0, 9.0]), 0.0)]


STEP = Exercise(
    "complementary_step", 8, ("complementary_step",), fixed=_step_fixed,
    random=lambda rng: [(f"random {i}", up_in_body(random_rotations(rng, i))[0], random_rotations(rng, i + 20),
                         rng.normal(0, 5, 3), float(rng.uniform(0, 1))) for i in range(4)],
    judge=_judge_step, extra=_filter_loops)

check_complementary_step = check_of(STEP, """Check ``complementary_step(h, step, accel, alpha) -> (3,)``:
``alpha * step⁻¹ h + (1 - alpha) a / |a|``.""")

# --- alpha_from_tau and tau_from_alpha --------------------------------------------------------------------------


def _fixed_dt_hint(got, at_001, dt: float, atol: float) -> str:
    """The hint of alpha_from_tau / tau_from_alpha: own words when ``got`` is the answer at dt = 0.01 s, not at
    ``dt``."""
    try:
        fixed = abs(dt - 0.01) > 1e-12 and close(got, at_001, atol)
    except (TypeError, ValueError):  # not a number: compare says so
        fixed = False
    if fixed:
        return (f"fails at dt = {dt:g} s, right only at dt = 0.01 s: does your function use dt? Use the dt it is "
                f"given, not 0.01; {HINTS['tau_dt']}")
    return HINTS["tau_dt"]


def _judge_alpha_tau(a_func, t_func, case, tau, dt) -> None:
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    alpha = reference_alpha_from_tau(tau, dt)
    got = call("alpha_from_tau", case, a_func, tau, dt)
    compare("alpha_from_tau", case, got, alpha,
            [("alpha_swap_tau", 1 - alpha), ("tau_dt", np.exp(-1 / tau)), ("tau_sign", np.exp(dt / tau)),
             ("alpha_approx", tau / (tau + dt)), ("alpha_approx", 1 - dt / tau)],
            atol=1e-12, hint=_fixed_dt_hint(got, reference_alpha_from_tau(tau), dt, 1e-12))
    # the inverse is asked of a weight alpha_from_tau was never asked for: nothing it kept answers it
    tau = 1.5 * tau
    alpha = reference_alpha_from_tau(tau, dt)
    case = f"alpha = {alpha:.6g}, dt = {dt:g} s"
    got = call("tau_from_alpha", case, t_func, alpha, dt)
    compare("tau_from_alpha", case, got, tau,
            [("alpha_swap_tau", -dt / np.log(1 - alpha)), ("tau_dt", -1 / np.log(alpha)),
             ("tau_sign", dt / np.log(alpha)), ("tau_log10", -dt / np.log10(alpha)),
             ("tau_inverted", -dt * np.log(alpha)), ("tau_inverted", -np.log(alpha) / dt),
             ("tau_approx", alpha * dt / (1 - alpha)), ("tau_approx", dt / (1 - alpha))],
            atol=1e-9, hint=_fixed_dt_hint(got, reference_tau_from_alpha(alpha), dt, 1e-9))


def _alpha_tau_case(tau: float, dt: float) -> tuple:
    return (f"tau = {tau:g} s, dt = {dt:g} s", tau, dt)


ALPHA_TAU = Exercise(
    "alpha_tau", 9, ("alpha_from_tau", "tau_from_alpha"),
    fixed=lambda rng: [_alpha_tau_case(*c) for c in [(0.245, 0.01), (1.0, 0.01), (0.245, 0.005), (0.05, 0.02)]],
    random=lambda rng: [_alpha_tau_case(float(rng.uniform(0.01, 5)), float(rng.uniform(0.001, 0.05)))
                        for _ in range(5)],
    judge=_judge_alpha_tau, per_case=2, label="alpha_from_tau and tau_from_alpha")

check_alpha_tau = check_of(ALPHA_TAU, """Check ``alpha_from_tau(tau, dt) = exp(-dt / tau)`` and
``tau_from_alpha(alpha, dt) = -dt / ln(alpha)``.""")
