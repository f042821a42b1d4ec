"""Leave-one-set-out tuning of Madgwick's beta and Mahony's (kp, ki): where the defaults come from.

    python benchmarks/tuning.py [--data ROOT]

For each filter, every gain on a fixed grid is run on every training set (start:
Vicon's first attitude, :func:`alohamora_lib.pipeline.initial_attitude`) and scored by
the mean tilt error against Vicon, Vicon gaps left out. Then, for each set in turn, the
gain with the lowest mean over the **other five** sets is chosen and scored on the held-out
set: the held-out scores estimate how well a gain tuned on other recordings does on a new
one. Finally the gain tuned on all sets is printed: that is the library's default.

The data root is chosen as everywhere (``--data``, ``$ALOHAMORA_DATA``, ``data/course/``,
the generated default data); the defaults in the library were tuned on the six course sets.
"""
import argparse
import itertools

import numpy as np

from alohamora_lib import COURSE_BETA, COURSE_KI, COURSE_KP, DEFAULT_PARAMS, madgwick, mahony
from alohamora_lib.pipeline import initial_attitude
from common import leave_one_out, mean_tilt, training_sets

BETAS = (0.0, 0.01, 0.02, 0.033, 0.05, 0.07, 0.1, 0.125, 0.15, 0.175, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.8,
         1.0, 1.5, 2.0)
KPS = (0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 7.0, 10.0, 15.0, 20.0)
KIS = (0.0, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 2.0)


def error_table(sets, params, run) -> np.ndarray:
    """``(P, S)`` mean tilt error (deg) of ``run(prep, *param)`` for every parameter and set."""
    return np.array([[mean_tilt(run(prep, *p), prep) for prep in sets] for p in params])


def report(name, sets, params, errors, fmt, default):
    print(f"\n{name}: leave-one-set-out (tuned on the other sets, scored on the held-out set)")
    print(f"{'held out':>9} {'chosen':>16} {'held-out tilt':>14}")
    folds = leave_one_out(errors)
    for prep, (best, err) in zip(sets, folds, strict=True):
        print(f"{prep.number:>9} {fmt(params[best]):>16} {err:>14.3f}")
    print(f"{'mean':>9} {'':>16} {np.mean([e for _, e in folds]):>14.3f}")
    mean = errors.mean(axis=1)
    best = int(np.argmin(mean))
    print(f"tuned on all {len(sets)} sets: {fmt(params[best])} (mean tilt {mean[best]:.3f} deg); "
          f"library default: {fmt(default)}")
    return best


def sweep_table(name, sets, params, errors, fmt):
    print(f"\n{name}: mean tilt error (deg) per set")
    print(f"{'param':>16} " + " ".join(f"{'set ' + str(p.number):>7}" for p in sets) + "    mean")
    for p, row in zip(params, errors, strict=True):
        print(f"{fmt(p):>16} " + " ".join(f"{e:>7.2f}" for e in row) + f" {row.mean():>7.3f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: $ALOHAMORA_DATA, data/course/, default data)")
    parser.add_argument("--full", action="store_true", help="print the whole Mahony (kp, ki) grid")
    args = parser.parse_args()
    sets = training_sets(args.data)
    starts = {p.number: initial_attitude(p) for p in sets}

    betas = [(b,) for b in BETAS]
    e_beta = error_table(sets, betas, lambda p, b: madgwick(p.t, p.gyro, p.accel, params=DEFAULT_PARAMS.replace(beta=b),
                                                                initial=starts[p.number]))
    sweep_table("Madgwick beta (rad/s)", sets, betas, e_beta, lambda p: f"beta={p[0]:g}")
    report("Madgwick", sets, betas, e_beta, lambda p: f"beta={p[0]:g}", (COURSE_BETA,))

    gains = list(itertools.product(KPS, KIS))
    e_gain = error_table(sets, gains, lambda p, kp, ki: mahony(p.t, p.gyro, p.accel,
                                                               params=DEFAULT_PARAMS.replace(kp=kp, ki=ki),
                                                               initial=starts[p.number]))
    fmt = lambda p: f"kp={p[0]:g} ki={p[1]:g}"  # noqa: E731
    shown = [i for i, g in enumerate(gains) if args.full or g[1] == 0.0 or g[0] == COURSE_KP]
    sweep_table("Mahony (kp 1/s, ki 1/s²): ki = 0 column and kp = default row", sets,
                [gains[i] for i in shown], e_gain[shown], fmt)
    report("Mahony", sets, gains, e_gain, fmt, (COURSE_KP, COURSE_KI))


if __name__ == "__main__":
    main()
