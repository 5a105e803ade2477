// Workspace: spare buffers kept from one file to the next (keypose/workspace.h).

#include "keypose/workspace.h"

#include <algorithm>
#include <utility>

#include "core/huge_pages.h"
#include "keypose/pipeline.h"

namespace keypose {

Workspace::Workspace() { spares_.reserve(kMaxSpares + 1); }

Workspace::~Workspace() = default;

std::vector<double> Workspace::take_values(std::size_t n) {
  {
    const std::lock_guard lock(mutex_);
    auto best = spares_.end();
    for (auto it = spares_.begin(); it != spares_.end(); ++it) {
      if (it->capacity() >= n && (best == spares_.end() || it->capacity() < best->capacity())) best = it;
    }
    if (best != spares_.end()) {
      std::vector<double> out = std::move(*best);
      spares_.erase(best);
      out.clear();
      return out;
    }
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
  spares_.push_back(std::move(values));  // never reallocates: reserved for kMaxSpares + 1
  values = {};
  if (spares_.size() > kMaxSpares) {
    const auto smallest = std::min_element(spares_.begin(), spares_.end(), [](const auto& a, const auto& b) {
      return a.capacity() < b.capacity();
    });
    dropped = std::move(*smallest);
    spares_.erase(smallest);
  }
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
  return spares_.size();
}

std::size_t Workspace::spare_bytes() const {
  const std::lock_guard lock(mutex_);
  std::size_t bytes = text_.capacity();
  for (const auto& s : spares_) bytes += s.capacity() * sizeof(double);
  return bytes;
}

}  // namespace keypose
