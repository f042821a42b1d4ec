"""Accuracy against Vicon of every method of ours on every training set; the alpha choices; the gyro calibration.

    python benchmarks/accuracy.py [--data ROOT] [--sweep] [--repair] [--calibrate]

Prints, per set, the mean tilt error and mean rotation error (degrees) of gyro
integration, accelerometer tilt, the complementary filter (rotation form, and offline),
its per-axis Euler form, Madgwick and Mahony. ``--repair``: the same on repaired inputs
(``prepare(..., repair=True)``), and alpha chosen leave-one-set-out. ``--sweep``: the
complementary filter's mean tilt error for a range of alpha on every set. ``--calibrate``:
the gyro scale fitted against Vicon (the library's ``GYRO_SCALE``), per set and pooled.
``--peers``: also the peers (ahrs, imufusion, vqf; ``benchmarks/peers.py``) on the same
inputs, at their defaults and with one gain tuned leave-one-set-out.
"""
import argparse

import numpy as np

from alohamora_lib import COURSE_ALPHA, COURSE_PARAMS, ESTIMATORS, metrics
from alohamora_lib.estimators import complementary_from_gyro, integrate_gyro, time_constant
from alohamora_lib.pipeline import initial_attitude, run_estimators
from alohamora_lib.repair import REPAIRED_ALPHA, fit_gyro_scale
from alohamora_lib.rotations import body_rates
from common import leave_one_out, training_sets

SWEEP = (0.90, 0.92, 0.93, 0.94, 0.95, 0.96, 0.97, 0.98, 0.985, 0.99, 0.992, 0.994, 0.996)
#: Every estimator of the registry but the naive Euler-rate integration (it is not a filter).
NAMES = tuple(n for n in ESTIMATORS if n != "gyro_euler")


def estimates(prep, alpha):
    return run_estimators(prep, NAMES, params=COURSE_PARAMS.with_alpha(alpha))


def table(sets, alpha, title):
    print(f"{title}: mean tilt / rotation error against Vicon (deg), alpha = {alpha}")
    print(f"{'set':>4} " + " ".join(f"{n[:15]:>15}" for n in NAMES))
    rows = []
    for prep in sets:
        est = estimates(prep, alpha)
        row = [(metrics.tilt_error(est[n], prep.truth, prep.in_gap).mean(),
                metrics.rotation_error(est[n], prep.truth, prep.in_gap).mean()) for n in NAMES]
        rows.append(row)
        print(f"{prep.number:>4} " + " ".join(f"{a:>7.2f} /{b:>6.1f}" for a, b in row))
    print(f"{'mean':>4} " + " ".join(f"{a:>7.2f} /{b:>6.1f}" for a, b in np.mean(rows, axis=0)))


def sweep(sets, title):
    print(f"\n{title}: mean tilt error of the complementary filter (deg) against alpha")
    print(f"{'alpha':>6} {'tau s':>6} " + " ".join(f"{'set ' + str(p.number):>7}" for p in sets) + "    mean")
    gyro = {p.number: integrate_gyro(p.t, p.gyro, initial=initial_attitude(p), valid=p.gyro_valid) for p in sets}
    errors = np.array([[metrics.tilt_error(complementary_from_gyro(p.t, gyro[p.number], p.accel,
                                                                   params=COURSE_PARAMS.with_alpha(a),
                                                                   valid=p.gyro_valid),
                                           p.truth, p.in_gap).mean() for p in sets] for a in SWEEP])
    for a, errs in zip(SWEEP, errors, strict=True):
        print(f"{a:>6} {time_constant(a):>6.2f} " + " ".join(f"{e:>7.2f}" for e in errs) + f" {errs.mean():>7.3f}")
    held = []
    for p, (k, err) in zip(sets, leave_one_out(errors), strict=True):  # choose alpha on the others, score this one
        held.append(err)
        print(f"  leave set {p.number} out: alpha {SWEEP[k]} -> set {p.number} scores {err:.2f} deg")
    print(f"  leave-one-set-out mean: {np.mean(held):.3f} deg; "
          f"best single alpha on all sets: {SWEEP[int(np.argmin(errors.mean(axis=1)))]}")


def calibrate(root):
    sets = training_sets(root, repair={"dropouts", "clock", "glitches"})
    pairs = [(p.gyro, body_rates(p.t, p.truth), p.t, p.gyro_valid & ~p.in_gap) for p in sets]
    scale, per_set = fit_gyro_scale(pairs)
    print("\nGyro scale (true rate / handout rate) fitted against Vicon, [x, y, z]:")
    for p, s in zip(sets, per_set, strict=True):
        print(f"  set {p.number}: {np.round(s, 3)}")
    print(f"  all sets: {np.round(scale, 3)} (spread x {np.ptp(per_set[:, 0]):.3f}, y {np.ptp(per_set[:, 1]):.3f}, "
          f"z {np.ptp(per_set[:, 2]):.3f})")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: $ALOHAMORA_DATA, data/course/, default data)")
    parser.add_argument("--sweep", action="store_true", help="also sweep alpha (leave-one-set-out choice)")
    parser.add_argument("--repair", action="store_true", help="also on repaired inputs")
    parser.add_argument("--calibrate", action="store_true", help="fit the gyro scale against Vicon")
    parser.add_argument("--peers", action="store_true", help="also the peer libraries, on the same inputs")
    args = parser.parse_args()
    raw = training_sets(args.data)
    table(raw, COURSE_ALPHA, "Inputs as they come")
    if args.sweep:
        sweep(raw, "Inputs as they come")
    if args.repair:
        fixed = training_sets(args.data, repair=True)
        print()
        table(fixed, REPAIRED_ALPHA, "Repaired inputs (dropouts, scale, clock, glitches)")
        if args.sweep:
            sweep(fixed, "Repaired inputs")
    if args.calibrate:
        calibrate(args.data)
    if args.peers:
        import peers
        for repaired in (False, True) if args.repair else (False,):
            if repaired:
                peers.ALPHA["value"] = REPAIRED_ALPHA
            sets = peers.training_sets(args.data, repaired)
            methods = peers.available()
            print(f"\nPeers beside ours, {'repaired' if repaired else 'raw'} inputs")
            peers.print_tables(sets, peers.run_all(sets, methods))
            for name, (held, _chosen, key) in peers.tune(sets, methods).items():
                print(f"  {name} tuned leave-one-set-out ({key}): held-out mean tilt {np.mean(held):.2f} deg")


if __name__ == "__main__":
    main()
