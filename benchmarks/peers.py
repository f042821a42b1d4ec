"""Our filters beside other open-source IMU attitude filters, on the same inputs, scored the same way.

    python benchmarks/peers.py [--data ROOT] [--repair]

With ``--repair`` every method gets the same repaired inputs (``prepare(..., repair=True)``:
gyro dropouts set to zero rate, gyro scale, clock offset, Vicon glitches left out of
scoring) and our complementary filter runs at ``REPAIRED_ALPHA``.

Peers (each optional; a missing one prints ``peer not installed: pip install NAME`` and is
skipped): ``ahrs`` (Madgwick, Mahony, Complementary, EKF), ``imufusion`` (x-io's Fusion AHRS)
and ``vqf`` (VQF, offline and online). A scratch environment for them::

    python3 -m venv /tmp/peervenv && /tmp/peervenv/bin/pip install ahrs imufusion vqf -e .

Every method gets the same :class:`~alohamora_lib.prepared.Prepared` arrays (gyro in rad/s
and accelerometer in m/s², body frame, accelerometer pointing **up** at rest), the same
start (Vicon's first attitude) where the peer accepts one, and one parameter set for all
sets: the peers' own defaults. Outputs are converted to our convention (body-to-world
scipy :class:`~scipy.spatial.transform.Rotation`, world z up, scalar-last quaternions).

Conventions found (checked on the quiet start of every set by :func:`quiet_start_check`):

* **ahrs** quaternions are scalar-first ``[w, x, y, z]`` and map body to world. Its
  Madgwick, Mahony and EKF (``frame='NED'``, the default) all expect the accelerometer
  to read +g along the world's +z axis at rest, i.e. our "up" convention: our arrays go in
  as they are and ``q0`` is our start. (The EKF's ``'NED'`` label only selects
  ``a_ref = [0, 0, +1]``.) ``ahrs.filters.Complementary`` without a magnetometer filters
  roll and pitch per axis (as our ``complementary_euler``) and sets yaw to 0 after the
  first sample, ignoring the z gyro: its heading is held at the start's, so its rotation
  error is not comparable.
* **imufusion** takes gyro in deg/s and accelerometer in g; with ``CONVENTION_NWU`` (the
  default, z up) its quaternion ``[w, x, y, z]`` maps sensor to earth: our convention.
  ``set_quaternion`` gives it our start; ``skip_startup`` stops its 3-s initialisation ramp
  from overriding it.
* **vqf** uses ENU (z up), rad/s and m/s², accelerometer +g up at rest, scalar-first
  quaternions sensor-to-earth: our convention. It takes no initial attitude: it starts
  from the first accelerometer sample with yaw 0, so its heading is turned once, by a
  constant rotation about world z, to Vicon's first heading (tilt is unaffected).

Per-peer timing conventions: ahrs and VQF take one fixed sample period, ``1/fs`` with
``fs = 1/mean(dt)``; imufusion and ours take each sample's own ``dt``.
"""
from __future__ import annotations

import argparse
import importlib
import time
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from alohamora_lib import (COURSE_ALPHA, COURSE_PARAMS, GRAVITY as G, complementary, complementary_offline, inertial,
                           madgwick, mahony, metrics)
from alohamora_lib.repair import REPAIRED_ALPHA
from alohamora_lib.pipeline import initial_attitude
import common

QUIET = 300       # samples at the start of every set during which the IMU lies still


# --- conversions -----------------------------------------------------------------------------

def from_wxyz(q: np.ndarray) -> Rotation:
    """Scalar-first ``(N, 4)`` ``[w, x, y, z]`` quaternions to a scipy Rotation (scalar-last inside)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    return Rotation.from_quat(q[:, [1, 2, 3, 0]])


def to_wxyz(rot: Rotation) -> np.ndarray:
    """A single scipy Rotation as a scalar-first ``[w, x, y, z]`` array."""
    x, y, z, w = rot.as_quat()
    return np.array([w, x, y, z])


def align_heading(est: Rotation, start: Rotation) -> Rotation:
    """Turn the whole estimate about world z so that its first heading is ``start``'s (tilt unchanged)."""
    x, y, z, w = (start * est[0].inv()).as_quat()
    twist = 2 * np.arctan2(z, w)  # the part of the offset about world up (swing-twist)
    return Rotation.from_rotvec([0.0, 0.0, twist]) * est


