"""Known motions for the estimator tests: jittered IMU clocks and a smooth tumbling rig."""
import numpy as np

from alohamora_lib.rotations import from_euler_zyx, up_in_body

G = 9.81


def jittered_time(n=500, seed=0):
    """``(n,)`` s: an IMU-like clock, ~100 Hz with the rig's jitter."""
    rng = np.random.default_rng(seed)
    return np.concatenate([[0.0], np.cumsum(0.0095 + rng.exponential(0.0005, n - 1))])


def moving_session(n=800, seed=1):
    """A smooth tumbling motion: time, body rates (central differences), still-accel readings, true attitude."""
    t = jittered_time(n, seed)

    def att(tt):
        return from_euler_zyx(0.6 * np.sin(1.3 * tt), 0.4 * np.sin(0.9 * tt + 1), 0.8 * np.sin(0.5 * tt))

    h = 1e-5
    gyro = (att(t - h / 2).inv() * att(t + h / 2)).as_rotvec() / h
    truth = att(t)
    return t, gyro, G * up_in_body(truth), truth
