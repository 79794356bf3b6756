// A global operator new that counts heap allocations, for the allocation test and the core
// benchmark. Replacing operator new is per program: include this in exactly one source file of
// a binary. g_allocations is the count so far.
#ifndef MULTIPHASE_TESTS_COUNTING_ALLOCATOR_H_
#define MULTIPHASE_TESTS_COUNTING_ALLOCATOR_H_

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
// GCC's -Wmismatched-new-delete sees malloc/free pair with a replaced operator new/delete; they
// do match here, because both are ours.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

#endif  // MULTIPHASE_TESTS_COUNTING_ALLOCATOR_H_
