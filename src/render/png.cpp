// SVG -> PNG through rsvg-convert (Debian librsvg2-bin): a renderer that every Debian machine can
// install, instead of a rasteriser of our own.

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/mman.h>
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

#include "keypose/io.h"
#include "keypose/png.h"

extern char** environ;

namespace keypose {

namespace {

// An anonymous file in memory (memfd): what rsvg-convert reads and writes, so that no name in any
// folder is ever opened for it (no temporary beside the output that a link could redirect).
Result<int> memory_file(const char* label, const std::string& for_path) {
  const int fd = ::memfd_create(label, MFD_CLOEXEC);
  if (fd < 0) {
    return fail(ErrorCode::kIo, for_path, 0, 0,
                fmt::format("cannot create the in-memory file for rsvg-convert: {}", std::strerror(errno)));
  }
  return fd;
}

struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

// Runs argv[0] (looked up on PATH) with stdin and stdout the given descriptors and stderr sent to
// /dev/null; the exit status, or -1 when it cannot be started.
int run_with(const std::vector<std::string>& args, int in_fd, int out_fd) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_fd, STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out_fd, STDOUT_FILENO);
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

Result<std::string> png_from_svg(std::string_view svg, const std::string& png_name) {
  if (!have_rsvg_convert()) {
    return fail(ErrorCode::kIo, png_name, 0, 0,
                "rsvg-convert not found on PATH (install the Debian package librsvg2-bin)");
  }
  auto in = memory_file("keypose-svg", png_name);
  if (!in) return std::unexpected(in.error());
  const FdCloser close_in{*in};
  auto out = memory_file("keypose-png", png_name);
  if (!out) return std::unexpected(out.error());
  const FdCloser close_out{*out};
  for (std::string_view left = svg; !left.empty();) {
    const ssize_t n = ::write(*in, left.data(), left.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : EIO;  // no progress and no error: not a stale errno
      return fail(ErrorCode::kIo, png_name, 0, 0,
                  fmt::format("cannot hand the SVG to rsvg-convert: {}", std::strerror(e)));
    }
    left.remove_prefix(static_cast<std::size_t>(n));
  }
  if (::lseek(*in, 0, SEEK_SET) != 0) {
    return fail(ErrorCode::kIo, png_name, 0, 0,
                fmt::format("cannot hand the SVG to rsvg-convert: {}", std::strerror(errno)));
  }
  const int status = run_with({"rsvg-convert", "--format=png", "--background-color=white"}, *in, *out);
  if (status != 0) {
    return fail(ErrorCode::kIo, png_name, 0, 0, fmt::format("rsvg-convert failed (exit status {})", status));
  }
  if (::lseek(*out, 0, SEEK_SET) != 0) {
    return fail(ErrorCode::kIo, png_name, 0, 0,
                fmt::format("cannot read the PNG of rsvg-convert: {}", std::strerror(errno)));
  }
  return read_stream(*out, png_name);
}

Result<void> svg_to_png(const std::string& svg_path, const std::string& png_path) {
  if (!have_rsvg_convert()) {
    return fail(ErrorCode::kIo, png_path, 0, 0,
                "rsvg-convert not found on PATH (install the Debian package librsvg2-bin)");
  }
  auto svg = read_file(svg_path);
  if (!svg) return std::unexpected(svg.error());
  auto png = png_from_svg(*svg, png_path);
  if (!png) return std::unexpected(png.error());
  return write_file_atomic(png_path, *png);  // whole or not at all
}

}  // namespace keypose
