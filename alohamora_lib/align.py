"""Putting IMU and Vicon on one clock: cleaning, overlap, SLERP and gaps.

The IMU and the Vicon system run on their own clocks at about 100 Hz each. To
compare an estimate with the truth we need the Vicon rotation *at every IMU
timestamp*:

1. drop invalid Vicon frames (NaN/Inf, or not a rotation matrix), loudly;
2. keep only the IMU samples inside the Vicon time range (no extrapolation);
3. SLERP between the two Vicon frames around each IMU timestamp;
4. mark the IMU samples that fall inside a Vicon gap longer than
   :data:`MAX_GAP` — interpolating across a gap invents motion, so metrics
   leave those samples out.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from .convert import DEFAULT_BIAS_SAMPLES, accel_to_mps2, gyro_to_rads
from .data import Dataset
from .diagnostics import gyro_dropouts
from .errors import AlohamoraDataError, DataRepairWarning
from .repair import GYRO_SCALE, rate_magnitude_lag, repairs_asked, vicon_glitches
from .rotations import body_rates

#: Vicon gaps longer than this (seconds) are not scored.
MAX_GAP = 0.050
#: Largest deviation from orthonormality repaired silently-with-a-count; beyond it a frame is dropped.
ORTHO_TOL = 1e-2


@dataclass
class Prepared:
    """One set ready for estimation: physical units, one clock, truth at the IMU samples.

    Attributes
    ----------
    number : int
        Set number.
    t : (N,) ndarray
        Time in seconds since the first kept IMU sample.
    timestamps : (N,) ndarray
        The kept IMU samples' own timestamps, unix seconds as in the file.
    gyro : (N, 3) ndarray
        Body angular rate ``[wx, wy, wz]``, rad/s.
    accel : (N, 3) ndarray
        Specific force ``[ax, ay, az]``, m/s², body frame (points up at rest).
    truth : Rotation of length N, or None
        Vicon body-to-world attitude SLERPed onto ``timestamps``; None for test sets.
    in_gap : (N,) bool ndarray
        True where the sample lies inside a Vicon gap longer than :data:`MAX_GAP`.
    imu_index : (N,) int ndarray
        Index of each kept sample in the raw file (``dataset.vals[:, imu_index]``).
    gyro_valid : (N,) bool ndarray
        False where the gyro is known to be wrong (a dropout, with the ``"dropouts"`` repair).
    clock_offset : float
        Vicon clock minus IMU clock, s (estimated with the ``"clock"`` repair, else 0).
    repairs : dict
        What was repaired, with counts (``vicon_dropped``, ``vicon_reorthonormalised``,
        ``imu_outside_vicon``, ``in_gap``, and the loader's, see :class:`~alohamora_lib.data.Dataset`).
    """

    number: int
    t: np.ndarray
    timestamps: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray
    truth: Rotation | None
    in_gap: np.ndarray
    imu_index: np.ndarray
    repairs: dict = field(default_factory=dict)
    gyro_valid: np.ndarray | None = None
    clock_offset: float = 0.0

    def __post_init__(self):
        if self.gyro_valid is None:
            self.gyro_valid = np.ones(self.t.size, dtype=bool)

    def __len__(self) -> int:
        return self.t.size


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


def gap_mask(vicon_ts: np.ndarray, t: np.ndarray, max_gap: float = MAX_GAP) -> np.ndarray:
    """``(N,)`` bool: True where ``t`` falls between two Vicon frames more than ``max_gap`` s apart."""
    right = np.clip(np.searchsorted(vicon_ts, t, side="right"), 1, vicon_ts.size - 1)
    span = vicon_ts[right] - vicon_ts[right - 1]
    return span > max_gap


def prepare(dataset: Dataset, bias_samples: int = DEFAULT_BIAS_SAMPLES, repair=None) -> Prepared:
    """Convert a raw set to physical units and align Vicon onto the IMU samples.

    Parameters
    ----------
    dataset : Dataset
        From :func:`alohamora_lib.data.load_dataset`.
    bias_samples : int
        Samples at the start (at rest) that give the gyro bias.
    repair : bool, str or set of str, optional
        Repairs of :mod:`alohamora_lib.repair` to make: True for all, or some of
        ``"dropouts"``, ``"scale"``, ``"clock"``, ``"glitches"``. None: the data as it comes.

    Returns
    -------
    Prepared
        For a training set, the IMU samples inside the Vicon range with the truth
        SLERPed onto them; for a test set, every sample and ``truth=None``.
    """
    saturated = np.any((dataset.vals == 0) | (dataset.vals >= 1023), axis=0)
    if saturated.any():
        warnings.warn(f"{dataset.paths.get('imu', 'IMU')}: {saturated.sum()} of {saturated.size} samples have a "
                      "channel at the ADC's limit (0 or 1023 counts): the motion there exceeded the sensor's "
                      "range and its readings are clipped", DataRepairWarning, stacklevel=2)
    asked = repairs_asked(repair)
    gyro = gyro_to_rads(dataset.vals, bias_samples, scale=GYRO_SCALE if "scale" in asked else None)
    accel = accel_to_mps2(dataset.vals, dataset.params)
    ts = dataset.imu_ts
    repairs = {"vicon_dropped": 0, "vicon_reorthonormalised": 0, "imu_outside_vicon": 0, "in_gap": 0,
               "imu_saturated": int(saturated.sum()), **dataset.repairs}
    valid = np.ones(ts.size, dtype=bool)
    if "dropouts" in asked:
        for d in gyro_dropouts(dataset.vals, ts):
            valid[d.start:d.stop] = False
        repairs["gyro_dropout"] = int(np.sum(~valid))
    if not dataset.has_vicon:
        return Prepared(dataset.number, ts - ts[0], ts, gyro, accel, None, np.zeros(ts.size, bool),
                        np.arange(ts.size), repairs, valid)
    source = str(dataset.paths.get("vicon", "Vicon"))
    vicon, vts, counts = clean_vicon(dataset.rots, dataset.vicon_ts, source)
    repairs.update(counts)
    offset = 0.0
    if "clock" in asked:
        keep = overlap_mask(ts, vts)
        tk = ts[keep]
        stuck = np.zeros(ts.size, dtype=bool)  # dropouts never vote on the offset, repaired or not
        for d in gyro_dropouts(dataset.vals, ts):
            stuck[d.start:d.stop] = True
        usable = ~stuck[keep] & ~gap_mask(vts, tk)
        offset = rate_magnitude_lag(tk, gyro[keep], body_rates(tk, slerp_vicon(vicon, vts, tk)), usable)[0]
    keep = overlap_mask(ts + offset, vts)
    if keep.sum() < 2:
        raise AlohamoraDataError(
            f"{source}: the Vicon time range {vts[0]:.3f}-{vts[-1]:.3f} s does not overlap the IMU's "
            f"{ts[0]:.3f}-{ts[-1]:.3f} s")
    repairs["imu_outside_vicon"] = int(np.sum(~keep))
    tk = ts[keep]
    truth = slerp_vicon(vicon, vts, tk + offset)
    in_gap = gap_mask(vts, tk + offset)
    if "glitches" in asked:
        glitch = vicon_glitches(gyro[keep], body_rates(tk, truth), valid[keep] & ~in_gap)
        repairs["vicon_glitch"] = int(np.sum(glitch & ~in_gap))
        if glitch.any():
            warnings.warn(f"{source}: {repairs['vicon_glitch']} samples where Vicon turns far faster than the "
                          "gyro are left out of scoring", DataRepairWarning, stacklevel=2)
        in_gap = in_gap | glitch
    repairs["in_gap"] = int(in_gap.sum())
    return Prepared(dataset.number, tk - tk[0], tk, gyro[keep], accel[keep], truth, in_gap,
                    np.flatnonzero(keep), repairs, valid[keep], offset)
