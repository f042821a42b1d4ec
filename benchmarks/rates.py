"""One time constant, any rate: the complementary filter on the same motion sampled at 50-1000 Hz.

    python benchmarks/rates.py [--duration 60] [--seeds 3]

The motion and sensor are :func:`alohamora_lib.synthetic.simulate_imu`'s (a cheap,
uncalibrated MEMS IMU with a ±2000 deg/s gyro, roll flips past 20 rad/s, bursts of linear
acceleration up to 10 g, a drifting bias); the noise is a density, so faster sampling
means noisier samples, as in a real sensor. Every filter starts from the true attitude.
Columns: mean tilt error (deg) of the filter at this cheap sensor's own time constant
(``tau = COURSE_TAU`` = 0.245 s at every rate, the gyro bias as given: the defaults, 2 s with
the bias learnt, are for a calibrated IMU, ``benchmarks/modern_imu.py --classic``),
of the old per-sample weight (alpha = 0.96 at every rate: tau = 0.96 dt / 0.04, which is
the default only at 100 Hz), of the default without its acceleration gate, of gyro
integration and of accelerometer tilt. Then: which tau is best for the cheap and for a
calibrated IMU (``GOOD_IMU``), at 100 Hz — how to choose tau for your sensor.
"""
import argparse
import warnings

import numpy as np

from alohamora_lib import COURSE_PARAMS, COURSE_TAU, accel_tilt, complementary, integrate_gyro, metrics
from alohamora_lib.synthetic import GOOD_IMU, simulate_imu

RATES = (50, 100, 200, 400, 1000)
TAUS = (0.06, 0.12, 0.24, 0.5, 1.0, 2.0, 4.0, 8.0)


def tilt(est, rec) -> float:
    return float(metrics.tilt_error(est, rec.truth).mean())


def methods(rec):
    start = rec.truth[0]
    dt = float(np.median(np.diff(rec.t)))
    cheap = COURSE_PARAMS  # the cheap sensor's own time constant, COURSE_TAU, the bias as given
    return {
        "tau default": complementary(rec.t, rec.gyro, rec.accel, params=cheap, initial=start),
        "alpha 0.96/sample": complementary(rec.t, rec.gyro, rec.accel, params=cheap.with_alpha(0.96, dt),
                                           initial=start),
        "no gate": complementary(rec.t, rec.gyro, rec.accel, params=cheap.replace(gate=None), initial=start),
        "gyro": integrate_gyro(rec.t, rec.gyro, initial=start),
        "accel": accel_tilt(rec.t, rec.gyro, rec.accel, initial=start),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="length of each recording, s")
    parser.add_argument("--seeds", type=int, default=3, help="motions averaged over")
    args = parser.parse_args()
    seeds = range(2011, 2011 + args.seeds)
    table = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the flips pass 20 rad/s on purpose
        for rate in RATES:
            rows = [{k: tilt(v, rec) for k, v in methods(rec).items()}
                    for rec in (simulate_imu(rate, args.duration, seed=s) for s in seeds)]
            table[rate] = {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}
    names = list(table[RATES[0]])
    print(f"Mean tilt error (deg), {args.seeds} motions of {args.duration:g} s, default tau = {COURSE_TAU} s")
    print(f"{'rate Hz':>8}" + "".join(f"{n:>19}" for n in names))
    for rate, row in table.items():
        print(f"{rate:>8}" + "".join(f"{row[n]:>19.3f}" for n in names))
    ref = table[100]["tau default"]
    spread = max(abs(row["tau default"] / ref - 1) for row in table.values())
    beats = all(row["tau default"] < row["alpha 0.96/sample"] for r, row in table.items() if r != 100)
    print(f"default filter: largest departure from its 100 Hz figure {100 * spread:.1f} % "
          f"({'within' if spread <= 0.10 else 'NOT within'} 10 %); "
          f"{'beats' if beats else 'does NOT beat'} the per-sample alpha at every rate but 100 Hz")

    print("\nChoosing tau: mean tilt error (deg) at 100 Hz against tau (s)")
    print(f"{'sensor':>10}" + "".join(f"{tau:>8g}" for tau in TAUS) + "    best")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for label, sensor in (("cheap", None), ("good", GOOD_IMU)):
            recs = [simulate_imu(100, args.duration, seed=s, sensor=sensor) for s in seeds]
            errs = [np.mean([tilt(complementary(r.t, r.gyro, r.accel, params=COURSE_PARAMS.replace(tau=tau),
                                                   initial=r.truth[0]), r)
                             for r in recs])
                    for tau in TAUS]
            print(f"{label:>10}" + "".join(f"{e:>8.3f}" for e in errs) + f"{TAUS[int(np.argmin(errs))]:>8g}")


if __name__ == "__main__":
    main()
