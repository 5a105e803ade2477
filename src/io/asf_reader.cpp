// ASF (Acclaim skeleton) reader. The format is line oriented: `:section` keywords, then
// key/value lines; :bonedata holds `begin ... end` blocks, :hierarchy lists "parent child...".
// The hierarchy is resolved after the whole file is read (a file may list it before the bones),
// with explicit stacks, so hostile nesting cannot overflow the call stack.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <new>
#include <numbers>
#include <unordered_map>

#include "asf_text.h"
#include "keypose/asf_amc.h"
#include "keypose/io.h"

namespace keypose {

using asf_detail::iequals;
using asf_detail::quote;
using asf_detail::Word;

std::optional<std::size_t> AsfSkeleton::find(std::string_view bone_name) const noexcept {
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == bone_name) return i;
  }
  return std::nullopt;
}

std::size_t AsfSkeleton::amc_width() const noexcept {
  std::size_t n = root_order.size();
  for (const AsfBone& b : bones) n += b.dofs.size();
  return n;
}

namespace {

enum class Section : std::uint8_t { kNone, kUnits, kDocumentation, kRoot, kBonedata, kHierarchy, kOther };

// "XYZ" (any case, any permutation) -> axis indices.
std::optional<AxisOrder> parse_axis_order(std::string_view w) {
  if (w.size() != 3) return std::nullopt;
  AxisOrder order{};
  std::array<bool, 3> seen{};
  for (std::size_t i = 0; i < 3; ++i) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(w[i])));
    if (c < 'X' || c > 'Z') return std::nullopt;
    const int axis = c - 'X';
    if (seen[static_cast<std::size_t>(axis)]) return std::nullopt;
    seen[static_cast<std::size_t>(axis)] = true;
    order[i] = axis;
  }
  return order;
}

struct HierarchyLine {
  std::vector<Word> words;  // parent, then children
  std::uint32_t line = 0;
};

class AsfParser {
 public:
  AsfParser(std::string_view text, std::string_view file, const AsfReadOptions& options)
      : lines_(text), file_(file), options_(options) {}

  Result<AsfSkeleton> parse() {
    bool any_word = false;
    while (lines_.next()) {
      const auto& w = lines_.words();
      if (w.empty()) continue;
      any_word = true;
      if (w[0].text.size() > 1 && w[0].text[0] == ':') {
        if (auto r = open_section(w); !r) return std::unexpected(r.error());
        continue;
      }
      if (auto r = section_line(w); !r) return std::unexpected(r.error());
    }
    if (!any_word) return error(ErrorCode::kEmpty, 1, 1, "empty file (no ASF keywords)");
    if (auto r = close_section(); !r) return std::unexpected(r.error());
    if (!seen_bonedata_) {
      return error(ErrorCode::kSyntax, lines_.line(), lines_.end_column(),
                   "no :bonedata section (an ASF skeleton needs its bones)");
    }
    if (auto r = resolve_hierarchy(); !r) return std::unexpected(r.error());
    if (!skel_.angles_in_degrees) convert_angles_to_degrees();
    return std::move(skel_);
  }

 private:
  std::unexpected<Error> error(ErrorCode code, std::uint32_t line, std::uint32_t col,
                               std::string message) const {
    return fail(code, std::string(file_), line, col, std::move(message));
  }
  std::unexpected<Error> error(ErrorCode code, const Word& at, std::string message) const {
    return error(code, lines_.line(), at.column, std::move(message));
  }
  void warn(const Word& at, std::string message) {
    skel_.warnings.push_back(
        Error{ErrorCode::kSyntax, std::string(file_), lines_.line(), at.column, std::move(message)});
  }
  Result<double> number(const Word& w, std::string_view what, bool allow_infinite = false) const {
    return asf_detail::parse_double(w, file_, lines_.line(), what, allow_infinite);
  }
  // Exactly n numbers after the key word w[0].
  Result<std::vector<double>> numbers_after_key(const std::vector<Word>& w, std::size_t n,
                                                std::string_view what) const {
    if (w.size() < n + 1) {
      return error(
          ErrorCode::kSyntax, lines_.line(), lines_.end_column(),
          fmt::format("{} needs {} number{}, got {}", w[0].text, n, n == 1 ? "" : "s", w.size() - 1));
    }
    std::vector<double> out;
    for (std::size_t i = 1; i <= n; ++i) {
      auto v = number(w[i], what);
      if (!v) return std::unexpected(v.error());
      out.push_back(*v);
    }
    return out;
  }

