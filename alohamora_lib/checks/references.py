"""The library's version of every graded exercise, with the exercise's own signature (:data:`REFERENCES`).

Each ``reference_<exercise>`` calls the library's public function that the exercise rebuilds; the checks compare a
student's answer with it, the grader compares a student's function with it on random inputs (:mod:`.probes`), and
:func:`~alohamora_lib.checks.yours_or_library` stands it in for a function that is not written yet.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .. import align, alpha_for, convert, integrate_gyro, tilt_from_gravity, time_constant
from ..constants import GRAVITY
from ..estimators.mahony import mahony
from ..estimators.params import DEFAULT_PARAMS
from ..rotations import euler_zyx, from_euler_zyx, up_in_body

#: World up, the unit vector the accelerometer reads at rest (z up).
UP = np.array([0.0, 0.0, 1.0])

def reference_accel_to_mps2(vals, params):
    """``(N, 3)`` m/s² from ``(6, N)`` counts and ``(2, 3)`` IMUParams: :func:`convert.accel_to_mps2`."""
    return convert.accel_to_mps2(vals, params)


def reference_gyro_to_rads(vals, n_rest=200):
    """``(N, 3)`` rad/s ``[wx, wy, wz]``, bias = mean of the first ``n_rest`` samples: :func:`convert.gyro_to_rads`."""
    return convert.gyro_to_rads(vals, bias_samples=n_rest)


def reference_overlap_mask(imu_ts, vicon_ts):
    """``(N,)`` bool, IMU samples inside ``[vicon_ts[0], vicon_ts[-1]]``: :func:`align.overlap_mask`."""
    return align.overlap_mask(np.asarray(imu_ts), np.asarray(vicon_ts))


def reference_slerp(R, ts, t):
    """Rotation ``(N,)``: ``R`` ``(M,)`` at times ``ts`` (s) SLERPed to times ``t``: :func:`align.slerp_vicon`."""
    return align.slerp_vicon(R, np.asarray(ts, dtype=float), np.asarray(t, dtype=float))


def reference_gyro_step(q, w_prev, w, dt):
    """``(4,)`` ``[x, y, z, w]``: attitude ``q`` turned by the mean body rate (rad/s) over ``dt`` s
    (:func:`integrate_gyro`)."""
    rates = np.vstack([np.asarray(w_prev, dtype=float), np.asarray(w, dtype=float)])
    return integrate_gyro(np.array([0.0, float(dt)]), rates, initial=Rotation.from_quat(q))[-1].as_quat()


def reference_integrate(t, gyro, start):
    """Rotation ``(N,)`` from ``(N,)`` s, ``(N, 3)`` rad/s and the start attitude: :func:`integrate_gyro`."""
    return integrate_gyro(np.asarray(t, dtype=float), np.asarray(gyro, dtype=float), initial=start)


def reference_roll_pitch(accel):
    """``(N, 2)`` ``[roll, pitch]`` in rad from ``(N, 3)`` accelerometer readings: :func:`tilt_from_gravity`."""
    return euler_zyx(tilt_from_gravity(np.asarray(accel, dtype=float)))[:, :2]


def reference_gravity_in_body(roll, pitch):
    """``(N, 3)`` unit vector: world up in the body frame at ``roll``, ``pitch`` (rad, ``(N,)``): ``up_in_body``."""
    return up_in_body(from_euler_zyx(np.asarray(roll, float), np.asarray(pitch, float), 0.0))


def reference_complementary_step(h, step, accel, alpha):
    """``(3,)``: ``alpha * step.inv().apply(h) + (1 - alpha) * accel / |accel|``, the recursion of ``complementary``."""
    a = np.asarray(accel, dtype=float)
    return alpha * step.inv().apply(np.asarray(h, dtype=float)) + (1 - alpha) * a / np.linalg.norm(a)


def reference_alpha_from_tau(tau, dt=0.01):
    """Gyro weight alpha = exp(-dt / tau) for time constant ``tau`` s at sample period ``dt`` s: :func:`alpha_for`."""
    return alpha_for(tau, dt)


def reference_tau_from_alpha(alpha, dt=0.01):
    """Time constant tau = -dt / ln(alpha), s, of gyro weight ``alpha`` at sample period ``dt`` s
    (:func:`time_constant`)."""
    return time_constant(alpha, dt)


def reference_mahony_step(R, b, w, a, dt, kp, ki):
    """``(Rotation, (3,) rad/s)``: :func:`~alohamora_lib.mahony` run over one step (gyro and accelerometer held)."""
    w, a = np.asarray(w, dtype=float), np.asarray(a, dtype=float)
    rots, bias = mahony([0.0, float(dt)], np.vstack([w, w]), np.vstack([a, a]),
                        params=DEFAULT_PARAMS.replace(kp=float(kp), ki=float(ki)), initial=R,
                        bias0=np.asarray(b, dtype=float), return_bias=True)
    return rots[1], bias[1]


def angle_between(R1, R2) -> float:
    """Degrees between two attitudes."""
    return float(np.degrees((R1.inv() * R2).magnitude()))


def mahony_case(rng, R: Rotation):
    """A Mahony step's arguments at attitude ``R``: a bias, a turn, an accelerometer near up, dt, kp (above 1: its
    square differs from it) and ki, drawn from ``rng``."""
    accel = R.inv().apply(UP) * GRAVITY + rng.normal(0, 2.0, 3)
    return (R, rng.normal(0, 0.03, 3), rng.normal(0, 0.8, 3), accel, float(rng.uniform(0.005, 0.05)),
            float(rng.uniform(1.2, 5.0)), float(rng.uniform(0.1, 2.0)))


#: The library's version of each exercise, by the exercise's name; the order is the probes' (:mod:`.probes`).
REFERENCES = {"accel_to_mps2": reference_accel_to_mps2, "gyro_to_rads": reference_gyro_to_rads,
              "overlap_mask": reference_overlap_mask, "slerp": reference_slerp, "gyro_step": reference_gyro_step,
              "integrate": reference_integrate, "roll_pitch": reference_roll_pitch,
              "gravity_in_body": reference_gravity_in_body, "complementary_step": reference_complementary_step,
              "alpha_from_tau": reference_alpha_from_tau, "tau_from_alpha": reference_tau_from_alpha,
              "mahony_step": reference_mahony_step}
