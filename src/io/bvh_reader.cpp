// BVH reader: one pass over the bytes with a cursor that tracks line and column, an explicit
// stack for the hierarchy (no recursion, so a hostile nesting depth cannot overflow the stack),
// and a tight from_chars loop for the motion section.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <new>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "core/stage_storage.h"
#include "core/text.h"
#include "decimal.h"
#include "keypose/bvh.h"
#include "keypose/io.h"

namespace keypose {
namespace {

constexpr bool is_space(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}
constexpr bool is_brace(char c) noexcept { return c == '{' || c == '}'; }

using text::iequals;
using text::quote;

struct Token {
  std::string_view text;
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};

class Cursor {
 public:
  Cursor(std::string_view text, std::string_view file)
      : p_(text.data()), end_(text.data() + text.size()), line_start_(text.data()), file_(file) {}

  void skip_space() noexcept {
    while (p_ != end_) {
      const char c = *p_;
      if (c == '\n') {
        ++line_;
        line_start_ = p_ + 1;
      } else if (!is_space(c)) {
        return;
      }
      ++p_;
    }
  }

  [[nodiscard]] bool at_end() const noexcept { return p_ == end_; }
  [[nodiscard]] std::uint32_t line() const noexcept { return line_; }
  [[nodiscard]] std::uint32_t column() const noexcept {
    return static_cast<std::uint32_t>(p_ - line_start_ + 1);
  }

  // Next word: a brace alone, or a run of non-space, non-brace bytes. Empty at end of input.
  Token word() noexcept {
    skip_space();
    Token t{{}, line_, column()};
    if (p_ == end_) return t;
    const char* start = p_;
    if (is_brace(*p_)) {
      ++p_;
    } else {
      while (p_ != end_ && !is_space(*p_) && !is_brace(*p_)) ++p_;
    }
    t.text = std::string_view(start, static_cast<std::size_t>(p_ - start));
    return t;
  }

  // The rest of the current line up to a '{', trimmed; the '{' is left for word() to read.
  // Used for joint names, which may contain spaces, ':' and '.' ("JOINT Left Up.Leg {").
  Token rest_of_line() noexcept {
    while (p_ != end_ && (*p_ == ' ' || *p_ == '\t')) ++p_;
    Token t{{}, line_, column()};
    const char* start = p_;
    while (p_ != end_ && *p_ != '\n' && *p_ != '\r' && *p_ != '{') ++p_;
    const char* stop = p_;
    while (stop != start && is_space(stop[-1])) --stop;
    t.text = std::string_view(start, static_cast<std::size_t>(stop - start));
    return t;
  }

  // The motion section's common case, at the cursor (space already skipped): a short decimal
  // followed by space, a brace or the end (see number()). True and past it, or false with the
  // cursor unmoved, for number() to parse or to report.
  bool short_decimal(double& value) noexcept {
    double v = 0.0;
    const char* e = io::parse_short_decimal(p_, end_, v);
    if (e == nullptr || (e != end_ && !is_space(*e) && !is_brace(*e))) return false;
    p_ = e;
    value = v;
    return true;
  }

  // Parses one number at the cursor (after skipping space). The number must end at space, a
  // brace or the end of input, so "0.0-7.5" is an error rather than two numbers.
  template <typename T>
  Result<T> number(std::string_view what) {
    skip_space();
    const std::uint32_t col = column();
    if (p_ == end_) {
      return error(ErrorCode::kSyntax, line_, col, fmt::format("expected {}, got end of file", what));
    }
    if constexpr (std::is_same_v<T, double>) {
      // Nearly every number of a motion section ("-12.345678"): same bits as from_chars, faster.
      if (double fast = 0.0; short_decimal(fast)) return fast;
    }
    const char* start = p_;
    const char* q = p_;
    // from_chars rejects a leading '+', files may have it; "+-1" stays an error.
    if (*q == '+' && q + 1 != end_ && q[1] != '-' && q[1] != '+') ++q;
    T value{};
    const auto [ptr, ec] = std::from_chars(q, end_, value);
    if (ec == std::errc::invalid_argument) {
      return error(ErrorCode::kBadNumber, line_, col,
                   fmt::format("expected {}, got {}", what, quote(token_at(start))));
    }
    if (ptr != end_ && !is_space(*ptr) && !is_brace(*ptr)) {
      return error(ErrorCode::kBadNumber, line_, col,
                   fmt::format("malformed number {}", quote(token_at(start))));
    }
    if (ec == std::errc::result_out_of_range) {
      return error(ErrorCode::kBadNumber, line_, col,
                   fmt::format("number out of range {}", quote(token_at(start))));
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) {
        return error(ErrorCode::kNonFinite, line_, col,
                     fmt::format("{} is not finite: {}", what, quote(token_at(start))));
      }
    }
    p_ = ptr;
    return value;
  }