  Result<void> open_section(const std::vector<Word>& w) {
    if (auto r = close_section(); !r) return r;
    const std::string_view key = w[0].text;
    if (iequals(key, ":version")) {
      section_ = Section::kOther;
    } else if (iequals(key, ":name")) {
      if (w.size() > 1 && w.back().column - w[1].column + w.back().text.size() > options_.max_name_bytes) {
        return error(ErrorCode::kLimit, w[1],
                     fmt::format(":name is longer than the limit of {} bytes: {}", options_.max_name_bytes,
                                 quote(w[1].text)));
      }
      if (w.size() > 1) {
        skel_.name = std::string(w[1].text);
        for (std::size_t i = 2; i < w.size(); ++i) {
          skel_.name += ' ';
          skel_.name.append(w[i].text);
        }
      }
      section_ = Section::kOther;
    } else if (iequals(key, ":units")) {
      section_ = Section::kUnits;
    } else if (iequals(key, ":documentation")) {
      section_ = Section::kDocumentation;
    } else if (iequals(key, ":root")) {
      section_ = Section::kRoot;
    } else if (iequals(key, ":bonedata")) {
      if (seen_bonedata_) return error(ErrorCode::kSyntax, w[0], "second :bonedata section");
      seen_bonedata_ = true;
      section_ = Section::kBonedata;
    } else if (iequals(key, ":hierarchy")) {
      if (seen_hierarchy_) return error(ErrorCode::kSyntax, w[0], "second :hierarchy section");
      seen_hierarchy_ = true;
      hierarchy_line_ = lines_.line();
      section_ = Section::kHierarchy;
    } else {
      // :skin and vendor sections carry nothing keypose uses.
      warn(w[0], fmt::format("unknown section {} ignored", quote(key)));
      section_ = Section::kOther;
    }
    if (section_ != Section::kOther && section_ != Section::kBonedata && section_ != Section::kHierarchy &&
        w.size() > 1 && section_ != Section::kDocumentation) {
      return error(ErrorCode::kSyntax, w[1], fmt::format("unexpected {} after {}", quote(w[1].text), key));
    }
    return {};
  }

  // Checks that a section ends where it may: no bone or hierarchy block left open.
  Result<void> close_section() {
    if (in_bone_) {
      return error(ErrorCode::kUnbalanced, bone_.line, bone_begin_column_,
                   fmt::format("bone begun here has no end{}",
                               bone_.name.empty() ? "" : fmt::format(" (\"{}\")", bone_.name)));
    }
    if (section_ == Section::kHierarchy && hierarchy_state_ == 1) {
      return error(ErrorCode::kUnbalanced, hierarchy_begin_line_, hierarchy_begin_column_,
                   ":hierarchy begin has no end");
    }
    return {};
  }

  Result<void> section_line(const std::vector<Word>& w) {
    switch (section_) {
      case Section::kNone:
        return error(ErrorCode::kSyntax, w[0],
                     fmt::format("expected a :section keyword (ASF), got {}", quote(w[0].text)));
      case Section::kDocumentation:
      case Section::kOther: return {};
      case Section::kUnits: return units_line(w);
      case Section::kRoot: return root_line(w);
      case Section::kBonedata: return bone_line(w);
      case Section::kHierarchy: return hierarchy_line(w);
    }
    return {};
  }

  Result<void> units_line(const std::vector<Word>& w) {
    const std::string_view key = w[0].text;
    if (iequals(key, "mass") || iequals(key, "length")) {
      auto v = numbers_after_key(w, 1, fmt::format("the {} unit", key));
      if (!v) return std::unexpected(v.error());
      if (!((*v)[0] > 0.0)) {
        return error(ErrorCode::kBadNumber, w[1], fmt::format("{} unit must be positive", key));
      }
      (iequals(key, "mass") ? skel_.mass_unit : skel_.length_unit) = (*v)[0];
      return {};
    }
    if (iequals(key, "angle")) {
      if (w.size() < 2) {
        return error(ErrorCode::kSyntax, lines_.line(), lines_.end_column(), "angle needs deg or rad");
      }
      const std::string_view u = w[1].text;
      if (iequals(u, "deg") || iequals(u, "degree") || iequals(u, "degrees")) {
        skel_.angles_in_degrees = true;
      } else if (iequals(u, "rad") || iequals(u, "radian") || iequals(u, "radians")) {
        skel_.angles_in_degrees = false;
      } else {
        return error(ErrorCode::kSyntax, w[1],
                     fmt::format("angle unit must be deg or rad, got {}", quote(u)));
      }
      return {};
    }
    warn(w[0], fmt::format("unknown unit {} ignored", quote(key)));
    return {};
  }

