"""The Blender add-on's quaternion conversions (blender/keypose_blender/pose_math.py), which need no
Blender, and keypose.euler_from_quaternions, the library's decomposition the add-on reads Euler
channels with: Euler channels in keypose's convention come back from their quaternions."""

import importlib.util
import itertools
import pathlib

import numpy as np
import pytest

import keypose

_PATH = pathlib.Path(__file__).resolve().parents[2] / "blender" / "keypose_blender" / "pose_math.py"
_SPEC = importlib.util.spec_from_file_location("pose_math", _PATH)
pose_math = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(pose_math)


def channel_quaternions(channel_axes, degrees):
    """R = R_i(a) R_j(b) R_k(c) for channels "ijk" with values (frames, 3) in channel order."""
    q = None
    for axis, column in zip(channel_axes, degrees.T):
        r = pose_math.axis_quaternions("XYZ".index(axis), np.radians(column))
        q = r if q is None else pose_math.multiply(q, r)
    return q


@pytest.mark.parametrize("order", ["".join(p) for p in itertools.permutations("XYZ")])
def test_every_order_comes_back(order):
    rng = np.random.default_rng(7)
    angles = np.column_stack([rng.uniform(-179, 179, 200), rng.uniform(-89, 89, 200), rng.uniform(-179, 179, 200)])
    back = keypose.euler_from_quaternions(channel_quaternions(order, angles), order)
    assert np.abs(back - angles).max() < 1e-9


def test_euler_from_quaternions_is_the_librarys_decomposition():
    # At gimbal lock the library puts the whole turn in the first angle, the third is 0
    # (docs/conventions.md): Rz(10) Ry(90) Rx(20) = Rz(-10) Ry(90), Rz(0) Ry(-90) Rx(30) = Rz(30) Ry(-90).
    locked = channel_quaternions("ZYX", np.array([[10.0, 90.0, 20.0], [0.0, -90.0, 30.0]]))
    angles = keypose.euler_from_quaternions(locked)
    assert np.abs(angles - [[-10.0, 90.0, 0.0], [30.0, -90.0, 0.0]]).max() < 1e-6
    assert np.abs(np.abs(np.sum(channel_quaternions("ZYX", angles) * locked, axis=1)) - 1.0).max() < 1e-12
    assert keypose.euler_from_quaternions(np.zeros((0, 4))).shape == (0, 3)
    assert keypose.euler_from_quaternions([[1, 0, 0, 0]], "XYZ").tolist() == [[0.0, 0.0, 0.0]]


@pytest.mark.parametrize("quaternions,order,error,message", [
    (np.ones((2, 3)), "ZYX", ValueError, r"^quaternions: expected an \(n x 4\) array-like .* got shape \(2, 3\)$"),
    ([[2.0, 0, 0, 0]], "ZYX", ValueError, r"^quaternions: row 0 has length 2, not a unit quaternion \(within 1e-6\)$"),
    ([[1.0, 0, 0, 0], [1.0, 0, 0, np.nan]], "ZYX", ValueError, r"^quaternions: row 1 is not finite$"),
    ([[1.0, 0, 0, 0], [1.0, 0]], "ZYX", TypeError, r"^quaternions: .*\(rows of equal length\)$"),
    ([[True, False, False, False]], "ZYX", TypeError, r"^quaternions: .*, got bool values$"),
    ("1000", "ZYX", TypeError, r"^quaternions: .*, got str$"),
    ([[1.0, 0, 0, 0]], "XYX", ValueError, r'^order: "XYX" is not an Euler order \(XYZ, XZY, YXZ, YZX, ZXY, ZYX'),
    ([[1.0, 0, 0, 0]], 3, TypeError, r"^order: expected a str, got int$"),
])
def test_euler_from_quaternions_refuses_what_it_cannot_read(quaternions, order, error, message):
    with pytest.raises(error, match=message):
        keypose.euler_from_quaternions(quaternions, order)


def test_blender_euler_modes_apply_their_first_letter_first():
    # Blender's mode "XYZ" turns about X first: R = Rz Ry Rx, keypose's channels "ZYX".
    rng = np.random.default_rng(3)
    by_axis = np.radians(rng.uniform(-80, 80, (50, 3)))
    q = pose_math.euler_to_quaternions("XYZ", by_axis)
    expected = channel_quaternions("ZYX", np.degrees(by_axis[:, ::-1]))
    assert np.abs(np.abs(np.sum(q * expected, axis=1)) - 1.0).max() < 1e-12


@pytest.fixture(scope="module")
def walk(data):
    return keypose.read(str(data / "cmu" / "02_01.bvh"))


def test_the_walk_comes_back_with_the_file_values(walk):
    # cmu/02_01.bvh keeps its angles in the decomposition's ranges, so they come back as written.
    worst = 0.0
    for joint, channels in zip(walk.joint_names, walk.skeleton.channels):
        rotations = [c for c in channels if c.endswith("rotation")]
        columns = [walk.channel_layout.index((joint, c)) for c in rotations]
        order = "".join(c[0] for c in rotations)
        values = walk.channels[:, columns]
        back = keypose.euler_from_quaternions(channel_quaternions(order, values), order)
        worst = max(worst, float(np.abs(back - values).max()))
    assert worst < 1e-9


def test_same_hemisphere_flips_only_what_crosses():
    q = np.array([[1.0, 0, 0, 0], [-0.9, -0.1, 0, 0], [0.8, 0.2, 0, 0]])
    out = pose_math.same_hemisphere(q)
    assert out.tolist() == [[1.0, 0, 0, 0], [0.9, 0.1, 0, 0], [0.8, 0.2, 0, 0]]


def test_translation_moves_is_the_readers_rule():
    # 1e-5 x (1 + |first|) in some component; |first| = 5 gives 6e-5 (tests/io/scene_reader_test.cpp).
    first = [3.0, 4.0, 0.0]
    assert not keypose.translation_moves(np.array([first, first, first]))
    assert not keypose.translation_moves([first, [3.0 + 5.9e-5, 4.0, 0.0], [3.0, 4.0 - 5.9e-5, 5.9e-5]])
    assert keypose.translation_moves([first, first, [3.0, 4.0, -6.1e-5]])
    assert keypose.translation_moves(np.array([[0.0, 0.0, 0.0], [0.0, 1.1e-5, 0.0]], dtype=np.float32))
    assert not keypose.translation_moves(np.empty((0, 3)))
    assert not keypose.translation_moves([first])
    with pytest.raises(ValueError, match=r"\(n x 3\)"):
        keypose.translation_moves(np.zeros((4, 2)))
    with pytest.raises(TypeError, match="translation"):
        keypose.translation_moves("0 0 0")