  [[nodiscard]] std::string_view file() const noexcept { return file_; }
  [[nodiscard]] std::size_t bytes_left() const noexcept { return static_cast<std::size_t>(end_ - p_); }
  /// Lines that start after the cursor: the line ends left, plus a last line without one.
  [[nodiscard]] std::size_t lines_left() const noexcept {
    const auto ends = static_cast<std::size_t>(std::count(p_, end_, '\n'));
    return ends + (p_ != end_ && end_[-1] != '\n' ? 1 : 0);
  }

  std::unexpected<Error> error(ErrorCode code, std::uint32_t line, std::uint32_t col,
                               std::string message) const {
    return fail(code, std::string(file_), line, col, std::move(message));
  }
  std::unexpected<Error> error(ErrorCode code, const Token& at, std::string message) const {
    return error(code, at.line, at.column, std::move(message));
  }

 private:
  std::string_view token_at(const char* start) const noexcept {
    const char* q = start;
    while (q != end_ && !is_space(*q)) ++q;
    return {start, static_cast<std::size_t>(q - start)};
  }

  const char* p_;
  const char* end_;
  const char* line_start_;
  std::uint32_t line_ = 1;
  std::string_view file_;
};

// Values the matrix is first sized to (at most): 8 MiB, more than the 5134 frames x 96 channels
// of the longest shared file (cmu/01_06.bvh).
constexpr std::size_t kValuesAtOnce = std::size_t{1} << 20;

class BvhParser {
 public:
  // workspace: where the channel matrix's storage comes from (nullptr: allocated here).
  BvhParser(std::string_view text, std::string_view file, const BvhReadOptions& options, Workspace* workspace)
      : cur_(text, file), options_(options), workspace_(workspace) {}

  Result<Motion> parse() {
    cur_.skip_space();
    if (cur_.at_end()) return cur_.error(ErrorCode::kEmpty, 1, 1, "empty file");
    const Token head = cur_.word();
    if (!iequals(head.text, "HIERARCHY")) {
      return cur_.error(ErrorCode::kSyntax, head,
                        fmt::format("expected HIERARCHY, got {}", quote(head.text)));
    }
    if (auto r = parse_hierarchy(); !r) return std::unexpected(r.error());
    if (auto r = parse_motion(); !r) return std::unexpected(r.error());
    motion_.format = SourceFormat::kBvh;
    return std::move(motion_);
  }

 private:
  enum class Body : std::uint8_t { kJoint, kEndSite };
  struct Open {
    Body body;
    int joint;  // joint index (for an End Site: its parent joint)
    bool has_offset = false;
    bool has_channels = false;
    Token opened;
  };