  Result<void> root_line(const std::vector<Word>& w) {
    const std::string_view key = w[0].text;
    if (iequals(key, "order")) {
      skel_.root_order.clear();
      std::array<bool, 6> seen{};
      for (std::size_t i = 1; i < w.size(); ++i) {
        static constexpr std::array<std::string_view, 6> kNames = {"TX", "TY", "TZ", "RX", "RY", "RZ"};
        const auto it = std::find_if(kNames.begin(), kNames.end(),
                                     [&](std::string_view n) { return iequals(n, w[i].text); });
        if (it == kNames.end()) {
          return error(ErrorCode::kUnknownChannel, w[i],
                       fmt::format("unknown root channel {} (expected TX TY TZ RX RY RZ)", quote(w[i].text)));
        }
        const auto k = static_cast<std::size_t>(it - kNames.begin());
        if (seen[k])
          return error(ErrorCode::kSyntax, w[i], fmt::format("root channel {} appears twice", w[i].text));
        seen[k] = true;
        skel_.root_order.push_back(static_cast<int>(k));
      }
      return {};
    }
    if (iequals(key, "axis")) {
      if (w.size() != 2) {
        return error(ErrorCode::kSyntax, w[0], "root axis needs one order such as XYZ");
      }
      auto order = parse_axis_order(w[1].text);
      if (!order) return error(ErrorCode::kSyntax, w[1], fmt::format("bad axis order {}", quote(w[1].text)));
      skel_.root_axis_order = *order;
      return {};
    }
    if (iequals(key, "position") || iequals(key, "orientation")) {
      auto v = numbers_after_key(w, 3, fmt::format("a root {} value", key));
      if (!v) return std::unexpected(v.error());
      if (w.size() > 4)
        return error(ErrorCode::kSyntax, w[4], fmt::format("unexpected {}", quote(w[4].text)));
      if (iequals(key, "position")) {
        skel_.root_position = Vec3{(*v)[0], (*v)[1], (*v)[2]};
      } else {
        skel_.root_orientation_deg = {(*v)[0], (*v)[1], (*v)[2]};
      }
      return {};
    }
    warn(w[0], fmt::format("unknown :root key {} ignored", quote(key)));
    return {};
  }

  // ---- :bonedata ----

