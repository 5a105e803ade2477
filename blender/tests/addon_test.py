"""The keypose add-on in the real Blender, headless (CTest blender_addon; docs/blender.md).

blender -b --addons keypose_blender --python blender/tests/addon_test.py -- KEYPOSE_BIN BVH POSITIONS_BVH GLB FBX...

On the BVH imported by Blender's BVH importer and on the armatures Blender's FBX importer makes of
Blender's own FBX exports of it: the Motion the add-on samples is the one `keypose.read` reads from
the imported file, the operator's keys equal `keypose extract` on that file for three option sets,
every animated F-curve of the written action has keyframes exactly at those keys
(file frame f is Blender frame f + the import's first frame), Blender's pose at every analysed
frame puts every joint within 0.01 mm of keypose's nlerp reconstruction, the original action is
unchanged and comes back with keypose.restore_action; one click of Restore and Blender's undo give
it back too; positions="keyed" on a BVH with still position channels and the keys on Blender's
glTF import equal the CLI's on those files; with the contact and per-joint promises the keys
equal the CLI's on the BVH and the panel shows the CLI's promises line; and the errors (a
pattern matching no joint among them) are reports that leave the action untouched.
"""

import builtins
import json
import subprocess
import sys
import types

import bpy
import numpy as np

import keypose
from keypose_blender import action_io, pose_math

KEYPOSE_BIN, BVH, POSITIONS_BVH, GLB, *FBXS = sys.argv[sys.argv.index("--") + 1:]
TOLERANCE_MM = 0.01
OPTION_SETS = [
    ({"alpha": 0.95}, ["--alpha", "0.95"]),
    ({"keys": 20}, ["--keys", "20"]),
    ({"method": "optimal", "max_error_cm": 2.0}, ["--method", "optimal", "--max-error", "2", "--interp", "nlerp"]),
]
failures = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what)
    if not condition:
        failures.append(what)


def cli_keys(path, flags):
    out = subprocess.run([KEYPOSE_BIN, "extract", path, "--json", *flags], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["keys"]


def clear_scene():
    # Not read_factory_settings: that would disable the add-on.
    for collection in (bpy.data.objects, bpy.data.armatures, bpy.data.meshes, bpy.data.actions):
        for item in list(collection):
            collection.remove(item)


def import_bvh(path):
    # Debian's Blender 3.4 importer opens the file with mode 'rU', which Python 3.11 refuses.
    from io_anim_bvh import import_bvh as importer
    importer.open = lambda file, mode="r", *a, **k: builtins.open(file, mode.replace("U", ""), *a, **k)
    bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True)
    return bpy.context.view_layer.objects.active


def import_fbx(path):
    bpy.ops.import_scene.fbx(filepath=path)
    arm = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    bpy.context.view_layer.objects.active = arm
    return arm


def snapshot(action):
    out = {}
    for fc in action.fcurves:
        co = np.empty(2 * len(fc.keyframe_points))
        fc.keyframe_points.foreach_get("co", co)
        out[(fc.data_path, fc.array_index)] = co
    return out


def same_snapshot(a, b):
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def posed_joints(arm, sampled):
    """Blender's joint positions (bone heads, in bone order) in world space, turned to keypose's
    axes and in armature units (the object's rotation undone with the axes, its scale divided out)."""
    world = arm.matrix_world
    scale = np.array(world.to_scale())
    heads = np.array([list(world @ arm.pose.bones[b.name].head) for b in arm.data.bones])
    heads -= np.array(world.translation)
    turn_back = pose_math.to_matrices(pose_math.multiply(sampled.frame, pose_math.conjugate(
        np.array(world.to_quaternion())))[None, :])[0]
    return (heads @ turn_back.T) / scale