  // Reads the name of a ROOT/JOINT and the '{' that opens its body, and pushes it.
  Result<void> open_joint(const Token& keyword, int parent) {
    const Token name = cur_.rest_of_line();
    if (name.text.empty()) {
      return cur_.error(ErrorCode::kSyntax, keyword, fmt::format("{} without a name", keyword.text));
    }
    if (name.text.size() > options_.max_name_bytes) {
      return cur_.error(
          ErrorCode::kLimit, name,
          fmt::format("{} name of {} bytes is longer than the limit of {} bytes: {}", keyword.text,
                      name.text.size(), options_.max_name_bytes, quote(name.text)));
    }
    // A NUL cannot stand in a name: C strings, glTF nodes and most programs cut the name there.
    if (name.text.find('\0') != std::string_view::npos) {
      return cur_.error(ErrorCode::kSyntax, name,
                        fmt::format("{} name {} holds a NUL byte, which a name cannot hold", keyword.text,
                                    quote(name.text)));
    }
    // Every output tells joints apart by name (glTF nodes, --exclude, the JSON's joint_angles;
    // three.js renames a second node of the same name), so two joints may not share one.
    if (auto [first, inserted] = joint_name_lines_.try_emplace(std::string(name.text), name.line);
        !inserted) {
      return cur_.error(
          ErrorCode::kSyntax, name,
          fmt::format("joint name {} is used twice (first on line {}): every joint needs a name "
                      "of its own",
                      quote(name.text), first->second));
    }
    if (stack_.size() >= options_.max_depth) {
      return cur_.error(ErrorCode::kLimit, keyword,
                        fmt::format("joints nested deeper than the limit of {}", options_.max_depth));
    }
    Joint j;
    j.name = std::string(name.text);
    j.parent = parent;
    motion_.skeleton.joints.push_back(std::move(j));
    const int index = static_cast<int>(motion_.skeleton.joints.size() - 1);
    if (auto r = expect_open_brace(keyword); !r) return r;
    stack_.push_back(Open{Body::kJoint, index, false, false, keyword});
    return {};
  }

  Result<void> expect_open_brace(const Token& after) {
    const Token b = cur_.word();
    if (b.text != "{") {
      if (b.text.empty()) {
        return cur_.error(ErrorCode::kUnbalanced, cur_.line(), cur_.column(),
                          fmt::format("expected '{{' after {}, got end of file", after.text));
      }
      return cur_.error(ErrorCode::kSyntax, b,
                        fmt::format("expected '{{' after {}, got {}", after.text, quote(b.text)));
    }
    return {};
  }

  Result<Vec3> read_offset() {
    Vec3 v;
    for (double* d : {&v.x, &v.y, &v.z}) {
      auto n = cur_.number<double>("an OFFSET value");
      if (!n) return std::unexpected(n.error());
      *d = *n;
    }
    return v;
  }

  static bool is_keyword(std::string_view w) {
    return iequals(w, "JOINT") || iequals(w, "End") || iequals(w, "OFFSET") || iequals(w, "CHANNELS") ||
           iequals(w, "ROOT") || iequals(w, "MOTION") || w == "}" || w == "{";
  }

  Result<void> read_channels(const Token& keyword, Joint& joint) {
    auto count = cur_.number<long long>("the channel count after CHANNELS");
    if (!count) return std::unexpected(count.error());
    if (*count < 0 || *count > 6) {
      return cur_.error(ErrorCode::kChannelCount, keyword,
                        fmt::format("CHANNELS count must be 0 to 6, got {}", *count));
    }
    joint.first_channel = channel_total_;
    std::array<bool, 6> seen{};
    for (long long i = 0; i < *count; ++i) {
      const Token name = cur_.word();
      const auto type = parse_channel_name(name.text);
      if (!type) {
        if (name.text.empty() || is_keyword(name.text)) {
          return cur_.error(ErrorCode::kChannelCount, keyword,
                            fmt::format("CHANNELS says {} but {} channel name{} follow{}", *count, i,
                                        i == 1 ? "" : "s", i == 1 ? "s" : ""));
        }
        return cur_.error(ErrorCode::kUnknownChannel, name,
                          fmt::format("unknown channel {}", quote(name.text)));
      }
      if (seen[static_cast<std::size_t>(*type)]) {
        return cur_.error(ErrorCode::kSyntax, name,
                          fmt::format("channel {} appears twice in joint \"{}\"", name.text, joint.name));
      }
      seen[static_cast<std::size_t>(*type)] = true;
      joint.channels.push_back(*type);
    }
    channel_total_ += joint.channels.size();
    return {};
  }