  Result<void> bone_line(const std::vector<Word>& w) {
    const std::string_view key = w[0].text;
    if (!in_bone_) {
      if (iequals(key, "begin")) {
        if (skel_.bones.size() >= options_.max_bones) {
          return error(ErrorCode::kLimit, w[0],
                       fmt::format("more bones than the limit of {}", options_.max_bones));
        }
        in_bone_ = true;
        bone_ = AsfBone{};
        bone_.line = lines_.line();
        bone_begin_column_ = w[0].column;
        has_direction_ = has_length_ = has_dof_ = has_axis_ = false;
        limits_pending_ = 0;
        if (w.size() > 1)
          return error(ErrorCode::kSyntax, w[1], fmt::format("unexpected {} after begin", quote(w[1].text)));
        return {};
      }
      if (iequals(key, "end")) return error(ErrorCode::kUnbalanced, w[0], "end without begin");
      return error(ErrorCode::kSyntax, w[0], fmt::format("expected begin in :bonedata, got {}", quote(key)));
    }
    if (key == "(") {
      if (limits_pending_ == 0) {
        return error(ErrorCode::kSyntax, w[0],
                     has_dof_ ? "more limits than dof" : "limits without a dof line before them");
      }
      return limit_pairs(w, 0);
    }
    if (limits_pending_ > 0 && !iequals(key, "end")) {
      // Limits may span lines, but another key before all of them arrived means some are missing.
      return error(ErrorCode::kSyntax, w[0],
                   fmt::format("bone \"{}\": {} dof but {} limits", bone_.name, bone_.dofs.size(),
                               bone_.limits.size()));
    }
    if (iequals(key, "begin")) {
      return error(ErrorCode::kUnbalanced, w[0],
                   fmt::format("begin inside the bone begun on line {} (missing end?)", bone_.line));
    }
    if (iequals(key, "end")) return end_bone(w);
    if (iequals(key, "id") || iequals(key, "bodymass") || iequals(key, "cofmass")) return {};
    if (iequals(key, "name")) {
      if (w.size() != 2) return error(ErrorCode::kSyntax, w[0], "name needs exactly one word");
      if (!bone_.name.empty()) return error(ErrorCode::kSyntax, w[0], "second name in one bone");
      if (iequals(w[1].text, "root")) return error(ErrorCode::kSyntax, w[1], "a bone cannot be named root");
      if (w[1].text.size() > options_.max_name_bytes) {
        return error(ErrorCode::kLimit, w[1],
                     fmt::format("bone name of {} bytes is longer than the limit of {} bytes: {}",
                                 w[1].text.size(), options_.max_name_bytes, quote(w[1].text)));
      }
      // A NUL cannot stand in a name: C strings, glTF nodes and most programs cut the name there.
      if (w[1].text.find('\0') != std::string_view::npos)
        return error(
            ErrorCode::kSyntax, w[1],
            fmt::format("bone name {} holds a NUL byte, which a name cannot hold", quote(w[1].text)));
      bone_.name = std::string(w[1].text);
      name_column_ = w[1].column;
      name_line_ = lines_.line();
      return {};
    }
    if (iequals(key, "direction")) {
      auto v = numbers_after_key(w, 3, "a direction value");
      if (!v) return std::unexpected(v.error());
      if (w.size() > 4)
        return error(ErrorCode::kSyntax, w[4], fmt::format("unexpected {}", quote(w[4].text)));
      bone_.direction = Vec3{(*v)[0], (*v)[1], (*v)[2]};
      has_direction_ = true;
      return {};
    }
    if (iequals(key, "length")) {
      auto v = numbers_after_key(w, 1, "the bone length");
      if (!v) return std::unexpected(v.error());
      if (w.size() > 2)
        return error(ErrorCode::kSyntax, w[2], fmt::format("unexpected {}", quote(w[2].text)));
      if ((*v)[0] < 0.0) return error(ErrorCode::kBadNumber, w[1], "bone length is negative");
      bone_.length = (*v)[0];
      has_length_ = true;
      return {};
    }
    if (iequals(key, "axis")) {
      auto v = numbers_after_key(w, 3, "an axis angle");
      if (!v) return std::unexpected(v.error());
      if (w.size() != 5) {
        return error(ErrorCode::kSyntax, w.size() > 5 ? w[5].column : lines_.end_column(),
                     "axis needs three angles and an order such as XYZ");
      }
      auto order = parse_axis_order(w[4].text);
      if (!order) return error(ErrorCode::kSyntax, w[4], fmt::format("bad axis order {}", quote(w[4].text)));
      if (has_axis_) return error(ErrorCode::kSyntax, w[0], "second axis in one bone");
      bone_.axis_deg = {(*v)[0], (*v)[1], (*v)[2]};
      bone_.axis_order = *order;
      has_axis_ = true;
      return {};
    }
    if (iequals(key, "dof")) return dof_line(w);
    if (iequals(key, "limits")) {
      if (!has_dof_ || bone_.dofs.empty()) {
        return error(ErrorCode::kSyntax, w[0], "limits without a dof line before them");
      }
      if (!bone_.limits.empty()) return error(ErrorCode::kSyntax, w[0], "second limits in one bone");
      limits_pending_ = bone_.dofs.size();
      return limit_pairs(w, 1);
    }
    warn(w[0], fmt::format("unknown bone key {} ignored", quote(key)));
    return {};
  }

  std::unexpected<Error> error(ErrorCode code, std::uint32_t column, std::string message) const {
    return error(code, lines_.line(), column, std::move(message));
  }

