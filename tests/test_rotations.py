import numpy as np
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from alohamora_lib import rotations

finite = st.floats(-1.0, 1.0, allow_nan=False)
quats = arrays(float, (8, 4), elements=finite).filter(lambda q: np.all(np.linalg.norm(q, axis=1) > 0.1))
unit_vectors = arrays(float, (5, 3), elements=finite).filter(
    lambda v: np.all(np.linalg.norm(v, axis=1) > 0.1)).map(lambda v: v / np.linalg.norm(v, axis=1, keepdims=True))


@given(quats, quats)
def test_quat_multiply_matches_scipy(p, q):
    expected = (Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat()
    got = rotations.quat_multiply(p / np.linalg.norm(p, axis=1, keepdims=True),
                                  q / np.linalg.norm(q, axis=1, keepdims=True))
    assert np.allclose(np.abs(np.einsum("ij,ij->i", expected, got)), 1.0)


@given(arrays(float, (37, 4), elements=finite).filter(lambda q: np.all(np.linalg.norm(q, axis=1) > 0.1)))
def test_cumulative_product_matches_a_loop(q):
    scan = Rotation.from_quat(rotations.cumulative_product(q / np.linalg.norm(q, axis=1, keepdims=True)))
    acc = Rotation.identity()
    for i, r in enumerate(Rotation.from_quat(q)):
        acc = acc * r
        assert np.degrees((acc.inv() * scan[i]).magnitude()) < 1e-6


@given(unit_vectors, unit_vectors)
def test_minimal_alignment_maps_src_to_dst_about_a_perpendicular_axis(src, dst):
    rot = rotations.align_vectors_minimal(src, dst)
    ok = np.einsum("ij,ij->i", src, dst) > -0.999  # antiparallel pairs have no unique axis
    assert np.allclose(rot.apply(src)[ok], dst[ok], atol=1e-8)
    assert np.allclose(np.einsum("ij,ij->i", rot.as_rotvec(), src)[ok], 0, atol=1e-8)


@settings(max_examples=50)
@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_euler_round_trip_and_up_vector(roll, pitch, yaw):
    rot = rotations.from_euler_zyx(roll, pitch, yaw)
    assert np.allclose(rotations.euler_zyx(rot)[0], [roll, pitch, yaw], atol=1e-9)
    up = rotations.up_in_body(rot)[0]
    assert np.allclose(up, [-np.sin(pitch), np.sin(roll) * np.cos(pitch), np.cos(roll) * np.cos(pitch)])


@given(quats, arrays(float, (8, 3), elements=st.floats(-5, 5)))
def test_quat_rotate_matches_scipy(q, v):
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    rot = Rotation.from_quat(q)
    assert np.allclose(rotations.quat_rotate(q, v), rot.apply(v), atol=1e-9)
    assert np.allclose(rotations.quat_rotate(q, v, inverse=True), rot.inv().apply(v), atol=1e-9)


@given(arrays(float, (8, 3), elements=st.one_of(st.floats(-3, 3), st.floats(-1e-7, 1e-7))))
def test_rotvec_to_quat_matches_scipy(v):
    got = Rotation.from_quat(rotations.rotvec_to_quat(v))
    assert np.degrees((got.inv() * Rotation.from_rotvec(v)).magnitude()).max() < 1e-7
