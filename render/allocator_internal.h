// Keeps large per-frame buffers (images, stb's filter buffer, zlib state, llvmpipe's scene
// bins) in the heap instead of returning them to the OS on free: raises glibc's mmap and
// trim thresholds once per process. Without it every frame page-faults megabytes back in,
// which dominated readback and PNG encoding (bench/render_bench.cpp;
// docs/build_and_speed_notes.md). Costs at most ~64-256 MiB of retained free memory.
// No paper equations.
#pragma once

namespace fasp::render::internal {

/// Idempotent and thread-safe; glibc only (a no-op elsewhere).
void KeepLargeAllocationsInHeap();

}  // namespace fasp::render::internal