  Result<void> parse_hierarchy() {
    // The hierarchy: one or more ROOTs, then MOTION.
    while (true) {
      const Token w = cur_.word();
      if (iequals(w.text, "MOTION")) break;
      if (w.text.empty()) {
        return cur_.error(ErrorCode::kSyntax, cur_.line(), cur_.column(),
                          "expected ROOT or MOTION, got end of file");
      }
      if (w.text == "}") {
        return cur_.error(ErrorCode::kUnbalanced, w, "'}' without a matching '{'");
      }
      if (!iequals(w.text, "ROOT")) {
        return cur_.error(ErrorCode::kSyntax, w,
                          fmt::format("expected ROOT or MOTION, got {}", quote(w.text)));
      }
      if (auto r = open_joint(w, -1); !r) return r;
      if (auto r = parse_joint_bodies(); !r) return r;
    }
    if (motion_.skeleton.joints.empty()) {
      return cur_.error(ErrorCode::kSyntax, cur_.line(), cur_.column(), "HIERARCHY has no ROOT");
    }
    return {};
  }

  // Parses until the stack of open bodies is empty again.
  Result<void> parse_joint_bodies() {
    while (!stack_.empty()) {
      const Token w = cur_.word();
      Open& top = stack_.back();
      if (w.text.empty()) {
        return cur_.error(ErrorCode::kUnbalanced, top.opened,
                          fmt::format("'{{' of {} is never closed", top.opened.text));
      }
      if (w.text == "}") {
        if (!top.has_offset) {
          const std::string& name = motion_.skeleton.joints[static_cast<std::size_t>(top.joint)].name;
          return cur_.error(ErrorCode::kSyntax, w,
                            top.body == Body::kEndSite ? fmt::format("End Site of \"{}\" has no OFFSET", name)
                                                       : fmt::format("joint \"{}\" has no OFFSET", name));
        }
        stack_.pop_back();
        continue;
      }
      if (iequals(w.text, "OFFSET")) {
        if (top.has_offset) return cur_.error(ErrorCode::kSyntax, w, "second OFFSET in one body");
        auto v = read_offset();
        if (!v) return std::unexpected(v.error());
        top.has_offset = true;
        Joint& j = motion_.skeleton.joints[static_cast<std::size_t>(top.joint)];
        if (top.body == Body::kEndSite) {
          j.end_sites.push_back(*v);
        } else {
          j.offset = *v;
        }
        continue;
      }
      if (top.body == Body::kEndSite) {
        return cur_.error(ErrorCode::kSyntax, w,
                          fmt::format("expected OFFSET or '}}' in End Site, got {}", quote(w.text)));
      }
      if (iequals(w.text, "CHANNELS")) {
        if (top.has_channels) return cur_.error(ErrorCode::kSyntax, w, "second CHANNELS in one joint");
        top.has_channels = true;
        const int index = top.joint;
        if (auto r = read_channels(w, motion_.skeleton.joints[static_cast<std::size_t>(index)]); !r) return r;
        continue;
      }
      if (iequals(w.text, "JOINT")) {
        if (auto r = open_joint(w, top.joint); !r) return r;
        continue;
      }
      if (iequals(w.text, "End")) {
        const Token site = cur_.word();
        if (!iequals(site.text, "Site")) {
          return cur_.error(ErrorCode::kSyntax, site,
                            fmt::format("expected Site after End, got {}", quote(site.text)));
        }
        if (stack_.size() >= options_.max_depth) {
          return cur_.error(ErrorCode::kLimit, w,
                            fmt::format("joints nested deeper than the limit of {}", options_.max_depth));
        }
        if (auto r = expect_open_brace(site); !r) return r;
        stack_.push_back(Open{Body::kEndSite, top.joint, false, false, w});
        continue;
      }
      if (parse_channel_name(w.text)) {
        return cur_.error(ErrorCode::kChannelCount, w,
                          fmt::format("channel name {} beyond the CHANNELS count", quote(w.text)));
      }
      if (w.text == "{") {
        return cur_.error(ErrorCode::kUnbalanced, w, "'{' without a JOINT or End Site before it");
      }
      if (iequals(w.text, "MOTION")) {
        return cur_.error(ErrorCode::kUnbalanced, top.opened,
                          fmt::format("'{{' of {} is never closed before MOTION", top.opened.text));
      }
      return cur_.error(
          ErrorCode::kSyntax, w,
          fmt::format("expected OFFSET, CHANNELS, JOINT, End Site or '}}', got {}", quote(w.text)));
    }
    return {};
  }

