# Blender 3.4 (Debian, `blender -b --python export_scene.py -- BVH OUT_DIR`): the BVH imported
# with Blender's importer (scene frame rate and duration from the file), then exported as FBX
# (baked, no leaf bones, no key simplification: bake_anim_simplify_factor=0, so every frame's key
# stays and the file holds the BVH's motion exactly), and again with the bones renamed to
# Mixamo's names (as ../shared/fbx/02_01_mixamo_names.fbx). Writes OUT_DIR/exact.fbx and
# OUT_DIR/exact_mixamo_names.fbx.
import builtins
import os
import sys

import bpy

_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    # Blender 3.4's BVH importer opens with mode 'rU', which Python 3.11 no longer accepts.
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_without_u

bvh, out = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=bvh, update_scene_fps=True, update_scene_duration=True)
fbx = dict(bake_anim=True, add_leaf_bones=False, bake_anim_simplify_factor=0.0)
bpy.ops.export_scene.fbx(filepath=os.path.join(out, "exact.fbx"), **fbx)

MIXAMO = {"LowerBack": "Spine", "Spine": "Spine1", "Spine1": "Spine2"}
MIXAMO_LIMBS = {"Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg", "RightLeg",
                "RightFoot", "RightToeBase", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm",
                "LeftHand", "LeftHandIndex1", "RightShoulder", "RightArm", "RightForeArm", "RightHand",
                "RightHandIndex1"}
arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
for bone in arm.data.bones:
    if bone.name in MIXAMO:
        bone.name = "mixamorig:" + MIXAMO[bone.name]
    elif bone.name in MIXAMO_LIMBS:
        bone.name = "mixamorig:" + bone.name
bpy.ops.export_scene.fbx(filepath=os.path.join(out, "exact_mixamo_names.fbx"), **fbx)
