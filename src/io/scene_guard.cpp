#include "scene_guard.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <zlib.h>
#include <nlohmann/json.hpp>

namespace keypose::detail {

namespace {

std::unexpected<Error> at_offset(ErrorCode code, std::string_view name, std::size_t offset,
                                 const std::string& what) {
  return fail(code, std::string(name), 0, 0, fmt::format("at byte {}: {}", offset, what));
}

template <class T>
T read_le(const char* p) noexcept {
  T v{};
  std::memcpy(&v, p, sizeof(T));  // x86-64 and the other targets keypose builds on are little-endian
  return v;
}

// ---- FBX ------------------------------------------------------------------------------------

// The Model types of a skeleton's joints (FBX's skeleton attribute types), those whose names
// must be unique (FbxWalk::model).
bool skeleton_model_type(std::string_view type) {
  return type == "LimbNode" || type == "Limb" || type == "Root";
}

// assimp 5.2.5 reads every rotation curve of an FBX file through
// FBXConverter::GetRotationKeyframeList, which inserts a key every 179 units wherever two keys
// differ by 180 or more: a loop whose length is the jump divided by the time between the keys
// (floor(dt / jump * 179) ticks per step). A hostile value (1e20 degrees, or a jump at one tick)
// makes it push keys until memory runs out, and a step of zero ticks never ends. This replays the
// loop's arithmetic as assimp writes it (without its start/stop window, so it counts at least as
// many keys) and counts the keys, so that no file reaches assimp whose curves need more than
// `budget` keys in all. Every curve is checked this way: the bytes do not say which curves are
// rotations without resolving the file's connections, and a translation curve that jumps by 180
// units or more within one key step is as implausible.
struct CurveKeyBudget {
  std::uint64_t budget = 0;
  std::uint64_t inserted = 0;  // keys assimp would add, over all curves so far

  // Whether a curve with these values needs its key times looked at: a non-finite value, or two
  // neighbours 180 or more apart. Most curves need not, so their times are never inflated.
  static bool needs_times(const std::vector<float>& values) {
    for (std::size_t n = 0; n < values.size(); ++n) {
      if (!std::isfinite(values[n])) return true;
      if (n > 0 && std::abs(values[n] - values[n - 1]) >= 180.0f) return true;
    }
    return false;
  }

  // The reason the curve is refused, or nullopt when its keys fit (times.size() == values.size()).
  std::optional<std::string> spend(const std::vector<std::int64_t>& times, const std::vector<float>& values) {
    std::int64_t tp = 0;
    float vp = 0.0f;
    for (std::size_t n = 0; n < times.size(); ++n) {
      const std::int64_t tc = times[n];
      const float vc = values[n];
      if (!std::isfinite(vc)) return fmt::format("key {} has the value {}", n, vc);
      // Key times beyond +-2^62 ticks (about 3 years at FBX's 46 186 158 000 ticks per second)
      // would overflow assimp's differences of times.
      constexpr std::int64_t kMaxTick = std::int64_t{1} << 62;
      if (tc > kMaxTick || tc < -kMaxTick)
        return fmt::format("key {} at tick {} lies beyond +-2^62 ticks", n, tc);
      while (n > 0 && std::abs(vc - vp) >= 180.0f) {
        if (tc <= tp)
          return fmt::format("keys {} and {} jump by {} while the key time does not increase ({} to {})",
                             n - 1, n, std::abs(vc - vp), tp, tc);
        const double step = std::floor(double(tc - tp) / std::abs(vc - vp) * 179.0f);
        if (step < 1.0)
          return fmt::format(
              "keys {} and {} jump by {} within {} ticks (assimp would insert keys without end)", n - 1, n,
              std::abs(vc - vp), tc - tp);
        const std::int64_t tnew = tp + static_cast<std::int64_t>(step);
        vp = vp + (vc - vp) * float(step / double(tc - tp));
        tp = tnew;
        if (++inserted > budget)
          return fmt::format(
              "assimp would add more than {} keys to the animation curves, splitting their jumps of 180 or "
              "more into steps of 179 (SceneReadOptions::max_frames)",
              budget);
      }
      tp = tc;
      vp = vc;
    }
    return std::nullopt;
  }
};

struct FbxWalk {
  FbxWalk(std::span<const char> file, std::string_view file_name, const SceneReadOptions& limits,
          bool wide_fields)
      : bytes(file), name(file_name), options(limits), wide(wide_fields) {}
  std::span<const char> bytes;
  std::string_view name;
  const SceneReadOptions& options;
  bool wide = false;  // version >= 7500: 64-bit record header fields
  std::size_t records = 0;
  std::uint64_t decoded = 0;  // bytes assimp would inflate or copy for the arrays
  CurveKeyBudget curve_keys{options.max_frames, 0};

  // The deflate format expands at most 1032:1; a larger declared size is a lie.
  static constexpr std::uint64_t kMaxInflateRatio = 1032;

  Result<void> properties(std::size_t at, std::size_t end, std::uint64_t count) {
    for (std::uint64_t i = 0; i < count; ++i) {
      if (at >= end) return at_offset(ErrorCode::kSyntax, name, at, "property list runs past its record");
      const char type = bytes[at++];
      const auto need = [&](std::size_t n) { return end - at >= n; };
      std::size_t size = 0;
      switch (type) {
        case 'C':
        case 'B': size = 1; break;
        case 'Y': size = 2; break;
        case 'I':
        case 'F': size = 4; break;
        case 'D':
        case 'L': size = 8; break;
        case 'S':
        case 'R': {
          if (!need(4)) return at_offset(ErrorCode::kSyntax, name, at, "truncated string property");
          size = 4 + read_le<std::uint32_t>(bytes.data() + at);
          break;
        }
        case 'f':
        case 'i':
        case 'd':
        case 'l':
        case 'b':
        case 'c': {
          if (!need(12)) return at_offset(ErrorCode::kSyntax, name, at, "truncated array property");
          const std::uint64_t length = read_le<std::uint32_t>(bytes.data() + at);
          const std::uint32_t encoding = read_le<std::uint32_t>(bytes.data() + at + 4);
          const std::uint64_t stored = read_le<std::uint32_t>(bytes.data() + at + 8);
          const std::uint64_t element = (type == 'd' || type == 'l')   ? 8
                                        : (type == 'b' || type == 'c') ? 1
                                                                       : 4;
          const std::uint64_t unpacked = length * element;
          if (encoding == 0 && stored != unpacked)
            return at_offset(
                ErrorCode::kSyntax, name, at,
                fmt::format("array of {} elements stores {} bytes, not {}", length, stored, unpacked));
          if (encoding == 1 && unpacked > stored * kMaxInflateRatio + 64)
            return at_offset(
                ErrorCode::kLimit, name, at,
                fmt::format("compressed array of {} bytes claims {} bytes unpacked (deflate gives at most "
                            "{}x)",
                            stored, unpacked, kMaxInflateRatio));
          if (encoding > 1)
            return at_offset(ErrorCode::kSyntax, name, at,
                             fmt::format("unknown array encoding {}", encoding));
          if (encoding == 1) packed.push_back({at - 1, stored, unpacked, 0});
          decoded += unpacked;
          if (decoded > 2 * static_cast<std::uint64_t>(options.max_bytes))
            return at_offset(
                ErrorCode::kLimit, name, at,
                fmt::format("arrays unpack to more than {} bytes (twice SceneReadOptions::max_bytes)",
                            2 * static_cast<std::uint64_t>(options.max_bytes)));
          size = 12 + stored;
          break;
        }
        default:
          return at_offset(ErrorCode::kSyntax, name, at - 1,
                           fmt::format("unknown property type 0x{:02x}", static_cast<unsigned char>(type)));
      }
      if (!need(size)) return at_offset(ErrorCode::kSyntax, name, at, "property runs past its record");
      at += size;
    }
    return {};
  }

  // The first property of the child record called `child` among the (already checked) records
  // from `at` to `end`: the offset of its type byte, or nullopt.
  std::optional<std::size_t> child_property(std::size_t at, std::size_t end, std::string_view child) const {
    const std::size_t header = wide ? 25 : 13;
    while (end - at >= header) {
      const char* p = bytes.data() + at;
      const std::uint64_t record_end = wide ? read_le<std::uint64_t>(p) : read_le<std::uint32_t>(p);
      const std::uint64_t props = wide ? read_le<std::uint64_t>(p + 8) : read_le<std::uint32_t>(p + 4);
      const std::size_t name_len = static_cast<unsigned char>(p[header - 1]);
      if (record_end == 0) return std::nullopt;
      if (props > 0 && std::string_view(p + header, name_len) == child) return at + header + name_len;
      at = static_cast<std::size_t>(record_end);
    }
    return std::nullopt;
  }