def same_motion_as_keypose_reads(sampled, path, label):
    """The Motion the add-on samples is the one keypose reads from the imported file: the same
    joints, channels and OFFSETs, the same values up to what the two importers round."""
    read = keypose.read(path)
    motion = sampled.motion
    check(motion.joint_names == read.joint_names and motion.channel_layout == read.channel_layout,
          f"{label}: the sampled Motion has keypose read's joints and {len(read.channel_layout)} channels")
    if motion.channel_layout != read.channel_layout or motion.frames != read.frames:
        return
    # The OFFSETs of the joints without position channels: where a joint has them, they replace
    # its OFFSET (docs/conventions.md), and the glTF reader and importer disagree on the root's.
    still = [j for j, channels in enumerate(read.skeleton.channels) if "Xposition" not in channels]
    offsets = float(np.abs(np.asarray(motion.offsets)[still] - np.asarray(read.offsets)[still]).max(initial=0.0))
    values = float(np.abs(np.asarray(motion.channels) - np.asarray(read.channels)).max())
    check(offsets < 1e-4 and values < 0.01,
          f"{label}: OFFSETs of the {len(still)} joints without position channels within {offsets:.1e} units, "
          f"channels within {values:.1e} (degrees, units) of keypose read at all {read.frames} frames")


def run_option_sets(arm, label, path):
    scene = bpy.context.scene
    source = arm.animation_data.action
    modes = {pb.name: pb.rotation_mode for pb in arm.pose.bones}
    before = snapshot(source)
    render = scene.render
    # keypose's own numbers on the motion the operator samples (what the panel shows).
    sampled = action_io.SampledAction(arm, source, render.fps_base / render.fps)
    same_motion_as_keypose_reads(sampled, path, label)
    for options, flags in OPTION_SETS:
        what = f"{label} {options}"
        result = bpy.ops.keypose.extract_keys(**options)
        check(result == {"FINISHED"}, f"{what}: operator finished")
        written = arm.animation_data.action
        check(written is not source and written["keypose_source_action"] == source.name,
              f"{what}: a new action is assigned")
        ex = keypose.extract(sampled.motion, interp="nlerp", **options)
        keys = ex.keys.tolist()
        cli = cli_keys(path, flags)
        check(keys == cli, f"{what}: keys equal keypose extract {path.rsplit('/', 1)[-1]} {' '.join(flags)} "
                           f"({len(cli)} keys)")
        check(written["keypose_keys"] == len(keys) and written["keypose_E"] == ex.E, f"{what}: panel numbers")
        frames = [float(k + sampled.first_frame) for k in keys]
        animated = [fc for fc in written.fcurves]
        check(len(animated) > 0 and all([kp.co[0] for kp in fc.keyframe_points] == frames for fc in animated),
              f"{what}: every one of {len(animated)} F-curves keyed at exactly the {len(frames)} key frames")
        check(all(kp.interpolation == "LINEAR" for fc in animated for kp in fc.keyframe_points),
              f"{what}: LINEAR keys")
        # Blender plays what keypose measured: every analysed frame, every joint and End Site.
        reconstruction = ex.reconstruction.positions()
        mm_per_unit = ex.to_dict()["error"]["unit_cm"] * 10.0
        worst = 0.0
        for row in range(ex.reconstruction.frames):
            scene.frame_set(ex.first_frame + row + sampled.first_frame)
            worst = max(worst, float(np.abs(posed_joints(arm, sampled) - reconstruction[row]).max()))
        check(worst * mm_per_unit < TOLERANCE_MM,
              f"{what}: Blender's pose within {worst * mm_per_unit:.2e} mm of keypose's reconstruction "
              f"at all {ex.reconstruction.frames} frames")
        result = bpy.ops.keypose.restore_action()
        check(result == {"FINISHED"} and arm.animation_data.action is source
              and {pb.name: pb.rotation_mode for pb in arm.pose.bones} == modes,
              f"{what}: restore_action gives back the original action and rotation modes")
        check(same_snapshot(before, snapshot(source)), f"{what}: original action unchanged")


class PanelLayout:
    """Records what a panel's draw puts in its layout: the operators (buttons) and the labels."""

    def __init__(self):
        self.operators, self.labels = [], []

    def operator(self, idname, **_):
        self.operators.append(idname)

    def label(self, text="", **_):
        self.labels.append(text)

    def column(self, **_):
        return self

    def separator(self):
        pass


def drawn_panel():
    panel = types.SimpleNamespace(layout=PanelLayout())
    keypose_blender.KEYPOSE_PT_keys.draw(panel, bpy.context)
    return panel.layout


def click(operator, **options):
    """An operator run as a click runs it: with an undo push (bpy.ops pushes none by default)."""
    return operator("EXEC_DEFAULT", True, **options)


