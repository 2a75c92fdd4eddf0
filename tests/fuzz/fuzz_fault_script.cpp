// Fuzz target: the fault-script reader (docs/backends.md).
// Properties, for any input: parse_fault_script returns a script or an error message, never a
// crash or an exception; every accepted number is finite and every accepted attempt is >= 1.
#include <cmath>

#include "runtime/backends/fault_script.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

void expect_finite(double x, const char* what) {
  if (!std::isfinite(x)) coplan::fuzz::fail("accepted fault-script numbers are finite", what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string error;
  auto script = coplan::backends::parse_fault_script(coplan::fuzz::as_text(data, size), error);
  if (!script) {
    if (error.empty()) coplan::fuzz::fail("a refused fault script has an error message", "");
    return 0;
  }
  expect_finite(script->jitter, "jitter");
  expect_finite(script->answer_delay, "answer_delay");
  for (const auto& [name, seconds] : script->durations) expect_finite(seconds, name.c_str());
  for (const auto& f : script->failures) {
    expect_finite(f.after, "after");
    for (int a : f.attempts) {
      if (a < 1) coplan::fuzz::fail("accepted attempts are >= 1", f.op);
    }
  }
  for (const auto& e : script->events) {
    expect_finite(e.at, "at");
    expect_finite(e.delay, "delay");
  }
  return 0;
}
