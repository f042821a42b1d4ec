"""Run time of every filter, ours and the peers', on the largest course set: median of 5 runs.

    python benchmarks/speed.py [--data ROOT] [--set N] [--runs 5]

The input is the **whole** IMU recording of the set (every sample, not only those inside
the Vicon range: 5,645 samples for course set 1), converted to physical units with the
library's own conversion; the start is the first accelerometer tilt. Each method is timed
with ``time.process_time`` (this process's CPU time: other work on a shared machine
disturbs it less than wall time) around one full call, after one warm-up call, and the
median of ``--runs`` calls is printed with the time per sample, and the complementary filter's time
as a fraction of imufusion's (x-io's compiled AHRS, its quaternion read at every sample),
the median ratio of ``--runs`` back-to-back pairs; the inertial-frame estimator's (the default for any
IMU) as a fraction of vqf's, with its conversion to our ``Rotation`` and without (the C++ batch alone). Missing
peers print
``peer not installed: pip install NAME`` and are skipped (see ``benchmarks/peers.py``).
"""
from __future__ import annotations

import argparse
import time
import warnings
from types import SimpleNamespace

import numpy as np

from alohamora_lib import data
from alohamora_lib.convert import accel_to_mps2, gyro_to_rads
from alohamora_lib import integrate_gyro, tilt_from_gravity

from peers import METHODS, available


class Recording(SimpleNamespace):
    """What the filters read from a ``Prepared``: ``t`` (N,) s, ``gyro`` and ``accel`` (N, 3), ``gyro_valid`` (N,)."""

    def __len__(self):
        return self.t.size


def whole_recording(root, number=None) -> tuple[int, Recording]:
    """The largest set (or set ``number``), every IMU sample, in s, rad/s and m/s²."""
    infos = [d for d in data.find_datasets(root) if number is None or d.number == number]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sets = [data.load_dataset(d.number, root) for d in infos]
    ds = max(sets, key=lambda d: d.vals.shape[1])
    n = ds.vals.shape[1]
    return ds.number, Recording(t=ds.imu_ts - ds.imu_ts[0], gyro=gyro_to_rads(ds.vals),
                                accel=accel_to_mps2(ds.vals, ds.params), gyro_valid=np.ones(n, dtype=bool))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: $ALOHAMORA_DATA, data/course/, default data)")
    parser.add_argument("--set", type=int, help="set number (default: the one with the most samples)")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    number, rec = whole_recording(args.data, args.set)
    n = len(rec)
    start = tilt_from_gravity(rec.accel[:1])[0]
    methods = {"ours integrate_gyro": lambda p, s: integrate_gyro(p.t, p.gyro, initial=s)}
    methods.update(available(METHODS))
    if "vqf online" in methods:  # the C++ batch call alone: no conversion to a Rotation, no heading alignment
        methods["vqf C++ batch only"] = vqf_batch_only
    print(f"set {number}: {n} samples, median of {args.runs} runs")
    width = max(map(len, methods)) + 2
    print(f"{'method':<{width}}{'ms':>8}{'us/sample':>11}")
    medians = {}
    for name, fn in methods.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fn(rec, start)  # warm-up (imports, caches)
            medians[name] = 1e3 * float(np.median([cpu_seconds(fn, rec, start) for _ in range(args.runs)]))
        print(f"{name:<{width}}{medians[name]:>8.1f}{1e3 * medians[name] / n:>11.2f}")
    # the peers to keep up with: imufusion (compiled, its attitude read at every step) for the classic filter,
    # vqf's C++ batch for the default estimator (targets: <= 0.9 and <= 3)
    for peer, names in (("imufusion Ahrs", ("ours complementary", "ours complementary defaults")),
                        ("vqf online", ("ours inertial",)), ("vqf C++ batch only", ("ours inertial",))):
        if peer not in methods:
            continue
        for name in names:
            ratios = [cpu_seconds(methods[name], rec, start) / cpu_seconds(methods[peer], rec, start)
                      for _ in range(args.runs)]
            print(f"{name} / {peer}: {np.median(ratios):.2f} (median of {args.runs} back-to-back pairs)")


def vqf_batch_only(rec, start):
    """``vqf.VQF(...).updateBatch`` alone: the peer's compiled time, its quaternions left as they come."""
    import vqf
    return vqf.VQF(float(np.mean(np.diff(rec.t)))).updateBatch(np.ascontiguousarray(rec.gyro),
                                                             np.ascontiguousarray(rec.accel))


def cpu_seconds(fn, rec, start) -> float:
    """CPU time of one call, s: less disturbed than wall time by other work on a shared machine."""
    t0 = time.process_time()
    fn(rec, start)
    return time.process_time() - t0

if __name__ == "__main__":
    main()
