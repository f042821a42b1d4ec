"""``report`` on long recordings: time and peak memory at several lengths.

One training set repeated K times end to end (its clock shifted each time) makes a long
recording in the course layout; ``make_report`` runs on it, with its default animation, in
a fresh process per length, so that each peak resident memory (``ru_maxrss``) is that
length's alone; then again without the animation, so that the animation's share shows.
That share must not grow with K (frames stream to ffmpeg), nor the figure's (drawn from at
most ``report.MAX_PLOTTED`` samples per line); what remains grows with the recording itself
(the arrays and the estimates)::

    python benchmarks/long_recording.py --data PATH/TO/course-data --repeats 10 25 50

(default data without ``--data``: set 1 of the generated data, 2900 samples).
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import scipy.io


def long_copy(source: Path, number: int, repeats: int, folder: Path) -> int:
    """Write set ``number`` of ``source`` repeated ``repeats`` times as set 1 of ``folder``; returns its samples."""
    imu = scipy.io.loadmat(source / "Train" / "IMU" / f"imuRaw{number}.mat")
    vic = scipy.io.loadmat(source / "Train" / "Vicon" / f"viconRot{number}.mat")
    its, vts = imu["ts"].ravel(), vic["ts"].ravel()
    span = max(its[-1], vts[-1]) - min(its[0], vts[0]) + 0.01
    shifts = np.arange(repeats) * span
    for sub in ("Train/IMU", "Train/Vicon"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    (folder / "IMUParams.mat").write_bytes((source / "IMUParams.mat").read_bytes())
    scipy.io.savemat(folder / "Train/IMU/imuRaw1.mat",
                     {"vals": np.tile(imu["vals"], repeats), "ts": (its[None] + shifts[:, None]).reshape(1, -1)})
    scipy.io.savemat(folder / "Train/Vicon/viconRot1.mat",
                     {"rots": np.tile(vic["rots"], repeats), "ts": (vts[None] + shifts[:, None]).reshape(1, -1)})
    return imu["vals"].shape[1] * repeats


def child(folder: str, out: str, animation: str) -> None:
    """Run the report in this process and print ``{"seconds", "peak_mb", "files"}`` as JSON."""
    from alohamora_lib.report import make_report

    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        make_report(out, folder, progress=False, animation=animation == "animation")
    seconds = time.perf_counter() - start
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    files = sorted(p.name for p in Path(out).iterdir() if not p.name.startswith("."))
    print(json.dumps({"seconds": round(seconds, 1), "peak_mb": round(peak_mb), "files": files}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, help="course data folder (default: the generated default data)")
    parser.add_argument("--set", type=int, default=1, help="training set to repeat (default 1)")
    parser.add_argument("--repeats", type=int, nargs="+", default=[10, 25, 50])
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        return child(*args.child)
    source = args.data or Path(__file__).resolve().parent.parent / "data"
    print(f"report on set {args.set} of {source} repeated K times; peak memory is the process's resident peak")
    print("| repeats | samples | seconds | peak memory (MB) | without animation: s | MB | the animation's MB |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for k in args.repeats:
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp) / "data"
            n = long_copy(source, args.set, k, folder)
            runs = []
            for mode in ("animation", "none"):
                proc = subprocess.run([sys.executable, __file__, "--child", str(folder), str(Path(tmp) / mode), mode],
                                      capture_output=True, text=True)
                if proc.returncode:
                    sys.exit(f"report failed at {k} repeats:\n{proc.stderr}")
                runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
            full, bare = runs
            print(f"| {k} | {n} | {full['seconds']} | {full['peak_mb']} | {bare['seconds']} | {bare['peak_mb']} | "
                  f"{full['peak_mb'] - bare['peak_mb']} |", flush=True)


if __name__ == "__main__":
    main()
