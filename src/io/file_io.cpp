#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <system_error>

#include "keypose/io.h"

namespace keypose {

namespace fs = std::filesystem;

Result<std::string> read_file(const fs::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    return fail(ErrorCode::kIo, path.string(), 0, 0, "is a directory, not a file");
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    return fail(ErrorCode::kIo, path.string(), 0, 0,
                fmt::format("cannot open: {}", std::strerror(errno)));
  }
  // The size is known up front for a regular file, so the string is allocated once at its
  // final size: peak memory of a read is the file size, not the 1.5-2x of a growing buffer.
  std::string data;
  struct stat st {};
  if (::fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode)) {
    const auto size = static_cast<std::size_t>(st.st_size);
    if (size > max_bytes) {
      std::fclose(f);
      return fail(ErrorCode::kLimit, path.string(), 0, 0,
                  fmt::format("file is larger than the limit of {} bytes", max_bytes));
    }
    // Read straight into the string's storage: resize() would first zero all of it.
    data.resize_and_overwrite(size, [f](char* p, std::size_t n) { return std::fread(p, 1, n, f); });
  }
  // Pipes and files that grew since fstat: read the rest in chunks.
  char buf[1 << 16];
  while (true) {
    const std::size_t n = std::fread(buf, 1, sizeof buf, f);
    if (n == 0) break;
    if (data.size() + n > max_bytes) {
      std::fclose(f);
      return fail(ErrorCode::kLimit, path.string(), 0, 0,
                  fmt::format("file is larger than the limit of {} bytes", max_bytes));
    }
    data.append(buf, n);
  }
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) return fail(ErrorCode::kIo, path.string(), 0, 0, "read error");
  return data;
}

Result<void> write_file_atomic(const fs::path& path, std::string_view content) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  // A random suffix keeps concurrent writers (batch jobs) from sharing a temporary.
  std::random_device rd;
  const fs::path tmp =
      dir / fmt::format(".{}.tmp{:08x}", path.filename().string(), static_cast<unsigned>(rd()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    return fail(ErrorCode::kIo, path.string(), 0, 0,
                fmt::format("cannot create: {}", std::strerror(errno)));
  }
  const bool wrote = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !flushed || !closed) {
    std::remove(tmp.c_str());
    return fail(ErrorCode::kIo, path.string(), 0, 0, "write failed (disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("cannot rename: {}", ec.message()));
  }
  return {};
}

Result<void> refuse_overwriting_inputs(const fs::path& output, std::span<const fs::path> inputs) {
  // Both tests: equivalent() catches hard links and symlinks to an existing output;
  // weakly_canonical() catches "./a/../a/x" spellings and symlinked folders even when the
  // output does not exist yet. A path that cannot be resolved is compared as written.
  auto resolved = [](const fs::path& p) {
    std::error_code ec;
    fs::path r = fs::weakly_canonical(p, ec);
    return ec ? fs::absolute(p, ec).lexically_normal() : r;
  };
  const fs::path out_resolved = resolved(output);
  for (const auto& input : inputs) {
    std::error_code ec;
    const bool same_file = fs::exists(output, ec) && fs::exists(input, ec) &&
                           fs::equivalent(output, input, ec) && !ec;
    if (same_file || out_resolved == resolved(input)) {
      return fail(ErrorCode::kInvalidArgument, output.string(), 0, 0,
                  fmt::format("refusing to overwrite the input file {}", input.string()));
    }
  }
  return {};
}

}  // namespace keypose
