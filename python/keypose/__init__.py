"""keypose: key frames of human motion capture (BVH, ASF/AMC) for numpy users.

The method of Li et al., "Key Frames Extraction of Human Motion Capture Data Based on Cosine
Similarity", and the other selectors of the keypose C++ library, on motions read into numpy.

    >>> import keypose
    >>> m = keypose.read("02_01.bvh")
    >>> ex = keypose.extract(m)            # the paper's cosine method, alpha 0.95
    >>> ex.keys, ex.E                      # file frame numbers, the paper's error E

Every long call (read, extract, positions, compare, write_*) releases the GIL, so threads
extract different files in parallel. keypose.dask.batch runs whole datasets on a Dask cluster.
See docs/python.md.
"""

from __future__ import annotations

import numbers
import os
# The abstract classes collections.abc re-exports (collections/abc.py is `from _collections_abc
# import *`), from the module that defines them, which the interpreter's start-up has imported
# (os uses it): `collections.abc` would import the collections package too, 2.7 ms of `import
# keypose` (python3 -X importtime), and typing took 9 ms. They serve isinstance checks and
# (string) annotations.
from _collections_abc import Iterable, Mapping, Sequence

from . import _keypose
from ._keypose import Error, Extraction, Motion, Skeleton

__all__ = [
    "Error", "Motion", "Skeleton", "Extraction", "read", "extract", "similarity", "compare",
    "selectors", "euler_from_quaternions", "write_bvh", "write_gltf", "render_svg", "write_report", "discover", "CMU_UNIT_CM",
    "translation_moves",
]

#: Centimetres per skeleton unit of the CMU files (1/0.45 inch).
CMU_UNIT_CM: float = _keypose.CMU_UNIT_CM

# -- argument checks: TypeError / ValueError that name the argument ------------------------------

def _path(name: str, value) -> str:
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name}: expected a path (str or os.PathLike), got {type(value).__name__}")
    return os.fspath(value)


def _bool(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name}: expected True or False, got {type(value).__name__}")
    return value