  // A raw inflate of a zlib stream (RFC 1950: a 2-byte header, deflate data, an Adler-32 trailer)
  // into exactly `size` bytes; false unless the stream ends there and its trailer holds the
  // output's Adler-32 (what zlib's own inflate, assimp's, requires). One z_stream serves every
  // array of the file (inflateReset, not a new state per array).
  struct Inflater {
    z_stream stream{};
    bool ready = false;
    Inflater() = default;
    Inflater(const Inflater&) = delete;
    Inflater& operator=(const Inflater&) = delete;
    ~Inflater() {
      if (ready) inflateEnd(&stream);
    }
    bool operator()(char* target, std::size_t size, const char* source, std::size_t stored) {
      if (stored < 2) return false;
      const auto cmf = static_cast<unsigned char>(source[0]);
      const auto flg = static_cast<unsigned char>(source[1]);
      // deflate, a window of at most 32 KB, the header's check bits, no preset dictionary
      if ((cmf & 0x0f) != 8 || (cmf >> 4) > 7 || ((cmf << 8) | flg) % 31 != 0 || (flg & 0x20) != 0)
        return false;
      if (!ready) {
        if (inflateInit2(&stream, -15) != Z_OK) return false;
        ready = true;
      } else if (inflateReset(&stream) != Z_OK) {
        return false;
      }
      // Arrays are below 4 GB: their lengths are 32-bit fields.
      stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(source + 2));
      stream.avail_in = static_cast<uInt>(stored - 2);
      stream.next_out = reinterpret_cast<Bytef*>(target);
      stream.avail_out = static_cast<uInt>(size);
      const int z = inflate(&stream, Z_FINISH);
      if (z != Z_STREAM_END || stream.total_out != size || stream.avail_in < 4) return false;
      const auto* trailer = reinterpret_cast<const unsigned char*>(stream.next_in);
      const uLong declared = (uLong{trailer[0]} << 24) | (uLong{trailer[1]} << 16) |
                             (uLong{trailer[2]} << 8) | uLong{trailer[3]};
      return declared == adler32_z(adler32_z(0, nullptr, 0), reinterpret_cast<const Bytef*>(target), size);
    }
  };
  Inflater inflater;
  std::vector<char> raw_scratch;  // a double array's bytes before they become floats

  // Every compressed array (in file order) and every record's start: what FbxForAssimp needs
  // to write the file with the arrays inflated.
  struct Packed {
    std::size_t at = 0, stored = 0, unpacked = 0;
    std::size_t inflated = 0;  // where its bytes lie in `inflated`
  };
  std::vector<Packed> packed;
  std::vector<std::size_t> record_starts;
  std::vector<char> inflated;

  // Inflates every compressed array once: arrays with equal compressed bytes (a baked take's
  // curves share their KeyTime array, constant curves their values) share one inflated copy.
  // Candidates are found by type, length, stored size and the stored bytes' ends (the last four
  // are the Adler-32 of the contents), then compared whole; at most four per key are kept, so
  // that a hostile file of many near-equal arrays costs four comparisons an array.
  Result<void> inflate_all() {
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> seen;
    for (std::size_t i = 0; i < packed.size(); ++i) {
      Packed& p = packed[i];
      const char* data = bytes.data() + p.at + 13;
      std::uint64_t key = std::hash<std::string_view>{}(std::string_view(bytes.data() + p.at, 13));
      const std::size_t edge = std::min<std::size_t>(p.stored, 16);
      key = key * 0x9E3779B97F4A7C15ULL ^ std::hash<std::string_view>{}(std::string_view(data, edge));
      key = key * 0x9E3779B97F4A7C15ULL ^
            std::hash<std::string_view>{}(std::string_view(data + p.stored - edge, edge));
      std::vector<std::size_t>& candidates = seen[key];
      const auto same = std::find_if(candidates.begin(), candidates.end(), [&](std::size_t c) {
        const Packed& q = packed[c];
        return q.stored == p.stored &&
               std::memcmp(bytes.data() + q.at, bytes.data() + p.at, 13 + p.stored) == 0;
      });
      if (same != candidates.end()) {
        p.inflated = packed[*same].inflated;
        continue;
      }
      p.inflated = inflated.size();
      inflated.resize(inflated.size() + p.unpacked);
      if (!inflater(inflated.data() + p.inflated, p.unpacked, data, p.stored))
        return at_offset(ErrorCode::kSyntax, name, p.at,
                         fmt::format("compressed array does not inflate to its {} bytes with their Adler-32 "
                                     "checksum (damaged)",
                                     p.unpacked));
      if (candidates.size() < 4) candidates.push_back(i);
    }
    return {};
  }

  // The elements of the array property whose type byte is at `at` (checked by properties()),
  // inflated where it is compressed, as T, into `values` (its storage reused from curve to
  // curve); an error when it is not an array of one of `types`.
  template <class T>
  Result<void> array_values(std::size_t at, std::string_view types, std::string_view what,
                            std::vector<T>& values) {
    const char type = bytes[at];
    if (types.find(type) == std::string_view::npos)
      return at_offset(ErrorCode::kSyntax, name, at,
                       fmt::format("{} is not an array of element type '{}'", what, types));
    const std::size_t length = read_le<std::uint32_t>(bytes.data() + at + 1);
    const std::uint32_t encoding = read_le<std::uint32_t>(bytes.data() + at + 5);
    const std::size_t element = (type == 'd' || type == 'l') ? 8 : 4;
    // Where the file's element type is T, the array inflates straight into the result.
    const bool direct =
        (type == 'l' && std::is_same_v<T, std::int64_t>) || (type == 'f' && std::is_same_v<T, float>);
    values.resize(length);
    if (!direct) raw_scratch.resize(length * element);
    char* target = direct ? reinterpret_cast<char*>(values.data()) : raw_scratch.data();
    const std::size_t size = length * element;
    if (encoding == 0) {
      std::memcpy(target, bytes.data() + at + 13, size);
    } else {
      // inflate_all() has inflated it.
      const auto it = std::lower_bound(packed.begin(), packed.end(), at,
                                       [](const Packed& p, std::size_t offset) { return p.at < offset; });
      std::memcpy(target, inflated.data() + it->inflated, size);
    }
    if (direct) return {};
    for (std::size_t i = 0; i < length; ++i) {
      const char* e = raw_scratch.data() + i * element;
      if (type == 'l')
        values[i] = static_cast<T>(read_le<std::int64_t>(e));
      else if (type == 'd')
        values[i] = static_cast<T>(read_le<double>(e));
      else
        values[i] = static_cast<T>(read_le<float>(e));
    }
    return {};
  }

  // Which curves assimp could subdivide. assimp 5.2.5 calls GetRotationKeyframeList only on the
  // curves of an AnimationCurveNode whose target property is a rotation (Lcl Rotation, Pre- and
  // PostRotation, GeometricRotation); a node's target is its first connection with a property
  // name (`C: "OP", node, model, "Lcl Translation"`). A curve is left unchecked only when the
  // file proves it cannot reach that loop: it is connected, and every node it is connected to
  // has property connections, all of them "Lcl Translation" or "Lcl Scaling". An unconnected
  // curve, one under a node of any other target, or one whose id is not unique is checked.
  struct Curve {
    std::size_t at = 0, nested = 0, end = 0;
    std::optional<std::int64_t> id;
  };
  struct Link {
    std::int64_t source = 0, destination = 0;
    bool property = false;       // an OP connection naming a property
    bool safe_property = false;  // that property is Lcl Translation or Lcl Scaling
  };
  std::vector<Curve> curves;
  std::vector<Link> links;
  std::vector<float> curve_values;
  std::vector<std::int64_t> curve_times;

  // The offset just past the (already checked) property whose type byte is at `at`.
  [[nodiscard]] std::size_t past_property(std::size_t at) const {
    const char type = bytes[at];
    switch (type) {
      case 'C':
      case 'B': return at + 2;
      case 'Y': return at + 3;
      case 'I':
      case 'F': return at + 5;
      case 'D':
      case 'L': return at + 9;
      case 'S':
      case 'R': return at + 5 + read_le<std::uint32_t>(bytes.data() + at + 1);
      default: return at + 13 + read_le<std::uint32_t>(bytes.data() + at + 9);
    }
  }
  [[nodiscard]] std::string_view string_property(std::size_t at) const {
    return {bytes.data() + at + 5, read_le<std::uint32_t>(bytes.data() + at + 1)};
  }

