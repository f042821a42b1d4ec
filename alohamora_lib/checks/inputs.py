"""Where the checks' cases come from: the hidden seed, made-up sensor samples, and the data sets in use (cached).

Outside :func:`hidden_cases` every check's random cases are the public fixed ones; inside it they come from the
grader's seed. The data sets are the lessons' own (the data folder in use), loaded and prepared once per folder.
"""
from __future__ import annotations

import contextlib
import contextvars
import functools
import io
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from .. import find_datasets, load_dataset, prepare, resolve_root

#: IMUParams of the course rig, rounded: ``(2, 3)``, row 0 the accelerometer's scale (g per count), row 1 its bias (g).
PARAMS = np.array([[-0.0094, -0.0094, 0.0089], [4.82, 4.73, -4.42]])

#: The seed of the hidden cases under :func:`hidden_cases`, None outside it (each thread and task has its own).
_HIDDEN_SEED: contextvars.ContextVar = contextvars.ContextVar("alohamora_hidden_seed", default=None)


@contextlib.contextmanager
def hidden_cases(seed: int):
    """Draw every check's ``thorough=True`` random cases from ``np.random.default_rng([seed, index])``.

    ``index`` is the check's own number (1 for accel_to_mps2 ... 9 for alpha_tau, 10 for integrate), so that
    each check gets its own stream; outside the context the cases are the public fixed ones. The grader wraps
    a student's hidden tests in it with a seed of its own, so that no table of the public cases answers them.
    Thread-safe: the seed is a context variable (a new thread starts outside any context).
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"hidden_cases needs a non-negative integer seed, got {seed!r}")
    token = _HIDDEN_SEED.set(int(seed))
    try:
        yield
    finally:
        _HIDDEN_SEED.reset(token)


def thorough_rng(index: int, public: np.random.Generator | None = None) -> np.random.Generator:
    """The generator of check ``index``'s random thorough cases: ``public`` (or ``default_rng(index)``) outside
    :func:`hidden_cases`, ``default_rng([seed, index])`` inside it."""
    seed = _HIDDEN_SEED.get()
    if seed is not None:
        return np.random.default_rng([seed, index])
    return np.random.default_rng(index) if public is None else public


def random_rotations(rng: np.random.Generator, public_state: int, num: int | None = None) -> Rotation:
    """Random rotations: from the fixed ``public_state`` outside :func:`hidden_cases` (the public cases), else
    from ``rng``."""
    state = public_state if _HIDDEN_SEED.get() is None else rng
    return Rotation.random(num, random_state=state)


def rest_then_motion(rng: np.random.Generator, n: int = 400, rest: int = 200) -> np.ndarray:
    """``(6, n)`` uint16 counts: at rest (bias plus one count of noise) for ``rest`` samples, then turning."""
    vals = np.empty((6, n))
    vals[:3] = rng.integers(480, 620, (3, 1)) + rng.integers(-1, 2, (3, n))
    bias = np.array([[371.0], [374.0], [376.0]])
    vals[3:] = bias + rng.integers(-1, 2, (3, n))
    vals[3:, rest:] += np.round(60 * np.sin(np.linspace(0, 3, n - rest)) * np.array([[1.0], [-0.5], [0.8]]))
    return vals.astype(np.uint16)


def datasets(every: bool) -> tuple:
    """Raw sets of the data folder in use (the first training set, or all): the lessons' own data."""
    return loaded(str(resolve_root(report=False).path), every)[0]


def prepared(every: bool) -> tuple:
    """The training sets of :func:`datasets`, prepared (physical units, Vicon on the IMU clock)."""
    return loaded(str(resolve_root(report=False).path), every)[1]


@functools.lru_cache(maxsize=4)
def loaded(root: str, every: bool) -> tuple[tuple, tuple]:
    """``(raw sets, prepared training sets)`` of the data folder ``root``, read once (quietly: the lesson said
    which data it uses)."""
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")
        infos = find_datasets(root)
        training = [d.number for d in infos if d.has_vicon]
        numbers = [d.number for d in infos] if every else training[:1]
        raw = tuple(load_dataset(n, root) for n in numbers)
        return raw, tuple(prepare(d) for d in raw if d.rots is not None)
