r"""Tilt from the accelerometer low-passed in an almost-inertial frame (the idea of Laidig & Seel's VQF).

The complementary filter corrects with each accelerometer sample in the body frame, so a
hand's sustained acceleration is taken for gravity. Here the gyro alone carries a frame
:math:`I` that is almost inertial (it drifts only by the gyro's bias), the accelerometer
is rotated into it and low-passed there:

.. math:: a^I_k = q_k\,a_k, \qquad q_k = q_{k-1}\exp\big(\bar\omega_k\Delta t_k\big), \qquad
          \hat g^I = \mathrm{LP}_{\tau}\big(a^I\big)

In :math:`I` gravity stands still while a hand's acceleration averages to zero over
seconds, so the second-order Butterworth low-pass :math:`\mathrm{LP}_\tau` (time constant
:math:`\tau` = ``tau_acc``, cutoff :math:`\sqrt2/(2\pi\tau)` Hz, as VQF's) keeps gravity
only. The attitude is :math:`C_k q_k`, :math:`C_k` the smallest rotation that turns
:math:`\hat g^I_k` up. Heading is the gyro's. Causal; vectorised (a quaternion scan and
``scipy.signal.lfilter``); any rate from 50 to 1000 Hz, as the filter is designed from the
recording's mean sample period.

Gyro bias. A bias error :math:`\delta b` (body frame) turns :math:`I` against the world,
and gravity seen in :math:`I` with it: :math:`\dot g^I = (q\,\delta b)\times g^I`. The low-pass
lags by about :math:`\tau`, so an unlearnt bias tilts the estimate by about :math:`\tau\,|\delta b|`.
The bias is learnt at rest from the gyro itself (:func:`~.rest.online_gyro_bias`) and in
motion from that drift: :math:`\Delta\hat g^I_k/\Delta t_k = \mathrm{LP}_\tau(-[\hat g^I]_\times R_k)\,\delta b`,
least squares over an exponential memory (``bias_memory``), solved every
``bias_solve_every`` s, each solution used only after it (causal). The learnt drift is
taken out of :math:`I` (``exp(-\phi_k)``, :math:`\dot\phi = q\,\delta b`) before the final low-pass.
"""
from __future__ import annotations

import functools

import numpy as np
from scipy.spatial.transform import Rotation

from ..constants import ACCEL_NEAR_ZERO
from ..errors import AlohamoraDataError
from ..rotations import UP, cumulative_product, quat_multiply, quat_rotate, rotvec_to_quat
from ..validate import as_inputs
from .common import alpha_for, coast, increments, skew, start_attitude, unit_vectors
from .params import DEFAULT_PARAMS, EstimatorParams, as_params
from .rest import quiet_mask, rest_bias


def lowpass(x: np.ndarray, tau: float, dt: float, start: np.ndarray | None = None, *, head: int = 0) -> np.ndarray:
    r"""``(N, D)``: ``x`` ``(N, D)`` through a 2nd-order Butterworth low-pass of time constant ``tau`` s at period ``dt`` s.

    Cutoff :math:`\sqrt2/(2\pi	au)` Hz (VQF's choice: its step response settles like a first-order
    filter of time constant ``tau``). Causal, starting in steady state at ``start`` (default ``x[0]``);
    or, over the first ``head`` samples, the running mean of ``x``, then the filter started in steady
    state at that mean (a start that does not rest on one noisy sample, as VQF's).
    """
    from scipy.signal import lfilter  # here, not at import: scipy.signal takes ~1 s to import (a Voilà page waits)

    b, a, zi = _butterworth(float(tau), float(dt))
    rows = np.ascontiguousarray(x.T)                                    # filter along contiguous rows: fast
    head = min(len(x), head)
    out = np.empty_like(rows)
    if head:
        out[:, :head] = np.cumsum(rows[:, :head], axis=1) / np.arange(1, head + 1)
        start = out[:, head - 1]
    level = rows[:, 0] if start is None else start
    if head < len(x):
        out[:, head:] = lfilter(b, a, rows[:, head:], axis=1, zi=zi[None, :] * level[:, None])[0]
    return out.T


