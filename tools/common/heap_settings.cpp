#include "tools/common/heap_settings.h"

#include <cstdlib>  // defines __GLIBC__ where it is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vxp {

void fix_heap_mmap_threshold() {
#if defined(__GLIBC__)
  // glibc's own starting value; what matters is that it is set (which stops the raising).
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
}

}  // namespace vxp
