// glibc allocator tuning for frame rendering (see allocator_internal.h).
#include <mutex>

#include "render/allocator_internal.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fasp::render::internal {

void KeepLargeAllocationsInHeap() {
  static std::once_flag once;
  std::call_once(once, [] {
#if defined(__GLIBC__)
    // Assumption: frames are <= 4096×4096 RGBA at 2× (64 MiB); larger blocks still use mmap.
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  });
}

}  // namespace fasp::render::internal
