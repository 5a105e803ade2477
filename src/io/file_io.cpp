#include <fcntl.h>
#include <fmt/format.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>
#include <climits>
#include <csignal>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <optional>
#include <random>
#include <system_error>

#include "keypose/io.h"

#include "core/stage_storage.h"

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
    if (n == 0) errno = EIO;  // no progress and no error: never a stale errno in the message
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

Result<std::string> read_regular_file(const fs::path& path, std::size_t max_bytes, bool text,
                                      std::string&& storage = {}) {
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
  std::string data = std::move(storage);
  data.clear();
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

Result<std::string> detail::read_text_file_into(const fs::path& path, std::size_t max_bytes,
                                                std::string&& storage) {
  return read_regular_file(path, max_bytes, true, std::move(storage));
}

Result<std::string> read_stream(int fd, std::string_view name, std::size_t max_bytes) {
  return read_any_stream(fd, name, max_bytes, false);
}

Result<std::string> read_text_stream(int fd, std::string_view name, std::size_t max_bytes) {
  return read_any_stream(fd, name, max_bytes, true);
}

namespace {

// 64 random bits from the kernel (getrandom), for names no one can guess.
std::uint64_t random_bits() {
  std::uint64_t v = 0;
  if (::getrandom(&v, sizeof v, 0) == static_cast<ssize_t>(sizeof v)) return v;
  std::random_device rd;  // getrandom unavailable (an old kernel): the library's own source
  return (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
}

// A fresh name for a temporary in dir (kTemporaryPrefix, io.h).
fs::path temporary_name(const fs::path& dir) {
  return dir / fmt::format("{}{}-{:08x}-{:016x}.tmp", kTemporaryPrefix, static_cast<long>(::getpid()),
                           temporary_host_tag(), random_bits());
}

struct Temporary {
  fs::path path;
  int fd = -1;
};

// The one place that creates a temporary: exclusively, never through a link, readable by the owner
// alone until its content is complete; a new random name when one is taken. errno of the failing
// open in the message.
Result<Temporary> create_temporary(const fs::path& dir, const fs::path& for_path) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path name = temporary_name(dir);
    const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd >= 0) return Temporary{std::move(name), fd};
    if (errno != EEXIST) {
      return fail(
          ErrorCode::kIo, for_path.string(), 0, 0,
          fmt::format("cannot create a temporary file in {}: {}", dir.string(), std::strerror(errno)));
    }
  }
  return fail(ErrorCode::kIo, for_path.string(), 0, 0,
              fmt::format("cannot create a temporary file in {}: 100 random names taken", dir.string()));
}

// The process's file mode creation mask, read without changing it (umask() would, for every
// thread at once): the "Umask:" line of /proc/self/status; 022 where that is not available.
mode_t current_umask() {
  auto status = read_file("/proc/self/status", std::size_t{1} << 20);
  if (status) {
    const std::size_t at = status->find("\nUmask:");
    if (at != std::string::npos) {
      const std::string_view rest = std::string_view(*status).substr(at + 7);
      unsigned mask = 0;
      std::size_t i = 0;
      while (i < rest.size() && (rest[i] == ' ' || rest[i] == '\t')) ++i;
      const std::size_t first = i;
      while (i < rest.size() && rest[i] >= '0' && rest[i] <= '7')
        mask = mask * 8 + static_cast<unsigned>(rest[i++] - '0');
      if (i > first) return static_cast<mode_t>(mask & 0777);
    }
  }
  return 022;
}

// Parses decimal or hex digits of s (all of it, at least one); nullopt otherwise.
std::optional<std::uint64_t> parse_digits(std::string_view s, int base, std::size_t max_digits) {
  if (s.empty() || s.size() > max_digits) return std::nullopt;
  std::uint64_t v = 0;
  for (char c : s) {
    int d = 0;
    if (c >= '0' && c <= '9') {
      d = c - '0';
    } else if (base == 16 && c >= 'a' && c <= 'f') {
      d = c - 'a' + 10;
    } else {
      return std::nullopt;
    }
    if (d >= base) return std::nullopt;
    v = v * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(d);
  }
  return v;
}