  // assimp 5.2.5 frees memory twice when two skeleton Models share a name (CI's fuzzing: assimp-
  // testmodels' huesitos.fbx with its bone "Bone.003" renamed "Bone.002" is a double free in
  // aiScene's destructor), and it binds animation channels and skin bones to nodes by name, so
  // such a file is refused. Other Models of one name it reads (huesitos.fbx with a bone named as
  // a Null, or two Nulls of one name: `assimp info` reads them; assimp-testmodels'
  // cubes_nonames.fbx has four meshes of one name). Model names are the second property,
  // `NAME\0\x01Model`, their types the third.
  std::unordered_map<std::string_view, std::size_t> model_names;
  Result<void> model(std::size_t at, std::size_t body, std::uint64_t count) {
    if (count < 3) return {};
    const std::size_t name_at = past_property(body);
    if (bytes[name_at] != 'S') return {};
    const std::size_t type_at = past_property(name_at);
    if (bytes[type_at] != 'S' || !skeleton_model_type(string_property(type_at))) return {};
    const std::string_view model_name = string_property(name_at);
    const auto [seen, fresh] = model_names.try_emplace(model_name, at);
    if (fresh) return {};
    const std::string_view shown = model_name.substr(0, model_name.find('\0'));
    return at_offset(
        ErrorCode::kSyntax, name, at,
        fmt::format("two skeleton Model objects are named '{}' (the first at byte {}): assimp 5.2.5 "
                    "cannot read such a file safely (it frees memory twice)",
                    std::string(shown.begin(),
                                std::find_if(shown.begin(), shown.end(),
                                             [](char c) { return static_cast<unsigned char>(c) < 0x20; })),
                    seen->second));
  }

  // A connection record `C` whose properties (checked) start at `body`.
  void connection(std::size_t body, std::uint64_t count) {
    if (count < 3 || bytes[body] != 'S') return;
    const std::string_view kind = string_property(body);
    const std::size_t source_at = past_property(body);
    if (bytes[source_at] != 'L') return;
    const std::size_t destination_at = past_property(source_at);
    if (bytes[destination_at] != 'L') return;
    Link link;
    link.source = read_le<std::int64_t>(bytes.data() + source_at + 1);
    link.destination = read_le<std::int64_t>(bytes.data() + destination_at + 1);
    if (kind == "OP" && count >= 4) {
      const std::size_t property_at = past_property(destination_at);
      if (bytes[property_at] == 'S') {
        const std::string_view property = string_property(property_at);
        link.property = !property.empty();
        link.safe_property = property == "Lcl Translation" || property == "Lcl Scaling";
      } else {
        link.property = true;  // a property of a type assimp does not read: not proven safe
      }
    }
    links.push_back(link);
  }

  // Every curve's counts, and the key budget on those curves that may reach GetRotationKeyframeList.
  Result<void> check_curves() {
    std::unordered_map<std::int64_t, std::size_t> curves_with_id;
    for (const Curve& c : curves)
      if (c.id) ++curves_with_id[*c.id];
    // Per source id: its property connections, and whether each is safe.
    struct Targets {
      std::size_t properties = 0, safe = 0;
    };
    std::unordered_map<std::int64_t, Targets> node_targets;
    for (const Link& l : links)
      if (l.property) {
        Targets& t = node_targets[l.source];
        ++t.properties;
        t.safe += l.safe_property ? 1 : 0;
      }
    const auto safe_node = [&](std::int64_t id) {
      const auto it = node_targets.find(id);
      return it != node_targets.end() && it->second.properties > 0 &&
             it->second.safe == it->second.properties;
    };
    std::unordered_map<std::int64_t, bool> curve_safe;  // connected, and only to safe nodes
    for (const Link& l : links) {
      const auto it = curves_with_id.find(l.source);
      if (it == curves_with_id.end()) continue;
      const auto [entry, fresh] = curve_safe.try_emplace(l.source, true);
      entry->second = entry->second && safe_node(l.destination);
    }
    for (const Curve& c : curves) {
      bool check = true;
      if (c.id && curves_with_id[*c.id] == 1)
        if (const auto it = curve_safe.find(*c.id); it != curve_safe.end()) check = !it->second;
      if (auto r = animation_curve(c, check); !r) return r;
    }
    return {};
  }

  // An AnimationCurve: its key counts, and where `budget` and a jump need them, its key values
  // and times as assimp reads them (KeyTime int64, KeyValueFloat float or double), counted
  // against the key budget.
  Result<void> animation_curve(const Curve& c, bool budget) {
    const auto times_at = child_property(c.nested, c.end, "KeyTime");
    const auto values_at = child_property(c.nested, c.end, "KeyValueFloat");
    if (!times_at || !values_at) return {};  // assimp refuses such a curve itself
    const auto refuse = [&](const std::string& why) {
      return at_offset(ErrorCode::kLimit, name, c.at, fmt::format("animation curve: {}", why));
    };
    if (bytes[*values_at] != 'f' && bytes[*values_at] != 'd')
      return at_offset(ErrorCode::kSyntax, name, *values_at,
                       "KeyValueFloat is not an array of element type 'fd'");
    if (bytes[*times_at] != 'l')
      return at_offset(ErrorCode::kSyntax, name, *times_at, "KeyTime is not an array of element type 'l'");
    const std::size_t time_count = read_le<std::uint32_t>(bytes.data() + *times_at + 1);
    const std::size_t value_count = read_le<std::uint32_t>(bytes.data() + *values_at + 1);
    if (time_count != value_count)
      return refuse(fmt::format("{} key times but {} key values", time_count, value_count));
    if (!budget) return {};
    if (auto v = array_values<float>(*values_at, "fd", "KeyValueFloat", curve_values); !v) return v;
    if (!CurveKeyBudget::needs_times(curve_values)) return {};
    if (auto t = array_values<std::int64_t>(*times_at, "l", "KeyTime", curve_times); !t) return t;
    if (auto refused = curve_keys.spend(curve_times, curve_values)) return refuse(*refused);
    return {};
  }

