// keypose._keypose: the C++ half of the Python package (python/keypose/__init__.py is the public
// face, with the argument checks and the docstrings). Binds include/keypose/*.h and nothing of the
// CLI: extraction, its JSON and compare are the library's (pipeline.h, result_json.h, compare.h). Every call
// that reads, extracts, poses or writes releases the GIL, so threads run extractions side by side.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "keypose/batch.h"
#include "keypose/bvh.h"
#include "keypose/compare.h"
#include "keypose/extract_settings.h"
#include "keypose/features.h"
#include "keypose/field_names.h"
#include "keypose/gltf.h"
#include "keypose/gltf_export.h"
#include "keypose/io.h"
#include "keypose/kinematics.h"
#include "keypose/load.h"
#include "keypose/name_text.h"
#include "keypose/pipeline.h"
#include "keypose/position_error.h"
#include "keypose/render.h"
#include "keypose/report.h"
#include "keypose/result_json.h"
#include "keypose/scene.h"
#include "keypose/select.h"
#include "keypose/selectors.h"
#include "keypose/tpose.h"
#include "keypose/units.h"

namespace py = pybind11;
namespace kp = keypose;
using Json = nlohmann::ordered_json;

namespace {

// ---------------------------------------------------------------------------------------------
// Errors

// keypose.Error for a located error, OSError (FileNotFoundError, ...) for an I/O one. The type
// is looked up in the module each time rather than kept in a static (no global state).
[[noreturn]] void raise_error(const kp::Error& e) {
  py::object exc;
  if (e.code == kp::ErrorCode::kIo) {
    std::error_code ec;
    const std::filesystem::path p = e.file;
    int err = EIO;
    if (!e.file.empty() && !std::filesystem::exists(p, ec))
      err = ENOENT;
    else if (!e.file.empty() && std::filesystem::is_directory(p, ec))
      err = EISDIR;
    // OSError(errno, text, filename) becomes FileNotFoundError / IsADirectoryError by itself.
    exc = py::module_::import("builtins").attr("OSError")(err, e.located_message(), e.file);
  } else {
    exc = py::module_::import("keypose._keypose").attr("Error")(e.located_message());
  }
  exc.attr("file") = e.file.empty() ? py::object(py::none()) : py::object(py::str(e.file));
  exc.attr("line") = e.line == 0 ? py::object(py::none()) : py::object(py::int_(e.line));
  exc.attr("column") = e.column == 0 ? py::object(py::none()) : py::object(py::int_(e.column));
  exc.attr("code") = kp::error_code_name(e.code);
  exc.attr("message") = e.described();  // the field (Error::field, as the caller named it) first
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(exc.ptr())), exc.ptr());
  throw py::error_already_set();
}

[[noreturn]] void raise_value(const std::string& text) { throw py::value_error(text); }

// ---------------------------------------------------------------------------------------------
// Motion and Skeleton

// A skeleton as Python sees it: the joints, and the ASF's `:units length` when it came from an
// ASF (the first step of the unit rule, keypose/units.h), so that a Motion built from it, or
// unpickled, measures in the same unit as the one read.
struct PySkeleton {
  kp::Skeleton skeleton;
  std::optional<double> asf_length_unit;
};

// A motion as Python sees it: shared so that the channel array, an Extraction and the Motion
// object can all keep the same C++ buffer alive. Never changed after construction (the channel
// array is read-only), so threads may read it while another extracts from it.
struct PyMotion {
  std::shared_ptr<const kp::Motion> motion;
  std::string path;  // the file it was read from, as given ("" when built from arrays)
  // What the file says of its unit (kp::unit_hints: the ASF's :units length of AMC input, the unit
  // a scene file declares), for detect_unit: extract and compare measure in the CLI's unit for the
  // same file. A Motion built from arrays has its skeleton's ASF unit only.
  kp::UnitHints unit_hints;
};

// ---------------------------------------------------------------------------------------------
// Arguments: what the stubs promise (array-likes), refused with the argument's name and the type
// given, never with the value (a channel matrix echoed would be megabytes of text).

std::string type_name(const py::handle& h) { return py::str(py::type::handle_of(h).attr("__name__")); }

// obj converted by pybind11 to T, or a TypeError naming the argument and what it takes.
template <typename T>
T cast_arg(const py::handle& obj, const char* name, const char* expected) {
  if (py::isinstance<py::str>(obj) && !std::is_same_v<T, std::string>)
    throw py::type_error(fmt::format("{}: expected {}, got str", name, expected));
  try {
    return py::cast<T>(obj);
  } catch (const py::cast_error&) {
    throw py::type_error(fmt::format("{}: expected {}, got {}", name, expected, type_name(obj)));
  }
}

// A real number (int, float, numpy scalars; not bool), or a TypeError naming the argument.
double real_arg(const py::handle& obj, const char* name, const char* expected) {
  const py::object real = py::module_::import("numbers").attr("Real");
  if (py::isinstance<py::bool_>(obj) || !py::isinstance(obj, real))
    throw py::type_error(fmt::format("{}: expected {}, got {}", name, expected, type_name(obj)));
  return py::cast<double>(py::float_(py::reinterpret_borrow<py::object>(obj)));
}

// Frame indices from a sequence or array of ints (numpy integer arrays included), each in
// 0..frames-1. A bool array is refused, not read as 1s and 0s; so are floats, even whole ones.
std::vector<std::size_t> frame_indices(const py::handle& obj, std::size_t frames, const char* name) {
  if (py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj) || !py::hasattr(obj, "__iter__"))
    throw py::type_error(
        fmt::format("{}: expected a sequence of int frame numbers, got {}", name, type_name(obj)));
  const py::module_ np = py::module_::import("numpy");
  py::object arr;
  if (py::isinstance(obj, np.attr("ndarray"))) {
    arr = py::reinterpret_borrow<py::object>(obj);
  } else {
    // Elements kept as given (dtype object), so that [1, True] is not read as [1, 1].
    try {
      arr = np.attr("fromiter")(obj, py::arg("dtype") = "object");
    } catch (const py::error_already_set&) {
      throw py::type_error(fmt::format("{}: expected a sequence of int frame numbers", name));
    }
  }
  const auto ndim = py::cast<int>(arr.attr("ndim"));
  const auto size = py::cast<std::size_t>(arr.attr("size"));
  if (ndim != 1 && size > 0)
    raise_value(fmt::format("{}: expected a 1-D sequence of frame numbers, got {} dimensions", name, ndim));
  const std::string kind = py::str(arr.attr("dtype").attr("kind"));
  std::vector<std::size_t> rows;
  if (size == 0) return rows;
  if (kind == "b")
    throw py::type_error(
        fmt::format("{}: expected int frame numbers, got bools (for a mask of frames, pass "
                    "numpy.flatnonzero(mask))",
                    name));
  if (kind != "i" && kind != "u" && kind != "O")
    throw py::type_error(fmt::format("{}: expected int frame numbers, got {} values", name,
                                     std::string(py::str(arr.attr("dtype")))));
  const py::object integral = py::module_::import("numbers").attr("Integral");
  std::size_t i = 0;
  for (const py::handle v : arr) {
    if (py::isinstance<py::bool_>(v) || !py::isinstance(v, integral))
      throw py::type_error(
          fmt::format("{}[{}]: expected an int frame number, got {}", name, i, type_name(v)));
    const auto f = py::cast<long long>(py::int_(py::reinterpret_borrow<py::object>(v)));
    if (f < 0 || static_cast<std::size_t>(f) >= frames)
      raise_value(fmt::format("{}: frame {} is outside 0..{}", name, f, frames == 0 ? 0 : frames - 1));
    rows.push_back(static_cast<std::size_t>(f));
    ++i;
  }
  return rows;
}

// Joint names as str: names are bytes, a str is text; the library's one rule (kp::name_text) keeps
// valid UTF-8 and reads other bytes as Latin-1, so a name a file holds never raises here.
py::list joint_names(const kp::Skeleton& s) {
  py::list out;
  for (const kp::Joint& j : s.joints) out.append(kp::name_text(j.name));
  return out;
}

// The names' bytes as they are, for pickling: a pickled skeleton gets its names back byte for byte.
py::list joint_name_bytes(const kp::Skeleton& s) {
  py::list out;
  for (const kp::Joint& j : s.joints) out.append(py::bytes(j.name));
  return out;
}

// pybind11 2.10 sets up its numpy API once, at the first array, in a C++ function-local static
// whose initialiser imports numpy. That import runs Python code, so the interpreter can switch
// threads in the middle of it; a second thread making its first array then blocks on the static
// while holding the GIL, which the first thread needs to finish: both hang (several threads each
// reading a file and taking its channels, before anything imported numpy). Importing numpy through
// Python's import first, whose module locks let a second thread wait without holding the GIL,
// leaves the initialiser nothing to import, so it runs no Python code and is not interrupted.
// Called by every function here that makes an array; not at `import keypose`, which numpy's
// import would make several times slower, for scripts that never take an array.
void numpy_ready() { py::module_::import("numpy.core.multiarray"); }

py::array_t<std::int64_t> joint_parents(const kp::Skeleton& s) {
  numpy_ready();
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(s.joints.size()));
  auto w = out.mutable_unchecked<1>();
  for (std::size_t j = 0; j < s.joints.size(); ++j) w(static_cast<py::ssize_t>(j)) = s.joints[j].parent;
  return out;
}

py::array_t<double> joint_offsets(const kp::Skeleton& s) {
  numpy_ready();
  py::array_t<double> out({static_cast<py::ssize_t>(s.joints.size()), py::ssize_t{3}});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    const auto r = static_cast<py::ssize_t>(j);
    w(r, 0) = s.joints[j].offset.x;
    w(r, 1) = s.joints[j].offset.y;
    w(r, 2) = s.joints[j].offset.z;
  }
  return out;
}

