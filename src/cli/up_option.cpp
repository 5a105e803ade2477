// --up for render and report (up_option.h).

#include "up_option.h"

namespace keypose::cli {

CLI::Option* add_up_option(CLI::App& cmd, std::string& value) {
  return cmd
      .add_option("--up", value,
                  "Up axis of the skeleton: y, z, or auto (from the rest pose, docs/conventions.md; a "
                  "warning and +Y when it cannot decide)")
      ->capture_default_str();
}

}  // namespace keypose::cli
