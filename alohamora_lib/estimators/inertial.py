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

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, lfilter, lfilter_zi
from scipy.spatial.transform import Rotation

from ..errors import AlohamoraDataError
from ..rotations import UP, cumulative_product, minimal_rotation_quat, quat_multiply, quat_rotate, rotvec_to_quat
from ..validate import as_inputs
from .common import coast, increments, skew, start_attitude, unit_vectors
from .rest import REST_ACCEL_STD, REST_BIAS_TAU, REST_GYRO_MEAN, REST_GYRO_STD, REST_WINDOW, online_gyro_bias, rest_mask


@dataclass(frozen=True)
class InertialParams:
    """Every tunable of :func:`inertial`, with its unit; change one with :meth:`replace`."""

    tau_acc: float = 3.0            #: s, time constant of the accelerometer's low-pass in the inertial frame
    bias_at_rest: bool = True       #: learn the gyro bias where the IMU rests
    bias_in_motion: bool = True     #: learn the gyro bias in motion, from the drift of gravity in the frame
    bias_memory: float = 60.0       #: s, memory of the in-motion bias estimate
    bias_prior: float = 0.5         #: s of evidence that the in-motion bias is zero, before any
    bias_clip: float = 0.035        #: rad/s, largest in-motion bias correction (2 deg/s)
    scale_clip: float = 0.05        #: largest in-motion gyro scale correction, a fraction
    bias_solve_every: float = 0.05  #: s, how often the in-motion bias is solved for (held between)
    rest_weight: float = 20.0       #: weight of a second at rest (bias known) against a second of motion
    rest_window: float = REST_WINDOW        #: s, window over which rest is judged
    rest_gyro_std: float = REST_GYRO_STD    #: rad/s, largest gyro standard deviation at rest
    rest_gyro_mean: float = REST_GYRO_MEAN  #: rad/s, largest mean gyro rate at rest
    rest_accel_std: float = REST_ACCEL_STD  #: m/s², largest accelerometer standard deviation at rest
    rest_bias_tau: float = REST_BIAS_TAU    #: s, time constant of the bias estimate at rest

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.type in (bool, "bool"):
                if not isinstance(value, (bool, np.bool_)):
                    raise AlohamoraDataError(f"InertialParams.{f.name} must be True or False, got {value!r}")
            elif (isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer))
                  or not np.isfinite(value) or value <= 0):
                raise AlohamoraDataError(f"InertialParams.{f.name} must be a number > 0, got {value!r}")

    def replace(self, **changes) -> InertialParams:
        """A copy with ``changes`` (names of the fields) applied; an unknown name is an error."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise AlohamoraDataError(f"InertialParams has no {sorted(unknown)}; its fields: {self.names()}")
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        """``{name: value}`` of plain Python numbers and bools (JSON-ready)."""
        return {k: (bool(v) if isinstance(v, (bool, np.bool_)) else float(v)) for k, v in dataclasses.asdict(self).items()}

    @classmethod
    def from_dict(cls, values: dict) -> InertialParams:
        """The inverse of :meth:`as_dict`: missing names keep their defaults, unknown ones are an error."""
        return cls().replace(**values)

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]


#: The defaults for any calibrated MEMS IMU at any rate.
DEFAULT_INERTIAL = InertialParams()


def lowpass(x: np.ndarray, tau: float, dt: float, start: np.ndarray | None = None) -> np.ndarray:
    """``(N, D)``: ``x`` ``(N, D)`` through a 2nd-order Butterworth low-pass of time constant ``tau`` s at period ``dt`` s.

    Cutoff :math:`\\sqrt2/(2\\pi\\tau)` Hz (VQF's choice: its step response settles like a first-order
    filter of time constant ``tau``). Causal, starting in steady state at ``start`` (default ``x[0]``).
    """
    cutoff = np.sqrt(2.0) / (2.0 * np.pi * tau)
    b, a = butter(2, min(cutoff * 2.0 * dt, 0.99), btype="low")
    zi = lfilter_zi(b, a)[:, None] * (x[0] if start is None else start)[None, :]
    return lfilter(b, a, x, axis=0, zi=zi)[0]


def _rest_options(p: InertialParams) -> dict:
    return {"window": p.rest_window, "gyro_std": p.rest_gyro_std, "gyro_mean": p.rest_gyro_mean,
            "accel_std": p.rest_accel_std}


def _strapdown(t, gyro, start) -> np.ndarray:
    """``(N, 4)`` quaternions body to the gyro's frame, from ``start`` (Rotation)."""
    steps = increments(t, gyro, coning=True)
    steps[0] = start.as_quat()
    return cumulative_product(steps)


