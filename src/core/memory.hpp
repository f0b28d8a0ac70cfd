#pragma once
// Memory hints for large buffers (private to the library).
#include <cstddef>

namespace dynkern::detail {

// Asks the OS to back the 2 MiB-aligned interior of [data, data + bytes) with
// transparent huge pages (Linux madvise(MADV_HUGEPAGE)); a hint only: it does
// nothing for buffers under 4 MiB, on other systems, or when the kernel
// refuses. Call it on a fresh allocation before its first touch: page faults
// then come 512 times less often, which matters where they are expensive
// (measured in docs/performance.md, "Robot simulator").
void advise_huge_pages(void* data, std::size_t bytes);

}  // namespace dynkern::detail