def _int(name: str, value, lowest: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected an int, got {type(value).__name__}")
    value = int(value)
    if lowest is not None and value < lowest:
        raise ValueError(f"{name}: must be at least {lowest}, got {value}")
    return value


def _real(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}")
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise ValueError(f"{name}: must be finite, got {value}")
    return value


def _choice(name: str, value, allowed: Sequence[str]) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected a str, got {type(value).__name__}")
    if value not in allowed:
        raise ValueError(f"{name}: must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def _names(name: str, value) -> list:
    if value is None:
        return []
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):
        raise TypeError(f"{name}: expected a list of str")
    return list(value)


def _frames(name: str, value) -> list:
    if value is None:
        return []
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise TypeError(f"{name}: expected a list of int frame numbers, got {type(value).__name__}")
    return [_int(name, v, 0) for v in value]


def _motion(value) -> Motion:
    if not isinstance(value, Motion):
        raise TypeError(f"motion: expected a keypose.Motion, got {type(value).__name__}")
    return value


def _extraction(value) -> Extraction:
    if not isinstance(value, Extraction):
        raise TypeError(f"extraction: expected a keypose.Extraction, got {type(value).__name__}")
    return value


# -- the API -------------------------------------------------------------------------------------

def read(path, *, skeleton=None, strict: bool = False, fps: float | None = None) -> Motion:
    """Reads a motion file: .bvh, or .amc with its ASF skeleton.

    Args:
        path: the file (str or os.PathLike). The extension picks the reader.
        skeleton: ASF skeleton for an .amc file; None: the subject's ASF beside it
            (02_01.amc -> 02.asf).
        strict: raise keypose.Error for what the reader accepts with a warning (whole surplus
            frames after the Frames: count); False keeps them out and lists them in
            Motion.warnings.
        fps: frame rate for formats that store none (AMC); None: 120 (CMU).

    Returns:
        A Motion whose .channels is a read-only numpy view of the C++ buffer.

    Raises:
        OSError (FileNotFoundError, ...): the file cannot be read.
        keypose.Error: the file is not valid; .file, .line, .column say where, .code what.
    """
    path = _path("path", path)
    skeleton = None if skeleton is None else _path("skeleton", skeleton)
    strict = _bool("strict", strict)
    if fps is not None:
        fps = _real("fps", fps)
        if fps <= 0:
            raise ValueError(f"fps: must be positive, got {fps}")
    return _keypose.read(path, skeleton, fps, strict, _workspace())


def extract(motion: Motion, *, method: str = "cosine", alpha: float = 0.95, keys: int | None = None,
            ratio: float | None = None, max_error_cm: float | None = None, interp: str = "linear",
            objective: str | None = None, seed: int = 1, keep_tpose: bool = False,
            exclude: Iterable[str] | None = None, unwrap: bool = False, unit_cm: float | None = None,
            max_segment: int | None = None, angles: bool = False, max_angle_deg: float | None = None,
            saliency_threshold: float | None = None, swarm_size: int | None = None,
            iterations: int | None = None, pinned: Iterable[int] | None = None,
            threads: int | None = None, max_contact_error_cm: float | None = None,
            joint_error: Mapping[str, float] | None = None,
            joint_angle: Mapping[str, float] | None = None) -> Extraction:
    """Key frames of a motion, its reconstruction from them and the error (`keypose extract`).

    Args:
        motion: a keypose.Motion (keypose.read, or Motion(channels, skeleton, frame_time)).
        method: the key selector, one of keypose.selectors() names; "cosine" is the paper's.
        alpha: cosine similarity threshold in (-1, 1): a frame whose similarity to the current
            key drops below alpha becomes a key (method "cosine" without a key budget).
        keys: key budget, exactly this many keys (>= 2; cosine: alpha found by bisection).
        ratio: key budget as a percentage of the analysed frames, in (0, 100].
        max_error_cm: error budget: the fewest keys whose joint position error stays under this
            many centimetres on every frame and joint (method "optimal": provably the fewest;
            "greedy": greedy removal). Not with keys or ratio.
        interp: how frames between keys are rebuilt: "linear" (the paper's), "slerp" (joint
            rotations as quaternions), "cubic" (Hermite with the motion's tangents at the keys) or
            "nlerp" (quaternion components blended linearly and normalised, as Blender plays LINEAR
            quaternion keys).
        objective: what method "optimal" minimises: "e" (the paper's E; None: "e") or "position" (cm
            after forward kinematics). Given with another method it is a ValueError (`--objective`).
        seed: seed of the randomised selectors (kmeans, tsne, afsa, qpso).
        keep_tpose: analyse a CMU T-pose frame 0 too (skipped by default).
        exclude: joint names to drop from the feature vector; None or empty: the automatic
            preset (the paper's eight minor joints on CMU files).
        unwrap: linear interpolation unwraps Euler angles between keys.
        unit_cm: centimetres per skeleton unit, for every cm number (default None: detected from the
            motion as the CLI does without --unit-cm; docs/conventions.md, "Units").
        max_segment: objective "position": at most this many frames between two keys.
        angles: also the angular error of every joint in to_dict()["error"] (a second pass).
        max_angle_deg: error budget on the worst joint angle, degrees (method "optimal" only),
            alone or together with max_error_cm. Not with keys or ratio.
        saliency_threshold: method "saliency": candidate frames need a saliency of at least this
            times the mean (>= 0; default 1).
        swarm_size: methods "afsa" and "qpso": fish / particles (>= 1; default the method's).
        iterations: methods "afsa" and "qpso": swarm iterations (>= 1; default the method's).
        pinned: FILE frame numbers kept as keys (`--pin`), each one of the analysed frames, in any
            order. Kept by "cosine" (a pinned frame becomes a key and the comparison goes on from
            it), "greedy", and "optimal" (the optimum, or with an error budget the fewest keys,
            among the key sets that hold them, both objectives); the other methods refuse them
            (keypose.Error), as does a frame outside the analysed ones.
        threads: threads the extraction may keep busy (>= 1; methods "tsne", "optimal" with
            objective "position" or an error budget share their work); None: the machine's CPUs.
            The keys and errors are the same for any count.
        max_contact_error_cm: error budget (`--max-contact-error`): on every foot contact frame every
            standing foot joint within this many cm of the source; with max_error_cm or alone.
        joint_error: promises per joint (`--joint-error`), {PATTERN: CM}: every joint whose name
            matches the glob PATTERN (`*`, `?`, `[...]`, case counts) within CM of the source on
            every frame; the tightest matching rule wins. With the other bounds or alone, any method.
        joint_angle: the same for local rotations (`--joint-angle`), {PATTERN: DEG}.
            A bound that is not a finite number > 0 and a pattern that matches no joint are
            refused by the library (keypose.Error, a ValueError). Not with keys or ratio.

    Returns:
        An Extraction: .keys (FILE frame numbers, int64), .E, .position_mean_cm/_max_cm,
        per-joint .joint_mean_cm/.joint_max_cm, .reconstruction (a Motion), .to_dict() (the
        JSON of `keypose extract --json`).

    Raises:
        TypeError / ValueError naming the argument; keypose.Error for what the library rejects
        (e.g. a key count above the frame count, an unknown excluded joint).
    """
    motion = _motion(motion)
    return _keypose.extract(motion, _extract_arguments(
        method, alpha, keys, ratio, max_error_cm, interp, objective, seed, keep_tpose, exclude, unwrap, unit_cm,
        max_segment, angles, max_angle_deg, saliency_threshold, swarm_size, iterations, pinned, threads,
        max_contact_error_cm, joint_error, joint_angle), workspace=_workspace())


def _joint_rules(name: str, value) -> list:
    """{pattern: bound} as [(pattern, bound)] in the order given; the bounds' values are the library's
    to check (check_joint_promise)."""
    if value is None:
        return []
    if not isinstance(value, Mapping):
        raise TypeError(f"{name}: expected a dict {{pattern: bound}}, got {type(value).__name__}")
    rules = []
    for pattern, bound in value.items():
        if not isinstance(pattern, str):
            raise TypeError(f"{name}: patterns are str, got {type(pattern).__name__}")
        if isinstance(bound, bool) or not isinstance(bound, numbers.Real):
            raise TypeError(f"{name}[{pattern!r}]: expected a number, got {type(bound).__name__}")
        rules.append((pattern, float(bound)))
    return rules


def _number(name: str, value) -> float | None:
    """A number argument as a float (None: not given); its value is the library's to check."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}")
    return float(value)


def _count(name: str, value) -> int | None:
    """An int argument (None: not given); its range is the library's to check."""
    return None if value is None else _int(name, value)


def _text(name: str, value) -> str | None:
    if value is not None and not isinstance(value, str):
        raise TypeError(f"{name}: expected a str, got {type(value).__name__}")
    return value


def _extract_arguments(method, alpha, keys, ratio, max_error_cm, interp, objective, seed, keep_tpose, exclude,
                       unwrap, unit_cm, max_segment, angles, max_angle_deg, saliency_threshold, swarm_size,
                       iterations, pinned, threads, max_contact_error_cm=None, joint_error=None,
                       joint_angle=None) -> dict:
    """extract's arguments converted to their types (TypeError naming the argument), as the dict the
    module takes: every rule of their values and of which goes with which is the library's
    (extract_options_from, keypose/extract_settings.h), its message naming these arguments."""
    return {
        "method": _text("method", method), "alpha": _number("alpha", alpha), "keys": _count("keys", keys),
        "ratio": _number("ratio", ratio), "max_error_cm": _number("max_error_cm", max_error_cm),
        "interp": _text("interp", interp), "objective": _text("objective", objective),
        "seed": _int("seed", seed, 0), "keep_tpose": _bool("keep_tpose", keep_tpose),
        "exclude": _names("exclude", exclude), "unwrap": _bool("unwrap", unwrap),
        "unit_cm": _number("unit_cm", unit_cm), "max_segment": _count("max_segment", max_segment),
        "angles": _bool("angles", angles), "max_angle_deg": _number("max_angle_deg", max_angle_deg),
        "saliency_threshold": _number("saliency_threshold", saliency_threshold),
        "swarm_size": _count("swarm_size", swarm_size), "iterations": _count("iterations", iterations),
        "pinned": _frames("pinned", pinned), "threads": _count("threads", threads),
        "max_contact_error_cm": _number("max_contact_error_cm", max_contact_error_cm),
        "joint_error": _joint_rules("joint_error", joint_error), "joint_angle": _joint_rules("joint_angle", joint_angle),
    }


def _check_extract_options(options: dict) -> "_keypose.ExtractOptions":
    """Every check keypose.extract makes of these keyword arguments that needs no motion: the
    argument checks of extract itself and the library's (check_extract_options, pipeline.h).
    keypose.dask.batch runs it once before it sends any task. Returns the library's options (for
    the per-file job of keypose.dask, _keypose.batch_file)."""
    import inspect

    signature = inspect.signature(extract)
    known = set(signature.parameters) - {"motion"}
    unknown = sorted(set(options) - known)
    if unknown:
        raise TypeError(f"unknown extract option(s) {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    bound = signature.bind(None, **options)
    bound.apply_defaults()
    arguments = dict(bound.arguments)
    arguments.pop("motion")
    return _keypose.check_extract_options(_extract_arguments(**arguments))


def similarity(motion: Motion, frames: Sequence[int], *, exclude: Iterable[str] | None = None):
    """Cosine similarity matrix of the feature vectors of chosen frames (the paper's Table 1).

    Args:
        motion: a keypose.Motion.
        frames: file frame indices (0-based).
        exclude: joints to drop from the feature vector; None: the automatic preset.

    Returns:
        An (n x n) float64 numpy array, entry [a, b] = cos(frame a, frame b).
    """
    motion = _motion(motion)
    if isinstance(frames, (str, bytes)):
        raise TypeError("frames: expected a sequence of int")
    frames = [_int("frames", f, 0) for f in frames]
    if not frames:
        raise ValueError("frames: give at least one frame index")
    return _keypose.similarity(motion, frames, _names("exclude", exclude))


def compare(motion: Motion, *, keys: int | None = None, methods: Iterable[str] | None = None,
            alpha: float = 0.95, interp: str = "linear", unwrap: bool = False, seed: int = 1,
            unit_cm: float | None = None, keep_tpose: bool = False, objective: str = "e",
            max_segment: int | None = None, threads: int | None = None) -> dict:
    """Every selector at the same key count, side by side (`keypose compare --json`).

    Args:
        motion: a keypose.Motion.
        keys: the key count of every method (>= 2); None: the cosine method's count at alpha.
        methods: selector names (default all of keypose.selectors()).
        alpha: cosine threshold that sets the default key count, in (-1, 1).
        interp: "linear" or "slerp" reconstruction.
        unwrap: linear: unwrap Euler angles between keys.
        seed: seed of the randomised selectors.
        unit_cm: centimetres per skeleton unit (default None: detected from the motion, as the CLI does).
        keep_tpose: analyse a CMU T-pose frame 0 too.
        objective: what the optimal row minimises, "e" or "position".
        max_segment: the optimal row with objective "position": longest segment, frames.
        threads: threads each row may keep busy (>= 1); None: the machine's CPUs.

    Returns:
        The dict of `keypose compare --json`: file, keys, keys_from, frames, methods (a row per
        method: key_count, paper_E, position_mean_cm, ..., keys as file frames).
    """
    motion = _motion(motion)
    # Types here; every rule of the values (keys >= 2, known methods, alpha in (-1, 1), the optimal
    # row's controls, ...) is the library's (compare_options_from, keypose/compare.h), the same
    # refusal `keypose compare` prints, in these arguments' names.
    return _keypose.compare(motion, {
        "keys": _count("keys", keys), "methods": _names("methods", methods), "alpha": _number("alpha", alpha),
        "interp": _text("interp", interp), "unwrap": _bool("unwrap", unwrap), "seed": _int("seed", seed, 0),
        "unit_cm": _number("unit_cm", unit_cm), "keep_tpose": _bool("keep_tpose", keep_tpose),
        "objective": _text("objective", objective), "max_segment": _count("max_segment", max_segment),
        "threads": _count("threads", threads)})


def selectors() -> list:
    """The key selectors (what extract(method=...) takes): a list of dicts with "name", "description"
    and the capabilities from which extract's rules are derived (the library's selector table):
    "pins" (keeps `pinned` frames), "angle_budget" (meets `max_angle_deg`), "seeded" (reads `seed`)
    and "controls" (the keyword arguments of its own it reads, e.g. ["saliency_threshold"])."""
    return _keypose.selectors()


def euler_from_quaternions(quaternions, order: str = "ZYX"):
    """Euler angles of rotations, as keypose's readers and channels have them.

    Args:
        quaternions: an (n x 4) array-like of unit quaternions (w, x, y, z), each within 1e-6 of
            length 1 (a ValueError names the first that is not).
        order: the axes of the rotation channels in file order: "ZYX" (the default, the CMU
            files' "Zrotation Yrotation Xrotation") means R = Rz(a) Ry(b) Rx(c); one of XYZ, XZY,
            YXZ, YZX, ZXY, ZYX.

    Returns:
        An (n x 3) float64 array of degrees (a, b, c) in channel order: the middle angle b in
        [-90, 90], a and c in (-180, 180]; at gimbal lock (|b| = 90) c is 0 (docs/conventions.md).
        The library's own decomposition (quat_to_euler), so angles made here are the ones
        keypose makes of the same rotations.
    """
    if not isinstance(order, str):
        raise TypeError(f"order: expected a str, got {type(order).__name__}")
    return _keypose.euler_from_quaternions(quaternions, order)  # the library's orders decide


def translation_moves(translation) -> bool:
    """Whether a joint's translation moves over a take, by the rule keypose's FBX/glTF reader
    gives joints position channels with (docs/formats.md, "Channels").

    Args:
        translation: an (n x 3) array-like, the joint's translation from its parent at every frame.

    Returns:
        True when some frame differs from the first by more than 1e-5 x (1 + the first's length)
        in some component (float keys jitter by about 1e-6 of their size); False for fewer than
        two frames. The library's translation_moves (keypose/scene.h), so the Blender add-on gives
        a bone position channels exactly where keypose's reader gives its joint them.
    """
    if isinstance(translation, (str, bytes)):
        raise TypeError(f"translation: expected an (n x 3) array-like, got {type(translation).__name__}")
    return _keypose.translation_moves(translation)


def write_bvh(motion: Motion, path, *, decimals: int = 6) -> None:
    """Writes a motion (e.g. Extraction.reconstruction) as a BVH file, atomically.

    Args:
        motion: a keypose.Motion.
        path: the output file.
        decimals: digits after the decimal point, 0..16; 17 writes every value exactly.
    """
    motion = _motion(motion)
    decimals = _int("decimals", decimals, 0)
    if decimals > 17:
        raise ValueError(f"decimals: must be 0..17, got {decimals}")
    _keypose.write_bvh(motion, _path("path", path), decimals)


def write_gltf(extraction: Extraction, path, *, include_original: bool = False) -> dict:
    """Writes the keys as glTF 2.0: the file `keypose extract --write-gltf` writes for the same run.

    A skinned figure in metres (the extraction's unit), turned so that the skeleton's up axis (the
    one `render_svg` detects) is glTF's +Y, the keys at their file times, played with LINEAR
    samplers (interp "slerp") or CUBICSPLINE samplers with keypose's tangents (interp "cubic");
    docs/formats.md, "glTF output". Where a known client (Blender 3.4) does not play what keypose
    measured, each such line is also issued as a UserWarning.

    Args:
        extraction: a keypose.Extraction made with interp "slerp" or "cubic" (glTF has no sampler
            for the Euler angles that "linear" interpolates: keypose.Error).
        path: the output file, .glb (binary) or .gltf (JSON, buffer embedded); written whole or
            not at all.
        include_original: also the analysed motion itself, every frame a key, as a second
            animation "original".

    Raises:
        keypose.Error for a linear extraction or another extension; OSError when it cannot be
        written.

    Returns:
        What `keypose extract --json --write-gltf` records as "gltf": file, up (the skeleton's up
        axis, e.g. "+Z"), up_source, up_reason, up_rotation ([x, y, z, w] of the node that turns
        it to +Y) and warnings.
    """
    extraction = _extraction(extraction)
    record = _keypose.write_gltf(extraction, _path("path", path), _bool("include_original", include_original))
    if record["warnings"]:
        import warnings  # here, not at `import keypose`: the only use

        for line in record["warnings"]:
            warnings.warn(line, UserWarning, stacklevel=2)
    return record


def render_svg(extraction: Extraction, path=None, *, view: str = "auto", up: str = "auto",
               per_row: int = 10, height: float = 160.0) -> str:
    """The key poses side by side as stick figures, an SVG (what `keypose render` draws).

    Args:
        extraction: a keypose.Extraction.
        path: also write the SVG to this file when given.
        view: "auto", "front" or "side".
        up: the skeleton's up axis, "auto", "y" or "z".
        per_row: poses per row before wrapping (0: one row).
        height: pixels for the motion's whole vertical extent.

    Returns:
        The SVG text.
    """
    extraction = _extraction(extraction)
    path = None if path is None else _path("path", path)
    height = _real("height", height)
    if height <= 0:
        raise ValueError(f"height: must be positive, got {height}")
    return _keypose.render_svg(extraction, path, _choice("view", view, ("auto", "front", "side")),
                               _choice("up", up, ("auto", "y", "z")), _int("per_row", per_row, 0), height)


def write_report(extraction: Extraction, path, *, title: str = "", view: str = "auto", up: str = "auto",
                 decimals: int = 2, compare: Iterable[str] | None = None,
                 compare_keys: Iterable[int] | None = None) -> list:
    """Writes one self-contained HTML file, the page `keypose report` writes for the same
    request (the same file, timing_ms aside): summary, key strip, similarity, paper error and
    position error per frame, the comparison, a player of the original and the reconstruction.
    An extraction with interp "slerp" or "cubic" also offers its keys as a .glb download (the
    bytes of write_gltf); a linear one says why there is none.

    Args:
        extraction: a keypose.Extraction (an unpickled one too: it keeps the motion and the
            arguments it was extracted with).
        path: the .html file to write.
        title: the page title (default "keypose report: FILE").
        view: camera of the strip and the player, "auto", "front" or "side" (--view).
        up: the skeleton's up axis, "auto", "y" or "z" (--up).
        decimals: digits kept of each embedded coordinate, 0..6 (--decimals).
        compare: also plot paper E against key count for these methods and the extraction's own,
            and show their keys in the player (--compare); None: no comparison.
        compare_keys: key counts of the comparison, each >= 2 (default: half, the same and twice
            the key count; --compare-keys).

    Returns:
        The warnings `keypose report` prints (the up axis or the unit undecided), as lines.
    """
    extraction = _extraction(extraction)
    if not isinstance(title, str):
        raise TypeError(f"title: expected a str, got {type(title).__name__}")
    # Types here; the values (decimals 0..6, known methods, counts >= 2) are the library's checks.
    counts = [] if compare_keys is None else [_int("compare_keys", n, 0) for n in compare_keys]
    return _keypose.write_report(extraction, _path("path", path), title, _choice("view", view, ("auto", "front", "side")),
                                 _choice("up", up, ("auto", "y", "z")), _int("decimals", decimals),
                                 _names("compare", compare), counts)


def discover(inputs) -> list:
    """The motion files of a batch, as `keypose batch` finds and names them.

    Args:
        inputs: files and folders (folders searched recursively for .bvh/.amc).

    Returns:
        A list of (path, name) tuples in the batch's sorted order; NAME.json is the result's
        name in a batch output folder.
    """
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    return _keypose.discover([_path("inputs", p) for p in inputs])


# Each thread's read and extract reuse that thread's buffers from one file to the next
# (_keypose.Workspace, keypose/workspace.h): a Motion or Extraction gives its buffers back when its
# last reference goes. Owned by the thread (kept in its thread state by the module, as a
# threading.local would keep it), so threads never wait for each other.
_workspace = _keypose.thread_workspace
