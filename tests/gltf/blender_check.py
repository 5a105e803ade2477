# Blender 3.4 reads keypose's outputs (tests/io/gltf_clients_test.cpp runs this once for all files):
#   blender -b --factory-startup --python blender_check.py -- JOBS.json OUT.json
# JOBS: {"gltf": [{"file", "times": [s...]}...], "bvh": [FILE...]}
# OUT:  {"gltf": [{"file", "armatures", "bones": [name...], "fps", "key_frames": [frame...] (of the
#         first animation's action, every fcurve's keyframes), "positions": [[x, y, z] per bone]
#         per time, glTF axes (Y up), metres}],
#        "bvh": [{"file", "bones": [name...], "frame_start", "frame_end" (of the action),
#                 "keyframes" (most keyframes of any fcurve), "frame_time" (scene fps_base / fps)}]}
import builtins
import json
import sys

import numpy

# Blender 3.4's glTF importer uses numpy.bool, removed in numpy 1.24 (Debian bookworm has 1.24).
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402

jobs_path, out_path = sys.argv[sys.argv.index("--") + 1:][:2]
with open(jobs_path) as f:
    jobs = json.load(f)
out = {"gltf": [], "bvh": []}


def clear():
    bpy.ops.wm.read_factory_settings(use_empty=True)


for job in jobs.get("gltf", []):
    clear()
    bpy.ops.import_scene.gltf(filepath=job["file"])
    scene = bpy.context.scene
    arms = [o for o in scene.objects if o.type == "ARMATURE"]
    arm = arms[0]
    fps = scene.render.fps / scene.render.fps_base
    action = arm.animation_data.action if arm.animation_data else None
    frames = set()
    if action:
        for fc in action.fcurves:
            for kp in fc.keyframe_points:
                frames.add(round(kp.co[0], 4))
    positions = []
    for t in job["times"]:
        frame = t * fps
        whole = int(frame // 1)
        scene.frame_set(whole, subframe=frame - whole)
        mw = arm.matrix_world
        row = []
        for name in job["bones"]:
            p = mw @ arm.pose.bones[name].head
            row.append([p.x, p.z, -p.y])  # Blender Z up -> glTF Y up
        positions.append(row)
    out["gltf"].append({
        "file": job["file"], "armatures": len(arms), "bones": [b.name for b in arm.data.bones],
        "fps": fps, "action": action.name if action else "", "key_frames": sorted(frames), "positions": positions,
    })

# Blender 3.4's BVH importer opens the file with mode 'rU', which Python 3.11 rejects.
real_open = builtins.open


def open_without_u(file, mode="r", *args, **kwargs):
    return real_open(file, mode.replace("U", ""), *args, **kwargs)


for file in jobs.get("bvh", []):
    clear()
    builtins.open = open_without_u
    try:
        bpy.ops.import_anim.bvh(filepath=file, update_scene_fps=True, update_scene_duration=True)
    finally:
        builtins.open = real_open
    scene = bpy.context.scene
    arm = [o for o in scene.objects if o.type == "ARMATURE"][0]
    action = arm.animation_data.action
    keyframes = max(len(fc.keyframe_points) for fc in action.fcurves)
    out["bvh"].append({
        "file": file, "bones": [b.name for b in arm.data.bones], "frame_start": action.frame_range[0],
        "frame_end": action.frame_range[1], "keyframes": keyframes,
        "frame_time": scene.render.fps_base / scene.render.fps,
    })

with open(out_path, "w") as f:
    json.dump(out, f)
print("blender check: %d glTF, %d BVH" % (len(out["gltf"]), len(out["bvh"])))
