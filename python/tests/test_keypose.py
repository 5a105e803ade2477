"""keypose from Python: the CLI's numbers, numpy shapes and views, errors, pickling."""

import json
import math
import pathlib
import pickle
import threading

import numpy as np
import pytest

import keypose


def without_timing(d):
    d = dict(d)
    d.pop("timing_ms")
    return d


@pytest.fixture(scope="module")
def walk_path(data):
    return str(data / "cmu" / "02_01.bvh")


@pytest.fixture(scope="module")
def walk(walk_path):
    return keypose.read(walk_path)


def test_walk_gives_the_paper_row_and_the_cli_json(walk, walk_path, cli):
    ex = keypose.extract(walk)
    assert ex.frames == 343 and ex.frames_in_file == 344 and ex.first_frame == 1
    assert ex.key_count == 20
    assert round(ex.E, 2) == 375.25
    assert ex.keys.tolist() == [1, 22, 36, 54, 89, 101, 119, 157, 170, 186, 202, 220, 230, 244, 259, 289, 303,
                                319, 336, 343]
    expected = cli.json("extract", walk_path, "--json")
    assert without_timing(ex.to_dict()) == without_timing(expected)
    assert ex.E == expected["error"]["paper_E"]
    assert ex.position_mean_cm == expected["error"]["position_mean_cm"]


@pytest.mark.parametrize("options,flags", [
    ({"keys": 12}, ["--keys", "12"]),
    ({"ratio": 10}, ["--ratio", "10"]),
    ({"method": "uniform", "keys": 8, "interp": "slerp"}, ["--method", "uniform", "--keys", "8", "--interp", "slerp"]),
    ({"max_error_cm": 6.0}, ["--max-error", "6"]),
    ({"keep_tpose": True, "alpha": 0.9, "angles": True}, ["--keep-tpose", "--alpha", "0.9", "--angles"]),
    ({"interp": "cubic", "keys": 15}, ["--interp", "cubic", "--keys", "15"]),
    ({"method": "optimal", "max_error_cm": 2.0, "interp": "nlerp"},
     ["--method", "optimal", "--max-error", "2", "--interp", "nlerp"]),
    ({"method": "optimal", "max_angle_deg": 20.0}, ["--method", "optimal", "--max-angle", "20"]),
    ({"method": "optimal", "max_error_cm": 5.0, "max_angle_deg": 15.0},
     ["--method", "optimal", "--max-error", "5", "--max-angle", "15"]),
    ({"method": "saliency", "saliency_threshold": 1.5}, ["--method", "saliency", "--saliency-threshold", "1.5"]),
    ({"method": "afsa", "swarm_size": 6, "iterations": 4, "seed": 3},
     ["--method", "afsa", "--swarm-size", "6", "--iterations", "4", "--seed", "3"]),
    ({"method": "qpso", "swarm_size": 5, "iterations": 3}, ["--method", "qpso", "--swarm-size", "5", "--iterations", "3"]),
    ({"pinned": [151, 61]}, ["--pin", "151,61"]),
    ({"method": "optimal", "max_error_cm": 3.0, "pinned": [61]}, ["--method", "optimal", "--max-error", "3", "--pin", "61"]),
    ({"method": "optimal", "objective": "position", "keys": 8, "pinned": [100]},
     ["--method", "optimal", "--objective", "position", "--keys", "8", "--pin", "100"]),
])
def test_options_match_the_cli(walk, walk_path, cli, options, flags):
    ex = keypose.extract(walk, **options)
    assert without_timing(ex.to_dict()) == without_timing(cli.json("extract", walk_path, "--json", *flags))


def test_pinned_frames_are_keys_or_refused(walk):
    free = keypose.extract(walk, method="greedy", keys=12)
    assert 60 not in free.keys.tolist()
    pinned = keypose.extract(walk, method="greedy", keys=12, pinned=(60,))
    assert 60 in pinned.keys.tolist() and pinned.key_count == 12
    assert pinned.to_dict()["params"]["pinned"] == 1
    with pytest.raises(keypose.Error, match="frame 0 is not one of the analysed frames 1..343"):
        keypose.extract(walk, pinned=[0])  # the skipped T-pose
    with pytest.raises(keypose.Error, match="method kmeans cannot keep pinned frames"):
        keypose.extract(walk, method="kmeans", pinned=[60])
    with pytest.raises(TypeError, match="pinned"):
        keypose.extract(walk, pinned="60")
    with pytest.raises(ValueError, match="pinned: must be at least 0"):
        keypose.extract(walk, pinned=[-1])