  // "Frames:" may be written "Frames:", "Frames :" or "Frames:344"; returns the text after the
  // colon when it was glued to the label.
  Result<std::string_view> expect_label(std::string_view label, std::string_view shown) {
    const Token w = cur_.word();
    if (w.text.size() >= label.size() && iequals(w.text.substr(0, label.size()), label)) {
      std::string_view rest = w.text.substr(label.size());
      if (rest.empty()) {
        const Token colon = cur_.word();
        if (colon.text != ":") {
          return cur_.error(ErrorCode::kSyntax, colon,
                            fmt::format("expected ':' after {}, got {}", shown, quote(colon.text)));
        }
        return std::string_view{};
      }
      if (rest.front() == ':') return rest.substr(1);
    }
    return cur_.error(ErrorCode::kSyntax, w, fmt::format("expected {}:, got {}", shown, quote(w.text)));
  }

  Result<void> parse_motion() {
    auto glued = expect_label("Frames", "Frames");
    if (!glued) return std::unexpected(glued.error());
    if (!glued->empty()) {
      return cur_.error(ErrorCode::kSyntax, cur_.line(), cur_.column(), "write a space after 'Frames:'");
    }
    const std::uint32_t frames_line = cur_.line();
    cur_.skip_space();
    const std::uint32_t frames_col = cur_.column();
    auto frames = cur_.number<long long>("the frame count after Frames:");
    if (!frames) return std::unexpected(frames.error());
    if (*frames < 0) {
      return cur_.error(ErrorCode::kFrameCount, frames_line, frames_col, "negative frame count");
    }
    const Token frame_word = cur_.word();
    if (!iequals(frame_word.text, "Frame")) {
      return cur_.error(ErrorCode::kSyntax, frame_word,
                        fmt::format("expected Frame Time:, got {}", quote(frame_word.text)));
    }
    auto glued_time = expect_label("Time", "Frame Time");
    if (!glued_time) return std::unexpected(glued_time.error());
    if (!glued_time->empty()) {
      return cur_.error(ErrorCode::kSyntax, cur_.line(), cur_.column(), "write a space after 'Frame Time:'");
    }
    // The frame time stands on the label's line: an empty "Frame Time:" would otherwise take the
    // first channel value as the frame time and end one value short.
    const std::uint32_t label_line = cur_.line();
    const std::uint32_t label_end = cur_.column();
    cur_.skip_space();
    if (cur_.line() != label_line) {
      return cur_.error(ErrorCode::kSyntax, label_line, label_end,
                        "the frame time is missing after 'Frame Time:' (seconds per frame, e.g. 0.0083333)");
    }
    const std::uint32_t ft_line = cur_.line();
    const std::uint32_t ft_col = cur_.column();
    auto frame_time = cur_.number<double>("the frame time");
    if (!frame_time) return std::unexpected(frame_time.error());
    if (auto ok = check_frame_time(*frame_time, "Frame Time"); !ok) {
      return cur_.error(ErrorCode::kBadNumber, ft_line, ft_col, ok.error().message);
    }
    motion_.frame_time = *frame_time;

    const std::size_t channels = channel_total_;
    const auto n_frames = static_cast<unsigned long long>(*frames);
    // Every value takes at least two bytes ("0 "), so a claim larger than that is rejected
    // before anything is allocated for it.
    const std::size_t room = cur_.bytes_left() / 2 + 1;
    if (channels > 0 && n_frames > room / channels) {
      return cur_.error(
          ErrorCode::kFrameCount, frames_line, frames_col,
          fmt::format("Frames: {} x {} channels is {:.0f} values, more than the {} bytes "
                      "left can hold (a value takes at least 2 bytes)",
                      n_frames, channels, static_cast<double>(n_frames) * static_cast<double>(channels),
                      cur_.bytes_left()));
    }
    // Without channels a frame holds no values, so the data cannot confirm the count; a frame is
    // still a line of its own (an empty one), so the count is bounded by the lines that are left.
    if (channels == 0 && n_frames > cur_.lines_left()) {
      return cur_.error(ErrorCode::kFrameCount, frames_line, frames_col,
                        fmt::format("Frames: {} but no joint has channels, and the {} line{} left can "
                                    "hold at most {} empty frame{}",
                                    n_frames, cur_.lines_left(), cur_.lines_left() == 1 ? "" : "s",
                                    cur_.lines_left(), cur_.lines_left() == 1 ? "" : "s"));
    }
    const std::size_t total = static_cast<std::size_t>(n_frames) * channels;
    motion_.frames = static_cast<std::size_t>(n_frames);
    // The matrix grows with the values read, not with the count claimed: a header that claims
    // more frames than follow costs the memory of the values that are there (the bound above
    // only says the bytes could hold them). It is sized at most twice the values read (the first
    // kValuesAtOnce at once, which every real file fits in), so the loop writes in place.
    std::vector<double>& values = motion_.values;
    if (workspace_ != nullptr) values = workspace_->take_values(std::min(total, kValuesAtOnce));
    double* out = nullptr;
    for (std::size_t i = 0; i < total; ++i) {
      if (i == values.size()) {
        values.resize(std::min(total, std::max(2 * i, kValuesAtOnce)));
        out = values.data();
      }
      cur_.skip_space();
      if (cur_.at_end()) {
        return cur_.error(ErrorCode::kFrameCount, cur_.line(), cur_.column(),
                          fmt::format("file ends after {} of {} values (Frames: {} x {} channels); "
                                      "frame {} is incomplete",
                                      i, total, n_frames, channels, i / channels));
      }
      if (cur_.short_decimal(out[i])) continue;  // the common case, without a Result per value
      auto v = cur_.number<double>("a channel value");
      if (!v) return std::unexpected(v.error());
      out[i] = *v;
    }
    cur_.skip_space();
    if (!cur_.at_end()) return check_surplus(total, n_frames, channels);
    return {};
  }