// One (joint name, channel name) pair per column of the channel matrix.
py::list channel_layout(const kp::Skeleton& s) {
  py::list out;
  for (const kp::Joint& j : s.joints)
    for (kp::ChannelType c : j.channels)
      out.append(py::make_tuple(kp::name_text(j.name), kp::channel_name(c)));
  return out;
}

py::list joint_channels(const kp::Skeleton& s) {
  py::list out;
  for (const kp::Joint& j : s.joints) {
    py::list names;
    for (kp::ChannelType c : j.channels) names.append(kp::channel_name(c));
    out.append(names);
  }
  return out;
}

py::list end_sites(const kp::Skeleton& s) {
  py::list out;
  for (const kp::Joint& j : s.joints) {
    py::list sites;
    for (const kp::Vec3& v : j.end_sites) sites.append(py::make_tuple(v.x, v.y, v.z));
    out.append(sites);
  }
  return out;
}

kp::Vec3 to_vec3(const py::handle& h, const char* what) {
  const auto seq = cast_arg<std::vector<double>>(h, what, "3 numbers");
  if (seq.size() != 3) raise_value(fmt::format("{}: expected 3 numbers, got {}", what, seq.size()));
  for (double v : seq)
    if (!std::isfinite(v)) raise_value(fmt::format("{}: values must be finite", what));
  return {seq[0], seq[1], seq[2]};
}

// Euler angles (degrees, channel order) of (n x 4) unit quaternions (w, x, y, z), by the
// library's quat_to_euler: the one decomposition keypose reads and writes channels with.
// Whether a joint's translation (an n x 3 array, one row per frame) moves, by the library's rule
// (scene.h, translation_moves): the Blender add-on gives its bones position channels with it.
bool translation_moves(const py::array_t<double, py::array::c_style | py::array::forcecast>& translation) {
  if (translation.ndim() != 2 || translation.shape(1) != 3)
    raise_value(
        fmt::format("translation: expected an (n x 3) array of translations, one row per frame, got "
                    "shape {}",
                    std::string(py::str(translation.attr("shape")))));
  std::vector<kp::Vec3> per_frame(static_cast<std::size_t>(translation.shape(0)));
  const double* in = translation.data();
  for (std::size_t f = 0; f < per_frame.size(); ++f) per_frame[f] = {in[f * 3], in[f * 3 + 1], in[f * 3 + 2]};
  return kp::translation_moves(per_frame);
}

py::array_t<double> euler_from_quaternions(const py::handle& quaternions_arg, const std::string& order_name) {
  numpy_ready();
  constexpr const char* kExpected = "an (n x 4) array-like of unit quaternions (w, x, y, z)";
  std::optional<kp::EulerOrder> order;
  for (kp::EulerOrder o : kp::kEulerOrders)
    if (order_name == kp::euler_order_name(o)) order = o;
  if (!order)
    raise_value(
        fmt::format("order: \"{}\" is not an Euler order (XYZ, XZY, YXZ, YZX, ZXY, ZYX: the axes of "
                    "the rotation channels in file order)",
                    order_name));
  if (py::isinstance<py::str>(quaternions_arg) || py::isinstance<py::bytes>(quaternions_arg))
    throw py::type_error(
        fmt::format("quaternions: expected {}, got {}", kExpected, type_name(quaternions_arg)));
  py::array quaternions;
  try {
    quaternions = py::module_::import("numpy").attr("asarray")(quaternions_arg);
  } catch (const py::error_already_set&) {  // ragged lists: numpy's message, not the data
    throw py::type_error(fmt::format("quaternions: expected {} (rows of equal length)", kExpected));
  }
  const std::string kind = py::str(quaternions.attr("dtype").attr("kind"));
  if (kind != "f" && kind != "i" && kind != "u")
    throw py::type_error(fmt::format("quaternions: expected {}, got {} values", kExpected,
                                     std::string(py::str(quaternions.attr("dtype")))));
  if (quaternions.ndim() != 2 || quaternions.shape(1) != 4)
    raise_value(fmt::format("quaternions: expected {}, got shape {}", kExpected,
                            std::string(py::str(quaternions.attr("shape")))));
  const auto q = py::array_t < double, py::array::c_style | py::array::forcecast > ::ensure(quaternions);
  if (!q) throw py::type_error(fmt::format("quaternions: expected {}", kExpected));
  const auto rows = static_cast<std::size_t>(q.shape(0));
  py::array_t<double> out({static_cast<py::ssize_t>(rows), py::ssize_t{3}});
  const double* in = q.data();
  double* angles = out.mutable_data();
  for (std::size_t r = 0; r < rows; ++r) {
    const kp::Quat rotation{in[r * 4], in[r * 4 + 1], in[r * 4 + 2], in[r * 4 + 3]};
    const double norm = std::sqrt(rotation.w * rotation.w + rotation.x * rotation.x +
                                  rotation.y * rotation.y + rotation.z * rotation.z);
    // The decomposition reads a rotation matrix; any other length would scale it.
    if (!std::isfinite(norm)) raise_value(fmt::format("quaternions: row {} is not finite", r));
    if (std::abs(norm - 1.0) > 1e-6)
      raise_value(
          fmt::format("quaternions: row {} has length {:.9g}, not a unit quaternion (within 1e-6)", r, norm));
    const std::array<double, 3> e = kp::quat_to_euler(*order, rotation);
    std::copy(e.begin(), e.end(), angles + r * 3);
  }
  return out;
}

// A skeleton from plain lists, checked as the readers check files: parents before children,
// known channel names, finite offsets.
kp::Skeleton make_skeleton(const py::handle& names_arg, const py::handle& parents_arg,
                           const py::handle& offsets_arg, const py::handle& channels_arg,
                           const py::handle& sites_arg) {
  const auto names = cast_arg<std::vector<std::string>>(names_arg, "names", "a sequence of str");
  const auto parents = cast_arg<std::vector<long long>>(parents_arg, "parents", "a sequence of int");
  const auto offsets = cast_arg<py::sequence>(offsets_arg, "offsets", "a (joints x 3) array-like of numbers");
  const auto channels = cast_arg<std::vector<std::vector<std::string>>>(channels_arg, "channels",
                                                                        "a sequence of str lists per joint");
  const std::optional<py::sequence> sites =
      sites_arg.is_none() ? std::nullopt
                          : std::optional<py::sequence>(cast_arg<py::sequence>(
                                sites_arg, "end_sites", "a sequence of offset lists per joint, or None"));
  const std::size_t n = names.size();
  if (n == 0) raise_value("names: a skeleton needs at least one joint");
  if (parents.size() != n) raise_value(fmt::format("parents: {} entries for {} joints", parents.size(), n));
  if (py::len(offsets) != n)
    raise_value(fmt::format("offsets: {} entries for {} joints", py::len(offsets), n));
  if (channels.size() != n)
    raise_value(fmt::format("channels: {} entries for {} joints", channels.size(), n));
  if (sites && py::len(*sites) != n)
    raise_value(fmt::format("end_sites: {} entries for {} joints", py::len(*sites), n));
  kp::Skeleton s;
  std::size_t column = 0;
  for (std::size_t j = 0; j < n; ++j) {
    kp::Joint joint;
    joint.name = names[j];
    if (parents[j] < -1 || parents[j] >= static_cast<long long>(j))
      raise_value(fmt::format("parents[{}] = {}: a parent must be -1 or an earlier joint", j, parents[j]));
    joint.parent = static_cast<int>(parents[j]);
    joint.offset = to_vec3(offsets[j], fmt::format("offsets[{}]", j).c_str());
    for (const std::string& c : channels[j]) {
      auto type = kp::parse_channel_name(c);
      if (!type)
        raise_value(fmt::format("channels[{}]: \"{}\" is not a BVH channel (Xposition ... Zrotation)", j, c));
      joint.channels.push_back(*type);
    }
    joint.first_channel = column;
    column += joint.channels.size();
    if (sites) {
      const std::string what = fmt::format("end_sites[{}]", j);
      for (const py::handle& v : cast_arg<py::sequence>((*sites)[j], what.c_str(), "a sequence of offsets"))
        joint.end_sites.push_back(to_vec3(v, fmt::format("end_sites[{}]", j).c_str()));
    }
    s.joints.push_back(std::move(joint));
  }
  return s;
}