def gltf_keys(path):
    """Blender's glTF importer: keys equal `keypose extract` on the .glb, at alpha 0.95. The importer
    turns the file's seconds into frames at the scene's frame rate, so the scene is set to the
    file's first (at Blender's default 24 fps the 120 fps walk would be resampled to 70 frames)."""
    clear_scene()
    np.bool = bool  # Debian's Blender 3.4 glTF importer still uses it; numpy 1.24 removed it
    bpy.context.scene.render.fps, bpy.context.scene.render.fps_base = round(keypose.read(path).fps), 1.0
    bpy.ops.import_scene.gltf(filepath=path)
    arm = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    bpy.context.view_layer.objects.active = arm
    label = path.rsplit("/", 1)[-1]
    render = bpy.context.scene.render
    sampled = action_io.SampledAction(arm, arm.animation_data.action, render.fps_base / render.fps)
    same_motion_as_keypose_reads(sampled, path, label)
    result = bpy.ops.keypose.extract_keys()
    keys = [round(kp.co[0]) - sampled.first_frame for kp in arm.animation_data.action.fcurves[0].keyframe_points]
    cli = cli_keys(path, ["--alpha", "0.95"])
    check(result == {"FINISHED"} and keys == cli, f"{label}: keys equal keypose extract {label} --alpha 0.95 "
                                                  f"({len(cli)} keys)")


def restore_and_undo(arm_name):
    """The original action comes back with one click of the panel's Restore button, and with
    Blender's undo. Headless, the undo stack exists only after an explicit ed.undo_push (Blender
    skips its creation in background mode); then each click with an undo push is one step, and
    ed.undo() reloads the state before it (global undo: objects are new Python references)."""
    arm = bpy.data.objects[arm_name]
    source = arm.animation_data.action
    source_name = source.name
    modes = {pb.name: pb.rotation_mode for pb in arm.pose.bones}
    before = snapshot(source)
    check(bpy.context.preferences.edit.undo_steps > 0 and bpy.context.preferences.edit.use_global_undo,
          f"undo: {bpy.context.preferences.edit.undo_steps} undo steps, global undo")
    bpy.ops.ed.undo_push(message="keypose test: before extracting")
    check(click(bpy.ops.keypose.extract_keys, keys=20) == {"FINISHED"}, "undo: Extract Key Poses clicked")
    written_name = bpy.data.objects[arm_name].animation_data.action.name
    layout = drawn_panel()
    check(layout.operators == ["keypose.extract_keys", "keypose.restore_action"] and "20 keys (cosine, nlerp)" in
          layout.labels, f"panel: {layout.labels} and the buttons {layout.operators}")
    check(click(bpy.ops.keypose.restore_action) == {"FINISHED"}, "undo: Restore Original Action clicked")
    arm = bpy.data.objects[arm_name]
    check(arm.animation_data.action.name == source_name and written_name in bpy.data.actions
          and {pb.name: pb.rotation_mode for pb in arm.pose.bones} == modes
          and same_snapshot(before, snapshot(arm.animation_data.action)),
          f"one click of Restore: action {source_name} and the rotation modes back, unchanged; {written_name} kept")
    check("keypose.restore_action" not in drawn_panel().operators, "panel: no Restore button on the original action")
    check(bpy.ops.ed.undo() == {"FINISHED"}, "undo: ed.undo() of the restore")
    check(bpy.data.objects[arm_name].animation_data.action.name == written_name, f"undo: {written_name} back")
    check(bpy.ops.ed.undo() == {"FINISHED"}, "undo: ed.undo() of the extraction")
    arm = bpy.data.objects[arm_name]
    check(arm.animation_data.action.name == source_name and written_name not in bpy.data.actions
          and {pb.name: pb.rotation_mode for pb in arm.pose.bones} == modes
          and same_snapshot(before, snapshot(arm.animation_data.action)),
          f"undo: action {source_name} and the rotation modes back, unchanged; {written_name} gone")
    check(bpy.ops.ed.redo() == {"FINISHED"} and bpy.data.objects[arm_name].animation_data.action.name == written_name,
          f"redo: {written_name} back")


def out_text(path, flags):
    return subprocess.run([KEYPOSE_BIN, "extract", path, *flags], check=True, capture_output=True, text=True).stdout