def _rate(prep) -> float:
    return 1.0 / float(np.mean(np.diff(prep.t)))


def _need(package: str):
    try:
        return importlib.import_module(package)
    except ImportError:
        return None


# --- ours ------------------------------------------------------------------------------------

ALPHA = {"value": COURSE_ALPHA}  # REPAIRED_ALPHA with --repair


def course_params():
    """The course rig's parameters at this run's alpha."""
    return COURSE_PARAMS.with_alpha(ALPHA["value"])


def ours_complementary(prep, start):
    return complementary(prep.t, prep.gyro, prep.accel, params=course_params(), initial=start, valid=prep.gyro_valid)


def ours_complementary_defaults(prep, start):
    """The library's defaults (tau 2 s, the gyro bias learned as it goes): what a user gets."""
    return complementary(prep.t, prep.gyro, prep.accel, initial=start, valid=prep.gyro_valid)


def ours_complementary_offline(prep, start):
    return complementary_offline(prep.t, prep.gyro, prep.accel, params=course_params(), initial=start,
                                 valid=prep.gyro_valid)


def ours_complementary_rest_bias(prep, start):
    return complementary(prep.t, prep.gyro, prep.accel, params=course_params().replace(bias="rest"), initial=start,
                         valid=prep.gyro_valid)


def ours_inertial(prep, start):
    """The inertial-frame estimator at its defaults (for any IMU): what ``estimate --recording`` names first."""
    return inertial(prep.t, prep.gyro, prep.accel, initial=start, valid=prep.gyro_valid)


def ours_inertial_own_start(prep, start):
    """The same, started as vqf is (from the first accelerometer sample, not Vicon's attitude), its heading
    then aligned to the start as vqf's: the like-for-like comparison with vqf at its defaults."""
    return align_heading(inertial(prep.t, prep.gyro, prep.accel, valid=prep.gyro_valid), start)


def ours_madgwick(prep, start):
    return madgwick(prep.t, prep.gyro, prep.accel, params=COURSE_PARAMS, initial=start)


def ours_mahony(prep, start):
    return mahony(prep.t, prep.gyro, prep.accel, params=COURSE_PARAMS, initial=start)


# --- peers -----------------------------------------------------------------------------------

def ahrs_madgwick(prep, start, gain=0.033):
    """``ahrs.filters.Madgwick``, IMU form, default gain 0.033."""
    from ahrs.filters import Madgwick
    return from_wxyz(Madgwick(gyr=prep.gyro, acc=prep.accel, frequency=_rate(prep), q0=to_wxyz(start),
                              gain=gain).Q)


def ahrs_mahony(prep, start, k_P=1.0):
    """``ahrs.filters.Mahony``, defaults k_P = 1, k_I = 0.3."""
    from ahrs.filters import Mahony
    return from_wxyz(Mahony(gyr=prep.gyro, acc=prep.accel, frequency=_rate(prep), q0=to_wxyz(start), k_P=k_P).Q)


def ahrs_complementary(prep, start, gain=0.9):
    """``ahrs.filters.Complementary``, default gyro weight 0.9, per-axis Euler form; start as ZYX angles."""
    from ahrs.filters import Complementary
    from alohamora_lib.rotations import euler_zyx
    f = Complementary(gyr=prep.gyro, acc=prep.accel, frequency=_rate(prep), w0=euler_zyx(start)[0], gain=gain)
    return align_heading(from_wxyz(f.Q), start)  # its yaw is 0 after the first sample: hold the start's


def ahrs_ekf(prep, start):
    """``ahrs.filters.EKF``, IMU form, default noises, ``frame='NED'`` (a_ref = +z: our 'up')."""
    from ahrs.filters import EKF
    return from_wxyz(EKF(gyr=prep.gyro, acc=prep.accel, frequency=_rate(prep), q0=to_wxyz(start)).Q)