  // The records from `at` to `end`; a nested list ends with a null record (or at `end`).
  Result<void> records_in(std::size_t at, std::size_t end, std::size_t depth) {
    if (depth > options.max_depth)
      return at_offset(
          ErrorCode::kLimit, name, at,
          fmt::format("records nest deeper than {} (SceneReadOptions::max_depth)", options.max_depth));
    const std::size_t header = wide ? 25 : 13;
    while (at < end) {
      if (end - at < header) {
        // The top level may end in the footer; a nested list may not stop short.
        if (depth == 0) return {};
        return at_offset(ErrorCode::kSyntax, name, at, "truncated record header");
      }
      const char* p = bytes.data() + at;
      const std::uint64_t record_end = wide ? read_le<std::uint64_t>(p) : read_le<std::uint32_t>(p);
      const std::uint64_t props = wide ? read_le<std::uint64_t>(p + 8) : read_le<std::uint32_t>(p + 4);
      const std::uint64_t props_len = wide ? read_le<std::uint64_t>(p + 16) : read_le<std::uint32_t>(p + 8);
      const std::size_t name_len = static_cast<unsigned char>(p[header - 1]);
      if (record_end == 0) return {};  // the null record that closes a list
      if (record_end <= at || record_end > end)
        return at_offset(ErrorCode::kSyntax, name, at,
                         fmt::format("record ends at byte {}, outside {}..{}", record_end, at, end));
      if (++records > options.max_nodes * 64)
        return at_offset(ErrorCode::kLimit, name, at, "more records than 64 x SceneReadOptions::max_nodes");
      record_starts.push_back(at);
      const std::size_t body = at + header + name_len;
      if (body > record_end || props_len > record_end - body)
        return at_offset(ErrorCode::kSyntax, name, at, "record name or property list runs past the record");
      if (props > props_len)
        return at_offset(ErrorCode::kSyntax, name, at, "more properties than bytes in the property list");
      if (auto r = properties(body, body + static_cast<std::size_t>(props_len), props); !r) return r;
      const std::size_t nested = body + static_cast<std::size_t>(props_len);
      if (nested < record_end) {
        if (auto r = records_in(nested, static_cast<std::size_t>(record_end), depth + 1); !r) return r;
        if (std::string_view(bytes.data() + at + header, name_len) == "AnimationCurve") {
          Curve c{at, nested, static_cast<std::size_t>(record_end), std::nullopt};
          if (props > 0 && bytes[body] == 'L') c.id = read_le<std::int64_t>(bytes.data() + body + 1);
          curves.push_back(c);
        }
      }
      if (std::string_view(bytes.data() + at + header, name_len) == "C") connection(body, props);
      if (depth == 1 && std::string_view(bytes.data() + at + header, name_len) == "Model")
        if (auto r = model(at, body, props); !r) return r;
      at = static_cast<std::size_t>(record_end);
    }
    return {};
  }
};

// The numbers of an ASCII FBX array `KEY: *N { a: v, v, ... }` starting at `at`, read as assimp's
// tokenizer reads them (a leading '+' allowed); nullopt when what follows is not such a list
// (assimp then refuses the file itself).
template <class T>
std::optional<std::vector<T>> text_array(std::string_view text, std::size_t at) {
  const auto skip = [&] {
    while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
  };
  skip();
  if (at < text.size() && text[at] == '*') {
    ++at;
    while (at < text.size() && std::isdigit(static_cast<unsigned char>(text[at]))) ++at;
    skip();
  }
  if (at >= text.size() || text[at] != '{') return std::nullopt;
  ++at;
  skip();
  if (text.substr(at, 2) != "a:") return std::nullopt;
  at += 2;
  std::vector<T> values;
  while (true) {
    skip();
    if (at < text.size() && text[at] == '+') ++at;
    T v{};
    const auto [end, ec] = std::from_chars(text.data() + at, text.data() + text.size(), v);
    if (ec != std::errc()) return std::nullopt;
    values.push_back(v);
    at = static_cast<std::size_t>(end - text.data());
    skip();
    if (at < text.size() && text[at] == ',') {
      ++at;
      continue;
    }
    return values;
  }
}

// ASCII FBX: each `AnimationCurve:`'s KeyTime and KeyValueFloat lists counted as in the binary
// walk (CurveKeyBudget); errors give the curve's line.
Result<void> check_fbx_text_curves(std::string_view text, std::string_view name,
                                   const SceneReadOptions& options) {
  CurveKeyBudget budget{options.max_frames, 0};
  constexpr std::string_view kCurve = "AnimationCurve:";
  for (std::size_t at = text.find(kCurve); at != std::string_view::npos;) {
    const std::size_t next = text.find(kCurve, at + kCurve.size());
    const std::string_view curve =
        text.substr(at, next == std::string_view::npos ? text.size() - at : next - at);
    const std::size_t times_at = curve.find("KeyTime:");
    const std::size_t values_at = curve.find("KeyValueFloat:");
    if (times_at != std::string_view::npos && values_at != std::string_view::npos) {
      auto times = text_array<std::int64_t>(curve, times_at + 8);
      auto values = text_array<float>(curve, values_at + 14);
      if (times && values && times->size() == values->size() && CurveKeyBudget::needs_times(*values)) {
        if (auto refused = budget.spend(*times, *values)) {
          const auto line = static_cast<std::uint32_t>(
              1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
          return fail(ErrorCode::kLimit, std::string(name), line, 1,
                      fmt::format("animation curve: {}", *refused));
        }
      }
    }
    at = next;
  }
  return {};
}

// The quoted token after the comma that follows `at` on its line (`, "TEXT"`), and the offset
// past its closing quote; nullopt when there is none.
std::optional<std::pair<std::string_view, std::size_t>> ascii_next_string(std::string_view text,
                                                                          std::size_t at) {
  const std::size_t comma = text.find_first_of(",\n{", at);
  if (comma == std::string_view::npos || text[comma] != ',') return std::nullopt;
  std::size_t open = comma + 1;
  while (open < text.size() && (text[open] == ' ' || text[open] == '\t')) ++open;
  if (open >= text.size() || text[open] != '"') return std::nullopt;
  const std::size_t close = text.find_first_of("\"\n", open + 1);
  if (close == std::string_view::npos || text[close] != '"') return std::nullopt;
  return std::pair{text.substr(open + 1, close - open - 1), close + 1};
}

// The name of the ASCII FBX skeleton Model whose key ("Model:") ends at `at`, as assimp 5.2.5
// reads it: its second token (`Model: ID, "NAME", "TYPE" {`), without the `Model::` prefix its
// converter strips, when its third is a skeleton type; nullopt for any other line.
std::optional<std::string_view> ascii_skeleton_model(std::string_view text, std::size_t at) {
  const auto name = ascii_next_string(text, at);
  if (!name) return std::nullopt;
  const auto type = ascii_next_string(text, name->second);
  if (!type || !skeleton_model_type(type->first)) return std::nullopt;
  std::string_view object = name->first;
  if (object.starts_with("Model::")) object.remove_prefix(7);
  return object;
}

Result<void> check_fbx_text(std::span<const char> bytes, std::string_view name,
                            const SceneReadOptions& options) {
  std::size_t depth = 0;
  std::uint32_t line = 1;
  bool quoted = false;
  bool comment = false;
  const std::string_view text(bytes.data(), bytes.size());
  // Two skeleton Models of one name, as in the binary walk (FbxWalk::model): assimp 5.2.5 frees
  // memory twice on an ASCII file so made as well (huesitos.fbx written as ASCII FBX by assimp,
  // a bone renamed: `assimp info` aborts). The objects are the keys one level deep (in Objects).
  std::unordered_map<std::string_view, std::uint32_t> model_lines;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (depth == 1 && !quoted && !comment && c == 'M' && text.substr(i, 6) == "Model:" &&
        (i == 0 || std::isspace(static_cast<unsigned char>(text[i - 1])) != 0)) {
      if (const auto model = ascii_skeleton_model(text, i + 6)) {
        const auto [seen, fresh] = model_lines.try_emplace(*model, line);
        if (!fresh)
          return fail(
              ErrorCode::kSyntax, std::string(name), line, 1,
              fmt::format("two skeleton Model objects are named '{}' (the first at line {}): assimp 5.2.5 "
                          "cannot read such a file safely (it frees memory twice)",
                          *model, seen->second));
      }
    }
    if (c == '\n') {
      ++line;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quoted) {
      quoted = c != '"';
      continue;
    }
    if (c == '"')
      quoted = true;
    else if (c == ';')
      comment = true;
    else if (c == '{') {
      if (++depth > options.max_depth)
        return fail(
            ErrorCode::kLimit, std::string(name), line, 1,
            fmt::format("braces nest deeper than {} (SceneReadOptions::max_depth)", options.max_depth));
    } else if (c == '}') {
      if (depth == 0) return fail(ErrorCode::kUnbalanced, std::string(name), line, 1, "'}' without '{'");
      --depth;
    } else if (c == '\0') {
      return fail(ErrorCode::kSyntax, std::string(name), line, 1, "NUL byte in an ASCII FBX file");
    }
  }
  if (depth != 0) return fail(ErrorCode::kUnbalanced, std::string(name), line, 1, "file ends inside braces");
  return check_fbx_text_curves(std::string_view(bytes.data(), bytes.size()), name, options);
}

// ---- glTF -------------------------------------------------------------------------------------

// Nesting of JSON arrays and objects (assimp's JSON parser recurses on it).
Result<void> check_json_depth(std::string_view json, std::string_view name, std::size_t max_depth) {
  std::size_t depth = 0;
  bool quoted = false;
  bool escaped = false;
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (quoted) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        quoted = false;
      continue;
    }
    if (c == '"')
      quoted = true;
    else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        return at_offset(ErrorCode::kLimit, name, i,
                         fmt::format("JSON nests deeper than {} (SceneReadOptions::max_depth)", max_depth));
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return {};
}

using Json = nlohmann::json;

struct GltfCheck {
  const Json& doc;
  std::string_view name;
  const SceneReadOptions& options;

  [[nodiscard]] std::unexpected<Error> bad(const std::string& what) const {
    return fail(ErrorCode::kSyntax, std::string(name), 0, 0, what);
  }
  [[nodiscard]] std::size_t count(const char* key) const {
    const auto it = doc.find(key);
    return it != doc.end() && it->is_array() ? it->size() : 0;
  }
  // An optional index field: absent is fine; present must be an integer in [0, limit).
  Result<void> index(const Json& obj, const char* key, std::size_t limit, const std::string& where) const {
    const auto it = obj.find(key);
    if (it == obj.end()) return {};
    if (!it->is_number_integer() || it->get<long long>() < 0 ||
        static_cast<std::size_t>(it->get<long long>()) >= limit)
      return bad(fmt::format("{}.{} = {} is not an index below {}", where, key, it->dump(), limit));
    return {};
  }
  // An optional non-negative integer field, at most `limit`.
  Result<std::uint64_t> size(const Json& obj, const char* key, std::uint64_t fallback, std::uint64_t limit,
                             const std::string& where) const {
    const auto it = obj.find(key);
    if (it == obj.end()) return fallback;
    if (!it->is_number_integer() || it->get<long long>() < 0 ||
        static_cast<std::uint64_t>(it->get<long long>()) > limit)
      return bad(fmt::format("{}.{} = {} is not a size in 0..{}", where, key, it->dump(), limit));
    return static_cast<std::uint64_t>(it->get<long long>());
  }
  [[nodiscard]] const Json* array(const Json& obj, const char* key) const {
    const auto it = obj.find(key);
    return it != obj.end() && it->is_array() ? &*it : nullptr;
  }
};

