"""Probes: random valid inputs on which the grader compares a student's function with the library's, bit for bit.

A passing function whose results equal :data:`~.references.REFERENCES`' on fresh probes calls the library by some
route (an alias, a thread, a copy of its source): the grader notes it.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .. import GRAVITY
from ..rotations import up_in_body
from .inputs import PARAMS, rest_then_motion
from .references import REFERENCES, mahony_case


def _probe_times(rng, n: int, start: float = 0.0) -> np.ndarray:
    """``(n,)`` increasing times, s: steps of 8-12 ms from ``start``."""
    return start + np.cumsum(rng.uniform(0.008, 0.012, n))


def _probe_slerp(rng):
    ts = _probe_times(rng, int(rng.integers(4, 8)))
    frames = Rotation.random(len(ts), random_state=rng)  # drawn before the times: the probes stay as they were
    return frames, ts, np.sort(rng.uniform(ts[0], ts[-1], int(rng.integers(3, 9))))


def _probe_overlap(rng):
    start = 1.2e9 + rng.uniform(0, 1e8)  # unix seconds, as the files store them
    return _probe_times(rng, int(rng.integers(8, 20)), start), _probe_times(rng, 6, start + rng.uniform(-0.03, 0.06))


def _probe_integrate(rng):
    n = int(rng.integers(5, 12))
    return _probe_times(rng, n), rng.normal(0, 1.5, (n, 3)), Rotation.random(random_state=rng)


def _probe_gyro(rng):
    n_rest = int(rng.integers(5, 20))
    return rest_then_motion(rng, n_rest + int(rng.integers(5, 15)), n_rest), n_rest


def _probe_step(rng):
    h = up_in_body(Rotation.random(random_state=rng))[0] * rng.uniform(0.97, 1.0)
    accel = rng.normal(0, 2, 3) + [0, 0, GRAVITY]
    return h, Rotation.from_rotvec(rng.normal(0, 0.03, 3)), accel, float(rng.uniform(0.9, 0.999))


#: For each exercise, one random probe (its argument tuple) drawn from a generator.
PROBES = {
    "accel_to_mps2": lambda rng: (rng.integers(0, 1024, (6, int(rng.integers(3, 9)))).astype(np.uint16),
                                  PARAMS * rng.uniform(0.9, 1.1, (2, 3))),
    "gyro_to_rads": _probe_gyro,
    "overlap_mask": _probe_overlap,
    "slerp": _probe_slerp,
    "gyro_step": lambda rng: (Rotation.random(random_state=rng).as_quat(), rng.normal(0, 1.5, 3),
                              rng.normal(0, 1.5, 3), float(rng.uniform(0.005, 0.02))),
    "integrate": _probe_integrate,
    "roll_pitch": lambda rng: (rng.normal(0, 4, (int(rng.integers(3, 9)), 3)) + [0, 0, GRAVITY],),
    "gravity_in_body": lambda rng: (lambda n: (rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.5, 1.5, n)))(
        int(rng.integers(3, 9))),
    "complementary_step": _probe_step,
    "alpha_from_tau": lambda rng: (float(rng.uniform(0.05, 2.0)), float(rng.uniform(0.002, 0.03))),
    "tau_from_alpha": lambda rng: (float(rng.uniform(0.8, 0.999)), float(rng.uniform(0.002, 0.03))),
    "mahony_step": lambda rng: mahony_case(rng, Rotation.random(random_state=rng)),
}

#: How many probes :func:`probe_cases` gives each exercise.
PROBES_PER_EXERCISE = 4


def probe_cases(name: str, seed: int) -> list[tuple]:
    """:data:`PROBES_PER_EXERCISE` argument tuples of random valid inputs for exercise ``name``.

    Drawn from ``np.random.default_rng([seed, 100 + k])``, ``k`` the exercise's position in :data:`REFERENCES`
    (no check's case, public or hidden, comes from these streams); small arrays, plain floats and scipy
    Rotations, so that they cross a process boundary as JSON. The grader compares a student's function with
    ``REFERENCES[name]`` on them, bit for bit.
    """
    if name not in PROBES:
        raise KeyError(f"no probes for {name!r}: the exercises are {sorted(PROBES)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"probe_cases needs a non-negative integer seed, got {seed!r}")
    rng = np.random.default_rng([int(seed), 100 + list(REFERENCES).index(name)])
    return [PROBES[name](rng) for _ in range(PROBES_PER_EXERCISE)]
