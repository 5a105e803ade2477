"""What `import keypose` loads (docs/python.md, "Start-up"): not libassimp, which the first scene read
loads (python/src/assimp_on_demand.cpp), and not threading (each thread's workspace is kept in its
thread state by the module); and that both still work."""

import subprocess
import sys
import threading

import pytest

import keypose

# Run in a fresh interpreter (this one has imported pytest, threading, numpy): prints what the
# process has loaded after `import keypose`, after a BVH read, and after reading SCENE (argv[1]).
PROBE = """
import sys
def libraries():
    with open("/proc/self/maps") as maps:
        return sorted({line.rsplit("/", 1)[-1].split(".so")[0] for line in maps
                       if any(name in line for name in ("libassimp", "libdraco", "libminizip"))})
import keypose
print("import:", libraries(), "threading" in sys.modules)
keypose.read(sys.argv[2])
print("bvh:", libraries())
motion = keypose.read(sys.argv[1])
print("scene:", libraries(), motion.channels.shape)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="libassimp on demand: Linux only")
@pytest.mark.filterwarnings("ignore:Blender 3.4")  # write_gltf's note on how Blender plays the keys
def test_import_does_not_load_assimp_the_first_scene_read_does(data, tmp_path):
    walk = data / "cmu" / "02_01.bvh"
    scene = tmp_path / "walk.glb"
    keypose.write_gltf(keypose.extract(keypose.read(walk), interp="slerp"), scene)
    out = subprocess.run([sys.executable, "-c", PROBE, str(scene), str(walk)], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    # Were a twelfth assimp function called by the scene reader, the linker would take it from
    # libassimp and make it a library the module needs again: add it to assimp_on_demand.cpp.
    assert out[0] == "import: [] False"
    assert out[1] == "bvh: []"
    assert out[2] == f"scene: ['libassimp', 'libdraco', 'libminizip'] {keypose.read(scene).channels.shape}"


def test_an_fbx_reads_through_the_assimp_loaded_on_demand(data):
    # FBX takes the forwarders the glTF does not (the importer's I/O handler, operator new/delete).
    fbx = data.parent / "fbx" / "02_01.fbx"
    if not fbx.is_file():
        pytest.skip(f"SKIP: no {fbx}")
    motion = keypose.read(fbx)
    assert motion.channels.shape == (344, 96) and len(motion.joint_names) == 31
    assert motion.format == "fbx"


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
