#include "granflow/core/memory_reuse.hpp"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace granflow {

void reuse_freed_memory() {
#if defined(__GLIBC__)
  // Fixing either threshold turns off glibc's own adjustment of both, so both are set.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest allowed value on 64-bit
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace granflow
