"""Errors of an estimated attitude against the truth, in degrees.

All functions take two body-to-world rotations of length N and an optional
``exclude`` ``(N,)`` bool mask of samples to leave out (Vicon gaps, say).

* **tilt error**: angle between the estimated and the true direction of gravity in
  the body frame. Yaw-independent, and meaningful at any attitude: the honest metric
  for a sensor that cannot see heading.
* **rotation error**: angle of :math:`R_{est}^{-1} R_{true}`, heading included.
* **heading error**: the part of the error about world z (swing-twist decomposition).
* **Euler RMSE**: ZYX roll/pitch/yaw differences wrapped to ±180°; misleading near
  pitch ±90° (gimbal lock), where roll and yaw trade places.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import AlohamoraDataError
from .rotations import euler_zyx, up_in_body


def _keep(n: int, exclude) -> np.ndarray:
    if exclude is None:
        return np.ones(n, dtype=bool)
    exclude = np.asarray(exclude, dtype=bool)
    if exclude.shape != (n,):
        raise ValueError(f"exclude must have shape ({n},), got {exclude.shape}")
    return ~exclude


def _check(est: Rotation, truth: Rotation):
    if len(est) != len(truth):
        raise ValueError(f"estimate has {len(est)} samples, truth has {len(truth)}")


def tilt_error(est: Rotation, truth: Rotation, exclude=None) -> np.ndarray:
    """``(K,)`` deg: angle between estimated and true gravity direction, for the kept samples."""
    _check(est, truth)
    keep = _keep(len(est), exclude)
    a, b = up_in_body(est[keep]), up_in_body(truth[keep])
    # atan2 of |a x b| and a.b: accurate for small angles, where arccos(a.b) is not
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b)))


def rotation_error(est: Rotation, truth: Rotation, exclude=None) -> np.ndarray:
    """``(K,)`` deg: angle of the rotation ``est^-1 * truth``, for the kept samples."""
    _check(est, truth)
    keep = _keep(len(est), exclude)
    return np.degrees((est[keep].inv() * truth[keep]).magnitude())


def heading_error(est: Rotation, truth: Rotation, exclude=None) -> np.ndarray:
    """``(K,)`` deg in (-180, 180]: the twist about world z of ``truth * est^-1``."""
    _check(est, truth)
    keep = _keep(len(est), exclude)
    x, y, z, w = (truth[keep] * est[keep].inv()).as_quat().T
    return np.degrees(np.angle(np.exp(1j * 2 * np.arctan2(z, w))))


def wrap_deg(angle):
    """Angles in degrees wrapped to (-180, 180]."""
    return -((-np.asarray(angle) + 180.0) % 360.0 - 180.0)


def euler_rmse(est: Rotation, truth: Rotation, exclude=None) -> dict[str, float]:
    """RMSE in degrees of ZYX ``roll``, ``pitch`` and ``yaw``, with angle wrapping."""
    _check(est, truth)
    keep = _keep(len(est), exclude)
    diff = wrap_deg(np.degrees(euler_zyx(est[keep]) - euler_zyx(truth[keep])))
    rmse = np.sqrt(np.mean(diff ** 2, axis=0))
    return dict(zip(("roll", "pitch", "yaw"), map(float, rmse), strict=True))


def summarize(est: Rotation, truth: Rotation, exclude=None) -> dict[str, float]:
    """All errors of one estimate in degrees: mean/max tilt, mean rotation, RMS heading, Euler RMSE.

    Raises :class:`AlohamoraDataError` (a ValueError) when ``exclude`` leaves no sample to score.
    """
    if not _keep(len(est), exclude).any():
        raise AlohamoraDataError(f"nothing to score: all {len(est)} samples are excluded")
    tilt = tilt_error(est, truth, exclude)
    rot = rotation_error(est, truth, exclude)
    head = heading_error(est, truth, exclude)
    out = {"tilt_mean": float(tilt.mean()), "tilt_max": float(tilt.max()),
           "rotation_mean": float(rot.mean()), "heading_rms": float(np.sqrt(np.mean(head ** 2)))}
    out.update({f"{k}_rmse": v for k, v in euler_rmse(est, truth, exclude).items()})
    return out
