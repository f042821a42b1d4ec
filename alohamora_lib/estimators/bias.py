r"""Learning the gyro bias while the filter runs: in motion from gravity, at rest from the gyro itself.

A gyro bias :math:`b` (rad/s, body frame) makes the gyro turn the body's picture of gravity
:math:`u` a little wrong at every step: a world-fixed direction seen from the body moves at
:math:`\dot u = u \times \omega`, and the gyro adds :math:`u \times b`. The complementary filter
undoes that drift with its accelerometer correction, so its correction rate :math:`e` (body
frame, rad/s) settles at :math:`e = b \times u` — two of the three bias components, the ones
across gravity. As the body turns, every component is seen. The bias is the least-squares
solution of these equations over the recent past, with a memory of ``memory`` s:

.. math:: b_k = \Big(\sum_j \lambda_{kj} w_j (I - u_j u_j^\top) + \epsilon I\Big)^{-1}
                \sum_j \lambda_{kj} w_j\, u_j \times e_j, \qquad
          \lambda_{kj} = e^{-(t_k - t_j)/\text{memory}},

with :math:`w_j` the accelerometer's trust (the acceleration gate: a burst teaches nothing),
and at rest (:func:`~alohamora_lib.estimators.rest.rest_mask`) the gyro reading itself, all
three components, with a large weight. The sums are exponential moving sums: one vectorised
scan, no loop over samples. The filter then runs on the corrected gyro, and the correction
rates it still needs teach the rest: ``passes`` rounds. Causal: sample k uses what came
before it, as Mahony's integral term does, but from a least-squares fit rather than a gain.
"""
from __future__ import annotations

import numpy as np

from ..rotations import UP, quat_rotate
from .common import linear_recursion, start_attitude, unit_vectors
from .gyro import integrate_gyro
from .rest import rest_mask

#: Memory of the bias estimate, s: long against the filter's time constant, short against a drift.
BIAS_MEMORY = 30.0
#: Weight of a second at rest against a second of motion (rest shows all three components, noise-free).
REST_WEIGHT = 20.0
#: Seconds of evidence that the bias is zero, before any: keeps an unseen component at 0.
PRIOR = 1.0
#: Rounds of learning: the second learns what the first left.
PASSES = 2


def _skew_rows(u: np.ndarray) -> np.ndarray:
    """``(N, 9)``: the entries of :math:`I - u u^T` for unit ``u`` ``(N, 3)``."""
    return (np.eye(3)[None] - u[:, :, None] * u[:, None, :]).reshape(len(u), 9)


def learn_gyro_bias(t, gyro, accel, *, gain: np.ndarray, trust: np.ndarray, initial=None, valid=None,
                    memory: float = BIAS_MEMORY, passes: int = PASSES) -> np.ndarray:
    """``(N, 3)`` rad/s: the causal bias estimate of each sample (see the module).

    ``gain`` ``(N,)``: the filter's accelerometer gain per step (``1 - alpha_k`` times ``trust``);
    ``trust`` ``(N,)`` in [0, 1]: the acceleration gate; ``valid``: False where the gyro is faulty
    (nothing is learnt there).
    """
    t = np.asarray(t, dtype=float)
    gyro = np.asarray(gyro, dtype=float)
    accel = np.asarray(accel, dtype=float)
    dt = np.diff(t, prepend=t[0])
    measured, _ = unit_vectors(accel)
    rest = rest_mask(t, gyro, accel)
    weight = trust * dt
    if valid is not None:
        weight = weight * valid
        rest = rest & valid
    decay = np.exp(-dt / memory)
    start = start_attitude(initial, accel)
    bias = np.zeros_like(gyro)
    for _ in range(passes):
        q = integrate_gyro(t, gyro - bias, initial=start, valid=valid).as_quat()
        h_world = linear_recursion(1.0 - gain, gain[:, None] * quat_rotate(q, measured), UP)
        step = np.diff(h_world, axis=0, prepend=UP[None])
        rate = np.divide(quat_rotate(q, step, inverse=True), dt[:, None], out=np.zeros_like(step),
                         where=dt[:, None] > 0)
        u = quat_rotate(q, h_world, inverse=True)
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        normal = weight[:, None] * _skew_rows(u) + (REST_WEIGHT * dt * rest)[:, None] * np.eye(3).reshape(1, 9)
        target = weight[:, None] * np.cross(u, rate) + (REST_WEIGHT * dt * rest)[:, None] * (gyro - bias)
        sums = linear_recursion(decay, np.hstack([normal, target]), np.zeros(12))
        lhs = sums[:, :9].reshape(-1, 3, 3) + PRIOR * np.eye(3)
        learnt = np.linalg.solve(lhs, sums[:, 9:, None])[:, :, 0]
        bias = bias + np.vstack([np.zeros((1, 3)), learnt[:-1]])  # sample k uses what was learnt up to k-1
    return bias