std::uint64_t component_bytes(long long type) {
  switch (type) {
    case 5120:
    case 5121: return 1;
    case 5122:
    case 5123: return 2;
    case 5125:
    case 5126: return 4;
    default: return 0;
  }
}
std::uint64_t type_components(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4" || type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

Result<void> check_gltf_doc(const GltfCheck& g, long long bin_bytes, const std::filesystem::path& base_dir,
                            GltfSamplerModes* modes) {
  const Json& doc = g.doc;
  const SceneReadOptions& o = g.options;
  const auto asset = doc.find("asset");
  if (asset == doc.end() || !asset->is_object() || !asset->contains("version") ||
      !(*asset)["version"].is_string())
    return g.bad("no asset.version: not a glTF file");
  const std::string version = (*asset)["version"].get<std::string>();
  if (version.empty() || version[0] != '2')
    return fail(ErrorCode::kSyntax, std::string(g.name), 0, 0,
                fmt::format("glTF version {} (only glTF 2.0 is read)", version));
  for (const char* key : {"nodes", "accessors", "bufferViews", "buffers", "meshes", "skins", "animations",
                          "scenes", "materials", "textures", "images", "samplers", "cameras"}) {
    const auto it = doc.find(key);
    if (it != doc.end() && !it->is_array()) return g.bad(fmt::format("{} is not an array", key));
    if (g.count(key) > o.max_nodes)
      return fail(
          ErrorCode::kLimit, std::string(g.name), 0, 0,
          fmt::format("{} {} (more than SceneReadOptions::max_nodes = {})", g.count(key), key, o.max_nodes));
  }
  const std::uint64_t max_bytes = o.max_bytes;
  // Buffers: sizes bounded; the GLB's buffer 0 within its BIN chunk; external files regular and
  // large enough (read from the folder of the .gltf only, never from memory input).
  std::vector<std::uint64_t> buffer_len;
  if (const Json* buffers = g.array(doc, "buffers")) {
    for (std::size_t i = 0; i < buffers->size(); ++i) {
      const Json& b = (*buffers)[i];
      const std::string where = fmt::format("buffers[{}]", i);
      if (!b.is_object()) return g.bad(where + " is not an object");
      auto len = g.size(b, "byteLength", 0, max_bytes, where);
      if (!len) return std::unexpected(len.error());
      const auto uri = b.find("uri");
      if (uri == b.end()) {
        if (i != 0 || bin_bytes < 0) return g.bad(where + " has no uri and is not a GLB's BIN chunk");
        if (*len > static_cast<std::uint64_t>(bin_bytes))
          return g.bad(
              fmt::format("{}.byteLength {} exceeds the BIN chunk's {} bytes", where, *len, bin_bytes));
      } else {
        if (!uri->is_string()) return g.bad(where + ".uri is not a string");
        const std::string u = uri->get<std::string>();
        if (u.starts_with("data:")) {
          const std::size_t comma = u.find(',');
          const std::uint64_t payload = comma == std::string::npos ? 0 : (u.size() - comma - 1) / 4 * 3;
          if (*len > payload + 2)
            return g.bad(
                fmt::format("{}.byteLength {} exceeds its data URI's {} bytes", where, *len, payload));
        } else {
          if (base_dir.empty())
            return fail(
                ErrorCode::kIo, std::string(g.name), 0, 0,
                fmt::format("{} is the external file '{}', which input from memory cannot open", where, u));
          const std::filesystem::path p = base_dir / std::filesystem::path(u);
          std::error_code ec;
          if (!std::filesystem::is_regular_file(p, ec))
            return fail(ErrorCode::kIo, std::string(g.name), 0, 0,
                        fmt::format("{}: '{}' is not a regular file", where, p.string()));
          const auto file_len = std::filesystem::file_size(p, ec);
          if (ec || file_len > max_bytes || file_len < *len)
            return fail(ErrorCode::kIo, std::string(g.name), 0, 0,
                        fmt::format("{}: '{}' holds {} bytes, not byteLength {} (at most {})", where,
                                    p.string(), ec ? 0 : file_len, *len, max_bytes));
        }
      }
      buffer_len.push_back(*len);
    }
  }
  std::vector<std::uint64_t> view_len;
  std::vector<std::uint64_t> view_stride;
  if (const Json* views = g.array(doc, "bufferViews")) {
    for (std::size_t i = 0; i < views->size(); ++i) {
      const Json& v = (*views)[i];
      const std::string where = fmt::format("bufferViews[{}]", i);
      if (!v.is_object() || !v.contains("buffer")) return g.bad(where + " has no buffer");
      if (auto r = g.index(v, "buffer", buffer_len.size(), where); !r) return std::unexpected(r.error());
      const std::uint64_t blen = buffer_len[v["buffer"].get<std::size_t>()];
      auto off = g.size(v, "byteOffset", 0, max_bytes, where);
      if (!off) return std::unexpected(off.error());
      auto len = g.size(v, "byteLength", 0, max_bytes, where);
      if (!len) return std::unexpected(len.error());
      auto stride = g.size(v, "byteStride", 0, 252, where);
      if (!stride) return std::unexpected(stride.error());
      if (*off + *len > blen)
        return g.bad(fmt::format("{} spans bytes {}..{} of a buffer of {}", where, *off, *off + *len, blen));
      view_len.push_back(*len);
      view_stride.push_back(*stride);
    }
  }
  const std::size_t accessors = g.count("accessors");
  if (const Json* list = g.array(doc, "accessors")) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const Json& a = (*list)[i];
      const std::string where = fmt::format("accessors[{}]", i);
      if (!a.is_object()) return g.bad(where + " is not an object");
      const auto ct = a.find("componentType");
      const auto ty = a.find("type");
      if (ct == a.end() || !ct->is_number_integer() || component_bytes(ct->get<long long>()) == 0 ||
          ty == a.end() || !ty->is_string() || type_components(ty->get<std::string>()) == 0)
        return g.bad(where + " has no valid componentType and type");
      const std::uint64_t element =
          component_bytes(ct->get<long long>()) * type_components(ty->get<std::string>());
      auto n = g.size(a, "count", 0, max_bytes, where);
      if (!n) return std::unexpected(n.error());
      if (*n == 0) return g.bad(where + ".count is 0");
      if (auto r = g.index(a, "bufferView", view_len.size(), where); !r) return std::unexpected(r.error());
      auto off = g.size(a, "byteOffset", 0, max_bytes, where);
      if (!off) return std::unexpected(off.error());
      if (a.contains("bufferView")) {
        const std::size_t v = a["bufferView"].get<std::size_t>();
        const std::uint64_t stride = view_stride[v] ? view_stride[v] : element;
        const std::uint64_t need = *off + (*n - 1) * stride + element;
        if (need > view_len[v])
          return g.bad(
              fmt::format("{} needs {} bytes of bufferViews[{}], which has {}", where, need, v, view_len[v]));
      } else if (*n * element > max_bytes) {
        return fail(ErrorCode::kLimit, std::string(g.name), 0, 0,
                    fmt::format("{} has {} zero elements, more than {} bytes", where, *n, max_bytes));
      }
      if (const auto sp = a.find("sparse"); sp != a.end()) {
        if (!sp->is_object()) return g.bad(where + ".sparse is not an object");
        auto sc = g.size(*sp, "count", 0, *n, where + ".sparse");
        if (!sc) return std::unexpected(sc.error());
        for (const char* part : {"indices", "values"}) {
          const auto it = sp->find(part);
          if (it == sp->end() || !it->is_object() || !it->contains("bufferView"))
            return g.bad(fmt::format("{}.sparse.{} has no bufferView", where, part));
          if (auto r = g.index(*it, "bufferView", view_len.size(), where + ".sparse." + part); !r)
            return std::unexpected(r.error());
          const std::size_t v = (*it)["bufferView"].get<std::size_t>();
          auto so = g.size(*it, "byteOffset", 0, max_bytes, where);
          if (!so) return std::unexpected(so.error());
          const std::uint64_t each = std::string_view(part) == "values" ? element : 4;
          if (*so + *sc * each > view_len[v])
            return g.bad(fmt::format("{}.sparse.{} runs past bufferViews[{}]", where, part, v));
        }
      }
    }
  }
  // The node graph: indices in range, one parent per node, no cycles, bounded depth.
  const std::size_t nodes = g.count("nodes");
  std::vector<long long> parent(nodes, -1);
  if (const Json* list = g.array(doc, "nodes")) {
    for (std::size_t i = 0; i < nodes; ++i) {
      const Json& n = (*list)[i];
      const std::string where = fmt::format("nodes[{}]", i);
      if (!n.is_object()) return g.bad(where + " is not an object");
      for (const char* key : {"mesh", "skin", "camera"}) {
        const char* table = key == std::string_view("mesh")   ? "meshes"
                            : key == std::string_view("skin") ? "skins"
                                                              : "cameras";
        if (auto r = g.index(n, key, g.count(table), where); !r) return std::unexpected(r.error());
      }
      const Json* children = g.array(n, "children");
      if (n.contains("children") && !children) return g.bad(where + ".children is not an array");
      if (!children) continue;
      for (const Json& c : *children) {
        if (!c.is_number_integer() || c.get<long long>() < 0 ||
            static_cast<std::size_t>(c.get<long long>()) >= nodes)
          return g.bad(
              fmt::format("{}.children holds {}, not a node index below {}", where, c.dump(), nodes));
        const auto child = c.get<std::size_t>();
        if (parent[child] != -1 || child == i)
          return g.bad(fmt::format("nodes[{}] is a child of nodes[{}] and of nodes[{}]", child,
                                   parent[child] == -1 ? i : static_cast<std::size_t>(parent[child]), i));
        parent[child] = static_cast<long long>(i);
      }
    }
  }
  for (std::size_t i = 0; i < nodes; ++i) {
    std::size_t depth = 0;
    for (long long p = parent[i]; p != -1; p = parent[static_cast<std::size_t>(p)]) {
      if (++depth > o.max_depth)
        return depth > nodes ? g.bad(fmt::format("nodes[{}] is its own ancestor (a cycle of children)", i))
                             : fail(ErrorCode::kLimit, std::string(g.name), 0, 0,
                                    fmt::format("nodes[{}] lies deeper than {} (SceneReadOptions::max_depth)",
                                                i, o.max_depth));
    }
  }
  if (const Json* list = g.array(doc, "scenes")) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const Json* roots = (*list)[i].is_object() ? g.array((*list)[i], "nodes") : nullptr;
      if (!roots) continue;
      for (const Json& r : *roots)
        if (!r.is_number_integer() || r.get<long long>() < 0 ||
            static_cast<std::size_t>(r.get<long long>()) >= nodes)
          return g.bad(
              fmt::format("scenes[{}].nodes holds {}, not a node index below {}", i, r.dump(), nodes));
    }
  }
  if (auto r = g.index(doc, "scene", g.count("scenes"), "glTF"); !r) return std::unexpected(r.error());
  if (const Json* list = g.array(doc, "skins")) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const Json& s = (*list)[i];
      const std::string where = fmt::format("skins[{}]", i);
      if (!s.is_object()) return g.bad(where + " is not an object");
      if (auto r = g.index(s, "skeleton", nodes, where); !r) return std::unexpected(r.error());
      if (auto r = g.index(s, "inverseBindMatrices", accessors, where); !r) return std::unexpected(r.error());
      if (const Json* joints = g.array(s, "joints"))
        for (const Json& j : *joints)
          if (!j.is_number_integer() || j.get<long long>() < 0 ||
              static_cast<std::size_t>(j.get<long long>()) >= nodes)
            return g.bad(
                fmt::format("{}.joints holds {}, not a node index below {}", where, j.dump(), nodes));
    }
  }
  if (const Json* list = g.array(doc, "meshes")) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const Json* prims = (*list)[i].is_object() ? g.array((*list)[i], "primitives") : nullptr;
      if (!prims) continue;
      for (std::size_t k = 0; k < prims->size(); ++k) {
        const Json& p = (*prims)[k];
        const std::string where = fmt::format("meshes[{}].primitives[{}]", i, k);
        if (!p.is_object()) return g.bad(where + " is not an object");
        if (auto r = g.index(p, "indices", accessors, where); !r) return std::unexpected(r.error());
        if (auto r = g.index(p, "material", g.count("materials"), where); !r)
          return std::unexpected(r.error());
        std::vector<const Json*> attribute_sets;
        if (const auto at = p.find("attributes"); at != p.end() && at->is_object())
          attribute_sets.push_back(&*at);
        if (const Json* targets = g.array(p, "targets"))
          for (const Json& t : *targets)
            if (t.is_object()) attribute_sets.push_back(&t);
        for (const Json* set : attribute_sets)
          for (const auto& [key, value] : set->items())
            if (!value.is_number_integer() || value.get<long long>() < 0 ||
                static_cast<std::size_t>(value.get<long long>()) >= accessors)
              return g.bad(
                  fmt::format("{} attribute {} = {} is not an accessor index", where, key, value.dump()));
      }
    }
  }
  if (const Json* list = g.array(doc, "animations")) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const Json& a = (*list)[i];
      const std::string where = fmt::format("animations[{}]", i);
      if (!a.is_object()) return g.bad(where + " is not an object");
      const Json* samplers = g.array(a, "samplers");
      const std::size_t sampler_count = samplers ? samplers->size() : 0;
      if (samplers)
        for (std::size_t k = 0; k < samplers->size(); ++k) {
          const Json& s = (*samplers)[k];
          const std::string sw = fmt::format("{}.samplers[{}]", where, k);
          if (!s.is_object() || !s.contains("input") || !s.contains("output"))
            return g.bad(sw + " lacks input or output");
          if (auto r = g.index(s, "input", accessors, sw); !r) return std::unexpected(r.error());
          if (auto r = g.index(s, "output", accessors, sw); !r) return std::unexpected(r.error());
          if (const auto mode = s.find("interpolation"); modes && mode != s.end() && mode->is_string()) {
            modes->cubic.resize(list->size());
            modes->step.resize(list->size());
            if (*mode == "CUBICSPLINE") ++modes->cubic[i];
            if (*mode == "STEP") ++modes->step[i];
          }
        }
      if (const Json* channels = g.array(a, "channels"))
        for (std::size_t k = 0; k < channels->size(); ++k) {
          const Json& c = (*channels)[k];
          const std::string cw = fmt::format("{}.channels[{}]", where, k);
          if (!c.is_object() || !c.contains("sampler")) return g.bad(cw + " has no sampler");
          if (auto r = g.index(c, "sampler", sampler_count, cw); !r) return std::unexpected(r.error());
          const auto target = c.find("target");
          if (target == c.end() || !target->is_object()) return g.bad(cw + " has no target");
          if (auto r = g.index(*target, "node", nodes, cw + ".target"); !r) return std::unexpected(r.error());
        }
    }
  }
  if (const Json* list = g.array(doc, "images")) {
    for (std::size_t i = 0; i < list->size(); ++i)
      if ((*list)[i].is_object())
        if (auto r = g.index((*list)[i], "bufferView", view_len.size(), fmt::format("images[{}]", i)); !r)
          return std::unexpected(r.error());
  }
  if (const Json* list = g.array(doc, "textures")) {
    for (std::size_t i = 0; i < list->size(); ++i)
      if ((*list)[i].is_object()) {
        const std::string where = fmt::format("textures[{}]", i);
        if (auto r = g.index((*list)[i], "source", g.count("images"), where); !r)
          return std::unexpected(r.error());
        if (auto r = g.index((*list)[i], "sampler", g.count("samplers"), where); !r)
          return std::unexpected(r.error());
      }
  }
  return {};
}

}  // namespace

