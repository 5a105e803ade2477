"""What `import keypose` imports (docs/python.md, "Start-up"): not threading (each thread's workspace
is kept in its thread state by the module), and the workspaces are still one per thread."""

import subprocess
import sys
import threading

import keypose

# Run in a fresh interpreter (this one has imported pytest and threading): whether `import keypose`
# imports threading, and whether a BVH then reads.
PROBE = """
import sys
import keypose
print("threading" in sys.modules, keypose.read(sys.argv[1]).frames)
"""


def test_import_keypose_does_not_import_threading(data):
    walk = data / "cmu" / "02_01.bvh"
    out = subprocess.run([sys.executable, "-c", PROBE, str(walk)], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "344"]


def test_each_thread_has_its_own_workspace_kept_while_it_runs():
    mine = keypose._workspace()
    assert keypose._workspace() is mine and isinstance(mine, keypose._keypose.Workspace)
    seen = []

    def work():
        seen.append(keypose._workspace())
        seen.append(keypose._workspace())

    thread = threading.Thread(target=work)
    thread.start()
    thread.join()
    assert seen[0] is seen[1] and seen[0] is not mine
    assert keypose._workspace() is mine


# Threads that each make their first numpy array before anything imported numpy (a fresh
# interpreter: `import keypose` does not import numpy). pybind11's one-time numpy set-up hung
# them (module.cpp, numpy_ready); every thread must finish, with the shapes of its files.
THREADS_FIRST_ARRAYS = """
import sys, threading
import keypose
assert "numpy" not in sys.modules
shapes = []
def first_arrays(path):
    motion = keypose.read(path)
    shapes.append((motion.channels.shape, motion.positions().shape[0]))
threads = [threading.Thread(target=first_arrays, args=(p,)) for p in sys.argv[1:]]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(sorted(shapes))
"""


def test_threads_making_their_first_arrays_at_once_all_finish(data):
    paths = [data / "cmu" / name for name in ("02_01.bvh", "05_02.bvh", "01_01.bvh", "07_01.bvh")]
    for _ in range(3):  # it hung 3 times in 3 before the fix
        out = subprocess.run([sys.executable, "-c", THREADS_FIRST_ARRAYS, *map(str, paths)], capture_output=True,
                             text=True, check=True, timeout=120).stdout
        assert out.strip() == "[((317, 96), 317), ((344, 96), 344), ((1124, 96), 1124), ((2752, 96), 2752)]"
