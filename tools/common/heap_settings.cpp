#include "tools/common/heap_settings.h"

#include <cstdlib>  // defines __GLIBC__ where it is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vxp {

void tune_heap_for_rendering() {
#if defined(__GLIBC__)
  // glibc's own starting value; what matters is that it is set (which stops the raising).
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  mallopt(M_TRIM_THRESHOLD, 64 * 1024 * 1024);
#endif
}

}  // namespace vxp