def typed_floats():
    """Blender keeps a FloatProperty as float32: 0.3 reads back as 0.30000001192092896. The add-on
    hands keypose the decimal that was set (so a 0.3 cm bound is the CLI's --max-error 0.3); numpy
    prints a float32 as that shortest decimal, the reference here."""
    bpy.types.Scene.keypose_test_float = bpy.props.FloatProperty()
    scene = bpy.context.scene
    scene.keypose_test_float = 0.3
    check(scene.keypose_test_float != 0.3, f"FloatProperty 0.3 is stored as float32 ({scene.keypose_test_float!r})")
    for typed in (0.3, 0.95, 2.0, 1e-3, 123.456, 7.25e-6):
        scene.keypose_test_float = typed
        given = keypose_blender._as_typed(scene.keypose_test_float)
        check(given == typed == float(str(np.float32(typed))), f"FloatProperty {typed!r} handed to keypose as {given!r}")
    del bpy.types.Scene.keypose_test_float


def promises(arm_name, path):
    """The contact and per-joint promises: the operator's keys equal `keypose extract` on the BVH
    with the same promises (the CLI's --max-contact-error / --joint-error), the panel shows each
    promise's measured max and met, as the CLI measures it; a rule whose pattern matches no joint
    is the library's refusal, reported, with the action untouched."""
    arm = bpy.data.objects[arm_name]
    source = arm.animation_data.action
    before = snapshot(source)
    render = bpy.context.scene.render
    first_frame = action_io.SampledAction(arm, source, render.fps_base / render.fps).first_frame
    check(keypose_blender._joint_rules("joint_error", " *Hand*=1, *Foot*=0.5 Head=2,") ==
          {"*Hand*": 1.0, "*Foot*": 0.5, "Head": 2.0}, "joint rules split at commas and spaces")
    try:
        keypose_blender._joint_rules("joint_error", "*Hand*=1 *Hand*=2")
        check(False, "a pattern given twice: no error")
    except ValueError as e:
        check("given twice" in str(e), f"a pattern given twice: {e}")
    cases = [
        ({"method": "optimal", "max_error_cm": 2.0, "max_contact_error_cm": 0.5},
         ["--method", "optimal", "--max-error", "2", "--max-contact-error", "0.5", "--interp", "nlerp"]),
        ({"method": "optimal", "max_error_cm": 2.0, "joint_error": "*Hand*=1"},
         ["--method", "optimal", "--max-error", "2", "--joint-error", "*Hand*=1", "--interp", "nlerp"]),
    ]
    for options, flags in cases:
        what = f"BVH promises {options}"
        result = bpy.ops.keypose.extract_keys(**options)
        written = bpy.data.objects[arm_name].animation_data.action
        keys = [round(kp.co[0]) - first_frame for kp in written.fcurves[0].keyframe_points]
        out = subprocess.run([KEYPOSE_BIN, "extract", path, "--json", *flags], check=True, capture_output=True,
                             text=True)
        cli = json.loads(out.stdout)
        check(result == {"FINISHED"} and keys == cli["keys"],
              f"{what}: keys equal keypose extract {path.rsplit('/', 1)[-1]} {' '.join(flags)} ({len(keys)} keys)")
        shown = json.loads(written["keypose_promises"])
        expected = cli["promises"]
        measured = [(shown["contact"] or {}).get("measured_max_cm")] + [r["measured_max_cm"] for r in shown["joints"]]
        cli_line = out_text(path, flags).split("promises:", 1)[1].split("\n", 1)[0].strip()
        cli_measured = [(expected["contact"] or {}).get("measured_max_cm")] + [
            r["measured_max_cm"] for r in expected["joints"]]
        check(all(a is None and b is None or abs(a - b) < 1e-3 for a, b in zip(measured, cli_measured))
              and len(measured) == len(cli_measured)
              and [r["joints"] for r in shown["joints"]] == [r["joints"] for r in expected["joints"]]
              and (shown["contact"] or {}).get("met", True) and all(r["met"] for r in shown["joints"]),
              f"{what}: promises measured {measured} cm, met, the CLI's {cli_measured} within 1e-3 cm")
        lines = keypose_blender._promise_lines(shown)
        labels = drawn_panel().labels
        check(lines and all(line in labels for line in lines) and "; ".join(lines) == cli_line,
              f"{what}: panel lines {lines}, worded and measured as the CLI's promises line")
        check(bpy.ops.keypose.restore_action() == {"FINISHED"}, f"{what}: restored")
    actions = set(bpy.data.actions.keys())
    expect_report("a pattern matching no joint", 'joint_error: the pattern "nosuchjoint*" matches no joint',
                  joint_error="nosuchjoint*=1")
    expect_report("a rule without a value", "expected PATTERN=VALUE", joint_error="*Hand*=")
    expect_report("a bound of 0", "needs max_error_cm > 0 or max_angle_deg > 0", joint_angle="*Hand*=0")
    arm = bpy.data.objects[arm_name]
    check(arm.animation_data.action is source and same_snapshot(before, snapshot(source))
          and set(bpy.data.actions.keys()) == actions,
          "refusals: the original action still assigned and unchanged, no other action written")


