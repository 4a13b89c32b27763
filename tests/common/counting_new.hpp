// Replaces the program's global operator new/delete with malloc/free and counts the allocations, for
// the no-allocation tests. Include it in exactly one file of a test binary (it defines the
// replacement functions), and give each such test its own binary: the replacement is program-wide.
//
//   hil::test::g_allocations     allocations counted so far
//   hil::test::count_all()       count on every thread (the default)
//   hil::test::count_none()      count nothing
//   hil::test::count_this_thread(on)   count only on threads that said on = true
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace hil::test {

inline std::atomic<long> g_allocations{0};

enum class CountMode : int { kNone, kAll, kMarkedThreads };
inline std::atomic<CountMode> g_count_mode{CountMode::kAll};
inline thread_local bool t_marked = false;

inline void count_all() noexcept {
  g_count_mode.store(CountMode::kAll);
}
inline void count_none() noexcept {
  g_count_mode.store(CountMode::kNone);
}
inline void count_this_thread(bool on) noexcept {
  t_marked = on;
  g_count_mode.store(CountMode::kMarkedThreads);
}

inline bool counting_here() noexcept {
  const CountMode m = g_count_mode.load(std::memory_order_relaxed);
  return m == CountMode::kAll || (m == CountMode::kMarkedThreads && t_marked);
}

}  // namespace hil::test

// A replacement allocator: new → malloc, delete → free. GCC's -Wmismatched-new-delete cannot tell a
// replacement from a mismatch, so it is silenced for these definitions only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (hil::test::counting_here()) hil::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop
