"""Blender's Graph Editor Decimate on an imported BVH, exported back as BVH (bench/blender_decimate.sh).

    blender -b --python bench/blender_decimate.py -- SOURCE.bvh OUT.bvh ratio FACTOR
    blender -b --python bench/blender_decimate.py -- SOURCE.bvh OUT.bvh error MARGIN
    blender -b --python bench/blender_decimate.py -- SOURCE.bvh OUT.bvh none 0   (the round trip alone)

Imports SOURCE with Blender's BVH importer in the file's own axes (axis_forward Y, axis_up Z: no
conversion, so the export is in the source's axes), runs bpy.ops.graph.decimate on every F-curve
of the action (mode RATIO with factor FACTOR, the share of keys removed, or mode ERROR with
remove_error_margin MARGIN, in the curves' own units: radians for the rotations, BVH units for the
positions), keeps the decimated action and exports it with Blender's BVH exporter, sampled at
every frame, with position channels on the joints where the source has them (the root alone, or
every joint; else it stops). Prints one JSON line: the keys kept (distinct keyed frames over all
curves, the mean per curve and per rotation curve, and the keys of each location curve that moves).
"""

import builtins
import json
import sys

import bpy
from io_anim_bvh import import_bvh as importer

source, out, mode, value = sys.argv[sys.argv.index("--") + 1:][:4]
value = float(value)
# Blender 3.4's BVH importer opens with mode 'rU', which Python 3.11 refuses.
importer.open = lambda file, m="r", *a, **k: builtins.open(file, m.replace("U", ""), *a, **k)
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
bpy.ops.import_anim.bvh(filepath=source, update_scene_fps=True, update_scene_duration=True,
                        axis_forward="Y", axis_up="Z")
arm = bpy.context.view_layer.objects.active
first, last = (int(f) for f in arm.animation_data.action.frame_range)

# The location curves that move (the root motion; the Bandai files' other joints hold constant
# positions, which the importer's single-precision matrices turn into values that differ by about
# 1e-6), whose keys the JSON line names: error mode's margin is in BVH units on them.
def spread(fc):
    values = [kp.co[1] for kp in fc.keyframe_points]
    return max(values) - min(values)


moving = {(fc.data_path, fc.array_index) for fc in arm.animation_data.action.fcurves
          if fc.data_path.endswith(".location") and spread(fc) > 1e-3}

# Headless, the Graph Editor operators need an area of that type, showing unselected objects too.
window = bpy.context.window_manager.windows[0]
area = window.screen.areas[0]
area.type = "GRAPH_EDITOR"
area.spaces.active.dopesheet.show_only_selected = False
region = next(r for r in area.regions if r.type == "WINDOW")
with bpy.context.temp_override(window=window, screen=window.screen, area=area, region=region):
    bpy.ops.graph.select_all(action="SELECT")
    if mode == "ratio":
        bpy.ops.graph.decimate(mode="RATIO", factor=value)
    elif mode == "error":
        bpy.ops.graph.decimate(mode="ERROR", remove_error_margin=value)
    elif mode != "none":
        raise SystemExit(f"blender_decimate: unknown mode {mode} (ratio, error or none)")
curves = arm.animation_data.action.fcurves
counts = [len(fc.keyframe_points) for fc in curves]
rotation_counts = [len(fc.keyframe_points) for fc in curves if not fc.data_path.endswith(".location")]
moving_location_keys = {"{}[{}]".format(fc.data_path.split('"')[1], fc.array_index): len(fc.keyframe_points)
                        for fc in curves if (fc.data_path, fc.array_index) in moving}
keyed = {round(kp.co[0]) for fc in curves for kp in fc.keyframe_points}
# The export in the source's channel layout, so that keypose reads both files alike: Blender's
# importer gives a bone location curves where the source has position channels, and its exporter
# writes positions for the root alone (root_transform_only) or for every bone not connected to its
# parent (the importer connects only bones without position channels). The CMU files have them on
# the root alone; the Bandai files on every joint, where the root motion lives on Hips (a child of
# a still joint_Root), so a root-only export would drop it.
positioned_in_source = {fc.data_path.split('"')[1] for fc in curves if fc.data_path.endswith(".location")}
root_only = all(arm.data.bones[name].parent is None for name in positioned_in_source)
positioned_in_export = {b.name for b in arm.data.bones if b.parent is None or not (root_only or b.use_connect)}
if positioned_in_export != positioned_in_source:
    raise SystemExit(f"blender_decimate: Blender's exporter would write position channels on "
                     f"{sorted(positioned_in_export)}, the source has them on {sorted(positioned_in_source)}")
bpy.ops.export_anim.bvh(filepath=out, frame_start=first, frame_end=last, root_transform_only=root_only)
print("DECIMATE " + json.dumps({"mode": mode, "value": value, "keyed_frames": len(keyed),
                                "mean_keys_per_curve": sum(counts) / len(counts), "curves": len(counts),
                                "mean_keys_per_rotation_curve": sum(rotation_counts) / len(rotation_counts),
                                "moving_location_keys": moving_location_keys,
                                "frames": last - first + 1}))