  Result<void> dof_line(const std::vector<Word>& w) {
    if (has_dof_) return error(ErrorCode::kSyntax, w[0], "second dof in one bone");
    has_dof_ = true;
    std::array<bool, 3> seen{};
    for (std::size_t i = 1; i < w.size(); ++i) {
      const std::string_view d = w[i].text;
      int axis = -1;
      if (iequals(d, "rx")) axis = 0;
      if (iequals(d, "ry")) axis = 1;
      if (iequals(d, "rz")) axis = 2;
      if (axis < 0) {
        if (iequals(d, "tx") || iequals(d, "ty") || iequals(d, "tz") || iequals(d, "l")) {
          return error(
              ErrorCode::kUnknownChannel, w[i],
              fmt::format("dof {} (bone translation or stretch) is not supported; keypose reads rx, ry, rz",
                          d));
        }
        return error(ErrorCode::kUnknownChannel, w[i],
                     fmt::format("unknown dof {} (expected rx, ry or rz)", quote(d)));
      }
      if (seen[static_cast<std::size_t>(axis)]) {
        return error(ErrorCode::kSyntax, w[i], fmt::format("dof {} appears twice", d));
      }
      seen[static_cast<std::size_t>(axis)] = true;
      bone_.dofs.push_back(axis);
    }
    return {};
  }

  // Reads "( lo hi )" groups from w[first..]; they may continue on the next lines.
  Result<void> limit_pairs(const std::vector<Word>& w, std::size_t first) {
    std::size_t i = first;
    if (i == w.size()) return {};  // "limits" alone, pairs on the next lines
    while (i < w.size()) {
      if (limits_pending_ == 0) return error(ErrorCode::kSyntax, w[i], "more limits than dof");
      if (w[i].text != "(") {
        return error(ErrorCode::kSyntax, w[i],
                     fmt::format("expected '(' of a limit, got {}", quote(w[i].text)));
      }
      if (i + 3 >= w.size() || w[i + 3].text != ")") {
        return error(ErrorCode::kSyntax, i + 3 < w.size() ? w[i + 3].column : lines_.end_column(),
                     "a limit is written (lower upper)");
      }
      auto lo = number(w[i + 1], "a lower limit", true);
      if (!lo) return std::unexpected(lo.error());
      auto hi = number(w[i + 2], "an upper limit", true);
      if (!hi) return std::unexpected(hi.error());
      bone_.limits.push_back({*lo, *hi});
      --limits_pending_;
      i += 4;
    }
    return {};
  }

  Result<void> end_bone(const std::vector<Word>& w) {
    if (limits_pending_ > 0) {
      return error(ErrorCode::kSyntax, w[0],
                   fmt::format("bone \"{}\": {} dof but {} limits", bone_.name, bone_.dofs.size(),
                               bone_.limits.size()));
    }
    if (bone_.name.empty())
      return error(ErrorCode::kSyntax, bone_.line, bone_begin_column_, "bone without a name");
    if (!has_direction_) {
      return error(ErrorCode::kSyntax, w[0], fmt::format("bone \"{}\" has no direction", bone_.name));
    }
    if (!has_length_)
      return error(ErrorCode::kSyntax, w[0], fmt::format("bone \"{}\" has no length", bone_.name));
    // The Acclaim format gives every bone its axis; without it the dof rotations would silently be
    // taken about the world axes, a different motion.
    if (!has_axis_) {
      return error(ErrorCode::kSyntax, w[0],
                   fmt::format("bone \"{}\" has no axis (the ASF format requires one per bone)", bone_.name));
    }
    if (auto it = names_.find(bone_.name); it != names_.end()) {
      return error(ErrorCode::kSyntax, name_line_, name_column_,
                   fmt::format("bone \"{}\" is defined twice (first on line {})", bone_.name,
                               skel_.bones[it->second].line));
    }
    // The direction is a unit vector by definition; files print it to ~6 digits, so normalize.
    const Vec3 d = bone_.direction;
    const double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    if (n > 0.0 && std::isfinite(n)) bone_.direction = Vec3{d.x / n, d.y / n, d.z / n};
    names_.emplace(bone_.name, skel_.bones.size());
    skel_.bones.push_back(std::move(bone_));
    in_bone_ = false;
    return {};
  }

  // ---- :hierarchy ----

