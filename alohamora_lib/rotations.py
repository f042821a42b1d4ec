"""Rotation helpers shared by the estimators, metrics and plots.

Conventions (the same everywhere in the library):

* a rotation maps **body to world**: ``v_world = R.apply(v_body)``;
* world z points **up**; the accelerometer at rest reads ``+g`` along the body's "up";
* Euler angles are intrinsic **ZYX** (yaw, then pitch, then roll), returned as
  ``[roll, pitch, yaw]`` in radians;
* quaternions are scipy's scalar-last ``[x, y, z, w]``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

UP = np.array([0.0, 0.0, 1.0])


def euler_zyx(rot: Rotation) -> np.ndarray:
    """``(N, 3)`` ``[roll, pitch, yaw]`` in rad (ZYX intrinsic) of a body-to-world rotation."""
    import warnings
    with warnings.catch_warnings():  # gimbal lock warning: the angles are still returned
        warnings.simplefilter("ignore", UserWarning)
        yaw_pitch_roll = np.atleast_2d(rot.as_euler("ZYX"))
    return yaw_pitch_roll[:, ::-1]


def from_euler_zyx(roll, pitch, yaw) -> Rotation:
    """Body-to-world rotation from ZYX angles in rad (scalars or ``(N,)`` arrays)."""
    roll, pitch, yaw = np.broadcast_arrays(np.asarray(roll, float), np.asarray(pitch, float), np.asarray(yaw, float))
    return Rotation.from_euler("ZYX", np.stack([yaw, pitch, roll], axis=-1))


def up_in_body(rot: Rotation) -> np.ndarray:
    """``(N, 3)`` unit vector of world up expressed in the body frame: what a still accelerometer measures."""
    return np.atleast_2d(rot.inv().apply(UP))


def align_vectors_minimal(src: np.ndarray, dst: np.ndarray) -> Rotation:
    """Per row, the smallest rotation taking unit vector ``src`` to unit vector ``dst`` (both ``(N, 3)``).

    Axis ``src x dst``, angle ``atan2(|src x dst|, src . dst)``.
    """
    return Rotation.from_quat(minimal_rotation_quat(src, dst))


def minimal_rotation_quat(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """``(N, 4)`` scalar-last quaternions of :func:`align_vectors_minimal` (no Rotation objects: fast)."""
    cross = np.cross(src, dst)
    sin = np.linalg.norm(cross, axis=-1)
    half = 0.5 * np.arctan2(sin, np.einsum("ij,ij->i", src, dst))
    axis = np.divide(cross, sin[:, None], out=np.zeros_like(cross), where=sin[:, None] > 1e-12)
    return np.column_stack([axis * np.sin(half)[:, None], np.cos(half)])


def body_rates(t: np.ndarray, rot: Rotation) -> np.ndarray:
    r"""``(N, 3)`` rad/s: the body rate of an attitude history, at its samples.

    Between samples :math:`\omega \approx \log(R_k^T R_{k+1}) / \Delta t` (body frame); the step
    rates sit at the steps' midpoints and are interpolated onto ``t``.
    """
    step = (rot[:-1].inv() * rot[1:]).as_rotvec() / np.diff(t)[:, None]
    mid = 0.5 * (t[:-1] + t[1:])
    return np.column_stack([np.interp(t, mid, step[:, i]) for i in range(3)])


def quat_product(p, q) -> tuple:
    """Hamilton product ``p * q`` (apply ``q`` first, then ``p``) of scalar-last quaternions given as their
    components ``(x, y, z, w)``: Python floats or arrays alike (the one product of the library)."""
    px, py, pz, pw = p
    qx, qy, qz, qw = q
    return (pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
            pw * qw - px * qx - py * qy - pz * qz)


def quat_multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """:func:`quat_product` of scalar-last quaternion arrays ``(..., 4)``."""
    return np.stack(quat_product(np.moveaxis(p, -1, 0), np.moveaxis(q, -1, 0)), axis=-1)


def quat_normalised(q) -> tuple:
    """The components ``(x, y, z, w)`` of a quaternion of Python floats, scaled to unit length."""
    x, y, z, w = q
    n = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    return x * n, y * n, z * n, w * n


def quat_rotate(q: np.ndarray, v: np.ndarray, inverse: bool = False) -> np.ndarray:
    r"""Rotate ``(N, 3)`` vectors by ``(N, 4)`` unit scalar-last quaternions (by their inverses with ``inverse``).

    :math:`v' = v + 2w\,(u \times v) + 2\,u \times (u \times v)`, with :math:`u` the vector part.
    The same as ``Rotation.from_quat(q).apply(v)``, without building Rotation objects.
    """
    x, y, z, w = q.T                     # component by component: several times faster than np.cross
    if inverse:
        x, y, z = -x, -y, -z
    vx, vy, vz = v.T
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx      # u x v
    out = np.empty(np.broadcast_shapes(q[:, :3].shape, v.shape))
    out[:, 0] = vx + 2.0 * (w * cx + y * cz - z * cy)
    out[:, 1] = vy + 2.0 * (w * cy + z * cx - x * cz)
    out[:, 2] = vz + 2.0 * (w * cz + x * cy - y * cx)
    return out


def rotvec_to_quat(rotvec: np.ndarray) -> np.ndarray:
    """``(N, 4)`` scalar-last quaternions of ``(N, 3)`` rotation vectors (rad), exact for small angles too."""
    x, y, z = np.asarray(rotvec, dtype=float).T
    angle = np.sqrt(x * x + y * y + z * z)
    half = 0.5 * angle
    small = angle <= 1e-6
    scale = np.sin(half) / np.where(small, 1.0, angle)
    if small.any():  # sin(half)/angle, with its limit 1/2 - angle^2/48 near zero
        scale = np.where(small, 0.5 - angle ** 2 / 48.0, scale)
    out = np.empty((angle.size, 4))
    out[:, 0], out[:, 1], out[:, 2], out[:, 3] = x * scale, y * scale, z * scale, np.cos(half)
    return out


def _scan_last_axis(c: np.ndarray) -> np.ndarray:
    """Hillis-Steele running products along the last axis of components ``c`` ``(4, ..., L)``, in place."""
    shift = 1
    while shift < c.shape[-1]:
        c[..., shift:] = np.array(quat_product(c[..., :-shift], c[..., shift:]))
        shift *= 2
    return c


def cumulative_product(quats: np.ndarray, block: int = 32) -> np.ndarray:
    """Running products ``q_0 q_1 ... q_k`` of ``(N, 4)`` scalar-last quaternions, for every k.

    A two-level scan on the four components as contiguous arrays: Hillis-Steele within
    blocks of ``block`` samples (``log2(block)`` vectorised products over the whole record),
    the same over the blocks' totals, then one product that carries each block's prefix in
    — about 6N products instead of a loop of N, or N log2 N for one flat scan.
    """
    quats = np.asarray(quats, dtype=float)
    n = len(quats)
    m = max(1, -(-n // block))
    c = np.zeros((4, m * block))
    c[3] = 1.0  # identity padding
    c[:, :n] = quats.T
    c = _scan_last_axis(c.reshape(4, m, block))
    totals = _scan_last_axis(c[:, :, -1].copy())         # product of the blocks up to and including j
    c[:, 1:] = np.array(quat_product(totals[:, :-1, None], c[:, 1:]))
    out = c.reshape(4, -1)[:, :n].T
    return out / np.linalg.norm(out, axis=1, keepdims=True)