// The channels as a read-only (frames x channels) view of the C++ buffer; base keeps it alive.
py::array channel_view(const kp::Motion& m, const py::object& base) {
  numpy_ready();
  const auto rows = static_cast<py::ssize_t>(m.frames);
  const auto cols = static_cast<py::ssize_t>(m.channels());
  const auto item = static_cast<py::ssize_t>(sizeof(double));
  py::array_t<double> view({rows, cols}, {cols * item, item}, m.values.data(), base);
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

// A motion from a (frames x channels) array-like of numbers (copied as float64) and a skeleton.
std::shared_ptr<kp::Motion> motion_from_array(const py::handle& channels_arg, kp::Skeleton skeleton,
                                              double frame_time, kp::SourceFormat format) {
  numpy_ready();
  constexpr const char* kExpected = "a (frames x channels) array-like of numbers";
  if (py::isinstance<py::str>(channels_arg) || py::isinstance<py::bytes>(channels_arg))
    throw py::type_error(fmt::format("channels: expected {}, got {}", kExpected, type_name(channels_arg)));
  py::array channels;
  try {
    channels = py::module_::import("numpy").attr("asarray")(channels_arg);
  } catch (const py::error_already_set&) {  // ragged lists: numpy's message, not the data
    throw py::type_error(fmt::format("channels: expected {} (rows of equal length)", kExpected));
  }
  const std::string kind = py::str(channels.attr("dtype").attr("kind"));
  if (kind != "f" && kind != "i" && kind != "u")
    throw py::type_error(fmt::format("channels: expected {}, got {} values", kExpected,
                                     std::string(py::str(channels.attr("dtype")))));
  if (channels.ndim() != 2)
    raise_value(fmt::format("channels: expected a 2-D (frames x channels) array, got {} dimensions",
                            channels.ndim()));
  const auto values = py::array_t < double, py::array::c_style | py::array::forcecast > ::ensure(channels);
  if (!values) throw py::type_error(fmt::format("channels: expected {}", kExpected));
  const std::size_t width = skeleton.channel_count();
  if (static_cast<std::size_t>(values.shape(1)) != width)
    raise_value(fmt::format("channels: {} columns, the skeleton has {} channels", values.shape(1), width));
  // The readers' range (keypose/motion.h): no capture has a frame time outside it.
  if (auto ok = kp::check_frame_time(frame_time, "frame_time:"); !ok) raise_value(ok.error().message);
  auto m = std::make_shared<kp::Motion>();
  m->skeleton = std::move(skeleton);
  m->frame_time = frame_time;
  m->frames = static_cast<std::size_t>(values.shape(0));
  m->values.assign(values.data(), values.data() + values.size());
  m->format = format;
  for (std::size_t i = 0; i < m->values.size(); ++i) {
    if (!std::isfinite(m->values[i]))
      raise_value(fmt::format("channels: value at frame {}, column {} is not finite",
                              i / std::max<std::size_t>(width, 1), i % std::max<std::size_t>(width, 1)));
  }
  return m;
}

// The format of a pickled motion by its name (source_format_name), every format the readers give.
kp::SourceFormat parse_format(const std::string& name) {
  for (auto f : {kp::SourceFormat::kBvh, kp::SourceFormat::kAsfAmc, kp::SourceFormat::kFbx,
                 kp::SourceFormat::kGltf, kp::SourceFormat::kCollada, kp::SourceFormat::kDirectX})
    if (name == kp::source_format_name(f)) return f;
  return kp::SourceFormat::kUnknown;
}

py::tuple skeleton_lists(const kp::Skeleton& s) {
  py::list offsets;
  py::list parents;
  for (const kp::Joint& j : s.joints) {
    offsets.append(py::make_tuple(j.offset.x, j.offset.y, j.offset.z));
    parents.append(j.parent);
  }
  return py::make_tuple(joint_name_bytes(s), parents, offsets, joint_channels(s), end_sites(s));
}

// The pickled skeleton: its lists and the ASF length unit (None when not from an ASF).
py::tuple skeleton_state(const PySkeleton& s) {
  return py::make_tuple(skeleton_lists(s.skeleton), s.asf_length_unit);
}

std::optional<double> length_unit_arg(const py::handle& obj) {
  if (obj.is_none()) return std::nullopt;
  const double v = real_arg(obj, "asf_length_unit", "a number (the ASF's :units length) or None");
  if (!(v > 0.0) || !std::isfinite(v))
    raise_value(fmt::format("asf_length_unit: must be a positive number, got {}", v));
  return v;
}

PySkeleton skeleton_from_state(const py::tuple& t) {
  if (t.size() != 2) raise_value("Skeleton state: expected 2 items");
  const auto lists = py::cast<py::tuple>(t[0]);
  if (lists.size() != 5) raise_value("Skeleton state: expected 5 lists");
  return PySkeleton{make_skeleton(lists[0], lists[1], lists[2], lists[3], lists[4]), length_unit_arg(t[1])};
}

// Errors as plain tuples (code, file, line, column, message) for pickling; the code as its number.
py::list errors_state(const std::vector<kp::Error>& errors) {
  py::list out;
  for (const kp::Error& e : errors)
    out.append(py::make_tuple(static_cast<int>(e.code), e.file, e.line, e.column, e.message));
  return out;
}

std::vector<kp::Error> errors_from_state(const py::handle& state) {
  std::vector<kp::Error> out;
  for (const py::handle item : py::cast<py::list>(state)) {
    const auto t = py::cast<py::tuple>(item);
    if (t.size() != 5) raise_value("Motion state: a warning needs 5 items");
    kp::Error e;
    const auto code = py::cast<int>(t[0]);
    if (code < 0 || code > static_cast<int>(kp::ErrorCode::kMismatch))
      raise_value("Motion state: unknown warning code");
    e.code = static_cast<kp::ErrorCode>(code);
    e.file = py::cast<std::string>(t[1]);
    e.line = py::cast<std::uint32_t>(t[2]);
    e.column = py::cast<std::uint32_t>(t[3]);
    e.message = py::cast<std::string>(t[4]);
    out.push_back(std::move(e));
  }
  return out;
}

// Everything a Motion carries that changes a result: the skeleton with its ASF unit, the
// channels, the frame time, the format (the JSON's "format"), the path, the reader's warnings and
// the unit a scene file declares (with its note; None when it declares none).
py::tuple motion_state(const PyMotion& m) {
  numpy_ready();
  const kp::Motion& mo = *m.motion;
  py::array_t<double> values({static_cast<py::ssize_t>(mo.frames), static_cast<py::ssize_t>(mo.channels())});
  std::copy(mo.values.begin(), mo.values.end(), values.mutable_data());
  return py::make_tuple(
      skeleton_state(PySkeleton{mo.skeleton, m.unit_hints.asf_length_unit}), values, mo.frame_time,
      kp::source_format_name(mo.format), m.path, errors_state(mo.warnings),
      py::make_tuple(m.unit_hints.file_cm_per_unit, py::bytes(m.unit_hints.file_unit_note)));
}

PyMotion motion_from_state(const py::tuple& t) {
  if (t.size() != 7) raise_value("Motion state: expected 7 items");
  PySkeleton s = skeleton_from_state(py::cast<py::tuple>(t[0]));
  auto m = motion_from_array(t[1], std::move(s.skeleton), py::cast<double>(t[2]),
                             parse_format(py::cast<std::string>(t[3])));
  m->warnings = errors_from_state(t[5]);
  const auto declared = py::cast<py::tuple>(t[6]);
  if (declared.size() != 2) raise_value("Motion state: the declared unit needs 2 items");
  kp::UnitHints hints;
  hints.asf_length_unit = s.asf_length_unit;
  hints.file_cm_per_unit = py::cast<std::optional<double>>(declared[0]);
  hints.file_unit_note = py::cast<std::string>(declared[1]);
  return PyMotion{std::move(m), py::cast<std::string>(t[4]), std::move(hints)};
}

// (F x J x 3) joint positions of the given frames by the library's forward kinematics.
py::array_t<double> positions(const PyMotion& pm, const py::object& frames) {
  numpy_ready();
  const kp::Motion& m = *pm.motion;
  std::vector<std::size_t> rows;
  if (!frames.is_none()) {
    rows = frame_indices(frames, m.frames, "frames");
  } else {
    rows.resize(m.frames);
    for (std::size_t f = 0; f < m.frames; ++f) rows[f] = f;
  }
  const std::size_t joints = m.skeleton.joints.size();
  py::array_t<double> out(
      {static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(joints), py::ssize_t{3}});
  double* dst = out.mutable_data();
  std::optional<kp::Error> error;
  {
    py::gil_scoped_release nogil;
    std::vector<kp::Vec3> points(kp::fk_point_count(m.skeleton));
    std::vector<kp::Mat3> rotations;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      // The checked entry (the motion's matrix and the frame are checked once per frame).
      if (auto posed = kp::world_positions(m, rows[i], 1, points, rotations); !posed) {
        error = posed.error();
        break;
      }
      for (std::size_t j = 0; j < joints; ++j) {
        double* p = dst + (i * joints + j) * 3;
        p[0] = points[j].x;
        p[1] = points[j].y;
        p[2] = points[j].z;
      }
    }
  }
  if (error) raise_error(*error);
  return out;
}

// The buffers of a Motion or an Extraction go back to the workspace they came from when its last
// reference goes (in whichever thread that is: Workspace is thread-safe), for the next read or
// extract of the thread that owns the workspace (thread_workspace: one per Python thread).
struct GiveBackTo {
  std::shared_ptr<kp::Workspace> workspace;
  template <typename T>
  void operator()(T* object) const noexcept {
    workspace->give_back(std::move(*object));
    delete object;  // NOLINT(cppcoreguidelines-owning-memory): the shared_ptr's deleter
  }
};

template <typename T>
std::shared_ptr<T> shared_from(T&& object, const std::shared_ptr<kp::Workspace>& workspace) {
  if (!workspace) return std::make_shared<T>(std::move(object));
  return std::shared_ptr<T>(new T(std::move(object)), GiveBackTo{workspace});
}

PyMotion read_motion(const std::string& path, const std::optional<std::string>& skeleton,
                     const std::optional<double>& fps, bool strict,
                     const std::shared_ptr<kp::Workspace>& workspace) {
  kp::LoadOptions options;
  if (skeleton) options.skeleton = *skeleton;
  options.fps = fps;
  kp::Result<kp::LoadedMotion> loaded;
  {
    py::gil_scoped_release nogil;
    loaded = workspace ? kp::load_motion(path, options, *workspace) : kp::load_motion(path, options);
  }
  if (!loaded) raise_error(loaded.error());
  if (strict && !loaded->motion.warnings.empty()) raise_error(loaded->motion.warnings.front());
  kp::UnitHints hints = kp::unit_hints(*loaded);  // the CLI's hints for the same file
  return PyMotion{shared_from(std::move(loaded->motion), workspace), path, std::move(hints)};
}

