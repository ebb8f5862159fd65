"""Rotation helpers against scipy.spatial.transform.Rotation and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from polycdpr.errors import InvalidInputError
from polycdpr.robot import (
    as_rotation_matrices,
    check_rotation_matrices,
    random_rotations,
    rotation_2d,
    rotation_from_quaternion,
    rotation_from_rpy,
    skew,
)

angles = st.floats(-10.0, 10.0, allow_nan=False)


def _rx(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@settings(max_examples=50, deadline=None)
@given(roll=angles, pitch=angles, yaw=angles)
def test_rpy_is_rz_ry_rx_and_scipy_extrinsic_xyz(roll: float, pitch: float, yaw: float) -> None:
    R = rotation_from_rpy(roll, pitch, yaw)
    np.testing.assert_allclose(R, _rz(yaw) @ _ry(pitch) @ _rx(roll), atol=1e-14)
    np.testing.assert_allclose(
        R, Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix(), atol=1e-14
    )


def test_rpy_batched() -> None:
    rng = np.random.default_rng(0)
    a = rng.uniform(-3, 3, (20, 3))
    R = rotation_from_rpy(a[:, 0], a[:, 1], a[:, 2])
    assert R.shape == (20, 3, 3)
    np.testing.assert_allclose(R, Rotation.from_euler("xyz", a).as_matrix(), atol=1e-14)
    with pytest.raises(InvalidInputError, match="same shape"):
        rotation_from_rpy(a[:, 0], a[:3, 1], a[:, 2])
    with pytest.raises(InvalidInputError, match="roll"):
        rotation_from_rpy(np.zeros((2, 2)), np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(InvalidInputError, match="finite"):
        rotation_from_rpy(np.nan, 0.0, 0.0)


def test_quaternion_scalar_last_like_scipy_and_scalar_first() -> None:
    rng = np.random.default_rng(1)
    q = rng.standard_normal((30, 4)) * 3.0  # not normalised: normalised inside
    np.testing.assert_allclose(
        rotation_from_quaternion(q), Rotation.from_quat(q).as_matrix(), atol=1e-14
    )
    np.testing.assert_allclose(
        rotation_from_quaternion(q[:, [3, 0, 1, 2]], scalar_first=True),
        Rotation.from_quat(q).as_matrix(),
        atol=1e-14,
    )
    assert rotation_from_quaternion(q[0]).shape == (3, 3)
    np.testing.assert_allclose(rotation_from_quaternion([0, 0, 0, 1]), np.eye(3))


def test_quaternion_bad_input() -> None:
    with pytest.raises(InvalidInputError, match="quaternion 1 is zero"):
        rotation_from_quaternion([[0, 0, 0, 1], [0, 0, 0, 0]])
    with pytest.raises(InvalidInputError, match=r"\(N, 4\)"):
        rotation_from_quaternion([1.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="finite"):
        rotation_from_quaternion([np.nan, 0, 0, 1])


def test_rotation_2d_and_skew() -> None:
    t = np.array([0.0, 0.3, -2.0])
    R = rotation_2d(t)
    assert R.shape == (3, 2, 2)
    np.testing.assert_allclose(R[1] @ [1.0, 0.0], [np.cos(0.3), np.sin(0.3)])
    np.testing.assert_allclose(rotation_2d(0.3), R[1])
    rng = np.random.default_rng(2)
    w, v = rng.standard_normal((2, 5, 3))
    np.testing.assert_allclose(np.einsum("kij,kj->ki", skew(w), v), np.cross(w, v), atol=1e-15)
    np.testing.assert_allclose(skew(w[0]) @ v[0], np.cross(w[0], v[0]), atol=1e-15)
    with pytest.raises(InvalidInputError, match="w must have shape"):
        skew([1.0, 2.0])


def test_random_rotations_are_rotations() -> None:
    R = random_rotations(500, 3)
    assert R.shape == (500, 3, 3)
    np.testing.assert_allclose(np.einsum("kji,kjl->kil", R, R), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    check_rotation_matrices(R)
    assert random_rotations(0).shape == (0, 3, 3)
    with pytest.raises(InvalidInputError, match="non-negative integer"):
        random_rotations(-1)


def test_check_rotation_matrices() -> None:
    R = random_rotations(6, 4)
    R[2] = R[2] @ np.diag([1.0, 1.0, -1.0])
    with pytest.raises(InvalidInputError, match=r"pose 2 has det"):
        check_rotation_matrices(R)
    R = random_rotations(6, 4)
    R[4, 0, 1] += 1e-6
    with pytest.raises(InvalidInputError, match=r"pose 4 has max \|R\^T R - I\|"):
        check_rotation_matrices(R)
    check_rotation_matrices(R, tol=1e-5)
    with pytest.raises(InvalidInputError, match="pose 7"):
        check_rotation_matrices(R, offset=3)


def test_as_rotation_matrices_accepts_scipy_and_arrays() -> None:
    rot = Rotation.from_rotvec([[0.1, 0.2, 0.3], [0.0, 0.0, 1.0]])
    mats, single = as_rotation_matrices(rot)
    assert mats.shape == (2, 3, 3) and not single
    mats, single = as_rotation_matrices(rot[0])
    assert mats.shape == (1, 3, 3) and single
    mats, single = as_rotation_matrices(np.eye(3))
    assert single
    with pytest.raises(InvalidInputError, match=r"\(3, 3\)"):
        as_rotation_matrices(np.zeros((2, 3)))
    with pytest.raises(InvalidInputError, match="rotation"):
        as_rotation_matrices(2.0 * np.eye(3))
    with pytest.raises(InvalidInputError, match="finite"):
        as_rotation_matrices(np.full((3, 3), np.inf))
    with pytest.raises(InvalidInputError, match="rotation matrix"):
        as_rotation_matrices("identity")


def test_rotation_tolerance_is_the_checks_bound() -> None:
    from polycdpr.robot.rotations import check_rotation_matrices, rotation_tolerance

    t = rotation_tolerance()
    R = np.eye(3)
    R[0, 0] += 0.45 * t  # |c0.c0 - 1| = 0.9 t: passes
    check_rotation_matrices(R[None])
    R[0, 0] = 1.0 + 0.55 * t  # 1.1 t: refused
    with pytest.raises(InvalidInputError, match="rotation"):
        check_rotation_matrices(R[None])
    assert rotation_tolerance(1e-6) == pytest.approx(1e3 * t)
    for bad in (-1.0, float("nan"), "x"):
        with pytest.raises(InvalidInputError, match="tol"):
            rotation_tolerance(bad)  # type: ignore[arg-type]
