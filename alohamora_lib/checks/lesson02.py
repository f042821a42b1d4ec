"""Lesson 02's checks: Vicon onto the IMU clock (``overlap_mask``, ``slerp``)."""
from __future__ import annotations

import functools
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from .. import align
from ..rotations import euler_zyx, from_euler_zyx
from .engine import an_array, call, compare_rotations, fail
from .hints import HINTS
from .inputs import datasets, random_rotations
from .skeleton import Exercise, check_of

# --- overlap_mask -----------------------------------------------------------------------------------------------


def _overlap_hint(got, imu_ts, vicon_ts) -> str:
    """The hint of a wrong mask: strict ends, timestamps rounded to float32, or the general one."""
    strict = (imu_ts > vicon_ts[0]) & (imu_ts < vicon_ts[-1])
    imu32, vicon32 = imu_ts.astype(np.float32), vicon_ts.astype(np.float32)
    if np.array_equal(got, strict):
        return HINTS["strict"]
    if any(np.array_equal(got, m) for m in ((imu32 >= vicon32[0]) & (imu32 <= vicon32[-1]),
                                            (imu32 > vicon32[0]) & (imu32 < vicon32[-1]))):
        return HINTS["float32_time"]
    return HINTS["overlap"]


def _judge_overlap(func, case, imu_ts, vicon_ts) -> None:
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    name = "overlap_mask"
    got = call(name, case, func, imu_ts.copy(), vicon_ts.copy())
    expected = align.overlap_mask(imu_ts, vicon_ts)
    an_array(name, case, got, expected)
    got_arr = np.asarray(got)
    if got_arr.shape != expected.shape:
        vicon_length = got_arr.shape == vicon_ts.shape and got_arr.dtype == bool
        fail(name, case, expected, got_arr, HINTS["vicon_length" if vicon_length else "not_mask"])
    if got_arr.dtype != bool:
        fail(name, case, expected, got_arr, HINTS["not_bool"])
    if not np.array_equal(got_arr, expected):
        fail(name, case, expected, got_arr, _overlap_hint(got_arr, imu_ts, vicon_ts))


def _random_clocks(rng) -> list:
    cases = []
    for i in range(3):
        ts = np.sort(rng.uniform(0, 10, 50))
        cases.append((f"random clocks {i}", ts, np.sort(rng.uniform(0, 10, 30))))
    return cases


OVERLAP = Exercise(
    "overlap_mask", 3, ("overlap_mask",),
    fixed=lambda rng: [("IMU 0..5 s, Vicon 1..4 s (ends inclusive)", np.arange(6.0), np.array([1.0, 2.5, 4.0])),
                       ("IMU starts after Vicon", np.arange(6.0) + 0.5, np.array([0.0, 3.0, 4.2])),
                       ("Vicon covers everything", np.arange(6.0), np.array([-1.0, 7.0]))],
    random=_random_clocks,
    data=lambda every: [(f"set {d.number}, the data in use", d.imu_ts, d.vicon_ts) for d in datasets(every)
                        if d.vicon_ts is not None],
    judge=_judge_overlap)

check_overlap_mask = check_of(OVERLAP, """Check ``overlap_mask(imu_ts, vicon_ts) -> (N,)`` bool: True inside
``[vicon_ts[0], vicon_ts[-1]]``.""")

# --- slerp ------------------------------------------------------------------------------------------------------


def _slerp_mistakes(R, ts, t):
    i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2)
    s = (t - ts[i]) / (ts[i + 1] - ts[i])
    world = (R[i + 1] * R[i].inv()).as_rotvec()
    wrong_side = R[i] * Rotation.from_rotvec(s[:, None] * world)
    e0, e1 = euler_zyx(R[i]), euler_zyx(R[i + 1])
    lerp = from_euler_zyx(*((1 - s)[:, None] * e0 + s[:, None] * e1).T)
    return [("slerp_frame", wrong_side), ("euler_lerp", lerp)]


def _slerp_crash(ts, t, exc: Exception) -> str | None:
    """The hint of a slerp that raised ``exc``: an IndexError where a time is the last frame's is the end's."""
    return HINTS["slerp_end"] if type(exc).__name__ == "IndexError" and np.any(t >= ts[-1]) else None


def _judge_slerp(func, case, R, ts, t) -> None:
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    got = call("slerp", case, func, R, ts.copy(), t.copy(), explain=functools.partial(_slerp_crash, ts, t))
    compare_rotations("slerp", case, got, align.slerp_vicon(R, ts, t), _slerp_mistakes(R, ts, t), HINTS["slerp"])


def _slerp_fixed(rng) -> list:
    tilted = Rotation.from_euler("x", 90, degrees=True)
    return [("identity to 90° about z, t = 0, 0.25, 0.5, 1 s", Rotation.from_euler("z", [[0], [90]], degrees=True),
             np.array([0.0, 1.0]), np.array([0.0, 0.25, 0.5, 1.0])),
            ("start tilted 90° about x, then 60° more about body z",
             tilted * Rotation.from_euler("z", [[0], [60]], degrees=True), np.array([0.0, 0.5]),
             np.array([0.1, 0.25, 0.4])),
            ("yaw +170° to -170°: the short way, through 180°", from_euler_zyx(0.0, 0.0, np.radians([170, -170])),
             np.array([0.0, 1.0]), np.array([0.5])),
            ("three frames, times between and on them",
             Rotation.from_euler("xyz", [[0, 0, 0], [30, 10, 0], [30, 40, 80]], degrees=True),
             np.array([0.0, 0.01, 0.03]), np.array([0.0, 0.005, 0.01, 0.02, 0.03]))]


def _slerp_random(rng) -> list:
    cases = []
    for i in range(2):
        ts = np.cumsum(rng.uniform(0.005, 0.02, 20))
        cases.append((f"random frames {i}", random_rotations(rng, i + 10, 20), ts,
                      np.sort(rng.uniform(ts[0], ts[-1], 40))))
    return cases


def _slerp_data(every: bool) -> list:
    cases = []
    for d in datasets(every):
        if d.rots is None:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            vicon, vts, _ = align.clean_vicon(d.rots, d.vicon_ts)
        cases.append((f"set {d.number}, Vicon onto the IMU clock", vicon, vts,
                      d.imu_ts[align.overlap_mask(d.imu_ts, vts)]))
    return cases


SLERP = Exercise("slerp", 4, ("slerp",), fixed=_slerp_fixed, random=_slerp_random, data=_slerp_data,
                 judge=_judge_slerp)

check_slerp = check_of(SLERP, """Check ``slerp(R, ts, t) -> Rotation (N,)``: ``R_i * exp(s * log(R_i^-1 R_(i+1)))``
between the frames around t.""")
