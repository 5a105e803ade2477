// Workspace: spare buffers kept from one file to the next (keypose/workspace.h).

#include "keypose/workspace.h"

#include <algorithm>
#include <utility>

#include "core/huge_pages.h"
#include "keypose/pipeline.h"

namespace keypose {

Workspace::Workspace() {
  spares_.reserve(kMaxSpares + 1);
  point_spares_.reserve(kMaxPointSpares + 1);
}

Workspace::~Workspace() = default;

namespace {

// The smallest spare with room for n elements, moved out of spares and cleared; none: empty.
template <typename T>
std::vector<T> take_smallest_fit(std::vector<std::vector<T>>& spares, std::size_t n) {
  auto best = spares.end();
  for (auto it = spares.begin(); it != spares.end(); ++it) {
    if (it->capacity() >= n && (best == spares.end() || it->capacity() < best->capacity())) best = it;
  }
  if (best == spares.end()) return {};
  std::vector<T> out = std::move(*best);
  spares.erase(best);
  out.clear();
  return out;
}

// Keeps values' storage among spares; beyond max_spares the smallest is moved to dropped (freed by
// the caller after its lock is released). spares has room for max_spares + 1: never reallocates.
template <typename T>
void keep_spare(std::vector<std::vector<T>>& spares, std::vector<T>&& values, std::size_t max_spares,
                std::vector<T>& dropped) noexcept {
  spares.push_back(std::move(values));
  values = {};
  if (spares.size() > max_spares) {
    const auto smallest = std::min_element(spares.begin(), spares.end(), [](const auto& a, const auto& b) {
      return a.capacity() < b.capacity();
    });
    dropped = std::move(*smallest);
    spares.erase(smallest);
  }
}

}  // namespace

std::vector<double> Workspace::take_values(std::size_t n) {
  {
    const std::lock_guard lock(mutex_);
    std::vector<double> spare = take_smallest_fit(spares_, n);
    if (spare.capacity() >= n && spare.capacity() > 0) return spare;
  }
  // None is large enough: a new buffer, huge pages asked for before its first touch
  // (huge_pages.h). The spares too small stay: freeing the largest of them on a miss was measured
  // and left out (docs/results.md, "Whole processes"): 90 page faults per file instead of 70 in a
  // loop over the CMU files, because a smaller file had taken the spare a larger one then missed.
  std::vector<double> fresh;
  detail::reserve_on_huge_pages(fresh, n);
  return fresh;
}

void Workspace::give_back(std::vector<double>&& values) noexcept {
  if (values.capacity() == 0) return;
  std::vector<double> dropped;  // freed after the lock is released
  const std::lock_guard lock(mutex_);
  keep_spare(spares_, std::move(values), kMaxSpares, dropped);
}

std::vector<Vec3> Workspace::take_points(std::size_t n) {
  {
    const std::lock_guard lock(mutex_);
    std::vector<Vec3> spare = take_smallest_fit(point_spares_, n);
    if (spare.capacity() >= n && spare.capacity() > 0) return spare;
  }
  std::vector<Vec3> fresh;
  detail::reserve_on_huge_pages(fresh, n);
  return fresh;
}

void Workspace::give_back(std::vector<Vec3>&& points) noexcept {
  if (points.capacity() == 0) return;
  std::vector<Vec3> dropped;  // freed after the lock is released
  const std::lock_guard lock(mutex_);
  keep_spare(point_spares_, std::move(points), kMaxPointSpares, dropped);
}

void Workspace::give_back(Motion&& motion) noexcept {
  give_back(std::move(motion.values));
  motion.frames = 0;
}

void Workspace::give_back(Extraction&& extraction) noexcept {
  give_back(std::move(extraction.analysed));
  give_back(std::move(extraction.features.values));
  extraction.features.rows = 0;
  give_back(std::move(extraction.reconstructed));
}

std::vector<std::uint32_t> Workspace::take_counts(std::size_t n) {
  std::vector<std::uint32_t> out;
  {
    const std::lock_guard lock(mutex_);
    out = std::move(counts_);
    counts_ = {};
  }
  out.assign(n, 0);  // in the kept storage when it has room
  return out;
}

void Workspace::give_back(std::vector<std::uint32_t>&& counts) noexcept {
  const std::lock_guard lock(mutex_);
  if (counts.capacity() > counts_.capacity()) std::swap(counts_, counts);
  counts = {};  // the smaller of the two, freed under the lock: a 64 KB heap block, no unmapping
}

std::string Workspace::take_text(std::size_t bytes) {
  std::string out;
  {
    const std::lock_guard lock(mutex_);
    out = std::move(text_);
    text_ = {};
  }
  out.clear();
  if (out.capacity() < bytes) {
    out = {};
    // reserve(c) allocates c + 1 bytes (the terminating null): whole huge pages but the header.
    out.reserve(detail::huge_page_capacity(bytes + 1, 1) - 1);
    detail::advise_huge_pages(out.data(), out.capacity());
  }
  return out;
}

void Workspace::give_back(std::string&& text) noexcept {
  const std::lock_guard lock(mutex_);
  if (text.capacity() > text_.capacity()) std::swap(text_, text);
  text = {};
}

std::size_t Workspace::spare_count() const {
  const std::lock_guard lock(mutex_);
  return spares_.size() + point_spares_.size() + (counts_.capacity() > 0 ? 1 : 0);
}

std::size_t Workspace::spare_bytes() const {
  const std::lock_guard lock(mutex_);
  std::size_t bytes = text_.capacity() + counts_.capacity() * sizeof(std::uint32_t);
  for (const auto& s : spares_) bytes += s.capacity() * sizeof(double);
  for (const auto& s : point_spares_) bytes += s.capacity() * sizeof(Vec3);
  return bytes;
}

}  // namespace keypose
