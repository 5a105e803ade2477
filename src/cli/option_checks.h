#pragma once
// The value checks of the command-line options, one definition each, so that an option shared by
// several commands (extract, compare, render, report, batch) has the same range, the same help
// text and the same error everywhere.
//
// Several options keep a sentinel for "not given" in their variable (--ratio 0, --max-segment 0,
// --unit-cm 0, ...). A user who types that value has not left the option out: every check below
// refuses the sentinel, and NaN and infinities too (CLI11's Range lets NaN through, as every
// comparison with NaN is false), so an explicit bad value is a usage error (exit 1) instead of the
// default silently.

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>

namespace keypose::cli {

/// A whole number >= min ("an integer >= 2"); help shows "INT>=2".
CLI::Validator whole_at_least(std::size_t min);

/// A finite number > 0; help shows "NUM>0".
CLI::Validator positive_finite();

/// A finite number >= 0; help shows "NUM>=0".
CLI::Validator non_negative_finite();

/// A finite number in the closed range [min, max]; help shows "NUM in [min, max]".
CLI::Validator finite_in(double min, double max);

/// A frame rate a capture can have (check_frame_rate, keypose/motion.h: 1/3600 to 1e6 fps);
/// help shows "FPS in [1/3600, 1000000]".
CLI::Validator frame_rate();

/// --threads N (ExtractOptions::threads), N >= 1, bound to threads (0 when not given: the
/// machine's CPUs); the same help on every command that extracts.
void add_threads_option(CLI::App& cmd, std::size_t& threads);

/// The input options of a scene file (FBX, glTF, Collada), one block with one help on every
/// command that reads motion files: --fps (LoadOptions::fps, also AMC's rate; 0 when not given:
/// the format's default) and --animation (LoadOptions::animation; empty when not given: the first).
void add_scene_input_options(CLI::App& cmd, double& fps, std::string& animation);

/// A percentage in (0, 100] (--ratio): 0 keys is no budget; help shows "PCT in (0, 100]".
CLI::Validator percent_above_zero();

}  // namespace keypose::cli
