"""Defaults on a modern IMU: the library's estimators called with nothing but the arrays, beside the peers'.

    python benchmarks/modern_imu.py [--duration 180] [--seeds 2] [--quick]

Recordings from :func:`alohamora_lib.synthetic.simulate_imu`, minutes long, at 100, 286 and
1000 Hz, for two sensors: ``GOOD_IMU`` (a calibrated modern MEMS IMU) and ``CONSUMER_IMU`` (7
times its noise and bias instability); each with rests between the motion, roll flips near
2000 deg/s, bursts of linear acceleration up to 10 g, the hand's shaking and a bias that
drifts. Compared in one process, none of them given the start attitude: ours at its defaults
(``complementary(t, gyro, accel)``), vqf's defaults (``vqf.VQF``, online), imufusion's defaults
(``imufusion.Ahrs``, gain 0.5, its start-up and acceleration rejection), and ours at the best
``tau`` of a sweep against the truth (the same other defaults). The figure is the inclination
RMSE: the RMS of the angle between the estimated and the true direction of gravity, deg.
Needs ``pip install -r benchmarks/requirements.txt`` for the peers.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from alohamora_lib import complementary, madgwick, mahony, metrics
from alohamora_lib.synthetic import CONSUMER_IMU, GOOD_IMU, simulate_imu

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peers import from_wxyz  # noqa: E402

G = 9.81
SENSORS = {"good": GOOD_IMU, "consumer": CONSUMER_IMU}
RATES = (100, 286, 1000)
TAUS = (0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0)


def rmse(est, truth) -> float:
    return float(np.sqrt(np.mean(metrics.tilt_error(est, truth) ** 2)))


def vqf_defaults(rec):
    import vqf
    f = vqf.VQF(float(np.mean(np.diff(rec.t))))
    return from_wxyz(f.updateBatch(np.ascontiguousarray(rec.gyro), np.ascontiguousarray(rec.accel))["quat6D"])


def imufusion_defaults(rec):
    import imufusion
    ahrs = imufusion.Ahrs()
    settings = imufusion.AhrsSettings()
    settings.convention = imufusion.CONVENTION_NWU
    settings.sample_rate = int(round(1.0 / float(np.mean(np.diff(rec.t)))))
    ahrs.set_settings(settings)
    gyro_deg, accel_g = np.degrees(rec.gyro), rec.accel / G
    dt = np.diff(rec.t, prepend=rec.t[0] - float(np.mean(np.diff(rec.t))))
    out = np.empty((len(rec.t), 4))
    for k in range(len(rec.t)):
        ahrs.set_sample_period(float(dt[k]))
        ahrs.update_no_magnetometer(gyro_deg[k], accel_g[k])
        out[k] = ahrs.get_quaternion()
    return from_wxyz(out)


def recordings(duration: float, seeds, rates=RATES, sensors=SENSORS):
    for sensor, spec in sensors.items():
        for rate in rates:
            for seed in seeds:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    rec = simulate_imu(rate, duration, seed=seed, sensor=spec, flips=8, pauses=5, stops=True)
                yield f"{sensor} {rate} Hz seed {seed}", sensor, rate, rec


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=180.0, help="length of each recording, s (default 180)")
    parser.add_argument("--seeds", type=int, default=2, help="motions per sensor and rate (default 2)")
    parser.add_argument("--quick", action="store_true", help="30 s, one seed, 100 Hz only (a smoke test)")
    args = parser.parse_args(argv)
    duration, seeds, rates = (30.0, [2011], (100,)) if args.quick else (args.duration, range(2011, 2011 + args.seeds),
                                                                         RATES)
    rows, timing = [], {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, sensor, rate, rec in recordings(duration, seeds, rates):
            row = {"recording": name, "sensor": sensor, "rate": rate}
            for method, run in (("ours defaults", lambda r: complementary(r.t, r.gyro, r.accel)),
                                ("vqf defaults", vqf_defaults), ("imufusion defaults", imufusion_defaults),
                                ("ours Madgwick defaults", lambda r: madgwick(r.t, r.gyro, r.accel)),
                                ("ours Mahony defaults", lambda r: mahony(r.t, r.gyro, r.accel))):
                start = time.perf_counter()
                row[method] = rmse(run(rec), rec.truth)
                timing[method] = timing.get(method, 0.0) + time.perf_counter() - start
            sweep = {tau: rmse(complementary(rec.t, rec.gyro, rec.accel, tau=tau), rec.truth) for tau in TAUS}
            best = min(sweep, key=sweep.get)
            row["ours best tau"], row["best tau"] = sweep[best], best
            rows.append(row)
            print(f"{name:<28}" + "".join(f"{row[m]:>9.3f}" for m in ("ours defaults", "vqf defaults",
                                                                      "imufusion defaults", "ours best tau"))
                  + f"   (best tau {best:g} s)", flush=True)
    methods = ("ours defaults", "vqf defaults", "imufusion defaults", "ours best tau", "ours Madgwick defaults",
               "ours Mahony defaults")
    mean = {m: float(np.mean([r[m] for r in rows])) for m in methods}
    print("\nInclination RMSE, deg, mean over the recordings:")
    print("| method | mean | " + " | ".join(f"{s} {r} Hz" for s in SENSORS for r in rates) + " |")
    print("|---|---:|" + "---:|" * (len(SENSORS) * len(rates)))
    for m in methods:
        cells = [np.mean([r[m] for r in rows if r["sensor"] == s and r["rate"] == rate]) for s in SENSORS
                 for rate in rates]
        print(f"| {m} | {mean[m]:.3f} | " + " | ".join(f"{c:.3f}" for c in cells) + " |")
    print(f"\nours defaults / vqf defaults: {mean['ours defaults'] / mean['vqf defaults']:.2f} (target <= 1.25); "
          f"/ ours at the swept best tau: {mean['ours defaults'] / mean['ours best tau']:.2f} (target <= 1.10)")
    per_rate = {rate: np.mean([r["ours defaults"] for r in rows if r["rate"] == rate]) for rate in rates}
    print("ours defaults by rate: " + ", ".join(f"{k} Hz {v:.3f}" for k, v in per_rate.items())
          + f" (largest / 100 Hz: {max(per_rate.values()) / per_rate[rates[0]]:.2f}, target <= 1.10)")
    print("wall time, s, all recordings: " + ", ".join(f"{k} {v:.1f}" for k, v in timing.items()))


if __name__ == "__main__":
    main()