def gyro_error(t, gyro, q, gravity, rest, p: InertialParams, dt: float) -> np.ndarray:
    """``(N, 3)`` rad/s, body frame: the causal least-squares gyro error from the drift of ``gravity``.

    The error is a bias and a scale error per axis, :math:`e_k = \delta b + \omega_k \circ s`;
    ``gyro`` ``(N, 3)`` rad/s, ``q`` ``(N, 4)`` body to the gyro's frame, ``gravity`` ``(N, 3)`` the
    low-passed accelerometer in that frame, ``rest`` ``(N,)`` bool where the bias is known (pulled to zero).
    """
    n = t.size
    g, _ = unit_vectors(gravity)
    rate = np.diff(g, axis=0, prepend=g[:1]) / dt                       # (N, 3) 1/s
    basis = quat_rotate(np.repeat(q, 3, axis=0), np.tile(np.eye(3), (n, 1))).reshape(n, 3, 3)
    turn = -skew(g) @ np.transpose(basis, (0, 2, 1))                    # d g / dt = turn @ e
    regressor = np.concatenate([turn, turn * gyro[:, None, :]], axis=2)  # (N, 3, 6): [bias, scale]
    regressor = lowpass(regressor.reshape(n, 18), p.tau_acc, dt).reshape(n, 3, 6)
    rt = np.transpose(regressor, (0, 2, 1))
    moving = ~rest
    at_rest = np.diag([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    normal = (rt @ regressor) * moving[:, None, None] + rest[:, None, None] * at_rest
    target = (rt @ rate[:, :, None])[:, :, 0] * moving[:, None]
    weight = np.where(rest, p.rest_weight, 1.0) * dt
    keep = np.exp(-dt / p.bias_memory)
    sums = lfilter([1.0], [1.0, -keep], weight[:, None] * np.hstack([normal.reshape(n, 36), target]), axis=0)
    every = max(1, int(round(p.bias_solve_every / dt)))
    at = np.arange(0, n, every)
    solved = np.linalg.solve(sums[at, :36].reshape(-1, 6, 6) + p.bias_prior * np.eye(6), sums[at, 36:, None])[:, :, 0]
    solved[:, :3] *= np.minimum(1.0, p.bias_clip / np.maximum(np.linalg.norm(solved[:, :3], axis=1), 1e-12))[:, None]
    solved[:, 3:] = np.clip(solved[:, 3:], -p.scale_clip, p.scale_clip)
    last = (np.arange(n) - 1) // every                                  # the last solution before sample k
    x = np.where(last[:, None] >= 0, solved[np.maximum(last, 0)], 0.0)
    return x[:, :3] + gyro * x[:, 3:]


def inertial(t, gyro, accel, *, initial: Rotation | None = None, valid=None,
             params: InertialParams = DEFAULT_INERTIAL) -> Rotation:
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
    params : InertialParams
        The tunables (:data:`DEFAULT_INERTIAL`).

    Returns
    -------
    Rotation of length N, body to world.
    """
    t, gyro, accel = as_inputs(t, gyro, accel)
    if not isinstance(params, InertialParams):
        raise AlohamoraDataError(f"params must be an InertialParams, got {type(params).__name__}")
    gyro = coast(gyro, valid)
    dt = float((t[-1] - t[0]) / (t.size - 1)) if t.size > 1 else 1.0
    if params.bias_at_rest:
        gyro = gyro - online_gyro_bias(t, gyro, accel, tau=params.rest_bias_tau, **_rest_options(params))
    q = _strapdown(t, gyro, start_attitude(initial, accel))
    a_frame = quat_rotate(q, accel)
    start = UP * np.linalg.norm(accel[0])            # the start attitude is taken as right: gravity is up
    gravity = lowpass(a_frame, params.tau_acc, dt, start)
    if params.bias_in_motion and t.size > 1:
        rest = rest_mask(t, gyro, accel, **_rest_options(params))
        delta = gyro_error(t, gyro, q, gravity, rest, params, dt)
        phi = np.cumsum(quat_rotate(q, delta) * np.diff(t, prepend=t[0])[:, None], axis=0)
        undo = rotvec_to_quat(-phi)
        q = quat_multiply(undo, q)
        gravity = lowpass(quat_rotate(undo, a_frame), params.tau_acc, dt, start)
    g, ok = unit_vectors(gravity)
    g[~ok] = UP
    return Rotation.from_quat(quat_multiply(minimal_rotation_quat(g, np.broadcast_to(UP, g.shape)), q))