Result<FbxForAssimp> check_fbx_for_assimp(std::span<const char> bytes, std::string_view name,
                                          const SceneReadOptions& options) {
  static constexpr std::string_view kMagic{"Kaydara FBX Binary  \0", 21};
  FbxForAssimp out;
  if (bytes.size() < kMagic.size() || std::string_view(bytes.data(), kMagic.size()) != kMagic) {
    if (auto r = check_fbx_text(bytes, name, options); !r) return std::unexpected(r.error());
    return out;
  }
  if (bytes.size() < 27) return at_offset(ErrorCode::kSyntax, name, bytes.size(), "truncated FBX header");
  const std::uint32_t version = read_le<std::uint32_t>(bytes.data() + 23);
  FbxWalk walk{bytes, name, options, version >= 7500};
  if (auto r = walk.records_in(27, bytes.size(), 0); !r) return std::unexpected(r.error());
  if (auto r = walk.inflate_all(); !r) return std::unexpected(r.error());
  if (auto r = walk.check_curves(); !r) return std::unexpected(r.error());
  if (walk.packed.empty()) return out;
  // The inflated file: each array grows by its inflated minus its stored bytes. Its offsets and
  // array sizes must fit the format's fields (32 bits before version 7500; array sizes always).
  std::uint64_t size = bytes.size();
  out.growth_.reserve(walk.packed.size());
  for (const FbxWalk::Packed& p : walk.packed) {
    if (p.unpacked > UINT32_MAX) return out;
    out.growth_.push_back(static_cast<std::size_t>(size - bytes.size()));
    size += p.unpacked - p.stored;  // unpacked >= stored is not given: unsigned wrap-around adds up
  }
  if (!walk.wide && size > UINT32_MAX) return out;
  out.bytes_ = bytes;
  out.wide_ = walk.wide;
  out.records_ = std::move(walk.record_starts);
  out.arrays_.reserve(walk.packed.size());
  for (const FbxWalk::Packed& p : walk.packed)
    out.arrays_.push_back({p.at, p.stored, p.unpacked, p.inflated});
  out.inflated_ = std::move(walk.inflated);
  out.image_size_ = static_cast<std::size_t>(size);
  return out;
}

Result<void> check_fbx_bytes(std::span<const char> bytes, std::string_view name,
                             const SceneReadOptions& options) {
  auto checked = check_fbx_for_assimp(bytes, name, options);
  if (!checked) return std::unexpected(checked.error());
  return {};
}

std::size_t FbxForAssimp::moved(std::size_t offset) const {
  // The arrays that start before `offset` move it by their growth.
  const auto after = std::lower_bound(arrays_.begin(), arrays_.end(), offset,
                                      [](const Array& a, std::size_t x) { return a.at < x; });
  if (after == arrays_.end()) return offset + (image_size_ - bytes_.size());
  return offset + growth_[static_cast<std::size_t>(after - arrays_.begin())];
}

