"""The keypose add-on's operator in Blender, from click to keys (docs/results.md, "Blender add-on").

    BLENDER_USER_SCRIPTS=... blender -b --addons keypose_blender --python bench/blender_addon_bench.py -- BVH [RUNS]

Imports BVH with Blender's BVH importer, then runs bpy.ops.keypose.extract_keys (cosine, alpha
0.95, interp nlerp: the defaults) RUNS times (default 5), restoring the original action between
runs, and prints each run's wall time and the median: sampling the action, the extraction and
writing the new action included. Install the add-on first (scripts/install-blender-addon.sh).
"""

import builtins
import statistics
import sys
import time

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
path = args[0]
runs = int(args[1]) if len(args) > 1 else 5

from io_anim_bvh import import_bvh as importer  # noqa: E402

# Debian's Blender 3.4 importer opens with mode 'rU', which Python 3.11 refuses.
importer.open = lambda file, mode="r", *a, **k: builtins.open(file, mode.replace("U", ""), *a, **k)
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True)
arm = bpy.context.view_layer.objects.active
from keypose_blender import action_io  # noqa: E402

frames = action_io.frame_range(arm.animation_data.action)[1]

times = []
for run in range(runs):
    start = time.perf_counter()
    bpy.ops.keypose.extract_keys()
    times.append(time.perf_counter() - start)
    keys = arm.animation_data.action["keypose_keys"]
    bpy.ops.keypose.restore_action()
    print(f"run {run + 1}: {times[-1]:.3f} s, {keys} keys")
print(f"blender_addon_bench: {path}: {frames} frames, {len(arm.data.bones)} bones, median {statistics.median(times):.3f} s "
      f"(min {min(times):.3f}, max {max(times):.3f}) over {runs} runs, click to keys")
