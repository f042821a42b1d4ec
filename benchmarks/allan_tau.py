"""Tau from a rest recording (lesson 09's recipe) against the tau swept on the truth, simulated IMUs.

    python benchmarks/allan_tau.py [--quick]

For each sensor (``GOOD_IMU``, ``CONSUMER_IMU``, lesson 09's mystery IMU, ``CHEAP_IMU``) and each
level of the hand's shaking (linear acceleration, m/s²): tau from 60 s of rest
(:func:`alohamora_lib.allan.tau_from_rest`), the best tau of a sweep of the complementary
filter (defaults otherwise) against the truth of a 60 s recording at 100 Hz, and the
inclination RMSE at both. Prints one row each and the ratios.
"""
from __future__ import annotations

import argparse
import warnings

import numpy as np

from alohamora_lib import DEFAULT_PARAMS, allan, complementary, metrics
from alohamora_lib.selfchecks import MYSTERY_IMU
from alohamora_lib.synthetic import CHEAP_IMU, CONSUMER_IMU, GOOD_IMU, simulate_imu

SENSORS = {"good": GOOD_IMU, "consumer": CONSUMER_IMU, "mystery": MYSTERY_IMU, "cheap": CHEAP_IMU}
SHAKES = (0.1, 0.3, 1.0, 1.47)
TAUS = np.geomspace(0.05, 10, 24)


def rmse(rec, tau: float) -> float:
    est = complementary(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.replace(tau=float(tau)), initial=rec.truth[0])
    return float(np.sqrt(np.mean(metrics.tilt_error(est, rec.truth) ** 2)))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one sensor, one shaking level")
    args = parser.parse_args(argv)
    sensors = {"good": GOOD_IMU} if args.quick else SENSORS
    shakes = SHAKES[:1] if args.quick else SHAKES
    print("| sensor | shaking m/s² | tau from rest s | best tau s | ratio | RMSE at rest tau deg | best RMSE deg "
          "| ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, sensor in sensors.items():
            _, gyro, accel = allan.simulate_rest(sensor, 100, 60)
            tau = allan.tau_from_rest(gyro, accel, 0.01)
            for shake in shakes:
                rec = simulate_imu(100, 60, seed=2011, sensor=sensor, shake=shake)
                errs = np.array([rmse(rec, x) for x in TAUS])
                best, at = TAUS[np.argmin(errs)], rmse(rec, tau)
                print(f"| {name} | {shake:g} | {tau:.2f} | {best:.2f} | {tau / best:.2f} | {at:.3f} | "
                      f"{errs.min():.3f} | {at / errs.min():.2f} |", flush=True)


if __name__ == "__main__":
    main()
