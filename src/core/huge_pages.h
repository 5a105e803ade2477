#pragma once
// Internal to keypose: asking for transparent huge pages on a large buffer before it is first
// written. A fresh page costs a page fault on its first touch (~15 us each on the development VM,
// docs/results.md "Speed"); with Linux's THP in "madvise" mode a 2 MB page is mapped per fault
// instead of 4 KB. Only the 2 MB-aligned part inside the buffer is advised, so nothing outside it
// changes; where THP is off (or not Linux) this does nothing. The advice is a property of those
// pages alone, not a process-wide setting.

#include <cstddef>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace keypose::detail {

inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;

inline void advise_huge_pages(const void* data, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (data == nullptr || bytes < kHugePageBytes) return;
  const auto start = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (start + kHugePageBytes - 1) & ~(std::uintptr_t{kHugePageBytes} - 1);
  const std::uintptr_t end = (start + bytes) & ~(std::uintptr_t{kHugePageBytes} - 1);
  // NOLINTNEXTLINE(performance-no-int-to-ptr): madvise takes the page-aligned address computed above
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace keypose::detail
