// What the tests need to know about a sanitizer build (tools/run-tests --sanitize): whether the
// code runs under a sanitizer that reserves terabytes of address space (so `ulimit -v` cannot
// bound it) and how much slower than a release build it may run, for the few end-to-end
// tests that bound a run's wall-clock time.
#pragma once

namespace coplan::testing_support {

// AddressSanitizer and ThreadSanitizer both map their shadow memory up front.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kReservesAddressSpace = true;
#else
inline constexpr bool kReservesAddressSpace = false;
#endif

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr double kSlowdown = 4;  // -O1 with instrumentation, on a shared machine
#else
inline constexpr double kSlowdown = 1;
#endif

}  // namespace coplan::testing_support