def imufusion_ahrs(prep, start, gain=0.5):
    """x-io ``imufusion.Ahrs`` with its default settings (gain 0.5), NWU, per-sample dt."""
    import imufusion
    ahrs = imufusion.Ahrs()
    settings = imufusion.AhrsSettings()
    settings.gain = gain
    settings.convention = imufusion.CONVENTION_NWU
    settings.sample_rate = _rate(prep)
    ahrs.set_settings(settings)
    ahrs.skip_startup()
    ahrs.set_quaternion(to_wxyz(start))
    gyro_deg = np.degrees(prep.gyro)
    accel_g = prep.accel / G
    dt = np.diff(prep.t, prepend=prep.t[0]).tolist()
    out = np.empty((len(prep), 4))
    out[0] = ahrs.get_quaternion()
    for k in range(1, len(prep)):
        ahrs.set_sample_period(dt[k])
        ahrs.update_no_magnetometer(gyro_deg[k], accel_g[k])
        out[k] = ahrs.get_quaternion()
    return from_wxyz(out)


def vqf_offline(prep, start, tauAcc=3.0):
    """``vqf.offlineVQF`` (acausal, with bias estimation), default parameters; heading aligned to the start."""
    import vqf
    gyr = np.ascontiguousarray(prep.gyro)
    acc = np.ascontiguousarray(prep.accel)
    out = vqf.offlineVQF(gyr, acc, None, 1.0 / _rate(prep), {"tauAcc": tauAcc})
    return align_heading(from_wxyz(out["quat6D"]), start)


def vqf_online(prep, start, tauAcc=3.0):
    """``vqf.VQF`` (causal, C++), default parameters, ``updateBatch``; heading aligned to the start."""
    import vqf
    f = vqf.VQF(1.0 / _rate(prep), tauAcc=tauAcc)
    out = f.updateBatch(np.ascontiguousarray(prep.gyro), np.ascontiguousarray(prep.accel))
    return align_heading(from_wxyz(out["quat6D"]), start)


#: name -> (package it needs or None for ours, function(prep, start) -> Rotation)
METHODS = {
    "ours complementary": (None, ours_complementary),
    "ours complementary defaults": (None, ours_complementary_defaults),
    "ours complementary offline": (None, ours_complementary_offline),
    "ours compl. rest bias": (None, ours_complementary_rest_bias),
    "ours inertial": (None, ours_inertial),
    "ours inertial, own start": (None, ours_inertial_own_start),
    "ours madgwick": (None, ours_madgwick),
    "ours mahony": (None, ours_mahony),
    "ahrs Madgwick": ("ahrs", ahrs_madgwick),
    "ahrs Mahony": ("ahrs", ahrs_mahony),
    "ahrs Complementary": ("ahrs", ahrs_complementary),
    "ahrs EKF": ("ahrs", ahrs_ekf),
    "imufusion Ahrs": ("imufusion", imufusion_ahrs),
    "vqf offline": ("vqf", vqf_offline),
    "vqf online": ("vqf", vqf_online),
}


def available(methods=METHODS) -> dict:
    """The methods whose package imports; prints one 'peer not installed' line per missing package."""
    out, missing = {}, []
    for name, (package, fn) in methods.items():
        if package is not None and _need(package) is None:
            if package not in missing:
                missing.append(package)
                print(f"peer not installed: pip install {package}")
            continue
        out[name] = fn
    return out


def training_sets(root, repair=False):
    """The training sets, prepared; with ``repair``, repaired and with the gyro zeroed in its dropouts."""
    return common.training_sets(root, repair, coast=True)


def quiet_start_check(prep, est: Rotation) -> float:
    """Mean tilt error (deg) over the first :data:`QUIET` samples (the IMU lies still): a frame check.

    A wrong frame, quaternion order or gravity sign shows here as tens of degrees; a right
    one as the accelerometer's own 0.2-0.5 degrees.
    """
    n = min(QUIET, len(prep))
    return float(metrics.tilt_error(est[:n], prep.truth[:n], prep.in_gap[:n]).mean())


