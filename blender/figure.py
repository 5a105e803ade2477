"""The picture of docs/blender.md: Blender's own workbench render of the walk, the original
action (grey) and the keys keypose wrote (orange) at the frame where they differ most.

    BLENDER_USER_SCRIPTS=... blender -b --addons keypose_blender --python blender/figure.py -- BVH OUT.png

Both armatures come from Blender's BVH importer; the operator runs with its defaults (cosine,
alpha 0.95, interp nlerp) on the second. Each bone is drawn as a thin box parented to it.
"""

import builtins
import sys

import bpy
import numpy as np

bvh, out = sys.argv[sys.argv.index("--") + 1:][:2]
from io_anim_bvh import import_bvh as importer  # noqa: E402

importer.open = lambda file, mode="r", *a, **k: builtins.open(file, mode.replace("U", ""), *a, **k)
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
scene = bpy.context.scene


def load(colour):
    bpy.ops.import_anim.bvh(filepath=bvh, update_scene_fps=True, update_scene_duration=True)
    arm = bpy.context.view_layer.objects.active
    material = bpy.data.materials.new(f"bones {colour}")
    material.diffuse_color = colour
    for bone in arm.data.bones:
        length = max(bone.length, 0.05)
        bpy.ops.mesh.primitive_cube_add(size=1.0)
        box = bpy.context.active_object
        box.scale = (0.25, length, 0.25)
        box.data.materials.append(material)
        box.parent = arm
        box.parent_type = "BONE"
        box.parent_bone = bone.name
        box.location = (0.0, -length / 2, 0.0)  # from the tail (the parent's origin) back to the head
    return arm


original = load((0.55, 0.55, 0.55, 1.0))
keyed = load((1.0, 0.45, 0.05, 1.0))
bpy.context.view_layer.objects.active = keyed
bpy.ops.keypose.extract_keys()
action = keyed.animation_data.action

# The frame where the two figures lie farthest apart.
first = int(action.fcurves[0].keyframe_points[0].co[0])
last = int(action.fcurves[0].keyframe_points[-1].co[0])
worst, worst_frame = -1.0, first
for frame in range(first, last + 1):
    scene.frame_set(frame)
    gap = max((original.pose.bones[b.name].head - keyed.pose.bones[b.name].head).length for b in keyed.data.bones)
    if gap > worst:
        worst, worst_frame = gap, frame
scene.frame_set(worst_frame)
centre = keyed.matrix_world @ keyed.pose.bones[0].head  # the root

camera_data = bpy.data.cameras.new("camera")
camera_data.type = "ORTHO"
camera_data.ortho_scale = 40.0
camera = bpy.data.objects.new("camera", camera_data)
scene.collection.objects.link(camera)
camera.location = (centre.x + 60.0, centre.y, 13.0)
camera.rotation_euler = (np.pi / 2, 0.0, np.pi / 2)  # looking along -X at the walker's side
scene.camera = camera
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.shading.light = "STUDIO"
scene.display.shading.color_type = "MATERIAL"
scene.render.resolution_x, scene.render.resolution_y = 400, 300
scene.render.image_settings.compression = 100
scene.render.image_settings.color_mode = "RGB"
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
print(f"figure: frame {worst_frame}, {action['keypose_keys']} keys, figures {worst:.3f} units apart, "
      f"max {action['keypose_max_cm']:.2f} cm, worst joint {action['keypose_worst_joint']}: {out}")