def test_selector_controls_change_the_keys(walk):
    # The controls reach the selector (the CLI comparison above could pass with both ignored).
    assert keypose.extract(walk, method="saliency", saliency_threshold=0.5).key_count != \
        keypose.extract(walk, method="saliency", saliency_threshold=2.0).key_count
    small = keypose.extract(walk, method="qpso", swarm_size=2, iterations=1, keys=20)
    large = keypose.extract(walk, method="qpso", swarm_size=20, iterations=30, keys=20)
    assert small.key_count == large.key_count == 20 and small.keys.tolist() != large.keys.tolist()
    assert keypose.extract(walk, method="optimal", max_angle_deg=10.0).key_count > \
        keypose.extract(walk, method="optimal", max_angle_deg=40.0).key_count
    for kwargs, argument in [({"method": "cosine", "saliency_threshold": 1.0}, "saliency_threshold"),
                             ({"method": "kmeans", "swarm_size": 4}, "swarm_size"),
                             ({"method": "afsa", "iterations": 0}, "iterations"),
                             ({"method": "greedy", "max_angle_deg": 10.0}, "max_angle_deg"),
                             ({"method": "optimal", "max_angle_deg": 10.0, "keys": 5}, "max_angle_deg")]:
        with pytest.raises(ValueError, match=argument):
            keypose.extract(walk, **kwargs)


@pytest.mark.parametrize("interp,extension", [("slerp", ".glb"), ("cubic", ".glb"), ("slerp", ".gltf")])
def test_write_gltf_is_the_file_of_extract_write_gltf(walk, walk_path, cli, tmp_path, interp, extension):
    ex = keypose.extract(walk, interp=interp)
    ours = tmp_path / ("py" + extension)
    theirs = tmp_path / ("cli" + extension)
    keypose.write_gltf(ex, ours, include_original=True)
    cli("extract", walk_path, "--interp", interp, "--write-gltf", theirs, "--gltf-original")
    data = ours.read_bytes()
    assert data == theirs.read_bytes()
    if extension == ".glb":
        assert data[:4] == b"glTF" and int.from_bytes(data[4:8], "little") == 2
        assert int.from_bytes(data[8:12], "little") == len(data)
    else:
        import json
        assert json.loads(data)["asset"]["version"] == "2.0"


def test_write_gltf_refuses_linear_and_other_extensions(walk, tmp_path):
    with pytest.raises(keypose.Error, match="linear"):
        keypose.write_gltf(keypose.extract(walk), tmp_path / "keys.glb")
    assert not (tmp_path / "keys.glb").exists()
    with pytest.raises(keypose.Error, match=r"\.glb or \.gltf|\.gltf"):
        keypose.write_gltf(keypose.extract(walk, interp="slerp"), tmp_path / "keys.fbx")
    with pytest.raises(TypeError, match="include_original"):
        keypose.write_gltf(keypose.extract(walk, interp="slerp"), tmp_path / "keys.glb", include_original="yes")


def test_write_report_offers_the_gltf_download(walk, tmp_path):
    import base64
    import re
    ex = keypose.extract(walk, interp="cubic")
    keypose.write_report(ex, tmp_path / "r.html")
    keypose.write_gltf(ex, tmp_path / "k.glb")
    html = (tmp_path / "r.html").read_text()
    embedded = re.search(r'<script type="application/octet-stream" id="keypose-gltf">\s*([A-Za-z0-9+/=]+)\s*</script>',
                         html)
    assert embedded and base64.b64decode(embedded.group(1)) == (tmp_path / "k.glb").read_bytes()
    assert 'download="02_01.keys.cubic.glb"' in html and 'data-interpolation="cubic"' in html
    keypose.write_report(keypose.extract(walk), tmp_path / "linear.html")
    linear = (tmp_path / "linear.html").read_text()
    assert 'id="gltf-download"' not in linear and "No glTF download: glTF has no form for linear interpolation" in linear


