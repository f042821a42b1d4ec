"""Putting IMU and Vicon on one clock: cleaning, overlap, SLERP and gaps.

The IMU and the Vicon system run on their own clocks at about 100 Hz each. To
compare an estimate with the truth we need the Vicon rotation *at every IMU
timestamp*:

1. drop invalid Vicon frames (NaN/Inf, or not a rotation matrix), loudly;
2. keep only the IMU samples inside the Vicon time range (no extrapolation);
3. SLERP between the two Vicon frames around each IMU timestamp;
4. mark the IMU samples that fall inside a Vicon gap longer than
   :data:`MAX_GAP` (or :data:`GAP_STEPS` of a slower Vicon's own step) — interpolating across a gap invents motion,
   so metrics leave those samples out.

:func:`alohamora_lib.preparation.prepare` runs these steps on a course set.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from .errors import AlohamoraDataError, DataRepairWarning

#: Vicon gaps longer than this (seconds) are not scored.
MAX_GAP = 0.050
#: Largest deviation from orthonormality repaired silently-with-a-count; beyond it a frame is dropped.
ORTHO_TOL = 1e-2


def clean_vicon(rots: np.ndarray, ts: np.ndarray, source: str = "Vicon") -> tuple[Rotation, np.ndarray, dict]:
    """Drop the Vicon frames that are not rotations, with a warning that counts them.

    Parameters
    ----------
    rots : (3, 3, M) ndarray
        Body-to-world rotation matrices, as in the file.
    ts : (M,) ndarray
        Their timestamps, s.
    source : str
        Name used in messages (the file).

    Returns
    -------
    rotations : Rotation of length K
        The valid frames (re-orthonormalised where they deviated slightly).
    ts : (K,) ndarray
        Their timestamps.
    counts : dict
        ``{'vicon_dropped': int, 'vicon_reorthonormalised': int}``.
    """
    mats = np.moveaxis(np.asarray(rots, dtype=float), 2, 0)
    finite = np.all(np.isfinite(mats), axis=(1, 2))
    safe = np.where(finite[:, None, None], mats, np.eye(3))
    ortho = np.abs(np.einsum("nji,njk->nik", safe, safe) - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(safe)
    valid = finite & (ortho < ORTHO_TOL) & (np.abs(det - 1) < ORTHO_TOL)
    repaired = valid & (ortho > 1e-9)
    dropped = int(np.sum(~valid))
    if dropped:
        warnings.warn(f"{source}: dropped {dropped} of {valid.size} Vicon frames "
                      f"({np.sum(~finite)} NaN/Inf, {dropped - np.sum(~finite)} not a rotation)",
                      DataRepairWarning, stacklevel=2)
    if repaired.any():
        warnings.warn(f"{source}: re-orthonormalised {int(repaired.sum())} Vicon frames that deviated "
                      f"by up to {ortho[repaired].max():.1e}", DataRepairWarning, stacklevel=2)
    if valid.sum() < 2:
        raise AlohamoraDataError(f"{source}: fewer than 2 valid Vicon frames ({valid.sum()} of {valid.size})")
    return (Rotation.from_matrix(mats[valid]), np.asarray(ts, dtype=float)[valid],
            {"vicon_dropped": dropped, "vicon_reorthonormalised": int(repaired.sum())})


def overlap_mask(imu_ts: np.ndarray, vicon_ts: np.ndarray) -> np.ndarray:
    """``(N,)`` bool: the IMU samples inside the Vicon time range ``[vicon_ts[0], vicon_ts[-1]]``."""
    return (imu_ts >= vicon_ts[0]) & (imu_ts <= vicon_ts[-1])


def slerp_vicon(vicon: Rotation, vicon_ts: np.ndarray, t: np.ndarray) -> Rotation:
    """Vicon attitude at the times ``t`` (inside the Vicon range), by SLERP between neighbouring frames.

    Between frames :math:`R_i` at :math:`t_i` and :math:`R_{i+1}`:
    :math:`R(t) = R_i \\exp(s \\log(R_i^{-1} R_{i+1}))`, :math:`s = (t - t_i)/(t_{i+1} - t_i)`.
    """
    return Slerp(vicon_ts, vicon)(t)


#: A step between Vicon frames longer than this many of its median steps is a gap, whatever its rate.
GAP_STEPS = 2.5


def gap_limit(vicon_ts: np.ndarray, max_gap: float = MAX_GAP) -> float:
    """The longest step between Vicon frames that is not a gap, s: ``max_gap``, or :data:`GAP_STEPS` of
    the Vicon's own median step where it runs slower (a 10 Hz Vicon's every step is not a gap)."""
    steps = np.diff(vicon_ts)
    steps = steps[steps > 0]
    return max(max_gap, GAP_STEPS * float(np.median(steps))) if steps.size else max_gap


def gap_mask(vicon_ts: np.ndarray, t: np.ndarray, max_gap: float = MAX_GAP) -> np.ndarray:
    """``(N,)`` bool: True where ``t`` falls between two Vicon frames further apart than :func:`gap_limit`."""
    right = np.clip(np.searchsorted(vicon_ts, t, side="right"), 1, vicon_ts.size - 1)
    span = vicon_ts[right] - vicon_ts[right - 1]
    return span > gap_limit(vicon_ts, max_gap)
