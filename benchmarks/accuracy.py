"""Accuracy against Vicon of every method on every training set, and the alpha sweep behind DEFAULT_ALPHA.

    python benchmarks/accuracy.py [--data ROOT] [--sweep]

Prints, per set, the mean tilt error and mean rotation error (degrees) of gyro
integration, accelerometer tilt, the complementary filter (rotation form) and its
per-axis Euler form. With ``--sweep``, the mean tilt error of the complementary
filter for alpha = 0.90 ... 0.995 on every set and on average: one alpha for all sets.
"""
import argparse
import warnings

import numpy as np

from alohamora_lib import DEFAULT_ALPHA, complementary_euler, data, metrics, prepare
from alohamora_lib.filters import complementary_from_gyro, time_constant
from alohamora_lib.pipeline import initial_attitude, run_estimators

SWEEP = (0.90, 0.92, 0.93, 0.94, 0.95, 0.96, 0.97, 0.98, 0.99, 0.995)


def training_sets(root):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return [prepare(data.load_dataset(d.number, root)) for d in data.find_datasets(root) if d.has_vicon]


def table(sets):
    print(f"Mean tilt / rotation error against Vicon (deg), alpha = {DEFAULT_ALPHA}")
    names = ("gyro", "accel", "complementary", "complementary_euler")
    print(f"{'set':>4} " + " ".join(f"{n:>22}" for n in names))
    rows = []
    for prep in sets:
        est = run_estimators(prep, DEFAULT_ALPHA)
        est["complementary_euler"] = complementary_euler(prep.t, prep.gyro, prep.accel, DEFAULT_ALPHA,
                                                         initial_attitude(prep))
        row = [(metrics.tilt_error(est[n], prep.truth, prep.in_gap).mean(),
                metrics.rotation_error(est[n], prep.truth, prep.in_gap).mean()) for n in names]
        rows.append(row)
        print(f"{prep.number:>4} " + " ".join(f"{a:>12.2f} / {b:>7.1f}" for a, b in row))
    mean = np.mean(rows, axis=0)
    print(f"{'mean':>4} " + " ".join(f"{a:>12.2f} / {b:>7.1f}" for a, b in mean))


def sweep(sets):
    print("\nAlpha sweep: mean tilt error of the complementary filter (deg)")
    print(f"{'alpha':>6} {'tau s':>6} " + " ".join(f"{'set ' + str(p.number):>7}" for p in sets) + "    mean")
    gyro = {p.number: run_estimators(p, 1.0)["gyro"] for p in sets}
    best = None
    for alpha in SWEEP:
        errs = [metrics.tilt_error(complementary_from_gyro(gyro[p.number], p.accel, alpha), p.truth,
                                   p.in_gap).mean() for p in sets]
        mean = float(np.mean(errs))
        best = min(best or (mean, alpha), (mean, alpha))
        print(f"{alpha:>6} {time_constant(alpha):>6.2f} " + " ".join(f"{e:>7.2f}" for e in errs) + f" {mean:>7.3f}")
    print(f"best alpha on these sets: {best[1]} (mean {best[0]:.3f} deg); DEFAULT_ALPHA = {DEFAULT_ALPHA}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: $ALOHAMORA_DATA, data/course/, default data)")
    parser.add_argument("--sweep", action="store_true", help="also sweep alpha")
    args = parser.parse_args()
    sets = training_sets(args.data)
    table(sets)
    if args.sweep:
        sweep(sets)


if __name__ == "__main__":
    main()
