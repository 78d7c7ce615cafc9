// core/aligned_heap.hpp: the executables' operator new (large blocks on 64-byte lines).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

#include "core/aligned_heap.hpp"

namespace fctlab {
namespace {

TEST(AlignedHeap, LargeBlocksStartOnACacheLineAndAreUsable) {
  for (const std::size_t n : {kLineAlignFrom, kLineAlignFrom + 1, std::size_t{8000},
                              std::size_t{1} << 20, (std::size_t{1} << 22) + 24}) {
    void* p = heap_allocate(n);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % kCacheLine, 0u) << n;
    std::memset(p, 0xab, n);  // every byte asked for is there
    std::free(p);
  }
}

TEST(AlignedHeap, SmallBlocksComeFromMallocAndZeroBytesIsABlock) {
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{24}, kLineAlignFrom - 1}) {
    void* p = heap_allocate(n);
    ASSERT_NE(p, nullptr) << n;
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % alignof(std::max_align_t), 0u) << n;
    std::free(p);
  }
}

TEST(AlignedHeap, NoMemoryIsBadAlloc) {
  EXPECT_THROW(heap_allocate(std::size_t{1} << 50), std::bad_alloc);  // 1 PiB: beyond the address space
}

}  // namespace
}  // namespace fctlab
