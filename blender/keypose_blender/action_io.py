"""Reading an armature's action as a keypose.Motion, and writing key frames as a new action.

The joint frame (docs/blender.md): a bone with rest orientation B (its matrix_local, armature
space) and pose rotation P turns its children by the joint rotation R = B P B^-1 in armature
space, the parent-relative rotation a BVH file stores; it does not depend on the bone's rest
orientation or roll. Its translation from the parent joint is the rest offset (head minus the
parent's head, armature space) plus B times the pose location. So the Motion built here is the
BVH the armature came from (Blender's BVH importer puts the file's axes in armature space and its
axis change in the object's matrix), and keys written back as P = B^-1 R B with LINEAR
quaternion F-curves play keypose's nlerp reconstruction exactly (nlerp commutes with B).
"""

import re

import numpy as np

from . import pose_math

_EULER_MODES = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}
# Channels of a bone whose rotation mode is not an Euler order (quaternion, axis-angle): the
# CMU files' order. It only names the Euler angles keypose's features read.
DEFAULT_CHANNEL_ORDER = "ZYX"


# A quarter turn about -X: Blender's Z up back to Y up, (x, y, z) -> (x, z, -y).
_Z_UP_TO_Y_UP = np.array([np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0])


class ActionError(Exception):
    """A reason the action cannot be sampled or written; shown as a Blender report."""


def _bone_path(name, prop):
    return 'pose.bones["%s"].%s' % (name.replace("\\", "\\\\").replace('"', '\\"'), prop)


_PATH = re.compile(r'^pose\.bones\["((?:[^"\\]|\\.)*)"\]\.(\w+)$')


def _curves_by_bone(action):
    """{bone name: {property: {index: fcurve}}} of the action's pose-bone F-curves."""
    out = {}
    for fc in action.fcurves:
        match = _PATH.match(fc.data_path)
        if not match:
            continue
        name = re.sub(r"\\(.)", r"\1", match.group(1))
        out.setdefault(name, {}).setdefault(match.group(2), {})[fc.array_index] = fc
    return out


def frame_range(action):
    """The action's whole frames, first to last keyframe: (first, count). Not action.frame_range,
    which Blender widens to two frames for an action keyed on one."""
    ends = [fc.range() for fc in action.fcurves if len(fc.keyframe_points)]
    if not ends:
        raise ActionError(f"action {action.name} has no keyframes")
    first = int(round(min(e[0] for e in ends)))
    return first, int(round(max(e[1] for e in ends))) - first + 1


def _evaluate(curves, prop, size, default, frames):
    """(frames, size) values of one pose-bone property, a component without an F-curve holding
    the bone's current value (as Blender plays it)."""
    out = np.empty((len(frames), size))
    for index in range(size):
        fc = curves.get(prop, {}).get(index)
        if fc is None:
            out[:, index] = default[index]
        else:
            out[:, index] = [fc.evaluate(f) for f in frames]
    return out


# What gives a non-root bone position channels (the operator's `positions`): "moving", a location
# that moves, by the rule of keypose's FBX/glTF reader (keypose.translation_moves; Blender's FBX
# and glTF importers key a location on every bone); "keyed", any keyed location, as a BVH file's
# position channels (Blender's BVH importer keys a location exactly on the joints with position
# channels, still or not).
POSITIONS = ("moving", "keyed")


