// fix_heap_mmap_threshold (vxp render, vxp bench): after it, a large block freed does not make the next large
// block come from the heap. Checked through glibc's own count of mapped blocks.
#include <gtest/gtest.h>

#include <cstdlib>

#include "sanitizers.h"
#include "tools/common/heap_settings.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vxp::test {
namespace {

// ASan replaces glibc's allocator.
#if defined(__GLIBC__) && !defined(VXP_UNDER_ASAN)
#define VXP_GLIBC_MALLOC 1
#else
#define VXP_GLIBC_MALLOC 0
#endif

#if VXP_GLIBC_MALLOC
// Frees a mapped 8 MiB block, then says whether a 4 MiB one is mapped too (true) or taken from the heap (false).
bool large_block_mapped_after_a_larger_one_was_freed() {
  void* first = std::malloc(8 << 20);
  static_cast<volatile char*>(first)[0] = 1;
  std::free(first);
  const std::size_t mapped = mallinfo2().hblks;
  void* second = std::malloc(4 << 20);
  static_cast<volatile char*>(second)[0] = 1;
  const bool result = mallinfo2().hblks == mapped + 1;
  std::free(second);
  return result;
}
#endif

TEST(HeapSettings, WithoutTheFixGlibcTakesTheNextLargeBlockFromTheHeap) {
#if VXP_GLIBC_MALLOC
  // In a child, so that this process has not had its threshold raised (or fixed) when the next test runs.
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(std::exit(large_block_mapped_after_a_larger_one_was_freed() ? 1 : 0), testing::ExitedWithCode(0), "");
#else
  GTEST_SKIP() << "not glibc's allocator (an ASan build replaces it)";
#endif
}

TEST(HeapSettings, AfterTheFixTheNextLargeBlockIsMappedAgain) {
#if VXP_GLIBC_MALLOC
  fix_heap_mmap_threshold();
  EXPECT_TRUE(large_block_mapped_after_a_larger_one_was_freed());
#else
  GTEST_SKIP() << "not glibc's allocator (an ASan build replaces it)";
#endif
}

}  // namespace
}  // namespace vxp::test