  // Data after the declared frames: whole surplus frames may be ignored (with a warning, so
  // nothing is dropped silently); anything else is an error at the first surplus value.
  Result<void> check_surplus(std::size_t total, unsigned long long n_frames, std::size_t channels) {
    const std::uint32_t line = cur_.line();
    const std::uint32_t col = cur_.column();
    auto surplus_error = [&] {
      return cur_.error(ErrorCode::kFrameCount, line, col,
                        fmt::format("more data after the {} values of Frames: {} x {} channels", total,
                                    n_frames, channels));
    };
    if (!options_.allow_surplus_frames || channels == 0) return surplus_error();
    std::size_t extra = 0;
    while (!cur_.at_end()) {
      auto v = cur_.number<double>("a channel value");
      if (!v) return std::unexpected(v.error());
      ++extra;
      cur_.skip_space();
    }
    if (extra % channels != 0) return surplus_error();
    motion_.warnings.push_back(
        Error{ErrorCode::kFrameCount, std::string(cur_.file()), line, col,
              fmt::format("{} whole frame{} after Frames: {} ignored", extra / channels,
                          extra / channels == 1 ? "" : "s", n_frames)});
    return {};
  }

  Cursor cur_;
  const BvhReadOptions& options_;
  Workspace* workspace_ = nullptr;
  Motion motion_;
  std::vector<Open> stack_;
  std::unordered_map<std::string, std::uint32_t> joint_name_lines_;  // each joint name and its line
  std::size_t channel_total_ = 0;
};

}  // namespace

Result<Motion> parse_bvh(std::string_view text, std::string_view file_name, const BvhReadOptions& options) {
  return detail::parse_bvh_with(text, file_name, options, nullptr);
}

Result<Motion> detail::parse_bvh_with(std::string_view text, std::string_view file_name,
                                      const BvhReadOptions& options, Workspace* workspace) {
  try {
    return BvhParser(text, file_name, options, workspace).parse();
  } catch (const std::bad_alloc&) {
    // The checks above bound every allocation by the file's size; this is a file that fits
    // those bounds but not the memory of this machine.
    return fail(ErrorCode::kLimit, std::string(file_name), 0, 0,
                fmt::format("out of memory reading {} bytes of BVH", text.size()));
  }
}

Result<Motion> read_bvh(const std::filesystem::path& path, const BvhReadOptions& options) {
  auto text = read_text_file(path, options.max_file_bytes);
  if (!text) return std::unexpected(text.error());
  return parse_bvh(*text, path.string(), options);
}

}  // namespace keypose
