"""keypose's keys against Blender's Graph Editor Decimate on the same action (docs/blender.md).

    BLENDER_USER_SCRIPTS=... blender -b --addons keypose_blender --python blender/decimate_compare.py -- BVH KEYS

Imports BVH four times with Blender's BVH importer: the original, one given keypose's KEYS keys
(`extract_keys(keys=KEYS)`, cosine, interp nlerp), one the KEYS keys of least cm (`method="optimal",
objective="position"`), one thinned by Decimate (ratio mode, every F-curve
keeping about KEYS keys: factor 1 - KEYS / frames). Both are measured the same way against the
original, by Blender: every bone head at every frame the keys span, in centimetres (the CMU
unit, 2.54 / 0.45 cm); and the foot slide: the distance a foot (LeftFoot, RightFoot, either toe
joint) moves in the horizontal plane between consecutive frames while the original's foot is
still (moves under 0.2 cm a frame) and low (within 5 cm of its lowest height), summed.
"""

import builtins
import sys

import bpy
import numpy as np

bvh, keys = sys.argv[sys.argv.index("--") + 1:][:2]
keys = int(keys)
CM_PER_UNIT = 2.54 / 0.45
FEET = ("LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase")

from io_anim_bvh import import_bvh as importer  # noqa: E402

importer.open = lambda file, mode="r", *a, **k: builtins.open(file, mode.replace("U", ""), *a, **k)
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
scene = bpy.context.scene


def load():
    bpy.ops.import_anim.bvh(filepath=bvh, update_scene_fps=True, update_scene_duration=True)
    return bpy.context.view_layer.objects.active


original, keyed, best, decimated = load(), load(), load(), load()
frames = int(original.animation_data.action.frame_range[1] - original.animation_data.action.frame_range[0]) + 1
bpy.context.view_layer.objects.active = keyed
bpy.ops.keypose.extract_keys(keys=keys)
bpy.context.view_layer.objects.active = best
bpy.ops.keypose.extract_keys(keys=keys, method="optimal", objective="position")

# Decimate in a Graph Editor (headless, it needs show_only_selected off), every key selected; the
# other armatures lend their actions out meanwhile so that only the third one's curves are shown.
lent = {arm: arm.animation_data.action for arm in (original, keyed, best)}
for arm in lent:
    arm.animation_data.action = None
window = bpy.context.window_manager.windows[0]
area = next(a for a in window.screen.areas if a.type == "DOPESHEET_EDITOR")
area.type = "GRAPH_EDITOR"
area.spaces.active.dopesheet.show_only_selected = False
region = next(r for r in area.regions if r.type == "WINDOW")
factor = 1.0 - keys / frames
with bpy.context.temp_override(window=window, screen=window.screen, area=area, region=region):
    bpy.ops.graph.select_all(action="SELECT")
    bpy.ops.graph.decimate(mode="RATIO", factor=factor)
for arm, action in lent.items():
    arm.animation_data.action = action
curves = decimated.animation_data.action.fcurves
counts = [len(fc.keyframe_points) for fc in curves]
keyed_frames = {kp.co[0] for fc in curves for kp in fc.keyframe_points}

action = keyed.animation_data.action
first = int(action.fcurves[0].keyframe_points[0].co[0])
last = int(action.fcurves[0].keyframe_points[-1].co[0])
names = [b.name for b in original.data.bones]


def heads(arm):
    return np.array([list(arm.matrix_world @ arm.pose.bones[n].head) for n in names])


posed = {"original": [], "keypose": [], "keypose optimal position": [], "decimate": []}
for frame in range(first, last + 1):
    scene.frame_set(frame)
    posed["original"].append(heads(original))
    posed["keypose"].append(heads(keyed))
    posed["keypose optimal position"].append(heads(best))
    posed["decimate"].append(heads(decimated))
posed = {k: np.array(v) * CM_PER_UNIT for k, v in posed.items()}  # frames x joints x 3, cm, Z up

feet = [names.index(n) for n in FEET if n in names]
orig = posed["original"][:, feet]
step = np.linalg.norm(np.diff(orig, axis=0), axis=2)
low = orig[1:, :, 2] < orig[:, :, 2].min(axis=0) + 5.0
planted = (step < 0.2) & low


def slide(p):
    moved = np.linalg.norm(np.diff(p[:, feet, :2], axis=0), axis=2)
    return float(moved[planted].sum())


print(f"decimate_compare: {bvh}, frames {first}..{last}")
print(f"original: foot slide {slide(posed['original']):.2f} cm over {int(planted.sum())} planted foot-frames")
for name in ("keypose", "keypose optimal position", "decimate"):
    d = np.linalg.norm(posed[name] - posed["original"], axis=2)
    if name != "decimate":
        count = f"{keys} key poses (every curve keyed at the same frames)"
    else:
        count = (f"{min(counts)}..{max(counts)} keys per F-curve (mean {np.mean(counts):.1f}), "
                 f"{len(keyed_frames)} frames keyed on some curve; factor {factor:.4f}")
    print(f"{name}: {count}; joint error mean {d.mean():.3f} cm, max {d.max():.3f} cm; "
          f"foot slide {slide(posed[name]):.2f} cm")
