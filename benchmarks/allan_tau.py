"""Tau from a rest recording (lesson 09's recipe) against the tau swept on the truth, simulated IMUs.

    python benchmarks/allan_tau.py [--quick] [--causes]

For each sensor (``GOOD_IMU``, ``CONSUMER_IMU``, lesson 09's mystery IMU, ``CHEAP_IMU``) and each
level of the hand's shaking (linear acceleration, m/s²): tau from 60 s of rest
(:func:`alohamora_lib.allan.tau_from_rest`), the best tau of a sweep of the complementary
filter (defaults otherwise) against the truth of a 60 s recording at 100 Hz, and the
inclination RMSE at both. Prints one row each and the ratios.

``--causes`` asks what sets the swept best tau: for each sensor, the best tau of the same sweep
on recordings that differ in one error at a time: the sensor lying still (only what the rest
recording shows: white noise, a bias and its drift), the hand-held recording of lesson 09
(shaking of 0.3 m/s², bursts, flips), and that recording without its bursts of linear
acceleration, without the gyro's scale error, and without both.
"""
from __future__ import annotations

import argparse
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from alohamora_lib import DEFAULT_PARAMS, allan, complementary, metrics
from alohamora_lib.selfchecks import MYSTERY_IMU
from alohamora_lib.synthetic import CHEAP_IMU, CONSUMER_IMU, GOOD_IMU, simulate_imu

SENSORS = {"good": GOOD_IMU, "consumer": CONSUMER_IMU, "mystery": MYSTERY_IMU, "cheap": CHEAP_IMU}
SHAKES = (0.1, 0.3, 1.0, 1.47)
TAUS = np.geomspace(0.05, 10, 24)


def rmse(rec, tau: float) -> float:
    est = complementary(rec.t, rec.gyro, rec.accel, params=DEFAULT_PARAMS.replace(tau=float(tau)), initial=rec.truth[0])
    return float(np.sqrt(np.mean(metrics.tilt_error(est, rec.truth) ** 2)))


def best_tau(rec) -> float:
    """The tau of :data:`TAUS` with the smallest inclination RMSE on ``rec``, s."""
    return float(TAUS[np.argmin([rmse(rec, x) for x in TAUS])])


def still(sensor: dict):
    """A minute of ``sensor`` lying level (another draw than the rest tau comes from), with its truth."""
    t, gyro, accel = allan.simulate_rest(sensor, 100, 60, seed=7)
    return type("Still", (), {"t": t, "gyro": gyro, "accel": accel, "truth": Rotation.identity(len(t))})


def causes(sensors: dict) -> None:
    print("| sensor | tau from rest s | still | hand-held | no bursts | no scale error | neither |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, sensor in sensors.items():
        _, gyro, accel = allan.simulate_rest(sensor, 100, 60)
        cells = [f"{allan.tau_from_rest(gyro, accel, 0.01):.2f}", f"{best_tau(still(sensor)):.2f}"]
        flat = {**sensor, "scale_error": (0.0, 0.0, 0.0)}
        for s, bursts in ((sensor, 8), (sensor, 0), (flat, 8), (flat, 0)):
            cells.append(f"{best_tau(simulate_imu(100, 60, seed=2011, sensor=s, shake=0.3, bursts=bursts)):.2f}")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one sensor, one shaking level")
    parser.add_argument("--causes", action="store_true", help="what sets the best tau, one error at a time")
    args = parser.parse_args(argv)
    sensors = {"good": GOOD_IMU} if args.quick else SENSORS
    shakes = SHAKES[:1] if args.quick else SHAKES
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if args.causes:
            causes(sensors)
            return
        print("| sensor | shaking m/s² | tau from rest s | best tau s | ratio | RMSE at rest tau deg | best RMSE deg "
              "| ratio |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|")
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
