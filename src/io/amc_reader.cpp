// AMC (Acclaim motion) reader: a header of ':' keywords, then frames, each a frame number on a
// line of its own followed by one line per bone, "name value...". Bone lines may come in any
// order; values are stored in the skeleton's bone order so that later stages need not care.

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <limits>
#include <new>
#include <string>
#include <unordered_map>

#include "asf_text.h"
#include "keypose/asf_amc.h"
#include "keypose/io.h"

namespace keypose {

using asf_detail::iequals;
using asf_detail::quote;
using asf_detail::Word;

namespace {

class AmcParser {
 public:
  AmcParser(std::string_view text, std::string_view file, const AsfSkeleton& skel,
            const AmcReadOptions& options)
      : lines_(text), file_(file), skel_(skel), options_(options) {
    // Slot 0 is the root, slot b + 1 is bone b; offset_ gives each slot's first value column.
    const std::size_t slots = skel.bones.size() + 1;
    offset_.resize(slots);
    count_.resize(slots);
    std::size_t col = 0;
    for (std::size_t s = 0; s < slots; ++s) {
      offset_[s] = col;
      count_[s] = s == 0 ? skel.root_order.size() : skel.bones[s - 1].dofs.size();
      col += count_[s];
    }
    amc_.width = col;
    amc_.angles_in_degrees = skel.angles_in_degrees;
    for (std::size_t b = 0; b < skel.bones.size(); ++b) {
      slot_of_.emplace(skel.bones[b].name, b + 1);
      max_name_bytes_ = std::max(max_name_bytes_, skel.bones[b].name.size());
    }
    seen_in_frame_.assign(slots, 0);
  }

  Result<AmcMotion> parse() {
    bool any_word = false;
    while (lines_.next()) {
      const auto& w = lines_.words();
      if (w.empty()) continue;
      any_word = true;
      if (!in_frames_ && w[0].text[0] == ':') {
        header_line(w);
        continue;
      }
      if (w.size() == 1 && slot_of(w[0].text) < 0) {
        if (auto r = start_frame(w[0]); !r) return std::unexpected(r.error());
        continue;
      }
      if (!in_frames_) {
        return error(ErrorCode::kSyntax, w[0],
                     fmt::format("expected a frame number before bone values, got {}", quote(w[0].text)));
      }
      if (auto r = bone_values(w); !r) return std::unexpected(r.error());
    }
    if (!any_word) return error(ErrorCode::kEmpty, 1, 1, "empty file (no AMC frames)");
    if (!in_frames_) {
      return error(ErrorCode::kFrameCount, lines_.line(), lines_.end_column(),
                   "no frames (no frame number line)");
    }
    if (auto r = finish_frame(); !r) return std::unexpected(r.error());
    return std::move(amc_);
  }

 private:
  std::unexpected<Error> error(ErrorCode code, std::uint32_t line, std::uint32_t col,
                               std::string message) const {
    return fail(code, std::string(file_), line, col, std::move(message));
  }
  std::unexpected<Error> error(ErrorCode code, const Word& at, std::string message) const {
    return error(code, lines_.line(), at.column, std::move(message));
  }

  // -1 if the word names no bone; 0 for the root; b + 1 for bone b.
  int slot_of(std::string_view name) const {
    if (iequals(name, "root")) return 0;
    if (name.size() > max_name_bytes_) return -1;  // no bone has a longer name: no copy of a huge word
    auto it = slot_of_.find(std::string(name));
    return it == slot_of_.end() ? -1 : static_cast<int>(it->second);
  }

  void header_line(const std::vector<Word>& w) {
    const std::string_view key = w[0].text;
    if (iequals(key, ":FULLY-SPECIFIED")) return;
    if (iequals(key, ":DEGREES")) {
      amc_.angles_in_degrees = true;
      return;
    }
    if (iequals(key, ":RADIANS")) {
      amc_.angles_in_degrees = false;
      return;
    }
    amc_.warnings.push_back(Error{ErrorCode::kSyntax, std::string(file_), lines_.line(), w[0].column,
                                  fmt::format("unknown AMC keyword {} ignored", quote(key))});
  }

