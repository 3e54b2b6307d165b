#pragma once
/// \file
/// Process-wide allocator setting for programs that render and detect frame
/// after frame (the hybridnav program, the benchmarks).
#include <malloc.h>

namespace hybridnav::app {

/// Keeps freed blocks of up to 32 MB in the heap instead of returning them to
/// the kernel. Every video epoch allocates and frees the same frame-sized
/// buffers (the renderer's and Mesa's, the detector's working images: 4 to
/// 33 MB each at 1280 x 1024 to 1920 x 1080). glibc serves blocks above its
/// mmap threshold by mmap and trims the heap top above its trim threshold, so
/// each epoch page-faulted every buffer in again: measured on a 2-core VM, a
/// 1920 x 1080 cold detection 98-132 ms -> 6-7 ms of CPU, a 4x MSAA frame
/// 63 -> 54.5 ms (docs/detector.md#speed, docs/renderer.md#speed). The memory
/// kept is what a run's largest epoch used. glibc only; elsewhere a no-op.
inline void keepFreedFrameMemory() {
#ifdef M_MMAP_THRESHOLD
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest (DEFAULT_MMAP_THRESHOLD_MAX on 64 bits)
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
}

}  // namespace hybridnav::app
