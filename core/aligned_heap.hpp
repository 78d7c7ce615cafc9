#pragma once
// Cache-line alignment of the programs' large heap blocks. glibc's malloc returns blocks
// aligned to 16 bytes, and its large blocks (mmap'd, beyond 128 KiB) sit at 16 bytes past a
// page boundary, so every state vector, particle array and pair array of a run was 16 bytes
// off a 64-byte line: a third to all of the solvers' 32- and 64-byte vector loads crossed two
// lines. The executables (studies/aligned_new.cpp for fctlab, studies/bench/bench.cpp's
// counting replacement for fctlab_bench) replace the global operator new with
// heap_allocate, which aligns blocks of kLineAlignFrom bytes or more to 64 bytes; smaller
// ones (strings, nodes) keep malloc. Memory from both is released by std::free. Measured on
// the Zen 5 of 2026-12-17 (BM_SphRhs, three alternating rounds against the unaligned build):
// 2.46-2.54 -> 2.35-2.44 ns per particle at N = 1e3, 2.84-2.86 -> 2.56-2.87 at 1e5; BM_FdRhs
// unchanged (0.67-0.81 ns per cell either way).
#include <cstddef>
#include <cstdlib>
#include <new>

namespace fctlab {

inline constexpr std::size_t kCacheLine = 64;          ///< bytes
inline constexpr std::size_t kLineAlignFrom = 1024;    ///< bytes: blocks this large or more

/// A block of n bytes for operator new: 64-byte aligned from kLineAlignFrom bytes on (its size
/// rounded up to whole lines, as std::aligned_alloc requires), else from std::malloc; throws
/// std::bad_alloc when the system has no memory. Release with std::free.
inline void* heap_allocate(std::size_t n) {
  void* p = n >= kLineAlignFrom
                ? std::aligned_alloc(kCacheLine, (n + kCacheLine - 1) / kCacheLine * kCacheLine)
                : std::malloc(n == 0 ? 1 : n);
  if (!p) throw std::bad_alloc();
  return p;
}

}  // namespace fctlab