// True when the process with this id started more than a second after `modified` (seconds since
// 1970): the id was taken again, so the process that wrote a file at `modified` is gone. From
// /proc/PID/stat (start time in clock ticks after boot, field 22) and the boot time (/proc/stat,
// btime); false when either cannot be read.
bool started_after(long pid, std::int64_t modified) {
  auto stat_line = read_file(fmt::format("/proc/{}/stat", pid), std::size_t{1} << 16);
  auto system = read_file("/proc/stat", std::size_t{1} << 22);
  if (!stat_line || !system) return false;
  // The command name (field 2) is in parentheses and may hold spaces: count fields after the last ')'.
  const std::size_t close = stat_line->rfind(')');
  if (close == std::string::npos) return false;
  std::string_view rest = std::string_view(*stat_line).substr(close + 1);
  std::optional<std::uint64_t> start_ticks;
  for (int field = 3; field <= 22; ++field) {
    while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
    const std::size_t end = std::min(rest.find(' '), rest.size());
    if (field == 22) start_ticks = parse_digits(rest.substr(0, end), 10, 20);
    rest.remove_prefix(end);
  }
  const std::size_t at = system->find("\nbtime ");
  if (!start_ticks || at == std::string::npos) return false;
  std::string_view btime = std::string_view(*system).substr(at + 7);
  btime = btime.substr(0, std::min(btime.find('\n'), btime.size()));
  const auto boot = parse_digits(btime, 10, 20);
  const long ticks_per_second = ::sysconf(_SC_CLK_TCK);
  if (!boot || ticks_per_second <= 0) return false;
  const auto started =
      static_cast<std::int64_t>(*boot + *start_ticks / static_cast<std::uint64_t>(ticks_per_second));
  return started > modified + 1;
}

}  // namespace

std::uint32_t temporary_host_tag() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  std::uint32_t h = 2166136261u;  // FNV-1a, 32 bits
  for (const char* p = host; *p != '\0'; ++p) {
    h ^= static_cast<unsigned char>(*p);
    h *= 16777619u;
  }
  return h;
}

std::optional<TemporaryOwner> temporary_owner(std::string_view name) {
  if (!name.starts_with(kTemporaryPrefix) || !name.ends_with(".tmp")) return std::nullopt;
  name.remove_prefix(kTemporaryPrefix.size());
  name.remove_suffix(4);
  const std::size_t dash1 = name.find('-');
  if (dash1 == std::string_view::npos) return std::nullopt;
  const std::size_t dash2 = name.find('-', dash1 + 1);
  if (dash2 == std::string_view::npos) return std::nullopt;
  const auto pid = parse_digits(name.substr(0, dash1), 10, 10);
  const std::string_view host = name.substr(dash1 + 1, dash2 - dash1 - 1);
  const std::string_view random = name.substr(dash2 + 1);
  const auto host_tag = host.size() == 8 ? parse_digits(host, 16, 8) : std::nullopt;
  if (!pid || *pid == 0 || *pid > 0x7fffffff || !host_tag || random.size() != 16 ||
      !parse_digits(random, 16, 16))
    return std::nullopt;
  return TemporaryOwner{static_cast<long>(*pid), static_cast<std::uint32_t>(*host_tag)};
}

Result<std::size_t> remove_abandoned_temporaries(const fs::path& dir) {
  std::error_code ec;
  const std::uint32_t host = temporary_host_tag();
  const long self = static_cast<long>(::getpid());
  std::size_t removed = 0;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const auto owner = temporary_owner(it->path().filename().string());
    if (!owner || owner->host != host || owner->pid == self) continue;
    struct stat st{};
    if (::lstat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;  // never a link
    // kill(pid, 0) fails with ESRCH only when no process has that id: the writer is gone. A live
    // process with the id is the writer unless it started after the file was last written (the
    // id taken again). EPERM (another user's process) counts as live.
    const bool gone = ::kill(static_cast<pid_t>(owner->pid), 0) != 0 && errno == ESRCH;
    if (!gone && !started_after(owner->pid, static_cast<std::int64_t>(st.st_mtim.tv_sec))) continue;
    if (::unlink(it->path().c_str()) == 0) ++removed;
  }
  if (ec)
    return fail(ErrorCode::kIo, dir.string(), 0, 0, fmt::format("cannot read folder: {}", ec.message()));
  return removed;
}

fs::path output_identity(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) p = path;
  // Where a write lands: through links (as write_file_atomic goes), also a dangling one.
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st{};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) break;
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) break;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  const fs::path name = p.filename();
  if (name.empty() || name == "." || name == "..") {  // a folder: its own real path
    const fs::path r = fs::weakly_canonical(p, ec);
    return ec ? p.lexically_normal() : r;
  }
  char real[PATH_MAX];
  if (::realpath(p.parent_path().c_str(), real) != nullptr) return fs::path(real) / name;
  return p.lexically_normal();
}

