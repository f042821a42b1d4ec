"""``load_recording`` on a long CSV: time and peak memory against the file's size.

A CSV in the library's own format (``t[s]``, gyro in rad/s, accelerometer in m/s², 100 Hz by
default) is written into a temporary folder: a simulated recording of a tumbling consumer IMU
(``synthetic.simulate_imu``), its block of samples repeated with the clock running on, until the
file has ``--rows`` rows. It is then loaded in a fresh process, whose peak resident memory
(``ru_maxrss``), wall time and CPU time are printed beside the file's size::

    python benchmarks/long_csv.py                      # 10 million rows (1.3 GB; needs ~5 GB of disk and RAM)
    python benchmarks/long_csv.py --rows 1000000       # a tenth of it
    python benchmarks/long_csv.py --rows 1000000 --estimate   # also `estimate --recording`, end to end

The targets, for reading: peak memory at most 3 times the file's size or :data:`FIXED_BOUND`, whichever
is larger (the interpreter with numpy, scipy and the library alone peaks at about 110 MB), and at most
2 minutes. ``--estimate`` also runs the command line on the file in a fresh process (every estimator,
the output written): its peak and time are printed beside, against the same targets.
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

#: The least peak memory allowed, MB, whatever the file's size: the interpreter and its libraries, then some.
FIXED_BOUND = 512

HEADER = "t[s],gyro_x[rad/s],gyro_y[rad/s],gyro_z[rad/s],accel_x[m/s^2],accel_y[m/s^2],accel_z[m/s^2]\n"


def write_long_csv(path: Path, rows: int, rate: float, block_seconds: float = 600.0) -> int:
    """Write ``rows`` samples at ``rate`` Hz to ``path``; returns its size in bytes."""
    from alohamora_lib.synthetic import CONSUMER_IMU, simulate_imu

    rec = simulate_imu(rate, block_seconds, seed=7, sensor=CONSUMER_IMU, jitter=0.0)
    block = min(len(rec), rows)
    values = [",".join(f"{v:.17g}" for v in (*g, *a)) for g, a in zip(rec.gyro[:block], rec.accel[:block], strict=True)]
    with open(path, "w") as fh:
        fh.write(HEADER)
        for start in range(0, rows, block):
            n = min(block, rows - start)
            times = (np.arange(start, start + n) / rate).tolist()
            fh.write("".join(f"{t:.6f},{v}\n" for t, v in zip(times, values[:n], strict=True)))
    return path.stat().st_size


def child(path: str, estimate: bool = False) -> None:
    """Load ``path`` (or, with ``estimate``, run ``estimate --recording`` on it) in this process and print
    ``{"samples", "wall_s", "cpu_s", "peak_mb"}`` as JSON."""
    start, cpu = time.perf_counter(), time.process_time()
    if estimate:
        from alohamora_lib.cli import main as cli

        out = Path(path).with_name("estimate.npz")
        code = cli(["estimate", "--recording", path, "--out", str(out), "--force"])
        if code:
            sys.exit(f"estimate exited with {code}")
        samples = len(np.load(out)["t"])
    else:
        from alohamora_lib.recording import load_recording

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the clock's jump between blocks: not what is measured
            samples = len(load_recording(path))
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"samples": samples, "wall_s": round(wall, 1), "cpu_s": round(cpu, 1),
                      "peak_mb": round(peak_mb)}))


def run_child(path: Path, estimate: bool) -> dict:
    """:func:`child` in a fresh process: its JSON line."""
    flags = ["--child", str(path), *(["--child-estimate"] if estimate else [])]
    proc = subprocess.run([sys.executable, __file__, *flags], capture_output=True, text=True)
    if proc.returncode:
        sys.exit(proc.stderr[-2000:])
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=10_000_000, help="samples in the CSV (default 10 million)")
    parser.add_argument("--rate", type=float, default=100.0, help="sample rate, Hz (default 100)")
    parser.add_argument("--estimate", action="store_true", help="also time `estimate --recording` end to end")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--child-estimate", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        return child(args.child, args.child_estimate)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.csv"
        began = time.perf_counter()
        size = write_long_csv(path, args.rows, args.rate)
        print(f"wrote {args.rows:,} rows at {args.rate:g} Hz: {size / 2**20:,.0f} MB "
              f"in {time.perf_counter() - began:.0f} s")
        runs = {"load_recording": run_child(path, False)}
        if args.estimate:
            runs["estimate --recording"] = run_child(path, True)
    bound = max(3 * size / 2**20, FIXED_BOUND)
    print("| what | rows | file (MB) | wall s | CPU s | peak memory (MB) | peak / file size |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for what, run in runs.items():
        print(f"| {what} | {run['samples']:,} | {size / 2**20:,.0f} | {run['wall_s']} | {run['cpu_s']} | "
              f"{run['peak_mb']:,} | {run['peak_mb'] / (size / 2**20):.2f} |")
    for what, run in runs.items():
        print(f"{what}: peak <= max(3x the file, {FIXED_BOUND} MB) = {bound:,.0f} MB "
              f"({'met' if run['peak_mb'] <= bound else 'NOT met'}), <= 120 s "
              f"({'met' if run['wall_s'] <= 120 else 'NOT met'})")


if __name__ == "__main__":
    main()