  Result<void> hierarchy_line(const std::vector<Word>& w) {
    if (hierarchy_state_ == 0) {
      if (!iequals(w[0].text, "begin")) {
        return error(ErrorCode::kSyntax, w[0],
                     fmt::format("expected begin in :hierarchy, got {}", quote(w[0].text)));
      }
      hierarchy_state_ = 1;
      hierarchy_begin_line_ = lines_.line();
      hierarchy_begin_column_ = w[0].column;
      return {};
    }
    if (hierarchy_state_ == 2) {
      return error(ErrorCode::kSyntax, w[0],
                   fmt::format("unexpected {} after the :hierarchy end", quote(w[0].text)));
    }
    if (iequals(w[0].text, "end")) {
      hierarchy_state_ = 2;
      return {};
    }
    if (iequals(w[0].text, "begin")) return error(ErrorCode::kUnbalanced, w[0], "second begin in :hierarchy");
    if (w.size() < 2) {
      return error(ErrorCode::kSyntax, lines_.line(), lines_.end_column(),
                   fmt::format("hierarchy line names {} but no child", quote(w[0].text)));
    }
    hierarchy_.push_back(HierarchyLine{w, lines_.line()});
    return {};
  }

  // Sets every bone's parent from the hierarchy lines, rejects unknown names, second parents and
  // cycles, and reorders the bones depth-first from the root.
  Result<void> resolve_hierarchy() {
    const std::size_t n = skel_.bones.size();
    if (n == 0) return {};
    if (!seen_hierarchy_) {
      return error(ErrorCode::kSyntax, lines_.line(), lines_.end_column(),
                   "no :hierarchy section (bones are not connected to the root)");
    }
    if (hierarchy_state_ != 2) {
      return error(ErrorCode::kUnbalanced, hierarchy_line_, 1, ":hierarchy has no begin ... end block");
    }
    constexpr int kRoot = -1;
    constexpr int kUnset = -2;
    std::vector<int> parent(n, kUnset);
    struct Where {
      std::uint32_t line = 0;
      std::uint32_t column = 0;
    };
    std::vector<Where> where(n);
    // children in hierarchy order; index n stands for the root
    std::vector<std::vector<std::size_t>> children(n + 1);
    auto lookup = [&](const Word& w, std::uint32_t line) -> Result<int> {
      if (iequals(w.text, "root")) return kRoot;
      // No bone has a longer name: no need to copy a huge word for the lookup.
      auto it = w.text.size() > options_.max_name_bytes ? names_.end() : names_.find(std::string(w.text));
      if (it == names_.end()) {
        return error(ErrorCode::kSyntax, line, w.column,
                     fmt::format("unknown bone {} in :hierarchy", quote(w.text)));
      }
      return static_cast<int>(it->second);
    };
    for (const HierarchyLine& h : hierarchy_) {
      auto p = lookup(h.words[0], h.line);
      if (!p) return std::unexpected(p.error());
      for (std::size_t i = 1; i < h.words.size(); ++i) {
        auto c = lookup(h.words[i], h.line);
        if (!c) return std::unexpected(c.error());
        if (*c == kRoot)
          return error(ErrorCode::kSyntax, h.line, h.words[i].column, "root cannot be a child");
        const auto ci = static_cast<std::size_t>(*c);
        if (*c == *p) {
          return error(
              ErrorCode::kSyntax, h.line, h.words[i].column,
              fmt::format("cycle in :hierarchy: bone \"{}\" is its own parent", skel_.bones[ci].name));
        }
        if (parent[ci] != kUnset) {
          return error(ErrorCode::kSyntax, h.line, h.words[i].column,
                       fmt::format("bone \"{}\" already has a parent (line {})", skel_.bones[ci].name,
                                   where[ci].line));
        }
        parent[ci] = *p;
        where[ci] = Where{h.line, h.words[i].column};
        children[*p == kRoot ? n : static_cast<std::size_t>(*p)].push_back(ci);
      }
    }
    // Depth-first from the root; whatever is not reached hangs in a cycle or nowhere.
    std::vector<std::size_t> order;
    order.reserve(n);
    std::vector<std::size_t> stack(children[n].rbegin(), children[n].rend());
    while (!stack.empty()) {
      const std::size_t b = stack.back();
      stack.pop_back();
      order.push_back(b);
      for (auto it = children[b].rbegin(); it != children[b].rend(); ++it) stack.push_back(*it);
    }
    if (order.size() != n) {
      std::vector<bool> reached(n, false);
      for (std::size_t b : order) reached[b] = true;
      for (std::size_t b = 0; b < n; ++b) {
        if (!reached[b] && parent[b] == kUnset) {
          return error(ErrorCode::kSyntax, skel_.bones[b].line, 1,
                       fmt::format("bone \"{}\" is not in :hierarchy", skel_.bones[b].name));
        }
      }
      // Every unreached bone now has a parent, so walking up from one must run into a cycle.
      std::size_t c = 0;
      while (reached[c]) ++c;
      std::vector<bool> on_path(n, false);
      while (!on_path[c]) {
        on_path[c] = true;
        c = static_cast<std::size_t>(parent[c]);
      }
      // c is on the cycle; list it parent -> child, starting and ending at c.
      std::vector<std::size_t> cycle{c};
      for (std::size_t k = static_cast<std::size_t>(parent[c]); k != c && cycle.size() <= n;
           k = static_cast<std::size_t>(parent[k])) {
        cycle.push_back(k);
      }
      std::string path = skel_.bones[c].name;
      for (auto it = cycle.rbegin(); it != cycle.rend(); ++it) {
        path.append(" -> ");
        path.append(skel_.bones[*it].name);
      }
      return error(ErrorCode::kSyntax, where[c].line, where[c].column,
                   fmt::format("cycle in :hierarchy: {} (not connected to root)", path));
    }
    std::vector<std::size_t> new_index(n);
    for (std::size_t i = 0; i < n; ++i) new_index[order[i]] = i;
    std::vector<AsfBone> bones;
    bones.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      AsfBone b = std::move(skel_.bones[order[i]]);
      const int p = parent[order[i]];
      b.parent = p < 0 ? -1 : static_cast<int>(new_index[static_cast<std::size_t>(p)]);
      bones.push_back(std::move(b));
    }
    skel_.bones = std::move(bones);
    return {};
  }

  void convert_angles_to_degrees() {
    constexpr double k = 180.0 / std::numbers::pi;
    for (double& a : skel_.root_orientation_deg) a *= k;
    for (AsfBone& b : skel_.bones) {
      for (double& a : b.axis_deg) a *= k;
      for (auto& l : b.limits) {
        l[0] *= k;
        l[1] *= k;
      }
    }
  }

  asf_detail::LineSplitter lines_;
  std::string_view file_;
  AsfReadOptions options_;
  AsfSkeleton skel_;
  Section section_ = Section::kNone;
  bool seen_bonedata_ = false;
  bool seen_hierarchy_ = false;
  std::uint32_t hierarchy_line_ = 0;

  // The bone being read.
  bool in_bone_ = false;
  AsfBone bone_;
  std::uint32_t bone_begin_column_ = 1;
  std::uint32_t name_line_ = 0;
  std::uint32_t name_column_ = 0;
  bool has_direction_ = false;
  bool has_length_ = false;
  bool has_dof_ = false;
  bool has_axis_ = false;
  std::size_t limits_pending_ = 0;
  std::unordered_map<std::string, std::size_t> names_;

  // :hierarchy: 0 before begin, 1 inside, 2 after end.
  int hierarchy_state_ = 0;
  std::uint32_t hierarchy_begin_line_ = 0;
  std::uint32_t hierarchy_begin_column_ = 0;
  std::vector<HierarchyLine> hierarchy_;
};

}  // namespace

Result<AsfSkeleton> parse_asf(std::string_view text, std::string_view file_name,
                              const AsfReadOptions& options) {
  try {
    return AsfParser(text, file_name, options).parse();
  } catch (const std::bad_alloc&) {
    return fail(ErrorCode::kLimit, std::string(file_name), 0, 0,
                fmt::format("out of memory reading {} bytes of ASF", text.size()));
  }
}

Result<AsfSkeleton> read_asf(const std::filesystem::path& path, const AsfReadOptions& options) {
  auto text = read_text_file(path, options.max_file_bytes);
  if (!text) return std::unexpected(text.error());
  return parse_asf(*text, path.string(), options);
}

}  // namespace keypose