bool same_file(const fs::path& a, const fs::path& b) {
  if (output_identity(a) == output_identity(b)) return true;
  struct stat sa{};
  struct stat sb{};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

void OutputTransaction::abandon() noexcept {
  for (const Staged& s : staged_) {
    if (!s.temporary.empty()) ::unlink(s.temporary.c_str());
  }
  staged_.clear();
}

OutputTransaction::~OutputTransaction() { abandon(); }

Result<void> OutputTransaction::stage(const fs::path& path, std::string_view content) {
  for (const Staged& s : staged_) {
    if (same_file(s.path, path)) {
      return fail(ErrorCode::kInvalidArgument, path.string(), 0, 0,
                  fmt::format("names the same file as the output {}", s.path.string()));
    }
  }
  struct stat st{};
  const bool existed = ::stat(path.c_str(), &st) == 0;
  if (existed) {
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
      staged_.push_back({path, path, {}, std::string(content)});
      return {};
    }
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
  auto tmp = create_temporary(dir, path);
  if (!tmp) return std::unexpected(tmp.error());
  // Owned from here: the destructor removes it whatever happens next.
  staged_.push_back({path, target, tmp->path, {}});
  // The final mode: a replaced file keeps its permissions (a rename would otherwise give the
  // temporary's 0600), a new one gets what open(0666) would have given under the umask.
  const mode_t mode = existed ? (st.st_mode & 07777) : (0666 & ~current_umask());
  const bool wrote = write_all(tmp->fd, content);
  const int write_errno = errno;
  const bool moded = wrote && ::fchmod(tmp->fd, mode) == 0;
  const int mode_errno = errno;
  const bool synced = moded && ::fsync(tmp->fd) == 0;
  const int sync_errno = errno;
  const bool closed = ::close(tmp->fd) == 0;
  const int close_errno = errno;
  if (!wrote || !moded || !synced || !closed) {
    const int e = !wrote ? write_errno : !moded ? mode_errno : !synced ? sync_errno : close_errno;
    ::unlink(tmp->path.c_str());
    staged_.pop_back();
    return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("write failed: {}", std::strerror(e)));
  }
  return {};
}

Result<void> OutputTransaction::commit() {
  // Devices and FIFOs first: they cannot be undone, so they go before anything is replaced.
  for (const Staged& s : staged_) {
    if (!s.temporary.empty()) continue;
    if (auto r = write_in_place(s.path, s.in_place); !r) {
      abandon();
      return r;
    }
  }
  // A hard link to each file about to be replaced, to undo its rename should a later one fail.
  struct Undo {
    fs::path backup;  // empty: the target did not exist (undo removes it), or it could not be linked
    bool existed = false;
    bool renamed = false;
  };
  std::vector<Undo> undo(staged_.size());
  auto drop_backups = [&] {
    for (const Undo& u : undo) {
      if (!u.backup.empty()) ::unlink(u.backup.c_str());
    }
  };
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    const Staged& s = staged_[i];
    if (s.temporary.empty()) continue;
    struct stat st{};
    undo[i].existed = ::lstat(s.target.c_str(), &st) == 0;
    if (!undo[i].existed || !S_ISREG(st.st_mode)) continue;
    for (int attempt = 0; attempt < 100; ++attempt) {
      fs::path name = temporary_name(s.target.parent_path());
      if (::link(s.target.c_str(), name.c_str()) == 0) {
        undo[i].backup = std::move(name);
        break;
      }
      if (errno != EEXIST) break;  // a file system without hard links: this one cannot be undone
    }
  }
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    Staged& s = staged_[i];
    if (s.temporary.empty()) continue;
    if (::rename(s.temporary.c_str(), s.target.c_str()) != 0) {
      const int e = errno;
      // Back to before: the outputs renamed so far get their old file, or go.
      for (std::size_t k = 0; k < i; ++k) {
        const Staged& done = staged_[k];
        if (!undo[k].renamed) continue;
        if (!undo[k].backup.empty()) {
          if (::rename(undo[k].backup.c_str(), done.target.c_str()) == 0) undo[k].backup.clear();
        } else if (!undo[k].existed) {
          ::unlink(done.target.c_str());
        }
      }
      drop_backups();
      const std::string failed = s.path.string();
      abandon();
      return fail(ErrorCode::kIo, failed, 0, 0, fmt::format("cannot rename: {}", std::strerror(e)));
    }
    s.temporary.clear();  // in place now: not the destructor's to remove
    undo[i].renamed = true;
  }
  drop_backups();
  staged_.clear();
  return {};
}

Result<void> write_file_atomic(const fs::path& path, std::string_view content) {
  OutputTransaction one;
  if (auto r = one.stage(path, content); !r) return r;
  return one.commit();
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