#: One gain per peer, swept for leave-one-set-out tuning (``--tune``); the peer's default is in each grid.
GRIDS = {
    "ahrs Madgwick": ("gain", (0.01, 0.033, 0.1, 0.2, 0.4)),
    "ahrs Mahony": ("k_P", (0.3, 1.0, 2.0, 4.0, 8.0)),
    "ahrs Complementary": ("gain", (0.8, 0.9, 0.95, 0.98, 0.99)),
    "imufusion Ahrs": ("gain", (0.1, 0.25, 0.5, 1.0, 2.0)),
    "vqf offline": ("tauAcc", (0.5, 1.0, 2.0, 3.0, 6.0)),
    "vqf online": ("tauAcc", (0.5, 1.0, 2.0, 3.0, 6.0)),
}


def tune(sets, methods):
    """Leave one set out over :data:`GRIDS`: ``{name: (held-out tilt per set, chosen value per set, key)}``."""
    out = {}
    for name, (key, grid) in GRIDS.items():
        if name not in methods:
            continue
        fn = methods[name]
        errors = np.empty((len(grid), len(sets)))
        for j, prep in enumerate(sets):
            start = initial_attitude(prep)
            for i, value in enumerate(grid):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    est = fn(prep, start, **{key: value})
                errors[i, j] = metrics.tilt_error(est, prep.truth, prep.in_gap).mean()
        folds = common.leave_one_out(errors)
        out[name] = ([e for _, e in folds], [grid[k] for k, _ in folds], key)
    return out


def run_all(sets, methods):
    """``{name: {set: (tilt_mean, rotation_mean, quiet_tilt)}}`` in degrees."""
    results = {name: {} for name in methods}
    for prep in sets:
        start = initial_attitude(prep)
        for name, fn in methods.items():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                est = fn(prep, start)
            if len(est) != len(prep):
                raise RuntimeError(f"{name} returned {len(est)} attitudes for {len(prep)} samples")
            results[name][prep.number] = (float(metrics.tilt_error(est, prep.truth, prep.in_gap).mean()),
                                          float(metrics.rotation_error(est, prep.truth, prep.in_gap).mean()),
                                          quiet_start_check(prep, est))
    return results


def print_tables(sets, results):
    numbers = [p.number for p in sets]
    width = max(len(n) for n in results) + 1
    for title, col in (("Mean tilt error against Vicon (deg)", 0), ("Mean rotation error against Vicon (deg)", 1),
                       (f"Frame check: mean tilt error over the quiet first {QUIET} samples (deg)", 2)):
        print(f"\n{title}")
        print(f"{'method':<{width}}" + "".join(f"{'set ' + str(n):>8}" for n in numbers) + f"{'mean':>8}")
        for name, per_set in results.items():
            vals = [per_set[n][col] for n in numbers]
            print(f"{name:<{width}}" + "".join(f"{v:>8.2f}" for v in vals) + f"{np.mean(vals):>8.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: $ALOHAMORA_DATA, data/course/, default data)")
    parser.add_argument("--repair", action="store_true", help="every method on the same repaired inputs")
    parser.add_argument("--tune", action="store_true", help="also tune one gain of each peer, leave one set out")
    args = parser.parse_args()
    methods = available()
    if args.repair:
        ALPHA["value"] = REPAIRED_ALPHA
    sets = training_sets(args.data, args.repair)
    print(f"inputs: {'repaired (dropouts, scale, clock, glitches)' if args.repair else 'as the data comes'}; "
          f"our complementary alpha = {ALPHA['value']}")
    t0 = time.perf_counter()
    results = run_all(sets, methods)
    print_tables(sets, results)
    if args.tune:
        numbers = [p.number for p in sets]
        print("\nPeers tuned leave-one-set-out (one gain; held-out mean tilt error, deg; value chosen per set)")
        for name, (held, chosen, key) in tune(sets, methods).items():
            print(f"{name:<22}" + "".join(f"{h:>8.2f}" for h in held) + f"{np.mean(held):>8.2f}   "
                  f"{key} = {', '.join(f'{c:g}' for c in chosen)}  (sets {numbers})")
    print(f"\n({len(methods)} methods on {len(sets)} sets in {time.perf_counter() - t0:.1f} s; "
          "ahrs Complementary and vqf headings aligned to Vicon's first heading, see the docstring)")


if __name__ == "__main__":
    main()
