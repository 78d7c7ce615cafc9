// The fctlab executable's global operator new / delete: large blocks 64-byte aligned
// (core/aligned_heap.hpp says why). The replaceable forms without alignment arguments only;
// the aligned (std::align_val_t) forms stay the library's.
#include <cstdlib>
#include <new>

#include "core/aligned_heap.hpp"

void* operator new(std::size_t n) { return fctlab::heap_allocate(n); }
void* operator new[](std::size_t n) { return fctlab::heap_allocate(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