class SampledAction:
    """An action read at every whole frame: the keypose.Motion and what writing keys back needs."""

    def __init__(self, obj, action, frame_time, up="Y", positions="moving"):
        import keypose  # the package; installed beside the add-on (scripts/install-blender-addon.sh)

        if positions not in POSITIONS:
            raise ActionError(f"positions must be one of {', '.join(POSITIONS)}, got {positions!r}")

        bones = list(obj.data.bones)
        index = {b.name: n for n, b in enumerate(bones)}
        for n, b in enumerate(bones):
            if b.parent is not None and index[b.parent.name] >= n:
                raise ActionError(f"bone {b.name} comes before its parent {b.parent.name}")
        # The axes keypose sees: Blender's world axes (the object's rotation applied, not its scale),
        # with up "Y" turned back to Y up as the files Blender's importers read (their default axis
        # conversion, forward -Z and up Y to Blender's Z up, undone), so keys equal the file's.
        world = obj.matrix_world.to_quaternion()
        self.frame = np.array(world)
        if up == "Y":
            self.frame = pose_math.multiply(_Z_UP_TO_Y_UP, self.frame)
        self.frame_matrix = pose_math.to_matrices(self.frame[None, :])[0]
        self.first_frame, count = frame_range(action)
        if count < 2:
            raise ActionError(f"action {action.name} has one frame ({self.first_frame}): "
                              "keypose needs at least two")
        frames = np.arange(self.first_frame, self.first_frame + count, dtype=float)
        curves = _curves_by_bone(action)
        self.bones = bones
        self.bone_names = [b.name for b in bones]
        self.has_location = []  # per bone: whether the written action keys its location
        self.rest = []          # per bone: rest orientation as a quaternion (w, x, y, z)
        self.pose_rotation = []  # per bone: (frames, 4) pose quaternions P, normalised
        self.pose_location = []  # per bone: (frames, 3) pose locations
        names, parents, offsets, channels, end_sites = [], [], [], [], []
        columns = []
        for b in bones:
            pb = obj.pose.bones[b.name]
            bc = curves.get(b.name, {})
            if "scale" in bc:
                scale = _evaluate(bc, "scale", 3, tuple(pb.scale), frames)
                if np.max(np.abs(scale - 1.0)) > 1e-6:
                    raise ActionError(f"bone {b.name} is scaled in action {action.name}: keypose measures "
                                      "rotations and translations only")
            mode = pb.rotation_mode
            if mode == "QUATERNION":
                p = _evaluate(bc, "rotation_quaternion", 4, tuple(pb.rotation_quaternion), frames)
            elif mode == "AXIS_ANGLE":
                p = pose_math.axis_angle_to_quaternions(
                    _evaluate(bc, "rotation_axis_angle", 4, tuple(pb.rotation_axis_angle), frames))
            else:
                p = pose_math.euler_to_quaternions(
                    mode, _evaluate(bc, "rotation_euler", 3, tuple(pb.rotation_euler), frames))
            p = pose_math.normalise(p)
            location = _evaluate(bc, "location", 3, tuple(pb.location), frames)
            rest_matrix = b.matrix_local.to_3x3()
            rest = np.array(rest_matrix.to_quaternion())
            rest_axes = np.array([list(row) for row in rest_matrix])
            turn = self.frame_matrix
            # R = B P B^-1, in the channel order of the bone's Euler mode (as Blender's BVH importer
            # sets it from the file), else the default.
            order = mode if mode in _EULER_MODES else DEFAULT_CHANNEL_ORDER
            # In keypose's axes F: F B P B^-1 F^-1, F and B fixed, so nlerp of it is Blender's.
            fb = pose_math.multiply(self.frame, rest)
            joint = pose_math.multiply(pose_math.multiply(np.broadcast_to(fb, p.shape), p),
                                       np.broadcast_to(pose_math.conjugate(fb), p.shape))
            # Normalised: Blender's matrices are float32, so fb is a unit quaternion to about 1e-7.
            angles = keypose.euler_from_quaternions(pose_math.normalise(joint), order)
            head = np.array(b.head_local)
            offset = turn @ (head - np.array(b.parent.head_local) if b.parent is not None else head)
            own = [f"{c}rotation" for c in order]
            block = [angles]
            translation = offset[None, :] + location @ (turn @ rest_axes).T
            keyed = "location" in bc
            moves = b.parent is None or (keyed if positions == "keyed" else keypose.translation_moves(translation))
            if moves:
                own = ["Xposition", "Yposition", "Zposition"] + own
                block = [translation] + block
            elif keyed:
                # Keyed but still: the first frame's translation is the OFFSET (as keypose's
                # reader makes it), and that location is what the written keys hold.
                offset = translation[0]
                location = np.broadcast_to(location[0], location.shape)
            names.append(b.name)
            parents.append(index[b.parent.name] if b.parent is not None else -1)
            offsets.append(offset.tolist())
            channels.append(own)
            columns.append(np.concatenate(block, axis=1))
            end_sites.append([] if b.children else [(turn @ (np.array(b.tail_local) - head)).tolist()])
            self.has_location.append(moves or keyed)
            self.rest.append(rest)
            self.pose_rotation.append(p)
            self.pose_location.append(location)
        skeleton = keypose.Skeleton(names, parents, offsets, channels, end_sites)
        self.motion = keypose.Motion(np.concatenate(columns, axis=1), skeleton, frame_time)


def write_keys(obj, source, sampled, file_keys, name):
    """A new action holding keyframes only at the key frames (Blender frame = first frame + file
    frame), quaternion rotations in one hemisphere from key to key and locations, all LINEAR."""
    import bpy

    action = bpy.data.actions.new(name)
    rows = np.asarray(file_keys, dtype=int)
    blender_frames = (rows + sampled.first_frame).astype(float)
    for n, bone_name in enumerate(sampled.bone_names):
        group = action.groups.new(bone_name)
        quats = pose_math.same_hemisphere(sampled.pose_rotation[n][rows])
        props = [("rotation_quaternion", quats)]
        if sampled.has_location[n]:
            props.insert(0, ("location", sampled.pose_location[n][rows]))
        for prop, values in props:
            for index in range(values.shape[1]):
                fc = action.fcurves.new(_bone_path(bone_name, prop), index=index, action_group=group.name)
                fc.keyframe_points.add(len(rows))
                co = np.empty(2 * len(rows))
                co[0::2] = blender_frames
                co[1::2] = values[:, index]
                fc.keyframe_points.foreach_set("co", co)
                fc.keyframe_points.foreach_set("interpolation", [1] * len(rows))  # LINEAR
                fc.update()
    action["keypose_source_action"] = source.name
    return action
