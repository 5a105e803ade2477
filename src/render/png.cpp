// SVG -> PNG through rsvg-convert (Debian librsvg2-bin): a renderer that every Debian machine can
// install, instead of a rasteriser of our own.

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "keypose/render.h"

extern char** environ;

namespace keypose {

namespace {

// Runs argv[0] (looked up on PATH) with stdout and stderr sent to /dev/null; the exit status,
// or -1 when it cannot be started.
int run_quiet(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

bool have_rsvg_convert() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::string_view rest(path);
  while (true) {
    const std::size_t colon = rest.find(':');
    const std::string dir(rest.substr(0, colon));
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/rsvg-convert";
    if (::access(candidate.c_str(), X_OK) == 0) return true;
    if (colon == std::string_view::npos) return false;
    rest.remove_prefix(colon + 1);
  }
}

Result<void> svg_to_png(const std::string& svg_path, const std::string& png_path) {
  if (!have_rsvg_convert()) {
    return fail(ErrorCode::kIo, png_path, 0, 0,
                "rsvg-convert not found on PATH (install the Debian package librsvg2-bin)");
  }
  // Written beside the target and renamed, so a failed conversion never leaves half a PNG.
  const std::string tmp = png_path + ".tmp-keypose";
  const int status =
      run_quiet({"rsvg-convert", "--format=png", "--background-color=white", "--output=" + tmp, svg_path});
  std::error_code ec;
  if (status != 0) {
    std::filesystem::remove(tmp, ec);
    return fail(ErrorCode::kIo, png_path, 0, 0,
                fmt::format("rsvg-convert could not convert the drawing (exit status {})", status));
  }
  std::filesystem::rename(tmp, png_path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return fail(ErrorCode::kIo, png_path, 0, 0, "cannot rename the PNG into place: " + ec.message());
  }
  return {};
}

}  // namespace keypose
