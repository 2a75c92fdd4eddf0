// What the tests need to know about a sanitizer build (tools/run-tests --sanitize): whether the
// code runs under AddressSanitizer (which reserves terabytes of address space, so `ulimit -v`
// cannot bound it) and how much slower than a release build it may run, for the few end-to-end
// tests that bound a run's wall-clock time.
#pragma once

namespace coplan::testing_support {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr double kSlowdown = 4;  // -O1 with instrumentation, on a shared machine
#else
inline constexpr double kSlowdown = 1;
#endif

}  // namespace coplan::testing_support
