r"""Learning the gyro bias while the filter runs: in motion from gravity, at rest from the gyro itself.

A gyro bias :math:`b` (rad/s, body frame) makes the gyro turn the body's picture of gravity
:math:`u` a little wrong at every step: a world-fixed direction seen from the body moves at
:math:`\dot u = u \times \omega`, and the gyro adds :math:`u \times b`. The complementary filter
undoes that drift with its accelerometer correction, so its correction rate :math:`e` (body
frame, rad/s) settles at :math:`e = b \times u` — two of the three bias components, the ones
across gravity. The correction lags by the filter's time constant, and a body that turns
within that lag garbles the picture, so the learning runs a quick filter of its own
(:data:`LAG`) and counts fast turns for little (:data:`TURN`). As the body turns, every component is seen. The bias is the least-squares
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

from .common import alpha_for, linear_recursion, skew, start_attitude, unit_vectors
from .gyro import integrate_gyro
from .rest import rest_mask

#: Memory of the bias estimate, s: long against the filter's time constant, short against a drift.
BIAS_MEMORY = 30.0
#: Weight of a second at rest against a second of motion (rest shows all three components, noise-free).
REST_WEIGHT = 20.0
#: Seconds of evidence that the bias is zero, before any: keeps a component never seen at 0, and is soon outweighed.
PRIOR = 0.02
#: Rounds of learning: the second learns what the first left.
PASSES = 2
#: Time constant of the learning's own filter, s.
LAG = 1.0


def learn_gyro_bias(t, gyro, accel, *, trust: np.ndarray, initial=None, valid=None, memory: float = BIAS_MEMORY,
                    passes: int = PASSES, lag: float = LAG) -> np.ndarray:
    """``(N, 3)`` rad/s: the causal bias estimate of each sample (see the module).

    ``trust`` ``(N,)`` in [0, 1]: the acceleration gate (a burst teaches nothing); ``valid``: False where
    the gyro is faulty (nothing is learnt there); ``lag``: time constant of the learning's own filter, s.
    """
    t = np.asarray(t, dtype=float)
    gyro = np.asarray(gyro, dtype=float)
    accel = np.asarray(accel, dtype=float)
    n = t.size
    dt = np.diff(t, prepend=t[0])
    measured, ok = unit_vectors(accel)
    trust = np.asarray(trust, dtype=float) * ok
    rest = rest_mask(t, gyro, accel)
    if valid is not None:
        trust = trust * valid
        rest = rest & valid
    keep = 1.0 - trust * (1.0 - alpha_for(lag, dt))   # the learning filter's weight of its past, per step
    decay = np.exp(-dt / memory)
    start = start_attitude(initial, accel)
    bias = np.zeros_like(gyro)
    at_rest = REST_WEIGHT * dt * rest
    for _ in range(passes):
        rot = integrate_gyro(t, gyro - bias, initial=start, valid=valid)
        up = rot.apply(measured)                                  # gravity's direction in the gyro's world
        moved = np.diff(up, axis=0, prepend=up[:1])
        innovation = linear_recursion(keep, keep[:, None] * moved, np.zeros(3))   # measured minus filtered up
        drift = -skew(up) @ rot.as_matrix() * dt[:, None, None]   # how a body-frame bias moves it, per step
        regressor = linear_recursion(keep, keep[:, None] * drift.reshape(n, 9), np.zeros(9)).reshape(n, 3, 3)
        rt = np.transpose(regressor, (0, 2, 1))
        normal = (trust * dt)[:, None, None] * (rt @ regressor) + at_rest[:, None, None] * np.eye(3)
        target = (trust * dt)[:, None] * (rt @ innovation[:, :, None])[:, :, 0] + at_rest[:, None] * (gyro - bias)
        sums = linear_recursion(decay, np.hstack([normal.reshape(n, 9), target]), np.zeros(12))
        learnt = np.linalg.solve(sums[:, :9].reshape(n, 3, 3) + PRIOR * np.eye(3), sums[:, 9:, None])[:, :, 0]
        bias = bias + np.vstack([np.zeros((1, 3)), learnt[:-1]])  # sample k uses what was learnt up to k-1
    return bias
