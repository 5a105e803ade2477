#pragma once
// The --up option of the subcommands that draw the skeleton (render, report): one definition, so
// that its values and help text stay the same in both.

#include <CLI/CLI.hpp>

#include <string>

namespace keypose::cli {

/// Adds --up (y, z or auto; default: value as it is, shown in --help) to cmd, bound to value.
/// The value is checked later by parse_up (keypose/render.h), which gives the usage error.
CLI::Option* add_up_option(CLI::App& cmd, std::string& value);

}  // namespace keypose::cli
