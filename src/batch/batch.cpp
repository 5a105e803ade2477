// Batch runs: input discovery, result names, shards, and running the files on the library's
// thread pool (include/keypose/batch.h, src/core/thread_pool.h).

#include "keypose/batch.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <numeric>
#include <set>
#include <system_error>

#include "core/thread_pool.h"

namespace keypose {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The key that tells whether two inputs reach the same file: its canonical path, or the path as
// spelled when it cannot be resolved.
std::string identity(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal().string() : c.string();
}

// Label of an input root in the result names: a folder's own name ("cmu" for "../data/cmu/",
// resolved, so "." gets the real name), a file's name.
std::string root_label(const fs::path& input) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(input, ec);
  if (ec) c = input.lexically_normal();
  if (!c.has_filename()) c = c.parent_path();
  std::string label = c.filename().string();
  return label.empty() ? std::string("root") : label;
}

// "cmu" -> "cmu-2"; "02_01.bvh" -> "02_01-2.bvh" (the extension stays last).
std::string numbered(const std::string& label, bool is_file, std::size_t n) {
  const std::size_t dot = is_file ? label.rfind('.') : std::string::npos;
  if (dot == std::string::npos || dot == 0) return fmt::format("{}-{}", label, n);
  return fmt::format("{}-{}{}", label.substr(0, dot), n, label.substr(dot));
}

}  // namespace

namespace {

// content_hash (batch.h), fed in pieces: whole 32-byte blocks go through the four lanes, what is
// left of a piece waits in `pending` for the next one; finish() mixes in the tail and the length.
class ContentHasher {
 public:
  void update(std::string_view bytes) noexcept {
    total_ += bytes.size();
    if (pending_size_ > 0) {
      const std::size_t take = std::min(bytes.size(), kBlock - pending_size_);
      std::memcpy(pending_ + pending_size_, bytes.data(), take);
      pending_size_ += take;
      bytes.remove_prefix(take);
      if (pending_size_ < kBlock) return;
      block(std::string_view(pending_, kBlock));
      pending_size_ = 0;
    }
    while (bytes.size() >= kBlock) {
      block(bytes.substr(0, kBlock));
      bytes.remove_prefix(kBlock);
    }
    std::memcpy(pending_, bytes.data(), bytes.size());
    pending_size_ = bytes.size();
  }

  std::uint64_t finish() const noexcept {
    std::uint64_t h = total_ * kPrime1;
    for (std::uint64_t lane : lanes_) h = std::rotl(h ^ lane, 27) * kPrime1 + kPrime2;
    for (std::size_t i = 0; i < pending_size_; ++i) {  // the tail, FNV-1a style
      h ^= static_cast<unsigned char>(pending_[i]);
      h *= 0x100000001b3ULL;
    }
    // Avalanche: every input bit reaches every output bit.
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return h;
  }

 private:
  static constexpr std::size_t kBlock = 32;
  static constexpr std::uint64_t kPrime1 = 0x9e3779b185ebca87ULL;  // odd, high entropy
  static constexpr std::uint64_t kPrime2 = 0xc2b2ae3d27d4eb4fULL;

  void block(std::string_view p) noexcept {  // exactly kBlock bytes
    for (std::size_t lane = 0; lane < 4; ++lane) {
      std::uint64_t word = 0;
      for (std::size_t b = 0; b < 8; ++b)  // little-endian on every machine (compiles to one load on x86)
        word |= static_cast<std::uint64_t>(static_cast<unsigned char>(p[lane * 8 + b])) << (8 * b);
      lanes_[lane] = std::rotl(lanes_[lane] + word * kPrime2, 31) * kPrime1;
    }
  }

  std::uint64_t lanes_[4] = {kPrime1 + kPrime2, kPrime2, 0, 0 - kPrime1};
  char pending_[kBlock] = {};
  std::size_t pending_size_ = 0;
  std::uint64_t total_ = 0;
};

}  // namespace

std::uint64_t content_hash(std::string_view bytes) noexcept {
  ContentHasher h;
  h.update(bytes);
  return h.finish();
}

Result<InputIdentity> input_identity(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0)
    return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("cannot open: {}", std::strerror(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    return fail(ErrorCode::kIo, path.string(), 0, 0, "is not a regular file");
  InputIdentity id;
  id.size = static_cast<std::uint64_t>(st.st_size);
  id.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
  ContentHasher hasher;
  // On the stack and not zero-filled: a 1 MB vector per file (zeroed, then mapped afresh by
  // glibc once freed) cost a one-job batch 11 page faults per CMU file (issue 29, docs/results.md
  // "Whole processes"); 64 KB reads hash as fast.
  constexpr std::size_t kReadBytes = std::size_t{64} << 10;
  std::array<char, kReadBytes> buf;  // NOLINT(cppcoreguidelines-pro-type-member-init): read() fills it
  while (true) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      return fail(ErrorCode::kIo, path.string(), 0, 0, fmt::format("read error: {}", std::strerror(errno)));
    if (n == 0) break;
    hasher.update(std::string_view(buf.data(), static_cast<std::size_t>(n)));
  }
  id.content_hash = hasher.finish();
  return id;
}