  Result<void> start_frame(const Word& w) {
    if (!asf_detail::is_integer_word(w.text)) {
      return error(ErrorCode::kBadNumber, w,
                   fmt::format("expected a frame number or a bone with values, got {}", quote(w.text)));
    }
    std::uint64_t number = 0;
    const auto [ptr, ec] = std::from_chars(w.text.data(), w.text.data() + w.text.size(), number);
    // The BVH reader's bound (a frame count is a signed 64-bit number there): the same numbers
    // are refused in both formats.
    if (ec != std::errc() || ptr != w.text.data() + w.text.size() ||
        number > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      return error(ErrorCode::kBadNumber, w, fmt::format("frame number out of range {}", quote(w.text)));
    }
    if (in_frames_) {
      if (auto r = finish_frame(); !r) return r;
      if (number != frame_number_ + 1) {
        return error(ErrorCode::kFrameCount, w,
                     fmt::format("frame number {} out of sequence: expected {}", number, frame_number_ + 1));
      }
    } else {
      amc_.first_frame = number;
      in_frames_ = true;
    }
    if (amc_.frames >= options_.max_frames) {
      return error(ErrorCode::kLimit, w,
                   fmt::format("more frames than the limit of {}", options_.max_frames));
    }
    frame_number_ = number;
    frame_line_ = lines_.line();
    frame_column_ = w.column;
    ++amc_.frames;
    amc_.values.resize(amc_.frames * amc_.width, 0.0);
    return {};
  }

  Result<void> bone_values(const std::vector<Word>& w) {
    const int slot = slot_of(w[0].text);
    if (slot < 0) {
      return error(ErrorCode::kMismatch, w[0],
                   fmt::format("bone {} is not in the skeleton{}", quote(w[0].text),
                               skel_.name.empty() ? "" : fmt::format(" \"{}\"", skel_.name)));
    }
    const auto s = static_cast<std::size_t>(slot);
    if (seen_in_frame_[s] == amc_.frames) {
      return error(ErrorCode::kSyntax, w[0],
                   fmt::format("bone \"{}\" appears twice in frame {}", w[0].text, frame_number_));
    }
    seen_in_frame_[s] = amc_.frames;
    const std::size_t given = w.size() - 1;
    if (given != count_[s]) {
      return error(ErrorCode::kChannelCount, given > count_[s] ? w[count_[s] + 1] : w[0],
                   fmt::format("bone \"{}\" has {} dof in the skeleton but {} value{} here", w[0].text,
                               count_[s], given, given == 1 ? "" : "s"));
    }
    double* out = amc_.values.data() + (amc_.frames - 1) * amc_.width + offset_[s];
    for (std::size_t i = 0; i < given; ++i) {
      auto v = asf_detail::parse_double(w[i + 1], file_, lines_.line(),
                                        fmt::format("a value of \"{}\"", w[0].text));
      if (!v) return std::unexpected(v.error());
      out[i] = *v;
    }
    return {};
  }

  // Every slot with values must have had its line in the frame just read.
  Result<void> finish_frame() {
    for (std::size_t s = 0; s < count_.size(); ++s) {
      if (count_[s] > 0 && seen_in_frame_[s] != amc_.frames) {
        const std::string name = s == 0 ? "root" : skel_.bones[s - 1].name;
        return error(ErrorCode::kFrameCount, frame_line_, frame_column_,
                     fmt::format("frame {} has no line for bone \"{}\"", frame_number_, name));
      }
    }
    return {};
  }

  asf_detail::LineSplitter lines_;
  std::string_view file_;
  const AsfSkeleton& skel_;
  AmcReadOptions options_;
  AmcMotion amc_;
  std::unordered_map<std::string, std::size_t> slot_of_;
  std::size_t max_name_bytes_ = 0;  // longest bone name of the skeleton
  std::vector<std::size_t> offset_;
  std::vector<std::size_t> count_;
  std::vector<std::size_t> seen_in_frame_;  // frame count (1-based) when the slot was last given
  bool in_frames_ = false;
  std::uint64_t frame_number_ = 0;
  std::uint32_t frame_line_ = 0;
  std::uint32_t frame_column_ = 0;
};

}  // namespace

Result<AmcMotion> parse_amc(std::string_view text, std::string_view file_name, const AsfSkeleton& skeleton,
                            const AmcReadOptions& options) {
  try {
    return AmcParser(text, file_name, skeleton, options).parse();
  } catch (const std::bad_alloc&) {
    return fail(ErrorCode::kLimit, std::string(file_name), 0, 0,
                fmt::format("out of memory reading {} bytes of AMC", text.size()));
  }
}

Result<AmcMotion> read_amc(const std::filesystem::path& path, const AsfSkeleton& skeleton,
                           const AmcReadOptions& options) {
  auto text = read_text_file(path, options.max_file_bytes);
  if (!text) return std::unexpected(text.error());
  return parse_amc(*text, path.string(), skeleton, options);
}

}  // namespace keypose
