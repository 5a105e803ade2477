"""Quaternion conversions on numpy arrays (frames x 4), for sampling a Blender action.

Conventions as keypose's (docs/conventions.md): quaternions (w, x, y, z), Hamilton product, column
vectors. Blender's rotation modes (Euler angles indexed by axis, axis-angle) become quaternions
here; quaternions become keypose's Euler channels with the package's keypose.euler_from_quaternions,
the library's own decomposition, not here. No bpy here.
"""

import numpy as np

_AXIS = {"X": 0, "Y": 1, "Z": 2}


def multiply(a, b):
    """Hamilton product of two (..., 4) arrays: rotates by b first, then a."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def conjugate(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def normalise(q):
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def axis_quaternions(axis, radians):
    """Rotations about one axis (0, 1, 2) by angles (frames,) in radians: (frames, 4)."""
    out = np.zeros((len(radians), 4))
    out[:, 0] = np.cos(radians / 2)
    out[:, 1 + axis] = np.sin(radians / 2)
    return out


def euler_to_quaternions(order, radians):
    """Blender's Euler rotation mode `order` ('XYZ': X applied first, R = Rz Ry Rx) with angles
    (frames, 3) indexed by axis x, y, z, in radians: (frames, 4)."""
    q = None
    for letter in order:  # the first letter acts first, so it is the rightmost factor
        axis = _AXIS[letter]
        r = axis_quaternions(axis, radians[:, axis])
        q = r if q is None else multiply(r, q)
    return q


def axis_angle_to_quaternions(values):
    """Blender's AXIS_ANGLE values (frames, 4): angle (radians), then the axis."""
    angle = values[:, 0]
    axis = values[:, 1:]
    length = np.linalg.norm(axis, axis=1, keepdims=True)
    axis = np.divide(axis, length, out=np.zeros_like(axis), where=length > 0)
    return np.concatenate([np.cos(angle / 2)[:, None], axis * np.sin(angle / 2)[:, None]], axis=1)


def to_matrices(q):
    """(frames, 4) unit quaternions to (frames, 3, 3) rotation matrices."""
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=1)


def same_hemisphere(q):
    """Quaternions (keys, 4) with each one's sign chosen in the previous one's hemisphere, so that
    Blender's component-wise LINEAR F-curves blend along the shorter arc (nlerp)."""
    out = np.array(q, dtype=float)
    for n in range(1, len(out)):
        if np.dot(out[n], out[n - 1]) < 0.0:
            out[n] = -out[n]
    return out