bool is_batch_motion_file(const fs::path& path) {
  const std::string ext = lower(path.extension().string());
  return std::find(kBatchMotionExtensions.begin(), kBatchMotionExtensions.end(), ext) !=
         kBatchMotionExtensions.end();
}

Result<std::vector<BatchInput>> discover_inputs(std::span<const fs::path> inputs) {
  std::vector<BatchInput> out;
  std::set<std::string> seen_files;
  std::set<std::string> labels;
  for (const fs::path& input : inputs) {
    std::error_code ec;
    const fs::file_status st = fs::status(input, ec);
    if (ec || !fs::exists(st)) {
      return fail(ErrorCode::kIo, input.string(), 0, 0, "no such file or folder");
    }
    const bool is_dir = fs::is_directory(st);
    // A unique label per root, so that results of two roots never share a name.
    std::string label = root_label(input);
    for (std::size_t n = 2; labels.contains(label); ++n) label = numbered(root_label(input), !is_dir, n);
    labels.insert(label);

    if (!is_dir) {
      if (seen_files.insert(identity(input)).second) out.push_back({input, label});
      continue;
    }
    std::vector<std::pair<std::string, fs::path>> found;  // (relative generic path, path)
    fs::recursive_directory_iterator it(input, fs::directory_options::none, ec);
    if (ec)
      return fail(ErrorCode::kIo, input.string(), 0, 0, fmt::format("cannot read folder: {}", ec.message()));
    for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      std::error_code fec;
      if (!it->is_regular_file(fec) || !is_batch_motion_file(it->path())) continue;
      found.emplace_back(it->path().lexically_relative(input).generic_string(), it->path());
    }
    if (ec)
      return fail(ErrorCode::kIo, input.string(), 0, 0, fmt::format("cannot read folder: {}", ec.message()));
    std::sort(found.begin(), found.end());
    for (auto& [rel, path] : found) {
      if (seen_files.insert(identity(path)).second) out.push_back({path, label + "/" + rel});
    }
  }
  return out;
}

std::vector<BatchInput> select_shard(std::span<const BatchInput> all, Shard shard) {
  std::vector<BatchInput> out;
  for (std::size_t i = shard.index; i < all.size(); i += shard.count) out.push_back(all[i]);
  return out;
}

std::vector<std::size_t> largest_first_order(std::span<const BatchInput> inputs) {
  std::vector<std::uintmax_t> bytes(inputs.size(), 0);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    std::error_code ec;
    const std::uintmax_t n = fs::file_size(inputs[i].path, ec);
    bytes[i] = ec ? 0 : n;
  }
  std::vector<std::size_t> order(inputs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return bytes[a] > bytes[b]; });
  return order;
}

std::size_t default_jobs() noexcept { return detail::machine_threads(); }

std::size_t threads_per_job(std::size_t threads, std::size_t jobs) noexcept {
  return std::max<std::size_t>(detail::resolve_threads(threads) / std::max<std::size_t>(jobs, 1), 1);
}

void run_parallel(std::size_t count, std::size_t jobs, const std::function<void(std::size_t)>& job,
                  const std::function<void(std::size_t)>& tick, unsigned tick_ms) {
  jobs = std::clamp<std::size_t>(jobs, 1, std::max<std::size_t>(count, 1));
  auto in_order = [&] {
    auto last = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < count; ++i) {
      job(i);
      if (tick && std::chrono::steady_clock::now() - last >= std::chrono::milliseconds(tick_ms)) {
        tick(i + 1);
        last = std::chrono::steady_clock::now();
      }
    }
    if (tick) tick(count);
  };
  if (jobs == 1) return in_order();
  // The calling thread draws the progress while `jobs` workers take the files; when no worker
  // can be started (out of threads or memory), the calling thread does the files itself.
  detail::ThreadPool pool(jobs + 1);
  if (pool.size() == 1) return in_order();
  // Workers take the next index from a shared counter, so a long file does not hold up a queue.
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t done = 0;
  pool.run([&](std::size_t worker) {
    if (worker != 0) {
      for (std::size_t i = next++; i < count; i = next++) {
        job(i);
        {
          const std::lock_guard lock(mutex);
          ++done;
        }
        changed.notify_one();
      }
      return;
    }
    std::unique_lock lock(mutex);
    while (done < count) {
      changed.wait_for(lock, std::chrono::milliseconds(tick_ms));
      if (tick && done < count) {
        const std::size_t now_done = done;
        lock.unlock();
        tick(now_done);
        lock.lock();
      }
    }
  });
  if (tick) tick(count);
}

}  // namespace keypose