def still_position_channels(path):
    """A BVH with position channels on every joint, most of them still (Bandai Namco's walk):
    Blender's BVH importer keys a location on each; positions="keyed" reads them all, as
    `keypose extract` on the BVH does, the default "moving" only those that move (as keypose's
    FBX reader would)."""
    clear_scene()
    arm = import_bvh(path)
    label = path.rsplit("/", 1)[-1]
    render = bpy.context.scene.render
    read = keypose.read(path)
    moving = action_io.SampledAction(arm, arm.animation_data.action, render.fps_base / render.fps)
    check(len(moving.motion.channel_layout) < len(read.channel_layout),
          f"{label}: positions moving, {len(moving.motion.channel_layout)} channels of the file's "
          f"{len(read.channel_layout)}")
    keyed = action_io.SampledAction(arm, arm.animation_data.action, render.fps_base / render.fps, positions="keyed")
    same_motion_as_keypose_reads(keyed, path, f"{label} positions keyed")
    result = bpy.ops.keypose.extract_keys(positions="keyed")
    keys = [round(kp.co[0]) - keyed.first_frame for kp in arm.animation_data.action.fcurves[0].keyframe_points]
    cli = cli_keys(path, ["--alpha", "0.95"])
    check(result == {"FINISHED"} and keys == cli,
          f"{label} positions keyed: keys equal keypose extract {label} --alpha 0.95 ({len(cli)} keys)")


def expect_report(what, needle, **options):
    try:
        bpy.ops.keypose.extract_keys(**options)
    except RuntimeError as e:  # an ERROR report, raised as such when the operator runs from Python
        message = str(e)
        check(needle in message and "Traceback" not in message, f"report {what}: {message.strip()}")
        return
    check(False, f"report {what}: no error reported")


def error_reports():
    clear_scene()
    expect_report("nothing active", "not an armature")
    bpy.ops.mesh.primitive_cube_add()
    expect_report("a mesh", "not an armature")
    bpy.ops.object.armature_add()
    arm = bpy.context.view_layer.objects.active
    expect_report("no action", "has no action")
    bpy.ops.object.mode_set(mode="POSE")
    arm.pose.bones[0].keyframe_insert("location", frame=5)
    bpy.ops.object.mode_set(mode="OBJECT")
    expect_report("one frame", "one frame")
    arm.pose.bones[0].location = (0.0, 1.0, 0.0)
    arm.pose.bones[0].keyframe_insert("location", frame=9)
    expect_report("a library refusal", "keypose:", keys=50)


import keypose_blender  # noqa: E402

for menu in ("GRAPH_MT_key", "DOPESHEET_MT_key", "VIEW3D_MT_pose"):
    check(keypose_blender._menu in getattr(bpy.types, menu)._dyn_ui_initialize(), f"Extract Key Poses in {menu}")
clear_scene()
arm = import_bvh(BVH)
run_option_sets(arm, "BVH", BVH)
promises(arm.name, BVH)
typed_floats()
restore_and_undo(arm.name)
still_position_channels(POSITIONS_BVH)
for fbx in FBXS:
    clear_scene()
    arm = import_fbx(fbx)
    run_option_sets(arm, fbx.rsplit("/", 1)[-1], fbx)
gltf_keys(GLB)
error_reports()
print(f"addon test: {len(failures)} failures")
sys.exit(1 if failures else 0)
