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
