// Option value checks shared by the commands (option_checks.h).

#include "option_checks.h"

#include "keypose/extract_settings.h"
#include "keypose/motion.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <system_error>

namespace keypose::cli {

namespace {

// The whole text as a number, or nullopt ("12abc", "", "1e999" out of range).
std::optional<double> as_number(std::string_view text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return v;
}

// Decimal digits only: CLI11 would read "-1" as 2^64 - 1 into an unsigned option.
std::optional<std::uint64_t> as_whole(std::string_view text) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return v;
}

CLI::Validator number_check(std::string description, std::string wanted, std::function<bool(double)> ok) {
  return {[wanted = std::move(wanted), ok = std::move(ok)](std::string& input) -> std::string {
            const auto v = as_number(input);
            if (v && std::isfinite(*v) && ok(*v)) return {};
            return fmt::format("must be {}, got {}", wanted, input);
          },
          std::move(description)};
}

}  // namespace

CLI::Validator whole_at_least(std::size_t min) {
  return {[min](std::string& input) -> std::string {
            const auto v = as_whole(input);
            if (v && *v >= min) return {};
            return fmt::format("must be a whole number >= {}, got {}", min, input);
          },
          fmt::format("INT>={}", min)};
}

CLI::Validator positive_finite() {
  return number_check("NUM>0", "a number > 0", [](double v) { return v > 0; });
}

CLI::Validator finite_in(double min, double max) {
  return number_check(fmt::format("NUM in [{}, {}]", min, max), fmt::format("a number in [{}, {}]", min, max),
                      [min, max](double v) { return v >= min && v <= max; });
}

CLI::Validator frame_rate() {
  // The library's range (check_frame_rate, keypose/motion.h), so that --fps is refused as a usage
  // error before any file is read.
  return number_check(fmt::format("FPS in [1/{:.0f}, {:.0f}]", kMaxFrameTime, 1.0 / kMinFrameTime),
                      fmt::format("a frame rate in [1/{:.0f}, {:.0f}] fps (a frame time of {} s to {:.0f} s)",
                                  kMaxFrameTime, 1.0 / kMinFrameTime, kMinFrameTime, kMaxFrameTime),
                      [](double v) { return check_frame_rate(v, "").has_value(); });
}

void add_threads_option(CLI::App& cmd, std::optional<std::int64_t>& threads) {
  cmd.add_option(
         "--threads", threads,
         "Threads to keep busy (tsne, optimal --objective position, --max-error with optimal; "
         "batch shares them among its jobs); default: the machine's CPUs. The keys do not depend on it")
      ->type_name(settings_range("threads"));  // the library checks the value (extract_options_from)
}

void add_scene_input_options(CLI::App& cmd, double& fps, std::string& animation) {
  cmd.add_option(
         "--fps", fps,
         "Frame rate: of AMC input (default 120, CMU); of the frame grid an FBX, glTF or Collada file is sampled on (default: the file's rate, else its key spacing)")
      ->check(frame_rate());
  cmd.add_option(
      "--animation", animation,
      "FBX, glTF, Collada: the animation to read, by NAME or INDEX from 0 (default: the first; info lists them)");
}

}  // namespace keypose::cli
