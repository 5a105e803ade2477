#pragma once
// Internal to keypose: asking for transparent huge pages on a large buffer before it is first
// written. A fresh page costs a page fault on its first touch (~15 us each on the development VM,
// docs/results.md "Speed"); with Linux's THP in "madvise" mode a 2 MB page is mapped per fault
// instead of 4 KB. Only the 2 MB-aligned part inside the buffer is advised (and the 2 MB pages the
// buffer starts and ends in when no more than malloc's own header lies beyond it there), so
// nothing outside the allocation changes but those few bytes' huge-page advice; where THP is off
// (or not Linux) this does nothing. The advice is a property of those pages alone, not a
// process-wide setting.
//
// reserve_on_huge_pages sizes a new buffer so that all of it can be on huge pages: glibc serves a
// large block with an mmap of the block plus its header rounded up to 4 KB, and Linux (6.7 and
// later; 6.18 on the development VM) places an anonymous mapping whose length is a multiple of
// 2 MB on a 2 MB boundary. A
// capacity that fills whole 2 MB pages but for the header's bytes gives such a mapping, with the
// buffer 16 bytes past its boundary; without it, the first 4 KB pages up to the buffer's first
// boundary (up to 2 MB, 512 page faults) stay small. malloc writes its header into the first
// page before the advice, so that page is collapsed into a huge page (MADV_COLLAPSE). A block
// that malloc takes from its heap instead (its mmap threshold rises once a mapped block is freed)
// gets the aligned middle as before.

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace keypose::detail {

inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
// What glibc puts before a block it maps (its chunk header: 16 bytes on 64-bit), with room to spare.
inline constexpr std::size_t kMallocHeaderBytes = 64;

#if defined(__linux__) && defined(MADV_HUGEPAGE)
#if defined(MADV_COLLAPSE)
inline constexpr int kMadviseCollapse = MADV_COLLAPSE;
#else
inline constexpr int kMadviseCollapse = 25;  // Linux's MADV_COLLAPSE (uapi, 6.1), not in older C headers
#endif
#endif

inline void advise_huge_pages(const void* data, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (data == nullptr || bytes + 2 * kMallocHeaderBytes < kHugePageBytes) return;
  const auto start = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t below = start & ~(std::uintptr_t{kHugePageBytes} - 1);
  // The page the buffer starts in, when only malloc's header lies before it in that page.
  const std::uintptr_t begin =
      start - below <= kMallocHeaderBytes ? below : below + std::uintptr_t{kHugePageBytes};
  // Likewise the page it ends in when it ends within twice that of the page's end: the capacity
  // of huge_page_capacity (header, plus less than one element).
  const std::uintptr_t end = (start + bytes + 2 * kMallocHeaderBytes) & ~(std::uintptr_t{kHugePageBytes} - 1);
  if (end <= begin) return;
  // NOLINTNEXTLINE(performance-no-int-to-ptr): madvise takes the page-aligned address computed above
  (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  // malloc has written its header into the page the buffer starts in, so that 2 MB is mapped in
  // 4 KB pages already and would take 511 more faults: turn it into a huge page now (Linux 6.1
  // and later; elsewhere madvise refuses and nothing changes). It may compact memory to find one.
  // NOLINTNEXTLINE(performance-no-int-to-ptr): as above
  if (begin == below) (void)madvise(reinterpret_cast<void*>(begin), kHugePageBytes, kMadviseCollapse);
#else
  (void)data;
  (void)bytes;
#endif
}

// Below this a buffer is sized as asked: glibc's default mmap threshold (128 KB), under which it
// serves blocks from its heap's 4 KB pages anyway. From it on a buffer takes whole 2 MB pages:
// up to 16 times the memory asked for, but the first touch costs a fault per 2 MB, and the room
// left over lets a longer file reuse it. With the threshold at 1 MB, the spares of 128 KB-1 MB
// (the foot contacts' chains and world positions, the position error's distances) were mapped in
// 4 KB pages and outgrown by the next larger file: a first pass over the 25 CMU files from Python
// took 1 589 page faults, 210 from 128 KB on, peak RSS +0.8 MB (`bench/read_extract_all.py
// --passes 2`; issue 29, docs/results.md "Whole processes").
inline constexpr std::size_t kSmallestOnHugePagesBytes = std::size_t{128} << 10;

// Elements of size bytes each that fill whole 2 MB pages but for malloc's header, at least n; n
// itself when the buffer is below kSmallestOnHugePagesBytes.
inline std::size_t huge_page_capacity(std::size_t n, std::size_t size) noexcept {
  const std::size_t bytes = n * size;
  if (size == 0 || bytes < kSmallestOnHugePagesBytes) return n;
  const std::size_t pages = (bytes + kMallocHeaderBytes + kHugePageBytes - 1) / kHugePageBytes;
  return (pages * kHugePageBytes - kMallocHeaderBytes) / size;
}

// An empty vector's storage for at least n elements, on huge pages where the system gives them.
template <typename T>
void reserve_on_huge_pages(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return;
  v.reserve(huge_page_capacity(n, sizeof(T)));
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace keypose::detail
