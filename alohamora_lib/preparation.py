"""From a raw course set to a :class:`~alohamora_lib.prepared.Prepared` one, in named steps.

:func:`prepare` reads as the sequence it runs: convert the counts, find the data's
faults, repair what was asked, align the truth onto the IMU clock.
"""
from __future__ import annotations

import warnings

import numpy as np

from . import validate
from .align import clean_vicon, gap_mask, overlap_mask, slerp_vicon
from .constants import ADC_FULL_SCALE
from .convert import DEFAULT_BIAS_SAMPLES, accel_to_mps2, gyro_to_rads
from .data import Dataset
from .prepared import Prepared
from .diagnostics import Dropout, gyro_dropouts
from .errors import AlohamoraDataError, DataRepairWarning
from .repair import GYRO_SCALE, MAX_OFFSET, OFFSET_STEP, rate_magnitude_lag, repairs_asked, vicon_glitches
from .rotations import body_rates


def convert_units(dataset: Dataset, bias_samples: int = DEFAULT_BIAS_SAMPLES, scale=None) -> tuple[np.ndarray, ...]:
    """Counts to ``(gyro (N, 3) rad/s, accel (N, 3) m/s², saturated (N,) bool)``; warns about clipped samples.

    Refuses a set too short for its bias and an accelerometer that does not read 1 g at rest.
    """
    source = dataset.paths.get("imu", "IMU")
    n = dataset.vals.shape[1]
    if n < bias_samples:
        raise AlohamoraDataError(f"{source}: the gyro bias needs {bias_samples} samples at rest at the start, "
                                 f"the file has {n}: record a longer still start, or pass a smaller bias_samples")
    params = dataset.paths.get("params")
    validate.validate_rest_gravity(f"{source} (with {params})" if params else source, dataset.vals,
                                    dataset.params, bias_samples)
    saturated = np.any((dataset.vals == 0) | (dataset.vals >= ADC_FULL_SCALE), axis=0)
    if saturated.any():
        warnings.warn(f"{source}: {saturated.sum()} of {saturated.size} samples have a "
                      f"channel at the ADC's limit (0 or {ADC_FULL_SCALE} counts): the motion there exceeded the "
                      "sensor's range and its readings are clipped", DataRepairWarning, stacklevel=3)
    gyro = gyro_to_rads(dataset.vals, bias_samples, scale=scale)
    return gyro, accel_to_mps2(dataset.vals, dataset.params), saturated


def find_faults(dataset: Dataset) -> list[Dropout]:
    """The gyro dropouts of the raw set (found once; they never vote on the clock offset, repaired or not)."""
    return gyro_dropouts(dataset.vals, dataset.imu_ts)


def fault_mask(n: int, dropouts: list[Dropout]) -> np.ndarray:
    """``(n,)`` bool over the raw samples: True inside any dropout."""
    mask = np.zeros(n, dtype=bool)
    for d in dropouts:
        mask[d.start:d.stop] = True
    return mask


def find_clock_offset(ts, gyro, vicon, vts, faulty) -> float:
    """Vicon clock minus IMU clock (s), by cross-correlating rate magnitudes outside faults and gaps."""
    keep = overlap_mask(ts, vts)
    tk = ts[keep]
    usable = ~faulty[keep] & ~gap_mask(vts, tk)
    return rate_magnitude_lag(tk, gyro[keep], body_rates(tk, slerp_vicon(vicon, vts, tk)), usable)[0]


def covered_samples(source, ts, vts, offset=0.0) -> np.ndarray:
    """``(N_raw,)`` bool: the IMU samples Vicon covers at ``offset``; refused when too few (:mod:`.validate`)."""
    keep = overlap_mask(ts + offset, vts)
    validate.validate_overlap(source, int(keep.sum()), ts.size, (ts[0], ts[-1]), (vts[0], vts[-1]))
    return keep


def align_truth(dataset: Dataset, gyro, faulty, asked, repairs) -> tuple:
    """Vicon cleaned, (with ``"clock"``) shifted, and SLERPed onto the IMU samples it covers.

    Returns ``(keep (N_raw,) bool, truth Rotation (N,), in_gap (N,) bool, offset s)``; counts go into ``repairs``.
    """
    ts = dataset.imu_ts
    source = str(dataset.paths.get("vicon", "Vicon"))
    vicon, vts, counts = clean_vicon(dataset.rots, dataset.vicon_ts, source)
    repairs.update(counts)
    keep = covered_samples(source, ts, vts)
    tk = ts[keep]
    validate.validate_truth_frame(source, tk, gyro[keep], slerp_vicon(vicon, vts, tk),
                                   ~faulty[keep] & ~gap_mask(vts, tk), body_rates)
    offset = 0.0
    if "clock" in asked:
        offset = find_clock_offset(ts, gyro, vicon, vts, faulty)
        validate.validate_clock_offset(source, offset, MAX_OFFSET, OFFSET_STEP)
        keep = covered_samples(source, ts, vts, offset)
    repairs["imu_outside_vicon"] = int(np.sum(~keep))
    tk = ts[keep] + offset
    return keep, slerp_vicon(vicon, vts, tk), gap_mask(vts, tk), offset


def mark_glitches(source, gyro, truth, t, valid, in_gap, repairs) -> np.ndarray:
    """``(N,)`` bool: Vicon glitches (turns far faster than a working gyro), counted and announced."""
    glitch = vicon_glitches(gyro, body_rates(t, truth), valid & ~in_gap)
    repairs["vicon_glitch"] = int(np.sum(glitch & ~in_gap))
    if glitch.any():
        warnings.warn(f"{source}: {repairs['vicon_glitch']} samples where Vicon turns far faster than the "
                      "gyro are left out of scoring", DataRepairWarning, stacklevel=3)
    return glitch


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
    asked = repairs_asked(repair)
    gyro, accel, saturated = convert_units(dataset, bias_samples, GYRO_SCALE if "scale" in asked else None)
    ts = dataset.imu_ts
    faulty = fault_mask(ts.size, find_faults(dataset))
    valid = ~faulty if "dropouts" in asked else np.ones(ts.size, dtype=bool)
    repairs = {"vicon_dropped": 0, "vicon_reorthonormalised": 0, "imu_outside_vicon": 0, "in_gap": 0,
               "imu_saturated": int(saturated.sum()), **dataset.repairs}
    if "dropouts" in asked:
        repairs["gyro_dropout"] = int(faulty.sum())
    source = str(dataset.paths.get("imu", ""))
    if not dataset.has_vicon:
        return Prepared(number=dataset.number, t=ts - ts[0], timestamps=ts, gyro=gyro, accel=accel,
                        repairs=repairs, gyro_valid=valid, source=source)
    keep, truth, in_gap, offset = align_truth(dataset, gyro, faulty, asked, repairs)
    tk = ts[keep]
    if "glitches" in asked:
        in_gap = in_gap | mark_glitches(str(dataset.paths.get("vicon", "Vicon")), gyro[keep], truth, tk,
                                        valid[keep], in_gap, repairs)
    repairs["in_gap"] = int(in_gap.sum())
    return Prepared(number=dataset.number, t=tk - tk[0], timestamps=tk, gyro=gyro[keep], accel=accel[keep],
                    truth=truth, in_gap=in_gap, imu_index=np.flatnonzero(keep), repairs=repairs,
                    gyro_valid=valid[keep], clock_offset=offset, source=source)
