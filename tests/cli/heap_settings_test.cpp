// tune_heap_for_rendering (vxp render, vxp bench): after it, a large block freed does not make the next large
// block come from the heap, and small blocks freed at the heap's top stay in it instead of going back to the
// system. Checked through glibc's own counts (mallinfo2).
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

// Allocates 8 MiB in 64 KiB blocks (under the mmap threshold: from the heap), frees them, and says how much of
// the heap's top is still held: what glibc keeps instead of trimming.
std::size_t heap_top_kept_after_small_blocks_are_freed() {
  constexpr int kBlocks = 128;
  void* blocks[kBlocks];
  for (void*& b : blocks) {
    b = std::malloc(64 << 10);
    static_cast<volatile char*>(b)[0] = 1;
  }
  for (int i = kBlocks - 1; i >= 0; --i) std::free(blocks[i]);
  return mallinfo2().keepcost;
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

TEST(HeapSettings, WithTheMmapThresholdFixedAloneTheHeapTopIsTrimmed) {
#if VXP_GLIBC_MALLOC
  // In a child: the mmap threshold alone (what tune_heap_for_rendering did before) leaves the trim threshold at
  // 128 KiB, so the freed 8 MiB go back to the system.
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        mallopt(M_MMAP_THRESHOLD, 128 * 1024);
        std::exit(heap_top_kept_after_small_blocks_are_freed() < (1u << 20) ? 0 : 1);
      },
      testing::ExitedWithCode(0), "");
#else
  GTEST_SKIP() << "not glibc's allocator (an ASan build replaces it)";
#endif
}

TEST(HeapSettings, AfterTheTuningLargeBlocksAreMappedAgainAndTheHeapTopIsKept) {
#if VXP_GLIBC_MALLOC
  tune_heap_for_rendering();
  EXPECT_TRUE(large_block_mapped_after_a_larger_one_was_freed());
  EXPECT_GE(heap_top_kept_after_small_blocks_are_freed(), std::size_t(8) << 20);
#else
  GTEST_SKIP() << "not glibc's allocator (an ASan build replaces it)";
#endif
}

}  // namespace
}  // namespace vxp::test