// ---------------------------------------------------------------------------------------------
// Extraction

// A Python Extraction: the library's result itself (kp::Extraction, whose properties the class
// reads), the motion it ran on and the arguments it ran with (what write_report hands to the
// library's extraction_report), all kept through pickling.
struct PyExtraction {
  std::shared_ptr<const kp::Extraction> run;  // never null; never changed after construction
  std::shared_ptr<const kp::Motion> source;   // the motion extracted from
  kp::UnitHints unit_hints;                   // of that motion: the analysed and rebuilt Motions keep them
  py::dict arguments;                         // keypose.extract's converted keyword arguments (options_from)
  kp::ExtractOptions options;                 // options_from(arguments) with the motion's unit hints

  [[nodiscard]] const std::string& path() const { return run->source_file; }
  [[nodiscard]] PyMotion motion_of(const kp::Motion& frames) const {
    return PyMotion{std::shared_ptr<const kp::Motion>(run, &frames), path(), unit_hints};
  }
};

// A nlohmann value as the Python objects json.loads makes of its text (int for JSON integers,
// float for the others), converted in place: no text in between.
py::object json_to_python(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return py::none();
    case Json::value_t::boolean: return py::bool_(j.get<bool>());
    case Json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case Json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case Json::value_t::number_float: return py::float_(j.get<double>());
    case Json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case Json::value_t::array: {
      py::list out;
      for (const Json& v : j) out.append(json_to_python(v));
      return out;
    }
    case Json::value_t::object: {
      py::dict out;
      for (const auto& [key, v] : j.items()) out[py::str(key)] = json_to_python(v);
      return out;
    }
    default:  // binary and discarded values: never written by the library's JSON
      return py::none();
  }
}

// The library's JSON of the result (`keypose extract --json`), as nlohmann's value: the one layout of
// to_dict(), params, contacts and foot_slide.
Json result_json(const PyExtraction& e) {
  kp::ResultJsonOptions one_line;
  one_line.indent = -1;
  return Json::parse(kp::extraction_json(*e.run, one_line));
}

