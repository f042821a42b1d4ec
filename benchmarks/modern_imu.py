"""Defaults on a modern IMU, motion family by motion family: ours beside vqf's and imufusion's, in one process.

    python benchmarks/modern_imu.py [--duration 60] [--seeds 2] [--quick] [--learning] [--classic]

Recordings from :func:`alohamora_lib.families.simulate_family`, one line per motion family
(a) ``translation``: a hand carrying the sensor, 1-3 g at 0.5-3 Hz, no rest; (b) ``rotation``:
5-30 rad/s, no rest; (c) ``walking``: steps of 1-3 g at 1.5-3 Hz with the arm's swing; (d)
``vibration``: 20-200 Hz of 0.5-2 g; (e) ``bias_step``: the gyro bias jumps in mid-motion;
(f) ``rests``: the rotation with flips, bursts and rests of ``simulate_imu`` — at 100, 286
and 1000 Hz, for ``GOOD_IMU`` and ``CONSUMER_IMU``, the same motion and the same sensor noise at
every rate (``same_noise``: with a noise drawn per rate, a line moves by up to 12 % between rates on
two seeds by the draw alone). None of the methods is given the start attitude. Methods: ours at its
defaults (``inertial(t, gyro, accel)``, the estimator for any
IMU), vqf's defaults (``vqf.VQF``, online, C++ batch), imufusion's defaults (``imufusion.Ahrs``)
and, for reference, our classic complementary filter at its defaults. The figure is the
inclination RMSE, deg (the RMS angle between the estimated and the true gravity direction),
the mean over the seeds. Needs ``pip install -r benchmarks/requirements.txt`` for the peers.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from alohamora_lib import DEFAULT_PARAMS, complementary, inertial, madgwick, mahony, metrics
from alohamora_lib.families import FAMILIES, simulate_family
from alohamora_lib.synthetic import CONSUMER_IMU, GOOD_IMU, simulate_imu

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peers import from_wxyz  # noqa: E402

G = 9.81
SENSORS = {"good": GOOD_IMU, "consumer": CONSUMER_IMU}
RATES = (100, 286, 1000)
LETTERS = dict(zip(FAMILIES, "abcdef", strict=True))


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


METHODS = {"ours": lambda r: inertial(r.t, r.gyro, r.accel), "vqf": vqf_defaults, "imufusion": imufusion_defaults,
           "ours classic": lambda r: complementary(r.t, r.gyro, r.accel)}


def measure(duration, seeds, rates, families=FAMILIES):
    """``{(sensor, family, rate): {method: mean RMSE}}`` and ``{method: seconds}``, printing each line as it comes."""
    rows, timing = {}, dict.fromkeys(METHODS, 0.0)
    print(f"{'sensor':<9}{'family':<15}{'Hz':>5}" + "".join(f"{m:>13}" for m in METHODS) + f"{'ours/vqf':>10}")
    for sensor, spec in SENSORS.items():
        for family in families:
            for rate in rates:
                scores = {m: [] for m in METHODS}
                for seed in seeds:
                    rec = simulate_family(family, rate, duration, seed=seed, sensor=spec, same_noise=True)
                    for method, run in METHODS.items():
                        start = time.perf_counter()
                        scores[method].append(rmse(run(rec), rec.truth))
                        timing[method] += time.perf_counter() - start
                row = rows[sensor, family, rate] = {m: float(np.mean(v)) for m, v in scores.items()}
                print(f"{sensor:<9}{LETTERS[family] + ') ' + family:<15}{rate:>5}"
                      + "".join(f"{row[m]:>13.3f}" for m in METHODS) + f"{row['ours'] / row['vqf']:>10.2f}", flush=True)
    return rows, timing


def summary(rows, rates) -> None:
    """The targets: per family ours <= 1.1 x vqf, the mean <= vqf, the same answer at every rate."""
    mean = {m: float(np.mean([r[m] for r in rows.values()])) for m in METHODS}
    print("\nMean inclination RMSE over every family, sensor and rate, deg: "
          + ", ".join(f"{m} {v:.3f}" for m, v in mean.items())
          + f"\nours / vqf: {mean['ours'] / mean['vqf']:.2f} (target <= 1.0, moonshot <= 0.8)")
    worst = max(rows, key=lambda k: rows[k]["ours"] / rows[k]["vqf"])
    print(f"largest ours / vqf of a line: {rows[worst]['ours'] / rows[worst]['vqf']:.2f} ({' '.join(map(str, worst))} "
          "Hz; target <= 1.1)")
    bad = [k for k, r in rows.items() if r["ours"] > 2.0 and r["vqf"] < 1.0]
    print(f"lines worse than 2 deg where vqf stays under 1 deg: {len(bad)} {bad if bad else ''}")
    if len(rates) > 1:
        by_rate = {r: np.mean([v["ours"] for (_, _, rate), v in rows.items() if rate == r]) for r in rates}
        largest = 100 * max(abs(v / by_rate[rates[0]] - 1) for v in by_rate.values())
        means = ", ".join(f"{r} Hz {v:.3f}" for r, v in by_rate.items())
        print(f"ours by rate, mean of every family and sensor: {means}"
              + f" (largest change from {rates[0]} Hz: {largest:.0f} %, target <= 10 %)")
        change = {k: rows[k]["ours"] / rows[k[0], k[1], rates[0]]["ours"] - 1 for k in rows}
        worst = max(change, key=lambda k: abs(change[k]))
        print(f"largest change of a line from its {rates[0]} Hz figure: {100 * change[worst]:+.0f} % "
              f"({' '.join(map(str, worst))} Hz; target within 10 %)")


#: ``--learning``: the inertial-frame estimator with parts of its bias learning off.
LEARNING = {"everything on": {}, "no learning in motion": {"bias_in_motion": False},
            "no learning at rest": {"bias_at_rest": False},
            "neither": {"bias_in_motion": False, "bias_at_rest": False}}


def learning(duration: float, seeds, rate: float = 100) -> None:
    """What the bias learning does, family by family (``--learning``): ours with parts of it off, at ``rate`` Hz
    on the same recordings; good then consumer sensor, families a-f."""
    print(f"inclination RMSE (deg) at {rate:g} Hz, good then consumer sensor, families a-f; mean")
    for name, change in LEARNING.items():
        params = DEFAULT_PARAMS.replace(**change)
        line = [np.mean([rmse(inertial(r.t, r.gyro, r.accel, params=params), r.truth)
                         for r in (simulate_family(f, rate, duration, seed=s, sensor=spec, same_noise=True)
                                   for s in seeds)])
                for spec in SENSORS.values() for f in FAMILIES]
        half = len(FAMILIES)
        print(f"{name:<22}" + " ".join(f"{v:.2f}" for v in line[:half]) + " | "
              + " ".join(f"{v:.2f}" for v in line[half:]) + f"   {np.mean(line):.3f}", flush=True)


TAUS = (0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0)


def recordings(duration: float, seeds, rates=RATES, sensors=SENSORS):
    for sensor, spec in sensors.items():
        for rate in rates:
            for seed in seeds:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    rec = simulate_imu(rate, duration, seed=seed, sensor=spec, flips=8, pauses=5, stops=True)
                yield f"{sensor} {rate} Hz seed {seed}", sensor, rate, rec


def classic(duration: float, seeds, rates) -> None:
    """The earlier benchmark (``--classic``): the classic filter's defaults and a sweep of its ``tau``, on
    ``simulate_imu``'s recordings with rests (``--duration 180 --seeds 2`` gives the README's older table)."""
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
            sweep = {
                tau: rmse(complementary(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.replace(tau=tau)), rec.truth)
                for tau in TAUS
            }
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




def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="length of each recording, s (default 60)")
    parser.add_argument("--seeds", type=int, default=2, help="recordings per family, sensor and rate (default 2)")
    parser.add_argument("--quick", action="store_true", help="20 s, one seed, 100 Hz only (a smoke test)")
    parser.add_argument("--learning", action="store_true",
                        help="instead: what the bias learning does, family by family (parts of it off, 100 Hz)")
    parser.add_argument("--classic", action="store_true",
                        help="the earlier benchmark instead: the classic filter's defaults and its tau sweep")
    args = parser.parse_args(argv)
    duration, seeds, rates = (20.0, [1], (100,)) if args.quick else (args.duration, range(1, 1 + args.seeds), RATES)
    if args.learning:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return learning(duration, seeds)
    if args.classic:
        return classic(180.0 if args.duration == 60.0 and not args.quick else duration,
                       [2011] if args.quick else range(2011, 2011 + args.seeds), rates)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rows, timing = measure(duration, seeds, rates)
    summary(rows, rates)
    print("wall time, s, all recordings: " + ", ".join(f"{k} {v:.1f}" for k, v in timing.items()))


if __name__ == "__main__":
    main()