void FbxForAssimp::write(std::span<char> out, std::size_t from) const {
  // The image is produced from its start; `position` is where the next bytes lie in it, and only
  // those from `from` on are kept.
  std::size_t position = 0;
  const std::size_t until = from + out.size();
  const auto put = [&](const char* source, std::size_t n) {
    if (position + n > from) {
      const std::size_t skip = from > position ? from - position : 0;
      const std::size_t at = position + skip - from;
      std::memcpy(out.data() + at, source + skip, std::min(n - skip, out.size() - at));
    }
    position += n;
    return position < until;
  };
  const auto put_number = [&](std::uint64_t value, std::size_t width) {
    char field[8];
    std::memcpy(field, &value, sizeof value);  // little-endian, as read_le reads
    return put(field, width);
  };
  const std::size_t field = wide_ ? 8 : 4;
  const std::size_t header = wide_ ? 25 : 13;
  std::size_t cursor = 0;  // in the file
  std::size_t record = 0, array = 0;
  while (position < until) {
    const std::size_t next_record = record < records_.size() ? records_[record] : SIZE_MAX;
    const std::size_t next_array = array < arrays_.size() ? arrays_[array].at : SIZE_MAX;
    const std::size_t next = std::min(next_record, next_array);
    if (next == SIZE_MAX) {
      put(bytes_.data() + cursor, bytes_.size() - cursor);
      break;
    }
    if (!put(bytes_.data() + cursor, next - cursor)) break;
    cursor = next;
    if (next == next_record) {
      // End offset, property count, property-list length, as the image has them.
      const char* p = bytes_.data() + next;
      const std::uint64_t end = wide_ ? read_le<std::uint64_t>(p) : read_le<std::uint32_t>(p);
      const std::uint64_t list = wide_ ? read_le<std::uint64_t>(p + 16) : read_le<std::uint32_t>(p + 8);
      const std::size_t body = next + header + static_cast<unsigned char>(p[header - 1]);
      if (!put_number(moved(static_cast<std::size_t>(end)), field) || !put(p + field, field) ||
          !put_number(moved(body + static_cast<std::size_t>(list)) - moved(body), field))
        break;
      cursor = next + 3 * field;
      ++record;
    } else {
      const Array& a = arrays_[array];
      if (!put(bytes_.data() + a.at, 5) || !put_number(0, 4) || !put_number(a.unpacked, 4) ||
          !put(inflated_.data() + a.inflated, a.unpacked))
        break;
      cursor = a.at + 13 + a.stored;
      ++array;
    }
  }
}

Result<void> check_gltf_json(std::string_view json, std::string_view name, const SceneReadOptions& options,
                             long long bin_bytes, const std::filesystem::path& base_dir,
                             GltfSamplerModes* modes) {
  if (auto r = check_json_depth(json, name, std::min<std::size_t>(options.max_depth, 64)); !r) return r;
  Json doc;
  try {
    doc = Json::parse(json);
  } catch (const Json::parse_error& e) {
    return at_offset(ErrorCode::kSyntax, name, e.byte, fmt::format("not JSON ({})", e.what()));
  } catch (const Json::exception& e) {
    // The parser's other refusal is out_of_range 406, a number beyond a double (1e999; found by
    // scene_fuzz): it carries no byte offset.
    return fail(ErrorCode::kSyntax, std::string(name), 0, 0, fmt::format("not JSON ({})", e.what()));
  }
  if (!doc.is_object())
    return fail(ErrorCode::kSyntax, std::string(name), 0, 0, "the glTF JSON is not an object");
  try {
    return check_gltf_doc(GltfCheck{doc, name, options}, bin_bytes, base_dir, modes);
  } catch (const Json::exception& e) {
    return fail(ErrorCode::kSyntax, std::string(name), 0, 0, fmt::format("malformed glTF ({})", e.what()));
  }
}

Result<void> check_glb_bytes(std::span<const char> bytes, std::string_view name,
                             const SceneReadOptions& options, GltfSamplerModes* modes) {
  if (bytes.size() < 20 || std::string_view(bytes.data(), 4) != "glTF")
    return at_offset(ErrorCode::kSyntax, name, 0, "not a GLB file (no 'glTF' magic and 20-byte header)");
  const auto version = read_le<std::uint32_t>(bytes.data() + 4);
  const auto length = read_le<std::uint32_t>(bytes.data() + 8);
  if (version != 2)
    return at_offset(ErrorCode::kSyntax, name, 4, fmt::format("GLB version {} (only 2)", version));
  if (length != bytes.size())
    return at_offset(
        ErrorCode::kSyntax, name, 8,
        fmt::format("GLB header says {} bytes, the file has {} (truncated or padded)", length, bytes.size()));
  const auto json_len = read_le<std::uint32_t>(bytes.data() + 12);
  if (std::string_view(bytes.data() + 16, 4) != std::string_view("JSON", 4))
    return at_offset(ErrorCode::kSyntax, name, 16, "first chunk is not JSON");
  if (json_len > bytes.size() - 20)
    return at_offset(ErrorCode::kSyntax, name, 12, "JSON chunk runs past the file");
  long long bin = -1;
  std::size_t at = 20 + static_cast<std::size_t>(json_len);
  at = (at + 3) & ~std::size_t{3};
  if (at + 8 <= bytes.size()) {
    const auto bin_len = read_le<std::uint32_t>(bytes.data() + at);
    if (std::string_view(bytes.data() + at + 4, 4) == std::string_view("BIN\0", 4)) {
      if (bin_len > bytes.size() - at - 8)
        return at_offset(ErrorCode::kSyntax, name, at, "BIN chunk runs past the file");
      bin = bin_len;
    }
  }
  auto r = check_gltf_json(std::string_view(bytes.data() + 20, json_len), name, options, bin, {}, modes);
  if (!r && r.error().message.starts_with("at byte ")) {
    // Offsets inside the JSON chunk, as offsets in the file.
    Error e = r.error();
    const std::size_t end = e.message.find(':');
    const auto inner = std::stoull(e.message.substr(8, end - 8));
    e.message = fmt::format("at byte {}{}", inner + 20, e.message.substr(end));
    return std::unexpected(std::move(e));
  }
  return r;
}

