#pragma once
// The value checks of the command-line options that are the CLI's own (--jobs, --decimals, --fps's
// frame rate through the library's check_frame_rate, ...), one definition each, so that an option
// shared by several commands has the same range, the same help text and the same error
// everywhere. The options of an extraction (--keys, --ratio, --max-error, --threads, ...) are not
// checked here: they reach the library as given (std::optional, unset when left out) and its
// extract_options_from checks them, its message the one rule's (extract_common.h).
//
// A sentinel value that means "not given" (--jobs 0) is refused when typed, and NaN and infinities
// too (CLI11's Range lets NaN through, as every comparison with NaN is false), so an explicit bad
// value is a usage error (exit 1) instead of the default silently.

#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace keypose::cli {

/// A whole number >= min ("an integer >= 2"); help shows "INT>=2".
CLI::Validator whole_at_least(std::size_t min);

/// A finite number > 0; help shows "NUM>0".
CLI::Validator positive_finite();

/// A finite number in the closed range [min, max]; help shows "NUM in [min, max]".
CLI::Validator finite_in(double min, double max);

/// A frame rate a capture can have (check_frame_rate, keypose/motion.h: 1/3600 to 1e6 fps);
/// help shows "FPS in [1/3600, 1000000]".
CLI::Validator frame_rate();

/// --threads N (ExtractSettings::threads), bound to threads (unset when not given: the machine's
/// CPUs), its range the library's (settings_range, checked by extract_options_from); the same help
/// on every command that extracts.
void add_threads_option(CLI::App& cmd, std::optional<std::int64_t>& threads);

/// The input options of a scene file (FBX, glTF, Collada), one block with one help on every
/// command that reads motion files: --fps (LoadOptions::fps, also AMC's rate; 0 when not given:
/// the format's default) and --animation (LoadOptions::animation; empty when not given: the first).
void add_scene_input_options(CLI::App& cmd, double& fps, std::string& animation);

}  // namespace keypose::cli
