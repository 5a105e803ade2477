#include <fmt/format.h>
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
  std::string data;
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
  for (const auto& input : inputs) {
    std::error_code ec;
    const bool same = fs::exists(output, ec) && fs::equivalent(output, input, ec);
    if (same || fs::weakly_canonical(output, ec) == fs::weakly_canonical(input, ec)) {
      return fail(ErrorCode::kInvalidArgument, output.string(), 0, 0,
                  "refusing to overwrite an input file");
    }
  }
  return {};
}

}  // namespace keypose