template <typename T>
py::array_t<T> to_numpy(const std::vector<T>& v) {
  numpy_ready();
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<std::int64_t> to_numpy_index(const std::vector<std::size_t>& v) {
  numpy_ready();
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out.mutable_data()[i] = static_cast<std::int64_t>(v[i]);
  return out;
}

// One per-joint or per-frame array of the position error (empty when it was not measured).
auto position_array(std::vector<double> kp::PositionError::* field) {
  return [field](const PyExtraction& e) {
    return e.run->position ? to_numpy((*e.run->position).*field) : to_numpy(std::vector<double>{});
  };
}

// One summary of the position error, NaN when it was not measured (the JSON then has no field).
auto position_summary(double kp::PositionError::* field) {
  return [field](const PyExtraction& e) {
    return e.run->position ? (*e.run->position).*field : std::numeric_limits<double>::quiet_NaN();
  };
}
// The one list of extract's arguments: a dict of keypose.extract's keyword arguments (converted to
// their types by the Python wrapper, None: not given) as the library's settings. Both extract and
// check_extract_options read it, so an argument is bound once.
template <typename T>
void take(const py::dict& d, const char* key, T& field) {
  if (d.contains(key) && !d[key].is_none()) field = py::cast<T>(d[key]);
}

kp::ExtractSettings settings_from(const py::dict& d) {
  kp::ExtractSettings s;
  take(d, "method", s.method);
  take(d, "alpha", s.alpha);
  take(d, "keys", s.keys);
  take(d, "ratio", s.ratio);
  take(d, "max_error_cm", s.max_error_cm);
  take(d, "max_angle_deg", s.max_angle_deg);
  take(d, "max_contact_error_cm", s.max_contact_error_cm);
  take(d, "joint_error", s.joint_error);
  take(d, "joint_angle", s.joint_angle);
  take(d, "interp", s.interp);
  take(d, "unwrap", s.unwrap);
  take(d, "objective", s.objective);
  take(d, "max_segment", s.max_segment);
  take(d, "saliency_threshold", s.saliency_threshold);
  take(d, "swarm_size", s.swarm_size);
  take(d, "iterations", s.iterations);
  take(d, "seed", s.seed);
  take(d, "keep_tpose", s.keep_tpose);
  take(d, "exclude", s.exclude);
  take(d, "unit_cm", s.unit_cm);
  take(d, "angles", s.angles);
  take(d, "pinned", s.pinned_frames);
  take(d, "threads", s.threads);
  return s;
}

// A library error about extract's arguments (extract_options_from's, its fields the settings'; or,
// with the options it made, extract_keys' on a motion, its fields the options': settings_field_of)
// with its field (Error::field) and the fields its text names as extract's keyword arguments: the
// settings' names but for pinned_frames.
kp::Error with_keywords(kp::Error e, const kp::ExtractOptions* options = nullptr) {
  static constexpr kp::FieldName kKeywordOf[] = {{"pinned_frames", "pinned"}};
  if (options != nullptr) e.field = kp::settings_field_of(e.field, *options);
  if (e.field == kKeywordOf[0].field) e.field = kKeywordOf[0].name;
  e.message = kp::rename_fields(kp::settings_fields_in(e.message), kKeywordOf);
  return e;
}

// The library's options for extract's arguments (extract_options_from: every rule of which goes
// with which, and of their values).
kp::ExtractOptions options_from(const py::dict& arguments) {
  auto options = kp::extract_options_from(settings_from(arguments));
  if (!options) raise_error(with_keywords(options.error()));
  return *std::move(options);
}

// The options of extract's arguments for a motion: its file's unit hints, with the unit the
// user gave (if any) first.
kp::ExtractOptions options_for(const py::dict& arguments, const PyMotion& pm) {
  kp::ExtractOptions options = options_from(arguments);
  kp::UnitHints hints = pm.unit_hints;
  hints.user_cm_per_unit = options.unit.user_cm_per_unit;
  options.unit = std::move(hints);
  return options;
}

PyExtraction extract(const PyMotion& pm, const py::dict& arguments,
                     const std::shared_ptr<kp::Workspace>& workspace) {
  PyExtraction out;
  out.options = options_for(arguments, pm);
  out.arguments = py::dict(arguments);
  out.source = pm.motion;
  out.unit_hints = pm.unit_hints;
  std::optional<kp::Error> error;
  {
    py::gil_scoped_release nogil;
    auto ex = workspace ? kp::extract_keys(*pm.motion, out.options, *workspace)
                        : kp::extract_keys(*pm.motion, out.options);
    if (!ex) {
      error = ex.error();
      if (error->file.empty()) error->file = pm.path;
    } else {
      ex->source_file = pm.path;
      out.run = shared_from(std::move(*ex), workspace);
    }
  }
  if (error) raise_error(with_keywords(*error, &out.options));
  return out;
}

// -- Pickling: every field of the library's Extraction, so that an unpickled one is the same
// object (its JSON, its motions, its report). Text fields as bytes (names are bytes, not always
// UTF-8); enums as their numbers, checked on the way back; long float vectors as numpy arrays.

py::bytes bytes_of(const std::string& text) { return {text}; }

std::vector<double> doubles_from(const py::handle& h) {
  numpy_ready();
  const auto a = py::array_t < double, py::array::c_style | py::array::forcecast > ::ensure(h);
  if (!a) raise_value("Extraction state: expected an array of numbers");
  return {a.data(), a.data() + a.size()};
}

template <typename Enum>
Enum enum_from(const py::handle& h, Enum last, const char* what) {
  const auto n = py::cast<int>(h);
  if (n < 0 || n > static_cast<int>(last)) raise_value(fmt::format("Extraction state: unknown {}", what));
  return static_cast<Enum>(n);
}

template <typename T>
std::optional<py::tuple> optional_state(const std::optional<T>& value, py::tuple (*state)(const T&)) {
  if (!value) return std::nullopt;
  return state(*value);
}

py::tuple unit_state(const kp::UnitChoice& u) {
  return py::make_tuple(u.cm_per_unit, static_cast<int>(u.source), bytes_of(u.unit_name), bytes_of(u.reason),
                        u.rest_height_cm, u.plausible_human, bytes_of(u.warning));
}

kp::UnitChoice unit_from(const py::tuple& t) {
  if (t.size() != 7) raise_value("Extraction state: the unit needs 7 items");
  return {.cm_per_unit = py::cast<double>(t[0]),
          .source = enum_from(t[1], kp::UnitSource::kFileUnit, "unit source"),
          .unit_name = py::cast<std::string>(t[2]),
          .reason = py::cast<std::string>(t[3]),
          .rest_height_cm = py::cast<double>(t[4]),
          .plausible_human = py::cast<bool>(t[5]),
          .warning = py::cast<std::string>(t[6])};
}

py::list names_state(const std::vector<std::string>& names) {
  py::list out;
  for (const std::string& n : names) out.append(bytes_of(n));
  return out;
}

py::tuple features_state(const kp::FeatureMatrix& f) {
  py::list columns;
  for (const kp::FeatureColumn& c : f.columns)
    columns.append(py::make_tuple(c.joint, static_cast<int>(c.channel), c.motion_column));
  return py::make_tuple(f.rows, f.dims, to_numpy(f.values), columns, f.source_frames, bytes_of(f.preset),
                        names_state(f.excluded_joints));
}

kp::FeatureMatrix features_from(const py::tuple& t) {
  if (t.size() != 7) raise_value("Extraction state: the features need 7 items");
  kp::FeatureMatrix f;
  f.rows = py::cast<std::size_t>(t[0]);
  f.dims = py::cast<std::size_t>(t[1]);
  f.values = doubles_from(t[2]);
  for (const py::handle c : py::cast<py::list>(t[3])) {
    const auto column = py::cast<py::tuple>(c);
    if (column.size() != 3) raise_value("Extraction state: a feature column needs 3 items");
    f.columns.push_back({py::cast<std::size_t>(column[0]),
                         enum_from(column[1], kp::ChannelType::kZrotation, "channel"),
                         py::cast<std::size_t>(column[2])});
  }
  f.source_frames = py::cast<std::vector<std::size_t>>(t[4]);
  f.preset = py::cast<std::string>(t[5]);
  f.excluded_joints = py::cast<std::vector<std::string>>(t[6]);
  if (f.values.size() != f.rows * f.dims || f.columns.size() != f.dims)
    raise_value("Extraction state: the features' sizes disagree");
  return f;
}

py::tuple selection_state(const kp::KeySelection& s) {
  py::list params;
  for (const auto& [name, value] : s.params) params.append(py::make_tuple(bytes_of(name), value));
  return py::make_tuple(s.keys, bytes_of(s.method), params, s.last_key_added);
}

kp::KeySelection selection_from(const py::tuple& t) {
  if (t.size() != 4) raise_value("Extraction state: the selection needs 4 items");
  return {.keys = py::cast<std::vector<std::size_t>>(t[0]),
          .method = py::cast<std::string>(t[1]),
          .params = py::cast<std::vector<std::pair<std::string, double>>>(t[2]),
          .last_key_added = py::cast<bool>(t[3])};
}

py::tuple position_state(const kp::PositionError& p) {
  return py::make_tuple(
      p.mean_cm, p.rms_cm, p.max_cm, p.p95_cm,
      py::make_tuple(p.worst.frame, p.worst.joint, bytes_of(p.worst.joint_name), p.worst.cm),
      to_numpy(p.frame_mean_cm), to_numpy(p.frame_max_cm), to_numpy(p.joint_mean_cm),
      to_numpy(p.joint_max_cm), to_numpy(p.joint_mean_deg), to_numpy(p.joint_max_deg), p.angle_mean_deg,
      p.angle_max_deg);
}

kp::PositionError position_from(const py::tuple& t) {
  if (t.size() != 13) raise_value("Extraction state: the position error needs 13 items");
  const auto worst = py::cast<py::tuple>(t[4]);
  if (worst.size() != 4) raise_value("Extraction state: the worst point needs 4 items");
  return {.mean_cm = py::cast<double>(t[0]),
          .rms_cm = py::cast<double>(t[1]),
          .max_cm = py::cast<double>(t[2]),
          .p95_cm = py::cast<double>(t[3]),
          .worst = {py::cast<std::size_t>(worst[0]), py::cast<std::size_t>(worst[1]),
                    py::cast<std::string>(worst[2]), py::cast<double>(worst[3])},
          .frame_mean_cm = doubles_from(t[5]),
          .frame_max_cm = doubles_from(t[6]),
          .joint_mean_cm = doubles_from(t[7]),
          .joint_max_cm = doubles_from(t[8]),
          .joint_mean_deg = doubles_from(t[9]),
          .joint_max_deg = doubles_from(t[10]),
          .angle_mean_deg = py::cast<double>(t[11]),
          .angle_max_deg = py::cast<double>(t[12])};
}

py::tuple contacts_state(const kp::Contacts& c) {
  py::list intervals;
  for (const kp::ContactInterval& i : c.intervals) intervals.append(py::make_tuple(i.joint, i.first, i.last));
  py::list any_contact;
  for (const bool b : c.any_contact) any_contact.append(b);
  return py::make_tuple(
      c.joints, c.legs, c.up_axis, c.up_sign, bytes_of(c.up_note), to_numpy(c.floor_cm), intervals,
      any_contact, c.frames,
      py::make_tuple(c.options.height_cm, c.options.speed_cm_per_s, c.options.skate_speed_cm_per_s),
      c.unit_cm);
}

kp::Contacts contacts_from(const py::tuple& t) {
  if (t.size() != 11) raise_value("Extraction state: the contacts need 11 items");
  kp::Contacts c;
  c.joints = py::cast<std::vector<std::size_t>>(t[0]);
  c.legs = py::cast<std::size_t>(t[1]);
  c.up_axis = py::cast<int>(t[2]);
  c.up_sign = py::cast<int>(t[3]);
  c.up_note = py::cast<std::string>(t[4]);
  c.floor_cm = doubles_from(t[5]);
  for (const py::handle item : py::cast<py::list>(t[6])) {
    const auto i = py::cast<py::tuple>(item);
    if (i.size() != 3) raise_value("Extraction state: a contact needs 3 items");
    c.intervals.push_back(
        {py::cast<std::size_t>(i[0]), py::cast<std::size_t>(i[1]), py::cast<std::size_t>(i[2])});
  }
  c.any_contact = py::cast<std::vector<bool>>(t[7]);
  c.frames = py::cast<std::size_t>(t[8]);
  const auto thresholds = py::cast<std::array<double, 3>>(t[9]);
  c.options = {thresholds[0], thresholds[1], thresholds[2]};
  c.unit_cm = py::cast<double>(t[10]);
  if (c.up_axis < 0 || c.up_axis > 2) raise_value("Extraction state: unknown up axis");
  return c;
}

py::tuple foot_slide_state(const kp::FootSlide& s) {
  return py::make_tuple(s.source_cm_per_s, s.reconstruction_cm_per_s, s.max_contact_error_cm,
                        s.source_skating_ratio, s.reconstruction_skating_ratio, s.contact_frames);
}

kp::FootSlide foot_slide_from(const py::tuple& t) {
  if (t.size() != 6) raise_value("Extraction state: the foot slide needs 6 items");
  return {py::cast<double>(t[0]), py::cast<double>(t[1]), py::cast<double>(t[2]),
          py::cast<double>(t[3]), py::cast<double>(t[4]), py::cast<std::size_t>(t[5])};
}

py::list promises_state(const std::vector<kp::JointPromiseKept>& kept) {
  py::list out;
  for (const kp::JointPromiseKept& k : kept)
    out.append(py::make_tuple(bytes_of(k.rule.pattern), k.rule.max_error_cm, k.rule.max_angle_deg, k.joints,
                              k.measured_max_cm, k.measured_max_deg, k.worst_joint, k.worst_frame, k.met));
  return out;
}

std::vector<kp::JointPromiseKept> promises_from(const py::handle& h) {
  std::vector<kp::JointPromiseKept> out;
  for (const py::handle item : py::cast<py::list>(h)) {
    const auto t = py::cast<py::tuple>(item);
    if (t.size() != 9) raise_value("Extraction state: a joint promise needs 9 items");
    out.push_back({.rule = {py::cast<std::string>(t[0]), py::cast<double>(t[1]), py::cast<double>(t[2])},
                   .joints = py::cast<std::vector<std::size_t>>(t[3]),
                   .measured_max_cm = py::cast<double>(t[4]),
                   .measured_max_deg = py::cast<double>(t[5]),
                   .worst_joint = py::cast<std::size_t>(t[6]),
                   .worst_frame = py::cast<std::size_t>(t[7]),
                   .met = py::cast<bool>(t[8])});
  }
  return out;
}

py::tuple timing_state(const kp::StageTimes& t) {
  return py::make_tuple(t.features_ms, t.select_ms, t.reconstruct_ms, t.metrics_ms, t.position_ms,
                        t.contacts_ms, t.total_ms);
}

kp::StageTimes timing_from(const py::handle& h) {
  const auto t = py::cast<std::array<double, 7>>(h);
  return {t[0], t[1], t[2], t[3], t[4], t[5], t[6]};
}

py::tuple run_state(const kp::Extraction& x, const kp::UnitHints& hints) {
  py::list synthetic;
  for (const kp::SyntheticFrame& f : x.leading_synthetic)
    synthetic.append(py::make_tuple(f.frame, static_cast<int>(f.kind)));
  const auto motion = [&](const kp::Motion& m) {
    return motion_state(
        PyMotion{std::shared_ptr<const kp::Motion>(std::shared_ptr<void>(), &m), x.source_file, hints});
  };
  return py::make_tuple(
      bytes_of(x.source_file), motion(x.analysed), x.skipped_frames, synthetic, x.first_frame,
      x.frames_in_file, unit_state(x.unit), features_state(x.features), selection_state(x.selection),
      motion(x.reconstructed),
      py::make_tuple(static_cast<int>(x.reconstruct.interpolation), x.reconstruct.unwrap_angles), x.paper_E,
      x.feature_E, optional_state(x.position, &position_state), x.angles_measured,
      optional_state(x.contacts, &contacts_state), bytes_of(x.contacts_note),
      optional_state(x.foot_slide, &foot_slide_state), x.contact_promise_cm, promises_state(x.joint_promises),
      timing_state(x.timing));
}

kp::Extraction run_from(const py::tuple& t) {
  if (t.size() != 21) raise_value("Extraction state: expected 21 fields");
  kp::Extraction x;
  x.source_file = py::cast<std::string>(t[0]);
  x.analysed = kp::Motion(*motion_from_state(py::cast<py::tuple>(t[1])).motion);
  x.skipped_frames = py::cast<std::vector<std::size_t>>(t[2]);
  for (const py::handle item : py::cast<py::list>(t[3])) {
    const auto f = py::cast<py::tuple>(item);
    if (f.size() != 2) raise_value("Extraction state: a synthetic frame needs 2 items");
    x.leading_synthetic.push_back(
        {py::cast<std::size_t>(f[0]),
         enum_from(f[1], kp::SyntheticFrameKind::kAllZero, "synthetic frame kind")});
  }
  x.first_frame = py::cast<std::size_t>(t[4]);
  x.frames_in_file = py::cast<std::size_t>(t[5]);
  x.unit = unit_from(py::cast<py::tuple>(t[6]));
  x.features = features_from(py::cast<py::tuple>(t[7]));
  x.selection = selection_from(py::cast<py::tuple>(t[8]));
  x.reconstructed = kp::Motion(*motion_from_state(py::cast<py::tuple>(t[9])).motion);
  const auto reconstruct = py::cast<py::tuple>(t[10]);
  if (reconstruct.size() != 2) raise_value("Extraction state: the reconstruction needs 2 items");
  x.reconstruct.interpolation = enum_from(reconstruct[0], kp::Interpolation::kNlerp, "interpolation");
  x.reconstruct.unwrap_angles = py::cast<bool>(reconstruct[1]);
  x.paper_E = py::cast<double>(t[11]);
  x.feature_E = py::cast<double>(t[12]);
  if (!t[13].is_none()) x.position = position_from(py::cast<py::tuple>(t[13]));
  x.angles_measured = py::cast<bool>(t[14]);
  if (!t[15].is_none()) x.contacts = contacts_from(py::cast<py::tuple>(t[15]));
  x.contacts_note = py::cast<std::string>(t[16]);
  if (!t[17].is_none()) x.foot_slide = foot_slide_from(py::cast<py::tuple>(t[17]));
  x.contact_promise_cm = py::cast<double>(t[18]);
  x.joint_promises = promises_from(t[19]);
  x.timing = timing_from(t[20]);
  for (std::size_t k : x.selection.keys)
    if (k >= x.analysed.frames) raise_value("Extraction state: a key outside the analysed frames");
  if (x.reconstructed.frames != x.analysed.frames || x.reconstructed.channels() != x.analysed.channels())
    raise_value("Extraction state: the reconstruction does not match the analysed frames");
  return x;
}

// The pickled Extraction: the library's result, the motion it ran on (with its unit hints) and the
// arguments, whose options are made again by the library's rules (options_from).
py::tuple extraction_state(const PyExtraction& e) {
  return py::make_tuple(run_state(*e.run, e.unit_hints),
                        motion_state(PyMotion{e.source, e.path(), e.unit_hints}), e.arguments);
}

PyExtraction extraction_from_state(const py::tuple& t) {
  if (t.size() != 3) raise_value("Extraction state: expected 3 items");
  PyExtraction e;
  const PyMotion source = motion_from_state(py::cast<py::tuple>(t[1]));
  e.arguments = py::cast<py::dict>(t[2]);
  e.options = options_for(e.arguments, source);
  e.source = source.motion;
  e.unit_hints = source.unit_hints;
  e.run = std::make_shared<const kp::Extraction>(run_from(py::cast<py::tuple>(t[0])));
  return e;
}

// ---------------------------------------------------------------------------------------------
// similarity, compare

py::array_t<double> similarity(const PyMotion& pm, const std::vector<long long>& frames,
                               const std::vector<std::string>& exclude) {
  numpy_ready();
  const kp::Motion& m = *pm.motion;
  std::vector<std::size_t> rows;
  for (long long f : frames) {
    if (f < 0)
      raise_value(fmt::format("frames: frame {} is outside 0..{}", f, m.frames == 0 ? 0 : m.frames - 1));
    rows.push_back(static_cast<std::size_t>(f));
  }
  kp::FeatureOptions fo;
  fo.exclude_joints = exclude;
  kp::Result<kp::SimilarityMatrix> matrix;
  {
    py::gil_scoped_release nogil;
    matrix = kp::similarity_matrix(m, rows, fo);  // the matrix of `keypose similarity`
  }
  if (!matrix) {
    kp::Error e = matrix.error();
    if (e.file.empty()) e.file = pm.path;
    raise_error(e);
  }
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> out({n, n});
  std::copy(matrix->values.begin(), matrix->values.end(), out.mutable_data());
  return out;
}

// compare's arguments (a dict of keypose.compare's keyword arguments, converted to their types by
// the Python wrapper, None: not given) as the library's settings, whose rules are the library's
// (compare_options_from): its messages name the fields as compare's keyword arguments.
kp::CompareOptions compare_options_from(const py::dict& d, const PyMotion& pm) {
  kp::CompareSettings s;
  take(d, "keys", s.keys);
  take(d, "methods", s.methods);
  take(d, "alpha", s.alpha);
  take(d, "interp", s.interp);
  take(d, "unwrap", s.unwrap);
  take(d, "seed", s.seed);
  take(d, "keep_tpose", s.keep_tpose);
  take(d, "unit_cm", s.unit_cm);
  take(d, "objective", s.objective);
  take(d, "max_segment", s.max_segment);
  take(d, "threads", s.threads);
  auto options = kp::compare_options_from(s);
  if (!options) raise_error(options.error());
  kp::UnitHints hints = pm.unit_hints;  // the file's, with the user's unit (if any) first
  hints.user_cm_per_unit = options->base.unit.user_cm_per_unit;
  options->base.unit = std::move(hints);
  return *std::move(options);
}

// The rows of `keypose compare --json` (the library's compare_selectors and comparison_json).
py::object compare(const PyMotion& pm, const py::dict& arguments) {
  const kp::CompareOptions options = compare_options_from(arguments, pm);
  std::string text;
  std::optional<kp::Error> error;
  {
    py::gil_scoped_release nogil;
    auto c = kp::compare_selectors(*pm.motion, options);
    if (c) {
      c->source_file = pm.path;
      text = kp::comparison_json(*c, {.indent = -1,
                                      .batch_time_ms = std::nullopt,
                                      .run_record = std::nullopt,
                                      .gltf_record = std::nullopt});
    } else {
      error = c.error();
    }
  }
  if (error) {
    if (error->file.empty()) error->file = pm.path;
    raise_error(*error);
  }
  return py::module_::import("json").attr("loads")(text);
}

// ---------------------------------------------------------------------------------------------
// Drawings and the report

kp::UpChoice up_of(const kp::Skeleton& s, const std::string& up) {
  auto request = kp::parse_up(up);
  if (!request) raise_value(fmt::format("up: must be \"auto\", \"y\" or \"z\", not \"{}\"", up));
  auto choice = kp::resolve_up(s, *request);
  if (!choice) raise_error(choice.error());
  return *choice;
}

kp::View view_of(const std::string& view) {
  auto v = kp::parse_view(view);
  if (!v) raise_value(fmt::format("view: must be \"auto\", \"front\" or \"side\", not \"{}\"", view));
  return *v;
}

std::vector<kp::StripPose> strip_poses(const PyExtraction& e) {
  std::vector<kp::StripPose> poses;
  for (std::size_t k : e.run->selection.keys) {
    const std::size_t f = e.run->file_frame(k);
    poses.push_back({k, f, static_cast<double>(f) * e.run->analysed.frame_time});
  }
  return poses;
}

std::string file_label(const PyExtraction& e) {
  return e.path().empty() ? std::string("motion") : std::filesystem::path(e.path()).filename().string();
}

// The key poses as an SVG strip (what `keypose render` draws); written to path when given.
std::string render_svg(const PyExtraction& e, const std::optional<std::string>& path, const std::string& view,
                       const std::string& up, std::size_t per_row, double height) {
  const kp::View v = view_of(view);
  const kp::Motion& analysed = e.run->analysed;
  const kp::UpChoice u = up_of(analysed.skeleton, up);
  kp::Result<std::string> svg;
  kp::Result<void> written;
  {
    py::gil_scoped_release nogil;
    const auto track = kp::pose_track(analysed, {}, u.up);
    if (!track) {
      svg = std::unexpected(track.error());
    } else {
      const auto poses = strip_poses(e);
      kp::KeyStripOptions strip;
      strip.view = v;
      strip.per_row = per_row;
      strip.figure_height_px = height;
      strip.title = fmt::format("{}: {} key poses of {} frames ({})", file_label(e), poses.size(),
                                analysed.frames, e.run->selection.method);
      svg = kp::key_strip_svg(*track, poses, strip);
    }
    if (svg && path) written = kp::write_file_atomic(*path, *svg);
  }
  if (!svg) raise_error(svg.error());
  if (!written) raise_error(written.error());
  return *svg;
}

// The export of `keypose extract --write-gltf` for the same run: its unit and first frame, the
// skeleton's up axis turned to glTF's +Y, the client warnings (gltf_export.h).
kp::Result<kp::GltfExport> gltf_export(const PyExtraction& e) {
  const kp::Extraction& x = *e.run;
  return kp::gltf_export(x.analysed, x.file_keys(), x.reconstruct.interpolation, x.unit.cm_per_unit,
                         x.first_frame);
}

// The keys as glTF 2.0 (.glb or .gltf by the extension), the file `keypose extract --write-gltf`
// writes for the same run; returns the record `extract --json --write-gltf` writes as "gltf".
py::object write_gltf(const PyExtraction& e, const std::string& path, bool include_original) {
  kp::Result<void> ok;
  std::string record;
  {
    py::gil_scoped_release nogil;
    auto exported = gltf_export(e);
    if (exported) {
      kp::GltfOptions g = exported->options;
      g.include_original = include_original;
      ok = kp::write_gltf(e.run->analysed, e.run->file_keys(), e.run->reconstruct, g, path);
      record = kp::gltf_export_json(*exported, path);
    } else {
      ok = std::unexpected(exported.error());
    }
  }
  if (!ok) {
    kp::Error error = ok.error();
    if (error.file.empty()) error.file = path;
    raise_error(error);
  }
  return py::module_::import("json").attr("loads")(record);
}

// The page of `keypose report` for the same request (the library's extraction_report).
struct ReportArgs {
  std::string title;
  std::string view = "auto";
  std::string up = "auto";
  int decimals = 2;
  std::vector<std::string> compare;
  std::vector<std::size_t> compare_keys;
};

std::vector<std::string> write_report(const PyExtraction& e, const std::string& path,
                                      const ReportArgs& args) {
  kp::ReportRequest request;
  request.title = args.title;
  request.view = view_of(args.view);
  const auto up = kp::parse_up(args.up);
  if (!up) raise_value(fmt::format("up: must be \"auto\", \"y\" or \"z\", not \"{}\"", args.up));
  request.up = *up;
  request.decimals = args.decimals;
  request.compare_methods = args.compare;
  request.compare_keys = args.compare_keys;
  request.source = e.source.get();
  request.options = e.options;
  kp::Result<kp::ExtractionReport> page;
  kp::Result<void> written;
  {
    py::gil_scoped_release nogil;
    page = kp::extraction_report(*e.run, request);
    if (page) written = kp::write_file_atomic(path, page->html);
  }
  if (!page) raise_error(page.error());
  if (!written) raise_error(written.error());
  return page->warnings;  // what `keypose report` prints as warnings
}

}  // namespace