Result<void> check_xml_bytes(std::span<const char> bytes, std::string_view name,
                             const SceneReadOptions& options) {
  std::size_t depth = 0;
  std::uint32_t line = 1;
  const std::string_view text(bytes.data(), bytes.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (c == '\0') return fail(ErrorCode::kSyntax, std::string(name), line, 1, "NUL byte in an XML file");
    if (c != '<' || i + 1 >= text.size()) continue;
    const char next = text[i + 1];
    if (text.substr(i, 4) == "<!--") {
      const std::size_t end = text.find("-->", i + 4);
      if (end == std::string_view::npos)
        return fail(ErrorCode::kSyntax, std::string(name), line, 1, "unterminated comment");
      line += static_cast<std::uint32_t>(std::count(text.begin() + static_cast<std::ptrdiff_t>(i),
                                                    text.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
      i = end + 2;
      continue;
    }
    if (next == '?' || next == '!') continue;
    if (next == '/') {
      if (depth > 0) --depth;
      continue;
    }
    const std::size_t close = text.find('>', i);
    if (close == std::string_view::npos)
      return fail(ErrorCode::kSyntax, std::string(name), line, 1, "unterminated tag");
    if (text[close - 1] == '/') continue;  // <empty/>
    if (++depth > options.max_depth)
      return fail(
          ErrorCode::kLimit, std::string(name), line, 1,
          fmt::format("elements nest deeper than {} (SceneReadOptions::max_depth)", options.max_depth));
  }
  return {};
}

// ---- DirectX .x counts ----------------------------------------------------------------------

// assimp 5.2.5's text .x parser trusts the counts that open its data objects: a Mesh's vertex
// and face counts size its arrays before one vertex is read (`resize(count)`), and the loops
// over normals, texture coordinates, vertex colours, material indices, skin weights and
// animation keys run as many times as the count says. Its ReadInt reads digits into an unsigned
// 32-bit number (wrapping) after an optional '-', so "-1" is 4 294 967 295. Each count is
// replayed here as assimp reads it and bounded by the bytes after it: every element takes at
// least two bytes per number in it (a digit and a separator), so an honest count fits, and what
// assimp allocates stays within a small multiple of the file's size. Animation keys are also
// bounded by SceneReadOptions::max_frames, and the Frame objects (nodes) by max_nodes.
struct XCounts {
  std::string_view text;
  std::string_view name;
  const SceneReadOptions& options;

  [[nodiscard]] std::uint32_t line_of(std::size_t at) const {
    return static_cast<std::uint32_t>(
        1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  }
  // Past white space, separators and comments (`//` and `#` to the end of the line).
  std::size_t skip(std::size_t at) const {
    while (at < text.size()) {
      const char c = text[at];
      if (std::isspace(static_cast<unsigned char>(c)) || c == ',' || c == ';') {
        ++at;
      } else if (c == '#' || (c == '/' && at + 1 < text.size() && text[at + 1] == '/')) {
        while (at < text.size() && text[at] != '\n') ++at;
      } else {
        break;
      }
    }
    return at;
  }
  // The integer at `at` as assimp's ReadInt makes it; nullopt when there is no number there
  // (assimp then fails itself). `at` moves past it.
  std::optional<std::uint32_t> read_int(std::size_t& at) const {
    at = skip(at);
    bool negative = false;
    if (at < text.size() && text[at] == '-') {
      negative = true;
      ++at;
    }
    if (at >= text.size() || !std::isdigit(static_cast<unsigned char>(text[at]))) return std::nullopt;
    std::uint32_t number = 0;
    while (at < text.size() && std::isdigit(static_cast<unsigned char>(text[at])))
      number = number * 10U + static_cast<std::uint32_t>(text[at++] - '0');
    return negative ? std::uint32_t{0} - number : number;
  }
  // Past `count` numbers of any form (floats as well); false when the text runs out first.
  bool skip_numbers(std::size_t& at, std::uint64_t count) const {
    for (std::uint64_t i = 0; i < count; ++i) {
      at = skip(at);
      const std::size_t start = at;
      while (at < text.size() && (std::isdigit(static_cast<unsigned char>(text[at])) || text[at] == '-' ||
                                  text[at] == '+' || text[at] == '.' || text[at] == 'e' || text[at] == 'E'))
        ++at;
      if (at == start) return false;
    }
    return true;
  }
  // A count of `what` read at `at`, each element holding `numbers` numbers; nullopt when it is
  // not a number (assimp refuses it), an error when the bytes after it cannot hold it.
  // `face`: the face whose index count it is (what = "indices"), or none.
  Result<std::optional<std::uint32_t>> count(std::size_t& at, std::string_view object, std::string_view what,
                                             std::uint64_t numbers,
                                             std::optional<std::uint32_t> face = std::nullopt) const {
    const std::size_t start = skip(at);
    const auto n = read_int(at);
    if (!n) return std::optional<std::uint32_t>{};
    const std::uint64_t room = (text.size() - at) / (2 * numbers);
    if (*n > room)
      return fail(
          ErrorCode::kLimit, std::string(name), line_of(start), 1,
          fmt::format("{} declares {} {}{}, but the {} bytes after it hold at most {}", object, *n, what,
                      face ? fmt::format(" in face {}", *face) : std::string(), text.size() - at, room));
    return n;
  }

  // The counts of the data object whose body starts after the '{' at `at`.
  Result<void> object(std::string_view type, std::size_t at) const {
    const auto bad = [](const Result<std::optional<std::uint32_t>>& r) { return !r.has_value(); };
    if (type == "Mesh" || type == "MeshNormals") {
      const bool mesh = type == "Mesh";
      auto vertices = count(at, type, mesh ? "vertices" : "normals", 3);
      if (bad(vertices)) return std::unexpected(vertices.error());
      if (!*vertices || !skip_numbers(at, std::uint64_t{**vertices} * 3)) return {};
      auto faces = count(at, type, "faces", 4);  // a face: its index count and at least 3 indices
      if (bad(faces)) return std::unexpected(faces.error());
      for (std::uint32_t f = 0; *faces && f < **faces; ++f) {
        auto indices = count(at, type, "indices", 1, f);
        if (bad(indices)) return std::unexpected(indices.error());
        if (!*indices || !skip_numbers(at, **indices)) return {};
      }
      return {};
    }
    if (type == "MeshTextureCoords") {
      auto r = count(at, type, "texture coordinates", 2);
      return bad(r) ? Result<void>(std::unexpected(r.error())) : Result<void>{};
    }
    if (type == "MeshVertexColors") {
      auto r = count(at, type, "vertex colours", 5);
      return bad(r) ? Result<void>(std::unexpected(r.error())) : Result<void>{};
    }
    if (type == "MeshMaterialList") {
      auto materials = count(at, type, "materials", 1);
      if (bad(materials)) return std::unexpected(materials.error());
      if (!*materials) return {};
      auto indices = count(at, type, "face material indices", 1);
      return bad(indices) ? Result<void>(std::unexpected(indices.error())) : Result<void>{};
    }
    if (type == "SkinWeights") {
      // The bone's name comes first, in quotes.
      at = skip(at);
      if (at >= text.size() || text[at] != '"') return {};
      const std::size_t close = text.find('"', at + 1);
      if (close == std::string_view::npos) return {};
      at = close + 1;
      auto r = count(at, type, "weights", 2);
      return bad(r) ? Result<void>(std::unexpected(r.error())) : Result<void>{};
    }
    if (type == "AnimationKey") {
      if (!read_int(at)) return {};  // the key type
      const std::size_t start = skip(at);
      auto keys = count(at, type, "keys", 5);  // time, value count, at least 3 values
      if (bad(keys)) return std::unexpected(keys.error());
      if (*keys && **keys > options.max_frames)
        return fail(ErrorCode::kLimit, std::string(name), line_of(start), 1,
                    fmt::format("AnimationKey declares {} keys, more than {} (SceneReadOptions::max_frames)",
                                **keys, options.max_frames));
      return {};
    }
    return {};
  }

  Result<void> walk() const {
    std::size_t frames = 0;
    for (std::size_t at = 16; at < text.size();) {
      const char c = text[at];
      if (c == '#' || (c == '/' && at + 1 < text.size() && text[at + 1] == '/')) {
        while (at < text.size() && text[at] != '\n') ++at;
        continue;
      }
      if (c == '"') {  // a string (a texture file, a bone's name): nothing in it is a token
        const std::size_t close = text.find('"', at + 1);
        at = close == std::string_view::npos ? text.size() : close + 1;
        continue;
      }
      if (!(std::isalpha(static_cast<unsigned char>(c)) || c == '_')) {
        ++at;
        continue;
      }
      const std::size_t start = at;
      while (at < text.size() && (std::isalnum(static_cast<unsigned char>(text[at])) || text[at] == '_' ||
                                  text[at] == '-' || text[at] == '.'))
        ++at;
      const std::string_view type = text.substr(start, at - start);
      // A data object: its type, an optional name, then '{'.
      std::size_t brace = skip(at);
      if (brace < text.size() && text[brace] != '{') {
        std::size_t after_name = brace;
        while (after_name < text.size() && !std::isspace(static_cast<unsigned char>(text[after_name])) &&
               text[after_name] != '{' && text[after_name] != '}')
          ++after_name;
        brace = skip(after_name);
      }
      if (brace >= text.size() || text[brace] != '{') continue;
      if (type == "Frame" && ++frames > options.max_nodes)
        return fail(
            ErrorCode::kLimit, std::string(name), line_of(start), 1,
            fmt::format("more than {} Frame objects (SceneReadOptions::max_nodes)", options.max_nodes));
      if (auto r = object(type, brace + 1); !r) return r;
    }
    return {};
  }
};

// assimp 5.2.5's .x parser recurses once per brace level (a Frame in a Frame, a data object in
// one), so the nesting is bounded. Its tokenizer treats `//` and `#` as comments only where a
// token starts and quotes as nothing special: here every `{` opens, and a `}` closes unless a
// `//` or `#` comes before it on its line, so the depth counted is never below assimp's. Binary
// and MSZIP-compressed files are refused: their tokens (and, compressed, their inflated size)
// would need a parser of their own to bound.
Result<void> check_x_bytes(std::span<const char> bytes, std::string_view name,
                           const SceneReadOptions& options) {
  const std::string_view text(bytes.data(), bytes.size());
  if (text.size() < 16 || text.substr(0, 4) != "xof ")
    return fail(ErrorCode::kSyntax, std::string(name), 1, 1,
                "not a DirectX .x file (it does not start with the \"xof \" header)");
  const std::string_view encoding = text.substr(8, 4);
  if (encoding != "txt ")
    return fail(
        ErrorCode::kSyntax, std::string(name), 1, 1,
        fmt::format("DirectX .x encoding \"{}\" is not read: only text .x files (\"txt \"); binary "
                    "(\"bin \") and compressed ones cannot be bounded before assimp parses them",
                    std::all_of(encoding.begin(), encoding.end(), [](char c) { return c >= ' ' && c <= '~'; })
                        ? std::string(encoding)
                        : std::string("(not text)")));
  std::size_t depth = 0;
  std::uint32_t line = 1;
  bool comment = false;
  for (std::size_t i = 16; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
    } else if (c == '#' || (c == '/' && i + 1 < text.size() && text[i + 1] == '/')) {
      comment = true;
    } else if (c == '{') {
      if (++depth > options.max_depth)
        return fail(
            ErrorCode::kLimit, std::string(name), line, 1,
            fmt::format("braces nest deeper than {} (SceneReadOptions::max_depth)", options.max_depth));
    } else if (c == '}' && !comment && depth > 0) {
      --depth;
    }
  }
  return XCounts{text, name, options}.walk();
}

}  // namespace keypose::detail
