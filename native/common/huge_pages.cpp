#include "common/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>

namespace a2b {

void reserve_in_huge_pages(std::vector<float>& buffer, std::size_t count) {
  buffer.reserve(count);
  constexpr uintptr_t kHugePage = uintptr_t(2) << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(buffer.data()) + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(buffer.data() + count)) & ~(kHugePage - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

}  // namespace a2b