PYBIND11_MODULE(_keypose, m) {
  m.doc() = "C++ core of the keypose package; use the functions of `keypose` itself.";

  py::object error_type = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "keypose.Error",
      "Bad input: a file keypose cannot read or a value it rejects. A ValueError with .file, .line and "
      ".column (1-based; None when the error is not tied to a position), .code (a stable name such as "
      "'bad_number') and .message (without the location).",
      PyExc_ValueError, nullptr));
  m.attr("Error") = error_type;

  py::class_<PySkeleton>(
      m, "Skeleton",
      "A joint hierarchy, parents before children. Build one from lists or arrays: "
      "Skeleton(names, parents, offsets, channels, end_sites=None, *, asf_length_unit=None).")
      .def(py::init([](const py::object& names, const py::object& parents, const py::object& offsets,
                       const py::object& channels, const py::object& sites, const py::object& length_unit) {
             return PySkeleton{make_skeleton(names, parents, offsets, channels, sites),
                               length_unit_arg(length_unit)};
           }),
           py::arg("names"), py::arg("parents"), py::arg("offsets"), py::arg("channels"),
           py::arg("end_sites") = py::none(), py::kw_only(), py::arg("asf_length_unit") = py::none())
      .def_property_readonly(
          "joint_names", [](const PySkeleton& s) { return joint_names(s.skeleton); },
          "Joint names, skeleton order.")
      .def_property_readonly(
          "parents", [](const PySkeleton& s) { return joint_parents(s.skeleton); },
          "Parent index of each joint (int64), -1 for a root.")
      .def_property_readonly(
          "offsets", [](const PySkeleton& s) { return joint_offsets(s.skeleton); },
          "(J x 3) float64 rest offsets from the parent, skeleton units.")
      .def_property_readonly(
          "channels", [](const PySkeleton& s) { return joint_channels(s.skeleton); },
          "Per joint, its channel names in file order.")
      .def_property_readonly(
          "channel_layout", [](const PySkeleton& s) { return channel_layout(s.skeleton); },
          "(joint, channel) of every column of Motion.channels.")
      .def_property_readonly(
          "end_sites", [](const PySkeleton& s) { return end_sites(s.skeleton); },
          "Per joint, the offsets of its End Sites.")
      .def_property_readonly(
          "asf_length_unit", [](const PySkeleton& s) { return s.asf_length_unit; },
          "The ASF's :units length (1 unit = 1/length inch) of a skeleton read from an ASF, else None: the "
          "first step of the unit rule (docs/conventions.md, Units), kept by Motion(...) and pickling.")
      .def_property_readonly("channel_count", [](const PySkeleton& s) { return s.skeleton.channel_count(); })
      .def("__len__", [](const PySkeleton& s) { return s.skeleton.joints.size(); })
      .def("__repr__",
           [](const PySkeleton& s) {
             return fmt::format(
                 "<keypose.Skeleton {} joints, {} channels{}>", s.skeleton.joints.size(),
                 s.skeleton.channel_count(),
                 s.asf_length_unit ? fmt::format(", ASF length {:g}", *s.asf_length_unit) : "");
           })
      .def(py::pickle([](const PySkeleton& s) { return skeleton_state(s); },
                      [](const py::tuple& t) { return skeleton_from_state(t); }));

  py::class_<PyMotion>(m, "Motion",
                       "A motion: skeleton, frame time and the (frames x channels) channel matrix. "
                       "Motion(channels, skeleton, frame_time) copies a float64 array into a new motion.")
      .def(py::init([](const py::object& channels, const py::object& skeleton, const py::object& frame_time) {
             if (!py::isinstance<PySkeleton>(skeleton))
               throw py::type_error(
                   fmt::format("skeleton: expected a keypose.Skeleton, got {}", type_name(skeleton)));
             const double seconds = real_arg(frame_time, "frame_time", "a number of seconds");
             const auto& s = skeleton.cast<const PySkeleton&>();
             kp::UnitHints hints;
             hints.asf_length_unit = s.asf_length_unit;
             return PyMotion{motion_from_array(channels, s.skeleton, seconds, kp::SourceFormat::kUnknown), "",
                             std::move(hints)};
           }),
           py::arg("channels"), py::arg("skeleton"), py::arg("frame_time"))
      .def_property_readonly(
          "channels",
          [](const py::object& self) { return channel_view(*self.cast<const PyMotion&>().motion, self); },
          "The (frames x channels) float64 matrix, a READ-ONLY view of the C++ buffer that this "
          "Motion owns (no copy; the array keeps the Motion alive). Rotations in degrees, positions "
          "in skeleton units. np.array(m.channels) gives a writable copy.")
      .def_property_readonly(
          "buffer_address",
          [](const PyMotion& p) { return reinterpret_cast<std::uintptr_t>(p.motion->values.data()); },
          "Address of the C++ channel buffer (channels.ctypes.data is the same: no copy).")
      .def_property_readonly(
          "skeleton",
          [](const PyMotion& p) { return PySkeleton{p.motion->skeleton, p.unit_hints.asf_length_unit}; },
          "A copy of the skeleton (with the ASF's length unit for a motion read from ASF/AMC).")
      .def_property_readonly("joint_names", [](const PyMotion& p) { return joint_names(p.motion->skeleton); })
      .def_property_readonly("parents", [](const PyMotion& p) { return joint_parents(p.motion->skeleton); })
      .def_property_readonly("offsets", [](const PyMotion& p) { return joint_offsets(p.motion->skeleton); })
      .def_property_readonly("channel_layout",
                             [](const PyMotion& p) { return channel_layout(p.motion->skeleton); })
      .def_property_readonly(
          "frame_time", [](const PyMotion& p) { return p.motion->frame_time; }, "Seconds per frame.")
      .def_property_readonly("fps", [](const PyMotion& p) { return p.motion->fps(); })
      .def_property_readonly("frames", [](const PyMotion& p) { return p.motion->frames; })
      .def_property_readonly("channel_count", [](const PyMotion& p) { return p.motion->channels(); })
      .def_property_readonly(
          "format", [](const PyMotion& p) { return std::string(kp::source_format_name(p.motion->format)); })
      .def_property_readonly(
          "path", [](const PyMotion& p) { return p.path; }, "The file read, as given ('' if built).")
      .def_property_readonly(
          "tpose_frame",
          [](const PyMotion& p) -> std::optional<std::size_t> {
            auto tpose = kp::detect_tpose(*p.motion);
            if (!tpose) raise_error(tpose.error());
            return *tpose;
          },
          "0 when frame 0 is a CMU T-pose (extract skips it unless keep_tpose), else None.")
      .def_property_readonly(
          "warnings",
          [](const PyMotion& p) {
            py::list out;
            for (const kp::Error& w : p.motion->warnings) out.append(w.located_message());
            return out;
          },
          "What the reader accepted but reported (e.g. surplus frames), as located messages.")
      .def("positions", &positions, py::arg("frames") = py::none(),
           "World positions of the joints (End Sites left out), a new (F x J x 3) float64 array in skeleton "
           "units, by the library's forward kinematics; frames: file frame indices (default all).")
      .def("__repr__",
           [](const PyMotion& p) {
             return fmt::format("<keypose.Motion {} frames x {} channels, {} joints{}>", p.motion->frames,
                                p.motion->channels(), p.motion->skeleton.joints.size(),
                                p.path.empty() ? "" : ", " + p.path);
           })
      .def(py::pickle([](const PyMotion& p) { return motion_state(p); },
                      [](const py::tuple& t) { return motion_from_state(t); }));

  py::class_<PyExtraction>(m, "Extraction",
                           "Key frames of a motion, their reconstruction and its error: the library's "
                           "result (keypose::Extraction), whose fields the properties read.")
      .def_property_readonly(
          "keys", [](const PyExtraction& e) { return to_numpy_index(e.run->file_keys()); },
          "Key frames as int64 FILE frame numbers (0-based; the T-pose frame 0 counts).")
      .def_property_readonly(
          "key_rows", [](const PyExtraction& e) { return to_numpy_index(e.run->selection.keys); },
          "Key frames as rows of .analysed (file frame - first_frame).")
      .def_property_readonly("key_count", [](const PyExtraction& e) { return e.run->selection.keys.size(); })
      .def_property_readonly(
          "E", [](const PyExtraction& e) { return e.run->paper_E; },
          "The paper's reconstruction error E over all channels.")
      .def_property_readonly("feature_E", [](const PyExtraction& e) { return e.run->feature_E; })
      .def_property_readonly(
          "frames", [](const PyExtraction& e) { return e.run->analysed.frames; }, "Analysed frames.")
      .def_property_readonly("frames_in_file", [](const PyExtraction& e) { return e.run->frames_in_file; })
      .def_property_readonly("first_frame", [](const PyExtraction& e) { return e.run->first_frame; })
      .def_property_readonly("method", [](const PyExtraction& e) { return e.run->selection.method; })
      .def_property_readonly(
          "params", [](const PyExtraction& e) { return json_to_python(result_json(e)["params"]); },
          "The selector's parameters as the JSON's params (counts as int).")
      .def_property_readonly("compression_ratio_pct",
                             [](const PyExtraction& e) { return e.run->compression_ratio_pct(); })
      .def_property_readonly("position_mean_cm", position_summary(&kp::PositionError::mean_cm))
      .def_property_readonly("position_max_cm", position_summary(&kp::PositionError::max_cm))
      .def_property_readonly("position_rms_cm", position_summary(&kp::PositionError::rms_cm))
      .def_property_readonly("position_p95_cm", position_summary(&kp::PositionError::p95_cm))
      .def_property_readonly("joint_mean_cm", position_array(&kp::PositionError::joint_mean_cm),
                             "Per joint (skeleton order): mean position error over the analysed frames, cm.")
      .def_property_readonly("joint_max_cm", position_array(&kp::PositionError::joint_max_cm),
                             "Per joint: largest position error, cm.")
      .def_property_readonly("frame_mean_cm", position_array(&kp::PositionError::frame_mean_cm),
                             "Per analysed frame: mean position error over the joints, cm.")
      .def_property_readonly("frame_max_cm", position_array(&kp::PositionError::frame_max_cm),
                             "Per analysed frame: largest position error over the joints, cm.")
      .def_property_readonly(
          "analysed", [](const PyExtraction& e) { return e.motion_of(e.run->analysed); },
          "The analysed frames (T-pose dropped) as a Motion.")
      .def_property_readonly(
          "reconstruction", [](const PyExtraction& e) { return e.motion_of(e.run->reconstructed); },
          "The analysed frames rebuilt from the keys, as a Motion.")
      .def_property_readonly(
          "contacts", [](const PyExtraction& e) { return json_to_python(result_json(e)["contacts"]); },
          "The foot contacts of the source: a list of {'joint', 'first', 'last'} (FILE frames), as in the JSON.")
      .def_property_readonly(
          "foot_slide",
          [](const PyExtraction& e) {
            return json_to_python(result_json(e)["error"].value("foot_slide", Json(nullptr)));
          },
          "The foot slide of the reconstruction (the JSON's error.foot_slide), None without contacts.")
      .def(
          "to_dict", [](const PyExtraction& e) { return json_to_python(result_json(e)); },
          "The result as `keypose extract FILE --json` prints it (same keys, same numbers).")
      .def(
          "to_json", [](const PyExtraction& e) { return kp::extraction_json(*e.run); },
          "That JSON as text (2-space indent).")
      .def("__repr__",
           [](const PyExtraction& e) {
             return fmt::format("<keypose.Extraction {} keys of {} frames, E {:.6g}, {}>",
                                e.run->selection.keys.size(), e.run->analysed.frames, e.run->paper_E,
                                e.run->selection.method);
           })
      .def(py::pickle([](const PyExtraction& e) { return extraction_state(e); },
                      [](const py::tuple& t) { return extraction_from_state(t); }));

  py::class_<kp::Workspace, std::shared_ptr<kp::Workspace>>(
      m, "Workspace",
      "Spare buffers that read and extract reuse from one file to the next (keypose/workspace.h); "
      "keypose keeps one per thread.")
      .def(py::init<>())
      .def_property_readonly("spare_count", &kp::Workspace::spare_count)
      .def_property_readonly("spare_bytes", &kp::Workspace::spare_bytes);
  // The calling Python thread's workspace, made by its first call: each thread reads and extracts
  // with its own buffers and never waits for another's. Kept in the thread's state dictionary
  // (PyThreadState_GetDict, where CPython keeps extensions' per-thread state), which goes when the
  // thread's state does, as a threading.local's value would; here rather than in a threading.local
  // so that `import keypose` does not import threading (about 4 ms of it, docs/python.md).
  m.def(
      "thread_workspace",
      []() -> py::object {
        PyObject* state = PyThreadState_GetDict();  // borrowed; null only without a thread state
        if (state == nullptr)
          throw std::runtime_error("keypose: no Python thread state to keep a workspace in");
        static const char* const kKey = "keypose.workspace";
        if (PyObject* kept = PyDict_GetItemString(state, kKey); kept != nullptr)
          return py::reinterpret_borrow<py::object>(kept);
        py::object workspace = py::cast(std::make_shared<kp::Workspace>());
        if (PyDict_SetItemString(state, kKey, workspace.ptr()) != 0) throw py::error_already_set();
        return workspace;
      },
      "The calling thread's Workspace (made by its first call; it goes with the thread).");
  m.def("read", &read_motion, py::arg("path"), py::arg("skeleton"), py::arg("fps"), py::arg("strict"),
        py::arg("workspace").none(true) = nullptr);
  m.def("extract", &extract, py::arg("motion"), py::arg("arguments"),
        py::arg("workspace").none(true) = nullptr);
  m.def(
      "check_extract_options",
      [](const py::dict& arguments) {
        return options_from(arguments);  // for keypose.dask's per-file job (batch_file)
      },
      py::arg("arguments"));
  m.def("similarity", &similarity, py::arg("motion"), py::arg("frames"), py::arg("exclude"));
  m.def("compare", &compare, py::arg("motion"), py::arg("arguments"));
  m.def("selectors", [] {
    py::list out;
    for (const kp::SelectorInfo& s : kp::selectors()) {
      py::list controls;  // the keyword arguments of extract it reads (SelectorCapabilities)
      for (std::string_view c : s.can.controls) controls.append(std::string(c));
      out.append(py::dict(py::arg("name") = std::string(s.name),
                          py::arg("description") = std::string(s.description), py::arg("pins") = s.can.pins,
                          py::arg("angle_budget") = s.can.angle_budget, py::arg("seeded") = s.can.seeded,
                          py::arg("controls") = controls));
    }
    return out;
  });
  m.def("euler_from_quaternions", &euler_from_quaternions, py::arg("quaternions"), py::arg("order"));
  m.def("translation_moves", &translation_moves, py::arg("translation"));
  m.def(
      "write_bvh",
      [](const PyMotion& motion, const std::string& path, int decimals) {
        kp::Result<void> ok;
        {
          py::gil_scoped_release nogil;
          ok = kp::write_bvh(*motion.motion, path, {.decimals = decimals});
        }
        if (!ok) raise_error(ok.error());
      },
      py::arg("motion"), py::arg("path"), py::arg("decimals"));
  m.def("render_svg", &render_svg, py::arg("extraction"), py::arg("path"), py::arg("view"), py::arg("up"),
        py::arg("per_row"), py::arg("height"));
  m.def("write_gltf", &write_gltf, py::arg("extraction"), py::arg("path"), py::arg("include_original"));
  m.def(
      "write_report",
      [](const PyExtraction& e, const std::string& path, const std::string& title, const std::string& view,
         const std::string& up, int decimals, const std::vector<std::string>& compare,
         const std::vector<std::size_t>& compare_keys) {
        return write_report(e, path, {title, view, up, decimals, compare, compare_keys});
      },
      py::arg("extraction"), py::arg("path"), py::arg("title"), py::arg("view"), py::arg("up"),
      py::arg("decimals"), py::arg("compare"), py::arg("compare_keys"));
  m.def(
      "discover",
      [](const std::vector<std::string>& inputs) {
        std::vector<std::filesystem::path> roots(inputs.begin(), inputs.end());
        kp::Result<std::vector<kp::BatchInput>> found;
        {
          py::gil_scoped_release nogil;
          found = kp::discover_inputs(roots);
        }
        if (!found) raise_error(found.error());
        py::list out;
        for (const kp::BatchInput& in : *found) out.append(py::make_tuple(in.path.string(), in.name));
        return out;
      },
      py::arg("inputs"));
  // The per-file job of `keypose batch` (batch.h: run_batch_file, with no output folder: the row
  // only), so that keypose.dask returns the CLI's row from the same code.
  py::class_<kp::ExtractOptions>(m, "ExtractOptions",
                                 "The library's options of an extraction (check_extract_options).");
  m.def(
      "batch_file",
      [](const std::string& path, const std::string& name, const kp::ExtractOptions& options,
         const std::shared_ptr<kp::Workspace>& workspace) {
        kp::BatchJobOptions job;
        job.extract = options;
        // A file's error names the option it is about as the keyword argument (`joint_error`).
        job.field_name = [&options](std::string_view field) {
          kp::Error named;
          named.field = std::string(field);
          return with_keywords(std::move(named), &options).field;
        };
        kp::BatchRow row;
        {
          py::gil_scoped_release nogil;
          kp::Workspace own;  // none given: this call's own
          row = kp::run_batch_file({path, name}, job, workspace ? *workspace : own);
        }
        return py::module_::import("json").attr("loads")(kp::batch_row_json(row));
      },
      py::arg("path"), py::arg("name"), py::arg("options"), py::arg("workspace").none(true) = nullptr);
  m.attr("CMU_UNIT_CM") = kp::kCmuUnitCm;
}
