// A test that cannot run here: skipped on a developer's machine, a failure under HIL_CI=1 (CI runs
// every test; a skip there would hide a test that never ran). The reason is printed either way.
//
//   if (!pin(cpu)) HIL_SKIP_OR_FAIL("cannot pin to CPU " << cpu);
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

namespace hil::test {

inline bool in_ci() {
  const char* v = std::getenv("HIL_CI");
  return v != nullptr && std::strcmp(v, "1") == 0;
}

}  // namespace hil::test

#define HIL_SKIP_OR_FAIL(reason)                                              \
  do {                                                                        \
    if (::hil::test::in_ci()) {                                               \
      FAIL() << reason << " (HIL_CI=1: a test that cannot run is a failure)"; \
    } else {                                                                  \
      GTEST_SKIP() << reason;                                                 \
    }                                                                         \
  } while (0)