@functools.lru_cache(maxsize=64)
def _butterworth(tau: float, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(b, a, zi)`` of :func:`lowpass`'s filter: designed once per time constant and period."""
    from scipy.signal import butter, lfilter_zi

    cutoff = np.sqrt(2.0) / (2.0 * np.pi * tau)
    b, a = butter(2, min(cutoff * 2.0 * dt, 0.99), btype="low")
    return b, a, lfilter_zi(b, a)


def _levelled(gravity: np.ndarray, q: np.ndarray) -> Rotation:
    r"""``c_k q_k`` for every k, :math:`c_k` the smallest rotation that turns ``gravity`` ``(N, 3)`` (any length)
    up, ``q`` ``(N, 4)``: :math:`c = (g \times e_z,\ 1 + g \cdot e_z)` unnormalised, for unit :math:`g`
    (``Rotation.from_quat`` normalises the product). A zero ``gravity`` leaves ``q`` as it is; one pointing
    down is turned half a turn about x."""
    norm = np.linalg.norm(gravity, axis=1)
    ok = norm > ACCEL_NEAR_ZERO
    gx, gy, gz = np.where(ok, gravity.T / np.where(ok, norm, 1.0), UP[:, None])
    cx, cy, cw = gy, -gx, 1.0 + gz
    down = cw < 1e-12
    if down.any():
        cx, cw = np.where(down, 1.0, cx), np.where(down, 0.0, cw)
    qx, qy, qz, qw = q.T
    return Rotation.from_quat(np.column_stack([cw * qx + cx * qw + cy * qz, cw * qy - cx * qz + cy * qw,
                                               cw * qz + cx * qy - cy * qx, cw * qw - cx * qx - cy * qy]))


def _first_rest(rest: np.ndarray, most: int) -> int:
    """How many samples the recording rests at its start (the detector's first few, still judging, count), at most ``most``."""
    moving = np.flatnonzero(~rest[:most])
    moving = moving[moving >= 5] if moving.size else moving                # the window's first samples say nothing
    return int(moving[0]) if moving.size else min(most, rest.size)


def _rest_options(p: EstimatorParams) -> dict:
    return {"window": p.rest_window, "gyro_std": p.rest_gyro_std, "gyro_mean": p.rest_gyro_mean,
            "accel_std": p.rest_accel_std}


def _strapdown(t, gyro, start) -> np.ndarray:
    """``(N, 4)`` quaternions body to the gyro's frame, from ``start`` (Rotation)."""
    steps = increments(t, gyro, third_order=True)
    steps[0] = start.as_quat()
    return cumulative_product(steps)


def _turn_blocks(q: np.ndarray, gyro: np.ndarray, m: int) -> np.ndarray:
    r"""``(nb, 3, 6)``: per block of ``m`` samples the means of :math:`R_k` and :math:`R_k\,\mathrm{diag}(\omega_k)`
    side by side, :math:`R_k` the matrix of quaternion ``q[k]`` (body to frame); channels as rows: fast."""
    x, y, z, w = np.ascontiguousarray(q.T)
    xx, yy, zz, xy, xz, yz, xw, yw, zw = x * x, y * y, z * z, x * y, x * z, y * z, x * w, y * w, z * w
    rows = np.empty((3, 6, x.size))                                       # [R | R diag(w)], row by row
    rows[0, 0], rows[0, 1], rows[0, 2] = 1 - 2 * (yy + zz), 2 * (xy - zw), 2 * (xz + yw)
    rows[1, 0], rows[1, 1], rows[1, 2] = 2 * (xy + zw), 1 - 2 * (xx + zz), 2 * (yz - xw)
    rows[2, 0], rows[2, 1], rows[2, 2] = 2 * (xz - yw), 2 * (yz + xw), 1 - 2 * (xx + yy)
    np.multiply(rows[:, :3], np.ascontiguousarray(gyro.T)[None], out=rows[:, 3:])
    return rows.reshape(18, -1, m).mean(axis=2).T.reshape(-1, 3, 6)


def gyro_error(gyro, q, gravity, rest, p: EstimatorParams, dt: float) -> np.ndarray:
    r"""``(N, 3)`` rad/s, body frame: the causal least-squares gyro error from the drift of ``gravity``.

    The error is a bias and a scale error per axis, :math:`e_k = \delta b + \omega_k \circ s`;
    ``gyro`` ``(N, 3)`` rad/s, ``q`` ``(N, 4)`` body to the gyro's frame, ``gravity`` ``(N, 3)`` the
    low-passed accelerometer in that frame, ``rest`` ``(N,)`` bool where the bias is known (pulled to
    zero). Learnt on blocks of ``bias_solve_every`` s (their means), each block's answer used after it.
    """
    from scipy.signal import lfilter  # here, not at import (see lowpass)

    n = len(gyro)
    m = max(1, int(round(p.bias_solve_every / dt)))
    nb = n // m
    if nb < 2:
        return np.zeros_like(gyro)
    g, _ = unit_vectors(gravity[m - 1:nb * m:m])                        # at each block's end
    rate = np.diff(g, axis=0, prepend=g[:1]) / (m * dt)                 # (nb, 3) 1/s
    regressor = -skew(g) @ _turn_blocks(q[:nb * m], gyro[:nb * m], m)    # d g / dt = regressor @ [bias, scale]
    regressor = lowpass(regressor.reshape(nb, 18), p.tau_acc, m * dt).reshape(nb, 3, 6)
    rt = np.transpose(regressor, (0, 2, 1))
    still = rest[:nb * m].reshape(nb, m).all(axis=1)
    moving = ~still
    normal = (rt @ regressor) * moving[:, None, None] + still[:, None, None] * np.diag([1.0] * 3 + [0.0] * 3)
    target = (rt @ rate[:, :, None])[:, :, 0] * moving[:, None]
    weight = np.where(still, p.rest_weight, 1.0) * m * dt
    keep = alpha_for(p.bias_memory, m * dt)   # the weight of the past over m steps
    sums = lfilter([1.0], [1.0, -keep], (weight[:, None] * np.hstack([normal.reshape(nb, 36), target])).T, axis=1).T
    x = np.linalg.solve(sums[:, :36].reshape(nb, 6, 6) + p.bias_prior * np.eye(6), sums[:, 36:, None])[:, :, 0]
    x[:, :3] *= np.minimum(1.0, p.bias_clip / np.maximum(np.linalg.norm(x[:, :3], axis=1), 1e-12))[:, None]
    x[:, 3:] = np.clip(x[:, 3:], -p.scale_clip, p.scale_clip)
    # sample k uses the last block that ended before it (none for the first block; the tail, the last block)
    x = np.repeat(np.vstack([np.zeros((1, 6)), x]), m, axis=0)[:n]
    return x[:, :3] + gyro * x[:, 3:]


def inertial(t, gyro, accel, *, initial: Rotation | None = None, valid=None,
             params: EstimatorParams = DEFAULT_PARAMS, rate: float | None = None) -> Rotation:
    """Attitude from the accelerometer low-passed in the gyro's almost-inertial frame (see the module).

    Parameters
    ----------
    t : (N,) array, s
    gyro : (N, 3) array, rad/s, body frame
    accel : (N, 3) array, m/s², body frame (points up at rest)
    initial : Rotation, optional
        Attitude at ``t[0]``; by default the accelerometer tilt of the first sample, yaw 0.
    valid : (N,) bool array, optional
        False where the gyro is known to be wrong: its rate is taken as zero there.
    params : EstimatorParams
        The tunables (:data:`~.params.DEFAULT_PARAMS`); reads ``tau_acc``, the ``bias_*`` and ``rest_*`` fields.
    rate : float, Hz, optional
        The nominal sample rate the filters are designed for; by default the recording's mean
        (in real time, pass it: then sample k depends on samples up to k only).

    Returns
    -------
    Rotation of length N, body to world.
    """
    t, gyro, accel = as_inputs(t, gyro, accel)
    params = as_params(params)
    gyro = coast(gyro, valid)
    if rate is not None and not (np.isfinite(rate) and rate > 0):
        raise AlohamoraDataError(f"rate is the nominal sample rate in Hz and must be > 0, got {rate}")
    dt = 1.0 / rate if rate is not None else float((t[-1] - t[0]) / (t.size - 1)) if t.size > 1 else 1.0
    rest = quiet_mask(t, gyro, accel, params.rest_window, params.rest_gyro_std, params.rest_gyro_mean,
                      params.rest_accel_std)
    if params.bias_at_rest:
        gyro = gyro - rest_bias(t, gyro, rest, tau=params.rest_bias_tau, window=params.rest_window, warm=True)
    q = _strapdown(t, gyro, start_attitude(initial, accel))
    a_frame = quat_rotate(q, accel)
    start = UP * np.linalg.norm(accel[0])            # the start attitude is taken as right: gravity is up
    head = 0 if initial is not None else _first_rest(rest, int(round(params.tau_acc / dt)))
    gravity = lowpass(a_frame, params.tau_acc, dt, start, head=head)
    if params.bias_in_motion:
        error = gyro_error(gyro, q, gravity, rest, params, dt)
        phi = np.cumsum(quat_rotate(q, error) * np.diff(t, prepend=t[0])[:, None], axis=0)
        undo = rotvec_to_quat(-phi)
        q = quat_multiply(undo, q)
        gravity = lowpass(quat_rotate(undo, a_frame), params.tau_acc, dt, start, head=head)
    return _levelled(gravity, q)
