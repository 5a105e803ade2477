#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <random>
#include <system_error>

#include "keypose/io.h"

namespace keypose {

namespace fs = std::filesystem;

namespace {

// What a file that is not a regular file is, for messages.
const char* file_kind(mode_t mode) noexcept {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::unexpected<Error> too_large(std::string_view name, std::size_t max_bytes) {
  return fail(ErrorCode::kLimit, std::string(name), 0, 0,
              fmt::format("file is larger than the limit of {} bytes", max_bytes));
}

// read() that retries when a signal interrupts it; -1 on a real error.
ssize_t read_some(int fd, char* p, std::size_t n) noexcept {
  ssize_t got = 0;
  do {
    got = ::read(fd, p, n);
  } while (got < 0 && errno == EINTR);
  return got;
}

// The chunk a text file is read in (read_regular_file).
constexpr std::size_t kTextChunk = std::size_t{1} << 20;

// A text file holds no NUL byte: the first one in data[from, end), if any, is refused at its
// line and column (lines counted at '\n', as the readers count them).
Result<void> refuse_nul(std::string_view data, std::size_t from, std::string_view name) {
  const std::size_t at = data.find('\0', from);
  if (at == std::string_view::npos) return {};
  const std::string_view before = data.substr(0, at);
  const auto line = static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n')) + 1;
  const std::size_t line_start = before.rfind('\n') == std::string_view::npos ? 0 : before.rfind('\n') + 1;
  const auto clamp32 = [](std::size_t v) {
    return static_cast<std::uint32_t>(std::min<std::size_t>(v, std::numeric_limits<std::uint32_t>::max()));
  };
  return fail(
      ErrorCode::kSyntax, std::string(name), clamp32(line), clamp32(at - line_start + 1),
      fmt::format("a NUL byte (byte {} of the input): a motion or skeleton file is text and holds none "
                  "(nothing after it is read)",
                  at + 1));
}

// Appends what is left to read from fd to data, refusing more than max_bytes in all; with text,
// stops at the first NUL byte (refuse_nul).
Result<void> read_rest(int fd, std::string& data, std::size_t max_bytes, std::string_view name,
                       bool text = false) {
  char buf[1 << 16];
  while (true) {
    const ssize_t n = read_some(fd, buf, sizeof buf);
    if (n < 0) {
      return fail(ErrorCode::kIo, std::string(name), 0, 0,
                  fmt::format("read error: {}", std::strerror(errno)));
    }
    if (n == 0) return {};
    const auto got = static_cast<std::size_t>(n);
    if (text && std::memchr(buf, '\0', got) != nullptr) {
      data.append(buf, got);
      return refuse_nul(data, data.size() - got, name);
    }
    if (data.size() + got > max_bytes) return too_large(name, max_bytes);
    data.append(buf, got);
  }
}

// Writes all of content to fd, retrying short writes and interruptions.
bool write_all(int fd, std::string_view content) noexcept {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

// A device or FIFO is written in place, as a shell's '>' does: no temporary, no rename (which
// would replace the node itself with a regular file).
Result<void> write_in_place(const fs::path& path, std::string_view content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    return fail(ErrorCode::kIo, path.string(), 0, 0,
                fmt::format("cannot open for writing: {}", std::strerror(errno)));
  }
  const bool wrote = write_all(fd, content);
  const int write_errno = errno;
  const bool closed = ::close(fd) == 0;
  if (!wrote || !closed) {
    return fail(ErrorCode::kIo, path.string(), 0, 0,
                fmt::format("write failed: {}", std::strerror(wrote ? errno : write_errno)));
  }
  return {};
}

// The file a write to path lands in: path itself, or, through symbolic links, the file they
// lead to, so that a link stays a link and its target gets the content. Error when the links
// loop.
Result<fs::path> follow_links(const fs::path& path) {
  fs::path target = path;
  for (int hops = 0;; ++hops) {
    struct stat st{};
    if (::lstat(target.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return target;
    if (hops == 40) return fail(ErrorCode::kIo, path.string(), 0, 0, "too many levels of symbolic links");
    std::error_code ec;
    const fs::path link = fs::read_symlink(target, ec);
    if (ec)
      return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("cannot read the link: {}", ec.message()));
    target = link.is_absolute() ? link : target.parent_path() / link;
  }
}

}  // namespace

namespace {

Result<std::string> read_regular_file(const fs::path& path, std::size_t max_bytes, bool text) {
  const std::string name = path.string();
  // Check the kind before opening: opening a FIFO for reading blocks until someone writes to it,
  // and a device such as /dev/zero never ends.
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) {
    return fail(ErrorCode::kIo, name, 0, 0, fmt::format("cannot open: {}", std::strerror(errno)));
  }
  if (S_ISDIR(st.st_mode)) return fail(ErrorCode::kIo, name, 0, 0, "is a directory, not a file");
  if (!S_ISREG(st.st_mode)) {
    return fail(ErrorCode::kIo, name, 0, 0,
                fmt::format("is {}, not a regular file (keypose reads files, or standard input as \"-\")",
                            file_kind(st.st_mode)));
  }
  // O_NONBLOCK: should a FIFO replace the file between stat and open, the open does not block
  // (and the check below refuses it); reads of a regular file ignore the flag.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return fail(ErrorCode::kIo, name, 0, 0, fmt::format("cannot open: {}", std::strerror(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    return fail(ErrorCode::kIo, name, 0, 0, "is not a regular file (it changed while being opened)");
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > max_bytes) return too_large(name, max_bytes);
  std::string data;
  try {
    // The size is known up front, so the string is allocated once at its final size: peak memory
    // of a read is the file size, not the 1.5-2x of a growing buffer. Read straight into the
    // string's storage: resize() would first zero all of it.
    // Text is read in chunks of kTextChunk, each checked for a NUL byte, so that a file of text
    // followed by zeros (or nothing but zeros) is refused at its first zero: the pages of the
    // string after it are never touched.
    bool nul = false;
    data.resize_and_overwrite(size, [fd, text, &nul](char* p, std::size_t n) {
      std::size_t done = 0;
      while (done < n) {
        const std::size_t want = text ? std::min(n - done, kTextChunk) : n - done;
        const ssize_t got = read_some(fd, p + done, want);
        if (got <= 0) break;  // an error is seen again by read_rest below; 0: the file shrank
        const bool has_nul = text && std::memchr(p + done, '\0', static_cast<std::size_t>(got)) != nullptr;
        done += static_cast<std::size_t>(got);
        if (has_nul) {
          nul = true;
          break;
        }
      }
      return done;
    });
    if (nul) return std::unexpected(refuse_nul(data, 0, name).error());
    // A file that grew since fstat: read the rest in chunks.
    if (auto r = read_rest(fd, data, max_bytes, name, text); !r) return std::unexpected(r.error());
  } catch (const std::bad_alloc&) {
    return fail(ErrorCode::kLimit, name, 0, 0, fmt::format("out of memory reading {} bytes", size));
  }
  return data;
}

Result<std::string> read_any_stream(int fd, std::string_view name, std::size_t max_bytes, bool text) {
  std::string data;
  try {
    if (auto r = read_rest(fd, data, max_bytes, name, text); !r) return std::unexpected(r.error());
  } catch (const std::bad_alloc&) {
    return fail(ErrorCode::kLimit, std::string(name), 0, 0,
                fmt::format("out of memory after {} bytes", data.size()));
  }
  return data;
}

}  // namespace

Result<std::string> read_file(const fs::path& path, std::size_t max_bytes) {
  return read_regular_file(path, max_bytes, false);
}

Result<std::string> read_text_file(const fs::path& path, std::size_t max_bytes) {
  return read_regular_file(path, max_bytes, true);
}

Result<std::string> read_stream(int fd, std::string_view name, std::size_t max_bytes) {
  return read_any_stream(fd, name, max_bytes, false);
}

Result<std::string> read_text_stream(int fd, std::string_view name, std::size_t max_bytes) {
  return read_any_stream(fd, name, max_bytes, true);
}

Result<void> write_file_atomic(const fs::path& path, std::string_view content) {
  struct stat st{};
  const bool existed = ::stat(path.c_str(), &st) == 0;
  if (existed) {
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return write_in_place(path, content);
    if (!S_ISREG(st.st_mode)) {
      return fail(ErrorCode::kIo, path.string(), 0, 0,
                  fmt::format("is {}; keypose writes regular files, character devices and FIFOs only",
                              file_kind(st.st_mode)));
    }
  }
  std::error_code ec;
  // The file the content goes to: an existing file's real path (through links, also the
  // /proc/self/fd/N links of a shell redirection), or the end of a dangling link's chain.
  fs::path target;
  if (existed) {
    target = fs::canonical(path, ec);
    if (ec) return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("cannot resolve: {}", ec.message()));
  } else {
    auto followed = follow_links(path);
    if (!followed) return std::unexpected(followed.error());
    target = std::move(*followed);
  }
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // A random suffix keeps concurrent writers (batch jobs) from sharing a temporary.
  std::random_device rd;
  const fs::path tmp =
      dir / fmt::format(".{}.tmp{:08x}", target.filename().string(), static_cast<unsigned>(rd()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("cannot create: {}", std::strerror(errno)));
  }
  // The replaced file keeps its permissions (a rename would otherwise give the new default ones).
  if (existed) (void)::fchmod(fd, st.st_mode & 07777);
  const bool wrote = write_all(fd, content);
  const int write_errno = errno;
  const bool synced = wrote && ::fsync(fd) == 0;
  const int sync_errno = errno;
  const bool closed = ::close(fd) == 0;
  if (!wrote || !synced || !closed) {
    const int e = !wrote ? write_errno : !synced ? sync_errno : errno;
    ::unlink(tmp.c_str());
    return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("write failed: {}", std::strerror(e)));
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    ::unlink(tmp.c_str());
    return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("cannot rename: {}", ec.message()));
  }
  return {};
}

// Three bytes make four characters of 6 bits each; a last group of one or two bytes is padded
// with '='.
std::string base64_encode(std::string_view data) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= data.size(); i += 3) {
    const auto v = (static_cast<std::uint32_t>(static_cast<unsigned char>(data[i])) << 16) |
                   (static_cast<std::uint32_t>(static_cast<unsigned char>(data[i + 1])) << 8) |
                   static_cast<std::uint32_t>(static_cast<unsigned char>(data[i + 2]));
    for (int s = 18; s >= 0; s -= 6) out.push_back(kAlphabet[(v >> s) & 63]);
  }
  const std::size_t rest = data.size() - i;
  if (rest > 0) {
    std::uint32_t v = static_cast<std::uint32_t>(static_cast<unsigned char>(data[i])) << 16;
    if (rest == 2) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(data[i + 1])) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

}  // namespace keypose
