// operator new and delete replaced in messages_test (malloc and free, so
// sanitizers see matching pairs) to record the largest single allocation:
// decoding is to take memory in proportion to the datagram. In a file of its
// own so that no test inlines the pair.
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
std::size_t largest = 0;
}  // namespace

std::size_t LargestAllocation() { return largest; }
void ResetLargestAllocation() { largest = 0; }

void* operator new(std::size_t n) {
  if (n > largest) largest = n;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