def test_pickled_extraction_keeps_its_interpolation(walk, tmp_path):
    ex = pickle.loads(pickle.dumps(keypose.extract(walk, interp="slerp", keys=10)))
    keypose.write_gltf(ex, tmp_path / "a.glb")
    keypose.write_gltf(keypose.extract(walk, interp="slerp", keys=10), tmp_path / "b.glb")
    assert (tmp_path / "a.glb").read_bytes() == (tmp_path / "b.glb").read_bytes()


def test_shapes_and_dtypes(walk):
    assert walk.channels.shape == (344, 96) and walk.channels.dtype == np.float64
    assert walk.frames == 344 and walk.channel_count == 96
    joints = len(walk.joint_names)
    assert joints == 31 and walk.joint_names[0] == "Hips"
    assert walk.parents.dtype == np.int64 and walk.parents.shape == (joints,) and walk.parents[0] == -1
    assert walk.offsets.shape == (joints, 3) and walk.offsets.dtype == np.float64
    assert len(walk.channel_layout) == 96 and walk.channel_layout[0] == ("Hips", "Xposition")
    assert walk.frame_time == 0.0083333  # as the file writes it
    assert walk.tpose_frame == 0
    p = walk.positions()
    assert p.shape == (344, joints, 3) and p.dtype == np.float64
    # The root joint sits at its position channels (they replace its OFFSET).
    np.testing.assert_allclose(p[:, 0, :], walk.channels[:, 0:3], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(walk.positions([5, 9]), p[[5, 9]])
    ex = keypose.extract(walk)
    assert ex.keys.dtype == np.int64 and ex.key_rows.tolist() == (ex.keys - 1).tolist()
    assert ex.reconstruction.channels.shape == (343, 96)
    assert ex.joint_mean_cm.shape == (joints,) and ex.frame_max_cm.shape == (343,)
    # Key frames are rebuilt exactly; the per-frame and per-joint numbers agree with the JSON's.
    assert np.all(ex.frame_max_cm[ex.key_rows] == 0)
    assert ex.frame_max_cm.max() == pytest.approx(ex.position_max_cm, rel=1e-12)
    assert ex.joint_max_cm.max() == pytest.approx(ex.position_max_cm, rel=1e-12)
    assert ex.frame_mean_cm.mean() == pytest.approx(ex.position_mean_cm, rel=1e-9)


def test_channels_are_a_read_only_view_of_the_cpp_buffer(walk):
    a = walk.channels
    b = walk.channels
    assert a.ctypes.data == walk.buffer_address == b.ctypes.data  # the C++ buffer itself, twice
    assert np.shares_memory(a, b)
    assert a.base is walk  # the array keeps its Motion alive
    assert not a.flags.writeable and a.flags.c_contiguous
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    ex = keypose.extract(walk)
    r = ex.reconstruction
    assert r.channels.ctypes.data == r.buffer_address


def tiny_skeleton():
    return keypose.Skeleton(["root", "arm"], [-1, 0], [(0, 0, 0), (0, 1, 0)],
                            [["Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"],
                             ["Zrotation", "Yrotation", "Xrotation"]], [[], [(0, 2, 0)]])


def test_motion_from_arrays_and_forward_kinematics():
    channels = np.zeros((3, 9))
    channels[:, 0:3] = [1.0, 2.0, 3.0]
    channels[1, 3] = 90.0  # root Zrotation 90: the arm's +Y offset turns to -X
    channels[2, 6] = 180.0  # arm's own rotation does not move the arm joint itself
    m = keypose.Motion(channels, tiny_skeleton(), 0.5)
    assert m.frames == 3 and m.fps == 2.0 and m.format == "unknown"
    channels[0, 0] = 99.0  # the Motion holds its own copy
    assert m.channels[0, 0] == 1.0
    p = m.positions()
    np.testing.assert_allclose(p[0], [[1, 2, 3], [1, 3, 3]], atol=1e-12)
    np.testing.assert_allclose(p[1], [[1, 2, 3], [0, 2, 3]], atol=1e-12)
    np.testing.assert_allclose(p[2], [[1, 2, 3], [1, 3, 3]], atol=1e-12)
    with pytest.raises(ValueError, match="columns"):
        keypose.Motion(np.zeros((3, 8)), tiny_skeleton(), 0.5)
    with pytest.raises(ValueError, match="frame_time"):
        keypose.Motion(np.zeros((3, 9)), tiny_skeleton(), 0.0)
    with pytest.raises(ValueError, match="parents"):
        keypose.Skeleton(["a", "b"], [-1, 1], [(0, 0, 0)] * 2, [[], []])
    with pytest.raises(ValueError, match="Qrotation"):
        keypose.Skeleton(["a"], [-1], [(0, 0, 0)], [["Qrotation"]])
    with pytest.raises(ValueError, match="frames"):
        m.positions([3])


DAMAGED = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 3 Xposition Yposition Zposition
\tEnd Site
\t{
\t\tOFFSET 0 1 0
\t}
}
MOTION
Frames: 2
Frame Time: 0.1
0 0 0
0 1x5 0
"""


def test_errors_carry_file_line_and_column(tmp_path, cli):
    bad = tmp_path / "damaged.bvh"
    bad.write_text(DAMAGED)
    with pytest.raises(keypose.Error) as info:
        keypose.read(bad)
    e = info.value
    assert isinstance(e, ValueError)
    assert (e.file, e.line, e.column, e.code) == (str(bad), 15, 3, "bad_number")
    # The same location and message as the CLI's error line.
    p = cli("extract", bad, check=False)
    assert p.returncode == 2
    assert p.stderr.strip() == f"keypose: error: {e}"
    with pytest.raises(FileNotFoundError) as missing:
        keypose.read(tmp_path / "nothing.bvh")
    assert missing.value.code == "io" and missing.value.filename == str(tmp_path / "nothing.bvh")


def test_surplus_frames_are_a_warning_or_strict_error(tmp_path):
    f = tmp_path / "surplus.bvh"
    f.write_text(DAMAGED.replace("0 1x5 0\n", "0 1 0\n0 2 0\n"))
    m = keypose.read(f)
    assert m.frames == 2 and len(m.warnings) == 1
    with pytest.raises(keypose.Error) as info:
        keypose.read(f, strict=True)
    assert info.value.line == 16


def test_bad_arguments_name_the_argument(walk):
    with pytest.raises(TypeError, match="^path"):
        keypose.read(3)
    with pytest.raises(ValueError, match="^alpha"):
        keypose.extract(walk, alpha=1.5)
    with pytest.raises(TypeError, match="^keys"):
        keypose.extract(walk, keys="3")
    with pytest.raises(ValueError, match="^keys"):
        keypose.extract(walk, keys=1)
    with pytest.raises(ValueError, match="^keys and ratio"):
        keypose.extract(walk, keys=3, ratio=5)
    with pytest.raises(ValueError, match="^unknown method \"magic\""):
        keypose.extract(walk, method="magic")
    with pytest.raises(ValueError, match="^objective"):
        keypose.extract(walk, objective="position")
    with pytest.raises(TypeError, match="^motion"):
        keypose.extract("02_01.bvh")
    with pytest.raises(keypose.Error, match="key count"):  # the library's own check, located
        keypose.extract(walk, keys=1000)
    with pytest.raises(keypose.Error, match="Nose"):
        keypose.extract(walk, exclude=["Nose"])


def test_results_pickle(walk):
    m2 = pickle.loads(pickle.dumps(walk))
    np.testing.assert_array_equal(m2.channels, walk.channels)
    assert m2.joint_names == walk.joint_names and m2.path == walk.path and m2.format == "bvh"
    np.testing.assert_array_equal(m2.offsets, walk.offsets)
    assert m2.skeleton.end_sites == walk.skeleton.end_sites
    ex = keypose.extract(walk)
    ex2 = pickle.loads(pickle.dumps(ex))
    assert ex2.to_dict() == ex.to_dict()
    assert ex2.keys.tolist() == ex.keys.tolist() and ex2.E == ex.E
    np.testing.assert_array_equal(ex2.reconstruction.channels, ex.reconstruction.channels)
    np.testing.assert_array_equal(ex2.joint_max_cm, ex.joint_max_cm)
    s = pickle.loads(pickle.dumps(walk.skeleton))
    assert s.channel_layout == walk.channel_layout


def test_write_bvh_reads_back(walk, tmp_path):
    ex = keypose.extract(walk)
    out = tmp_path / "rec.bvh"
    keypose.write_bvh(ex.reconstruction, out, decimals=17)
    back = keypose.read(out)
    np.testing.assert_array_equal(back.channels, ex.reconstruction.channels)
    assert back.joint_names == walk.joint_names


def test_similarity_and_compare_match_the_cli(walk, walk_path, cli):
    s = keypose.similarity(walk, [1, 22, 36])
    expected = cli.json("similarity", walk_path, "--frames", "1,22,36", "--json")
    np.testing.assert_array_equal(s, np.array(expected["matrix"]))
    assert s.shape == (3, 3) and s[0, 0] == pytest.approx(1.0)
    got = keypose.compare(walk, methods=["cosine", "uniform"])
    want = cli.json("compare", walk_path, "--methods", "cosine,uniform", "--json")
    for row in got["methods"] + want["methods"]:
        row.pop("select_ms"), row.pop("time_ms")
    assert got == want
    assert [s["name"] for s in keypose.selectors()][0] == "cosine"


def test_render_svg_is_the_cli_drawing(walk, walk_path, cli, tmp_path):
    ex = keypose.extract(walk)
    svg = keypose.render_svg(ex, tmp_path / "py.svg")
    cli("render", walk_path, "-o", tmp_path / "cli.svg")
    assert svg == (tmp_path / "cli.svg").read_text() == (tmp_path / "py.svg").read_text()
    assert svg.count('class="pose"') == 20
    keypose.write_report(ex, tmp_path / "r.html")
    html = (tmp_path / "r.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and '"key_count":20' in html


def test_threads_extract_different_files_alike(data):
    paths = [str(data / "cmu" / n) for n in ("02_01.bvh", "01_01.bvh", "05_02.bvh", "07_01.bvh")]
    motions = [keypose.read(p) for p in paths]
    alone = [without_timing(keypose.extract(m).to_dict()) for m in motions]
    together = [None] * len(motions)

    def work(i):
        together[i] = without_timing(keypose.extract(motions[i]).to_dict())

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(motions))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert together == alone


def test_help_explains_every_argument():
    import inspect

    doc = keypose.extract.__doc__
    for name in inspect.signature(keypose.extract).parameters:
        assert f"{name}:" in doc, name
    assert not math.isnan(keypose.CMU_UNIT_CM)


def test_read_and_extract_reuse_the_threads_buffers(walk_path):
    # Each thread's read and extract take their buffers from that thread's workspace and get them
    # back when the Motion and Extraction go (keypose/workspace.h): the walk read and extracted
    # again allocates no new buffer, and its result is the same.
    def without_timings(d):
        if isinstance(d, dict):
            return {k: without_timings(v) for k, v in d.items() if not k.endswith("_ms")}
        return [without_timings(v) for v in d] if isinstance(d, list) else d

    first = without_timings(keypose.extract(keypose.read(walk_path)).to_dict())
    workspace = keypose._workspace()
    spares = (workspace.spare_count, workspace.spare_bytes)
    assert spares[0] >= 4 and spares[1] >= 344 * 96 * 8  # at least the walk's channels, 344 x 96
    again = without_timings(keypose.extract(keypose.read(walk_path)).to_dict())
    assert (workspace.spare_count, workspace.spare_bytes) == spares
    assert again == first
    # Held, the extraction keeps its buffers: they are not handed to the next one.
    held = keypose.extract(keypose.read(walk_path))
    assert workspace.spare_count < spares[0]
    assert without_timings(keypose.extract(keypose.read(walk_path)).to_dict()) == first
    del held
    assert workspace.spare_count >= spares[0]


def test_a_folder_is_an_os_error(tmp_path):
    folder = tmp_path / "folder.bvh"
    folder.mkdir()
    with pytest.raises(IsADirectoryError):
        keypose.read(folder)


def asf_with_length(data, tmp_path, length):
    """cmu-asf/02.asf with its :units length replaced (CMU's is 0.45), beside a copy of 02_01.amc."""
    import re
    text = (data / "cmu-asf" / "02.asf").read_text()
    changed = re.sub(r"(\n\s*length\s+)0\.45", rf"\g<1>{length}", text, count=1)
    assert changed != text
    asf = tmp_path / "02.asf"
    asf.write_text(changed)
    return asf


def result_without_origin(ex):
    """The extraction's JSON without timing and without what names where the motion came from."""
    d = without_timing(ex.to_dict())
    d.pop("file"), d.pop("format")
    return d


def test_every_reader_keeps_its_results_through_pickling_and_motion(data, tmp_path):
    # ASF/AMC with `:units length 1.0`: the unit is the ASF's (asf-units), not CMU's joint set;
    # BVH: the unit of its joint set; and a BVH whose reader warned (surplus frames).
    surplus = tmp_path / "surplus.bvh"
    surplus.write_text(DAMAGED.replace("0 1x5 0\n", "0 1 0\n0 2 0\n"))
    asf = asf_with_length(data, tmp_path, "1.0")
    motions = {"asf/amc": keypose.read(data / "cmu-asf" / "02_01.amc", skeleton=asf),
               "bvh": keypose.read(data / "cmu" / "02_01.bvh"),
               "bvh with a warning": keypose.read(surplus)}
    sources = {"asf/amc": "asf-units", "bvh": "cmu-structure"}
    assert motions["asf/amc"].skeleton.asf_length_unit == 1.0
    assert motions["bvh"].skeleton.asf_length_unit is None
    for kind, m in motions.items():
        ex = keypose.extract(m)
        if kind in sources:
            assert ex.to_dict()["error"]["unit_source"] == sources[kind], kind
        pickled = pickle.loads(pickle.dumps(m))
        assert (pickled.path, pickled.format, pickled.warnings) == (m.path, m.format, m.warnings), kind
        assert pickled.skeleton.asf_length_unit == m.skeleton.asf_length_unit
        assert without_timing(keypose.extract(pickled).to_dict()) == without_timing(ex.to_dict()), kind
        rebuilt = keypose.Motion(np.array(m.channels), m.skeleton, m.frame_time)
        assert result_without_origin(keypose.extract(rebuilt)) == result_without_origin(ex), kind
        # An extraction's motions keep the unit too: extracting from them measures alike.
        again = pickle.loads(pickle.dumps(ex))
        assert again.analysed.skeleton.asf_length_unit == m.skeleton.asf_length_unit
        assert (keypose.extract(again.analysed, keep_tpose=True).to_dict()["error"]["unit_cm"] ==
                ex.to_dict()["error"]["unit_cm"]), kind
    assert len(motions["bvh with a warning"].warnings) == 1
    # The number of the issue: an ASF unit lost in pickling made the position error CMU's.
    amc = motions["asf/amc"]
    assert keypose.extract(pickle.loads(pickle.dumps(amc))).position_max_cm == keypose.extract(amc).position_max_cm
    s = pickle.loads(pickle.dumps(amc.skeleton))
    assert s.asf_length_unit == 1.0 and "ASF length 1" in repr(s)
    with pytest.raises(ValueError, match="^asf_length_unit"):
        keypose.Skeleton(["a"], [-1], [(0, 0, 0)], [[]], asf_length_unit=0)


def test_motion_and_positions_take_array_likes_and_name_bad_arguments(walk):
    skeleton = walk.skeleton
    as_lists = walk.channels.tolist()  # a list of lists: accepted, as the stubs promise
    m = keypose.Motion(as_lists, skeleton, walk.frame_time)
    np.testing.assert_array_equal(m.channels, walk.channels)
    assert keypose.Motion(np.asarray(walk.channels, dtype=np.float32), skeleton, 0.1).frames == walk.frames
    cases = [
        (lambda: keypose.Motion(walk.channels, skeleton, "x"), TypeError, "^frame_time"),
        (lambda: keypose.Motion(walk.channels, skeleton, True), TypeError, "^frame_time"),
        (lambda: keypose.Motion(walk.channels, None, walk.frame_time), TypeError, "^skeleton"),
        (lambda: keypose.Motion(as_lists[:-1] + [as_lists[-1][:-1]], skeleton, 0.1), TypeError, "^channels"),
        (lambda: keypose.Motion([["a"] * 96] * 2, skeleton, 0.1), TypeError, "^channels"),
        (lambda: keypose.Motion("text", skeleton, 0.1), TypeError, "^channels"),
        (lambda: keypose.Motion(np.zeros((2, 95)), skeleton, 0.1), ValueError, "^channels"),
        (lambda: walk.positions(frames=5), TypeError, "^frames"),
        (lambda: walk.positions(frames=[1.5]), TypeError, "^frames"),
        (lambda: walk.positions(frames=[1, True]), TypeError, r"^frames\[1\]"),
        (lambda: walk.positions(frames=np.array([True, False])), TypeError, "^frames.*bool"),
        (lambda: walk.positions(frames=[[1, 2]]), TypeError, r"^frames\[0\]"),
        (lambda: walk.positions(frames=np.zeros((1, 2), dtype=np.int64)), ValueError, "^frames"),
        (lambda: walk.positions(frames=[344]), ValueError, "^frames"),
        (lambda: keypose.Skeleton("ab", [-1], [(0, 0, 0)], [[]]), TypeError, "^names"),
        (lambda: keypose.Skeleton(["a"], ["x"], [(0, 0, 0)], [[]]), TypeError, "^parents"),
        (lambda: keypose.Skeleton(["a"], [-1], [(0, 0)], [[]]), ValueError, r"^offsets\[0\]"),
        (lambda: keypose.Skeleton(["a"], [-1], [(0, 0, 0)], [[1]]), TypeError, "^channels"),
    ]
    for call, error, pattern in cases:
        with pytest.raises(error, match=pattern) as info:
            call()
        assert len(str(info.value)) < 300, str(info.value)[:300]  # the data is never echoed
    # Array-likes of frame numbers: numpy integer arrays and numpy integers.
    np.testing.assert_array_equal(walk.positions(frames=np.array([3, 1])), walk.positions(frames=[3, 1]))
    assert walk.positions(frames=[np.int64(2)]).shape == (1, 31, 3)
    assert walk.positions(frames=np.array([], dtype=np.int64)).shape == (0, 31, 3)
    s = keypose.Skeleton(np.array(["root"]), np.array([-1]), np.zeros((1, 3)), [["Xposition"]])
    assert s.joint_names == ["root"]


def test_write_gltf_turns_a_z_up_skeleton_and_says_what_a_client_plays(data, tmp_path):
    import json
    ex = keypose.extract(keypose.read(data / "other" / "bvh_test1.bvh"), interp="slerp")
    with pytest.warns(UserWarning, match="Blender 3.4 blends quaternion components"):
        record = keypose.write_gltf(ex, tmp_path / "t.gltf")
    assert record["up"] == "+Z" and record["up_source"] == "auto"
    np.testing.assert_allclose(record["up_rotation"], [-0.5 ** 0.5, 0, 0, 0.5 ** 0.5], atol=1e-12)
    doc = json.loads((tmp_path / "t.gltf").read_text())
    up = [n for n in doc["nodes"] if n["name"] == "keypose_up"]
    assert len(up) == 1 and up[0]["rotation"] == record["up_rotation"]
    walk = keypose.extract(keypose.read(data / "cmu" / "02_01.bvh"), interp="cubic")
    with pytest.warns(UserWarning, match="drops the CUBICSPLINE tangents"):
        record = keypose.write_gltf(walk, tmp_path / "w.glb")
    assert record["up"] == "+Y" and record["up_rotation"] == [0, 0, 0, 1]


def test_names_that_are_not_utf8_read_as_latin1(tmp_path):
    # docs/formats.md, "Names": a joint name's bytes that are not UTF-8 are read as Latin-1 text;
    # a pickled motion keeps the bytes, which write_bvh writes back.
    fixture = pathlib.Path(__file__).resolve().parents[2] / "tests" / "fixtures" / "bvh" / "canonical.bvh"
    raw = b"Chest_" + bytes(range(0x80, 0x100))
    path = tmp_path / "names.bvh"
    path.write_bytes(fixture.read_bytes().replace(b"JOINT Chest", b"JOINT " + raw))
    m = keypose.read(str(path))
    assert m.joint_names[1] == raw.decode("latin-1")
    assert m.channel_layout[6][0] == raw.decode("latin-1")
    ex = keypose.extract(m, method="uniform", keys=3)
    assert json.loads(json.dumps(ex.to_dict()))["file"] == str(path)
    back = pickle.loads(pickle.dumps(m))
    assert back.joint_names == m.joint_names
    keypose.write_bvh(back, tmp_path / "back.bvh")
    assert b"JOINT " + raw + b"\n" in (tmp_path / "back.bvh").read_bytes()


def test_threads_keyword_gives_the_same_keys(data):
    walk = keypose.read(data / "cmu" / "09_02.bvh")
    one = keypose.extract(walk, method="optimal", objective="position", keys=12, threads=1)
    three = keypose.extract(walk, method="optimal", objective="position", keys=12, threads=3)
    assert list(one.keys) == list(three.keys)
    assert one.params == three.params and one.position_mean_cm == three.position_mean_cm
    budget = [keypose.extract(walk, method="optimal", max_error_cm=1.0, threads=t) for t in (1, 2)]
    assert list(budget[0].keys) == list(budget[1].keys)
    with pytest.raises(ValueError, match="threads"):
        keypose.extract(walk, threads=0)
    with pytest.raises(TypeError, match="threads"):
        keypose.compare(walk, threads=1.5)


def test_frame_times_no_capture_can_have_are_refused():
    for bad in (1e-300, 4e-320, 1e300, 5e-7, 3601.0):
        with pytest.raises(ValueError, match="frame_time: .* is not a frame time a capture can have"):
            keypose.Motion(np.zeros((3, 9)), tiny_skeleton(), bad)
    assert keypose.Motion(np.zeros((3, 9)), tiny_skeleton(), 1e-6).frame_time == 1e-6


def extraction_properties(ex):
    """Every public property of an Extraction, arrays and Motions as plain values."""
    out = {}
    for name in dir(keypose.Extraction):
        if name.startswith("_") or not isinstance(getattr(keypose.Extraction, name), property):
            continue
        value = getattr(ex, name)
        if isinstance(value, np.ndarray):
            value = (value.dtype.str, value.tolist())
        elif isinstance(value, keypose.Motion):
            value = (value.channels.tolist(), value.joint_names, value.frame_time, value.format, value.path,
                     value.skeleton.asf_length_unit, value.warnings)
        out[name] = value
    return out


def test_an_unpickled_extraction_is_the_same_result(walk, data, tmp_path):
    # The pickled state is every field of the library's Extraction (and the motion and arguments it
    # ran with): every property, the JSON with its timings, and what is written from it are equal.
    fbx = data.parent / "fbx" / "02_01.fbx"
    runs = [keypose.extract(walk, keys=12, interp="slerp", angles=True),
            keypose.extract(walk, method="greedy", max_error_cm=3.0, max_contact_error_cm=2.0,
                            joint_error={"*Hand*": 4.0}),
            keypose.extract(walk, keep_tpose=True, unit_cm=2.0)]
    if fbx.is_file():
        runs.append(keypose.extract(keypose.read(str(fbx)), method="uniform", keys=10, interp="cubic"))
    for ex in runs:
        state = pickle.dumps(ex)
        back = pickle.loads(state)
        assert pickle.dumps(back) == state, ex  # nothing lost or changed in the state
        assert extraction_properties(back) == extraction_properties(ex), ex
        assert back.to_json() == ex.to_json() and back.to_dict() == ex.to_dict() and repr(back) == repr(ex)
        # Usable: the report (it reruns nothing without --compare), the drawings and the glTF.
        for name, e in (("a", ex), ("b", back)):
            keypose.write_report(e, tmp_path / f"{name}.html")
            keypose.render_svg(e, tmp_path / f"{name}.svg")
        assert (tmp_path / "a.html").read_bytes() == (tmp_path / "b.html").read_bytes()
        assert (tmp_path / "a.svg").read_bytes() == (tmp_path / "b.svg").read_bytes()
        assert keypose.extract(back.analysed, keep_tpose=True).keys.tolist() == \
            keypose.extract(ex.analysed, keep_tpose=True).keys.tolist()
    assert runs[1].to_dict()["promises"]["joints"][0]["pattern"] == "*Hand*"
    assert runs[0].to_dict()["error"]["joint_angles"]
